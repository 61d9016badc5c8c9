"""BarbellLift (tasks/barbell.py, docs/model.md §8): the seeded draw puts the barbell on its stand at
0.8 m within 2 cm and the robot 0.40-0.60 m short of it; success is the barbell's CoM at 0.50 m or
higher, grasped, with the robot slower than 0.1 m/s."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

import teleop_env  # noqa: F401  (registers the environments)
from teleop_env.params import SceneParams

S = SceneParams()
REST_Z = S.low_surface_height + S.plate_radius  # 0.22 m: the plates stand on the 0.15 m stand


@pytest.fixture(scope="module")
def env():
    e = gym.make("teleop/BarbellLift-DCM-v0").unwrapped
    yield e
    e.close()


def draw(env, seed):
    env.reset(seed=seed)
    return tuple(env.task.bar_start), env.sim.controller.state.x_R


def test_reset_is_seeded(env):
    """The same seed draws the same episode; another seed another."""
    assert draw(env, 3) == draw(env, 3)
    assert draw(env, 3) != draw(env, 4)


@pytest.mark.parametrize("seed", range(5))
def test_draws_lie_in_the_documented_ranges(env, seed):
    """The bar within 2 cm of 0.8 m (1 cm sideways) resting on its stand, and put there; the robot
    0.40-0.60 m short of the stand's centre, upright at 0.40 m, arms at rest, hands open."""
    start, x0 = draw(env, seed)
    assert abs(start[0] - 0.8) <= 0.02 and abs(start[1]) <= 0.01
    assert start[2] == pytest.approx(REST_Z)
    assert env.task.object_position() == pytest.approx(start, abs=1e-9)
    assert 0.40 <= 0.8 - x0 <= 0.60
    assert env.sim.controller.state.h_R == pytest.approx(0.40, abs=1e-9)
    assert (env.sim.command.phi_1, env.sim.command.phi_2) == (math.pi, -0.7)
    assert env.sim.command.grip == 0.0 and env.sim.controller.alpha == 0.0


def test_the_tracked_position_is_the_barbells_com(env):
    """The task tracks the body's frame, which is its centre of mass (the docs' success is on the CoM)."""
    env.reset(seed=0)
    d, b = env.sim.data, env.task.obj_id
    assert d.xpos[b] == pytest.approx(d.xipos[b], abs=1e-9)


def test_any_option_raises_naming_it(env):
    """The task takes no options: any raises ValueError naming it."""
    with pytest.raises(ValueError, match="up"):
        env.reset(seed=0, options={"up": True})


def test_target_vector_and_distance(env):
    """target_vector = (0, 0.50 - z_CoM): 0.28 m to go at the start; distance is what is left of it
    and 0 once the bar is at or above chest height."""
    env.reset(seed=2)
    t = env.task
    assert t.target_vector() == pytest.approx((0.0, 0.50 - REST_Z), abs=1e-12)
    assert t.distance() == pytest.approx(0.28, abs=1e-12)
    t.place_object((0.8, 0.0, 0.45))
    assert t.distance() == pytest.approx(0.05, abs=1e-12)
    t.place_object((0.8, 0.0, 0.55))
    assert t.target_vector()[1] == pytest.approx(-0.05, abs=1e-12)
    assert t.distance() == 0.0


def test_satisfied_when_lifted_grasped_and_still(env):
    """False on the stand even if grasped; true with the bar held at 0.51 m, grasped, robot at rest;
    false if not grasped, 1 cm short, or the robot rolling at 0.15 m/s."""
    env.reset(seed=2)
    t, state = env.task, env.sim.controller.state
    assert not t.satisfied(True)
    t.place_object((0.8, 0.0, 0.51))
    assert t.satisfied(True) and not t.satisfied(False)
    state.x_R_dot = 0.15
    assert not t.satisfied(True)
    state.x_R_dot = 0.0
    t.place_object((0.8, 0.0, 0.49))
    assert not t.satisfied(True)
