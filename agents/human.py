"""A person as the pilot: a device's controls -> the normalised HMI command, and the haptic force
back to the device.

The person does not balance the simulated body's centre of pressure by hand, any more than they
balance their own: they choose a lean, and the postural reflex of the learned pilots
(:func:`agents.pilot_actions.cop_reflex`) sets the centre of pressure that holds it. The map:

- ``lean`` (a stick) -> the lean target theta_tgt, rad. Centred, the neutral lean: upright, or in
  a mapping that leaves the payload to the pilot (Manual) leant against the felt push,
  -F / (m_H g), as people lean against a push; full forward or back, the most the feet can hold
  against the felt force (the static balance of docs/model.md §3.1 with the centre of pressure
  ``feet_margin`` inside heels and toes). The person cannot lean where their feet cannot hold
  them, so a stick cannot throw the body onto the lean stop. Deadzone, expo, then at most
  ``lean_rate``.
- ``squat`` (a trigger, 0..1) -> h_H from standing (h_H_nom) to the deepest squat (h_H_min), at
  most ``squat_rate``. It picks up the squat the body has: the trigger takes over only once its
  position meets the body's squat (a pilot starts an episode, or takes over, in whatever squat
  the robot is, not at the trigger's rest; a body on tiptoe, above any squat, is taken at rest).
- ``arm_raise``, ``elbow`` (the other stick) -> the rates of the shoulder (phi_1 falls as the arms
  rise) and the elbow (phi_2 falls as it flexes), at most ``arm_rate``: released, the arms stay.
- buttons: ``grip`` toggles the hands, ``compensate`` held is trigger_left, ``dcm`` toggles
  trigger_right (Hybrid), ``takeover`` held gives the person control from an assisting pilot,
  ``reset``, ``estop`` and ``quit`` are requests to the session (:meth:`HumanPilot.take_request`).

An emergency stop zeroes the command: the lean goes to neutral, the sticks are ignored, the rumble
stops, until the next reset (the session also ends the episode). The hands keep their grip: opening
them would drop what they hold.

With ``assist`` (any pilot), that pilot flies unless the person holds ``takeover``; both are asked
every step, and the person's command follows the body while the assist flies, so that taking over
and handing back are bumpless. Each frame records whether the person was in control.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from agents.devices.base import Device, StepClock
from agents.devices.controls import CONTROL_NAMES, ControlState
from agents.devices.haptics import HapticGuard
from agents.pilot_actions import cop_reflex, felt_force
from teleop_env.params import G

REQUESTS = ("quit", "estop", "reset")  # in order of precedence
RUMBLE_REFRESH = 5  # pilot steps: a rumble command is renewed at least this often (it lasts 250 ms)
HAPTIC_NAMES = ("F_cmd", "rumble", "refused")
SQUAT_PICKUP = 0.02  # m: the squat trigger takes over once it asks for the body's squat within this


@dataclass(frozen=True)
class Tuning:
    """How the controls become the command (units as named)."""

    expo: float = 0.3  # 0 linear .. 1 cubic: finer control near the stick's centre
    lean_rate: float = math.radians(20.0)  # rad/s, at most, of the lean target
    feet_margin: float = 0.015  # m the centre of pressure keeps from heels and toes
    arm_rate: float = 1.0  # rad/s of a shoulder or elbow at full stick
    squat_rate: float = 0.5  # m/s, at most, of the squat target
    force_tau: float = 0.3  # s, the low-pass through which the reflex feels the force (PilotActions')

    def __post_init__(self) -> None:
        if not 0.0 <= self.expo <= 1.0:
            raise ValueError(f"expo must be in [0, 1], got {self.expo}")
        for name in ("lean_rate", "arm_rate", "squat_rate", "force_tau"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")


def shape(v: float, deadzone: float, expo: float) -> float:
    """A stick value in [-1, 1] with its deadzone removed (the rest rescaled onto [0, 1]) and the
    expo curve (1 - e) x + e x^3 applied."""
    a = abs(v)
    if a <= deadzone:
        return 0.0
    a = min(1.0, (a - deadzone) / (1.0 - deadzone))
    return math.copysign((1.0 - expo) * a + expo * a**3, v)


class HumanPilot:
    """A person at ``device`` as a pilot of ``env`` (see the module docstring): ``reset(seed)``,
    ``act(observation) -> action``, ``send_feedback({"F_hmi": N})``, and LeRobot's teleoperator
    declarations ``action_features``, ``feedback_features``. ``frame_features()`` /
    ``frame_values()`` add the device's inputs and the intervention flag to recorded frames."""

    kind = "human"

    def __init__(
        self,
        env: gym.Env,
        device: Device,
        *,
        spec: str | None = None,
        assist: Any = None,
        assist_spec: str | None = None,
        tuning: Tuning | None = None,
        log_events: bool = False,
    ) -> None:
        u = env.unwrapped
        self.device, self.spec = device, spec or f"human:{device.name}"
        self.assist, self.assist_spec = assist, assist_spec
        self.tuning = tuning or Tuning()
        self.pilot_params, self.action_names = u.pilot_params, list(u.action_names)
        fields = u.action_fields
        self._low = np.array([f.low for f in fields])
        self._span = np.array([f.high - f.low for f in fields])
        self._range = {f.name: (f.low, f.high) for f in fields}
        self._obs = {n: i for i, n in enumerate(u.observation_names)}
        self.lean_into_push = not u.mapping.payload_in_setpoint  # Manual: the push is the payload's
        self.dt = u.dt
        self.deadzone = device.maps[0].deadzone
        self.controls = ControlState(*device.maps)
        self.guard = HapticGuard(u.hmi_params.F_max)
        self.clock = StepClock(u.dt)
        self.events: list[dict[str, Any]] | None = [] if log_events else None
        self._requests: set[str] = set()
        self.reset()

    # --- LeRobot's teleoperator declarations -------------------------------------------------
    @property
    def action_features(self) -> dict[str, type]:
        return dict.fromkeys(self.action_names, float)

    @property
    def feedback_features(self) -> dict[str, type]:
        return {"F_hmi": float}

    # --- the pilot interface ------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        if self.clock.episode < 0 or self.clock.episode_step > 0:  # a reset before any step: the same
            self.clock.episode += 1  # episode (the pilot is reset when it is made, and may be again)
        self.clock.episode_step = 0
        self._poll(idle=True)  # the pause before the episode: the sticks where they are now
        self.controls.take_presses()  # presses made before the episode are not commands in it
        self._requests.clear()
        self.guard.reset()
        self.stopped = False
        self.in_control = self.assist is None
        self._synced = False  # the command is taken from the body at the first step
        self.F_slow: float | None = None
        self.lean_envelope = (0.0, 0.0)
        self._rumble_at, self._rumble_sent = -RUMBLE_REFRESH, -1.0
        if self.assist is not None:
            self.assist.reset(seed)

    def act(self, observation: np.ndarray) -> np.ndarray:
        o = {n: float(observation[i]) for n, i in self._obs.items()}
        self._poll(idle=False)
        self.controls.advance(self.dt)
        presses = self.controls.take_presses()
        for press in presses:
            if press in REQUESTS:
                self._requests.add(press)
            if press == "estop" and not self.stopped:
                self.stopped = True
                self.device.rumble(0.0)
        self.F_slow = felt_force(self.F_slow, o["F_hmi"], self.dt, self.tuning.force_tau)
        person = self.assist is None or self.controls.held("takeover") or self.stopped
        if not self._synced or not person or not self.in_control:
            self._follow_body(o)  # bumpless: the command starts from where the body is now
        for press in presses if person and not self.stopped else ():
            if press == "grip":
                self.grip = 0.0 if self.grip > 0.5 else 1.0
            elif press == "dcm":
                self.dcm = not self.dcm
        human = self._command(o)
        assisted = self.assist.act(observation) if self.assist is not None else None
        self.in_control = person
        self.clock.session_step += 1
        self.clock.episode_step += 1
        return human if person else np.asarray(assisted, dtype=np.float32)

    def send_feedback(self, feedback: dict[str, float]) -> None:
        """The haptic force on the person (``F_hmi``, N): checked against jumps, then rumbled;
        nothing after an emergency stop."""
        if self.stopped:
            self.guard.F_cmd = 0.0  # a stop is not a jump to refuse
            self.device.rumble(0.0)
            return
        self.guard.command(float(feedback["F_hmi"]))
        strength = self.guard.strength()
        step = self.clock.session_step
        if abs(strength - self._rumble_sent) > 0.02 or step - self._rumble_at >= RUMBLE_REFRESH:
            self.device.rumble(strength)
            self._rumble_at, self._rumble_sent = step, strength

    @property
    def episode_over(self) -> bool:
        """After an emergency stop: a rollout ends the episode there."""
        return self.stopped

    def take_request(self) -> str | None:
        """The strongest of the session requests made since the last call (quit > estop > reset)."""
        for r in REQUESTS:
            if r in self._requests:
                self._requests.clear()
                return r
        return None

    def poll_idle(self) -> list[str]:
        """Between episodes: read the device, and return the buttons pressed."""
        self.clock.episode += 1  # the pause belongs to the next episode
        try:
            self._poll(idle=True)
        finally:
            self.clock.episode -= 1
        return self.controls.take_presses()

    def close(self) -> None:
        self.device.rumble(0.0)
        self.device.close()

    # --- recording ----------------------------------------------------------------------------
    def frame_features(self) -> dict[str, dict[str, Any]]:
        """Dataset features this pilot adds to each frame (LeRobot feature declarations)."""
        return {
            "human.device_input": {
                "dtype": "float32",
                "shape": (len(CONTROL_NAMES),),
                "names": list(CONTROL_NAMES),
            },
            "human.intervention": {"dtype": "bool", "shape": (1,), "names": None},
            "human.haptic": {"dtype": "float32", "shape": (len(HAPTIC_NAMES),), "names": list(HAPTIC_NAMES)},
        }

    def frame_values(self) -> dict[str, np.ndarray]:
        """This step's values of :meth:`frame_features`: the controls as the device gave them
        (before deadzone and limits), whether the person flew, and the haptic command they
        felt when they chose the action (F_cmd N, rumble 0..1, refused 0/1)."""
        g = self.guard
        return {
            "human.device_input": np.array(self.controls.vector(), dtype=np.float32),
            "human.intervention": np.array([self.in_control]),
            "human.haptic": np.array([g.F_cmd or 0.0, g.strength(), float(g.refused_now)], dtype=np.float32),
        }

    def describe(self) -> dict[str, Any]:
        """The pilot for a dataset's or an evaluation's metadata."""
        return {
            "kind": "human",
            "spec": self.spec,
            "device": self.device.name,
            "description": self.device.description,
            "map": self.device.maps[0].name,
            "assist": self.assist_spec,
            "tuning": asdict(self.tuning),
        }

    def help_lines(self) -> list[str]:
        lines = [f"{self.spec}: {self.device.description}"]
        for m in self.device.maps:
            lines += m.help_lines()
        return lines

    # --- the command --------------------------------------------------------------------------
    def _poll(self, idle: bool) -> None:
        self.clock.idle = idle
        for event in self.device.poll(self.clock):
            self.controls.apply(event)
            if self.events is not None:
                when = {"episode": self.clock.episode, "step": self.clock.episode_step}
                self.events.append({**when, **({"idle": True} if idle else {}), **event})

    def _follow_body(self, o: dict[str, float]) -> None:
        self.lean, self.h_cmd = o["theta_H"], o["h_H"]
        self.phi_1, self.phi_2 = o["phi_1_H"], o["phi_2_H"]
        if not self.stopped:
            self.grip = 1.0 if o["grip_H"] > 0.5 else 0.0
        self.dcm = o["dcm_weight"] > 0.5
        self.squat_side: float | None = None  # which side of the body's squat the trigger is on
        self.squat_engaged = False
        self._synced = True

    def _command(self, o: dict[str, float]) -> np.ndarray:
        t, p, c, dt = self.tuning, self.pilot_params, self.controls.values, self.dt
        live = not self.stopped
        x = shape(c["lean"], self.deadzone, t.expo) if live else 0.0
        lo, neutral, hi = self._lean_range(o["h_H"])
        target = neutral + x * ((hi - neutral) if x >= 0 else (neutral - lo))
        self.lean += float(np.clip(target - self.lean, -t.lean_rate * dt, t.lean_rate * dt))
        self.lean = float(np.clip(self.lean, lo, hi))
        if live:
            squat = shape(c["squat"], self.deadzone / 2, 0.0)
            h_target = p.h_H_nom - squat * (p.h_H_nom - p.h_H_min)
            if not self.squat_engaged:  # pick up: engaged once the trigger meets the body's squat
                side = math.copysign(1.0, h_target - self.h_cmd)
                met = abs(h_target - self.h_cmd) < SQUAT_PICKUP or (squat == 0.0 and self.h_cmd > p.h_H_nom)
                self.squat_engaged = met or (self.squat_side is not None and side != self.squat_side)
                self.squat_side = side
            if self.squat_engaged:
                rate = min(t.squat_rate, p.squat_rate) * dt
                self.h_cmd += float(np.clip(h_target - self.h_cmd, -rate, rate))
            self.phi_1 -= shape(c["arm_raise"], self.deadzone, t.expo) * t.arm_rate * dt
            self.phi_2 -= shape(c["elbow"], self.deadzone, t.expo) * t.arm_rate * dt
            self.phi_1, self.phi_2 = (
                float(np.clip(v, *self._range[k])) for v, k in ((self.phi_1, "phi_1"), (self.phi_2, "phi_2"))
            )
        p_H = cop_reflex(o["theta_H"], o["theta_H_dot"], o["h_H"], self.F_slow, self.lean, p.m_H)
        phys = {
            "p_H": p_H,
            "h_H": self.h_cmd,
            "phi_1": self.phi_1,
            "phi_2": self.phi_2,
            "grip": self.grip,
            "trigger_right": 1.0 if self.dcm and live else 0.0,
            "trigger_left": 1.0 if live and self.controls.held("compensate") else 0.0,
        }
        a = np.array([phys[n] for n in self.action_names])
        return np.clip(2.0 * (a - self._low) / self._span - 1.0, -1.0, 1.0).astype(np.float32)

    def _lean_range(self, h_H: float) -> tuple[float, float, float]:
        """(most backward, neutral, most forward) lean target, rad: the leans whose static balance
        against the felt force keeps the centre of pressure ``feet_margin`` inside the feet."""
        p, m = self.pilot_params, self.tuning.feet_margin
        push = self.F_slow / (p.m_H * G)
        lo = (p.p_H_min + m) / h_H - push
        hi = (p.p_H_max - m) / h_H - push
        stop = 0.95 * p.lean_limit
        lo, hi = max(lo, -stop), min(hi, stop)
        if lo > hi:  # a push beyond what the feet can resist: lean as far against it as allowed
            lo = hi = -stop if push > 0 else stop
        neutral = float(np.clip(-push if self.lean_into_push else 0.0, lo, hi))
        self.lean_envelope = (lo, hi)
        return lo, neutral, hi
