"""The scripts of examples/ that use silo_dem run and give what they say."""
import os
import subprocess
import sys

from conftest import SOURCE


def example(name, *args):
    out = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", name), *map(str, args)],
                         capture_output=True, text=True, env=os.environ)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_the_beverloo_sweep_fits_a_rate_growing_with_the_outlet():
    text = example("beverloo_sweep.py", "bev", "--quick")
    assert os.path.getsize("bev/beverloo.png") > 1000
    fit = [line for line in text.splitlines() if line.startswith("Beverloo fit")][0]
    C = float(fit.split("C = ")[1].split(",")[0])
    k = float(fit.split("k = ")[1])
    assert C > 0 and k < 5  # the rate grows with D and vanishes below the smallest outlet
    example("scaled_profiles_from_load.py", "profiles.png", "bev/D5", "bev/D8")
    assert os.path.getsize("profiles.png") > 1000


def test_the_stepped_scene_draws_its_trajectories():
    text = example("stepped_scene.py", "scene.png")
    assert os.path.getsize("scene.png") > 1000
    assert text.startswith("40000 steps")
