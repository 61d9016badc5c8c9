"""The environment's 1 kHz loop, compiled: for every 1 ms substep, the pilot's body -> the mapping
-> the robot's controller -> MuJoCo -> the haptic law and channel.

Each part keeps its state in a record (``teleop_env.records``) and its law in a kernel beside its
class; :func:`pilot_step` runs them and MuJoCo's own ``mj_step`` (the C function the Python
bindings wrap, called through ctypes) for all the substeps of a pilot step in one call, so that
the loop costs a fraction of the physics instead of more than the physics (issue 6).
"""

from __future__ import annotations

import ctypes
from collections import namedtuple

import mujoco
import mujoco._functions
import numba

from teleop_env.hmi.body import step_body
from teleop_env.hmi.haptics import push_force
from teleop_env.mappings.base import feedback, locomotion, retarget, switch
from teleop_env.records import Record, jit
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


class StepSums(Record):
    """What a pilot step's substeps add up, for the metrics and the effort reward."""

    F_peak: float = 0.0  # N, the largest |F_HMI|
    F_sq: float = 0.0  # N^2, the sum of F_HMI^2
    F_abs: float = 0.0  # N, the sum of |F_HMI|
    n_limit: float = 0.0  # substeps with the pilot's lean against the workspace stop
    n_sat: float = 0.0  # substeps with a wheel torque saturated


LoopParts = namedtuple(
    "LoopParts",
    (
        "body",  # PilotBody.array
        "hmi",  # HMICommand.array
        "mapping",  # the mapping's record array
        "robot_state",  # RobotState.array
        "command",  # RobotCommand.array
        "controller",  # WholeBodyController.array
        "gains",  # GainSchedule.table
        "channel",  # HapticChannel.array
        "delay_line",  # HapticChannel.buffer
        "sensordata",  # MuJoCo's data.sensordata
        "ctrl",  # MuJoCo's data.ctrl
        "sums",  # StepSums.array
        "io",  # LoopIO.array
    ),
)
"""What the loop reads and writes, by name: arrays only, so that an environment builds its parts
once per episode and a batch of them passes to compiled code as one list."""


class LoopIO(Record):
    """What the environment tells the loop at each pilot step, and the loop answers."""

    F: float = 0.0  # N, the force the pilot feels now (in: at the step's start; out: at its end)
    compensate: bool = False  # payload compensation on (the trigger)
    payload_mass: float = 0.0  # kg, the object's mass as known before the grasp
    done: int = 0  # out: the substeps completed (fewer than asked after a blow-up)


@jit
def tick(parts, F: float, feel: bool, act: bool) -> float:
    """One substep boundary: with ``feel``, the haptic force after the physics step just taken
    (added to the step's sums); with ``act``, the next step's pilot body, mapping and controller
    (writes ``ctrl``). ``parts`` is a :data:`LoopParts`. Returns the force the pilot feels now (N)."""
    b, m, s, k = parts.body[0], parts.mapping[0], parts.robot_state[0], parts.controller[0]
    if feel:
        F = push_force(parts.channel, parts.delay_line, feedback(m, b, s, k))
        sums = parts.sums[0]
        aF = abs(F)
        sums.F_peak = max(sums.F_peak, aF)
        sums.F_sq += F * F
        sums.F_abs += aF
        sums.n_limit += b.at_limit
        sums.n_sat += k.wheel_saturated
    if act:
        step_body(parts.body, parts.hmi, F)
        c = parts.command[0]
        switch(m, parts.hmi[0], s)
        io = parts.io[0]
        retarget(m, b, c, io.compensate, io.payload_mass)
        locomotion(m, b, s, c)
        control(parts.controller, parts.robot_state, parts.command, parts.gains, parts.sensordata, parts.ctrl)
    return F


@numba.njit(cache=True, nogil=True)
def pilot_step(mj_step, model_ptr: int, data_ptr: int, warnings, n: int, parts) -> None:
    """``n`` substeps of the loop with MuJoCo (``mj_step`` on the model and data at these
    addresses) in between; ``warnings`` is ``data.warning.number``, ``parts`` those of
    :func:`tick`, whose ``sums`` it zeroes first. Stops early when MuJoCo reports a blow-up (it has
    then reset the state, and its warning counts with it but for the one that fired: so this
    expects those counts at 0 when called, as they are in TeleopEnv, where a blow-up ends the
    episode). Writes the force the pilot feels now (N) and the substeps completed to ``parts.io``."""
    sums, io = parts.sums[0], parts.io[0]
    sums.F_peak = sums.F_sq = sums.F_abs = sums.n_limit = sums.n_sat = 0.0
    unstable = _blow_ups(warnings)
    F = tick(parts, io.F, False, True)
    io.done = n
    for i in range(n):
        mj_step(model_ptr, data_ptr)
        if _blow_ups(warnings) != unstable:
            io.done = i
            break
        F = tick(parts, F, True, i + 1 < n)
    io.F = F


@numba.njit(cache=True, nogil=True, parallel=True)
def pilot_steps(mj_step, model_ptrs, data_ptrs, warnings, n: int, parts, stepping) -> None:
    """:func:`pilot_step` for the environments of a batch where ``stepping`` (a bool array) is
    set, spread over numba's threads (one per core): ``model_ptrs`` and ``data_ptrs`` are int64
    arrays of addresses, ``warnings`` and ``parts`` numba typed lists, item i of each for
    environment i. The environments share nothing, so each runs exactly as it would alone."""
    for i in numba.prange(len(parts)):
        if stepping[i]:
            pilot_step(mj_step, model_ptrs[i], data_ptrs[i], warnings[i], n, parts[i])


@jit
def _blow_ups(warnings) -> int:
    """How many times MuJoCo has found NaN or huge positions, velocities or accelerations."""
    total = 0
    for k in UNSTABLE_WARNINGS:
        total += warnings[k]
    return total
