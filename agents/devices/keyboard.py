"""The keyboard, read through a pygame window (presses and releases: KEYDOWN, KEYUP)."""

from __future__ import annotations

from typing import Any

from agents.devices.base import DeviceError, StepClock
from agents.devices.controls import DeviceMap
from agents.devices.pygame_io import import_pygame, no_display_reason, translate

FOCUS_WINDOW = (520, 60)  # px: opened only if no live view has opened a window for the keys


class KeyboardDevice:
    """Keys pressed in this program's window, through the keyboard map (``key_map``)."""

    live = True

    def __init__(self, key_map: str = "keyboard") -> None:
        reason = no_display_reason()
        if reason is not None:
            raise DeviceError(f"the keyboard is read through a window, and there is {reason}")
        self._pygame = import_pygame()
        self.pad_map = DeviceMap.load(key_map)
        self.maps = (self.pad_map,)
        self.name = "keyboard"
        self.description = f"keyboard (map {self.pad_map.name}); keys count while the window has the focus"

    def poll(self, clock: StepClock) -> list[dict[str, Any]]:
        pygame = self._pygame
        if pygame.display.get_surface() is None:
            self._open_window()
        out = []
        for e in pygame.event.get():
            d = translate(e, pygame)
            if d is not None and (d["type"].startswith("key") or d["type"] == "quit"):
                out.append(d)
        return out

    def rumble(self, strength: float) -> bool:
        return False

    def close(self) -> None:
        pass

    def _open_window(self) -> None:
        pygame = self._pygame
        pygame.display.init()
        pygame.display.set_caption("teleop: keyboard pilot (keep this window focused)")
        pygame.display.set_mode(FOCUS_WINDOW)
