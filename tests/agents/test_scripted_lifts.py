"""The scripted expert lifts: 10 seeds per ID, over two worker processes, against issue 3's bar of
9 of 10, and what its lifts rely on."""

from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

from agents.scripted import PROFILES, PilotProfile, ScriptedPilot
from teleop_env.apps.jobs import run_episode
from teleop_env.parallel import imap

pytestmark = pytest.mark.slow  # whole episodes or training: `-m "not slow"` skips them

BAR = {
    "teleop/BoxLift-Velocity-v0": 9,
    "teleop/BoxLift-Hybrid-v0": 9,
    "teleop/BoxLift-DCM-v0": 9,
    "teleop/BoxLift-Manual-v0": 9,
    "teleop/BarbellLift-Velocity-v0": 9,
    "teleop/BarbellLift-DCM-v0": 9,
    "teleop/BarbellLift-Hybrid-v0": 9,
    "teleop/BarbellLift-Manual-v0": 9,
}


@pytest.fixture(scope="module")
def wins() -> dict[str, int]:
    jobs = [(env_id, "scripted:expert", seed) for env_id in BAR for seed in range(10)]
    counts = dict.fromkeys(BAR, 0)
    for episode in imap(run_episode, jobs, workers=2, progress=False):
        counts[episode.env_id] += bool(episode.metrics["success"])
    return counts


@pytest.mark.parametrize("env_id", BAR)
def test_expert_lifts(wins, env_id):
    assert wins[env_id] >= BAR[env_id], f"{env_id}: {wins[env_id]}/10"


EXPERT = PROFILES["expert"]


def _box_pitch_when_placing(grasp_above: float, seed: int = 7) -> float:
    """The box's pitch (deg) as the scripted expert, gripping it ``grasp_above`` its CoM, starts to
    set it down in BoxLift-DCM."""
    env = gym.make("teleop/BoxLift-DCM-v0")
    profile = replace(EXPERT, manipulation=replace(EXPERT.manipulation, grasp_above=grasp_above))
    pilot = ScriptedPilot(env, profile, seed=seed)
    obs, _ = env.reset(seed=seed)
    while pilot.phase != "place":
        obs, _, terminated, truncated, _ = env.step(pilot.act(obs))
        assert not (terminated or truncated), "the episode ended before the place phase"
    return math.degrees(env.unwrapped.sim.true_pitch("box"))


def test_a_box_gripped_high_above_its_centre_comes_to_its_place_level():
    """ManipulationGains.grasp_above: gripped 7 cm above its CoM, the box hangs level against the
    pads' torsional friction; gripped 4 cm above, it keeps much of the robot's lean back (seed 7:
    about -16 deg measured) and would land on an edge."""
    assert abs(_box_pitch_when_placing(EXPERT.manipulation.grasp_above)) < 10.0
    assert abs(_box_pitch_when_placing(0.04)) > 12.0


def _boxlift_manual_metrics(profile: PilotProfile, seed: int = 0) -> dict:
    env = gym.make("teleop/BoxLift-Manual-v0")
    pilot = ScriptedPilot(env, profile, seed=seed)
    obs, _ = env.reset(seed=seed)
    while True:
        obs, _, terminated, truncated, _ = env.step(pilot.act(obs))
        if terminated or truncated:
            return env.unwrapped.episode_metrics()


def test_a_manual_pilot_lets_go_of_a_box_only_once_its_surface_carries_it():
    """BoxLift-Manual: the pilot unloads the box onto its stand before letting go. A pilot who lets
    go as soon as the box rests, while the robot still leans back against its weight, makes the
    robot fall (seed 0: it falls; seeds 0-5 measured: all fall)."""
    metrics = _boxlift_manual_metrics(EXPERT)
    assert metrics["success"] and not metrics["fell"]
    hasty = replace(EXPERT.close_grip, unload_force=math.inf, unload_upright=math.inf)
    assert _boxlift_manual_metrics(replace(EXPERT, close_grip=hasty))["fell"]


def test_the_close_grip_arm_pose_puts_the_hands_where_the_pilot_aims_them():
    """The Manual box lift moves a hand target and solves the two-link arm for it, elbow down: the
    simulated robot, upright with its arms at that pose, has its hands there (within 5 mm: the
    pads' centre is not quite the forearm's end)."""
    env = gym.make("teleop/BoxLift-Manual-v0")
    env.reset(seed=0)
    pilot, sim = ScriptedPilot(env), env.unwrapped.sim
    shoulders = [sim.model.joint(f"shoulder_pitch_{side}").id for side in ("left", "right")]
    x = EXPERT.close_grip.hand_x
    for z in (EXPERT.close_grip.hand_z_low, EXPERT.close_grip.hand_z_high, 0.0):
        a1, a2 = pilot.arm_pose(x, z)
        assert np.allclose(pilot.hand_position(a1, a2), (x, z), atol=1e-9)
        ex, ez = pilot.L_1 * np.sin(a1), pilot.L_1 * np.cos(a1)
        assert x * ez - z * ex < 0  # the elbow below the line from shoulder to hands
        sim.reset(phi_1=a1, phi_2=a2 - a1, theta=0.0)
        hands = sim.hands_centre() - sim.data.xanchor[shoulders].mean(axis=0)
        assert np.allclose(hands[[0, 2]], (x, z), atol=0.005), hands
