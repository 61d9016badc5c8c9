"""``teleop-train``: train a pilot. Reinforcement learning with stable-baselines3 on any ID
(``--algo PPO`` by default, or SAC; hyperparameters from the task's config file), or behaviour
cloning from a LeRobot dataset (``--algo BC --dataset datasets/reference``).

    teleop-train --env teleop/Carry-DCM-v0 --steps 200000 --out agents/zoo/ppo_carry_dcm
    teleop-train --env teleop/Carry-DCM-v0 --steps 500000 --resume agents/zoo/ppo_carry_dcm --out out/more
    teleop-train --algo BC --dataset datasets/reference --env teleop/BoxLift-DCM-v0 --out out/bc
    teleop-train --algo BC --dataset datasets/reference --env teleop/BoxLift-DCM-v0 \\
        --dagger-rounds 10 --out out/bc_dagger
"""

from __future__ import annotations

import argparse
import json
import sys


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("--env", required=True, help="environment ID (BC: the episodes to clone)")
    p.add_argument("--algo", default="PPO", choices=("PPO", "SAC", "BC"), help="(default: %(default)s)")
    p.add_argument("--steps", type=int, help="PPO/SAC: training timesteps (default: the task's config)")
    p.add_argument(
        "--n-envs", type=int, default=2,
        help="parallel environments (BC: DAgger's episode processes; default: %(default)s)",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="training seed (default: %(default)s)")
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
        import teleop_env
        from agents.learned import train_bc, train_sb3

        if args.env not in teleop_env.ENV_IDS:
            raise ValueError(f"--env must be one of {teleop_env.ENV_IDS}, got {args.env!r}")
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
        if args.algo == "BC":
            if not args.dataset:
                raise ValueError("--algo BC needs --dataset")
            if args.steps is not None:
                raise ValueError("--steps is for PPO/SAC: BC trains for --epochs")
            if args.dagger_episodes is not None and not args.dagger_rounds:
                raise ValueError("--dagger-episodes is for DAgger: give --dagger-rounds too")
            # Only what was given: train_bc's defaults are the others.
            given_bc = {"lean_range_deg": args.lean_range_deg, "chunk": args.chunk, "epochs": args.epochs,
                        "dagger_episodes": args.dagger_episodes}  # fmt: skip
            extra = {k: v for k, v in given_bc.items() if v is not None}
            if args.history:
                try:
                    extra["history"] = tuple(int(v) for v in args.history.split(","))
                except ValueError:
                    raise ValueError(f"--history must be FRAMES,SPACING, got {args.history!r}") from None
            out = train_bc(args.dataset, args.out, env_id=args.env, seed=args.seed,
                           successful=not args.all_episodes, dagger_rounds=args.dagger_rounds,
                           workers=args.n_envs, env_kwargs=kwargs,
                           progress=not args.no_progress, command=command, **extra)  # fmt: skip
        else:
            out = train_sb3(args.env, args.out, algo=args.algo, steps=args.steps, n_envs=args.n_envs,
                            seed=args.seed, env_kwargs=kwargs, progress=not args.no_progress,
                            command=command, resume=args.resume)  # fmt: skip
    except (ValueError, TypeError, json.JSONDecodeError) as err:
        print(f"teleop-train: {err}", file=sys.stderr)
        return 2
    print(f"teleop-train: pilot written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
