"""Tests of ccrobot/laws/distribution.py: numpy and SX evaluations of the min-norm split agree."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.distribution import DistributionParams, distribute

from .sx import assert_agree, sx_evaluate

RTOL = 1e-9


def law(xp, p, t, J, F):
    tau, ok = distribute(xp, p, t, J, F)
    return [tau, xp.where(ok, 1.0, 0.0)]


@pytest.mark.parametrize(("n_act", "n_task"), [(4, 3), (3, 3), (5, 2)])
def test_numpy_and_sx_agree(n_act, n_task):
    rng = np.random.default_rng(n_act * 10 + n_task)
    mask = np.ones(n_act, dtype=bool)
    mask[1] = n_act == n_task  # one known failure when redundant
    p = DistributionParams.build(n_act, RTOL, rng.uniform(0.5, 3.0, n_act), mask, failed_from=0.25)
    for t in (0.0, 0.25 - 1e-13, 0.3):
        J = rng.normal(size=(n_act, n_task))
        F = rng.normal(size=n_task)
        ref = law(NUMPY, p, t, J, F)
        assert ref[1] == 1.0
        assert_agree(ref, sx_evaluate(law, p, [t, J, F]))
        np.testing.assert_allclose(J.T @ ref[0], F, atol=1e-12)
        if t >= 0.25 - 1e-12 and n_act > n_task:
            assert ref[0][1] == 0.0
        # minimum weighted norm: τ = W^-1/2 argmin ‖z‖ s.t. (Jᵀ W^-1/2) z = F over the working rows
        active = mask if t + 1e-12 >= 0.25 else np.ones(n_act, dtype=bool)
        sw = np.sqrt(p.weights_inv[active])
        z = np.linalg.lstsq((J[active] * sw[:, None]).T, F, rcond=None)[0]
        np.testing.assert_allclose(ref[0][active], sw * z, atol=1e-12)


def test_singular_actuation_is_flagged_in_both():
    rng = np.random.default_rng(7)
    J = rng.normal(size=(4, 3))
    J[:, 2] = J[:, 0] + 1e-7 * rng.normal(size=4)  # nearly dependent columns: tiny pivot
    F = rng.normal(size=3)
    p = DistributionParams.build(4, RTOL)
    assert law(NUMPY, p, 0.0, J, F)[1] == 0.0
    assert sx_evaluate(law, p, [0.0, J, F])[1][0] == 0.0
