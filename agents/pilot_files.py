"""The files of a trained pilot's folder: data only, never code.

A pilot folder holds ``meta.json`` (algorithm, config, environment, pilot actions, commit and
``"format": 2``) and its weights, which load without unpickling anything:

- stable-baselines3 (PPO, SAC): ``policy.pt``, the policy's state dict; ``vecnormalize.json``,
  the observation (and return) statistics of its ``VecNormalize``; ``training.pt``, the optimiser
  state a resumed training continues from (not needed to fly). The policy is rebuilt from
  ``meta.json`` on the spaces of the environment it flies in.
- behaviour cloning (BC): ``bc.pt``, the network's state dict with its input normaliser as tensors.

The ``.pt`` files load through ``torch.load(weights_only=True)``, which refuses anything but
tensors and plain containers. Format 1 (``model.zip``, ``vecnormalize.pkl``, a ``bc.pt`` with
numpy arrays) was pickled, so that a crafted file could run code when loaded; it is refused, and
``python -m agents.convert PATH`` converts a folder one trusts (:mod:`agents.convert`).

This module imports neither torch nor stable-baselines3 at import: the console apps check pilot
folders with it before starting any worker.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

PILOT_FORMAT = 2
ALGOS = {"PPO": "sb3", "SAC": "sb3", "BC": "bc"}  # algorithm -> the pilot kind that flies it
META, POLICY, TRAINING, NORMALIZATION, BC_WEIGHTS = (
    "meta.json", "policy.pt", "training.pt", "vecnormalize.json", "bc.pt"
)  # fmt: skip
WEIGHTS = {"sb3": (POLICY, NORMALIZATION), "bc": (BC_WEIGHTS,)}  # what a pilot needs to fly
LEGACY = ("model.zip", "vecnormalize.pkl", "bc.pt")  # format 1's pickled files


def read_json(file: Path) -> Any:
    """A JSON file's content; ValueError naming the file if it is missing or not JSON."""
    try:
        return json.loads(file.read_text())
    except FileNotFoundError:
        raise ValueError(f"{file} is missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{file} is not valid JSON ({err})") from None


def read_meta(path: str | Path, kind: str) -> dict[str, Any]:
    """The ``meta.json`` of the ``kind`` ("sb3" or "bc") pilot at ``path``, checked: its
    algorithm flies as ``kind``, it is of the current format and the files it needs to fly are
    there. One-line ValueError naming the file otherwise."""
    path = Path(path)
    file = path / META
    if not file.exists():
        raise ValueError(f"{file} is missing: {path} is not a pilot folder")
    meta = read_json(file)
    if not isinstance(meta, dict):
        raise ValueError(f"{file} must hold a JSON object, not {type(meta).__name__}")
    algo = meta.get("algo")
    if algo not in ALGOS:
        raise ValueError(f"{file}: unknown algo {algo!r}; pilots are {', '.join(ALGOS)}")
    if ALGOS[algo] != kind:
        raise ValueError(f"{file}: a {algo} pilot, which flies as {ALGOS[algo]}:{path}, not {kind}:{path}")
    if meta.get("format") != PILOT_FORMAT:
        pickles = [name for name in LEGACY if (path / name).exists()]
        what = f"its {', '.join(pickles)} are pickles, which can run code when loaded" if pickles else (
            f"no \"format\": {PILOT_FORMAT}")  # fmt: skip
        raise ValueError(
            f"{file}: an old-format pilot ({what}); not loaded. If you trust where it came from, "
            f"convert it once: python -m agents.convert {path}"
        )
    for name in WEIGHTS[kind]:
        if not (path / name).exists():
            raise ValueError(f"{path / name} is missing: the {algo} pilot cannot fly without it")
    return meta


def load_weights(file: Path) -> Any:
    """What ``torch.save`` wrote to ``file``, as long as it is tensors in plain containers
    (``weights_only=True``); ValueError naming the file otherwise."""
    import torch

    if not file.exists():
        raise ValueError(f"{file} is missing")
    try:
        return torch.load(file, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises several types, and each means: not plain weights
        # torch's message advises weights_only=False; keep only what it found in the file.
        text = str(err)
        found = re.search(r"WeightsUnpickler error:\s*(.+?)(?:\s+Please use|\n\n|$)", text, re.S)
        reason = found.group(1) if found else (text.strip().splitlines() or [type(err).__name__])[0]
        reason = " ".join(reason.split())
        raise ValueError(f"{file} does not load as plain weights (weights_only=True: {reason})") from None


def load_state_dict(module, file: Path, state: Any | None = None) -> None:
    """Load the state dict in ``file`` (or ``state``, read from it) into ``module``; ValueError
    naming the file if it does not fit."""
    state = load_weights(file) if state is None else state
    try:
        module.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError, KeyError) as err:
        first = str(err).strip().splitlines()[0]
        raise ValueError(f"{file} does not fit the network its meta.json describes: {first}") from None


def all_finite(*tensors) -> bool:
    """Whether every value of the torch tensors is finite."""
    return all(bool(t.isfinite().all()) for t in tensors)


# --- stable-baselines3's observation statistics --------------------------------------------------
def _rms(stats) -> dict[str, Any]:
    return {"mean": np.asarray(stats.mean).tolist(), "var": np.asarray(stats.var).tolist(),
            "count": float(stats.count)}  # fmt: skip


def write_normalization(file: Path, venv) -> None:
    """The statistics and settings of the ``VecNormalize`` ``venv`` as JSON (Python writes floats
    that read back to the same bits)."""
    data = {key: getattr(venv, key) for key in ("norm_obs", "norm_reward", "clip_obs", "clip_reward",
                                                 "gamma", "epsilon")}  # fmt: skip
    data.update(obs_rms=_rms(venv.obs_rms), ret_rms=_rms(venv.ret_rms))
    file.write_text(json.dumps(data, indent=1))


def read_normalization(file: Path, shape: tuple[int, ...] | None = None) -> dict[str, Any]:
    """:func:`write_normalization`'s JSON, with the statistics as float64 arrays; ValueError naming
    the file if something is missing or not finite, or if the observations are not of ``shape``."""
    data = read_json(file)
    try:
        out = {key: data[key] for key in ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma",
                                          "epsilon")}  # fmt: skip
        for name in ("obs_rms", "ret_rms"):
            out[name] = {k: np.asarray(data[name][k], np.float64) for k in ("mean", "var", "count")}
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(f"{file} is not VecNormalize statistics ({type(err).__name__}: {err})") from None
    numbers = [out["clip_obs"], out["clip_reward"], out["gamma"], out["epsilon"]]
    stats = [a for rms in (out["obs_rms"], out["ret_rms"]) for a in rms.values()]
    if not (all(isinstance(v, int | float) and math.isfinite(v) for v in numbers)
            and all(np.isfinite(a).all() for a in stats) and (out["obs_rms"]["var"] >= 0).all()):  # fmt: skip
        raise ValueError(f"{file} has statistics that are not finite numbers (or a negative variance)")
    mean_shape = out["obs_rms"]["mean"].shape
    if mean_shape != out["obs_rms"]["var"].shape or (shape is not None and mean_shape != tuple(shape)):
        raise ValueError(f"{file}: statistics of observations of shape {mean_shape} (var "
                         f"{out['obs_rms']['var'].shape}), not of the environment's {shape}")  # fmt: skip
    return out


def set_normalization(venv, stats: dict[str, Any]) -> None:
    """Give the ``VecNormalize`` ``venv`` the statistics :func:`read_normalization` read."""
    for name in ("obs_rms", "ret_rms"):
        rms = getattr(venv, name)
        rms.mean, rms.var, rms.count = stats[name]["mean"], stats[name]["var"], float(stats[name]["count"])


def normalize_obs(stats: dict[str, Any], obs: np.ndarray) -> np.ndarray:
    """The observation as ``VecNormalize.normalize_obs`` with these statistics gives it (the same
    operations, so the same bits)."""
    if not stats["norm_obs"]:
        return obs
    rms, clip = stats["obs_rms"], stats["clip_obs"]
    normalized = np.clip((obs - rms["mean"]) / np.sqrt(rms["var"] + stats["epsilon"]), -clip, clip)
    return normalized.astype(np.float32)
