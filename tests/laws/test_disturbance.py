"""Tests of ccrobot/laws/disturbance.py: τ_d(t) against its formula, numpy vs SX."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.disturbance import DisturbanceParams, disturbance_torque

from .sx import assert_agree, sx_evaluate


def law(xp, p, t):
    return [disturbance_torque(xp, p, t)]


@pytest.mark.parametrize("kind", ["none", "constant", "sine"])
def test_torque_against_formula_and_sx(kind):
    rng = np.random.default_rng(len(kind))
    a = rng.normal(size=4)
    f, phase = 10.0, 0.3
    p = DisturbanceParams.build(kind, a, f, phase)
    for t in (0.0, 0.0125, 0.37, 2.5):
        tau = disturbance_torque(NUMPY, p, t)
        if kind == "none":
            expected = np.zeros(4)
        elif kind == "constant":
            expected = a
        else:
            expected = a * math.sin(2 * math.pi * f * t + phase)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-15)
        assert_agree(law(NUMPY, p, t), sx_evaluate(law, p, [t]))


def test_build():
    a = np.array([0.2, -0.1])
    p = DisturbanceParams.build("none", a, 5.0, 0.1)
    np.testing.assert_array_equal(p.amplitude, 0.0)
    np.testing.assert_array_equal(a, [0.2, -0.1])  # the caller's array is not zeroed
    p = DisturbanceParams.build("sine", a, 5.0, 0.1)
    assert (p.sine, p.omega, p.phase) == (1.0, 10.0 * math.pi, 0.1)
    assert DisturbanceParams.build("constant", a, 5.0, 0.1).sine == 0.0
    # a sine of frequency f has the period 1/f
    t = 0.0123
    np.testing.assert_allclose(
        disturbance_torque(NUMPY, p, t + 0.2), disturbance_torque(NUMPY, p, t), atol=1e-15
    )
