"""The simulated robot: a MuJoCo scene, its whole-body controller, and helpers to pose and push it."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from teleop_env.assets.mjcf import PAD_CLEARANCE, scene_xml
from teleop_env.params import ControlParams, RobotParams, SceneParams
from teleop_env.robot.body import ARM_REST, BodyModel
from teleop_env.robot.controller import JOINTS, RobotCommand, WholeBodyController


class RobotSim:
    """SATYRR in a scene, stepped at the MuJoCo timestep (1 ms) with its controller in the loop.

    ``model`` and ``data`` are the MuJoCo model and data; ``controller`` the
    :class:`WholeBodyController`; ``command`` the :class:`RobotCommand` it tracks.
    """

    def __init__(
        self,
        robot: RobotParams | None = None,
        control: ControlParams | None = None,
        scene: SceneParams | None = None,
        **layout: float,
    ) -> None:
        self.robot = robot or RobotParams()
        self.control = control or ControlParams()
        self.scene = scene or SceneParams()
        self.model = mujoco.MjModel.from_xml_string(scene_xml(self.robot, self.scene, **layout))
        self.data = mujoco.MjData(self.model)
        self.body = BodyModel(self.robot)
        self.controller = WholeBodyController(self.model, self.robot, self.control)
        self.command = RobotCommand(h_des=self.robot.h_R_nom)
        m = self.model
        self._qadr = {j: int(m.jnt_qposadr[m.joint(j).id]) for j in JOINTS}
        self._root = int(m.jnt_qposadr[m.joint("root").id])
        self.base_id = m.body("base").id
        self.torso_id = m.body("torso").id
        self.box_qadr = int(m.jnt_qposadr[m.joint("box").id])
        self.box_id = m.body("box").id
        self.barbell_id = m.body("barbell").id
        self._hands = (m.site("hand_left").id, m.site("hand_right").id)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(
        self,
        h_R: float | None = None,
        phi_1: float = ARM_REST[0],
        phi_2: float = ARM_REST[1],
        x: float = 0.0,
        theta: float | None = None,
        hold_box: bool = False,
        payload_mass: float | None = None,
    ) -> None:
        """Pose the robot upright at rest at height ``h_R`` with both arms at (phi_1, phi_2).

        ``hold_box`` puts the box between the hands, squeezed (grip 1) with its mass known.
        """
        p = self.robot
        h_R = p.h_R_nom if h_R is None else h_R
        if not p.h_R_min <= h_R <= p.h_R_max:
            raise ValueError(f"h_R = {h_R!r} is outside [{p.h_R_min}, {p.h_R_max}] m")
        mass = (self.scene.box_mass if payload_mass is None else payload_mass) if hold_box else 0.0
        if theta is None:  # start in the static equilibrium of what the robot holds
            theta = self.controller.setpoint(h_R, phi_1, phi_2, mass)[0]
        mujoco.mj_resetData(self.model, self.data)
        qpos = self.data.qpos
        r = self._root
        qpos[r : r + 3] = (x, 0.0, p.r_w)
        qpos[r + 3 : r + 7] = (math.cos(theta / 2), 0.0, math.sin(theta / 2), 0.0)
        qpos[self._qadr["leg"]] = self.body.q_of_h(h_R)
        for side in ("left", "right"):  # encoders start at the odometry of position x
            qpos[self._qadr[f"wheel_{side}"]] = x / p.r_w - theta
        # Holding: pads just touching a 0.2 m object (they clear it by PAD_CLEARANCE at zero roll).
        lever = p.L_1 + p.L_2 * math.cos(phi_2)
        roll = -math.asin(PAD_CLEARANCE / lever) if hold_box else self.control.roll_open
        for side in ("left", "right"):
            qpos[self._qadr[f"shoulder_pitch_{side}"]] = phi_1
            qpos[self._qadr[f"shoulder_roll_{side}"]] = roll
            qpos[self._qadr[f"elbow_{side}"]] = phi_2
        cmd = RobotCommand(h_des=h_R, phi_1=phi_1, phi_2=phi_2, x_des=x)
        self.command = cmd
        mujoco.mj_forward(self.model, self.data)
        if hold_box:
            cmd.grip, cmd.payload_mass, cmd.compensate = 1.0, mass, True
            self.place_box_in_hands()
        self.controller.reset(h_R)
        if hold_box:
            self.controller.alpha = 1.0  # already holding: the setpoint is fully on

    def hands_centre(self) -> np.ndarray:
        """The point midway between the two hands (the end effector of Eq. 8), world frame, m."""
        xpos = self.data.site_xpos
        return 0.5 * (xpos[self._hands[0]] + xpos[self._hands[1]])

    def place_box_in_hands(self) -> None:
        """Put the box at rest between the pads, level, its CoM ``grip_above`` below the hands."""
        d, b = self.data, self.box_qadr
        d.qpos[b : b + 3] = self.hands_centre() - (0.0, 0.0, self.robot.grip_above)
        d.qpos[b + 3 : b + 7] = (1.0, 0.0, 0.0, 0.0)
        dof = int(self.model.jnt_dofadr[self.model.joint("box").id])
        d.qvel[dof : dof + 6] = 0.0
        mujoco.mj_forward(self.model, d)

    def box_held(self, tolerance: float = 0.03) -> bool:
        """Whether the box hangs where it was gripped, within ``tolerance`` (m)."""
        grip = self.hands_centre() - (0.0, 0.0, self.robot.grip_above)
        return bool(np.linalg.norm(self.data.xpos[self.box_id] - grip) < tolerance)

    def step(self, n: int = 1) -> None:
        """Advance n physics steps, running the controller before each."""
        m, d, ctl, cmd = self.model, self.data, self.controller, self.command
        for _ in range(n):
            d.ctrl[:] = ctl.compute(d.sensordata, cmd)
            mujoco.mj_step(m, d)

    def push(self, force_x: float, body: str = "torso") -> None:
        """Apply (or, with 0, remove) a horizontal force in N on a body's CoM."""
        self.data.xfrc_applied[self.model.body(body).id, 0] = force_x

    # --- privileged measurements, for tests and metrics (the controller never uses these) ----
    def true_pitch(self, body: str | None = None) -> float:
        """Pitch (rad, > 0 forward) of the robot's base, or of the named body."""
        w, x, y, z = self.data.xquat[self.base_id if body is None else self.model.body(body).id]
        return math.asin(2.0 * (w * y - x * z))

    def axle_position(self) -> np.ndarray:
        return self.data.xpos[self.base_id].copy()

    def robot_com(self, with_box: bool = False) -> np.ndarray:
        """CoM of the robot (MuJoCo's subtree CoM of the base), optionally with the box."""
        d, m = self.data, self.model
        com = d.subtree_com[self.base_id] * m.body_subtreemass[self.base_id]
        mass = m.body_subtreemass[self.base_id]
        if with_box:
            com = com + d.xipos[self.box_id] * m.body_mass[self.box_id]
            mass = mass + m.body_mass[self.box_id]
        return com / mass

    def wheel_slip(self) -> float:
        """Axle displacement minus the rolled distance of the wheels (m), since the last reset."""
        return float(self.axle_position()[0] - self.controller.state.x_R)
