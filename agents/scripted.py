"""A scripted pilot: a model of a human operator in the HMI, not an oracle controller.

It sees only the observation, and with a reaction delay: it acts on the task (the robot, the
object, the target, the force) as it perceived it ``delay`` seconds ago (150 ms), and holds its own
body up with a postural reflex that acts on its lean as sensed ``postural_delay`` ago (80 ms, the
latency of medium-latency postural responses; with 150 ms a squatting pilot, omega_H ~ 4.4 rad/s,
cannot be stabilised by any reflex gains). It adds motor noise to what it does and follows the
phases of the task with feedback on what it perceives. Its balance is a centre-of-pressure reflex,

    p_H = h_H [theta_H + F_slow / (m_H g) + k_p (theta_H - theta_tgt) + k_d theta_H_dot / omega_H],

which responds to the slow part of the haptic force only (a 1 s low-pass: a reflex on the raw,
stiff DCM force oscillates, model.md §6). The lean target theta_tgt is where the mapping differs:

- Velocity: lean to command a speed, theta_tgt = v_des / k_v;
- DCM: lean to pitch the robot and let it roll, closing a loop on its speed and position by leaning
  back to slow down, theta_tgt = k_x dx - k_vel x_R_dot (model.md §6);
- Manual: the same, and additionally lean back against the payload's push, -F_slow / (m_H g).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from teleop_env.params import G


@dataclass(frozen=True)
class PilotProfile:
    """How skilled the pilot is."""

    delay: float = 0.15  # s, reaction delay on the task: robot, object, target, haptic force
    postural_delay: float = 0.08  # s, delay of the reflex that balances the pilot's own body
    noise: float = 0.01  # std of the motor noise, in normalised action units
    gain: float = 1.0  # scales the task gains (softer for a novice)
    force_tau: float = 0.3  # s, the low-pass through which the pilot feels the haptic force


BODY_FIELDS = ("theta_H", "theta_H_dot", "h_H", "p_H", "lean_at_limit")
"""What the pilot senses of their own body, through the postural channel."""

CLOSE_POSE = (2.6, -1.7)  # rad: a held object drawn in, about 0.29 m in front of the body

PROFILES = {
    "expert": PilotProfile(),
    "novice": PilotProfile(delay=0.25, postural_delay=0.12, noise=0.03, gain=0.6, force_tau=0.6),
}


class ScriptedPilot:
    """``reset(seed)``, ``act(observation) -> action`` for any ``teleop/*`` environment."""

    kind = "scripted"

    def __init__(self, env, profile: str = "expert", seed: int | None = None) -> None:
        if profile not in PROFILES:
            raise ValueError(f"profile must be one of {sorted(PROFILES)}, got {profile!r}")
        u = env.unwrapped
        self.profile_name, self.profile = profile, PROFILES[profile]
        self.task, self.mapping = u.task_name, u.mapping_name
        self.dt = u.dt
        self.m_H = u.pilot_params.m_H
        self.p_H_min = u.pilot_params.p_H_min
        self.k_v = u.mapping_params.k_v
        self.obs_index = {n: i for i, n in enumerate(u.observation_names)}
        fields = u._action_fields
        self.a_low = np.array([f.low for f in fields])
        self.a_span = np.array([f.high - f.low for f in fields])
        self.height_ratio = u.mapping_params.beta_z * u.robot_params.h_R_nom / u.pilot_params.h_H_nom
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        n = max(0, round(self.profile.delay / self.dt))
        self.n_body = min(n, max(0, round(self.profile.postural_delay / self.dt)))
        self.seen: deque[np.ndarray] = deque(maxlen=n + 1)
        self.F_slow = None
        self.phase = "start"
        self.t = 0.0

    # --- perception ---------------------------------------------------------------------------
    def _perceive(self, obs: np.ndarray) -> dict[str, float]:
        self.seen.append(np.asarray(obs, dtype=np.float64))
        o = self.seen[0]  # the task as it was `delay` ago
        body = self.seen[max(0, len(self.seen) - 1 - self.n_body)]  # own body, postural delay
        seen = {name: float(o[i]) for name, i in self.obs_index.items()}
        for name in BODY_FIELDS:
            seen[name] = float(body[self.obs_index[name]])
        return seen

    # --- action -------------------------------------------------------------------------------
    def act(self, obs: np.ndarray) -> np.ndarray:
        o = self._perceive(obs)
        self.t += self.dt
        if self.F_slow is None:
            self.F_slow = o["F_hmi"]
        self.F_slow += self.dt / self.profile.force_tau * (o["F_hmi"] - self.F_slow)
        plan = self.plan(o)
        p_H = self.balance(o, plan["theta_tgt"])
        phys = np.array(
            [
                p_H,
                plan["h_H"],
                plan["phi_1"],
                plan["phi_2"],
                plan["grip"],
                plan.get("trigger_right", 0.0),
                plan.get("trigger_left", 0.0),
            ]
        )
        a = 2.0 * (phys - self.a_low) / self.a_span - 1.0
        a += self.rng.normal(0.0, self.profile.noise, size=a.shape)
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def balance(self, o: dict[str, float], theta_tgt: float) -> float:
        """The centre-of-pressure reflex that holds the pilot's lean at theta_tgt."""
        h = o["h_H"]
        omega = math.sqrt(G / h)
        k_p, k_d = 0.5, 1.5
        lean = o["theta_H"]
        return h * (
            lean + self.F_slow / (self.m_H * G) + k_p * (lean - theta_tgt) + k_d * o["theta_H_dot"] / omega
        )

    def locomotion(self, o: dict[str, float], dx: float) -> float:
        """Lean target to travel dx metres and stop there, by the mapping's strategy."""
        g = self.profile.gain
        if self.mapping == "Velocity":
            v_des = float(np.clip(0.5 * g * dx, -0.2, 0.4))
            return v_des / self.k_v
        if self.mapping == "Manual":
            # Lean back against most of the felt push, and let the robot's motion say the rest:
            # the force overstates the lean the robot needs, since the pilot cannot tell the
            # payload's part of it from the DCM error's.
            theta = 0.04 * g * dx - 0.2 * g * o["x_R_dot"] - 0.85 * self.F_slow / (self.m_H * G)
        else:
            theta = 0.04 * g * dx - 0.10 * g * o["x_R_dot"]
        # Never lean further back than the heels can bring the body back from.
        back = self.p_H_min / o["h_H"] - self.F_slow / (self.m_H * G) + 0.04
        return float(np.clip(theta, max(-0.3, back), 0.3))

    def squat_to(self, o: dict[str, float], dh_R: float) -> float:
        """Where to squat to change the robot's height by dh_R: a fraction of the way Eq. 4 says,
        since the pilot sees the effect only after their delay, and nothing within 4 mm."""
        if abs(dh_R) < 0.004:
            dh_R = 0.0
        return o["h_H"] + 0.3 * self.profile.gain * dh_R / self.height_ratio

    def plan(self, o: dict[str, float]) -> dict[str, float]:
        return getattr(self, f"plan_{self.task.lower()}")(o)

    # --- tasks -------------------------------------------------------------------------------
    @property
    def settle_time(self) -> float:
        """Seconds a pilot holds still with a fresh load before moving: in Manual, until the lean
        against the payload's push has settled."""
        return 2.5 if self.mapping == "Manual" else 0.0

    def carry_pose(self, o: dict[str, float]) -> tuple[float, float]:
        """Arm angles while carrying: where the object is, or, in Manual, drawn in towards the body
        over a second (the paper's pilots did this to shrink the moment they had to resist)."""
        if self.mapping != "Manual":
            return self.hold_pose
        w = min(1.0, (self.t - self.t_grasp) / 1.0)
        return (
            self.hold_pose[0] + w * (CLOSE_POSE[0] - self.hold_pose[0]),
            self.hold_pose[1] + w * (CLOSE_POSE[1] - self.hold_pose[1]),
        )

    def plan_carry(self, o: dict[str, float]) -> dict[str, float]:
        if self.phase == "start":  # keep the arms where they hold the box
            self.hold_pose = (o["phi_1_H"], o["phi_2_H"])
            self.t_grasp = self.t
            self.phase = "settle"
        if self.phase == "settle" and self.t - self.t_grasp > self.settle_time:
            self.phase = "transport"
        phi_1, phi_2 = self.carry_pose(o)
        moving = self.phase == "transport"
        return {
            "theta_tgt": self.locomotion(o, o["obj_target_dx"] if moving else 0.0),
            "h_H": self.squat_to(o, o["obj_target_dz"] if moving else 0.0),
            "phi_1": phi_1,
            "phi_2": phi_2,
            "grip": 1.0,
        }
