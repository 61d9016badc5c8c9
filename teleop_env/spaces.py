"""One declaration of the action and observation fields: names, units, ranges, meaning.

The Gymnasium spaces, the environment's docstring tables, the pilots' accessors and (later) the
dataset features are all derived from these tuples.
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

OBSERVATION_FIELDS: tuple[Field, ...] = (
    Field("theta_H", "rad", -INF, INF, "pilot lean, ankle to CoM"),
    Field("theta_H_dot", "rad/s", -INF, INF, "pilot lean rate"),
    Field("p_H", "m", -INF, INF, "pilot centre of pressure"),
    Field("h_H", "m", -INF, INF, "pilot CoM height (squat)"),
    Field("phi_1_H", "rad", -INF, INF, "pilot shoulder pitch"),
    Field("phi_2_H", "rad", -INF, INF, "pilot elbow"),
    Field("grip_H", "-", -INF, INF, "pilot grip, 0..1"),
    Field("F_hmi", "N", -INF, INF, "haptic force on the pilot's waist, > 0 pushes forward"),
    Field("lean_at_limit", "-", 0.0, 1.0, "1 while the pilot leans against the workspace stop"),
    Field("theta_R", "rad", -INF, INF, "robot pitch (from its IMU)"),
    Field("theta_R_dot", "rad/s", -INF, INF, "robot pitch rate"),
    Field("x_R_dot", "m/s", -INF, INF, "robot base speed"),
    Field("h_R", "m", -INF, INF, "robot CoM height above the axle"),
    Field("hand_obj_dx", "m", -INF, INF, "object minus hands, forward"),
    Field("hand_obj_dz", "m", -INF, INF, "object minus hands, up"),
    Field("obj_target_dx", "m", -INF, INF, "target minus object (Carry: target minus robot), forward"),
    Field("obj_target_dz", "m", -INF, INF, "target minus object (Carry: target minus robot height), up"),
    Field("grasped", "-", 0.0, 1.0, "1 while both pads squeeze the object"),
    Field("compensation", "-", 0.0, 1.0, "payload compensation level, ramps 0..1"),
    Field("dcm_active", "-", 0.0, 1.0, "how much the DCM law drives locomotion (Hybrid: 0..1)"),
)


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
