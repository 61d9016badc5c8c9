"""MJCF of SATYRR and its scenes, generated from ``teleop_env.params``.

Run ``python -m teleop_env.assets.mjcf`` to rewrite ``satyrr_scene.xml`` (the default scene, for
MuJoCo's viewer: ``python -m mujoco.viewer --mjcf teleop_env/assets/satyrr_scene.xml``); a test checks
that the committed file matches the generator.

Scene layout (x forward from the robot's start, z up; heights are of the top faces):
- two stands ahead, each a small top plate on a thin post: the *low surface* at
  ``low_surface_height`` (``low_x``) and the *high surface* at ``high_surface_height`` (``high_x``).
  The box (0.2 m) overhangs the plates (0.12 m), so the robot can grasp it and lurch forward as it
  takes the weight without hitting the stand; the post passes between the robot's legs and the low
  stand under its torso, so the robot can drive over the low stand to reach the high one;
- the 2.5 kg box on the low stand; the 2.5 kg barbell (a bar with two plates whose outer faces the
  pads squeeze) on its own stand, ``barbell_x``.

Collision groups: robot geoms have contype 2 / conaffinity 1, everything else 1 / 3, so the robot
never collides with itself but touches the floor, the stands and the objects.
"""

from __future__ import annotations

from pathlib import Path

from teleop_env.params import RobotParams, SceneParams
from teleop_env.robot.body import BodyModel

ROBOT_CONTACT = 'contype="2" conaffinity="1"'
VISUAL = 'contype="0" conaffinity="0" group="1"'
ASSET_DIR = Path(__file__).parent
DEFAULT_SCENE = ASSET_DIR / "satyrr_scene.xml"

# The sides of the robot: name, sign of y.
SIDES = (("left", 1.0), ("right", -1.0))

PAD_RADIUS = 0.012  # m: the passive gripper is a small rounded protrusion (the paper's grippers
# hold "by friction and small protrusions"): a point contact about which a squeezed object can
# pivot, so an object gripped above its CoM hangs level whatever the forearm's angle
PAD_CLEARANCE = 0.002  # gap between pad and a 0.2 m object at zero roll, m
FOREARM_RADIUS = 0.011  # the forearm stays clear of a squeezed object, outside the pads


def _f(*values: float) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _arm(p: RobotParams, side: str, sign: float, shoulder_z: float) -> str:
    """One arm: shoulder pitch (about y), shoulder roll (positive opens), elbow, pad and hand site."""
    body = BodyModel(p)
    pad_y = -sign * (p.shoulder_half_width - 0.1 - PAD_CLEARANCE - PAD_RADIUS)
    ui = body.link_inertia(p.m_upper_arm, p.L_1)
    fi = body.link_inertia(p.m_forearm, p.L_2)
    tiny = 1e-5
    return f"""
      <body name="upper_arm_{side}" pos="{_f(0, sign * p.shoulder_half_width, shoulder_z)}">
        <joint name="shoulder_pitch_{side}" type="hinge" axis="0 1 0" range="{_f(*p.phi_1_range)}" armature="0.005" damping="0.05"/>
        <joint name="shoulder_roll_{side}" type="hinge" axis="{_f(-sign, 0, 0)}" range="{_f(*p.roll_range)}" armature="0.005" damping="0.05"/>
        <inertial pos="{_f(0, 0, p.L_1 / 2)}" mass="{p.m_upper_arm:.6g}" diaginertia="{_f(ui, ui, tiny)}"/>
        <geom name="upper_arm_{side}" type="capsule" fromto="{_f(0, 0, 0, 0, 0, p.L_1)}" size="0.018" {ROBOT_CONTACT} rgba="0.3 0.3 0.35 1"/>
        <body name="forearm_{side}" pos="{_f(0, 0, p.L_1)}">
          <joint name="elbow_{side}" type="hinge" axis="0 1 0" range="{_f(*p.phi_2_range)}" armature="0.005" damping="0.05"/>
          <inertial pos="{_f(0, 0, p.L_2 / 2)}" mass="{p.m_forearm:.6g}" diaginertia="{_f(fi, fi, tiny)}"/>
          <geom name="forearm_{side}" type="capsule" fromto="{_f(0, 0, 0.02, 0, 0, p.L_2 - 0.04)}" size="{FOREARM_RADIUS}" {ROBOT_CONTACT} rgba="0.3 0.3 0.35 1"/>
          <geom name="pad_{side}" type="sphere" pos="{_f(0, pad_y, p.L_2)}" size="{PAD_RADIUS}" mass="0" condim="4" friction="{_f(p.pad_friction, p.pad_torsion, 0.001)}" {ROBOT_CONTACT} rgba="0.9 0.5 0.1 1"/>
          <site name="hand_{side}" pos="{_f(0, 0, p.L_2)}" size="0.01"/>
        </body>
      </body>"""


def robot_xml(p: RobotParams) -> tuple[str, str, str]:
    """The robot as MJCF fragments: its ``<body>``, its actuators and its sensors."""
    body = BodyModel(p)
    q_lo, q_hi = body.q_of_h(p.h_R_min), body.q_of_h(p.h_R_max)
    sx, sy, sz = p.torso_size
    tixx, _, tizz = _box_inertia(p.m_torso, sx, sy, sz)
    tiyy = body.torso_pitch_inertia()
    ds = body.shoulder_offset
    wr = p.r_w
    wi_spin = 0.5 * p.m_w * wr**2
    wi_side = p.m_w * (3 * wr**2 + p.wheel_width**2) / 12
    wheels = "".join(
        f"""
    <body name="wheel_{side}" pos="{_f(0, sign * p.b_w / 2, 0)}">
      <joint name="wheel_{side}" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="{p.m_w:.6g}" diaginertia="{_f(wi_side, wi_spin, wi_side)}"/>
      <geom name="wheel_{side}" type="sphere" size="{wr:.6g}" mass="0" condim="3" friction="{_f(p.wheel_friction, 0.005, 0.0001)}" {ROBOT_CONTACT} rgba="0 0 0 0"/>
      <geom type="cylinder" size="{_f(wr, p.wheel_width / 2)}" euler="90 0 0" mass="0" {VISUAL} rgba="0.1 0.1 0.1 1"/>
    </body>"""
        for side, sign in SIDES
    )
    arms = "".join(_arm(p, side, sign, ds) for side, sign in SIDES)
    # One leg per side, from the wheel hub up (visual: the torso slides on the leg joint).
    legs = "".join(
        f"""
    <geom type="capsule" fromto="{_f(0, sign * (p.b_w / 2 - 0.025), 0, 0, sign * (p.b_w / 2 - 0.025), q_lo - sz / 2)}" size="0.015" mass="0" {VISUAL} rgba="0.5 0.5 0.55 1"/>"""
        for _, sign in SIDES
    )
    body_xml = f"""
  <body name="base" pos="{_f(0, 0, wr)}">
    <freejoint name="root"/>
    <camera name="tracking" mode="trackcom" pos="0.3 -2.0 0.5" xyaxes="1 0 0 0 0.2 1"/>
    <inertial pos="0 0 0" mass="{p.m_base:.6g}" diaginertia="0.004 0.004 0.004"/>
{legs}{wheels}
    <body name="torso" pos="0 0 0">
      <joint name="leg" type="slide" axis="0 0 1" range="{_f(q_lo, q_hi)}" armature="0.05"/>
      <inertial pos="0 0 0" mass="{p.m_torso:.6g}" diaginertia="{_f(tixx, tiyy, tizz)}"/>
      <geom name="torso" type="box" pos="{_f(0, 0, ds - sz / 2 + 0.03)}" size="{_f(sx / 2, sy / 2, sz / 2)}" mass="0" {ROBOT_CONTACT} rgba="0.75 0.75 0.8 1"/>
      <geom name="head" type="sphere" pos="{_f(0.02, 0, ds + 0.1)}" size="0.06" mass="0" {ROBOT_CONTACT} rgba="0.2 0.2 0.25 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <camera name="fpv" pos="{_f(0.08, 0, ds + 0.1)}" xyaxes="0 -1 0 0.42 0 0.91" fovy="80"/>{arms}
    </body>
  </body>"""
    joints = ["wheel_left", "wheel_right", "leg"] + [
        f"{j}_{side}" for side, _ in SIDES for j in ("shoulder_pitch", "shoulder_roll", "elbow")
    ]
    limits = {
        "wheel": p.tau_wheel,
        "leg": p.leg_force_limit,
        "shoulder_pitch": p.tau_shoulder,
        "shoulder_roll": p.tau_roll,
        "elbow": p.tau_elbow,
    }
    motors = "\n".join(
        f'    <motor name="{j}" joint="{j}" ctrlrange="{_f(-lim, lim)}" ctrllimited="true"/>'
        for j in joints
        for key, lim in limits.items()
        if j.startswith(key)
    )
    sensors = "\n".join(
        [
            '    <framequat name="imu_quat" objtype="site" objname="imu"/>',
            '    <gyro name="imu_gyro" site="imu"/>',
            '    <accelerometer name="imu_acc" site="imu"/>',
        ]
        + [f'    <jointpos name="{j}_pos" joint="{j}"/>' for j in joints]
        + [f'    <jointvel name="{j}_vel" joint="{j}"/>' for j in joints]
    )
    return body_xml, motors, sensors


def _stand(name: str, s: SceneParams, x: float, height: float, top: tuple[float, float]) -> str:
    """A stand: a thin central post under a small top plate, its top face at ``height``.

    The post fits between the robot's legs and wheels, and a stand no higher than the low surface
    passes under the torso, so the robot can drive over the low stand.
    """
    t = 0.02  # plate thickness
    return f"""
  <geom name="{name}" type="box" pos="{_f(x, 0, height - t / 2)}" size="{_f(top[0] / 2, top[1] / 2, t / 2)}" rgba="0.55 0.4 0.25 1"/>
  <geom name="{name}_post" type="box" pos="{_f(x, 0, (height - t) / 2)}" size="{_f(0.02, 0.02, (height - t) / 2)}" rgba="0.45 0.3 0.2 1"/>"""


def _box(s: SceneParams, x: float, z: float) -> str:
    half = s.box_size / 2
    inertia = _box_inertia(s.box_mass, s.box_size, s.box_size, s.box_size)
    return f"""
  <body name="box" pos="{_f(x, 0, z + half)}">
    <freejoint name="box"/>
    <inertial pos="0 0 0" mass="{s.box_mass:.6g}" diaginertia="{_f(*inertia)}"/>
    <geom name="box" type="box" size="{_f(half, half, half)}" mass="0" condim="4" friction="{_f(s.box_friction, s.box_torsion, 0.001)}" rgba="0.8 0.6 0.3 1"/>
  </body>"""


def _barbell(s: SceneParams, x: float, stand_h: float) -> str:
    r, t = s.plate_radius, s.plate_thickness
    plate_y = s.barbell_width / 2 - t / 2
    mp, mb = s.plate_mass, s.bar_mass
    ixx = 2 * mp * (3 * r**2 + t**2) / 12 + 2 * mp * plate_y**2 + mb * (s.barbell_width**2) / 12
    iyy = 2 * mp * r**2 / 2
    plates = "".join(
        f"""
    <geom name="plate_{side}" type="cylinder" pos="{_f(0, sign * plate_y, 0)}" euler="90 0 0" size="{_f(r, t / 2)}" mass="0" condim="4" friction="{_f(s.box_friction, 0.01, 0.001)}" rgba="0.15 0.15 0.15 1"/>"""
        for side, sign in SIDES
    )
    stand = _stand("barbell_stand", s, x, stand_h, (0.06, s.barbell_width + 0.04))
    return f"""{stand}
  <body name="barbell" pos="{_f(x, 0, stand_h + r)}">
    <freejoint name="barbell"/>
    <inertial pos="0 0 0" mass="{mp * 2 + mb:.10g}" diaginertia="{_f(ixx, iyy, ixx)}"/>
    <geom name="bar" type="capsule" fromto="{_f(0, -plate_y, 0, 0, plate_y, 0)}" size="{s.bar_radius:.10g}" mass="0" rgba="0.7 0.7 0.7 1"/>{plates}
  </body>"""


def scene_xml(
    robot: RobotParams | None = None,
    scene: SceneParams | None = None,
    low_x: float = 0.8,
    high_x: float = 1.6,
    barbell_x: float = -0.9,
    barbell_stand_height: float | None = None,
) -> str:
    """The full MJCF of a scene: the robot at the origin, the low stand at ``low_x`` with the box
    on it, the high stand at ``high_x`` and the barbell on its stand at ``barbell_x`` (m)."""
    robot = robot or RobotParams()
    scene = scene or SceneParams()
    if barbell_stand_height is None:
        barbell_stand_height = scene.low_surface_height
    body, motors, sensors = robot_xml(robot)
    top = scene.surface_size
    stands = _stand("low_surface", scene, low_x, scene.low_surface_height, top) + _stand(
        "high_surface", scene, high_x, scene.high_surface_height, top
    )
    return f"""<mujoco model="satyrr_scene">
  <!-- Generated by teleop_env/assets/mjcf.py from teleop_env/params.py; do not edit by hand. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{scene.timestep:.6g}" integrator="implicitfast" cone="elliptic" impratio="{scene.impratio:.10g}"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="1024"/>
  </visual>
  <default>
    <geom contype="1" conaffinity="3"/>
  </default>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.45 0.6 0.75" rgb2="0.05 0.05 0.1" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.3 0.35" rgb2="0.35 0.4 0.45" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
  <light pos="0 0 3" dir="0 0 -1" directional="true"/>
  <geom name="floor" type="plane" size="10 10 0.05" material="grid" friction="{_f(scene.floor_friction, 0.005, 0.0001)}"/>
{stands}{_box(scene, low_x, scene.low_surface_height)}{_barbell(scene, barbell_x, barbell_stand_height)}{body}
  </worldbody>
  <actuator>
{motors}
  </actuator>
  <sensor>
{sensors}
  </sensor>
</mujoco>
"""


def _main() -> None:
    DEFAULT_SCENE.write_text(scene_xml())
    print(f"wrote {DEFAULT_SCENE}")


if __name__ == "__main__":
    _main()
