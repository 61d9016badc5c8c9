"""torchcodec, LeRobot's default video decoder, loads beside the FFmpeg libraries that `make`
installs and decodes our videos frame for frame as PyAV does; LeRobot's own tools (the viewer of
the `viz` extra here) then print no traceback of it. Where it cannot load, our processes drop
LeRobot's warning of that, and nothing else LeRobot logs."""

from __future__ import annotations

import importlib
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

import teleop_env  # noqa: F401  (installs the filter, as every entry point does)
from teleop_env import quiet
from teleop_env.apps import record

BIN = Path(sys.executable).parent  # the virtual environment's console scripts
NO_FFMPEG = "torchcodec cannot load here: `make test` installs Debian's FFmpeg 5.1 libraries (as root)"
FPV = "observation.images.fpv"


def torchcodec_loads() -> bool:
    try:
        importlib.import_module("torchcodec")
    except (ImportError, OSError, RuntimeError):  # what LeRobot catches
        return False
    return True


def record_video(root: Path, seconds: float) -> None:
    args = ["--env", "teleop/Carry-DCM-v0", "--out", str(root), "--video", "fpv", "--video-size", "48x64",
            "--video-quality", "fast", "--kwargs", f'{{"duration": {seconds}}}', "--no-progress"]  # fmt: skip
    assert record.main(args) == 0


def test_only_the_torchcodec_fallback_is_dropped(caplog, monkeypatch):
    from lerobot.utils import import_utils

    real = importlib.import_module

    def without_ffmpeg(name, *args, **kwargs):  # torchcodec's load as it fails without FFmpeg
        if name == "torchcodec":
            raise OSError("libavutil.so.60: cannot open shared object file: No such file or directory")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(import_utils.importlib, "import_module", without_ffmpeg)
    caplog.set_level(logging.DEBUG)
    assert import_utils.get_safe_default_video_backend() == "pyav"  # LeRobot logged its fallback
    logger = logging.getLogger(quiet.TORCHCODEC_LOGGER)
    logger.warning("some other trouble")
    passed = [r.getMessage() for r in caplog.records if r.name == quiet.TORCHCODEC_LOGGER]
    assert passed == ["some other trouble"]
    quiet.silence_torchcodec()  # again: still one filter
    assert sum(isinstance(f, quiet._DropTorchcodecFallback) for f in logger.filters) == 1


def test_torchcodec_decodes_our_videos_as_pyav_does(tmp_path):
    if not torchcodec_loads():
        pytest.skip(NO_FFMPEG)
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = tmp_path / "ds"
    record_video(root, 0.4)
    pyav = LeRobotDataset("local/ds", root=root, video_backend="pyav")
    codec = LeRobotDataset("local/ds", root=root, video_backend="torchcodec")
    assert len(pyav) == len(codec) == 20
    for i in range(len(pyav)):
        a, b = pyav[i][FPV], codec[i][FPV]
        assert a.shape == b.shape == (3, 48, 64) and torch.equal(a, b), i
    assert pyav[len(pyav) - 1][FPV].std() > 0.02  # a picture, not a blank frame


def test_lerobot_dataset_viz_reads_a_recorded_episode_without_torchcodec_noise(tmp_path):
    pytest.importorskip("rerun", reason="the viz extra (rerun-sdk) is not installed")
    root = tmp_path / "ds"
    record_video(root, 0.2)
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}
    res = subprocess.run(
        [str(BIN / "lerobot-dataset-viz"), "--repo-id", "local/ds", "--root", str(root), "--episode-index",
         "0", "--save", "1", "--output-dir", str(tmp_path / "rrd"), "--num-workers", "2"],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    (saved,) = (tmp_path / "rrd").glob("*.rrd")
    assert saved.stat().st_size > 10_000
    if not torchcodec_loads():
        pytest.skip(f"{NO_FFMPEG}, so the viewer printed its traceback")
    printed = res.stdout + res.stderr
    for noise in ("Traceback", "libavutil", "cannot be loaded", "Falling back to 'pyav'"):
        assert noise not in printed, printed[-3000:]
