"""Tests of ccrobot/laws/flpd.py: numpy and SX evaluations of the FL-PD task wrench agree."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.flpd import FLPDParams, flpd_task_wrench

from .sx import assert_agree, sx_evaluate


def law(xp, p, *u):
    return list(flpd_task_wrench(xp, p, *u))


@pytest.mark.parametrize("force_ff", [0.0, 1.0])
@pytest.mark.parametrize("n", [2, 3])
def test_numpy_and_sx_agree(n, force_ff):
    rng = np.random.default_rng(n + int(force_ff))
    p = FLPDParams(rng.uniform(100, 600, n), rng.uniform(5, 30, n), force_ff)
    for _ in range(5):
        x, xdot, xc, xc_dot, xc_ddot, hbar, F = (rng.normal(size=n) for _ in range(7))
        A = rng.normal(size=(n, n))
        Mbar = A @ A.T + n * np.eye(n)
        inputs = [x, xdot, xc, xc_dot, xc_ddot, Mbar, hbar, F]
        ref = law(NUMPY, p, *inputs)
        assert_agree(ref, sx_evaluate(law, p, inputs))
        v = xc_ddot + p.kv * (xc_dot - xdot) + p.kp * (xc - x)
        np.testing.assert_allclose(ref[0], Mbar @ v + hbar + force_ff * F, rtol=1e-14, atol=1e-13)
        np.testing.assert_array_equal(ref[1], xc - x)
