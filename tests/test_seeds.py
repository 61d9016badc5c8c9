"""Seeds with roles: development and benchmark seeds are disjoint, the evaluation apps default to
benchmark seeds, and no console app takes an abbreviated option (``--seed`` is not ``--seeds``)."""

from __future__ import annotations

import json

import pytest

from teleop_env import seeds
from teleop_env.apps import bench, compare, demo, record, train
from teleop_env.apps import eval as eval_app


def test_roles_are_disjoint_and_cover_their_ranges():
    ranges = list(seeds.ROLES.values())
    for i, a in enumerate(ranges):
        for b in ranges[i + 1 :]:
            assert a.stop <= b.start or b.stop <= a.start, (a, b)
    assert seeds.role(0) == "development" and seeds.role(9_999) == "development"
    assert seeds.role(10_000) == "checks" and seeds.role(100_000) == "benchmark"
    assert seeds.benchmark_seeds(3) == [100_000, 100_001, 100_002]
    assert all(seeds.role(s) == "benchmark" for s in seeds.benchmark_seeds(50))
    assert not set(seeds.benchmark_seeds(50)) & set(seeds.development_seeds(50))
    assert seeds.select(2, 7) == [7, 8] and seeds.select(2) == seeds.benchmark_seeds(2)
    with pytest.raises(ValueError, match="at least 1"):
        seeds.select(0)
    with pytest.raises(ValueError, match="leave the range"):
        seeds.development_seeds(3, first=9_998)
    assert seeds.describe([100_000, 100_001]) == "benchmark seeds 100000-100001"


def test_evaluation_apps_default_to_benchmark_seeds(tmp_path):
    short = ["--kwargs", json.dumps({"duration": 0.2}), "--seeds", "1", "--no-progress"]
    assert eval_app.main(["--env", "teleop/Carry-DCM-v0", *short, "--out", str(tmp_path / "e")]) == 0
    report = json.loads((tmp_path / "e" / "eval.json").read_text())
    assert [e["seed"] for e in report["teleop/Carry-DCM-v0 scripted:expert"]["episodes"]] == [100_000]
    for app in (eval_app, compare):
        args = app.parser().parse_args(["--env", "x"] if app is eval_app else [])
        assert seeds.select(args.seeds, args.first_seed)[0] == seeds.BENCHMARK.start


REQUIRED = {
    eval_app: ["--env", "teleop/Carry-DCM-v0"],
    compare: [],
    demo: [],
    record: ["--env", "teleop/Carry-DCM-v0", "--out", "x"],
    train: ["--env", "teleop/Carry-DCM-v0", "--out", "x"],
    bench: [],
}


@pytest.mark.parametrize("app", list(REQUIRED), ids=lambda a: a.__name__.rsplit(".", 1)[-1])
def test_no_app_takes_an_abbreviated_option(app, capsys):
    parser = app.parser()
    assert parser.parse_args([*REQUIRED[app], "--no-progress"]).no_progress
    with pytest.raises(SystemExit) as exit_:
        parser.parse_args([*REQUIRED[app], "--no-prog"])
    assert exit_.value.code == 2
    assert "unrecognized arguments: --no-prog" in capsys.readouterr().err


@pytest.mark.parametrize("app", [eval_app, compare], ids=["eval", "compare"])
def test_seed_is_the_first_seed_not_the_number_of_seeds(app):
    args = app.parser().parse_args([*REQUIRED[app], "--seed", "5000"])
    assert args.first_seed == 5000 and args.seeds == app.parser().get_default("seeds")
    args = app.parser().parse_args([*REQUIRED[app], "--first-seed", "7", "--seeds", "3"])
    assert seeds.select(args.seeds, args.first_seed) == [7, 8, 9]
    with pytest.raises(SystemExit):
        app.parser().parse_args([*REQUIRED[app], "--first", "7"])
