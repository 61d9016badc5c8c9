"""Hand-made records for driving one mapping's laws on the Python path (no environment, no physics),
and the DCM haptic law written out again, independently of the code, for the expected values."""

from __future__ import annotations

import math

from teleop_env.hmi import HMICommand, PilotBody
from teleop_env.mappings import MAPPINGS, Mapping
from teleop_env.params import G, MappingParams, PilotParams, RobotParams
from teleop_env.robot.controller import RobotCommand, RobotState

DT = 0.001
M_H, M_R = PilotParams().m_H, RobotParams().m_R
GAMMA_H = M_H * G  # 833.85 N/rad
GAMMA_R = M_R * G  # 116.74 N/rad


def make(name: str, mp: MappingParams | None = None, robot: RobotParams | None = None,
         pilot: PilotParams | None = None) -> Mapping:  # fmt: skip
    return MAPPINGS[name](robot or RobotParams(), pilot or PilotParams(), mp or MappingParams(), dt=DT)


def pilot_body(theta_H=0.0, theta_H_dot=0.0, h_H=1.0, p_H=0.0, phi_1=math.pi, phi_2=-0.7, grip=0.0):
    b = PilotBody(PilotParams(), DT)
    b.theta_H, b.theta_H_dot, b.h_H, b.p_H = theta_H, theta_H_dot, h_H, p_H
    b.phi_1, b.phi_2, b.grip = phi_1, phi_2, grip
    return b


def robot_state(x_R=0.0, x_R_dot=0.0, theta_R=0.0, theta_R_dot=0.0, h_R=0.40, arms=(math.pi, -0.7)):
    """A state estimate; ``arms`` is (phi_1, phi_2) of both arms, or ((left), (right))."""
    s = RobotState()
    s.x_R, s.x_R_dot, s.theta_R, s.theta_R_dot, s.h_R = x_R, x_R_dot, theta_R, theta_R_dot, h_R
    left, right = arms if isinstance(arms[0], tuple) else (arms, arms)
    s.arm_pos = (left[0], 0.1, left[1], right[0], -0.1, right[1])  # shoulder pitch, roll, elbow
    return s


def command(m: Mapping, body: PilotBody, state: RobotState, hmi: HMICommand | None = None,
            compensate: bool = False, payload_mass: float = 0.0,
            cmd: RobotCommand | None = None) -> RobotCommand:  # fmt: skip
    """One 1 ms step of the mapping: the command it fills (a new one unless ``cmd`` is given)."""
    cmd = RobotCommand(h_des=0.4) if cmd is None else cmd
    m.command(body, hmi or HMICommand(), state, compensate=compensate, payload_mass=payload_mass, cmd=cmd)
    return cmd


def set_setpoint(ctl, theta_star=0.0, theta_star_dot=0.0, alpha=0.0, carried=0.0) -> None:
    ctl.theta_star, ctl.theta_star_dot, ctl.alpha, ctl.carried = theta_star, theta_star_dot, alpha, carried


def dcm_law(theta_R, theta_R_dot, theta_star, theta_star_dot, theta_H, theta_H_dot, h_R, h_H) -> float:
    """F_fb of Eq. 13 as gamma_H [(xi_R - xi_R*) - xi_H], the DCMs written out (docs/model.md §3.7)."""
    w_R, w_H = math.sqrt(G / h_R), math.sqrt(G / h_H)
    xi_R = theta_R + theta_R_dot / w_R
    xi_R_star = theta_star + theta_star_dot / w_R
    xi_H = theta_H + theta_H_dot / w_H
    return GAMMA_H * ((xi_R - xi_R_star) - xi_H)
