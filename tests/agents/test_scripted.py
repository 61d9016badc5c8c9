"""The scripted expert does the Carry task in every mapping, and with it the simulator reproduces
the paper's findings; each mapping's semantics hold."""

from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

from agents.scripted import PROFILES, TRANSITIONS, Phase, ScriptedPilot
from teleop_env.params import G

MAPPINGS = ("Velocity", "DCM", "Manual", "Hybrid")
SEEDS = range(10)


def run_episode(env_id: str, seed: int, profile: str = "expert", **kwargs) -> tuple[dict, list[dict]]:
    env = gym.make(env_id, **kwargs)
    pilot = ScriptedPilot(env, profile, seed=seed)
    obs, info = env.reset(seed=seed)
    infos = [info]
    while True:
        obs, _, term, trunc, info = env.step(pilot.act(obs))
        infos.append(info)
        if term or trunc:
            break
    return info.get("episode_metrics") or env.unwrapped.episode_metrics(), infos


@pytest.fixture(scope="module")
def carry_metrics() -> dict[str, list[dict]]:
    return {m: [run_episode(f"teleop/Carry-{m}-v0", s)[0] for s in SEEDS] for m in MAPPINGS}


@pytest.mark.parametrize("mapping", MAPPINGS)
def test_expert_succeeds_on_carry(carry_metrics, mapping):
    wins = sum(m["success"] for m in carry_metrics[mapping])
    assert wins >= 9, f"{mapping}: {wins}/10"


def test_paper_findings_on_carry(carry_metrics):
    def mean(mapping, key):
        return float(np.mean([m[key] for m in carry_metrics[mapping]]))

    # Automatic setpoint estimation reduces the pilot's effort (peak and RMS haptic force).
    assert mean("DCM", "F_hmi_rms") * 3 < mean("Manual", "F_hmi_rms")
    assert mean("DCM", "F_hmi_peak") < mean("Manual", "F_hmi_peak")
    # Without it the pilot must lean back far into their workspace (20 deg) to balance the robot.
    assert mean("Manual", "theta_H_max") > math.radians(10)
    assert mean("Manual", "theta_H_max") > 3 * mean("DCM", "theta_H_max")
    # The DCM mapping tracks the DCM better than the velocity mapping.
    assert mean("DCM", "dcm_rmse") < mean("Velocity", "dcm_rmse")


def test_metrics_match_the_per_step_signals():
    metrics, infos = run_episode("teleop/Carry-Manual-v0", seed=1)
    steps = infos[1:]
    assert metrics["theta_H_max"] == pytest.approx(max(abs(i["theta_H"]) for i in steps))
    dcm = [i["xi_R"] - i["xi_R_star"] - i["xi_H"] for i in steps]
    assert metrics["dcm_rmse"] == pytest.approx(float(np.sqrt(np.mean(np.square(dcm)))), rel=1e-6)
    assert metrics["F_hmi_peak"] >= max(abs(i["F_hmi"]) for i in steps) - 1e-9
    assert metrics["duration"] == pytest.approx(steps[-1]["time"])


def _hold(mapping: str, arm_pose: tuple[float, float]) -> list[dict]:
    env = gym.make(f"teleop/Carry-{mapping}-v0")
    options = {"arm_pose": arm_pose, "hold_in_place": True, "start_height": 0.36, "hold_for": 6.0}
    obs, _ = env.reset(seed=0, options=options)
    pilot = ScriptedPilot(env, seed=0, draw_in=False)
    infos = []
    for _ in range(400):
        obs, _, term, _, info = env.step(pilot.act(obs))
        infos.append(info)
        if term:
            break
    return infos[-100:]  # the last 2 s of a still hold


def test_manual_hold_pushes_the_pilot_with_about_200_N_and_dcm_does_not():
    reach = (math.pi / 2, 0.0)  # arms straight out: the box 0.41 m in front of the body
    manual, dcm = _hold("Manual", reach), _hold("DCM", reach)
    F_manual = np.mean([abs(i["F_hmi"]) for i in manual])
    F_dcm = np.mean([abs(i["F_hmi"]) for i in dcm])
    assert 150.0 < F_manual < 250.0  # the paper's "nearly 200 N"
    assert np.mean([i["theta_H"] for i in manual]) < math.radians(-5)  # the pilot leans back
    assert F_dcm < 0.2 * F_manual
    assert max(abs(i["theta_H"]) for i in dcm) < math.radians(3)


def test_manual_push_comes_with_the_weight_the_hands_carry():
    env = gym.make("teleop/BarbellLift-Manual-v0")
    pilot = ScriptedPilot(env, seed=0)
    obs, _ = env.reset(seed=0)
    on_stand, info = [], {}
    while not info.get("is_success"):
        obs, _, term, trunc, info = env.step(pilot.act(obs))
        assert not (term or trunc) or info["is_success"], f"the lift failed in phase {pilot.phase}"
        if pilot.phase == "grasp" and info["grasped"]:
            on_stand.append(abs(info["F_hmi"]))
    # Closing the hands on the barbell on its stand hardly pushes; holding it up, the pilot leans
    # back against the full push.
    assert on_stand and max(on_stand) < 30.0
    assert info["F_hmi"] > 120.0
    assert info["theta_H"] < math.radians(-8)


def _steady_lean(env_id: str, theta_target: float, seconds: float, switch_at: float | None = None):
    """A pilot that holds a lean with a (non-delayed) centre-of-pressure reflex; it presses the
    right trigger from ``switch_at`` seconds on. Each info also gets the robot's ``theta_ref``."""
    env = gym.make(env_id)
    u = env.unwrapped
    obs, _ = env.reset(seed=0)
    f = u.action_fields
    names = u.observation_names
    infos = []
    for _ in range(round(seconds / u.dt)):
        o = dict(zip(names, obs, strict=True))
        h, lean = o["h_H"], o["theta_H"]
        reflex = 0.5 * (lean - theta_target) + 1.5 * o["theta_H_dot"] / math.sqrt(G / h)
        p = h * (lean + o["F_hmi"] / (u.pilot_params.m_H * G) + reflex)
        trigger = 1.0 if switch_at is not None and len(infos) * u.dt >= switch_at else 0.0
        phys = [p, h, o["phi_1_H"], o["phi_2_H"], o["grip_H"], trigger, 0.0]
        action = [2 * (v - fi.low) / (fi.high - fi.low) - 1 for v, fi in zip(phys, f, strict=True)]
        obs, _, term, _, info = env.step(np.clip(action, -1, 1))
        info["theta_ref"] = u.sim.command.theta_ref
        infos.append(info)
        assert not term
    return infos


def test_velocity_mapping_gives_k_v_theta_H():
    lean = 0.04
    infos = _steady_lean("teleop/Carry-Velocity-v0", lean, 6.0)
    speed = np.mean([i["x_R_dot"] for i in infos[-25:]])
    theta_H = np.mean([i["theta_H"] for i in infos[-25:]])
    assert speed == pytest.approx(4.3 * theta_H, rel=0.1)
    assert theta_H == pytest.approx(lean, abs=0.005)


def test_dcm_pitch_follows_the_pilot_without_payload():
    infos = _steady_lean("teleop/BarbellLift-DCM-v0", -0.01, 2.0)
    tail = infos[-25:]
    err = [i["theta_R"] - i["theta_star"] - i["theta_H"] for i in tail]
    assert max(abs(e) for e in err) < math.radians(0.5)
    assert max(abs(i["F_hmi"]) for i in tail) < 10.0  # synchronised: little force


def test_hybrid_switch_is_bumpless():
    """Velocity -> DCM while leaning and moving: the robot's pitch reference and the haptic force
    change over the 0.5 s transfer, not at once, and the robot keeps its balance."""
    infos = _steady_lean("teleop/Carry-Hybrid-v0", 0.03, 4.0, switch_at=2.0)
    switch = next(i for i, info in enumerate(infos) if info["time"] >= 2.0)
    window = infos[switch - 2 : switch + 30]
    d_ref = np.abs(np.diff([i["theta_ref"] for i in window]))
    d_F = np.abs(np.diff([i["F_hmi"] for i in window]))
    full_ref = abs(infos[switch + 30]["theta_ref"])
    assert full_ref > 0.02  # after the transfer the DCM law drives: theta_ref = theta_H
    assert d_ref.max() < 0.2 * full_ref
    assert d_F.max() < 10.0
    assert max(abs(i["theta_R"]) for i in infos) < math.radians(20)


def test_a_teacher_labels_without_noise_from_the_arms_the_body_has():
    """DAgger's teacher: the same observations give the same labels whatever its seed (no motor
    noise), and its hand-height loop restarts each step from the arm angles observed."""
    env = gym.make("teleop/BoxLift-DCM-v0")
    names = env.unwrapped.observation_names
    teachers = [ScriptedPilot(env, "expert", seed) for seed in (0, 1)]
    flyer = ScriptedPilot(env, "expert", 2)
    obs, _ = env.reset(seed=0)
    for _ in range(30):
        labels = [t.label(obs) for t in teachers]
        np.testing.assert_array_equal(labels[0], labels[1])
        obs, *_ = env.step(flyer.act(obs))
    phi_1 = float(obs[names.index("phi_1_H")])
    teachers[0].label(obs)
    assert teachers[0].a1 == pytest.approx(phi_1, abs=0.6 * env.unwrapped.dt)  # one rate-limited step
    env.close()


def test_the_pilot_goes_only_where_its_transition_table_allows():
    """Every phase is in the table and reachable from the start; the pilot refuses any other step.
    A profile is a name or a PilotProfile."""
    assert set(TRANSITIONS) == set(Phase)
    reached, todo = set(), [Phase.START]
    while todo:
        phase = todo.pop()
        reached.add(phase)
        todo += [p for p in TRANSITIONS[phase] if p not in reached]
    assert reached == set(Phase)
    env = gym.make("teleop/BoxLift-DCM-v0")
    pilot = ScriptedPilot(env, replace(PROFILES["expert"], noise=0.0))
    assert pilot.profile_name == "custom" and pilot.phase == "start"
    with pytest.raises(ValueError, match="start -> place"):
        pilot.go_to(Phase.PLACE)
    assert ScriptedPilot(env, replace(PROFILES["novice"])).profile_name == "novice"
    with pytest.raises(ValueError, match="profile must be one of"):
        ScriptedPilot(env, "pro")
    env.close()


def test_carry_goal_is_a_state_at_rest():
    """Carry's progress reward closes a distance that counts the speed, so braking pays."""
    from teleop_env.tasks.carry import STOP_WEIGHT

    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0)
    u = env.unwrapped
    state = u.sim.controller.state
    state.x_R_dot = 0.0
    at_rest = u.task.distance()
    state.x_R_dot = -0.3
    assert u.task.distance() == pytest.approx(at_rest + 0.3 * STOP_WEIGHT)
