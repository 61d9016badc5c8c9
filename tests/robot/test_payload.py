"""The payload setpoint (Eqs. 7-10) and the friction grasp with 2.5 kg."""

from __future__ import annotations

import math

import pytest

from teleop_env.params import RobotParams
from teleop_env.robot.payload import PayloadSetpoint
from tests.conftest import box_to_hands, run

ARM_POSES = [(2.6, -1.0), (2.0, -0.8), (1.57, 0.0)]


def test_paper_example_without_arm_mass():
    """Massless arms reduce our setpoint to the paper's Eq. 9. docs/model.md's example (-9.8 deg for 2.5 kg
    with the arm horizontal) takes F_g = m_R g at h_R; our h_R is the CoM of the body without its
    wheels, whose moment m_body h_R is the exact one, which gives -10.3 deg."""
    p = RobotParams(m_upper_arm=1e-3, m_forearm=1e-3)
    theta, _ = PayloadSetpoint(p)(p.h_R_nom, math.pi / 2, 0.0, 2.5)
    F_g, F_obj = p.m_body, 2.5  # per g
    f1 = -F_obj * (p.L_1 + p.L_2)
    f2 = F_g * p.h_R_nom + F_obj * p.L_b_nom
    assert theta == pytest.approx(math.atan2(f1, f2), abs=2e-3)
    assert math.degrees(theta) == pytest.approx(-9.8, abs=0.6)


def test_theta_star_dot_is_the_time_derivative():
    sp = PayloadSetpoint(RobotParams())
    args = (0.35, 2.0, -0.7, 2.0)
    rates = (0.8, -0.5, 1.2, 0.05)  # phi_1, phi_2, m_obj, h_R per second
    dt = 1e-6
    t0, td = sp(*args, *rates)
    h, p1, p2, m = args
    t1, _ = sp(h + rates[3] * dt, p1 + rates[0] * dt, p2 + rates[1] * dt, m + rates[2] * dt)
    assert td == pytest.approx((t1 - t0) / dt, rel=1e-4)


def test_negative_or_nan_mass_raises():
    sp = PayloadSetpoint(RobotParams())
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="m_obj"):
            sp(0.4, 2.0, -0.5, bad)


@pytest.mark.parametrize(("phi_1", "phi_2"), ARM_POSES)
def test_setpoint_puts_combined_com_over_the_axle(sim, phi_1, phi_2):
    sim.reset(hold_box=True, phi_1=phi_1, phi_2=phi_2)
    x0 = sim.axle_position()[0]
    run(sim, 4.0)
    com = sim.robot_com(with_box=True)
    axle = sim.axle_position()
    assert abs(com[0] - axle[0]) < 0.005
    # Compensation on: the robot holds its place and its setpoint.
    assert abs(axle[0] - x0) < 0.05
    assert abs(sim.true_pitch() - sim.controller.theta_star) < math.radians(1.0)
    assert math.degrees(sim.controller.theta_star) < -7.0  # it really leans back
    assert box_to_hands(sim) < 0.02


def test_without_compensation_it_cannot_hold_position(sim):
    """theta_des = theta*(m_obj = 0) with 2.5 kg held in front: the LQR trades position for pitch
    and rolls away."""
    sim.reset(hold_box=True, phi_1=2.0, phi_2=-0.8, theta=0.0)
    sim.command.payload_in_setpoint = False
    x0 = sim.axle_position()[0]
    run(sim, 5.0)
    assert abs(sim.axle_position()[0] - x0) > 0.05


def test_mass_error_shifts_the_setpoint():
    from teleop_env.params import ControlParams

    assert ControlParams(mass_error=0.1).mass_error == 0.1
    sp = PayloadSetpoint(RobotParams())
    exact, _ = sp(0.4, 2.0, -0.8, 2.5)
    over, _ = sp(0.4, 2.0, -0.8, 2.75)
    assert over < exact < 0


def test_squeeze_holds_and_release_drops_the_box(sim):
    sim.reset(hold_box=True, phi_1=2.0, phi_2=-0.8)
    run(sim, 3.0)
    assert box_to_hands(sim) < 0.02
    z_held = sim.data.xpos[sim.box_id][2]
    sim.command.grip = 0.0
    run(sim, 1.0)
    assert sim.data.xpos[sim.box_id][2] < z_held - 0.1


def test_weak_squeeze_drops_the_box(sim):
    sim.reset(hold_box=True, phi_1=2.0, phi_2=-0.8)
    sim.command.grip = 0.3  # about 8 N per pad, Coulomb needs 12.3 N
    run(sim, 2.0)
    assert box_to_hands(sim) > 0.1
