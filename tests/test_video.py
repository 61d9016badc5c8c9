"""Offscreen rendering writes a playable MP4 (MUJOCO_GL=egl on machines without a GPU)."""

from __future__ import annotations

import av
import pytest

from teleop_env.video import VideoWriter


def test_video_writer_writes_frames(sim, tmp_path):
    sim.reset()
    path = tmp_path / "clip.mp4"
    with VideoWriter(path, sim.model, size=(48, 64)) as writer:
        for _ in range(3):
            sim.step(33)
            image = writer.frame(sim.data)
    assert image.shape == (48, 64, 3) and image.mean() > 10
    with av.open(str(path)) as container:
        assert sum(1 for _ in container.decode(video=0)) == 3


def test_unknown_camera_raises(sim, tmp_path):
    with pytest.raises(ValueError, match="nosuchcam"):
        VideoWriter(tmp_path / "x.mp4", sim.model, camera="nosuchcam")
