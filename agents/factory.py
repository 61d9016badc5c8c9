"""Pilots by name, for the command-line tools: ``scripted:expert``, ``scripted:novice``,
``replay:DATASET`` (the episode recorded at the seed, on the same ID and keyword arguments),
``sb3:PATH``, ``bc:PATH`` (pilot folders: :mod:`agents.pilot_files`), ``lerobot:PATH`` (a
LeRobot ``pretrained_model`` folder: :mod:`agents.lerobot_pilot`), and a person:
``human:gamepad[:MAP]``, ``human:keyboard``,
``human:events:FILE`` (:mod:`agents.human`)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

PILOT_KINDS = ("scripted", "replay", "sb3", "bc", "lerobot", "human")
SPECS = (
    "scripted:PROFILE (expert, noisy, novice), replay:DATASET, sb3:PATH, bc:PATH, lerobot:PATH "
    "(a pretrained_model folder), human:gamepad[:MAP], human:keyboard, human:events:FILE"
)
"""Every pilot spec the tools accept, for their help."""


def parse_spec(spec: str) -> tuple[str, str]:
    """(kind, argument) of a pilot spec; ValueError naming it if it is not one."""
    kind, _, arg = spec.partition(":")
    if kind not in PILOT_KINDS:
        raise ValueError(f"pilot must be one of {[k + ':...' for k in PILOT_KINDS]}, got {spec!r}")
    if kind in ("replay", "sb3", "bc", "lerobot") and not arg:
        raise ValueError(f"{kind} pilots need a path: {kind}:PATH, got {spec!r}")
    if kind in ("sb3", "bc"):  # a bad pilot folder fails here, in one line, before any worker starts
        from agents.pilot_files import read_meta

        read_meta(arg, kind)
    if kind == "lerobot":  # likewise: files, policy type, features and processor steps
        from agents.lerobot_pilot import check_folder

        check_folder(arg)
    if kind == "human":
        from agents.devices import check_device_spec

        check_device_spec(arg)
    return kind, arg


def is_human(spec: str) -> bool:
    """Whether the spec names a person at a device (who flies in this process, one episode after
    another, rather than in workers)."""
    return spec.partition(":")[0] == "human"


def make_pilot(spec: str, env: gym.Env, seed: int) -> tuple[Any, dict[str, Any]]:
    """A pilot for ``env`` and its description for metadata."""
    kind, arg = parse_spec(spec)
    if kind == "scripted":
        from agents.scripted import ScriptedPilot

        profile = arg or "expert"
        return ScriptedPilot(env, profile, seed=seed), {"kind": "scripted", "profile": profile}
    if kind == "human":
        from agents.devices import open_device
        from agents.human import HumanPilot

        pilot = HumanPilot(env, open_device(arg), spec=spec)
        return pilot, pilot.describe()
    if kind == "replay":
        from agents.replay import ReplayPilot

        pilot = ReplayPilot.at_seed(arg, env, seed)
        return pilot, {"kind": "replay", "dataset": arg, "episode": pilot.meta["episode_index"]}
    if kind == "lerobot":
        from agents.lerobot_pilot import LeRobotPilot, describe

        pilot = LeRobotPilot(arg, env)
        pilot.reset(seed)
        return pilot, describe(arg)
    from agents.learned import BCPilot, SB3Pilot

    pilot = SB3Pilot(arg, env) if kind == "sb3" else BCPilot(arg, env)
    return pilot, {"kind": kind, "path": arg}
