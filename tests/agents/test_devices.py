"""Device maps, controls and event streams: what a pad's or a keyboard's raw events mean, and the
events-file format (errors name the file and line)."""

from __future__ import annotations

import json

import pytest

from agents.devices import check_device_spec
from agents.devices.base import StepClock
from agents.devices.controls import (
    CONTROL_NAMES,
    ControlState,
    DeviceMap,
    MapError,
    map_for_pad,
    packaged_maps,
)
from agents.devices.events import EventsDevice, EventsError, read_events, write_events


def test_every_packaged_map_loads_and_labels_its_controls():
    assert set(packaged_maps()) >= {"xbox", "dualsense", "generic", "keyboard"}
    for name in packaged_maps():
        m = DeviceMap.load(name)
        assert m.help_lines(), name
        assert set(m.labels) <= set(CONTROL_NAMES), name
        assert {"lean", "estop", "reset", "quit", "grip"} <= set(m.labels), name


def test_pads_get_their_map_by_name():
    assert map_for_pad("Xbox Wireless Controller").name == "xbox"
    assert map_for_pad("Sony Interactive Entertainment Wireless Controller").name == "dualsense"
    assert map_for_pad("PS5 Controller").name == "dualsense"
    assert map_for_pad("USB Gamepad 0079:0006").name == "generic"


def test_pad_events_become_controls():
    c = ControlState(DeviceMap.load("xbox"))
    c.apply({"type": "axis", "axis": 1, "value": -0.8})  # left stick pushed forward (SDL: up is negative)
    c.apply({"type": "axis", "axis": 5, "value": 0.0})  # right trigger half pulled (rests at -1)
    c.apply({"type": "axis", "axis": 2, "value": 0.6})  # left trigger: the take-over "button"
    assert c.values["lean"] == pytest.approx(0.8) and c.values["squat"] == pytest.approx(0.5)
    assert c.held("takeover")
    c.apply({"type": "button_down", "button": 0})
    c.apply({"type": "button_up", "button": 0})
    c.apply({"type": "button_down", "button": 1})
    assert c.take_presses() == ["takeover", "grip", "estop"] and c.take_presses() == []
    assert c.held("estop") and not c.held("grip")


def test_keys_spring_back_ramp_and_ignore_auto_repeat():
    c = ControlState(DeviceMap.load("keyboard"))
    c.apply({"type": "key_down", "key": "w"})
    c.apply({"type": "key_down", "key": "w"})  # auto-repeat
    assert c.values["lean"] == pytest.approx(0.7)
    c.apply({"type": "key_down", "key": "s"})
    assert c.values["lean"] == pytest.approx(0.0)  # both held: they cancel
    c.apply({"type": "key_up", "key": "w"})
    c.apply({"type": "key_up", "key": "s"})
    assert c.values["lean"] == 0.0
    c.apply({"type": "key_down", "key": "q"})
    for _ in range(25):
        c.advance(0.02)
    c.apply({"type": "key_up", "key": "q"})
    c.advance(0.02)
    assert c.values["squat"] == pytest.approx(0.5)  # ramped at 1/s for 0.5 s, and stays
    c.apply({"type": "key_down", "key": "space"})
    c.apply({"type": "quit"})
    assert c.take_presses() == ["estop", "quit"]


def test_bad_maps_are_refused_by_name(tmp_path):
    with pytest.raises(MapError, match="unknown device map 'nope'"):
        DeviceMap.load("nope")
    bad = tmp_path / "pad.json"
    bad.write_text(json.dumps({"axes": {"lean": {"axis": 1}, "tilt": {"axis": 2}}}))
    with pytest.raises(MapError, match=r"pad.json: axes: 'tilt' is not an axis control"):
        DeviceMap.load(bad)
    with pytest.raises(ValueError, match="device must be"):
        check_device_spec("joystick")
    with pytest.raises(ValueError, match="events:FILE"):
        check_device_spec("events")


def _stream(tmp_path, lines: list) -> str:
    path = tmp_path / "events.jsonl"
    path.write_text("\n".join(x if isinstance(x, str) else json.dumps(x) for x in lines) + "\n")
    return str(path)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("{not json", r"events.jsonl:3: not JSON"),
        ({"step": 1, "type": "wiggle"}, r"events.jsonl:3: 'type' must be one of"),
        ({"type": "axis", "axis": 1, "value": 0.5}, r"events.jsonl:3: give the event's time"),
        ({"step": 1, "type": "axis", "axis": 1, "value": 2.0}, r"events.jsonl:3: axis value must be in"),
        ({"step": 1, "type": "button_down"}, r"events.jsonl:3: a button_down event needs 'button'"),
        ({"t": -1, "type": "quit"}, r"events.jsonl:3: 't' must be"),
        ({"teleop_events": 1}, r"events.jsonl:3: the header must be the first line"),
    ],
)
def test_bad_events_name_their_line(tmp_path, line, message):
    path = _stream(tmp_path, [{"teleop_events": 1, "map": "xbox"}, "# a comment", line])
    with pytest.raises(EventsError, match=message):
        read_events(path)


def test_events_are_due_at_their_step_in_order(tmp_path):
    path = _stream(
        tmp_path,
        [
            {"step": 2, "type": "axis", "axis": 1, "value": -1.0},
            {"t": 0.03, "type": "key_down", "key": "w"},  # 1.5 steps of 20 ms: due at step 2
            {"episode": 1, "step": 1, "type": "button_down", "button": 0},
            {"episode": 1, "step": 0, "idle": True, "type": "axis", "axis": 4, "value": 0.5},
            {"episode": 0, "step": 50, "type": "key_up", "key": "w"},  # episode 0 ends first: due at once
        ],
    )
    device = EventsDevice(path)
    clock = StepClock(dt=0.02, episode=0)
    seen = []
    for step in range(4):
        clock.session_step = clock.episode_step = step
        seen.append([e["type"] for e in device.poll(clock)])
    assert seen == [[], [], ["axis", "key_down"], []]
    clock.episode, clock.episode_step, clock.idle = 1, 0, True
    assert [e["type"] for e in device.poll(clock)] == ["axis", "key_up"]  # the idle one, the late one
    clock.idle = False
    clock.episode_step = 1
    assert [e["type"] for e in device.poll(clock)] == ["button_down"] and device.exhausted


def test_written_events_read_back(tmp_path):
    events = [
        {"episode": 0, "step": 3, "type": "axis", "axis": 1, "value": 0.25},
        {"episode": 0, "step": 4, "idle": True, "type": "quit"},
    ]
    path = tmp_path / "saved.jsonl"
    write_events(path, events, "dualsense")
    header, read = read_events(path)
    assert header == {"teleop_events": 1, "map": "dualsense"}
    assert [(e.episode, e.step, e.idle, e.event) for e in read] == [
        (0, 3, False, {"type": "axis", "axis": 1, "value": 0.25}),
        (0, 4, True, {"type": "quit"}),
    ]


@pytest.fixture
def pygame_dummy(monkeypatch):
    """pygame on SDL's dummy video driver, with a window (the live view's) open."""
    from agents.devices.pygame_io import import_pygame

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    pg = import_pygame()
    pg.display.init()
    pg.display.set_mode((64, 48))
    yield pg
    pg.display.quit()


def test_the_keyboard_reads_presses_and_releases_from_the_window(pygame_dummy):
    from agents.devices.keyboard import KeyboardDevice

    pg = pygame_dummy
    device = KeyboardDevice()
    for kind in (pg.KEYDOWN, pg.KEYUP):
        pg.event.post(pg.event.Event(kind, key=pg.K_w, mod=0, unicode="w", scancode=26))
    pg.event.post(pg.event.Event(pg.JOYBUTTONDOWN, button=0, instance_id=0, joy=0))  # not the keyboard's
    pg.event.post(pg.event.Event(pg.QUIT))
    events = device.poll(StepClock(dt=0.02))
    assert events == [{"type": "key_down", "key": "w"}, {"type": "key_up", "key": "w"}, {"type": "quit"}]


class FakeJoystick:
    """What pygame.joystick.Joystick offers, for a pad that is not there."""

    def __init__(self, index: int) -> None:
        self.rumbles: list[tuple] = []

    def init(self) -> None: ...

    def quit(self) -> None: ...

    def get_name(self) -> str:
        return "Xbox Series X Controller"

    def get_instance_id(self) -> int:
        return 7

    def get_numaxes(self) -> int:
        return 6

    def get_numbuttons(self) -> int:
        return 11

    def rumble(self, low: float, high: float, duration: int) -> bool:
        self.rumbles.append((low, high, duration))
        return True

    def stop_rumble(self) -> None:
        self.rumbles.append((0.0, 0.0, 0))


def test_the_gamepad_translates_its_events_rumbles_and_stops_when_unplugged(pygame_dummy, monkeypatch):
    from agents.devices import open_device

    pg = pygame_dummy
    monkeypatch.setattr(pg.joystick, "get_count", lambda: 1)
    monkeypatch.setattr(pg.joystick, "Joystick", FakeJoystick)
    device = open_device("gamepad")
    assert device.pad_map.name == "xbox" and "Xbox Series X Controller" in device.description
    pg.event.post(pg.event.Event(pg.JOYAXISMOTION, axis=1, value=-0.5, instance_id=7, joy=0))
    pg.event.post(pg.event.Event(pg.JOYAXISMOTION, axis=1, value=0.9, instance_id=3, joy=1))  # another pad
    pg.event.post(pg.event.Event(pg.JOYBUTTONDOWN, button=1, instance_id=7, joy=0))
    pg.event.post(pg.event.Event(pg.JOYDEVICEREMOVED, instance_id=7))
    events = device.poll(StepClock(dt=0.02))
    assert events == [{"type": "axis", "axis": 1, "value": -0.5}, {"type": "button_down", "button": 1},
                      {"type": "estop"}]  # fmt: skip
    assert not device.connected and device.rumble(0.5) is False  # gone: nothing more is sent
    assert device.joystick.rumbles == []


def test_the_gamepad_rumble_follows_the_strength(pygame_dummy, monkeypatch):
    from agents.devices.gamepad import RUMBLE_MS, GamepadDevice

    pg = pygame_dummy
    monkeypatch.setattr(pg.joystick, "get_count", lambda: 1)
    monkeypatch.setattr(pg.joystick, "Joystick", FakeJoystick)
    device = GamepadDevice(pad_map="generic")
    assert device.pad_map.name == "generic"
    assert device.rumble(0.4) and device.rumble(1.7) and device.can_rumble
    device.rumble(0.0)
    assert device.joystick.rumbles == [(0.4, 0.4, RUMBLE_MS), (1.0, 1.0, RUMBLE_MS), (0.0, 0.0, 0)]
