"""A scripted pilot: a model of a human operator in the HMI, not an oracle controller.

It sees only the observation, and with a reaction delay: it acts on the task (the robot, the
object, the target, the force) as it perceived it ``delay`` seconds ago (150 ms), and holds its own
body up with a postural reflex that acts on its lean as sensed ``postural_delay`` ago (80 ms, the
latency of medium-latency postural responses; with 150 ms a squatting pilot, omega_H ~ 4.4 rad/s,
cannot be stabilised by any reflex gains). It adds motor noise to what it does and follows the
phases of the task (:class:`Phase`, in the order :data:`TRANSITIONS` allows) with feedback on what
it perceives. Its balance is a centre-of-pressure reflex,

    p_H = h_H [theta_H + F_slow / (m_H g) + k_p (theta_H - theta_tgt) + k_d theta_H_dot / omega_H],

which responds to the slow part of the haptic force only (a 1 s low-pass: a reflex on the raw,
stiff DCM force oscillates, docs/model.md §6). The lean target theta_tgt is where the mapping differs:

- Velocity: lean to command a speed, theta_tgt = v_des / k_v;
- DCM: lean to pitch the robot and let it roll, closing a loop on its speed and position by leaning
  back to slow down, theta_tgt = k_x dx - k_vel x_R_dot (docs/model.md §6);
- Manual: the same, and additionally lean back against the payload's push, -F_slow / (m_H g).

A Manual pilot lifting a box (BoxLift) also changes how it holds it (:class:`CloseGripLift`; other
lifts are a :class:`Lift`): it grips the box close to the robot's body and keeps the robot tall at
both stands, which halves the payload's moment and keeps the push on it below ~140 N, within what
it can lean against; and it sets the box down in two steps, lowering it until the surface takes
some weight (the push falls), then unloading it onto the surface as it comes upright, letting go
only once the push has gone.

Every gain, threshold and pose it acts with is a field of its :class:`PilotProfile` (grouped by
what it drives); vary one with :func:`dataclasses.replace` and pass the profile to
:class:`ScriptedPilot`.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import ClassVar, NamedTuple

import numpy as np

from agents.pilot_actions import cop_reflex, felt_force
from teleop_env.params import G


# --- the profile ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class LocomotionGains:
    """How the pilot moves the robot (:meth:`ScriptedPilot.locomotion`): leans to travel dx and
    stop there, squats to change its height (:meth:`ScriptedPilot.squat_to`)."""

    # Velocity (and Hybrid before its switch): lean for the speed v_des = clip(v_gain g dx).
    v_gain: float = 0.5  # 1/s
    v_min: float = -0.2  # m/s, backing up
    v_max: float = 0.4  # m/s, forward
    dcm_beyond: float = 0.15  # m: a Hybrid pilot switches to DCM to travel further than this
    # DCM and Manual: theta_tgt = k_x g dx - k_vel g x_R_dot (- push_share F_slow / (m_H g)) + trim.
    k_x: float = 0.04  # rad/m, the lean's loop on the distance to go
    k_vel: float = 0.10  # rad/(m/s), and on the robot's speed (DCM)
    # Manual: lean back against most of the felt push, and let the robot's motion say the rest: the
    # force overstates the lean the robot needs, since the pilot cannot tell the payload's part of it
    # from the DCM error's.
    manual_k_vel: float = 0.2  # rad/(m/s), the Manual lean's loop on the robot's speed
    push_share: float = 0.75  # of the felt push the Manual pilot leans back against
    # A pilot keeps leaning while the robot stands short of the goal: it stands still at a lean that
    # is not quite theta_H = 0 (theta* is a model), so proportional leaning alone stalls.
    trim_rate: float = 0.015  # rad / (m s): how fast a pilot adds lean while short of the goal
    trim_max: float = 0.008  # rad: at most this much (the heels allow a DCM pilot little lean back to brake)
    trim_speed: float = 0.05  # m/s: only while the robot is about still,
    trim_near: float = 0.3  # m: and near the goal (no wind-up on the way)
    lean_min: float = -0.3  # rad: never a lean target further back than this, whatever the push,
    lean_max: float = 0.3  # rad: nor further forward
    heel_margin: float = 0.04  # rad the lean keeps short of where the heels cannot bring it back from
    # Squatting: a fraction of the way Eq. 4 says, since the pilot sees the effect only after its delay.
    squat_share: float = 0.3
    squat_deadband: float = 0.004  # m of robot height the pilot does not correct


@dataclass(frozen=True)
class ArmGains:
    """The pilot's hand-height loop (:meth:`ScriptedPilot.hands_to`) and the poses it reaches from."""

    gain: float = 2.0  # 1/s, the pilot's hand-height loop: below 1 / (2 x its ~0.25 s of delay and lag)
    # m, the pilot's sense of the arm's leverage: the whole arm, not the upper arm alone, since the
    # robot's lean (theta*) follows the arm and moves the hands the same way
    lever: float = 0.3
    deadband: float = 0.008  # m: a pilot leaves a hand alone that is this close to where it should be
    rate: float = 0.6  # rad/s, at most, of either arm joint (a Manual pilot's, loaded: ManualLiftGains)
    a1_min: float = 1.2  # rad: the upper arm's angle to the body, from forward and a little up
    a1_max: float = 3.0  # rad: to nearly down
    # Angles to the body (upper arm a1, forearm a2, rad) the pilot starts from to reach an object on
    # the low surface, on the high surface, and the barbell on its stand (:meth:`pose`).
    pose_low: tuple[float, float] = (2.4, 1.85)
    pose_high: tuple[float, float] = (1.9, 1.45)
    pose_bar: tuple[float, float] = (2.5, 1.9)

    def pose(self, level: str) -> tuple[float, float]:
        """The pose to reach an object at ``level``: "low", "high" or "bar"."""
        return getattr(self, f"pose_{level}")


@dataclass(frozen=True)
class CarryGains:
    """Carry (:meth:`ScriptedPilot.plan_carry`): the box is already held."""

    # s a pilot who balances the payload itself (Manual) holds still with the fresh load before
    # moving, until its lean against the payload's push has settled
    settle: float = 2.5
    # rad: a held object drawn in (by default in Manual), about 0.29 m in front of the body, as the
    # paper's pilots did to shrink the moment they had to resist
    draw_in_pose: tuple[float, float] = (2.6, -1.7)
    draw_in_time: float = 1.0  # s over which the pilot draws it in


@dataclass(frozen=True)
class ManipulationGains:
    """The lifts' phases (:meth:`ScriptedPilot.manipulate`): what the pilot aims for in each, and
    when it judges one done."""

    # m: a pilot grips a box from its stand this far above its CoM, so that it hangs level against the
    # pads' torsional friction: it then comes to its place within 8 deg of level (gripped 4 cm above,
    # it kept much of the robot's lean, up to 16 deg, and landed on an edge)
    grasp_above: float = 0.07
    align: float = 0.005  # m: how closely a pilot centres the hands on an object before closing them
    aim: float = 0.015  # m: how close the hands' height, or the object, must come to where they should be
    still: float = 0.03  # m/s: the robot about still, to grasp or to start setting down
    height_tol: float = 0.01  # m: the robot at the height of a level
    dwell: float = 0.3  # s a phase's goal must hold before the pilot moves on
    grasp_dwell: float = 0.2  # s the grasp must hold before the pilot lifts
    lift_hands: float = 0.03  # m the hands rise to take the weight while the compensation ramps in
    lifted: float = 0.02  # m the object has risen off its stand once lifted
    compensated: float = 0.95  # the share of the payload compensation that must have ramped in
    retreat: float = 0.3  # m the pilot backs a lifted object away from its stand
    retreat_tol: float = 0.03  # m: backed away to within this
    clearance_up: float = 0.04  # m an object is carried above its target going up (the high stand, the bar)
    clearance_down: float = 0.02  # m, going down
    # Setting down (:meth:`Lift.place`): the hands press below the target, and the pilot lets go once
    # the object rests: at the target height, or (a tilted box lands on an edge first) no longer
    # coming down although the hands push it down.
    press: float = 0.015  # m the hands aim below the target height
    rested: float = 0.01  # m: the object at its target height
    lowered: float = 0.005  # m the object must have come down before the pilot judges it stalled,
    patience: float = 1.0  # s a pilot lowers an object that has not come down before judging it resting
    stall_window: float = 0.3  # s over which the pilot judges it no longer coming down:
    stall: float = 0.002  # m: it came down less than this,
    stall_within: float = 0.05  # m: within this above its target height
    back_off: float = 0.4  # m the hands end up back from the object, released
    back_tol: float = 0.05  # m: backed off to within this
    height_margin: float = 0.005  # m inside the robot's height range a level's height stays


@dataclass(frozen=True)
class ManualLiftGains:
    """A Manual pilot's lift (see :meth:`ScriptedPilot.manual_lift`)."""

    lean_rate: float = 0.05  # rad/s, at most, at which it leans back to take a weight
    speed_gain: float = 0.2  # rad/(m/s): meanwhile, how much more it leans back against the robot's creep
    # (rad/s)/rad: forearm rate per radian of its lean that the push does not yet balance
    load_gain: float = 3.0
    load_speed_gain: float = 0.1  # rad/(m/s): a robot creeping forward says the same: it carries too much
    forearm_rate: float = 0.1  # rad/s, at most (~3 cm/s of the hands)
    carried: float = 0.005  # m: once the object has risen this much it is all carried, and the forearms
    push_lead: float = 0.03  # rad: raise it as if the lean led the push by this much
    force_share: float = 1 / 3  # of its force low-pass: lifting, the pilot follows the push closely
    hand_rate: float = 0.3  # rad/s: and moves the arms of the loaded robot gently (others: ArmGains.rate)


@dataclass(frozen=True)
class CloseGripGains:
    """A Manual pilot's box lift (BoxLift-Manual; see :class:`CloseGripLift`). In brackets, the
    expert's successes on seeds 0-29 with the other value (27/30 with these)."""

    hand_x: float = 0.295  # m ahead of the shoulder, the hands ~0.23 m ahead of the axle (not ~0.45 m)
    hand_z_low: float = -0.257  # m above the shoulder the hands start for the low stand,
    hand_z_high: float = 0.043  # m, and for the high one
    reach_margin: float = 0.005  # m the hand target stays within the arm's reach: never quite straight
    joint_rate: float = 0.6  # rad/s, at most, at which either arm joint follows the hand target
    # (rad/s)/rad: ManualLiftGains.load_gain of this lift, whose hands only ever rise (3: 21/30)
    load_gain: float = 20.0
    retreat: float = 0.2  # m: ManipulationGains.retreat of this lift (0.3: 21/30)
    clearance_up: float = 0.08  # m the box is carried over the high stand (0.04: 10/30)
    # The lean: with the box close in the push is mostly the payload's: it leans back against all of it.
    push_share: float = 1.0
    k_vel: float = 0.15  # rad/(m/s): the lean's loop on the robot's speed (0.2, as in Carry: 16/30)
    place_k_x: float = 0.1  # rad/m: its loop on position while lowering (0.04: 23/30, set 3-5 cm short)
    trim_max: float = 0.05  # rad: the lean's trim_max (0.008 near the goal: 0/30, time-outs),
    trim_near: float = math.inf  # m: at any distance
    place_rate: float = 0.03  # rad/s: hand rate while lowering, ~9 mm/s (0.07: 10/30)
    place_felt: float = 0.92  # the surface takes weight once the push drops to this share of its value
    placed: float = 0.005  # m: or once the box is this close to its target height
    unload_force: float = 20.0  # N of push below which the pilot judges the box resting, and lets go
    unload_press: float = 5.0  # N: below this the hands rise again, not to press the box into the surface
    unload_hand_rate: float = 0.003  # m/s the hands lower the box onto the surface while it pushes (0: 0/30)
    unload_lean_rate: float = 0.03  # rad/s at which the pilot comes upright as the surface takes the weight
    unload_lean_margin: float = 0.02  # rad the lean, coming upright, may lead the push by
    unload_upright: float = 0.03  # rad: the pilot lets go only when leaning back less than this
    unload_pos_gain: float = 0.1  # rad/m: meanwhile, the loop that keeps the robot over the target

    def hand_z(self, level: str) -> float:
        """Where the hands start for the stand at ``level``: "low" or "high"."""
        return getattr(self, f"hand_z_{level}")


@dataclass(frozen=True)
class PilotProfile:
    """How skilled the pilot is (the first five fields), and the gains it acts with, grouped by what
    they drive. Vary one with :func:`dataclasses.replace`, e.g. ``replace(p, close_grip=replace(
    p.close_grip, unload_force=math.inf))``."""

    delay: float = 0.15  # s, reaction delay on the task: robot, object, target, haptic force
    postural_delay: float = 0.08  # s, delay of the reflex that balances the pilot's own body
    noise: float = 0.01  # std of the motor noise, in normalised action units
    gain: float = 1.0  # scales the task gains (softer for a novice)
    force_tau: float = 0.3  # s, the low-pass through which the pilot feels the haptic force
    locomotion: LocomotionGains = field(default_factory=LocomotionGains)
    arms: ArmGains = field(default_factory=ArmGains)
    carry: CarryGains = field(default_factory=CarryGains)
    manipulation: ManipulationGains = field(default_factory=ManipulationGains)
    manual_lift: ManualLiftGains = field(default_factory=ManualLiftGains)
    close_grip: CloseGripGains = field(default_factory=CloseGripGains)


PROFILES = {
    "expert": PilotProfile(),
    # The expert with three times the motor noise: demonstrations that show it recovering from
    # the states a cloned pilot drifts into (DART, Laskey et al. 2017); the BC zoo pilot's teacher.
    "noisy": PilotProfile(noise=0.03),
    "novice": PilotProfile(delay=0.25, postural_delay=0.12, noise=0.03, gain=0.6, force_tau=0.6),
}

BODY_FIELDS = ("theta_H", "theta_H_dot", "h_H", "p_H", "lean_at_limit")
"""What the pilot senses of their own body, through the postural channel."""


# --- the phases ----------------------------------------------------------------------------------
class Phase(StrEnum):
    """A phase of a task, as the pilot follows it (a string: ``pilot.phase == "place"``)."""

    START = "start"
    SETTLE = "settle"  # Carry: hold still with the fresh load
    REACH = "reach"  # hands to the object on its stand, the robot at the stand's height
    GRASP = "grasp"  # close the hands on it
    LIFT = "lift"  # take its weight off the stand
    RETREAT = "retreat"  # back it away from its stand before changing height
    LEVEL = "level"  # the robot to the destination's height, the object above its target
    TRANSPORT = "transport"  # carry it to its target
    HOLD = "hold"  # BarbellLift: hold it up there
    PLACE = "place"  # lower it onto its surface
    UNLOAD = "unload"  # the close grip: hand its weight over to the surface
    RELEASE = "release"  # open the hands
    BACK = "back"  # back away from it
    DONE = "done"


# Carry:        start -> settle -> transport
# BoxLift:      start -> reach -> grasp -> lift -> retreat -> level -> transport -> place
#               (-> unload, the close grip) -> release -> back -> done
# BarbellLift:  start -> reach -> grasp -> lift -> level -> hold
TRANSITIONS: dict[Phase, tuple[Phase, ...]] = {
    Phase.START: (Phase.SETTLE, Phase.REACH),
    Phase.SETTLE: (Phase.TRANSPORT,),
    Phase.REACH: (Phase.GRASP,),
    Phase.GRASP: (Phase.LIFT,),
    Phase.LIFT: (Phase.RETREAT, Phase.LEVEL),  # to place it elsewhere, back away from the stand first
    Phase.RETREAT: (Phase.LEVEL,),
    Phase.LEVEL: (Phase.TRANSPORT, Phase.HOLD),
    Phase.TRANSPORT: (Phase.PLACE,),  # (Carry's lasts to the end)
    Phase.HOLD: (),
    Phase.PLACE: (Phase.RELEASE, Phase.UNLOAD),
    Phase.UNLOAD: (Phase.RELEASE,),
    Phase.RELEASE: (Phase.BACK,),
    Phase.BACK: (Phase.DONE,),
    Phase.DONE: (),
}
"""The phases each phase may go on to."""

HANDS_OPEN = frozenset({Phase.REACH, Phase.RELEASE, Phase.BACK, Phase.DONE})
"""The phases of a lift in which the pilot's hands are open."""
AT_SOURCE = frozenset({Phase.REACH, Phase.GRASP, Phase.LIFT, Phase.RETREAT})
"""The phases of a lift in which the robot stays at the object's first level."""


class Route(NamedTuple):
    """A lift: from the surface at ``source`` ("low", "high", "bar") to ``dest``, the object
    carried ``clearance`` m above its target; set down there (``place``) or held up."""

    source: str
    dest: str
    clearance: float
    place: bool


@dataclass
class Aim:
    """What the pilot aims for in a step of a lift: the robot dx ahead (m), the hands dz up (m), the
    forearm at a2 to the body (rad), either arm joint at most ``rate`` rad/s."""

    a2: float
    rate: float
    dx: float = 0.0
    dz: float = 0.0


# --- how the pilot lifts -------------------------------------------------------------------------
class Lift:
    """How the pilot lifts an object, carries it and sets it down (BoxLift, BarbellLift), with its
    hands where they met it: moved by the upper arm, the forearm at an angle to the body. (A Carry
    pilot holds one too, for the gains of its lean.)"""

    def __init__(self, pilot: ScriptedPilot) -> None:
        p = pilot.profile
        self.arms, self.loco, self.manual, self.m = p.arms, p.locomotion, p.manual_lift, p.manipulation
        self.dt, self.L_1, self.L_2, self.m_H = pilot.dt, pilot.L_1, pilot.L_2, pilot.m_H
        self.h_R_min, self.h_R_max = pilot.h_R_range
        self.retreat, self.clearance_up = self.m.retreat, self.m.clearance_up
        self.trim_near, self.trim_max = self.loco.trim_near, self.loco.trim_max
        self.dz_seen: deque[float] = deque(maxlen=max(2, round(self.m.stall_window / self.dt)))
        self.dz_start = 0.0  # m, the object's height to its target when the pilot began to lower it

    def start(self, level: str) -> None:
        """Set off to reach the object at ``level`` (the arms start from the pilot's pose)."""

    def follow(self, a1: float, a2: float) -> None:
        """Go on from the arm angles a body holds (a DAgger teacher's, :meth:`ScriptedPilot.label`)."""

    def hands_to(self, a1: float, a2: float, dz: float, a2_goal: float, rate: float) -> tuple[float, float]:
        """The arm angles a1, a2 to the body one step on, to move the hands up by dz (m); see
        :meth:`ScriptedPilot.hands_to`."""
        A, dt = self.arms, self.dt
        if abs(dz) < A.deadband:
            dz = 0.0
        step = float(np.clip(-dz / A.lever * A.gain * dt, -rate * dt, rate * dt))
        a2 += float(np.clip(a2_goal - a2, -rate * dt, rate * dt))
        return float(np.clip(a1 + step, A.a1_min, A.a1_max)), a2

    def raise_load(self, a2: float, unbalanced: float) -> float:
        """Manual: the forearm's angle a2 one step on, rising at load_gain per radian of ``unbalanced``
        lean, at most forearm_rate (:meth:`ScriptedPilot.manual_lift`)."""
        M = self.manual
        step = float(np.clip(M.load_gain * unbalanced, -M.forearm_rate, M.forearm_rate)) * self.dt
        return a2 - step  # a smaller angle to the body raises the forearm

    def lean_gains(self, phase: Phase) -> tuple[float, float, float]:
        """The Manual lean's k_x, k_vel and share of the push (:meth:`ScriptedPilot.locomotion`)."""
        return self.loco.k_x, self.loco.manual_k_vel, self.loco.push_share

    def height_level(self, level: str) -> float:
        """The robot height for a level: the highest for the high surface, else the lowest."""
        if level == "high":
            return self.h_R_max - self.m.height_margin
        return self.h_R_min + self.m.height_margin

    def place(self, o: dict[str, float], aim: Aim, F_slow: float, waited: float) -> tuple[Phase, bool]:
        """Lower the object, the hands pressing below its target height, and let go the moment it
        rests (see :class:`ManipulationGains`). Resting is judged once it has come down (or the hands
        have pushed for ``patience``): at the start of the phase it is still, because the pilot has
        only just begun to lower it. Sets ``aim``; returns the next phase and whether to go on."""
        m, dz = self.m, o["obj_target_dz"]
        if not self.dz_seen:
            self.dz_start = dz
        self.dz_seen.append(dz)
        aim.dz = dz - m.press
        lowered = dz - self.dz_start > m.lowered or waited > m.patience
        stalled = (
            lowered
            and len(self.dz_seen) == self.dz_seen.maxlen
            and self.dz_seen[-1] - self.dz_seen[0] < m.stall
            and dz > -m.stall_within
        )
        return Phase.RELEASE, abs(dz) < m.rested or stalled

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


class CloseGripLift(Lift):
    """The Manual box lift (BoxLift-Manual): the pilot holds the box close to the robot's body,
    moving a hand target (x_t ahead of the shoulder, z_t above it, in the body's frame) straight up
    and down; keeps the robot tall at both stands; leans against all of the push; and sets the box
    down slowly until its surface takes weight, then unloads it (:meth:`unload`)."""

    def __init__(self, pilot: ScriptedPilot) -> None:
        super().__init__(pilot)
        self.c = c = pilot.profile.close_grip
        self.retreat, self.clearance_up = c.retreat, c.clearance_up
        self.trim_near, self.trim_max = c.trim_near, c.trim_max
        self.x_t = self.z_t = 0.0  # m, the hand target
        self.F_place: float | None = None  # N: the push felt when the pilot began to lower the box
        self.unload_lean: float | None = None  # rad: the lean the pilot unloads the box at
        self.unload_pitch = self.unload_z = 0.0  # rad, m: the robot's pitch, the hands' height as it began

    def start(self, level: str) -> None:
        self.x_t, self.z_t = self.c.hand_x, self.c.hand_z(level)

    def follow(self, a1: float, a2: float) -> None:
        # the hands' height as the body holds them; their reach as aimed
        self.z_t = self.hand_position(a1, a2)[1]

    def hands_to(self, a1: float, a2: float, dz: float, a2_goal: float, rate: float) -> tuple[float, float]:
        """The hand target moves up by dz at ArmGains.gain, at most ``rate`` ArmGains.lever m/s, and
        both joints turn towards the arm pose that puts the hands there, at most ``joint_rate``: the
        hands move straight up and down, close to the body, rather than on the arc of the upper arm.
        (The forearm angle a2_goal does not apply.)"""
        A, dt = self.arms, self.dt
        if abs(dz) < A.deadband:
            dz = 0.0
        v = rate * A.lever * dt
        self.z_t += float(np.clip(dz * A.gain * dt, -v, v))
        reach = self.L_1 + self.L_2 - self.c.reach_margin
        if np.hypot(self.x_t, self.z_t) > reach:
            self.z_t = float(np.copysign(np.sqrt(max(reach**2 - self.x_t**2, 0.0)), self.z_t))
        t1, t2 = self.arm_pose(self.x_t, self.z_t)
        r = self.c.joint_rate * dt
        return a1 + float(np.clip(t1 - a1, -r, r)), a2 + float(np.clip(t2 - a2, -r, r))

    def raise_load(self, a2: float, unbalanced: float) -> float:
        """The hand target rises (at the close grip's load_gain), and never comes down while lifting."""
        step = float(np.clip(self.c.load_gain * unbalanced, 0.0, self.manual.forearm_rate)) * self.dt
        self.z_t += step * self.arms.lever
        return a2

    def lean_gains(self, phase: Phase) -> tuple[float, float, float]:
        k_x = self.c.place_k_x if phase is Phase.PLACE else self.loco.k_x
        return k_x, self.c.k_vel, self.c.push_share

    def height_level(self, level: str) -> float:
        """The tallest at either level: the close-in hands reach the low stand from there."""
        return self.h_R_max - self.m.height_margin

    def place(self, o: dict[str, float], aim: Aim, F_slow: float, waited: float) -> tuple[Phase, bool]:
        """Lower the box slowly, until the surface takes some weight (the push falls); then unload."""
        if self.F_place is None:
            self.F_place = F_slow
        aim.dz, aim.rate = o["obj_target_dz"], self.c.place_rate
        felt = F_slow < self.c.place_felt * self.F_place
        return Phase.UNLOAD, felt or abs(o["obj_target_dz"]) < self.c.placed

    def unload(self, o: dict[str, float], F_slow: float) -> bool:
        """Hand a box that rests on its surface over to it. While the pilot feels the push, the
        hands lower the box at ``unload_hand_rate`` (in the world: corrected for the robot's pitch
        since the unload began), so the surface takes more of its weight; the pilot comes upright as
        the push falls, the lean never ahead of it by more than ``unload_lean_margin`` (the hands
        rise again should the push fall below ``unload_press``, not to press the box down); and lets
        go once the push has gone (below ``unload_force``) and they stand nearly upright: returns
        whether so. Letting go of a box the robot still leans back against makes it fall (seeds
        0-5: all six)."""
        c = self.c
        if self.unload_lean is None:
            self.unload_lean, self.unload_pitch, self.unload_z = o["theta_H"], o["theta_R"], self.z_t
        if F_slow > c.unload_force:
            self.unload_z -= c.unload_hand_rate * self.dt
        elif F_slow < c.unload_press:
            self.unload_z += c.unload_hand_rate * self.dt
        self.z_t = self.unload_z + self.x_t * (o["theta_R"] - self.unload_pitch)
        push = F_slow / (self.m_H * G)
        lean = self.unload_lean + c.unload_lean_rate * self.dt
        self.unload_lean = min(lean, 0.0, c.unload_lean_margin - push)
        return F_slow < c.unload_force and o["theta_H"] > -c.unload_upright

    def unloading_lean(self, o: dict[str, float], trim: float) -> float:
        """The lean target while unloading: it follows the unloading, and keeps the robot over the
        target."""
        return (
            self.unload_lean
            - self.manual.speed_gain * o["x_R_dot"]
            + self.c.unload_pos_gain * o["obj_target_dx"]
            + trim
        )


# --- the pilot -----------------------------------------------------------------------------------
def _named(profile: str | PilotProfile) -> tuple[str, PilotProfile]:
    """A profile's name (``"custom"`` if it is none of :data:`PROFILES`) and the profile."""
    if isinstance(profile, PilotProfile):
        return next((n for n, p in PROFILES.items() if p == profile), "custom"), profile
    if profile not in PROFILES:
        raise ValueError(f"profile must be one of {sorted(PROFILES)} or a PilotProfile, got {profile!r}")
    return profile, PROFILES[profile]


class ScriptedPilot:
    """``reset(seed)``, ``act(observation) -> action`` for any ``teleop/*`` environment; ``profile``
    is a name in :data:`PROFILES` or a :class:`PilotProfile`.

    What the mapping means to the pilot it reads once, as three traits: ``leans_for_speed`` (the
    lean commands a speed: Velocity, and Hybrid until switched; else it pitches the robot),
    ``switchable`` (Hybrid: the right trigger switches Velocity <-> DCM; ``use_dcm`` is the mode the
    pilot has selected) and ``pilot_compensates_payload`` (Manual: the robot's setpoint leaves the
    payload to the pilot)."""

    kind = "scripted"

    def __init__(
        self,
        env,
        profile: str | PilotProfile = "expert",
        seed: int | None = None,
        draw_in: bool | None = None,
    ) -> None:
        self.profile_name, self.profile = _named(profile)
        u = env.unwrapped
        self.task = u.task_name
        # The mapping's traits (teleop_env.mappings): how the lean drives the robot, whether the
        # right trigger switches mappings, whether the robot's setpoint leaves the payload to us.
        self.mapping = u.mapping_name
        self.leans_for_speed = u.mapping.lean_sets == "speed"  # (Hybrid: until switched)
        self.switchable = u.mapping.switchable
        self.pilot_compensates_payload = not u.mapping.payload_in_setpoint
        self.a_low = np.array([f.low for f in u.action_fields])
        self.a_span = np.array([f.high - f.low for f in u.action_fields])
        # Draw a carried object in towards the body: by default only where it pays, where the pilot
        # compensates the payload; and so grip a box close (CloseGripLift).
        self.draw_in = self.pilot_compensates_payload if draw_in is None else bool(draw_in)
        self.close_grip = self.pilot_compensates_payload and self.task == "BoxLift"
        self.dt = u.dt
        self.m_H = u.pilot_params.m_H
        self.p_H_min = u.pilot_params.p_H_min
        self.L_1, self.L_2 = u.robot_params.L_1, u.robot_params.L_2
        # Grip a box above its CoM so it hangs level; a barbell (round plates) at its axis.
        self.grip_above = 0.0 if u.task.object_name == "barbell" else self.profile.manipulation.grasp_above
        self.h_R_range = (u.robot_params.h_R_min, u.robot_params.h_R_max)
        self.k_v = u.mapping_params.k_v
        self.obs_index = {n: i for i, n in enumerate(u.observation_names)}
        self.height_ratio = u.mapping_params.beta_z * u.robot_params.h_R_nom / u.pilot_params.h_H_nom
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        n = max(0, round(self.profile.delay / self.dt))
        self.n_body = min(n, max(0, round(self.profile.postural_delay / self.dt)))
        self.seen: deque[np.ndarray] = deque(maxlen=n + 1)
        self.F_slow = None
        self.use_dcm = False  # Hybrid: whether the pilot holds the right trigger (DCM)
        self.phase = Phase.START
        self.since: float | None = None  # s: when the condition to leave the phase began to hold
        self.t_phase = 0.0  # s: when the phase began
        self.t = 0.0
        self.trim = 0.0  # rad, the integral part of a DCM or Manual pilot's lean
        self.force_tau = self.profile.force_tau  # s, the low-pass through which it feels the force
        self.arms_from: float | None = None  # rad: the lean since which the arms turn against it
        self.lean_goal: float | None = None  # rad: where a deliberate shift of the lean has come to
        self.lift = CloseGripLift(self) if self.close_grip else Lift(self)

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
        if self.phase is not Phase.START:
            phi_1 = float(obs[self.obs_index["phi_1_H"]])
            if self.arms_from is not None:  # the body's shoulder holds the turn against the lean
                phi_1 -= self.arms_from - float(obs[self.obs_index["theta_H"]])
            self.a1, self.a2 = phi_1, phi_1 + float(obs[self.obs_index["phi_2_H"]])
            self.lift.follow(self.a1, self.a2)
        return np.clip(self._command(obs), -1.0, 1.0).astype(np.float32)

    def _command(self, obs: np.ndarray) -> np.ndarray:
        """The normalised HMI command the plan and the reflex give, before motor noise."""
        o = self._perceive(obs)
        self.t += self.dt
        self.F_slow = felt_force(self.F_slow, o["F_hmi"], self.dt, self.force_tau)
        plan = self.plan(o)
        p_H = self.balance(o, plan["theta_tgt"])
        trigger_right = 1.0 if self.use_dcm else 0.0
        phys = np.array([p_H, plan["h_H"], plan["phi_1"], plan["phi_2"], plan["grip"], trigger_right, 0.0])
        return 2.0 * (phys - self.a_low) / self.a_span - 1.0

    def balance(self, o: dict[str, float], theta_tgt: float) -> float:
        """The centre-of-pressure reflex that holds the pilot's lean at theta_tgt."""
        return cop_reflex(o["theta_H"], o["theta_H_dot"], o["h_H"], self.F_slow, theta_tgt, self.m_H)

    @property
    def mode(self) -> str:
        """The mapping that drives the robot now: in Hybrid, the one the pilot has selected
        (Velocity to grasp, release and position, DCM to travel), as the paper's pilots did."""
        if not self.switchable:
            return self.mapping
        return "DCM" if self.use_dcm else "Velocity"

    def locomotion(self, o: dict[str, float], dx: float) -> float:
        """Lean target to travel dx metres and stop there, by the mapping's strategy (see
        :class:`LocomotionGains`)."""
        g, L = self.profile.gain, self.profile.locomotion
        if self.switchable:
            self.use_dcm = abs(dx) > L.dcm_beyond and o["grasped"] > 0.5
        # (a Hybrid pilot drives as in Velocity until the switch to DCM has happened)
        if self.leans_for_speed and (not self.use_dcm or o["dcm_weight"] < 0.5):
            return float(np.clip(L.v_gain * g * dx, L.v_min, L.v_max)) / self.k_v
        if self.pilot_compensates_payload:
            k_x, k_vel, share = self.lift.lean_gains(self.phase)
            theta = k_x * g * dx - k_vel * g * o["x_R_dot"] - share * self.F_slow / (self.m_H * G)
        else:
            theta = L.k_x * g * dx - L.k_vel * g * o["x_R_dot"]
        if abs(o["x_R_dot"]) < L.trim_speed and abs(dx) < self.lift.trim_near:
            trim = self.trim + L.trim_rate * g * dx * self.dt
            self.trim = float(np.clip(trim, -self.lift.trim_max, self.lift.trim_max))
        theta += self.trim
        return float(np.clip(theta, self.lean_floor(o), L.lean_max))

    def lean_floor(self, o: dict[str, float]) -> float:
        """Never lean further back than the heels can bring the body back from, given the push."""
        L = self.profile.locomotion
        return max(L.lean_min, self.p_H_min / o["h_H"] - self.F_slow / (self.m_H * G) + L.heel_margin)

    def shift_lean(self, o: dict[str, float], rate: float) -> None:
        """Move the lean at ``rate`` rad/s, no further back than the push holds (:meth:`lean_floor`),
        the arms turning against it to keep the hands still in the world (until the phase ends;
        :meth:`turn_arms` applies both)."""
        if self.arms_from is None:
            self.arms_from = self.lean_goal = o["theta_H"]
        self.lean_goal += rate * self.dt

    def squat_to(self, o: dict[str, float], dh_R: float) -> float:
        """Where to squat to change the robot's height by dh_R: a fraction of the way Eq. 4 says,
        since the pilot sees the effect only after their delay, and nothing within 4 mm."""
        L = self.profile.locomotion
        if abs(dh_R) < L.squat_deadband:
            dh_R = 0.0
        return o["h_H"] + L.squat_share * self.profile.gain * dh_R / self.height_ratio

    def plan(self, o: dict[str, float]) -> dict[str, float]:
        return getattr(self, f"plan_{self.task.lower()}")(o)

    # --- phases -------------------------------------------------------------------------------
    def go_to(self, phase: Phase) -> None:
        """Go on to ``phase``, which must be one :data:`TRANSITIONS` allows after this one."""
        if phase not in TRANSITIONS[self.phase]:
            raise ValueError(
                f"no transition {self.phase} -> {phase}: {self.phase} goes to "
                f"{', '.join(TRANSITIONS[self.phase]) or 'nothing'}"
            )
        self.phase, self.since, self.t_phase = phase, None, self.t

    def phase_after(self, name: Phase, condition: bool, hold: float = 0.0) -> None:
        """Go to phase ``name`` once ``condition`` has held for ``hold`` seconds."""
        if not condition:
            self.since = None
            return
        if self.since is None:
            self.since = self.t
        if self.t - self.since >= hold:
            self.go_to(name)

    # --- tasks -------------------------------------------------------------------------------
    @property
    def settle_time(self) -> float:
        """Seconds a pilot holds still with a fresh load before moving: where it compensates the
        payload (Manual), until the lean against the payload's push has settled."""
        return self.profile.carry.settle if self.pilot_compensates_payload else 0.0

    def carry_pose(self, o: dict[str, float]) -> tuple[float, float]:
        """Arm angles while carrying: where the object is, or (``draw_in``) drawn in towards the body
        over draw_in_time (the paper's pilots did this to shrink the moment they had to resist)."""
        if not self.draw_in:
            return self.hold_pose
        C = self.profile.carry
        w = min(1.0, (self.t - self.t_grasp) / C.draw_in_time)
        return (
            self.hold_pose[0] + w * (C.draw_in_pose[0] - self.hold_pose[0]),
            self.hold_pose[1] + w * (C.draw_in_pose[1] - self.hold_pose[1]),
        )

    def plan_carry(self, o: dict[str, float]) -> dict[str, float]:
        if self.phase is Phase.START:  # keep the arms where they hold the box
            self.hold_pose = (o["phi_1_H"], o["phi_2_H"])
            self.t_grasp = self.t
            self.go_to(Phase.SETTLE)
        if self.phase is Phase.SETTLE and self.t - self.t_grasp > self.settle_time:
            self.go_to(Phase.TRANSPORT)
        phi_1, phi_2 = self.carry_pose(o)
        moving = self.phase is Phase.TRANSPORT
        return {
            "theta_tgt": self.locomotion(o, o["obj_target_dx"] if moving else 0.0),
            "h_H": self.squat_to(o, o["obj_target_dz"] if moving else 0.0),
            "phi_1": phi_1,
            "phi_2": phi_2,
            "grip": 1.0,
        }

    def plan_boxlift(self, o: dict[str, float]) -> dict[str, float]:
        if self.phase is Phase.START:
            self.up = o["obj_target_dz"] > 0
        if self.up:
            return self.manipulate(o, "low", "high", self.lift.clearance_up, place=True)
        return self.manipulate(o, "high", "low", self.profile.manipulation.clearance_down, place=True)

    def plan_barbelllift(self, o: dict[str, float]) -> dict[str, float]:
        return self.manipulate(o, "bar", "high", self.lift.clearance_up, place=False)

    # --- manipulation (BoxLift, BarbellLift) ---------------------------------------------------
    def hands_to(
        self, o: dict[str, float], dz: float, a2: float, rate: float | None = None
    ) -> tuple[float, float]:
        """Arm angles that move the hands up by dz (m): the pilot keeps the forearm at the angle a2
        to the body and raises or lowers the upper arm (angle a1 to the body) by feedback on what
        they see. (Angles to the body, not to the world: correcting for the robot's pitch through a
        delayed view of it closes a slow oscillating loop through theta*.)

        The correction is ArmGains.gain dz / ArmGains.lever per second, at most ``rate`` rad/s
        (default ArmGains.rate); angles are the paper's (0 up, pi/2 forward). The close grip moves
        the hands its own way (:meth:`CloseGripLift.hands_to`)."""
        rate = self.profile.arms.rate if rate is None else rate
        self.a1, self.a2 = self.lift.hands_to(self.a1, self.a2, dz, a2, rate)
        return self.a1, self.a2 - self.a1

    def arm_pose(self, x: float, z: float) -> tuple[float, float]:
        """See :meth:`Lift.arm_pose`."""
        return self.lift.arm_pose(x, z)

    def hand_position(self, a1: float, a2: float) -> tuple[float, float]:
        """See :meth:`Lift.hand_position`."""
        return self.lift.hand_position(a1, a2)

    def height_level(self, level: str) -> float:
        """The robot height for a level (see :meth:`Lift.height_level`)."""
        return self.lift.height_level(level)

    def height_goal(self, o: dict[str, float], level: str) -> float:
        """Squat so the robot goes to the height of a level (see :meth:`height_level`)."""
        return self.squat_to(o, self.height_level(level) - o["h_R"])

    def manipulate(
        self, o: dict[str, float], source: str, dest: str, clearance: float, place: bool
    ) -> dict[str, float]:
        """Reach the object on a surface at ``source`` height, grasp, lift, pull back, carry it to
        the ``dest`` height, then (``place``) put it down, release and back away: a step of the
        phase (:attr:`STEPS`), then the lean, the arms and the squat that step aims for."""
        A = self.profile.arms
        if self.phase is Phase.START:
            self.a1, self.a2 = A.pose(source)
            self.lift.start(source)
            self.go_to(Phase.REACH)
        ph = self.phase
        level = source if ph in AT_SOURCE else dest
        aim = Aim(a2=A.pose(level if place else source)[1], rate=A.rate)  # a lifted barbell keeps its pose
        if self.pilot_compensates_payload and ph not in (Phase.REACH, Phase.GRASP):
            aim.a2, aim.rate = self.a2, self.profile.manual_lift.hand_rate  # the forearms stay where lifted
        self.STEPS[ph](self, o, aim, Route(source, dest, clearance, place))
        theta_tgt = self.locomotion(o, aim.dx)  # (in the unload, for its trim of the lean only)
        if ph is Phase.UNLOAD:
            theta_tgt = self.lift.unloading_lean(o, self.trim)
        phi_1, phi_2 = self.hands_to(o, aim.dz, aim.a2, aim.rate)
        if self.arms_from is not None:
            theta_tgt, phi_1 = self.turn_arms(o, ph, theta_tgt, phi_1)
        return {
            "theta_tgt": theta_tgt,
            "h_H": self.height_goal(o, level),
            "phi_1": phi_1,
            "phi_2": phi_2,
            "grip": 0.0 if ph in HANDS_OPEN else 1.0,
        }

    def turn_arms(
        self, o: dict[str, float], ph: Phase, theta_tgt: float, phi_1: float
    ) -> tuple[float, float]:
        """While the pilot shifts its lean (:meth:`shift_lean`) in phase ``ph``, the upper arms turn
        against it, and the lean goes to the shifted goal; once the phase is over, the arms stay where
        they have turned to. Returns the lean target and the upper arm's angle."""
        turn = self.arms_from - o["theta_H"]
        phi_1 += turn
        if self.phase != ph:
            self.a1 += turn
            self.a2 += turn
            self.arms_from = self.lean_goal = None
            self.force_tau = self.profile.force_tau
        elif self.lean_goal is not None:
            # leaning back a little more while the robot creeps forward, to stop it
            speed_gain = self.profile.manual_lift.speed_gain
            theta_tgt = max(self.lean_goal, self.lean_floor(o)) - speed_gain * o["x_R_dot"]
        return theta_tgt, phi_1

    def manual_lift(self, o: dict[str, float], rise: float) -> float:
        """Manual: take an object's weight off its stand as slowly as the body can lean back
        against it. The pilot leans back steadily, no further than the felt push holds them
        (:meth:`lean_floor`), the hands kept still in the world, and raises the forearms only as
        far as the push balances the lean: the robot, leaning with the pilot, stays balanced for
        the part of the weight it carries, until it carries it all and the object rises. The lean
        leads the push by the margin :meth:`lean_floor` leaves (0.01 rad), and that lead is what
        raises the forearms (with the close grip, the hands' target: :meth:`Lift.raise_load`);
        ManualLiftGains.lean_rate only caps the pace. (Lifting at once would bring ~200 N onto a
        pilot who, upright, resists ~120 N at the toes.) Returns the forearm's angle to the body."""
        M = self.profile.manual_lift
        self.force_tau = M.force_share * self.profile.force_tau
        self.shift_lean(o, -M.lean_rate)
        unbalanced = -o["theta_H"] - self.F_slow / (self.m_H * G) - M.load_speed_gain * o["x_R_dot"]
        if rise > M.carried:
            unbalanced = max(unbalanced, M.push_lead)
        self.a2 = self.lift.raise_load(self.a2, unbalanced)
        return self.a2

    # One step of each phase of a lift: sets what the pilot aims for, and goes on when it is done.
    def _reach(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        aim.dx, aim.dz = o["hand_obj_dx"], o["hand_obj_dz"] + self.grip_above
        aligned = abs(aim.dx) < m.align and abs(aim.dz) < m.aim and abs(o["x_R_dot"]) < m.still
        at_height = abs(o["h_R"] - self.height_level(route.source)) < m.height_tol
        self.phase_after(Phase.GRASP, aligned and at_height, m.dwell)

    def _grasp(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        aim.dx = o["hand_obj_dx"]
        self.phase_after(Phase.LIFT, o["grasped"] > 0.5, m.grasp_dwell)
        self.lift_from, self.retreat_to = o["obj_target_dz"], o["obj_target_dx"] + self.lift.retreat

    def _lift(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        rise = self.lift_from - o["obj_target_dz"]
        after = Phase.RETREAT if route.place else Phase.LEVEL
        if self.pilot_compensates_payload:
            aim.a2 = self.manual_lift(o, rise)
            self.phase_after(after, rise > m.lifted, m.dwell)
        else:  # take the weight with the arms while the compensation ramps in
            aim.dz = m.lift_hands - rise
            self.phase_after(after, rise > m.lifted and o["compensation"] > m.compensated, m.dwell)

    def _retreat(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        aim.dx = o["obj_target_dx"] - self.retreat_to
        self.phase_after(Phase.LEVEL, abs(aim.dx) < self.profile.manipulation.retreat_tol)

    def _level(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        aim.dx = o["obj_target_dx"] - self.retreat_to if route.place else 0.0
        aim.dz = o["obj_target_dz"] + route.clearance
        at_height = abs(o["h_R"] - self.height_level(route.dest)) < m.height_tol
        after = Phase.TRANSPORT if route.place else Phase.HOLD
        self.phase_after(after, at_height and abs(aim.dz) < m.aim, m.dwell)

    def _transport(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        aim.dx, aim.dz = o["obj_target_dx"], o["obj_target_dz"] + route.clearance
        self.phase_after(Phase.PLACE, abs(aim.dx) < m.aim and abs(o["x_R_dot"]) < m.still, m.dwell)

    def _hold(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        aim.dz = o["obj_target_dz"] + route.clearance

    def _place(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        aim.dx = o["obj_target_dx"]
        self.phase_after(*self.lift.place(o, aim, self.F_slow, self.t - self.t_phase))

    def _unload(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        assert isinstance(self.lift, CloseGripLift)  # only its place goes on to the unload
        aim.dx = o["obj_target_dx"]
        self.phase_after(Phase.RELEASE, self.lift.unload(o, self.F_slow), self.profile.manipulation.dwell)

    def _release(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        self.phase_after(Phase.BACK, o["grasped"] < 0.5, self.profile.manipulation.dwell)

    def _back(self, o: dict[str, float], aim: Aim, route: Route) -> None:
        m = self.profile.manipulation
        aim.dx = o["hand_obj_dx"] - m.back_off
        if self.phase is Phase.BACK:
            self.phase_after(Phase.DONE, abs(aim.dx) < m.back_tol)

    STEPS: ClassVar[dict[Phase, Callable[[ScriptedPilot, dict[str, float], Aim, Route], None]]] = {
        Phase.REACH: _reach,
        Phase.GRASP: _grasp,
        Phase.LIFT: _lift,
        Phase.RETREAT: _retreat,
        Phase.LEVEL: _level,
        Phase.TRANSPORT: _transport,
        Phase.HOLD: _hold,
        Phase.PLACE: _place,
        Phase.UNLOAD: _unload,
        Phase.RELEASE: _release,
        Phase.BACK: _back,
        Phase.DONE: _back,
    }
