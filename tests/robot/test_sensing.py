"""What the robot senses of its contacts (robot/sensing.py, docs/model.md §4.3, §7): a grasp when both
pads squeeze the object with the grip closed, the torso or the object on the floor, and the weight
the hands carry, low-passed into the controller's ``carried``."""

from __future__ import annotations

import math

import pytest

from teleop_env.params import G
from teleop_env.robot.sensing import ContactSensing

BOX_MASS = 2.5  # kg, SceneParams.box_mass (P)


@pytest.fixture
def held(sim):
    """The box squeezed in the hands, settled for 0.3 s."""
    sim.reset(hold_box=True, phi_1=2.0, phi_2=-0.8)
    sim.step(300)
    return ContactSensing(sim, "box")


def test_a_squeezed_box_is_grasped_and_its_weight_carried(sim, held):
    """Both pads on the box with the grip closed: a grasp, nothing on the floor, and the upward
    force of the robot on the box is the box's weight, 2.5 kg x 9.81 = 24.5 N."""
    assert sim.model.body_mass[sim.box_id] == pytest.approx(BOX_MASS)
    assert held.events(grip=1.0) == (True, False, False)
    assert held.carried_load() == pytest.approx(BOX_MASS * G, rel=0.2)


def test_a_grasp_needs_the_grip_closed(held):
    """The same contacts with the grip command below 0.5 are not a grasp (docs/model.md §7)."""
    assert held.events(grip=0.0)[0] is False
    assert held.events(grip=0.49)[0] is False
    assert held.events(grip=0.5)[0] is True


def test_an_untouched_box_on_its_stand(sim):
    """Robot at rest, box on the low stand: no grasp, nothing on the floor, nothing carried."""
    sim.reset()
    sensing = ContactSensing(sim, "box")
    assert sensing.events(grip=1.0) == (False, False, False)
    assert sensing.carried_load() == 0.0


def test_a_released_box_falls_to_the_floor(sim, held):
    """Opening the grip drops the box: no grasp, the object on the floor, no weight carried."""
    sim.command.grip = 0.0
    sim.step(1500)
    grasped, torso_down, obj_down = held.events(grip=1.0)
    assert (grasped, torso_down, obj_down) == (False, False, True)
    assert abs(held.carried_load()) < 0.5


def test_a_robot_lying_on_its_face_has_its_torso_on_the_floor(sim):
    """Posed pitched 90 deg forward, the torso and head touch the floor."""
    sim.reset(theta=math.pi / 2)
    assert ContactSensing(sim, "box").events(grip=0.0)[1] is True


def test_carried_is_a_low_pass_of_the_measured_weight(sim, held):
    """update_carried(dt) moves ``carried`` (kg) towards carried_load / g by dt / load_tau: 0.1 per
    20 ms pilot step with load_tau 0.2 s; a step longer than load_tau jumps to it."""
    ctl, tau = sim.controller, sim.control.load_tau
    assert tau == 0.2
    load = held.carried_load() / G  # kg; the state does not move between the calls
    ctl.carried = 0.0
    held.update_carried(0.02)
    assert ctl.carried == pytest.approx(0.1 * load, rel=1e-12)
    held.update_carried(0.02)
    assert ctl.carried == pytest.approx(0.1 * load + 0.1 * (load - 0.1 * load), rel=1e-12)
    ctl.carried = 5.0
    held.update_carried(0.5)
    assert ctl.carried == pytest.approx(load, rel=1e-12)
    assert load == pytest.approx(BOX_MASS, rel=0.2)
