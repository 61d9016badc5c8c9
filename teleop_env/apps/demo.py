"""``teleop-demo``: the scripted expert pilot drives Carry and BoxLift with each of the four
mappings and a table of the episode metrics is printed per task and mapping. ``--balance`` runs the
robot-only demo instead: it balances, squats to its lowest height and back, then takes a 2.5 kg box
and holds it with the payload compensation on, with a one-screen summary per phase."""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from teleop_env.apps.outputs import video_file
from teleop_env.robot.sim import RobotSim
from teleop_env.tasks.carry import HOLD_POSE

PILOT_TASKS = ("Carry", "BoxLift")
PILOT_SEEDS = 3


@dataclass
class PhaseLog:
    """Per-step signals of one phase of the demo: pitch error theta_R - theta_des, height error
    h_R - h_ref (the rate-limited reference), wheel saturation and the odometry x_R."""

    name: str
    pitch_err: list[float] = field(default_factory=list)
    height_err: list[float] = field(default_factory=list)
    saturated: list[bool] = field(default_factory=list)
    x: list[float] = field(default_factory=list)

    def row(self) -> str:
        pe = np.degrees(np.abs(self.pitch_err))
        he = np.abs(self.height_err) * 1000
        return (
            f"{self.name:<22} {np.sqrt(np.mean(pe**2)):7.3f} {pe.max():7.3f} {np.sqrt(np.mean(he**2)):7.2f}"
            f" {he.max():7.2f} {100 * np.mean(self.saturated):6.2f} {1000 * np.ptp(self.x):7.1f}"
        )


def run_demo(video: str | None = None, progress: bool = True) -> list[PhaseLog]:
    """Run the three phases; returns their logs. ``video`` is an .mp4 path for the tracking camera."""
    sim = RobotSim()
    p = sim.robot
    sim.reset(h_R=p.h_R_nom)
    cmd, ctl = sim.command, sim.controller
    dt = sim.model.opt.timestep
    writer = None
    if video:
        from teleop_env.video import VideoWriter

        writer = VideoWriter(video, sim.model)
    frame_every = round(1 / (30 * dt))

    def h_target(t: float) -> float:  # squat: nominal -> lowest -> nominal
        if t < 1.0:
            return p.h_R_nom
        return p.h_R_min if t < 4.0 else p.h_R_nom

    phases = [
        ("balance at nominal", 3.0, lambda t: None),
        ("squat to lowest, back", 7.0, lambda t: setattr(cmd, "h_des", h_target(t))),
        ("take 2.5 kg box", 2.0, None),
        ("hold 2.5 kg box", 8.0, lambda t: None),
    ]
    logs = []
    total = sum(d for _, d, _ in phases)
    bar = tqdm(
        total=round(total / dt), desc="teleop-demo", unit="step", disable=not progress, unit_scale=True
    )
    for name, duration, drive in phases:
        log = PhaseLog(name)
        if drive is None:
            # Take the box: arms forward, box between the pads, squeeze, and pull the compensation
            # trigger. The whole weight arrives at once while theta* ramps in (compensation_ramp),
            # so the robot rolls forward before it settles back: the transient a lift avoids.
            cmd.phi_1, cmd.phi_2 = HOLD_POSE
            sim.step(1000)
            sim.place_box_in_hands()
            cmd.grip, cmd.payload_mass, cmd.compensate = 1.0, sim.scene.box_mass, True
        for i in range(round(duration / dt)):
            if drive is not None:
                drive(i * dt)
            sim.step()
            s = ctl.state
            log.pitch_err.append(s.theta_R - ctl.theta_star - cmd.theta_ref)
            log.height_err.append(s.h_R - ctl.h_ref)
            log.saturated.append(ctl.wheel_saturated)
            log.x.append(s.x_R)
            if writer is not None and i % frame_every == 0:
                writer.frame(sim.data)
            if i % 100 == 99:
                bar.update(100)
        logs.append(log)
    bar.close()
    if writer is not None:
        writer.close()
    held = sim.box_held()
    print(
        f"{'phase':<22} {'pitch err rms/max deg':>15} {'height err rms/max mm':>15}"
        f" {'sat %':>6} {'x range mm':>7}"
    )
    for log in logs:
        print(log.row())
    print(
        f"final: theta_R = {math.degrees(ctl.state.theta_R):.2f} deg, theta* = "
        f"{math.degrees(ctl.theta_star):.2f} deg, box held: {held}"
    )
    return logs


def run_pilot_demo(tasks: list[str], seeds: int, progress: bool = True) -> list[dict]:
    """The scripted expert on each task and mapping; prints the metrics' means and 95 % CIs."""
    from teleop_env.apps.jobs import run_episode
    from teleop_env.evaluation import markdown_table, rows
    from teleop_env.mappings import MAPPINGS

    results: dict = {}
    runs = [(t, m, s) for t in tasks for m in MAPPINGS for s in range(seeds)]
    for task, mapping, seed in tqdm(runs, desc="teleop-demo", unit="episode", disable=not progress):
        env_id = f"teleop/{task}-{mapping}-v0"
        results.setdefault((env_id, "scripted:expert"), []).append(
            run_episode(env_id, "scripted:expert", seed)
        )
    table = rows(results)
    print(f"scripted expert, development seeds 0-{seeds - 1} per task and mapping: mean [95 % CI]")
    print(markdown_table(table))
    return table


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="teleop-demo", description=__doc__, allow_abbrev=False)
    p.add_argument("--balance", action="store_true", help="run the robot-only balance demo")
    p.add_argument("--tasks", help=f"pilot demo: comma-separated tasks (default: {','.join(PILOT_TASKS)})")
    p.add_argument(
        "--seeds", type=int,
        help=f"pilot demo: episodes per task and mapping, seeds 0, 1, ... (default: {PILOT_SEEDS})",
    )  # fmt: skip
    p.add_argument(
        "--video", metavar="FILE.mp4",
        help="balance demo (implies --balance): write its tracking-camera video (the folder is made)",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        if args.balance or args.video:
            chosen = (("--tasks", args.tasks), ("--seeds", args.seeds))
            pilot_options = [option for option, value in chosen if value is not None]
            if pilot_options:  # they choose the pilot demo's episodes, which the balance demo has none of
                given = "--balance" if args.balance else "--video"
                raise ValueError(
                    f"{' and '.join(pilot_options)} choose the pilot demo's episodes: not with {given}"
                )
            video = None if args.video is None else video_file(args.video)
            run_demo(None if video is None else str(video), progress=not args.no_progress)
            if video is not None:
                print(f"teleop-demo: video written to {video}")
        else:
            from teleop_env.tasks import TASKS

            text = args.tasks if args.tasks is not None else ",".join(PILOT_TASKS)
            tasks = [t for t in text.split(",") if t]
            unknown = [t for t in tasks if t not in TASKS]
            if unknown or not tasks:
                raise ValueError(f"--tasks must name some of {sorted(TASKS)}, got {text!r}")
            seeds = PILOT_SEEDS if args.seeds is None else args.seeds
            if seeds < 1:
                raise ValueError(f"--seeds must be at least 1, got {seeds}")
            run_pilot_demo(tasks, seeds, progress=not args.no_progress)
    except ValueError as err:
        print(f"teleop-demo: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
