"""Mass distribution of the robot's body, shared by the MJCF generator and the controllers.

The body (everything but the wheels) is a rigid set of parts above the wheel axle, pitching with
theta_R: the base (legs, lumped at the axle), the torso, which slides along the body axis on the
prismatic leg joint, and two arms of two links each. The leg joint's value ``q_leg`` is the height of
the torso's CoM above the axle. ``h_R`` is the height of the body's CoM with the arms in their
reference pose (hanging straight down, phi_1 = pi, phi_2 = 0, so the CoM lies on the body axis);
it is an affine function of ``q_leg`` and is the height the gains are scheduled on (Eq. 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from teleop_env.params import RobotParams
from teleop_env.records import Record, jit

ARM_REFERENCE = (math.pi, 0.0)  # phi_1, phi_2 of the reference pose: arms hanging down
ARM_REST = (math.pi, -0.7)  # the default pose: upper arms down, forearms forward, hands clear of the floor


@dataclass(frozen=True)
class BodyModel:
    """Geometry and inertia of the body as a function of the leg joint and the arm angles."""

    p: RobotParams

    # --- leg joint <-> CoM height (cached: the controller calls these at 1 kHz) ------------------
    @cached_property
    def _arm_ref_moment(self) -> float:
        """Sum of m z of both arms in the reference pose, relative to the shoulder, kg m."""
        p = self.p
        return -2 * (p.m_upper_arm * p.L_1 / 2 + p.m_forearm * (p.L_1 + p.L_2 / 2))

    @cached_property
    def shoulder_offset(self) -> float:
        """Height of the shoulders above the torso's CoM (d_s), m.

        Chosen so that the shoulder is ``L_b_nom`` above the axle when ``h_R = h_R_nom``.
        """
        p = self.p
        q_nom = (p.m_body * p.h_R_nom - 2 * p.m_arm * p.L_b_nom - self._arm_ref_moment) / p.m_torso
        return p.L_b_nom - q_nom

    @cached_property
    def dh_dq(self) -> float:
        """d h_R / d q_leg: the fraction of the body that rides on the leg."""
        return (self.p.m_torso + 2 * self.p.m_arm) / self.p.m_body

    @cached_property
    def _h_at_q0(self) -> float:
        p = self.p
        return (2 * p.m_arm * self.shoulder_offset + self._arm_ref_moment) / p.m_body

    def h_of_q(self, q_leg: float) -> float:
        """CoM height h_R (m) for the leg joint value q_leg (torso CoM above the axle, m)."""
        return self._h_at_q0 + self.dh_dq * q_leg

    def q_of_h(self, h_R: float) -> float:
        """Inverse of :meth:`h_of_q`."""
        return (h_R - self._h_at_q0) / self.dh_dq

    def L_b(self, h_R: float) -> float:
        """Axle to shoulder (the paper's L_b), m."""
        return self.q_of_h(h_R) + self.shoulder_offset

    # --- point masses in the body frame (x forward, z along the body axis) ----------------------
    def arm_points(
        self, h_R: float, phi_1: float, phi_2: float
    ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """(x, z) of one upper arm's CoM, one forearm's CoM and the end effector, in the body frame."""
        p = self.p
        zs = self.L_b(h_R)
        s1, c1 = math.sin(phi_1), math.cos(phi_1)
        s12, c12 = math.sin(phi_1 + phi_2), math.cos(phi_1 + phi_2)
        upper = (p.L_1 / 2 * s1, zs + p.L_1 / 2 * c1)
        fore = (p.L_1 * s1 + p.L_2 / 2 * s12, zs + p.L_1 * c1 + p.L_2 / 2 * c12)
        ee = (p.L_1 * s1 + p.L_2 * s12, zs + p.L_1 * c1 + p.L_2 * c12)
        return upper, fore, ee

    # --- inertia about the body CoM in the reference pose ----------------------------------------
    def link_inertia(self, mass: float, length: float) -> float:
        """Pitch inertia of an arm link about its own CoM (a slender rod), kg m^2."""
        return mass * length**2 / 12

    def torso_pitch_inertia(self) -> float:
        """The torso's own pitch inertia about its CoM, chosen so that the body has ``I_b``
        about its CoM at the nominal height (docs/model.md §1), kg m^2."""
        p = self.p
        others = self.pitch_inertia(p.h_R_nom, torso_own=0.0)
        own = p.I_b - others
        if own <= 0:
            raise ValueError(
                f"RobotParams.I_b = {p.I_b} is smaller than the arms and base alone give ({others:.4f})"
            )
        return own

    def pitch_inertia(self, h_R: float, torso_own: float | None = None) -> float:
        """Pitch inertia I_b(h) of the body about its CoM, arms in the reference pose, kg m^2."""
        p = self.p
        if torso_own is None:
            torso_own = self.torso_pitch_inertia()
        q = self.q_of_h(h_R)
        upper, fore, _ = self.arm_points(h_R, *ARM_REFERENCE)
        parts = [
            (p.m_base, 0.0, 0.0),
            (p.m_torso, 0.0, q),
            (2 * p.m_upper_arm, *upper),
            (2 * p.m_forearm, *fore),
        ]
        inertia = torso_own + 2 * (
            self.link_inertia(p.m_upper_arm, p.L_1) + self.link_inertia(p.m_forearm, p.L_2)
        )
        for m, x, z in parts:
            inertia += m * (x**2 + (z - h_R) ** 2)
        return inertia


class BodyConstants(Record):
    """The body's constants that the compiled controller and payload setpoint need."""

    h_at_q0: float  # m, h_R at q_leg = 0
    dh_dq: float  # -, d h_R / d q_leg
    shoulder_offset: float  # m, shoulders above the torso's CoM
    L_1: float  # m, upper arm
    L_2: float  # m, forearm
    m_torso: float  # kg
    m_upper2: float  # kg, both upper arms
    m_fore2: float  # kg, both forearms

    def __init__(self, robot: RobotParams, **values: float) -> None:
        b = BodyModel(robot)
        super().__init__(
            h_at_q0=b._h_at_q0,
            dh_dq=b.dh_dq,
            shoulder_offset=b.shoulder_offset,
            L_1=robot.L_1,
            L_2=robot.L_2,
            m_torso=robot.m_torso,
            m_upper2=2 * robot.m_upper_arm,
            m_fore2=2 * robot.m_forearm,
            **values,
        )
        self.p, self.body = robot, b


@jit
def leg_of_height(body, h_R: float) -> float:
    """:meth:`BodyModel.q_of_h` on a :class:`BodyConstants` record element."""
    return (h_R - body.h_at_q0) / body.dh_dq


@jit
def height_of_leg(body, q_leg: float) -> float:
    """:meth:`BodyModel.h_of_q` on a :class:`BodyConstants` record element."""
    return body.h_at_q0 + body.dh_dq * q_leg
