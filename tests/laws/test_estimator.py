"""Tests of ccrobot/laws/estimator.py: numpy and SX evaluations of the stiffness estimator agree."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.estimator import (
    EstimatorParams,
    EstimatorState,
    estimator_initial_state,
    estimator_start,
    estimator_step,
    estimator_update,
    stiffness_estimate,
)

from .sx import assert_agree, sx_evaluate


def random_state(rng, n_params, started, warm, p):
    A = rng.normal(size=(n_params, n_params))
    return EstimatorState(
        float(started),
        p.warmup + 0.01 if warm else 0.5 * p.warmup,
        *rng.normal(size=8),
        rng.normal(size=n_params) * 10.0,
        A @ A.T + np.eye(n_params),
        float(rng.integers(0, 50)),
    )


def law(xp, p, *flat):
    """``(xp, p, *state fields, δ, δ̇, F) -> (*next state fields, estimate)``."""
    nf = len(EstimatorState._fields)
    state = EstimatorState(*flat[:nf])
    nxt = estimator_update(xp, p, state, *flat[nf:])
    return (*nxt, stiffness_estimate(xp, nxt, p.lower_bound))


@pytest.mark.parametrize("n_params", [1, 2, 3])
@pytest.mark.parametrize("forgetting", [1.0, 0.99])
@pytest.mark.parametrize("cov_max", [1e-3, 1e8])  # both sides of the anti-windup test
def test_numpy_and_sx_agree(n_params, forgetting, cov_max):
    rng = np.random.default_rng(10 * n_params + int(forgetting < 1) + int(cov_max > 1))
    p = EstimatorParams.build(50.0, forgetting, cov_max, 1.0, 1e-3, n_params)
    for started in (False, True):
        for warm in (False, True):
            state = random_state(rng, n_params, started, warm, p)
            sample = list(rng.normal(size=3))
            inputs = [*state, *sample]
            ref = law(NUMPY, p, *inputs)
            assert_agree(ref, sx_evaluate(law, p, inputs))


def test_update_selects_start_or_step():
    rng = np.random.default_rng(3)
    p = EstimatorParams.build(40.0, 0.999, 1e8, 1.0, 2e-3)
    st0 = estimator_initial_state([50.0, 0.0, 0.0], 1e4)
    first = estimator_update(NUMPY, p, st0, 0.01, 0.1, 0.5)
    assert first == estimator_start(NUMPY, st0, 0.01, 0.1, 0.5)
    assert (first.started, first.xd1, first.xf1, first.xd2, first.t) == (1.0, 0.01, 0.5, 0.0, 0.0)
    d, v, f = rng.normal(size=3)
    a = estimator_update(NUMPY, p, first, d, v, f)
    b = estimator_step(NUMPY, p, first, d, v, f)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert a.t == p.dt and a.n_updates == 0.0  # still warming up: θ, P untouched
    np.testing.assert_array_equal(a.theta, st0.theta)


def test_estimate_is_bounded_below():
    st = estimator_initial_state([-3.0], 1.0)
    assert stiffness_estimate(NUMPY, st, 2.0) == 2.0
    st = estimator_initial_state([7.0], 1.0)
    assert stiffness_estimate(NUMPY, st, 2.0) == 7.0
