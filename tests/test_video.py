"""Offscreen rendering writes a playable MP4 (MUJOCO_GL=egl on machines without a GPU); episode
videos keep their frame rate and carry the force and lean gauges."""

from __future__ import annotations

import av
import numpy as np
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


def test_odd_sizes_are_refused(sim, tmp_path):
    with pytest.raises(ValueError, match="even"):
        VideoWriter(tmp_path / "x.mp4", sim.model, size=(47, 64))


def test_episode_video_writes_the_episode_at_its_frame_rate(tmp_path):
    import gymnasium as gym

    import teleop_env  # noqa: F401
    from teleop_env.video import EpisodeVideo

    path = tmp_path / "episode.mp4"
    seen = []
    env = gym.make("teleop/Carry-DCM-v0", duration=0.2)  # 10 pilot steps of 20 ms

    def overlay(image, info):
        seen.append(info["time"])
        return np.zeros_like(image)

    video = EpisodeVideo(env, path, size=(48, 64), fps=25, overlay=overlay)
    video.reset(seed=0)
    done = False
    while not done:
        *_, terminated, truncated, _ = video.step(np.zeros(7, np.float32))
        done = terminated or truncated
    with pytest.raises(RuntimeError, match="already holds an episode"):
        video.reset(seed=1)
    video.close()
    assert seen == pytest.approx([0.0, 0.04, 0.08, 0.12, 0.16, 0.2])  # every other 50 Hz step
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
        assert stream.average_rate == 25
    assert len(frames) == 6 and max(f.max() for f in frames) < 20  # what the overlay returned


def test_frame_gauges_draw_the_force_and_lean_to_their_side():
    import math

    from teleop_env.apps.hud import FORCE, LEAN, FrameGauges

    gauges = FrameGauges(F_max=250.0, lean_limit=math.radians(20))
    blank = np.zeros((240, 320, 3), np.uint8)

    def columns(image, colour):  # the columns where a bar of that colour is drawn
        return np.nonzero((image == colour).all(axis=2).any(axis=0))[0]

    push = gauges(blank, {"F_hmi": 125.0, "theta_H": math.radians(-10)})
    pull = gauges(blank, {"F_hmi": -250.0, "theta_H": math.radians(10)})
    f_push, f_pull = columns(push, FORCE), columns(pull, FORCE)
    l_push, l_pull = columns(push, LEAN), columns(pull, LEAN)
    assert f_push.min() > f_pull.max() - 1 and l_pull.min() > l_push.max() - 1  # opposite sides
    assert np.ptp(f_pull) == pytest.approx(2 * np.ptp(f_push), abs=2)  # length ~ |F| / F_max
    assert blank.max() == 0 and push[-1].max() == 0  # a copy, drawn at the top only


def test_fast_quality_leaves_out_shadows_and_reflections(sim):
    import mujoco

    from teleop_env.rendering import make_renderer

    sim.reset()
    images = {}
    for quality in ("full", "fast"):
        renderer = make_renderer(sim.model, (48, 64), quality)
        renderer.update_scene(sim.data, camera="tracking")
        images[quality] = renderer.render().astype(int)
        flags = renderer.scene.flags
        off = quality == "fast"
        assert flags[mujoco.mjtRndFlag.mjRND_SHADOW] == (not off)
        assert flags[mujoco.mjtRndFlag.mjRND_REFLECTION] == (not off)
        renderer.close()
    assert sim.model.vis.quality.offsamples > 0  # the simulation's model is left as it was
    assert np.abs(images["full"] - images["fast"]).mean() > 1.0  # a different picture of the same scene
    with pytest.raises(ValueError, match="quality"):
        make_renderer(sim.model, (48, 64), "ultra")
