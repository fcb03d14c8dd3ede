"""Random well-conditioned numeric instances of Section 2 and the relative residual."""

from __future__ import annotations

import numpy as np

from ccrobot.errors import ConfigError, ModelProblem
from ccrobot.symbolic.section2.symbols import VECTOR_NAMES
from ccrobot.types import FloatArray


def relative_residual(lhs: FloatArray, rhs: FloatArray) -> float:
    """Relative residual of ``lhs = rhs``.

    .. math:: r = \\frac{\\lVert \\mathrm{lhs} - \\mathrm{rhs}\\rVert_2}
              {\\max(\\lVert \\mathrm{lhs}\\rVert_2, \\lVert \\mathrm{rhs}\\rVert_2, 10^{-300})}

    It is 0 for an exact identity, about machine precision times the
    conditioning for a right equation evaluated in floating point, and
    :math:`O(1)` for a wrong one.
    """
    lhs = np.asarray(lhs, dtype=float).ravel()
    rhs = np.asarray(rhs, dtype=float).ravel()
    den = max(float(np.linalg.norm(lhs)), float(np.linalg.norm(rhs)), 1e-300)
    return float(np.linalg.norm(lhs - rhs)) / den


def _orthogonal(rng: np.random.Generator, n: int) -> FloatArray:
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def _well_conditioned(rng: np.random.Generator, n: int, lo: float, hi: float) -> FloatArray:
    return _orthogonal(rng, n) @ np.diag(rng.uniform(lo, hi, n)) @ _orthogonal(rng, n)


def random_spd(rng: np.random.Generator, n: int, lo: float = 0.5, hi: float = 2.0) -> FloatArray:
    """Random symmetric positive definite (n, n) matrix with eigenvalues in ``[lo, hi]``."""
    q = _orthogonal(rng, n)
    return (q * rng.uniform(lo, hi, n)) @ q.T


def random_instances(
    n_instances: int, seed: int, *, n: int = 3, max_condition: float = 1e3
) -> list[dict[str, FloatArray]]:
    """Well-conditioned random numeric instances of all symbols but ``F``, ``X_ddot``.

    ``Jh``, ``Ji`` have singular values in [0.5, 2]; ``M``, ``Me`` are SPD with
    eigenvalues in [0.5, 2]; ``Be``, ``Ke``, ``Kp``, ``Kv`` and the vectors are
    standard normal (the identities hold for any gains); velocities satisfy
    (8): :math:`\\dot X = J_h\\dot q = J_i\\dot\\delta`. Instances where
    :math:`J_i M_e^{-1} \\mp J_h M^{-1} J_h^\\top` has condition number above
    ``max_condition`` (either sign) are redrawn, so both conventions are judged
    on the same, well-posed instances.

    Raises:
        ConfigError: ``n_instances < 1`` or ``max_condition <= 1``.
    """
    if not isinstance(n_instances, int) or isinstance(n_instances, bool) or n_instances < 1:
        raise ConfigError(f"n_instances must be an integer >= 1; got {n_instances!r}")
    if not max_condition > 1.0:
        raise ConfigError(f"max_condition must be > 1; got {max_condition!r}")
    rng = np.random.default_rng(seed)
    out: list[dict[str, FloatArray]] = []
    attempts = 0
    while len(out) < n_instances:
        attempts += 1
        if attempts > 100 * n_instances:
            raise ModelProblem(
                f"could only draw {len(out)} of {n_instances} instances with condition "
                f"<= {max_condition:g}; raise max_condition"
            )
        jh = _well_conditioned(rng, n, 0.5, 2.0)
        ji = _well_conditioned(rng, n, 0.5, 2.0)
        m = random_spd(rng, n)
        me = random_spd(rng, n)
        a = jh @ np.linalg.solve(m, jh.T)
        b = ji @ np.linalg.inv(me)
        if max(np.linalg.cond(b - a), np.linalg.cond(b + a)) > max_condition:
            continue
        inst: dict[str, FloatArray] = {"Jh": jh, "Ji": ji, "M": m, "Me": me}
        for name in ("Be", "Ke", "Kp", "Kv"):
            inst[name] = rng.standard_normal((n, n))
        for name in VECTOR_NAMES:
            if name not in ("F", "X_ddot", "X_dot", "delta_dot"):
                inst[name] = rng.standard_normal(n)
        inst["X_dot"] = jh @ inst["q_dot"]
        inst["delta_dot"] = np.linalg.solve(ji, inst["X_dot"])
        out.append(inst)
    return out
