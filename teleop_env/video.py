"""Offscreen rendering to an MP4 file through PyAV (which LeRobot already installs)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import av
import gymnasium as gym
import mujoco
import numpy as np

Overlay = Callable[[np.ndarray, dict[str, Any]], np.ndarray]
"""Draws on a frame (H, W, 3) uint8 from the step's ``info``; returns the frame to write."""


class VideoWriter:
    """Renders a MuJoCo camera into an H.264 MP4 at a fixed frame rate. Use as a context manager."""

    def __init__(
        self,
        path: str | Path,
        model: mujoco.MjModel,
        camera: str = "tracking",
        fps: int = 30,
        size: tuple[int, int] = (240, 320),
    ) -> None:
        path = Path(path)
        if path.suffix.lower() != ".mp4":
            raise ValueError(f"video path must end in .mp4, got {str(path)!r}")
        if camera not in {model.camera(i).name for i in range(model.ncam)}:
            raise ValueError(f"camera {camera!r} is not in the model")
        if any(s % 2 for s in size):  # the yuv420p encoder halves both sides
            raise ValueError(f"video height and width must be even, got {size[0]}x{size[1]}")
        self.camera, self.fps = camera, fps
        self.renderer = mujoco.Renderer(model, *size)
        self.container = av.open(str(path), mode="w")
        self.stream = self.container.add_stream("libx264", rate=fps)
        self.stream.height, self.stream.width = size
        self.stream.pix_fmt = "yuv420p"
        self.frames = 0

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """The camera's image now (H, W, 3) uint8, not written."""
        self.renderer.update_scene(data, camera=self.camera)
        return self.renderer.render()

    def write(self, image: np.ndarray) -> None:
        """Append an image (H, W, 3) uint8 of the video's size."""
        for packet in self.stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")):
            self.container.mux(packet)
        self.frames += 1

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        """Render the camera now and append the frame; returns the image (H, W, 3) uint8."""
        image = self.render(data)
        self.write(image)
        return image

    def close(self) -> None:
        for packet in self.stream.encode():
            self.container.mux(packet)
        self.container.close()
        self.renderer.close()

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class EpisodeVideo(gym.Wrapper):
    """Writes the episode a teleop environment runs to an MP4 at ``path``: the camera's frame after
    the reset and after every pilot step of a ``fps`` clock (the pilot rate, 50 Hz by default,
    divided down to the nearest whole step), with ``overlay`` drawn on it. One episode per file:
    wrap a fresh environment for each; ``close()`` finishes the file."""

    def __init__(self, env: gym.Env, path: str | Path, *, camera: str = "tracking",
                 size: tuple[int, int] = (240, 320), fps: float = 25.0,
                 overlay: Overlay | None = None) -> None:  # fmt: skip
        super().__init__(env)
        u = env.unwrapped
        self.every = max(1, round(1.0 / (fps * u.dt)))
        self.path, self.overlay = Path(path), overlay
        self.writer = VideoWriter(self.path, u.model, camera, round(1.0 / (self.every * u.dt)), size)
        self._steps = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self.writer.frames:
            raise RuntimeError(f"{self.path} already holds an episode: wrap a fresh environment")
        obs, info = self.env.reset(seed=seed, options=options)
        self._steps = 0
        self._frame(info)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        if self._steps % self.every == 0 or terminated or truncated:
            self._frame(info)
        return obs, reward, terminated, truncated, info

    def _frame(self, info: dict[str, Any]) -> None:
        image = self.writer.render(self.env.unwrapped.data)
        self.writer.write(self.overlay(image, info) if self.overlay is not None else image)

    def close(self) -> None:
        try:
            self.writer.close()
        finally:
            self.env.close()
