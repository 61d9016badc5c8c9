"""A gamepad read through pygame (SDL): its events, through the pad model's map, and its rumble."""

from __future__ import annotations

from typing import Any

from agents.devices.base import DeviceError, StepClock
from agents.devices.controls import DeviceMap, map_for_pad
from agents.devices.pygame_io import ensure_event_queue, import_pygame, translate

RUMBLE_MS = 250  # each rumble command lasts this long: a stalled session stops shaking the pad


class GamepadDevice:
    """The ``index``-th pad pygame sees, with the map named ``pad_map`` (default: the packaged map
    whose ``match`` names the pad, else ``generic``)."""

    live = True

    def __init__(self, index: int = 0, pad_map: str | None = None) -> None:
        chosen = DeviceMap.load(pad_map) if pad_map else None  # a bad map is refused, pad or no pad
        pygame = import_pygame()
        pygame.joystick.init()
        count = pygame.joystick.get_count()
        if count == 0:
            raise DeviceError(
                "no gamepad found: pygame sees no joystick (plug one in, check that it shows in "
                "/dev/input/js*, or fly with --device keyboard)"
            )
        if not 0 <= index < count:
            raise DeviceError(f"gamepad {index} does not exist: pygame sees {count} (0-{count - 1})")
        self._pygame = pygame
        self.joystick = pygame.joystick.Joystick(index)
        self.joystick.init()
        self.pad_name = self.joystick.get_name()
        self.instance_id = self.joystick.get_instance_id()
        self.pad_map = chosen or map_for_pad(self.pad_name)
        self.maps = (self.pad_map,)
        self.name = "gamepad"
        self.description = (
            f"gamepad {index}: {self.pad_name} ({self.joystick.get_numaxes()} axes, "
            f"{self.joystick.get_numbuttons()} buttons), map {self.pad_map.name}"
        )
        self.connected = True
        self.can_rumble: bool | None = None  # known after the first try

    def poll(self, clock: StepClock) -> list[dict[str, Any]]:
        pygame = ensure_event_queue()
        out = []
        for e in pygame.event.get():
            if e.type == pygame.JOYDEVICEREMOVED and e.instance_id == self.instance_id:
                self.connected = False
                out.append({"type": "estop"})  # a pad that is gone can no longer stop the robot
                continue
            if getattr(e, "instance_id", self.instance_id) != self.instance_id:
                continue  # another pad's
            d = translate(e, pygame)
            if d is not None and not d["type"].startswith("key"):
                out.append(d)
        return out

    def rumble(self, strength: float) -> bool:
        if not self.connected:
            return False
        strength = min(max(float(strength), 0.0), 1.0)
        if strength <= 0.0:
            self.joystick.stop_rumble()
            return bool(self.can_rumble)
        self.can_rumble = bool(self.joystick.rumble(strength, strength, RUMBLE_MS))
        return self.can_rumble

    def close(self) -> None:
        if self.connected:
            self.joystick.stop_rumble()
        self.joystick.quit()
