"""SATYRR's whole-body controller at 1 kHz: balance (Eqs. 5-6), payload setpoint (Eqs. 7-10), yaw,
legs, arms and grip. It reads the robot's state from the simulated sensors (IMU, encoders) only.

Sign conventions: u = -K (q_R - q_des) + F_ff + u_fl with q_R = [x_R, theta_R, x_R_dot,
theta_R_dot]. The paper writes u = -K (q_des - q_R) - B^+ d_w with its own sign of K; ours is the
standard LQR sign, so our K is the negative of the paper's.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from teleop_env.params import ControlParams, G, RobotParams
from teleop_env.records import Record, jit
from teleop_env.robot.body import ARM_REST, BodyConstants, height_of_leg, leg_of_height
from teleop_env.robot.gains import GainSchedule, interpolate
from teleop_env.robot.payload import PayloadSetpoint, payload_angles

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


class RobotCommand(Record):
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


class RobotState(Record):
    """The state estimate the controller builds from its sensors."""

    x_R: float = 0.0
    x_R_dot: float = 0.0
    theta_R: float = 0.0
    theta_R_dot: float = 0.0
    yaw: float = 0.0
    yaw_dot: float = 0.0
    h_R: float = 0.0
    h_R_dot: float = 0.0
    arm_pos: tuple = (0.0,) * 6  # rad, shoulder pitch, roll, elbow: left, then right
    arm_vel: tuple = (0.0,) * 6  # rad/s


class WholeBodyController(BodyConstants):
    """Computes the nine actuator commands from the sensors and a :class:`RobotCommand`.

    After each call, ``theta_star``/``theta_star_dot`` (the setpoint tracked), ``theta_eq``/
    ``theta_eq_dot`` (the payload equilibrium of Eqs. 7-10, whether tracked or not), ``alpha`` (the
    compensation ramp, 0..1), ``u`` (total wheel force, N), ``wheel_saturated`` and the state
    estimate ``state`` describe what it did.
    """

    # Constants of the 1 kHz loop (from RobotParams, ControlParams and the sensor layout).
    dt: float
    h_R_min: float
    h_R_max: float
    r_w: float
    b_w: float
    tau_wheel: float
    omega_wheel_max: float
    F_leg_max: float
    tau_shoulder: float
    tau_roll: float
    tau_elbow: float
    phi_1_range: tuple = (0.0, 0.0)
    phi_2_range: tuple = (0.0, 0.0)
    m_on_legs: float  # kg, what rides on the leg joint
    g_fore: float  # N m per unit sine: a forearm's own gravity torque
    g_sh: float  # N m per unit sine: an arm's own gravity torque at the shoulder
    g_fore_kg: float  # N m per kg held in a hand, at the elbow
    g_sh_kg: float  # N m per kg held in a hand, at the shoulder
    mass_error: float
    compensation_ramp: float
    height_rate: float
    leg_kp: float
    leg_kd: float
    yaw_kp: float
    yaw_kd: float
    arm_kp: float
    arm_kd: float
    roll_kp: float
    roll_kd: float
    roll_open: float
    roll_squeeze: float
    squeeze_torque: float
    adr_quat: int  # addresses in data.sensordata: IMU quaternion, gyro, joint positions, velocities
    adr_gyro: int
    adr_pos: tuple = (0,) * len(JOINTS)
    adr_vel: tuple = (0,) * len(JOINTS)
    # The state.
    h_ref: float = 0.0  # m, the rate-limited height reference
    alpha: float = 0.0  # compensation ramp, 0..1
    theta_star: float = 0.0  # rad, the setpoint tracked
    theta_star_dot: float = 0.0
    theta_eq: float = 0.0  # rad, the equilibrium of Eqs. 7-10, tracked or not
    theta_eq_dot: float = 0.0
    payload_estimate: float = 0.0  # kg, the a-priori mass with its error
    carried: float = 0.0  # kg, the weight the hands measurably carry (the environment sets it)
    u: float = 0.0  # N, total wheel force
    wheel_saturated: bool = False

    def __init__(self, model: mujoco.MjModel, robot: RobotParams, control: ControlParams) -> None:
        def adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        c = control
        L1, L2 = robot.L_1, robot.L_2
        super().__init__(
            robot,
            dt=float(model.opt.timestep),
            h_R_min=robot.h_R_min,
            h_R_max=robot.h_R_max,
            r_w=robot.r_w,
            b_w=robot.b_w,
            tau_wheel=robot.tau_wheel,
            omega_wheel_max=robot.omega_wheel_max,
            F_leg_max=robot.leg_force_limit,
            tau_shoulder=robot.tau_shoulder,
            tau_roll=robot.tau_roll,
            tau_elbow=robot.tau_elbow,
            phi_1_range=robot.phi_1_range,
            phi_2_range=robot.phi_2_range,
            m_on_legs=robot.m_torso + 2 * robot.m_arm,
            g_fore=G * robot.m_forearm * L2 / 2,
            g_sh=G * (robot.m_upper_arm * L1 / 2 + robot.m_forearm * L1),
            g_fore_kg=G * L2,
            g_sh_kg=G * L1,
            **{n: getattr(c, n) for n in _CONTROL_FIELDS},
            adr_quat=adr("imu_quat"),
            adr_gyro=adr("imu_gyro"),
            adr_pos=tuple(adr(f"{j}_pos") for j in JOINTS),
            adr_vel=tuple(adr(f"{j}_vel") for j in JOINTS),
        )
        self.c = control
        self.schedule = GainSchedule(robot, control)
        self.setpoint = PayloadSetpoint(robot)
        self.state = RobotState()
        self.ctrl = np.zeros(len(JOINTS))
        self.reset()

    def reset(self, h_R: float | None = None) -> None:
        self.h_ref = self.p.h_R_nom if h_R is None else h_R
        self.alpha = 0.0
        self.theta_star = self.theta_star_dot = 0.0
        self.theta_eq = self.theta_eq_dot = 0.0
        self.payload_estimate = 0.0
        self.carried = 0.0
        self.u = 0.0
        self.wheel_saturated = False

    def compute(self, sensordata: np.ndarray, cmd: RobotCommand) -> np.ndarray:
        """The actuator commands (``ctrl``, in the order of ``JOINTS``) for this 1 ms step.

        ``ctrl`` holds what this method computed last; the environment's compiled loop writes its
        commands straight into MuJoCo's ``data.ctrl`` instead."""
        control(self.array, self.state.array, cmd.array, self.schedule.table, sensordata, self.ctrl)
        return self.ctrl


_CONTROL_FIELDS = (
    "mass_error",
    "compensation_ramp",
    "height_rate",
    "leg_kp",
    "leg_kd",
    "yaw_kp",
    "yaw_kd",
    "arm_kp",
    "arm_kd",
    "roll_kp",
    "roll_kd",
    "roll_open",
    "roll_squeeze",
    "squeeze_torque",
)


@jit
def read_sensors(k, sensordata, state) -> None:
    """The state estimate (a :class:`RobotState` record) from the IMU quaternion and gyro and the
    encoders, with the sensor addresses of the controller record ``k``."""
    s = sensordata
    q = k.adr_quat
    w, x, y, z = s[q], s[q + 1], s[q + 2], s[q + 3]
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - x * z))))
    theta_dot = s[k.adr_gyro + 1]
    pos, vel = k.adr_pos, k.adr_vel
    # Absolute wheel angles are the encoder angles plus the body's pitch.
    ql, qr = s[pos[0]], s[pos[1]]
    vl, vr = s[vel[0]], s[vel[1]]
    state.theta_R = theta
    state.theta_R_dot = theta_dot
    state.x_R = k.r_w * (0.5 * (ql + qr) + theta)
    state.x_R_dot = k.r_w * (0.5 * (vl + vr) + theta_dot)
    state.yaw = k.r_w * (qr - ql) / k.b_w
    state.yaw_dot = k.r_w * (vr - vl) / k.b_w
    state.h_R = height_of_leg(k, s[pos[2]])
    state.h_R_dot = k.dh_dq * s[vel[2]]
    for i in range(6):
        state.arm_pos[i] = s[pos[3 + i]]
        state.arm_vel[i] = s[vel[3 + i]]


@jit
def control(controller, robot_state, command, table, sensordata, ctrl) -> None:
    """:meth:`WholeBodyController.compute` on the records' arrays: writes ``ctrl``."""
    k, s, cmd = controller[0], robot_state[0], command[0]
    read_sensors(k, sensordata, s)
    dt = k.dt
    m_est = cmd.payload_mass * (1.0 + k.mass_error)

    # Payload setpoint, with the compensation ramped at 1 / compensation_ramp per second.
    target = 1.0 if cmd.compensate else 0.0
    step = dt / k.compensation_ramp
    alpha_dot = 0.0
    if k.alpha < target:
        k.alpha = min(target, k.alpha + step)
        alpha_dot = 1.0 / k.compensation_ramp
    elif k.alpha > target:
        k.alpha = max(target, k.alpha - step)
        alpha_dot = -1.0 / k.compensation_ramp
    ap, av = s.arm_pos, s.arm_vel
    phi_1 = 0.5 * (ap[0] + ap[3])
    phi_2 = 0.5 * (ap[2] + ap[5])
    k.payload_estimate = m_est
    k.theta_eq, k.theta_eq_dot, own, own_dot = payload_angles(
        k,
        s.h_R,
        phi_1,
        phi_2,
        k.alpha * m_est,
        0.5 * (av[0] + av[3]),
        0.5 * (av[2] + av[5]),
        alpha_dot * m_est,
        s.h_R_dot,
    )
    if cmd.payload_in_setpoint:
        k.theta_star, k.theta_star_dot = k.theta_eq, k.theta_eq_dot
    else:
        k.theta_star, k.theta_star_dot = own, own_dot

    # Legs: rate-limited height reference, PD with gravity feed-forward of what rides on them.
    h_des = min(max(cmd.h_des, k.h_R_min), k.h_R_max)
    dh = k.height_rate * dt
    h_step = min(max(h_des - k.h_ref, -dh), dh)
    k.h_ref += h_step
    q_leg = leg_of_height(k, s.h_R)
    q_dot = s.h_R_dot / k.dh_dq
    # What the legs and arms carry: the known mass, ramped in with the compensation, so that
    # closing the hands on an object still resting on its stand does not fling the arms up. In
    # Manual (no payload in the setpoint) the robot uses no a-priori mass: the arms carry the
    # weight only as far as the pilot raises them (so it comes on as gradually as the pilot
    # lifts), the legs the weight the hands measurably carry.
    held = k.alpha * m_est if cmd.grip > 0.5 and cmd.payload_in_setpoint else 0.0
    m_up = k.m_on_legs + (held if cmd.payload_in_setpoint else k.carried)
    q_ref_dot = h_step / dt / k.dh_dq
    F_dyn = k.leg_kp * (leg_of_height(k, k.h_ref) - q_leg) + k.leg_kd * (q_ref_dot - q_dot)
    F_leg = m_up * G * math.cos(s.theta_R) + F_dyn

    # Balance (Eq. 6) with leg-force cancellation (Eq. 5).
    K0, K1, K2, K3, k_fl = interpolate(table, s.h_R)
    e_theta = s.theta_R - (k.theta_star + cmd.theta_ref)
    e_theta_dot = s.theta_R_dot - (k.theta_star_dot + cmd.theta_dot_ref)
    u = -K1 * e_theta - K3 * e_theta_dot + cmd.F_ff + k_fl * F_dyn * math.sin(s.theta_R)
    if cmd.position_gain > 0.0:
        u -= cmd.position_gain * (K0 * (s.x_R - cmd.x_des) + K2 * (s.x_R_dot - cmd.x_dot_des))
    k.u = u

    # Wheels: common torque r_w u, yaw PD as a differential torque (right wheel is -y).
    yaw_err = (cmd.yaw_des - s.yaw + math.pi) % (2 * math.pi) - math.pi
    tau_yaw = k.yaw_kp * yaw_err - k.yaw_kd * s.yaw_dot
    tau = 0.5 * k.r_w * u
    tl, tr = tau - 0.5 * tau_yaw, tau + 0.5 * tau_yaw
    # A DC motor's torque-speed line: the torque that drives the wheel on falls linearly from
    # tau_wheel at rest to 0 at the no-load speed; braking keeps the full (current) limit. So a
    # robot that leans off balance cannot roll on at any speed: past its reserve it falls.
    spin = (s.x_R_dot / k.r_w) / k.omega_wheel_max  # both wheels; yaw rates here are small
    hi = k.tau_wheel * min(max(1.0 - spin, 0.0), 1.0)
    lo = -k.tau_wheel * min(max(1.0 + spin, 0.0), 1.0)
    k.wheel_saturated = not (lo < tl < hi and lo < tr < hi)
    ctrl[0] = min(max(tl, lo), hi)
    ctrl[1] = min(max(tr, lo), hi)
    ctrl[2] = min(max(F_leg, -k.F_leg_max), k.F_leg_max)

    # Arms: joint PD with gravity compensation of the links and half the held object each.
    phi_1_des = min(max(cmd.phi_1, k.phi_1_range[0]), k.phi_1_range[1])
    phi_2_des = min(max(cmd.phi_2, k.phi_2_range[0]), k.phi_2_range[1])
    m_o = 0.5 * held
    grip = min(max(cmd.grip, 0.0), 1.0)
    roll_des = k.roll_open + grip * (k.roll_squeeze - k.roll_open)
    roll_floor = -max(k.squeeze_torque * grip, 1.0)
    k_fore = k.g_fore + m_o * k.g_fore_kg
    k_sh = k.g_sh + m_o * k.g_sh_kg
    for j in (0, 3):
        a1 = s.theta_R + ap[j]
        g_fore = k_fore * math.sin(a1 + ap[j + 2])
        g_sh = k_sh * math.sin(a1) + g_fore
        t1 = k.arm_kp * (phi_1_des - ap[j]) - k.arm_kd * av[j] - g_sh
        t2 = k.arm_kp * (phi_2_des - ap[j + 2]) - k.arm_kd * av[j + 2] - g_fore
        tr_ = k.roll_kp * (roll_des - ap[j + 1]) - k.roll_kd * av[j + 1]
        ctrl[3 + j] = min(max(t1, -k.tau_shoulder), k.tau_shoulder)
        ctrl[4 + j] = min(max(tr_, roll_floor), k.tau_roll)
        ctrl[5 + j] = min(max(t2, -k.tau_elbow), k.tau_elbow)
