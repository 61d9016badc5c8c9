"""The environment's 1 kHz loop, compiled: for every 1 ms substep, the pilot's body -> the mapping
-> the robot's controller -> (MuJoCo, stepped by the caller) -> the haptic law and channel.

Each part keeps its state in a record (``teleop_env.records``) and its law in a kernel beside its
class; here they run in order with one call per substep, which costs about what one numba call
costs (a few microseconds), so that the loop is no longer dominated by Python (issue 6).
"""

from __future__ import annotations

from teleop_env.hmi.body import step_body
from teleop_env.hmi.haptics import push_force
from teleop_env.mappings.base import DCM, HYBRID, MANUAL, VELOCITY, retarget
from teleop_env.mappings.dcm import dcm_feedback, dcm_locomotion
from teleop_env.mappings.hybrid import hybrid_feedback, hybrid_locomotion, hybrid_switch
from teleop_env.mappings.manual import manual_feedback
from teleop_env.mappings.velocity import velocity_locomotion
from teleop_env.records import jit
from teleop_env.robot.controller import control

F_PEAK, F_SQ, F_ABS, N_LIMIT, N_SAT = range(5)  # the sums a pilot step keeps in ``acc``


@jit
def tick(
    body,
    hmi,
    mapping,
    robot_state,
    command,
    controller,
    table,
    channel,
    buffer,
    sensordata,
    ctrl,
    acc,
    compensate: bool,
    payload_mass: float,
    F: float,
    feel: bool,
    act: bool,
) -> float:
    """One substep boundary: with ``feel``, the haptic force after the physics step just taken
    (added to ``acc``); with ``act``, the next step's pilot body, mapping and controller (writes
    ``ctrl``). Takes the records' arrays; returns the force the pilot feels now (N)."""
    b, m, s, k = body[0], mapping[0], robot_state[0], controller[0]
    if feel:
        if m.kind == VELOCITY:
            F_fb = 0.0
        elif m.kind == DCM:
            F_fb = dcm_feedback(m, b, s, k)
        elif m.kind == MANUAL:
            F_fb = manual_feedback(m, b, s, k)
        else:
            F_fb = hybrid_feedback(m, b, s, k)
        F = push_force(channel, buffer, F_fb)
        aF = abs(F)
        acc[F_PEAK] = max(acc[F_PEAK], aF)
        acc[F_SQ] += F * F
        acc[F_ABS] += aF
        acc[N_LIMIT] += b.at_limit
        acc[N_SAT] += k.wheel_saturated
    if act:
        step_body(body, hmi, F)
        c = command[0]
        if m.kind == HYBRID:
            hybrid_switch(m, hmi[0], s)
        retarget(m, b, c, compensate, payload_mass)
        if m.kind == VELOCITY:
            velocity_locomotion(m, b, s, c)
        elif m.kind == HYBRID:
            hybrid_locomotion(m, b, s, c)
        else:
            dcm_locomotion(m, b, s, c)
        control(controller, robot_state, command, table, sensordata, ctrl)
    return F
