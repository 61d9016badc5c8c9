"""Manual mapping (model.md §4.3): the DCM mapping without payload compensation. The robot's
setpoint theta* balances only its own body and arms (model.md writes theta* = 0; our arms have
mass, and balancing them is the robot's business, not the pilot's); the robot does not lean for
the payload, whose moment the pilot feels as an equivalent force and must lean back against:

    F_fb = F_fb^DCM(theta* = 0) + (gamma_H / gamma_R) M_ext^y / h_R,   M_ext^y = m_obj g x_ee

with x_ee of Eq. 8 at the upright linearisation point (theta = 0) and m_obj the known mass, ramped
in with the compensation switch like theta* is in the DCM mapping. 2.5 kg held 0.45 m out gives
about 200 N, the force the paper's pilots resisted.
"""

from __future__ import annotations

import math

from teleop_env.mappings.base import MANUAL
from teleop_env.mappings.dcm import DCMMapping, dcm_feedback
from teleop_env.params import G
from teleop_env.records import jit


@jit
def payload_force(m, state, ctl) -> float:
    """(gamma_H / gamma_R) M_ext^y / h_R, N."""
    ap = state.arm_pos
    phi_1, phi_2 = 0.5 * (ap[0] + ap[3]), 0.5 * (ap[2] + ap[5])
    x_ee = m.L_1 * math.sin(phi_1) + m.L_2 * math.sin(phi_1 + phi_2)
    M_ext = ctl.alpha * ctl.payload_estimate * G * x_ee
    return m.gamma_H / m.gamma_R * M_ext / state.h_R


@jit
def manual_feedback(m, body, state, ctl) -> float:
    return dcm_feedback(m, body, state, ctl) + payload_force(m, state, ctl)


class ManualMapping(DCMMapping):
    name = "Manual"
    kind: int = MANUAL
    payload_in_setpoint: bool = False  # theta* leaves the payload to the pilot
    feedback_kernel = staticmethod(manual_feedback)
