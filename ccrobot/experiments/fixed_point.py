"""The paper's Section-2 analysis instantiated on the real robot (issue 4, part 3).

Reduced task coordinates: ``J_h = I``, ``M = Mbar(q)``, ``N = hbar(q, ẋ)`` of the
nominal rigid-body model, the attached environment of paper eq. (44) with
``J_i = I`` (``δ = x − x_env``), and the **reaction** convention (``F`` is
the wrench the end-effector exerts on the environment, the robot feels
``−F``). The feedback-linearizing law (13) ``F_task = Mbar v + hbar`` with the
*stable* form of (16),

.. math:: v = \\ddot X_d + K_v \\dot e + K_p e + A (F_d - v_n),
          \\qquad A = \\bar M^{-1}, \\; e = X_d - X,

gives (derivation in the docstrings below, each step checked numerically in
``tests/experiments/test_fixed_point.py`` against the simulated plant):

.. math::

    \\Omega &= (M_e^{-1} + \\bar M^{-1})^{-1} \\quad\\text{(SPD; the paper's (19) has } -\\text{)}\\\\
    F &= \\Omega\\,[v + M_e^{-1}(B_e\\dot\\delta + K_e\\delta)]  \\quad\\text{(15), corrected}\\\\
    F_d - F &= v_n - \\Delta,\\quad
    \\Delta = (\\Omega A - I)(F_d - v_n) + \\Omega(\\ddot X_d + K_v\\dot e + K_p e)
             + \\Omega M_e^{-1}(B_e\\dot\\delta + K_e\\delta)  \\quad\\text{(17), (20)}\\\\
    \\ddot e + K_v \\dot e + K_p e &= A\\,\\Delta \\quad\\text{(21), corrected}.

"v_n approaches Δ" is a fixed-point condition (Δ depends on v_n); Δ is affine
in v_n with slope ``−(ΩA − I)``, so ``v_n = Δ(v_n)`` ⇔ ``Ω A v_n = Δ(0)``:

.. math:: v_n^* = \\bar M\\,[\\ddot X_d + K_v\\dot e + K_p e
                 + M_e^{-1}(B_e\\dot\\delta + K_e\\delta - F_d)].

With ``v_n*`` the force is exactly ``F = F_d`` and the motion is the
environment's own response to the constant force,
``M_e Ẍ + B_e Ẋ + K_e δ = F_d`` — position tracking is given up, as the
paper says. With ``v_n = 0``: ``F = Ω[Ẍ_d + K_v ė + K_p e + A F_d + M_e⁻¹(B_e δ̇ + K_e δ)]``
and ``ë + K_v ė + K_p e = A(F − F_d)``.

Ω is undefined for a singular ``M_e`` (e.g. ``M_e = 0``: a massless
environment makes the force an algebraic function of the state, ``M_e⁻¹``
does not exist); :func:`omega_reaction` raises :class:`Section2SingularError`.
Under the paper's sign, ``(M_e^{-1} − \\bar M^{-1})^{-1}`` is singular whenever
``M_e`` and ``Mbar`` share an eigenpair (``ccrobot derive`` reports it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.errors import ConfigError
from ccrobot.symbolic.section2 import Section2SingularError
from ccrobot.types import FloatArray


def omega_reaction(Mbar: FloatArray, Me: FloatArray, rcond: float = 1e-12) -> FloatArray:
    """``Ω = (M_e⁻¹ + Mbar⁻¹)⁻¹`` (reaction convention), shape (n, n).

    Raises:
        Section2SingularError: ``M_e`` singular (e.g. ``M_e = 0``).
    """
    Me = np.asarray(Me, dtype=float)
    s = np.linalg.svd(Me, compute_uv=False)
    if s.size == 0 or s[-1] <= rcond * max(float(s[0]), 1.0):
        raise Section2SingularError(
            f"Omega is undefined: the environment mass Me (singular values {np.round(s, 12).tolist()}) is singular; "
            "Section 2 needs an invertible Me (a massless environment makes F an algebraic function of the state)"
        )
    return np.linalg.inv(np.linalg.inv(Me) + np.linalg.inv(Mbar))


@dataclass(frozen=True)
class Section2Terms:
    """Everything of the corrected Section-2 relations at one state."""

    omega: FloatArray
    delta: FloatArray
    vn_fixed_point: FloatArray
    force_predicted: FloatArray
    v: FloatArray


def section2_terms(
    Mbar: FloatArray,
    Me: FloatArray,
    Be: FloatArray,
    Ke: FloatArray,
    Kp: FloatArray,
    Kv: FloatArray,
    *,
    Fd: FloatArray,
    vn: FloatArray,
    e: FloatArray,
    e_dot: FloatArray,
    xd_ddot: FloatArray,
    delta: FloatArray,
    delta_dot: FloatArray,
) -> Section2Terms:
    """Ω, Δ(v_n), the fixed point v_n* and the predicted force (module docstring)."""
    A = np.linalg.inv(Mbar)
    omega = omega_reaction(Mbar, Me)
    Mei = np.linalg.inv(Me)
    env = Mei @ (Be @ delta_dot + Ke @ delta)
    pd = xd_ddot + Kv @ e_dot + Kp @ e
    delta_v = (omega @ A - np.eye(len(Fd))) @ (Fd - vn) + omega @ pd + omega @ env
    vn_star = Mbar @ (pd + Mei @ (Be @ delta_dot + Ke @ delta - Fd))
    v = pd + A @ (Fd - vn)
    return Section2Terms(omega, delta_v, vn_star, omega @ (v + env), v)


@dataclass
class FixedPointRun:
    """Time series of one demonstration run."""

    mode: str
    t: FloatArray
    x: FloatArray
    xd: FloatArray
    F: FloatArray
    F_pred: FloatArray
    e_ddot_residual: FloatArray
    xdot0: FloatArray
    summary: dict[str, Any] = field(default_factory=dict)


def run_fixed_point(
    mode: str = "fixed_point",
    *,
    duration: float = 2.0,
    rate_hz: float = 1000.0,
    robot_name: str = "planar_4rrr",
    Fd: tuple[float, ...] = (0.0, 1.0, 0.0),
    kp: float = 200.0,
    kv: float = 10.0,
) -> FixedPointRun:
    """Simulate the corrected Section-2 law on the plant (no friction, exact model, env. (44)).

    ``mode = "fixed_point"`` uses ``v_n = v_n*`` every tick; ``"zero"`` uses
    ``v_n = 0``. At every tick the plant's actual contact force for the new
    torque (from its full-tree KKT solution, not from the formula) is
    compared with the prediction, and the plant's error acceleration with
    the corrected (21).
    """
    from ccrobot.experiments.trajectory import SineTrajectory
    from ccrobot.model import load_robot
    from ccrobot.sim import MassSpringDamper, Plant

    if mode not in ("fixed_point", "zero"):
        raise ConfigError(f"mode={mode!r}: valid are 'fixed_point', 'zero'")
    robot = load_robot(robot_name)
    n = robot.n_task
    Me, Be, Ke = 0.5 * np.eye(n), 1.0 * np.eye(n), 10.0 * np.eye(n)
    x_env = robot.home_pose.copy()
    plant = Plant(
        robot,
        environment=MassSpringDamper(Me=Me, Be=Be, Ke=Ke, rest_pose=tuple(x_env)),
        friction=False,
    )
    traj = SineTrajectory(
        robot.home_pose.copy(), np.array([0.1, 0.1, np.pi / 20])[:n], np.ones(n), np.zeros(n)
    )
    T = 1.0 / rate_hz
    Kp, Kv = kp * np.eye(n), kv * np.eye(n)
    Fd_v = np.asarray(Fd, dtype=float)[:n]
    x0, xd0, _ = traj(0.0)
    plant.reset(x0, xd0)
    steps = int(round(duration / T))
    rows: dict[str, list] = {k: [] for k in ("t", "x", "xd", "F", "F_pred", "res21")}
    q = robot.inverse_kinematics(x0)
    for k in range(steps):
        t = k * T
        ts = plant.task_state()
        x, xdot = ts.x, ts.xdot
        q = robot.inverse_kinematics(x, q)
        xd, xd_dot, xd_ddot = traj(t)
        e, e_dot = xd - x, xd_dot - xdot
        delta, delta_dot = x - x_env, xdot
        Mbar, hbar = robot.task_dynamics(q, xdot)
        state = dict(Fd=Fd_v, e=e, e_dot=e_dot, xd_ddot=xd_ddot, delta=delta, delta_dot=delta_dot)
        terms = section2_terms(Mbar, Me, Be, Ke, Kp, Kv, vn=np.zeros(n), **state)
        if mode == "fixed_point":  # v_n = Δ(v_n), solved in closed form
            terms = section2_terms(Mbar, Me, Be, Ke, Kp, Kv, vn=terms.vn_fixed_point, **state)
        tau = resolve_redundancy(robot, q, Mbar @ terms.v + hbar)
        xdd = plant.task_acceleration(tau)  # the plant's own KKT solution
        F_plant = Me @ xdd + Be @ delta_dot + Ke @ delta
        # corrected (21): e_ddot + Kv e_dot + Kp e = A Delta
        res21 = (xd_ddot - xdd) + Kv @ e_dot + Kp @ e - np.linalg.solve(Mbar, terms.delta)
        rows["t"].append(t)
        rows["x"].append(x)
        rows["xd"].append(xd)
        rows["F"].append(F_plant)
        rows["F_pred"].append(terms.force_predicted)
        rows["res21"].append(res21)
        plant.step(tau, T)
    out = {k: np.array(v) for k, v in rows.items()}
    run = FixedPointRun(
        mode,
        out["t"],
        out["x"],
        out["xd"],
        out["F"],
        out["F_pred"],
        out["res21"],
        np.asarray(xd0, dtype=float),
    )
    scale = max(1.0, float(np.max(np.abs(out["F"]))))
    run.summary = {
        "mode": mode,
        "duration_s": duration,
        "rate_hz": rate_hz,
        "max_force_prediction_error_N": float(np.max(np.abs(out["F"] - out["F_pred"]))),
        "max_force_tracking_error_N": float(np.max(np.abs(out["F"] - Fd_v))),
        "max_eq21_residual": float(np.max(np.abs(out["res21"]))) / scale,
        "rms_position_error_m": float(
            np.sqrt(np.mean(np.sum((out["x"][:, :2] - out["xd"][:, :2]) ** 2, axis=1)))
        ),
    }
    return run


def environment_response(
    t: FloatArray,
    x0: FloatArray,
    xdot0: FloatArray,
    x_env: FloatArray,
    Fd: FloatArray,
    Me: FloatArray,
    Be: FloatArray,
    Ke: FloatArray,
) -> FloatArray:
    """Solution of ``M_e Ẍ + B_e Ẋ + K_e (X − x_env) = F_d`` (the motion the fixed point predicts), (len(t), n)."""
    from scipy.integrate import solve_ivp

    n = len(x0)
    Mi = np.linalg.inv(Me)

    def rhs(_t, z):
        x, v = z[:n], z[n:]
        return np.concatenate([v, Mi @ (Fd - Be @ v - Ke @ (x - x_env))])

    sol = solve_ivp(
        rhs, (t[0], t[-1]), np.concatenate([x0, xdot0]), t_eval=t, rtol=1e-11, atol=1e-13
    )
    return sol.y[:n].T


def predicted_motion(run: FixedPointRun, robot_name: str = "planar_4rrr") -> FloatArray:
    """The motion the fixed point predicts for ``run``: the environment's response to ``F_d``."""
    from ccrobot.model import load_robot

    n = run.x.shape[1]
    x_env = load_robot(robot_name).home_pose
    Me, Be, Ke = 0.5 * np.eye(n), np.eye(n), 10.0 * np.eye(n)
    Fd = np.array([0.0, 1.0, 0.0])[:n]
    return environment_response(run.t, run.x[0], run.xdot0, x_env, Fd, Me, Be, Ke)


def fixed_point_demo(quick: bool = False) -> dict[str, Any]:
    """Both demonstration runs, their summary and a figure callback for the report."""
    duration = 0.5 if quick else 2.0
    fp = run_fixed_point("fixed_point", duration=duration)
    zero = run_fixed_point("zero", duration=duration)
    pred = predicted_motion(fp)
    motion_err = float(np.max(np.linalg.norm(fp.x[:, :2] - pred[:, :2], axis=1)))
    summary = {
        **{f"fixed point vn: {k}": v for k, v in fp.summary.items() if k != "mode"},
        **{
            f"vn = 0: {k}": v
            for k, v in zero.summary.items()
            if k not in ("mode", "duration_s", "rate_hz")
        },
        "fixed point vn: motion vs environment response to Fd [m]": motion_err,
        "verdict": (
            "fixed-point vn tracks Fd exactly (force error at the control instants "
            f"{fp.summary['max_force_tracking_error_N']:.1e} N) and the motion follows the environment's response to Fd; "
            f"vn = 0 leaves a force error up to {zero.summary['max_force_tracking_error_N']:.3g} N, predicted by the corrected "
            f"(15) to {zero.summary['max_force_prediction_error_N']:.1e} N"
        ),
    }

    def figure(fig) -> None:
        ax1, ax2 = fig.subplots(1, 2)
        ax1.plot(fp.t, fp.F[:, 1], label="F_y, v_n = v_n* (fixed point)")
        ax1.plot(zero.t, zero.F[:, 1], label="F_y, v_n = 0")
        ax1.plot(zero.t, zero.F_pred[:, 1], "--", label="F_y predicted by corrected (15), v_n = 0")
        ax1.axhline(1.0, color="k", lw=0.8, ls=":", label="F_d")
        ax1.set_xlabel("t [s]")
        ax1.set_ylabel("contact force F_y [N]")
        ax1.legend(fontsize=7)
        ax2.plot(fp.t, fp.x[:, 1], label="y, fixed point (plant)")
        ax2.plot(fp.t, pred[:, 1], "--", label="y predicted: Me ÿ + Be ẏ + Ke δ = F_d")
        ax2.plot(zero.t, zero.x[:, 1], label="y, v_n = 0")
        ax2.plot(fp.t, fp.xd[:, 1], ":", label="y_d")
        ax2.set_xlabel("t [s]")
        ax2.set_ylabel("y [m]")
        ax2.legend(fontsize=7)
        fig.tight_layout()

    return {"summary": summary, "figure": figure, "runs": {"fixed_point": fp, "zero": zero}}
