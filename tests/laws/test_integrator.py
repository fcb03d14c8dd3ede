"""Tests of ccrobot/laws/integrator.py: RK4 on the harmonic oscillator (closed form), numpy vs SX.

``q̈ = −ω² q`` has ``q(t) = q₀ cos ωt + v₀/ω sin ωt``; RK4's global error
is O(h⁴) and its one-step map of a linear ODE is the degree-4 Taylor
polynomial of ``exp(hA)``; the power ledger is Simpson's rule over each step.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from ccrobot.laws.integrator import rk4_step

from .robot_sx import sx_call

OMEGA = 2.0 * math.pi * 1.3
TOL = 1e-12


def oscillator(q, v, t):
    """``(a, ok, w)`` of independent oscillators; ``w`` = each one's kinetic energy rate ``v a``."""
    a = -(OMEGA**2) * q
    return a, 1.0, v * a


def clock(q, v, t):
    """The oscillator with the power ``w = t³`` (per component)."""
    a, ok, _ = oscillator(q, v, t)
    return a, ok, q * 0.0 + t**3


def closed_form(q0, v0, t):
    c, s = math.cos(OMEGA * t), math.sin(OMEGA * t)
    return q0 * c + v0 / OMEGA * s, -q0 * OMEGA * s + v0 * c


def integrate(q, v, T, n):
    h = T / n
    for k in range(n):
        q, v, ok, _ = rk4_step(oscillator, q, v, k * h, h)
        assert ok == 1.0
    return q, v


def test_fourth_order_convergence():
    q0, v0, T = np.array([0.3, -1.0]), np.array([0.5, 2.0]), 1.0
    qe, ve = closed_form(q0, v0, T)
    errors = []
    for n in (100, 200, 400, 800):
        q, v = integrate(q0, v0, T, n)
        errors.append(max(np.max(np.abs(q - qe)), np.max(np.abs(v - ve))))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:], strict=True)]
    assert all(3.9 < p < 4.1 for p in orders), (errors, orders)
    assert errors[-1] < 1e-8


def test_one_step_is_the_taylor_polynomial_of_the_exponential():
    """For ``ẏ = A y`` one RK4 step is ``Σ_{k≤4} (hA)^k/k! y`` exactly."""
    h = 0.05
    A = np.array([[0.0, 1.0], [-(OMEGA**2), 0.0]])
    P = sum(np.linalg.matrix_power(h * A, k) / math.factorial(k) for k in range(5))
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, v = rng.normal(size=2)
        qn, vn, _, _ = rk4_step(oscillator, q, v, 0.0, h)
        np.testing.assert_allclose([qn, vn], P @ [q, v], rtol=1e-14, atol=1e-15)


def test_power_ledger_is_simpsons_rule_and_first_stage_reuse():
    q, v, t, h = np.array([0.2]), np.array([-0.4]), 0.7, 0.01
    qn, vn, ok, dw = rk4_step(oscillator, q, v, t, h)
    # the kinetic energy rate integrates to the exact kinetic energy change with a O(h⁵) error
    ledger_errors = []
    for hk in (h, h / 2):
        dE = 0.5 * (closed_form(q[0], v[0], hk)[1] ** 2 - v[0] ** 2)
        ledger_errors.append(abs(rk4_step(oscillator, q, v, t, hk)[3][0] - dE))
    assert ledger_errors[0] < 1e-6
    assert 2**4.5 < ledger_errors[0] / ledger_errors[1] < 2**5.5
    # w = t³ is integrated exactly (Simpson's rule is exact for cubics)
    assert rk4_step(clock, q, v, t, h)[3][0] == pytest.approx(((t + h) ** 4 - t**4) / 4, rel=1e-13)
    first = oscillator(q, v, t)
    again = rk4_step(oscillator, q, v, t, h, first)
    np.testing.assert_array_equal(again[0], qn)
    np.testing.assert_array_equal(again[1], vn)
    # without a power vector the ledger is None
    assert rk4_step(lambda q, v, t: (-q, 1.0, None), q, v, t, h)[3] is None


def test_validity_flag_is_the_product_of_the_stages():
    def accel(q, v, t):
        return -q, (0.0 if t > 0.5 - 1e-9 else 1.0), None

    assert rk4_step(accel, 1.0, 0.0, 0.0, 0.5)[2] == 0.0  # the last stage (t + h) fails
    assert rk4_step(accel, 1.0, 0.0, 0.0, 1.0)[2] == 0.0  # the middle stages fail
    assert rk4_step(accel, 1.0, 0.0, 0.0, 0.4)[2] == 1.0
    assert (
        rk4_step(accel, 1.0, 0.0, 0.0, 0.1, (-1.0, 0.0, None))[2] == 0.0
    )  # a given first stage counts


def test_numpy_and_sx_agree():
    rng = np.random.default_rng(1)

    def step(q, v, t, h):
        qn, vn, ok, dw = rk4_step(oscillator, q, v, t, h)
        _, _, _, dw_clock = rk4_step(clock, q, v, t, h)
        return [qn, vn, ok + 0.0 * t, dw, dw_clock]

    for _ in range(4):
        q, v = rng.normal(size=3), rng.normal(size=3)
        t, h = float(rng.uniform(0, 2)), float(rng.uniform(1e-4, 0.05))
        ref = step(q, v, t, h)
        sx = sx_call(step, [q, v, t, h])
        for a, b in zip(ref, sx, strict=True):
            a = np.broadcast_to(np.asarray(a, dtype=float), b.shape)
            np.testing.assert_allclose(b, a, rtol=0, atol=TOL * max(1.0, np.max(np.abs(a))))
    # MX too (the compiled tick composes functions with it)
    qm, vm = ca.MX.sym("q", 2), ca.MX.sym("v", 2)
    qn, vn, _, _ = rk4_step(lambda q, v, t: (-(OMEGA**2) * q, 1.0, None), qm, vm, 0.0, 0.01)
    f = ca.Function("rk4", [qm, vm], [qn, vn])
    q, v = rng.normal(size=2), rng.normal(size=2)
    ref = rk4_step(oscillator, q, v, 0.0, 0.01)
    np.testing.assert_allclose(np.array(f(q, v)[0]).ravel(), ref[0], rtol=0, atol=TOL)
    np.testing.assert_allclose(np.array(f(q, v)[1]).ravel(), ref[1], rtol=0, atol=TOL)
