"""Tests of ccrobot.symbolic.flpd: compiled == VM == numpy.

The compiled functions live in one cache directory per test session (under
pytest's base temp dir), so each robot's ``flpd`` is compiled once.
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.errors import CompilerUnavailable, ConfigError
from ccrobot.symbolic.codegen import CACHE_ENV, FastCall, find_compiler
from ccrobot.symbolic.dynamics import SymbolicRobot
from ccrobot.symbolic.flpd import (
    FLPD_INPUTS,
    FLPD_OUTPUTS,
    flpd_compiled_info,
    flpd_function,
    flpd_key,
    flpd_numeric,
)

ROBOTS = ("planar_4rrr", "planar_3rrr", "five_bar")
TOL = 1e-10

try:
    find_compiler()
    HAVE_CC = True
except CompilerUnavailable:
    HAVE_CC = False


def err(a, b) -> float:
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.fixture(scope="module")
def session_cache(tmp_path_factory):
    d = tmp_path_factory.getbasetemp() / "ccrobot-cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(d))
        yield d


@pytest.fixture(scope="module")
def backends(robots, session_cache):
    """Per robot: (VM function, FastCall over the compiled function, compile status)."""
    out = {}
    for name in ROBOTS:
        robot = robots[name]
        sym = SymbolicRobot(robot)
        vm = flpd_function(sym)
        info = flpd_compiled_info(robot)
        out[name] = (vm, FastCall(info.function), info.status)
    return out


def random_args(robot, rng):
    n = robot.n_task
    dx = np.concatenate([rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.2, 0.2, n - 2)])
    q = robot.inverse_kinematics(robot.home_pose + dx)
    x = robot.task_pose(q)
    return (
        q,
        x,
        rng.normal(size=n),
        x + rng.uniform(-0.01, 0.01, n),
        rng.normal(size=n),
        rng.normal(size=n),
        rng.uniform(10.0, 1000.0, n),
        rng.uniform(1.0, 60.0, n),
        rng.normal(size=n),
        rng.uniform(0.5, 3.0, robot.n_act),
    )


def test_signature(robots):
    f = flpd_function(robots["planar_4rrr"])
    assert f.name() == "flpd"
    assert tuple(f.name_in()) == FLPD_INPUTS and tuple(f.name_out()) == FLPD_OUTPUTS
    assert [f.size1_in(i) for i in range(f.n_in())] == [9, 3, 3, 3, 3, 3, 3, 3, 3, 4]
    assert [f.size1_out(i) for i in range(f.n_out())] == [4, 3]


@pytest.mark.parametrize("name", ROBOTS)
def test_compiled_vm_numeric_agree(name, robots, backends):
    robot = robots[name]
    vm, fast, status = backends[name]
    assert status in (("compiled", "hit") if HAVE_CC else ("vm",))
    rng = np.random.default_rng(42)
    for _ in range(20):
        args = random_args(robot, rng)
        tau_n, F_n = flpd_numeric(robot, *args)
        tau_v, F_v = vm(*args)
        tau_c, F_c = fast(*args)
        for a, b in ((tau_v, tau_n), (F_v, F_n), (tau_c, tau_n), (F_c, F_n), (tau_c, tau_v)):
            assert err(a, b) <= TOL


@pytest.mark.parametrize("name", ROBOTS)
def test_task_wrench_is_produced(name, robots, backends):
    """``Jᵀ τ_a = F_task`` and the closed loop has ``ẍ = v`` (``Mbar⁻¹ (Jᵀτ − hbar − F) = v`` for F = F_ff)."""
    robot = robots[name]
    _, fast, _ = backends[name]
    rng = np.random.default_rng(1)
    for _ in range(5):
        args = random_args(robot, rng)
        q, x, xdot, xd, xd_dot, xd_ddot, Kp, Kv, F_ff, _w = args
        tau, F_task = (np.array(a) for a in fast(*args))
        J = robot.jacobian_actuated_from_task(q)
        assert err(J.T @ tau, F_task) <= TOL
        Mbar, hbar = robot.task_dynamics(q, xdot)
        xddot = np.linalg.solve(Mbar, J.T @ tau - hbar - F_ff)
        v = xd_ddot + Kv * (xd_dot - xdot) + Kp * (xd - x)
        assert err(xddot, v) <= 1e-9


@pytest.mark.parametrize("name", ROBOTS)
def test_zero_error_gives_bias_only(name, robots, backends):
    robot = robots[name]
    _, fast, _ = backends[name]
    n = robot.n_task
    rng = np.random.default_rng(3)
    q = robot.inverse_kinematics(robot.home_pose + np.concatenate([[0.02, -0.01], [0.1] * (n - 2)]))
    x = robot.task_pose(q)
    xdot = rng.normal(size=n)
    gains = (np.full(n, 500.0), np.full(n, 50.0))
    zeros = np.zeros(n)
    w = np.ones(robot.n_act)
    tau, F = (np.array(a).copy() for a in fast(q, x, xdot, x, xdot, zeros, *gains, zeros, w))
    _, hbar = robot.task_dynamics(q, xdot)
    assert err(F, hbar) <= TOL and np.max(np.abs(hbar)) > 1e-6  # moving: Coriolis only
    tau0, F0 = fast(q, x, zeros, x, zeros, zeros, *gains, zeros, w)
    assert np.max(np.abs(F0)) < 1e-12 and np.max(np.abs(tau0)) < 1e-12  # at rest: nothing
    F_ff = np.arange(1.0, n + 1)
    _, F1 = fast(q, x, zeros, x, zeros, zeros, *gains, F_ff, w)
    assert err(F1, F_ff) <= TOL


def test_weights_shift_effort(robots, backends):
    """A heavier weight on an actuator gives it a smaller share of the same wrench."""
    robot = robots["planar_4rrr"]
    _, fast, _ = backends["planar_4rrr"]
    q = robot.inverse_kinematics(robot.home_pose)
    x = robot.task_pose(q)
    z = np.zeros(3)
    F_ff = np.array([5.0, -3.0, 0.2])
    t1 = np.array(fast(q, x, z, x, z, z, z, z, F_ff, np.ones(4))[0]).copy()
    t2 = np.array(fast(q, x, z, x, z, z, z, z, F_ff, np.array([100.0, 1.0, 1.0, 1.0]))[0]).copy()
    assert abs(t2[0]) < abs(t1[0])
    np.testing.assert_allclose(t1, resolve_redundancy(robot, q, F_ff), atol=1e-12)


def test_numeric_validates_inputs(robots):
    robot = robots["five_bar"]
    q = robot.inverse_kinematics(robot.home_pose)
    z = np.zeros(2)
    with pytest.raises(ConfigError, match="Kp must be 2 finite"):
        flpd_numeric(robot, q, z, z, z, z, z, np.zeros(3), z, z, np.ones(2))


def test_cache_key_names_urdf_and_options(robots):
    base = flpd_key(robots["five_bar"])
    assert "urdf=" in base and base != flpd_key(robots["five_bar"].with_mass_scale(1.5))
    assert base != flpd_key(robots["planar_3rrr"])


def test_second_build_hits_cache(robots, backends, session_cache):
    if not HAVE_CC:
        pytest.skip("no C compiler")
    assert flpd_compiled_info(robots["five_bar"]).status == "hit"
