"""TeleopEnv: the whole teleoperation loop of the paper as a Gymnasium environment; the pilot is the
policy. Each pilot step runs, for every 1 ms substep: the pilot's body -> the mapping -> the robot's
controller -> MuJoCo -> the haptic channel (shared/design/architecture.md)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.error import ResetNeeded

from teleop_env.hmi import HapticChannel, HMICommand, PilotBody
from teleop_env.loop import MJ_STEP, UNSTABLE_WARNINGS, pilot_step
from teleop_env.mappings import MAPPINGS
from teleop_env.metrics import EpisodeLog, episode_metrics
from teleop_env.params import (
    ControlParams,
    G,
    HMIParams,
    MappingParams,
    PilotParams,
    RobotParams,
    SceneParams,
)
from teleop_env.robot.sim import RobotSim
from teleop_env.spaces import OBSERVATION_FIELDS, action_fields, box_of, table
from teleop_env.tasks import TASKS

WARNING_NAMES = tuple(
    mujoco.mjtWarning(k).name.removeprefix("mjWARN_") for k in range(mujoco.mjtWarning.mjNWARNING)
)
FALL_PITCH = math.radians(45.0)  # rad, |theta_R| beyond this is a fall (issue 3)
REWARD_WEIGHTS = {
    "progress": 10.0,  # per metre of distance to the goal closed
    "success": 10.0,  # once, when the task succeeds
    # Per step within the goal's tolerances: the hold before success pays as it builds up, so
    # that holding still is learnt from partial holds, not from the rare complete one.
    "hold": 0.2,
    # Failures cost more than any progress can earn (a task's distance is at most about 3 m), so
    # that throwing the robot or the object at the goal never pays.
    "fall": -40.0,  # once, when the robot falls
    "drop": -40.0,  # once, when the object touches the floor
    "effort": -0.05,  # per step, times (F_HMI / F_max)^2: the pilot's effort
}


class TeleopEnv(gym.Env):
    """Placeholder; the full docstring is generated below from the field declarations."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(
        self,
        task: str = "Carry",
        mapping: str = "DCM",
        *,
        payload_mass: float | tuple[float, float] | None = None,
        mass_error: float = 0.0,
        K_fb: float = 1.0,
        F_max: float = 250.0,
        beta_z: float = 0.5,
        k_v: float = 4.3,
        latency: float = 0.02,
        pilot_rate: float = 50.0,
        lean_limit_deg: float = 20.0,
        auto_trigger: bool = True,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        camera: str = "tracking",
        robot: RobotParams | None = None,
        control: ControlParams | None = None,
        pilot: PilotParams | None = None,
        scene: SceneParams | None = None,
    ) -> None:
        if task not in TASKS:
            raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
        if mapping not in MAPPINGS:
            raise ValueError(f"mapping must be one of {sorted(MAPPINGS)}, got {mapping!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None, 'human' or 'rgb_array', got {render_mode!r}")
        self.task_name, self.mapping_name = task, mapping
        self.task = TASKS[task]()
        scene = scene or SceneParams()
        self._mass_range = self._payload_range(payload_mass, scene)
        control = (control or ControlParams()).replace(mass_error=mass_error)
        pilot = (pilot or PilotParams()).replace(lean_limit=math.radians(lean_limit_deg))
        self.hmi_params = HMIParams(K_fb=K_fb, F_max=F_max, latency=latency, pilot_rate=pilot_rate)
        self.mapping_params = MappingParams(beta_z=beta_z, k_v=k_v)
        self.sim = RobotSim(robot, control, scene, **self.task.layout)
        self.task.bind(self.sim)
        self.robot_params, self.pilot_params = self.sim.robot, pilot
        dt = self.sim.model.opt.timestep
        self.n_substeps = max(1, round(1.0 / (pilot_rate * dt)))
        self.dt = self.n_substeps * dt
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.body = PilotBody(pilot, dt)
        self.haptics = HapticChannel(self.hmi_params, dt)
        self.mapping = MAPPINGS[mapping](self.robot_params, pilot, self.mapping_params, dt)
        self.auto_trigger = bool(auto_trigger)
        self._action_fields = action_fields(pilot)
        self.action_names = [f.name for f in self._action_fields]
        self.observation_names = [f.name for f in OBSERVATION_FIELDS]
        self.action_space = box_of(self._action_fields, normalised=True)
        self.observation_space = box_of(OBSERVATION_FIELDS)
        self._a_low = np.array([f.low for f in self._action_fields])
        self._a_span = np.array([f.high - f.low for f in self._action_fields])
        self.render_mode, self.camera = render_mode, camera
        self.width, self.height = int(width), int(height)
        self._renderer = self._viewer = None
        self._hmi = HMICommand()
        self._obj_geoms = self._geoms_of(self.task.object_name)
        m = self.sim.model
        self._pad_geoms = (m.geom("pad_left").id, m.geom("pad_right").id)
        self._floor = m.geom("floor").id
        self._torso_geoms = {m.geom("torso").id, m.geom("head").id}
        robot = m.body_rootid[m.body("base").id]
        self._robot_geoms = {g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == robot}
        self._f6 = np.zeros(6)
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
        rng = self.np_random
        sim, task = self.sim, self.task
        mass = float(rng.uniform(*self._mass_range))
        self._set_object_mass(mass)
        start = task.reset(rng, options)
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
        self._F = self.haptics.reset(self.mapping.feedback(self.body, ctl.state, ctl))
        self._hmi = HMICommand(
            p_H=0.0,
            h_H_target=self.body.h_H,
            phi_1=start.phi_1,
            phi_2=start.phi_2,
            grip=self.body.grip,
        )
        self._comp_latched = self._compensate = start.hold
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
        obs = self._observation()
        return obs, self._info({name: 0.0 for name in REWARD_WEIGHTS}, clipped=0)

    def step(self, action):
        if self._episode_over:
            raise ResetNeeded("step() called on a finished episode: call reset() first")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (len(self.action_names),):
            raise ValueError(f"action must have shape ({len(self.action_names)},), got {np.shape(action)}")
        if not np.isfinite(a).all():
            raise ValueError(f"action has non-finite entries: {a.tolist()}")
        clipped = int(np.count_nonzero(np.abs(a) > 1.0))
        self._clipped_total += clipped
        phys = self._a_low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * self._a_span
        hmi = self._hmi
        hmi.p_H, hmi.h_H_target, hmi.phi_1, hmi.phi_2, hmi.grip = (float(v) for v in phys[:5])
        hmi.trigger_right, hmi.trigger_left = bool(phys[5] > 0.5), bool(phys[6] > 0.5)
        self._update_compensation(hmi)

        acc = np.zeros(5)
        self._substeps(acc)
        sim, body, state = self.sim, self.body, self.sim.controller.state
        m, d = sim.model, sim.data
        F_peak, F_sq, F_abs, n_limit, n_sat = acc.tolist()
        n = self.n_substeps
        self._steps += 1

        # A blow-up: NaNs, or MuJoCo's own reset after a bad acceleration (reported, not ignored).
        count, warnings = self._warnings()
        finite = np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
        unstable = count != self._unstable_count or not finite
        self._unstable_count = count
        if unstable:
            mujoco.mj_resetData(m, d)  # never hand NaNs to the pilot
        self._grasped, torso_down, obj_down = self._contact_events()
        self._measure_carried()
        tipped = abs(state.theta_R) > FALL_PITCH
        self._fell = self._fell or unstable or tipped or torso_down
        self._dropped = self._dropped or obj_down
        t = self._steps * self.dt
        holding = self.task.satisfied(self._grasped) and not (self._fell or self._dropped)
        if holding:
            if self._success_since is None:
                self._success_since = t
            if t - self._success_since >= self.task.success_hold - 1e-9 and self._success_time is None:
                self._success_time = t
        else:
            self._success_since = None
        success = self._success_time is not None

        dist = self.task.distance()
        terms = {
            "progress": REWARD_WEIGHTS["progress"] * (self._dist - dist),
            "success": REWARD_WEIGHTS["success"] * success,
            "hold": REWARD_WEIGHTS["hold"] * holding,
            "fall": REWARD_WEIGHTS["fall"] * self._fell,
            "drop": REWARD_WEIGHTS["drop"] * self._dropped,
            "effort": REWARD_WEIGHTS["effort"] * (F_sq / n) / self.hmi_params.F_max**2,
        }
        self._dist = dist
        reward = float(sum(terms.values()))
        terminated = bool(success or self._fell or self._dropped)

        xi_R, xi_R_star = self._dcm()
        self._log.append(
            dcm_error=xi_R - xi_R_star - body.xi_H,
            theta_H=body.theta_H,
            theta_R=state.theta_R,
            F_peak=F_peak,
            F_sq=F_sq / n,
            F_abs=F_abs / n,
            at_limit=n_limit / n,
            saturated=n_sat / n,
        )
        obs = self._observation()
        info = self._info(terms, clipped=clipped, unstable=unstable, warnings=warnings)
        truncated = False
        if terminated:
            self._episode_over = True
            info["episode_metrics"] = self.episode_metrics()
        return obs, reward, terminated, truncated, info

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

    def render(self):
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = mujoco.Renderer(self.sim.model, self.height, self.width)
            self._renderer.update_scene(self.sim.data, camera=self.camera)
            return self._renderer.render()
        if self.render_mode == "human":
            if self._viewer is None:
                from mujoco import viewer

                self._viewer = viewer.launch_passive(self.sim.model, self.sim.data)
            self._viewer.sync()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # --- internals -------------------------------------------------------------------------
    @staticmethod
    def _payload_range(payload_mass, scene: SceneParams) -> tuple[float, float]:
        if payload_mass is None:
            return (scene.box_mass, scene.box_mass)
        lo, hi = (payload_mass, payload_mass) if np.isscalar(payload_mass) else payload_mass
        for v in (lo, hi):
            if not (isinstance(v, int | float) and math.isfinite(v) and 0.05 <= v <= 6.0):
                raise ValueError(f"payload_mass must lie in [0.05, 6] kg, got {payload_mass!r}")
        if lo > hi:
            raise ValueError(f"payload_mass range must be (low, high), got {payload_mass!r}")
        return (float(lo), float(hi))

    def _substeps(self, acc: np.ndarray) -> int:
        """The pilot step's 1 ms substeps, compiled (``teleop_env.loop``): updates ``self._F`` and
        adds the step's haptic and limit sums to ``acc``; returns the substeps completed (fewer
        than ``n_substeps`` after a blow-up)."""
        sim, haptics, ctl = self.sim, self.haptics, self.sim.controller
        m, d = sim.model, sim.data
        parts = (
            self.body.array,
            self._hmi.array,
            self.mapping.array,
            ctl.state.array,
            sim.command.array,
            ctl.array,
            ctl.schedule.table,
            haptics.array,
            haptics.buffer,
            d.sensordata,
            d.ctrl,
            acc,
            self._compensate,
            self.payload_mass,
        )
        self._F, done = pilot_step(
            MJ_STEP, m._address, d._address, d.warning.number, self.n_substeps, parts, self._F
        )
        return done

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

    def _geoms_of(self, body_name: str) -> set[int]:
        m = self.sim.model
        b = m.body(body_name).id
        return {g for g in range(m.ngeom) if m.geom_bodyid[g] == b}

    def _contact_events(self) -> tuple[bool, bool, bool]:
        """One pass over the contacts: (both pads squeeze the object while the grip is closed,
        the torso or head touches the floor, the object touches the floor)."""
        d, floor, obj, torso = self.sim.data, self._floor, self._obj_geoms, self._torso_geoms
        pads: set[int] = set()
        torso_down = obj_down = False
        for g1, g2 in d.contact.geom.tolist():
            for a, b in ((g1, g2), (g2, g1)):
                if a in self._pad_geoms and b in obj:
                    pads.add(a)
                elif a == floor:
                    torso_down = torso_down or b in torso
                    obj_down = obj_down or b in obj
        return self.body.grip >= 0.5 and len(pads) == 2, torso_down, obj_down

    def _measure_carried(self) -> None:
        """Update the controller's ``carried`` (kg): the weight on the hands, low-passed, measured
        once per pilot step, for the mappings that leave the payload to the pilot (Manual's
        haptics and legs; the others never read it)."""
        if self.mapping.payload_in_setpoint:
            return
        ctl = self.sim.controller
        gain = min(1.0, self.dt / self.sim.control.load_tau)
        ctl.carried += gain * (self._carried_load() / G - ctl.carried)

    def _carried_load(self) -> float:
        """The upward force the robot exerts on the object now, N: MuJoCo's contact forces between
        the robot's geoms and the object's (the force on geom2 of a contact is +frame^T f), as force
        sensing at the hands would give it (every robot-object contact counts)."""
        m, d, obj, robot = self.sim.model, self.sim.data, self._obj_geoms, self._robot_geoms
        f6 = self._f6
        total = 0.0
        for i, (g1, g2) in enumerate(d.contact.geom.tolist()):
            if g2 in obj and g1 in robot:
                sign = 1.0
            elif g1 in obj and g2 in robot:
                sign = -1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            frame = d.contact.frame[i]
            total += sign * (frame[2] * f6[0] + frame[5] * f6[1] + frame[8] * f6[2])
        return total

    def _update_compensation(self, hmi: HMICommand) -> None:
        """Left trigger, or (auto_trigger) latched on at a grasp and off when the grip opens."""
        if self.auto_trigger:
            if self._grasped:
                self._comp_latched = True
            if hmi.grip < 0.5:
                self._comp_latched = False
            self._compensate = self._comp_latched or hmi.trigger_left
        else:
            self._compensate = hmi.trigger_left

    def _dcm(self) -> tuple[float, float]:
        ctl = self.sim.controller
        s = ctl.state
        omega_R = math.sqrt(G / s.h_R)
        return s.theta_R + s.theta_R_dot / omega_R, ctl.theta_eq + ctl.theta_eq_dot / omega_R

    def _observation(self) -> np.ndarray:
        b, s, ctl = self.body, self.sim.controller.state, self.sim.controller
        obj = self.task.object_position()
        hands = self.sim.hands_centre()
        tdx, tdz = self.task.target_vector()
        return np.array(
            [
                b.theta_H,
                b.theta_H_dot,
                b.p_H,
                b.h_H,
                b.phi_1,
                b.phi_2,
                b.grip,
                self._F,
                float(b.at_limit),
                s.theta_R,
                s.theta_R_dot,
                s.x_R_dot,
                s.h_R,
                obj[0] - hands[0],
                obj[2] - hands[2],
                tdx,
                tdz,
                float(self._grasped),
                ctl.alpha,
                self.mapping.dcm_weight,
            ],
            dtype=np.float32,
        )

    def _info(self, terms: dict[str, float], clipped: int, unstable: bool = False,
              warnings: dict[str, int] | None = None) -> dict[str, Any]:  # fmt: skip
        b, ctl, cmd = self.body, self.sim.controller, self.sim.command
        s = ctl.state
        xi_R, xi_R_star = self._dcm()
        return {
            "sim_unstable": unstable,
            "mujoco_warnings": warnings or {},  # MuJoCo's counts since the reset, by kind (BADQACC, ...)
            "time": self._steps * self.dt,
            "theta_H": b.theta_H,
            "theta_H_dot": b.theta_H_dot,
            "xi_H": b.xi_H,
            "p_H": b.p_H,
            "h_H": b.h_H,
            "theta_R": s.theta_R,
            "theta_R_dot": s.theta_R_dot,
            "xi_R": xi_R,
            "theta_star": ctl.theta_eq,
            "xi_R_star": xi_R_star,
            "x_R": s.x_R,
            "x_R_dot": s.x_R_dot,
            "h_R": s.h_R,
            "h_R_des": cmd.h_des,
            "F_hmi": self._F,
            "F_ff": cmd.F_ff,
            "grasped": self._grasped,
            "compensation": ctl.alpha,
            "payload_mass": self.payload_mass,
            "is_success": self._success_time is not None,
            "fell": self._fell,
            "dropped": self._dropped,
            "lean_at_limit": bool(b.at_limit),
            "actions_clipped": clipped,
            "actions_clipped_total": self._clipped_total,
            "reward_terms": terms,
        }


TeleopEnv.__doc__ = f"""Haptic whole-body teleoperation of SATYRR: the pilot is the policy.

    Description
        The pilot stands in the HMI (a fixed-base inverted pendulum driven by their centre of
        pressure and pushed by the haptic force F_HMI), squats, moves their arms and squeezes.
        One mapping per ID turns that into the robot's reference: ``Velocity`` (lean -> base
        speed), ``DCM`` (DCM dynamic similarity with the payload setpoint theta*, Eqs. 11-13) or
        ``Manual`` (DCM with theta* = 0; the payload moment is fed back to the pilot). The robot's
        gain-scheduled LQR balances it at 1 kHz in MuJoCo. Each pilot step (``dt``, default 20 ms)
        runs ``n_substeps`` 1 ms steps of pilot body -> mapping -> controller -> MuJoCo -> haptics.

    Action space: ``Box(-1, 1, (7,))``, de-normalised affinely to the ranges below
{table(action_fields(PilotParams()), normalised=True)}

    Observation space: ``Box((20,))`` in SI units, what the pilot perceives
{table(OBSERVATION_FIELDS)}

    Rewards (``info["reward_terms"]``, their sum is the reward)
        progress  {REWARD_WEIGHTS["progress"]} per metre of the task's distance to its goal closed
        success   {REWARD_WEIGHTS["success"]} once when the task succeeds
        hold      {REWARD_WEIGHTS["hold"]} per step within the goal's tolerances (the hold before success)
        fall      {REWARD_WEIGHTS["fall"]} when the robot falls (|theta_R| > 45 deg or torso on the floor)
        drop      {REWARD_WEIGHTS["drop"]} when the object touches the floor
        effort    {REWARD_WEIGHTS["effort"]} x mean (F_HMI / F_max)^2 over the step: the pilot's effort

    Starting state
        Drawn by the task from the seed: the start position, the object's pose within a few cm,
        the target, and (``payload_mass=(low, high)``) the payload mass. The pilot starts
        synchronised with the robot.

    Episode end
        Terminated on success, fall or drop; truncated by the registration's TimeLimit.
        ``info["episode_metrics"]`` holds the metrics of ``teleop_env.metrics`` at termination
        (call ``env.unwrapped.episode_metrics()`` after a truncation).

    Arguments
        task, mapping; payload_mass (kg or (low, high)), mass_error (relative error of the known
        mass), K_fb, F_max (N), beta_z, k_v ((m/s)/rad), latency (s), pilot_rate (Hz),
        lean_limit_deg, auto_trigger (the environment pulls the compensation trigger at a grasp),
        render_mode, width, height, camera ("tracking" or "fpv"), and the parameter dataclasses
        robot, control, pilot, scene of ``teleop_env.params``.

    Version history
        v0: first release.
    """
