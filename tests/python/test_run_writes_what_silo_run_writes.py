"""silo_dem.run is silo run: the same files, byte for byte; load() reads them into arrays."""
import filecmp
import json

import numpy as np
import pytest

import silo_dem
from conftest import SMALL, silo, write_json


def test_run_gives_the_profile_of_silo_run_byte_for_byte(small):
    seen = []
    r = silo_dem.run(small, out="py", threads=2, progress=seen.append)
    silo("run", write_json("small.json", SMALL), "--out", "cli", "--threads", "2", "--quiet")
    assert filecmp.cmp("py/profile.csv", "cli/profile.csv", shallow=False)
    for m in (0, 1):
        a = json.load(open(f"py/members/member_000{m}.json"))["result"]
        b = json.load(open(f"cli/members/member_000{m}.json"))["result"]
        a.pop("wall_seconds"), b.pop("wall_seconds")
        assert a == b
    assert seen and seen[-1]["members_done"] == 2 and seen[-1]["members"] == 2
    assert isinstance(r, silo_dem.RunResults)
    assert r.summary["backend"] == "native"
    assert r.run_record["overrides"] == []
    log = open("py/run.log").read()
    assert "python: silo_dem.run(small)" in log and "cli" not in log  # each folder keeps its own log


def test_profile_frame_is_a_dataframe_or_says_what_to_install(small):
    r = silo_dem.run(small, out="df", threads=2)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="python3-pandas"):
            r.profile_frame()
    else:
        frame = r.profile_frame()
        assert list(frame.columns) == list(r.profile) and len(frame) == len(r.profile["x"])


def test_load_gives_the_profile_and_members_as_arrays(small):
    r = silo_dem.run(small, out="run", threads=2)
    p = r.profile
    cli_text = open("run/profile.csv").read().splitlines()
    assert len(p["x"]) == len(cli_text) - 1
    assert p["vy"].dtype == np.float64
    assert np.isclose(p["vy"][0], float(cli_text[1].split(",")[2]))
    assert len(r.members) == 2 and r.members[1]["result"]["member"] == 1
    assert r.field is None or r.field["phi"].ndim == 2
    again = silo_dem.load("run")
    assert again.summary == r.summary


def test_a_run_resumes_into_its_folder_and_refuses_another_scenario(small):
    silo_dem.run(small, out="r", threads=2)
    before = open("r/profile.csv").read()
    silo_dem.run(small, out="r", threads=2)  # everything reused
    assert open("r/profile.csv").read() == before
    other = small.copy().set("silo.outlet.width", 6)
    try:
        silo_dem.run(other, out="r", threads=2)
    except silo_dem.ScenarioError as e:
        assert "holds the results of a different run" in str(e)
    else:
        raise AssertionError("a folder of another run was reused")
    assert open("r/profile.csv").read() == before


def test_an_explicit_scene_runs_as_silo_run_runs_it():
    s = silo_dem.scene(x=[0, 1.5], y=[0.5, 0.5], diameter=[1, 1], vx=[1, -1], gravity=0, duration=2, dt=1e-4)
    r = silo_dem.run(s, out="scene")
    final = r.final_state
    assert set(final["id"]) == {0, 1}
    assert final["vx"][0] < 0 < final["vx"][1]  # they have collided and separate


def test_field_is_a_grid(small):
    s = small.copy().set("sampling.field_top", 6)
    r = silo_dem.run(s, out="f", threads=2)
    f = r.field
    assert f["vy"].shape == (len(f.y), len(f.x))
    assert np.all(np.diff(f.x) > 0) and np.all(np.diff(f.y) > 0)
