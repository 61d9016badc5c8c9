"""Hybrid mapping: the pilot's right trigger switches between the Velocity and the DCM mapping at
any time, the switch the paper's results point to (pilots used the velocity mapping to grasp and
release, the DCM mapping to move) but that it did not build.

The transfer is bumpless: the DCM weight (0 Velocity, 1 DCM) moves at 1 / ``switch_time`` per
second, and the robot's reference and the haptic force are the two mappings' blended by it, so
neither jumps. The velocity mapping restarts from the robot's position and speed when the weight
leaves 1, and the wheel-position gains fade in and out with 1 - weight.
"""

from __future__ import annotations

from teleop_env.mappings.dcm import dcm_feedback, dcm_reference
from teleop_env.mappings.velocity import VelocityMapping, velocity_locomotion, velocity_reset
from teleop_env.records import jit
from teleop_env.robot.controller import RobotState


@jit
def hybrid_switch(m, hmi, state) -> None:
    """Move the DCM weight towards the mapping the right trigger selects (once per 1 ms, before the
    command)."""
    step = m.dt / m.switch_time
    was_dcm = m.dcm_weight >= 1.0
    m.dcm_weight = min(1.0, m.dcm_weight + step) if hmi.trigger_right else max(0.0, m.dcm_weight - step)
    if was_dcm and m.dcm_weight < 1.0:
        velocity_reset(m, state)  # restart the velocity reference where the robot is


@jit
def hybrid_locomotion(m, body, state, cmd) -> None:
    w = m.dcm_weight
    velocity_locomotion(m, body, state, cmd)
    if w <= 0.0:
        return
    if w < 1.0:  # keep the velocity mapping's reference following the robot
        m.x = (1.0 - w) * m.x + w * state.x_R
    theta_ref, theta_dot_ref, F_ff = dcm_reference(m, body, state)
    cmd.theta_ref = w * theta_ref
    cmd.theta_dot_ref = w * theta_dot_ref
    cmd.F_ff = w * F_ff
    cmd.position_gain = 1.0 - w


@jit
def hybrid_feedback(m, body, state, ctl) -> float:
    return m.dcm_weight * dcm_feedback(m, body, state, ctl) if m.dcm_weight > 0.0 else 0.0


class HybridMapping(VelocityMapping):
    name = "Hybrid"
    lean_sets = "speed"  # until the pilot switches: then ``dcm_weight`` says how much it pitches
    switchable = True
    switch_kernel = hybrid_switch
    locomotion_kernel = hybrid_locomotion
    feedback_kernel = hybrid_feedback

    def reset(self, state: RobotState) -> None:
        velocity_reset(self.array[0], state.array[0])
        self.dcm_weight = 0.0  # starts in the velocity mapping
