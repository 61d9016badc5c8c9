"""What the robot senses of its contacts, once per pilot step: whether its pads squeeze the object,
whether its torso or the object lies on the floor, and the weight its hands carry (force sensing
at the wrists, for the mappings that leave the payload to the pilot)."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop_env.params import G
from teleop_env.robot.sim import RobotSim


class ContactSensing:
    """Contacts of the robot ``sim`` with the object body ``object_name`` and the floor."""

    def __init__(self, sim: RobotSim, object_name: str) -> None:
        m = sim.model
        self.sim = sim
        b = m.body(object_name).id
        self.object_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] == b}
        self.pad_geoms = (m.geom("pad_left").id, m.geom("pad_right").id)
        self.floor = m.geom("floor").id
        self.torso_geoms = {m.geom("torso").id, m.geom("head").id}
        robot = m.body_rootid[m.body("base").id]
        self.robot_geoms = {g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == robot}
        self._f6 = np.zeros(6)

    def events(self, grip: float) -> tuple[bool, bool, bool]:
        """One pass over the contacts: (both pads squeeze the object while the grip (0..1) is
        closed, the torso or head touches the floor, the object touches the floor)."""
        obj, torso, floor = self.object_geoms, self.torso_geoms, self.floor
        pads: set[int] = set()
        torso_down = obj_down = False
        for g1, g2 in self.sim.data.contact.geom.tolist():
            for a, b in ((g1, g2), (g2, g1)):
                if a in self.pad_geoms and b in obj:
                    pads.add(a)
                elif a == floor:
                    torso_down = torso_down or b in torso
                    obj_down = obj_down or b in obj
        return grip >= 0.5 and len(pads) == 2, torso_down, obj_down

    def carried_load(self) -> float:
        """The upward force the robot exerts on the object now, N: MuJoCo's contact forces between
        the robot's geoms and the object's (the force on geom2 of a contact is +frame^T f), as force
        sensing at the hands would give it (every robot-object contact counts)."""
        m, d, obj, robot = self.sim.model, self.sim.data, self.object_geoms, self.robot_geoms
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

    def update_carried(self, dt: float) -> None:
        """Low-pass the carried load into the controller's ``carried`` (kg), at ``load_tau``, for a
        pilot step of ``dt`` s (Manual's haptics and legs read it; the other mappings never do)."""
        ctl = self.sim.controller
        gain = min(1.0, dt / self.sim.control.load_tau)
        ctl.carried += gain * (self.carried_load() / G - ctl.carried)
