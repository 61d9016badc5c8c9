"""Manual mapping (docs/model.md §4.3): the DCM mapping without payload compensation. The robot's
setpoint theta* balances only its own body and arms (the paper's theta* = 0 for massless arms; ours
have mass, and balancing them is the robot's business, not the pilot's); the robot does not lean for
the payload, whose moment the pilot feels as an equivalent force and must lean back against:

    F_fb = F_fb^DCM(theta* = 0) + (gamma_H / gamma_R) M_ext^y / h_R,   M_ext^y = m_c g x_ee

with x_ee of Eq. 8 at the upright linearisation point (theta = 0), switched on with the
compensation trigger. Deviation from the paper (which estimates M_ext^y from the known mass):
m_c is the weight the hands measurably carry (the robot-object contact forces, the
controller's ``carried``), not the a-priori mass: the push comes as the robot takes the weight
off its stand, not when the hands close on it, so that a pilot can lift by leaning back as the
load comes on (with the a-priori mass, 200 N would push them while the robot still carries
nothing). 2.5 kg held at full reach (L_1 + L_2 = 0.41 m) gives 180-200 N (h_R 0.40-0.36 m), the
force the paper's pilots resisted.
"""

from __future__ import annotations

from teleop_env.mappings.dcm import DCMMapping, dcm_feedback
from teleop_env.params import G
from teleop_env.records import jit
from teleop_env.robot.payload import hands_in_body


@jit
def payload_force(m, state, ctl) -> float:
    """(gamma_H / gamma_R) M_ext^y / h_R, N: M_ext^y the moment about the axle of the weight the
    hands carry, its lever x_ee of Eq. 8 at the upright linearisation point (theta = 0)."""
    ap = state.arm_pos
    x_ee = hands_in_body(ctl, state.h_R, 0.5 * (ap[0] + ap[3]), 0.5 * (ap[2] + ap[5]))[0]
    M_ext = ctl.alpha * ctl.carried * G * x_ee
    return m.gamma_H / m.gamma_R * M_ext / state.h_R


@jit
def manual_feedback(m, body, state, ctl) -> float:
    return dcm_feedback(m, body, state, ctl) + payload_force(m, state, ctl)


class ManualMapping(DCMMapping):
    name = "Manual"
    feedback_kernel = manual_feedback

    payload_in_setpoint: bool = False  # theta* leaves the payload to the pilot
