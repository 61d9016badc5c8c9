"""The live view: MuJoCo's offscreen frames of the tracking camera, blitted into a pygame window
beside the heads-up display (:mod:`teleop_env.apps.hud`).

The scene is rendered with ``mujoco.Renderer``: in software on machines without a GPU, tens to
hundreds of ms a frame. With an offscreen GL (EGL, OSMesa: a context a thread can own) it renders in
a thread of its own from a copy of the state, so that a slow frame never holds up the simulation;
with GLFW (a desktop's GPU) it renders in the loop. Either way the session asks for a frame only
every few pilot steps (:class:`~teleop_env.apps.pacing.RenderSchedule`) and redraws the display
between.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from agents.devices.pygame_io import HEADLESS_DRIVERS, import_pygame, no_display_reason
from teleop_env.apps.hud import Hud, HudPainter
from teleop_env.rendering import configure_renderer, render_model

HUD_WIDTH = 330  # px
OVERLAY_STRIP = 34  # px: the overlays' text at the top and the bottom of the scene


class ViewError(RuntimeError):
    """The live view cannot open (no display, no window): one line for the person."""


def offscreen_gl() -> bool:
    """Whether MuJoCo renders through a GL context a thread can create for itself (EGL, OSMesa)."""
    from mujoco import gl_context

    backend = getattr(gl_context, "GLContext", None)
    return backend is not None and any(k in backend.__module__ for k in ("egl", "osmesa"))


class InlineScene:
    """Renders when asked, in the caller's thread."""

    threaded = False

    def __init__(self, model: mujoco.MjModel, size: tuple[int, int], camera: str, quality: str) -> None:
        self.renderer, self.camera = configure_renderer(mujoco.Renderer(model, *size), quality), camera
        self.ms = float("nan")
        self._image: np.ndarray | None = None

    @property
    def busy(self) -> bool:
        return False

    def request(self, data: mujoco.MjData) -> bool:
        t = time.perf_counter()
        self.renderer.update_scene(data, camera=self.camera)
        self._image = self.renderer.render()
        self.ms = (time.perf_counter() - t) * 1e3
        return True

    def take(self) -> np.ndarray | None:
        image, self._image = self._image, None
        return image

    def close(self) -> None:
        self.renderer.close()


class ThreadedScene:
    """Renders in a thread of its own (which owns the GL context), from a copy of the state taken
    when asked; one frame at a time, so a request while it is busy is declined."""

    threaded = True

    def __init__(self, model: mujoco.MjModel, size: tuple[int, int], camera: str, quality: str) -> None:
        self.model, self.size, self.camera, self.quality = model, size, camera, quality
        self._kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self._state = np.empty(mujoco.mj_stateSize(model, self._kind))
        self._wake, self._ready = threading.Event(), threading.Event()
        self._lock = threading.Lock()
        self._busy = self._stop = False
        self._image: np.ndarray | None = None
        self.error: BaseException | None = None
        self.ms = float("nan")
        self._thread = threading.Thread(target=self._run, name="scene-renderer", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self.error is not None:
            raise ViewError(f"cannot render the scene: {self.error}")

    @property
    def busy(self) -> bool:
        return self._busy

    def request(self, data: mujoco.MjData) -> bool:
        if self._busy:
            return False
        if self.error is not None:
            raise ViewError(f"the scene renderer stopped: {self.error}")
        mujoco.mj_getState(self.model, data, self._state, self._kind)
        self._busy = True
        self._wake.set()
        return True

    def take(self) -> np.ndarray | None:
        with self._lock:
            image, self._image = self._image, None
        return image

    def close(self) -> None:
        self._stop = True
        self._wake.set()
        self._thread.join(timeout=5.0)

    def _run(self) -> None:
        try:
            renderer = configure_renderer(mujoco.Renderer(self.model, *self.size), self.quality)
            data = mujoco.MjData(self.model)
        except Exception as err:  # reported to the main thread as one line
            self.error = err
            self._ready.set()
            return
        self._ready.set()
        try:
            while True:
                self._wake.wait()
                self._wake.clear()
                if self._stop:
                    break
                t = time.perf_counter()
                mujoco.mj_setState(self.model, data, self._state, self._kind)
                mujoco.mj_forward(self.model, data)
                renderer.update_scene(data, camera=self.camera)
                image = renderer.render()
                with self._lock:
                    self._image = image
                ms = (time.perf_counter() - t) * 1e3
                self.ms = ms if self.ms != self.ms else 0.8 * self.ms + 0.2 * ms
                self._busy = False
        except Exception as err:
            self.error = err
        finally:
            renderer.close()


class LiveView:
    """A window of ``scene_size`` (width, height) px of the scene, rendered at ``render_size``
    (height, width) and ``quality`` (:data:`teleop_env.rendering.QUALITIES`) and scaled, beside
    the HUD panel."""

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        render_size: tuple[int, int] = (240, 320),
        scene_size: tuple[int, int] = (640, 480),
        camera: str = "tracking",
        quality: str = "fast",
        caption: str = "teleop-pilot",
    ) -> None:
        model = render_model(model, quality)
        reason = no_display_reason()
        if reason is not None:
            raise ViewError(f"the live view needs a window, and there is {reason}")
        if os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ.setdefault("SDL_VIDEODRIVER", "x11")  # no Wayland probe (and its stderr line)
        pg = import_pygame()
        try:
            pg.display.init()
            pg.font.init()
            pg.display.set_caption(caption)
            self.window = pg.display.set_mode((scene_size[0] + HUD_WIDTH, scene_size[1]))
        except pg.error as err:
            where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            raise ViewError(f"cannot open the live view's window on display {where!r}: {err}") from None
        driver = pg.display.get_driver()
        if driver in HEADLESS_DRIVERS and os.environ.get("SDL_VIDEODRIVER") != driver:
            pg.display.quit()  # SDL fell back to an invisible window: the display is not there
            display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            raise ViewError(f"cannot open the live view's window: no display answers at {display!r}")
        self.pg, self.camera = pg, camera
        self.scene_rect = pg.Rect(0, 0, *scene_size)
        self.panel_rect = pg.Rect(scene_size[0], 0, HUD_WIDTH, scene_size[1])
        self.painter = HudPainter(pg)
        self.render_size = render_size
        try:
            self.scene = (ThreadedScene if offscreen_gl() else InlineScene)(
                model, render_size, camera, quality
            )
        except Exception:
            pg.display.quit()
            raise
        self.threaded = self.scene.threaded
        self._scene: Any = None
        self._frames: deque[float] = deque(maxlen=30)  # display update times, s
        self._scenes: deque[float] = deque(maxlen=10)  # new scene frame times, s
        self.frames_drawn = self.scenes_rendered = 0
        self.draw_ms = float("nan")  # a running mean of a display update, ms

    @property
    def scene_ms(self) -> float:
        """Time to render a scene frame, ms (a running mean)."""
        return self.scene.ms

    def render_scene(self, data: mujoco.MjData, wait: bool = False) -> bool:
        """Ask for a frame of the scene as ``data`` is now (declined while one is being made);
        ``wait``: until it is made."""
        asked = self.scene.request(data)
        while wait and self.scene.busy:
            time.sleep(0.005)
        return asked

    def _pick_up(self) -> bool:
        image = self.scene.take()
        if image is None:
            return False
        h, w = self.render_size
        surface = self.pg.image.frombuffer(image.tobytes(), (w, h), "RGB")
        self._scene = self.pg.transform.scale(surface, self.scene_rect.size)
        self._scenes.append(time.perf_counter())
        self.scenes_rendered += 1
        return True

    def draw(self, hud: Hud) -> None:
        """Redraw the window: the newest scene frame, its overlays and the HUD panel. Without a
        new scene frame only the panel and the overlays' strips go to the screen (pushing the
        whole window through X takes ~16 ms under Xvfb)."""
        t = time.perf_counter()
        new = self._pick_up()
        hud.view_fps, hud.scene_fps, hud.scene_ms = self.fps, self.scene_fps, self.scene_ms
        if self._scene is not None:
            self.window.blit(self._scene, self.scene_rect)
        else:
            self.window.fill((0, 0, 0), self.scene_rect)
        self.painter.overlay(self.window, self.scene_rect, hud)
        self.painter.panel(self.window, self.panel_rect, hud)
        if new or hud.outcome or self.frames_drawn == 0:
            self.pg.display.flip()
        else:
            r = self.scene_rect
            strips = [self.pg.Rect(r.x, r.y, r.width, OVERLAY_STRIP),
                      self.pg.Rect(r.x, r.bottom - OVERLAY_STRIP, r.width, OVERLAY_STRIP)]  # fmt: skip
            self.pg.display.update([self.panel_rect, *strips])
        now = time.perf_counter()
        self._frames.append(now)
        self.frames_drawn += 1
        ms = (now - t) * 1e3
        self.draw_ms = ms if self.frames_drawn == 1 else 0.9 * self.draw_ms + 0.1 * ms

    @property
    def fps(self) -> float:
        """Display updates per second, over the last 30."""
        return _rate(self._frames)

    @property
    def scene_fps(self) -> float:
        """New scene frames per second, over the last 10."""
        return _rate(self._scenes)

    def save(self, path: str | Path) -> Path:
        """The window as it is now, as an image file (PNG by its suffix)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.pg.image.save(self.window, os.fspath(path))
        return path

    def close(self) -> None:
        self.scene.close()
        self.pg.display.quit()


def _rate(times: deque[float]) -> float:
    if len(times) < 2 or times[-1] <= times[0]:
        return float("nan")
    return (len(times) - 1) / (times[-1] - times[0])
