"""Carry: the robot starts at a low height holding the 2.5 kg box; bring it to a target height and
to a target position 1-2 m ahead, and hold it still there for 1 s (the paper's heavy-lifting balance
problem without the grasp)."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from teleop_env.tasks.base import Start, Task

HOLD_POSE = (2.0, -0.8)  # rad, box about 0.3 m in front of the body
STOP_WEIGHT = 1.0  # s: the goal is a state at rest, and a m/s of speed weighs like a metre of travel


class Carry(Task):
    name = "Carry"
    object_name = "box"
    duration = 30.0
    layout: ClassVar[dict[str, float]] = {
        "low_x": -12.0,
        "high_x": -13.0,
        "barbell_x": -14.0,
    }  # props out of the way, behind the robot
    success_hold = 1.0
    start_height = 0.30  # m, "its low height"
    target_height = (0.36, 0.42)  # m, drawn
    target_distance = (1.0, 2.0)  # m ahead, drawn
    tolerance = (0.10, 0.02, 0.10)  # m, m, m/s: position, height, speed at the goal

    reset_options: ClassVar[dict[str, str]] = {
        "arm_pose": "(phi_1, phi_2), rad: the arms' start pose (default: the hold pose +/- 0.05)",
        "hold_in_place": "True: the target is the start (holding experiments)",
        "start_height": f"m: the robot's start height (default {start_height})",
        "hold_for": f"s the goal must hold to succeed (default {success_hold:g}; beyond the episode: never)",
    }

    def reset(self, rng: np.random.Generator, options: dict | None = None) -> Start:
        """Options: :attr:`reset_options`. Values are checked (within the joint and height
        ranges, finite)."""
        options = self.check_options(options)
        robot = self.sim.robot
        self.success_hold = self.option_numbers(
            options, "hold_for", type(self).success_hold, ((0.0, math.inf),)
        )
        x0 = float(rng.uniform(-0.1, 0.1))
        h0 = self.option_numbers(
            options, "start_height", self.start_height, ((robot.h_R_min, robot.h_R_max),)
        )
        self.x_target = x0 + float(rng.uniform(*self.target_distance))
        self.h_target = float(rng.uniform(*self.target_height))
        if options.get("hold_in_place"):
            self.x_target, self.h_target = x0, h0
        phi_1 = HOLD_POSE[0] + float(rng.uniform(-0.05, 0.05))
        phi_2 = HOLD_POSE[1] + float(rng.uniform(-0.05, 0.05))
        phi_1, phi_2 = self.option_numbers(
            options, "arm_pose", (phi_1, phi_2), (robot.phi_1_range, robot.phi_2_range)
        )
        return Start(x=x0, h_R=h0, phi_1=phi_1, phi_2=phi_2, hold=True)

    def target_vector(self) -> tuple[float, float]:
        s = self.sim.controller.state
        return self.x_target - s.x_R, self.h_target - s.h_R

    def distance(self) -> float:
        """To the goal state: a centimetre of height weighs like 5 of travel, and the speed counts
        (STOP_WEIGHT), so that the progress reward pays for braking when it happens; a free-rolling
        robot (DCM, Manual) must brake ahead of the goal, and without it a policy learns to roll."""
        dx, dh = self.target_vector()
        return abs(dx) + 5.0 * abs(dh) + STOP_WEIGHT * abs(self.sim.controller.state.x_R_dot)

    def satisfied(self, grasped: bool) -> bool:
        dx, dh = self.target_vector()
        tx, th, tv = self.tolerance
        return grasped and abs(dx) < tx and abs(dh) < th and abs(self.sim.controller.state.x_R_dot) < tv

    def placement_error(self) -> float:
        return abs(self.target_vector()[0])
