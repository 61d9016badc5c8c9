"""The pilot's body in the HMI (docs/model.md §3): a fixed-base inverted pendulum driven by the centre
of pressure and pushed by the haptic force, a squat, two arm angles and a grip, integrated at 1 kHz.

    theta_H'' = omega_H^2 (theta_H - p_H / h_H) + F_HMI / (m_H h_H),   omega_H = sqrt(g / h_H)
    xi_H = theta_H + theta_H' / omega_H

F_HMI > 0 pushes the pilot forward. The HMI's lean workspace is a stiff stop at +/-lean_limit: the
pilot's lean cannot pass it, and the time spent against it is counted.
"""

from __future__ import annotations

import math

from teleop_env.params import G, PilotParams
from teleop_env.records import Record, jit


class HMICommand(Record):
    """What the pilot does, in physical units (the de-normalised action)."""

    p_H: float = 0.0  # m, centre of pressure, bounded by the feet
    h_H_target: float = 1.0  # m, the height the pilot squats to
    phi_1: float = math.pi  # rad, shoulder pitch (Eq. 8 convention)
    phi_2: float = -0.7  # rad, elbow
    grip: float = 0.0  # 0 open .. 1 squeeze
    trigger_right: bool = False  # select the DCM mapping (Hybrid)
    trigger_left: bool = False  # payload compensation on


class PilotBody(Record):
    """State of the pilot's body. Call :meth:`step` once per 1 ms with the command and the force."""

    # The parameters the 1 kHz step needs (``p`` holds them all).
    dt: float  # s
    m_H: float  # kg
    h_H_nom: float  # m
    h_H_min: float  # m
    h_H_max: float  # m
    squat_rate: float  # m/s
    p_H_min: float  # m
    p_H_max: float  # m
    lean_limit: float  # rad
    arm_lag: float  # s
    grip_lag: float  # s
    # The state.
    theta_H: float = 0.0  # rad, lean (> 0 forward)
    theta_H_dot: float = 0.0  # rad/s
    h_H: float = 1.0  # m, CoM height
    h_H_dot: float = 0.0  # m/s
    p_H: float = 0.0  # m, centre of pressure applied
    phi_1: float = math.pi  # rad, shoulder pitch
    phi_2: float = -0.7  # rad, elbow
    phi_1_dot: float = 0.0  # rad/s
    phi_2_dot: float = 0.0  # rad/s
    grip: float = 0.0  # 0 open .. 1 squeeze
    F_hmi: float = 0.0  # N, the haptic force felt in the last step
    at_limit: bool = False  # the lean is against the workspace stop

    def __init__(self, params: PilotParams, dt: float) -> None:
        names = ("m_H", "h_H_nom", "h_H_min", "h_H_max", "squat_rate", "p_H_min", "p_H_max")
        names += ("lean_limit", "arm_lag", "grip_lag")
        super().__init__(dt=dt, **{n: getattr(params, n) for n in names})
        self.p = params
        self.reset()

    def reset(self, theta_H: float = 0.0, phi_1: float = math.pi, phi_2: float = -0.7) -> None:
        self.theta_H, self.theta_H_dot = theta_H, 0.0
        self.h_H, self.h_H_dot = self.p.h_H_nom, 0.0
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
        step_body(self.array, cmd.array, F_hmi)


@jit
def step_body(body, cmd, F_hmi: float) -> None:
    """One step of :class:`PilotBody` (its ``array``) under an :class:`HMICommand` and F_HMI (N)."""
    b, c = body[0], cmd[0]
    dt = b.dt
    b.p_H = min(max(c.p_H, b.p_H_min), b.p_H_max)
    b.F_hmi = F_hmi
    # Squat: rate-limited towards the target height.
    target = min(max(c.h_H_target, b.h_H_min), b.h_H_max)
    dh = min(max(target - b.h_H, -b.squat_rate * dt), b.squat_rate * dt)
    b.h_H += dh
    b.h_H_dot = dh / dt
    # Lean: semi-implicit Euler of the linearised pendulum, then the workspace stop.
    h = b.h_H
    acc = G / h * (b.theta_H - b.p_H / h) + F_hmi / (b.m_H * h)
    b.theta_H_dot += acc * dt
    b.theta_H += b.theta_H_dot * dt
    lim = b.lean_limit
    b.at_limit = False
    if b.theta_H >= lim:
        b.theta_H, b.at_limit = lim, True
        b.theta_H_dot = min(b.theta_H_dot, 0.0)
    elif b.theta_H <= -lim:
        b.theta_H, b.at_limit = -lim, True
        b.theta_H_dot = max(b.theta_H_dot, 0.0)
    # Arms and grip: first-order lags.
    a = dt / b.arm_lag
    d1 = a * (c.phi_1 - b.phi_1)
    d2 = a * (c.phi_2 - b.phi_2)
    b.phi_1 += d1
    b.phi_2 += d2
    b.phi_1_dot, b.phi_2_dot = d1 / dt, d2 / dt
    b.grip += dt / b.grip_lag * (c.grip - b.grip)
