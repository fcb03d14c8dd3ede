"""Tests of the bounded (torque-limit-aware) split of ccrobot/laws/distribution.py.

quadprog (Goldfarb–Idnani) and scipy's BVLS are the oracles: on random
feasible problems the law's numpy and SX evaluations equal quadprog's
solution; on infeasible ones they stay within the limits, report
``exact = False`` and produce the closest wrench (BVLS's residual).
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.distribution import DistributionParams, distribute, distribute_bounded

from .sx import sx_evaluate

RTOL = 1e-9
ORACLE_TOL = 1e-9


def law(xp, p, t, J, F):
    tau, exact = distribute_bounded(xp, p, t, J, F)
    return [tau, xp.where(exact, 1.0, 0.0)]


def quadprog_solution(J, F, lim, w, mask):
    """The QP by quadprog over the working actuators (``None``: infeasible)."""
    import quadprog

    Ja, la, wa = J[mask], lim[mask], w[mask]
    na = Ja.shape[0]
    C = np.hstack([Ja, np.eye(na), -np.eye(na)])
    b = np.concatenate([F, -la, -la])
    try:
        sol = quadprog.solve_qp(np.diag(wa), np.zeros(na), C, b, meq=J.shape[1])[0]
    except ValueError:
        return None
    tau = np.zeros(J.shape[0])
    tau[mask] = sol
    return tau


def bvls_residual(J, F, lim, mask):
    from scipy.optimize import lsq_linear

    res = lsq_linear(J[mask].T, F, bounds=(-lim[mask], lim[mask]), method="bvls", tol=1e-14)
    return float(np.linalg.norm(J[mask].T @ res.x - F))


def random_problem(rng, n_act, n_task, mask, scale):
    """``F = Jᵀτ₀``, ``τ₀`` near a corner of ``scale`` times the box (feasible for ``scale ≤ 1``)."""
    J = rng.normal(size=(n_act, n_task))
    lim = rng.uniform(0.5, 2.0, n_act)
    w = rng.uniform(0.5, 3.0, n_act)
    na = int(mask.sum())
    tau0 = scale * lim[mask] * rng.choice([-1.0, 1.0], na) * rng.uniform(0.6, 1.0, na)
    F = J[mask].T @ tau0
    p = DistributionParams.build(
        n_act, RTOL, w, mask, failed_from=-np.inf, method="bounded_qp", limits=lim
    )
    return J, F, lim, w, p


CASES = [(4, 3, None), (4, 2, None), (3, 3, None), (4, 3, 1), (3, 2, None)]


@pytest.mark.parametrize(("n_act", "n_task", "failed"), CASES)
def test_feasible_problems_match_quadprog(n_act, n_task, failed):
    rng = np.random.default_rng(100 * n_act + 10 * n_task + (failed or 0))
    mask = np.ones(n_act, dtype=bool)
    if failed is not None:
        mask[failed] = False
    dev, n_clamped, n_checked = 0.0, 0, 0
    for trial in range(100):
        J, F, lim, w, p = random_problem(rng, n_act, n_task, mask, 0.999)
        ref = quadprog_solution(J, F, lim, w, mask)
        if ref is None:
            continue
        tau, exact = law(NUMPY, p, 0.0, J, F)
        assert exact == 1.0, trial
        dev = max(dev, float(np.max(np.abs(tau - ref))))
        np.testing.assert_allclose(tau, ref, atol=ORACLE_TOL, rtol=0)
        np.testing.assert_allclose(J.T @ tau, F, atol=1e-10)
        assert np.all(np.abs(tau) <= lim) and np.all(tau[~mask] == 0.0)
        n_clamped += int(np.any(np.isclose(np.abs(tau), lim, rtol=1e-9)))
        if n_checked < 10:
            sx = sx_evaluate(law, p, [0.0, J, F])
            np.testing.assert_allclose(sx[0], tau, atol=1e-12, rtol=0)
            assert sx[1][0] == 1.0
            n_checked += 1
    assert n_checked == 10
    if n_act - int((~mask).sum()) > n_task:
        assert n_clamped >= 20  # the limits matter in a good share of the problems
    print(f"max |tau - quadprog| = {dev:.2e}")


@pytest.mark.parametrize(("n_act", "n_task", "failed"), CASES)
def test_infeasible_problems_give_the_closest_wrench_within_the_limits(n_act, n_task, failed):
    rng = np.random.default_rng(7 + 100 * n_act + 10 * n_task + (failed or 0))
    mask = np.ones(n_act, dtype=bool)
    if failed is not None:
        mask[failed] = False
    seen = 0
    for trial in range(40):
        J, F, lim, w, p = random_problem(rng, n_act, n_task, mask, rng.uniform(1.2, 5.0))
        if quadprog_solution(J, F, lim, w, mask) is not None:
            continue
        seen += 1
        tau, exact = law(NUMPY, p, 0.0, J, F)
        assert exact == 0.0, trial
        assert np.all(np.abs(tau) <= lim) and np.all(tau[~mask] == 0.0)
        res = float(np.linalg.norm(J.T @ tau - F))
        assert res == pytest.approx(bvls_residual(J, F, lim, mask), rel=1e-9, abs=1e-12)
        if seen <= 8:
            sx = sx_evaluate(law, p, [0.0, J, F])
            np.testing.assert_allclose(sx[0], tau, atol=1e-12, rtol=0)
            assert sx[1][0] == 0.0
    assert seen >= 5


def test_inside_the_limits_it_is_the_min_norm_split():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(4, 3))
    F = 0.01 * rng.normal(size=3)
    w = rng.uniform(0.5, 2.0, 4)
    mn = DistributionParams.build(4, RTOL, w)
    bq = DistributionParams.build(4, RTOL, w, method="bounded_qp", limits=np.full(4, 10.0))
    np.testing.assert_allclose(
        distribute(NUMPY, bq, 0.0, J, F)[0], distribute(NUMPY, mn, 0.0, J, F)[0], atol=1e-15
    )


def test_failure_drops_or_reduces_from_its_onset():
    """From ``failed_from`` on: the mask drops an actuator, ``limits_after`` reduces one."""
    rng = np.random.default_rng(11)
    J = rng.normal(size=(4, 3))
    F = rng.normal(size=3)
    lim = np.full(4, 5.0)
    drop = DistributionParams.build(
        4, RTOL, None, [True, False, True, True], 1.0, "bounded_qp", lim
    )
    reduce = DistributionParams.build(
        4, RTOL, None, None, 1.0, "bounded_qp", lim, [5.0, 0.05, 5.0, 5.0]
    )
    for p in (drop, reduce):
        before, _ = distribute_bounded(NUMPY, p, 1.0 - 1e-9, J, F)
        after, exact = distribute_bounded(NUMPY, p, 1.0 - 1e-13, J, F)
        assert abs(before[1]) > 0.05
        assert exact and abs(after[1]) <= 0.05 + 1e-15
        np.testing.assert_allclose(J.T @ after, F, atol=1e-12)
    assert distribute_bounded(NUMPY, drop, 2.0, J, F)[0][1] == 0.0
    assert abs(distribute_bounded(NUMPY, reduce, 2.0, J, F)[0][1]) == pytest.approx(0.05)


def test_bounded_needs_finite_positive_limits():
    from ccrobot.errors import ConfigError

    with pytest.raises(ConfigError, match="finite torque limits"):
        DistributionParams.build(4, RTOL, method="bounded_qp")
    with pytest.raises(ConfigError, match="method"):
        DistributionParams.build(4, RTOL, method="qp")
