"""Pilots and tools that read a recorded LeRobot dataset back.

``ReplayPilot`` plays the actions of one recorded episode: with the same env ID, keyword arguments
and seed it reproduces the recorded trajectory exactly on the same machine. ``replay_states``
instead sets the stored MuJoCo states one by one (to re-render or inspect an episode).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from teleop_env.recording import beyond_registered, env_kwargs_of, jsonable, open_dataset, read_sidecar


def load_episode(root: str | Path, episode: int = 0, columns: tuple[str, ...] = ("action",)) -> dict:
    """Columns of one episode as numpy arrays (float64 kept exact), plus its metadata line."""
    root = Path(root)
    meta = {line["episode_index"]: line for line in read_sidecar(root)}
    if episode not in meta:
        raise ValueError(f"episode {episode} is not in {root} (it has {sorted(meta)})")
    ds = open_dataset(root, episodes=[episode])
    hf = ds.hf_dataset.with_format(None)
    rows = [i for i, e in enumerate(hf["episode_index"]) if e == episode]
    out: dict[str, Any] = {c: np.array([hf[i][c] for i in rows]) for c in columns}
    out["meta"] = meta[episode]
    return out


class ReplayPilot:
    """Plays back the recorded actions of one episode, in order."""

    kind = "replay"

    @classmethod
    def at_seed(cls, root: str | Path, env: gym.Env, seed: int) -> ReplayPilot:
        """The episode recorded on ``env`` (its ID and keyword arguments) reset with ``seed``: a
        replay reproduces it only there, so anything else is refused, saying what was recorded."""
        lines = read_sidecar(root)
        seeds = sorted(line["seed"] for line in lines if line.get("seed") is not None)
        line = next((line for line in lines if line.get("seed") == seed), None)
        if line is None:
            held = f"seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} episodes)" if seeds else "no seeded episode"
            raise ValueError(f"{root} has no episode recorded at seed {seed}; it holds {held}")
        env_id = env.spec.id if env.spec is not None else None
        kwargs = jsonable(env_kwargs_of(env))
        recorded = jsonable(beyond_registered(line["env_id"], line["env_kwargs"]))
        if (line["env_id"], recorded) != (env_id, kwargs):
            raise ValueError(
                f"{root} episode {line['episode_index']} was recorded on {line['env_id']} with "
                f"{line['env_kwargs']}, not on {env_id} with {kwargs}: a replay reproduces it only there"
            )
        if line.get("reset_options"):
            raise ValueError(
                f"{root} episode {line['episode_index']} was reset with options {line['reset_options']}: "
                "replay it with ReplayPilot.make_env()"
            )
        return cls(root, line["episode_index"])

    def __init__(self, root: str | Path, episode: int = 0) -> None:
        ep = load_episode(root, episode)
        self.actions = ep["action"].astype(np.float32)
        self.meta = ep["meta"]
        self.i = 0

    def reset(self, seed: int | None = None) -> None:
        self.i = 0

    @property
    def episode_over(self) -> bool:
        """Whether every recorded action has been played (an episode a person ended with an
        emergency stop ends here, not where the environment would have ended it)."""
        return self.i >= len(self.actions)

    def act(self, observation: np.ndarray) -> np.ndarray:
        if self.i >= len(self.actions):
            raise IndexError(f"the recorded episode has only {len(self.actions)} actions")
        a = self.actions[self.i]
        self.i += 1
        return a

    def make_env(self) -> tuple[gym.Env, int | None, dict | None]:
        """The recorded environment, and the seed and reset options to reset it with."""
        m = self.meta
        return gym.make(m["env_id"], **m["env_kwargs"]), m["seed"], m.get("reset_options")


def replay_states(env: gym.Env, root: str | Path, episode: int = 0) -> Iterator[int]:
    """Set the recorded MuJoCo state of each frame in turn (yields the frame index)."""
    states = load_episode(root, episode, columns=("mujoco_state",))["mujoco_state"]
    u = env.unwrapped
    for i, state in enumerate(states):
        mujoco.mj_setState(u.model, u.data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(u.model, u.data)
        yield i
