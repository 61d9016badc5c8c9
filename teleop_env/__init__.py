"""teleop_env: haptic whole-body teleoperation of the SATYRR wheeled humanoid, in MuJoCo.

``import teleop_env`` registers ``teleop/<Task>-<Mapping>-v0`` for every task and mapping.
"""

from __future__ import annotations

import os

# Headless machines render through EGL (Mesa's software renderer when there is no GPU); this must
# be decided before mujoco is first imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import gymnasium as gym

from teleop_env.mappings import MAPPINGS
from teleop_env.tasks import TASKS

__version__ = "0.1.0"

PILOT_RATE = 50.0  # Hz, the default pilot rate that max_episode_steps assumes


def env_id(task: str, mapping: str) -> str:
    return f"teleop/{task}-{mapping}-v0"


ENV_IDS = [env_id(t, m) for t in TASKS for m in MAPPINGS]

for _task, _cls in TASKS.items():
    for _mapping in MAPPINGS:
        gym.register(
            id=env_id(_task, _mapping),
            entry_point="teleop_env.env:TeleopEnv",
            kwargs={"task": _task, "mapping": _mapping},
            max_episode_steps=round(_cls.duration * PILOT_RATE),
        )

__all__ = ["ENV_IDS", "env_id"]
