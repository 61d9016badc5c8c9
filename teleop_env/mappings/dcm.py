"""DCM dynamic similarity with automatic payload compensation (Eqs. 11-13, docs/model.md §3-4.2).

The robot tracks theta_des = theta* + theta_H and theta_des_dot = theta*_dot + (omega_R / omega_H)
theta_H_dot with its wheel-position gains released, plus the feed-forward cart force

    F_ff = gamma_R (F_ff* + p_H / h_H)                                                   (Eq. 13)

and the pilot feels the DCM error relative to the payload setpoint

    F_fb = gamma_H [(theta_R - theta* - theta_H) + ((theta_R_dot - theta*_dot) / omega_R
                                                    - theta_H_dot / omega_H)]             (Eq. 13)
"""

from __future__ import annotations

import math

from teleop_env.mappings.base import Mapping, omega
from teleop_env.params import G
from teleop_env.records import jit


@jit
def dcm_reference(m, body, state) -> tuple[float, float, float]:
    """(theta_ref, theta_dot_ref, F_ff): the pilot's lean, its rate scaled by omega_R / omega_H, Eq. 13."""
    omega_H = math.sqrt(G / body.h_H)
    theta_dot_ref = omega(state.h_R) / omega_H * body.theta_H_dot
    return body.theta_H, theta_dot_ref, m.gamma_R * (m.F_ff_star + body.p_H / body.h_H)


@jit
def dcm_locomotion(m, body, state, cmd) -> None:
    cmd.theta_ref, cmd.theta_dot_ref, cmd.F_ff = dcm_reference(m, body, state)
    cmd.position_gain = 0.0
    cmd.payload_in_setpoint = m.payload_in_setpoint
    cmd.x_des, cmd.x_dot_des = state.x_R, state.x_R_dot  # unused; keeps a switch bumpless


@jit
def dcm_feedback(m, body, state, ctl) -> float:
    omega_R = omega(state.h_R)
    omega_H = math.sqrt(G / body.h_H)
    return m.gamma_H * (
        (state.theta_R - ctl.theta_star - body.theta_H)
        + ((state.theta_R_dot - ctl.theta_star_dot) / omega_R - body.theta_H_dot / omega_H)
    )


class DCMMapping(Mapping):
    name = "DCM"
    locomotion_kernel = dcm_locomotion
    feedback_kernel = dcm_feedback

    dcm_weight: float = 1.0
