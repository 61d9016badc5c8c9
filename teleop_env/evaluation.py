"""Run pilots on environments and summarise the episode metrics with 95 % confidence intervals.

Intervals (``summarize``), each kept inside the range its metric can take (``metrics.DOMAINS``):

- **proportions** (``metrics.PROPORTIONS``: success, fell, dropped, 0 or 1 per episode): the Wilson
  score interval. It stays in [0, 1] and keeps a width at 0/n and n/n (at n = 4, 4/4 successes
  give [0.51, 1.00], not the t interval's 1.00 +/- 0.00; at n = 3, 2/3 give [0.21, 0.94], not
  0.67 +/- 1.43).
- **every other metric**: Student's t interval of the mean, clipped to the metric's domain (all
  are >= 0; fractions <= 1), so that a duration's interval never reaches below 0 s. The t interval
  rather than a bootstrap one because the bootstrap's percentile interval is too narrow at the
  handful of episodes the tools are often run with (at n = 3 it spans only the 10 distinct means of
  resamples), while t's grows as it should. With one episode there is no interval (NaN).

``completion_time`` is summarised over the successful episodes only: its ``n`` is the number of
successes, shown beside it in the table. The table prints ``mean [low, high]``; CSV rows carry
``<metric>``, ``<metric>_ci_low``, ``<metric>_ci_high`` and ``<metric>_n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from scipy.special import ndtri, stdtrit

from teleop_env.metrics import DOMAINS, METRIC_NAMES, PROPORTIONS

CONFIDENCE = 0.95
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


def wilson(k: float, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n`` (Wilson 1927): inside [0, 1] for every k and
    n >= 1, and not degenerate at k = 0 or k = n, where the normal approximation gives width 0."""
    if n < 1:
        return math.nan, math.nan
    z = float(ndtri(0.5 + confidence / 2))
    p, z2 = k / n, z * z / n
    centre = (p + z2 / 2) / (1 + z2)
    half = z / (1 + z2) * math.sqrt(p * (1 - p) / n + z2 / (4 * n))
    # Exactly p at k = 0 or n, where rounding would put the bound a hair on the wrong side.
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def t_interval(values: np.ndarray, domain: tuple[float, float] = (-math.inf, math.inf),
               confidence: float = CONFIDENCE) -> tuple[float, float]:  # fmt: skip
    """Student's t interval of the mean of ``values``, clipped to ``domain`` (NaN for n < 2)."""
    n = len(values)
    if n < 2:
        return math.nan, math.nan
    mean = float(values.mean())
    half = float(stdtrit(n - 1, 0.5 + confidence / 2) * values.std(ddof=1) / math.sqrt(n))
    return max(domain[0], mean - half), min(domain[1], mean + half)


def summarize(episodes: list[Episode]) -> dict[str, dict[str, Any]]:
    """Per metric: ``n``, ``mean``, ``ci_low``, ``ci_high`` (95 %) and the interval's ``method``
    (``"wilson"`` for the proportions of ``metrics.PROPORTIONS``, ``"t"`` for the others; see the
    module docstring). ``completion_time`` is averaged over the successful episodes only, so its
    ``n`` is the number of successes (and its mean NaN without one)."""
    out = {}
    for name in METRIC_NAMES:
        values = np.array([e.metrics[name] for e in episodes], dtype=float)
        values = values[np.isfinite(values)]
        n = len(values)
        method = "wilson" if name in PROPORTIONS else "t"
        mean = float(values.mean()) if n else math.nan
        if method == "wilson":
            low, high = wilson(float(values.sum()), n)
        else:
            low, high = t_interval(values, DOMAINS[name])
        out[name] = {"n": n, "mean": mean, "ci_low": low, "ci_high": high, "method": method}
    return out


def row(env_id: str, pilot: str, episodes: list[Episode]) -> dict[str, Any]:
    """One flat row of ``summarize``: ``episodes``, then per metric ``<name>`` (the mean),
    ``<name>_ci_low``, ``<name>_ci_high`` and ``<name>_n``."""
    out: dict[str, Any] = {"env_id": env_id, "pilot": pilot, "episodes": len(episodes)}
    if episodes:
        out["seeds"] = f"{min(e.seed for e in episodes)}-{max(e.seed for e in episodes)}"
    for name, s in summarize(episodes).items():
        out[name] = s["mean"]
        out[f"{name}_ci_low"], out[f"{name}_ci_high"], out[f"{name}_n"] = s["ci_low"], s["ci_high"], s["n"]
    return out


def rows(results: dict[tuple[str, str], list[Episode]]) -> list[dict[str, Any]]:
    """Flat rows (one per env ID and pilot) of the summaries, for CSV and tables."""
    return [row(env_id, pilot, episodes) for (env_id, pilot), episodes in results.items()]


TABLE = (
    ("success", "success", 1.0, ".2f"),
    ("F_hmi_rms", "F rms N", 1.0, ".1f"),
    ("F_hmi_peak", "F peak N", 1.0, ".0f"),
    ("theta_H_max", "lean max deg", 180 / math.pi, ".1f"),
    ("dcm_rmse", "DCM rmse rad", 1.0, ".3f"),
    ("completion_time", "time s (n)", 1.0, ".1f"),
    ("fell", "fell", 1.0, ".2f"),
    ("dropped", "dropped", 1.0, ".2f"),
)
"""The table's columns: metric, header, scale (rad -> deg), format."""


def cell(r: dict[str, Any], key: str, scale: float = 1.0, fmt: str = ".2f") -> str:
    """``mean [ci_low, ci_high]`` of one metric of a row (the mean alone when n < 2)."""
    mean, low, high = (r[k] * scale for k in (key, f"{key}_ci_low", f"{key}_ci_high"))
    if not math.isfinite(mean):
        return "-"
    if math.isfinite(low) and math.isfinite(high):
        return f"{mean:{fmt}} [{low:{fmt}}, {high:{fmt}}]"
    return f"{mean:{fmt}}"


KEY_COLUMNS = (("env_id", "env"), ("pilot", "pilot"))


def markdown_table(table_rows: list[dict[str, Any]], columns: tuple[tuple[str, str], ...] = KEY_COLUMNS
                   ) -> str:  # fmt: skip
    """A markdown table of the main metrics, ``mean [95 % CI low, high]``, led by ``columns`` (row
    key, header) and the number of episodes; the completion time also gives its own n (successes)."""
    head = "| " + " | ".join(h for _, h in columns) + " | n | " + " | ".join(h for _, h, _, _ in TABLE) + " |"
    lines = [head, "|" + "---|" * (len(columns) + 1 + len(TABLE))]
    for r in table_rows:
        cells = [str(r[k]) for k, _ in columns] + [str(r["episodes"])]
        for key, _, scale, fmt in TABLE:
            text = cell(r, key, scale, fmt)
            cells.append(f"{text} ({r[f'{key}_n']})" if key == "completion_time" else text)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_csv(table_rows: list[dict[str, Any]], path) -> None:
    import csv

    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table_rows[0]))
        writer.writeheader()
        writer.writerows(table_rows)
