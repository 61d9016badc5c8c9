"""The Manual mapping (docs/model.md §4.3): the DCM mapping's locomotion with the payload left out of
the robot's setpoint, and a haptic law that adds the payload's moment as an equivalent force,
(gamma_H / gamma_R) M_ext / h_R with M_ext = alpha m_c g x_ee, m_c the weight the hands carry."""

from __future__ import annotations

import math

import pytest

from teleop_env.params import ControlParams, G, RobotParams
from teleop_env.robot.controller import WholeBodyController
from tests.mappings.helpers import (
    GAMMA_H,
    GAMMA_R,
    command,
    dcm_law,
    make,
    pilot_body,
    robot_state,
    set_setpoint,
)

L_1, L_2 = RobotParams().L_1, RobotParams().L_2


def x_ee(phi_1: float, phi_2: float, l_1: float = L_1, l_2: float = L_2) -> float:
    """Eq. 8 at theta = 0: the hands' distance ahead of the axle, m."""
    return l_1 * math.sin(phi_1) + l_2 * math.sin(phi_1 + phi_2)


def test_locomotion_is_dcms_with_the_payload_left_out_of_the_setpoint():
    """Same reference as DCM for the same pilot and robot, field by field, except that theta*
    leaves the payload to the pilot (payload_in_setpoint False)."""
    body = pilot_body(theta_H=-0.08, theta_H_dot=0.3, h_H=0.7, p_H=-0.02, phi_1=2.0, phi_2=-0.8, grip=1.0)
    state = robot_state(x_R=0.4, x_R_dot=0.1, theta_R=-0.1, h_R=0.33)
    manual, dcm = make("Manual"), make("DCM")
    manual.reset(state)
    dcm.reset(state)
    a = command(manual, body, state, compensate=True, payload_mass=2.5).fields()
    b = command(dcm, body, state, compensate=True, payload_mass=2.5).fields()
    assert a.pop("payload_in_setpoint") is False and b.pop("payload_in_setpoint") is True
    assert a == b
    assert a["position_gain"] == 0.0 and a["theta_ref"] == -0.08
    assert manual.payload_in_setpoint is False


def test_haptics_are_the_dcm_law_plus_the_payload_moment(sim):
    """2.5 kg carried, compensation on, arms at the mean of (2.1, -0.9) and (1.9, -0.7), h_R 0.38 m:
    F_fb = Eq. 13 + (gamma_H / gamma_R) 2.5 g x_ee(2.0, -0.8) / 0.38."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star=-0.03, theta_star_dot=0.01, alpha=1.0, carried=2.5)
    state = robot_state(theta_R=-0.2, theta_R_dot=0.05, h_R=0.38, arms=((2.1, -0.9), (1.9, -0.7)))
    body = pilot_body(theta_H=-0.18, theta_H_dot=-0.02, h_H=0.9)
    want = dcm_law(-0.2, 0.05, -0.03, 0.01, -0.18, -0.02, 0.38, 0.9)
    want += GAMMA_H / GAMMA_R * 2.5 * G * x_ee(2.0, -0.8) / 0.38
    assert make("Manual").feedback(body, state, ctl) == pytest.approx(want, rel=1e-9)


def matched(h_R: float = 0.40, arms=(math.pi / 2, 0.0)):
    """A robot and pilot in dynamic similarity (the DCM part of the law is 0)."""
    return pilot_body(theta_H=-0.2), robot_state(theta_R=-0.2, h_R=h_R, arms=arms)


def test_documented_size_of_the_push_2p5kg_held_0p45m_out(sim):
    """docs/model.md §4.3: 2.5 kg held 0.45 m out gives 197 N at h_R = 0.40 m, "nearly 200 N".
    Our arms reach only L_1 + L_2 = 0.409 m, so a robot with a 0.331 m forearm holds it there."""
    long_arms = RobotParams(L_2=0.331)
    ctl = WholeBodyController(sim.model, long_arms, ControlParams())
    set_setpoint(ctl, alpha=1.0, carried=2.5)
    body, state = matched()
    assert x_ee(math.pi / 2, 0.0, long_arms.L_1, long_arms.L_2) == pytest.approx(0.45)
    force = make("Manual", robot=long_arms).feedback(body, state, ctl)
    assert force == pytest.approx(197.0, abs=1.0)
    assert force == pytest.approx(200.0, rel=0.05)


def test_push_at_the_default_robots_full_reach(sim):
    """The default arms held horizontal (x_ee = 0.409 m) with 2.5 kg at h_R = 0.40 m: 179 N forward,
    within 15 % of the paper's 200 N; it grows as the robot squats (199 N at 0.36 m)."""
    ctl = sim.controller
    set_setpoint(ctl, alpha=1.0, carried=2.5)
    m = make("Manual")
    force = m.feedback(*matched(), ctl)
    assert force == pytest.approx(85 / 11.9 * 2.5 * G * 0.409 / 0.40, rel=1e-9)
    assert force == pytest.approx(200.0, rel=0.15)
    assert m.feedback(*matched(h_R=0.36), ctl) == pytest.approx(force * 0.40 / 0.36, rel=1e-9)


@pytest.mark.parametrize(("alpha", "carried"), [(1.0, 0.0), (0.0, 2.5)])
def test_no_payload_term_without_a_carried_load_or_compensation(sim, alpha, carried):
    """With nothing carried, or the compensation trigger off (alpha = 0), Manual's law is DCM's."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star=-0.02, alpha=alpha, carried=carried)
    body = pilot_body(theta_H=0.05, theta_H_dot=0.1)
    state = robot_state(theta_R=0.01, theta_R_dot=-0.1, arms=(2.0, -0.8))
    assert make("Manual").feedback(body, state, ctl) == pytest.approx(make("DCM").feedback(body, state, ctl))
    assert make("Manual").feedback(body, state, ctl) == pytest.approx(
        dcm_law(0.01, -0.1, -0.02, 0.0, 0.05, 0.1, 0.40, 1.0), rel=1e-9
    )


def test_the_payload_term_scales_with_alpha_and_the_carried_weight(sim):
    """The term is linear in alpha m_c: the ramp at half way and half the weight give a quarter."""
    ctl = sim.controller
    body, state = matched(arms=(2.0, -0.8))
    set_setpoint(ctl, alpha=1.0, carried=2.5)
    full = make("Manual").feedback(body, state, ctl)
    set_setpoint(ctl, alpha=0.5, carried=1.25)
    assert make("Manual").feedback(body, state, ctl) == pytest.approx(full / 4, rel=1e-9)


def test_a_load_in_front_pushes_forward_and_behind_pulls_back(sim):
    """The sign follows x_ee: forward hands push the pilot forward, hands behind the axle pull back."""
    ctl = sim.controller
    set_setpoint(ctl, alpha=1.0, carried=2.5)
    m = make("Manual")
    assert x_ee(3.3, 0.3) < 0 < x_ee(2.0, -0.8)
    assert m.feedback(*matched(arms=(2.0, -0.8)), ctl) > 100.0
    assert m.feedback(*matched(arms=(3.3, 0.3)), ctl) < 0.0
