"""Scenarios: loaded from JSON files or dicts, changed key by key with the CLI's --set checks."""
import json
import os

from . import _core


class Scenario:
    """A scenario as `silo run` reads it: a JSON text, where it came from, and overrides.

    Invalid input raises silo_dem.ScenarioError with the command line's message (naming the key)."""

    def __init__(self, core):
        self._core = core

    @staticmethod
    def load(path):
        """The scenario in a JSON file. A relative path found nowhere here is looked for where an
        installed silo keeps its scenarios (as `silo run demo.json` does)."""
        path = _installed(os.fspath(path))
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise _core.ScenarioError(f"{path}: cannot read the scenario file: {e.strerror}") from None
        return Scenario(_core.ScenarioCore.from_text(text, path))

    @staticmethod
    def from_dict(d, name="scenario"):
        """A scenario from a dict of the file's form (nested sections, or none for the defaults);
        `name` names it in messages and, unless the dict has a "name", in results (results/<name>)."""
        return Scenario(_core.ScenarioCore.from_text(json.dumps(d), name))

    def set(self, key, value):
        """Overrides one key ("silo.outlet.width", 12), as --set does; returns the scenario."""
        self._core.set(key, json.dumps(value))
        return self

    def copy(self):
        """An independent scenario with the same text and overrides."""
        c = Scenario(_core.ScenarioCore.from_text(self._core.text, self._core.origin))
        for o in self._core.overrides:
            key, value = o.split("=", 1)
            c._core.set(key, value)
        return c

    def to_dict(self):
        """The resolved scenario: every key with its default filled in, as results record it."""
        return json.loads(self._core.resolved_json())

    def validate(self, backend="native"):
        """What `silo validate` says, as a dict: the contact durations, the time-step bounds, the
        cost estimate in particle-steps (an upper bound: settling usually ends early)."""
        return self._core.validate(backend)

    @property
    def name(self):
        return self._core.name

    @property
    def origin(self):
        """The file it was read from, or the name given to from_dict."""
        return self._core.origin

    @property
    def overrides(self):
        """The keys set since loading, as --set KEY=VALUE arguments."""
        return list(self._core.overrides)

    @property
    def is_scene(self):
        """An explicit scene (scene.* keys) rather than a silo."""
        return self._core.is_scene

    def __repr__(self):
        sets = "".join(f" --set {o}" for o in self._core.overrides)
        return f"<silo_dem.Scenario {self.name!r} from {self.origin}{sets}>"


def _installed(path):
    """An installed module (<prefix>/lib/python3/dist-packages/silo_dem) finds the scenarios in
    <prefix>/share/silo-dem and its scenarios/, like the installed silo."""
    if os.path.isabs(path) or os.path.exists(path):
        return path
    prefix = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), *[os.pardir] * 4))
    share = os.path.join(prefix, "share", "silo-dem")
    for candidate in (os.path.join(share, path), os.path.join(share, "scenarios", path)):
        if os.path.isfile(candidate):
            return candidate
    return path


def scene(x, y, diameter, vx=None, vy=None, omega=None, ids=None, walls=(), duration=1.0, dt=None, **sections):
    """An explicit scene from arrays: grain i at (x[i], y[i]) with diameter[i] and, optionally, its
    velocity and spin; walls as (x0, y0, x1, y1) rows; run for `duration`. Further sections of the
    scenario (gravity=0, contact={...}) go in as keywords. Returns a Scenario."""
    import numpy as np

    x, y, diameter = (np.asarray(a, dtype=float).ravel() for a in (x, y, diameter))
    n = len(x)
    if len(y) != n or len(diameter) != n:
        raise _core.ScenarioError(f"scene: x, y and diameter must have the same length, got {n}, {len(y)}, {len(diameter)}")

    def column(a, default):
        if a is None:
            return np.full(n, default, dtype=float)
        a = np.asarray(a, dtype=float).ravel()
        if len(a) != n:
            raise _core.ScenarioError(f"scene: an array of {len(a)} values for {n} grains")
        return a

    vx, vy, omega = column(vx, 0.0), column(vy, 0.0), column(omega, 0.0)
    ids = np.arange(n) if ids is None else np.asarray(ids).ravel()
    grains = [{"x": float(x[i]), "y": float(y[i]), "vx": float(vx[i]), "vy": float(vy[i]), "omega": float(omega[i]),
               "diameter": float(diameter[i]), "id": int(ids[i])} for i in range(n)]
    d = {"scene": {"grains": grains,
                   "walls": [{"from": [float(w[0]), float(w[1])], "to": [float(w[2]), float(w[3])]} for w in walls]},
         "time": {"duration": float(duration)}}
    if dt is not None:
        d["time"]["dt"] = float(dt)
    for key, value in sections.items():
        if isinstance(value, dict) and isinstance(d.get(key), dict):
            d[key].update(value)
        else:
            d[key] = value
    return Scenario.from_dict(d, name="<scene>")
