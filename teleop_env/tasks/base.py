"""A task owns its scene layout, its reset, its target, its success test and its progress reward.
The environment adds the terms every task shares (fall, drop, pilot effort)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from teleop_env.robot.sim import RobotSim


@dataclass
class Start:
    """How an episode starts: the robot's pose and what the pilot holds."""

    x: float
    h_R: float
    phi_1: float
    phi_2: float
    hold: bool  # the object starts squeezed in the hands


class Task:
    name = "base"
    object_name = "box"
    duration = 30.0  # s, episode length (TeleopEnv truncates after it)
    layout: ClassVar[dict[str, float]] = {}  # keyword arguments of scene_xml
    success_hold = 1.0  # s the success condition must hold
    reset_options: ClassVar[dict[str, str]] = {}
    """The options ``reset`` takes, name -> meaning (``TeleopEnv``'s docstring lists them)."""

    def __init__(self) -> None:
        self.sim: RobotSim | None = None

    def bind(self, sim: RobotSim) -> None:
        self.sim = sim
        m = sim.model
        self.obj_id = m.body(self.object_name).id
        self.obj_qadr = int(m.jnt_qposadr[m.joint(self.object_name).id])

    # --- episode ---------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator, options: dict | None = None) -> Start:
        """Draw the episode; returns how the robot starts. ``options`` may pin parts of the draw
        (documented per task); unknown options raise ``ValueError``."""
        raise NotImplementedError

    def arrange(self) -> None:
        """Pose the props for the drawn episode (after the robot has been reset)."""

    def target_vector(self) -> tuple[float, float]:
        """Target minus object, (forward, up) in m."""
        raise NotImplementedError

    def distance(self) -> float:
        """A scalar distance to the goal for the progress reward, m."""
        dx, dz = self.target_vector()
        return math.hypot(dx, dz)

    def satisfied(self, grasped: bool) -> bool:
        """Whether the success condition holds now (it must hold for ``success_hold`` s)."""
        raise NotImplementedError

    def placement_error(self) -> float:
        """Distance of the object (or robot) from its target at the end, m."""
        return self.distance()

    # --- helpers ---------------------------------------------------------------------------
    @classmethod
    def check_options(cls, options: dict | None, allowed: tuple[str, ...] | None = None) -> dict:
        """``options`` as a dict; ``ValueError`` for a name not ``allowed`` (default: the task's
        ``reset_options``)."""
        allowed = tuple(cls.reset_options) if allowed is None else allowed
        options = dict(options or {})
        unknown = sorted(set(options) - set(allowed))
        if unknown:
            raise ValueError(f"unknown reset options {unknown}; this task takes {list(allowed)}")
        return options

    @staticmethod
    def option_numbers(options: dict, name: str, default: Any, ranges: tuple[tuple[float, float], ...]):
        """The reset option ``name`` (``default`` when absent): a number, or a tuple of as many
        numbers as ``ranges``, each finite and inside its range; else ``ValueError`` naming it."""
        value = options.get(name, default)
        values = value if isinstance(value, tuple | list) else (value,)
        if len(values) != len(ranges) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and lo <= v <= hi  # NaN fails too
            for v, (lo, hi) in zip(values, ranges, strict=False)
        ):
            raise ValueError(f"reset option {name} must be {_describe(ranges)}, got {value!r}")
        return float(values[0]) if len(ranges) == 1 else tuple(float(v) for v in values)

    def object_mass(self, scene) -> float:
        """The task's object's mass in the scene's parameters (``SceneParams``), kg."""
        return scene.box_mass if self.object_name == "box" else scene.barbell_mass

    def object_position(self) -> np.ndarray:
        return self.sim.data.xpos[self.obj_id]

    def place_object(self, pos: tuple[float, float, float]) -> None:
        """Put the object at rest at ``pos`` (its CoM, m), upright."""
        import mujoco

        d, m, a = self.sim.data, self.sim.model, self.obj_qadr
        d.qpos[a : a + 3] = pos
        d.qpos[a + 3 : a + 7] = (1.0, 0.0, 0.0, 0.0)
        dof = int(m.jnt_dofadr[m.joint(self.object_name).id])
        d.qvel[dof : dof + 6] = 0.0
        mujoco.mj_forward(m, d)

    def object_touches(self, geom: str) -> bool:
        """Whether the object is in contact with the named geom."""
        m, d = self.sim.model, self.sim.data
        gid = m.geom(geom).id
        body = self.obj_id
        for i in range(d.ncon):
            g1, g2 = int(d.contact[i].geom1), int(d.contact[i].geom2)
            if (g1 == gid and m.geom_bodyid[g2] == body) or (g2 == gid and m.geom_bodyid[g1] == body):
                return True
        return False


def _describe(ranges: tuple[tuple[float, float], ...]) -> str:
    spans = [f"a number in [{lo:g}, {hi:g}]" for lo, hi in ranges]
    return spans[0] if len(spans) == 1 else f"({', '.join(spans)})"
