"""Pictures of the scene: offscreen frames (``rgb_array``) or MuJoCo's passive viewer (``human``)."""

from __future__ import annotations

import copy
import os

import mujoco
import numpy as np

from teleop_env.robot.sim import RobotSim

CAMERAS = ("tracking", "fpv")
RENDER_MODES = ("human", "rgb_array")
QUALITIES = ("fast", "full")
FAST_OFF = ("mjRND_SHADOW", "mjRND_REFLECTION")  # with multisampling: 4-9x the time of a frame in software


def render_model(model: mujoco.MjModel, quality: str) -> mujoco.MjModel:
    """A copy of the model to render from: ``fast`` leaves out multisampling (and the renderer
    shadows and reflections, :func:`configure_renderer`); the simulation's model is not touched."""
    if quality not in QUALITIES:
        raise ValueError(f"render quality must be one of {QUALITIES}, got {quality!r}")
    m = copy.deepcopy(model)
    if quality == "fast":
        m.vis.quality.offsamples = 0
    return m


def configure_renderer(renderer: mujoco.Renderer, quality: str) -> mujoco.Renderer:
    """``renderer`` set for ``quality``: ``fast`` draws no shadows or reflections."""
    if quality == "fast":
        for flag in FAST_OFF:
            renderer.scene.flags[getattr(mujoco.mjtRndFlag, flag)] = 0
    return renderer


def make_renderer(model: mujoco.MjModel, size: tuple[int, int], quality: str = "full") -> mujoco.Renderer:
    """An offscreen renderer of ``model`` at ``size`` (height, width) and ``quality``."""
    if quality == "full":  # the model as it is: no copy
        return mujoco.Renderer(model, *size)
    return configure_renderer(mujoco.Renderer(render_model(model, quality), *size), quality)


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
