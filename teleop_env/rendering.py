"""Pictures of the scene: offscreen frames (``rgb_array``) or MuJoCo's passive viewer (``human``)."""

from __future__ import annotations

import os

import mujoco
import numpy as np

from teleop_env.robot.sim import RobotSim

CAMERAS = ("tracking", "fpv")
RENDER_MODES = ("human", "rgb_array")


class SceneView:
    """Renders ``sim`` as ``mode`` asks (None: never), made lazily at the first frame."""

    def __init__(self, sim: RobotSim, mode: str | None, width: int, height: int, camera: str) -> None:
        if mode not in (None, *RENDER_MODES):
            raise ValueError(f"render_mode must be None, 'human' or 'rgb_array', got {mode!r}")
        if camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
        for name, size in (("width", width), ("height", height)):
            if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= 4096:
                raise ValueError(f"{name} must be a whole number of pixels in [1, 4096], got {size!r}")
        self.sim, self.mode, self.size, self.camera = sim, mode, (height, width), camera
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None

    def render(self) -> np.ndarray | None:
        """An RGB frame (height, width, 3) in ``rgb_array`` mode; the viewer synced in ``human``."""
        if self.mode == "rgb_array":
            if self._renderer is None:
                self._renderer = mujoco.Renderer(self.sim.model, *self.size)
            self._renderer.update_scene(self.sim.data, camera=self.camera)
            return self._renderer.render()
        if self.mode == "human":
            if self._viewer is None:
                if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                    # GLFW would end the whole process; this can be caught.
                    raise RuntimeError("render_mode='human' needs a display: DISPLAY is not set")
                from mujoco import viewer

                self._viewer = viewer.launch_passive(self.sim.model, self.sim.data)
            self._viewer.sync()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
