"""teleop-demo runs, prints its summary, and rejects a bad video path with a one-line error."""

from __future__ import annotations

import numpy as np
import pytest

from teleop_env.apps import demo

pytestmark = pytest.mark.slow  # whole episodes or training: `-m "not slow"` skips them


def test_demo_balances_squats_and_holds_the_box(capsys):
    logs = demo.run_demo(progress=False)  # the --balance demo
    out = capsys.readouterr().out
    assert "box held: True" in out
    names = [log.name for log in logs]
    assert names[0].startswith("balance") and names[-1].startswith("hold")
    hold = logs[-1]
    assert np.degrees(np.max(np.abs(hold.pitch_err[-1000:]))) < 1.0
    assert max(abs(e) for e in logs[1].height_err) < 0.01  # squat follows its reference
    assert not any(any(log.saturated) for log in logs[:2])


def test_bad_video_path_exits_nonzero(capsys, tmp_path):
    assert demo.main(["--video", str(tmp_path / "demo.avi"), "--no-progress"]) == 2
    assert ".mp4" in capsys.readouterr().err


def test_pilot_demo_prints_a_table(capsys):
    assert demo.main(["--tasks", "Carry", "--seeds", "1", "--no-progress"]) == 0
    out = capsys.readouterr().out
    for mapping in ("Velocity", "DCM", "Manual", "Hybrid"):
        assert f"| teleop/Carry-{mapping}-v0 | scripted:expert | 1 |" in out


def test_bad_task_exits_nonzero(capsys):
    assert demo.main(["--tasks", "Juggle", "--no-progress"]) == 2
    assert "Juggle" in capsys.readouterr().err


def test_bench_writes_its_report(tmp_path, capsys):
    import json

    from teleop_env.apps import bench

    out = tmp_path / "bench.json"
    argv = ["--steps", "10", "--repeats", "1", "--ppo-steps", "1", "--out", str(out), "--no-progress"]
    assert bench.main(argv) == 0
    report = json.loads(out.read_text())
    for mapping in ("Velocity", "DCM", "Manual"):
        r = report["mappings"][mapping]
        assert r["ratio"] == pytest.approx(r["env_us_per_physics_step"] / r["raw_mj_step_us"])
        assert r["real_time_factor"] > 0
    batched = report["batched"]
    assert set(batched["pilot_steps_per_s"]) == set(batched["scaling"]) == {"1", "2", "4", "8"}
    assert batched["scaling"]["1"] == 1.0 and report["async_2_workers_pilot_steps_per_s"] > 0
    assert report["ppo"]["timesteps"] >= 4096 and report["ppo"]["steps_per_s"] > 0
    assert set(report["recording"]) == {"state_only", "fpv_96x128", "fpv_96x128_fast"}
    fpv = report["recording"]["fpv_96x128"]
    in_all = fpv["recorded_ms"] - fpv["plain_ms"] + fpv["save_ms_per_frame"]
    assert fpv["ms_per_frame"] == pytest.approx(in_all)
    assert fpv["ms_per_frame"] > report["recording"]["state_only"]["ms_per_frame"]  # rendering costs
    assert report["render_fps_320x240"] > 0
    assert bench.main(["--steps", "1"]) == 2
    assert bench.main(["--video-size", "95x128"]) == 2
    assert "even" in capsys.readouterr().err


def test_bench_measures_recording_at_the_size_asked(tmp_path):
    from teleop_env.apps import bench

    r = bench.bench_recording(steps=10, repeats=1, video_size=(48, 64))
    assert set(r) == {"state_only", "fpv_48x64", "fpv_48x64_fast"} and r["fpv_48x64"]["ms_per_frame"] > 0
