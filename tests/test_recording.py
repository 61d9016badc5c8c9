"""Teleop sessions as LeRobot datasets: exact frames, exact replay, interruption."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from agents.replay import ReplayPilot, load_episode, replay_states
from agents.scripted import ScriptedPilot
from teleop_env.recording import TeleopRecorder, read_sidecar

MAPPINGS = ("Velocity", "DCM", "Manual")
REPO = Path(__file__).resolve().parents[1]


def record_episode(env_id: str, root: Path, seed: int = 0):
    env = gym.make(env_id)
    seen_obs, actions = [], []
    with TeleopRecorder(env, root, pilot={"kind": "scripted", "profile": "expert"}) as rec:
        pilot = ScriptedPilot(env, seed=seed)
        obs, _ = rec.reset(seed=seed)
        while True:
            action = pilot.act(obs)
            seen_obs.append(obs)
            actions.append(action)
            obs, _, term, trunc, _ = rec.step(action)
            if term or trunc:
                break
    return np.array(seen_obs), np.array(actions)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> dict[str, tuple[Path, np.ndarray, np.ndarray]]:
    out = {}
    for mapping in MAPPINGS:
        root = tmp_path_factory.mktemp("ds") / mapping
        out[mapping] = (root, *record_episode(f"teleop/Carry-{mapping}-v0", root, seed=3))
    return out


def test_dataset_loads_offline_with_the_exact_frames(recorded):
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root, obs, actions = recorded["DCM"]
    ds = LeRobotDataset(f"local/{root.name}", root=root, video_backend="pyav")
    assert ds.num_episodes == 1 and len(ds) == len(obs)
    assert ds.fps == 50
    for i in (0, len(obs) // 2, len(obs) - 1):
        frame = ds[i]
        assert np.array_equal(frame["observation.state"].numpy(), obs[i])
        assert np.array_equal(frame["action"].numpy(), actions[i])
        assert frame["task"] == "Carry with the DCM mapping"
    assert bool(ds[len(obs) - 1]["next.done"]) and not bool(ds[0]["next.done"])
    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=16, shuffle=True)))
    assert batch["observation.state"].shape == (16, obs.shape[1])
    meta = read_sidecar(root)[0]
    assert meta["env_id"] == "teleop/Carry-DCM-v0" and meta["seed"] == 3
    assert meta["pilot"] == {"kind": "scripted", "profile": "expert"}
    assert set(meta["versions"]) == {"teleop_env", "mujoco", "gymnasium", "lerobot"}
    assert meta["episode_metrics"]["success"] == 1.0


@pytest.mark.parametrize("mapping", MAPPINGS)
def test_recorded_pilot_reproduces_the_episode(recorded, mapping):
    root = recorded[mapping][0]
    states = load_episode(root, 0, columns=("mujoco_state",))["mujoco_state"]
    pilot = ReplayPilot(root, 0)
    env, seed, options = pilot.make_env()
    obs, _ = env.reset(seed=seed, options=options)
    u = env.unwrapped
    state = np.empty(states.shape[1])
    for i in range(len(pilot.actions)):
        mujoco.mj_getState(u.model, u.data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        assert np.max(np.abs(state - states[i])) < 1e-9, f"frame {i}"
        obs, _, term, trunc, _ = env.step(pilot.act(obs))
    assert term or trunc


def test_state_replay_sets_the_recorded_states(recorded):
    root = recorded["Manual"][0]
    env = gym.make("teleop/Carry-Manual-v0")
    env.reset(seed=0)
    states = load_episode(root, 0, columns=("mujoco_state",))["mujoco_state"]
    frames = list(replay_states(env, root, 0))
    u = env.unwrapped
    now = np.empty(states.shape[1])
    mujoco.mj_getState(u.model, u.data, now, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    assert frames[-1] == len(states) - 1 and np.array_equal(now, states[-1])


def test_replay_flies_the_episode_recorded_at_the_seed_and_refuses_any_other(recorded):
    from agents.factory import make_pilot
    from teleop_env.evaluation import rollout

    root = recorded["DCM"][0]
    env = gym.make("teleop/Carry-DCM-v0")
    pilot, info = make_pilot(f"replay:{root}", env, 3)
    assert info["episode"] == 0
    assert rollout(env, pilot, 3).metrics == read_sidecar(root)[0]["episode_metrics"]
    with pytest.raises(ValueError, match="no episode recorded at seed 0; it holds seeds 3-3"):
        make_pilot(f"replay:{root}", env, 0)  # it would fly seed 0's episode with seed 3's actions
    with pytest.raises(ValueError, match=re.escape("DCM-v0 with {}, not on teleop/Carry-Manual")):
        make_pilot(f"replay:{root}", gym.make("teleop/Carry-Manual-v0"), 3)
    with pytest.raises(ValueError, match=re.escape("{'K_fb': 0.5}")):
        make_pilot(f"replay:{root}", gym.make("teleop/Carry-DCM-v0", K_fb=0.5), 3)


def test_reading_a_folder_that_is_no_complete_dataset_says_what_is_wrong(recorded, tmp_path):
    import shutil

    from teleop_env.apps import record
    from teleop_env.recording import open_dataset

    with pytest.raises(ValueError, match="does not exist"):
        open_dataset(tmp_path / "nothing")
    broken = tmp_path / "broken"
    shutil.copytree(recorded["Velocity"][0], broken)
    (broken / "meta" / "info.json").unlink()
    with pytest.raises(ValueError, match="not a complete LeRobot dataset"):  # not "cannot reach the Hub"
        load_episode(broken)
    killed = tmp_path / "killed"
    shutil.copytree(recorded["Velocity"][0], killed)
    (killed / "data" / "chunk-000" / "file-009.parquet").write_bytes(b"PAR1 cut short")
    with pytest.raises(ValueError, match="--resume --episodes 0"):
        load_episode(killed)
    assert record.main(["--env", "teleop/Carry-Velocity-v0", "--out", str(killed), "--resume",
                        "--episodes", "0", "--no-progress"]) == 0  # fmt: skip
    assert len(load_episode(killed)["action"]) == len(recorded["Velocity"][2])


def test_refuses_an_existing_folder(recorded):
    with pytest.raises(ValueError, match="already exists"):
        TeleopRecorder(gym.make("teleop/Carry-DCM-v0"), recorded["DCM"][0])


def _record_in_background(out: Path) -> subprocess.Popen:
    """A recording of many episodes (it must still be running when signalled), once one is saved."""
    cmd = [sys.executable, "-m", "teleop_env.apps.record", "--env", "teleop/Carry-Velocity-v0",
           "--episodes", "100", "--out", str(out), "--no-progress"]  # fmt: skip
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    # Python ignores SIGINT when started with it ignored (a background job of a script): undo that.
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # fmt: skip
    sidecar = out / "meta" / "teleop_episodes.jsonl"
    deadline = time.monotonic() + 240
    while not (sidecar.exists() and sidecar.read_text().count("\n") >= 1):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no episode was saved"
        time.sleep(0.2)
    time.sleep(0.5)  # into the next episode
    return proc


def test_sigint_keeps_the_completed_episodes(tmp_path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    out = tmp_path / "interrupted"
    proc = _record_in_background(out)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=120) == 130
    saved = len(read_sidecar(out))
    ds = LeRobotDataset("local/interrupted", root=out, video_backend="pyav")
    assert saved >= 1 and ds.num_episodes == saved


def test_camera_video_is_recorded_and_decodes(tmp_path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    env = gym.make("teleop/Carry-Velocity-v0", max_episode_steps=40)
    root = tmp_path / "video"
    with TeleopRecorder(env, root, video=("fpv",), video_size=(48, 64)) as rec:
        for seed in (0, 1):  # the second goes to a video file of its own, after the first's commit
            obs, _ = rec.reset(seed=seed)
            pilot = ScriptedPilot(env, seed=seed)
            for _ in range(40):
                obs, _, term, trunc, _ = rec.step(pilot.act(obs))
                if term or trunc:
                    break
    ds = LeRobotDataset("local/video", root=root, video_backend="pyav")
    assert ds.num_episodes == 2
    for i in (10, len(ds) - 10):
        frame = ds[i]["observation.images.fpv"]
        assert tuple(frame.shape) == (3, 48, 64) and float(frame.mean()) > 0.05
    with pytest.raises(ValueError, match="camera"):
        TeleopRecorder(gym.make("teleop/Carry-Velocity-v0"), tmp_path / "bad", video=("side",))


def test_only_success_keeps_successful_episodes_only(tmp_path):
    from teleop_env.apps import record

    out = tmp_path / "only"
    args = ["--env", "teleop/Carry-Velocity-v0", "--episodes", "1", "--out", str(out), "--no-progress"]
    assert record.main([*args, "--only-success"]) == 0
    assert len(read_sidecar(out)) == 1  # the expert carries the box
    failing = ["--kwargs", '{"max_episode_steps": 5}']  # no one carries the box in 0.1 s
    assert record.main([*args, "--resume", "--only-success", *failing]) == 0
    assert len(read_sidecar(out)) == 1
    assert record.main(args) == 2  # exists: neither --resume nor --force
    assert record.main([*args, "--force"]) == 0 and len(read_sidecar(out)) == 1
