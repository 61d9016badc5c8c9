"""BoxLift: pick the 2.5 kg box from one stand and place it on the other, at another height (up
or down, drawn at reset); release it and back away.

The low stand (0.15 m) is nearer, the high one (0.45 m) further along x; the robot drives over
the low stand (its post passes between the legs, its plate under the torso) to reach the high
one, and backs over it to place a box on it from the far side.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleop_env.tasks.base import Start, Task


class BoxLift(Task):
    name = "BoxLift"
    object_name = "box"
    # s: long enough that the mapping, not the clock, decides success (the scripted expert takes
    # 33-53 s in DCM and 57-90 s in Manual, where it unloads the box by leaning); completion time
    # is the metric that says how long.
    duration = 120.0
    low_x, high_x = 0.8, 1.6  # m, the stands
    layout: ClassVar[dict[str, float]] = {"low_x": low_x, "high_x": high_x, "barbell_x": -3.0}
    success_hold = 0.5
    start_gap = (0.45, 0.65)  # m, drawn distance from the robot's axle to the low stand
    place_tolerance = (0.04, 0.015)  # m, box centre from the target, along x and z
    back_off = 0.3  # m, hands at least this far from the released box's centre

    reset_options: ClassVar[dict[str, str]] = {
        "up": "True: from the low stand to the high one, False: high to low (default: drawn)"
    }

    def reset(self, rng: np.random.Generator, options: dict | None = None) -> Start:
        """Options: :attr:`reset_options`."""
        options = self.check_options(options)
        s = self.sim.scene
        if not isinstance(options.get("up", False), bool):
            raise ValueError(f"reset option up must be True or False, got {options['up']!r}")
        self.up = bool(options.get("up", rng.integers(2)))
        half = s.box_size / 2
        low = (self.low_x, s.low_surface_height + half)
        high = (self.high_x, s.high_surface_height + half)
        src, dst = (low, high) if self.up else (high, low)
        self.target_geom = "high_surface" if self.up else "low_surface"
        self.box_start = (src[0] + float(rng.uniform(-0.02, 0.02)), float(rng.uniform(-0.01, 0.01)), src[1])
        self.target = dst
        x0 = self.low_x - float(rng.uniform(*self.start_gap))
        return Start(x=x0, h_R=self.sim.robot.h_R_nom, phi_1=np.pi, phi_2=-0.7, hold=False)

    def arrange(self) -> None:
        self.place_object(self.box_start)

    def target_vector(self) -> tuple[float, float]:
        pos = self.object_position()
        return self.target[0] - float(pos[0]), self.target[1] - float(pos[2])

    def hands_clear(self) -> float:
        """How far the hands are from the box's centre, m."""
        return float(np.linalg.norm(self.sim.hands_centre() - self.object_position()))

    def distance(self) -> float:
        dx, dz = self.target_vector()
        placed = abs(dx) < 0.1 and abs(dz) < 0.05
        away = max(0.0, self.back_off - self.hands_clear()) if placed else self.back_off
        return float(np.hypot(dx, dz)) + away

    def satisfied(self, grasped: bool) -> bool:
        dx, dz = self.target_vector()
        tx, tz = self.place_tolerance
        return (
            not grasped
            and abs(dx) < tx
            and abs(dz) < tz
            and self.object_touches(self.target_geom)
            and self.hands_clear() > self.back_off
            and abs(self.sim.controller.state.x_R_dot) < 0.2
        )

    def placement_error(self) -> float:
        dx, dz = self.target_vector()
        return float(np.hypot(dx, dz))
