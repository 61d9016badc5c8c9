"""Episodes in worker processes and as Ray tasks give exactly the results of a serial run."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from teleop_env import parallel
from teleop_env.apps import eval as eval_app
from teleop_env.apps import record as record_app
from teleop_env.apps.jobs import run_episode
from teleop_env.recording import read_sidecar

pytestmark = pytest.mark.slow  # whole episodes or training: `-m "not slow"` skips them

JOBS = [("teleop/Carry-Velocity-v0", "scripted:expert", seed, {}) for seed in (0, 1, 2)]


def _metrics(episodes) -> list[list[float]]:
    return [[e.metrics[k] for k in sorted(e.metrics)] for e in episodes]


def test_worker_processes_give_the_serial_results_in_order():
    serial = list(parallel.imap(run_episode, JOBS, progress=False))
    pooled = list(parallel.imap(run_episode, JOBS, workers=2, progress=False))
    assert [e.seed for e in pooled] == [0, 1, 2]
    np.testing.assert_equal(_metrics(pooled), _metrics(serial))  # NaNs compare equal here


def _dies_at_two(x: int) -> int:
    if x == 2:
        os._exit(3)  # as a segfault or the OOM killer would end it
    return x


def test_a_worker_that_dies_fails_the_run_instead_of_hanging_it():
    from concurrent.futures.process import BrokenProcessPool

    with pytest.raises(BrokenProcessPool):
        list(parallel.imap(_dies_at_two, [(i,) for i in range(6)], workers=2, progress=False))


def test_bad_worker_counts_are_refused():
    with pytest.raises(ValueError, match="workers must be at least 1, got 0"):
        list(parallel.imap(run_episode, JOBS, workers=0))


def test_ray_tasks_on_a_local_ray_give_the_serial_results(tmp_path):
    pytest.importorskip("ray")
    args = ["--env", "teleop/Carry-Velocity-v0", "--seeds", "2", "--first-seed", "0", "--no-progress"]
    assert eval_app.main([*args, "--out", str(tmp_path / "serial")]) == 0
    assert eval_app.main([*args, "--out", str(tmp_path / "ray"), "--ray"]) == 0
    serial, ray = (json.loads((tmp_path / k / "eval.json").read_text()) for k in ("serial", "ray"))
    assert ray == serial


def test_recording_with_workers_writes_the_serial_dataset(tmp_path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    args = ["--env", "teleop/Carry-DCM-v0", "--episodes", "2", "--seed", "3", "--no-progress"]
    assert record_app.main([*args, "--out", str(tmp_path / "serial")]) == 0
    assert record_app.main([*args, "--out", str(tmp_path / "pooled"), "--workers", "2"]) == 0
    lines = {k: read_sidecar(tmp_path / k) for k in ("serial", "pooled")}
    assert [m["seed"] for m in lines["pooled"]] == [3, 4]
    assert [m["episode_metrics"] for m in lines["pooled"]] == [m["episode_metrics"] for m in lines["serial"]]
    data = {
        k: LeRobotDataset(f"local/{k}", root=tmp_path / k, video_backend="pyav").hf_dataset.with_format(
            "numpy"
        )
        for k in ("serial", "pooled")
    }
    for column in ("observation.state", "action", "mujoco_state", "episode_index"):
        np.testing.assert_array_equal(np.stack(data["pooled"][column]), np.stack(data["serial"][column]))
