"""Gain-scheduled LQR of Eq. 6: gains designed on a grid of heights, interpolated linearly in h_R."""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg

from teleop_env.params import ControlParams, RobotParams
from teleop_env.records import jit
from teleop_env.robot.reduced import pendulum


def lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Continuous-time LQR gain K (u = -K q) from the algebraic Riccati equation."""
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


class GainSchedule:
    """K_LQR(h_R) and the leg-force cancellation gain, both linear in h_R between grid heights.

    Heights outside the grid use its end gains (the grid covers the robot's range with margin).
    ``heights``, ``K`` and ``k_fl`` are tuples: environments with the same parameters share them.
    ``table`` holds them as rows [h, k_x, k_theta, k_x_dot, k_theta_dot, k_fl] for the kernels.
    """

    def __init__(self, robot: RobotParams, control: ControlParams) -> None:
        self.heights, self.K, self.k_fl = _design(robot, control)
        self.table = np.array([(h, *K, k) for h, K, k in zip(self.heights, self.K, self.k_fl, strict=True)])

    def gains(self, h_R: float) -> tuple[list[float], float]:
        """(K as [k_x, k_theta, k_x_dot, k_theta_dot], leg-force cancellation gain) at h_R."""
        *K, k_fl = interpolate(self.table, h_R)
        return K, k_fl


@jit
def interpolate(table, h_R: float) -> tuple[float, float, float, float, float]:
    """(k_x, k_theta, k_x_dot, k_theta_dot, k_fl) at h_R from a :attr:`GainSchedule.table`."""
    hs = table[:, 0]
    n = hs.size
    if not h_R > hs[0]:  # also NaN: the end gains, never a read outside the table
        i, w = 0, 0.0
    elif h_R >= hs[n - 1]:
        i, w = n - 2, 1.0
    else:
        i = np.searchsorted(hs, h_R, side="right") - 1
        w = (h_R - hs[i]) / (hs[i + 1] - hs[i])
    a, b = table[i], table[i + 1]
    return (
        a[1] + w * (b[1] - a[1]),
        a[2] + w * (b[2] - a[2]),
        a[3] + w * (b[3] - a[3]),
        a[4] + w * (b[4] - a[4]),
        a[5] + w * (b[5] - a[5]),
    )


@functools.cache  # the parameters are frozen dataclasses: every environment with them shares one design
def _design(robot: RobotParams, control: ControlParams) -> tuple[tuple, tuple, tuple]:
    heights = tuple(float(h) for h in control.gain_grid)
    Q = np.diag(control.lqr_Q)
    R = np.array([[control.lqr_R]])
    K, k_fl = [], []
    for h in heights:
        pc = pendulum(robot, h)
        K.append(tuple(float(k) for k in lqr(pc.A(), pc.B(), Q, R)[0]))
        k_fl.append(pc.leg_force_cancellation())
    return heights, tuple(K), tuple(k_fl)
