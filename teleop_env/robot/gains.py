"""Gain-scheduled LQR of Eq. 6: gains designed on a grid of heights, interpolated linearly in h_R."""

from __future__ import annotations

import bisect
import functools

import numpy as np
import scipy.linalg

from teleop_env.params import ControlParams, RobotParams
from teleop_env.robot.reduced import pendulum


def lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Continuous-time LQR gain K (u = -K q) from the algebraic Riccati equation."""
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


class GainSchedule:
    """K_LQR(h_R) and the leg-force cancellation gain, both linear in h_R between grid heights.

    Heights outside the grid use its end gains (the grid covers the robot's range with margin).
    Lookups return Python floats: they run at 1 kHz, where numpy's call overhead would dominate.
    ``heights``, ``K`` and ``k_fl`` are tuples: environments with the same parameters share them.
    """

    def __init__(self, robot: RobotParams, control: ControlParams) -> None:
        self.heights, self.K, self.k_fl = _design(robot, control)

    def _bracket(self, h_R: float) -> tuple[int, float]:
        hs = self.heights
        if h_R <= hs[0]:
            return 0, 0.0
        if h_R >= hs[-1]:
            return len(hs) - 2, 1.0
        i = bisect.bisect_right(hs, h_R) - 1
        return i, (h_R - hs[i]) / (hs[i + 1] - hs[i])

    def gains(self, h_R: float) -> tuple[list[float], float]:
        """(K as [k_x, k_theta, k_x_dot, k_theta_dot], leg-force cancellation gain) at h_R."""
        i, w = self._bracket(h_R)
        K0, K1 = self.K[i], self.K[i + 1]
        K = [k0 + w * (k1 - k0) for k0, k1 in zip(K0, K1, strict=True)]
        return K, self.k_fl[i] + w * (self.k_fl[i + 1] - self.k_fl[i])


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
