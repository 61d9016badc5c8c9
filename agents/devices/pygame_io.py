"""pygame for the devices and the live view: imported quietly, its display checked before use,
and its input events translated into the device events of :mod:`agents.devices.events`."""

from __future__ import annotations

import os
import warnings
from types import ModuleType
from typing import Any

from agents.devices.base import DeviceError

HEADLESS_DRIVERS = ("dummy", "offscreen")  # SDL video drivers that need no display


def import_pygame() -> ModuleType:
    """pygame, without its greeting on stdout and its setuptools warning on stderr."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import pygame
            import pygame.font
    except ImportError:
        raise DeviceError("pygame is not installed: pip install 'pygame>=2.6,<2.7'") from None
    return pygame


def no_display_reason() -> str | None:
    """Why no window can be opened here (None: one can). Without a display SDL falls back to an
    invisible offscreen driver, so ask the environment first."""
    if os.environ.get("SDL_VIDEODRIVER", "") in HEADLESS_DRIVERS:
        return None
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    return "no display: DISPLAY is not set (log in to a desktop, use ssh -X, or run under xvfb-run)"


def ensure_event_queue() -> ModuleType:
    """pygame with its event queue running: a window's, or an invisible one if none is open."""
    pygame = import_pygame()
    if not pygame.display.get_init():
        if no_display_reason() is not None:
            os.environ["SDL_VIDEODRIVER"] = "dummy"  # events from the pad alone, no window
        pygame.display.init()
    return pygame


def translate(event: Any, pygame: ModuleType) -> dict[str, Any] | None:
    """The device event of a pygame event (None: not an input event)."""
    t = event.type
    if t == pygame.JOYAXISMOTION:
        return {"type": "axis", "axis": int(event.axis), "value": round(float(event.value), 6)}
    if t in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
        return {
            "type": "button_down" if t == pygame.JOYBUTTONDOWN else "button_up",
            "button": int(event.button),
        }
    if t in (pygame.KEYDOWN, pygame.KEYUP):
        return {"type": "key_down" if t == pygame.KEYDOWN else "key_up", "key": pygame.key.name(event.key)}
    if t == pygame.QUIT:
        return {"type": "quit"}
    return None
