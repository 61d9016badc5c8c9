"""Velocity mapping (the baseline, docs/model.md §4.1): the pilot's lean commands the base velocity,
x_R_des_dot = k_v theta_H, low-pass filtered and saturated; the robot compensates the payload by
itself (theta_des = theta*); locomotion haptics are neutral."""

from __future__ import annotations

from teleop_env.mappings.base import Mapping
from teleop_env.records import jit
from teleop_env.robot.controller import RobotState


@jit
def velocity_reset(m, state) -> None:
    """Restart the velocity reference (``v``, ``x``) from the robot's speed and position."""
    m.v = state.x_R_dot
    m.x = state.x_R


@jit
def velocity_locomotion(m, body, state, cmd) -> None:
    v_raw = min(max(m.k_v * body.theta_H, -m.v_max), m.v_max)
    m.v += m.dt / m.v_tau * (v_raw - m.v)
    m.x += m.v * m.dt
    cmd.x_des, cmd.x_dot_des = m.x, m.v
    cmd.theta_ref = cmd.theta_dot_ref = cmd.F_ff = 0.0
    cmd.position_gain = 1.0
    cmd.payload_in_setpoint = True


@jit
def no_feedback(m, body, state, ctl) -> float:
    return 0.0


class VelocityMapping(Mapping):
    name = "Velocity"
    lean_sets = "speed"
    locomotion_kernel = velocity_locomotion
    feedback_kernel = no_feedback

    v: float = 0.0  # m/s, the filtered velocity reference
    x: float = 0.0  # m, its integral

    def reset(self, state: RobotState) -> None:
        velocity_reset(self.array[0], state.array[0])
