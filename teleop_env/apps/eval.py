"""``teleop-eval``: evaluate pilots on teleop environments over N seeds; prints the episode metrics
with means and 95 % confidence intervals (Wilson for proportions, t clipped to the metric's range
for the others: ``teleop_env/evaluation.py``) and writes them as CSV and JSON. The seeds are the
benchmark seeds (``teleop_env/seeds.py``) unless ``--first-seed`` says otherwise.

    teleop-eval --env teleop/Carry-DCM-v0 --pilot scripted:expert --seeds 20 --out out/eval
    teleop-eval --env teleop/Carry-DCM-v0 --seeds 5 --first-seed 0     # development seeds 0-4
    teleop-eval --env teleop/Carry-Manual-v0 --seeds 2 --video out/videos   # and watch them

``--video DIR`` writes each episode's tracking-camera video, with the haptic force on the pilot
and their lean drawn on it, to ``DIR/<Task>-<Mapping>_<pilot>_seed<N>.mp4`` (made by the process
that runs the episode; rendering without a GPU costs 60-120 ms a frame, at 25 frames/s).
"""

from __future__ import annotations

import argparse
import json
import sys

from agents.factory import SPECS, is_human, parse_spec
from teleop_env import parallel, seeds
from teleop_env.apps import outputs


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-eval", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("--env", required=True, help="comma-separated environment IDs")
    p.add_argument(
        "--pilot",
        default="scripted:expert",
        help=f"comma-separated pilots: {SPECS} (default: %(default)s)",
    )
    seeds.add_arguments(p, 10)
    p.add_argument("--kwargs", help="JSON of environment keyword arguments")
    p.add_argument("--out", default="out/eval", help="folder for eval.csv and eval.json (default: out/eval)")
    p.add_argument("--video", metavar="DIR", help="write every episode's video in this folder (no person's)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parallel.add_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        import teleop_env
        from teleop_env.apps.jobs import run_episode
        from teleop_env.evaluation import markdown_table, rows, summarize, write_csv

        envs, pilots = args.env.split(","), args.pilot.split(",")
        unknown = [e for e in envs if e not in teleop_env.ENV_IDS]
        if unknown:
            raise ValueError(f"unknown environment IDs {unknown}; known: {teleop_env.ENV_IDS}")
        seed_list = seeds.select(args.seeds, args.first_seed)
        kwargs = json.loads(args.kwargs) if args.kwargs else {}
        for pl in pilots:
            parse_spec(pl)
        machine = [pl for pl in pilots if not is_human(pl)]
        if args.video is not None and len(machine) < len(pilots):
            raise ValueError("--video records machine pilots; a person flies in the live view "
                             "(teleop-pilot --record keeps their flight)")  # fmt: skip
        out = outputs.folder(args.out, "--out")
        videos = outputs.folder(args.video, "--video") if args.video is not None else None
        jobs = [
            (e, pl, s, kwargs, False, videos and str(outputs.episode_video(videos, e, pl, s)))
            for e in envs for pl in machine for s in seed_list
        ]  # fmt: skip
        results: dict = {}
        for ep in parallel.imap(run_episode, jobs, workers=args.workers, ray=args.ray, desc="teleop-eval",
                                progress=not args.no_progress):  # fmt: skip
            results.setdefault((ep.env_id, ep.pilot), []).append(ep)
        for e in envs:  # a person flies in this process, with the live view if their device is live
            for pl in (pl for pl in pilots if is_human(pl)):
                from teleop_env.apps.pilot import fly

                results[(e, pl)] = fly(e, pl, seed_list, env_kwargs=kwargs).episodes
                if not results[(e, pl)]:
                    raise ValueError(f"{pl} flew no episode of {e} to the end")
    except (ValueError, TypeError, RuntimeError, json.JSONDecodeError) as err:  # RuntimeError: no device
        print(f"teleop-eval: {err}", file=sys.stderr)
        return 2
    table = rows(results)
    write_csv(table, out / "eval.csv")
    report = {
        f"{env_id} {pilot}": {
            "summary": summarize(eps),
            "episodes": [{"seed": e.seed, **e.metrics} for e in eps],
        }
        for (env_id, pilot), eps in results.items()
    }
    (out / "eval.json").write_text(json.dumps(report, indent=2))
    print(f"{seeds.describe(seed_list)}; mean [95 % CI]")
    print(markdown_table(table))
    print(f"wrote {out / 'eval.csv'} and {out / 'eval.json'}")
    if videos is not None:
        print(f"wrote {len(jobs)} episode video(s) to {videos}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
