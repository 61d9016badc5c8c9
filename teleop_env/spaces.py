"""One declaration of every vector the environment exchanges: names, units, ranges, meaning.

The action, the observation, the ``info`` signals and the environment state (the object and the
target, in datasets and LeRobot) are declared here once; the environment fills each vector by
name from its signals, and the Gymnasium spaces, the docstring tables, the pilots' accessors and
the dataset features all derive from these tuples. Reordering a tuple reorders every consumer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleop_env.params import PilotParams


@dataclass(frozen=True)
class Field:
    name: str
    unit: str
    low: float
    high: float
    doc: str


def action_fields(p: PilotParams) -> tuple[Field, ...]:
    """The HMI command. The action is normalised: -1 maps to ``low`` and +1 to ``high``."""
    lo1, hi1 = p.phi_1_H_range
    lo2, hi2 = p.phi_2_H_range
    return (
        Field("p_H", "m", p.p_H_min, p.p_H_max, "centre of pressure, heels to toes"),
        Field("h_H", "m", p.h_H_min, p.h_H_max, "squat: the CoM height the pilot moves to"),
        Field("phi_1", "rad", lo1, hi1, "shoulder pitch, 0 arm up, pi/2 forward, pi down"),
        Field("phi_2", "rad", lo2, hi2, "elbow, negative flexes the forearm forward"),
        Field("grip", "-", 0.0, 1.0, "squeeze of the hands"),
        Field("trigger_right", "-", 0.0, 1.0, "> 0.5 pressed: DCM mapping (Hybrid IDs only)"),
        Field("trigger_left", "-", 0.0, 1.0, "> 0.5 pressed: payload compensation on"),
    )


INF = math.inf

SIGNAL_FIELDS: tuple[Field, ...] = (
    Field("time", "s", 0.0, INF, "simulated time since the reset"),
    Field("theta_H", "rad", -INF, INF, "pilot lean, ankle to CoM (> 0 forward)"),
    Field("theta_H_dot", "rad/s", -INF, INF, "pilot lean rate"),
    Field("xi_H", "rad", -INF, INF, "pilot DCM, theta_H + theta_H_dot / omega_H"),
    Field("p_H", "m", -INF, INF, "pilot centre of pressure"),
    Field("h_H", "m", -INF, INF, "pilot CoM height (squat)"),
    Field("phi_1_H", "rad", -INF, INF, "pilot shoulder pitch"),
    Field("phi_2_H", "rad", -INF, INF, "pilot elbow"),
    Field("grip_H", "-", -INF, INF, "pilot grip, 0..1"),
    Field("lean_at_limit", "-", 0.0, 1.0, "the pilot leans against the workspace stop"),
    Field("F_hmi", "N", -INF, INF, "haptic force on the pilot's waist, > 0 pushes forward"),
    Field("theta_R", "rad", -INF, INF, "robot pitch (IMU)"),
    Field("theta_R_dot", "rad/s", -INF, INF, "robot pitch rate"),
    Field("xi_R", "rad", -INF, INF, "robot DCM, theta_R + theta_R_dot / omega_R"),
    Field("theta_star", "rad", -INF, INF, "theta*, the pitch setpoint tracked (Manual: without the payload)"),
    Field("theta_eq", "rad", -INF, INF, "pitch that balances robot and payload (Eqs. 7-10), tracked or not"),
    Field("xi_R_star", "rad", -INF, INF, "DCM of theta_eq, theta_eq + theta_eq_dot / omega_R"),
    Field("x_R", "m", -INF, INF, "robot position (wheel odometry)"),
    Field("x_R_dot", "m/s", -INF, INF, "robot base speed"),
    Field("h_R", "m", -INF, INF, "robot CoM height above the axle"),
    Field("h_R_des", "m", -INF, INF, "robot height reference (Eq. 4)"),
    Field("F_ff", "N", -INF, INF, "feed-forward cart force (Eq. 13)"),
    Field("hand_obj_dx", "m", -INF, INF, "object minus hands, forward"),
    Field("hand_obj_dz", "m", -INF, INF, "object minus hands, up"),
    Field("obj_target_dx", "m", -INF, INF, "target minus object (Carry: target minus robot), forward"),
    Field("obj_target_dz", "m", -INF, INF, "target minus object (Carry: target minus robot height), up"),
    Field("grasped", "-", 0.0, 1.0, "both pads squeeze the object"),
    Field("compensation", "-", 0.0, 1.0, "payload compensation level alpha, ramps 0..1"),
    Field("dcm_weight", "-", 0.0, 1.0, "how much the DCM law drives locomotion (Hybrid: 0..1)"),
    Field("payload_mass", "kg", 0.0, INF, "the object's mass this episode"),
    Field("is_success", "-", 0.0, 1.0, "the task has succeeded"),
    Field("fell", "-", 0.0, 1.0, "the robot has fallen (|theta_R| > fall_pitch, torso down, blow-up)"),
    Field("dropped", "-", 0.0, 1.0, "the object has touched the floor"),
)
"""The physical signals in ``info`` at every step (SI units); the observation is a subset."""

STEP_FIELDS: tuple[Field, ...] = (
    Field("sim_unstable", "-", 0.0, 1.0, "MuJoCo blew up in this step (the episode ends as a fall)"),
    Field("mujoco_warnings", "-", 0.0, INF, "dict: MuJoCo's warning counts since the reset, by kind"),
    Field("actions_clipped", "-", 0.0, 7.0, "action entries outside [-1, 1] in this step"),
    Field("actions_clipped_total", "-", 0.0, INF, "the same, summed since the reset"),
    Field("reward_terms", "-", -INF, INF, "dict: the reward's terms by name; their sum is the reward"),
    Field("episode_metrics", "-", -INF, INF, "dict, at termination only: teleop_env.metrics.METRIC_NAMES"),
)
"""The bookkeeping in ``info`` besides the signals."""

ENVIRONMENT_STATE_FIELDS: tuple[Field, ...] = (
    Field("obj_x", "m", -INF, INF, "object CoM, world x"),
    Field("obj_y", "m", -INF, INF, "object CoM, world y"),
    Field("obj_z", "m", -INF, INF, "object CoM, world z"),
    Field("obj_qw", "-", -1.0, 1.0, "object orientation quaternion, w"),
    Field("obj_qx", "-", -1.0, 1.0, "object orientation quaternion, x"),
    Field("obj_qy", "-", -1.0, 1.0, "object orientation quaternion, y"),
    Field("obj_qz", "-", -1.0, 1.0, "object orientation quaternion, z"),
    Field("target_dx", "m", -INF, INF, "target minus object, forward"),
    Field("target_dz", "m", -INF, INF, "target minus object, up"),
)
"""Where the object and its target are (LeRobot's ``observation.environment_state``)."""

_SIGNALS = {f.name: f for f in SIGNAL_FIELDS}
OBSERVATION_FIELDS: tuple[Field, ...] = tuple(
    _SIGNALS[name]
    for name in (
        "theta_H", "theta_H_dot", "p_H", "h_H", "phi_1_H", "phi_2_H", "grip_H", "F_hmi",
        "lean_at_limit", "theta_R", "theta_R_dot", "x_R_dot", "h_R", "hand_obj_dx", "hand_obj_dz",
        "obj_target_dx", "obj_target_dz", "grasped", "compensation", "dcm_weight",
    )
)
"""What the pilot perceives: signals, in this order."""

ACTION_SIZE = len(action_fields(PilotParams()))
OBSERVATION_SIZE = len(OBSERVATION_FIELDS)


def names(fields: tuple[Field, ...]) -> list[str]:
    return [f.name for f in fields]


def box_of(fields: tuple[Field, ...], normalised: bool = False):
    """A Gymnasium Box for the fields: [-1, 1] if ``normalised``, else their physical ranges."""
    from gymnasium import spaces

    n = len(fields)
    if normalised:
        return spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
    low = np.array([f.low for f in fields], dtype=np.float32)
    high = np.array([f.high for f in fields], dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32)


def table(fields: tuple[Field, ...], normalised: bool = False) -> str:
    """A reStructuredText-style table of the fields, for docstrings."""
    rows = [f"| {'#':>2} | {'name':<15} | {'unit':<6} | {'range':<22} | meaning"]
    for i, f in enumerate(fields):
        rng = f"[{f.low:.3g}, {f.high:.3g}]" if math.isfinite(f.low) else "(-inf, inf)"
        if normalised:
            rng = f"[-1,1] -> {rng}"
        rows.append(f"| {i:>2} | {f.name:<15} | {f.unit:<6} | {rng:<22} | {f.doc}")
    return "\n".join(rows)
