"""Shared fixtures: one simulated robot per test module (building the model takes ~50 ms)."""

from __future__ import annotations

import math
import os

# Offscreen rendering without a GPU, and no Hub: set before mujoco or lerobot are imported.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

import numpy as np
import pytest

from teleop_env.robot.sim import RobotSim


@pytest.fixture(scope="module")
def sim() -> RobotSim:
    return RobotSim()


def box_to_hands(sim: RobotSim) -> float:
    """Distance from the box's centre to where it hangs when gripped (grip_above under the hands), m."""
    grip = sim.hands_centre() - (0.0, 0.0, sim.robot.grip_above)
    return float(np.linalg.norm(sim.data.xpos[sim.box_id] - grip))


def run(sim: RobotSim, seconds: float) -> dict[str, float]:
    """Step the closed loop for some seconds; the largest |pitch| and |x| excursion it saw."""
    n = round(seconds / sim.model.opt.timestep)
    x0 = sim.axle_position()[0]
    peak_pitch = peak_dx = 0.0
    for _ in range(n):
        sim.step()
        peak_pitch = max(peak_pitch, abs(sim.true_pitch()))
        peak_dx = max(peak_dx, abs(sim.axle_position()[0] - x0))
    return {"peak_pitch_deg": math.degrees(peak_pitch), "peak_dx": peak_dx}
