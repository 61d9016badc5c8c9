"""The Hybrid mapping (docs/model.md §4.4): the right trigger moves a DCM weight w at 1 / switch_time
per second; the reference and the haptic force are Velocity's and DCM's blended by w, and leaving
DCM restarts the velocity reference where the robot is."""

from __future__ import annotations

import pytest

from teleop_env.hmi import HMICommand
from teleop_env.params import MappingParams
from teleop_env.robot.controller import RobotCommand
from tests.mappings.helpers import DT, GAMMA_R, command, dcm_law, make, pilot_body, robot_state, set_setpoint

HOLD, FREE = HMICommand(trigger_right=True), HMICommand(trigger_right=False)


def steps(m, n: int, hmi: HMICommand, body=None, state=None) -> RobotCommand:
    body, state, cmd = body or pilot_body(), state or robot_state(), RobotCommand()
    for _ in range(n):
        command(m, body, state, hmi, cmd=cmd)
    return cmd


def test_weight_starts_at_0_and_moves_at_1_over_switch_time():
    """Default switch_time 0.5 s: 0.1 s held gives w = 0.2, 0.04 s released takes it back to 0.12;
    w stops at 0 and 1."""
    assert MappingParams().switch_time == 0.5
    m = make("Hybrid")
    m.dcm_weight = 0.7
    m.reset(robot_state())
    assert m.dcm_weight == 0.0
    steps(m, 100, HOLD)
    assert m.dcm_weight == pytest.approx(0.2, abs=1e-9)
    steps(m, 40, FREE)
    assert m.dcm_weight == pytest.approx(0.12, abs=1e-9)
    m.dcm_weight = 0.999
    steps(m, 2, HOLD)
    assert m.dcm_weight == 1.0
    m.dcm_weight = 0.001
    steps(m, 2, FREE)
    assert m.dcm_weight == 0.0


def test_switch_time_sets_the_rate():
    """switch_time 0.05 s: full DCM after 50 ms held, Velocity again 50 ms after release."""
    m = make("Hybrid", MappingParams(switch_time=0.05))
    m.reset(robot_state())
    steps(m, 25, HOLD)
    assert m.dcm_weight == pytest.approx(0.5, abs=1e-9)
    steps(m, 26, HOLD)
    assert m.dcm_weight == 1.0
    steps(m, 51, FREE)
    assert m.dcm_weight == 0.0


def test_at_weight_0_it_is_the_velocity_mapping(sim):
    """Trigger released: the same commands as Velocity's, step after step, and no haptic force."""
    body = pilot_body(theta_H=0.1, theta_H_dot=0.2, h_H=0.8, p_H=0.05, phi_1=2.0, phi_2=-0.8, grip=1.0)
    state = robot_state(x_R=0.3, x_R_dot=0.2, theta_R=0.05, h_R=0.36)
    hybrid, velocity = make("Hybrid"), make("Velocity")
    hybrid.reset(state)
    velocity.reset(state)
    for _ in range(20):
        a = command(hybrid, body, state, FREE, compensate=True, payload_mass=2.5)
        b = command(velocity, body, state, FREE, compensate=True, payload_mass=2.5)
        assert a.fields() == b.fields()
    assert a.position_gain == 1.0 and a.theta_ref == 0.0
    set_setpoint(sim.controller, theta_star=-0.1)
    assert hybrid.feedback(body, state, sim.controller) == 0.0


def test_at_weight_1_it_is_the_dcm_mapping(sim):
    """Trigger held at w = 1: DCM's pitch reference, feed-forward and released position gains, and
    DCM's haptic law."""
    body = pilot_body(theta_H=0.1, theta_H_dot=0.2, h_H=0.8, p_H=0.05)
    state = robot_state(x_R=0.3, x_R_dot=0.2, theta_R=0.05, theta_R_dot=-0.1, h_R=0.36)
    hybrid, dcm = make("Hybrid"), make("DCM")
    hybrid.reset(state)
    hybrid.dcm_weight = 1.0
    a, b = command(hybrid, body, state, HOLD), command(dcm, body, state, HOLD)
    assert hybrid.dcm_weight == 1.0
    for f in ("theta_ref", "theta_dot_ref", "F_ff", "position_gain", "payload_in_setpoint", "h_des"):
        assert getattr(a, f) == pytest.approx(getattr(b, f), rel=1e-12), f
    assert a.position_gain == 0.0
    set_setpoint(sim.controller, theta_star=-0.1, theta_star_dot=0.02)
    want = dcm_law(0.05, -0.1, -0.1, 0.02, 0.1, 0.2, 0.36, 0.8)
    assert hybrid.feedback(body, state, sim.controller) == pytest.approx(want, rel=1e-9)


def test_in_between_it_blends_the_two(sim):
    """At w = 0.4 (+ one step held = 0.402): theta_ref = w theta_H, theta_ref' = w sqrt(h_H / h_R)
    theta_H', F_ff = w gamma_R p_H / h_H, g_p = 1 - w, F_fb = w Eq. 13; the velocity reference
    x_des continues, and its integral is pulled towards x_R by w."""
    body = pilot_body(theta_H=0.1, theta_H_dot=0.2, h_H=0.8, p_H=0.05)
    state = robot_state(x_R=0.5, x_R_dot=0.0, theta_R=0.05, theta_R_dot=-0.1, h_R=0.32)
    m = make("Hybrid")
    m.reset(state)
    m.dcm_weight, m.x, m.v = 0.4, 0.2, 0.3
    cmd = command(m, body, state, HOLD)
    w = 0.402
    assert m.dcm_weight == pytest.approx(w, abs=1e-12)
    assert cmd.theta_ref == pytest.approx(w * 0.1, rel=1e-12)
    assert cmd.theta_dot_ref == pytest.approx(w * (0.8 / 0.32) ** 0.5 * 0.2, rel=1e-12)
    assert cmd.F_ff == pytest.approx(w * GAMMA_R * 0.05 / 0.8, rel=1e-12)
    assert cmd.position_gain == pytest.approx(1 - w, rel=1e-12)
    v = 0.3 + DT / 0.25 * (4.3 * 0.1 - 0.3)
    assert cmd.x_dot_des == pytest.approx(v, rel=1e-12)
    assert cmd.x_des == pytest.approx(0.2 + v * DT, rel=1e-12)
    assert m.x == pytest.approx((1 - w) * (0.2 + v * DT) + w * 0.5, rel=1e-12)
    set_setpoint(sim.controller, theta_star=-0.1, theta_star_dot=0.02)
    want = w * dcm_law(0.05, -0.1, -0.1, 0.02, 0.1, 0.2, 0.32, 0.8)
    assert m.feedback(body, state, sim.controller) == pytest.approx(want, rel=1e-9)


def test_leaving_dcm_restarts_the_velocity_reference_at_the_robot():
    """Released at w = 1 with a stale velocity reference: the reference restarts from the robot's
    position (2.0 m) and speed (0.5 m/s), so the position gains fading in do not pull it back."""
    state = robot_state(x_R=2.0, x_R_dot=0.5)
    m = make("Hybrid")
    m.reset(robot_state())
    m.dcm_weight, m.x, m.v = 1.0, -5.0, 0.0
    cmd = command(m, pilot_body(), state, FREE)
    v = 0.5 * (1 - DT / 0.25)
    assert m.dcm_weight == pytest.approx(0.998, abs=1e-12)
    assert cmd.x_dot_des == pytest.approx(v, rel=1e-12)
    assert cmd.x_des == pytest.approx(2.0 + v * DT, rel=1e-12)


def test_no_restart_while_the_blend_is_below_1():
    """Below w = 1 the reference is not restarted: its speed keeps filtering from where it was."""
    state = robot_state(x_R=2.0, x_R_dot=0.5)
    m = make("Hybrid")
    m.reset(robot_state())
    m.dcm_weight, m.x, m.v = 0.5, 1.0, 0.0
    cmd = command(m, pilot_body(), state, FREE)
    assert cmd.x_dot_des == 0.0
    assert cmd.x_des == 1.0
    assert m.x == pytest.approx((1 - 0.498) * 1.0 + 0.498 * 2.0, rel=1e-12)
