"""Hybrid mapping: the pilot's right trigger switches between the Velocity and the DCM mapping at
any time, the switch the paper's results point to (pilots used the velocity mapping to grasp and
release, the DCM mapping to move) but that it did not build.

The transfer is bumpless: a weight w (0 Velocity, 1 DCM) moves at 1 / ``switch_time`` per second,
and the robot's reference and the haptic force are the two mappings' blended by it, so neither
jumps. The velocity mapping restarts from the robot's position and speed when w leaves 1, and the
wheel-position gains fade in and out with 1 - w.
"""

from __future__ import annotations

from teleop_env.hmi.body import PilotBody
from teleop_env.mappings.base import Mapping
from teleop_env.mappings.dcm import DCMMapping
from teleop_env.mappings.velocity import VelocityMapping
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController


class HybridMapping(Mapping):
    name = "Hybrid"
    switch_time = 0.5  # s, duration of a bumpless transfer

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.velocity = VelocityMapping(*args, **kwargs)
        self.dcm = DCMMapping(*args, **kwargs)
        self._cmd = RobotCommand()

    def reset(self, state: RobotState) -> None:
        self.velocity.reset(state)
        self.w = 0.0  # starts in the velocity mapping

    def command(self, body, hmi, state, compensate, payload_mass, cmd) -> None:
        step = self.dt / self.switch_time
        was_dcm = self.w >= 1.0
        self.w = min(1.0, self.w + step) if hmi.trigger_right else max(0.0, self.w - step)
        if was_dcm and self.w < 1.0:
            self.velocity.reset(state)  # restart the velocity reference where the robot is
        super().command(body, hmi, state, compensate, payload_mass, cmd)

    @property
    def dcm_weight(self) -> float:
        return self.w

    def locomotion(self, body: PilotBody, state: RobotState, cmd: RobotCommand) -> None:
        w = self.w
        self.velocity.locomotion(body, state, cmd)
        if w <= 0.0:
            return
        if w < 1.0:  # keep the velocity mapping's reference following the robot
            self.velocity.x = (1.0 - w) * self.velocity.x + w * state.x_R
        d = self._cmd
        self.dcm.locomotion(body, state, d)
        cmd.theta_ref = w * d.theta_ref
        cmd.theta_dot_ref = w * d.theta_dot_ref
        cmd.F_ff = w * d.F_ff
        cmd.position_gain = 1.0 - w

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        return self.w * self.dcm.feedback(body, state, ctl) if self.w > 0.0 else 0.0
