"""The compiled 1 kHz loop runs the parts of the loop in the order of the architecture: it gives,
bit for bit, what the parts' own Python methods give when called one substep at a time."""

from __future__ import annotations

import copy

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import teleop_env  # noqa: F401
from agents.scripted import ScriptedPilot


def _python_substeps(u) -> tuple[float, list[float]]:
    """One pilot step through the parts' methods: pilot body -> mapping -> controller -> MuJoCo
    -> haptics, every 1 ms. Returns (the force felt at the end, the force felt at every substep)."""
    sim, body, mapping, haptics = u.sim, u.body, u.mapping, u.haptics
    ctl, cmd, m, d = sim.controller, sim.command, sim.model, sim.data
    F, felt = u.F_hmi, []
    for _ in range(u.n_substeps):
        body.step(u._hmi, F)
        mapping.command(body, u._hmi, ctl.state, u.trigger.on, u.payload_mass, cmd)
        d.ctrl[:] = ctl.compute(d.sensordata, cmd)
        mujoco.mj_step(m, d)
        F = haptics.push(mapping.feedback(body, ctl.state, ctl))
        felt.append(F)
    return F, felt


IDS = ["teleop/Carry-Velocity-v0", "teleop/BoxLift-Manual-v0", "teleop/Carry-Hybrid-v0"]


@pytest.mark.parametrize("env_id", IDS)
def test_the_compiled_loop_equals_the_parts_stepped_from_python(env_id: str) -> None:
    env = gym.make(env_id)
    u = env.unwrapped
    pilot = ScriptedPilot(u, seed=1)
    obs, _ = env.reset(seed=1)
    weights = []
    for k in range(60):
        action = pilot.act(obs)
        if u.mapping_name == "Hybrid" and k >= 12:  # switch to DCM: the blend runs at steps 13-37
            action[u.action_names.index("trigger_right")] = 1.0
        if k % 20 == 19:  # compare a pilot step now and then, well into the episode
            twin = copy.deepcopy(u)
            obs, *_ = env.step(action)
            twin._hmi.array[:] = u._hmi.array  # the command env.step made of the action
            twin.trigger.on = u.trigger.on
            weights.append(u.mapping.dcm_weight)
            F, felt = _python_substeps(twin)
            if not twin.mapping.payload_in_setpoint:  # once per pilot step, after the loop, as env.step does
                twin.contacts.update_carried(twin.dt)
            assert u.F_hmi == F
            assert u._log.F_peak[-1] == max(abs(f) for f in felt)  # the step's sums, kept in order
            assert u._log.F_sq[-1] == pytest.approx(sum(f * f for f in felt) / len(felt), rel=1e-12)
            for part in ("body", "mapping", "haptics"):
                assert getattr(twin, part).array.tobytes() == getattr(u, part).array.tobytes(), part
            assert twin.sim.controller.array.tobytes() == u.sim.controller.array.tobytes()
            assert twin.sim.controller.state.array.tobytes() == u.sim.controller.state.array.tobytes()
            assert np.array_equal(twin.sim.data.qpos, u.sim.data.qpos)
            assert np.array_equal(twin.sim.data.qvel, u.sim.data.qvel)
        else:
            obs, *_ = env.step(action)
    if u.mapping_name == "Hybrid":
        assert 0.0 < weights[0] < 1.0 and weights[1] == 1.0  # during the transfer, and after it
    env.close()


def test_the_loop_stops_at_a_blow_up() -> None:
    env = gym.make("teleop/Carry-DCM-v0")
    env.reset(seed=0)
    u = env.unwrapped
    assert u._run_substeps() == u.n_substeps
    u.data.qvel[:] = 1e12  # as after a numerical explosion: MuJoCo resets the state at once
    assert u._run_substeps() == 0
    # MuJoCo reset the state and integrated that one step from it; nothing stepped it further.
    assert u.data.time == pytest.approx(u.model.opt.timestep)
    env.close()
