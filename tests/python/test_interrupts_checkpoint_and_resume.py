"""Ctrl-C during silo_dem.run checkpoints the running members and raises KeyboardInterrupt;
run(resume=True) then ends with the uninterrupted profile. An exception in the progress callback
stops the run the same way and reaches the caller."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import silo_dem
from conftest import SMALL

LONGER = dict(SMALL, time={"transient": 2, "duration": 30})

SCRIPT = textwrap.dedent("""
    import sys, silo_dem
    s = silo_dem.Scenario.from_dict(%r, name="longer")
    try:
        silo_dem.run(s, out="interrupted", threads=2, checkpoint_minutes=0)
    except KeyboardInterrupt:
        print("KeyboardInterrupt raised")
        sys.exit(0)
    print("finished without an interrupt")
""")


def test_sigint_checkpoints_raises_keyboard_interrupt_and_resumes():
    p = subprocess.Popen([sys.executable, "-c", SCRIPT % (LONGER,)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=os.environ)
    for _ in range(600):  # the run has started once its run.json is written
        if os.path.exists("interrupted/run.json"):
            break
        time.sleep(0.05)
    time.sleep(0.5)  # the members take seconds: stopped well inside them
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert "KeyboardInterrupt raised" in out, out + err
    assert os.listdir("interrupted/checkpoints"), "no checkpoint written"
    assert not os.path.exists("interrupted/profile.csv")
    s = silo_dem.Scenario.from_dict(LONGER, name="longer")
    resumed = silo_dem.run(None, out="interrupted", resume=True, threads=2)
    straight = silo_dem.run(s, out="straight", threads=2)
    assert open("interrupted/profile.csv").read() == open("straight/profile.csv").read()
    assert resumed.summary["members_resumed_from_checkpoint"] >= 1
    # Python's own handler is back: a SIGINT now is Python's KeyboardInterrupt.
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(1)


def test_an_exception_in_the_progress_callback_stops_the_run():
    longer = silo_dem.Scenario.from_dict(LONGER, name="longer")  # still running at the first callback, 0.2 s in

    class Enough(Exception):
        pass

    def progress(p):
        raise Enough()

    with pytest.raises(Enough):
        silo_dem.run(longer, out="cb", threads=2, progress=progress, checkpoint_minutes=0)
    assert not os.path.exists("cb/profile.csv")
    r = silo_dem.run(None, out="cb", resume=True, threads=2)
    assert r.profile is not None
