"""What every mapping shares (docs/model.md §3.5, §4): the height of Eq. 4 within the robot's range,
the arms 1:1 within the robot's joint ranges, and the grip, payload mass and compensation flag
passed through to the controller."""

from __future__ import annotations

import math

import pytest

from teleop_env.mappings import MAPPINGS
from teleop_env.params import MappingParams, PilotParams, RobotParams
from tests.mappings.helpers import command, make, pilot_body, robot_state

NAMES = sorted(MAPPINGS)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(
    ("h_H", "h_R_des"),
    # h_R_nom + 0.5 (0.40 / 1.0) (h_H - 1.0), worked out by hand
    [(1.0, 0.40), (0.8, 0.36), (0.6, 0.32), (1.05, 0.41), (0.45, 0.29)],
)
def test_height_follows_eq4(name, h_H, h_R_des):
    """Eq. 4 with beta_z = 0.5: a pilot's squat by d metres lowers the robot by 0.2 d."""
    cmd = command(make(name), pilot_body(h_H=h_H), robot_state())
    assert cmd.h_des == pytest.approx(h_R_des, abs=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_documented_squat_range_maps_to_0p28_to_0p416(name):
    """docs/model.md §3.5: the pilot's 0.40-1.08 m maps to h_R 0.28-0.416 m."""
    m, p = make(name), PilotParams()
    assert command(m, pilot_body(h_H=p.h_H_min), robot_state()).h_des == pytest.approx(0.28, abs=1e-12)
    assert command(m, pilot_body(h_H=p.h_H_max), robot_state()).h_des == pytest.approx(0.416, abs=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_height_is_clamped_to_the_robots_range(name):
    """Below h_R_min or above h_R_max the reference stops at the end of the robot's range."""
    r = RobotParams()
    low = command(make(name), pilot_body(h_H=0.2), robot_state())  # 0.24 m by Eq. 4
    assert low.h_des == r.h_R_min
    high = command(make(name, MappingParams(beta_z=1.0)), pilot_body(h_H=1.08), robot_state())  # 0.432 m
    assert high.h_des == r.h_R_max


def test_height_scales_with_beta_z_and_the_heights():
    """Eq. 4's scale factor beta_z h_R_nom / h_H_nom: beta_z 0.25, a 1.2 m pilot, 1.0 m now:
    0.40 + 0.25 (0.40 / 1.2)(1.0 - 1.2) = 0.38333 m."""
    pilot = PilotParams(h_H_nom=1.2, h_H_max=1.3)
    m = make("DCM", MappingParams(beta_z=0.25), pilot=pilot)
    assert command(m, pilot_body(h_H=1.0), robot_state()).h_des == pytest.approx(0.4 - 0.05 / 3, abs=1e-12)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(
    ("phi_1", "phi_2", "want_1", "want_2"),
    [
        (2.0, -0.8, 2.0, -0.8),  # inside both ranges: 1:1
        (math.pi / 2, 0.0, math.pi / 2, 0.0),
        (3.5, 0.5, 3.3, 0.3),  # beyond the robot's upper limits
        (-0.9, -3.0, -0.5, -2.6),  # beyond its lower limits
    ],
)
def test_arms_one_to_one_within_the_joint_ranges(name, phi_1, phi_2, want_1, want_2):
    """The pilot's shoulder and elbow become the robot's, clamped to [-0.5, 3.3] and [-2.6, 0.3]."""
    cmd = command(make(name), pilot_body(phi_1=phi_1, phi_2=phi_2), robot_state())
    assert (cmd.phi_1, cmd.phi_2) == (want_1, want_2)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("compensate", [False, True])
def test_grip_payload_mass_and_compensation_pass_through(name, compensate):
    """The grip, the known payload mass and the compensation request reach the command unchanged."""
    cmd = command(make(name), pilot_body(grip=0.7), robot_state(), compensate=compensate, payload_mass=2.5)
    assert cmd.grip == 0.7
    assert cmd.payload_mass == 2.5
    assert cmd.compensate is compensate
