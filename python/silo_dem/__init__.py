"""silo-dem from Python: scenarios, runs, results and step-by-step simulations.

    import silo_dem
    s = silo_dem.Scenario.load("scenarios/demo.json")
    s.set("silo.outlet.width", 12)
    r = silo_dem.run(s, out="results/demo_D12")
    r.profile["vy"]          # numpy arrays, one per column of profile.csv

Every call is the command of the same name (`silo run`, `silo sweep`, ...): the same checks, the
same files, the same bits. docs/PYTHON.md has the whole interface.
"""
from ._core import __version__, git_describe, ScenarioError, InstabilityError
from .scenario import Scenario, scene
from .commands import run, sweep, crosscheck, analyze
from .results import load, RunResults, SweepResults, CrosscheckResults
from .simulation import Simulation

__all__ = ["__version__", "git_describe", "ScenarioError", "InstabilityError", "Scenario", "scene", "run", "sweep",
           "crosscheck", "analyze", "load", "RunResults", "SweepResults", "CrosscheckResults", "Simulation"]
