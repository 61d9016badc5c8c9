"""The reduced model (Eq. 1) against MuJoCo's own linearisation, and the scheduled gains (Eq. 6)."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from teleop_env.params import ControlParams, RobotParams
from teleop_env.robot.body import ARM_REFERENCE
from teleop_env.robot.gains import GainSchedule
from teleop_env.robot.reduced import linearisation


def test_closed_loop_is_stable_on_the_grid_and_between():
    p, c = RobotParams(), ControlParams()
    schedule = GainSchedule(p, c)
    grid = schedule.heights
    heights = [*grid, *(0.5 * (a + b) for a, b in itertools.pairwise(grid))]
    for h in heights:
        A, B = linearisation(p, h)
        K = np.array([schedule.gains(h)[0]])
        eig = np.linalg.eigvals(A - B @ K)
        assert np.all(eig.real < 0), f"unstable at h = {h}: {eig}"


def test_gains_interpolate_linearly():
    schedule = GainSchedule(RobotParams(), ControlParams())
    h0, h1 = schedule.heights[2:4]
    mid = schedule.gains(0.5 * (h0 + h1))[0]
    expect = 0.5 * (np.array(schedule.K[2]) + np.array(schedule.K[3]))
    assert np.allclose(mid, expect)


def _mujoco_pitch_dynamics(sim, h_R: float) -> tuple[np.ndarray, np.ndarray]:
    """d(x'', theta'')/d(theta) and d(x'', theta'')/d(u) from mjd_transitionFD at a balanced state.

    The reduced coordinates map to MuJoCo's as x -> root x and wheel angles x / r_w, theta ->
    root pitch and wheel angles -theta (the wheels keep their absolute angle when the body pitches).
    """
    sim.reset(h_R=h_R, phi_1=ARM_REFERENCE[0], phi_2=ARM_REFERENCE[1])
    sim.step(3000)  # settle the contacts under the controller
    m, d = sim.model, sim.data
    nv = m.nv
    A = np.zeros((2 * nv, 2 * nv))
    B = np.zeros((2 * nv, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, A, B, None, None)
    root = m.jnt_dofadr[m.joint("root").id]
    wheels = [m.jnt_dofadr[m.joint(f"wheel_{s}").id] for s in ("left", "right")]
    theta = np.zeros(2 * nv)
    theta[root + 4] = 1.0
    theta[wheels] = -1.0
    rows = [nv + root, nv + root + 4]
    dt = m.opt.timestep
    d_theta = (A @ theta - theta)[rows] / dt
    u = np.zeros(m.nu)
    u[:2] = sim.robot.r_w / 2  # one newton of total wheel force
    d_u = (B @ u)[rows] / dt
    return d_theta, d_u


@pytest.mark.parametrize("h_R", [0.34, 0.385, 0.43])
def test_reduced_model_matches_mujoco(sim, h_R):
    A, B = linearisation(sim.robot, h_R)
    d_theta, d_u = _mujoco_pitch_dynamics(sim, h_R)
    assert A[2:, 1] == pytest.approx(d_theta, rel=0.15)
    assert B[2:, 0] == pytest.approx(d_u, rel=0.15)
