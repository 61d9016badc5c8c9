"""The controls a person flies with, whatever the device: named axes and buttons, and the map that
turns a device's raw events (a pad's axis and button numbers, a keyboard's keys) into them.

A map is data (``agents/devices/maps/*.json``, one per pad model, and one for the keyboard):

- ``axes``: ``{"lean": {"axis": 1, "invert": true}, "squat": {"axis": 5, "from": [-1, 1]}}``: a
  control follows a pad axis (``invert`` flips it; ``from`` = [rest, full] rescales a trigger
  onto 0..1);
- ``buttons``: ``{"grip": {"button": 0}, "takeover": {"axis": 2, "above": 0.0}}``: a control is
  held while a pad button is, or while an axis (a trigger) is above a threshold;
- ``keys``: ``{"w": {"control": "lean", "value": 0.7}, "q": {"control": "squat", "ramp": 1.0},
  "g": {"control": "grip"}}``: a key held adds ``value`` to an axis (released, the axis springs
  back), moves it at ``ramp`` per second and leaves it there, or holds a button;
- ``deadzone``, ``match`` (pad names it is for), ``labels`` (what to print for each control).

Events (:mod:`agents.devices.events`) are dicts: ``{"type": "axis", "axis": 1, "value": -0.5}``,
``button_down``/``button_up`` with ``button``, ``key_down``/``key_up`` with ``key`` (pygame's key
names), and ``quit`` and ``estop`` (from outside the map: the window closed, the pad unplugged).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Control:
    name: str
    kind: str  # "axis" or "button"
    low: float
    high: float
    meaning: str


CONTROLS: tuple[Control, ...] = (
    Control("lean", "axis", -1.0, 1.0, "lean target: forward > 0, over the lean the feet can hold"),
    Control("squat", "axis", 0.0, 1.0, "squat: 0 standing, 1 the deepest squat"),
    Control("arm_raise", "axis", -1.0, 1.0, "shoulder pitch rate: > 0 raises the arms"),
    Control("elbow", "axis", -1.0, 1.0, "elbow rate: > 0 flexes the forearms"),
    Control("grip", "button", 0.0, 1.0, "press: close or open the hands"),
    Control("compensate", "button", 0.0, 1.0, "hold: the payload compensation trigger (trigger_left)"),
    Control("dcm", "button", 0.0, 1.0, "press: switch Velocity <-> DCM in the Hybrid IDs (trigger_right)"),
    Control("takeover", "button", 0.0, 1.0, "hold: take over from the assisting pilot (--assist)"),
    Control("reset", "button", 0.0, 1.0, "press: restart the episode (or start the next one)"),
    Control("estop", "button", 0.0, 1.0, "press: emergency stop, ends the episode with a zero command"),
    Control("quit", "button", 0.0, 1.0, "press: end the session"),
)
CONTROL_NAMES = tuple(c.name for c in CONTROLS)
AXES = tuple(c.name for c in CONTROLS if c.kind == "axis")
BUTTONS = tuple(c.name for c in CONTROLS if c.kind == "button")
REST = {c.name: max(c.low, 0.0) for c in CONTROLS}  # where every control starts: sticks centred


class MapError(ValueError):
    """A device map that cannot be used (the message names the file and the entry)."""


@dataclass(frozen=True)
class DeviceMap:
    """One device's map from raw events to controls (see the module docstring)."""

    name: str
    axes: dict[int, list[tuple[str, bool, tuple[float, float] | None]]]
    button_of: dict[int, str]
    axis_buttons: dict[int, list[tuple[str, float]]]
    keys: dict[str, dict[str, Any]]
    deadzone: float
    match: tuple[str, ...]
    labels: dict[str, str]

    @classmethod
    def load(cls, name_or_path: str | Path) -> DeviceMap:
        """A packaged map by name (``xbox``, ``dualsense``, ``generic``, ``keyboard``) or a JSON file."""
        path = Path(name_or_path)
        if path.suffix == ".json" or path.exists():
            try:
                text = path.read_text()
            except OSError as err:
                raise MapError(f"cannot read device map {path}: {err.strerror}") from None
            where = str(path)
        else:
            packaged = resources.files("agents.devices") / "maps" / f"{name_or_path}.json"
            if not packaged.is_file():
                raise MapError(
                    f"unknown device map {name_or_path!r}; packaged maps: {', '.join(packaged_maps())}"
                )
            text, where = packaged.read_text(), f"{name_or_path}.json"
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise MapError(f"{where}: not JSON (line {err.lineno}: {err.msg})") from None
        return cls.from_dict(data, where)

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "map") -> DeviceMap:
        def fail(msg: str) -> MapError:
            return MapError(f"{where}: {msg}")

        unknown = sorted(
            set(data) - {"name", "description", "match", "axes", "buttons", "keys", "deadzone", "labels"}
        )
        if unknown:
            raise fail(f"unknown keys {unknown}")
        axes: dict[int, list] = {}
        for control, spec in data.get("axes", {}).items():
            if control not in AXES:
                raise fail(f"axes: {control!r} is not an axis control; they are {list(AXES)}")
            if not isinstance(spec.get("axis"), int):
                raise fail(f"axes.{control}: needs a whole-number 'axis'")
            span = spec.get("from")
            if span is not None and not (len(span) == 2 and span[0] != span[1]):
                raise fail(f"axes.{control}: 'from' must be [rest, full], two different numbers")
            axes.setdefault(spec["axis"], []).append(
                (control, bool(spec.get("invert", False)), None if span is None else tuple(span))
            )
        button_of: dict[int, str] = {}
        axis_buttons: dict[int, list] = {}
        for control, spec in data.get("buttons", {}).items():
            if control not in BUTTONS:
                raise fail(f"buttons: {control!r} is not a button control; they are {list(BUTTONS)}")
            if isinstance(spec.get("button"), int):
                button_of[spec["button"]] = control
            elif isinstance(spec.get("axis"), int):
                axis_buttons.setdefault(spec["axis"], []).append((control, float(spec.get("above", 0.5))))
            else:
                raise fail(f"buttons.{control}: needs a whole-number 'button', or an 'axis' and 'above'")
        keys: dict[str, dict] = {}
        for key, spec in data.get("keys", {}).items():
            control = spec.get("control")
            if control not in CONTROL_NAMES:
                raise fail(f"keys.{key}: 'control' must be one of {list(CONTROL_NAMES)}, got {control!r}")
            if control in AXES and not (("value" in spec) ^ ("ramp" in spec)):
                raise fail(f"keys.{key}: an axis key needs one of 'value' or 'ramp'")
            keys[key.lower()] = dict(spec)
        deadzone = float(data.get("deadzone", 0.1))
        if not 0.0 <= deadzone < 0.5:
            raise fail(f"deadzone must be in [0, 0.5), got {deadzone}")
        labels = {k: str(v) for k, v in data.get("labels", {}).items()}
        return cls(
            str(data.get("name", where)),
            axes,
            button_of,
            axis_buttons,
            keys,
            deadzone,
            tuple(m.lower() for m in data.get("match", ())),
            labels,
        )

    def help_lines(self) -> list[str]:
        """One line per control: the input it is on and what it does."""
        return [
            f"  {self.labels.get(c.name, '-'):<24} {c.name:<11} {c.meaning}"
            for c in CONTROLS
            if c.name in self.labels
        ]


def packaged_maps() -> list[str]:
    return sorted(
        p.name.removesuffix(".json")
        for p in (resources.files("agents.devices") / "maps").iterdir()
        if p.name.endswith(".json")
    )


def map_for_pad(pad_name: str) -> DeviceMap:
    """The packaged map whose ``match`` names the pad (case-insensitive substring), else ``generic``."""
    name = pad_name.lower()
    for candidate in packaged_maps():
        m = DeviceMap.load(candidate)
        if any(s in name for s in m.match):
            return m
    return DeviceMap.load("generic")


class ControlState:
    """The controls now, from the events a device's maps translate; button presses are kept as
    edges until taken. ``maps``: the pad map and/or the keyboard map, each used for its events."""

    def __init__(self, *maps: DeviceMap) -> None:
        self.maps = maps
        self.values: dict[str, float] = dict(REST)
        self._keys_held: set[str] = set()
        self._pressed: list[str] = []
        self._axis_held: dict[tuple[int, str], bool] = {}

    def apply(self, event: dict[str, Any]) -> None:
        kind = event["type"]
        if kind in ("quit", "estop"):  # the window closed, the pad unplugged: no button of the map
            self._press(kind)
            self._release(kind)
        for m in self.maps:
            if kind == "axis":
                self._axis(m, event["axis"], float(event["value"]))
            elif kind in ("button_down", "button_up") and event["button"] in m.button_of:
                control = m.button_of[event["button"]]
                self._press(control) if kind == "button_down" else self._release(control)
            elif kind in ("key_down", "key_up") and event["key"].lower() in m.keys:
                self._key(m, event["key"].lower(), kind == "key_down")

    def advance(self, dt: float) -> None:
        """Move the axes that held keys ramp (s)."""
        for m in self.maps:
            for key in self._keys_held:
                spec = m.keys.get(key)
                if spec is not None and "ramp" in spec:
                    c = _control(spec["control"])
                    v = self.values[c.name] + float(spec["ramp"]) * dt
                    self.values[c.name] = min(max(v, c.low), c.high)

    def take_presses(self) -> list[str]:
        """The buttons pressed since the last call, in order."""
        out, self._pressed = self._pressed, []
        return out

    def held(self, button: str) -> bool:
        return self.values[button] > 0.5

    def vector(self) -> list[float]:
        """Every control's value, in the order of ``CONTROL_NAMES``."""
        return [float(self.values[n]) for n in CONTROL_NAMES]

    def _press(self, control: str) -> None:
        if self.values[control] < 0.5:
            self._pressed.append(control)
        self.values[control] = 1.0

    def _release(self, control: str) -> None:
        self.values[control] = 0.0

    def _axis(self, m: DeviceMap, axis: int, raw: float) -> None:
        raw = min(max(raw, -1.0), 1.0)
        for control, invert, span in m.axes.get(axis, ()):
            c = _control(control)
            v = -raw if invert else raw
            if span is not None:
                v = (v - span[0]) / (span[1] - span[0])
            self.values[control] = min(max(v, c.low), c.high)
        for control, above in m.axis_buttons.get(axis, ()):
            self._press(control) if raw > above else self._release(control)

    def _key(self, m: DeviceMap, key: str, down: bool) -> None:
        if down == (key in self._keys_held):
            return  # a key's auto-repeat, or a release never pressed
        self._keys_held.add(key) if down else self._keys_held.discard(key)
        spec = m.keys[key]
        c = _control(spec["control"])
        if c.kind == "button":
            self._press(c.name) if down else self._release(c.name)
        elif "value" in spec:  # spring: the held keys' values add up
            total = sum(
                float(m.keys[k]["value"])
                for k in self._keys_held
                if m.keys[k]["control"] == c.name and "value" in m.keys[k]
            )
            self.values[c.name] = min(max(total, c.low), c.high)


def _control(name: str) -> Control:
    return CONTROLS[CONTROL_NAMES.index(name)]
