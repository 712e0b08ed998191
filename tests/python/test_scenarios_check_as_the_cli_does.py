"""Scenario.load/from_dict/set/to_dict/validate: the CLI's parser, checks and messages."""
import pytest

import silo_dem
from conftest import SMALL, SOURCE, silo, write_json


def test_load_reads_a_file_and_resolves_every_default():
    s = silo_dem.Scenario.load(f"{SOURCE}/scenarios/demo.json")
    d = s.to_dict()
    assert s.name == "demo"
    assert d["grains"]["count"] == 2000
    assert d["silo"]["outlet"]["width"] == 10
    assert d["contact"]["restitution"] == pytest.approx(0.9)  # a default the file does not give
    assert not s.is_scene


def test_set_overrides_a_key_and_a_second_set_replaces_it(small):
    small.set("silo.outlet.width", 4).set("silo.outlet.width", 6)
    assert small.to_dict()["silo"]["outlet"]["width"] == 6
    assert small.overrides == ["silo.outlet.width=6"]


def test_a_misspelled_key_raises_the_message_of_set(small):
    with pytest.raises(silo_dem.ScenarioError) as e:
        small.set("silo.outlet.widht", 3)
    cli = silo("validate", write_json("small.json", SMALL), "--set", "silo.outlet.widht=3", check=False)
    assert cli.returncode == 2
    assert str(e.value) in cli.stderr
    assert "did you mean 'silo.outlet.width'" in str(e.value)
    assert small.overrides == []  # a refused value changes nothing


def test_an_impossible_value_names_the_key_and_the_reason(small):
    with pytest.raises(silo_dem.ScenarioError, match="silo.outlet.width"):
        small.set("silo.outlet.width", 40)  # wider than the silo
    with pytest.raises(silo_dem.ScenarioError, match="time.dt"):
        small.set("time.dt", 0.01)  # beyond the stability bound


def test_from_dict_refuses_unknown_sections_and_malformed_files(tmp_path):
    with pytest.raises(silo_dem.ScenarioError, match="grainz"):
        silo_dem.Scenario.from_dict({"grainz": {"count": 10}})
    (tmp_path / "bad.json").write_text("{\"grains\": {\"count\": 10,}}")
    with pytest.raises(silo_dem.ScenarioError, match="bad.json"):
        silo_dem.Scenario.load(tmp_path / "bad.json")
    with pytest.raises(silo_dem.ScenarioError, match="cannot read"):
        silo_dem.Scenario.load(tmp_path / "missing.json")


def test_validate_gives_the_bounds_and_the_cost_of_silo_validate(small):
    v = small.validate()
    assert v["valid"] and v["kind"] == "silo"
    assert v["dt"] < v["stability_bound"]
    assert v["contact_duration_pair"] > 0
    settle, flowing = 1 / v["dt"], 5 / v["dt"]
    assert v["particle_steps"] == pytest.approx((settle + flowing) * 300 * 2)
    out = silo("validate", write_json("small.json", SMALL)).stdout
    assert f"{v['particle_steps']:.3g}" in out
    with pytest.raises(silo_dem.ScenarioError, match="box2dd"):
        small.validate(backend="box2dd")


def test_copy_is_independent(small):
    small.set("grains.count", 250)
    c = small.copy().set("grains.count", 260)
    assert small.to_dict()["grains"]["count"] == 250
    assert c.to_dict()["grains"]["count"] == 260
