"""The batched vector environment (``gymnasium.make_vec``): each sub-environment is the single
environment bit for bit, with Gymnasium's autoreset, seeding and ``info`` layout (those of its own
SyncVectorEnv of the same IDs), and stable-baselines3's adapter gives what its own vector
environments of single environments give."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import teleop_env  # noqa: F401
from teleop_env.vector import TeleopVectorEnv


def assert_same(a, b, path: str = "") -> None:
    """Equal values, dtypes and keys, recursively (NaN equal to NaN)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (path, set(a) ^ set(b))
        for k in a:
            assert_same(a[k], b[k], f"{path}/{k}")
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, (path, a.dtype, b.dtype, a.shape, b.shape)
    if a.dtype == object:
        for x, y in zip(a.ravel(), b.ravel(), strict=True):
            assert (x is None) == (y is None), path
            if x is not None:
                assert_same(x, y, path)
    else:
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), (path, a, b)


def _pair(env_id: str, n: int, mode: AutoresetMode, **kwargs):
    batched = gym.make_vec(env_id, num_envs=n, autoreset_mode=mode, **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode},
                        **kwargs)  # fmt: skip
    return batched, sync


NEXT, SAME = AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP
CASES = [("teleop/Carry-Velocity-v0", NEXT), ("teleop/Carry-Manual-v0", SAME),
         ("teleop/Carry-Hybrid-v0", NEXT), ("teleop/BarbellLift-DCM-v0", SAME)]  # fmt: skip


@pytest.mark.parametrize(("env_id", "mode"), CASES)
def test_sub_environments_equal_single_environments_through_autoresets(env_id: str, mode) -> None:
    """Random actions end episodes (falls, drops, and the 1 s time limit; in Carry at different
    steps in the three sub-environments); every step's observations, rewards, ends and info
    equal those of Gymnasium's SyncVectorEnv of single environments, bit for bit."""
    batched, sync = _pair(env_id, 3, mode, duration=1.0)
    assert isinstance(batched, TeleopVectorEnv)
    assert batched.metadata["autoreset_mode"] == mode
    for a, b in zip(batched.reset(seed=7), sync.reset(seed=7), strict=True):
        assert_same(a, b)
    rng = np.random.default_rng(0)
    ends, finals = [], 0
    for _ in range(130):
        actions = rng.uniform(-1.0, 1.0, (3, 7)).astype(np.float32)
        got, want = batched.step(actions), sync.step(actions)
        for a, b in zip(got, want, strict=True):
            assert_same(a, b)
        ends.append(got[2] | got[3])
        finals += "final_obs" in got[4]
    ends = np.array(ends)
    assert ends.sum() >= 6  # every environment ended at least twice
    if "Carry" in env_id:  # the box held: random actions drop it, at different steps
        assert len({tuple(np.flatnonzero(col)) for col in ends.T}) > 1
    assert (finals > 0) == (mode == AutoresetMode.SAME_STEP)
    batched.close()
    sync.close()


def test_seeding_reset_mask_and_disabled_autoreset() -> None:
    env = gym.make_vec("teleop/Carry-DCM-v0", num_envs=2, autoreset_mode=AutoresetMode.DISABLED, duration=0.1)
    single = gym.make("teleop/Carry-DCM-v0", duration=0.1)
    obs, _ = env.reset(seed=3)
    for i in range(2):  # environment i is seeded with seed + i
        assert np.array_equal(obs[i], single.reset(seed=3 + i)[0])
    obs_list, _ = env.reset(seed=[11, 3])
    assert np.array_equal(obs_list[0], single.reset(seed=11)[0])
    assert np.array_equal(obs_list[1], obs[0])
    assert not np.array_equal(env.reset()[0], env.reset()[0])  # no seed: a fresh draw
    hold = np.stack([e.hold_action() for e in env.envs])
    for _ in range(5):  # 0.1 s: five pilot steps, then both truncate
        _, _, terminated, truncated, _ = env.step(hold)
    assert truncated.all() and not terminated.any()
    with pytest.raises(gym.error.ResetNeeded, match=r"environments \[0, 1\]"):
        env.step(hold)
    before = env.envs[1].data.qpos.copy()
    obs, info = env.reset(seed=5, options={"reset_mask": np.array([True, False])})
    assert info["_time"].tolist() == [True, False] and np.array_equal(env.envs[1].data.qpos, before)
    assert np.array_equal(obs[0], single.reset(seed=5)[0])
    with pytest.raises(gym.error.ResetNeeded, match=r"environments \[1\]"):
        env.step(hold)
    env.close()


def test_bad_arguments_fail_clearly() -> None:
    with pytest.raises(ValueError, match="num_envs must be a positive integer, got 0"):
        TeleopVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="autoreset_mode must be one of"):
        TeleopVectorEnv(num_envs=1, autoreset_mode="sometimes")
    env = gym.make_vec("teleop/Carry-DCM-v0", num_envs=2)
    with pytest.raises(gym.error.ResetNeeded, match="call reset"):
        env.step(np.zeros((2, 7)))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 7\), got \(7,\)"):
        env.step(np.zeros(7))
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.full((2, 7), np.nan))
    with pytest.raises(ValueError, match="one per environment"):
        env.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.array([1, 0])})
    env.close()


def test_a_blow_up_in_one_environment_leaves_the_others_alone() -> None:
    env = gym.make_vec("teleop/Carry-DCM-v0", num_envs=2, duration=math.inf)
    single = gym.make("teleop/Carry-DCM-v0", duration=math.inf)
    env.reset(seed=0)
    single.reset(seed=0)
    hold = env.envs[0].hold_action()
    env.envs[1].data.qvel[:] = 1e12  # as after a numerical explosion
    obs, _, terminated, _, info = env.step(np.stack([hold, hold]))
    assert info["sim_unstable"].tolist() == [False, True] and terminated.tolist() == [False, True]
    assert np.array_equal(obs[0], single.step(hold)[0])
    env.close()


def test_the_sb3_adapter_gives_what_sb3s_own_vector_env_gives() -> None:
    """PPO's environment (teleop-train): the task's pilot actions, autoreset with the terminal
    observation, seeds at the next reset; compared with SB3's DummyVecEnv of single environments
    wrapped as before (same numbers as its SubprocVecEnv)."""
    from stable_baselines3.common.env_util import make_vec_env

    from agents.learned import _make_env, pilot_actions
    from agents.vec_env import TeleopSB3VecEnv

    env_id, kwargs = "teleop/Carry-DCM-v0", {"duration": 0.6}
    config = pilot_actions(env_id)
    batched = TeleopSB3VecEnv(env_id, 2, kwargs, config)
    old = make_vec_env(lambda: _make_env(env_id, kwargs, config), n_envs=2)
    batched.seed(4)
    old.seed(4)
    assert batched.action_space == old.action_space
    assert np.array_equal(batched.reset(), old.reset())
    rng = np.random.default_rng(1)
    done_steps = 0
    for _ in range(70):
        actions = rng.uniform(-1, 1, (2, *batched.action_space.shape)).astype(np.float32)
        got, want = batched.step(actions), old.step(actions)
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[2], want[2])
        # The rewards in float64, as SubprocVecEnv gives them (DummyVecEnv keeps float32).
        assert got[1].dtype == np.float64 and np.array_equal(got[1].astype(np.float32), want[1])
        for a, b in zip(got[3], want[3], strict=True):
            b = {k: v for k, v in b.items() if k != "episode"}  # the Monitor's; VecMonitor adds it
            assert_same(a, b)
        done_steps += got[2].sum()
    assert done_steps >= 4  # both environments ended (0.6 s) twice and were reset
    assert batched.env_is_wrapped(gym.Wrapper) == [False, False]
    assert batched.get_attr("task_name") == ["Carry", "Carry"]
    batched.close()
    old.close()
