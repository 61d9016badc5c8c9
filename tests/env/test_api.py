"""The registered environments follow the Gymnasium API and the public contract."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import teleop_env
from teleop_env.env import TeleopEnv

CONTRACT_INFO_KEYS = (
    "theta_H", "theta_H_dot", "xi_H", "p_H", "h_H", "theta_R", "theta_R_dot", "xi_R", "theta_star",
    "xi_R_star", "x_R", "x_R_dot", "h_R", "h_R_des", "F_hmi", "F_ff", "grasped", "is_success",
    "fell", "reward_terms",
)  # fmt: skip


def test_the_ids_are_registered():
    mappings = ("Velocity", "DCM", "Manual", "Hybrid")  # the paper's three, and the hybrid of issue 5
    expected = {f"teleop/{t}-{m}-v0" for t in ("Carry", "BoxLift", "BarbellLift") for m in mappings}
    assert set(teleop_env.ENV_IDS) == expected
    assert expected <= set(gym.registry)

@pytest.mark.parametrize("pilot_rate", [50.0, 100.0])
def test_an_episode_lasts_its_duration_at_any_pilot_rate(pilot_rate):
    env = gym.make("teleop/Carry-DCM-v0", pilot_rate=pilot_rate, duration=0.2)
    env.reset(seed=0)
    u, steps, truncated = env.unwrapped, 0, False
    while not truncated:
        *_, terminated, truncated, info = env.step(np.zeros(7))
        steps += 1
        assert not terminated
    assert steps * u.dt == pytest.approx(0.2) and info["time"] == pytest.approx(0.2)
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(7))
    assert gym.make("teleop/Carry-DCM-v0", pilot_rate=100.0).unwrapped.max_episode_steps == 3000  # 30 s


@pytest.mark.parametrize("env_id", teleop_env.ENV_IDS)
def test_checkers_pass(env_id):
    env = gym.make(env_id)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_spaces_and_names_are_documented():
    env = gym.make("teleop/BoxLift-Manual-v0").unwrapped
    assert env.action_space.shape == (len(env.action_names),)
    assert env.observation_space.shape == (len(env.observation_names),)
    for name in env.action_names + env.observation_names:
        assert name in TeleopEnv.__doc__
    assert env.dt == pytest.approx(0.02)
    assert env.model is env.sim.model and env.data is env.sim.data


@pytest.mark.parametrize("env_id", teleop_env.ENV_IDS)
def test_same_seed_same_episode(env_id):
    def rollout():
        env = gym.make(env_id)
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(3)
        out = [obs]
        infos = []
        for _ in range(15):
            obs, reward, term, _trunc, info = env.step(rng.uniform(-0.3, 0.3, env.action_space.shape))
            out.append(obs)
            infos.append((reward, info["theta_R"], info["F_hmi"], info["x_R"]))
            if term:
                break
        return np.array(out), infos

    (o1, i1), (o2, i2) = rollout(), rollout()
    assert np.array_equal(o1, o2) and i1 == i2


def test_info_holds_the_contract_and_reward_is_the_sum_of_its_terms():
    env = gym.make("teleop/Carry-Manual-v0")
    _, info = env.reset(seed=0)
    assert set(CONTRACT_INFO_KEYS) <= set(info)
    _, reward, _, _, info = env.step(np.zeros(env.action_space.shape))
    assert set(CONTRACT_INFO_KEYS) <= set(info)
    assert reward == pytest.approx(sum(info["reward_terms"].values()))
    assert set(info["reward_terms"]) == {"progress", "success", "hold", "fall", "drop", "effort"}


def test_bad_actions():
    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.full(7, np.nan))
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([0, 0, 0, 0, np.inf, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    _, _, _, _, info = env.step(np.array([3.0, -2.0, 0, 0, 0, 0, 0]))
    assert info["actions_clipped"] == 2 and info["actions_clipped_total"] == 2


def test_bad_keyword_arguments_name_themselves():
    with pytest.raises(TypeError, match="K_feedback"):
        gym.make("teleop/Carry-DCM-v0", K_feedback=0.5)
    with pytest.raises(ValueError, match="K_fb"):
        gym.make("teleop/Carry-DCM-v0", K_fb=-1.0)
    with pytest.raises(ValueError, match="latency"):
        gym.make("teleop/Carry-DCM-v0", latency=float("nan"))
    with pytest.raises(ValueError, match="payload_mass"):
        gym.make("teleop/Carry-DCM-v0", payload_mass=-2.5)
    with pytest.raises(ValueError, match="beta_z"):
        gym.make("teleop/Carry-DCM-v0", beta_z=2.0)
    with pytest.raises(ValueError, match="reset options"):
        gym.make("teleop/Carry-DCM-v0").reset(seed=0, options={"teleport": True})


def test_stepping_a_finished_episode_needs_a_reset():
    env = gym.make("teleop/Carry-DCM-v0")
    with pytest.raises(ResetNeeded):  # Gymnasium's order enforcing
        env.step(np.zeros(7))
    env.reset(seed=0)
    env.unwrapped._episode_over = True  # as after a termination
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(7))


def test_payload_mass_is_drawn_from_a_range():
    env = gym.make("teleop/Carry-Velocity-v0", payload_mass=(1.0, 2.0))
    masses = {round(env.reset(seed=s)[1]["payload_mass"], 6) for s in range(5)}
    assert len(masses) == 5 and all(1.0 <= m <= 2.0 for m in masses)
    box = env.unwrapped.model.body("box").id
    assert env.unwrapped.model.body_mass[box] == pytest.approx(env.unwrapped.payload_mass)


def test_renders_both_cameras():
    env = gym.make("teleop/BoxLift-DCM-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    fpv = gym.make("teleop/BoxLift-DCM-v0", render_mode="rgb_array", camera="fpv", width=64, height=48)
    fpv.reset(seed=0)
    assert fpv.render().shape == (48, 64, 3)
    env.close()
    fpv.close()
    assert env.unwrapped._view._renderer is None


def test_environments_pickle_and_deep_copy_and_carry_on_identically():
    import copy
    import pickle

    env = gym.make("teleop/Carry-Manual-v0")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(7))
    clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    action = np.full(7, 0.1, dtype=np.float32)
    expected = env.step(action)[0]
    for clone in clones:
        assert np.array_equal(clone.step(action)[0], expected)


def test_a_blow_up_ends_the_episode_with_finite_observations():
    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0)
    u = env.unwrapped
    u.data.qvel[:] = 1e12  # as after a numerical explosion
    obs, _, terminated, _, info = env.step(np.zeros(7))
    assert info["sim_unstable"] and terminated and info["fell"]
    assert np.all(np.isfinite(obs))
