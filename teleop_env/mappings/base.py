"""What every mapping shares: height retargeting (Eq. 4), direction-preserving arm retargeting,
grip, and the payload compensation switch."""

from __future__ import annotations

import math

from teleop_env.hmi.body import HMICommand, PilotBody
from teleop_env.params import G, MappingParams, PilotParams, RobotParams
from teleop_env.records import Record, jit
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController


class Mapping(Record):
    """Turns the pilot's state into the robot's reference and the robot's state into a force law.

    Subclasses declare their ``kind`` (and ``payload_in_setpoint``) and set two kernels on record
    elements: ``locomotion_kernel(mapping, body, state, cmd)``, the locomotion part of the
    reference, and ``feedback_kernel(mapping, body, state, controller)``, the haptic law. The
    compiled loop (``teleop_env.loop``) calls the same kernels by ``kind``.
    """

    name = "base"
    dcm_weight = 0.0  # how much the DCM law drives locomotion now, 0..1 (observed by the pilot)

    kind: int = -1  # which mapping: VELOCITY, DCM, MANUAL or HYBRID below
    payload_in_setpoint: bool = True  # the robot's setpoint theta* balances the payload too
    dt: float = 0.001  # s
    beta_z: float = 0.5  # Eq. 4
    h_R_nom: float = 0.4  # m
    h_R_min: float = 0.28  # m
    h_R_max: float = 0.43  # m
    h_H_nom: float = 1.0  # m
    phi_1_range: tuple = (0.0, 0.0)  # rad, the robot's shoulder pitch range
    phi_2_range: tuple = (0.0, 0.0)  # rad, the robot's elbow range
    L_1: float = 0.0  # m
    L_2: float = 0.0  # m
    k_v: float = 0.0  # (m/s)/rad
    v_max: float = 0.0  # m/s
    v_tau: float = 1.0  # s
    F_ff_star: float = 0.0  # -
    gamma_H: float = 0.0  # N/rad, m_H g
    gamma_R: float = 0.0  # N/rad, m_R g
    switch_time: float = 0.5  # s, duration of a bumpless transfer (Hybrid)
    # The state of the mappings that have one.
    v: float = 0.0  # m/s, the velocity mapping's filtered velocity reference
    x: float = 0.0  # m, its integral
    w: float = 0.0  # Hybrid: the DCM mapping's weight, 0 (Velocity) .. 1 (DCM)

    def __init__(self, robot: RobotParams, pilot: PilotParams, params: MappingParams, dt: float) -> None:
        super().__init__(
            dt=dt,
            beta_z=params.beta_z,
            h_R_nom=robot.h_R_nom,
            h_R_min=robot.h_R_min,
            h_R_max=robot.h_R_max,
            h_H_nom=pilot.h_H_nom,
            phi_1_range=robot.phi_1_range,
            phi_2_range=robot.phi_2_range,
            L_1=robot.L_1,
            L_2=robot.L_2,
            k_v=params.k_v,
            v_max=params.v_max,
            v_tau=params.v_tau,
            F_ff_star=params.F_ff_star,
            gamma_H=pilot.gamma_H,
            gamma_R=robot.m_R * G,
        )
        if self.kind not in (VELOCITY, DCM, MANUAL, HYBRID):  # what the compiled loop dispatches on
            raise TypeError(f"{type(self).__name__} declares no kind of mapping the loop knows")
        self.robot, self.pilot, self.p = robot, pilot, params

    def reset(self, state: RobotState) -> None:
        """Start from the robot's current state (also called for a bumpless switch)."""

    def command(
        self,
        body: PilotBody,
        hmi: HMICommand,
        state: RobotState,
        compensate: bool,
        payload_mass: float,
        cmd: RobotCommand,
    ) -> None:
        """Fill ``cmd`` for this 1 ms step."""
        m, b, s, c = self.array[0], body.array[0], state.array[0], cmd.array[0]
        retarget(m, b, c, compensate, payload_mass)
        self.locomotion_kernel(m, b, s, c)

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        """The force law F_fb on the pilot (N, > 0 pushes them forward), before K_fb and saturation."""
        return self.feedback_kernel(self.array[0], body.array[0], state.array[0], ctl.array[0])


VELOCITY, DCM, MANUAL, HYBRID = range(4)  # Mapping.kind


@jit
def omega(h: float) -> float:
    """omega = sqrt(g / h); h is floored at 5 cm so that a blown-up state cannot break it."""
    return math.sqrt(G / max(h, 0.05))


@jit
def height(m, h_H: float) -> float:
    """Eq. 4: h_R_des = h_R_nom + beta_z (h_R_nom / h_H_nom) (h_H - h_H_nom), in the robot's range
    (on a :class:`Mapping` record element)."""
    h = m.h_R_nom + m.beta_z * m.h_R_nom / m.h_H_nom * (h_H - m.h_H_nom)
    return min(max(h, m.h_R_min), m.h_R_max)


@jit
def retarget(m, body, cmd, compensate: bool, payload_mass: float) -> None:
    """The shared part of the reference: height (Eq. 4), arms 1:1 within the robot's range, grip."""
    cmd.h_des = height(m, body.h_H)
    cmd.phi_1 = min(max(body.phi_1, m.phi_1_range[0]), m.phi_1_range[1])
    cmd.phi_2 = min(max(body.phi_2, m.phi_2_range[0]), m.phi_2_range[1])
    cmd.grip = body.grip
    cmd.payload_mass = payload_mass
    cmd.compensate = compensate
