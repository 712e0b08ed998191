"""silo_dem.sweep, analyze and crosscheck run the CLI's commands; load() reads their folders."""
import json

import silo_dem
from conftest import SMALL, write_json


def test_a_sweep_runs_reduces_and_loads_by_configuration():
    write_json("small.json", dict(SMALL, ensemble={"members": 1}))
    write_json("widths.sweep.json", {"name": "widths", "base": "small.json",
                                     "groups": [{"outlet_widths": [4, 5], "e": [0]}]})
    seen = []
    r = silo_dem.sweep("widths.sweep.json", "sw", threads=2, progress=seen.append)
    assert seen[-1] == {"tasks_done": seen[-1]["tasks"], "tasks": seen[-1]["tasks"]} and len(seen) == seen[-1]["tasks"]
    assert isinstance(r, silo_dem.SweepResults)
    assert sorted(r.configurations) == ["D4_e0", "D5_e0"]
    for name, c in r:
        assert c.summary["scenario"]["silo"]["outlet"]["width"] == float(name[1])
        assert len(c.profile["vy"]) > 0
    again = silo_dem.sweep("widths.sweep.json", "sw", threads=2)  # every task reused
    assert again["D4_e0"].summary["discharge_rate"] == r["D4_e0"].summary["discharge_rate"]


def test_analyze_writes_fits_that_load_reads():
    write_json("small.json", dict(SMALL, ensemble={"members": 1}))
    write_json("widths.sweep.json", {"name": "widths", "base": "small.json",
                                     "groups": [{"outlet_widths": [4, 5, 6], "e": [0]}]})
    silo_dem.sweep("widths.sweep.json", "sw", threads=2)
    r = silo_dem.analyze("sw")
    fits = r.fits
    assert fits is not None
    assert fits == json.load(open("sw/fits.json"))


def test_a_crosscheck_gives_a_verdict(small):
    r = silo_dem.crosscheck(small, "cc", backends="native,box2d", threads=2)
    assert isinstance(r, silo_dem.CrosscheckResults)
    assert r.verdict in ("agree", "disagree", "too_weak")
    assert set(r.runs) == {"native", "box2d"}
    assert r.runs["box2d"].summary["backend"] == "box2d"
