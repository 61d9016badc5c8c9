"""Learned pilots as a benchmark: one algorithm, budget and configuration trained over several
seeds for each environment (``teleop-train --env 'teleop/Carry-{mapping}-v0' --seeds 0,1,2,3,4``),
each run's learning curve measured on benchmark seeds, and the runs aggregated
(:mod:`agents.aggregate`).

A run is :func:`agents.learned.train_sb3` with :class:`BenchmarkCurve`: every ``eval_every``
timesteps (and at 0 and at the end) the policy being trained flies ``eval_episodes`` episodes on
benchmark seeds 100000, 100001, ... at once, as one batch (``teleop_env.vector``), deterministic,
with the training's observation statistics: its success rate and mean return go into the run's
``curve.json``. That evaluation uses no random number the training uses, so a run with it learns
exactly what it would without. The sweep writes ``curves.json`` (ID -> algorithm -> training
seed -> steps, success, return) and the aggregates beside the runs.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from teleop_env.seeds import benchmark_seeds

CURVE = "curve.json"
CURVES = "curves.json"


Act = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(observations of the environments still flying, their indices) -> their actions."""


def fly_batch(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int],
              pilot_for: Callable[[list[gym.Env]], Act]) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Fly one episode per seed, all at once, one sub-environment per seed: ``pilot_for(envs)``
    gives the pilot (:data:`Act`) once the environments are reset. Returns (success per episode,
    return per episode)."""
    import teleop_env  # noqa: F401  (registers the IDs)
    from teleop_env.vector import TeleopVectorEnv

    spec = gym.spec(env_id)
    vec = TeleopVectorEnv(num_envs=len(seeds), autoreset_mode="Disabled", **{**spec.kwargs, **env_kwargs})
    try:
        obs, _ = vec.reset(seed=[int(s) for s in seeds])
        act = pilot_for(vec.envs)
        n = len(seeds)
        flying, success, returns = np.ones(n, dtype=bool), np.zeros(n, dtype=bool), np.zeros(n)
        full = np.zeros(vec.action_space.shape)
        while flying.any():
            which = np.flatnonzero(flying)
            full[which] = act(obs[which], which)
            for i, info in vec.step_envs(full, which):
                returns[i] += vec.rewards[i]
                if vec.terminated[i] or vec.truncated[i]:
                    flying[i], success[i] = False, bool(info["is_success"])
            obs = vec.observations
        return success, returns
    finally:
        vec.close()


def policy_pilot(predict: Callable[[np.ndarray], np.ndarray], actions_config: dict[str, Any] | None):
    """A batched policy (``predict``: observations -> its actions) acting through the pilot
    actions of ``actions_config`` (as in training), one map per environment, for :func:`fly_batch`."""
    from agents.pilot_actions import PilotActions

    def pilot_for(envs: list[gym.Env]) -> Act:
        maps = [PilotActions.from_config(e, actions_config) for e in envs]

        def act(obs: np.ndarray, which: np.ndarray) -> np.ndarray:
            actions = predict(obs)
            if maps[0] is None:
                return actions
            return np.stack([maps[i](a, o) for i, a, o in zip(which, actions, obs, strict=True)])

        return act

    return pilot_for


def folder_pilot(kind: str, path: str | Path, seeds: Sequence[int]):
    """A pilot folder's pilot (``sb3`` or ``bc``), one per environment, each reset with its seed,
    for :func:`fly_batch`."""
    from agents.learned import BCPilot, SB3Pilot

    def pilot_for(envs: list[gym.Env]) -> Act:
        pilots = [(SB3Pilot if kind == "sb3" else BCPilot)(path, e) for e in envs]
        for pilot, seed in zip(pilots, seeds, strict=True):
            pilot.reset(seed)
        return lambda obs, which: np.stack([pilots[i].act(o) for i, o in zip(which, obs, strict=True)])

    return pilot_for


class BenchmarkCurve(BaseCallback):
    """Measures the policy being trained on benchmark seeds at fixed timesteps (see the module)
    and writes the curve to ``out/curve.json`` after each measurement."""

    def __init__(
        self,
        env_id: str,
        env_kwargs: dict[str, Any],
        actions_config: dict[str, Any] | None,
        every: int,
        episodes: int,
        out: Path,
        meta: dict[str, Any],
    ) -> None:
        super().__init__()
        if every < 1 or episodes < 1:
            raise ValueError(f"eval_every and eval_episodes must be positive, got {every} and {episodes}")
        self.env_id, self.env_kwargs, self.actions_config = env_id, env_kwargs, actions_config
        self.every, self.seeds, self.out = every, benchmark_seeds(episodes), Path(out)
        self.curve: dict[str, Any] = {
            **meta,
            "eval_seeds": [self.seeds[0], self.seeds[-1]],
            "steps": [],
            "success": [],
            "return": [],
        }
        self.last = -math.inf

    def _act(self, obs: np.ndarray) -> np.ndarray:
        venv = self.model.get_vec_normalize_env()
        norm = venv.normalize_obs(obs) if venv is not None else obs
        return self.model.policy.predict(norm, deterministic=True)[0]

    def measure(self) -> None:
        n = int(self.model.num_timesteps)
        pilot = policy_pilot(self._act, self.actions_config)
        success, returns = fly_batch(self.env_id, self.env_kwargs, self.seeds, pilot)
        for key, value in (
            ("steps", n),
            ("success", float(success.mean())),
            ("return", float(returns.mean())),
        ):
            self.curve[key].append(value)
        self.last = n
        write_curve(self.out, self.curve)

    def _on_training_start(self) -> None:
        self.measure()

    def _on_step(self) -> bool:
        if self.model.num_timesteps - self.last >= self.every:
            self.measure()
        return True

    def _on_training_end(self) -> None:
        if self.model.num_timesteps > self.last:
            self.measure()


def write_curve(folder: Path, curve: dict[str, Any]) -> None:
    """``folder/curve.json``, replaced whole (a reader never sees half of it)."""
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".{CURVE}.tmp"
    tmp.write_text(json.dumps(curve, indent=1))
    os.replace(tmp, folder / CURVE)


def run_dir(out: Path, env_id: str, algo: str, seed: int) -> Path:
    return Path(out) / env_id.removeprefix("teleop/") / f"{algo}_seed{seed}"


def _finished(folder: Path, steps: int | None) -> bool:
    """Whether the run in ``folder`` measured its curve to ``steps`` (BC: at all) and saved its pilot."""
    try:
        curve = json.loads((folder / CURVE).read_text())
        done = bool(curve["steps"]) and (steps is None or curve["steps"][-1] >= steps)
        return done and (folder / "meta.json").exists()
    except (OSError, ValueError, KeyError, TypeError):
        return False


def dataset_of(pattern: str, env_id: str) -> str:
    """The dataset a BC run of ``env_id`` clones: ``pattern`` with its ``{task}`` and ``{mapping}``."""
    task, _, mapping = env_id.removeprefix("teleop/").removesuffix("-v0").partition("-")
    return pattern.format(task=task, mapping=mapping)


BC_OPTIONS = ("epochs", "chunk", "history", "lean_range_deg")  # what a BC sweep may set, for every ID


def bc_label(options: dict[str, Any]) -> str:
    """The algorithm label of BC runs with ``options`` (``BC``: its defaults; ``BC-chunk25``, ...),
    so that runs of different configs never share a folder or a row."""
    unknown = sorted(set(options) - set(BC_OPTIONS))
    if unknown:
        raise ValueError(f"a BC sweep sets {', '.join(BC_OPTIONS)}, not {', '.join(unknown)}")
    parts = []
    for key in BC_OPTIONS:
        if key in options:
            value = options[key]
            text = "x".join(map(str, value)) if isinstance(value, (tuple, list)) else f"{value:g}"
            parts.append(f"-{key.split('_')[0]}{text}")
    return "BC" + "".join(parts)


def train_run(env_id: str, algo: str, seed: int, steps: int | None, folder: str, eval_every: int,
              eval_episodes: int, n_envs: int, threads: int, env_kwargs: dict[str, Any],
              dataset: str | None = None, one_config: bool = False,
              bc_options: dict[str, Any] | None = None) -> str:  # fmt: skip
    """One run of a sweep (a worker's job): the pilot and its curve in ``folder``. A BC run's
    curve is one point, the fitted pilot's, at its epochs; ``bc_options`` are
    :func:`agents.learned.train_bc`'s arguments (its defaults for the others)."""
    import numba

    from agents.learned import default_config, train_bc, train_sb3
    from agents.pilot_files import read_meta

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    command = f"teleop-train sweep run: {env_id} {algo} seed {seed}"
    if algo == "BC":
        path = train_bc(dataset_of(dataset, env_id), folder, env_id=env_id, seed=seed, env_kwargs=env_kwargs,
                        workers=n_envs, progress=False, command=command, **(bc_options or {}))  # fmt: skip
        seeds = benchmark_seeds(eval_episodes)
        success, returns = fly_batch(env_id, env_kwargs, seeds, folder_pilot("bc", path, seeds))
        epochs = len(read_meta(path, "bc")["epoch_losses"])
        label = bc_label(bc_options or {})
        run = {"env_id": env_id, "algo": label, "seed": seed, "eval_seeds": [seeds[0], seeds[-1]]}
        scores = {"success": [float(success.mean())], "return": [float(returns.mean())]}
        write_curve(Path(folder), {**run, "x": "epochs", "steps": [epochs], **scores})
        return folder
    steps = int(steps or default_config(env_id, algo).get("total_timesteps", 1_000_000))
    train_sb3(env_id, folder, algo=algo, steps=steps, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
              progress=False, command=command, curve=(eval_every, eval_episodes),
              by_mapping=not one_config)  # fmt: skip
    return folder


def sweep(
    env_ids: Sequence[str],
    seeds: Sequence[int],
    out: str | Path,
    *,
    algo: str = "PPO",
    steps: int | None = None,
    eval_every: int = 100_000,
    eval_episodes: int = 10,
    n_envs: int = 2,
    env_kwargs: dict[str, Any] | None = None,
    workers: int = 1,
    ray: str | None = None,
    progress: bool = True,
    dataset: str | None = None,
    one_config: bool = False,
    bc_options: dict[str, Any] | None = None,
) -> Path:
    """Train ``algo`` on every ID for every training seed (runs already finished in ``out`` are
    kept), then write ``curves.json`` and the aggregates (:func:`agents.aggregate.write`). Local
    workers share the cores: each run's batch gets cores / workers threads. BC clones
    ``dataset`` (``{task}`` and ``{mapping}`` name the ID's own), with ``n_envs`` DAgger workers.
    ``bc_options`` (:data:`BC_OPTIONS`) set BC's config, the same for every ID; the runs are
    labelled by it (:func:`bc_label`). ``one_config`` trains every mapping with the task's config
    without its per-mapping refinements; its runs are labelled ``<ALGO>-one-config``. A mapping
    that has no refinement trains with the same config either way, so its one-config run is a copy
    of its tuned run of the same seed when that is finished (the training is deterministic: the
    same weights), and trained otherwise."""
    from agents import aggregate
    from agents.learned import ONE_CONFIG
    from teleop_env import parallel

    out = Path(out)
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"give distinct training seeds, got {list(seeds)}")
    if (algo == "BC") != (dataset is not None):
        raise ValueError("BC clones a --dataset; PPO and SAC take none")
    if one_config and algo == "BC":
        raise ValueError("one config is for PPO and SAC: BC has no per-mapping config")
    if bc_options and algo != "BC":
        raise ValueError(f"{', '.join(bc_options)} is for BC, not {algo}")
    label = bc_label(bc_options or {}) if algo == "BC" else algo + (ONE_CONFIG if one_config else "")
    threads = 1 if ray is not None else max(1, (os.cpu_count() or 1) // workers)
    jobs = []
    for env_id in env_ids:
        for seed in seeds:
            folder = run_dir(out, env_id, label, seed)
            if _finished(folder, steps):
                tqdm.write(f"teleop-train: {folder} is finished: kept")
                continue
            tuned = run_dir(out, env_id, algo, seed)
            if one_config and not _refined(env_id) and _same_run(tuned, steps, env_kwargs, eval_episodes):
                _copy_run(tuned, folder, label)
                tqdm.write(f"teleop-train: {folder} is {tuned} (no per-mapping refinement): copied")
                continue
            jobs.append(
                (
                    env_id,
                    algo,
                    int(seed),
                    steps,
                    str(folder),
                    eval_every,
                    eval_episodes,
                    n_envs,
                    threads,
                    env_kwargs or {},
                    dataset,
                    one_config,
                    bc_options or {},
                )
            )
    for _ in parallel.imap(
        train_run, jobs, workers=workers, ray=ray, desc="teleop-train runs", progress=progress, unit="run"
    ):
        pass
    curves = collect(out, steps)
    (out / CURVES).write_text(json.dumps(curves, indent=1))
    aggregate.write(curves, out)
    return out


def _refined(env_id: str) -> bool:
    """Whether the ID's mapping refines its task's training config (``"by_mapping"``)."""
    from agents.learned import task_config

    return task_config(env_id)[1] != task_config(env_id, by_mapping=False)[1]


def _same_run(folder: Path, steps: int | None, env_kwargs: dict[str, Any] | None, eval_episodes: int) -> bool:
    """Whether ``folder`` holds a finished run with these environment arguments, measured on
    the same benchmark seeds."""
    if not _finished(folder, steps):
        return False
    meta, curve = (json.loads((folder / name).read_text()) for name in ("meta.json", CURVE))
    seeds = benchmark_seeds(eval_episodes)
    measured = curve.get("eval_seeds") == [seeds[0], seeds[-1]]
    return measured and meta.get("env_kwargs", {}) == (env_kwargs or {})


def _copy_run(tuned: Path, folder: Path, label: str) -> None:
    """The one-config run that is ``tuned`` (the same config and seed): its files, its curve
    relabelled and saying where it came from."""
    import shutil

    tmp = folder.with_name(f".{folder.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(tuned, tmp)
    curve = json.loads((tmp / CURVE).read_text())
    write_curve(tmp, {**curve, "algo": label, "copied_from": tuned.name})
    shutil.rmtree(folder, ignore_errors=True)
    os.replace(tmp, folder)


def collect(
    out: str | Path, steps: int | None = None
) -> dict[str, dict[str, dict[str, dict[str, list[float]]]]]:
    """Every finished run's curve under ``out``: ID -> algorithm -> training seed -> steps,
    success, return. With ``steps``, a curve that stops short of it (a run still going, or cut
    short) is left out, so that every run is scored at the same budget."""
    curves: dict[str, Any] = {}
    for file in sorted(Path(out).glob(f"*/*/{CURVE}")):
        curve = json.loads(file.read_text())
        if steps is not None and curve.get("x") != "epochs" and curve["steps"][-1] < steps:
            continue
        entry = {k: curve[k] for k in ("steps", "success", "return")}
        curves.setdefault(curve["env_id"], {}).setdefault(curve["algo"], {})[str(curve["seed"])] = entry
    if not curves:
        raise ValueError(f"no {CURVE} under {out}: no run has measured a curve there")
    return curves
