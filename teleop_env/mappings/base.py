"""What every mapping shares: height retargeting (Eq. 4), arm retargeting (joint angles 1:1 within
the robot's ranges), grip, and how the compiled loop finds a mapping's laws.

A mapping is a :class:`Mapping` subclass in a module of its own (docs/extending.md): its record
fields are its constants and its state, and three compiled kernels are its laws,

    switch_kernel(m, hmi, state)             once per 1 ms before the reference (optional)
    locomotion_kernel(m, body, state, cmd)   the locomotion part of the robot's reference
    feedback_kernel(m, body, state, ctl)     the haptic law F_fb (N, > 0 pushes the pilot forward)

on record elements of the mapping, the pilot's body, the robot's state estimate and command and
the controller. The loop (``teleop_env.loop``) calls :func:`switch`, :func:`locomotion` and
:func:`feedback`, which resolve, by the numba type of the mapping's record, to that class's kernels
when the loop is compiled: adding a mapping never touches the loop.
"""

from __future__ import annotations

import functools
import hashlib
import math
import sys
from pathlib import Path
from typing import ClassVar

import numba
from numba.extending import overload

from teleop_env.hmi.body import HMICommand, PilotBody
from teleop_env.params import G, MappingParams, PilotParams, RobotParams
from teleop_env.records import Record, jit
from teleop_env.robot.controller import RobotCommand, RobotState, WholeBodyController

_BY_TYPE: dict[object, type[Mapping]] = {}
"""Every mapping class by the numba type of its record: the compiled loop's dispatch table."""


@functools.cache
def _loop_sources() -> bytes:
    """The source of everything the compiled loop calls (numba's disk cache watches only the file
    of the cached function, loop.py, so a mapping's record type carries this digest instead)."""
    root = Path(__file__).resolve().parents[1]
    files = [root / "loop.py", root / "records.py", root / "params.py"]
    files += sorted(f for part in ("hmi", "mappings", "robot") for f in (root / part).glob("*.py"))
    return b"".join(f.read_bytes() for f in files)


def _digest(module: str) -> str:
    file = getattr(sys.modules.get(module), "__file__", None)
    own = Path(file).read_bytes() if file else module.encode()
    return hashlib.sha256(_loop_sources() + own).hexdigest()[:12]


class Mapping(Record):
    """Turns the pilot's state into the robot's reference and the robot's state into a force law.

    Traits the pilots read (class attributes): ``lean_sets`` ("speed": the lean commands the base
    velocity; "pitch": it pitches the robot, which rolls), ``switchable`` (the right trigger
    switches between mappings), and the record field ``payload_in_setpoint`` (the robot's setpoint
    theta* balances the payload too; False leaves it to the pilot).
    """

    name: ClassVar[str] = "base"
    lean_sets: ClassVar[str] = "pitch"
    switchable: ClassVar[bool] = False
    locomotion_kernel: ClassVar[object]
    feedback_kernel: ClassVar[object]
    switch_kernel: ClassVar[object | None] = None

    payload_in_setpoint: bool = True
    dcm_weight: float = 0.0  # how much the DCM law drives locomotion now, 0..1 (observed by the pilot)
    # Constants, from the parameter objects.
    dt: float  # s
    beta_z: float  # Eq. 4
    h_R_nom: float  # m
    h_R_min: float  # m
    h_R_max: float  # m
    h_H_nom: float  # m
    phi_1_range: tuple = (0.0, 0.0)  # rad, the robot's shoulder pitch range
    phi_2_range: tuple = (0.0, 0.0)  # rad, the robot's elbow range
    L_1: float  # m
    L_2: float  # m
    k_v: float  # (m/s)/rad
    v_max: float  # m/s
    v_tau: float  # s
    F_ff_star: float  # -
    gamma_H: float  # N/rad, m_H g
    gamma_R: float  # N/rad, m_R g
    switch_time: float  # s

    def __init_subclass__(cls, **kwargs: object) -> None:
        if "name" in cls.__dict__:  # a concrete mapping: its own record type, dispatched on
            cls.dtype_tag = f"mapping_{cls.name}_{_digest(cls.__module__)}"
        super().__init_subclass__(**kwargs)
        if "name" in cls.__dict__:
            if cls.lean_sets not in ("speed", "pitch"):
                raise TypeError(f"{cls.__name__}.lean_sets must be 'speed' or 'pitch', got {cls.lean_sets!r}")
            for kernel in ("locomotion_kernel", "feedback_kernel"):
                if not isinstance(getattr(cls, kernel, None), numba.core.registry.CPUDispatcher):
                    raise TypeError(f"{cls.__name__}.{kernel} must be compiled with teleop_env.records.jit")
            _BY_TYPE[numba.from_dtype(cls.dtype)] = cls

    def __init__(self, robot: RobotParams, pilot: PilotParams, params: MappingParams, dt: float) -> None:
        super().__init__(
            dt=dt,
            beta_z=params.beta_z,
            h_R_nom=robot.h_R_nom,
            h_R_min=robot.h_R_min,
            h_R_max=robot.h_R_max,
            h_H_nom=pilot.h_H_nom,
            phi_1_range=robot.phi_1_range,
            phi_2_range=robot.phi_2_range,
            L_1=robot.L_1,
            L_2=robot.L_2,
            k_v=params.k_v,
            v_max=params.v_max,
            v_tau=params.v_tau,
            F_ff_star=params.F_ff_star,
            gamma_H=pilot.gamma_H,
            gamma_R=robot.m_R * G,
            switch_time=params.switch_time,
        )
        self.robot, self.pilot, self.p = robot, pilot, params

    def reset(self, state: RobotState) -> None:
        """Start from the robot's current state (also called for a bumpless switch)."""

    def command(
        self,
        body: PilotBody,
        hmi: HMICommand,
        state: RobotState,
        compensate: bool,
        payload_mass: float,
        cmd: RobotCommand,
    ) -> None:
        """Fill ``cmd`` for this 1 ms step (the Python path of the compiled loop's ``act``)."""
        m, b, s, c = self.array[0], body.array[0], state.array[0], cmd.array[0]
        switch(m, hmi.array[0], s)
        retarget(m, b, c, compensate, payload_mass)
        locomotion(m, b, s, c)

    def feedback(self, body: PilotBody, state: RobotState, ctl: WholeBodyController) -> float:
        """The force law F_fb on the pilot (N, > 0 pushes them forward), before K_fb and saturation."""
        return feedback(self.array[0], body.array[0], state.array[0], ctl.array[0])


def _kernels(m) -> type[Mapping]:
    """The mapping class of a record element, in Python."""
    return _BY_TYPE[numba.from_dtype(m.dtype)]


def switch(m, hmi, state) -> None:
    """The mapping's ``switch_kernel``, if it has one."""
    kernel = _kernels(m).switch_kernel
    if kernel is not None:
        kernel(m, hmi, state)


def locomotion(m, body, state, cmd) -> None:
    """The mapping's ``locomotion_kernel``."""
    _kernels(m).locomotion_kernel(m, body, state, cmd)


def feedback(m, body, state, ctl) -> float:
    """The mapping's ``feedback_kernel``."""
    return _kernels(m).feedback_kernel(m, body, state, ctl)


@overload(switch, jit_options={"cache": True})
def _switch(m, hmi, state):
    kernel = _BY_TYPE[m].switch_kernel
    if kernel is None:
        return lambda m, hmi, state: None
    return lambda m, hmi, state: kernel(m, hmi, state)


@overload(locomotion, jit_options={"cache": True})
def _locomotion(m, body, state, cmd):
    kernel = _BY_TYPE[m].locomotion_kernel
    return lambda m, body, state, cmd: kernel(m, body, state, cmd)


@overload(feedback, jit_options={"cache": True})
def _feedback(m, body, state, ctl):
    kernel = _BY_TYPE[m].feedback_kernel
    return lambda m, body, state, ctl: kernel(m, body, state, ctl)


@jit
def omega(h: float) -> float:
    """omega = sqrt(g / h); h is floored at 5 cm so that a blown-up state cannot break it."""
    return math.sqrt(G / max(h, 0.05))


@jit
def height(m, h_H: float) -> float:
    """Eq. 4: h_R_des = h_R_nom + beta_z (h_R_nom / h_H_nom) (h_H - h_H_nom), in the robot's range
    (on a :class:`Mapping` record element)."""
    h = m.h_R_nom + m.beta_z * m.h_R_nom / m.h_H_nom * (h_H - m.h_H_nom)
    return min(max(h, m.h_R_min), m.h_R_max)


@jit
def retarget(m, body, cmd, compensate: bool, payload_mass: float) -> None:
    """The shared part of the reference: height (Eq. 4), arms 1:1 within the robot's range, grip."""
    cmd.h_des = height(m, body.h_H)
    cmd.phi_1 = min(max(body.phi_1, m.phi_1_range[0]), m.phi_1_range[1])
    cmd.phi_2 = min(max(body.phi_2, m.phi_2_range[0]), m.phi_2_range[1])
    cmd.grip = body.grip
    cmd.payload_mass = payload_mass
    cmd.compensate = compensate
