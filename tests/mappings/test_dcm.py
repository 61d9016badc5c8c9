"""The DCM mapping (docs/model.md §3.7, §4.2): the robot's pitch follows the pilot's lean, its rate
scaled by omega_R / omega_H, with the feed-forward cart force of Eq. 13 and the position gains
released; the pilot feels gamma_H times the mismatch between the robot's DCM about its setpoint and
their own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from teleop_env.params import G, MappingParams, PilotParams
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


def test_reference_is_the_pilots_lean_and_scaled_rate():
    """theta_ref = theta_H, theta_ref' = sqrt(h_H / h_R) theta_H' (= omega_R / omega_H) with a
    0.8 m pilot and a 0.35 m robot; F_ff = m_R g p_H / h_H = 116.74 x 0.05 / 0.8 = 7.30 N."""
    m = make("DCM")
    body = pilot_body(theta_H=0.05, theta_H_dot=0.2, h_H=0.8, p_H=0.05)
    state = robot_state(x_R=0.7, x_R_dot=-0.2, h_R=0.35)
    m.reset(state)
    cmd = command(m, body, state)
    assert cmd.theta_ref == 0.05
    assert cmd.theta_dot_ref == pytest.approx(math.sqrt(0.8 / 0.35) * 0.2, rel=1e-12)
    assert cmd.F_ff == pytest.approx(11.9 * 9.81 * 0.05 / 0.8, rel=1e-12)
    assert cmd.F_ff == pytest.approx(7.30, abs=0.01)
    assert cmd.position_gain == 0.0
    assert cmd.payload_in_setpoint is True
    # The unused position reference follows the robot, so that a switch to Velocity is bumpless.
    assert (cmd.x_des, cmd.x_dot_des) == (0.7, -0.2)


def test_feed_forward_adds_F_ff_star():
    """Eq. 13: F_ff = gamma_R (F_ff* + p_H / h_H); the passive model F_ff* = 0 is the default."""
    assert MappingParams().F_ff_star == 0.0
    m = make("DCM", MappingParams(F_ff_star=0.1))
    cmd = command(m, pilot_body(p_H=0.0), robot_state())
    assert cmd.F_ff == pytest.approx(0.1 * GAMMA_R, rel=1e-12)
    cmd = command(m, pilot_body(p_H=-0.05, h_H=1.0), robot_state())
    assert cmd.F_ff == pytest.approx((0.1 - 0.05) * GAMMA_R, rel=1e-12)


def test_haptics_vanish_at_dynamic_similarity(sim):
    """When the robot's pitch and rate about theta* are the pilot's lean and its scaled rate (the
    reference the DCM mapping sends), xi_R - xi_R* = xi_H and F_fb = 0."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star=-0.15, theta_star_dot=0.02)
    h_H, h_R, theta_H, theta_H_dot = 0.9, 0.36, 0.04, -0.1
    w_ratio = math.sqrt(h_H / h_R)  # omega_R / omega_H
    state = robot_state(theta_R=-0.15 + theta_H, theta_R_dot=0.02 + w_ratio * theta_H_dot, h_R=h_R)
    body = pilot_body(theta_H=theta_H, theta_H_dot=theta_H_dot, h_H=h_H)
    assert make("DCM").feedback(body, state, ctl) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("mismatch", [0.01, -0.01])
def test_a_pitch_mismatch_pushes_the_pilot_towards_the_robot(sim, mismatch):
    """The robot 0.01 rad further forward (about its setpoint) than the pilot pushes the pilot
    forward with gamma_H x 0.01 = 8.34 N; further back pulls them back as much."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star=-0.1)
    state = robot_state(theta_R=-0.1 + 0.03 + mismatch)
    force = make("DCM").feedback(pilot_body(theta_H=0.03), state, ctl)
    assert force == pytest.approx(math.copysign(8.3385, mismatch), rel=1e-9)


def test_gamma_H_is_the_pilots_weight_per_radian(sim):
    """gamma_H = m_H g = 834 N per rad of DCM mismatch (docs/model.md §3.7), and scales with m_H."""
    ctl = sim.controller
    set_setpoint(ctl)
    state = robot_state(theta_R=1e-3)
    assert make("DCM").feedback(pilot_body(), state, ctl) / 1e-3 == pytest.approx(834.0, abs=0.5)
    light = make("DCM", pilot=PilotParams(m_H=70.0))
    assert light.feedback(pilot_body(), state, ctl) / 1e-3 == pytest.approx(70.0 * G, rel=1e-9)


def test_rate_terms_are_scaled_by_each_sides_omega(sim):
    """The rates enter as DCM terms: 0.1 rad/s of the robot about theta*' at h_R = 0.40 m gives
    gamma_H 0.1 / sqrt(g / 0.40) = 16.84 N; 0.1 rad/s of the pilot at h_H = 1 m, -26.62 N."""
    ctl = sim.controller
    set_setpoint(ctl, theta_star_dot=0.05)
    m = make("DCM")
    assert m.feedback(pilot_body(), robot_state(theta_R_dot=0.15), ctl) == pytest.approx(16.838, abs=1e-3)
    set_setpoint(ctl)
    assert m.feedback(pilot_body(theta_H_dot=0.1), robot_state(), ctl) == pytest.approx(-26.623, abs=1e-3)


def test_haptics_equal_the_dcm_mismatch_on_random_states(sim):
    """F_fb = gamma_H [(xi_R - xi_R*) - xi_H] over random states, heights and setpoints."""
    ctl, m, rng = sim.controller, make("DCM"), np.random.default_rng(7)
    for _ in range(20):
        tR, tRd, ts, tsd, tH, tHd = rng.uniform(-0.3, 0.3, 6)
        h_R, h_H = rng.uniform(0.28, 0.43), rng.uniform(0.4, 1.08)
        set_setpoint(ctl, theta_star=ts, theta_star_dot=tsd)
        force = m.feedback(pilot_body(tH, tHd, h_H), robot_state(theta_R=tR, theta_R_dot=tRd, h_R=h_R), ctl)
        assert force == pytest.approx(dcm_law(tR, tRd, ts, tsd, tH, tHd, h_R, h_H), rel=1e-9, abs=1e-9)


def test_an_unmeasured_height_does_not_break_omega_R(sim):
    """omega_R floors h_R at 5 cm: a state whose height is 0 gives finite numbers."""
    ctl = sim.controller
    set_setpoint(ctl)
    m = make("DCM")
    state = robot_state(theta_R_dot=0.1, h_R=0.0)
    cmd = command(m, pilot_body(theta_H_dot=0.1), state)
    assert cmd.theta_dot_ref == pytest.approx(math.sqrt(1.0 / 0.05) * 0.1, rel=1e-12)
    assert m.feedback(pilot_body(), state, ctl) == pytest.approx(GAMMA_H * 0.1 / math.sqrt(G / 0.05))
