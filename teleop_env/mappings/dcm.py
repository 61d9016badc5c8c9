"""DCM dynamic similarity with automatic payload compensation (Eqs. 11-13, model.md §3-4.2).

The robot tracks theta_des = theta* + theta_H and theta_des_dot = theta*_dot + (omega_R / omega_H)
theta_H_dot with its wheel-position gains released, plus the feed-forward cart force

    F_ff = gamma_R (F_ff* + p_H / h_H)                                                   (Eq. 13)

and the pilot feels the DCM error relative to the payload setpoint

    F_fb = gamma_H [(theta_R - theta* - theta_H) + ((theta_R_dot - theta*_dot) / omega_R
                                                    - theta_H_dot / omega_H)]             (Eq. 13)
"""

from __future__ import annotations

from teleop_env.hmi.body import PilotBody
from teleop_env.mappings.base import Mapping
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController


class DCMMapping(Mapping):
    name = "DCM"
    payload_in_setpoint = True  # theta* balances the payload (False: the Manual mapping)
    dcm_weight = 1.0

    def locomotion(self, body: PilotBody, state: RobotState, cmd: RobotCommand) -> None:
        omega_R = self.omega(state.h_R)
        cmd.theta_ref = body.theta_H
        cmd.theta_dot_ref = omega_R / body.omega_H * body.theta_H_dot
        cmd.F_ff = self.gamma_R * (self.p.F_ff_star + body.p_H / body.h_H)
        cmd.position_gain = 0.0
        cmd.payload_in_setpoint = self.payload_in_setpoint
        cmd.x_des, cmd.x_dot_des = state.x_R, state.x_R_dot  # unused; keeps a switch bumpless

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        omega_R = self.omega(state.h_R)
        return self.gamma_H * (
            (state.theta_R - ctl.theta_star - body.theta_H)
            + ((state.theta_R_dot - ctl.theta_star_dot) / omega_R - body.theta_H_dot / body.omega_H)
        )
