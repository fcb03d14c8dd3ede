"""Helpers of the tests of laws that take robot terms: SX evaluation, deviations, random closed states."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ccrobot.laws import casadi_namespace
from ccrobot.model.robot import RobotModel

from .sx import symbolic


def _sym_like(k: int, v: Any) -> ca.SX:
    a = np.asarray(v, dtype=float)
    shape = (1, 1) if a.ndim == 0 else (a.shape[0], 1) if a.ndim == 1 else a.shape
    return ca.SX.sym(f"u{k}", *shape)


def sx_function(
    fn: Callable[..., Sequence[Any]], examples: Sequence[Any], given: Sequence[ca.SX] = ()
) -> Callable[..., list[np.ndarray]]:
    """``fn`` traced on SX symbols shaped like ``examples``, as a numeric callable.

    ``fn(*inputs_sx)`` returns a sequence of SX values; the callable returns
    them evaluated at numeric inputs, flattened column-major (numpy matrices
    compare with ``ravel(order="F")``). ``given``: symbols to use for the
    first inputs (instead of new ones).
    """
    syms = [*given, *(_sym_like(k, v) for k, v in enumerate(examples[len(given) :]))]
    f = ca.Function("f", syms, [ca.SX(o) for o in fn(*syms)])

    def call(*inputs: Any) -> list[np.ndarray]:
        res = f(*[ca.DM(np.asarray(v, dtype=float)) for v in inputs])
        res = [res] if isinstance(res, ca.DM) else res
        return [np.asarray(r, dtype=float).ravel(order="F") for r in res]

    return call


def law_function(
    law: Callable[..., Sequence[Any]], params: Any, examples: Sequence[Any]
) -> Callable[..., list[np.ndarray]]:
    """``law(casadi_namespace(), params_sx, *inputs_sx)`` traced once, as a numeric callable of the inputs.

    The runtime fields of ``params`` are SX symbols while tracing (as in the
    compiled engine) and take their numeric values when evaluated.
    """
    p_sx, p_syms, p_vals = symbolic(params)
    xp = casadi_namespace()
    n_p = len(p_syms)
    f = sx_function(lambda *u: law(xp, p_sx, *u[n_p:]), [*p_vals, *examples], p_syms)

    def call(*inputs: Any) -> list[np.ndarray]:
        return f(*p_vals, *inputs)

    return call


def sx_call(fn: Callable[..., Sequence[Any]], inputs: Sequence[Any]) -> list[np.ndarray]:
    """``fn`` traced on SX symbols and evaluated at ``inputs`` (see :func:`sx_function`)."""
    return sx_function(fn, inputs)(*inputs)


def deviation(a: Any, b: Any) -> float:
    """``max|a − b| / max(1, max|a|)`` of two values flattened column-major."""
    a = np.asarray(a, dtype=float).ravel(order="F")
    b = np.asarray(b, dtype=float).ravel(order="F")
    assert a.shape == b.shape, (a.shape, b.shape)
    if not a.size:
        return 0.0
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(a)))))


def random_closed_states(robot: RobotModel, seed: int, n: int):
    """``n`` closed configurations near home (IK), with random tree velocities and task velocities.

    Task poses within ±5 cm and ±0.2 rad of home; ``v`` ~ N(0, 1) [rad/s].
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        dx = np.concatenate([rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.2, 0.2, robot.n_task - 2)])
        x = robot.home_pose + dx
        q = robot.inverse_kinematics(x)
        out.append((x, q, rng.normal(size=robot.n_tree), rng.normal(size=robot.n_task)))
    return out
