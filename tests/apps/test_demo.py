"""teleop-demo runs, prints its summary, and rejects a bad video path with a one-line error."""

from __future__ import annotations

import numpy as np

from teleop_env.apps import demo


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
    for mapping in ("Velocity", "DCM", "Manual"):
        assert f"Carry        {mapping}" in out


def test_bad_task_exits_nonzero(capsys):
    assert demo.main(["--tasks", "Juggle", "--no-progress"]) == 2
    assert "Juggle" in capsys.readouterr().err
