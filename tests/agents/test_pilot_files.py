"""Pilot folders are data only: loading a pilot runs no code from its files, a broken folder fails
in one line naming the file, old pickled folders are refused and convert (when trusted) to pilots
that act as they did, and BC never learns from or writes NaNs."""

from __future__ import annotations

import base64
import contextlib
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents.convert import convert_trusted
from agents.convert import main as convert_main
from agents.factory import make_pilot
from agents.learned import BCPilot, SB3Pilot, _make_env, _mlp, _save_bc, pilot_actions, train_bc
from agents.pilot_files import normalize_obs
from teleop_env.apps import compare, train
from teleop_env.apps import eval as eval_app

ZOO = Path("agents/zoo")
PPO_DIR, BC_DIR = ZOO / "ppo_carry_dcm", ZOO / "bc_boxlift_dcm"
ENV_ID = "teleop/Carry-DCM-v0"


class _Payload:
    """Unpickled, it creates the file ``marker``: what a crafted pilot file could do."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return open, (str(self.marker), "w")


@pytest.fixture(scope="module")
def env() -> gym.Env:
    env = gym.make(ENV_ID)
    yield env
    env.close()


def _folder(tmp_path: Path, source: Path, name: str = "pilot") -> Path:
    return Path(shutil.copytree(source, tmp_path / name))


def _old_meta(folder: Path, algo: str) -> None:
    """A meta.json as the old format wrote it (no "format")."""
    folder.mkdir(parents=True, exist_ok=True)
    actions = pilot_actions(ENV_ID) if algo != "BC" else None
    (folder / "meta.json").write_text(json.dumps({"algo": algo, "env_id": ENV_ID, "pilot_actions": actions}))


def _crafted_sb3_zip(file: Path, marker: Path) -> None:
    """A model.zip whose "data" holds a serialised object, as SB3's own do, that creates ``marker``."""
    serialized = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    with zipfile.ZipFile(file, "w") as z:
        z.writestr("data", json.dumps({"policy_class": {":type:": "type", ":serialized:": serialized}}))
        z.writestr("policy.pth", b"")


# --- crafted files ------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["sb3", "bc"])
def test_crafted_pickles_of_an_old_format_folder_run_nothing(tmp_path, env, kind):
    folder, marker = tmp_path / "old", tmp_path / "marker"
    _old_meta(folder, "PPO" if kind == "sb3" else "BC")
    if kind == "sb3":
        _crafted_sb3_zip(folder / "model.zip", marker)
        (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    else:
        torch.save({"state_dict": _Payload(marker), "mean": _Payload(marker)}, folder / "bc.pt")
    with pytest.raises(ValueError, match=r"old-format pilot .* python -m agents\.convert") as err:
        make_pilot(f"{kind}:{folder}", env, seed=0)
    assert str(folder / "meta.json") in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(ValueError, match="old-format"):
        (SB3Pilot if kind == "sb3" else BCPilot)(folder, env)
    assert not marker.exists()
    # The payloads are live: the old loaders would have run them.
    with contextlib.suppress(Exception):
        if kind == "sb3":
            import stable_baselines3 as sb3

            sb3.PPO.load(folder / "model.zip")
        else:
            torch.load(folder / "bc.pt", weights_only=False)
    assert marker.exists()


@pytest.mark.parametrize("kind", ["sb3", "bc"])
def test_crafted_weights_in_a_data_only_folder_are_refused(tmp_path, env, kind):
    folder, marker = _folder(tmp_path, PPO_DIR if kind == "sb3" else BC_DIR), tmp_path / "marker"
    weights = folder / ("policy.pt" if kind == "sb3" else "bc.pt")
    torch.save({"state_dict": _Payload(marker)}, weights)
    with pytest.raises(ValueError, match="does not load as plain weights") as err:
        (SB3Pilot if kind == "sb3" else BCPilot)(folder, env)
    assert str(weights) in str(err.value) and "\n" not in str(err.value)
    assert not marker.exists()


def test_pickles_beside_a_data_only_pilot_are_never_read(tmp_path, env):
    folder, marker = _folder(tmp_path, PPO_DIR), tmp_path / "marker"
    _crafted_sb3_zip(folder / "model.zip", marker)
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    pilot, _ = make_pilot(f"sb3:{folder}", env, seed=0)
    obs, _ = env.reset(seed=0)
    assert pilot.act(obs).shape == (7,)
    assert not marker.exists()


# --- the zoo ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(p.name for p in ZOO.iterdir() if p.is_dir()))
def test_the_zoo_pilots_are_data_only_and_act(name):
    folder = ZOO / name
    meta = json.loads((folder / "meta.json").read_text())
    files = {p.name for p in folder.iterdir()}
    expected = {"bc.pt"} if meta["algo"] == "BC" else {"policy.pt", "training.pt", "vecnormalize.json"}
    assert meta["format"] == 2 and files == {"meta.json", *expected}
    env = gym.make(meta["env_id"])
    pilot, _ = make_pilot(f"{'bc' if meta['algo'] == 'BC' else 'sb3'}:{folder}", env, seed=0)
    obs, _ = env.reset(seed=0)
    pilot.reset(0)
    for _ in range(5):
        action = pilot.act(obs)
        assert action.shape == (7,) and np.all(np.abs(action) <= 1.0)
        obs, *_ = env.step(action)
    env.close()


# --- broken folders -----------------------------------------------------------------------------
def _remove(name: str):
    return lambda folder: (folder / name).unlink()


def _write(name: str, text: str):
    return lambda folder: (folder / name).write_text(text)


def _edit_meta(**changes):
    def edit(folder: Path) -> None:
        meta = json.loads((folder / "meta.json").read_text())
        (folder / "meta.json").write_text(json.dumps({**meta, **changes}))

    return edit


def _drop_norm_key(folder: Path) -> None:
    stats = json.loads((folder / "vecnormalize.json").read_text())
    del stats["obs_rms"]["var"]
    (folder / "vecnormalize.json").write_text(json.dumps(stats))


def _save(name: str, state: dict):
    return lambda folder: torch.save(state, folder / name)


BROKEN = {  # (source, spec kind, break it, the file the message names)
    "sb3 without meta.json": (PPO_DIR, "sb3", _remove("meta.json"), "meta.json"),
    "bc without meta.json": (BC_DIR, "bc", _remove("meta.json"), "meta.json"),
    "no policy.pt": (PPO_DIR, "sb3", _remove("policy.pt"), "policy.pt"),
    "no vecnormalize.json": (PPO_DIR, "sb3", _remove("vecnormalize.json"), "vecnormalize.json"),
    "no bc.pt": (BC_DIR, "bc", _remove("bc.pt"), "bc.pt"),
    "bc: at a PPO pilot": (PPO_DIR, "bc", lambda folder: None, "meta.json"),
    "sb3: at a BC pilot": (BC_DIR, "sb3", lambda folder: None, "meta.json"),
    "algo FOO": (PPO_DIR, "sb3", _edit_meta(algo="FOO"), "meta.json"),
    "corrupt meta.json": (PPO_DIR, "sb3", _write("meta.json", '{"algo": "PPO", '), "meta.json"),
    "meta.json a list": (BC_DIR, "bc", _write("meta.json", "[1, 2]"), "meta.json"),
    "bad pilot_actions": (PPO_DIR, "sb3", _edit_meta(pilot_actions={"foo": 1}), "meta.json"),
    "corrupt vecnormalize.json": (PPO_DIR, "sb3", _write("vecnormalize.json", "{"), "vecnormalize.json"),
    "statistics without var": (PPO_DIR, "sb3", _drop_norm_key, "vecnormalize.json"),
    "truncated policy.pt": (PPO_DIR, "sb3", _write("policy.pt", "PK"), "policy.pt"),
    "another network's policy.pt": (PPO_DIR, "sb3", _save("policy.pt", {"x": torch.ones(3)}), "policy.pt"),
    "bc.pt not a checkpoint": (BC_DIR, "bc", _save("bc.pt", {"x": torch.ones(1)}), "bc.pt"),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_a_broken_pilot_folder_fails_in_one_line_naming_the_file(tmp_path, env, case):
    source, kind, breaks, named = BROKEN[case]
    folder = _folder(tmp_path, source)
    breaks(folder)
    with pytest.raises(ValueError) as err:
        make_pilot(f"{kind}:{folder}", env, seed=0)
    assert str(folder / named) in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_the_apps_print_a_broken_pilot_in_one_line(tmp_path, capsys):
    _folder(tmp_path, PPO_DIR, "ppo_carry_dcm")
    no_meta = _folder(tmp_path, PPO_DIR, "ppo_carry_velocity")
    (no_meta / "meta.json").unlink()
    bad_weights = _folder(tmp_path, PPO_DIR, "bad_weights")
    (bad_weights / "policy.pt").write_text("PK")  # found only when an episode loads it
    one = ["--seeds", "1", "--out", str(tmp_path / "out"), "--no-progress"]
    runs = [
        (eval_app.main, ["--env", ENV_ID, "--pilot", f"sb3:{no_meta}", *one], no_meta / "meta.json"),
        (eval_app.main, ["--env", ENV_ID, "--pilot", f"sb3:{bad_weights}", *one], bad_weights / "policy.pt"),
        (compare.main, ["--task", "Carry", "--mappings", "DCM,Velocity",
                        "--pilots", f"sb3:{tmp_path}/ppo_{{task}}_{{mapping}}", *one], no_meta / "meta.json"),
        (compare.main, ["--task", "Carry", "--mappings", "DCM", "--pilots", f"sb3:{bad_weights}", *one],
         bad_weights / "policy.pt"),
        (train.main, ["--env", ENV_ID, "--resume", str(no_meta), "--out", str(tmp_path / "more")],
         no_meta / "meta.json"),
    ]  # fmt: skip
    for main, argv, named in runs:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and str(named) in err, (argv, err)


# --- conversion ---------------------------------------------------------------------------------
def test_a_converted_sb3_pilot_acts_as_its_old_pickled_files(tmp_path, env):
    import stable_baselines3 as sb3
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    folder = tmp_path / "old"
    _old_meta(folder, "PPO")
    config = {"n_steps": 64, "batch_size": 64, "policy_kwargs": {"log_std_init": -2.0, "net_arch": [32, 32]}}
    meta = json.loads((folder / "meta.json").read_text())
    (folder / "meta.json").write_text(json.dumps({**meta, "config": config}))
    venv = VecNormalize(DummyVecEnv([lambda: _make_env(ENV_ID, {}, pilot_actions(ENV_ID))]))
    rng = np.random.default_rng(1)
    venv.obs_rms.mean, venv.obs_rms.var = rng.normal(size=20), rng.uniform(0.1, 2.0, size=20)
    model = sb3.PPO("MlpPolicy", venv, seed=0, device="cpu", **config)
    model.save(folder / "model.zip")
    venv.save(str(folder / "vecnormalize.pkl"))

    assert convert_trusted(folder) == ["model.zip", "vecnormalize.pkl"]
    files = sorted(p.name for p in folder.iterdir())
    assert files == ["meta.json", "policy.pt", "training.pt", "vecnormalize.json"]
    assert json.loads((folder / "meta.json").read_text())["converted"]["from_format"] == 1
    pilot = SB3Pilot(folder, env)
    obs = np.stack([env.reset(seed=s)[0] for s in range(8)]) + rng.normal(size=(8, 20)).astype(np.float32)
    new = pilot.policy.predict(normalize_obs(pilot.norm, obs), deterministic=True)[0]
    assert np.array_equal(new, model.predict(venv.normalize_obs(obs), deterministic=True)[0])
    assert convert_main([str(folder)]) == 2  # already data-only: says so


def test_a_converted_bc_pilot_acts_as_its_old_pickled_file(tmp_path, env):
    folder = tmp_path / "old"
    _old_meta(folder, "BC")
    torch.manual_seed(0)
    net = _mlp(20, 7, 16)
    mean, std = np.linspace(-1, 1, 20, dtype=np.float32), np.linspace(0.5, 2, 20, dtype=np.float32)
    torch.save({"state_dict": net.state_dict(), "mean": mean, "std": std, "hidden": 16}, folder / "bc.pt")
    with pytest.raises(ValueError, match="old-format"):
        BCPilot(folder)
    assert convert_trusted(folder) == []  # bc.pt is rewritten in place
    pilot = BCPilot(folder)
    obs, _ = env.reset(seed=0)
    with torch.no_grad():
        old = net(torch.from_numpy(((obs - mean) / std)[None]))[0].numpy()
    assert np.array_equal(pilot.act(obs), old)


# --- BC and non-finite numbers ------------------------------------------------------------------
def test_bc_refuses_a_dataset_with_nan_frames_and_writes_nothing(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    dataset = tmp_path / "nan"
    shutil.copytree("datasets/reference/meta", dataset / "meta")
    (dataset / "data" / "chunk-000").mkdir(parents=True)
    file = dataset / "data" / "chunk-000" / "file-001.parquet"  # Carry-DCM's two episodes
    shutil.copy("datasets/reference/data/chunk-000/file-001.parquet", file)
    table = pq.read_table(file)
    i = table.schema.get_field_index("observation.state")
    column = table.column(i).combine_chunks()
    x = column.flatten().to_numpy().reshape(len(column), -1).copy()
    x[[10, 11], 7] = np.nan  # F_hmi
    x[500, 9] = np.inf  # theta_R
    array = pa.FixedSizeListArray.from_arrays(pa.array(x.ravel()), x.shape[1])
    pq.write_table(table.set_column(i, table.schema.field(i), array), file)
    out = tmp_path / "bc"
    with pytest.raises(ValueError, match=r"3 of \d+ frames have NaN or infinite observation.state \(columns "
                                         r"F_hmi, theta_R\)") as err:  # fmt: skip
        train_bc(dataset, out, env_id=ENV_ID, epochs=1, progress=False)
    assert str(dataset) in str(err.value)
    assert not out.exists()


@pytest.mark.parametrize("broken", ["parameter", "loss"])
def test_a_non_finite_bc_fit_is_never_written(tmp_path, broken):
    net = _mlp(20, 7, 16)
    if broken == "parameter":
        with torch.no_grad():
            net[0].weight[0, 0] = float("nan")
    ckpt = {"state_dict": net.state_dict(), "mean": torch.zeros(20), "std": torch.ones(20), "hidden": 16,
            "history": [1, 1], "chunk": 1}  # fmt: skip
    out = tmp_path / "bc"
    with pytest.raises(ValueError, match="not finite"):
        _save_bc(out, ckpt, {"algo": "BC"}, [0.2, float("nan") if broken == "loss" else 0.1])
    assert not (out / "bc.pt").exists() and not (out / "meta.json").exists()
