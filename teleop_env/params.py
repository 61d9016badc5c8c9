"""Every physical constant of the simulator, as named, documented, validated fields.

Sources are tagged as in ``docs/model.md``: **P** stated in the paper (Purushottam et al.,
"Heavy lifting tasks via haptic teleoperation of a wheeled humanoid"), **L** a working value of the
same lab, **S** our choice, with the reason. The MJCF (``teleop_env.assets.mjcf``) and the
controllers are generated from these values, so the two can never disagree.

Conventions: SI units; x forward, z up; pitch angles positive when the robot leans forward (a
rotation about +y); arm angles as in the paper's Eq. 8: ``phi_1 = 0`` points the upper arm along the
body axis (up), ``phi_1 = pi/2`` points it forward, and the elbow ``phi_2`` is relative to it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

G = 9.81  # m/s^2, standard gravity


def param(default: Any, unit: str, source: str, lo: float | None = None, hi: float | None = None,
          any_length: bool = False):  # fmt: skip
    """A dataclass field with its unit, its source and the closed range it must lie in (a tuple's
    length is its default's unless ``any_length``)."""
    meta = {"unit": unit, "source": source, "lo": lo, "hi": hi, "any_length": any_length}
    return field(default=default, metadata=meta)


def _check_number(owner: str, name: str, value: Any, lo: float | None, hi: float | None) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{owner}.{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
    if lo is not None and value < lo:
        raise ValueError(f"{owner}.{name} = {value!r} is below its minimum {lo}")
    if hi is not None and value > hi:
        raise ValueError(f"{owner}.{name} = {value!r} is above its maximum {hi}")


class Validated:
    """Mixin: check every field against its metadata range at construction."""

    def __post_init__(self) -> None:
        owner = type(self).__name__
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
            if isinstance(f.default, tuple):
                fixed = not f.metadata.get("any_length")
                if not isinstance(value, tuple) or (fixed and len(value) != len(f.default)):
                    raise ValueError(f"{owner}.{f.name} must be a tuple of {len(f.default)}, got {value!r}")
                for i, v in enumerate(value):
                    _check_number(owner, f"{f.name}[{i}]", v, lo, hi)
            else:  # every other field is a number: None or a string is refused by name
                _check_number(owner, f.name, value, lo, hi)
        self.validate()

    def validate(self) -> None:
        """Cross-field checks of a subclass."""

    def replace(self, **changes: Any):
        """A copy with some fields changed; unknown names raise ``TypeError`` naming them."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def describe(cls) -> list[tuple[str, Any, str, str]]:
        """(name, default, unit, source) for every field, for documentation."""
        return [
            (f.name, f.default, f.metadata["unit"], f.metadata["source"]) for f in dataclasses.fields(cls)
        ]


@dataclass(frozen=True)
class RobotParams(Validated):
    """SATYRR's body (docs/model.md §1). Masses add up to ``m_R``."""

    m_R: float = param(11.9, "kg", "P: 2.5 kg payload is 21 % of the robot mass", lo=1e-3)
    r_w: float = param(0.06, "m", "L: wheel radius", lo=1e-3)
    b_w: float = param(0.212, "m", "L: wheel track, centre to centre", lo=1e-3)
    m_w: float = param(0.33, "kg", "S: one wheel with its hub", lo=1e-3)
    wheel_width: float = param(0.03, "m", "S: visual width of a wheel", lo=1e-3)
    m_base: float = param(0.6, "kg", "S: leg links and hubs, lumped at the axle", lo=0.0)
    m_upper_arm: float = param(0.25, "kg", "S: light servo arm (one upper arm)", lo=1e-3)
    m_forearm: float = param(0.25, "kg", "S: one forearm with its passive gripper", lo=1e-3)
    L_1: float = param(0.119, "m", "L: upper arm", lo=1e-3)
    L_2: float = param(0.29, "m", "L: forearm with gripper", lo=1e-3)
    shoulder_half_width: float = param(0.12, "m", "L: body centre to shoulder", lo=1e-3)
    L_b_nom: float = param(0.46, "m", "S: wheel axle to shoulder at nominal height (lab model)")
    h_R_nom: float = param(0.40, "m", "S: nominal CoM height above the axle", lo=0.05)
    h_R_min: float = param(0.28, "m", "S: lowest CoM height (legs folded)", lo=0.05)
    h_R_max: float = param(0.43, "m", "S: highest CoM height (legs stretched)", lo=0.05)
    torso_size: tuple = param(
        (0.16, 0.22, 0.22),
        "m",
        "S: torso box depth, width, height; clears the low stand at the lowest height",
        lo=1e-3,
    )
    I_b: float = param(0.25, "kg m^2", "L: body pitch inertia about its CoM at nominal height", lo=1e-4)
    tau_wheel: float = param(7.0, "N m", "L: wheel torque limit", lo=1e-3)
    omega_wheel_max: float = param(
        50.0,
        "rad/s",
        "S: no-load wheel speed (3 m/s, twice v_max): the driving torque falls linearly to 0 there",
        lo=1e-3,
    )
    tau_leg: float = param(17.0, "N m", "L: hip/knee torque limit", lo=1e-3)
    leg_link: float = param(0.15, "m", "L: thigh and shin length", lo=1e-3)
    tau_shoulder: float = param(12.0, "N m", "S: holds 1.25 kg per hand at full reach, twice over", lo=1e-3)
    tau_elbow: float = param(8.0, "N m", "S: holds 1.25 kg per hand on the forearm, twice over", lo=1e-3)
    tau_roll: float = param(10.0, "N m", "S: shoulder roll, squeezes the object", lo=1e-3)
    phi_1_range: tuple = param((-0.5, 3.3), "rad", "S: shoulder pitch, from overhead to behind")
    phi_2_range: tuple = param((-2.6, 0.3), "rad", "S: elbow, negative flexes the forearm forward")
    roll_range: tuple = param((-0.3, 0.3), "rad", "S: shoulder roll (positive opens the arms)")
    pad_friction: float = param(1.0, "-", "S: rubber pad on cardboard/steel (docs/model.md §7)", lo=0.0)
    pad_torsion: float = param(
        0.002, "m", "S: torsional friction of a small rounded pad: a gripped object pivots, damped", lo=0.0
    )
    grip_above: float = param(
        0.04,
        "m",
        "S: hands hold an object an episode starts with (Carry) this far above its CoM",
        lo=0.0,
        hi=0.09,
    )
    wheel_friction: float = param(
        1.0, "-", "S: rubber on floor; no slip at the controller's accelerations", lo=0.0
    )

    def validate(self) -> None:
        if not self.h_R_min < self.h_R_nom < self.h_R_max:
            raise ValueError(
                f"RobotParams heights must satisfy h_R_min < h_R_nom < h_R_max, got "
                f"{self.h_R_min}, {self.h_R_nom}, {self.h_R_max}"
            )
        if self.m_trunk <= 0:
            raise ValueError(f"RobotParams.m_R = {self.m_R} is too small for its wheels and arms")

    # Derived quantities (properties, so that replace() keeps them consistent).
    @property
    def m_arm(self) -> float:
        """Mass of one arm, kg."""
        return self.m_upper_arm + self.m_forearm

    @property
    def m_body(self) -> float:
        """Everything but the wheels (the pendulum's mass M of docs/model.md §3), kg."""
        return self.m_R - 2 * self.m_w

    @property
    def m_torso(self) -> float:
        """The sliding torso alone (without arms), kg."""
        return self.m_R - 2 * self.m_w - self.m_base - 2 * self.m_arm

    @property
    def m_trunk(self) -> float:
        """Torso and base: the body without wheels and arms, kg."""
        return self.m_torso + self.m_base

    @property
    def I_w(self) -> float:
        """Spin inertia of both wheels (solid discs), kg m^2."""
        return 2 * 0.5 * self.m_w * self.r_w**2

    @property
    def wheel_force_limit(self) -> float:
        """Largest total wheel force u = tau / r_w of both wheels, N."""
        return 2 * self.tau_wheel / self.r_w

    @property
    def leg_force_limit(self) -> float:
        """Largest force of the two legs along the body axis, N.

        A two-link leg with knee = -2 x hip and links of ``leg_link`` has height 2 l cos(q), so the
        hip and knee torques give F = 3 tau_leg / (2 l sin q) per leg; we take the weakest point of
        the stroke, q = 60 deg.
        """
        return 2 * 3 * self.tau_leg / (2 * self.leg_link * math.sin(math.radians(60)))


@dataclass(frozen=True)
class ControlParams(Validated):
    """The robot's own controllers (docs/model.md §3): LQR, yaw, legs, arms, grip."""

    lqr_Q: tuple = param(
        (100.0, 1000.0, 10.0, 10.0),
        "-",
        "docs/model.md §3: weights on x, theta, x_dot, theta_dot",
        lo=0.0,
    )
    lqr_R: float = param(0.01, "1/N^2", "docs/model.md §3: weight on the wheel force", lo=1e-9)
    gain_grid: tuple = param(
        (0.27, 0.30, 0.33, 0.36, 0.39, 0.42, 0.45),
        "m",
        "S: covers h_R_min..h_R_max with margin (Eq. 6)",
        lo=0.05,
        any_length=True,
    )
    yaw_kp: float = param(1.5, "N m/rad", "docs/model.md §3: heading PD", lo=0.0)
    yaw_kd: float = param(0.3, "N m s/rad", "docs/model.md §3: heading PD", lo=0.0)
    leg_kp: float = param(3000.0, "N/m", "S: about 2.6 Hz height loop for 11 kg", lo=0.0)
    leg_kd: float = param(250.0, "N s/m", "S: damping ratio about 0.7", lo=0.0)
    height_rate: float = param(
        0.12, "m/s", "S: fastest height change; lowest to highest in about 1.3 s", lo=1e-3
    )
    arm_kp: float = param(
        100.0,
        "N m/rad",
        "S: stiffer than docs/model.md §3's 20-60: an unevenly shared load must not tilt the hands "
        "apart, or one pad slides off its side of the object (at 40, 7 of 10 barbell lifts failed)",
        lo=0.0,
    )
    arm_kd: float = param(
        3.0, "N m s/rad", "docs/model.md §3: arm joint PD; damping ratio ~0.4 at kp 100", lo=0.0
    )
    roll_kp: float = param(
        60.0, "N m/rad", "S: stiff enough that a squeeze saturates at grip x squeeze_torque", lo=0.0
    )
    roll_kd: float = param(1.5, "N m s/rad", "S: shoulder roll PD", lo=0.0)
    roll_open: float = param(
        0.12,
        "rad",
        "S: arms apart: pads clear a 0.2 m object by about 4 cm, four times its drawn offset",
        lo=-0.3,
        hi=0.3,
    )
    roll_squeeze: float = param(
        -0.25, "rad", "S: target far inside the object so the roll saturates", lo=-0.3, hi=0.3
    )
    squeeze_torque: float = param(
        8.0, "N m", "S: about 30 N per pad, Coulomb needs 12.3 N for 2.5 kg", lo=0.0
    )
    compensation_ramp: float = param(
        0.5,
        "s",
        "S: ramp theta* in, never step it (docs/model.md §6); a lifted weight arrives at once and a "
        "1-3 s ramp lets the free-rolling robot of the DCM mapping run away with it",
        lo=1e-3,
    )
    mass_error: float = param(
        0.0,
        "-",
        "P: the a-priori mass is known within 10 %; relative error (Manual uses no a-priori mass)",
        lo=-0.5,
        hi=0.5,
    )
    load_tau: float = param(
        0.2,
        "s",
        "S: low-pass of the weight the hands measurably carry (Manual haptics and legs); the pad "
        "contact forces jitter by several N at 50 Hz",
        lo=1e-3,
    )

    def validate(self) -> None:
        if len(self.gain_grid) < 5 or list(self.gain_grid) != sorted(set(self.gain_grid)):
            raise ValueError(f"ControlParams.gain_grid must be >= 5 increasing heights, got {self.gain_grid}")
        if len(self.lqr_Q) != 4:
            raise ValueError(f"ControlParams.lqr_Q must have 4 weights, got {self.lqr_Q}")


@dataclass(frozen=True)
class SceneParams(Validated):
    """Props of the scenes: two surfaces, a box and a barbell (issue 2)."""

    timestep: float = param(
        0.001, "s", "L: 1 kHz controller, one MuJoCo step per control step", lo=1e-5, hi=0.01
    )
    impratio: float = param(
        100.0, "-", "S: near-hard friction cones: a squeezed 2.5 kg box creeps < 0.2 mm/s", lo=1.0
    )
    low_surface_height: float = param(
        0.15, "m", "S: box centre 0.25 m, reachable at the lowest robot height", lo=0.0
    )
    high_surface_height: float = param(
        0.45, "m", "S: box centre 0.55 m, shoulder height at the highest", lo=0.0
    )
    surface_size: tuple = param(
        (0.12, 0.12), "m", "S: top plate of each stand, smaller than the box so it overhangs", lo=0.05
    )
    box_mass: float = param(2.5, "kg", "P: the paper's box", lo=1e-3)
    box_size: float = param(0.2, "m", "S: edge of the cubic box (about 0.2 m)", lo=0.05, hi=0.23)
    box_friction: float = param(
        1.0,
        "-",
        "S: cardboard with a high-friction grip tape; a contact takes the larger of its geoms' (§7)",
        lo=0.0,
    )
    box_torsion: float = param(
        0.002, "m", "S: no more than pad_torsion, so a gripped box pivots to hang under the pads", lo=0.0
    )
    barbell_mass: float = param(2.5, "kg", "P: the paper's barbell", lo=1e-3)
    barbell_width: float = param(
        0.2, "m", "S: outer faces of the plates, squeezed by the pads", lo=0.05, hi=0.23
    )
    plate_radius: float = param(0.07, "m", "S: a small plate", lo=0.01)
    plate_thickness: float = param(0.03, "m", "S: a small plate", lo=0.005)
    bar_radius: float = param(0.012, "m", "S: a thin bar", lo=0.002)
    floor_friction: float = param(
        1.0, "-", "S: rubber wheel on a lab floor; a contact takes the larger of its geoms' (§7)", lo=0.0
    )

    @property
    def plate_mass(self) -> float:
        """Each of the two plates; the bar weighs 10 % of the barbell, kg."""
        return 0.45 * self.barbell_mass

    @property
    def bar_mass(self) -> float:
        return 0.1 * self.barbell_mass


@dataclass(frozen=True)
class PilotParams(Validated):
    """The pilot's body in the HMI (docs/model.md §2-3): a fixed-base inverted pendulum that squats."""

    m_H: float = param(85.0, "kg", "L: pilot mass", lo=1.0)
    h_H_nom: float = param(1.0, "m", "S: ankle to CoM standing, an 1.8 m adult (lab code used 1.2)", lo=0.3)
    h_H_min: float = param(
        0.40, "m", "S: deep squat; Eq. 4 with beta_z = 0.5 maps it to the robot's lowest", lo=0.2
    )
    h_H_max: float = param(1.08, "m", "S: on tiptoe", lo=0.3)
    squat_rate: float = param(0.5, "m/s", "S: a brisk human squat", lo=1e-3)
    p_H_min: float = param(-0.05, "m", "S: centre of pressure at the heels", hi=0.0)
    p_H_max: float = param(0.15, "m", "S: centre of pressure at the toes", lo=0.0)
    lean_limit: float = param(
        math.radians(20.0), "rad", "L: HMI lean workspace (lab code scales speed to 20 deg)", lo=0.01, hi=1.5
    )
    arm_lag: float = param(0.1, "s", "S: first-order lag of the measured arm angles", lo=1e-3)
    grip_lag: float = param(0.05, "s", "S: first-order lag of the grip command", lo=1e-3)
    phi_1_H_range: tuple = param(
        (0.0, math.pi), "rad", "S: human shoulder pitch, arm up to arm down (Eq. 8 convention)"
    )
    phi_2_H_range: tuple = param((-2.6, 0.0), "rad", "S: human elbow, straight to flexed")

    def validate(self) -> None:
        if not self.h_H_min < self.h_H_nom < self.h_H_max:
            raise ValueError(
                f"PilotParams heights must satisfy h_H_min < h_H_nom < h_H_max, got "
                f"{self.h_H_min}, {self.h_H_nom}, {self.h_H_max}"
            )

    @property
    def gamma_H(self) -> float:
        """Scaling gain of dynamic similarity, m_H g (Eq. 12), N."""
        return self.m_H * G


@dataclass(frozen=True)
class HMIParams(Validated):
    """The haptic channel and the pilot's sampling rate (docs/model.md §2)."""

    K_fb: float = param(
        1.0, "-", "P/S: haptic gain F_fb <- K_fb F_fb; 1 is the full moment (~200 N)", lo=0.0, hi=2.0
    )
    F_max: float = param(
        250.0,
        "N",
        "S: largest HMI force (the paper's pilots resisted ~200 N); K_fb = 0 switches haptics off; "
        "at most 5 kN, beyond any waist-worn haptic device",
        lo=1.0,
        hi=5000.0,
    )
    latency: float = param(0.02, "s", "S: one-way latency of the haptic force, 10-30 ms", lo=0.0, hi=0.5)
    pilot_rate: float = param(50.0, "Hz", "S: rate at which the pilot (the policy) acts", lo=1.0, hi=1000.0)


@dataclass(frozen=True)
class MappingParams(Validated):
    """Human-to-robot retargeting (Eqs. 4, 11-13, docs/model.md §4)."""

    beta_z: float = param(
        0.5,
        "-",
        "P: height retargeting gain of Eq. 4; > 0, or the robot's height never moves",
        lo=0.05,
        hi=1.0,
    )
    k_v: float = param(4.3, "(m/s)/rad", "L: velocity mapping, 1.5 m/s at 20 deg", lo=0.0)
    v_max: float = param(1.5, "m/s", "L: saturation of the velocity mapping", lo=0.0)
    v_tau: float = param(0.25, "s", "S: low-pass of the velocity mapping", lo=1e-3)
    F_ff_star: float = param(0.0, "-", "P: passive reference model, F_ff* = 0 (pilots preferred it)")
    switch_time: float = param(
        0.5, "s", "S: Hybrid's bumpless transfer between Velocity and DCM takes this long", lo=1e-3
    )


@dataclass(frozen=True)
class EpisodeParams(Validated):
    """How an episode is scored and when it ends (the reward terms of ``TeleopEnv``)."""

    fall_pitch: float = param(
        math.radians(45.0), "rad", "S: |theta_R| beyond this is a fall, far past any recoverable lean", lo=0.1
    )
    progress_weight: float = param(10.0, "1/m", "S: per metre of the task's distance to its goal closed")
    success_weight: float = param(10.0, "-", "S: once, when the task succeeds")
    hold_weight: float = param(
        0.2,
        "-",
        "S: per step within the goal's tolerances: the hold before success pays as it builds up, so "
        "that holding still is learnt from partial holds, not from the rare complete one",
    )
    fall_weight: float = param(
        -40.0,
        "-",
        "S: once, when the robot falls; more than any progress earns (a task spans at most ~3 m), so "
        "that throwing the robot or the object at the goal never pays",
    )
    drop_weight: float = param(-40.0, "-", "S: once, when the object touches the floor (as fall_weight)")
    effort_weight: float = param(-0.05, "-", "S: per step, times (F_HMI / F_max)^2: the pilot's effort")


PARAMETER_GROUPS: dict[str, type[Validated]] = {
    "robot": RobotParams,
    "control": ControlParams,
    "scene": SceneParams,
    "pilot": PilotParams,
    "hmi": HMIParams,
    "mapping_params": MappingParams,
    "episode": EpisodeParams,
}
"""The environment's parameter objects, by the keyword that takes each (``TeleopEnv(robot=...)``)."""

FIELD_GROUP: dict[str, str] = {
    f.name: group for group, cls in PARAMETER_GROUPS.items() for f in dataclasses.fields(cls)
}
"""Which group each parameter field belongs to: every field is also a keyword of its own."""
assert len(FIELD_GROUP) == sum(len(dataclasses.fields(c)) for c in PARAMETER_GROUPS.values()), (
    "two parameter groups share a field name: a keyword could not tell them apart"
)


def resolve(given: dict[str, Validated | None], fields: dict[str, Any]) -> dict[str, Validated]:
    """Every group's parameter object: the one given (or the defaults) with the keyword ``fields``
    applied. A field set both in a given object and as a keyword, to different values, raises
    ``ValueError`` naming both; an unknown keyword raises ``TypeError`` naming it."""
    unknown = sorted(set(fields) - set(FIELD_GROUP))
    if unknown:
        raise TypeError(f"unknown parameter(s) {unknown}; every field of {list(PARAMETER_GROUPS)} is one")
    out = {}
    for group, cls in PARAMETER_GROUPS.items():
        obj = given.get(group)
        if obj is not None and not isinstance(obj, cls):
            raise TypeError(f"{group} must be a {cls.__name__}, got {type(obj).__name__}")
        mine = {k: v for k, v in fields.items() if FIELD_GROUP[k] == group}
        if obj is None:
            out[group] = cls(**mine)
            continue
        for k, v in mine.items():
            if getattr(obj, k) != v:
                raise ValueError(
                    f"{k}={v!r} disagrees with {group}={cls.__name__}(..., {k}={getattr(obj, k)!r}, ...): "
                    "set it in one place"
                )
        out[group] = obj
    return out


PAYLOAD_RANGE = (0.05, 6.0)
"""kg: the payload masses an environment takes, what the robot's arms and legs can hold (more than
twice the paper's 2.5 kg)."""


def payload_range(payload_mass: Any, default: float) -> tuple[float, float]:
    """(low, high) of the payload mass drawn per episode, kg: ``default`` for None, a number for
    itself, or a (low, high) pair; anything outside ``PAYLOAD_RANGE`` raises ``ValueError``."""
    if payload_mass is None:
        return (default, default)
    pair = payload_mass if isinstance(payload_mass, tuple | list) else (payload_mass, payload_mass)
    if len(pair) != 2:
        raise ValueError(f"payload_mass must be a mass in kg or a (low, high) pair, got {payload_mass!r}")
    for v in pair:
        number = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        if not (number and PAYLOAD_RANGE[0] <= v <= PAYLOAD_RANGE[1]):
            raise ValueError(f"payload_mass must lie in {list(PAYLOAD_RANGE)} kg, got {payload_mass!r}")
    if pair[0] > pair[1]:
        raise ValueError(f"payload_mass range must be (low, high), got {payload_mass!r}")
    return (float(pair[0]), float(pair[1]))


def check_duration(duration: Any) -> float:
    """An episode duration in s: a positive number, or ``math.inf`` for no limit."""
    if isinstance(duration, bool) or not isinstance(duration, int | float) or not duration > 0:
        raise ValueError(f"duration must be a positive number of seconds (or math.inf), got {duration!r}")
    return float(duration)
