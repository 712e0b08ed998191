"""The commands: silo run, sweep, crosscheck and analyze, called in this process.

Each releases the GIL while it computes. Ctrl-C (SIGINT) or SIGTERM during a call checkpoints
the running members, as in the CLI, then raises KeyboardInterrupt; the same call with
resume=True (run) or again (sweep) continues where it stopped."""
import os
import re
import tempfile

from . import _core
from .results import load
from .scenario import Scenario


def _scenario(s):
    return s if isinstance(s, Scenario) else Scenario.load(s)


def _progress_callable(progress, unit):
    """None; a callable taking a dict ({unit}s_done, {unit}s and, for runs, simulated_time and
    elapsed_seconds); or True: a tqdm bar when tqdm is installed, else lines on stderr."""
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    done_key, total_key = unit + "s_done", unit + "s"
    try:
        from tqdm import tqdm
    except ImportError:
        import sys
        last = [-1]

        def lines(p):
            if p[done_key] != last[0]:
                last[0] = p[done_key]
                print(f"[silo_dem] {unit}s {p[done_key]}/{p[total_key]} done", file=sys.stderr)
        return lines
    bar = [None]

    def update(p):
        if bar[0] is None:
            bar[0] = tqdm(total=p[total_key], unit=unit)
        bar[0].n = p[done_key]
        bar[0].refresh()
        if p[done_key] == p[total_key]:
            bar[0].close()
    return update


def run(scenario, out=None, threads=0, backend="native", resume=False, progress=None, quiet=True,
        checkpoint_minutes=10):
    """Runs the scenario's ensemble (or explicit scene) exactly as `silo run` does, into `out`
    (default results/<name>), and returns load(out). resume=True continues the interrupted run
    in `out` (its scenario and backend come from the folder). threads=0: every core."""
    if resume:
        if out is None:
            raise _core.ScenarioError("run(resume=True) needs out=, the folder of the interrupted run")
        core = None  # the folder holds the scenario
    else:
        core = _scenario(scenario)._core
        if out is None:
            out = os.path.join("results", core.name)
    out = os.fspath(out)
    _core.run(core, out, resume, threads, backend, checkpoint_minutes, quiet, _progress_callable(progress, "member"))
    return load(out)


def sweep(sweep_file, out, threads=0, progress=None, quiet=True):
    """Runs every task of a sweep file as `silo sweep` does (finished tasks are reused), and
    returns load(out). progress: a callable given {tasks_done, tasks} after each task, or True."""
    out = os.fspath(out)
    _core.sweep(os.fspath(sweep_file), out, threads, quiet, _progress_callable(progress, "task"))
    return load(out)


def analyze(folder, quiet=True):
    """`silo analyze`: the paper's fits of a sweep (or a run) into folder/fits.json and report.md;
    returns load(folder)."""
    folder = os.fspath(folder)
    _core.analyze(folder, quiet)
    return load(folder)


def crosscheck(scenario, out, backends="native,box2d", threads=0, paired=False, detect=(), second_sets=(), quiet=True):
    """`silo crosscheck`: the scenario on two backends (or one with second_sets), compared member
    by member. Returns load(out), whose .verdict is AGREE, DISAGREE or TOO WEAK (never raises on
    a disagreement)."""
    s = _scenario(scenario)
    out = os.fspath(out)
    path = s.origin
    tmp = None
    if not os.path.isfile(path):  # built from a dict: the command reads files
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", s.name) or "scenario"  # a name need not be a file name
        tmp = tempfile.NamedTemporaryFile("w", suffix=".json", prefix=f"{stem}_", delete=False)
        tmp.write(s._core.text)
        tmp.close()
        path = tmp.name
    try:
        _core.crosscheck(path, s.overrides, list(second_sets), out, backends, threads, paired, list(detect), quiet)
    finally:
        if tmp is not None:
            os.unlink(tmp.name)
    return load(out)
