"""TeleopEnv: the whole teleoperation loop of the paper as a Gymnasium environment; the pilot is the
policy. Each pilot step runs, for every 1 ms substep: the pilot's body -> the mapping -> the robot's
controller -> MuJoCo -> the haptic channel (docs/architecture.md); then, once per pilot step, the
robot's contact sensing, the compensation trigger and the task's success and reward."""

from __future__ import annotations

import math
import textwrap
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.error import ResetNeeded

from teleop_env.hmi import CompensationTrigger, HapticChannel, HMICommand, PilotBody
from teleop_env.loop import MJ_STEP, UNSTABLE_WARNINGS, LoopIO, LoopParts, StepSums, pilot_step
from teleop_env.mappings import MAPPINGS
from teleop_env.metrics import EpisodeLog, episode_metrics
from teleop_env.params import (
    PARAMETER_GROUPS,
    G,
    HMIParams,
    PilotParams,
    Validated,
    check_duration,
    payload_range,
    resolve,
)
from teleop_env.rendering import CAMERAS, RENDER_MODES, SceneView
from teleop_env.robot.sensing import ContactSensing
from teleop_env.robot.sim import RobotSim
from teleop_env.spaces import (
    ENVIRONMENT_STATE_FIELDS,
    OBSERVATION_FIELDS,
    SIGNAL_FIELDS,
    STEP_FIELDS,
    action_fields,
    box_of,
    names,
    table,
)
from teleop_env.tasks import TASKS

WARNING_NAMES = tuple(
    mujoco.mjtWarning(k).name.removeprefix("mjWARN_") for k in range(mujoco.mjtWarning.mjNWARNING)
)
REWARD_TERMS = ("progress", "success", "hold", "fall", "drop", "effort")
"""The reward's terms; each has its weight ``<term>_weight`` in :class:`~teleop_env.params.EpisodeParams`."""


class TeleopEnv(gym.Env):
    """Placeholder; the full docstring is generated below from the field declarations."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": list(RENDER_MODES),
        "render_fps": round(HMIParams().pilot_rate),
    }

    def __init__(
        self,
        task: str = "Carry",
        mapping: str = "DCM",
        *,
        payload_mass: float | tuple[float, float] | None = None,
        lean_limit_deg: float | None = None,
        auto_trigger: bool = True,
        duration: float | None = None,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        camera: str = "tracking",
        **params: Any,
    ) -> None:
        if task not in TASKS:
            raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
        if mapping not in MAPPINGS:
            raise ValueError(f"mapping must be one of {sorted(MAPPINGS)}, got {mapping!r}")
        P = self._parameters(params, lean_limit_deg)
        self.task_name, self.mapping_name = task, mapping
        self.task = TASKS[task]()
        self.sim = RobotSim(P["robot"], P["control"], P["scene"], **self.task.layout)
        self.task.bind(self.sim)
        self.robot_params, self.pilot_params, self.hmi_params = P["robot"], P["pilot"], P["hmi"]
        self.mapping_params, self.episode_params = P["mapping_params"], P["episode"]
        self._mass_range = payload_range(payload_mass, self.task.object_mass(P["scene"]))
        dt = self.sim.model.opt.timestep
        self.n_substeps = max(1, round(1.0 / (self.hmi_params.pilot_rate * dt)))
        self.dt = self.n_substeps * dt
        self.duration = float(self.task.duration) if duration is None else check_duration(duration)
        self.max_episode_steps = round(self.duration / self.dt) if math.isfinite(self.duration) else None
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.body = PilotBody(self.pilot_params, dt)
        self.haptics = HapticChannel(self.hmi_params, dt)
        self.mapping = MAPPINGS[mapping](self.robot_params, self.pilot_params, self.mapping_params, dt)
        self.trigger = CompensationTrigger(auto_trigger)
        self.contacts = ContactSensing(self.sim, self.task.object_name)
        self.action_fields = action_fields(self.pilot_params)
        self.action_names = names(self.action_fields)
        self.observation_names = names(OBSERVATION_FIELDS)
        self.action_space = box_of(self.action_fields, normalised=True)
        self.observation_space = box_of(OBSERVATION_FIELDS)
        self._a_low = np.array([f.low for f in self.action_fields])
        self._a_span = np.array([f.high - f.low for f in self.action_fields])
        self.render_mode, self.camera = render_mode, camera
        self.width, self.height = width, height
        self._view = SceneView(self.sim, render_mode, width, height, camera)
        self._hmi = HMICommand()
        self._sums = StepSums()
        self._io = LoopIO()
        self._parts: LoopParts | None = None  # built at the first step of an episode
        self._episode_over = True

    # --- Gymnasium API ---------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        return self.sim.model

    @property
    def data(self) -> mujoco.MjData:
        return self.sim.data

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        sim, task = self.sim, self.task
        mass = float(self.np_random.uniform(*self._mass_range))
        self._set_object_mass(mass)
        start = task.reset(self.np_random, options)
        sim.reset(
            h_R=start.h_R,
            phi_1=start.phi_1,
            phi_2=start.phi_2,
            x=start.x,
            hold_box=start.hold and task.object_name == "box",
            payload_mass=mass,
        )
        task.arrange()
        self.payload_mass = mass
        ctl = sim.controller
        sim.command.payload_in_setpoint = self.mapping.payload_in_setpoint
        ctl.alpha = 1.0 if start.hold else 0.0
        ctl.carried = mass if start.hold else 0.0
        ctl.compute(sim.data.sensordata, sim.command)  # a state estimate before the first step
        # The pilot starts synchronised with the robot: their lean is the robot's pitch minus the
        # setpoint the robot tracks; their squat and arms are the robot's height and arms.
        theta_H0 = sim.true_pitch() - ctl.theta_star
        self.body.reset(theta_H=theta_H0, phi_1=start.phi_1, phi_2=start.phi_2)
        self.body.h_H = self._inverse_height(start.h_R)
        self.body.grip = 1.0 if start.hold else 0.0
        self.mapping.reset(ctl.state)
        self._io.F = self.haptics.reset(self.mapping.feedback(self.body, ctl.state, ctl))
        self._io.payload_mass = mass
        self._hmi = HMICommand(
            p_H=0.0, h_H_target=self.body.h_H, phi_1=start.phi_1, phi_2=start.phi_2, grip=self.body.grip
        )
        self.trigger.reset(start.hold)
        self._io.compensate = self.trigger.on
        self._parts = None  # the reset replaced some records
        self._grasped = start.hold
        self._steps = 0
        self._unstable_count = self._warnings()[0]
        self._clipped_total = 0
        self._success_since: float | None = None
        self._success_time: float | None = None
        self._dist = task.distance()
        self._log = EpisodeLog(self.dt)
        self._episode_over = False
        self._fell = self._dropped = False
        signals = self._signals()
        return self._observation(signals), self._info(signals, dict.fromkeys(REWARD_TERMS, 0.0), clipped=0)

    def step(self, action):
        clipped = self._begin_step(action)
        self._run_substeps()
        return self._end_step(clipped)

    def _begin_step(self, action) -> int:
        """The part of a step before the physics: the action checked and made the HMI command;
        returns the entries clipped."""
        if self._episode_over:
            raise ResetNeeded("step() called on a finished episode: call reset() first")
        return self._command(action)

    def _end_step(self, clipped: int):
        """The part of a step after the physics (``_run_substeps``, or a batch's): what the robot
        senses, the task, the reward and what the pilot perceives; returns ``step``'s 5-tuple."""
        sums = self._sums
        sim, body, state = self.sim, self.body, self.sim.controller.state
        self._steps += 1

        # A blow-up: NaNs, or MuJoCo's own reset after a bad acceleration (reported, not ignored).
        count, warnings = self._warnings()
        finite = np.isfinite(sim.data.qpos).all() and np.isfinite(sim.data.qvel).all()
        unstable = count != self._unstable_count or not finite
        self._unstable_count = count
        if unstable:
            mujoco.mj_resetData(sim.model, sim.data)  # never hand NaNs to the pilot
        self._grasped, torso_down, obj_down = self.contacts.events(body.grip)
        if not self.mapping.payload_in_setpoint:  # the weight on the hands reaches the pilot
            self.contacts.update_carried(self.dt)
        tipped = abs(state.theta_R) > self.episode_params.fall_pitch
        self._fell = self._fell or unstable or tipped or torso_down
        self._dropped = self._dropped or obj_down
        holding = self.task.satisfied(self._grasped) and not (self._fell or self._dropped)
        success = self._update_success(self._steps * self.dt, holding)

        n = self.n_substeps
        terms = self._reward_terms(success, holding, sums.F_sq / n)
        reward = float(sum(terms.values()))
        terminated = bool(success or self._fell or self._dropped)
        signals = self._signals()
        self._log.append(
            dcm_error=signals["xi_R"] - signals["xi_R_star"] - signals["xi_H"],
            theta_H=body.theta_H,
            theta_R=state.theta_R,
            F_peak=sums.F_peak,
            F_sq=sums.F_sq / n,
            F_abs=sums.F_abs / n,
            at_limit=sums.n_limit / n,
            saturated=sums.n_sat / n,
        )
        info = self._info(signals, terms, clipped=clipped, unstable=unstable, warnings=warnings)
        truncated = self.max_episode_steps is not None and self._steps >= self.max_episode_steps
        if terminated:
            info["episode_metrics"] = self.episode_metrics()
        self._episode_over = terminated or truncated
        return self._observation(signals), reward, terminated, truncated, info

    def episode_metrics(self) -> dict[str, float]:
        """The metrics of the episode so far (``metrics.METRIC_NAMES``)."""
        return episode_metrics(
            self._log,
            success=self._success_time is not None,
            success_time=self._success_time,
            fell=self._fell,
            dropped=self._dropped,
            placement_error=self.task.placement_error(),
        )

    @property
    def F_hmi(self) -> float:
        """The haptic force on the pilot now, N (> 0 pushes them forward)."""
        return self._io.F

    def hold_action(self, **physical: float) -> np.ndarray:
        """The normalised action that repeats the last command (after a reset: the start pose,
        the centre of pressure at the ankle, triggers released), with the fields named in
        ``physical`` set to those values in the action's own units (``p_H=0.02``: 2 cm ahead). A
        zero action is no such thing: it is the middle of every range."""
        unknown = sorted(set(physical) - set(self.action_names))
        if unknown:
            raise ValueError(f"unknown action fields {unknown}; the fields are {self.action_names}")
        h = self._hmi
        now = {"p_H": h.p_H, "h_H": h.h_H_target, "phi_1": h.phi_1, "phi_2": h.phi_2, "grip": h.grip,
               "trigger_right": float(h.trigger_right), "trigger_left": float(h.trigger_left)}  # fmt: skip
        phys = np.array([physical.get(k, now[k]) for k in self.action_names], dtype=np.float64)
        return (2.0 * (phys - self._a_low) / self._a_span - 1.0).astype(np.float32)

    def environment_state(self) -> np.ndarray:
        """Where the object and its target are (``spaces.ENVIRONMENT_STATE_FIELDS``), float32."""
        d, obj = self.sim.data, self.task.obj_id
        (x, y, z), (qw, qx, qy, qz) = d.xpos[obj], d.xquat[obj]
        tdx, tdz = self.task.target_vector()
        values = {"obj_x": x, "obj_y": y, "obj_z": z, "obj_qw": qw, "obj_qx": qx, "obj_qy": qy, "obj_qz": qz,
                  "target_dx": tdx, "target_dz": tdz}  # fmt: skip
        return np.array([values[f.name] for f in ENVIRONMENT_STATE_FIELDS], dtype=np.float32)

    def render(self):
        return self._view.render()

    def close(self) -> None:
        self._view.close()

    # --- construction ----------------------------------------------------------------------
    @staticmethod
    def _parameters(params: dict[str, Any], lean_limit_deg: float | None) -> dict[str, Validated]:
        """The parameter objects from the keywords: objects by group name, fields by their own."""
        given = {k: params.pop(k) for k in list(params) if k in PARAMETER_GROUPS}
        if lean_limit_deg is not None:
            if "lean_limit" in params:
                raise ValueError("give lean_limit (rad) or lean_limit_deg, not both")
            if isinstance(lean_limit_deg, bool) or not isinstance(lean_limit_deg, int | float):
                raise ValueError(f"lean_limit_deg must be a number, got {lean_limit_deg!r}")
            params["lean_limit"] = math.radians(lean_limit_deg)
        return resolve(given, params)

    # --- one pilot step --------------------------------------------------------------------
    def _command(self, action) -> int:
        """Check and de-normalise the action into the HMI command; returns the entries clipped."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (len(self.action_names),):
            raise ValueError(f"action must have shape ({len(self.action_names)},), got {np.shape(action)}")
        if not np.isfinite(a).all():
            raise ValueError(f"action has non-finite entries: {a.tolist()}")
        clipped = int(np.count_nonzero(np.abs(a) > 1.0))
        self._clipped_total += clipped
        phys = dict(zip(self.action_names, self._a_low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * self._a_span,
                        strict=True))  # fmt: skip
        hmi = self._hmi
        hmi.p_H, hmi.h_H_target, hmi.phi_1, hmi.phi_2, hmi.grip = (
            float(phys[k]) for k in ("p_H", "h_H", "phi_1", "phi_2", "grip")
        )
        hmi.trigger_right = bool(phys["trigger_right"] > 0.5)
        hmi.trigger_left = bool(phys["trigger_left"] > 0.5)
        self.trigger.update(self._grasped, hmi.grip, hmi.trigger_left)
        self._io.compensate = self.trigger.on
        return clipped

    def _run_substeps(self) -> int:
        """The pilot step's 1 ms substeps, compiled (``teleop_env.loop``): updates the force the
        pilot feels and the step's sums; returns the substeps completed (fewer after a blow-up)."""
        m, d = self.sim.model, self.sim.data
        pilot_step(MJ_STEP, m._address, d._address, d.warning.number, self.n_substeps, self.loop_parts())
        return self._io.done

    def loop_parts(self) -> LoopParts:
        """The arrays the compiled loop steps for this episode (``teleop_env.loop``)."""
        if self._parts is None:
            sim, haptics, ctl = self.sim, self.haptics, self.sim.controller
            self._parts = LoopParts(
                body=self.body.array,
                hmi=self._hmi.array,
                mapping=self.mapping.array,
                robot_state=ctl.state.array,
                command=sim.command.array,
                controller=ctl.array,
                gains=ctl.schedule.table,
                channel=haptics.array,
                delay_line=haptics.buffer,
                sensordata=sim.data.sensordata,
                ctrl=sim.data.ctrl,
                sums=self._sums.array,
                io=self._io.array,
            )
        return self._parts

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_parts": None}  # views of this object's arrays: rebuilt from a copy's own

    def _update_success(self, t: float, holding: bool) -> bool:
        """Success once the task's condition has held for its ``success_hold`` seconds."""
        if holding:
            if self._success_since is None:
                self._success_since = t
            if t - self._success_since >= self.task.success_hold - 1e-9 and self._success_time is None:
                self._success_time = t
        else:
            self._success_since = None
        return self._success_time is not None

    def _reward_terms(self, success: bool, holding: bool, F_sq_mean: float) -> dict[str, float]:
        e, dist = self.episode_params, self.task.distance()
        terms = {
            "progress": e.progress_weight * (self._dist - dist),
            "success": e.success_weight * success,
            "hold": e.hold_weight * holding,
            "fall": e.fall_weight * self._fell,
            "drop": e.drop_weight * self._dropped,
            "effort": e.effort_weight * F_sq_mean / self.hmi_params.F_max**2,
        }
        self._dist = dist
        return terms

    def _warnings(self) -> tuple[int, dict[str, int]]:
        """(How many times MuJoCo has found NaN or huge positions, velocities or accelerations,
        its counts of every warning by kind), since the reset."""
        numbers = self.sim.data.warning.number.tolist()
        unstable = sum(numbers[k] for k in UNSTABLE_WARNINGS)
        return unstable, {WARNING_NAMES[k]: n for k, n in enumerate(numbers) if n}

    def _set_object_mass(self, mass: float) -> None:
        m = self.sim.model
        b = m.body(self.task.object_name).id
        scale = mass / m.body_mass[b]
        m.body_mass[b] = mass
        m.body_inertia[b] *= scale
        mujoco.mj_setConst(m, self.sim.data)

    def _inverse_height(self, h_R: float) -> float:
        """The pilot height that Eq. 4 maps to h_R, within the pilot's squat range (with a small
        beta_z the robot's start height may lie beyond what the pilot's squat can command)."""
        r, p = self.robot_params, self.pilot_params
        h_H = p.h_H_nom + (h_R - r.h_R_nom) * p.h_H_nom / (self.mapping_params.beta_z * r.h_R_nom)
        return min(max(h_H, p.h_H_min), p.h_H_max)

    # --- what the pilot perceives and what info reports ------------------------------------
    def _signals(self) -> dict[str, Any]:
        """Every signal of ``spaces.SIGNAL_FIELDS`` now, by name."""
        b, ctl, cmd = self.body, self.sim.controller, self.sim.command
        s = ctl.state
        omega_R = math.sqrt(G / s.h_R)
        obj, hands = self.task.object_position(), self.sim.hands_centre()
        tdx, tdz = self.task.target_vector()
        return {
            "time": self._steps * self.dt,
            "theta_H": b.theta_H,
            "theta_H_dot": b.theta_H_dot,
            "xi_H": b.xi_H,
            "p_H": b.p_H,
            "h_H": b.h_H,
            "phi_1_H": b.phi_1,
            "phi_2_H": b.phi_2,
            "grip_H": b.grip,
            "lean_at_limit": bool(b.at_limit),
            "F_hmi": self._io.F,
            "theta_R": s.theta_R,
            "theta_R_dot": s.theta_R_dot,
            "xi_R": s.theta_R + s.theta_R_dot / omega_R,
            "theta_star": ctl.theta_star,
            "theta_eq": ctl.theta_eq,
            "xi_R_star": ctl.theta_eq + ctl.theta_eq_dot / omega_R,
            "x_R": s.x_R,
            "x_R_dot": s.x_R_dot,
            "h_R": s.h_R,
            "h_R_des": cmd.h_des,
            "F_ff": cmd.F_ff,
            "hand_obj_dx": obj[0] - hands[0],
            "hand_obj_dz": obj[2] - hands[2],
            "obj_target_dx": tdx,
            "obj_target_dz": tdz,
            "grasped": self._grasped,
            "compensation": ctl.alpha,
            "dcm_weight": self.mapping.dcm_weight,
            "payload_mass": self.payload_mass,
            "is_success": self._success_time is not None,
            "fell": self._fell,
            "dropped": self._dropped,
        }

    def _observation(self, signals: dict[str, Any]) -> np.ndarray:
        return np.array([signals[name] for name in self.observation_names], dtype=np.float32)

    def _info(self, signals: dict[str, Any], terms: dict[str, float], clipped: int, unstable: bool = False,
              warnings: dict[str, int] | None = None) -> dict[str, Any]:  # fmt: skip
        return {
            **signals,
            "sim_unstable": unstable,
            "mujoco_warnings": warnings or {},
            "actions_clipped": clipped,
            "actions_clipped_total": self._clipped_total,
            "reward_terms": terms,
        }


def _groups() -> str:
    text = ", ".join(f"{k} ({c.__name__})" for k, c in PARAMETER_GROUPS.items())
    return textwrap.fill(text, 100, initial_indent=" " * 8, subsequent_indent=" " * 8)


def _weight() -> float:
    """The default pilot's weight m_H g, N."""
    return PilotParams().m_H * G


def _reset_options() -> str:
    lines = []
    for name, task in TASKS.items():
        lines.append(f"        {name}:" + ("" if task.reset_options else " none"))
        lines += [f"            {k:<14} {v}" for k, v in task.reset_options.items()]
    return "\n".join(lines)


def _weights() -> str:
    from teleop_env.params import EpisodeParams

    e = EpisodeParams()
    return ", ".join(f"{t} {getattr(e, f'{t}_weight')}" for t in REWARD_TERMS)


TeleopEnv.__doc__ = f"""Haptic whole-body teleoperation of SATYRR: the pilot is the policy.

    Description
        The pilot stands in the HMI (a fixed-base inverted pendulum driven by their centre of
        pressure and pushed by the haptic force F_HMI), squats, moves their arms and squeezes.
        One mapping per ID turns that into the robot's reference: ``Velocity`` (lean -> base
        speed), ``DCM`` (DCM dynamic similarity with the payload setpoint theta*, Eqs. 11-13),
        ``Manual`` (DCM with a theta* that leaves the payload out; its moment is fed back to the
        pilot) or ``Hybrid`` (the right trigger switches between Velocity and DCM, bumplessly).
        The robot's gain-scheduled LQR balances it at 1 kHz in MuJoCo. Each pilot step (``dt``,
        default 20 ms) runs ``n_substeps`` 1 ms steps of pilot body -> mapping -> controller ->
        MuJoCo -> haptics (docs/architecture.md).

    Action space: ``Box(-1, 1, (7,))``, de-normalised affinely to the ranges below
{table(action_fields(PilotParams()), normalised=True)}

    Observation space: ``Box((20,))`` in SI units, what the pilot perceives
{table(OBSERVATION_FIELDS)}

    Info: these signals at every step, in SI units
{table(SIGNAL_FIELDS)}
    and
{table(STEP_FIELDS)}

    Rewards (``info["reward_terms"]``, their sum is the reward; weights ``<term>_weight``)
        progress  per metre of the task's distance to its goal closed
        success   once when the task succeeds
        hold      per step within the goal's tolerances (the hold before success)
        fall      when the robot falls (|theta_R| > fall_pitch, or the torso on the floor)
        drop      when the object touches the floor
        effort    times mean (F_HMI / F_max)^2 over the step: the pilot's effort
        Default weights: {_weights()}.

    Starting state
        Drawn by the task from the seed: the start position, the object's pose within a few cm,
        the target, and (``payload_mass=(low, high)``) the payload mass. The pilot starts
        synchronised with the robot. A zero action is not neutral: it is the middle of every
        range (arms half raised, the grip half closed, the centre of pressure 5 cm ahead), and the
        pilot's body is an inverted pendulum, so a pilot must move its centre of pressure to stand.

    Reset options (``env.reset(seed=..., options={{...}})``; any other name raises ``ValueError``)
{_reset_options()}

    A pilot that stands: the start pose held (``hold_action``), the centre of pressure moved
    under the lean it feels, and ahead against the push of the haptic force over the pilot's
    weight, {_weight():.1f} N (a postural reflex; in Manual the payload's push still carries
    pilot and robot away)
        obs, info = env.reset(seed=0)
        while not (info["fell"] or info["dropped"] or info["time"] >= 10.0):
            p_H = 1.5 * info["theta_H"] + 0.5 * info["theta_H_dot"] + info["F_hmi"] / {_weight():.1f}
            obs, reward, terminated, truncated, info = env.step(env.unwrapped.hold_action(p_H=p_H))

    Episode end
        Terminated on success, fall or drop; truncated after ``duration`` seconds (the task's:
        Carry 30 s, BoxLift 120 s, BarbellLift 40 s), at any ``pilot_rate``.
        ``info["episode_metrics"]`` holds the metrics of ``teleop_env.metrics`` at termination
        (call ``env.unwrapped.episode_metrics()`` after a truncation).

    Many at once
        ``gymnasium.make_vec(ID, num_envs=N)`` steps N of these as one batch, their 1 kHz loops
        across the cores in one compiled call, each sub-environment exactly this environment
        (``teleop_env.vector.TeleopVectorEnv``; Gymnasium's autoreset modes and vector ``info``).

    Arguments
        task, mapping; payload_mass (kg, or (low, high) drawn per episode), lean_limit_deg,
        auto_trigger (the environment pulls the compensation trigger at a grasp), duration (s),
        render_mode, width, height, camera ({", ".join(CAMERAS)}); the parameter objects of
        ``teleop_env.params``,
{_groups()};
        and any field of those as a keyword of its own (K_fb, F_max,
        beta_z, k_v, latency, pilot_rate, mass_error, box_mass, progress_weight, ...). A keyword
        that disagrees with a parameter object given with it raises ``ValueError``.

    Version history
        v0: first release.
    """
