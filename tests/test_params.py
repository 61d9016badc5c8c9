"""Parameters validate themselves, and the MJCF is built from exactly these values."""

from __future__ import annotations

import math

import mujoco
import pytest

from teleop_env.assets.mjcf import DEFAULT_SCENE, scene_xml
from teleop_env.params import ControlParams, HMIParams, RobotParams, SceneParams


@pytest.mark.parametrize(
    ("cls", "name", "value"),
    [
        (RobotParams, "m_R", -1.0),
        (RobotParams, "r_w", float("nan")),
        (RobotParams, "h_R_nom", 0.9),  # outside [h_R_min, h_R_max]
        (RobotParams, "tau_wheel", float("inf")),
        (ControlParams, "lqr_R", 0.0),
        (ControlParams, "mass_error", 0.8),
        (SceneParams, "box_mass", -2.5),
        (SceneParams, "timestep", float("nan")),
        (HMIParams, "F_max", 1e308),  # its square overflowed in the effort reward
        (HMIParams, "K_fb", None),
        (ControlParams, "leg_kp", None),
        (ControlParams, "mass_error", "0.1"),
    ],
)
def test_bad_parameter_raises_naming_it(cls, name, value):
    with pytest.raises(ValueError, match=name):
        cls(**{name: value})


def test_unknown_parameter_is_rejected():
    with pytest.raises(TypeError, match="wheel_radius"):
        RobotParams().replace(wheel_radius=0.1)


def test_every_field_is_documented():
    for cls in (RobotParams, ControlParams, SceneParams):
        for name, _, unit, source in cls.describe():
            assert unit and source, f"{cls.__name__}.{name} lacks a unit or a source"


def test_committed_scene_matches_generator():
    assert DEFAULT_SCENE.read_text() == scene_xml(), "run python -m teleop_env.assets.mjcf"


def test_mjcf_agrees_with_parameters():
    p, s = RobotParams(), SceneParams()
    m = mujoco.MjModel.from_xml_path(str(DEFAULT_SCENE))
    base = m.body("base").id
    assert m.body_subtreemass[base] == pytest.approx(p.m_R, abs=1e-9)
    assert m.opt.timestep == s.timestep
    for side, sign in (("left", 1), ("right", -1)):
        wheel = m.geom(f"wheel_{side}")
        assert wheel.size[0] == pytest.approx(p.r_w)
        assert m.body(f"wheel_{side}").pos[1] == pytest.approx(sign * p.b_w / 2)
        assert m.body(f"wheel_{side}").mass[0] == pytest.approx(p.m_w)
        assert m.body(f"upper_arm_{side}").pos[1] == pytest.approx(sign * p.shoulder_half_width)
        assert m.body(f"forearm_{side}").pos[2] == pytest.approx(p.L_1)
        assert m.site(f"hand_{side}").pos[2] == pytest.approx(p.L_2)
        assert m.actuator(f"elbow_{side}").ctrlrange[1] == pytest.approx(p.tau_elbow)
        assert m.actuator(f"shoulder_pitch_{side}").ctrlrange[1] == pytest.approx(p.tau_shoulder)
        assert m.actuator(f"wheel_{side}").ctrlrange[1] == pytest.approx(p.tau_wheel)
        assert tuple(m.joint(f"shoulder_pitch_{side}").range) == pytest.approx(p.phi_1_range)
        assert tuple(m.joint(f"elbow_{side}").range) == pytest.approx(p.phi_2_range)
    assert m.actuator("leg").ctrlrange[1] == pytest.approx(p.leg_force_limit)
    assert m.body("box").mass[0] == pytest.approx(s.box_mass)
    assert m.body("barbell").mass[0] == pytest.approx(s.barbell_mass)
    # The legs move the CoM over the documented range (0.28..0.43 m above the axle).
    from teleop_env.robot.body import BodyModel

    body = BodyModel(p)
    lo, hi = m.joint("leg").range
    assert body.h_of_q(lo) == pytest.approx(p.h_R_min)
    assert body.h_of_q(hi) == pytest.approx(p.h_R_max)
    assert body.L_b(p.h_R_nom) == pytest.approx(p.L_b_nom)


def test_surfaces_are_where_documented():
    s = SceneParams()
    m = mujoco.MjModel.from_xml_string(scene_xml())
    for name, h in (("low", s.low_surface_height), ("high", s.high_surface_height)):
        g = m.geom(f"{name}_surface")
        assert g.pos[2] + g.size[2] == pytest.approx(h)
    assert math.isclose(m.geom("box").size[0] * 2, s.box_size)


def test_hands_reach_both_surfaces():
    """At its lowest height the robot's hands reach the centre of a box on the low surface, and at
    its highest a box on the high surface, about 0.3 m in front of the axle, within the arm ranges."""
    import numpy as np

    from teleop_env.robot.body import BodyModel

    p, s = RobotParams(), SceneParams()
    body = BodyModel(p)
    phi_1 = np.linspace(*p.phi_1_range, 200)
    phi_2 = np.linspace(*p.phi_2_range, 200)
    P1, P2 = np.meshgrid(phi_1, phi_2)
    for h_R, surface in ((p.h_R_min, s.low_surface_height), (p.h_R_max, s.high_surface_height)):
        zs = p.r_w + body.L_b(h_R)
        x = p.L_1 * np.sin(P1) + p.L_2 * np.sin(P1 + P2)
        z = zs + p.L_1 * np.cos(P1) + p.L_2 * np.cos(P1 + P2)
        reach = np.hypot(x - 0.3, z - (surface + s.box_size / 2))
        assert reach.min() < 0.01, f"cannot reach the surface at {surface} m from h_R = {h_R} m"
