"""Random well-conditioned numeric instances of Section 2 and the relative residual."""

from __future__ import annotations

from typing import Any

import numpy as np

from ccrobot.errors import ConfigError, ModelProblem, UnreachablePose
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


def robot_instances(
    robot: Any, n_instances: int, seed: int, *, max_condition: float = 1e3
) -> list[dict[str, FloatArray]]:
    """Instances whose robot part comes from ``robot`` at random closed configurations.

    At a task pose drawn around home (±20 % of the characteristic length on
    position axes, ±0.15 rad on angle axes), with ``S`` the velocity map,
    the robot coordinates are ``n_task`` of its actuated joints, ``q_s = P q``
    (the first set whose ``P S`` is well conditioned): ``J_h = (P S)⁻¹``
    (``Ẋ = J_h q̇_s``) and ``M = J_hᵀ M̄ J_h`` (the same kinetic energy as
    ``½ Ẋᵀ M̄ Ẋ``), in units where that inertia is O(1) (angles as arc lengths at
    the characteristic length, masses in units of the mean eigenvalue of the
    scaled ``M̄`` at home). The environment (``J_i``, ``M_e``, ``B_e``, ``K_e``),
    the gains and the vectors are drawn as in :func:`random_instances`.

    Raises:
        ModelProblem: no well-conditioned set of actuated coordinates, or too
            few reachable poses.
    """
    import itertools

    n = robot.n_task
    base = random_instances(n_instances, seed, n=n, max_condition=max_condition)
    rng = np.random.default_rng([seed, 7])
    span = np.array(
        [
            0.15 if c in ("roll", "pitch", "yaw") else 0.2 * robot.characteristic_length
            for c in robot.task_coordinates
        ]
    )
    # units in which the robot's task inertia is O(1), like the random environment's: angle
    # axes measured as arc length at the characteristic length L, masses in units of the mean
    # eigenvalue of the scaled M̄ at home (the identities (12)-(21) are invariant under both)
    L = robot.characteristic_length
    D = np.diag([L if c in ("roll", "pitch", "yaw") else 1.0 for c in robot.task_coordinates])
    M_home, _ = robot.task_dynamics(robot.q_home, np.zeros(n))
    Di = np.linalg.inv(D)
    mass_unit = float(np.mean(np.linalg.eigvalsh(Di @ M_home @ Di)))
    out: list[dict[str, FloatArray]] = []
    attempts = 0
    while len(out) < n_instances:
        attempts += 1
        if attempts > 20 * n_instances:
            raise ModelProblem(
                f"{robot.name}: only {len(out)} of {n_instances} usable random poses around home"
            )
        x = robot.home_pose + rng.uniform(-1.0, 1.0, n) * span
        try:
            q = robot.inverse_kinematics(x)
        except UnreachablePose:  # draw another
            continue
        S = robot.velocity_map_tree_from_task(q)
        Jh = None
        for cols in itertools.combinations(range(robot.n_act), n):
            JS = S[robot.actuated_index[list(cols)]]
            if np.linalg.cond(JS) < max_condition:
                Jh = np.linalg.inv(JS)
                break
        if Jh is None:
            continue
        Mbar, _ = robot.task_dynamics(q, np.zeros(n))
        inst = dict(base[len(out)])
        m = Jh.T @ Mbar @ Jh / mass_unit  # the joint-space inertia of q_s
        Jh = D @ Jh  # angles as arc lengths at the characteristic length
        a = Jh @ np.linalg.solve(m, Jh.T)
        b = inst["Ji"] @ np.linalg.inv(inst["Me"])
        if max(np.linalg.cond(b - a), np.linalg.cond(b + a)) > max_condition:
            continue
        inst.update(Jh=Jh, M=0.5 * (m + m.T))
        inst["X_dot"] = Jh @ inst["q_dot"]
        inst["delta_dot"] = np.linalg.solve(inst["Ji"], inst["X_dot"])
        out.append(inst)
    return out
