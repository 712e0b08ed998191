"""Shared by the silo_dem tests: the CLI binary to compare with, a small silo, a scratch folder.

ctest sets SILO (the silo binary) and PYTHONPATH (build/python, where the package is built)."""
import os
import subprocess

import pytest

import silo_dem

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# A silo of 300 grains that settles in 1 time unit and samples 3: a second or two a member.
SMALL = {"silo": {"width": 12, "outlet": {"width": 5}}, "grains": {"count": 300},
         "filling": {"max_settle_time": 1}, "time": {"transient": 2, "duration": 3},
         "ensemble": {"members": 2}}


@pytest.fixture
def small():
    return silo_dem.Scenario.from_dict(SMALL, name="small")


@pytest.fixture(autouse=True)
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def silo(*args, check=True):
    """The silo binary with these arguments; returns the completed process."""
    exe = os.environ.get("SILO", os.path.join(SOURCE, "build", "silo"))
    return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, check=check)


def write_json(path, data):
    import json
    with open(path, "w", encoding="utf-8") as f:
        json.dump(data, f)
    return path
