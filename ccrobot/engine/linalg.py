"""Small dense linear algebra on CasADi ``SX`` that keeps structural zeros.

CasADi simplifies ``0 * x``, ``0 + x`` and ``0 / x`` while building an SX
graph, so a factorization written element by element only emits the
operations of the nonzero pattern: the block-diagonal tree mass matrix of a
parallel robot (one block per leg) costs its blocks, not ``n³``. The
general ``casadi.solve`` on SX uses a QR factorization (square roots, more
fill-in); these helpers are the cheaper symmetric and triangular variants.
"""

from __future__ import annotations

import casadi as ca

SX = ca.SX


def _entries(A: SX) -> list[list[SX]]:
    n, m = A.shape
    return [[A[i, j] for j in range(m)] for i in range(n)]


def _is_zero(e: SX) -> bool:
    return bool(e.is_zero())


def ldl_factor(A: SX) -> tuple[list[list[SX]], list[SX]]:
    """``A = L D Lᵀ`` (unit lower ``L``, no pivoting) of a symmetric positive definite ``A``.

    Returns ``(L, D)`` as nested lists of 1x1 SX (``L[i][j]`` for ``j < i``).
    Only the lower triangle of ``A`` is read.
    """
    n = A.shape[0]
    a = _entries(A)
    L: list[list[SX]] = [[SX(0) for _ in range(n)] for _ in range(n)]
    D: list[SX] = [SX(0) for _ in range(n)]
    for j in range(n):
        d = a[j][j]
        for k in range(j):
            if not _is_zero(L[j][k]):
                d = d - L[j][k] * L[j][k] * D[k]
        D[j] = d
        for i in range(j + 1, n):
            s = a[i][j]
            for k in range(j):
                if not (_is_zero(L[i][k]) or _is_zero(L[j][k])):
                    s = s - L[i][k] * L[j][k] * D[k]
            L[i][j] = SX(0) if _is_zero(s) else s / d
    return L, D


def ldl_solve_factored(L: list[list[SX]], D: list[SX], B: SX) -> SX:
    """``A⁻¹ B`` from :func:`ldl_factor` (``B`` of shape (n, m))."""
    n, m = B.shape
    cols = []
    for c in range(m):
        y = [B[i, c] for i in range(n)]
        for i in range(n):  # L y = b
            for k in range(i):
                if not (_is_zero(L[i][k]) or _is_zero(y[k])):
                    y[i] = y[i] - L[i][k] * y[k]
        z = [y[i] if _is_zero(y[i]) else y[i] / D[i] for i in range(n)]
        for i in range(n - 1, -1, -1):  # Lᵀ x = z
            for k in range(i + 1, n):
                if not (_is_zero(L[k][i]) or _is_zero(z[k])):
                    z[i] = z[i] - L[k][i] * z[k]
        cols.append(ca.vertcat(*z))
    return ca.horzcat(*cols) if cols else SX(n, 0)


def ldl_solve(A: SX, B: SX) -> SX:
    """``A⁻¹ B`` for symmetric positive definite ``A`` (structural zeros exploited)."""
    L, D = ldl_factor(A)
    return ldl_solve_factored(L, D, B)


def sparse(A: SX) -> SX:
    """``A`` with constant-zero entries made structural (so products skip them)."""
    return ca.sparsify(A)


__all__ = ["ldl_factor", "ldl_solve", "ldl_solve_factored", "sparse"]
