"""Assembly: the closed configuration nearest to ``q = 0``.

Third-party models (CAD exports, MJCF, the Gepetto sidecar) are written with
their loops open at ``q = 0``. The robot's home configuration is

.. math:: q_{home} = \\arg\\min_q \\tfrac12 \\lVert q \\rVert^2
          \\quad \\text{subject to} \\quad c(q) = 0,

with ``c`` every closure row of every cut (:mod:`ccrobot.model.cuts`; the
row reduction is chosen afterwards, at ``q_home``). The joints are revolute,
so ``q`` is in radians throughout and needs no scaling.

Algorithm (min-norm Gauss–Newton with null-space steps), with ``J = ∂c/∂q``
and its rank-revealing pseudo-inverse ``J⁺`` (singular values below
``rtol·σ_max`` dropped — planar mechanisms have dependent rows):

1. *Close*: from ``q = 0``, Gauss–Newton steps ``Δ = −J⁺c`` (the
   minimum-norm correction), each at most :data:`MAX_STEP` and halved until
   ``‖c‖`` decreases, until the residual is ≤ ``tol / 10``.
2. *Descend*: the null-space step ``Δ = −(I − J⁺J) q`` (the exact minimizer of
   ``½‖q + Δ‖²`` on the tangent space; at most :data:`MAX_STEP`), followed by
   step 1's correction from ``q + Δ``; accepted when the corrected point is
   closed and nearer to 0, else halved.
3. Stop when the closure residual is ≤ ``tol`` [m, rad] and the projected
   gradient ``‖(I − J⁺J) q‖∞ ≤ tol``: ``q`` is stationary on the constraint
   manifold — a local minimum that this algorithm reaches from 0, not
   necessarily the global one.

A model closed at ``q = 0`` returns ``q = 0`` after zero steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Closure residual and projected gradient at which assembly stops [m, rad].
ASSEMBLY_TOLERANCE = 1e-9
#: Largest joint change of one Gauss–Newton step [rad].
MAX_STEP = 0.5
#: Gauss–Newton iterations before assembly gives up.
MAX_ITERATIONS = 200


@dataclass(frozen=True)
class Assembly:
    """Result of :func:`assemble`.

    Attributes:
        q: The configuration reached, shape (n,) [rad].
        residual: Closure residual at ``q`` (largest ``‖p₂ − p₁‖`` [m] or angular row [rad]).
        projected_gradient: ``‖(I − J⁺J) q‖∞`` at ``q`` [rad].
        iterations: Gauss–Newton steps taken (0: closed at ``q = 0``).
        converged: Both measures ≤ the tolerance.
    """

    q: FloatArray
    residual: float
    projected_gradient: float
    iterations: int
    converged: bool


def _pinv(J: FloatArray, rtol: float) -> FloatArray:
    if J.size == 0:
        return np.zeros((J.shape[1], J.shape[0]))
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    keep = s > rtol * max(float(s[0]), 1e-300)
    return (Vt[keep].T / s[keep]) @ U[:, keep].T


def _close(
    rows: Callable[[FloatArray], tuple[FloatArray, FloatArray, float]],
    q: FloatArray,
    tol: float,
    rtol: float,
    max_steps: int = 60,
) -> tuple[FloatArray, FloatArray, FloatArray, float, int, bool]:
    """Step 1 from ``q``: ``(q, c, J, residual, steps, closed)``."""
    c, J, res = rows(q)
    for k in range(max_steps):
        if res <= tol:
            return q, c, J, res, k, True
        step = -(_pinv(J, rtol) @ c)
        merit = float(np.linalg.norm(c))
        alpha = min(1.0, MAX_STEP / max(float(np.max(np.abs(step))), 1e-300))
        for _ in range(40):
            c_new, J_new, res_new = rows(q + alpha * step)
            if float(np.linalg.norm(c_new)) < merit:
                break
            alpha *= 0.5
        else:
            return q, c, J, res, k, False  # no descent direction: a singular, open configuration
        q, c, J, res = q + alpha * step, c_new, J_new, res_new
    return q, c, J, res, max_steps, res <= tol


def assemble(
    rows: Callable[[FloatArray], tuple[FloatArray, FloatArray, float]],
    n: int,
    *,
    tol: float = ASSEMBLY_TOLERANCE,
    rtol: float = 1e-9,
    max_iterations: int = MAX_ITERATIONS,
) -> Assembly:
    """Minimum-norm closed configuration by the algorithm of the module docstring.

    Args:
        rows: ``q ↦ (c(q), ∂c/∂q, residual(q))``, every closure row.
        n: Number of joints.
        tol: Stop tolerance on the residual and the projected gradient [m, rad].
        rtol: Relative singular-value cut of the pseudo-inverse.
        max_iterations: Descent steps (step 2) before giving up.
    """
    q, _, J, res, steps, closed = _close(rows, np.zeros(n), 0.1 * tol, rtol)
    grad = math.inf
    if not closed:
        return Assembly(q, res, grad, steps, False)
    for _ in range(max_iterations):
        Pq = q - _pinv(J, rtol) @ (J @ q)
        grad = float(np.max(np.abs(Pq))) if n else 0.0
        if grad <= tol:
            return Assembly(q, res, grad, steps, True)
        d = -Pq * min(1.0, MAX_STEP / grad)
        norm = float(np.linalg.norm(q))
        alpha = 1.0
        while alpha > 1e-10:
            q_try, _, J_try, res_try, k, ok = _close(rows, q + alpha * d, 0.1 * tol, rtol)
            steps += 1 + k
            if ok and float(np.linalg.norm(q_try)) < norm:
                q, J, res = q_try, J_try, res_try
                break
            alpha *= 0.5
        else:
            break  # no decrease: stationary to within rounding, reported as not converged
    Pq = q - _pinv(J, rtol) @ (J @ q)
    grad = float(np.max(np.abs(Pq))) if n else 0.0
    return Assembly(q, res, grad, steps, res <= tol and grad <= tol)


__all__ = ["ASSEMBLY_TOLERANCE", "Assembly", "assemble"]
