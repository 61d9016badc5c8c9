"""A person as a pilot: the stick sets the lean and the reflex holds it within what the feet can
hold, the squat picks up the body's, an emergency stop zeroes the command, a haptic jump is
refused, and an assisting pilot flies until the person takes over, bumplessly."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import teleop_env  # noqa: F401
from agents.devices.base import StepClock
from agents.devices.controls import CONTROL_NAMES, DeviceMap
from agents.devices.haptics import HapticGuard
from agents.factory import make_pilot, parse_spec
from agents.human import HumanPilot, shape


class ScriptDevice:
    """A pad whose events are given per session step; it records what it is asked to rumble."""

    live = False
    name = "script"
    description = "scripted pad"

    def __init__(self, events: dict[int, list[dict]] | None = None) -> None:
        self.maps = (DeviceMap.load("xbox"), DeviceMap.load("keyboard"))
        self.events = events or {}
        self.rumbles: list[float] = []

    def poll(self, clock: StepClock) -> list[dict]:
        return [] if clock.idle else self.events.pop(clock.session_step, [])

    def rumble(self, strength: float) -> bool:
        self.rumbles.append(strength)
        return True

    def close(self) -> None:
        pass


def axis(n: int, v: float) -> dict:
    return {"type": "axis", "axis": n, "value": v}


def press(button: int) -> list[dict]:
    return [{"type": "button_down", "button": button}, {"type": "button_up", "button": button}]


def fly(pilot: HumanPilot, env: gym.Env, steps: int, seed: int = 0, obs=None):
    if obs is None:
        obs, _ = env.reset(seed=seed)
        pilot.reset(seed)
    info = {}
    for _ in range(steps):
        obs, _, term, trunc, info = env.step(pilot.act(obs))
        pilot.send_feedback({"F_hmi": info["F_hmi"]})
        assert not (term or trunc)
    return obs, info


@pytest.fixture(scope="module")
def env():
    e = gym.make("teleop/Carry-DCM-v0")
    yield e
    e.close()


def test_shape_has_a_deadzone_and_an_expo():
    assert shape(0.08, 0.1, 0.3) == 0.0
    assert shape(1.0, 0.1, 0.3) == pytest.approx(1.0) and shape(-1.0, 0.1, 0.3) == pytest.approx(-1.0)
    assert 0 < shape(0.5, 0.1, 0.3) < (0.5 - 0.1) / 0.9  # finer than linear near the centre


def test_the_stick_sets_the_lean_and_the_reflex_holds_it(env):
    pilot = HumanPilot(env, ScriptDevice({0: [axis(1, -1.0)]}))  # full forward, held
    _, info = fly(pilot, env, 100)  # 2 s
    hi = pilot.lean_envelope[1]
    assert pilot.lean == pytest.approx(hi)  # full stick: the most the feet can hold
    p = env.unwrapped.pilot_params
    assert math.degrees(hi) == pytest.approx(math.degrees((p.p_H_max - 0.015) / info["h_H"]), abs=1.0)
    assert abs(info["theta_H"] - pilot.lean) < math.radians(1.0)
    assert p.p_H_min < info["p_H"] < p.p_H_max  # held, not against the toes
    assert info["x_R_dot"] > 0.2 and not info["lean_at_limit"]


def test_the_lean_is_rate_limited_and_springs_back_to_neutral(env):
    pilot = HumanPilot(env, ScriptDevice({0: [axis(1, -1.0)], 50: [axis(1, 0.0)]}))
    obs, _ = env.reset(seed=0)
    pilot.reset(0)
    leans = []
    for _ in range(100):
        obs, *_ = env.step(pilot.act(obs))
        leans.append(pilot.lean)
    assert max(np.abs(np.diff(leans))) <= pilot.tuning.lean_rate * pilot.dt + 1e-12
    assert abs(leans[-1]) < 1e-9  # back to upright: DCM puts no payload on the pilot


def test_the_squat_picks_up_the_bodys(env):
    # Carry starts squatting (the robot low): the trigger at rest does not stand the body up
    pilot = HumanPilot(env, ScriptDevice({10: [axis(5, 0.9)], 30: [axis(5, 0.3)]}))
    obs, _ = env.reset(seed=0)
    pilot.reset(0)
    h0 = float(obs[env.unwrapped.observation_names.index("h_H")])
    for _ in range(10):
        obs, *_ = env.step(pilot.act(obs))
    assert pilot.h_cmd == pytest.approx(h0) and not pilot.squat_engaged
    for _ in range(10):  # pulled to 95 %: past the body's squat, so it is the person's now
        obs, *_ = env.step(pilot.act(obs))
    assert pilot.squat_engaged
    for _ in range(60):
        obs, *_ = env.step(pilot.act(obs))
    p = env.unwrapped.pilot_params
    target = p.h_H_nom - shape(0.65, 0.05, 0.0) * (p.h_H_nom - p.h_H_min)  # axis 0.3: 65 % pulled
    assert pilot.h_cmd == pytest.approx(target)


def test_an_emergency_stop_zeroes_the_command(env):
    device = ScriptDevice({0: [axis(1, -1.0), axis(4, -1.0)], 25: press(1)})  # B: e-stop
    pilot = HumanPilot(env, device)
    obs, _ = fly(pilot, env, 25)
    grip, lean = pilot.grip, pilot.lean
    a = pilot.act(obs)
    assert pilot.take_request() == "estop" and pilot.stopped
    assert device.rumbles[-1] == 0.0
    phi_1 = pilot.phi_1
    for _ in range(10):
        obs, *_ = env.step(a)
        pilot.send_feedback({"F_hmi": 50.0})
        a = pilot.act(obs)
    assert pilot.phi_1 == phi_1 and pilot.grip == grip  # the arms stop, the hands keep their hold
    assert a[env.unwrapped.action_names.index("trigger_left")] == -1.0
    step = pilot.tuning.lean_rate * pilot.dt  # the stick is ignored: the lean returns to upright
    assert pilot.lean == pytest.approx(max(lean - 11 * step, 0.0), abs=1e-9)
    assert all(r == 0.0 for r in device.rumbles[-10:])


def test_a_haptic_jump_is_refused():
    guard = HapticGuard(F_max=250.0)
    assert guard.command(20.0) == 20.0
    assert guard.command(180.0) == 120.0 and guard.refused_now  # +160 N in a tick: clipped to +100
    assert guard.command(190.0) == 190.0 and not guard.refused_now
    assert guard.command(-100.0) == 90.0 and guard.refused == 2
    assert guard.strength() == pytest.approx(90.0 / 250.0)


def test_the_device_rumbles_with_the_force(env):
    device = ScriptDevice()
    pilot = HumanPilot(env, device)
    env.reset(seed=0)
    pilot.reset(0)
    for F in (0.0, 50.0, 125.0, 250.0, 500.0):
        pilot.send_feedback({"F_hmi": F})
    # 125 -> 250 and 225 -> 500 N jump by more than 100 N in a tick: sent as 225 and 325 N
    assert device.rumbles == pytest.approx([0.0, 0.2, 0.5, 0.9, 1.0])
    assert pilot.guard.refused == 2


class Watched:
    """An assisting pilot (the scripted expert) whose every action is kept."""

    def __init__(self, env: gym.Env) -> None:
        from agents.scripted import ScriptedPilot

        self.pilot, self.actions = ScriptedPilot(env, seed=0), []

    def reset(self, seed=None) -> None:
        self.pilot.reset(seed)
        self.actions = []

    def act(self, obs) -> np.ndarray:
        self.actions.append(self.pilot.act(obs))
        return self.actions[-1]


def test_the_assist_flies_until_the_person_takes_over(env):
    assist = Watched(env)
    device = ScriptDevice({20: [axis(2, 1.0)], 40: [axis(2, -1.0)]})  # LT held from step 20 to 40
    pilot = HumanPilot(env, device, assist=assist, assist_spec="scripted:expert")
    obs, _ = env.reset(seed=0)
    pilot.reset(0)
    names = env.unwrapped.observation_names
    flags, actions = [], []
    for _ in range(60):
        a = pilot.act(obs)
        flags.append(bool(pilot.frame_values()["human.intervention"][0]))
        actions.append(a)
        if len(flags) == 21:  # the first step the person flies: from where the body is
            o = dict(zip(names, obs, strict=True))
            assert (pilot.phi_1, pilot.phi_2, pilot.h_cmd) == pytest.approx(
                (o["phi_1_H"], o["phi_2_H"], o["h_H"]), abs=1e-6
            )
        obs, *_ = env.step(a)
    assert flags == [False] * 20 + [True] * 20 + [False] * 20
    assert len(assist.actions) == 60  # asked every step, so that it keeps up with the body
    flown = [np.array_equal(a, b) for a, b in zip(actions, assist.actions, strict=True)]
    assert flown == [not f for f in flags]


def test_frames_carry_the_device_inputs(env):
    pilot = HumanPilot(env, ScriptDevice({0: [axis(1, -0.5), *press(0)[:1]]}))
    env.reset(seed=0)
    pilot.reset(0)
    obs, _ = env.reset(seed=0)
    pilot.act(obs)
    features, values = pilot.frame_features(), pilot.frame_values()
    assert set(features) == set(values) == {"human.device_input", "human.intervention", "human.haptic"}
    assert features["human.device_input"]["names"] == list(CONTROL_NAMES)
    inputs = dict(zip(CONTROL_NAMES, values["human.device_input"], strict=True))
    assert inputs["lean"] == pytest.approx(0.5) and inputs["grip"] == 1.0
    assert values["human.intervention"].dtype == bool
    assert pilot.action_features == dict.fromkeys(env.unwrapped.action_names, float)
    assert pilot.feedback_features == {"F_hmi": float}


def test_the_factory_makes_human_pilots(env, tmp_path):
    events = tmp_path / "e.jsonl"
    events.write_text('{"step": 0, "type": "axis", "axis": 1, "value": -0.5}\n')
    pilot, info = make_pilot(f"human:events:{events}", env, 0)
    assert isinstance(pilot, HumanPilot) and info["kind"] == "human" and info["map"] == "xbox"
    assert parse_spec("human:keyboard") == ("human", "keyboard")
    with pytest.raises(ValueError, match="device must be"):
        parse_spec("human:joystick")
