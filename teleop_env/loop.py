"""The environment's 1 kHz loop, compiled: for every 1 ms substep, the pilot's body -> the mapping
-> the robot's controller -> MuJoCo -> the haptic law and channel.

Each part keeps its state in a record (``teleop_env.records``) and its law in a kernel beside its
class; :func:`pilot_step` runs them and MuJoCo's own ``mj_step`` (the C function the Python
bindings wrap, called through ctypes) for all the substeps of a pilot step in one call, so that
the loop costs a fraction of the physics instead of more than the physics (issue 6).
"""

from __future__ import annotations

import ctypes

import mujoco
import mujoco._functions
import numba

from teleop_env.hmi.body import step_body
from teleop_env.hmi.haptics import push_force
from teleop_env.mappings.base import DCM, HYBRID, MANUAL, VELOCITY, retarget
from teleop_env.mappings.dcm import dcm_feedback, dcm_locomotion
from teleop_env.mappings.hybrid import hybrid_feedback, hybrid_locomotion, hybrid_switch
from teleop_env.mappings.manual import manual_feedback
from teleop_env.mappings.velocity import velocity_locomotion
from teleop_env.records import jit
from teleop_env.robot.controller import control

# The bindings' extension module resolves the symbol in the very libmujoco it is linked against;
# the model and data go in by the bindings' ``_address`` of their C structs (mujoco is pinned to
# 4.0.x). Called this way, a MuJoCo *error* (not a warning: an invalid model, say, or its stack
# overflowing) ends the process with MuJoCo's message where the bindings would raise
# ``mujoco.FatalError``. The generated models are validated and small, and the fuzzing of
# tests/env/test_properties.py (extreme actions and parameters) never reaches one; warnings,
# blow-ups included, are counted and handled as before.
MJ_STEP = ctypes.CDLL(mujoco._functions.__file__).mj_step
MJ_STEP.argtypes = (ctypes.c_void_p, ctypes.c_void_p)
MJ_STEP.restype = None
UNSTABLE_WARNINGS = (
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
    int(mujoco.mjtWarning.mjWARN_BADQACC),
)  # MuJoCo resets the state after these: a numerical blow-up
F_PEAK, F_SQ, F_ABS, N_LIMIT, N_SAT = range(5)  # the sums a pilot step keeps in ``acc``


@jit
def tick(parts, F: float, feel: bool, act: bool) -> float:
    """One substep boundary: with ``feel``, the haptic force after the physics step just taken
    (added to ``acc``); with ``act``, the next step's pilot body, mapping and controller (writes
    ``ctrl``). ``parts`` is the tuple (the records' arrays of the pilot's body, the HMI command,
    the mapping, the robot's state estimate, the robot command and the controller; the gain
    table; the haptic channel's array and delay line; MuJoCo's ``sensordata`` and ``ctrl``; the
    step's sums ``acc``; compensation on; the payload mass in kg). Returns the force the pilot
    feels now (N)."""
    (body, hmi, mapping, robot_state, command, controller, table, channel, buffer, sensordata,
     ctrl, acc, compensate, payload_mass) = parts  # fmt: skip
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


@numba.njit(cache=True, nogil=True)
def pilot_step(mj_step, model_ptr: int, data_ptr: int, warnings, n: int, parts, F: float) -> tuple:
    """``n`` substeps of the loop with MuJoCo (``mj_step`` on the model and data at these
    addresses) in between; ``warnings`` is ``data.warning.number``, ``parts`` those of
    :func:`tick`. Stops early when MuJoCo reports a blow-up (it has then reset the state, and its
    warning counts with it but for the one that fired: so this expects those counts at 0 when
    called, as they are in TeleopEnv, where a blow-up ends the episode). Returns (the force the
    pilot feels now in N, the substeps completed)."""
    unstable = _blow_ups(warnings)
    F = tick(parts, F, False, True)
    for i in range(n):
        mj_step(model_ptr, data_ptr)
        if _blow_ups(warnings) != unstable:
            return F, i
        F = tick(parts, F, True, i + 1 < n)
    return F, n


@jit
def _blow_ups(warnings) -> int:
    """How many times MuJoCo has found NaN or huge positions, velocities or accelerations."""
    total = 0
    for k in UNSTABLE_WARNINGS:
        total += warnings[k]
    return total
