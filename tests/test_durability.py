"""Recording that loses nothing: commits, recovery after a kill at any point, the lock, --force,
resumed seeds."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import gymnasium as gym
import pytest

from teleop_env import durability
from teleop_env.apps import record
from teleop_env.recording import EpisodeLogger, TeleopRecorder, next_seed, read_sidecar

pytestmark = pytest.mark.slow  # subprocesses recording episodes
REPO = Path(__file__).resolve().parents[1]
ENV_ID = "teleop/Carry-Velocity-v0"
SHORT = {"duration": 0.4}  # 20 pilot steps: episodes of a fraction of a second
ENV = {**os.environ, "HF_HUB_OFFLINE": "1"}


def load(root: Path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(f"local/{root.name}", root=root, video_backend="pyav")


def record_cmd(out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "teleop_env.apps.record", "--env", ENV_ID, "--out", str(out),
            "--kwargs", json.dumps(SHORT), "--no-progress", *args]  # fmt: skip


def start_recording(out: Path, *args: str, saved: int = 3) -> subprocess.Popen:
    """A long recording, returned once ``saved`` episodes are in the sidecar."""
    proc = subprocess.Popen(record_cmd(out, "--episodes", "1000", *args), cwd=REPO, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 240
    while len(read_sidecar(out) if (out / durability.SIDECAR).exists() else []) < saved:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the recording saved too few episodes"
        time.sleep(0.1)
    return proc


def assert_complete(out: Path) -> int:
    """The dataset loads, with one sidecar line per episode and distinct, consecutive seeds."""
    lines = read_sidecar(out)
    ds = load(out)
    assert ds.num_episodes == len(lines) >= 1
    assert [line["episode_index"] for line in lines] == list(range(len(lines)))
    seeds = [line["seed"] for line in lines]
    assert seeds == list(range(seeds[0], seeds[0] + len(seeds)))
    assert len(ds) == sum(line["frames"] for line in lines)
    return len(lines)


def children(proc: subprocess.Popen) -> list[str]:
    pids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert pids, "no worker processes"
    return pids


def running(pid: str) -> bool:
    """Whether the process runs (a zombie, dead but not yet reaped, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def assert_stopped(pids: list[str]) -> None:
    deadline = time.monotonic() + 10
    while (alive := [p for p in pids if running(p)]) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive, f"workers outlived the recorder: {alive}"


def test_sigkill_keeps_every_completed_episode_and_resume_continues(tmp_path):
    out = tmp_path / "killed"
    proc = start_recording(out, "--workers", "2")
    workers = children(proc)
    proc.kill()
    proc.wait(timeout=60)
    assert_stopped(workers)  # the parent-death signal: no orphan goes on recording
    kept = assert_complete(out)  # loads as it is: an episode in progress lives in memory only
    res = subprocess.run(record_cmd(out, "--resume", "--episodes", "2"), cwd=REPO, env=ENV,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert f"{kept + 2} in all" in res.stdout
    assert assert_complete(out) == kept + 2  # seeds continue: none twice


CRASH = """
import os, sys
import gymnasium as gym
import pyarrow.parquet as pq
import teleop_env
from teleop_env import durability
from teleop_env.recording import EpisodeLogger, TeleopRecorder

where, out = sys.argv[1], sys.argv[2]
make = lambda: gym.make("{env}", duration=0.4)
logger = EpisodeLogger(make())
episodes = []
for seed in range(3):
    obs, _ = logger.reset(seed=seed)
    while logger.last is None or logger.last.seed != seed:
        logger.step(logger.action_space.sample() * 0)
    episodes.append(logger.last)
rec = TeleopRecorder(make(), out)
rec.write(episodes[0])
rec.write(episodes[1])
die = lambda *a, **k: os._exit(9)
if where == "data":  # LeRobot closing the episode's data file
    pq.ParquetWriter.close = die
elif where == "info":  # LeRobot rewriting info.json halfway
    import lerobot.datasets.dataset_metadata as m
    real = m.write_info
    def half(info, root):
        real(info, root)
        p = root / "meta" / "info.json"
        p.write_text(p.read_text()[:40])
        os._exit(9)
    m.write_info = half
elif where == "record":  # between the files and the commit record
    real_write = durability.atomic_write
    def atomic_write(path, data):
        return die() if path.name.endswith("commit.json") else real_write(path, data)
    durability.atomic_write = atomic_write
elif where == "sidecar":  # after the commit record, before the sidecar line
    real_open = open
    import builtins
    def append_dies(p, *a, **k):
        return die() if str(p).endswith(".jsonl") and a[:1] == ("a",) else real_open(p, *a, **k)
    builtins.open = append_dies
rec.write(episodes[2])
print("not killed")
"""


@pytest.mark.parametrize("where", ["data", "info", "record", "sidecar"])
def test_a_kill_while_an_episode_is_written_costs_only_that_episode(tmp_path, where):
    out = tmp_path / "ds"
    script = textwrap.dedent(CRASH.format(env=ENV_ID))
    res = subprocess.run([sys.executable, "-c", script, where, str(out)], cwd=REPO, env=ENV,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert res.returncode == 9, res.stdout + res.stderr
    with TeleopRecorder(gym.make(ENV_ID, **SHORT), out, resume=True) as rec:
        expected = 3 if where == "sidecar" else 2  # the third was committed, its line restored
        assert rec.num_episodes == expected
        assert rec.recovered, "recovery had something to undo"
    assert assert_complete(out) == expected


def test_sigterm_with_workers_stops_them_and_keeps_the_episodes(tmp_path):
    out = tmp_path / "term"
    proc = start_recording(out, "--workers", "2", saved=2)
    workers = children(proc)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 130
    assert_stopped(workers)
    assert assert_complete(out) >= 2


def test_a_second_writer_is_refused_naming_the_first(tmp_path, capsys):
    out = tmp_path / "locked"
    with TeleopRecorder(gym.make(ENV_ID, **SHORT), out):
        with pytest.raises(durability.DatasetBusyError, match=f"being written by pid {os.getpid()}"):
            TeleopRecorder(gym.make(ENV_ID, **SHORT), out, resume=True)
        args = ["--env", ENV_ID, "--out", str(out), "--no-progress", "--kwargs", json.dumps(SHORT)]
        assert record.main([*args, "--resume"]) == 2
        assert record.main([*args, "--force"]) == 2  # never deletes a dataset being written
        err = capsys.readouterr().err
        assert err.count(f"being written by pid {os.getpid()}") == 2
        assert out.exists()
    assert record.main([*args, "--resume"]) == 0  # released by close()


def test_force_replaces_only_a_dataset_of_this_project(tmp_path, capsys):
    folder = tmp_path / "my_project"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    args = ["--env", ENV_ID, "--out", str(folder), "--no-progress", "--kwargs", json.dumps(SHORT)]
    assert record.main([*args, "--force"]) == 2
    assert "not one" in capsys.readouterr().err and (folder / "notes.txt").read_text() == "mine"
    assert record.main([*args, "--resume"]) == 2  # nor is it resumed
    ours = tmp_path / "ours"
    mine = [*args[:3], str(ours), *args[4:]]
    assert record.main(mine) == 0
    assert record.main([*mine, "--force", "--workers", "0"]) == 2  # refused before anything is deleted
    assert record.main([*mine, "--force"]) == 0
    assert assert_complete(ours) == 1
    (ours / "README.md").write_text("notes beside the dataset")  # neither uncommitted nor removed
    assert record.main([*mine, "--resume", "--video", "fpv"]) == 2  # other features: refused at once
    assert "features differ" in capsys.readouterr().err
    assert record.main([*mine, "--resume"]) == 0
    assert assert_complete(ours) == 2 and (ours / "README.md").exists()


def test_sighup_ignored_by_nohup_stays_ignored():
    from teleop_env.recording import stop_signals_interrupt

    before = {s: signal.getsignal(s) for s in (signal.SIGHUP, signal.SIGTERM)}
    try:
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        stop_signals_interrupt()
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL  # SIGTERM now stops like Ctrl-C
    finally:
        for s, h in before.items():
            signal.signal(s, h)


def test_resume_continues_after_the_recorded_seeds_even_with_only_success(tmp_path):
    logger = EpisodeLogger(gym.make(ENV_ID, **SHORT))
    episodes = []
    for seed in (0, 1, 2):
        logger.reset(seed=seed)
        while logger.last is None or logger.last.seed != seed:
            logger.step(logger.action_space.sample() * 0)
        episodes.append(logger.last)
    out = tmp_path / "seeds"
    episodes[2].metrics = {**episodes[2].metrics, "success": 1.0}  # as if only seed 2 succeeded
    with TeleopRecorder(gym.make(ENV_ID, **SHORT), out, only_success=True) as rec:
        assert [rec.write(e) for e in episodes] == [False, False, True]
    assert next_seed(out, 0) == 3  # not 1, the count of kept episodes: seed 2 would come again
    assert next_seed(out, 10) == 10
    rec = TeleopRecorder(gym.make(ENV_ID, **SHORT), out, resume=True)
    with rec, pytest.raises(ValueError, match="seed 2 is already recorded"):
        rec.write(episodes[2])
    assert [line["seed"] for line in read_sidecar(out)] == [2]


def test_a_dataset_recorded_before_commits_is_resumed(tmp_path):
    import shutil

    out = tmp_path / "old"
    shutil.copytree(REPO / "datasets" / "reference", out)
    before = len(read_sidecar(out))
    env_id = read_sidecar(out)[0]["env_id"]
    assert not (out / durability.COMMIT).exists()
    args = ["--env", env_id, "--out", str(out), "--no-progress", "--kwargs", json.dumps(SHORT)]
    assert record.main([*args, "--resume"]) == 0
    assert load(out).num_episodes == len(read_sidecar(out)) == before + 1
