"""``teleop-bench``: how fast the simulator runs, measured in one run, written as a JSON report.

For each mapping (on Carry, held in place so that episodes do not end):
(a) raw MuJoCo stepping of the same scene model with constant controls, from the states the
environment passes through (each held for one pilot step, right after it), (b) the full environment
(pilot body, mapping, controller, haptics, task) driven by the scripted pilot, without rendering:
microseconds per physics step of both, their ratio, pilot steps per second, real-time factor (the
scripted pilot's own time per step, the policy's and not the environment's, is reported apart).
Then (c) the batched vector environment (``gymnasium.make_vec``, ``teleop_env.vector``): pilot
steps per second with N = 1, 2, 4, 8 environments in one process and the scaling against N = 1
(each repeat measures every N in turn, and the scaling is the median of the repeats' ratios), beside
Gymnasium's AsyncVectorEnv with 2 worker processes; (d) PPO's training steps per second on
Carry-DCM with its config, as ``teleop-train`` runs it; (e) the recording overhead, state only and
with a first-person video (``--video-size``, 96x128 unless told; full quality and ``fast``): per
step while recording (a plain and a recorded environment stepped in turn, so that both see the same
load), and per frame in all (rendering, then encoding and saving the episode); (f) render frames per
second at 320x240. Timings on shared machines are noisy: each figure is the median of ``--repeats``
runs.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

HOLD = {"hold_in_place": True, "hold_for": 1e9}


def _env(mapping: str, **kwargs):
    import gymnasium as gym

    import teleop_env  # noqa: F401  (registers the IDs)

    return gym.make(f"teleop/Carry-{mapping}-v0", duration=math.inf, **kwargs)


def _drive(env, steps: int, seed: int = 0, raw: bool = False) -> tuple[float, float, float]:
    """Seconds per pilot step of ``env.step``, of the scripted pilot's ``act`` that drives it (the
    policy, timed apart from the environment) and, with ``raw``, of as many bare ``mj_step`` calls
    from the state the step started in with its controls held. Each raw block runs right after
    its pilot step, so that both see the same contacts (left alone, the robot would fall and step
    differently) and the same load of a shared machine."""
    import mujoco

    from agents.scripted import ScriptedPilot

    pilot = ScriptedPilot(env, seed=seed)
    obs, _ = env.reset(seed=seed, options=HOLD)
    for _ in range(10):
        obs, *_ = env.step(pilot.act(obs))
    u = env.unwrapped
    m, d, n = u.model, u.data, u.n_substeps
    spec = mujoco.mjtState.mjSTATE_INTEGRATION  # everything mj_step reads, controls included
    state, d_raw = np.empty(mujoco.mj_stateSize(m, spec)), mujoco.MjData(m)
    t_env = t_pilot = t_raw = 0.0
    for _ in range(steps):
        if raw:
            mujoco.mj_getState(m, d, state, spec)
        t0 = time.perf_counter()
        action = pilot.act(obs)
        t1 = time.perf_counter()
        obs, *_ = env.step(action)
        t2 = time.perf_counter()
        t_env += t2 - t1
        t_pilot += t1 - t0
        if raw:
            mujoco.mj_setState(m, d_raw, state, spec)
            t3 = time.perf_counter()
            for _ in range(n):
                mujoco.mj_step(m, d_raw)
            t_raw += time.perf_counter() - t3
    return t_env / steps, t_pilot / steps, t_raw / steps


def bench_mapping(mapping: str, steps: int, repeats: int) -> dict:
    env = _env(mapping)
    u = env.unwrapped
    raw, full, pilot = [], [], []
    for _ in range(repeats):
        t_env, t_pilot, t_raw = _drive(env, steps, raw=True)
        full.append(t_env / u.n_substeps)
        pilot.append(t_pilot)
        raw.append(t_raw / u.n_substeps)
    raw_us, full_us = 1e6 * statistics.median(raw), 1e6 * statistics.median(full)
    ratio = statistics.median(f / r for f, r in zip(full, raw, strict=True))
    env.close()
    return {
        "raw_mj_step_us": raw_us,
        "env_us_per_physics_step": full_us,
        "ratio": ratio,
        "pilot_us_per_pilot_step": 1e6 * statistics.median(pilot),
        "pilot_steps_per_s": 1e6 / (full_us * u.n_substeps),
        "real_time_factor": u.model.opt.timestep * 1e6 / full_us,
    }


BATCH_SIZES = (1, 2, 4, 8)


def _scripted_actions(seeds: int, steps: int) -> np.ndarray:
    """The scripted expert's actions, (steps, seeds, 7), holding Carry-DCM in place from seeds
    0, 1, ...: played back open loop on the same seeds they replay the same steps exactly, so a
    batch is timed with no episode ending (and no pilot in the timing)."""
    from agents.scripted import ScriptedPilot

    out = []
    for seed in range(seeds):
        env = _env("DCM")
        pilot = ScriptedPilot(env, seed=seed)
        obs, _ = env.reset(seed=seed, options=HOLD)
        actions = []
        for _ in range(steps):
            actions.append(pilot.act(obs))
            obs, *_ = env.step(actions[-1])
        out.append(actions)
        env.close()
    return np.array(out, dtype=np.float32).transpose(1, 0, 2)


def bench_batched(steps: int, repeats: int) -> dict:
    """Pilot steps per second of the batched vector environment for each N of ``BATCH_SIZES``,
    and the median over repeats of each N's ratio to N = 1 measured in the same repeat."""
    import gymnasium as gym

    actions = _scripted_actions(max(BATCH_SIZES), steps)
    envs = {n: gym.make_vec("teleop/Carry-DCM-v0", num_envs=n, duration=math.inf) for n in BATCH_SIZES}
    rates: dict[int, list[float]] = {n: [] for n in BATCH_SIZES}
    for _ in range(repeats + 1):  # the first round compiles and warms up, and is dropped
        for n, vec in envs.items():
            vec.reset(seed=0, options=HOLD)
            t = time.perf_counter()
            for a in actions[:, :n]:
                vec.step(a)
            rates[n].append(steps * n / (time.perf_counter() - t))
    for vec in envs.values():
        vec.close()
    kept = {n: r[1:] for n, r in rates.items()}
    scaling = {n: statistics.median(x / b for x, b in zip(r, kept[1], strict=True)) for n, r in kept.items()}
    return {
        "pilot_steps_per_s": {str(n): statistics.median(r) for n, r in kept.items()},
        "scaling": {str(n): x for n, x in scaling.items()},
    }


def bench_async(workers: int, steps: int) -> float:
    """Pilot steps per second of Gymnasium's AsyncVectorEnv of Carry-DCM (worker processes)."""
    import gymnasium as gym

    actions = _scripted_actions(workers, steps)
    vec = gym.make_vec("teleop/Carry-DCM-v0", num_envs=workers, vectorization_mode="async", duration=math.inf)
    vec.reset(seed=0, options=HOLD)
    t = time.perf_counter()
    for a in actions:
        vec.step(a)
    rate = steps * workers / (time.perf_counter() - t)
    vec.close()
    return rate


def bench_ppo(steps: int) -> dict:
    """PPO's training steps per second on Carry-DCM: its config, the batched environment, 2
    environments, as ``teleop-train`` runs it (at least two rollouts, so updates are counted)."""
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.learned import SB3_POLICY, default_config, pilot_actions
    from agents.vec_env import TeleopSB3VecEnv

    env_id = "teleop/Carry-DCM-v0"
    torch.set_num_threads(1)  # as train_sb3
    config = {k: v for k, v in default_config(env_id, "PPO").items() if k != "total_timesteps"}
    venv = VecNormalize(VecMonitor(TeleopSB3VecEnv(env_id, 2, {}, pilot_actions(env_id))))
    venv.seed(0)
    model = sb3.PPO(SB3_POLICY, venv, seed=0, verbose=0, device="cpu", **config)
    total = max(steps, 2 * config["n_steps"] * 2)
    t = time.perf_counter()
    model.learn(total_timesteps=total)
    rate = model.num_timesteps / (time.perf_counter() - t)
    venv.close()
    return {"steps_per_s": rate, "minutes_per_1M_steps": 1e6 / rate / 60, "timesteps": model.num_timesteps}


def bench_recording(steps: int, repeats: int, video_size: tuple[int, int]) -> dict:
    """Per pilot step: the environment alone, and recorded (frames kept in memory, rendered if
    video), the two stepped in turn from the same state so that both see the same load; then the
    save of the episode (encoding, parquet, commit) per frame. A recorded frame costs
    ``recorded - plain + save``."""
    from agents.scripted import ScriptedPilot
    from teleop_env.recording import TeleopRecorder

    out = {}
    h, w = video_size
    runs = (("state_only", (), "full"), (f"fpv_{h}x{w}", ("fpv",), "full"),
            (f"fpv_{h}x{w}_fast", ("fpv",), "fast"))  # fmt: skip
    for name, video, quality in runs:
        plain, recorded, saved = [], [], []
        for _ in range(repeats):
            tmp = Path(tempfile.mkdtemp())
            env = _env("DCM")
            rec = TeleopRecorder(_env("DCM"), tmp / "ds", video=video, video_size=video_size,
                                 video_quality=quality)  # fmt: skip
            try:
                pilot = ScriptedPilot(env, seed=0)
                obs, _ = env.reset(seed=0, options=HOLD)
                rec.reset(seed=0, options=HOLD)
                t_plain = t_rec = 0.0
                for _ in range(steps):
                    action = pilot.act(obs)  # the same action for both: they stay in one state
                    t0 = time.perf_counter()
                    obs, *_ = env.step(action)
                    t1 = time.perf_counter()
                    rec.step(action)
                    t_rec += time.perf_counter() - t1
                    t_plain += t1 - t0
                plain.append(t_plain / steps)
                recorded.append(t_rec / steps)
                t = time.perf_counter()
                rec.end_episode("bench")  # saves and commits it
                saved.append((time.perf_counter() - t) / steps)
            finally:
                env.close()
                rec.close()
                shutil.rmtree(tmp, ignore_errors=True)
        p, r, sv = statistics.median(plain), statistics.median(recorded), statistics.median(saved)
        out[name] = {"plain_ms": 1e3 * p, "recorded_ms": 1e3 * r, "overhead_pct": 100 * (r / p - 1),
                     "save_ms_per_frame": 1e3 * sv, "ms_per_frame": 1e3 * (r - p + sv)}  # fmt: skip
    return out


def bench_render(frames: int) -> float:
    env = _env("DCM", render_mode="rgb_array", width=320, height=240)
    env.reset(seed=0, options=HOLD)
    env.render()
    t = time.perf_counter()
    for _ in range(frames):
        env.render()
    fps = frames / (time.perf_counter() - t)
    env.close()
    return fps


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="teleop-bench", description=__doc__, allow_abbrev=False)
    p.add_argument("--steps", type=int, default=200, help="pilot steps per measurement (default: 200)")
    p.add_argument("--repeats", type=int, default=3, help="runs per figure, the median kept (default: 3)")
    p.add_argument(
        "--video-size", metavar="HxW", default="96x128",
        help="frame size of the recorded video (default: %(default)s, teleop-record's)",
    )  # fmt: skip
    p.add_argument(
        "--ppo-steps", type=int, default=8192,
        help="PPO training steps timed (default: %(default)s; at least two rollouts)",
    )  # fmt: skip
    p.add_argument("--out", default="bench.json", help="JSON report (default: %(default)s)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from teleop_env.recording import check_video_size, parse_video_size

    try:
        if args.steps < 10 or args.repeats < 1 or args.ppo_steps < 1:
            raise ValueError("--steps must be >= 10, --repeats and --ppo-steps >= 1")
        video_size = parse_video_size(args.video_size)
        env = _env("DCM")
        check_video_size(video_size, env.unwrapped.model)  # here, not after minutes of benchmarks
        env.close()
    except ValueError as err:
        print(f"teleop-bench: {err}", file=sys.stderr)
        return 2
    from teleop_env.mappings import MAPPINGS

    jobs = [*MAPPINGS, "batched", "async", "ppo", "recording", "render"]
    report: dict = {
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": sys.version.split()[0],
        },
        "mappings": {},
    }
    for job in tqdm(jobs, desc="teleop-bench", disable=args.no_progress):
        if job in MAPPINGS:
            report["mappings"][job] = bench_mapping(job, args.steps, args.repeats)
        elif job == "batched":
            report["batched"] = bench_batched(args.steps, args.repeats)
        elif job == "async":
            report["async_2_workers_pilot_steps_per_s"] = bench_async(2, args.steps)
        elif job == "ppo":
            report["ppo"] = bench_ppo(args.ppo_steps)
        elif job == "recording":
            report["recording"] = bench_recording(args.steps, args.repeats, video_size)
        else:
            report["render_fps_320x240"] = bench_render(20)
    for name, r in report["mappings"].items():
        raw, env_us = r["raw_mj_step_us"], r["env_us_per_physics_step"]
        rate, rtf, act = r["pilot_steps_per_s"], r["real_time_factor"], r["pilot_us_per_pilot_step"]
        print(
            f"{name:<9} raw mj_step {raw:6.1f} us   env {env_us:6.1f} us/step   ratio {r['ratio']:4.2f}"
            f"   {rate:6.0f} pilot steps/s   RTF {rtf:5.1f}   (pilot {act:.0f} us/step)"
        )
    b = report["batched"]
    rates = ", ".join(f"N={n} {r:.0f} (x{b['scaling'][n]:.2f})" for n, r in b["pilot_steps_per_s"].items())
    print(f"batched vector env, pilot steps/s: {rates}; "
          f"AsyncVectorEnv 2 workers {report['async_2_workers_pilot_steps_per_s']:.0f}")  # fmt: skip
    ppo = report["ppo"]
    rate, minutes = ppo["steps_per_s"], ppo["minutes_per_1M_steps"]
    print(f"PPO Carry-DCM: {rate:.0f} training steps/s, {minutes:.1f} min per 1M steps")
    for name, r in report["recording"].items():
        plain, recorded, pct = r["plain_ms"], r["recorded_ms"], r["overhead_pct"]
        print(
            f"recording {name}: {plain:.2f} -> {recorded:.2f} ms per step ({pct:+.1f} %), saving "
            f"{r['save_ms_per_frame']:.2f} ms per frame: {r['ms_per_frame']:.2f} ms per frame in all"
        )
    print(f"render: {report['render_fps_320x240']:.1f} frames/s at 320x240")
    Path(args.out).write_text(json.dumps(report, indent=2))
    print(f"report: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
