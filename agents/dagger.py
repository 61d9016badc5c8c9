"""DAgger (Ross, Gordon and Bagnell 2011) for the behaviour-cloning pilot.

A pilot cloned from demonstrations drifts into states the demonstrator never visited (a BoxLift
pilot hovering in front of the box, never still enough to grasp it) and has no label there. Each
round, the current pilot flies episodes while the scripted expert watches the same observations and
says what it would do (:meth:`~agents.scripted.ScriptedPilot.label`); the labels join the data and
the network is refitted on all of it. ``meta.json`` lists the rounds: their seeds, how many of
their episodes the flying pilot (the previous round's fit) succeeded in, and the frames so far.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from teleop_env.parallel import imap

DAGGER_SEED = 1000  # the rounds' episodes use seeds from here on, clear of evaluation seeds 0..N
TEACHER = {"kind": "scripted", "profile": "expert"}


def _rollout(path: str, env_id: str, seed: int, env_kwargs: dict[str, Any]):
    """One episode flown by the pilot at ``path``, labelled by the scripted expert: (observations,
    labels, whether the pilot succeeded)."""
    import gymnasium as gym

    from agents.learned import BCPilot
    from agents.scripted import ScriptedPilot

    env = gym.make(env_id, **env_kwargs)
    pilot, teacher = BCPilot(path, env), ScriptedPilot(env, TEACHER["profile"], seed)
    obs, _ = env.reset(seed=seed)
    pilot.reset(seed)
    seen, labels, done = [], [], False
    while not done:
        seen.append(obs)
        labels.append(teacher.label(obs))
        obs, _, terminated, truncated, _ = env.step(pilot.act(obs))
        done = terminated or truncated
    success = bool(env.unwrapped.episode_metrics()["success"])
    env.close()
    return np.array(seen, np.float32), np.array(labels, np.float32), success


def dagger(out: Path, env_id: str, obs: np.ndarray, act: np.ndarray, episode: np.ndarray, *,
           rounds: int, episodes: int, workers: int, lean_range_deg: float | None, fit: dict[str, Any],
           meta: dict[str, Any], env_kwargs: dict[str, Any]) -> None:  # fmt: skip
    """``rounds`` of DAgger on the BC pilot saved at ``out``, fitted to (obs, act) (``episode``: each
    row's episode, for the network's history); each round overwrites it with the pilot refitted on
    the aggregate (``lean_range_deg``: the lean labels' scale, None for centre-of-pressure labels)."""
    from agents.learned import _fit_bc, _lean_labels, _save_bc

    history = []
    for r in range(1, rounds + 1):
        seeds = [DAGGER_SEED + (r - 1) * episodes + i for i in range(episodes)]
        jobs = [(str(out), env_id, s, env_kwargs) for s in seeds]
        runs = list(imap(_rollout, jobs, workers=workers, desc=f"DAgger round {r}", progress=fit["progress"]))
        O = np.concatenate([o for o, _, _ in runs])
        A = np.concatenate([a for _, a, _ in runs])
        first = int(episode.max()) + 1  # the rollouts' episodes are numbered after all so far
        ep = np.concatenate([np.full(len(o), first + i) for i, (o, _, _) in enumerate(runs)])
        if lean_range_deg is not None:  # the teacher's lean, as for the demonstrations
            teachers = dict.fromkeys(ep.tolist(), TEACHER)
            A[:, 0] = _lean_labels(O, A, ep, teachers, env_id, lean_range_deg)
        obs, act, episode = np.concatenate([obs, O]), np.concatenate([act, A]), np.concatenate([episode, ep])
        ckpt, losses = _fit_bc(obs, act, episode, **fit, desc=f"teleop-train bc, DAgger round {r}")
        successes = sum(ok for _, _, ok in runs)
        history.append({"round": r, "seeds": seeds, "pilot_successes": successes, "frames": len(obs)})
        _save_bc(out, ckpt, {**meta, "dagger": history}, losses)
