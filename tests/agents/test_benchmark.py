"""Learned pilots over training seeds (agents/benchmark.py, agents/aggregate.py): a two-seed,
few-step sweep end to end through teleop-train, its curves on benchmark seeds, the aggregates."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents import aggregate
from agents.benchmark import _same_run, collect, fly_batch, folder_pilot, policy_pilot
from teleop_env.apps import train

pytestmark = pytest.mark.slow


def test_a_two_seed_sweep_trains_measures_and_aggregates(tmp_path, capsys) -> None:
    out = tmp_path / "learned"
    ids = "teleop/Carry-DCM-v0,teleop/Carry-Manual-v0"
    argv = [
        "--env",
        ids,
        "--seeds",
        "0,1",
        "--steps",
        "2048",
        "--eval-every",
        "2048",
        "--eval-episodes",
        "2",
        "--kwargs",
        '{"duration": 1.0}',
        "--out",
        str(out),
        "--no-progress",
    ]
    assert train.main(argv) == 0
    curves = json.loads((out / "curves.json").read_text())
    assert set(curves) == set(ids.split(","))
    for by_algo in curves.values():
        assert set(by_algo) == {"PPO"} and set(by_algo["PPO"]) == {"0", "1"}
        for run in by_algo["PPO"].values():
            assert run["steps"] == [0, 2048]  # before training, and at its end (one 2048-step rollout)
            assert all(0.0 <= s <= 1.0 for s in run["success"]) and len(run["return"]) == 2
    assert collect(out) == curves
    result = json.loads((out / "aggregate.json").read_text())
    assert len(result["rows"]) == 2 and all(r["runs"] == 2 for r in result["rows"])
    assert len(result["probability_of_improvement"]) == 1  # the two mappings of Carry
    for name in ("aggregate.md", "learning_curves.png", "final_success.png"):
        assert (out / name).stat().st_size > 0
    meta = json.loads((out / "Carry-DCM-v0" / "PPO_seed1" / "meta.json").read_text())
    assert meta["seed"] == 1 and meta["total_timesteps"] == 2048  # each run is a pilot folder
    # Run again: the finished runs are kept, the aggregates rewritten.
    assert train.main(argv) == 0
    assert "is finished: kept" in capsys.readouterr().out


def test_a_batch_of_episodes_is_the_episodes_flown_alone() -> None:
    """fly_batch's episodes, flown together, are those of single environments on the same seeds:
    a zoo pilot, one per environment, as teleop-eval flies it; and a batched policy."""
    import gymnasium as gym

    from agents.learned import SB3Pilot

    zoo, seeds, kwargs = "agents/zoo/ppo_carry_dcm", [100000, 100001, 100002], {"duration": 3.0}
    env = gym.make("teleop/Carry-DCM-v0", **kwargs)
    pilot, want = SB3Pilot(zoo, env), []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        pilot.reset(seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(pilot.act(obs))
            total, done = total + reward, terminated or truncated
        want.append(total)
    success, returns = fly_batch("teleop/Carry-DCM-v0", kwargs, seeds, folder_pilot("sb3", zoo, seeds))
    assert returns.tolist() == want and not success.any()  # 3 s: too short to succeed
    steady = policy_pilot(lambda obs: np.full((len(obs), 7), 0.1, np.float32), None)
    _, returns = fly_batch("teleop/Carry-DCM-v0", kwargs, seeds[:1], steady)
    env.reset(seed=seeds[0])
    total, done = 0.0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(np.full(7, 0.1, np.float32))
        total, done = total + reward, terminated or truncated
    assert returns.tolist() == [total]


def test_aggregates_of_known_scores() -> None:
    """IQM and mean of known final successes, and a probability of improvement of 1 for runs that
    all beat the other mapping's."""
    run = lambda s: {"steps": [0, 10], "success": [0.0, s], "return": [0.0, 1.0]}  # noqa: E731
    curves = {
        "teleop/Carry-DCM-v0": {"PPO": {str(k): run(s) for k, s in enumerate([0.9, 1.0, 0.8, 1.0])}},
        "teleop/Carry-Manual-v0": {"PPO": {str(k): run(s) for k, s in enumerate([0.1, 0.2, 0.0, 0.3])}},
    }
    result = aggregate.summary(curves)
    dcm = next(r for r in result["rows"] if r["env_id"] == "teleop/Carry-DCM-v0")
    assert dcm["mean"] == pytest.approx(0.925) and dcm["iqm"] == pytest.approx(0.95)
    assert dcm["iqm_ci"][0] <= dcm["iqm"] <= dcm["iqm_ci"][1]
    (p,) = result["probability_of_improvement"]
    assert p["pair"] == "teleop/Carry-DCM-v0 PPO > teleop/Carry-Manual-v0 PPO" and p["p"] == 1.0
    band = aggregate.curve_bands(curves["teleop/Carry-DCM-v0"]["PPO"])
    assert band["steps"] == [0, 10] and band["iqm"][1] == pytest.approx(0.95)
    # The mapping x algorithm table: Carry before BoxLift, Velocity before DCM, "-" for no runs.
    curves["teleop/BoxLift-DCM-v0"] = {"BC": {"0": {"steps": [30], "success": [0.5], "return": [1.0]}}}
    table = aggregate.markdown(aggregate.summary(curves)).splitlines()
    assert table[0] == "| task | mapping | BC IQM [95 % CI] (runs) | PPO IQM [95 % CI] (runs) |"
    assert table[2].startswith("| Carry | DCM | - | 0.95 [") and table[2].endswith("] (4) |")
    assert table[4] == "| BoxLift | DCM | 0.50 [0.50, 0.50] (1) | - |"


def test_an_interval_stays_when_other_runs_join_the_aggregate() -> None:
    """The same runs get the same intervals: alone or beside others, and numpy's global generator
    (which rliable's bootstrap draws from) is left as it was."""
    before = np.random.get_state()[1].copy()
    success = np.random.default_rng(0).uniform(size=12).round(2)
    runs = {str(k): {"steps": [10], "success": [float(s)], "return": [0.0]} for k, s in enumerate(success)}
    alone = aggregate.summary({"teleop/Carry-DCM-v0": {"PPO": runs}})["rows"]
    other = {"BC": {"0": {"steps": [30], "success": [0.5], "return": [1.0]}}}
    joined = aggregate.summary({"teleop/BoxLift-DCM-v0": other, "teleop/Carry-DCM-v0": {"PPO": runs}})["rows"]
    assert alone[0] == next(r for r in joined if r["env_id"] == "teleop/Carry-DCM-v0")
    assert (np.random.get_state()[1] == before).all()


def test_bad_sweep_requests_fail_in_one_line(tmp_path, capsys) -> None:
    base = ["--out", str(tmp_path / "x")]
    assert train.main(["--env", "teleop/Carry-{mapping}-v0", *base]) == 2
    assert "names 4 IDs: train them over --seeds" in capsys.readouterr().err
    assert train.main(["--env", "teleop/Carry-DCM-v0", "--seeds", "0,x", *base]) == 2
    assert "--seeds must be a comma list of integers" in capsys.readouterr().err
    assert train.main(["--env", "teleop/Carry-{robot}-v0", "--seeds", "0", *base]) == 2
    assert "{task} and {mapping} only" in capsys.readouterr().err
    assert train.main(["--env", "teleop/Carry-DCM-v0", "--workers", "2", *base]) == 2
    assert "give --seeds" in capsys.readouterr().err
    assert train.main(["--env", "teleop/Carry-DCM-v0", "--seeds", "1,1", *base]) == 2
    assert "distinct training seeds" in capsys.readouterr().err


def test_bc_over_seeds_clones_each_ids_dataset_and_scores_it(tmp_path) -> None:
    out = tmp_path / "bc"
    argv = ["--algo", "BC", "--env", "teleop/Carry-DCM-v0", "--dataset", "datasets/reference",
            "--seeds", "0,1", "--eval-episodes", "2", "--kwargs", '{"duration": 1.0}', "--out", str(out),
            "--no-progress"]  # fmt: skip
    assert train.main(argv) == 0
    runs = json.loads((out / "curves.json").read_text())["teleop/Carry-DCM-v0"]["BC"]
    assert set(runs) == {"0", "1"}
    assert all(r["steps"] == [30] and len(r["success"]) == 1 for r in runs.values())  # 30 epochs
    assert (out / "Carry-DCM-v0" / "BC_seed1" / "bc.pt").exists()
    # A config for every ID alike: its runs are labelled by it, beside the defaults' runs.
    assert train.main([*argv, "--epochs", "3", "--chunk", "2"]) == 0
    curves = json.loads((out / "curves.json").read_text())["teleop/Carry-DCM-v0"]
    assert set(curves) == {"BC", "BC-epochs3-chunk2"} and curves["BC-epochs3-chunk2"]["1"]["steps"] == [3]
    meta = json.loads((out / "Carry-DCM-v0" / "BC-epochs3-chunk2_seed1" / "meta.json").read_text())
    assert meta["config"]["chunk"] == 2 and meta["config"]["epochs"] == 3
    assert train.main([*argv, "--dagger-rounds", "1"]) == 2  # DAgger is not a sweep's


def test_a_mapping_without_refinements_has_its_tuned_run_as_its_one_config_run(tmp_path, capsys) -> None:
    """Velocity's config has no by_mapping entry: its one-config run is the tuned run, copied."""
    out = tmp_path / "learned"
    argv = ["--env", "teleop/Carry-Velocity-v0", "--seeds", "0", "--steps", "2048", "--eval-every",
            "2048", "--eval-episodes", "1", "--kwargs", '{"duration": 1.0}', "--out", str(out),
            "--no-progress"]  # fmt: skip
    assert train.main(argv) == 0 and train.main([*argv, "--one-config"]) == 0
    assert "(no per-mapping refinement): copied" in capsys.readouterr().out
    runs = json.loads((out / "curves.json").read_text())["teleop/Carry-Velocity-v0"]
    assert runs["PPO-one-config"] == runs["PPO"]
    tuned, copied = (out / "Carry-Velocity-v0" / f"{label}_seed0" for label in ("PPO", "PPO-one-config"))
    assert (copied / "policy.pt").read_bytes() == (tuned / "policy.pt").read_bytes()
    assert json.loads((copied / "curve.json").read_text())["copied_from"] == "PPO_seed0"
    # Only a run of the same environment, measured on the same benchmark seeds, is copied.
    assert _same_run(tuned, 2048, {"duration": 1.0}, 1)
    assert not _same_run(tuned, 2048, {"duration": 2.0}, 1)
    assert not _same_run(tuned, 2048, {"duration": 1.0}, 2)


def test_one_config_trains_every_mapping_without_its_refinements(tmp_path) -> None:
    """The headline comparison's config: the task's, without "by_mapping" (DCM's +/- 4 deg lean)."""
    from agents.learned import pilot_actions

    assert pilot_actions("teleop/Carry-DCM-v0")["lean_range_deg"] == 4.0
    assert "lean_range_deg" not in pilot_actions("teleop/Carry-DCM-v0", by_mapping=False)
    out = tmp_path / "dcm"
    argv = ["--env", "teleop/Carry-DCM-v0", "--steps", "2048", "--one-config",
            "--kwargs", '{"duration": 1.0}', "--out", str(out), "--no-progress"]  # fmt: skip
    assert train.main(argv) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["pilot_actions"] == pilot_actions("teleop/Carry-DCM-v0", by_mapping=False)
    assert train.main(["--algo", "BC", "--one-config", *argv[:2], "--dataset", "d", "--out", str(out)]) == 2
