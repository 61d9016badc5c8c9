"""Velocity mapping (the baseline, model.md §4.1): the pilot's lean commands the base velocity,
x_R_des_dot = k_v theta_H, low-pass filtered and saturated; the robot compensates the payload by
itself (theta_des = theta*); locomotion haptics are neutral."""

from __future__ import annotations

from teleop_env.hmi.body import PilotBody
from teleop_env.mappings.base import Mapping
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController


class VelocityMapping(Mapping):
    name = "Velocity"

    def reset(self, state: RobotState) -> None:
        self.v = state.x_R_dot  # filtered velocity reference, m/s
        self.x = state.x_R  # its integral, m

    def locomotion(self, body: PilotBody, state: RobotState, cmd: RobotCommand) -> None:
        p = self.p
        v_raw = min(max(p.k_v * body.theta_H, -p.v_max), p.v_max)
        self.v += self.dt / p.v_tau * (v_raw - self.v)
        self.x += self.v * self.dt
        cmd.x_des, cmd.x_dot_des = self.x, self.v
        cmd.theta_ref = cmd.theta_dot_ref = cmd.F_ff = 0.0
        cmd.position_gain = 1.0
        cmd.payload_in_setpoint = True

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        return 0.0
