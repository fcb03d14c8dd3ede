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


def _small_solve(A: SX, B: SX) -> SX:
    """``A⁻¹ B`` for a dense block of size ≤ 3 by the adjugate (Cramer), else ``casadi.solve``."""
    n = A.shape[0]
    if n == 1:
        return B / A[0, 0]
    if n == 2:
        a, b, c, d = A[0, 0], A[0, 1], A[1, 0], A[1, 1]
        det = a * d - b * c
        adj = ca.vertcat(ca.horzcat(d, -b), ca.horzcat(-c, a))
        return ca.mtimes(adj, B) / det
    if n == 3:
        m = [[A[i, j] for j in range(3)] for i in range(3)]
        cof = [
            [
                m[(j + 1) % 3][(i + 1) % 3] * m[(j + 2) % 3][(i + 2) % 3]
                - m[(j + 1) % 3][(i + 2) % 3] * m[(j + 2) % 3][(i + 1) % 3]
                for j in range(3)
            ]
            for i in range(3)
        ]
        adj = ca.vertcat(*[ca.horzcat(*row) for row in cof])  # adj[i][j] = cofactor(j, i)
        det = m[0][0] * cof[0][0] + m[0][1] * cof[1][0] + m[0][2] * cof[2][0]
        return ca.mtimes(adj, B) / det
    return ca.solve(A, B)


def block_solve(A: SX, B: SX) -> SX:
    """``A⁻¹ B`` for a square ``A`` using its block-triangular (Dulmage–Mendelsohn) form.

    The Newton matrix ``[J_c; J_t]`` of a parallel robot splits into one
    block per leg once permuted (the task rows fix the platform leg, each
    loop then fixes its own leg), so the solve is a block substitution with
    2x2 and 3x3 blocks inverted in closed form. ``A``'s sparsity must be
    structural (:func:`sparse`).
    """
    sp = A.sparsity()
    nb, rp, cp, rb, cb, _, _ = sp.btf()
    Ap = A[rp, cp]
    Bp = B[rp, :]
    # block upper or lower triangular after permutation?
    lower = True
    for i in range(nb):
        for j in range(i + 1, nb):
            blk = Ap[rb[i] : rb[i + 1], cb[j] : cb[j + 1]]
            if blk.nnz() and not all(bool(blk.nz[k].is_zero()) for k in range(blk.nnz())):
                lower = False
    order = range(nb) if lower else range(nb - 1, -1, -1)
    X: dict[int, SX] = {}
    for k in order:
        rows = slice(rb[k], rb[k + 1])
        rhs = Bp[rows, :]
        for j, xj in X.items():
            Akj = Ap[rows, cb[j] : cb[j + 1]]
            if Akj.nnz():
                rhs = rhs - ca.mtimes(Akj, xj)
        X[k] = _small_solve(ca.densify(Ap[rows, cb[k] : cb[k + 1]]), rhs)
    Xp = ca.vertcat(*[X[k] for k in range(nb)])
    out = SX(A.shape[1], B.shape[1])
    inv = [0] * len(cp)
    for i, c in enumerate(cp):
        inv[c] = i
    return Xp[inv, :] if out.shape[0] else out


def sparse(A: SX) -> SX:
    """``A`` with constant-zero entries made structural (so products skip them)."""
    return ca.sparsify(A)


__all__ = ["block_solve", "ldl_factor", "ldl_solve", "ldl_solve_factored", "sparse"]
