"""Streams of device events, and the device that plays one back: ``human:events:FILE``.

An events file is JSON lines, one event per line (blank lines and lines starting with ``#`` are
skipped). An optional first line ``{"teleop_events": 1, "map": "xbox"}`` names the pad map that
translates its pad events (default ``xbox``); key events always go through the keyboard map. Each
event is due at a pilot step, given by ``"step"`` (pilot steps) or ``"t"`` (s, rounded up to the
next pilot step), counted from the start of the session, or from the start of episode ``k`` if
the event has ``"episode": k`` (0-based); ``"idle": true`` marks an event of the pause before
episode ``k`` (a person waiting to start it), applied as the episode is reset. Types, with
pygame's meaning:

    {"step": 0,   "type": "axis", "axis": 1, "value": -0.6}    JOYAXISMOTION, value in [-1, 1]
    {"t": 0.4,    "type": "button_down", "button": 0}          JOYBUTTONDOWN (button_up: released)
    {"step": 25,  "type": "key_down", "key": "w"}              KEYDOWN, pygame.key.name() (key_up)
    {"step": 900, "type": "quit"}                              the window closed
    {"step": 600, "type": "estop"}                             an emergency stop from outside the map

The events due at a step are applied, in file order, before the pilot acts at that step. Clocked
by pilot steps rather than wall time, a stream gives the same actions however fast it is played.
A live session saved with ``teleop-pilot --save-events`` is such a file.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.devices.base import StepClock
from agents.devices.controls import DeviceMap

EVENT_FIELDS = {
    "axis": {"axis": int, "value": (int, float)},
    "button_down": {"button": int},
    "button_up": {"button": int},
    "key_down": {"key": str},
    "key_up": {"key": str},
    "quit": {},
    "estop": {},
}
TIMING = ("step", "t", "episode", "idle")


class EventsError(ValueError):
    """A bad events file; the message names the file and the line."""


@dataclass(frozen=True)
class TimedEvent:
    episode: int | None  # None: counted from the start of the session
    step: int | None
    t: float | None
    event: dict[str, Any]
    idle: bool = False  # in the pause before the episode: applied when it is reset

    def due(self, dt: float) -> int:
        """The pilot step (of the session, or of its episode) at which the event applies."""
        return self.step if self.step is not None else math.ceil(self.t / dt - 1e-9)


def parse_event(obj: Any, where: str) -> TimedEvent:
    """One event line, checked; ``where`` ("FILE:LINE") goes into every error."""
    if not isinstance(obj, dict):
        raise EventsError(f"{where}: an event must be a JSON object, got {type(obj).__name__}")
    kind = obj.get("type")
    if kind not in EVENT_FIELDS:
        raise EventsError(f"{where}: 'type' must be one of {sorted(EVENT_FIELDS)}, got {kind!r}")
    fields = EVENT_FIELDS[kind]
    unknown = sorted(set(obj) - set(fields) - set(TIMING) - {"type"})
    if unknown:
        raise EventsError(f"{where}: unknown keys {unknown} for {_article(kind)} {kind} event")
    for name, types in fields.items():
        value = obj.get(name)
        if isinstance(value, bool) or not isinstance(value, types):
            raise EventsError(
                f"{where}: {_article(kind)} {kind} event needs '{name}' ({_type_name(types)}), got {value!r}"
            )
    if kind == "axis" and not -1.0 <= obj["value"] <= 1.0:
        raise EventsError(f"{where}: axis value must be in [-1, 1], got {obj['value']}")
    step, t, episode = obj.get("step"), obj.get("t"), obj.get("episode")
    if (step is None) == (t is None):
        raise EventsError(f"{where}: give the event's time as one of 'step' (pilot steps) or 't' (s)")
    if step is not None and (isinstance(step, bool) or not isinstance(step, int) or step < 0):
        raise EventsError(f"{where}: 'step' must be a whole number >= 0, got {step!r}")
    if t is not None and (isinstance(t, bool) or not isinstance(t, int | float) or not 0 <= t < math.inf):
        raise EventsError(f"{where}: 't' must be a number of seconds >= 0, got {t!r}")
    if episode is not None and (isinstance(episode, bool) or not isinstance(episode, int) or episode < 0):
        raise EventsError(f"{where}: 'episode' must be a whole number >= 0, got {episode!r}")
    idle = obj.get("idle", False)
    if not isinstance(idle, bool) or (idle and episode is None):
        raise EventsError(f"{where}: 'idle' must be true or false, and an idle event needs its 'episode'")
    event = {"type": kind, **{k: obj[k] for k in fields}}
    return TimedEvent(episode, step, None if t is None else float(t), event, idle)


def read_events(path: str | Path) -> tuple[dict[str, Any], list[TimedEvent]]:
    """(header, events) of an events file."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as err:
        raise EventsError(f"cannot read events file {path}: {err.strerror}") from None
    header: dict[str, Any] = {}
    events = []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        where = f"{path}:{number}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as err:
            raise EventsError(f"{where}: not JSON ({err.msg})") from None
        if isinstance(obj, dict) and "teleop_events" in obj:
            if events or header:
                raise EventsError(f"{where}: the header must be the first line")
            if obj["teleop_events"] != 1:
                raise EventsError(f"{where}: unknown events format version {obj['teleop_events']!r}")
            header = obj
            continue
        events.append(parse_event(obj, where))
    return header, events


def write_events(path: str | Path, events: list[dict[str, Any]], pad_map: str | None = None) -> None:
    """An events file from event dicts that carry their ``step`` (and ``episode``, if any)."""
    header = {"teleop_events": 1, **({"map": pad_map} if pad_map else {})}
    with open(path, "w") as f:
        for obj in (header, *events):
            f.write(json.dumps(obj) + "\n")


class EventsDevice:
    """Plays an events file back through the same maps and controls as a live device."""

    live = False  # nobody is holding it: no real-time pacing needed, no rumble

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.header, self._events = read_events(self.path)
        try:
            self.pad_map = DeviceMap.load(self.header.get("map", "xbox"))
        except ValueError as err:
            raise EventsError(f"{self.path}:1: {err}") from None
        self.maps = (self.pad_map, DeviceMap.load("keyboard"))
        self.name = f"events:{self.path}"
        self.description = (
            f"events file {self.path} ({len(self._events)} events, pad map {self.pad_map.name})"
        )
        self._pending: list[TimedEvent] = list(self._events)

    def poll(self, clock: StepClock) -> list[dict[str, Any]]:
        """The events due by the clock's step, in file order (events of earlier episodes still
        pending are due at once, so that no release is lost)."""
        due, keep = [], []
        for e in self._pending:
            if e.episode is None:
                ready = e.due(clock.dt) <= clock.session_step
            elif e.episode != clock.episode:
                ready = e.episode < clock.episode
            else:
                ready = e.idle or (not clock.idle and e.due(clock.dt) <= clock.episode_step)
            (due if ready else keep).append(e)
        self._pending = keep
        return [e.event for e in due] + _window_closed()

    @property
    def exhausted(self) -> bool:
        return not self._pending

    def rumble(self, strength: float) -> bool:
        return False

    def close(self) -> None:
        pass


def _window_closed() -> list[dict[str, Any]]:
    """A quit event if a live view's window was closed (its events are read, and dropped, so
    that the window stays responsive); nothing without a window."""
    pygame = sys.modules.get("pygame")
    if pygame is None or not pygame.display.get_init():
        return []
    return [{"type": "quit"}] if any(e.type == pygame.QUIT for e in pygame.event.get()) else []


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def _type_name(types: Any) -> str:
    types = types if isinstance(types, tuple) else (types,)
    return "a number" if float in types else {int: "a whole number", str: "a string"}[types[0]]
