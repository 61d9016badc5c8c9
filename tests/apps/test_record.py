"""teleop-record's video options: the frame size asked for, refused when it cannot be or means
nothing, and a log free of the encoder's and torchcodec's chatter."""

from __future__ import annotations

import pytest

from teleop_env.apps import record


def test_video_is_recorded_at_the_size_asked_without_chatter(tmp_path, capfd):
    from teleop_env.recording import open_dataset

    out = tmp_path / "ds"
    args = ["--env", "teleop/Carry-DCM-v0", "--out", str(out), "--video", "fpv", "--video-size", "48x64",
            "--video-quality", "fast", "--kwargs", '{"duration": 0.2}', "--no-progress"]  # fmt: skip
    assert record.main(args) == 0
    printed = capfd.readouterr()  # what the process printed, C libraries included
    ds = open_dataset(out)
    assert tuple(ds[3]["observation.images.fpv"].shape) == (3, 48, 64) and ds.num_frames == 10
    both = printed.out + printed.err
    for chatter in ("Svt[", "Map:", "libavutil", "torchcodec", "Traceback"):
        assert chatter not in both, both
    assert both.strip().splitlines() == [f"teleop-record: {out}: 1 new episode(s), 1 in all"]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--video-size", "48x64"], "give --video too"),
        (["--video-quality", "fast"], "give --video too"),
        (["--video", "fpv", "--video-size", "47x64"], "even"),
        (["--video", "fpv", "--video-size", "960x1280"], "480x640"),
        (["--video", "fpv", "--video-size", "big"], "HEIGHTxWIDTH"),
    ],
)
def test_bad_video_sizes_are_refused_in_one_line(tmp_path, capsys, options, message):
    out = tmp_path / "ds"
    assert record.main(["--env", "teleop/Carry-DCM-v0", "--out", str(out), *options, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("teleop-record: ") and message in err and err.count("\n") == 1, err
    assert not out.exists()
