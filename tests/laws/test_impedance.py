"""Tests of ccrobot/laws/impedance.py: numpy and SX evaluations of the impedance filter agree."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.impedance import (
    ImpedanceParams,
    ImpedanceState,
    impedance_initial_state,
    impedance_step,
)

from .sx import assert_agree, sx_evaluate


def random_spd(rng, n, lo, hi):
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Q @ np.diag(rng.uniform(lo, hi, size=n)) @ Q.T


def random_params(rng, n, hold_all):
    return ImpedanceParams.build(
        random_spd(rng, n, 0.5, 2.0),
        random_spd(rng, n, 10.0, 30.0),
        random_spd(rng, n, 200.0, 800.0),
        rng.uniform(0.0, 2.0),
        1e-3,
        hold_all=hold_all,
    )


def law(force_axes, env_rates):
    """The step as ``(xp, p, z, held, xd, xd_dot, xd_ddot, F, Fd, x_env, K, ẋ_env, ẍ_env) -> outputs``."""

    def f(xp, p, z, held, xd, xd_dot, xd_ddot, F, Fd, xe, ke, xe_dot, xe_ddot):
        xc, xc_dot, xc_ddot, st = impedance_step(
            xp,
            p,
            ImpedanceState(z, held),
            xd,
            xd_dot,
            xd_ddot,
            F,
            force_axes,
            Fd,
            xe,
            ke,
            xe_dot if env_rates else None,
            xe_ddot if env_rates else None,
        )
        return xc, xc_dot, xc_ddot, st.z, st.held

    return f


@pytest.mark.parametrize("hold_all", [False, True])
@pytest.mark.parametrize("force_axes", [(), (1,), (0, 2)])
@pytest.mark.parametrize("env_rates", [False, True])
def test_numpy_and_sx_agree(hold_all, force_axes, env_rates):
    rng = np.random.default_rng(len(force_axes) + 3 * hold_all + 7 * env_rates)
    n = 3
    p = random_params(rng, n, hold_all)
    f = law(force_axes, env_rates)
    for _ in range(4):
        z = rng.normal(size=2 * n)
        held = rng.integers(0, 2, n).astype(float)  # every re-basing case
        xd, xd_dot, xd_ddot, F, Fd, xe, xe_dot, xe_ddot = rng.normal(size=(8, n))
        ke = rng.uniform(1.0, 50.0, n)
        inputs = [z, held, xd, xd_dot, xd_ddot, F, Fd, xe, ke, xe_dot, xe_ddot]
        ref = f(NUMPY, p, *inputs)
        assert_agree(ref, sx_evaluate(f, p, inputs))


def test_initial_state_returns_the_initial_command():
    rng = np.random.default_rng(5)
    p = random_params(rng, 3, False)
    x0, v0 = rng.normal(size=(2, 3))
    st = impedance_initial_state(NUMPY, x0, v0)
    xd, xd_dot, xd_ddot, F = rng.normal(size=(4, 3))
    xc, xc_dot, _, nxt = impedance_step(NUMPY, p, st, xd, xd_dot, xd_ddot, F)
    np.testing.assert_allclose(xc, x0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(xc_dot, v0, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(nxt.held, [0.0, 0.0, 0.0])


def test_unstable_target_impedance_is_rejected():
    with pytest.raises(ConfigError, match="asymptotically stable"):
        ImpedanceParams.build(np.eye(2), np.zeros((2, 2)), np.eye(2), 1.0, 1e-3)


@pytest.mark.parametrize(("n", "force_axes"), [(2, (1,)), (6, (2,)), (6, (0, 5)), (1, (0,))])
def test_numpy_and_sx_agree_in_any_task_dimension(n, force_axes):
    """An ankle (roll pitch), a 6-D task with force on z, one axis: the same law in both namespaces."""
    rng = np.random.default_rng(20 + n + len(force_axes))
    p = random_params(rng, n, False)
    f = law(force_axes, True)
    for _ in range(3):
        z = rng.normal(size=2 * n)
        held = rng.integers(0, 2, n).astype(float)
        xd, xd_dot, xd_ddot, F, Fd, xe, xe_dot, xe_ddot = rng.normal(size=(8, n))
        inputs = [
            z,
            held,
            xd,
            xd_dot,
            xd_ddot,
            F,
            Fd,
            xe,
            rng.uniform(1.0, 50.0, n),
            xe_dot,
            xe_ddot,
        ]
        ref = f(NUMPY, p, *inputs)
        assert ref[0].shape == (n,) and ref[3].shape == (2 * n,)
        assert_agree(ref, sx_evaluate(f, p, inputs))
