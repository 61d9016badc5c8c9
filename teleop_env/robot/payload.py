"""Payload equilibrium pitch theta* and its rate theta*_dot (Eqs. 7-10).

The paper balances the moments of the robot (a point mass at h_R) and of the object (a point mass
at the end effector, x_ee of Eq. 8) about the wheel axle. We use the same static balance with every
part of our body as a point mass, the arms' own links included, so that theta* puts the combined
CoM exactly over the axle (with massless arms it is the paper's Eq. 9):

    sum_i m_i g (x_i cos(theta*) + z_i sin(theta*)) = 0  =>  theta* = atan2(f_1, f_2),
    f_1 = -sum_i m_i x_i,   f_2 = sum_i m_i z_i,
    theta*_dot = (f_2 f_1' - f_1 f_2') / (f_1^2 + f_2^2)                 (Eq. 10)

with (x_i, z_i) in the body frame and f' through the arm joint rates, the height rate and the rate
of the compensated mass (the compensation ramps in; it never steps).
"""

from __future__ import annotations

import math

from teleop_env.records import jit
from teleop_env.robot.body import BodyConstants, leg_of_height


class PayloadSetpoint(BodyConstants):
    """theta*(phi_1, phi_2, m_obj, h_R) for a robot holding an object with both hands."""

    def __call__(self, *args: float, **kwargs: float) -> tuple[float, float]:
        """(theta*, theta*_dot) in rad and rad/s with the object: the first half of :meth:`both`."""
        return self.both(*args, **kwargs)[0]

    def both(
        self,
        h_R: float,
        phi_1: float,
        phi_2: float,
        m_obj: float,
        phi_1_dot: float = 0.0,
        phi_2_dot: float = 0.0,
        m_obj_dot: float = 0.0,
        h_R_dot: float = 0.0,
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(theta*, theta*_dot) with the object and without it (the robot's own body only)."""
        if not m_obj >= 0.0:  # also catches NaN
            raise ValueError(f"m_obj must be a non-negative mass in kg, got {m_obj!r}")
        a = payload_angles(self.array[0], h_R, phi_1, phi_2, m_obj, phi_1_dot, phi_2_dot, m_obj_dot, h_R_dot)
        return (a[0], a[1]), (a[2], a[3])


@jit
def payload_angles(
    r,
    h_R: float,
    phi_1: float,
    phi_2: float,
    m_obj: float,
    phi_1_dot: float,
    phi_2_dot: float,
    m_obj_dot: float,
    h_R_dot: float,
) -> tuple[float, float, float, float]:
    """(theta*, theta*_dot) with the object, then without it, on a :class:`BodyConstants` record."""
    mt, mu, mf = r.m_torso, r.m_upper2, r.m_fore2
    q = leg_of_height(r, h_R)
    q_dot = h_R_dot / r.dh_dq
    zs = q + r.shoulder_offset
    s1, c1 = math.sin(phi_1), math.cos(phi_1)
    s12, c12 = math.sin(phi_1 + phi_2), math.cos(phi_1 + phi_2)
    w12 = phi_1_dot + phi_2_dot
    L1, L2 = r.L_1, r.L_2
    h1, h2 = L1 / 2, L2 / 2
    # Sums of m x, m z and their rates over the torso and both arms' links (point masses).
    f1 = -(mu * h1 * s1 + mf * (L1 * s1 + h2 * s12))
    f2 = mt * q + mu * (zs + h1 * c1) + mf * (zs + L1 * c1 + h2 * c12)
    f1d = -(mu * h1 * c1 * phi_1_dot + mf * (L1 * c1 * phi_1_dot + h2 * c12 * w12))
    f2d = (mt + mu + mf) * q_dot - mu * h1 * s1 * phi_1_dot - mf * (L1 * s1 * phi_1_dot + h2 * s12 * w12)
    own, own_dot = _angle(f1, f2, f1d, f2d)
    x_ee, z_ee = hands_in_body(r, h_R, phi_1, phi_2)
    xd_ee = L1 * c1 * phi_1_dot + L2 * c12 * w12
    zd_ee = q_dot - L1 * s1 * phi_1_dot - L2 * s12 * w12
    f1 -= m_obj * x_ee
    f2 += m_obj * z_ee
    f1d -= m_obj_dot * x_ee + m_obj * xd_ee
    f2d += m_obj_dot * z_ee + m_obj * zd_ee
    theta, theta_dot = _angle(f1, f2, f1d, f2d)
    return theta, theta_dot, own, own_dot


@jit
def hands_in_body(r, h_R: float, phi_1: float, phi_2: float) -> tuple[float, float]:
    """(x_ee, z_ee): the hands from the wheel axle in the body frame (Eq. 8 at theta = 0), m, on a
    :class:`BodyConstants` record; pitched by theta they are x_ee cos(theta) + z_ee sin(theta)
    ahead of the axle."""
    zs = leg_of_height(r, h_R) + r.shoulder_offset
    return (
        r.L_1 * math.sin(phi_1) + r.L_2 * math.sin(phi_1 + phi_2),
        zs + r.L_1 * math.cos(phi_1) + r.L_2 * math.cos(phi_1 + phi_2),
    )


@jit
def _angle(f1: float, f2: float, f1d: float, f2d: float) -> tuple[float, float]:
    """theta* = atan2(f_1, f_2) (Eq. 9) and its rate (Eq. 10)."""
    return math.atan2(f1, f2), (f2 * f1d - f1 * f2d) / (f1 * f1 + f2 * f2)
