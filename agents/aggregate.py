"""Aggregates of learned pilots over training seeds, with rliable (Agarwal et al., NeurIPS 2021):
the interquartile mean (IQM) and mean of the runs' final success with 95 % stratified-bootstrap
intervals, the probability that one mapping's runs beat another's, and learning curves with IQM
bands. Each run's score is its success rate on benchmark seeds (``agents.benchmark``).

Written beside the runs: ``aggregate.json`` and ``aggregate.md`` (environment x algorithm: runs,
IQM [CI], mean [CI], the runs' final successes; then probabilities of improvement between the
mappings of each task), ``learning_curves.png`` and ``final_success.png``.
"""

from __future__ import annotations

import json
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np

REPS = 2000  # bootstrap resamples: intervals stable to about 0.01 at 3-5 runs
SEED = 0  # the bootstrap's own random state, so that the aggregates are reproducible


def _estimates(scores: dict[str, np.ndarray], func) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Point estimates and intervals per key, each key's bootstrap drawn afresh from ``SEED``: the
    same scores give the same interval, whatever else joins the aggregate. rliable's stratified
    bootstrap draws its resamples from numpy's global generator (its ``random_state`` is not
    used), so that generator is seeded here and given back as it was."""
    from rliable import library as rly

    point, interval, state = {}, {}, np.random.get_state()
    try:
        for key, x in scores.items():
            np.random.seed(SEED)
            p, i = rly.get_interval_estimates({key: x}, func, reps=REPS)
            point[key], interval[key] = p[key], i[key]
    finally:
        np.random.set_state(state)
    return point, interval


def _task_and_mapping(env_id: str) -> tuple[str, str]:
    task, _, mapping = env_id.removeprefix("teleop/").removesuffix("-v0").partition("-")
    return task, mapping


def _id_order(env_id: str) -> tuple[int, int, str]:
    """The project's order of tasks and mappings (Carry first, Velocity first)."""
    from teleop_env.mappings import MAPPINGS
    from teleop_env.tasks import TASKS

    task, mapping = _task_and_mapping(env_id)
    tasks, mappings = list(TASKS), list(MAPPINGS)
    rank = lambda names, name: names.index(name) if name in names else len(names)  # noqa: E731
    return rank(tasks, task), rank(mappings, mapping), env_id


def final_scores(curves: dict[str, Any]) -> dict[str, np.ndarray]:
    """``"ID algo"`` -> the runs' final success, as rliable's (runs x 1 task) matrix."""
    return {
        f"{env_id} {algo}": np.array([[run["success"][-1]] for run in runs.values()])
        for env_id, by_algo in curves.items()
        for algo, runs in by_algo.items()
    }


def summary(curves: dict[str, Any]) -> dict[str, Any]:
    """IQM and mean with intervals per ID and algorithm, and probabilities of improvement between
    the mappings of a task trained with the same algorithm."""
    from rliable import metrics

    scores = final_scores(curves)
    both = lambda x: np.array([metrics.aggregate_iqm(x), metrics.aggregate_mean(x)])  # noqa: E731
    point, interval = _estimates(scores, both)
    rows = []
    for key, x in scores.items():
        env_id, algo = key.split(" ")
        rows.append(
            {
                "env_id": env_id,
                "algo": algo,
                "runs": len(x),
                "final_success": x[:, 0].tolist(),
                "iqm": float(point[key][0]),
                "iqm_ci": interval[key][:, 0].tolist(),
                "mean": float(point[key][1]),
                "mean_ci": interval[key][:, 1].tolist(),
            }
        )
    groups: dict[tuple[str, str], list[str]] = {}
    for key in scores:
        env_id, algo = key.split(" ")
        groups.setdefault((_task_and_mapping(env_id)[0], algo), []).append(key)
    pairs = {
        f"{x} > {y}": (scores[x], scores[y]) for keys in groups.values() for x, y in combinations(keys, 2)
    }
    improvement = []
    if pairs:
        p_point, p_interval = _estimates(pairs, metrics.probability_of_improvement)
        for name in pairs:
            improvement.append(
                {"pair": name, "p": float(p_point[name]), "ci": p_interval[name][:, 0].tolist()}
            )
    return {
        "rows": rows,
        "probability_of_improvement": improvement,
        "bootstrap": {"reps": REPS, "seed": SEED},
    }


def curve_bands(runs: dict[str, dict[str, list[float]]]) -> dict[str, list[float]]:
    """The IQM of the runs' success at each step that every run measured, with its interval."""
    common = sorted(set.intersection(*(set(r["steps"]) for r in runs.values())))
    at = {s: np.array([[r["success"][r["steps"].index(s)]] for r in runs.values()]) for s in common}
    from rliable import metrics

    point, interval = _estimates({str(s): x for s, x in at.items()}, metrics.aggregate_iqm)
    return {
        "steps": common,
        "iqm": [float(point[str(s)]) for s in common],
        "low": [float(interval[str(s)][0]) for s in common],
        "high": [float(interval[str(s)][1]) for s in common],
    }


def pivot(result: dict[str, Any]) -> list[str]:
    """The IQM table as task and mapping x algorithm: ``IQM [CI] (runs)`` per cell, ``-`` where
    an algorithm has no runs on the ID."""
    algos = sorted({r["algo"] for r in result["rows"]})
    cells = {(r["env_id"], r["algo"]): r for r in result["rows"]}
    order = sorted({r["env_id"] for r in result["rows"]}, key=_id_order)
    lines = [
        "| task | mapping | " + " | ".join(f"{a} IQM [95 % CI] (runs)" for a in algos) + " |",
        "|---|---|" + "---|" * len(algos),
    ]
    for env_id in order:
        row = [
            f"{c['iqm']:.2f} [{c['iqm_ci'][0]:.2f}, {c['iqm_ci'][1]:.2f}] ({c['runs']})"
            if (c := cells.get((env_id, a)))
            else "-"
            for a in algos
        ]
        lines.append("| " + " | ".join([*_task_and_mapping(env_id), *row]) + " |")
    return lines


def markdown(result: dict[str, Any]) -> str:
    lines = [
        *pivot(result),
        "",
        "| env | algo | runs | IQM success [95 % CI] | mean success [95 % CI] | final success per run |",
        "|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        runs = ", ".join(f"{v:.2f}" for v in r["final_success"])
        lines.append(
            f"| {r['env_id']} | {r['algo']} | {r['runs']} | {r['iqm']:.2f} [{r['iqm_ci'][0]:.2f}, "
            f"{r['iqm_ci'][1]:.2f}] | {r['mean']:.2f} [{r['mean_ci'][0]:.2f}, {r['mean_ci'][1]:.2f}] "
            f"| {runs} |"
        )
    if result["probability_of_improvement"]:
        lines += ["", "| probability of improvement | P [95 % CI] |", "|---|---|"]
        for p in result["probability_of_improvement"]:
            lines.append(f"| {p['pair']} | {p['p']:.2f} [{p['ci'][0]:.2f}, {p['ci'][1]:.2f}] |")
    return "\n".join(lines) + "\n"


def plot(curves: dict[str, Any], result: dict[str, Any], out: Path) -> list[Path]:
    """``learning_curves.png`` (a panel per task and algorithm with learning curves: each
    mapping's IQM with its band, the runs faint; BC's one-point curves are in the other figure
    only) and ``final_success.png`` (IQM with its
    interval per ID and algorithm)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    learning = {
        (env_id, algo): runs
        for env_id, by_algo in curves.items()
        for algo, runs in by_algo.items()
        if any(len(r["steps"]) > 1 for r in runs.values())
    }
    ranked = sorted({(_id_order(e)[0], _task_and_mapping(e)[0], a) for e, a in learning})
    panels = [(task, algo) for _, task, algo in ranked] or [("none", "")]
    mappings = sorted({_task_and_mapping(e)[1] for e in curves})
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4), squeeze=False)
    for ax, (task, algo) in zip(axes[0], panels, strict=True):
        for (env_id, run_algo), runs in learning.items():
            if (_task_and_mapping(env_id)[0], run_algo) != (task, algo):
                continue
            mapping = _task_and_mapping(env_id)[1]
            color, band = f"C{mappings.index(mapping)}", curve_bands(runs)
            ax.plot(band["steps"], band["iqm"], color=color, label=f"{mapping} ({len(runs)} runs)")
            ax.fill_between(band["steps"], band["low"], band["high"], color=color, alpha=0.15)
            for run in runs.values():
                ax.plot(run["steps"], run["success"], color=color, alpha=0.25, lw=0.8)
        ax.set(
            title=f"{task} {algo}" if learning else "no learning curves (one-point runs: final_success.png)",
            xlabel="training timesteps",
            ylabel="success on benchmark seeds (IQM)",
            ylim=(-0.03, 1.03),
        )
        if learning:
            ax.legend(fontsize=8)
    fig.tight_layout()
    paths = [out / "learning_curves.png", out / "final_success.png"]
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)
    rows = result["rows"]
    fig, ax = plt.subplots(figsize=(6, 0.45 * len(rows) + 1.2))
    y = np.arange(len(rows))
    iqm = np.array([r["iqm"] for r in rows])
    err = np.array([[r["iqm"] - r["iqm_ci"][0], r["iqm_ci"][1] - r["iqm"]] for r in rows]).T
    ax.errorbar(iqm, y, xerr=err, fmt="o", capsize=3)
    ax.set_yticks(
        y, [f"{r['env_id'].removeprefix('teleop/')} {r['algo']} ({r['runs']})" for r in rows], fontsize=8
    )
    ax.set(xlabel="final success, IQM over training seeds [95 % CI]", xlim=(-0.03, 1.03))
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)
    return paths


def write(curves: dict[str, Any], out: str | Path) -> dict[str, Any]:
    """The aggregates of ``curves`` (ID -> algorithm -> seed -> curve) written into ``out``."""
    out = Path(out)
    result = summary(curves)
    (out / "aggregate.json").write_text(json.dumps(result, indent=1))
    (out / "aggregate.md").write_text(markdown(result))
    plot(curves, result, out)
    return result
