"""Results folders read into numpy arrays and dicts: a run, a sweep, a cross-check.

Nothing here computes: it reads what the commands wrote (profile.csv, field.csv, summary.json,
members/, fits.json, ...), so results of the CLI and of Python are read alike."""
import glob
import json
import os

import numpy as np


def _json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _csv(path):
    """A CSV with a header line as a dict of columns (numpy arrays)."""
    table = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8"))
    return {name: np.asarray(table[name]) for name in table.dtype.names}


def _frame(columns):
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("a DataFrame needs pandas (apt-get install python3-pandas); the arrays are in .profile") from None
    return pd.DataFrame(columns)


class Field:
    """The 2D field (field.csv) on its grid: x and y are the bins' centres, and every quantity a
    2D array indexed [iy, ix] (vx, vy, speed, phi, their errors, the weight)."""

    def __init__(self, columns):
        self.x = np.unique(columns["x"])
        self.y = np.unique(columns["y"])
        ix = np.searchsorted(self.x, columns["x"])
        iy = np.searchsorted(self.y, columns["y"])
        self.columns = {}
        for name, values in columns.items():
            if name in ("x", "y"):
                continue
            grid = np.full((len(self.y), len(self.x)), np.nan)
            grid[iy, ix] = values
            self.columns[name] = grid

    def __getitem__(self, name):
        return self.columns[name]

    def keys(self):
        return self.columns.keys()


class RunResults:
    """A `silo run` folder: summary, the outlet profile, the field, the members, the avalanches."""

    kind = "run"

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self._cache = {}

    def _file(self, name):
        return os.path.join(self.folder, name)

    def _read(self, name, reader):
        if name not in self._cache:
            path = self._file(name)
            self._cache[name] = reader(path) if os.path.exists(path) else None
        return self._cache[name]

    @property
    def summary(self):
        """summary.json as a dict (None while the run has not finished)."""
        return self._read("summary.json", _json)

    @property
    def run_record(self):
        """run.json: the scenario's text, file, overrides and backend that produced the folder."""
        return self._read("run.json", _json)

    @property
    def profile(self):
        """The outlet profile (profile.csv): a dict of arrays, x, xhat, vy, vy_stderr, phi, ..."""
        return self._read("profile.csv", _csv)

    def profile_frame(self):
        """The outlet profile as a pandas DataFrame."""
        return _frame(self.profile)

    @property
    def field(self):
        """The 2D field (field.csv) as a Field, or None when the scenario samples none."""
        columns = self._read("field.csv", _csv)
        return None if columns is None else Field(columns)

    @property
    def avalanches(self):
        """avalanches.csv of a clogging run: a dict of arrays (member, grains, duration, arch_span, ...)."""
        return self._read("avalanches.csv", _csv)

    @property
    def snapshot(self):
        """Member 0's grains at the end (snapshot.csv), a dict of arrays."""
        return self._read("snapshot.csv", _csv)

    @property
    def final_state(self):
        """An explicit scene's grains at the end (final_state.csv), a dict of arrays."""
        return self._read("final_state.csv", _csv)

    @property
    def fits(self):
        """fits.json when the folder has been analysed."""
        return self._read("fits.json", _json)

    @property
    def members(self):
        """Every finished member (members/member_NNNN.json), in member order, as dicts."""
        if "members" not in self._cache:
            files = sorted(glob.glob(os.path.join(self.folder, "members", "member_*.json")))
            self._cache["members"] = [_json(f) for f in files]
        return self._cache["members"]

    def __repr__(self):
        return f"<silo_dem.RunResults {self.folder}>"


class SweepResults:
    """A `silo sweep` folder: its configurations (each a RunResults, by folder name) and, once
    analysed, fits.json."""

    kind = "sweep"

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self.sweep = _json(os.path.join(self.folder, "sweep.json"))
        names = sorted(d for d in os.listdir(self.folder)
                       if os.path.isfile(os.path.join(self.folder, d, "summary.json"))
                       or os.path.isfile(os.path.join(self.folder, d, "run.json")))
        self.configurations = {d: RunResults(os.path.join(self.folder, d)) for d in names}

    @property
    def fits(self):
        path = os.path.join(self.folder, "fits.json")
        return _json(path) if os.path.exists(path) else None

    def __getitem__(self, name):
        return self.configurations[name]

    def __iter__(self):
        return iter(self.configurations.items())

    def __repr__(self):
        return f"<silo_dem.SweepResults {self.folder}: {len(self.configurations)} configurations>"


class CrosscheckResults:
    """A `silo crosscheck` folder: crosscheck.json, its verdict, and each side's run."""

    kind = "crosscheck"

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self.data = _json(os.path.join(self.folder, "crosscheck.json"))
        self.runs = {d: RunResults(os.path.join(self.folder, d)) for d in sorted(os.listdir(self.folder))
                     if os.path.isfile(os.path.join(self.folder, d, "summary.json"))}

    @property
    def verdict(self):
        """"agree", "disagree" or "too_weak", as crosscheck.json says."""
        return self.data["verdict"]

    def __repr__(self):
        return f"<silo_dem.CrosscheckResults {self.folder}: {self.verdict}>"


def load(folder):
    """The results in a folder written by run, sweep or crosscheck (Python's or the CLI's)."""
    folder = os.fspath(folder)
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"{folder}: no such results folder")
    if os.path.isfile(os.path.join(folder, "crosscheck.json")):
        return CrosscheckResults(folder)
    if os.path.isfile(os.path.join(folder, "sweep.json")):
        return SweepResults(folder)
    if any(os.path.isfile(os.path.join(folder, f)) for f in ("summary.json", "run.json")):
        return RunResults(folder)
    raise FileNotFoundError(f"{folder}: holds no run.json, summary.json, sweep.json or crosscheck.json: not a results folder")
