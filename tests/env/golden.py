"""Hashes of whole scripted-expert episodes: the behaviour a refactor must keep bit for bit.

``python -m tests.env.golden`` rewrites ``golden_hashes.json``: only after a change that is
meant to change behaviour, and say so in the commit.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

import teleop_env
from agents.scripted import ScriptedPilot

PATH = Path(__file__).with_name("golden_hashes.json")
SEED = 7  # a development seed
# The info keys the hashes cover (those of the release they were taken at, less ``theta_star``,
# whose meaning was fixed: it is now the setpoint tracked; the old value is ``theta_eq``).
INFO_KEYS = (
    "sim_unstable", "mujoco_warnings", "time", "theta_H", "theta_H_dot", "xi_H", "p_H", "h_H",
    "theta_R", "theta_R_dot", "xi_R", "xi_R_star", "x_R", "x_R_dot", "h_R", "h_R_des", "F_hmi",
    "F_ff", "grasped", "compensation", "payload_mass", "is_success", "fell", "dropped",
    "lean_at_limit", "actions_clipped", "actions_clipped_total", "reward_terms", "episode_metrics",
)  # fmt: skip


def _canon(value):
    """A JSON-able form that keeps every bit of every float."""
    if isinstance(value, dict):
        return {str(k): _canon(v) for k, v in sorted(value.items())}
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return "nan" if math.isnan(v) else v.hex()
    if value is None:
        return None
    raise TypeError(f"cannot hash {type(value).__name__}")


def episode_hashes(env_id: str, seed: int = SEED) -> dict[str, str | int]:
    """SHA-256 of the observations, rewards, info (``INFO_KEYS``) and ``theta_eq`` of one whole
    scripted-expert episode, and its length in steps."""
    env = gym.make(env_id)
    pilot = ScriptedPilot(env, "expert", seed=seed)
    h = {k: hashlib.sha256() for k in ("obs", "reward", "info", "theta_eq")}
    obs, info = env.reset(seed=seed)
    steps = 0
    while True:
        h["obs"].update(np.asarray(obs, dtype=np.float32).tobytes())
        h["info"].update(json.dumps(_canon({k: info[k] for k in INFO_KEYS if k in info})).encode())
        h["theta_eq"].update(float(info.get("theta_eq", info["theta_star"])).hex().encode())
        obs, reward, terminated, truncated, info = env.step(pilot.act(obs))
        h["reward"].update(float(reward).hex().encode())
        steps += 1
        if terminated or truncated:
            break
    h["obs"].update(np.asarray(obs, dtype=np.float32).tobytes())
    h["info"].update(json.dumps(_canon({k: info[k] for k in INFO_KEYS if k in info})).encode())
    env.close()
    return {"steps": steps, **{k: v.hexdigest()[:16] for k, v in h.items()}}


if __name__ == "__main__":
    from tqdm import tqdm

    table = {i: episode_hashes(i) for i in tqdm(teleop_env.ENV_IDS)}
    PATH.write_text(json.dumps(table, indent=1) + "\n")
    print(f"wrote {PATH}")
