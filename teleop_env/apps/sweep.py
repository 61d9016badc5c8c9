"""``teleop-compare --sweep NAME=V1,V2,...``: the comparison repeated over the values of one
environment keyword (``payload_mass=0.5,1.0,1.5``, ``latency=0.01,0.03``, ``K_fb=0,0.5,1``) or of
the pilot (``pilot=scripted:expert,scripted:novice``). It writes ``sweep.md``, ``sweep.csv`` (one
row per mapping, pilot and value, with n and 95 % intervals), ``sweep.json`` (the rows and every
episode with its keyword arguments), a figure per metric against the value (``sweep_<metric>.png``,
one line per mapping, the intervals shaded, or as error bars for proportions) and four of them in
one (``sweep.png``)."""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from teleop_env.metrics import PROPORTIONS
from teleop_env.params import FIELD_GROUP

EXTRA_KEYWORDS = ("payload_mass", "duration", "lean_limit_deg", "auto_trigger")
"""TeleopEnv's keywords that are not parameter fields but may be swept."""
PILOT = "pilot"

SWEEP_METRICS = (
    ("success", "success rate", 1.0),
    ("F_hmi_rms", "pilot effort: RMS |F_HMI| (N)", 1.0),
    ("theta_H_max", "max pilot lean (deg)", 180 / math.pi),
    ("dcm_rmse", "DCM tracking RMSE (rad)", 1.0),
    ("F_hmi_peak", "peak |F_HMI| (N)", 1.0),
    ("fell", "fall rate", 1.0),
)
"""The metrics drawn against the swept value: key, axis label, scale (rad -> deg)."""


@dataclass(frozen=True)
class Sweep:
    name: str  # a TeleopEnv keyword, or "pilot"
    values: tuple[Any, ...]  # numbers (or booleans) for a keyword, pilot specs for "pilot"
    labels: tuple[str, ...]  # the values as given, for tables and plots

    @property
    def over_pilots(self) -> bool:
        return self.name == PILOT

    def kwargs(self, base: dict[str, Any], value: Any) -> dict[str, Any]:
        """The environment's keyword arguments for one value."""
        return dict(base) if self.over_pilots else {**base, self.name: value}


def unit(name: str) -> str:
    """The unit of a sweepable keyword ("" when it has none), for axis labels."""
    import dataclasses

    from teleop_env.params import PARAMETER_GROUPS

    extra = {"payload_mass": "kg", "duration": "s", "lean_limit_deg": "deg"}
    if name in FIELD_GROUP:
        group = PARAMETER_GROUPS[FIELD_GROUP[name]]
        u = next(f.metadata.get("unit", "") for f in dataclasses.fields(group) if f.name == name)
        return "" if u == "-" else u
    return extra.get(name, "")


def sweepable() -> list[str]:
    """Every name ``--sweep`` takes: the parameter fields, TeleopEnv's other keywords, ``pilot``."""
    return sorted(FIELD_GROUP) + list(EXTRA_KEYWORDS) + [PILOT]


def parse(text: str) -> Sweep:
    """``NAME=V1,V2,...`` -> a Sweep; ``ValueError`` with one line for a bad name or value."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    labels = tuple(v.strip() for v in rest.split(",")) if rest.strip() else ()
    if not sep or not labels or any(not v for v in labels):
        raise ValueError(f"--sweep takes NAME=V1,V2,..., got {text!r}")
    if name not in sweepable():
        raise ValueError(
            f"--sweep: {name!r} is not an environment keyword nor 'pilot' (see teleop_env.params; also "
            f"{', '.join(EXTRA_KEYWORDS)})"
        )
    if len(set(labels)) != len(labels):
        raise ValueError(f"--sweep {name}: a value is repeated in {','.join(labels)}")
    if name == PILOT:
        return Sweep(name, labels, labels)
    values = []
    for label in labels:
        try:
            value = json.loads(label)
        except json.JSONDecodeError:
            value = None
        number = isinstance(value, int | float) and (isinstance(value, bool) or math.isfinite(value))
        if not number:
            raise ValueError(f"--sweep {name}: {label!r} is not a finite JSON number (or true/false)")
        values.append(value)
    return Sweep(name, tuple(values), labels)


def check_kwargs(env_id: str, kwargs: dict[str, Any], where: str) -> None:
    """Build ``env_id`` with ``kwargs`` once; ``ValueError`` prefixed by ``where`` if it refuses them."""
    import gymnasium as gym

    import teleop_env  # noqa: F401  (registers the IDs)

    try:
        gym.make(env_id, **kwargs).close()
    except (ValueError, TypeError) as err:
        raise ValueError(f"{where}: {err}") from err


def validate(sweep: Sweep, env_id: str, base: dict[str, Any]) -> None:
    """Build the environment with each value once, so that a value out of range (or a keyword also
    given in ``--kwargs``) is refused before any episode runs."""
    if sweep.over_pilots:
        check_kwargs(env_id, base, "--kwargs")
        return
    if sweep.name in base:
        raise ValueError(f"--sweep {sweep.name} is also set in --kwargs: set it in one place")
    for value, label in zip(sweep.values, sweep.labels, strict=True):
        check_kwargs(env_id, sweep.kwargs(base, value), f"--sweep {sweep.name}={label}")


def table_rows(results: dict[tuple[str, str, str], list], name: str) -> list[dict[str, Any]]:
    """One row per (env ID, pilot, value label): ``sweep`` (the name) and ``value`` (its label as
    given) after the env ID and pilot, then ``evaluation.row``'s columns."""
    from teleop_env.evaluation import row

    out = []
    for (env_id, pilot, label), episodes in results.items():
        r = row(env_id, pilot, episodes)
        out.append({"env_id": env_id, "pilot": pilot, "sweep": name, "value": label, **r})
    return out


def merge(reports: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], Sweep]:
    """The rows of several ``sweep.json`` reports over the same keyword, as one sweep (values in
    order, a later report's row replacing an earlier one's for the same env ID, pilot and value),
    e.g. to draw a coarse sweep of every mapping and a finer one of a single mapping together."""
    names = {r["sweep"] for r in reports}
    if len(names) != 1:
        raise ValueError(f"the reports sweep different names: {sorted(names)}")
    kwargs = {json.dumps(r.get("kwargs", {}), sort_keys=True) for r in reports}
    if len(kwargs) != 1:
        raise ValueError(f"the reports ran with different --kwargs: {sorted(kwargs)}")
    sweep = parse(f"{names.pop()}=" + ",".join(dict.fromkeys(v for r in reports for v in r["values"])))
    if not sweep.over_pilots:
        pairs = sorted(zip(sweep.values, sweep.labels, strict=True))
        sweep = Sweep(sweep.name, tuple(v for v, _ in pairs), tuple(label for _, label in pairs))
    rows = {(row["env_id"], row["pilot"], row["value"]): row for r in reports for row in r["rows"]}
    lines = list(dict.fromkeys((e, p) for e, p, _ in rows))
    table = [rows[(e, p, v)] for e, p in lines for v in sweep.labels if (e, p, v) in rows]
    return table, sweep


def plot(table: list[dict[str, Any]], sweep: Sweep, out: Path) -> list[Path]:
    """A figure per metric of ``SWEEP_METRICS`` against the value (one line per mapping, and per
    pilot when there are several, the 95 % intervals shaded), then all of them in ``sweep.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from teleop_env.mappings import MAPPINGS

    written = []
    numeric = not sweep.over_pilots and not any(isinstance(v, bool) for v in sweep.values)
    xs = list(sweep.values) if numeric else list(range(len(sweep.values)))
    x_of = dict(zip(sweep.labels, xs, strict=True))
    lines = list(dict.fromkeys((r["env_id"], r["pilot"]) for r in table))
    pilots = list(dict.fromkeys(p for _, p in lines))
    styles = ("-", "--", ":", "-.")

    span = (max(xs) - min(xs)) or 1.0

    def draw(ax, key: str, label: str, scale: float) -> None:
        for i, (env_id, pilot) in enumerate(lines):
            rs = [r for r in table if (r["env_id"], r["pilot"]) == (env_id, pilot)]
            x = np.array([x_of[r["value"]] for r in rs], dtype=float)
            keys = (key, f"{key}_ci_low", f"{key}_ci_high")
            mean, low, high = (np.array([r[k] * scale for r in rs]) for k in keys)
            mapping = env_id.split("-")[1]
            several = len(pilots) > 1 and not sweep.over_pilots  # then a line style per pilot
            style = styles[pilots.index(pilot) % len(styles)] if several else "-"
            name = f"{mapping} {pilot}" if several else mapping
            # A mapping has the same colour in every figure.
            color = f"C{list(MAPPINGS).index(mapping) % 10}" if mapping in MAPPINGS else None
            if key in PROPORTIONS:  # lines often coincide at 0 or 1: dodged, with error bars
                x = x + (i - (len(lines) - 1) / 2) * 0.012 * span
                yerr = np.clip(np.nan_to_num(np.vstack([mean - low, high - mean])), 0.0, None).tolist()
                ax.errorbar(x, mean, yerr=yerr, fmt=style, color=color, marker="o", capsize=3, label=name)
            else:
                (line,) = ax.plot(x, mean, style, color=color, marker="o", label=name)
                ax.fill_between(x, low, high, color=line.get_color(), alpha=0.18, linewidth=0)
        ax.set_xlabel(f"{sweep.name} ({unit(sweep.name)})" if unit(sweep.name) else sweep.name)
        ax.set_ylabel(label)
        if key in PROPORTIONS:
            ax.set_ylim(-0.03, 1.03)
        if not numeric:
            ax.set_xticks(xs, sweep.labels, fontsize=8)
        ax.grid(alpha=0.3)

    for key, label, scale in SWEEP_METRICS:
        fig, ax = plt.subplots(figsize=(5.5, 3.6), layout="constrained")
        draw(ax, key, label, scale)
        ax.legend(fontsize=8)
        ax.set_title(f"{label} against {sweep.name} (mean, 95 % CI)", fontsize=9)
        written.append(out / f"sweep_{key}.png")
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)
    panels = SWEEP_METRICS[:4]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), layout="constrained")
    for ax, (key, label, scale) in zip(axes.flat, panels, strict=True):
        draw(ax, key, label, scale)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"{', '.join(pilots)}: metrics against {sweep.name} (mean, 95 % CI)", fontsize=10)
    written.append(out / "sweep.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)
    return written


def run(args: argparse.Namespace, sweep: Sweep, mappings: list[str], pilots: list[str], seed_list: list[int],
        kwargs: dict, out: Path, command: str) -> int:  # fmt: skip
    """Run the sweep of ``teleop-compare --sweep`` and write its table, JSON and figures."""
    from teleop_env import parallel
    from teleop_env.apps.compare import resolve
    from teleop_env.apps.jobs import run_episode
    from teleop_env.evaluation import markdown_table, write_csv
    from teleop_env.recording import git_commit
    from teleop_env.seeds import describe

    commit = git_commit()  # the code the episodes run, read before they do
    # Every pilot at every value; when the pilot is the swept value, each pilot once.
    values = list(zip(sweep.labels, sweep.values, strict=True))
    cases = [(pl, label, v) for pl in pilots for label, v in values if not sweep.over_pilots or pl == v]
    specs = [(m, pl, label, sweep.kwargs(kwargs, v), s)
             for m in mappings for pl, label, v in cases for s in seed_list]  # fmt: skip
    jobs = [(f"teleop/{args.task}-{m}-v0", resolve(pl, args.task, m), s, kw) for m, pl, _, kw, s in specs]
    results: dict = {}
    episodes_json = []
    for (_, pl, label, kw, _), ep in zip(specs, parallel.imap(
            run_episode, jobs, workers=args.workers, ray=args.ray, desc="teleop-compare --sweep",
            progress=not args.no_progress), strict=True):  # fmt: skip
        ep.pilot = pl
        results.setdefault((ep.env_id, pl, label), []).append(ep)
        episodes_json.append({"env_id": ep.env_id, "pilot": pl, "value": label, "seed": ep.seed,
                              "kwargs": kw, "metrics": ep.metrics})  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    table = table_rows(results, sweep.name)
    md = markdown_table(table, (("env_id", "env"), ("pilot", "pilot"), ("value", sweep.name)))
    header = f"`{command}` at commit {commit}, {describe(seed_list)}; mean [95 % CI]"
    (out / "sweep.md").write_text(f"{header}\n\n{md}\n")
    write_csv(table, out / "sweep.csv")
    report = {"command": command, "commit": commit, "sweep": sweep.name, "values": list(sweep.labels),
              "kwargs": kwargs, "seeds": seed_list, "rows": table, "episodes": episodes_json}  # fmt: skip
    (out / "sweep.json").write_text(json.dumps(report, indent=1))
    plots = plot(table, sweep, out)
    print(md)
    print(f"wrote {out / 'sweep.md'}, {out / 'sweep.csv'}, {out / 'sweep.json'} and "
          + ", ".join(str(p) for p in plots))  # fmt: skip
    return 0
