"""Pilots by name, for the command-line tools: ``scripted:expert``, ``scripted:novice``,
``replay:DATASET`` (the episode is the seed), ``sb3:PATH``, ``bc:PATH``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

PILOT_KINDS = ("scripted", "replay", "sb3", "bc")


def make_pilot(spec: str, env: gym.Env, seed: int) -> tuple[Any, dict[str, Any]]:
    """A pilot for ``env`` and its description for metadata."""
    kind, _, arg = spec.partition(":")
    if kind == "scripted":
        from agents.scripted import ScriptedPilot

        profile = arg or "expert"
        return ScriptedPilot(env, profile, seed=seed), {"kind": "scripted", "profile": profile}
    if kind == "replay":
        from agents.replay import ReplayPilot

        if not arg:
            raise ValueError("replay pilots need a dataset: replay:PATH")
        return ReplayPilot(arg, episode=seed), {"kind": "replay", "dataset": arg, "episode": seed}
    if kind in ("sb3", "bc"):
        from agents.learned import BCPilot, SB3Pilot

        if not arg:
            raise ValueError(f"{kind} pilots need a folder: {kind}:PATH")
        pilot = SB3Pilot(arg, env) if kind == "sb3" else BCPilot(arg)
        return pilot, {"kind": kind, "path": arg}
    raise ValueError(f"pilot must be one of {[k + ':...' for k in PILOT_KINDS]}, got {spec!r}")
