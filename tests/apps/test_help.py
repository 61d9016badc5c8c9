"""Every console script says what it accepts, and refuses what another option makes meaningless,
in one line, before doing any work."""

from __future__ import annotations

import importlib
import re

import pytest

from agents.factory import PILOT_KINDS

APPS = ("bench", "compare", "demo", "eval", "pilot", "record", "train")


def _one_line(capsys, prog: str) -> str:
    err = capsys.readouterr().err
    assert err.startswith(f"{prog}: ") and err.count("\n") == 1, err
    return err


@pytest.mark.parametrize("app", APPS)
def test_every_option_has_its_help(app, capsys):
    module = importlib.import_module(f"teleop_env.apps.{app}")
    p = module.parser()
    bare = [a.option_strings[0] for a in p._actions if a.option_strings and not (a.help or "").strip()]
    assert not bare, f"teleop-{app}: options without help {bare}"
    with pytest.raises(SystemExit):
        p.parse_args(["--help"])
    text = capsys.readouterr().out
    # An example's "\\" line continuation left unescaped joins its lines: "v0         --out".
    assert not re.search(r"\S {4,}--\w", text), text
    if app in ("eval", "compare", "record"):
        for kind in PILOT_KINDS:
            assert f"{kind}:" in text, (app, kind)


def test_demo_refuses_pilot_options_with_the_balance_demo(tmp_path, capsys):
    from teleop_env.apps import demo

    for argv in (["--video", str(tmp_path / "x.mp4"), "--tasks", "Carry"], ["--balance", "--seeds", "2"]):
        assert demo.main([*argv, "--no-progress"]) == 2
        assert "pilot demo" in _one_line(capsys, "teleop-demo")
    assert not (tmp_path / "x.mp4").exists()


def test_demo_video_goes_to_a_made_folder_and_says_where(tmp_path, capsys, monkeypatch):
    from teleop_env.apps import demo

    ran = []
    monkeypatch.setattr(demo, "run_demo", lambda video, progress: ran.append(video))
    path = tmp_path / "new" / "folder" / "demo.mp4"
    assert demo.main(["--video", str(path), "--no-progress"]) == 0
    assert ran == [str(path)] and path.parent.is_dir()
    assert f"teleop-demo: video written to {path}" in capsys.readouterr().out
    (tmp_path / "file").write_text("")
    assert demo.main(["--video", str(tmp_path / "file" / "demo.mp4"), "--no-progress"]) == 2
    assert "not a folder" in _one_line(capsys, "teleop-demo")


def test_record_refuses_workers_for_a_person_and_an_output_under_a_file(tmp_path, capsys):
    from teleop_env.apps import record

    base = ["--env", "teleop/Carry-DCM-v0", "--no-progress"]
    argv = [*base, "--pilot", "human:keyboard", "--workers", "2", "--out", str(tmp_path / "ds")]
    assert record.main(argv) == 2
    assert "--workers" in _one_line(capsys, "teleop-record")
    (tmp_path / "file").write_text("")
    assert record.main([*base, "--out", str(tmp_path / "file" / "ds")]) == 2
    assert "not a folder" in _one_line(capsys, "teleop-record")


def test_train_refuses_options_of_the_other_algorithm(tmp_path, capsys):
    from teleop_env.apps import train

    out = ["--out", str(tmp_path / "x")]
    bc = ["--env", "teleop/Carry-DCM-v0", "--algo", "BC", "--dataset", "datasets/reference", *out]
    ppo = ["--env", "teleop/Carry-DCM-v0", *out]
    for argv, named in (([*bc, "--steps", "10"], "--steps"),
                        ([*bc, "--dagger-episodes", "2"], "--dagger-rounds"),
                        ([*ppo, "--epochs", "5"], "--epochs"),
                        ([*ppo, "--dagger-episodes", "2"], "--dagger-episodes")):  # fmt: skip
        assert train.main(argv) == 2, argv
        assert named in _one_line(capsys, "teleop-train")
    assert not (tmp_path / "x").exists()


def test_pilot_refuses_a_screenshot_time_without_a_screenshot(capsys):
    from teleop_env.apps import pilot

    assert pilot.main(["--env", "teleop/Carry-DCM-v0", "--device", "keyboard", "--screenshot-at", "1"]) == 2
    assert "--screenshot" in _one_line(capsys, "teleop-pilot")
