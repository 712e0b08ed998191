"""Simulation: a member stepped from Python, then run on, is silo run's member bit for bit; the
grains are read-only views; a scene steps exactly the steps asked."""
import json

import numpy as np
import pytest

import silo_dem
from conftest import SMALL, silo, write_json


def cli_member(member=0, backend="native"):
    silo("run", write_json("small.json", SMALL), "--out", "cli", "--threads", "1", "--backend", backend, "--quiet")
    r = json.load(open(f"cli/members/member_000{member}.json"))["result"]
    r.pop("wall_seconds")
    return r


@pytest.mark.parametrize("backend", ["native", "box2d"])
def test_stepping_then_running_on_gives_the_member_of_silo_run(small, backend):
    sim = silo_dem.Simulation(small, member=1, backend=backend, record_contacts=True)
    assert sim.phase == "empty" and len(sim.x) == 0
    sim.fill()
    assert sim.phase == "settling" and len(sim.x) == 300
    sim.open_outlet()
    assert sim.phase in ("transient", "sampling")
    opened = sim.steps
    assert sim.advance(1500) >= 1500
    assert len(sim.contacts()["id"]) > 0  # recording the contacts as it steps leaves the bits alone
    sim.advance(1)
    assert sim.steps > opened + 1500
    sim.run()
    assert sim.phase == "done"
    mine = sim.result()
    mine.pop("wall_seconds")
    assert mine == cli_member(1, backend)


def test_views_are_read_only_and_follow_the_grains(small):
    sim = silo_dem.Simulation(small).fill()
    y = sim.y
    assert not y.flags.writeable
    with pytest.raises(ValueError):
        y[0] = 1
    top = float(np.max(y))
    sim.advance(2000)
    assert np.max(sim.y) < top  # the filling falls as it settles
    assert sorted(sim.id) == list(range(300))
    assert np.all(sim.radius > 0) and np.all(sim.mass > 0)
    walls = sim.walls()
    assert walls.shape[1] == 5 and len(walls) >= 3


def test_the_contacts_of_a_settled_pile_carry_its_weight(small):
    # The outlet kept closed: once settled, the walls hold the pile up (statics), g = 1.
    s = small.copy().set("effects.outlet", False).set("filling.max_settle_time", 15)
    sim = silo_dem.Simulation(s, record_contacts=True)
    sim.open_outlet()  # settling ends at a small kinetic energy, not at rest: let it come to rest
    sim.advance(40000)
    c = sim.contacts()
    assert len(c["id"]) > 300  # a pile: more contacts than grains
    assert np.all(c["overlap"] > 0)
    assert np.allclose(np.hypot(c["nx"], c["ny"]), 1)
    on_walls = c["partner"] == -1
    assert on_walls.any() and np.all(c["wall"][on_walls] >= 0) and np.all(c["wall"][~on_walls] == -1)
    # The walls' push on the grains: -F_n n + F_t t, t = z x n = (-n_y, n_x); upwards, the weight.
    up = -c["normal_force"][on_walls] * c["ny"][on_walls] + c["tangential_force"][on_walls] * c["nx"][on_walls]
    weight = np.sum(sim.mass)
    assert abs(np.sum(up) / weight - 1) < 0.02
    with pytest.raises(silo_dem.ScenarioError, match="record_contacts=True"):
        silo_dem.Simulation(small).fill().contacts()


def test_a_scene_steps_exactly_and_matches_silo_run():
    s = silo_dem.scene(x=[0, 1.2, 3], y=[2, 2.2, 1], diameter=[1, 1, 1.2], vx=[0.5, -0.5, 0], walls=[(-5, 0, 5, 0)],
                       duration=0.3, dt=1e-4)
    sim = silo_dem.Simulation(s)
    assert sim.phase == "scene"
    trajectory = []
    for _ in range(30):
        assert sim.advance(100) == 100
        trajectory.append(np.array(sim.y))
    assert sim.steps == 3000
    r = silo_dem.run(s, out="scene")
    final = r.final_state
    order = np.argsort(sim.id)
    assert np.array_equal(np.asarray(sim.y)[order], final["y"][np.argsort(final["id"])])
    assert trajectory[-1][2] < trajectory[0][2]  # the free grain falls
    with pytest.raises(silo_dem.ScenarioError, match="explicit scene"):
        sim.open_outlet()


def test_bad_calls_say_why(small):
    with pytest.raises(silo_dem.ScenarioError, match="member 5"):
        silo_dem.Simulation(small, member=5)
    sim = silo_dem.Simulation(small)
    with pytest.raises(silo_dem.ScenarioError, match="steps must be"):
        sim.advance(-1)
    with pytest.raises(silo_dem.ScenarioError, match="fill"):
        sim.result()
    with pytest.raises(silo_dem.ScenarioError, match="box2dd"):
        silo_dem.Simulation(small, backend="box2dd")
