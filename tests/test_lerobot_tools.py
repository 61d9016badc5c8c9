"""LeRobot's own tools on our data and environments: lerobot-train (ACT, a few steps, offline)
on the reference dataset, then lerobot-eval of the trained policy in a teleop environment."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent  # the virtual environment's console scripts


def run(cmd: list[str], tmp: Path) -> None:
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp / "hf"), "MUJOCO_GL": "egl"}
    res = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]


def test_train_act_then_evaluate_it_in_our_environment(tmp_path):
    train = tmp_path / "train"
    run(
        [str(BIN / "lerobot-train"), "--dataset.repo_id=local/reference",
         f"--dataset.root={REPO / 'datasets' / 'reference'}", "--policy.type=act",
         "--policy.device=cpu", "--policy.push_to_hub=false", "--policy.pretrained_backbone_weights=null",
         "--policy.dim_model=64", "--policy.dim_feedforward=128", "--policy.n_encoder_layers=1",
         "--policy.n_decoder_layers=1", "--policy.chunk_size=10", "--policy.n_action_steps=10",
         "--steps=3", "--batch_size=4", "--num_workers=0", "--save_freq=3", "--log_freq=1",
         "--wandb.enable=false", f"--output_dir={train}"],
        tmp_path,
    )  # fmt: skip
    model = train / "checkpoints" / "last" / "pretrained_model"
    assert (model / "model.safetensors").exists()
    out = tmp_path / "eval"
    run(
        [str(BIN / "lerobot-eval"), f"--policy.path={model}", "--env.type=teleop",
         "--env.task=Carry-DCM-v0", "--env.discover_packages_path=teleop_env.lerobot_plugin",
         "--env.episode_length=20", "--eval.n_episodes=1", "--eval.batch_size=1",
         "--policy.device=cpu", f"--output_dir={out}"],
        tmp_path,
    )  # fmt: skip
    overall = json.loads((out / "eval_info.json").read_text())["overall"]
    assert overall["n_episodes"] == 1 and 0.0 <= overall["pc_success"] <= 100.0
