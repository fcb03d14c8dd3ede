"""The robot-terms pair: PinocchioTerms (numpy) and SymbolicTerms (CasADi SX) agree on every protocol method.

The two implementations are independent (Pinocchio's algorithms vs the
CasADi tree of :class:`~ccrobot.symbolic.dynamics.SymbolicRobot`), so their
agreement at random closed states is the oracle the laws rely on. Deviation:
``max|num − sx| / max(1, max|num|)`` per output.
"""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import ROBOTS
from .robot_sx import deviation, random_closed_states, sx_function

#: Agreement of the two implementations (relative to max(1, |value|)).
TOL = 1e-12
N_STATES = 20

STAGE_FIELDS = ("M", "h", "Jc", "Jt", "dc", "dt", "x")


def protocol_outputs(terms, q, v):
    """Every protocol method's outputs at ``(q, v)`` as one list (named by :func:`output_names`)."""
    T = terms.stage_terms(q, v)
    c, x, A = terms.kinematics(q)
    dc, dt = terms.drift(q, v)
    out = [getattr(T, f) for f in STAGE_FIELDS]
    out += [
        terms.constraint(q),
        terms.constraint_jacobian(q),
        terms.mass_matrix(q),
        c,
        x,
        A,
        terms.bias_forces(q, v),
        dc,
        dt,
        terms.task_pose(q),
    ]
    if T.G is not None:
        out.append(T.G)
    return out


def output_names(has_loops: bool) -> list[str]:
    names = [f"stage_terms.{f}" for f in STAGE_FIELDS]
    names += [
        "constraint",
        "constraint_jacobian",
        "mass_matrix",
        "kinematics.c",
        "kinematics.x",
        "kinematics.A",
        "bias_forces",
        "drift.dc",
        "drift.dt",
        "task_pose",
    ]
    return names + (["stage_terms.G"] if has_loops else [])


@pytest.mark.parametrize("name", ROBOTS)
def test_pinocchio_and_symbolic_terms_agree(name, term_pairs):
    robot, pin_terms, sym_terms = term_pairs[name]
    for attr in ("n_tree", "n_task", "n_act", "n_c", "actuated_index"):
        assert getattr(pin_terms, attr) == getattr(sym_terms, attr), attr
    states = random_closed_states(robot, seed=11, n=N_STATES)
    _, q0, v0, _ = states[0]
    sx = sx_function(lambda q, v: protocol_outputs(sym_terms, q, v), [q0, v0])
    names = output_names(robot.n_loops > 0)
    worst = dict.fromkeys(names, 0.0)
    for _, q, v, _ in states:
        num = protocol_outputs(pin_terms, q, v)
        sym = sx(q, v)
        assert len(num) == len(sym) == len(names)
        for key, a, b in zip(names, num, sym, strict=True):
            worst[key] = max(worst[key], deviation(a, b))
    print(name, {k: f"{w:.1e}" for k, w in worst.items()})
    bad = {k: w for k, w in worst.items() if not w <= TOL}
    assert not bad, f"{name}: PinocchioTerms vs SymbolicTerms above {TOL:g}: {bad}"


@pytest.mark.parametrize("name", ROBOTS)
def test_terms_at_an_open_configuration(name, term_pairs):
    """Tree quantities agree off the loop manifold too (the RK4 stages and projection iterates visit it)."""
    robot, pin_terms, sym_terms = term_pairs[name]
    rng = np.random.default_rng(5)
    q = robot.q_home + 0.3 * rng.standard_normal(robot.n_tree)
    v = rng.standard_normal(robot.n_tree)
    num = dict(zip(output_names(robot.n_loops > 0), protocol_outputs(pin_terms, q, v), strict=True))
    sym = sx_function(lambda q, v: protocol_outputs(sym_terms, q, v), [q, v])(q, v)
    for (key, a), b in zip(num.items(), sym, strict=True):
        assert deviation(a, b) <= TOL, key
    # not a trivial agreement: the loops are open here and the bias forces are not zero
    assert np.max(np.abs(num["constraint"])) > 1e-3
    assert np.max(np.abs(num["bias_forces"])) > 1e-3
