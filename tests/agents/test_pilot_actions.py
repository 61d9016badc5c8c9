"""What learned pilots act with: the postural reflex holds the lean they choose, fixed fields stay."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from agents.pilot_actions import PilotActions, PilotActionWrapper


def _wrapped(fixed=None, reflex=True):
    env = gym.make("teleop/Carry-Velocity-v0")
    return PilotActionWrapper(env, PilotActions(env, fixed=fixed, reflex=reflex))


def test_the_reflex_holds_the_chosen_lean():
    env = _wrapped({"grip": 1.0, "phi_1": 2.0, "phi_2": -0.8})
    assert env.actions.names == ["theta_tgt", "h_H", "trigger_right", "trigger_left"]
    env.reset(seed=0)
    limit = env.unwrapped.pilot_params.lean_limit
    target = 0.25  # of the workspace: 5 deg
    for _ in range(150):  # 3 s
        _, _, terminated, _, info = env.step(np.array([target, 0.0, 0.0, 1.0], dtype=np.float32))
        assert not terminated
    assert info["theta_H"] == pytest.approx(target * limit, abs=math.radians(0.3))
    assert info["x_R_dot"] > 0.2  # and the Velocity mapping drives the robot forward


def test_fixed_fields_are_held():
    env = _wrapped({"grip": 1.0, "phi_1": 2.0}, reflex=False)
    env.reset(seed=0)
    full = env.actions(np.zeros(5), np.zeros(env.observation_space.shape))
    p = env.unwrapped.pilot_params
    lo, hi = p.phi_1_H_range
    assert full[4] == 1.0 and full[2] == pytest.approx(2 * (2.0 - lo) / (hi - lo) - 1)


def test_bad_pilot_actions_name_themselves():
    env = gym.make("teleop/Carry-DCM-v0")
    with pytest.raises(ValueError, match="'elbow'"):
        PilotActions(env, fixed={"elbow": 0.0})
    with pytest.raises(ValueError, match=r"grip = 3\.0 is outside"):
        PilotActions(env, fixed={"grip": 3.0})
    with pytest.raises(ValueError, match="reflex sets p_H"):
        PilotActions(env, fixed={"p_H": 0.0}, reflex=True)
    with pytest.raises(ValueError, match="lean_range must be in"):
        PilotActions(env, reflex=True, lean_range=1.0)
    with pytest.raises(ValueError, match="'lean_gain'"):
        PilotActions.from_config(env, {"reflex": True, "lean_gain": 2.0})


def test_a_narrow_lean_range_and_leaning_into_the_push():
    """Manual with the box held: the pilot who leans into the push stands leaning back against it
    with a zero action; the action then spans only +/- lean_range about that lean."""
    env = gym.make("teleop/Carry-Manual-v0")
    fixed = {"phi_1": 2.0, "phi_2": -0.8, "grip": 1.0, "trigger_left": 1.0}
    actions = PilotActions.from_config(
        env, {"reflex": True, "fixed": fixed, "lean_range_deg": 6.0, "lean_into_push": True}
    )
    assert actions.lean_range == pytest.approx(math.radians(6.0))
    env = PilotActionWrapper(env, actions)
    env.reset(seed=0, options={"hold_in_place": True})
    for _ in range(150):  # 3 s, a zero action: no lean of the policy's own
        _, _, terminated, _, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        assert not terminated
    push = actions.F_slow / (env.unwrapped.pilot_params.m_H * 9.81)
    assert info["F_hmi"] > 100.0  # the payload's push (Manual)
    assert info["theta_H"] == pytest.approx(-push, abs=math.radians(1.5))
    assert info["theta_H"] < math.radians(-5)


def test_reflex_lean_inverts_the_reflex():
    from agents.pilot_actions import cop_reflex, reflex_lean

    rng = np.random.default_rng(0)
    for _ in range(20):
        theta, rate, h, F, tgt = (
            rng.uniform(-0.2, 0.2),
            rng.normal(),
            rng.uniform(0.7, 1.1),
            rng.normal(0, 100),
            rng.uniform(-0.2, 0.2),
        )
        p = cop_reflex(theta, rate, h, F, tgt, 85.0)
        assert reflex_lean(p, theta, rate, h, F, 85.0) == pytest.approx(tgt, abs=1e-9)
