"""Property-based robustness: random action sequences (extremes included) and random valid keyword
arguments through every ID never break the environment's invariants."""

from __future__ import annotations

import math
import os
import resource

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import teleop_env
from tests.env.test_api import CONTRACT_INFO_KEYS

EXTREMES = (-1e9, -1.0, 0.0, 1.0, 1e9)
action = st.lists(
    st.one_of(st.floats(-3.0, 3.0, allow_nan=False), st.sampled_from(EXTREMES)), min_size=7, max_size=7
)
# (action, how many pilot steps it is held): held extremes are what makes the robot fall.
segments = st.lists(st.tuples(action, st.integers(1, 40)), min_size=1, max_size=4)
kwargs = st.fixed_dictionaries(
    {},
    optional={
        "payload_mass": st.floats(0.05, 6.0),
        "mass_error": st.floats(-0.5, 0.5),
        "K_fb": st.floats(0.0, 2.0),
        "F_max": st.floats(1.0, 1000.0),
        "beta_z": st.floats(0.05, 1.0),
        "k_v": st.floats(0.0, 20.0),
        "latency": st.floats(0.0, 0.5),
        "pilot_rate": st.floats(10.0, 200.0),
        "lean_limit_deg": st.floats(1.0, 60.0),
        "auto_trigger": st.booleans(),
    },
)


@settings(
    max_examples=int(os.environ.get("TELEOP_EXAMPLES", 60)),
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(env_id=st.sampled_from(teleop_env.ENV_IDS), env_kwargs=kwargs, segments=segments,
       seed=st.integers(0, 2**31 - 1))  # fmt: skip
def test_random_pilots_keep_the_invariants(env_id, env_kwargs, segments, seed):
    env = gym.make(env_id, **env_kwargs)
    obs, info = env.reset(seed=seed)
    assert np.all(np.isfinite(obs))
    done = False
    for a, repeat in segments:
        for _ in range(repeat):
            obs, reward, terminated, truncated, info = env.step(np.array(a, dtype=np.float32))
            assert obs.shape == env.observation_space.shape and np.all(np.isfinite(obs))
            assert set(CONTRACT_INFO_KEYS) <= set(info)
            assert math.isfinite(reward) and reward == pytest.approx(sum(info["reward_terms"].values()))
            assert isinstance(info["mujoco_warnings"], dict)
            if info["fell"] or info["dropped"] or info["sim_unstable"]:
                assert terminated  # a fall ends the episode; it never raises
            if terminated:
                assert "episode_metrics" in info
            if terminated or truncated:
                done = True
                break
        if done:
            break
    env.close()


def test_mujoco_warnings_are_reported():
    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0)
    env.unwrapped.data.qvel[:] = 1e12
    _, _, terminated, _, info = env.step(np.zeros(7, dtype=np.float32))
    assert terminated and info["sim_unstable"]
    assert info["mujoco_warnings"].get("BADQACC", 0) + info["mujoco_warnings"].get("BADQVEL", 0) >= 1


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


@pytest.mark.skipif(not os.environ.get("TELEOP_SOAK"), reason="the soak runs when TELEOP_SOAK=STEPS is set")
def test_soak_memory_stays_flat():
    """TELEOP_SOAK=200000 pytest -s -k soak: pilot steps of the scripted expert across all IDs, with
    the resident memory printed at the start and the end."""
    from agents.scripted import ScriptedPilot

    total = int(os.environ["TELEOP_SOAK"])
    steps = episodes = 0
    rss = []
    while steps < total:
        env_id = teleop_env.ENV_IDS[episodes % len(teleop_env.ENV_IDS)]
        env = gym.make(env_id)
        pilot = ScriptedPilot(env, "expert", seed=episodes)
        obs, _ = env.reset(seed=episodes)
        while True:
            obs, _, terminated, truncated, _ = env.step(pilot.act(obs))
            steps += 1
            assert np.all(np.isfinite(obs))
            if terminated or truncated or steps >= total:
                break
        env.close()
        episodes += 1
        if episodes in (len(teleop_env.ENV_IDS), 2 * len(teleop_env.ENV_IDS)):
            rss.append(_rss_mb())  # after the first rounds: every ID's one-off allocations are done
    rss.append(_rss_mb())
    print(f"\nsoak: {steps} pilot steps, {episodes} episodes, resident memory (MB): {rss}")
    assert rss[-1] - rss[0] < 50.0
