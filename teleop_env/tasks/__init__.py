"""Tasks: each owns its scene layout, reset, target, success test and progress reward."""

from teleop_env.tasks.base import Start, Task
from teleop_env.tasks.carry import Carry

TASKS: dict[str, type[Task]] = {t.name: t for t in (Carry,)}

__all__ = ["TASKS", "Start", "Task"]
