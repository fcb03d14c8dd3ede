"""The array namespace every law is written against: numpy arrays and CasADi ``SX`` alike.

A law is an ordinary Python function whose first argument is a namespace
``xp`` (:data:`NUMPY` or :data:`CASADI`). It does arithmetic with the
operators ``+ - * /`` (elementwise between equal shapes and with scalars),
``<, <=, >, >=`` and calls to ``xp`` for everything else. The numpy engine
calls it with :data:`NUMPY` and numpy arrays (readable, steppable in a
debugger); the compiled engine calls the *same* function with
:data:`CASADI` and ``SX`` symbols and generates C from the result, the way
Pinocchio and Drake template their algorithms on the scalar type.

Shapes: a vector is a 1-D numpy array ``(n,)`` or an ``SX`` column
``(n, 1)``; a matrix is 2-D in both. Never use ``A @ x`` or ``.T`` on a
vector in a law: ``xp.mv``, ``xp.tr``, ``xp.dot``, ``xp.outer`` mean the
same thing in both namespaces. Data-dependent branches are
``xp.where(cond, a, b)`` (CasADi ``if_else``); Python ``if`` only for
structural options (known when the code is generated).

Linear solves are primitives of the namespace (not laws): numpy uses
LAPACK; CasADi uses an ``LDLᵀ`` or block-triangular substitution that keeps
structural zeros (the tree mass matrix of a parallel robot is block
diagonal), so generated code only contains the nonzero pattern's operations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.linalg import get_lapack_funcs

Array = Any

_potrf, _potrs = get_lapack_funcs(("potrf", "potrs"), dtype=np.float64)
_SCALAR_BOOLS = (bool, np.bool_)


class NumpyNamespace:
    """The numpy implementation of the law namespace (1-D vectors, 2-D matrices)."""

    name = "numpy"
    symbolic = False
    pi = math.pi
    inf = math.inf
    nan = math.nan

    # ---------------------------------------------------------------- construction
    @staticmethod
    def zeros(n: int) -> Array:
        return np.zeros(n)

    @staticmethod
    def zeros2(n: int, m: int) -> Array:
        return np.zeros((n, m))

    @staticmethod
    def eye(n: int) -> Array:
        return np.eye(n)

    @staticmethod
    def full(n: int, value: Any) -> Array:
        return np.full(n, float(value))

    @staticmethod
    def stack(items: Sequence[Any]) -> Array:
        """A vector from scalars."""
        return np.array([float(v) for v in items])

    @staticmethod
    def concat(parts: Sequence[Array]) -> Array:
        """A vector from vectors (and scalars)."""
        return np.concatenate([np.atleast_1d(np.asarray(p, dtype=float)) for p in parts])

    @staticmethod
    def vstack(parts: Sequence[Array]) -> Array:
        """A matrix from matrices stacked by rows."""
        return np.vstack(parts)

    @staticmethod
    def hstack(parts: Sequence[Array]) -> Array:
        """A matrix from matrices (or vectors as columns) side by side."""
        return np.column_stack(parts)

    @staticmethod
    def elements(v: Array) -> list[Any]:
        return [v[i] for i in range(v.shape[0])]

    @staticmethod
    def size(v: Array) -> int:
        return int(np.size(v))

    @staticmethod
    def take(v: Array, idx: Sequence[int]) -> Array:
        """Elements ``idx`` of a vector (or rows of a matrix)."""
        return v[list(idx)]

    @staticmethod
    def scatter(n: int, idx: Sequence[int], values: Array) -> Array:
        """A length-``n`` vector, zero except ``out[idx[k]] = values[k]``."""
        out = np.zeros(n)
        out[list(idx)] = values
        return out

    @staticmethod
    def reshape(v: Array, rows: int, cols: int) -> Array:
        """Column-major reshape (CasADi's order)."""
        return np.reshape(v, (rows, cols), order="F")

    @staticmethod
    def flatten(A: Array) -> Array:
        """Column-major flattening (CasADi's ``vec``)."""
        return np.ravel(A, order="F")

    # ---------------------------------------------------------------- linear algebra
    @staticmethod
    def mv(A: Array, x: Array) -> Array:
        return A @ x

    @staticmethod
    def mm(A: Array, B: Array) -> Array:
        return A @ B

    @staticmethod
    def tr(A: Array) -> Array:
        return A.T

    @staticmethod
    def dot(a: Array, b: Array) -> Any:
        return float(a @ b)

    @staticmethod
    def outer(a: Array, b: Array) -> Array:
        return np.outer(a, b)

    @staticmethod
    def diag(v: Array) -> Array:
        return np.diag(v)

    @staticmethod
    def diagonal(A: Array) -> Array:
        return np.diagonal(A).copy()

    @staticmethod
    def trace(A: Array) -> Any:
        return float(np.trace(A))

    @staticmethod
    def sym(A: Array) -> Array:
        return 0.5 * (A + A.T)

    @staticmethod
    def scale_rows(A: Array, s: Array) -> Array:
        """``diag(s) A``."""
        return s[:, None] * A

    @staticmethod
    def solve(A: Array, B: Array) -> Array:
        """``A⁻¹ B`` (LU)."""
        return np.linalg.solve(A, B)

    @staticmethod
    def solve_spd(A: Array, B: Array) -> Array:
        """``A⁻¹ B`` for symmetric positive definite ``A`` (:meth:`factor_spd`, NaN if it is not)."""
        return NumpyNamespace.solve_factored(NumpyNamespace.factor_spd(A)[0], B)

    @staticmethod
    def pivots(F: Any, n: int) -> Array:
        """The ``LDLᵀ`` pivots ``D`` of a :meth:`factor_spd` factor (``D_j = L_jj²``; zeros if it failed)."""
        if F is None:
            return np.zeros(n)
        return np.diagonal(F) ** 2

    @staticmethod
    def factor_spd(A: Array) -> tuple[Any, Any]:
        """Cholesky factor of a symmetric positive definite ``A`` and whether it succeeded.

        A failed factorization gives ``(None, False)``; solving with it gives NaN.
        """
        c, info = _potrf(A, lower=True, clean=False, overwrite_a=False)
        if info != 0:
            return None, False
        return c, True

    @staticmethod
    def solve_factored(F: Any, B: Array) -> Array:
        """``A⁻¹ B`` from :meth:`factor_spd`."""
        if F is None:
            return np.full(np.shape(B), np.nan)
        x, _ = _potrs(F, B, lower=True)
        return x

    @staticmethod
    def rows(A: Array) -> int:
        return int(np.shape(A)[0])

    @staticmethod
    def ndim(A: Array) -> int:
        return int(np.ndim(A))

    @staticmethod
    def set_entries(A: Array, entries: Sequence[tuple[int, int, float]]) -> Array:
        """A copy of ``A`` with ``A[i, j] = value`` for each entry."""
        out = np.array(A, dtype=float)
        for i, j, val in entries:
            out[i, j] = val
        return out

    @staticmethod
    def branch_taken(cond: Any) -> bool:
        """Whether a conditional step must be evaluated: its condition (numpy); always (tracing).

        A step guarded by ``xp.where(cond, step, unchanged)`` gives the same
        values whether or not it is evaluated when ``cond`` is false; numpy
        skips the work.
        """
        return bool(cond)

    # ---------------------------------------------------------------- elementwise
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    tanh = staticmethod(np.tanh)
    exp = staticmethod(np.exp)
    expm1 = staticmethod(np.expm1)
    sqrt = staticmethod(np.sqrt)
    fabs = staticmethod(np.abs)
    acos = staticmethod(np.arccos)
    atan2 = staticmethod(np.arctan2)
    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)

    @staticmethod
    def clip(x: Array, lo: Array, hi: Array) -> Array:
        return np.minimum(np.maximum(x, lo), hi)

    @staticmethod
    def fmod(a: Array, b: Array) -> Array:
        return np.fmod(a, b)

    @staticmethod
    def where(cond: Any, a: Any, b: Any) -> Any:
        if type(cond) in _SCALAR_BOOLS or np.ndim(cond) == 0:
            return a if cond else b
        return np.where(cond, a, b)

    @staticmethod
    def logical_and(a: Any, b: Any) -> Any:
        return np.logical_and(a, b)

    @staticmethod
    def logical_or(a: Any, b: Any) -> Any:
        return np.logical_or(a, b)

    @staticmethod
    def logical_not(a: Any) -> Any:
        return np.logical_not(a)

    # ---------------------------------------------------------------- reductions
    @staticmethod
    def max_abs(v: Array) -> Any:
        return float(np.max(np.abs(v))) if np.size(v) else 0.0

    @staticmethod
    def vmax(v: Array) -> Any:
        return float(np.max(v))

    @staticmethod
    def vmin(v: Array) -> Any:
        return float(np.min(v))

    @staticmethod
    def norm(v: Array) -> Any:
        return float(np.sqrt(v @ v))

    @staticmethod
    def sumsq(A: Array) -> Any:
        return float(np.sum(A * A))

    @staticmethod
    def vsum(v: Array) -> Any:
        return float(np.sum(v))

    @staticmethod
    def any_ne(a: Array, b: Array) -> Any:
        """Whether any element of ``a`` differs from ``b``."""
        return bool(np.any(a != b))

    @staticmethod
    def isfinite(x: Any) -> Any:
        return bool(np.all(np.isfinite(x)))


class CasadiNamespace:
    """The CasADi ``SX`` implementation of the law namespace (column vectors)."""

    name = "casadi"
    symbolic = True
    pi = math.pi
    inf = math.inf
    nan = math.nan

    def __init__(self) -> None:
        import casadi as ca

        self.ca = ca
        self.sin, self.cos, self.tanh = ca.sin, ca.cos, ca.tanh
        self.exp, self.expm1, self.sqrt = ca.exp, ca.expm1, ca.sqrt
        self.fabs, self.acos, self.atan2 = ca.fabs, ca.acos, ca.atan2
        self.maximum, self.minimum, self.fmod = ca.fmax, ca.fmin, ca.fmod
        self.logical_and, self.logical_or = ca.logic_and, ca.logic_or
        self.logical_not = ca.logic_not

    # ---------------------------------------------------------------- construction
    def zeros(self, n: int) -> Array:
        return self.ca.SX.zeros(n)

    def zeros2(self, n: int, m: int) -> Array:
        return self.ca.SX.zeros(n, m)

    def eye(self, n: int) -> Array:
        return self.ca.SX.eye(n)

    def full(self, n: int, value: Any) -> Array:
        return self.ca.repmat(self.ca.SX(value), n, 1)

    def stack(self, items: Sequence[Any]) -> Array:
        return self.ca.vertcat(*items) if len(items) else self.ca.SX(0, 1)

    def concat(self, parts: Sequence[Array]) -> Array:
        return self.ca.vertcat(*parts) if len(parts) else self.ca.SX(0, 1)

    def vstack(self, parts: Sequence[Array]) -> Array:
        return self.ca.vertcat(*parts)

    def hstack(self, parts: Sequence[Array]) -> Array:
        return self.ca.horzcat(*parts)

    @staticmethod
    def elements(v: Array) -> list[Any]:
        return [v[i] for i in range(v.numel())]

    @staticmethod
    def size(v: Array) -> int:
        return int(v.numel())

    def take(self, v: Array, idx: Sequence[int]) -> Array:
        return v[list(idx), :]

    def scatter(self, n: int, idx: Sequence[int], values: Array) -> Array:
        out = [self.ca.SX(0)] * n
        for k, i in enumerate(idx):
            out[i] = values[k]
        return self.ca.vertcat(*out) if n else self.ca.SX(0, 1)

    def reshape(self, v: Array, rows: int, cols: int) -> Array:
        return self.ca.reshape(v, rows, cols)

    def flatten(self, A: Array) -> Array:
        return self.ca.vec(A)

    # ---------------------------------------------------------------- linear algebra
    def mv(self, A: Array, x: Array) -> Array:
        return self.ca.mtimes(A, x)

    def mm(self, A: Array, B: Array) -> Array:
        return self.ca.mtimes(A, B)

    @staticmethod
    def tr(A: Array) -> Array:
        return A.T

    def dot(self, a: Array, b: Array) -> Any:
        return self.ca.dot(a, b)

    def outer(self, a: Array, b: Array) -> Array:
        return self.ca.mtimes(a, b.T)

    def diag(self, v: Array) -> Array:
        return self.ca.diag(v)

    def diagonal(self, A: Array) -> Array:
        return self.ca.diag(A)

    def trace(self, A: Array) -> Any:
        return self.ca.trace(A)

    @staticmethod
    def sym(A: Array) -> Array:
        return 0.5 * (A + A.T)

    def scale_rows(self, A: Array, s: Array) -> Array:
        return A * self.ca.repmat(s, 1, A.shape[1])

    def solve(self, A: Array, B: Array) -> Array:
        """``A⁻¹ B`` by block-triangular substitution (structural zeros kept)."""
        from ccrobot.laws._sxlinalg import block_solve

        return block_solve(self.ca.sparsify(A), B)

    def solve_spd(self, A: Array, B: Array) -> Array:
        """``A⁻¹ B`` for SPD ``A`` by ``LDLᵀ`` (structural zeros kept)."""
        from ccrobot.laws._sxlinalg import ldl_solve

        return ldl_solve(self.ca.sparsify(A), B)

    @staticmethod
    def pivots(F: Any, n: int) -> Array:
        """The pivots ``D`` of a :meth:`factor_spd` factor."""
        import casadi as ca

        return ca.vertcat(*F[1])

    def factor_spd(self, A: Array) -> tuple[Any, Any]:
        """``LDLᵀ`` of ``A`` (structural zeros kept) and ``min D > 0``."""
        from ccrobot.laws._sxlinalg import ldl_factor

        L, D = ldl_factor(self.ca.sparsify(A))
        return (L, D), self.ca.mmin(self.ca.vertcat(*D)) > 0

    def solve_factored(self, F: Any, B: Array) -> Array:
        from ccrobot.laws._sxlinalg import ldl_solve_factored

        return ldl_solve_factored(F[0], F[1], B)

    @staticmethod
    def rows(A: Array) -> int:
        return int(A.shape[0])

    @staticmethod
    def ndim(A: Array) -> int:
        return 2 if A.shape[1] != 1 else 1

    def set_entries(self, A: Array, entries: Sequence[tuple[int, int, float]]) -> Array:
        out = self.ca.SX(A)
        for i, j, val in entries:
            out[i, j] = val
        return out

    @staticmethod
    def branch_taken(cond: Any) -> bool:
        return True

    # ---------------------------------------------------------------- elementwise
    def clip(self, x: Array, lo: Array, hi: Array) -> Array:
        return self.ca.fmin(self.ca.fmax(x, lo), hi)

    def where(self, cond: Any, a: Any, b: Any) -> Any:
        return self.ca.if_else(cond, a, b)

    # ---------------------------------------------------------------- reductions
    def max_abs(self, v: Array) -> Any:
        """``max |v|``; unlike numpy's, CasADi's ``mmax`` skips NaN (use :meth:`isfinite` where it matters)."""
        return self.ca.mmax(self.ca.fabs(v)) if v.numel() else self.ca.SX(0)

    def vmax(self, v: Array) -> Any:
        return self.ca.mmax(v)

    def vmin(self, v: Array) -> Any:
        return self.ca.mmin(v)

    def norm(self, v: Array) -> Any:
        return self.ca.sqrt(self.ca.dot(v, v))

    def sumsq(self, A: Array) -> Any:
        return self.ca.sumsqr(A)

    def vsum(self, v: Array) -> Any:
        return self.ca.sum1(self.ca.vec(v))

    def any_ne(self, a: Array, b: Array) -> Any:
        out = self.ca.SX(0)
        for i in range(a.numel()):
            out = self.ca.logic_or(out, a[i] != b[i])
        return out

    def isfinite(self, x: Any) -> Any:
        return self.ca.fabs(self.ca.sum1(self.ca.vec(x))) < self.ca.inf


#: The numpy namespace.
NUMPY = NumpyNamespace()


def casadi_namespace() -> CasadiNamespace:
    """The CasADi namespace (imports CasADi on first use)."""
    global _CASADI
    if _CASADI is None:
        _CASADI = CasadiNamespace()
    return _CASADI


_CASADI: CasadiNamespace | None = None


def wrap_angle(xp: Any, a: Any) -> Any:
    """``(a + π) mod 2π − π`` with the result in ``[−π, π)`` (Python's ``%`` semantics)."""
    two_pi = 2.0 * math.pi
    m = xp.fmod(a + math.pi, two_pi)
    m = xp.where(m < 0, m + two_pi, m)
    return m - math.pi


__all__ = ["NUMPY", "CasadiNamespace", "NumpyNamespace", "casadi_namespace", "wrap_angle"]
