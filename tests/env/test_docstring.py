"""What help(TeleopEnv) promises: its standing pilot stands where a zero action does not, its
reset options are the ones the tasks take, and hold_action holds the pose."""

from __future__ import annotations

import textwrap

import gymnasium as gym
import numpy as np
import pytest

import teleop_env  # noqa: F401
from teleop_env.env import TeleopEnv
from teleop_env.tasks import TASKS


def _standing_pilot() -> str:
    doc = TeleopEnv.__doc__
    start = doc.index("        obs, info = env.reset(seed=0)")
    return textwrap.dedent(doc[start : doc.index("\n\n", start)])


@pytest.mark.parametrize("env_id", ["teleop/Carry-DCM-v0", "teleop/BoxLift-Velocity-v0"])
def test_the_documented_pilot_stands_and_a_zero_action_does_not(env_id):
    env = gym.make(env_id)
    scope = {"env": env}
    exec(_standing_pilot(), scope)  # the docstring's own lines
    info = scope["info"]
    assert info["time"] >= 10.0 and not info["fell"] and not info["dropped"]
    assert abs(info["theta_H"]) < 0.02 and abs(info["x_R"]) < 0.5  # upright, about where it began
    env.reset(seed=0)
    for _ in range(500):
        *_, terminated, _, info = env.step(np.zeros(7, np.float32))
        if terminated:
            break
    assert info["fell"] or info["dropped"] or abs(info["theta_H"]) > 0.1


def test_reset_options_are_listed_and_taken():
    doc = TeleopEnv.__doc__
    for name, task in TASKS.items():
        assert f"        {name}:" in doc
        for option in task.reset_options:
            assert f"            {option} " in doc
    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0, options={"start_height": 0.35, "hold_in_place": True})
    with pytest.raises(ValueError, match=r"this task takes \['up'\]"):
        gym.make("teleop/BoxLift-DCM-v0").reset(seed=0, options={"start_height": 0.35})


def test_hold_action_repeats_the_last_command_but_what_it_is_told():
    env = gym.make("teleop/Carry-DCM-v0")
    u = env.unwrapped
    env.reset(seed=0)
    a = u.hold_action(p_H=0.02)
    env.step(a)
    assert u._hmi.p_H == pytest.approx(0.02, abs=1e-6) and u._hmi.grip == pytest.approx(1.0)
    again = u.hold_action()
    assert np.allclose(again, a, atol=1e-6)
    with pytest.raises(ValueError, match="unknown action fields"):
        u.hold_action(lean=0.1)
