"""LeRobot's own tools on our data and environments: lerobot-train (ACT, a few steps, offline)
on the reference dataset, then lerobot-eval of the trained policy in a teleop environment, which
writes a video of each episode from the plugin's frames."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import av

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent  # the virtual environment's console scripts


def run(cmd: list[str], tmp: Path) -> str:
    """Run a LeRobot command; returns what it printed (stdout and stderr)."""
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp / "hf"), "MUJOCO_GL": "egl"}
    res = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return res.stdout + res.stderr


def test_train_act_then_evaluate_it_in_our_environment(tmp_path):
    train = tmp_path / "train"
    # Loading the plugin (any --X.discover_packages_path) would also keep a failed torchcodec load
    # quiet where FFmpeg's libraries are missing (`make` installs them).
    printed = run(
        [str(BIN / "lerobot-train"), "--env.discover_packages_path=teleop_env.lerobot_plugin",
         "--dataset.repo_id=local/reference",
         f"--dataset.root={REPO / 'datasets' / 'reference'}", "--policy.type=act",
         "--policy.device=cpu", "--policy.push_to_hub=false", "--policy.pretrained_backbone_weights=null",
         "--policy.dim_model=64", "--policy.dim_feedforward=128", "--policy.n_encoder_layers=1",
         "--policy.n_decoder_layers=1", "--policy.chunk_size=10", "--policy.n_action_steps=10",
         "--steps=3", "--batch_size=4", "--num_workers=0", "--save_freq=3", "--log_freq=1",
         "--wandb.enable=false", f"--output_dir={train}"],
        tmp_path,
    )  # fmt: skip
    assert "libavutil" not in printed and "Traceback" not in printed, printed[:3000]
    model = train / "checkpoints" / "last" / "pretrained_model"
    assert (model / "model.safetensors").exists()
    out = tmp_path / "eval"
    printed = run(
        [str(BIN / "lerobot-eval"), f"--policy.path={model}", "--env.type=teleop",
         "--env.task=Carry-DCM-v0", "--env.discover_packages_path=teleop_env.lerobot_plugin",
         "--env.episode_length=20", "--env.height=48", "--env.width=64", "--eval.n_episodes=2",
         "--eval.batch_size=1", "--policy.device=cpu", f"--output_dir={out}"],
        tmp_path,
    )  # fmt: skip
    overall = json.loads((out / "eval_info.json").read_text())["overall"]
    assert overall["n_episodes"] == 2 and 0.0 <= overall["pc_success"] <= 100.0
    # LeRobot writes its videos in threads that may fail with the command still exiting 0.
    videos = sorted((out / "videos").rglob("*.mp4"))
    assert len(videos) == 2, printed[-3000:]
    for video in videos:
        with av.open(str(video)) as container:
            frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
        assert len(frames) == 20 and frames[0].shape == (48, 64, 3) and frames[-1].std() > 5
    assert "libavutil" not in printed and "Traceback" not in printed, printed[:3000]
    assert "does not have 'task_description'" not in printed
