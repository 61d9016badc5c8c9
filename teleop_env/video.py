"""Offscreen rendering to an MP4 file through PyAV (which LeRobot already installs)."""

from __future__ import annotations

from pathlib import Path

import av
import mujoco
import numpy as np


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
        self.camera, self.fps = camera, fps
        self.renderer = mujoco.Renderer(model, *size)
        self.container = av.open(str(path), mode="w")
        self.stream = self.container.add_stream("libx264", rate=fps)
        self.stream.height, self.stream.width = size
        self.stream.pix_fmt = "yuv420p"

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        """Render the camera now and append the frame; returns the image (H, W, 3) uint8."""
        self.renderer.update_scene(data, camera=self.camera)
        image = self.renderer.render()
        for packet in self.stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")):
            self.container.mux(packet)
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
