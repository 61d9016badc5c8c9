"""BarbellLift: lift the 2.5 kg barbell from its stand to chest height and hold it there, still,
for 2 s. The pads squeeze the outer faces of its two plates."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from teleop_env.tasks.base import Start, Task


class BarbellLift(Task):
    name = "BarbellLift"
    object_name = "barbell"
    duration = 40.0
    barbell_x = 0.8  # m, the stand's centre
    layout: ClassVar[dict[str, float]] = {"low_x": -4.0, "high_x": -5.0, "barbell_x": barbell_x}
    success_hold = 2.0
    chest_height = 0.50  # m above the floor: about the robot's chest at nominal height
    start_gap = (0.40, 0.60)  # m, drawn distance from the axle to the bar

    def reset(self, rng: np.random.Generator, options: dict | None = None) -> Start:
        self.check_options(options)  # none
        s = self.sim.scene
        x_bar = self.barbell_x + float(rng.uniform(-0.02, 0.02))
        self.bar_start = (x_bar, float(rng.uniform(-0.01, 0.01)), s.low_surface_height + s.plate_radius)
        x0 = self.barbell_x - float(rng.uniform(*self.start_gap))
        return Start(x=x0, h_R=self.sim.robot.h_R_nom, phi_1=np.pi, phi_2=-0.7, hold=False)

    def arrange(self) -> None:
        self.place_object(self.bar_start)

    def target_vector(self) -> tuple[float, float]:
        return 0.0, self.chest_height - float(self.object_position()[2])

    def distance(self) -> float:
        return max(0.0, self.target_vector()[1])

    def satisfied(self, grasped: bool) -> bool:
        return grasped and self.target_vector()[1] <= 0.0 and abs(self.sim.controller.state.x_R_dot) < 0.1

    def placement_error(self) -> float:
        return self.distance()
