"""``lerobot:PATH`` pilots: a policy that ``lerobot-train`` wrote, on a dataset ``teleop-record``
recorded in the test, flies in ``teleop-eval`` with every metric; a folder that is not such a
policy fails in one line naming the problem, before anything in it is loaded."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from safetensors.torch import save_file

import teleop_env  # noqa: F401  (registers the IDs)
from agents.factory import make_pilot, parse_spec
from agents.lerobot_pilot import observation_shapes
from teleop_env.apps import eval as eval_app
from teleop_env.apps import record
from teleop_env.apps.jobs import run_episode
from teleop_env.metrics import METRIC_NAMES

BIN = Path(sys.executable).parent  # the virtual environment's console scripts
ENV_ID = "teleop/Carry-DCM-v0"
SHORT = '{"duration": 1}'  # 1 s episodes: 50 pilot steps


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    """A tiny ACT (state only) trained for 2 steps by lerobot-train on two 1 s episodes recorded here."""
    tmp = tmp_path_factory.mktemp("lerobot")
    data = tmp / "carry_dcm"
    assert record.main(["--env", ENV_ID, "--pilot", "scripted:expert", "--episodes", "2", "--kwargs", SHORT,
                        "--out", str(data), "--no-progress"]) == 0  # fmt: skip
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp / "hf"), "OPENBLAS_NUM_THREADS": "1"}
    cmd = [str(BIN / "lerobot-train"), "--env.discover_packages_path=teleop_env.lerobot_plugin",
           "--dataset.repo_id=local/carry_dcm", f"--dataset.root={data}", "--policy.type=act",
           "--policy.device=cpu", "--policy.push_to_hub=false", "--policy.pretrained_backbone_weights=null",
           "--policy.dim_model=16", "--policy.n_heads=2", "--policy.dim_feedforward=32",
           "--policy.n_encoder_layers=1", "--policy.n_decoder_layers=1", "--policy.use_vae=false",
           "--policy.chunk_size=5", "--policy.n_action_steps=1", "--policy.temporal_ensemble_coeff=0.01",
           "--steps=2", "--batch_size=4", "--num_workers=0", "--save_freq=2", "--wandb.enable=false",
           f"--output_dir={tmp / 'train'}"]  # fmt: skip
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return tmp / "train" / "checkpoints" / "last" / "pretrained_model"


@pytest.mark.slow
def test_teleop_eval_flies_a_policy_lerobot_train_wrote(trained, tmp_path, capsys):
    out = tmp_path / "eval"
    spec = f"lerobot:{trained}"
    code = eval_app.main(["--env", ENV_ID, "--pilot", spec, "--seeds", "2", "--kwargs", SHORT,
                          "--out", str(out), "--no-progress"])  # fmt: skip
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "Loading weights" not in printed.out  # LeRobot's print per load stays out of the table
    report = json.loads((out / "eval.json").read_text())[f"{ENV_ID} {spec}"]
    assert [e["seed"] for e in report["episodes"]] == [100000, 100001]  # the benchmark seeds
    assert set(METRIC_NAMES) <= set(report["summary"]) and report["summary"]["success"]["n"] == 2
    for episode in report["episodes"]:
        assert set(METRIC_NAMES) <= set(episode)
    assert spec in (out / "eval.csv").read_text()


@pytest.mark.slow
def test_the_pilot_is_given_the_recorded_features_and_flies_the_same_at_a_seed(trained):
    env = gym.make(ENV_ID, duration=0.2)
    pilot, info = make_pilot(f"lerobot:{trained}", env, seed=7)
    assert info == {"kind": "lerobot", "path": str(trained), "policy_type": "act"}
    # lerobot-train took every observation.* feature the recording holds, named as it names them.
    expected = {k for k in observation_shapes() if k != "action"}
    assert set(pilot.inputs) == expected
    obs, _ = env.reset(seed=7)
    action = pilot.act(obs)
    assert action.dtype == np.float32 and action.shape == env.action_space.shape
    env.close()
    kwargs = {"duration": 0.4}
    first, again = (run_episode(ENV_ID, f"lerobot:{trained}", 7, kwargs, trace=True) for _ in range(2))
    assert first.metrics == again.metrics
    np.testing.assert_array_equal(first.trace["theta_H"], again.trace["theta_H"])


# --- folders that are refused, each in one line, before anything in them loads -----------------
def _folder(root: Path) -> Path:
    """A folder that passes every check (it is not trained: nothing here loads it)."""
    root.mkdir()
    feats = {k: {"type": t, "shape": list(s)} for k, (t, s) in observation_shapes().items()}
    inputs = {k: v for k, v in feats.items() if k in ("observation.state", "observation.environment_state")}
    config = {"type": "act", "input_features": inputs, "output_features": {"action": feats["action"]}}
    (root / "config.json").write_text(json.dumps(config))
    save_file({"w": torch.zeros(1)}, str(root / "model.safetensors"))
    for name, step in (("policy_preprocessor", "normalizer_processor"),
                       ("policy_postprocessor", "unnormalizer_processor")):  # fmt: skip
        state = f"{name}_step_0_{step}.safetensors"
        save_file({"action.mean": torch.zeros(7)}, str(root / state))
        steps = [{"registry_name": step, "config": {}, "state_file": state},
                 {"registry_name": "device_processor", "config": {"device": "cpu"}}]  # fmt: skip
        (root / f"{name}.json").write_text(json.dumps({"name": name, "steps": steps}))
    return root


def _refused(spec: str) -> str:
    with pytest.raises(ValueError) as err:
        parse_spec(spec)
    message = str(err.value)
    assert "\n" not in message, message
    return message


def _edit(file: Path, change) -> None:
    data = json.loads(file.read_text())
    change(data)
    file.write_text(json.dumps(data))


def test_a_well_formed_folder_passes_the_checks(tmp_path):
    assert parse_spec(f"lerobot:{_folder(tmp_path / 'p')}")[0] == "lerobot"


def test_a_missing_folder_or_files_are_named(tmp_path):
    assert "is not a folder" in _refused(f"lerobot:{tmp_path / 'nowhere'}")
    assert "need a path" in _refused("lerobot:")
    out = tmp_path / "out"  # lerobot-train's --output_dir rather than the policy in it
    shutil.copytree(_folder(tmp_path / "p"), out / "checkpoints" / "last" / "pretrained_model")
    message = _refused(f"lerobot:{out}")
    assert "config.json is missing" in message and "checkpoints/last/pretrained_model" in message
    for name in ("model.safetensors", "policy_preprocessor.json", "policy_postprocessor.json",
                 "policy_preprocessor_step_0_normalizer_processor.safetensors"):  # fmt: skip
        folder = _folder(tmp_path / name)
        (folder / name).unlink()
        assert f"{folder / name} is missing" in _refused(f"lerobot:{folder}")


def test_an_unknown_policy_type_or_a_peft_adapter_is_refused(tmp_path):
    folder = _folder(tmp_path / "p")
    _edit(folder / "config.json", lambda c: c.update(type="no_such_policy"))
    message = _refused(f"lerobot:{folder}")
    assert "policy type 'no_such_policy' is not one LeRobot 0.6.1 knows" in message and "act" in message
    _edit(folder / "config.json", lambda c: c.update(type="act", use_peft=True))
    assert "PEFT" in _refused(f"lerobot:{folder}")
    (folder / "config.json").write_text("{not json")
    assert "is not valid JSON" in _refused(f"lerobot:{folder}")


def test_features_the_environment_does_not_give_are_refused(tmp_path):
    cases = {
        "of shape [19]": lambda c: c["input_features"]["observation.state"].update(shape=[19]),
        "camera images": lambda c: c["input_features"].update(
            {"observation.images.fpv": {"type": "VISUAL", "shape": [3, 96, 128]}}
        ),
        "'observation.lidar' is not one": lambda c: c["input_features"].update(
            {"observation.lidar": {"type": "STATE", "shape": [4]}}
        ),
        "'action' is ACTION of shape [6]": lambda c: c["output_features"]["action"].update(shape=[6]),
        "no input_features": lambda c: c.update(input_features={}),
    }
    for i, (expected, change) in enumerate(cases.items()):
        folder = _folder(tmp_path / str(i))
        _edit(folder / "config.json", change)
        assert expected in _refused(f"lerobot:{folder}")


def test_nothing_that_would_unpickle_or_run_code_is_loaded(tmp_path):
    marker = tmp_path / "ran"
    # A pickle where the weights should be (torch's old format is a pickle too): never unpickled.
    folder = _folder(tmp_path / "pickle")
    (folder / "model.safetensors").write_bytes(pickle.dumps({"w": np.zeros(1)}))
    assert "model.safetensors is not a safetensors file" in _refused(f"lerobot:{folder}")
    # A processor step given by class: LeRobot would import it and call it with the config.
    folder = _folder(tmp_path / "class")
    step = {"class": "subprocess.Popen", "config": {"args": ["touch", str(marker)]}}
    _edit(folder / "policy_preprocessor.json", lambda p: p["steps"].insert(0, step))
    assert "names the class 'subprocess.Popen'" in _refused(f"lerobot:{folder}")
    # A registered step that loads more than data, and a state file outside the folder.
    folder = _folder(tmp_path / "tokenizer")
    _edit(folder / "policy_preprocessor.json",
          lambda p: p["steps"].insert(0, {"registry_name": "tokenizer_processor", "config": {}}))  # fmt: skip
    assert "'tokenizer_processor', not one of the data-only steps" in _refused(f"lerobot:{folder}")
    folder = _folder(tmp_path / "outside")
    _edit(folder / "policy_postprocessor.json",
          lambda p: p["steps"][0].update(state_file="../elsewhere.safetensors"))  # fmt: skip
    assert "must be a .safetensors file in the folder" in _refused(f"lerobot:{folder}")
    assert not marker.exists()


def test_teleop_eval_says_what_is_wrong_in_one_line_and_exits_2(tmp_path, capsys):
    folder = _folder(tmp_path / "p")
    (folder / "model.safetensors").unlink()
    code = eval_app.main(["--env", ENV_ID, "--pilot", f"lerobot:{folder}", "--seeds", "1",
                          "--out", str(tmp_path / "eval"), "--no-progress"])  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0 and "model.safetensors is missing" in err
