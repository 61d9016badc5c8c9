"""Episode metrics computed from the per-step signals, the same way for every mapping.

``EpisodeLog`` collects one row per pilot step (plus within-step peaks and sums from the 1 kHz loop);
:func:`episode_metrics` turns it into the scalar metrics returned in ``info["episode_metrics"]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

METRIC_NAMES = (
    "success",
    "completion_time",
    "dcm_rmse",
    "F_hmi_peak",
    "F_hmi_rms",
    "haptic_impulse",
    "theta_H_max",
    "lean_limit_time",
    "theta_R_max",
    "fell",
    "dropped",
    "wheel_saturation",
    "placement_error",
    "duration",
)
"""Units: -, s, rad, N, N, N s, rad, s, rad, -, -, fraction of time, m, s."""

PROPORTIONS = ("success", "fell", "dropped")
"""The metrics that are 0 or 1 per episode: their mean over episodes is a proportion."""

DOMAINS: dict[str, tuple[float, float]] = {
    name: (0.0, 1.0) if name in (*PROPORTIONS, "wheel_saturation") else (0.0, math.inf)
    for name in METRIC_NAMES
}
"""The range every metric's value (and so its mean) lies in: all are counts, fractions, magnitudes
or durations. Confidence intervals are kept inside it."""


@dataclass
class EpisodeLog:
    """Per-pilot-step signals. ``dcm_error`` is xi_R - xi_R* - xi_H (rad)."""

    dt: float
    dcm_error: list[float] = field(default_factory=list)
    theta_H: list[float] = field(default_factory=list)
    theta_R: list[float] = field(default_factory=list)
    F_peak: list[float] = field(default_factory=list)  # largest |F_HMI| within the step, N
    F_sq: list[float] = field(default_factory=list)  # mean of F_HMI^2 within the step, N^2
    F_abs: list[float] = field(default_factory=list)  # mean of |F_HMI| within the step, N
    at_limit: list[float] = field(default_factory=list)  # fraction of the step against the stop
    saturated: list[float] = field(default_factory=list)  # fraction of the step a wheel saturates

    def append(self, **row: float) -> None:
        for k, v in row.items():
            getattr(self, k).append(v)


def episode_metrics(
    log: EpisodeLog,
    success: bool,
    success_time: float | None,
    fell: bool,
    dropped: bool,
    placement_error: float,
) -> dict[str, float]:
    """The scalar metrics of one episode (see ``METRIC_NAMES`` for their units)."""
    n = len(log.theta_H)
    duration = n * log.dt
    if n == 0:
        raise ValueError("episode_metrics needs at least one step")
    dcm = np.asarray(log.dcm_error)
    return {
        "success": float(success),
        "completion_time": float(success_time) if success_time is not None else math.nan,
        "dcm_rmse": float(np.sqrt(np.mean(dcm**2))),
        "F_hmi_peak": float(np.max(log.F_peak)),
        "F_hmi_rms": float(np.sqrt(np.mean(log.F_sq))),
        "haptic_impulse": float(np.sum(log.F_abs) * log.dt),
        "theta_H_max": float(np.max(np.abs(log.theta_H))),
        "lean_limit_time": float(np.sum(log.at_limit) * log.dt),
        "theta_R_max": float(np.max(np.abs(log.theta_R))),
        "fell": float(fell),
        "dropped": float(dropped),
        "wheel_saturation": float(np.mean(log.saturated)),
        "placement_error": float(placement_error),
        "duration": float(duration),
    }
