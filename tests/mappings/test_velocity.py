"""The Velocity mapping (docs/model.md §4.1): the lean sets a speed k_v theta_H, saturated at v_max
and low-passed with v_tau; the wheel position reference integrates it; the position gains are kept,
the pitch reference is zero, and the pilot feels nothing."""

from __future__ import annotations

import math

import pytest

from teleop_env.hmi import HMICommand
from teleop_env.params import MappingParams
from teleop_env.robot.controller import RobotCommand
from tests.mappings.helpers import DT, command, make, pilot_body, robot_state, set_setpoint

K_V, V_MAX, V_TAU = 4.3, 1.5, 0.25  # docs/model.md §4.1


def test_documented_constants():
    """k_v 4.3 (m/s)/rad gives v_max = 1.5 m/s at the 20 deg lean stop."""
    p = MappingParams()
    assert (p.k_v, p.v_max, p.v_tau) == (K_V, V_MAX, V_TAU)
    assert K_V * math.radians(20) == pytest.approx(V_MAX, abs=0.01)


def test_lean_sets_a_first_order_low_passed_speed_and_its_integral():
    """From rest, a constant lean of 0.1 rad: v_n = 0.43 (1 - a^n), a = 1 - dt / v_tau, and
    x_n = dt sum_k v_k = 0.43 dt (n - a (1 - a^n) / (1 - a)), step by step."""
    m, state, body = make("Velocity"), robot_state(), pilot_body(theta_H=0.1)
    m.reset(state)
    v_raw, a = K_V * 0.1, 1.0 - DT / V_TAU
    cmd, hmi = RobotCommand(), HMICommand()
    for n in range(1, 101):
        command(m, body, state, hmi, cmd=cmd)
        if n in (1, 30, 100):
            v = v_raw * (1.0 - a**n)
            x = v_raw * DT * (n - a * (1.0 - a**n) / (1.0 - a))
            assert cmd.x_dot_des == pytest.approx(v, rel=1e-9)
            assert cmd.x_des == pytest.approx(x, rel=1e-9)
    assert cmd.x_dot_des == pytest.approx(0.43 * (1 - math.exp(-0.4)), rel=2e-3)  # 0.1 s = 0.4 v_tau


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_speed_saturates_at_v_max(sign):
    """A 0.5 rad lean asks 2.15 m/s: the raw speed is capped at v_max, so a reference already at
    v_max stays there exactly, and a fast filter settles on v_max, forwards and backwards."""
    m, state = make("Velocity"), robot_state(x_R_dot=sign * V_MAX)
    m.reset(state)
    assert command(m, pilot_body(theta_H=sign * 0.5), state).x_dot_des == sign * V_MAX
    fast = make("Velocity", MappingParams(v_tau=0.002))  # a = 0.5 per step
    fast.reset(robot_state())
    body, cmd, hmi = pilot_body(theta_H=sign * 0.5), RobotCommand(), HMICommand()
    for _ in range(40):
        command(fast, body, state, hmi, cmd=cmd)
    assert cmd.x_dot_des == pytest.approx(sign * V_MAX, abs=1e-9)


def test_reset_starts_from_the_robots_speed_and_position():
    """After reset the reference continues from the robot: upright pilot, robot at 1.2 m, 0.3 m/s:
    v = 0.3 a and x_des = 1.2 + v dt after one step."""
    m, state = make("Velocity"), robot_state(x_R=1.2, x_R_dot=0.3)
    m.reset(state)
    assert (m.v, m.x) == (0.3, 1.2)
    cmd = command(m, pilot_body(), state)
    v = 0.3 * (1.0 - DT / V_TAU)
    assert cmd.x_dot_des == pytest.approx(v, rel=1e-12)
    assert cmd.x_des == pytest.approx(1.2 + v * DT, rel=1e-12)


def test_position_gains_kept_and_no_pitch_reference():
    """g_p = 1, theta_ref = theta_ref' = F_ff = 0 whatever the pilot's lean rate and centre of
    pressure, and the payload is in the setpoint (the robot compensates it itself)."""
    m = make("Velocity")
    m.reset(robot_state())
    body = pilot_body(theta_H=0.1, theta_H_dot=0.5, p_H=0.1, h_H=0.8)
    cmd = command(m, body, robot_state(theta_R=0.2), HMICommand(trigger_right=True))
    assert cmd.position_gain == 1.0
    assert (cmd.theta_ref, cmd.theta_dot_ref, cmd.F_ff) == (0.0, 0.0, 0.0)
    assert cmd.payload_in_setpoint is True


def test_no_haptic_force(sim):
    """The locomotion haptics are neutral: F_fb = 0 even with a large DCM mismatch and a payload."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star=-0.2, theta_star_dot=0.1, alpha=1.0, carried=2.5)
    m = make("Velocity")
    body = pilot_body(theta_H=0.15, theta_H_dot=-0.3)
    assert m.feedback(body, robot_state(theta_R=0.3, theta_R_dot=1.0, arms=(2.0, -0.8)), ctl) == 0.0
