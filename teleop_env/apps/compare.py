"""``teleop-compare``: run pilots on every mapping of a task and compare the mappings, with a
markdown table, a CSV and plots like the paper's figures:

- ``effort_lean.png``: the haptic force on the pilot and their lean over time, Manual against DCM;
- ``dcm_tracking.png``: the DCM tracking error xi_R - xi_R* - xi_H over time, DCM against Velocity;
- ``metrics.png``: bar charts of the metrics per mapping and pilot, with 95 % confidence intervals.

``--sweep NAME=V1,V2,...`` repeats it over the values of an environment keyword or of the pilot and
writes a table and a figure per metric against the value instead (``teleop_env/apps/sweep.py``).
The episodes use the benchmark seeds unless ``--first-seed`` says otherwise (``teleop_env/seeds.py``).

    teleop-compare --task Carry --pilots scripted:expert,scripted:novice --seeds 10 --out out/compare
    teleop-compare --task Carry --sweep payload_mass=0.5,1.5,2.5 --seeds 20 --out out/sweep_payload
    teleop-compare --task Carry --seeds 1 --video out/compare/videos   # one video per mapping

``--video DIR`` writes each episode's video as ``teleop-eval --video`` does.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from agents.factory import SPECS
from teleop_env import parallel, seeds
from teleop_env.apps import outputs
from teleop_env.seeds import describe

PLOT_METRICS = (
    ("success", "success rate", 1.0),
    ("F_hmi_rms", "pilot effort: RMS |F_HMI| (N)", 1.0),
    ("theta_H_max", "max pilot lean (deg)", 180 / math.pi),
    ("dcm_rmse", "DCM tracking RMSE (rad)", 1.0),
)


def plot_traces(episodes: dict[str, object], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    if "Manual" in episodes and "DCM" in episodes:
        fig, (ax_f, ax_l) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        for mapping, color in (("Manual", "tab:red"), ("DCM", "tab:blue")):
            tr = episodes[mapping].trace
            ax_f.plot(tr["time"], tr["F_hmi"], color=color, label=mapping)
            ax_l.plot(tr["time"], [math.degrees(v) for v in tr["theta_H"]], color=color, label=mapping)
        ax_f.set_ylabel("F_HMI on the pilot (N)")
        ax_l.set_ylabel("pilot lean theta_H (deg)")
        ax_l.set_xlabel("time (s)")
        ax_f.legend()
        ax_f.set_title("Pilot effort and lean carrying 2.5 kg: Manual vs DCM")
        fig.tight_layout()
        written.append(out / "effort_lean.png")
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)
    if "DCM" in episodes and "Velocity" in episodes:
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for mapping, color in (("Velocity", "tab:red"), ("DCM", "tab:blue")):
            tr = episodes[mapping].trace
            err = tr["xi_R"] - tr["xi_R_star"] - tr["xi_H"]
            ax.plot(tr["time"], err, color=color, label=mapping)
        ax.set_ylabel("xi_R - xi_R* - xi_H (rad)")
        ax.set_xlabel("time (s)")
        ax.set_title("DCM tracking: DCM vs Velocity")
        ax.legend()
        fig.tight_layout()
        written.append(out / "dcm_tracking.png")
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)
    return written


def plot_bars(table: list[dict], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    pilots = sorted({r["pilot"] for r in table})
    mappings = list(dict.fromkeys(r["env_id"].split("-")[1] for r in table))
    fig, axes = plt.subplots(1, len(PLOT_METRICS), figsize=(4 * len(PLOT_METRICS), 3.4))
    width = 0.8 / len(pilots)
    for ax, (key, label, scale) in zip(axes, PLOT_METRICS, strict=True):
        for i, pilot in enumerate(pilots):
            rs = {r["env_id"].split("-")[1]: r for r in table if r["pilot"] == pilot}
            means = np.array([rs[m][key] * scale if m in rs else np.nan for m in mappings])
            low = np.array([rs[m][f"{key}_ci_low"] * scale if m in rs else np.nan for m in mappings])
            high = np.array([rs[m][f"{key}_ci_high"] * scale if m in rs else np.nan for m in mappings])
            # Asymmetric bars from the interval itself (inside the metric's domain); none without one.
            yerr = np.clip(np.nan_to_num(np.vstack([means - low, high - means])), 0.0, None)
            x = np.arange(len(mappings)) + (i - (len(pilots) - 1) / 2) * width
            ax.bar(x, means, width, yerr=yerr.tolist(), capsize=3, label=pilot)
        ax.set_xticks(range(len(mappings)), mappings)
        ax.set_title(label, fontsize=9)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = out / "metrics.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def resolve(pilot: str, task: str, mapping: str) -> str:
    """A pilot spec for one mapping: ``{task}`` and ``{mapping}`` become their lower-case names, so
    that ``sb3:agents/zoo/ppo_{task}_{mapping}`` names the PPO pilot trained on each mapping."""
    return pilot.replace("{task}", task.lower()).replace("{mapping}", mapping.lower())


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-compare", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("--task", default="Carry", help="task to compare the mappings on (default: %(default)s)")
    p.add_argument(
        "--pilots", default=None,
        help=f"comma-separated pilots: {SPECS} (default: scripted:expert); {{task}} and {{mapping}} in a "
        "spec become the task's and the mapping's lower-case names "
        "(e.g. sb3:agents/zoo/ppo_{task}_{mapping})",
    )  # fmt: skip
    p.add_argument("--mappings", default=None, help="comma-separated mappings (default: all)")
    seeds.add_arguments(p, 5)
    p.add_argument("--kwargs", help="JSON of environment keyword arguments, for every episode")
    p.add_argument(
        "--sweep", metavar="NAME=V1,V2,...",
        help="repeat the comparison for each value of an environment keyword (JSON numbers, e.g. "
        "payload_mass=0.5,1.5,2.5 or K_fb=0,0.5,1) or of the pilot (pilot=scripted:expert,scripted:novice); "
        "writes sweep.md, sweep.csv, sweep.json and a figure per metric against the value",
    )  # fmt: skip
    p.add_argument(
        "--out", default="out/compare", help="folder for the table, CSV and plots (default: %(default)s)"
    )
    p.add_argument("--video", metavar="DIR", help="write every episode's video in this folder (no --sweep)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parallel.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from agents.factory import parse_spec
    from teleop_env.apps import sweep as sweeps
    from teleop_env.mappings import MAPPINGS
    from teleop_env.tasks import TASKS

    try:
        if args.task not in TASKS:
            raise ValueError(f"--task must be one of {sorted(TASKS)}, got {args.task!r}")
        mappings = args.mappings.split(",") if args.mappings else list(MAPPINGS)
        bad = [m for m in mappings if m not in MAPPINGS]
        if bad:
            raise ValueError(f"unknown mappings {bad}; known: {sorted(MAPPINGS)}")
        seed_list = seeds.select(args.seeds, args.first_seed)
        kwargs = json.loads(args.kwargs) if args.kwargs else {}
        if not isinstance(kwargs, dict):
            raise ValueError(f"--kwargs must be a JSON object, got {args.kwargs!r}")
        sweep = sweeps.parse(args.sweep) if args.sweep else None
        if sweep is not None and args.video is not None:
            raise ValueError("--video writes the episodes of one comparison: run it without --sweep")
        if sweep is not None and sweep.over_pilots and args.pilots is not None:
            raise ValueError("give the pilots either in --pilots or in --sweep pilot=..., not both")
        pilots = list(sweep.values) if sweep is not None and sweep.over_pilots else (
            args.pilots or "scripted:expert").split(",")  # fmt: skip
        for pl in pilots:
            for m in mappings:  # a templated pilot names a folder per mapping
                parse_spec(resolve(pl, args.task, m))
        env_id = f"teleop/{args.task}-{mappings[0]}-v0"
        if sweep is not None:
            sweeps.validate(sweep, env_id, kwargs)
        elif kwargs:
            sweeps.check_kwargs(env_id, kwargs, "--kwargs")
        out = outputs.folder(args.out, "--out")
        videos = outputs.folder(args.video, "--video") if args.video is not None else None
    except (ValueError, json.JSONDecodeError) as err:
        print(f"teleop-compare: {err}", file=sys.stderr)
        return 2
    command = " ".join(["teleop-compare", *(sys.argv[1:] if argv is None else argv)])
    try:  # a pilot whose weights do not load fails in its first episode, in one line too
        if sweep is not None:
            return sweeps.run(args, sweep, mappings, pilots, seed_list, kwargs, out, command)
        return run_compare(args, mappings, pilots, seed_list, kwargs, out, command, videos)
    except ValueError as err:
        print(f"teleop-compare: {err}", file=sys.stderr)
        return 2


def run_compare(args: argparse.Namespace, mappings: list[str], pilots: list[str], seed_list: list[int],
                kwargs: dict, out: Path, command: str, videos: Path | None = None) -> int:  # fmt: skip
    from teleop_env.apps.jobs import run_episode
    from teleop_env.evaluation import markdown_table, rows, write_csv
    from teleop_env.recording import git_commit

    commit = git_commit()  # the code the episodes run, read before they do
    # The first pilot's first episode on each mapping keeps its trace, for the plots.
    def video(env_id: str, pilot: str, seed: int) -> str | None:
        return None if videos is None else str(outputs.episode_video(videos, env_id, pilot, seed))

    jobs = [
        (f"teleop/{args.task}-{m}-v0", resolve(pl, args.task, m), s, kwargs,
         s == seed_list[0] and pl == pilots[0], video(f"teleop/{args.task}-{m}-v0", pl, s))
        for m in mappings for pl in pilots for s in seed_list
    ]  # fmt: skip
    names = [pl for _ in mappings for pl in pilots for _ in seed_list]
    results: dict = {}
    traces: dict = {}
    episodes = parallel.imap(run_episode, jobs, workers=args.workers, ray=args.ray,
                             desc="teleop-compare", progress=not args.no_progress)  # fmt: skip
    for name, ep in zip(names, episodes, strict=True):
        ep.pilot = name  # a templated pilot is one pilot across the mappings
        results.setdefault((ep.env_id, ep.pilot), []).append(ep)
        if ep.trace:
            traces[ep.env_id.split("-")[1]] = ep
    table = rows(results)
    md = markdown_table(table)
    header = f"`{command}` at commit {commit}, {describe(seed_list)}; mean [95 % CI]"
    (out / "compare.md").write_text(f"{header}\n\n{md}\n")
    write_csv(table, out / "compare.csv")
    plots = [*plot_traces(traces, out), plot_bars(table, out)]
    print(md)
    print(f"wrote {out / 'compare.md'}, {out / 'compare.csv'} and " + ", ".join(str(p) for p in plots))
    if videos is not None:
        print(f"wrote {len(jobs)} episode video(s) to {videos}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
