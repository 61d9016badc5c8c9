"""SATYRR's whole-body controller at 1 kHz: balance (Eqs. 5-6), payload setpoint (Eqs. 7-10), yaw,
legs, arms and grip. It reads the robot's state from the simulated sensors (IMU, encoders) only.

Sign conventions: u = -K (q_R - q_des) + F_ff + u_fl with q_R = [x_R, theta_R, x_R_dot,
theta_R_dot]. The paper writes u = -K (q_des - q_R) - B^+ d_w with its own sign of K; ours is the
standard LQR sign, so our K is the negative of the paper's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco

from teleop_env.params import ControlParams, G, RobotParams
from teleop_env.robot.body import ARM_REST, BodyModel
from teleop_env.robot.gains import GainSchedule
from teleop_env.robot.payload import PayloadSetpoint

JOINTS = (
    "wheel_left",
    "wheel_right",
    "leg",
    "shoulder_pitch_left",
    "shoulder_roll_left",
    "elbow_left",
    "shoulder_pitch_right",
    "shoulder_roll_right",
    "elbow_right",
)
"""Actuated joints, in the order of the actuators and of the joint sensors."""


@dataclass
class RobotCommand:
    """The reference a mapping sends to the robot (SI units; angles in rad).

    The balance controller tracks theta_des = theta* + theta_ref and theta_des_dot = theta*_dot +
    theta_dot_ref, where theta* is the setpoint of Eqs. 7-10 that puts the CoM over the axle: of
    the robot and its held payload, or (``payload_in_setpoint`` off, the Manual mapping) of the
    robot's own body and arms only, leaving the payload to the pilot.
    """

    x_des: float = 0.0  # m, wheel position reference
    x_dot_des: float = 0.0  # m/s
    theta_ref: float = 0.0  # rad, pitch on top of theta* (the pilot's lean in the DCM mapping)
    theta_dot_ref: float = 0.0  # rad/s
    F_ff: float = 0.0  # N, feed-forward cart force (Eq. 12)
    position_gain: float = 1.0  # weight of the wheel position and velocity gains: 0 releases them (DCM)
    h_des: float = 0.40  # m, CoM height reference (Eq. 4)
    yaw_des: float = 0.0  # rad, heading reference
    phi_1: float = ARM_REST[0]  # rad, shoulder pitch of both arms
    phi_2: float = ARM_REST[1]  # rad, elbow of both arms
    grip: float = 0.0  # 0 open .. 1 full squeeze
    payload_mass: float = 0.0  # kg, the object's mass as known before the grasp
    compensate: bool = False  # payload compensation (left trigger); ramps in and out
    payload_in_setpoint: bool = True  # False: theta* leaves the payload out (Manual)


@dataclass
class RobotState:
    """The state estimate the controller builds from its sensors."""

    x_R: float = 0.0
    x_R_dot: float = 0.0
    theta_R: float = 0.0
    theta_R_dot: float = 0.0
    yaw: float = 0.0
    yaw_dot: float = 0.0
    h_R: float = 0.0
    h_R_dot: float = 0.0
    arm_pos: list[float] = field(default_factory=lambda: [0.0] * 6)
    arm_vel: list[float] = field(default_factory=lambda: [0.0] * 6)


class SensorReader:
    """Turns ``data.sensordata`` into a :class:`RobotState` (IMU quaternion and gyro, encoders)."""

    def __init__(self, model: mujoco.MjModel, robot: RobotParams) -> None:
        def adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        self.quat = adr("imu_quat")
        self.gyro = adr("imu_gyro")
        self.pos = [adr(f"{j}_pos") for j in JOINTS]
        self.vel = [adr(f"{j}_vel") for j in JOINTS]
        self.r_w, self.b_w = robot.r_w, robot.b_w
        self.body = BodyModel(robot)

    def read(self, sensordata, state: RobotState) -> RobotState:
        s = sensordata.tolist()  # Python floats: numpy scalars would slow every operation below
        w, x, y, z = s[self.quat], s[self.quat + 1], s[self.quat + 2], s[self.quat + 3]
        theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - x * z))))
        theta_dot = s[self.gyro + 1]
        pos, vel = self.pos, self.vel
        # Absolute wheel angles are the encoder angles plus the body's pitch.
        ql, qr = s[pos[0]], s[pos[1]]
        vl, vr = s[vel[0]], s[vel[1]]
        state.theta_R = theta
        state.theta_R_dot = theta_dot
        state.x_R = self.r_w * (0.5 * (ql + qr) + theta)
        state.x_R_dot = self.r_w * (0.5 * (vl + vr) + theta_dot)
        state.yaw = self.r_w * (qr - ql) / self.b_w
        state.yaw_dot = self.r_w * (vr - vl) / self.b_w
        state.h_R = self.body.h_of_q(s[pos[2]])
        state.h_R_dot = self.body.dh_dq * s[vel[2]]
        for i in range(6):
            state.arm_pos[i] = s[pos[3 + i]]
            state.arm_vel[i] = s[vel[3 + i]]
        return state


class WholeBodyController:
    """Computes the nine actuator commands from the sensors and a :class:`RobotCommand`.

    After each call, ``theta_star``/``theta_star_dot`` (the setpoint tracked), ``theta_eq``/
    ``theta_eq_dot`` (the payload equilibrium of Eqs. 7-10, whether tracked or not), ``alpha`` (the
    compensation ramp, 0..1), ``u`` (total wheel force, N), ``wheel_saturated`` and the state
    estimate ``state`` describe what it did.
    """

    def __init__(self, model: mujoco.MjModel, robot: RobotParams, control: ControlParams) -> None:
        self.p, self.c = robot, control
        self.body = BodyModel(robot)
        self.schedule = GainSchedule(robot, control)
        self.setpoint = PayloadSetpoint(robot)
        self.sensors = SensorReader(model, robot)
        self.dt = float(model.opt.timestep)
        self.state = RobotState()
        self.ctrl = [0.0] * len(JOINTS)
        # Derived constants as plain floats: the loop runs at 1 kHz.
        self._m_on_legs = robot.m_torso + 2 * robot.m_arm
        self._F_leg_max = robot.leg_force_limit
        L1, L2 = robot.L_1, robot.L_2
        # Gravity torques: the links' own (N m per unit sine) and per kg held in a hand.
        self._g_fore = G * robot.m_forearm * L2 / 2
        self._g_sh = G * (robot.m_upper_arm * L1 / 2 + robot.m_forearm * L1)
        self._g_fore_kg, self._g_sh_kg = G * L2, G * L1
        self.reset()

    def reset(self, h_R: float | None = None) -> None:
        self.h_ref = self.p.h_R_nom if h_R is None else h_R
        self.alpha = 0.0  # compensation ramp, 0..1
        self.theta_star = self.theta_star_dot = 0.0  # the setpoint tracked
        self.theta_eq = self.theta_eq_dot = 0.0  # the equilibrium of Eqs. 7-10, tracked or not
        self.payload_estimate = 0.0  # kg, the a-priori mass with its error
        self.u = 0.0
        self.wheel_saturated = False

    def compute(self, sensordata, cmd: RobotCommand) -> list[float]:
        p, c = self.p, self.c
        s = self.sensors.read(sensordata, self.state)
        dt = self.dt
        m_est = cmd.payload_mass * (1.0 + c.mass_error)

        # Payload setpoint, with the compensation ramped at 1 / compensation_ramp per second.
        target = 1.0 if cmd.compensate else 0.0
        step = dt / c.compensation_ramp
        alpha_dot = 0.0
        if self.alpha < target:
            self.alpha = min(target, self.alpha + step)
            alpha_dot = 1.0 / c.compensation_ramp
        elif self.alpha > target:
            self.alpha = max(target, self.alpha - step)
            alpha_dot = -1.0 / c.compensation_ramp
        ap, av = s.arm_pos, s.arm_vel
        phi_1 = 0.5 * (ap[0] + ap[3])
        phi_2 = 0.5 * (ap[2] + ap[5])
        self.payload_estimate = m_est
        (self.theta_eq, self.theta_eq_dot), own = self.setpoint.both(
            s.h_R,
            phi_1,
            phi_2,
            self.alpha * m_est,
            0.5 * (av[0] + av[3]),
            0.5 * (av[2] + av[5]),
            alpha_dot * m_est,
            s.h_R_dot,
        )
        if cmd.payload_in_setpoint:
            self.theta_star, self.theta_star_dot = self.theta_eq, self.theta_eq_dot
        else:
            self.theta_star, self.theta_star_dot = own

        # Legs: rate-limited height reference, PD with gravity feed-forward of what rides on them.
        h_des = min(max(cmd.h_des, p.h_R_min), p.h_R_max)
        dh = c.height_rate * dt
        h_step = min(max(h_des - self.h_ref, -dh), dh)
        self.h_ref += h_step
        body = self.body
        q_leg = body.q_of_h(s.h_R)
        q_dot = s.h_R_dot / body.dh_dq
        # What the legs and arms carry: the known mass, ramped in with the compensation, so that
        # closing the hands on an object still resting on its stand does not fling the arms up.
        held = self.alpha * m_est if cmd.grip > 0.5 else 0.0
        m_up = self._m_on_legs + held
        q_ref_dot = h_step / dt / body.dh_dq
        F_dyn = c.leg_kp * (body.q_of_h(self.h_ref) - q_leg) + c.leg_kd * (q_ref_dot - q_dot)
        F_leg = m_up * G * math.cos(s.theta_R) + F_dyn

        # Balance (Eq. 6) with leg-force cancellation (Eq. 5).
        K, k_fl = self.schedule.gains(s.h_R)
        e_theta = s.theta_R - (self.theta_star + cmd.theta_ref)
        e_theta_dot = s.theta_R_dot - (self.theta_star_dot + cmd.theta_dot_ref)
        u = -K[1] * e_theta - K[3] * e_theta_dot + cmd.F_ff + k_fl * F_dyn * math.sin(s.theta_R)
        if cmd.position_gain > 0.0:
            u -= cmd.position_gain * (K[0] * (s.x_R - cmd.x_des) + K[2] * (s.x_R_dot - cmd.x_dot_des))
        self.u = u

        # Wheels: common torque r_w u, yaw PD as a differential torque (right wheel is -y).
        yaw_err = (cmd.yaw_des - s.yaw + math.pi) % (2 * math.pi) - math.pi
        tau_yaw = c.yaw_kp * yaw_err - c.yaw_kd * s.yaw_dot
        tau = 0.5 * p.r_w * u
        lim = p.tau_wheel
        tl, tr = tau - 0.5 * tau_yaw, tau + 0.5 * tau_yaw
        self.wheel_saturated = abs(tl) >= lim or abs(tr) >= lim
        ctrl = self.ctrl
        ctrl[0] = min(max(tl, -lim), lim)
        ctrl[1] = min(max(tr, -lim), lim)
        F_max = self._F_leg_max
        ctrl[2] = min(max(F_leg, -F_max), F_max)

        # Arms: joint PD with gravity compensation of the links and half the held object each.
        lo1, hi1 = p.phi_1_range
        lo2, hi2 = p.phi_2_range
        phi_1_des = min(max(cmd.phi_1, lo1), hi1)
        phi_2_des = min(max(cmd.phi_2, lo2), hi2)
        m_o = 0.5 * held
        grip = min(max(cmd.grip, 0.0), 1.0)
        roll_des = c.roll_open + grip * (c.roll_squeeze - c.roll_open)
        roll_floor = -max(c.squeeze_torque * grip, 1.0)
        k_fore = self._g_fore + m_o * self._g_fore_kg
        k_sh = self._g_sh + m_o * self._g_sh_kg
        for k in (0, 3):
            a1 = s.theta_R + ap[k]
            g_fore = k_fore * math.sin(a1 + ap[k + 2])
            g_sh = k_sh * math.sin(a1) + g_fore
            t1 = c.arm_kp * (phi_1_des - ap[k]) - c.arm_kd * av[k] - g_sh
            t2 = c.arm_kp * (phi_2_des - ap[k + 2]) - c.arm_kd * av[k + 2] - g_fore
            tr_ = c.roll_kp * (roll_des - ap[k + 1]) - c.roll_kd * av[k + 1]
            ctrl[3 + k] = min(max(t1, -p.tau_shoulder), p.tau_shoulder)
            ctrl[4 + k] = min(max(tr_, roll_floor), p.tau_roll)
            ctrl[5 + k] = min(max(t2, -p.tau_elbow), p.tau_elbow)
        return ctrl
