"""LeRobot's failed torchcodec load is dropped, and nothing else it logs; the viewer of the `viz`
extra reads our datasets."""

from __future__ import annotations

import logging
import os
import subprocess
import sys

import pytest

import teleop_env  # noqa: F401  (installs the filter, as every entry point does)
from teleop_env import quiet


def test_only_the_torchcodec_fallback_is_dropped(caplog):
    from lerobot.utils.import_utils import get_safe_default_video_backend

    caplog.set_level(logging.DEBUG)
    assert get_safe_default_video_backend() == "pyav"  # torchcodec cannot load here: it tried
    logger = logging.getLogger(quiet.TORCHCODEC_LOGGER)
    logger.warning("some other trouble")
    passed = [r.getMessage() for r in caplog.records if r.name == quiet.TORCHCODEC_LOGGER]
    assert passed == ["some other trouble"]
    quiet.silence_torchcodec()  # again: still one filter
    assert sum(isinstance(f, quiet._DropTorchcodecFallback) for f in logger.filters) == 1


def test_lerobot_dataset_viz_reads_a_recorded_episode(tmp_path):
    pytest.importorskip("rerun", reason="the viz extra (rerun-sdk) is not installed")
    from teleop_env.apps import record

    root = tmp_path / "ds"
    assert record.main(["--env", "teleop/Carry-DCM-v0", "--out", str(root), "--kwargs", '{"duration": 0.2}',
                        "--no-progress"]) == 0  # fmt: skip
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}
    res = subprocess.run(
        [sys.executable, "-m", "lerobot.scripts.lerobot_dataset_viz", "--repo-id", "local/ds", "--root",
         str(root), "--episode-index", "0", "--save", "1", "--output-dir", str(tmp_path / "rrd"),
         "--num-workers", "0"],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    (saved,) = (tmp_path / "rrd").glob("*.rrd")
    assert saved.stat().st_size > 10_000
