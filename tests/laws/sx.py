"""Evaluate a law traced with CasADi ``SX`` numerically, to compare it with its numpy evaluation."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ccrobot.laws import casadi_namespace
from ccrobot.laws.params import runtime_values, with_runtime

#: Agreement required between the numpy and the SX evaluation of a law.
TOL = 1e-12


def symbolic(params: Any) -> tuple[Any, list[ca.SX], list[np.ndarray]]:
    """``params`` with an SX symbol per runtime field, the symbols and their numeric values."""
    values = runtime_values(params)
    syms = {name: ca.SX.sym(name.replace(".", "_"), *a.shape) for name, a in values.items()}
    return (
        with_runtime(params, syms, lambda v, _shape: v),
        list(syms.values()),
        list(values.values()),
    )


def as_numeric(x: Any) -> np.ndarray:
    """A numpy or DM value as a flat float array."""
    return np.asarray(ca.DM(x) if isinstance(x, ca.DM) else x, dtype=float).ravel(order="F")


def sx_evaluate(
    law: Callable[..., Sequence[Any]], params: Any, inputs: Sequence[Any]
) -> list[np.ndarray]:
    """``law(casadi_namespace(), params_sx, *inputs_sx)`` as an SX function evaluated at ``inputs``.

    Args:
        law: ``(xp, params, *inputs) -> sequence of outputs``.
        params: Numeric parameter structure.
        inputs: Numeric inputs (scalars, vectors, matrices).
    """
    p_sx, p_syms, p_vals = symbolic(params)
    in_syms = []
    for k, v in enumerate(inputs):
        a = np.asarray(v, dtype=float)
        shape = (1, 1) if a.ndim == 0 else (a.shape[0], 1) if a.ndim == 1 else a.shape
        in_syms.append(ca.SX.sym(f"u{k}", *shape))
    outs = law(casadi_namespace(), p_sx, *in_syms)
    f = ca.Function("law", [*p_syms, *in_syms], [ca.SX(o) for o in outs])
    args = [ca.DM(v) for v in p_vals] + [ca.DM(np.asarray(v, dtype=float)) for v in inputs]
    res = f(*args)
    res = [res] if isinstance(res, ca.DM) else res
    return [np.asarray(r, dtype=float).ravel(order="F") for r in res]


def assert_agree(numpy_out: Sequence[Any], sx_out: Sequence[np.ndarray], tol: float = TOL) -> None:
    """Every output equal to ``tol`` (absolute, and relative to the output's size)."""
    assert len(numpy_out) == len(sx_out)
    for k, (a, b) in enumerate(zip(numpy_out, sx_out, strict=True)):
        a = as_numeric(a)
        assert a.shape == b.shape, (k, a.shape, b.shape)
        scale = max(1.0, float(np.max(np.abs(a)))) if a.size else 1.0
        np.testing.assert_allclose(b, a, rtol=0, atol=tol * scale, err_msg=f"output {k}")
