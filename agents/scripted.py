"""A scripted pilot: a model of a human operator in the HMI, not an oracle controller.

It sees only the observation, and with a reaction delay: it acts on the task (the robot, the
object, the target, the force) as it perceived it ``delay`` seconds ago (150 ms), and holds its own
body up with a postural reflex that acts on its lean as sensed ``postural_delay`` ago (80 ms, the
latency of medium-latency postural responses; with 150 ms a squatting pilot, omega_H ~ 4.4 rad/s,
cannot be stabilised by any reflex gains). It adds motor noise to what it does and follows the
phases of the task with feedback on what it perceives. Its balance is a centre-of-pressure reflex,

    p_H = h_H [theta_H + F_slow / (m_H g) + k_p (theta_H - theta_tgt) + k_d theta_H_dot / omega_H],

which responds to the slow part of the haptic force only (a 1 s low-pass: a reflex on the raw,
stiff DCM force oscillates, docs/model.md §6). The lean target theta_tgt is where the mapping differs:

- Velocity: lean to command a speed, theta_tgt = v_des / k_v;
- DCM: lean to pitch the robot and let it roll, closing a loop on its speed and position by leaning
  back to slow down, theta_tgt = k_x dx - k_vel x_R_dot (docs/model.md §6);
- Manual: the same, and additionally lean back against the payload's push, -F_slow / (m_H g).

A Manual pilot lifting a box (BoxLift) also changes how it holds it: it grips the box close to
the robot's body and keeps the robot tall at both stands, which halves the payload's moment and
keeps the push on it below ~140 N, within what it can lean against; and it sets the box down in
two steps, lowering it until the surface takes some weight (the push falls), then unloading it
onto the surface as it comes upright, letting go only once the push has gone.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from agents.pilot_actions import cop_reflex, felt_force
from teleop_env.params import G


@dataclass(frozen=True)
class PilotProfile:
    """How skilled the pilot is."""

    delay: float = 0.15  # s, reaction delay on the task: robot, object, target, haptic force
    postural_delay: float = 0.08  # s, delay of the reflex that balances the pilot's own body
    noise: float = 0.01  # std of the motor noise, in normalised action units
    gain: float = 1.0  # scales the task gains (softer for a novice)
    force_tau: float = 0.3  # s, the low-pass through which the pilot feels the haptic force


BODY_FIELDS = ("theta_H", "theta_H_dot", "h_H", "p_H", "lean_at_limit")
"""What the pilot senses of their own body, through the postural channel."""

HYBRID_DCM_BEYOND = 0.15  # m: a Hybrid pilot switches to DCM to travel further than this
LEAN_TRIM_RATE = 0.015  # rad / (m s): how fast a pilot adds lean while short of the goal
LEAN_TRIM_MAX = 0.008  # rad: at most this much (the heels allow a DCM pilot little lean back to brake)
LEAN_TRIM_SPEED = 0.05  # m/s: only while the robot is about still,
LEAN_TRIM_NEAR = 0.3  # m: and near the goal (no wind-up on the way)
PLACE_PATIENCE = 1.0  # s a pilot lowers an object that has not come down before judging it resting
RETREAT = 0.3  # m the pilot backs a lifted object away from its stand
# m: a pilot grips a box from its stand this far above its CoM, so that it hangs level against the
# pads' torsional friction: it then comes to its place within 8 deg of level (gripped 4 cm above,
# it kept much of the robot's lean, up to 16 deg, and landed on an edge)
GRASP_ABOVE = 0.07
ALIGN = 0.005  # m: how closely a pilot centres the hands on an object before closing them
ARM_DEADBAND = 0.008  # m: a pilot leaves a hand alone that is this close to where it should be
ARM_LEVER = 0.3  # m
ARM_GAIN = 2.0  # 1/s, the pilot's hand-height loop: below 1 / (2 x its ~0.25 s of delay and lag)
POSES = {"low": (2.4, 1.85), "high": (1.9, 1.45), "bar": (2.5, 1.9)}
"""Angles to the body (upper arm a1, forearm a2) the pilot starts from to reach an object on the low
surface, on the high surface, and the barbell on its stand."""
# A Manual pilot's lift (see :meth:`ScriptedPilot.manual_lift`):
LEAN_SHIFT_RATE = 0.05  # rad/s, at most, at which it leans back to take a weight
SHIFT_SPEED_GAIN = 0.2  # rad/(m/s): meanwhile, how much more it leans back against the robot's creep
LOAD_GAIN = 3.0  # (rad/s)/rad: forearm rate per radian of its lean that the push does not yet balance
LOAD_SPEED_GAIN = 0.1  # rad/(m/s): a robot creeping forward says the same: it carries too much
FOREARM_RATE = 0.1  # rad/s, at most (~3 cm/s of the hands)
LIFT_RISE = 0.005  # m: once the object has risen this much it is all carried, and the forearms
LIFT_PUSH = 0.03  # rad: raise it as if the lean led the push by this much
LIFT_FORCE_SHARE = 1 / 3  # of its force low-pass: lifting, the pilot follows the push closely
MANUAL_HAND_RATE = 0.3  # rad/s: and moves the arms of the loaded robot gently (others: 0.6)
CLOSE_POSE = (2.6, -1.7)  # rad: a held object drawn in, about 0.29 m in front of the body
# A Manual pilot's box lift (BoxLift-Manual; see :meth:`ScriptedPilot.hands_to_close`). In brackets,
# the expert's successes on seeds 0-29 with the other value (27/30 with these):
CLOSE_GRIP_X = 0.295  # m ahead of the shoulder, the hands ~0.23 m ahead of the axle (not ~0.45 m)
CLOSE_GRIP_Z = {"low": -0.257, "high": 0.043}  # m above the shoulder the hands start for each stand
CLOSE_JOINT_RATE = 0.6  # rad/s, at most, at which either arm joint follows the hand target
CLOSE_LOAD_GAIN = 20.0  # (rad/s)/rad: LOAD_GAIN of this lift, whose hands only ever rise (3: 21/30)
CLOSE_RETREAT = 0.2  # m: RETREAT of this lift (0.3: 21/30)
CLOSE_CLEARANCE_UP = 0.08  # m the box is carried over the high stand (0.04: 10/30)
CLOSE_SPEED_GAIN = 0.15  # rad/(m/s): the lean's loop on the robot's speed (0.2, as in Carry: 16/30)
CLOSE_PLACE_GAIN = 0.1  # rad/m: its loop on position while lowering (0.04: 23/30, set 3-5 cm short)
CLOSE_TRIM_MAX = 0.05  # rad: LEAN_TRIM_MAX, at any distance (0.008 near the goal: 0/30, time-outs)
CLOSE_PLACE_RATE = 0.03  # rad/s: hand rate while lowering, ~9 mm/s (0.07: 10/30)
PLACE_FELT = 0.92  # the surface takes weight once the push drops to this share of its value
UNLOAD_FORCE = 20.0  # N of push below which the pilot judges the box resting, and lets go
UNLOAD_PRESS = 5.0  # N: below this the hands rise again, not to press the box into the surface
UNLOAD_HAND_RATE = 0.003  # m/s the hands lower the box onto the surface while it pushes (0: 0/30)
UNLOAD_LEAN_RATE = 0.03  # rad/s at which the pilot comes upright as the surface takes the weight
UNLOAD_LEAN_MARGIN = 0.02  # rad the lean, coming upright, may lead the push by
UNLOAD_UPRIGHT = 0.03  # rad: the pilot lets go only when leaning back less than this
UNLOAD_POS_GAIN = 0.1  # rad/m: meanwhile, the loop that keeps the robot over the target

PROFILES = {
    "expert": PilotProfile(),
    # The expert with three times the motor noise: demonstrations that show it recovering from
    # the states a cloned pilot drifts into (DART, Laskey et al. 2017); the BC zoo pilot's teacher.
    "noisy": PilotProfile(noise=0.03),
    "novice": PilotProfile(delay=0.25, postural_delay=0.12, noise=0.03, gain=0.6, force_tau=0.6),
}


class ScriptedPilot:
    """``reset(seed)``, ``act(observation) -> action`` for any ``teleop/*`` environment."""

    kind = "scripted"

    def __init__(
        self, env, profile: str = "expert", seed: int | None = None, draw_in: bool | None = None
    ) -> None:
        if profile not in PROFILES:
            raise ValueError(f"profile must be one of {sorted(PROFILES)}, got {profile!r}")
        u = env.unwrapped
        self.profile_name, self.profile = profile, PROFILES[profile]
        self.task, self.mapping = u.task_name, u.mapping_name
        # Draw a carried object in towards the body: by default only in Manual, where it pays.
        self.draw_in = self.mapping == "Manual" if draw_in is None else bool(draw_in)
        self.close_grip = self.mapping == "Manual" and self.task == "BoxLift"
        self.dt = u.dt
        self.m_H = u.pilot_params.m_H
        self.p_H_min = u.pilot_params.p_H_min
        self.L_1, self.L_2 = u.robot_params.L_1, u.robot_params.L_2
        # Grip a box above its CoM so it hangs level; a barbell (round plates) at its axis.
        self.grip_above = 0.0 if u.task.object_name == "barbell" else GRASP_ABOVE
        self.h_R_range = (u.robot_params.h_R_min, u.robot_params.h_R_max)
        self.k_v = u.mapping_params.k_v
        self.obs_index = {n: i for i, n in enumerate(u.observation_names)}
        fields = u.action_fields
        self.a_low = np.array([f.low for f in fields])
        self.a_span = np.array([f.high - f.low for f in fields])
        self.height_ratio = u.mapping_params.beta_z * u.robot_params.h_R_nom / u.pilot_params.h_H_nom
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        n = max(0, round(self.profile.delay / self.dt))
        self.n_body = min(n, max(0, round(self.profile.postural_delay / self.dt)))
        self.seen: deque[np.ndarray] = deque(maxlen=n + 1)
        self.F_slow = None
        self.use_dcm = False  # Hybrid: whether the pilot holds the right trigger (DCM)
        self.dz_seen: deque[float] = deque(maxlen=max(2, round(0.3 / self.dt)))
        self.dz_start = 0.0  # m, the object's height to its target when the pilot began to lower it
        self.phase = "start"
        self.t = 0.0
        self.trim = 0.0  # rad, the integral part of a DCM or Manual pilot's lean
        self.force_tau = self.profile.force_tau  # s, the low-pass through which it feels the force
        self.arms_from: float | None = None  # rad: the lean since which the arms turn against it
        self.lean_goal: float | None = None  # rad: where a deliberate shift of the lean has come to
        self.unload_lean: float | None = None  # rad: the lean a Manual pilot unloads a box at

    # --- perception ---------------------------------------------------------------------------
    def _perceive(self, obs: np.ndarray) -> dict[str, float]:
        self.seen.append(np.asarray(obs, dtype=np.float64))
        o = self.seen[0]  # the task as it was `delay` ago
        body = self.seen[max(0, len(self.seen) - 1 - self.n_body)]  # own body, postural delay
        seen = {name: float(o[i]) for name, i in self.obs_index.items()}
        for name in BODY_FIELDS:
            seen[name] = float(body[self.obs_index[name]])
        return seen

    # --- action -------------------------------------------------------------------------------
    def act(self, obs: np.ndarray) -> np.ndarray:
        a = self._command(obs)
        a += self.rng.normal(0.0, self.profile.noise, size=a.shape)
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def label(self, obs: np.ndarray) -> np.ndarray:
        """The action this pilot would take now in a body it does not drive (a DAgger teacher): no
        motor noise, and its hand-height loop goes on from the arm angles the body has, not from
        the ones it would have commanded."""
        if self.phase != "start":
            phi_1 = float(obs[self.obs_index["phi_1_H"]])
            if self.arms_from is not None:  # the body's shoulder holds the turn against the lean
                phi_1 -= self.arms_from - float(obs[self.obs_index["theta_H"]])
            self.a1, self.a2 = phi_1, phi_1 + float(obs[self.obs_index["phi_2_H"]])
            if self.close_grip:  # the hands' height as the body holds them; their reach as aimed
                self.z_t = self.hand_position(self.a1, self.a2)[1]
        return np.clip(self._command(obs), -1.0, 1.0).astype(np.float32)

    def _command(self, obs: np.ndarray) -> np.ndarray:
        """The normalised HMI command the plan and the reflex give, before motor noise."""
        o = self._perceive(obs)
        self.t += self.dt
        self.F_slow = felt_force(self.F_slow, o["F_hmi"], self.dt, self.force_tau)
        plan = self.plan(o)
        p_H = self.balance(o, plan["theta_tgt"])
        plan.setdefault("trigger_right", 1.0 if self.mode == "DCM" and self.mapping == "Hybrid" else 0.0)
        phys = np.array(
            [
                p_H,
                plan["h_H"],
                plan["phi_1"],
                plan["phi_2"],
                plan["grip"],
                plan.get("trigger_right", 0.0),
                plan.get("trigger_left", 0.0),
            ]
        )
        return 2.0 * (phys - self.a_low) / self.a_span - 1.0

    def balance(self, o: dict[str, float], theta_tgt: float) -> float:
        """The centre-of-pressure reflex that holds the pilot's lean at theta_tgt."""
        return cop_reflex(o["theta_H"], o["theta_H_dot"], o["h_H"], self.F_slow, theta_tgt, self.m_H)

    @property
    def mode(self) -> str:
        """The mapping that drives the robot now: in Hybrid, the one the pilot has selected
        (Velocity to grasp, release and position, DCM to travel), as the paper's pilots did."""
        if self.mapping != "Hybrid":
            return self.mapping
        return "DCM" if self.use_dcm else "Velocity"

    def locomotion(self, o: dict[str, float], dx: float) -> float:
        """Lean target to travel dx metres and stop there, by the mapping's strategy."""
        g = self.profile.gain
        if self.mapping == "Hybrid":
            self.use_dcm = abs(dx) > HYBRID_DCM_BEYOND and o["grasped"] > 0.5
            if o["dcm_weight"] < 0.5:  # until the switch has happened, drive as in Velocity
                return float(np.clip(0.5 * g * dx, -0.2, 0.4)) / self.k_v
        if self.mode == "Velocity":
            v_des = float(np.clip(0.5 * g * dx, -0.2, 0.4))
            return v_des / self.k_v
        if self.mode == "Manual":
            # Lean back against most of the felt push, and let the robot's motion say the rest:
            # the force overstates the lean the robot needs, since the pilot cannot tell the
            # payload's part of it from the DCM error's. With the box close in (the close grip) the
            # push is mostly the payload's: all of it.
            k_x, k_vel, share = 0.04, 0.2, 0.75
            if self.close_grip:
                k_x, k_vel, share = CLOSE_PLACE_GAIN if self.phase == "place" else 0.04, CLOSE_SPEED_GAIN, 1.0
            theta = k_x * g * dx - k_vel * g * o["x_R_dot"] - share * self.F_slow / (self.m_H * G)
        else:
            theta = 0.04 * g * dx - 0.10 * g * o["x_R_dot"]
        # A pilot keeps leaning while the robot stands short of the goal: it stands still at a lean
        # that is not quite theta_H = 0 (theta* is a model), so proportional leaning alone stalls.
        near, trim_max = (np.inf, CLOSE_TRIM_MAX) if self.close_grip else (LEAN_TRIM_NEAR, LEAN_TRIM_MAX)
        if abs(o["x_R_dot"]) < LEAN_TRIM_SPEED and abs(dx) < near:
            trim = self.trim + LEAN_TRIM_RATE * g * dx * self.dt
            self.trim = float(np.clip(trim, -trim_max, trim_max))
        theta += self.trim
        return float(np.clip(theta, self.lean_floor(o), 0.3))

    def lean_floor(self, o: dict[str, float]) -> float:
        """Never lean further back than the heels can bring the body back from, given the push."""
        return max(-0.3, self.p_H_min / o["h_H"] - self.F_slow / (self.m_H * G) + 0.04)

    def shift_lean(self, o: dict[str, float], rate: float) -> None:
        """Move the lean at ``rate`` rad/s, no further back than the push holds (:meth:`lean_floor`),
        the arms turning against it to keep the hands still in the world (until the phase ends;
        :meth:`manipulate` applies both)."""
        if self.arms_from is None:
            self.arms_from = self.lean_goal = o["theta_H"]
        self.lean_goal += rate * self.dt

    def squat_to(self, o: dict[str, float], dh_R: float) -> float:
        """Where to squat to change the robot's height by dh_R: a fraction of the way Eq. 4 says,
        since the pilot sees the effect only after their delay, and nothing within 4 mm."""
        if abs(dh_R) < 0.004:
            dh_R = 0.0
        return o["h_H"] + 0.3 * self.profile.gain * dh_R / self.height_ratio

    def plan(self, o: dict[str, float]) -> dict[str, float]:
        return getattr(self, f"plan_{self.task.lower()}")(o)

    # --- tasks -------------------------------------------------------------------------------
    @property
    def settle_time(self) -> float:
        """Seconds a pilot holds still with a fresh load before moving: in Manual, until the lean
        against the payload's push has settled."""
        return 2.5 if self.mapping == "Manual" else 0.0

    def carry_pose(self, o: dict[str, float]) -> tuple[float, float]:
        """Arm angles while carrying: where the object is, or, in Manual, drawn in towards the body
        over a second (the paper's pilots did this to shrink the moment they had to resist)."""
        if not self.draw_in:
            return self.hold_pose
        w = min(1.0, (self.t - self.t_grasp) / 1.0)
        return (
            self.hold_pose[0] + w * (CLOSE_POSE[0] - self.hold_pose[0]),
            self.hold_pose[1] + w * (CLOSE_POSE[1] - self.hold_pose[1]),
        )

    def plan_carry(self, o: dict[str, float]) -> dict[str, float]:
        if self.phase == "start":  # keep the arms where they hold the box
            self.hold_pose = (o["phi_1_H"], o["phi_2_H"])
            self.t_grasp = self.t
            self.phase = "settle"
        if self.phase == "settle" and self.t - self.t_grasp > self.settle_time:
            self.phase = "transport"
        phi_1, phi_2 = self.carry_pose(o)
        moving = self.phase == "transport"
        return {
            "theta_tgt": self.locomotion(o, o["obj_target_dx"] if moving else 0.0),
            "h_H": self.squat_to(o, o["obj_target_dz"] if moving else 0.0),
            "phi_1": phi_1,
            "phi_2": phi_2,
            "grip": 1.0,
        }

    # --- manipulation (BoxLift, BarbellLift) ---------------------------------------------------
    def hands_to(self, o: dict[str, float], dz: float, a2: float, rate: float = 0.6) -> tuple[float, float]:
        """Arm angles that move the hands up by dz (m): the pilot keeps the forearm at the angle a2
        to the body and raises or lowers the upper arm (angle a1 to the body) by feedback on what
        they see. (Angles to the body, not to the world: correcting for the robot's pitch through a
        delayed view of it closes a slow oscillating loop through theta*.)

        The correction is ARM_GAIN dz / ARM_LEVER per second, at most ``rate`` rad/s; angles are
        the paper's (0 up, pi/2 forward)."""
        if self.close_grip:
            return self.hands_to_close(dz, rate)
        if abs(dz) < ARM_DEADBAND:
            dz = 0.0
        # The pilot's sense of the arm's leverage: the whole arm, not the upper arm alone, since the
        # robot's lean (theta*) follows the arm and moves the hands the same way.
        step = float(np.clip(-dz / ARM_LEVER * ARM_GAIN * self.dt, -rate * self.dt, rate * self.dt))
        self.a1 = float(np.clip(self.a1 + step, 1.2, 3.0))
        self.a2 += float(np.clip(a2 - self.a2, -rate * self.dt, rate * self.dt))
        return self.a1, self.a2 - self.a1

    def hands_to_close(self, dz: float, rate: float) -> tuple[float, float]:
        """The Manual box lift's arms: the pilot moves a hand target (x_t ahead of the shoulder,
        z_t above it, in the body's frame) up by dz at ARM_GAIN, at most ``rate`` ARM_LEVER m/s,
        and turns both joints towards the arm pose that puts the hands there, at most
        CLOSE_JOINT_RATE: the hands move straight up and down, close to the body, rather than on
        the arc of the upper arm. (The forearm angle :meth:`hands_to` is given does not apply.)"""
        if abs(dz) < ARM_DEADBAND:
            dz = 0.0
        v = rate * ARM_LEVER * self.dt
        self.z_t += float(np.clip(dz * ARM_GAIN * self.dt, -v, v))
        reach = self.L_1 + self.L_2 - 0.005  # never quite straight
        if np.hypot(self.x_t, self.z_t) > reach:
            self.z_t = float(np.copysign(np.sqrt(max(reach**2 - self.x_t**2, 0.0)), self.z_t))
        a1, a2 = self.arm_pose(self.x_t, self.z_t)
        r = CLOSE_JOINT_RATE * self.dt
        self.a1 += float(np.clip(a1 - self.a1, -r, r))
        self.a2 += float(np.clip(a2 - self.a2, -r, r))
        return self.a1, self.a2 - self.a1

    def arm_pose(self, x: float, z: float) -> tuple[float, float]:
        """Angles to the body of the upper arm and the forearm (0 up, pi/2 forward) that put the
        hands x ahead of the shoulder and z above it, elbow down (as near as the arm reaches)."""
        d = max(float(np.hypot(x, z)), abs(self.L_1 - self.L_2) + 1e-6)
        cos_elbow = (self.L_1**2 + d**2 - self.L_2**2) / (2 * self.L_1 * d)
        a1 = float(np.arctan2(x, z) + np.arccos(np.clip(cos_elbow, -1.0, 1.0)))
        return a1, float(np.arctan2(x - self.L_1 * np.sin(a1), z - self.L_1 * np.cos(a1)))

    def hand_position(self, a1: float, a2: float) -> tuple[float, float]:
        """Where the arm angles a1, a2 put the hands: ahead of the shoulder, above it (m)."""
        return (
            self.L_1 * np.sin(a1) + self.L_2 * np.sin(a2),
            self.L_1 * np.cos(a1) + self.L_2 * np.cos(a2),
        )

    def phase_after(self, name: str, condition: bool, hold: float = 0.0) -> None:
        """Go to phase ``name`` once ``condition`` has held for ``hold`` seconds."""
        if not condition:
            self.since = None
            return
        if self.since is None:
            self.since = self.t
        if self.t - self.since >= hold:
            self.phase, self.since, self.t_phase = name, None, self.t

    def height_goal(self, o: dict[str, float], level: str) -> float:
        """Squat so the robot goes to the height of a level (see :meth:`height_level`)."""
        return self.squat_to(o, self.height_level(level) - o["h_R"])

    def manipulate(self, o: dict[str, float], source: str, dest: str, clearance: float, place: bool):
        """Reach the object on a surface at ``source`` height, grasp, lift, pull back, carry it to
        the ``dest`` height, then (``place``) put it down, release and back away."""
        if self.phase == "start":
            self.a1, self.a2 = POSES[source]
            if self.close_grip:
                self.x_t, self.z_t = CLOSE_GRIP_X, CLOSE_GRIP_Z[source]
            self.since, self.t_phase = None, self.t
            self.phase = "reach"
        ph = self.phase
        grip = 0.0 if ph in ("reach", "release", "back", "done") else 1.0
        level = source if ph in ("reach", "grasp", "lift", "retreat") else dest
        a2 = POSES[level if place else source][1]  # a lifted barbell keeps its grip pose
        hand_rate = 0.6  # rad/s
        if self.mapping == "Manual" and ph not in ("reach", "grasp"):
            a2 = self.a2  # the forearms stay where the lift has raised them
            hand_rate = MANUAL_HAND_RATE
        dx_move = 0.0
        dz_hands = 0.0
        if ph == "reach":
            dx_move, dz_hands = o["hand_obj_dx"], o["hand_obj_dz"] + self.grip_above
            aligned = abs(dx_move) < ALIGN and abs(dz_hands) < 0.015 and abs(o["x_R_dot"]) < 0.03
            self.phase_after("grasp", aligned and abs(o["h_R"] - self.height_level(level)) < 0.01, 0.3)
        elif ph == "grasp":
            dx_move = o["hand_obj_dx"]
            self.phase_after("lift", o["grasped"] > 0.5, 0.2)
            retreat = CLOSE_RETREAT if self.close_grip else RETREAT
            self.lift_from, self.retreat_to = o["obj_target_dz"], o["obj_target_dx"] + retreat
        elif ph == "lift" and self.mapping == "Manual":
            rise = self.lift_from - o["obj_target_dz"]
            a2 = self.manual_lift(o, rise)
            self.phase_after("retreat" if place else "level", rise > 0.02, 0.3)
        elif ph == "lift":  # take the weight with the arms while the compensation ramps in
            rise = self.lift_from - o["obj_target_dz"]
            dz_hands = 0.03 - rise
            # Off a stand under something (or to place elsewhere): back away first.
            self.phase_after("retreat" if place else "level", rise > 0.02 and o["compensation"] > 0.95, 0.3)
        elif ph == "retreat":  # back the object away from its stand before changing height
            dx_move = o["obj_target_dx"] - self.retreat_to
            dz_hands = 0.0
            self.phase_after("level", abs(dx_move) < 0.03)
        elif ph == "level":
            dx_move = o["obj_target_dx"] - self.retreat_to if place else 0.0
            dz_hands = o["obj_target_dz"] + clearance
            at_height = abs(o["h_R"] - self.height_level(dest)) < 0.01
            self.phase_after("transport" if place else "hold", at_height and abs(dz_hands) < 0.015, 0.3)
        elif ph in ("transport", "hold"):
            dx_move = o["obj_target_dx"] if place else 0.0
            dz_hands = o["obj_target_dz"] + clearance
            if place:
                self.phase_after("place", abs(dx_move) < 0.015 and abs(o["x_R_dot"]) < 0.03, 0.3)
        elif ph == "place":  # lower it; let go the moment it rests (Manual: unload it first)
            dx_move = o["obj_target_dx"]
            if not self.dz_seen:
                self.dz_start, self.F_place = o["obj_target_dz"], self.F_slow
            self.dz_seen.append(o["obj_target_dz"])
            if self.close_grip:  # Manual: slowly, until the surface takes weight; then unload it
                dz_hands, hand_rate = o["obj_target_dz"], CLOSE_PLACE_RATE
                felt = self.F_slow < PLACE_FELT * self.F_place
                self.phase_after("unload", felt or abs(o["obj_target_dz"]) < 0.005)
            else:
                dz_hands = o["obj_target_dz"] - 0.015
                # Resting: at the target height, or (a tilted box lands on an edge first) no longer
                # coming down although the hands push it down. Judged once it has come down (or the
                # hands have pushed for PLACE_PATIENCE): at the start of the phase it is still,
                # because the pilot has only just begun to lower it.
                lowered = o["obj_target_dz"] - self.dz_start > 0.005 or self.t - self.t_phase > PLACE_PATIENCE
                stalled = (
                    lowered
                    and len(self.dz_seen) == self.dz_seen.maxlen
                    and self.dz_seen[-1] - self.dz_seen[0] < 0.002
                    and o["obj_target_dz"] > -0.05
                )
                self.phase_after("release", abs(o["obj_target_dz"]) < 0.01 or stalled)
        elif ph == "unload":
            dx_move = o["obj_target_dx"]
            self.unload(o)
        elif ph == "release":
            self.phase_after("back", o["grasped"] < 0.5, 0.3)
        elif ph in ("back", "done"):
            dx_move = o["hand_obj_dx"] - 0.4
            self.phase_after("done", abs(dx_move) < 0.05)
        theta_tgt = self.locomotion(o, dx_move)  # (in the unload, for its trim of the lean only)
        if ph == "unload":  # the lean follows the unloading, and keeps the robot over the target
            theta_tgt = (
                self.unload_lean
                - SHIFT_SPEED_GAIN * o["x_R_dot"]
                + UNLOAD_POS_GAIN * o["obj_target_dx"]
                + self.trim
            )
        phi_1, phi_2 = self.hands_to(o, dz_hands, a2, hand_rate)
        if self.arms_from is not None:
            turn = self.arms_from - o["theta_H"]
            phi_1 += turn
            if self.phase != ph:  # the phase is over: the arms stay where they have turned to
                self.a1 += turn
                self.a2 += turn
                self.arms_from = self.lean_goal = None
                self.force_tau = self.profile.force_tau
            elif self.lean_goal is not None:
                # leaning back a little more while the robot creeps forward, to stop it
                theta_tgt = max(self.lean_goal, self.lean_floor(o)) - SHIFT_SPEED_GAIN * o["x_R_dot"]
        return {
            "theta_tgt": theta_tgt,
            "h_H": self.height_goal(o, level),
            "phi_1": phi_1,
            "phi_2": phi_2,
            "grip": grip,
        }

    def manual_lift(self, o: dict[str, float], rise: float) -> float:
        """Manual: take an object's weight off its stand as slowly as the body can lean back
        against it. The pilot leans back steadily, no further than the felt push holds them
        (:meth:`lean_floor`), the hands kept still in the world, and raises the forearms only as
        far as the push balances the lean: the robot, leaning with the pilot, stays balanced for
        the part of the weight it carries, until it carries it all and the object rises. The lean
        leads the push by the margin :meth:`lean_floor` leaves (0.01 rad), and that lead is what
        raises the forearms (with the close grip, the hands' target); LEAN_SHIFT_RATE only caps the
        pace. (Lifting at once would bring ~200 N onto a pilot who, upright, resists ~120 N at the
        toes.) Returns the forearm's angle to the body."""
        self.force_tau = LIFT_FORCE_SHARE * self.profile.force_tau
        self.shift_lean(o, -LEAN_SHIFT_RATE)
        unbalanced = -o["theta_H"] - self.F_slow / (self.m_H * G) - LOAD_SPEED_GAIN * o["x_R_dot"]
        if rise > LIFT_RISE:
            unbalanced = max(unbalanced, LIFT_PUSH)
        if self.close_grip:  # the hands' target rises, and never comes down while lifting
            step = float(np.clip(CLOSE_LOAD_GAIN * unbalanced, 0.0, FOREARM_RATE)) * self.dt
            self.z_t += step * ARM_LEVER
        else:
            step = float(np.clip(LOAD_GAIN * unbalanced, -FOREARM_RATE, FOREARM_RATE)) * self.dt
            self.a2 -= step  # a smaller angle to the body raises the forearm
        return self.a2

    def unload(self, o: dict[str, float]) -> None:
        """Manual: hand a box that rests on its surface over to it. While the pilot feels the push,
        the hands lower the box at UNLOAD_HAND_RATE (in the world: corrected for the robot's pitch
        since the unload began), so the surface takes more of its weight; the pilot comes upright
        as the push falls, the lean never ahead of it by more than UNLOAD_LEAN_MARGIN (the hands
        rise again should the push fall below UNLOAD_PRESS, not to press the box down); and lets go
        once the push has gone (below UNLOAD_FORCE) and they stand nearly upright. Letting go of a
        box the robot still leans back against makes it fall (seeds 0-5: all six)."""
        if self.unload_lean is None:
            self.unload_lean, self.unload_pitch, self.unload_z = o["theta_H"], o["theta_R"], self.z_t
        if self.F_slow > UNLOAD_FORCE:
            self.unload_z -= UNLOAD_HAND_RATE * self.dt
        elif self.F_slow < UNLOAD_PRESS:
            self.unload_z += UNLOAD_HAND_RATE * self.dt
        self.z_t = self.unload_z + self.x_t * (o["theta_R"] - self.unload_pitch)
        push = self.F_slow / (self.m_H * G)
        lean = self.unload_lean + UNLOAD_LEAN_RATE * self.dt
        self.unload_lean = min(lean, 0.0, UNLOAD_LEAN_MARGIN - push)
        resting = self.F_slow < UNLOAD_FORCE and o["theta_H"] > -UNLOAD_UPRIGHT
        self.phase_after("release", resting, 0.3)

    def height_level(self, level: str) -> float:
        """The robot height for a level: the highest for the high surface, else the lowest (a Manual
        pilot lifting a box keeps it tallest: its close-in hands reach the low stand from there)."""
        if self.close_grip:
            return self.h_R_range[1] - 0.005
        return self.h_R_range[1] - 0.005 if level == "high" else self.h_R_range[0] + 0.005

    def plan_boxlift(self, o: dict[str, float]) -> dict[str, float]:
        if self.phase == "start":
            self.up = o["obj_target_dz"] > 0
        src, dst = ("low", "high") if self.up else ("high", "low")
        up_clearance = CLOSE_CLEARANCE_UP if self.close_grip else 0.04
        return self.manipulate(o, src, dst, clearance=up_clearance if self.up else 0.02, place=True)

    def plan_barbelllift(self, o: dict[str, float]) -> dict[str, float]:
        return self.manipulate(o, "bar", "high", clearance=0.04, place=False)
