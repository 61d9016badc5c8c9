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

from teleop_env import quiet
from teleop_env.mappings import MAPPINGS, Mapping
from teleop_env.tasks import TASKS

# Every entry point (the apps, the LeRobot plugin, a script) comes through here, before LeRobot
# logs its failed torchcodec load.
quiet.silence_torchcodec()

__version__ = "0.1.0"


def env_id(task: str, mapping: str) -> str:
    return f"teleop/{task}-{mapping}-v0"


def _register(mapping: str) -> list[str]:
    # No max_episode_steps: an episode lasts its task's duration in seconds, at any pilot rate, and
    # the environment truncates it itself.
    ids = [env_id(task, mapping) for task in TASKS]
    for task, i in zip(TASKS, ids, strict=True):
        gym.register(id=i, entry_point="teleop_env.env:TeleopEnv", kwargs={"task": task, "mapping": mapping},
                     vector_entry_point="teleop_env.vector:TeleopVectorEnv")  # fmt: skip
    return ids


ENV_IDS = [i for ids in zip(*(_register(m) for m in MAPPINGS), strict=True) for i in ids]
"""The IDs of the built-in tasks and mappings, task-major (every mapping of Carry first)."""


def register_mapping(cls: type[Mapping]) -> list[str]:
    """Add a mapping defined outside this package: to ``MAPPINGS`` and as an ID per task. Returns
    the new IDs. (Its kernels need no registration: defining the class makes them known.)"""
    if not (isinstance(cls, type) and issubclass(cls, Mapping)) or "name" not in cls.__dict__:
        raise TypeError(f"register_mapping takes a Mapping subclass with its own name, got {cls!r}")
    if cls.name in MAPPINGS:
        raise ValueError(f"a mapping named {cls.name!r} is already registered")
    MAPPINGS[cls.name] = cls
    return _register(cls.name)


__all__ = ["ENV_IDS", "env_id", "register_mapping"]
