"""What every input device offers a :class:`~agents.human.HumanPilot`, and the clock it is
polled by."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from agents.devices.controls import DeviceMap


class DeviceError(RuntimeError):
    """A device that cannot be opened (no pad connected, no display): one line for the person."""


@dataclass
class StepClock:
    """Where a pilot is in its session: pilot steps since it started, the episode (0-based, -1
    before the first) and the steps since that episode began; ``dt`` the pilot step, s. ``idle``:
    polled in the pause before the episode, not at one of its steps."""

    dt: float
    session_step: int = 0
    episode: int = -1
    episode_step: int = 0
    idle: bool = False


class Device(Protocol):
    """A source of device events (:mod:`agents.devices.events` for their form)."""

    name: str  # as in the pilot spec: "gamepad", "keyboard", "events:FILE"
    description: str  # what was opened, for the person and the dataset's metadata
    live: bool  # a person holds it: the session keeps real time
    maps: tuple[DeviceMap, ...]  # what its events mean

    def poll(self, clock: StepClock) -> list[dict[str, Any]]: ...

    def rumble(self, strength: float) -> bool:
        """Vibrate at ``strength`` in [0, 1] (0 stops); whether the device can."""
        ...

    def close(self) -> None: ...
