"""The pilot's body in the HMI (model.md §3): a fixed-base inverted pendulum driven by the centre
of pressure and pushed by the haptic force, a squat, two arm angles and a grip, integrated at 1 kHz.

    theta_H'' = omega_H^2 (theta_H - p_H / h_H) + F_HMI / (m_H h_H),   omega_H = sqrt(g / h_H)
    xi_H = theta_H + theta_H' / omega_H

F_HMI > 0 pushes the pilot forward. The HMI's lean workspace is a stiff stop at +/-lean_limit: the
pilot's lean cannot pass it, and the time spent against it is counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from teleop_env.params import G, PilotParams


@dataclass
class HMICommand:
    """What the pilot does, in physical units (the de-normalised action)."""

    p_H: float = 0.0  # m, centre of pressure, bounded by the feet
    h_H_target: float = 1.0  # m, the height the pilot squats to
    phi_1: float = math.pi  # rad, shoulder pitch (Eq. 8 convention)
    phi_2: float = -0.7  # rad, elbow
    grip: float = 0.0  # 0 open .. 1 squeeze
    trigger_right: bool = False  # select the DCM mapping (Hybrid)
    trigger_left: bool = False  # payload compensation on


class PilotBody:
    """State of the pilot's body. Call :meth:`step` once per 1 ms with the command and the force."""

    def __init__(self, params: PilotParams, dt: float) -> None:
        self.p = params
        self.dt = dt
        self.reset()

    def reset(self, theta_H: float = 0.0, phi_1: float = math.pi, phi_2: float = -0.7) -> None:
        p = self.p
        self.theta_H = theta_H
        self.theta_H_dot = 0.0
        self.h_H = p.h_H_nom
        self.h_H_dot = 0.0
        self.p_H = 0.0
        self.phi_1, self.phi_2 = phi_1, phi_2
        self.phi_1_dot = self.phi_2_dot = 0.0
        self.grip = 0.0
        self.F_hmi = 0.0
        self.at_limit = False

    @property
    def omega_H(self) -> float:
        return math.sqrt(G / self.h_H)

    @property
    def xi_H(self) -> float:
        return self.theta_H + self.theta_H_dot / self.omega_H

    def step(self, cmd: HMICommand, F_hmi: float) -> None:
        p, dt = self.p, self.dt
        self.p_H = min(max(cmd.p_H, p.p_H_min), p.p_H_max)
        self.F_hmi = F_hmi
        # Squat: rate-limited towards the target height.
        target = min(max(cmd.h_H_target, p.h_H_min), p.h_H_max)
        dh = min(max(target - self.h_H, -p.squat_rate * dt), p.squat_rate * dt)
        self.h_H += dh
        self.h_H_dot = dh / dt
        # Lean: semi-implicit Euler of the linearised pendulum, then the workspace stop.
        h = self.h_H
        acc = G / h * (self.theta_H - self.p_H / h) + F_hmi / (p.m_H * h)
        self.theta_H_dot += acc * dt
        self.theta_H += self.theta_H_dot * dt
        lim = p.lean_limit
        self.at_limit = False
        if self.theta_H >= lim:
            self.theta_H, self.at_limit = lim, True
            self.theta_H_dot = min(self.theta_H_dot, 0.0)
        elif self.theta_H <= -lim:
            self.theta_H, self.at_limit = -lim, True
            self.theta_H_dot = max(self.theta_H_dot, 0.0)
        # Arms and grip: first-order lags.
        a = dt / p.arm_lag
        d1 = a * (cmd.phi_1 - self.phi_1)
        d2 = a * (cmd.phi_2 - self.phi_2)
        self.phi_1 += d1
        self.phi_2 += d2
        self.phi_1_dot, self.phi_2_dot = d1 / dt, d2 / dt
        self.grip += dt / p.grip_lag * (cmd.grip - self.grip)
