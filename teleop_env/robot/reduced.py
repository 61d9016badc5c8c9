"""Wheeled-inverted-pendulum linearisation of SATYRR's pitch dynamics (Eq. 1, docs/model.md §3).

State q_R = [x_R, theta_R, x_R_dot, theta_R_dot]; input u, the total wheel force tau / r_w (N).
The body (mass M, CoM at h above the axle, pitch inertia I_b(h) about its CoM) sits on two wheels
of mass m_w and spin inertia I_w. Lagrange's equations about the upright give

    [a b; b c] [x''; theta''] = [u; M g h theta - r_w u]
    a = M + 2 m_w + I_w / r_w^2,  b = M h,  c = I_b + M h^2,

since the motor torque r_w u acts on the wheels and, reversed, on the body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleop_env.params import G, RobotParams
from teleop_env.robot.body import BodyModel


@dataclass(frozen=True)
class PendulumCoefficients:
    """Entries a, b, c of the pendulum's mass matrix at one height, and what follows from them."""

    a: float
    b: float
    c: float
    M: float
    h: float
    r_w: float

    @property
    def D(self) -> float:
        return self.a * self.c - self.b**2

    def A(self) -> np.ndarray:
        """State matrix A(h), 4x4."""
        D, M, h = self.D, self.M, self.h
        return np.array(
            [
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, -self.b * M * G * h / D, 0.0, 0.0],
                [0.0, self.a * M * G * h / D, 0.0, 0.0],
            ]
        )

    def B(self) -> np.ndarray:
        """Input matrix B(h), 4x1, for the total wheel force u in N."""
        D = self.D
        return np.array(
            [[0.0], [0.0], [(self.c + self.b * self.r_w) / D], [-(self.b + self.a * self.r_w) / D]]
        )

    def leg_force_cancellation(self) -> float:
        """Gain k with u_fl = k F_L sin(theta_R): the least-squares cancellation -B^+ d_w (Eq. 5).

        A leg force F_L that accelerates the torso along the tilted body axis pushes the base back
        by F_L sin(theta_R): d_w = [-F_L sin(theta_R), 0] as generalized forces, or
        M^-1 d_w as accelerations, which the wheel force u cancels best with u = -B^+ M^-1 d_w.
        """
        a, b, c, r = self.a, self.b, self.c, self.r_w
        bx, bt = c + b * r, -(b + a * r)
        return (c * bx - b * bt) / (bx**2 + bt**2)


def pendulum(p: RobotParams, h_R: float) -> PendulumCoefficients:
    """The pendulum's coefficients at CoM height ``h_R`` (m), arms in the reference pose."""
    body = BodyModel(p)
    M = p.m_body
    I_b = body.pitch_inertia(h_R)
    a = M + 2 * p.m_w + p.I_w / p.r_w**2
    return PendulumCoefficients(a=a, b=M * h_R, c=I_b + M * h_R**2, M=M, h=h_R, r_w=p.r_w)


def linearisation(p: RobotParams, h_R: float) -> tuple[np.ndarray, np.ndarray]:
    """A(h_R), B(h_R) of Eq. 1."""
    pc = pendulum(p, h_R)
    return pc.A(), pc.B()
