"""``teleop-train``: train a pilot. Reinforcement learning with stable-baselines3 on any ID
(``--algo PPO`` by default, or SAC; hyperparameters from the task's config file), or behaviour
cloning from a LeRobot dataset (``--algo BC --dataset datasets/reference``).

    teleop-train --env teleop/Carry-DCM-v0 --steps 200000 --out agents/zoo/ppo_carry_dcm
    teleop-train --env teleop/Carry-DCM-v0 --steps 500000 --resume agents/zoo/ppo_carry_dcm --out out/more
    teleop-train --algo BC --dataset datasets/reference --env teleop/BoxLift-DCM-v0 --out out/bc
    teleop-train --algo BC --dataset datasets/reference --env teleop/BoxLift-DCM-v0 \\
        --dagger-rounds 10 --out out/bc_dagger

Over training seeds, for every mapping (``{mapping}``, ``{task}`` in --env), each run's learning
curve measured on benchmark seeds, then aggregated (IQM, intervals, figures; agents/benchmark.py):

    teleop-train --env 'teleop/Carry-{mapping}-v0' --seeds 0,1,2,3,4 [--one-config] --out out/learned
    teleop-train --algo BC --env 'teleop/{task}-{mapping}-v0' --dataset 'datasets/noisy/{task}-{mapping}' \\
        --seeds 0,1,2 --chunk 25 --out out/learned
"""

from __future__ import annotations

import argparse
import json
import sys

from teleop_env import parallel


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument(
        "--env", required=True,
        help="environment ID (BC: the episodes to clone); with --seeds, a comma list of IDs or patterns "
        "with {task} and {mapping}",
    )  # fmt: skip
    p.add_argument("--algo", default="PPO", choices=("PPO", "SAC", "BC"), help="(default: %(default)s)")
    p.add_argument("--steps", type=int, help="PPO/SAC: training timesteps (default: the task's config)")
    p.add_argument(
        "--n-envs", type=int, default=2,
        help="PPO/SAC: environments stepped as one batch across the cores, in this process "
        "(teleop_env.vector); BC: DAgger's episode processes (default: %(default)s)",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="training seed (default: %(default)s)")
    p.add_argument(
        "--seeds",
        help="train once per seed of this comma list (0,1,2) and per ID of --env, each run in "
        "OUT/<Task>-<Mapping>/<LABEL>_seed<k> with its learning curve, then aggregate them into OUT "
        "(BC: the same --epochs, --chunk, --history, --lean-range-deg for every ID, in the label)",
    )
    p.add_argument(
        "--eval-every", type=int, default=100_000,
        help="with --seeds: timesteps between learning-curve measurements (default: %(default)s)",
    )  # fmt: skip
    p.add_argument(
        "--eval-episodes", type=int, default=10,
        help="with --seeds: benchmark-seed episodes per measurement (default: %(default)s)",
    )  # fmt: skip
    p.add_argument(
        "--one-config", action="store_true",
        help="PPO/SAC: the task's config without its per-mapping refinements (by_mapping), one config for "
        "every mapping: the headline comparison of a sweep (its runs labelled <ALGO>-one-config)",
    )  # fmt: skip
    parallel.add_arguments(p)
    p.add_argument("--kwargs", help="JSON of environment keyword arguments")
    p.add_argument("--dataset", help="BC: the LeRobot dataset folder")
    p.add_argument("--epochs", type=int, help="BC: training epochs (default 30)")
    p.add_argument(
        "--all-episodes", action="store_true", help="BC: clone failed episodes too (default: successful only)"
    )
    p.add_argument(
        "--dagger-rounds", type=int, default=0, help="BC: rounds of DAgger, the scripted expert teaching"
    )
    p.add_argument("--lean-range-deg", type=float, help="BC: the cloned lean's range, +/- deg (default 4)")
    p.add_argument("--dagger-episodes", type=int, help="BC: episodes flown per DAgger round (default 8)")
    p.add_argument(
        "--history",
        help="BC: FRAMES,SPACING: the network sees the observation and FRAMES-1 earlier ones, SPACING "
        "pilot steps apart (default: the current one only)",
    )
    p.add_argument(
        "--chunk",
        type=int,
        help="BC: plan this many pilot steps of actions at once and fly the mean of the plans "
        "(ACT's action chunks and temporal ensemble; default 1: no chunks)",
    )
    p.add_argument("--resume", help="PPO/SAC: a pilot folder to train --steps further (same ID, algorithm)")
    p.add_argument("--out", required=True, help="folder for the trained pilot")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    command = " ".join(["teleop-train", *(sys.argv[1:] if argv is None else argv)])
    try:
        from agents.learned import train_bc, train_sb3

        env_ids = expand_ids(args.env)
        if args.seeds is None:
            if len(env_ids) > 1:
                raise ValueError(f"--env {args.env!r} names {len(env_ids)} IDs: train them over --seeds")
            if args.workers != 1 or args.ray is not None:
                raise ValueError("--workers and --ray run the runs of --seeds in parallel; give --seeds")
        if args.n_envs < 1 or (args.steps is not None and args.steps < 1):
            raise ValueError("--n-envs and --steps must be positive")
        kwargs = json.loads(args.kwargs) if args.kwargs else {}
        if args.resume and args.algo == "BC":
            raise ValueError("--resume trains a PPO or SAC pilot further; BC refits from its dataset")
        if args.algo != "BC":  # a BC option given to PPO/SAC would otherwise be ignored
            given = {
                "--dataset": args.dataset is not None,
                "--epochs": args.epochs is not None,
                "--lean-range-deg": args.lean_range_deg is not None,
                "--history": bool(args.history),
                "--chunk": args.chunk is not None,
                "--dagger-rounds": args.dagger_rounds != 0,
                "--dagger-episodes": args.dagger_episodes is not None,
                "--all-episodes": args.all_episodes,
            }
            bc_only = [name for name, is_set in given.items() if is_set]
            if bc_only:
                raise ValueError(f"{', '.join(bc_only)} is for BC, not {args.algo}")
        if args.algo == "BC" and args.one_config:
            raise ValueError("--one-config is for PPO/SAC: BC has no per-mapping config")
        if args.algo == "BC" and args.seeds is None:
            if not args.dataset:
                raise ValueError("--algo BC needs --dataset")
            if args.steps is not None:
                raise ValueError("--steps is for PPO/SAC: BC trains for --epochs")
            if args.dagger_episodes is not None and not args.dagger_rounds:
                raise ValueError("--dagger-episodes is for DAgger: give --dagger-rounds too")
            extra = bc_options(args)
            if args.dagger_episodes is not None:
                extra["dagger_episodes"] = args.dagger_episodes
            out = train_bc(args.dataset, args.out, env_id=env_ids[0], seed=args.seed,
                           successful=not args.all_episodes, dagger_rounds=args.dagger_rounds,
                           workers=args.n_envs, env_kwargs=kwargs,
                           progress=not args.no_progress, command=command, **extra)  # fmt: skip
        elif args.seeds is not None:
            from agents.benchmark import sweep

            if args.resume:
                raise ValueError("--resume trains one pilot further; it does not combine with --seeds")
            if args.algo == "BC":
                if not args.dataset:
                    raise ValueError("BC over --seeds needs --dataset (which may hold {task}, {mapping})")
                if args.steps is not None:
                    raise ValueError("--steps is for PPO/SAC: BC trains for its epochs")
                given = {"--dagger-rounds": args.dagger_rounds, "--all-episodes": args.all_episodes}
                tuned = [name for name, value in given.items() if value]
                if tuned:
                    raise ValueError(
                        f"with --seeds, BC takes --epochs, --history, --chunk and --lean-range-deg: drop "
                        f"{', '.join(tuned)}"
                    )
            if args.eval_every < 1 or args.eval_episodes < 1:
                raise ValueError("--eval-every and --eval-episodes must be positive")
            try:
                seeds = [int(v) for v in args.seeds.split(",")]
            except ValueError:
                raise ValueError(f"--seeds must be a comma list of integers, got {args.seeds!r}") from None
            out = sweep(env_ids, seeds, args.out, algo=args.algo, steps=args.steps,
                        eval_every=args.eval_every, eval_episodes=args.eval_episodes, n_envs=args.n_envs,
                        env_kwargs=kwargs, workers=args.workers, ray=args.ray,
                        progress=not args.no_progress, dataset=args.dataset,
                        one_config=args.one_config,
                        bc_options=bc_options(args) if args.algo == "BC" else None)  # fmt: skip
            print(f"teleop-train: runs, curves.json, aggregate.md and figures in {out}")
            return 0
        else:
            out = train_sb3(env_ids[0], args.out, algo=args.algo, steps=args.steps, n_envs=args.n_envs,
                            seed=args.seed, env_kwargs=kwargs, progress=not args.no_progress,
                            command=command, resume=args.resume, by_mapping=not args.one_config)  # fmt: skip
    except (ValueError, TypeError, json.JSONDecodeError) as err:
        print(f"teleop-train: {err}", file=sys.stderr)
        return 2
    print(f"teleop-train: pilot written to {out}")
    return 0


def bc_options(args: argparse.Namespace) -> dict:
    """The BC config given on the command line (train_bc's defaults are the others)."""
    given = {"lean_range_deg": args.lean_range_deg, "chunk": args.chunk, "epochs": args.epochs}
    options = {k: v for k, v in given.items() if v is not None}
    if args.history:
        try:
            options["history"] = tuple(int(v) for v in args.history.split(","))
        except ValueError:
            raise ValueError(f"--history must be FRAMES,SPACING, got {args.history!r}") from None
    return options


def expand_ids(given: str) -> list[str]:
    """The IDs a --env names: a comma list of IDs or of patterns with ``{task}`` and/or ``{mapping}``."""
    import teleop_env
    from teleop_env.mappings import MAPPINGS
    from teleop_env.tasks import TASKS

    ids: list[str] = []
    for pattern in given.split(","):
        try:
            named = {pattern.format(task=t, mapping=m) for t in TASKS for m in MAPPINGS}
        except (KeyError, IndexError, ValueError):
            raise ValueError(f"--env takes {{task}} and {{mapping}} only, got {pattern!r}") from None
        if not named <= set(teleop_env.ENV_IDS):
            raise ValueError(
                f"--env must name IDs of {teleop_env.ENV_IDS} (or patterns of them), got {pattern!r}"
            )
        ids += [i for i in teleop_env.ENV_IDS if i in named and i not in ids]
    return ids
