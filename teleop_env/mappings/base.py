"""What every mapping shares: height retargeting (Eq. 4), direction-preserving arm retargeting,
grip, and the payload compensation switch."""

from __future__ import annotations

import math

from teleop_env.hmi.body import HMICommand, PilotBody
from teleop_env.params import G, MappingParams, PilotParams, RobotParams
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController


class Mapping:
    """Turns the pilot's state into the robot's reference and the robot's state into a force law.

    Subclasses set the locomotion part in :meth:`locomotion` and the haptic law in :meth:`feedback`.
    """

    name = "base"
    payload_in_setpoint = True  # the robot's setpoint theta* balances the payload too

    def __init__(self, robot: RobotParams, pilot: PilotParams, params: MappingParams, dt: float) -> None:
        self.robot, self.pilot, self.p, self.dt = robot, pilot, params, dt
        self.gamma_H = pilot.gamma_H
        self.gamma_R = robot.m_R * G
        lo1, hi1 = robot.phi_1_range
        lo2, hi2 = robot.phi_2_range
        self._arm_limits = (lo1, hi1, lo2, hi2)

    dcm_weight = 0.0  # how much the DCM law drives locomotion now, 0..1 (observed by the pilot)

    def reset(self, state: RobotState) -> None:
        """Start from the robot's current state (also called for a bumpless switch)."""

    def height(self, h_H: float) -> float:
        """Eq. 4: h_R_des = h_R_nom + beta_z (h_R_nom / h_H_nom) (h_H - h_H_nom), in the robot's range."""
        r = self.robot
        h = r.h_R_nom + self.p.beta_z * r.h_R_nom / self.pilot.h_H_nom * (h_H - self.pilot.h_H_nom)
        return min(max(h, r.h_R_min), r.h_R_max)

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
        lo1, hi1, lo2, hi2 = self._arm_limits
        cmd.h_des = self.height(body.h_H)
        cmd.phi_1 = min(max(body.phi_1, lo1), hi1)
        cmd.phi_2 = min(max(body.phi_2, lo2), hi2)
        cmd.grip = body.grip
        cmd.payload_mass = payload_mass
        cmd.compensate = compensate
        self.locomotion(body, state, cmd)

    def locomotion(self, body: PilotBody, state: RobotState, cmd: RobotCommand) -> None:
        raise NotImplementedError

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        """The force law F_fb on the pilot (N, > 0 pushes them forward), before K_fb and saturation."""
        raise NotImplementedError

    @staticmethod
    def omega(h: float) -> float:
        """omega = sqrt(g / h); h is floored at 5 cm so that a blown-up state cannot break it."""
        return math.sqrt(G / max(h, 0.05))
