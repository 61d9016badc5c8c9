"""Learned pilots: stable-baselines3 (PPO, SAC) trained in the environments, and behaviour cloning
(a small torch MLP) trained from a LeRobot dataset. Each saved pilot is a folder with its weights
and ``meta.json`` (algorithm, config, env ID and keyword arguments, seed, git commit), data only:
loading one runs no code from it (:mod:`agents.pilot_files`)."""

from __future__ import annotations

import json
import math
from collections import deque
from operator import attrgetter
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from agents.pilot_files import (
    BC_WEIGHTS,
    META,
    NORMALIZATION,
    PILOT_FORMAT,
    POLICY,
    TRAINING,
    all_finite,
    load_state_dict,
    load_weights,
    normalize_obs,
    read_meta,
    read_normalization,
    set_normalization,
    write_normalization,
)
from teleop_env.spaces import ACTION_SIZE


def task_config(env_id: str, by_mapping: bool = True) -> tuple[Path, dict[str, Any]]:
    """The training configuration shipped with a task (``teleop_env/tasks/configs/<task>.json``),
    the way Isaac Lab ships a training config with each of its IDs, with the entries of the ID's
    mapping under ``"by_mapping"`` laid over it (an entry holding a dict is merged key by key)
    unless ``by_mapping`` is false: then every mapping of the task trains with one config."""
    import teleop_env.tasks

    task, mapping = env_id.split("/", 1)[1].split("-")[:2]
    path = Path(teleop_env.tasks.__file__).parent / "configs" / f"{task}.json"
    config = json.loads(path.read_text())
    refinements = config.pop("by_mapping", {}).get(mapping, {})
    for key, value in (refinements if by_mapping else {}).items():
        config[key] = {**config.get(key, {}), **value} if isinstance(value, dict) else value
    return path, config


def default_config(env_id: str, algo: str, by_mapping: bool = True) -> dict[str, Any]:
    """The hyperparameters of ``algo`` in the task's training config."""
    path, configs = task_config(env_id, by_mapping)
    if algo not in configs:
        raise ValueError(f"{path} has no config for {algo!r}; it has {sorted(configs)}")
    return configs[algo]


def pilot_actions(env_id: str, by_mapping: bool = True) -> dict[str, Any]:
    """What a learned pilot acts with in the task (``agents.pilot_actions``; {}: the HMI command)."""
    return task_config(env_id, by_mapping)[1].get("pilot_actions", {})


def _meta(path: Path, **meta: Any) -> None:
    from teleop_env.recording import git_commit

    path.mkdir(parents=True, exist_ok=True)
    meta = {**meta, "format": PILOT_FORMAT, "git_commit": git_commit()}
    (path / META).write_text(json.dumps(meta, indent=2))


def _pilot_actions(path: Path, meta: dict[str, Any], env):
    """The pilot actions a trained pilot's ``meta.json`` declares (None: it acts on the HMI)."""
    from agents.pilot_actions import PilotActions

    config = meta.get("pilot_actions") or {}
    if config and env is None:
        raise ValueError(f"{path} acts through pilot actions {config}: it needs its environment")
    try:
        return PilotActions.from_config(env, config)
    except (ValueError, TypeError) as err:
        raise ValueError(f"{path / META}: pilot_actions: {err}") from None


# --- stable-baselines3 ------------------------------------------------------------------------
def _make_env(env_id: str, env_kwargs: dict, actions_config: dict[str, Any]):
    import teleop_env  # noqa: F401  (registers the IDs in a fresh worker process)
    from agents.pilot_actions import PilotActions, PilotActionWrapper

    env = gym.make(env_id, **env_kwargs)
    actions = PilotActions.from_config(env, actions_config)
    return PilotActionWrapper(env, actions) if actions else env


SB3_POLICY = "MlpPolicy"
ONE_CONFIG = "-one-config"
"""The suffix of an algorithm's label when it trains every mapping with one config (no ``by_mapping``)."""


def _sb3_policy(path: Path, meta: dict[str, Any], observation_space, action_space):
    """A fresh policy network of the stable-baselines3 pilot at ``path``, built from its
    ``meta.json`` as its algorithm builds it (``_setup_model``), on these spaces."""
    import stable_baselines3 as sb3

    config = meta.get("config") or {}
    policy_class = getattr(sb3, meta["algo"]).policy_aliases[SB3_POLICY]
    kwargs = {"use_sde": config.get("use_sde", False), **config.get("policy_kwargs", {})}
    try:
        return policy_class(observation_space, action_space, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{path / META}: its config does not build a {meta['algo']} policy: {err}") from None


def _save_sb3_weights(folder: Path, model, venv) -> None:
    """The weights and statistics of a stable-baselines3 pilot: the policy's state dict, what
    training needs besides to go on (its optimisers' state dicts and the tensors SB3 saves with
    them, e.g. SAC's entropy coefficient) and the ``VecNormalize`` ``venv``'s statistics."""
    import torch

    folder.mkdir(parents=True, exist_ok=True)
    params = model.get_parameters()  # state dicts by attribute name: "policy", "policy.optimizer", ...
    variables = model._get_torch_save_params()[1]  # what SB3's own save writes besides
    torch.save(params.pop("policy"), folder / POLICY)
    torch.save({"state_dicts": params, "variables": {n: attrgetter(n)(model).detach() for n in variables}},
               folder / TRAINING)  # fmt: skip
    write_normalization(folder / NORMALIZATION, venv)


def _load_sb3_training(path: Path, model) -> None:
    """Give ``model`` (built from the ``meta.json`` at ``path``) the saved policy and training state."""
    policy, training = load_weights(path / POLICY), load_weights(path / TRAINING)
    try:
        model.set_parameters({"policy": policy, **training["state_dicts"]}, exact_match=True, device="cpu")
        for name, value in training["variables"].items():
            attrgetter(name)(model).data.copy_(value)
    except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as err:
        first = str(err).strip().splitlines()[0]
        files = f"{path / POLICY} and {path / TRAINING}"
        raise ValueError(f"{files} do not fit the model of its meta.json: {first}") from None


class _SavePilot(BaseCallback):
    """Saves the pilot being trained as a pilot folder: in ``folder`` whenever called (as
    EvalCallback's ``callback_on_new_best``), or, with ``every``, in ``folder/<timesteps>_steps``
    every that many timesteps of this run (checkpoints)."""

    def __init__(self, folder: Path, meta: dict[str, Any], every: int | None = None) -> None:
        super().__init__()
        self.folder, self.pilot_meta, self.every, self.last = folder, meta, every, 0

    def _on_training_start(self) -> None:
        self.last = self.model.num_timesteps  # a resumed run counts on from its pilot's timesteps

    def _on_step(self) -> bool:
        n = self.model.num_timesteps
        if self.every is not None:
            if n - self.last < self.every:
                return True
            self.last = n
        out = self.folder if self.every is None else self.folder / f"{n}_steps"
        _save_sb3_weights(out, self.model, self.model.get_vec_normalize_env())
        _meta(out, **self.pilot_meta, total_timesteps=n)
        return True


class _EvalReport(BaseCallback):
    """After each of EvalCallback's evaluations (as its ``callback_after_eval``), one line: the step,
    the success and mean return of its episodes, written above the progress bar. SB3's logger has
    them too (``eval/success_rate``, ``eval/mean_reward`` in ``logs/progress.csv``)."""

    def _on_step(self) -> bool:
        ev = self.parent
        successes = ev.evaluations_successes[-1] if ev.evaluations_successes else []
        success = f"{int(sum(successes))}/{len(successes)}" if len(successes) else "-"
        tqdm.write(f"teleop-train: step {self.num_timesteps}: eval success {success}, "
                   f"return {ev.last_mean_reward:.1f} (best {ev.best_mean_reward:.1f})")  # fmt: skip
        return True


def _logger(out: Path):
    """SB3's logger writing ``out/logs/progress.csv``, and TensorBoard events there when
    tensorboard is installed (it is not a dependency)."""
    import importlib.util

    from stable_baselines3.common.logger import configure

    formats = ["csv"] + (["tensorboard"] if importlib.util.find_spec("tensorboard") else [])
    return configure(str(out / "logs"), formats)


class _TqdmCallback(BaseCallback):
    """A progress bar over training timesteps (SB3's own needs the `rich` package)."""

    def __init__(self, total: int, disable: bool) -> None:
        super().__init__()
        self.total, self.disable = total, disable

    def _on_training_start(self) -> None:
        self.bar = tqdm(total=self.total, desc="teleop-train", unit="step", disable=self.disable)

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


def train_sb3(env_id: str, out: str | Path, algo: str = "PPO", steps: int | None = None,
              n_envs: int = 2, seed: int = 0, env_kwargs: dict | None = None,
              progress: bool = True, command: str | None = None,
              resume: str | Path | None = None, curve: tuple[int, int] | None = None,
              by_mapping: bool = True) -> Path:  # fmt: skip
    """Train a stable-baselines3 pilot with the task's config; returns the output folder.
    ``command`` (the command line that asked for it) goes into ``meta.json``. ``resume``, a pilot
    folder of the same ID and algorithm, trains that pilot ``steps`` further, with the config, pilot
    actions, environment arguments and observation statistics it was trained with. ``curve``,
    (every, episodes), measures the learning curve on benchmark seeds into ``out/curve.json``
    (:class:`agents.benchmark.BenchmarkCurve`). Without ``by_mapping``, the task's config without
    its per-mapping refinements (one config for every mapping)."""
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.vec_env import TeleopSB3VecEnv

    if algo not in ("PPO", "SAC"):
        raise ValueError(f"algo must be PPO or SAC, got {algo!r}")
    # A small MLP gains nothing from more threads, and idle torch threads spin on the cores
    # the environment workers need (measured: the workers got a third of a core each).
    torch.set_num_threads(1)
    config = default_config(env_id, algo, by_mapping)
    steps = int(steps or config.pop("total_timesteps", 1_000_000))
    config.pop("total_timesteps", None)
    out = Path(out)
    env_kwargs = env_kwargs or {}
    actions_config = pilot_actions(env_id, by_mapping)
    before = _resumed(resume, env_id, algo, env_kwargs) if resume else None
    if before:
        config, actions_config, env_kwargs = before["config"], before["pilot_actions"], before["env_kwargs"]
    # The batched environment (teleop_env.vector): the n_envs loops step across the cores in this
    # process, the same numbers as SB3's SubprocVecEnv of single environments gave, faster.
    train_env = VecMonitor(TeleopSB3VecEnv(env_id, n_envs, env_kwargs, actions_config))
    train_env.seed(seed)
    eval_env = VecMonitor(TeleopSB3VecEnv(env_id, 1, env_kwargs, actions_config))
    eval_env.seed(seed + 10_000)
    eval_env = VecNormalize(eval_env, training=False, norm_reward=False)
    if before:  # the statistics, weights and optimiser state it was saved with, read as data
        stats = read_normalization(Path(resume) / NORMALIZATION, train_env.observation_space.shape)
        settings = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon")
        venv = VecNormalize(train_env, **{k: stats[k] for k in settings})
        set_normalization(venv, stats)
        model = getattr(sb3, algo)(SB3_POLICY, venv, seed=seed, verbose=0, device="cpu", **config)
        _load_sb3_training(Path(resume), model)
        model.num_timesteps = before["total_timesteps"]  # counts on, as a loaded model's does
        model.set_random_seed(seed)
    else:
        venv = VecNormalize(train_env)
        model = getattr(sb3, algo)(SB3_POLICY, venv, seed=seed, verbose=0, device="cpu", **config)
    history = {"resumed_from": before} if before else {}
    meta = dict(algo=algo, config=config, env_id=env_id, env_kwargs=env_kwargs, pilot_actions=actions_config,
                seed=seed, n_envs=n_envs, command=command, **history)  # fmt: skip
    callbacks = CallbackList([
        EvalCallback(eval_env, n_eval_episodes=3, eval_freq=max(steps // (10 * n_envs), 1000),
                     callback_on_new_best=_SavePilot(out / "best", meta), log_path=str(out / "eval"),
                     callback_after_eval=_EvalReport(), verbose=0),
        _SavePilot(out / "checkpoints", meta, every=max(steps // 5, 1000 * n_envs)),
        _TqdmCallback(steps, disable=not progress),
    ])  # fmt: skip
    if curve is not None:
        from agents.benchmark import BenchmarkCurve

        every, episodes = curve
        run = {"env_id": env_id, "algo": algo if by_mapping else f"{algo}{ONE_CONFIG}", "seed": seed}
        measure = BenchmarkCurve(env_id, env_kwargs, actions_config, every, episodes, out, run)
        callbacks.callbacks.append(measure)
    eval_env.obs_rms = venv.obs_rms  # evaluate with the training statistics
    model.set_logger(_logger(out))
    model.learn(total_timesteps=steps, callback=callbacks, reset_num_timesteps=before is None)
    _save_sb3_weights(out, model, venv)
    _meta(out, **meta, total_timesteps=steps + (before["total_timesteps"] if before else 0))
    venv.close()
    return out


def _resumed(path: str | Path, env_id: str, algo: str, env_kwargs: dict) -> dict[str, Any]:
    """The ``meta.json`` of a pilot to train further, checked against the request."""
    path = Path(path)
    meta = read_meta(path, "sb3")
    if not (path / TRAINING).exists():
        raise ValueError(f"{path / TRAINING} is missing: the pilot flies, but its training cannot go on")
    if (meta.get("env_id"), meta.get("algo")) != (env_id, algo):
        was = f"{meta.get('algo')} pilot of {meta.get('env_id')}"
        raise ValueError(f"{path} is a {was}, not {algo} of {env_id}")
    if env_kwargs and env_kwargs != meta.get("env_kwargs", {}):
        raise ValueError(f"{path} was trained with env kwargs {meta.get('env_kwargs')}, not {env_kwargs}")
    return {**meta, "path": str(path), "pilot_actions": meta.get("pilot_actions") or {},
            "env_kwargs": meta.get("env_kwargs", {})}  # fmt: skip


class SB3Pilot:
    """A trained stable-baselines3 pilot: deterministic actions on normalised observations."""

    kind = "sb3"

    def __init__(self, path: str | Path, env: gym.Env) -> None:
        path = Path(path)
        self.meta = read_meta(path, "sb3")
        if env is None:
            raise ValueError(f"{path}: a stable-baselines3 pilot is rebuilt on its environment's spaces")
        self.actions = _pilot_actions(path, self.meta, env)
        self.norm = read_normalization(path / NORMALIZATION, env.observation_space.shape)
        actions_space = env.action_space if self.actions is None else self.actions.space
        self.policy = _sb3_policy(path, self.meta, env.observation_space, actions_space)
        load_state_dict(self.policy, path / POLICY)
        self.policy.set_training_mode(False)

    def reset(self, seed: int | None = None) -> None:
        if self.actions is not None:
            self.actions.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        obs = normalize_obs(self.norm, np.asarray(observation, dtype=np.float32)[None])
        action, _ = self.policy.predict(obs, deterministic=True)
        if self.actions is None:
            return action[0].astype(np.float32)
        return self.actions(action[0], observation)


# --- behaviour cloning --------------------------------------------------------------------------
def _mlp(n_in: int, n_out: int, hidden: int):
    import torch

    return torch.nn.Sequential(
        torch.nn.Linear(n_in, hidden), torch.nn.ReLU(),
        torch.nn.Linear(hidden, hidden), torch.nn.ReLU(),
        torch.nn.Linear(hidden, n_out), torch.nn.Tanh(),
    )  # fmt: skip


BC_LEAN_RANGE_DEG = 4.0  # the cloned lean spans +/- 4 deg: the lifts' leans, at a scale the loss sees
BC_HISTORY = (1, 1)  # (frames, pilot steps between them) the network sees; (1, 1): the current one
BC_CHUNK = 1  # pilot steps of actions the network plans at once (ACT's action chunk); 1: this step's


def action_chunks(act: np.ndarray, episode: np.ndarray, chunk: int) -> np.ndarray:
    """Each step's action and the ``chunk`` - 1 that follow it in its episode, side by side (the
    episode's last action repeats past its end: the demonstrator holds still)."""
    if chunk == 1:
        return act
    out = np.empty((len(act), chunk * act.shape[1]), act.dtype)
    for e in np.unique(episode):
        rows = np.flatnonzero(episode == e)
        ahead = np.minimum(np.arange(len(rows))[:, None] + np.arange(chunk), len(rows) - 1)
        out[rows] = act[rows][ahead].reshape(len(rows), -1)
    return out


def stack_history(obs: np.ndarray, episode: np.ndarray, frames: int, spacing: int) -> np.ndarray:
    """Each step's observation with those ``spacing``, 2 ``spacing``, ... steps before it in its
    episode, side by side (rows of an episode in time order)."""
    if frames == 1:
        return obs
    out = np.empty((len(obs), frames * obs.shape[1]), obs.dtype)
    lags = spacing * np.arange(frames)
    for e in np.unique(episode):
        rows = np.flatnonzero(episode == e)
        past = np.maximum(np.arange(len(rows))[:, None] - lags, 0)  # an episode starts from a still past
        out[rows] = obs[rows][past].reshape(len(rows), -1)
    return out


def _lean_labels(obs: np.ndarray, act: np.ndarray, episode: np.ndarray, pilots: dict[int, dict],
                 env_id: str | None, lean_range_deg: float) -> np.ndarray:  # fmt: skip
    """The recorded centres of pressure as the leans (normalised to +/- lean_range_deg) that the
    demonstrator's reflex held with them: :func:`~agents.pilot_actions.reflex_lean` on the body
    state and the felt force as a scripted demonstrator sensed them (its postural and task delays,
    its force low-pass; ``pilots`` maps an episode to its sidecar pilot spec)."""
    from agents.pilot_actions import PilotActions, felt_force, reflex_lean
    from agents.scripted import PROFILES, PilotProfile

    env = gym.make(env_id or "teleop/Carry-DCM-v0")
    u = env.unwrapped
    actions = PilotActions(env, reflex=True, lean_range=math.radians(lean_range_deg))
    env.close()
    dt, names = actions.dt, u.observation_names
    lean = np.empty(len(obs))
    for e in np.unique(episode):
        rows = np.flatnonzero(episode == e)
        spec = pilots.get(int(e), {})
        profile = (
            PROFILES.get(spec.get("profile"), PilotProfile()) if spec.get("kind") == "scripted" else None
        )
        n_body = round(profile.postural_delay / dt) if profile else 0
        n_task = round(profile.delay / dt) if profile else 0
        tau = profile.force_tau if profile else actions.force_tau
        o = obs[rows].astype(np.float64)

        def seen(name: str, n: int, o=o) -> np.ndarray:  # what was sensed n pilot steps ago
            x = o[:, names.index(name)]
            return np.concatenate([np.full(min(n, len(x)), x[0]), x[: len(x) - n]]) if n else x

        F, F_slow = seen("F_hmi", n_task), np.empty(len(rows))
        for i in range(len(rows)):
            F_slow[i] = felt_force(F_slow[i - 1] if i else None, F[i], dt, tau)
        p_H = actions.low[0] + (act[rows, 0] + 1.0) / 2.0 * actions.span[0]
        body = [seen(n, n_body) for n in ("theta_H", "theta_H_dot", "h_H")]
        lean[rows] = reflex_lean(p_H, *body, F_slow, actions.m_H)
    return np.clip(lean / actions.lean_range, -1.0, 1.0)


def _demonstrations(dataset: Path, env_id: str | None, successful: bool, lean_range_deg: float | None):
    """Observations, action labels, each row's episode and the episodes kept, from a LeRobot dataset
    read through ``LeRobotDataset`` (see :func:`train_bc`)."""
    from teleop_env.recording import open_dataset, read_sidecar

    meta = read_sidecar(dataset)
    episodes = [
        m["episode_index"]
        for m in meta
        if (env_id is None or m["env_id"] == env_id) and (not successful or m["episode_metrics"]["success"])
    ]
    if not episodes:
        which = "successful episodes" if successful else "episodes"
        raise ValueError(f"{dataset} has no {which} of {env_id}")
    ds = open_dataset(dataset, episodes=episodes)
    hf = ds.hf_dataset.with_format("arrow")  # whole columns: numpy's format converts row by row
    obs, act = (_column(hf, name).astype(np.float32) for name in ("observation.state", "action"))
    for feature, x in (("observation.state", obs), ("action", act)):
        _require_finite(dataset, feature, x, ds.meta.features[feature].get("names"))
    episode = _column(hf, "episode_index")
    if lean_range_deg is not None:
        pilots = {m["episode_index"]: m.get("pilot", {}) for m in meta}
        act[:, 0] = _lean_labels(obs, act, episode, pilots, env_id, lean_range_deg)
    return obs, act, episode, episodes


def _column(hf, name: str) -> np.ndarray:
    """A column of an arrow-formatted dataset as one array (rows x values for a vector feature)."""
    column = hf[name].combine_chunks()
    if hasattr(column, "flatten"):  # a list per row
        return np.asarray(column.flatten().to_numpy(zero_copy_only=False)).reshape(len(column), -1)
    return column.to_numpy(zero_copy_only=False)


def _require_finite(dataset: Path, feature: str, x: np.ndarray, names: list[str] | None) -> None:
    """ValueError naming the dataset, the frames and the columns if ``x`` has NaN or inf values: a
    network fitted to them would be NaN itself, or learn from a broken recording."""
    bad = ~np.isfinite(x)
    if bad.any():
        columns = [names[c] if names else str(c) for c in np.flatnonzero(bad.any(axis=0))]
        frames = f"{int(bad.any(axis=1).sum())} of {len(x)} frames"
        raise ValueError(f"{dataset}: {frames} have NaN or infinite {feature} (columns "
                         f"{', '.join(columns)}); BC trains on finite data only")  # fmt: skip


def _fit_bc(obs: np.ndarray, act: np.ndarray, episode: np.ndarray, hidden: int, lr: float,
            batch_size: int, epochs: int, seed: int, progress: bool, history: tuple[int, int] = BC_HISTORY,
            chunk: int = BC_CHUNK, desc: str = "teleop-train bc"):  # fmt: skip
    """A fresh network fitted to (obs with its ``history``, the next ``chunk`` actions) by
    mean-squared error; returns its checkpoint and each epoch's mean loss (shown on the progress
    bar, and printed at every tenth of the epochs)."""
    import torch

    obs = stack_history(obs, episode, *history)
    act = action_chunks(act, episode, chunk)
    mean, std = obs.mean(0), obs.std(0) + 1e-6
    torch.manual_seed(seed)
    net = _mlp(obs.shape[1], act.shape[1], hidden)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    x, y = torch.from_numpy((obs - mean) / std), torch.from_numpy(np.clip(act, -1, 1))
    loader = torch.utils.data.DataLoader(
        torch.utils.data.TensorDataset(x, y), batch_size=batch_size, shuffle=True
    )
    losses: list[float] = []
    bar = tqdm(range(epochs), desc=desc, unit="epoch", disable=not progress)
    for epoch in bar:
        total = 0.0
        for xb, yb in loader:
            loss = torch.nn.functional.mse_loss(net(xb), yb)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(xb)
        losses.append(total / len(x))
        bar.set_postfix(loss=f"{losses[-1]:.5f}")
        if progress and (epoch + 1) % max(epochs // 10, 1) == 0:
            bar.write(f"{desc}: epoch {epoch + 1}/{epochs}, loss {losses[-1]:.5f}")
    ckpt = {"state_dict": net.state_dict(), "mean": torch.from_numpy(mean), "std": torch.from_numpy(std),
            "hidden": hidden, "history": list(history), "chunk": chunk}  # fmt: skip
    return ckpt, losses


def train_bc(dataset: str | Path, out: str | Path, env_id: str | None = None, epochs: int = 30,
             hidden: int = 256, lr: float = 1e-3, batch_size: int = 256, seed: int = 0,
             successful: bool = True, reflex: bool = True, lean_range_deg: float = BC_LEAN_RANGE_DEG,
             dagger_rounds: int = 0, dagger_episodes: int = 8, workers: int = 1,
             history: tuple[int, int] = BC_HISTORY, chunk: int = BC_CHUNK,
             env_kwargs: dict[str, Any] | None = None, progress: bool = True,
             command: str | None = None) -> Path:  # fmt: skip
    """Behaviour cloning of ``action`` from ``observation.state`` on a LeRobot dataset, read through
    ``LeRobotDataset``; ``env_id`` keeps only that environment's episodes, ``successful`` only those
    the demonstrator succeeded in (the sidecar's episode metrics). With ``reflex``
    the network learns the lean the demonstrator held rather than its centre of pressure, and acts
    through the postural reflex (:class:`~agents.pilot_actions.PilotActions`), as the learned Carry
    pilots do: a cloned centre of pressure, a little off, lets the pilot's own body fall. The
    lean is learned as a fraction of +/- ``lean_range_deg`` (leans beyond are clipped). The
    network sees ``history`` = (frames, spacing): the observation and those ``spacing``, 2
    ``spacing``, ... pilot steps before it, so that it can tell, as the demonstrator does, that the
    robot has held still for a while. With ``chunk`` > 1 it plans that many pilot steps of actions
    at once, as ACT does (Zhao et al. 2023), and flies the temporal ensemble of its plans
    (:class:`BCPilot`): a network that must predict where the demonstrator goes next cannot just
    copy its own state, and one step's mistake is averaged with the plans made before it.

    ``dagger_rounds`` > 0 then runs DAgger on ``env_id`` (:mod:`agents.dagger`): each round the
    pilot flies ``dagger_episodes`` episodes over ``workers`` processes, the scripted expert labels
    what it sees, and the network is refitted on everything so far (``env_kwargs`` make its
    environment)."""
    dataset, out = Path(dataset), Path(out)
    if dagger_rounds < 0 or dagger_episodes < 1:
        raise ValueError(
            f"dagger_rounds must be >= 0 and dagger_episodes >= 1, got {dagger_rounds} and {dagger_episodes}"
        )
    if dagger_rounds and env_id is None:
        raise ValueError("DAgger needs env_id: the environment the pilot is to fly")
    if not (len(history) == 2 and all(isinstance(v, int) and v >= 1 for v in history)):
        raise ValueError(f"history must be (frames >= 1, spacing >= 1) whole numbers, got {history!r}")
    if not (isinstance(chunk, int) and chunk >= 1):
        raise ValueError(f"chunk must be a whole number of pilot steps >= 1, got {chunk!r}")
    frames, spacing = history
    lean_range = lean_range_deg if reflex else None
    obs, act, episode, episodes = _demonstrations(dataset, env_id, successful, lean_range)
    fit = dict(hidden=hidden, lr=lr, batch_size=batch_size, epochs=epochs, seed=seed, progress=progress,
               history=(frames, spacing), chunk=chunk)  # fmt: skip
    ckpt, losses = _fit_bc(obs, act, episode, **fit)
    config = {
        "epochs": epochs,
        "hidden": hidden,
        "lr": lr,
        "batch_size": batch_size,
        "successful": successful,
        "reflex": reflex,
        "lean_range_deg": lean_range,
        "dagger_rounds": dagger_rounds,
        "dagger_episodes": dagger_episodes,
        "history": [frames, spacing],
        "chunk": chunk,
    }
    actions = {"reflex": True, "lean_range_deg": lean_range_deg} if reflex else None
    meta = dict(algo="BC", config=config, dataset=str(dataset), episodes=episodes, frames=len(obs),
                env_id=env_id, seed=seed, command=command, pilot_actions=actions)  # fmt: skip
    _save_bc(out, ckpt, meta, losses)
    if dagger_rounds:
        from agents.dagger import dagger

        dagger(out, env_id, obs, act, episode, rounds=dagger_rounds, episodes=dagger_episodes,
               workers=workers, lean_range_deg=lean_range, fit=fit, meta=meta,
               env_kwargs=env_kwargs or {})  # fmt: skip
    return out


def _save_bc(out: Path, ckpt: dict, meta: dict, losses: list[float]) -> None:
    """Write the BC pilot (every fit, DAgger's too, is saved here), with its loss per epoch."""
    _write_bc_weights(out, ckpt, losses[-1] if losses else None)
    _meta(out, **meta, final_loss=losses[-1] if losses else None, epoch_losses=losses)


def _write_bc_weights(out: Path, ckpt: dict[str, Any], loss: float | None = None) -> None:
    """``bc.pt``: tensors, ints and lists only, so that it loads with ``weights_only=True``;
    ValueError, and nothing written, if the network, its normaliser or the loss is not finite."""
    import torch

    if not (all_finite(*ckpt["state_dict"].values(), ckpt["mean"], ckpt["std"])
            and (loss is None or math.isfinite(loss))):  # fmt: skip
        raise ValueError(f"{out / BC_WEIGHTS}: the fitted network is not finite (final loss {loss}); not "
                         "written. Look for NaN or infinite values in what it was fitted to")  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    torch.save(ckpt, out / BC_WEIGHTS)


class BCPilot:
    """A behaviour-cloned pilot (deterministic). One that plans action chunks flies, each step, the
    mean of what its last ``chunk`` plans said for this step (ACT's temporal ensemble, uniform
    weights)."""

    kind = "bc"

    def __init__(self, path: str | Path, env: gym.Env | None = None) -> None:
        path = Path(path)
        self.actions = _pilot_actions(path, read_meta(path, "bc"), env)
        file = path / BC_WEIGHTS
        ckpt = load_weights(file)
        try:
            self.mean, self.std = ckpt["mean"].numpy(), ckpt["std"].numpy()
            self.frames, self.spacing = (int(v) for v in ckpt["history"])
            self.chunk, hidden, state = int(ckpt["chunk"]), int(ckpt["hidden"]), ckpt["state_dict"]
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise ValueError(f"{file} is not a BC checkpoint ({type(err).__name__}: {err})") from None
        self.past: deque[np.ndarray] = deque(maxlen=(self.frames - 1) * self.spacing + 1)  # oldest first
        self.plans: deque[np.ndarray] = deque(maxlen=self.chunk)  # newest first, (chunk, actions) each
        self.net = _mlp(len(self.mean), ACTION_SIZE * self.chunk, hidden)
        load_state_dict(self.net, file, state)
        self.net.eval()

    def reset(self, seed: int | None = None) -> None:
        self.past.clear()
        self.plans.clear()
        if self.actions is not None:
            self.actions.reset()

    def features(self, observation: np.ndarray) -> np.ndarray:
        """The network's input for this step (the observation and its history, as
        :func:`stack_history` lays them out); remembers the observation."""
        self.past.append(np.asarray(observation, np.float32))
        past = np.stack(self.past)
        return stack_history(past, np.zeros(len(past)), self.frames, self.spacing)[-1]

    def act_on(self, features: np.ndarray, observation: np.ndarray) -> np.ndarray:
        """The action for the network input ``features`` of the step with ``observation``."""
        import torch

        with torch.no_grad():
            x = torch.from_numpy(((features - self.mean) / self.std)[None])
            action = self.net(x)[0].numpy()
        if self.chunk > 1:  # the plan made i steps ago says, for this step, its row i
            self.plans.appendleft(action.reshape(self.chunk, -1))
            action = np.mean([plan[i] for i, plan in enumerate(self.plans)], axis=0)
        return action.astype(np.float32) if self.actions is None else self.actions(action, observation)

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self.act_on(self.features(observation), observation)
