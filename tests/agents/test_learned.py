"""Learned pilots: PPO trains for a few thousand steps and BC for a few epochs (smoke runs), both
load back as pilots that act in the environment, and the zoo's BC pilot meets issue 5's goal."""

from __future__ import annotations

import json
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents.factory import make_pilot
from agents.learned import (
    BCPilot,
    action_chunks,
    default_config,
    pilot_actions,
    stack_history,
    train_bc,
)
from teleop_env.apps import train
from teleop_env.apps.jobs import run_episode
from teleop_env.parallel import imap

pytestmark = pytest.mark.slow  # whole episodes or training: `-m "not slow"` skips them


def _act_a_little(spec: str) -> None:
    env = gym.make("teleop/Carry-DCM-v0")
    pilot, info = make_pilot(spec, env, seed=0)
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        action = pilot.act(obs)
        assert action.shape == (7,) and np.all(np.abs(action) <= 1.0)
        obs, *_ = env.step(action)
    assert info["kind"] == spec.split(":")[0]


def test_ppo_smoke_run_saves_a_pilot_with_its_config(tmp_path, capsys):
    out = tmp_path / "ppo"
    code = train.main(["--env", "teleop/Carry-DCM-v0", "--steps", "2048", "--n-envs", "2", "--out", str(out),
                       "--no-progress"])  # fmt: skip
    assert code == 0
    # It says how it learns: a line per evaluation, and SB3's log as CSV.
    assert re.search(r"step 2000: eval success [0-3]/3, return -?[0-9.]+ \(best", capsys.readouterr().out)
    log = (out / "logs" / "progress.csv").read_text().splitlines()
    assert {"eval/success_rate", "eval/mean_reward"} <= set(log[0].split(","))
    meta = json.loads((out / "meta.json").read_text())
    assert meta["algo"] == "PPO" and meta["env_id"] == "teleop/Carry-DCM-v0" and meta["seed"] == 0
    assert meta["command"].startswith("teleop-train --env teleop/Carry-DCM-v0 --steps 2048")
    assert meta["pilot_actions"]["reflex"]  # Carry's learned pilots choose their lean
    assert meta["config"]["n_steps"] == default_config("teleop/Carry-DCM-v0", "PPO")["n_steps"]
    files = {p.name for p in out.iterdir() if p.is_file()}
    assert files == {"meta.json", "policy.pt", "training.pt", "vecnormalize.json"}  # data only
    assert meta["format"] == 2
    _act_a_little(f"sb3:{out}")
    (checkpoint,) = (out / "checkpoints").iterdir()
    assert json.loads((checkpoint / "meta.json").read_text())["total_timesteps"] == 2000
    _act_a_little(f"sb3:{checkpoint}")  # checkpoints are pilot folders too

    more = tmp_path / "more"
    args = ["--env", "teleop/Carry-DCM-v0", "--steps", "2048", "--resume", str(out), "--no-progress"]
    assert train.main([*args, "--out", str(more)]) == 0
    meta = json.loads((more / "meta.json").read_text())
    assert meta["total_timesteps"] == 4096 and meta["resumed_from"]["path"] == str(out)
    assert meta["pilot_actions"] == meta["resumed_from"]["pilot_actions"]
    # The statistics went on from the saved ones (a fresh start would have counted 2048 steps again).
    counts = [json.loads((p / "vecnormalize.json").read_text())["obs_rms"]["count"] for p in (out, more)]
    assert counts[1] == pytest.approx(2 * counts[0], rel=1e-3)
    adam = [torch.load(p / "training.pt", weights_only=True)["state_dicts"]["policy.optimizer"]["state"][0]
            for p in (out, more)]  # fmt: skip
    assert adam[1]["step"] == 2 * adam[0]["step"]  # and so did the optimiser's
    assert [p.name for p in (more / "checkpoints").iterdir()] == ["4048_steps"]  # the steps count on
    _act_a_little(f"sb3:{more}")
    wrong = ["--env", "teleop/Carry-Manual-v0", "--resume", str(out), "--out", str(tmp_path / "x")]
    assert train.main(wrong) == 2  # a pilot of another ID


def test_a_mapping_can_refine_its_tasks_config():
    # Carry's Manual pilot leans against the felt push by itself: a lean of 0 then holds the payload.
    assert pilot_actions("teleop/Carry-Manual-v0")["lean_into_push"]
    assert "lean_into_push" not in pilot_actions("teleop/Carry-DCM-v0")
    assert pilot_actions("teleop/Carry-Manual-v0")["fixed"] == pilot_actions("teleop/Carry-DCM-v0")["fixed"]


def test_bc_smoke_run_learns_from_the_reference_dataset(tmp_path):
    out = train_bc(
        "datasets/reference", tmp_path / "bc", env_id="teleop/Carry-DCM-v0", epochs=3, progress=False
    )
    meta = json.loads((out / "meta.json").read_text())
    assert meta["episodes"] and np.isfinite(meta["final_loss"])
    assert len(meta["epoch_losses"]) == 3 and meta["epoch_losses"][-1] == meta["final_loss"]
    assert meta["epoch_losses"][-1] < meta["epoch_losses"][0]  # it learns
    assert meta["pilot_actions"]["reflex"]  # it clones leans and acts through the reflex
    _act_a_little(f"bc:{out}")


def test_bc_clones_only_successful_episodes_unless_asked(tmp_path):
    from teleop_env.recording import read_sidecar

    meta = read_sidecar("datasets/reference")
    env_id = "teleop/BoxLift-DCM-v0"
    ok = [m["episode_index"] for m in meta if m["env_id"] == env_id and m["episode_metrics"]["success"]]
    every = [m["episode_index"] for m in meta if m["env_id"] == env_id]
    assert 0 < len(ok) < len(every)  # the reference dataset has both
    for successful, expected in ((True, ok), (False, every)):
        out = train_bc("datasets/reference", tmp_path / f"bc_{successful}", env_id=env_id, epochs=1,
                       successful=successful, progress=False)  # fmt: skip
        assert json.loads((out / "meta.json").read_text())["episodes"] == expected


def test_dagger_aggregates_the_experts_labels_of_the_pilots_episodes(tmp_path):
    out = train_bc("datasets/reference", tmp_path / "bc", env_id="teleop/BoxLift-DCM-v0", epochs=1,
                   dagger_rounds=2, dagger_episodes=2, env_kwargs={"max_episode_steps": 10},
                   progress=False)  # fmt: skip
    meta = json.loads((out / "meta.json").read_text())
    assert [r["round"] for r in meta["dagger"]] == [1, 2]
    assert meta["dagger"][1]["seeds"] == [1002, 1003]  # fresh seeds each round, clear of 0..N
    assert [r["frames"] for r in meta["dagger"]] == [meta["frames"] + 20, meta["frames"] + 40]
    assert np.isfinite(meta["final_loss"])
    _act_a_little(f"bc:{out}")


def _boxlift_bc(tmp_path, **options):
    """A BC pilot of BoxLift-DCM trained for an epoch with ``options`` (checked in its meta.json),
    its environment and the first observation, reset with seed 0."""
    out = train_bc("datasets/reference", tmp_path / "bc", env_id="teleop/BoxLift-DCM-v0", epochs=1,
                   progress=False, **options)  # fmt: skip
    config = json.loads((out / "meta.json").read_text())["config"]
    assert all(config[k] == (list(v) if isinstance(v, tuple) else v) for k, v in options.items())
    env = gym.make("teleop/BoxLift-DCM-v0")
    pilot = BCPilot(out, env)
    o, _ = env.reset(seed=0)
    pilot.reset(0)
    return pilot, env, o


def test_bc_history_lays_out_the_past_as_the_pilot_sees_it(tmp_path):
    obs = np.arange(12, dtype=np.float32).reshape(6, 2)  # two episodes of three steps
    stacked = stack_history(obs, np.array([0, 0, 0, 1, 1, 1]), frames=2, spacing=2)
    # now, then two steps before (the first step while the episode is younger), per episode
    assert stacked[:, 2:].tolist() == [[0, 1], [0, 1], [0, 1], [6, 7], [6, 7], [6, 7]]
    assert stacked[2].tolist() == [4, 5, 0, 1] and stacked[:, :2].tolist() == obs.tolist()

    pilot, env, o = _boxlift_bc(tmp_path, history=(3, 2))
    seen, flown = [], []
    for _ in range(6):
        seen.append(o)
        flown.append(pilot.features(o))
        o, *_ = env.step(pilot.act_on(flown[-1], o))
    # In flight the network sees what it was fitted on: the episode's rows stacked the same way.
    assert np.array_equal(np.array(flown), stack_history(np.array(seen, np.float32), np.zeros(6), 3, 2))


def test_bc_plans_action_chunks_and_flies_their_temporal_ensemble(tmp_path):
    act = np.arange(10, dtype=np.float32).reshape(5, 2)  # two episodes, of three and two steps
    chunks = action_chunks(act, np.array([0, 0, 0, 1, 1]), 2)
    # this step's action and the next, the last one held at an episode's end
    assert chunks.tolist() == [[0, 1, 2, 3], [2, 3, 4, 5], [4, 5, 4, 5], [6, 7, 8, 9], [8, 9, 8, 9]]

    pilot, env, o = _boxlift_bc(tmp_path, chunk=3, reflex=False)
    plans, flown = [], []
    for _ in range(6):
        features = pilot.features(o)
        x = torch.from_numpy(((features - pilot.mean) / pilot.std)[None])
        with torch.no_grad():
            plans.append(pilot.net(x)[0].numpy().reshape(3, 7))
        flown.append(pilot.act_on(features, o))
        o, *_ = env.step(flown[-1])
    # Each step flies the mean of what the plans of this step and the two before said for it.
    for k in range(6):
        said = [plans[k - i][i] for i in range(min(k + 1, 3))]
        assert np.allclose(flown[k], np.mean(said, axis=0), atol=1e-6), k
    assert not np.allclose(flown[2], plans[2][0])  # the ensemble, not the newest plan alone
    pilot.reset(0)
    assert not pilot.plans  # a new episode starts without the last one's plans


def test_the_zoo_bc_pilot_flies_its_action_chunks():
    meta = json.loads(Path("agents/zoo/bc_boxlift_dcm/meta.json").read_text())
    assert meta["config"]["chunk"] == 25 and meta["env_id"] == "teleop/BoxLift-DCM-v0"
    env = gym.make("teleop/BoxLift-DCM-v0")
    pilot, _ = make_pilot("bc:agents/zoo/bc_boxlift_dcm", env, seed=0)
    obs, _ = env.reset(seed=0)
    for _ in range(30):
        action = pilot.act(obs)
        assert action.shape == (7,) and np.all(np.abs(action) <= 1.0)
        obs, _, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
    assert len(pilot.plans) == 25  # the ensemble runs over the last 25 plans


def test_the_zoo_bc_pilot_succeeds_on_boxlift_dcm_as_issue_5_asks():
    """The goal, at least half the episodes, on the first six seeds (the README's 20: 20)."""
    jobs = [("teleop/BoxLift-DCM-v0", "bc:agents/zoo/bc_boxlift_dcm", seed) for seed in range(6)]
    episodes = list(imap(run_episode, jobs, workers=2, progress=False))
    wins = sum(bool(e.metrics["success"]) for e in episodes)
    assert wins >= 3, f"{wins}/6"
    assert not any(e.metrics["fell"] for e in episodes)


def test_bad_training_requests_fail_clearly(tmp_path):
    assert train.main(["--env", "teleop/Nope-v0", "--out", str(tmp_path / "x")]) == 2
    assert train.main(["--env", "teleop/Carry-DCM-v0", "--algo", "BC", "--out", str(tmp_path / "x")]) == 2
    bc = ["--env", "teleop/BoxLift-DCM-v0", "--algo", "BC", "--dataset", "datasets/reference"]
    assert train.main([*bc, "--dagger-rounds", "-1", "--out", str(tmp_path / "x")]) == 2
    for bad in (["--history", "8"], ["--history", "8,x"], ["--history", "0,5"], ["--chunk", "0"],
                ["--resume", str(tmp_path)]):  # fmt: skip
        assert train.main([*bc, *bad, "--out", str(tmp_path / "x")]) == 2, bad
    ppo = ["--env", "teleop/Carry-DCM-v0", "--out", str(tmp_path / "x")]
    for bc_option in (["--history", "8,5"], ["--lean-range-deg", "20"], ["--dagger-rounds", "2"],
                      ["--chunk", "25"]):  # fmt: skip
        assert train.main([*ppo, *bc_option]) == 2, bc_option  # not silently ignored
    assert train.main([*ppo, "--resume", str(tmp_path / "nothing")]) == 2
    with pytest.raises(ValueError, match="TD3"):
        default_config("teleop/Carry-DCM-v0", "TD3")
