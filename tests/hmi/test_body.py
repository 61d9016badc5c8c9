"""The pilot's body in the HMI: pendulum dynamics, the lean stop, the squat, the haptic channel."""

from __future__ import annotations

import math

import pytest

from teleop_env.hmi import HapticChannel, HMICommand, PilotBody
from teleop_env.params import G, HMIParams, PilotParams

DT = 0.001


def test_pendulum_falls_with_the_linearised_dynamics():
    body = PilotBody(PilotParams(), DT)
    body.reset(theta_H=0.01)
    body.step(HMICommand(p_H=0.0, h_H_target=1.0), 0.0)
    expected = G / 1.0 * 0.01 * DT  # theta_H'' = omega_H^2 theta_H
    assert body.theta_H_dot == pytest.approx(expected, rel=1e-6)


def test_centre_of_pressure_and_force_hold_a_static_lean():
    """theta_H = p_H / h_H - F / (m_H g) is an equilibrium (docs/model.md §3)."""
    p = PilotParams()
    body = PilotBody(p, DT)
    F = 150.0
    theta = 0.05 / 1.0 - F / (p.m_H * G)
    body.reset(theta_H=theta)
    for _ in range(1000):
        body.step(HMICommand(p_H=0.05, h_H_target=1.0), F)
    assert body.theta_H == pytest.approx(theta, abs=1e-9)


def test_lean_stops_at_the_workspace_and_counts_it():
    p = PilotParams(lean_limit=math.radians(20))
    body = PilotBody(p, DT)
    body.reset(theta_H=0.3)
    at_limit = 0
    for _ in range(2000):
        body.step(HMICommand(p_H=p.p_H_min, h_H_target=1.0), 0.0)
        at_limit += body.at_limit
    assert body.theta_H == pytest.approx(p.lean_limit)
    assert at_limit > 1500


def test_squat_is_rate_limited_and_bounded():
    p = PilotParams()
    body = PilotBody(p, DT)
    body.reset()
    for _ in range(100):
        body.step(HMICommand(h_H_target=0.0), 0.0)
    assert body.h_H == pytest.approx(p.h_H_nom - 0.1 * p.squat_rate)
    for _ in range(3000):
        body.step(HMICommand(h_H_target=0.0), 0.0)
    assert body.h_H == pytest.approx(p.h_H_min)


def test_haptic_channel_delays_scales_and_saturates():
    ch = HapticChannel(HMIParams(K_fb=0.5, F_max=100.0, latency=0.02), DT)
    felt = [ch.push(400.0 if i >= 10 else 0.0) for i in range(60)]
    assert felt[29] == 0.0 and felt[30] == 100.0  # 20 ms later, K_fb x 400 saturated at 100 N
    assert ch.saturated
