"""Tests of ccrobot/laws/friction.py: the regularized Coulomb + viscous law against its formula, numpy vs SX."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.friction import (
    FRICTION_VELOCITY_SCALE,
    FrictionParams,
    check_velocity_scale,
    friction_generalized_force,
    friction_slope,
    friction_torque,
)

from .sx import assert_agree, sx_evaluate


def random_params(rng, n, velocity_scale=FRICTION_VELOCITY_SCALE):
    return FrictionParams.build(rng.uniform(0.0, 0.5, n), rng.uniform(0.0, 0.1, n), velocity_scale)


def torque_law(xp, p, w):
    return [friction_torque(xp, p, w)]


def generalized_law(xp, p, v, G):
    return list(friction_generalized_force(xp, p, v, G))


def generalized_law_no_loops(xp, p, v):
    return list(friction_generalized_force(xp, p, v, None))


def test_torque_is_the_formula_and_dissipates():
    rng = np.random.default_rng(0)
    p = random_params(rng, 7, velocity_scale=0.02)
    w = np.concatenate([rng.normal(scale=0.05, size=5), [0.0, -1e-9]])
    f = friction_torque(NUMPY, p, w)
    expected = np.array(
        [
            fc * math.tanh(wi / 0.02) + b * wi
            for fc, b, wi in zip(p.coulomb, p.viscous, w, strict=True)
        ]
    )
    np.testing.assert_allclose(f, expected, rtol=1e-15, atol=1e-18)
    assert np.all(f * w >= 0.0)
    assert f[5] == 0.0  # no torque at rest


def test_torque_known_values():
    """76 % of F_c at ω = ω_s and 99.5 % at 3 ω_s (module docstring), odd in ω."""
    p = FrictionParams.build([1.0], [0.0], 0.01)
    f = friction_torque(NUMPY, p, np.array([0.01, 0.03, -0.03]))
    assert f[0] == pytest.approx(math.tanh(1.0), rel=1e-15)
    assert 0.76 < f[0] < 0.77
    assert 0.995 < f[1] < 0.996
    assert f[2] == -f[1]


@pytest.mark.parametrize("n_tree,n_loops", [(9, 3), (7, 2), (4, 1)])
def test_generalized_force_against_direct_computation_and_sx(n_tree, n_loops):
    rng = np.random.default_rng(n_tree)
    p = random_params(rng, n_tree + n_loops)
    for _ in range(5):
        v = rng.normal(scale=0.1, size=n_tree)
        G = rng.normal(size=(n_loops, n_tree))
        Q, P = generalized_law(NUMPY, p, v, G)
        w = np.concatenate([v, G @ v])
        f = p.coulomb * np.tanh(w / FRICTION_VELOCITY_SCALE) + p.viscous * w
        np.testing.assert_allclose(Q, -f[:n_tree] - G.T @ f[n_tree:], rtol=0, atol=1e-14)
        assert P == pytest.approx(float(f @ w), rel=1e-13)
        assert P >= 0.0
        assert P == pytest.approx(-float(Q @ v), rel=1e-12)  # the tree loses exactly P
        assert_agree([Q, P], sx_evaluate(generalized_law, p, [v, G]))


def test_generalized_force_without_loops():
    rng = np.random.default_rng(3)
    p = random_params(rng, 5)
    v = rng.normal(scale=0.1, size=5)
    Q, P = generalized_law_no_loops(NUMPY, p, v)
    np.testing.assert_array_equal(Q, -friction_torque(NUMPY, p, v))
    assert_agree([Q, P], sx_evaluate(generalized_law_no_loops, p, [v]))
    w = rng.normal(size=5)
    assert_agree(torque_law(NUMPY, p, w), sx_evaluate(torque_law, p, [w]))


def test_build_disabled_and_validation():
    p = FrictionParams.build([0.1, 0.2], [0.01, 0.02], 0.05, enabled=False)
    np.testing.assert_array_equal(p.coulomb, 0.0)
    np.testing.assert_array_equal(p.viscous, 0.0)
    assert p.inv_velocity_scale == 20.0
    fc = np.array([0.1, 0.2])
    FrictionParams.build(fc, [0.0, 0.0], 0.05, enabled=False)
    np.testing.assert_array_equal(fc, [0.1, 0.2])  # the caller's array is not zeroed
    with pytest.raises(ConfigError, match="equal vectors"):
        FrictionParams.build([0.1, 0.2], [0.1], 0.01)
    for bad in (0.0, -1.0, math.inf, math.nan, "fast"):
        with pytest.raises(ConfigError, match="friction_velocity_scale"):
            check_velocity_scale(bad)
    assert check_velocity_scale(1) == 1.0


def test_slope_is_the_derivative_at_rest():
    fc, b, ws = 0.3, 0.05, 0.01
    p = FrictionParams.build([fc], [b], ws)
    eps = 1e-7
    fd = friction_torque(NUMPY, p, np.array([eps])) - friction_torque(NUMPY, p, np.array([-eps]))
    assert fd[0] / (2 * eps) == pytest.approx(friction_slope(fc, b, ws), rel=1e-8)
