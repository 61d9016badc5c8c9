"""BoxLift (tasks/boxlift.py, docs/model.md §8): the seeded draw picks up or down, the box's pose on
its stand within a few cm and the robot's start; success is the box on the other stand within
4 cm and 1.5 cm, released, hands 0.3 m clear and the robot slower than 0.2 m/s."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import teleop_env  # noqa: F401  (registers the environments)
from teleop_env.params import SceneParams

S = SceneParams()
LOW = (0.8, S.low_surface_height + S.box_size / 2)  # the stands' x and the box centre on them
HIGH = (1.6, S.high_surface_height + S.box_size / 2)


@pytest.fixture(scope="module")
def env():
    e = gym.make("teleop/BoxLift-DCM-v0").unwrapped
    yield e
    e.close()


def draw(env, seed, options=None):
    env.reset(seed=seed, options=options)
    t = env.task
    return t.up, tuple(t.box_start), tuple(t.target), env.sim.controller.state.x_R


def test_reset_is_seeded(env):
    """The same seed draws the same episode; another seed another."""
    assert draw(env, 3) == draw(env, 3)
    assert draw(env, 3) != draw(env, 4)


def test_draws_lie_in_the_documented_ranges(env):
    """Over eight seeds both directions occur; the box starts on its source stand within 2 cm
    (1 cm sideways) and is put there; the target is the other stand; the robot starts 0.45-0.65 m
    short of the low stand, upright at 0.40 m, its hands open and compensation off."""
    ups = set()
    for seed in range(8):
        up, start, target, x0 = draw(env, seed)
        ups.add(up)
        src, dst = (LOW, HIGH) if up else (HIGH, LOW)
        assert abs(start[0] - src[0]) <= 0.02 and abs(start[1]) <= 0.01 and start[2] == pytest.approx(src[1])
        assert target == pytest.approx(dst)
        assert env.task.target_geom == ("high_surface" if up else "low_surface")
        assert env.task.object_position() == pytest.approx(start, abs=1e-9)
        assert 0.45 <= 0.8 - x0 <= 0.65
        assert env.sim.controller.state.h_R == pytest.approx(0.40, abs=1e-9)
        assert env.sim.command.grip == 0.0 and env.sim.controller.alpha == 0.0
    assert ups == {True, False}


@pytest.mark.parametrize("up", [True, False])
def test_option_up_pins_the_direction(env, up):
    """``up`` fixes the direction whatever the seed."""
    for seed in range(3):
        assert draw(env, seed, {"up": up})[0] is up


def test_unknown_options_raise_naming_them(env):
    """An option the task does not take raises ValueError naming it."""
    with pytest.raises(ValueError, match="height"):
        env.reset(seed=0, options={"up": True, "height": 0.3})
    with pytest.raises(ValueError, match="up must be True or False"):
        env.reset(seed=0, options={"up": "no"})  # a string would read as True


def test_target_vector_and_distance_at_the_start(env):
    """target_vector = target - box centre, (forward, up); before the box is placed, distance is its
    length plus the full back-off of 0.3 m."""
    env.reset(seed=1, options={"up": True})
    t, box = env.task, env.sim.data.xpos[env.task.obj_id]
    dx, dz = HIGH[0] - box[0], HIGH[1] - box[2]
    assert t.target_vector() == pytest.approx((dx, dz), abs=1e-12)
    assert t.distance() == pytest.approx(math.hypot(dx, dz) + 0.3, abs=1e-12)
    assert t.placement_error() == pytest.approx(math.hypot(dx, dz), abs=1e-12)


def test_satisfied_with_the_box_placed_and_the_robot_clear(env):
    """False at the start. The box put on the high stand's plate (1 mm into it, 3 cm off centre),
    the robot 1 m away at rest: satisfied when released, not while grasped, not with the box off by
    5 cm, hovering 1 cm above the plate, or the robot rolling at 0.3 m/s."""
    env.reset(seed=1, options={"up": True})
    t, sim = env.task, env.sim
    assert not t.satisfied(False)
    x, z = HIGH[0], HIGH[1] - 0.001
    t.place_object((x + 0.03, 0.0, z))
    assert t.hands_clear() > 0.3
    assert t.satisfied(False) and not t.satisfied(True)
    assert t.distance() == pytest.approx(math.hypot(0.03, 0.001), abs=1e-9)  # placed, hands clear
    t.place_object((x + 0.05, 0.0, z))
    assert not t.satisfied(False)
    t.place_object((x, 0.0, HIGH[1] + 0.01))
    assert not t.object_touches("high_surface") and not t.satisfied(False)
    t.place_object((x, 0.0, z))
    sim.controller.state.x_R_dot = 0.3
    assert not t.satisfied(False)


def test_placed_but_hands_near_is_not_done(env):
    """The robot's arms reaching out to the placed box (hands within 0.3 m): not satisfied, and the
    distance still counts the back-off left, 0.3 m - hands_clear."""
    env.reset(seed=1, options={"up": True})
    t, sim = env.task, env.sim
    sim.reset(x=HIGH[0] - 0.45, phi_1=math.pi / 2, phi_2=0.0)  # hands 0.41 m ahead, near the box
    sim.controller.compute(sim.data.sensordata, sim.command)
    t.place_object((HIGH[0], 0.0, HIGH[1] - 0.001))
    clear = float(np.linalg.norm(sim.hands_centre() - sim.data.xpos[t.obj_id]))
    assert clear < 0.3
    assert not t.satisfied(False)
    assert t.distance() == pytest.approx(0.001 + 0.3 - clear, abs=1e-9)
