"""Tasks: each owns its scene layout, reset, target, success test and progress reward."""

from teleop_env.tasks.barbell import BarbellLift
from teleop_env.tasks.base import Start, Task
from teleop_env.tasks.boxlift import BoxLift
from teleop_env.tasks.carry import Carry

TASKS: dict[str, type[Task]] = {t.name: t for t in (Carry, BoxLift, BarbellLift)}

__all__ = ["TASKS", "Start", "Task"]
