"""``teleop-record``: record pilot episodes of a teleop environment as a LeRobot dataset.

    teleop-record --env teleop/BoxLift-DCM-v0 --pilot scripted:expert --episodes 20 \\
        --out datasets/NAME [--video fpv [--video-size 96x128] [--video-quality fast]] [--seed 0] \\
        [--only-success] [--resume | --force]

Episode k is reset with seed SEED + k; a resumed recording continues after the last seed the
dataset holds, so that no seed is recorded twice (with --only-success too). Every completed
episode is committed to disk as it ends: Ctrl-C, SIGTERM and SIGHUP stop the recording after the
episode being written (workers included), and after SIGKILL or a power loss --resume brings the
dataset back to its completed episodes. One recorder writes a dataset at a time (a lock beside it,
.NAME.lock); --force replaces only a dataset this project recorded.

Video costs what rendering without a GPU costs, and small frames nearly as much as large ones:
60-90 ms a frame at 96x128 on 2 cores (a 30 s Carry episode, 1500 frames, 1.5-2 minutes),
a fifth of that with --video-quality fast; teleop-bench --video-size HxW measures it on your
machine.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.factory import SPECS, is_human, parse_spec
from teleop_env import parallel
from teleop_env.apps import outputs
from teleop_env.recording import VIDEO_SIZE
from teleop_env.rendering import QUALITIES


def record(args: argparse.Namespace) -> int:
    import gymnasium as gym

    import teleop_env
    from teleop_env.apps.jobs import collect_episode
    from teleop_env.recording import TeleopRecorder, next_seed, parse_video_size, stop_signals_interrupt

    if args.env not in teleop_env.ENV_IDS:
        raise ValueError(f"--env must be one of {teleop_env.ENV_IDS}, got {args.env!r}")
    if args.episodes < (0 if args.resume else 1):  # --resume --episodes 0: recover, record nothing
        raise ValueError(f"--episodes must be at least {0 if args.resume else 1}, got {args.episodes}")
    parse_spec(args.pilot)  # a bad pilot fails here, not in a worker after the dataset exists
    parallel.check_backend(args.workers, args.ray)  # and bad workers before --force replaces it
    out = Path(args.out)
    if out.exists() and not (args.resume or args.force):
        raise ValueError(f"{out} exists: pass --resume to append to it or --force to replace it")
    outputs.folder(out.parent, "--out")  # the dataset's lock file lives there
    kwargs = json.loads(args.kwargs) if args.kwargs else {}
    for option, value in (("--video-size", args.video_size), ("--video-quality", args.video_quality)):
        if value is not None and not args.video:
            raise ValueError(f"{option} is for the --video cameras: give --video too")
    args.video_quality = args.video_quality or "full"
    video_size = parse_video_size(args.video_size) if args.video_size is not None else VIDEO_SIZE
    stop_signals_interrupt()
    if is_human(args.pilot):
        return _record_person(args, out, kwargs, video_size)
    # Episodes run in the workers (or here); this process alone writes the dataset, in seed order.
    recorder = TeleopRecorder(
        gym.make(args.env, **kwargs), out, resume=args.resume, force=args.force,
        only_success=args.only_success, video=tuple(args.video), video_size=video_size,
        video_quality=args.video_quality, env_kwargs=kwargs,
    )  # fmt: skip
    for undone in recorder.recovered:
        print(f"teleop-record: recovering {out} to its last committed episode: {undone}", file=sys.stderr)
    first = next_seed(out, args.seed) if args.resume else args.seed
    video = tuple(args.video)
    jobs = [(args.env, kwargs, args.pilot, first + k, video, video_size, args.video_quality)
            for k in range(args.episodes)]  # fmt: skip
    before = recorder.num_episodes
    try:
        for episode in parallel.imap(collect_episode, jobs, workers=args.workers, ray=args.ray,
                                     desc="teleop-record", progress=not args.no_progress):  # fmt: skip
            recorder.write(episode)
    except KeyboardInterrupt:
        print("teleop-record: interrupted; keeping the completed episodes", file=sys.stderr)
        return 130
    finally:
        recorder.close()
        new = recorder.num_episodes - before  # counted on disk: an interrupt may follow a commit
        print(f"teleop-record: {out}: {new} new episode(s), {recorder.num_episodes} in all")
    return 0


def _record_person(args: argparse.Namespace, out: Path, kwargs: dict, video_size: tuple[int, int]) -> int:
    """A person (human:DEVICE) records in this process, with the live view if their device is live."""
    from teleop_env.apps.pilot import fly, report
    from teleop_env.recording import next_seed

    if args.workers != 1 or args.ray is not None:
        raise ValueError("a person flies in this process, one episode after another: no --workers or --ray")
    options = {"resume": args.resume, "force": args.force, "only_success": args.only_success,
               "video": tuple(args.video), "video_size": video_size,
               "video_quality": args.video_quality}  # fmt: skip
    first = next_seed(out, args.seed) if args.resume else args.seed
    seeds = [first + k for k in range(args.episodes)]
    try:
        result = fly(args.env, args.pilot, seeds, env_kwargs=kwargs, record=out, recorder_options=options)
    except KeyboardInterrupt:
        print("teleop-record: interrupted; keeping the completed episodes", file=sys.stderr)
        return 130
    report(result)
    print(f"teleop-record: {out}: {len(result.episodes)} episode(s) flown, {result.saved} in all")
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-record", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("--env", required=True, help="environment ID, e.g. teleop/BoxLift-DCM-v0")
    p.add_argument(
        "--pilot",
        default="scripted:expert",
        help=f"{SPECS} (default: %(default)s)",
    )
    p.add_argument(
        "--episodes", type=int, default=1,
        help="episodes to record (default: 1; with --resume, 0 only recovers the dataset)",
    )  # fmt: skip
    p.add_argument("--out", required=True, help="dataset folder (made; its parents too)")
    p.add_argument(
        "--video", action="append", default=[], choices=("fpv", "tracking"),
        help="record a camera (repeat for both)",
    )  # fmt: skip
    p.add_argument(
        "--video-size", metavar="HxW",
        help="frame size of the --video cameras in pixels: even, at most the model's offscreen buffer, "
        f"480x640 (default: {VIDEO_SIZE[0]}x{VIDEO_SIZE[1]})",
    )  # fmt: skip
    p.add_argument(
        "--video-quality", choices=QUALITIES,
        help="full (default), or fast: no shadows, reflections or multisampling, ~5x cheaper without a GPU",
    )  # fmt: skip
    p.add_argument(
        "--first-seed", "--seed", dest="seed", type=int, default=0, metavar="FIRST",
        help="first seed (default 0: datasets to learn from use development seeds, teleop_env/seeds.py)",
    )  # fmt: skip
    p.add_argument("--only-success", action="store_true", help="keep successful episodes only")
    p.add_argument("--kwargs", help="JSON of environment keyword arguments, e.g. '{\"duration\": 10}'")
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--resume", action="store_true",
        help="append to an existing dataset, after bringing it back to its completed episodes if a "
        "recorder died writing it; the seeds continue after the recorded ones",
    )  # fmt: skip
    group.add_argument(
        "--force", action="store_true",
        help="replace an existing dataset that this project recorded (never another folder, nor one "
        "being written)",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parallel.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return record(args)
    except KeyboardInterrupt:  # before the first episode: nothing to keep
        print("teleop-record: interrupted", file=sys.stderr)
        return 130
    except (ValueError, TypeError, RuntimeError, OSError, json.JSONDecodeError) as err:  # RuntimeError:
        # no device, or the dataset is being written (DatasetBusyError); OSError: a folder or Ray
        print(f"teleop-record: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
