"""Carry (tasks/carry.py, docs/model.md §8): start holding the box at 0.30 m; the seeded draw puts
the target 1-2 m ahead at 0.36-0.42 m; success is the robot within 10 cm, 2 cm and 0.1 m/s of it,
holding the box."""

from __future__ import annotations

import gymnasium as gym
import pytest

import teleop_env  # noqa: F401  (registers the environments)
from teleop_env.tasks.carry import HOLD_POSE


@pytest.fixture(scope="module")
def env():
    e = gym.make("teleop/Carry-DCM-v0").unwrapped
    yield e
    e.close()


def draw(env, seed, options=None) -> tuple[float, ...]:
    """(start x, start height, target x, target height, shoulder, elbow) after a reset."""
    env.reset(seed=seed, options=options)
    s, t = env.sim.controller.state, env.task
    return s.x_R, s.h_R, t.x_target, t.h_target, env.sim.command.phi_1, env.sim.command.phi_2


def test_reset_is_seeded(env):
    """The same seed draws the same episode; another seed another."""
    assert draw(env, 3) == draw(env, 3)
    assert draw(env, 3) != draw(env, 4)


@pytest.mark.parametrize("seed", range(6))
def test_draws_lie_in_the_documented_ranges(env, seed):
    """Start within 10 cm of 0 at 0.30 m, holding the box with compensation on; target 1-2 m ahead of
    the start at 0.36-0.42 m; arms within 0.05 rad of the holding pose."""
    x0, h0, x_target, h_target, phi_1, phi_2 = draw(env, seed)
    assert -0.1 <= x0 <= 0.1
    assert h0 == pytest.approx(0.30, abs=1e-9)
    assert 1.0 <= x_target - x0 <= 2.0
    assert 0.36 <= h_target <= 0.42
    assert abs(phi_1 - HOLD_POSE[0]) <= 0.05 and abs(phi_2 - HOLD_POSE[1]) <= 0.05
    assert env.sim.box_held() and env.sim.controller.alpha == 1.0 and env.trigger.on


def test_options_pin_the_draw(env):
    """arm_pose, start_height, hold_in_place (the target is the start) and hold_for."""
    x0, h0, _, _, phi_1, phi_2 = draw(env, 1, {"arm_pose": (1.8, -0.6), "start_height": 0.34})
    assert (phi_1, phi_2) == (1.8, -0.6)
    assert h0 == pytest.approx(0.34, abs=1e-9)
    x0, h0, x_target, h_target, _, _ = draw(env, 1, {"hold_in_place": True, "hold_for": 2.5})
    assert x_target == pytest.approx(x0, abs=1e-9) and h_target == pytest.approx(h0, abs=1e-9)
    assert env.task.success_hold == 2.5
    draw(env, 1)
    assert env.task.success_hold == 1.0  # the class default again


def test_unknown_options_raise_naming_them(env):
    """An option the task does not take raises ValueError naming it."""
    with pytest.raises(ValueError, match="bogus"):
        env.reset(seed=0, options={"bogus": 1, "arm_pose": (2.0, -0.8)})


@pytest.mark.parametrize(
    "options",
    [{"arm_pose": (float("nan"), -0.8)}, {"arm_pose": None}, {"arm_pose": (2.0,)}, {"arm_pose": (9.0, -0.8)},
     {"start_height": None}, {"start_height": 1.0}, {"hold_for": -1.0}, {"hold_for": "1"}],
)  # fmt: skip
def test_bad_option_values_raise_naming_them(env, options):
    """A value that would give NaN observations or an impossible start raises, naming the option."""
    with pytest.raises(ValueError, match=f"reset option {next(iter(options))} must be"):
        env.reset(seed=0, options=options)


def test_target_vector_and_distance(env):
    """target_vector = (x_target - x_R, h_target - h_R) of the robot (its axle and CoM height), and
    distance = |dx| + 5 |dh| + 1 s x |x_R'|."""
    env.reset(seed=5)
    t, s = env.task, env.sim.controller.state
    dx, dh = t.x_target - env.sim.axle_position()[0], t.h_target - 0.30
    assert t.target_vector() == pytest.approx((dx, dh), abs=1e-6)
    assert t.distance() == pytest.approx(abs(dx) + 5 * abs(dh), abs=1e-6)
    s.x_R_dot = -0.3
    assert t.distance() == pytest.approx(abs(dx) + 5 * abs(dh) + 0.3, abs=1e-6)
    assert t.placement_error() == pytest.approx(abs(dx), abs=1e-6)


def test_satisfied_at_the_target_not_at_the_start(env):
    """False at the start; true with the robot posed at the target holding the box at rest; false
    without the grasp, 15 cm off, 3 cm low or rolling at 0.2 m/s."""
    env.reset(seed=2)
    t, sim = env.task, env.sim
    assert not t.satisfied(True)

    def pose(x, h):
        sim.reset(h_R=h, x=x, phi_1=HOLD_POSE[0], phi_2=HOLD_POSE[1], hold_box=True)
        sim.controller.compute(sim.data.sensordata, sim.command)  # the state estimate

    pose(t.x_target, t.h_target)
    assert t.distance() == pytest.approx(0.0, abs=1e-6)
    assert t.satisfied(True) and not t.satisfied(False)
    sim.controller.state.x_R_dot = 0.2
    assert not t.satisfied(True)
    pose(t.x_target + 0.15, t.h_target)
    assert not t.satisfied(True)
    pose(t.x_target, t.h_target - 0.03)
    assert not t.satisfied(True)
