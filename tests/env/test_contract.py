"""The environment's configuration and vectors hold by construction: every parameter reaches the
simulation or is refused, every vector is filled by name, a mapping plugs in without touching the
loop, and the environment package never imports the pilots."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import teleop_env
from teleop_env import spaces
from teleop_env.mappings import MAPPINGS
from teleop_env.mappings.base import Mapping
from teleop_env.mappings.dcm import dcm_locomotion
from teleop_env.params import PARAMETER_GROUPS, ControlParams, PilotParams
from teleop_env.records import jit

ROOT = Path(teleop_env.__file__).parent


def test_a_parameter_object_is_honoured():
    u = gym.make("teleop/Carry-DCM-v0", pilot=PilotParams(lean_limit=0.1)).unwrapped
    assert u.pilot_params.lean_limit == 0.1 and u.body.lean_limit == 0.1
    u = gym.make("teleop/Carry-Manual-v0", control=ControlParams(mass_error=0.2)).unwrapped
    assert u.sim.controller.mass_error == 0.2


def test_a_disagreeing_keyword_is_refused_naming_both():
    with pytest.raises(ValueError, match=r"lean_limit=0\.2 disagrees with pilot=PilotParams"):
        gym.make("teleop/Carry-DCM-v0", pilot=PilotParams(lean_limit=0.1), lean_limit=0.2)
    with pytest.raises(ValueError, match="lean_limit"):
        gym.make("teleop/Carry-DCM-v0", pilot=PilotParams(lean_limit=0.1), lean_limit_deg=20)
    with pytest.raises(TypeError, match="unknown parameter"):
        gym.make("teleop/Carry-DCM-v0", lean_limitt=0.2)


@pytest.mark.parametrize("group", list(PARAMETER_GROUPS))
def test_every_field_can_be_set_by_keyword(group):
    cls = PARAMETER_GROUPS[group]
    for f in dataclasses.fields(cls):
        default = getattr(cls(), f.name)
        if isinstance(default, tuple):
            continue
        lo, hi = f.metadata["lo"], f.metadata["hi"]
        value = default * 1.01 if default else (lo if lo is not None and lo > 0 else 0.001)
        if hi is not None and value > hi:
            value = default * 0.99 if default else hi
        try:
            cls(**{f.name: value})
        except ValueError:
            continue  # a cross-field check (heights in order): the same value fails through gym.make too
        u = gym.make("teleop/BoxLift-Hybrid-v0", **{f.name: value}).unwrapped
        objects = {"robot": u.robot_params, "control": u.sim.control, "scene": u.sim.scene,
                   "pilot": u.pilot_params, "hmi": u.hmi_params, "mapping_params": u.mapping_params,
                   "episode": u.episode_params}  # fmt: skip
        assert getattr(objects[group], f.name) == value, f.name


def test_the_compiled_records_take_the_parameters():
    u = gym.make("teleop/Carry-DCM-v0", h_H_min=0.5, K_fb=0.7, v_max=1.0, switch_time=0.3).unwrapped
    assert u.body.h_H_min == 0.5 and u.haptics.K_fb == 0.7
    assert u.mapping.v_max == 1.0 and u.mapping.switch_time == 0.3


def test_none_is_refused_by_name():
    with pytest.raises(ValueError, match=r"ControlParams\.leg_kp must be a number"):
        ControlParams(leg_kp=None)
    with pytest.raises(ValueError, match="mass_error"):
        gym.make("teleop/Carry-DCM-v0", mass_error=None)


def test_observation_entries_are_the_named_signals():
    env = gym.make("teleop/BoxLift-Hybrid-v0")
    obs, info = env.reset(seed=3)
    for _ in range(5):
        obs, *_, info = env.step(env.action_space.sample())
    for i, name in enumerate(env.unwrapped.observation_names):
        assert obs[i] == np.float32(info[name]), name
    assert set(f.name for f in spaces.SIGNAL_FIELDS) <= set(info)


def test_a_reordered_declaration_reorders_every_consumer(monkeypatch):
    from teleop_env import env as env_module

    reordered = spaces.OBSERVATION_FIELDS[::-1]
    monkeypatch.setattr(env_module, "OBSERVATION_FIELDS", reordered)
    u = gym.make("teleop/Carry-DCM-v0").unwrapped
    obs, info = u.reset(seed=0)
    assert u.observation_names == [f.name for f in reordered]
    assert [obs[i] for i in range(len(obs))] == [np.float32(info[f.name]) for f in reordered]
    state = u.environment_state()
    assert state[[f.name for f in spaces.ENVIRONMENT_STATE_FIELDS].index("obj_z")] == np.float32(
        u.data.xpos[u.task.obj_id][2]
    )


@jit
def _spring_feedback(m, body, state, ctl) -> float:
    return -m.stiffness * state.theta_R  # a made-up law: pushes the pilot against the robot's pitch


class SpringMapping(Mapping):
    """A small extra mapping, defined here: DCM locomotion, a spring on the robot's pitch as haptics."""

    name = "Spring"
    locomotion_kernel = dcm_locomotion
    feedback_kernel = _spring_feedback

    dcm_weight: float = 1.0
    stiffness: float = 100.0  # N/rad


def test_a_mapping_plugs_in_without_touching_the_loop():
    ids = teleop_env.register_mapping(SpringMapping)
    try:
        env = gym.make("teleop/Carry-Spring-v0")
        env.reset(seed=0)
        for _ in range(10):
            _, _, terminated, _, info = env.step(np.zeros(7, dtype=np.float32))
            assert not terminated
        u = env.unwrapped
        # The force felt is the law's, delayed by the latency and scaled by K_fb: a few ms of pitch.
        assert info["F_hmi"] == pytest.approx(-100.0 * info["theta_R"], abs=2.0)
        assert info["F_hmi"] != 0.0 and isinstance(u.mapping, SpringMapping)
    finally:
        del MAPPINGS["Spring"]
        for i in ids:
            del gym.registry[i]


def test_the_environment_package_never_imports_the_pilots():
    for path in ROOT.rglob("*.py"):
        if "apps" in path.relative_to(ROOT).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                assert not any(a.name.split(".")[0] == "agents" for a in node.names), path
            elif isinstance(node, ast.ImportFrom):
                assert (node.module or "").split(".")[0] != "agents", path


def test_duration_is_checked():
    with pytest.raises(ValueError, match="duration"):
        gym.make("teleop/Carry-DCM-v0", duration=0)
    assert gym.make("teleop/Carry-DCM-v0", duration=math.inf).unwrapped.max_episode_steps is None
