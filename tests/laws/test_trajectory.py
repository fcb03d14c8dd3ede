"""Tests of ccrobot/laws/trajectory.py: numpy and SX evaluations of the desired trajectory agree."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.trajectory import TrajectoryParams, desired_trajectory, quintic_ramp

from .sx import assert_agree, sx_evaluate


def random_params(rng, n, ramp):
    return TrajectoryParams.build(
        rng.normal(size=n), rng.normal(size=n), rng.uniform(0.1, 2.0, n), rng.normal(size=n), ramp
    )


@pytest.mark.parametrize("ramp", [0.0, 0.7])
@pytest.mark.parametrize("n", [2, 3])
def test_numpy_and_sx_agree(ramp, n):
    rng = np.random.default_rng(10 * n + int(ramp > 0))
    p = random_params(rng, n, ramp)
    times = [-0.2, 0.0, 0.35, 0.7, *rng.uniform(-0.5, 3.0, 20)]
    for t in times:
        ref = desired_trajectory(NUMPY, p, float(t))
        out = sx_evaluate(lambda xp, q, tt: desired_trajectory(xp, q, tt), p, [t])
        assert_agree(ref, out)


def test_ramp_is_c2_and_monotone():
    T = 0.5
    assert quintic_ramp(NUMPY, T, -0.1) == (0.0, 0.0, 0.0)
    assert quintic_ramp(NUMPY, T, 0.6) == (1.0, 0.0, 0.0)
    assert quintic_ramp(NUMPY, 0.0, 0.0) == (1.0, 0.0, 0.0)  # no ramp
    s0, ds0, dds0 = quintic_ramp(NUMPY, T, 1e-9)
    s1, ds1, dds1 = quintic_ramp(NUMPY, T, T - 1e-9)
    assert abs(s0) + abs(ds0) + abs(dds0) < 1e-6 and abs(s1 - 1) + abs(ds1) + abs(dds1) < 1e-6
    u = np.linspace(0.0, T, 101)
    s = np.array([quintic_ramp(NUMPY, T, float(t))[0] for t in u])
    assert np.all(np.diff(s) > 0)
    h = 1e-6
    for t in (0.1, 0.25, 0.4):
        sp, sm = quintic_ramp(NUMPY, T, t + h), quintic_ramp(NUMPY, T, t - h)
        _, ds, dds = quintic_ramp(NUMPY, T, t)
        assert ds == pytest.approx((sp[0] - sm[0]) / (2 * h), rel=1e-7, abs=1e-6)
        assert dds == pytest.approx((sp[1] - sm[1]) / (2 * h), rel=1e-6, abs=1e-6)
