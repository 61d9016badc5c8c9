"""The robot balances in MuJoCo at every height, changes height, and rejects pushes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import run

HEIGHTS = np.linspace(0.28, 0.43, 5)


@pytest.mark.parametrize("h_R", HEIGHTS)
def test_balances_for_10_s(sim, h_R):
    sim.reset(h_R=h_R)
    run(sim, 8.0)
    steady = run(sim, 2.0)
    assert steady["peak_pitch_deg"] < 1.0
    assert abs(sim.true_pitch() - sim.controller.theta_star) < math.radians(0.1)
    assert abs(sim.wheel_slip()) < 0.01
    assert abs(sim.axle_position()[0]) < 0.01
    assert sim.controller.state.h_R == pytest.approx(h_R, abs=0.005)


def test_height_change_lowest_to_highest_in_2_s(sim):
    p = sim.robot
    sim.reset(h_R=p.h_R_min)
    run(sim, 0.5)
    sim.command.h_des = p.h_R_max
    during = run(sim, 2.0)
    assert during["peak_pitch_deg"] < 5.0
    assert sim.controller.state.h_R == pytest.approx(p.h_R_max, abs=0.01)
    run(sim, 1.0)
    assert sim.controller.state.h_R == pytest.approx(p.h_R_max, abs=0.01)
    assert abs(sim.true_pitch() - sim.controller.theta_star) < math.radians(1.0)


@pytest.mark.parametrize("h_R", [0.40, 0.28])
def test_rejects_a_30_N_push(sim, h_R):
    sim.reset(h_R=h_R)
    run(sim, 0.5)
    sim.push(30.0)
    pushed = run(sim, 0.2)
    sim.push(0.0)
    after = run(sim, 5.0)
    assert max(pushed["peak_pitch_deg"], after["peak_pitch_deg"]) < 20.0
    assert after["peak_dx"] > 0.05  # the push did move it
    assert abs(sim.axle_position()[0]) < 0.02  # and it came back
    assert abs(sim.true_pitch() - sim.controller.theta_star) < math.radians(0.5)


def test_same_seed_same_trajectory(sim):
    def trajectory():
        sim.reset(h_R=0.3)
        sim.command.h_des = 0.42
        sim.push(20.0)
        out = []
        for _ in range(1500):
            sim.step()
            out.append(sim.data.qpos.copy())
        sim.push(0.0)
        return np.array(out)

    assert np.array_equal(trajectory(), trajectory())


def test_bad_height_raises(sim):
    with pytest.raises(ValueError, match="h_R"):
        sim.reset(h_R=0.9)
    with pytest.raises(ValueError, match="h_R"):
        sim.reset(h_R=float("nan"))


def test_an_unbalanced_lean_ends_in_a_fall_not_in_a_runaway(sim):
    """Held 10 deg behind balance with the position gains released, the robot accelerates
    backwards; the motors' torque-speed line caps its speed below the no-load speed, where it can
    no longer hold the lean and falls (without the cap it would roll on faster and faster)."""
    sim.reset(h_R=0.40)
    run(sim, 0.5)
    sim.command.position_gain = 0.0
    sim.command.theta_ref = math.radians(-10.0)
    v_top = 0.0
    for _ in range(round(6.0 / sim.model.opt.timestep)):
        sim.step()
        v_top = max(v_top, abs(sim.controller.state.x_R_dot))
        if abs(sim.true_pitch()) > math.radians(45.0):
            break
    assert abs(sim.true_pitch()) > math.radians(45.0)
    assert 1.0 < v_top < sim.robot.omega_wheel_max * sim.robot.r_w
