"""Tests of ccrobot/laws/tracker.py: the q(x) tracker and the task-space reduction on the shipped robots.

Oracles: :meth:`RobotModel.inverse_kinematics` (its own Newton with
continuation), :meth:`RobotModel.velocity_map_tree_from_task` and
:meth:`RobotModel.task_dynamics`; numpy (``PinocchioTerms``) vs SX
(``SymbolicTerms``) for every output.
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY, casadi_namespace
from ccrobot.laws.tracker import IK_TOLERANCE, NEWTON_STEP_LIMIT, task_dynamics, track

from .conftest import ROBOTS
from .robot_sx import deviation, random_closed_states, sx_function

#: Agreement with RobotModel and numpy vs SX (relative to max(1, |value|)).
TOL = 1e-12
N_STATES = 5


def track_outputs(xp, terms, q_prev, S_prev, x_prev, x, iterations=2):
    q, S, A, ok = track(xp, terms, q_prev, S_prev, x_prev, x, iterations)
    return [q, S, A, xp.where(ok, 1.0, 0.0)]


def warm_starts(robot, seed, n=N_STATES):
    """``(q_prev, S_prev, x_prev, x)``: the previous tick's solution (perturbed) and a new pose 1 mm away."""
    rng = np.random.default_rng(seed)
    out = []
    for x_prev, q_prev, _, _ in random_closed_states(robot, seed, n):
        S_prev = robot.velocity_map_tree_from_task(q_prev)
        q_prev = q_prev + 1e-5 * rng.standard_normal(robot.n_tree)  # a stale / perturbed warm start
        x = x_prev + 1e-3 * rng.standard_normal(robot.n_task)
        out.append((q_prev, S_prev, x_prev, x))
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_track_converges_to_inverse_kinematics(name, term_pairs):
    robot, pin_terms, sym_terms = term_pairs[name]
    starts = warm_starts(robot, seed=len(name))
    sx = sx_function(lambda *u: track_outputs(casadi_namespace(), sym_terms, *u), list(starts[0]))
    worst = dict.fromkeys(("q", "S", "A", "converged"), 0.0)
    worst_ik = dict.fromkeys(("q", "S", "A"), 0.0)
    for q_prev, S_prev, x_prev, x in starts:
        num = track_outputs(NUMPY, pin_terms, q_prev, S_prev, x_prev, x)
        for key, a, b in zip(worst, num, sx(q_prev, S_prev, x_prev, x), strict=True):
            worst[key] = max(worst[key], deviation(a, b))
        q, S, A, converged = num
        assert converged == 1.0
        q_ik = robot.inverse_kinematics(x, q_prev)
        refs = (
            q_ik,
            robot.velocity_map_tree_from_task(q_ik),
            np.vstack([robot.constraint_jacobian(q_ik), robot.task_jacobian(q_ik)]),
        )
        for key, ref, mine in zip(worst_ik, refs, (q, S, A), strict=True):
            worst_ik[key] = max(worst_ik[key], deviation(ref, mine))
        assert np.max(np.abs(robot.constraint(q))) <= IK_TOLERANCE
        np.testing.assert_allclose(robot.task_pose(q), x, rtol=0, atol=IK_TOLERANCE)
    print(name, "track numpy vs SX", {k: f"{w:.1e}" for k, w in worst.items()})
    print(name, "track vs RobotModel", {k: f"{w:.1e}" for k, w in worst_ik.items()})
    bad = {k: w for k, w in {**worst, **worst_ik}.items() if not w <= TOL}
    assert not bad, f"{name}: above {TOL:g}: {bad}"


@pytest.mark.parametrize("name", ROBOTS)
def test_track_step_limit_and_unconverged(name, term_pairs):
    """No step: the warm start, not converged; a far pose: the first step is clamped to 0.3 rad."""
    robot, pin_terms, sym_terms = term_pairs[name]
    q_prev, S_prev, x_prev, x = warm_starts(robot, seed=3, n=1)[0]
    q, _, _, ok = track_outputs(NUMPY, pin_terms, q_prev, S_prev, x_prev, x, iterations=0)
    assert ok == 0.0
    np.testing.assert_allclose(q, q_prev + S_prev @ (x - x_prev), rtol=0, atol=1e-15)
    # a warm start far from the solution (S_prev = 0): the raw Newton step exceeds the clamp
    S0 = np.zeros_like(S_prev)
    x_far = x_prev + np.concatenate([[0.08, -0.06], 0.3 * np.ones(robot.n_task - 2)])
    c, xt, A = pin_terms.kinematics(q_prev)
    raw = np.linalg.solve(A, -np.concatenate([c, xt - x_far]))
    assert np.max(np.abs(raw)) > NEWTON_STEP_LIMIT
    args = (q_prev, S0, x_prev, x_far)
    for iterations in (1, 2):
        num = track_outputs(NUMPY, pin_terms, *args, iterations=iterations)
        if iterations == 1:
            np.testing.assert_allclose(
                num[0] - q_prev, raw * NEWTON_STEP_LIMIT / np.max(np.abs(raw)), rtol=0, atol=1e-15
            )
            assert num[3] == 0.0
        sx = sx_function(
            lambda *u, it=iterations: track_outputs(
                casadi_namespace(), sym_terms, *u, iterations=it
            ),
            list(args),
        )(*args)
        for a, b in zip(num, sx, strict=True):
            assert deviation(a, b) <= TOL


@pytest.mark.parametrize("name", ROBOTS)
def test_task_dynamics_against_robot_model(name, term_pairs):
    robot, pin_terms, sym_terms = term_pairs[name]
    states = random_closed_states(robot, seed=7, n=N_STATES)

    def law(xp, terms, q, xdot):
        _, _, A = terms.kinematics(q)
        E = xp.zeros2(terms.n_tree, terms.n_task)
        E = xp.set_entries(E, [(terms.n_c + j, j, 1.0) for j in range(terms.n_task)])
        return list(task_dynamics(xp, terms, q, A, xp.solve(A, E), xdot))

    _, q0, _, xd0 = states[0]
    sx = sx_function(lambda q, xdot: law(casadi_namespace(), sym_terms, q, xdot), [q0, xd0])
    worst = {"Mbar": 0.0, "hbar": 0.0}
    worst_sx = {"Mbar": 0.0, "hbar": 0.0}
    for _, q, _, xdot in states:
        xdot = 0.3 * xdot
        Mbar, hbar = law(NUMPY, pin_terms, q, xdot)
        Mref, href = robot.task_dynamics(q, xdot)
        worst["Mbar"] = max(worst["Mbar"], deviation(Mref, Mbar))
        worst["hbar"] = max(worst["hbar"], deviation(href, hbar))
        for key, a, b in zip(worst_sx, (Mbar, hbar), sx(q, xdot), strict=True):
            worst_sx[key] = max(worst_sx[key], deviation(a, b))
        np.testing.assert_array_equal(Mbar, Mbar.T)
        assert np.linalg.eigvalsh(Mbar)[0] > 0
        assert np.max(np.abs(hbar)) > 0
    print(name, "task_dynamics vs RobotModel", worst, "numpy vs SX", worst_sx)
    bad = {
        k: w
        for k, w in {**worst, **{f"sx {k}": w for k, w in worst_sx.items()}}.items()
        if not w <= TOL
    }
    assert not bad, f"{name}: above {TOL:g}: {bad}"
