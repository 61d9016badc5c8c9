"""What a learned pilot acts with, and the postural reflex that holds a pilot's body up.

A person in the HMI does not balance their own body by deliberate choice: a postural reflex moves
their centre of pressure to hold the lean they intend. :func:`cop_reflex` is that reflex (the
scripted pilot's too). :class:`PilotActions` lets a learned pilot act as a person does, choosing the
lean (``theta_tgt``) and leaving the centre of pressure to the reflex, and holds the HMI fields a
task does not need learnt at fixed values (in Carry the box is already held: arms and grip stay).
A task's training config (``teleop_env/tasks/configs``) says which: ``"pilot_actions": {"reflex":
true, "fixed": {"grip": 1.0, ...}}``. :class:`PilotActionWrapper` trains with it, and a trained
pilot's ``act`` applies it again.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from teleop_env.params import G
from teleop_env.spaces import action_fields

REFLEX_KP, REFLEX_KD = 0.5, 1.5  # lean and lean-rate gains: stable with up to ~100 ms of delay


def felt_force(F_slow: float | None, F: float, dt: float, tau: float) -> float:
    """The haptic force as a pilot feels it: first-order low-pass with time constant tau (s),
    starting at the first force felt."""
    return F if F_slow is None else F_slow + dt / tau * (F - F_slow)


def cop_reflex(
    theta_H: float, theta_H_dot: float, h_H: float, F: float, theta_tgt: float, m_H: float
) -> float:
    """The centre of pressure (m) that holds the lean at ``theta_tgt`` against the force F (N):

    p_H = h_H [theta_H + F / (m_H g) + k_p (theta_H - theta_tgt) + k_d theta_H_dot / omega_H]."""
    omega = math.sqrt(G / h_H)
    return h_H * (
        theta_H + F / (m_H * G) + REFLEX_KP * (theta_H - theta_tgt) + REFLEX_KD * theta_H_dot / omega
    )


def reflex_lean(
    p_H: np.ndarray, theta_H: np.ndarray, theta_H_dot: np.ndarray, h_H: np.ndarray, F: np.ndarray, m_H: float
) -> np.ndarray:
    """The lean target (rad) for which :func:`cop_reflex` gives the centre of pressure p_H (m): the
    lean a recorded pilot held, for a learned pilot that chooses leans (arrays or floats)."""
    omega = np.sqrt(G / h_H)
    reflex_free = theta_H + F / (m_H * G) + REFLEX_KD * theta_H_dot / omega
    return theta_H + (reflex_free - p_H / h_H) / REFLEX_KP


class PilotActions:
    """Turns a learned pilot's action into the normalised HMI command, given the observation.

    The action has the HMI fields that are not ``fixed`` (physical values by field name), with the
    centre of pressure ``p_H`` replaced by the intended lean ``theta_tgt`` when ``reflex``; the
    reflex feels the haptic force through a ``force_tau`` low-pass. The lean action spans
    +/- ``lean_range`` (rad; default the lean workspace): a few degrees of lean already drive the
    robot, so a narrower range gives the policy finer control and gentler exploration. With
    ``lean_into_push`` the pilot also leans against the felt push, -F / (m_H g), as people do
    (and as the scripted pilot does in Manual), so the policy learns only the lean that moves."""

    def __init__(self, env: gym.Env, fixed: dict[str, float] | None = None, reflex: bool = False,
                 force_tau: float = 0.3, lean_range: float | None = None,
                 lean_into_push: bool = False) -> None:  # fmt: skip
        u = env.unwrapped
        fields = action_fields(u.pilot_params)
        names = [f.name for f in fields]
        fixed = dict(fixed or {})
        unknown = sorted(set(fixed) - set(names))
        if unknown:
            raise ValueError(f"fixed actions {unknown} are not action fields; they are {names}")
        if reflex and "p_H" in fixed:
            raise ValueError("the reflex sets p_H: it cannot also be fixed")
        self.low = np.array([f.low for f in fields])
        self.span = np.array([f.high - f.low for f in fields])
        self.full = np.zeros(len(fields))
        for i, f in enumerate(fields):
            if f.name in fixed:
                value = float(fixed[f.name])
                if not f.low <= value <= f.high:
                    raise ValueError(f"fixed {f.name} = {value} is outside [{f.low}, {f.high}] {f.unit}")
                self.full[i] = 2.0 * (value - f.low) / (f.high - f.low) - 1.0
        self.free = np.array([i for i, n in enumerate(names) if n not in fixed], dtype=int)
        self.reflex = bool(reflex)
        self.names = ["theta_tgt" if self.reflex and names[i] == "p_H" else names[i] for i in self.free]
        self.space = gym.spaces.Box(-1.0, 1.0, shape=(len(self.free),), dtype=np.float32)
        self.lean_range = u.pilot_params.lean_limit if lean_range is None else float(lean_range)
        if not 0.0 < self.lean_range <= u.pilot_params.lean_limit:
            raise ValueError(
                f"lean_range must be in (0, {u.pilot_params.lean_limit:.3f}] rad (the lean workspace), "
                f"got {lean_range}"
            )
        self.lean_into_push, self.m_H = bool(lean_into_push), u.pilot_params.m_H
        self.force_tau, self.dt = force_tau, u.dt
        index = u.observation_names.index
        self._obs_at = [index(n) for n in ("theta_H", "theta_H_dot", "h_H", "F_hmi")]
        self.reset()

    def reset(self) -> None:
        self.F_slow: float | None = None

    def __call__(self, action: np.ndarray, obs: np.ndarray) -> np.ndarray:
        full = self.full.copy()
        full[self.free] = np.clip(action, -1.0, 1.0)
        if self.reflex:
            theta_H, theta_H_dot, h_H, F = (float(obs[i]) for i in self._obs_at)
            self.F_slow = felt_force(self.F_slow, F, self.dt, self.force_tau)
            theta_tgt = full[0] * self.lean_range  # p_H is the first field: the lean takes its place
            if self.lean_into_push:
                theta_tgt -= self.F_slow / (self.m_H * G)
            p_H = cop_reflex(theta_H, theta_H_dot, h_H, self.F_slow, theta_tgt, self.m_H)
            full[0] = np.clip(2.0 * (p_H - self.low[0]) / self.span[0] - 1.0, -1.0, 1.0)
        return full.astype(np.float32)

    @classmethod
    def from_config(cls, env: gym.Env, config: dict[str, Any] | None) -> PilotActions | None:
        """The pilot actions a training config's ``"pilot_actions"`` entry describes (None: none)."""
        if not config:
            return None
        unknown = sorted(set(config) - {"fixed", "reflex", "lean_range_deg", "lean_into_push"})
        if unknown:
            raise ValueError(f"unknown pilot_actions keys {unknown}")
        deg = config.get("lean_range_deg")
        return cls(env, fixed=config.get("fixed"), reflex=bool(config.get("reflex", False)),
                   lean_range=None if deg is None else math.radians(deg),
                   lean_into_push=bool(config.get("lean_into_push", False)))  # fmt: skip


class PilotActionWrapper(gym.Wrapper):
    """An environment that takes a learned pilot's action (see :class:`PilotActions`)."""

    def __init__(self, env: gym.Env, actions: PilotActions) -> None:
        super().__init__(env)
        self.actions = actions
        self.action_space = actions.space
        self._obs: np.ndarray | None = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.actions.reset()
        self._obs = obs
        return obs, info

    def step(self, action):
        if self._obs is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        result = self.env.step(self.actions(action, self._obs))
        self._obs = result[0]
        return result
