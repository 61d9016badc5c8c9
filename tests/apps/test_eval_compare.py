"""teleop-eval and teleop-compare: the harness's metrics, their confidence intervals, the table,
the plots, and the paper's findings in the comparison."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from teleop_env.apps import compare
from teleop_env.apps import eval as eval_app
from teleop_env.apps.jobs import run_episode
from teleop_env.evaluation import summarize


def test_harness_metrics_equal_those_from_the_per_step_signals():
    ep = run_episode("teleop/Carry-DCM-v0", "scripted:expert", seed=2, trace=True)
    tr = ep.trace
    steps = slice(1, None)  # the first row is the reset
    dcm = tr["xi_R"][steps] - tr["xi_R_star"][steps] - tr["xi_H"][steps]
    assert ep.metrics["dcm_rmse"] == pytest.approx(float(np.sqrt(np.mean(dcm**2))), rel=1e-6)
    assert ep.metrics["theta_H_max"] == pytest.approx(float(np.max(np.abs(tr["theta_H"][steps]))))
    assert ep.metrics["theta_R_max"] == pytest.approx(float(np.max(np.abs(tr["theta_R"][steps]))), rel=1e-5)
    assert ep.metrics["duration"] == pytest.approx(tr["time"][-1])


def test_summary_is_mean_and_student_t_interval():  # for a continuous metric; proportions: Wilson
    eps = [run_episode("teleop/Carry-Velocity-v0", "scripted:expert", seed=s) for s in range(3)]
    s = summarize(eps)["dcm_rmse"]
    values = np.array([e.metrics["dcm_rmse"] for e in eps])
    half = 4.302652729911275 * values.std(ddof=1) / math.sqrt(3)  # t(0.975, 2)
    assert s["mean"] == pytest.approx(values.mean())
    assert s["ci_high"] - s["mean"] == pytest.approx(half)


def test_teleop_eval_writes_csv_and_json(tmp_path, capsys):
    out = tmp_path / "eval"
    args = ["--env", "teleop/Carry-Manual-v0", "--seeds", "2", "--first-seed", "0", "--no-progress"]
    code = eval_app.main([*args, "--out", str(out)])
    assert code == 0
    rows = list(csv.DictReader((out / "eval.csv").read_text().splitlines()))
    assert len(rows) == 1 and rows[0]["pilot"] == "scripted:expert"
    report = json.loads((out / "eval.json").read_text())
    assert len(report["teleop/Carry-Manual-v0 scripted:expert"]["episodes"]) == 2
    assert "| teleop/Carry-Manual-v0 |" in capsys.readouterr().out
    assert eval_app.main(["--env", "teleop/Nope-v0", "--no-progress"]) == 2


def test_teleop_compare_reproduces_the_paper(tmp_path):
    out = tmp_path / "cmp"
    args = ["--task", "Carry", "--seeds", "2", "--first-seed", "0", "--out", str(out), "--no-progress"]
    assert compare.main(args) == 0
    table = csv.DictReader((out / "compare.csv").read_text().splitlines())
    rows = {r["env_id"].split("-")[1]: r for r in table}
    assert set(rows) == {"Velocity", "DCM", "Manual", "Hybrid"}
    assert float(rows["Manual"]["F_hmi_rms"]) > 3 * float(rows["DCM"]["F_hmi_rms"])
    assert float(rows["DCM"]["dcm_rmse"]) < float(rows["Velocity"]["dcm_rmse"])
    for name in ("compare.md", "effort_lean.png", "dcm_tracking.png", "metrics.png"):
        assert (out / name).stat().st_size > 0
    assert compare.main(["--task", "Juggle", "--no-progress"]) == 2
    assert "development seeds 0-1" in (out / "compare.md").read_text()
    for r in rows.values():  # intervals as (low, high) around the mean, inside [0, 1] for success
        assert 0.0 <= float(r["success_ci_low"]) <= float(r["success"]) <= float(r["success_ci_high"]) <= 1.0


def test_pilot_templates_name_one_pilot_per_mapping():
    spec = "sb3:agents/zoo/ppo_{task}_{mapping}"
    assert compare.resolve(spec, "Carry", "DCM") == "sb3:agents/zoo/ppo_carry_dcm"
    assert compare.resolve("scripted:expert", "Carry", "DCM") == "scripted:expert"


def _frames(path) -> int:
    import av

    with av.open(str(path)) as container:
        return sum(1 for _ in container.decode(video=0))


def test_teleop_eval_writes_a_video_per_episode(tmp_path, capsys):
    videos = tmp_path / "made" / "videos"  # made, parents included
    args = ["--env", "teleop/Carry-Manual-v0", "--seeds", "2", "--first-seed", "0", "--no-progress",
            "--kwargs", '{"duration": 0.4}', "--out", str(tmp_path / "eval"),
            "--video", str(videos)]  # fmt: skip
    assert eval_app.main(args) == 0
    assert f"wrote 2 episode video(s) to {videos}" in capsys.readouterr().out
    names = sorted(p.name for p in videos.iterdir())
    assert names == [f"Carry-Manual_scripted-expert_seed{s}.mp4" for s in (0, 1)]
    assert _frames(videos / names[0]) == 11  # 0.4 s at 25 frames/s, and the start


def test_output_paths_are_refused_in_one_line(tmp_path, capsys):
    taken = tmp_path / "file"
    taken.write_text("")
    base = ["--env", "teleop/Carry-DCM-v0", "--seeds", "1", "--no-progress", "--out", str(tmp_path / "o")]
    for argv in ([*base, "--video", str(taken)], [*base[:-1], str(taken)],
                 [*base, "--video", str(tmp_path / "v"), "--pilot", "human:keyboard"]):  # fmt: skip
        assert eval_app.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("teleop-eval: ") and err.count("\n") == 1, err
    assert not (tmp_path / "v").exists()
    argv = ["--task", "Carry", "--sweep", "K_fb=0,1", "--video", str(tmp_path / "v"), "--no-progress"]
    assert compare.main(argv) == 2
    assert "--sweep" in capsys.readouterr().err


def test_teleop_compare_writes_a_video_per_mapping(tmp_path, capsys):
    videos = tmp_path / "videos"
    args = ["--task", "Carry", "--mappings", "DCM,Manual", "--seeds", "1", "--first-seed", "0",
            "--kwargs", '{"duration": 0.2}', "--out", str(tmp_path / "cmp"), "--video", str(videos),
            "--no-progress"]  # fmt: skip
    assert compare.main(args) == 0
    assert sorted(p.name for p in videos.iterdir()) == [
        "Carry-DCM_scripted-expert_seed0.mp4", "Carry-Manual_scripted-expert_seed0.mp4"]  # fmt: skip
    assert "wrote 2 episode video(s)" in capsys.readouterr().out
