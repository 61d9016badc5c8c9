"""Run pilots on environments and summarise the episode metrics with 95 % confidence intervals."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import scipy.stats

from teleop_env.metrics import METRIC_NAMES

TRACE_KEYS = ("time", "theta_H", "theta_R", "F_hmi", "xi_R", "xi_R_star", "xi_H", "x_R", "h_R")


@dataclass
class Episode:
    env_id: str
    pilot: str
    seed: int
    metrics: dict[str, float]
    trace: dict[str, np.ndarray] = field(default_factory=dict)  # per pilot step, TRACE_KEYS


class Pilot(Protocol):
    """What every pilot offers (agents/: scripted, replayed, learned; a person's device). A pilot
    may also end an episode itself: ``episode_over`` true after an action (a recording played to
    its end, a person's emergency stop)."""

    def reset(self, seed: int | None = None) -> None: ...

    def act(self, observation: np.ndarray) -> np.ndarray: ...


def rollout(env: gym.Env, pilot: Pilot, seed: int, label: str = "", trace: bool = False) -> Episode:
    """One episode of ``pilot`` (named ``label``) on ``env``, reset with ``seed``. The pilot is used
    as it comes: reset it before if it keeps state across episodes."""
    obs, info = env.reset(seed=seed)
    rows = [info] if trace else []
    while True:
        obs, _, terminated, truncated, info = env.step(pilot.act(obs))
        if trace:
            rows.append(info)
        if terminated or truncated or getattr(pilot, "episode_over", False):
            break
    metrics = env.unwrapped.episode_metrics()
    columns = {k: np.array([r[k] for r in rows]) for k in TRACE_KEYS} if trace else {}
    env_id = env.spec.id if env.spec is not None else ""
    return Episode(env_id, label, seed, metrics, columns)


def summarize(episodes: list[Episode]) -> dict[str, dict[str, float]]:
    """Mean and 95 % confidence interval (Student's t) of every metric over the episodes.

    ``completion_time`` is averaged over the successful episodes only (NaN otherwise)."""
    out = {}
    for name in METRIC_NAMES:
        values = np.array([e.metrics[name] for e in episodes], dtype=float)
        values = values[np.isfinite(values)]
        n = len(values)
        if n == 0:
            out[name] = {"mean": math.nan, "ci_low": math.nan, "ci_high": math.nan, "n": 0}
            continue
        mean = float(values.mean())
        half = (
            float(scipy.stats.t.ppf(0.975, n - 1) * values.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
        )
        out[name] = {"mean": mean, "ci_low": mean - half, "ci_high": mean + half, "n": n}
    return out


def rows(results: dict[tuple[str, str], list[Episode]]) -> list[dict[str, Any]]:
    """Flat rows (one per env ID and pilot) of the summaries, for CSV and tables."""
    out = []
    for (env_id, pilot), episodes in results.items():
        row: dict[str, Any] = {"env_id": env_id, "pilot": pilot, "episodes": len(episodes)}
        for name, s in summarize(episodes).items():
            row[name] = s["mean"]
            row[f"{name}_ci95"] = (s["ci_high"] - s["mean"]) if s["n"] > 1 else math.nan
        out.append(row)
    return out


TABLE = (
    ("success", "success", 1.0, ".2f"),
    ("F_hmi_rms", "F rms N", 1.0, ".1f"),
    ("F_hmi_peak", "F peak N", 1.0, ".0f"),
    ("theta_H_max", "lean max deg", 180 / math.pi, ".1f"),
    ("dcm_rmse", "DCM rmse rad", 1.0, ".3f"),
    ("completion_time", "time s", 1.0, ".1f"),
    ("fell", "fell", 1.0, ".2f"),
    ("dropped", "dropped", 1.0, ".2f"),
)


def markdown_table(table_rows: list[dict[str, Any]]) -> str:
    """A markdown table of the main metrics, mean +/- 95 % CI half-width."""
    head = "| env | pilot | n | " + " | ".join(h for _, h, _, _ in TABLE) + " |"
    lines = [head, "|" + "---|" * (3 + len(TABLE))]
    for r in table_rows:
        cells = []
        for key, _, scale, fmt in TABLE:
            mean, ci = r[key] * scale, r[f"{key}_ci95"] * scale
            if not math.isfinite(mean):
                cells.append("-")
            else:
                cells.append(f"{mean:{fmt}}" + (f" ± {ci:{fmt}}" if math.isfinite(ci) else ""))
        lines.append(f"| {r['env_id']} | {r['pilot']} | {r['episodes']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_csv(table_rows: list[dict[str, Any]], path) -> None:
    import csv

    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table_rows[0]))
        writer.writeheader()
        writer.writerows(table_rows)
