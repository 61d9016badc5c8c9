"""Input devices a person flies with: a gamepad, the keyboard, or a recorded stream of their
events (for tests and exact re-runs). Each gives device events, which a map turns into the named
controls of :mod:`agents.devices.controls`; :class:`agents.human.HumanPilot` turns those into the
HMI command.

    open_device("gamepad")           the first pad pygame sees, its map chosen by its name
    open_device("gamepad:dualsense") with a named map (or a JSON file)
    open_device("keyboard")          keys in this program's window
    open_device("events:FILE")       a JSON-lines stream of events (agents/devices/events.py)
"""

from __future__ import annotations

from agents.devices.base import Device, DeviceError, StepClock

DEVICE_KINDS = ("gamepad", "keyboard", "events")

__all__ = ["DEVICE_KINDS", "Device", "DeviceError", "StepClock", "check_device_spec", "open_device"]


def check_device_spec(spec: str) -> tuple[str, str]:
    """(kind, argument) of a device spec; ValueError naming it if it is not one."""
    kind, _, arg = spec.partition(":")
    if kind not in DEVICE_KINDS:
        raise ValueError(f"device must be gamepad[:MAP], keyboard or events:FILE, got {spec!r}")
    if kind == "events" and not arg:
        raise ValueError("an events device needs its file: events:FILE")
    if kind == "keyboard" and arg:
        raise ValueError(f"the keyboard takes no argument, got {spec!r}")
    return kind, arg


def open_device(spec: str) -> Device:
    """The device a spec names; DeviceError (one line) if it is not there, ValueError if the
    spec, its map or its events file is bad."""
    kind, arg = check_device_spec(spec)
    if kind == "gamepad":
        from agents.devices.gamepad import GamepadDevice

        return GamepadDevice(pad_map=arg or None)
    if kind == "keyboard":
        from agents.devices.keyboard import KeyboardDevice

        return KeyboardDevice()
    from agents.devices.events import EventsDevice

    return EventsDevice(arg)
