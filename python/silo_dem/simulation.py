"""One member (or an explicit scene) driven step by step from Python."""
import json

from . import _core
from .scenario import Scenario


class Simulation:
    """A member of a scenario's ensemble, as `silo run` computes it, one call at a time:

        sim = silo_dem.Simulation(scenario, member=0)
        sim.fill()           # the member's grains placed, the outlet closed
        sim.open_outlet()    # settled, as silo run settles
        sim.advance(5000)    # at least 5000 steps: to the next of the member's chunk boundaries
        sim.y, sim.vy        # read-only numpy views of the grains
        sim.run()            # on to the end: sim.result() is silo run's member, bit for bit

    A silo member advances in its own chunks (1000 steps, or time.sample_every while sampling),
    where its checks and samples fall, so that stepping and then running on gives the bits of an
    uninterrupted run. An explicit scene advances exactly the steps asked.

    The arrays x, y, vx, vy, omega, radius, mass and id view the engine's memory: they are valid
    until the next call that steps (advance, open_outlet, run), which may move or
    reorder the grains (id follows each grain); copy them to keep them."""

    def __init__(self, scenario, member=0, backend="native", threads=1, record_contacts=False):
        """record_contacts=True: every step records its contacts, for contacts() (the general
        force loop, slower; the same bits)."""
        s = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
        self.scenario = s
        self._core = _core.SimulationCore(s._core, member, backend, threads, record_contacts)

    def fill(self):
        self._core.fill()
        return self

    def open_outlet(self):
        self._core.open_outlet()
        return self

    def advance(self, steps):
        """Advances at least `steps` steps (exactly, for a scene); returns the steps taken."""
        return self._core.advance(int(steps))

    def run(self):
        """To the end: a member's remaining phases, a scene's time.duration. Returns self."""
        self._core.run()
        return self

    def result(self):
        """The member's result as silo run writes it in members/member_NNNN.json ("result")."""
        return json.loads(self._core.result_json())

    def contacts(self):
        """The contacts of the last force evaluation (the forces of the next step), when the
        Simulation records them (record_contacts=True): a dict of arrays id, partner (-1: a wall), wall (-1: a grain), overlap, normal_force,
        tangential_force, nx, ny (unit normal from the grain towards its partner)."""
        return self._core.contacts()

    def walls(self):
        """The walls now in place, one row (x0, y0, x1, y1, radius) each."""
        return self._core.walls()

    phase = property(lambda self: self._core.phase, doc="empty, relaxing, settling, transient, sampling, avalanches, done, or scene")
    steps = property(lambda self: self._core.steps, doc="steps taken")
    time = property(lambda self: self._core.time, doc="simulated time, in sqrt(d/g)")
    x = property(lambda self: self._core.x)
    y = property(lambda self: self._core.y)
    vx = property(lambda self: self._core.vx)
    vy = property(lambda self: self._core.vy)
    omega = property(lambda self: self._core.omega)
    radius = property(lambda self: self._core.radius)
    mass = property(lambda self: self._core.mass)
    id = property(lambda self: self._core.id)

    def __repr__(self):
        return f"<silo_dem.Simulation {self.scenario.name!r}: {self.phase}, t = {self.time:g}>"
