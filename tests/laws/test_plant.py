"""Tests of ccrobot/laws/plant.py on the shipped robots.

* numpy (``PinocchioTerms``) vs SX (``SymbolicTerms``, parameters as SX
  symbols as in the compiled engine) for ``stage``, ``acceleration``,
  ``actuator_map``, ``contact_wrench``, ``project`` and ``failure_code``;
* the KKT acceleration against an independent oracle: the full KKT matrix
  assembled from :class:`RobotModel`'s public terms, the bound numpy
  environments of :mod:`ccrobot.sim.environment` and the friction and
  disturbance formulas, solved with ``numpy.linalg.solve``;
* the projection against Newton and the kinetic-energy-metric velocity
  projection written out with :class:`RobotModel`.

Parameters come from :func:`ccrobot.sim.params.plant_params` with friction,
a sine disturbance, a mass scale and either the paper's attached
mass-spring-damper or a wall the samples are partly inside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.plant import (
    DIVERGENCE_RESIDUAL,
    FAIL_KKT,
    FAIL_NONFINITE,
    FAIL_RESIDUAL,
    FAIL_SPEED,
    MAX_JOINT_SPEED,
    NEWTON_TOLERANCE,
    acceleration,
    actuator_map,
    contact_wrench,
    failure_code,
    project,
    stage,
)
from ccrobot.sim.disturbance import DisturbanceConfig
from ccrobot.sim.environment import MassSpringDamper, Wall
from ccrobot.sim.params import plant_params

from .conftest import ROBOTS
from .envref import reference_environment
from .robot_sx import deviation, law_function, random_closed_states
from .sx import assert_agree, sx_evaluate

#: numpy vs SX agreement (relative to max(1, |value|)).
TOL = 1e-12
#: Law vs the independent KKT oracle (a different factorization of the same system).
ORACLE_TOL = 1e-10
N_STATES = 6
MASS_SCALE = 1.3
VELOCITY_SCALE = 0.01
DISTURBANCE = DisturbanceConfig("sine", amplitude=0.3, frequency_hz=10.0, phase=0.4)


def bound_environment(robot, kind):
    if kind == "spring":
        return MassSpringDamper.paper().bind(robot)
    # the samples lie within ±5 cm of home in y: about half of them in contact
    return Wall(normal=(0.0, -1.0), offset=-robot.home_pose[1], stiffness=800.0, damping=5.0).bind(
        robot
    )


def params_for(robot, env):
    return plant_params(
        robot,
        env,
        friction=True,
        velocity_scale=VELOCITY_SCALE,
        mass_scale=MASS_SCALE,
        disturbance=DISTURBANCE,
        faults=None,
        saturate=True,
    )


def plant_outputs(xp, terms, p, t, q, v, tau):
    """Everything stage/acceleration/actuator_map/contact_wrench give, as one list."""
    n = terms.n_tree
    st = stage(xp, terms, p, t, q, v)
    qdd, mu = acceleration(xp, p, st, tau, n)
    Z = actuator_map(xp, p, st, n)
    F = contact_wrench(xp, p, st, qdd)
    return [
        st.Q,
        st.dc,
        st.Jt,
        st.dt,
        st.x,
        st.xdot,
        st.Fr,
        st.tau_d,
        st.P_friction,
        st.P_environment,
        xp.where(st.ok, 1.0, 0.0),
        qdd,
        mu,
        Z,
        F,
    ]


OUTPUT_NAMES = (
    "Q dc Jt dt x xdot Fr tau_d P_friction P_environment ok qdd mu Z F".split()  # noqa: SIM905
)


def samples(robot, seed, n=N_STATES):
    """Closed states with consistent (``S ẋ``) and, for the last one, inconsistent velocities."""
    rng = np.random.default_rng(seed)
    out = []
    for k, (_, q, v_rand, xdot) in enumerate(random_closed_states(robot, seed, n)):
        v = robot.velocity_map_tree_from_task(q) @ (xdot * (0.02 if k % 2 else 1.0))
        if k == n - 1:
            v = v_rand
        tau = rng.uniform(-1.0, 1.0, robot.n_act)
        out.append((float(rng.uniform(0.0, 3.0)), q, v, tau))
    return out


def kkt_oracle(robot, env, t, q, v, tau):
    """``(q̈, μ, Z, F)`` from the full KKT matrix assembled with RobotModel and solved by numpy."""
    n, na = robot.n_tree, robot.n_act
    s = MASS_SCALE
    M = robot.mass_matrix(q)
    h = robot.bias_forces(q, v)
    Jc = robot.constraint_jacobian(q)
    Jt = robot.task_jacobian(q)
    dc, dt = robot.acceleration_drift(q, v)
    x, xdot = robot.task_pose(q), robot.task_jacobian(q) @ v
    G = robot.loop_joint_rate_jacobian(q)
    w = np.concatenate([v, G @ v])
    fc = np.concatenate([robot.joint_friction, robot.loop_friction])
    b = np.concatenate([robot.joint_damping, robot.loop_damping])
    f = np.array([c * math.tanh(wi / VELOCITY_SCALE) for c, wi in zip(fc, w, strict=True)]) + b * w
    Fr = reference_environment(env, x.copy(), xdot)[0]
    Me = env.mass if env.mass is not None else np.zeros((robot.n_task, robot.n_task))
    tau_d = 0.3 * math.sin(2 * math.pi * 10.0 * t + 0.4) * np.ones(na)
    B = np.zeros((na, n))
    B[np.arange(na), robot.actuated_index] = 1.0
    rhs = B.T @ (tau - tau_d) - s * h - f[:n] - G.T @ f[n:] - Jt.T @ Fr - Jt.T @ Me @ dt
    nc = Jc.shape[0]
    K = np.block([[s * M + Jt.T @ Me @ Jt, Jc.T], [Jc, np.zeros((nc, nc))]])
    sol = np.linalg.solve(K, np.concatenate([rhs, -dc]))
    Z = np.linalg.solve(K, np.vstack([B.T, np.zeros((nc, na))]))[:n]
    qdd = sol[:n]
    return qdd, sol[n:], Z, Fr + Me @ (Jt @ qdd + dt)


@pytest.mark.parametrize("env_kind", ["spring", "wall"])
@pytest.mark.parametrize("name", ROBOTS)
def test_stage_acceleration_map_and_wrench(name, env_kind, term_pairs):
    robot, pin_terms, sym_terms = term_pairs[name]
    env = bound_environment(robot, env_kind)
    p = params_for(robot, env)
    states = samples(robot, seed=len(name) + len(env_kind))
    sx = law_function(lambda xp, pp, *u: plant_outputs(xp, sym_terms, pp, *u), p, list(states[0]))
    worst = dict.fromkeys(OUTPUT_NAMES, 0.0)
    worst_oracle = dict.fromkeys(("qdd", "mu", "Z", "F"), 0.0)
    contact = 0
    for t, q, v, tau in states:
        num = plant_outputs(NUMPY, pin_terms, p, t, q, v, tau)
        for key, a, b in zip(OUTPUT_NAMES, num, sx(t, q, v, tau), strict=True):
            worst[key] = max(worst[key], deviation(a, b))
        out = dict(zip(OUTPUT_NAMES, num, strict=True))
        assert out["ok"] == 1.0
        for key, ref in zip(worst_oracle, kkt_oracle(robot, env, t, q, v, tau), strict=True):
            worst_oracle[key] = max(worst_oracle[key], deviation(ref, out[key]))
        # the constraint holds at the acceleration level; Z is the torque's share of q̈
        Jc = robot.constraint_jacobian(q)
        np.testing.assert_allclose(Jc @ out["qdd"], -out["dc"], atol=1e-10)
        st0 = stage(NUMPY, pin_terms, p, t, q, v)
        qdd0 = acceleration(NUMPY, p, st0, np.zeros(robot.n_act), robot.n_tree)[0]
        np.testing.assert_allclose(qdd0 + out["Z"] @ tau, out["qdd"], atol=1e-10)
        contact += bool(np.any(out["Fr"] != 0.0))
    print(name, env_kind, {k: f"{w:.1e}" for k, w in worst.items()})
    print(name, env_kind, "oracle", {k: f"{w:.1e}" for k, w in worst_oracle.items()})
    assert 0 < contact <= len(states)  # the environment takes part
    if env_kind == "wall":
        assert contact < len(states)  # in and out of contact
    bad = {k: w for k, w in worst.items() if not w <= TOL}
    assert not bad, f"numpy vs SX above {TOL:g}: {bad}"
    bad = {k: w for k, w in worst_oracle.items() if not w <= ORACLE_TOL}
    assert not bad, f"law vs KKT oracle above {ORACLE_TOL:g}: {bad}"


def project_outputs(xp, terms, p, q, v):
    qn, vn, res, ok = project(xp, terms, p, q, v)
    return [qn, vn, res, xp.where(ok, 1.0, 0.0)]


def project_oracle(robot, q, v, iterations=2):
    """Newton with the first iterate's Jacobian, then the M-metric velocity projection (RobotModel)."""
    Jc = robot.constraint_jacobian(q)
    for _ in range(iterations):
        c = robot.constraint(q)
        if np.max(np.abs(c)) > NEWTON_TOLERANCE:
            q = q - Jc.T @ np.linalg.solve(Jc @ Jc.T, c)
    res = float(np.max(np.abs(robot.constraint(q))))
    Minv = np.linalg.inv(MASS_SCALE * robot.mass_matrix(q))
    X = Minv @ Jc.T
    return q, v - X @ np.linalg.solve(Jc @ X, Jc @ v), res


@pytest.mark.parametrize("name", ROBOTS)
def test_project(name, term_pairs):
    robot, pin_terms, sym_terms = term_pairs[name]
    p = params_for(robot, None)
    rng = np.random.default_rng(4)
    states = samples(robot, seed=21, n=4)
    sx = law_function(
        lambda xp, pp, q, v: project_outputs(xp, sym_terms, pp, q, v),
        p,
        [states[0][1], states[0][2]],
    )
    worst = dict.fromkeys(("q", "v", "residual", "ok"), 0.0)
    worst_oracle = dict.fromkeys(("q", "v", "residual"), 0.0)
    for k, (_, q_closed, v, _) in enumerate(states):
        # off the manifold by an RK4 step's drift (k = 0: on it; no Newton step is taken)
        q = q_closed + (0.0, 1e-4, 1e-6, 1e-9)[k] * rng.standard_normal(robot.n_tree)
        num = project_outputs(NUMPY, pin_terms, p, q, v)
        for key, a, b in zip(worst, num, sx(q, v), strict=True):
            worst[key] = max(worst[key], deviation(a, b))
        qo, vo, reso = project_oracle(robot, q, v)
        worst_oracle["q"] = max(worst_oracle["q"], deviation(qo, num[0]))
        worst_oracle["v"] = max(worst_oracle["v"], deviation(vo, num[1]))
        worst_oracle["residual"] = max(worst_oracle["residual"], abs(reso - num[2]))
        assert num[3] == 1.0
        assert num[2] <= 1e-10
        if k == 0:
            np.testing.assert_array_equal(num[0], q)
        # the projected velocity satisfies the constraints (with the Jacobian of the first
        # iterate, to O(|Δq| |v|) at the projected q) and has no more kinetic energy
        vmax = max(1.0, np.max(np.abs(v)))
        assert np.max(np.abs(robot.constraint_jacobian(q) @ num[1])) <= 1e-13 * vmax
        dq = np.max(np.abs(num[0] - q))
        assert np.max(np.abs(robot.constraint_jacobian(num[0]) @ num[1])) <= 10 * dq * vmax + 1e-13
        M = robot.mass_matrix(num[0])
        assert num[1] @ M @ num[1] <= v @ M @ v + 1e-14
    print(name, "project", {k: f"{w:.1e}" for k, w in worst.items()})
    print(name, "project oracle", {k: f"{w:.1e}" for k, w in worst_oracle.items()})
    bad = {k: w for k, w in worst.items() if not w <= TOL}
    assert not bad, f"numpy vs SX above {TOL:g}: {bad}"
    bad = {k: w for k, w in worst_oracle.items() if not w <= ORACLE_TOL}
    assert not bad, f"law vs projection oracle above {ORACLE_TOL:g}: {bad}"


def test_project_reports_the_residual_when_not_converged(term_pairs):
    """Two Newton steps from far off the manifold leave a residual; both engines report the same one."""
    robot, pin_terms, sym_terms = term_pairs["planar_4rrr"]
    p = params_for(robot, None)
    _, q, v, _ = samples(robot, seed=2, n=1)[0]
    q = q + 0.05 * np.random.default_rng(0).standard_normal(robot.n_tree)
    num = project_outputs(NUMPY, pin_terms, p, q, v)
    qo, _, reso = project_oracle(robot, q, v)
    assert num[2] > NEWTON_TOLERANCE
    assert num[2] == pytest.approx(reso, rel=1e-6)
    np.testing.assert_allclose(num[0], qo, atol=1e-10)
    sx = law_function(lambda xp, pp, q, v: project_outputs(xp, sym_terms, pp, q, v), p, [q, v])
    for a, b in zip(num, sx(q, v), strict=True):
        assert deviation(a, b) <= TOL


@dataclass(frozen=True)
class NoParams:
    """failure_code takes no parameters."""


def failure_law(xp, _p, q_rk, v_rk, v_new, residual, ok, fail):
    return [failure_code(xp, q_rk, v_rk, v_new, residual, ok, fail)]


FINE = (np.zeros(3), np.ones(3), np.ones(3), 0.0, 1.0, 0.0)


def with_(i, value):
    args = list(FINE)
    args[i] = value
    return args


FAILURE_CASES = {
    "fine": (FINE, 0.0),
    "fine at the limits": (
        with_(2, np.array([MAX_JOINT_SPEED, -MAX_JOINT_SPEED, 0.0]))[:3]
        + [DIVERGENCE_RESIDUAL, 1.0, 0.0],
        0.0,
    ),
    "singular KKT": (with_(4, 0.0), FAIL_KKT),
    "singular KKT first": (
        with_(4, 0.0)[:1] + [np.array([np.nan, 0, 0])] + with_(4, 0.0)[2:],
        FAIL_KKT,
    ),
    "nan q": (with_(0, np.array([0.0, np.nan, 0.0])), FAIL_NONFINITE),
    "inf v": (with_(1, np.array([0.0, 0.0, -np.inf])), FAIL_NONFINITE),
    "+inf and -inf": (with_(1, np.array([np.inf, -np.inf, 0.0])), FAIL_NONFINITE),
    "nonfinite before residual": (
        with_(0, np.array([np.nan, 0.0, 0.0]))[:3] + [1.0, 1.0, 0.0],
        FAIL_NONFINITE,
    ),
    "residual": (with_(3, 2 * DIVERGENCE_RESIDUAL), FAIL_RESIDUAL),
    "nan residual": (with_(3, np.nan), FAIL_RESIDUAL),
    "residual before speed": (
        with_(3, 1e-3)[:2] + [np.full(3, 2 * MAX_JOINT_SPEED)] + [1e-3, 1.0, 0.0],
        FAIL_RESIDUAL,
    ),
    "speed": (with_(2, np.array([0.0, -1.001 * MAX_JOINT_SPEED, 0.0])), FAIL_SPEED),
    "infinite speed": (with_(2, np.array([0.0, np.inf, 0.0])), FAIL_SPEED),
    "earlier failure sticks": (with_(5, FAIL_SPEED), FAIL_SPEED),
    "earlier failure sticks over a new one": (with_(4, 0.0)[:5] + [FAIL_RESIDUAL], FAIL_RESIDUAL),
}


@pytest.mark.parametrize("case", list(FAILURE_CASES))
def test_failure_code(case):
    args, expected = FAILURE_CASES[case]
    num = failure_law(NUMPY, NoParams(), *args)
    assert float(num[0]) == expected
    assert_agree(num, sx_evaluate(failure_law, NoParams(), args))


def test_failure_code_nan_speed_among_finite():
    """A NaN in v_new next to finite entries (q_rk, v_rk finite, ok = 1): numpy says FAIL_SPEED."""
    args = with_(2, np.array([np.nan, 1.0, 0.0]))
    num = failure_law(NUMPY, NoParams(), *args)
    assert float(num[0]) == FAIL_SPEED
    assert_agree(num, sx_evaluate(failure_law, NoParams(), args))


def test_kkt_factor_flags_a_rank_change_of_the_closure_rows():
    """Two closure rows 1e-8 apart in direction (pivot ratio ~1e-16 < 1e-12) fail; 1e-3 apart pass.

    Both namespaces: numpy's Cholesky and the SX LDLᵀ give the same verdict.
    """
    import casadi as ca

    from ccrobot.laws import NUMPY, casadi_namespace
    from ccrobot.laws.plant import CONSTRAINT_PIVOT_RATIO, kkt_factor

    rng = np.random.default_rng(0)
    B = rng.standard_normal((5, 5))
    M = B @ B.T + 5 * np.eye(5)
    row = rng.standard_normal(5)
    other = rng.standard_normal(5)
    xp_sx = casadi_namespace()
    for eps, expected in ((1e-3, True), (1e-8, False)):
        Jc = np.vstack([row, row + eps * other, rng.standard_normal(5)])
        assert bool(kkt_factor(NUMPY, M, Jc).ok) is expected, eps
        Ms, Js = ca.SX.sym("M", 5, 5), ca.SX.sym("J", 3, 5)
        ok = kkt_factor(xp_sx, Ms, Js).ok
        f = ca.Function("ok", [Ms, Js], [ok])
        assert bool(float(f(M, Jc))) is expected, eps
    assert CONSTRAINT_PIVOT_RATIO == 1e-12
