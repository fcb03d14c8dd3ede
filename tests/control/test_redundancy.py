"""Redundancy resolution (ccrobot/control/redundancy.py): minimum weighted norm, preload,
failed actuators, singular actuation and the torque-limit QP (load sharing)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from ccrobot.control.base import RedundancyConfig, TorqueDistributor
from ccrobot.control.redundancy import (
    resolve_redundancy,
    resolve_redundancy_bounded,
    resolve_redundancy_with,
)
from ccrobot.errors import ConfigError, SingularConfiguration


def random_poses(robot, n, seed, span=(0.04, 0.04, 0.2)):
    rng = np.random.default_rng(seed)
    scale = np.array(span[: robot.n_task])
    return [robot.home_pose + scale * rng.uniform(-1, 1, robot.n_task) for _ in range(n)]


def test_resolve_redundancy_min_norm(robot4):
    rng = np.random.default_rng(6)
    for x in random_poses(robot4, 5, seed=6):
        q = robot4.inverse_kinematics(x)
        J = robot4.jacobian_actuated_from_task(q)
        F = rng.normal(size=3)
        tau = resolve_redundancy(robot4, q, F)
        np.testing.assert_allclose(J.T @ tau, F, atol=1e-12)
        # minimum norm = least-squares solution of the underdetermined system
        ref = np.linalg.lstsq(J.T, F, rcond=None)[0]
        np.testing.assert_allclose(tau, ref, atol=1e-12)
        w = rng.uniform(0.5, 3.0, size=4)
        tau_w = resolve_redundancy(robot4, q, F, weights=w)
        np.testing.assert_allclose(J.T @ tau_w, F, atol=1e-12)
        # weighted: tau = W^-1/2 argmin ||z|| s.t. (J^T W^-1/2) z = F
        z = np.linalg.lstsq(J.T / np.sqrt(w), F, rcond=None)[0]
        np.testing.assert_allclose(tau_w, z / np.sqrt(w), atol=1e-12)


def test_resolve_redundancy_preload_and_active(robot4):
    q = robot4.inverse_kinematics(robot4.home_pose + [0.01, 0.02, -0.05])
    J = robot4.jacobian_actuated_from_task(q)
    F = np.array([1.0, -2.0, 0.05])
    tau0 = resolve_redundancy(robot4, q, F)
    tau_p = resolve_redundancy(robot4, q, F, preload=0.7)
    n = robot4.null_space_direction(q)
    np.testing.assert_allclose(J.T @ n, 0.0, atol=1e-12)
    assert abs(np.linalg.norm(n) - 1) < 1e-12 and n[np.argmax(np.abs(n))] > 0
    np.testing.assert_allclose(tau_p - tau0, 0.7 * n, atol=1e-12)
    np.testing.assert_allclose(J.T @ tau_p, F, atol=1e-12)
    active = np.array([True, False, True, True])
    tau_a = resolve_redundancy(robot4, q, F, active=active)
    assert tau_a[1] == 0.0
    np.testing.assert_allclose(J.T @ tau_a, F, atol=1e-12)
    res = lsq_linear(J[active].T, F)
    np.testing.assert_allclose(tau_a[active], res.x, atol=1e-9)
    with pytest.raises(ConfigError):
        resolve_redundancy(robot4, q, F, active=active, preload=1.0)


def test_preload_without_redundancy_is_an_error(robot3):
    with pytest.raises(ConfigError, match="redundancy"):
        resolve_redundancy(robot3, robot3.q_home, np.ones(3), preload=1.0)


def test_two_failed_actuators_cannot_produce_a_wrench(robot4):
    with pytest.raises(SingularConfiguration):
        resolve_redundancy(
            robot4, robot4.q_home, np.ones(3), active=np.array([True, False, False, True])
        )


def test_bounded_redundancy_matches_min_norm_when_inside_limits(robot4):
    q = robot4.inverse_kinematics(robot4.home_pose + [0.01, 0.0, 0.05])
    F = np.array([2.0, -1.0, 0.02])
    tau_qp, exact = resolve_redundancy_bounded(robot4, q, F)
    assert exact
    np.testing.assert_allclose(tau_qp, resolve_redundancy(robot4, q, F), atol=1e-10)


def test_bounded_redundancy_shares_load_within_limits(robot4):
    """A wrench whose min-norm solution exceeds a limit is still produced exactly within the limits."""
    q = robot4.inverse_kinematics(robot4.home_pose)
    J = robot4.jacobian_actuated_from_task(q)
    F = np.array([6.0, 0.0, 0.0])
    tau_mn = resolve_redundancy(robot4, q, F)
    i = int(np.argmax(np.abs(tau_mn)))
    limits = np.full(4, 10.0)
    limits[i] = 0.8 * abs(tau_mn[i])  # min-norm violates this actuator's limit
    tau, exact = resolve_redundancy_bounded(robot4, q, F, limits=limits)
    assert exact
    np.testing.assert_allclose(J.T @ tau, F, atol=1e-9)
    assert np.all(np.abs(tau) <= limits + 1e-9)
    # optimality against an independent solver: scipy SLSQP on the same QP
    from scipy.optimize import minimize

    res = minimize(
        lambda t: 0.5 * t @ t,
        tau_mn,
        jac=lambda t: t,
        method="SLSQP",
        constraints=[{"type": "eq", "fun": lambda t: J.T @ t - F, "jac": lambda t: J.T}],
        bounds=[(-lim, lim) for lim in limits],
        options={"ftol": 1e-14, "maxiter": 200},
    )
    assert res.success
    np.testing.assert_allclose(tau, res.x, atol=1e-6)


def test_bounded_redundancy_infeasible_gives_closest_wrench(robot4):
    q = robot4.q_home
    tau, exact = resolve_redundancy_bounded(robot4, q, np.array([500.0, 0.0, 0.0]))
    assert not exact
    assert np.all(np.abs(tau) <= robot4.effort_limit + 1e-9)
    J = robot4.jacobian_actuated_from_task(q)
    assert (J.T @ tau)[0] > 50.0  # pushes as hard as the limits allow in the right direction


def test_distributor_drops_known_failures_from_their_onset(robot4):
    """TorqueDistributor (the law with the controller's failure schedule) vs the free function."""
    q = robot4.inverse_kinematics(robot4.home_pose + [0.01, 0.0, 0.05])
    J = robot4.jacobian_actuated_from_task(q)
    F = np.array([2.0, -1.0, 0.02])
    w = (1.0, 2.0, 0.5, 1.5)
    dist = TorqueDistributor(robot4, RedundancyConfig(weights=w, failed=(1,), failed_from=0.5))
    np.testing.assert_allclose(
        dist(0.0, J, F), resolve_redundancy_with(robot4, J, F, w), atol=1e-13
    )
    active = np.array([True, False, True, True])
    after = dist(0.5, J, F)
    assert after[1] == 0.0
    np.testing.assert_allclose(
        after, resolve_redundancy(robot4, q, F, w, active=active), atol=1e-13
    )
    with pytest.raises(ConfigError, match="weights"):
        resolve_redundancy(robot4, q, F, weights=[1.0, -1.0, 1.0, 1.0])
