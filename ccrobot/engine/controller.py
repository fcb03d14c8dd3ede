"""The controllers of :mod:`ccrobot.control` as CasADi ``SX`` expressions.

One function of the measurement, the controller state and the parameters
gives the actuator torques, the next controller state and the logged
signals. Each piece follows its numpy reference operation by operation
(same discretizations, same update order), so the two engines agree to
rounding:

* desired trajectory (:class:`ccrobot.experiments.trajectory.SineTrajectory`,
  with the C2 ramp);
* :class:`~ccrobot.control.base.CommandGenerator`: the impedance filter
  (:class:`~ccrobot.control.impedance.ImpedanceFilter`, ``"deviation"``
  discretization, the held/smooth split per axis with re-basing when an
  axis changes mode, ``Φ``, ``Γ`` from the numpy filter) and one
  :class:`~ccrobot.control.estimator.StiffnessEstimator` per force axis
  (state-variable filter, warm-up, RLS with forgetting and anti-windup);
* :class:`~ccrobot.control.base.ConfigurationTracker`: ``q(x)`` by Newton
  from the predicted warm start ``q + S (x − x_prev)``,
  :data:`TRACKER_ITERATIONS` conditional steps (``if_else`` on the
  :data:`ccrobot.model.robot.IK_TOLERANCE` test, the 0.3 rad step clamp),
  ``S`` from the Newton matrix at the solution;
* FL-PD (:class:`~ccrobot.control.flpd.FLPDController`) with ``M̄, h̄`` of
  :class:`~ccrobot.symbolic.dynamics.SymbolicRobot`;
* the Lewis NN (:class:`~ccrobot.control.nn_impedance.NNImpedanceController`:
  task scale, per-axis ρ, the three input modes, partitioned networks,
  exponential-Euler weight integration);
* redundancy resolution (:meth:`RobotModel.resolve_redundancy_with`, with the
  active-actuator mask of a controller that knows about failed actuators and
  its singularity test).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeVar

import casadi as ca
import numpy as np

from ccrobot.control.nn import INPUT_MODES
from ccrobot.engine.layout import Layout
from ccrobot.engine.plant import max_abs
from ccrobot.errors import ConfigError
from ccrobot.laws import casadi_namespace
from ccrobot.laws._sxlinalg import block_solve, ldl_factor, ldl_solve_factored, sparse
from ccrobot.laws.params import runtime_values, with_runtime
from ccrobot.laws.trajectory import TrajectoryParams, desired_trajectory
from ccrobot.model.robot import IK_TOLERANCE, RANK_RTOL, RobotModel
from ccrobot.symbolic.dynamics import SymbolicRobot

SX = ca.SX
LawParams = TypeVar("LawParams")

#: Conditional Newton steps of the q(x) tracker per tick (numpy: until 1e-12, typically 1-2).
TRACKER_ITERATIONS = 2
#: Step clamp of RobotModel's Newton [rad].
_NEWTON_STEP_LIMIT = 0.3


@dataclass(frozen=True)
class ControllerSpec:
    """Structural options of the compiled controller (they change the generated code).

    Attributes:
        kind: ``"pd"``, ``"nn"`` or ``"none"``.
        impedance: Impedance filter on (``x_c`` from the filter) or off (``x_c = x_d``).
        force_axes: Task axes in force mode (each with a stiffness estimator).
        nn_hidden: Hidden neurons (per sub-network when partitioned).
        nn_mode: One of :data:`ccrobot.control.nn.INPUT_MODES`.
        nn_angular: Task indices fed as sin/cos.
    """

    kind: str
    impedance: bool = False
    force_axes: tuple[int, ...] = ()
    nn_hidden: int = 10
    nn_mode: str = "preprocessed"
    nn_angular: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in ("pd", "nn", "none"):
            raise ConfigError(f"controller kind {self.kind!r}: valid are 'pd', 'nn', 'none'")
        if self.nn_mode not in INPUT_MODES:
            raise ConfigError(f"nn_mode {self.nn_mode!r}: valid are {', '.join(INPUT_MODES)}")
        if self.force_axes and not self.impedance:
            raise ConfigError("force axes need the impedance filter")


def _nets(spec: ControllerSpec, n: int) -> list[tuple[int, list[int]]]:
    """``(n_in, indices into y)`` of every sub-network (one unless partitioned)."""
    n_pose = n + len(spec.nn_angular)
    if spec.nn_mode != "partitioned":
        return [(4 * n + n_pose, list(range(4 * n + n_pose)))]
    acc = list(range(0, n))
    vel_ref = list(range(n, 2 * n))
    pose = list(range(2 * n, 2 * n + n_pose))
    vel = list(range(2 * n + n_pose, 3 * n + n_pose))
    idx = [acc + pose, vel_ref + vel + pose, vel]
    return [(len(i), i) for i in idx]


def controller_parameters(layout: Layout, robot: RobotModel, spec: ControllerSpec) -> None:
    """Add the controller's runtime parameters to ``layout``."""
    n, na = robot.n_task, robot.n_act
    _add_law_slots(layout, "traj_", TrajectoryParams.template(n))
    layout.add("weights_inv", na)  # 1 / W diagonal
    layout.add("active_after", na)  # 1 active, 0 failed (after failed_from)
    layout.add("failed_from", 1)
    if spec.impedance:
        for k in ("Md", "Bd", "Kd", "Minv", "MinvB", "MinvK"):
            layout.add(f"imp_{k}", n, n)
        layout.add("imp_Phi", 2 * n, 2 * n)
        layout.add("imp_Gamma", 2 * n, n)
        layout.add("imp_g", 1)
        layout.add("imp_Fd", n)
    if spec.force_axes:
        layout.add("est_disc", 12)
        for k in ("est_lam", "est_mu", "est_cov_max", "est_warmup", "est_lower"):
            layout.add(k, 1)
    if spec.kind == "pd":
        layout.add("kp", n)
        layout.add("kv", n)
        layout.add("force_ff", 1)
    elif spec.kind == "nn":
        for k in ("Lambda", "Kv", "rho", "scale"):
            layout.add(f"nn_{k}", n)
        for k in ("ZM", "eta1", "eta2", "k"):
            layout.add(f"nn_{k}", 1)


def controller_state(layout: Layout, robot: RobotModel, spec: ControllerSpec) -> None:
    """Add the controller's state to ``layout``."""
    n, nt = robot.n_tree, robot.n_task
    if spec.kind != "none":
        layout.add("trk_q", n)
        layout.add("trk_S", n, nt)
        layout.add("trk_x", nt)
    if spec.impedance:
        layout.add("imp_z", 2 * nt)
        layout.add("imp_held", nt)
    for i in spec.force_axes:
        for k in ("started", "t", "d", "v", "f", "xd1", "xd2", "xf1", "xf2", "ddf"):
            layout.add(f"est{i}_{k}", 1)
        layout.add(f"est{i}_theta", 3)
        layout.add(f"est{i}_P", 3, 3)
    if spec.kind == "nn":
        for j, (n_in, _) in enumerate(_nets(spec, nt)):
            layout.add(f"nn{j}_V", n_in + 1, spec.nn_hidden)
            layout.add(f"nn{j}_W", spec.nn_hidden + 1, nt)


def signal_names(spec: ControllerSpec) -> list[str]:
    """Logged controller signals (``signal.<name>`` log keys), in the runner's order."""
    if spec.kind == "pd":
        return ["e", "F_task"]
    if spec.kind == "nn":
        sig = ["r", "e", "f_hat", "robust", "z_norm", "F_task"]
        return sig + (["k_hat"] if spec.force_axes else [])
    return []


def _add_law_slots(layout: Layout, prefix: str, template: Any) -> None:
    """One parameter slot ``prefix + field`` per runtime field of a law's parameter structure."""
    for name, a in runtime_values(template).items():
        layout.add(prefix + name, *a.shape)


def _law_params(template: LawParams, P: dict[str, SX], prefix: str) -> LawParams:
    """``template`` with each runtime field replaced by its SX view ``P[prefix + field]``."""
    views = {name: P[prefix + name] for name in runtime_values(template)}
    return with_runtime(template, views, lambda v, _shape: v)


def _elems(v: SX) -> list[SX]:
    return [v[i] for i in range(v.numel())]


class SymbolicController:
    """Builds ``control(meas, cstate, t, p) -> (tau_cmd, cstate_next, xd, xc, signals, ok)``."""

    def __init__(
        self,
        robot: RobotModel,
        sym: SymbolicRobot,
        spec: ControllerSpec,
        params: Layout,
        state: Layout,
    ):
        self.robot, self.sym, self.spec = robot, sym, spec
        self.params, self.state = params, state
        self.n = robot.n_task
        self.act = [int(i) for i in robot.actuated_index]

    # ------------------------------------------------------------------ pieces
    def trajectory(self, t: SX, P: dict[str, SX]) -> tuple[SX, SX, SX]:
        """``(x_d, ẋ_d, ẍ_d)`` at ``t``: :func:`ccrobot.laws.trajectory.desired_trajectory`."""
        p = _law_params(TrajectoryParams.template(self.n), P, "traj_")
        return desired_trajectory(casadi_namespace(), p, t)

    def estimator(
        self,
        i: int,
        delta: SX,
        delta_dot: SX,
        F: SX,
        dt: SX,
        P: dict[str, SX],
        S: dict[str, SX],
        out: dict[str, SX],
    ) -> SX:
        """One :meth:`StiffnessEstimator.update`; writes the next state into ``out``, returns the estimate."""
        pre = f"est{i}_"
        d = P["est_disc"]
        p00, p01, g00, g01, g02, g03, p10, p11, g10, g11, g12, g13 = (d[k] for k in range(12))
        lam = P["est_lam"]
        started = S[pre + "started"] > 0.5
        d1, v1, f1 = delta, delta_dot, F
        d0, v0, f0 = S[pre + "d"], S[pre + "v"], S[pre + "f"]
        slope = (d1 - d0) / dt
        u2 = 2.0 * (3.0 * slope - 2.0 * v0 - v1) / dt
        u3 = 6.0 * (-2.0 * slope + v0 + v1) / (dt * dt)
        x1, x2 = S[pre + "xd1"], S[pre + "xd2"]
        xd1 = p00 * x1 + p01 * x2 + g00 * d0 + g01 * v0 + g02 * u2 + g03 * u3
        xd2 = p10 * x1 + p11 * x2 + g10 * d0 + g11 * v0 + g12 * u2 + g13 * u3
        ddf = lam * lam * (d1 - xd1) - 2.0 * lam * xd2
        fs = (f1 - f0) / dt
        y1, y2 = S[pre + "xf1"], S[pre + "xf2"]
        xf1 = p00 * y1 + p01 * y2 + g00 * f0 + g01 * fs
        xf2 = p10 * y1 + p11 * y2 + g10 * f0 + g11 * fs
        t_f = S[pre + "t"] + dt
        # RLS on y = F_f with φ = [δ_f, δ̇_f, δ̈_f]
        theta, Pm = S[pre + "theta"], S[pre + "P"]
        phi = ca.vertcat(xd1, xd2, ddf)
        Pphi = ca.mtimes(Pm, phi)
        denom = P["est_mu"] + ca.dot(phi, Pphi)
        gain = Pphi / denom
        theta_n = theta + gain * (xf1 - ca.dot(phi, theta))
        Pn = Pm - ca.mtimes(gain, Pphi.T)
        Pn = (Pn + Pn.T) * 0.5
        shrink = ca.logic_and(P["est_mu"] < 1.0, ca.trace(Pn) / P["est_mu"] <= P["est_cov_max"])
        Pn = ca.if_else(shrink, Pn / P["est_mu"], Pn)
        rls = t_f >= P["est_warmup"]
        theta_u = ca.if_else(rls, theta_n, theta)
        P_u = ca.if_else(rls, Pn, Pm)
        # not started: the filters start at rest on this sample
        out[pre + "started"] = SX(1.0)
        out[pre + "t"] = ca.if_else(started, t_f, S[pre + "t"])
        out[pre + "d"], out[pre + "v"], out[pre + "f"] = d1, v1, f1
        out[pre + "xd1"] = ca.if_else(started, xd1, d1)
        out[pre + "xd2"] = ca.if_else(started, xd2, 0.0)
        out[pre + "xf1"] = ca.if_else(started, xf1, f1)
        out[pre + "xf2"] = ca.if_else(started, xf2, 0.0)
        out[pre + "ddf"] = ca.if_else(started, ddf, 0.0)
        out[pre + "theta"] = ca.if_else(started, theta_u, theta)
        out[pre + "P"] = ca.if_else(started, P_u, Pm)
        return ca.fmax(out[pre + "theta"][0], P["est_lower"])

    def impedance_filter(
        self,
        xd: SX,
        xd_dot: SX,
        xd_ddot: SX,
        F: SX,
        x_env: SX,
        k_hat: dict[int, SX],
        P: dict[str, SX],
        S: dict[str, SX],
        out: dict[str, SX],
    ) -> tuple[SX, SX, SX]:
        """:meth:`ImpedanceFilter.step` (deviation discretization) for the structural force axes."""
        n = self.n
        force = set(self.spec.force_axes)
        xs, xs_dot, xs_ddot = _elems(xd), _elems(xd_dot), _elems(xd_ddot)
        w = [-F[i] for i in range(n)]
        xh = [SX(0)] * n
        for i in force:
            xh[i] = x_env[i] + P["imp_Fd"][i] / k_hat[i]
            w[i] = P["imp_g"] * (P["imp_Fd"][i] - F[i])
            xs[i] = xs_dot[i] = xs_ddot[i] = SX(0)
        wv = ca.vertcat(*w)
        if force:
            zero = SX.zeros(n)
            wv = wv + ca.mtimes(P["imp_Md"], zero)  # ẍ_h = 0 (no x_env derivatives)
            wv = wv + ca.mtimes(P["imp_Bd"], zero)  # ẋ_h = 0
            wv = wv + ca.mtimes(P["imp_Kd"], ca.vertcat(*xh))
        z = S["imp_z"]
        held_prev = S["imp_held"]
        e, e_dot = _elems(z[:n]), _elems(z[n:])
        for i in range(n):
            was_held = held_prev[i] > 0.5
            if i in force:  # held now: re-base if it was smooth (x_s was x_d)
                e[i] = ca.if_else(was_held, e[i], e[i] + xd[i])
                e_dot[i] = ca.if_else(was_held, e_dot[i], e_dot[i] + xd_dot[i])
            else:  # smooth now: re-base if it was held (x_s was 0)
                e[i] = ca.if_else(was_held, e[i] - xs[i], e[i])
                e_dot[i] = ca.if_else(was_held, e_dot[i] - xs_dot[i], e_dot[i])
        ev, edv = ca.vertcat(*e), ca.vertcat(*e_dot)
        xsv, xsdv, xsddv = ca.vertcat(*xs), ca.vertcat(*xs_dot), ca.vertcat(*xs_ddot)
        xc = xsv + ev
        xc_dot = xsdv + edv
        xc_ddot = (
            ca.mtimes(P["imp_Minv"], wv)
            - ca.mtimes(P["imp_MinvB"], edv)
            - ca.mtimes(P["imp_MinvK"], ev)
            + xsddv
        )
        zz = ca.vertcat(ev, edv)
        out["imp_z"] = ca.mtimes(P["imp_Phi"], zz) + ca.mtimes(P["imp_Gamma"], wv)
        out["imp_held"] = ca.vertcat(*[SX(1.0 if i in force else 0.0) for i in range(n)])
        return xc, xc_dot, xc_ddot

    def track(self, x: SX, S: dict[str, SX], out: dict[str, SX]) -> tuple[SX, SX, SX]:
        """:meth:`ConfigurationTracker.update`: ``(q, S, converged)``."""
        sym = self.sym
        nc = sym.n_c
        q = S["trk_q"] + ca.mtimes(S["trk_S"], x - S["trk_x"])
        kin = ca.Function("kin", [sym.q], [sym.c, sym.t, sparse(ca.vertcat(sym.Jc, sym.Jt))])
        for _ in range(TRACKER_ITERATIONS):
            c, tq, A = kin(q)
            Fv = ca.vertcat(c, tq - x)
            res = max_abs(Fv)
            dq = block_solve(A, -Fv)
            step = max_abs(dq)
            dq = ca.if_else(step > _NEWTON_STEP_LIMIT, dq * (_NEWTON_STEP_LIMIT / step), dq)
            q = ca.if_else(res > IK_TOLERANCE, q + dq, q)
        c, tq, A = kin(q)
        res = max_abs(ca.vertcat(c, tq - x))
        rhs = SX.zeros(sym.n_tree, self.n)
        for j in range(self.n):
            rhs[nc + j, j] = 1.0
        Smap = block_solve(A, sparse(rhs))
        out["trk_q"], out["trk_S"], out["trk_x"] = q, ca.densify(Smap), x
        self._A = A
        return q, Smap, res <= IK_TOLERANCE

    def task_dynamics(self, q: SX, A: SX, Smap: SX, xdot: SX) -> tuple[SX, SX]:
        """``M̄, h̄`` at the tracked ``q`` (RobotModel.task_dynamics / SymbolicRobot's reduction).

        The formulas of :class:`SymbolicRobot` (``M̄ = SᵀMS``, ``h̄ = Sᵀ(M a₀ + h(q, Sẋ))``,
        ``a₀ = −A⁻¹[J̇_c q̇; J̇_t q̇]``) with its ``M``, ``h`` and drift functions; the
        linear solves reuse the tracker's block factorization of ``A`` instead of
        ``casadi.solve`` (4x fewer operations).
        """
        sym = self.sym
        v = ca.mtimes(Smap, xdot)
        dc, dt = sym.drift_fn(q, v)
        a0 = -block_solve(A, ca.vertcat(dc, dt))
        M = sym.mass_matrix_fn(q)
        h = sym.bias_fn(q, v)
        Mbar = ca.mtimes([Smap.T, M, Smap])
        Mbar = 0.5 * (Mbar + Mbar.T)
        hbar = ca.mtimes(Smap.T, ca.mtimes(M, a0) + h)
        return Mbar, hbar

    def distribute(self, t: SX, J: SX, F: SX, P: dict[str, SX]) -> tuple[SX, SX]:
        """``τ = W⁻¹ J (Jᵀ W⁻¹ J)⁻¹ F`` over the active actuators, and the Cholesky singularity test."""
        failed_now = t + 1e-12 >= P["failed_from"]
        mask = ca.if_else(failed_now, P["active_after"], SX.ones(self.robot.n_act))
        winv = mask * P["weights_inv"]
        WJ = J * ca.repmat(winv, 1, self.n)
        G = ca.mtimes(J.T, WJ)
        L, D = ldl_factor(G)
        y = ldl_solve_factored(L, D, F)
        tau = winv * ca.mtimes(J, y)
        Dv = ca.vertcat(*D)
        ok = ca.mmin(Dv) > RANK_RTOL * ca.mmax(ca.diag(G))
        return tau, ok

    def nn(
        self,
        e: SX,
        e_dot: SX,
        xc: SX,
        xc_dot: SX,
        xc_ddot: SX,
        P: dict[str, SX],
        S: dict[str, SX],
        out: dict[str, SX],
    ) -> tuple[SX, ...]:
        """Lewis NN task force and the weight update (NNImpedanceController.task_force)."""
        spec, n = self.spec, self.n
        lam = P["nn_Lambda"]
        r = e_dot + lam * e
        ang = list(spec.nn_angular)
        non_ang = [i for i in range(n) if i not in ang]

        def pose(v: SX) -> list[SX]:
            return (
                [v[i] for i in non_ang] + [ca.sin(v[i]) for i in ang] + [ca.cos(v[i]) for i in ang]
            )

        if spec.nn_mode == "paper":
            y = [*_elems(e), *_elems(e_dot), *pose(xc), *_elems(xc_dot), *_elems(xc_ddot)]
        elif spec.nn_mode == "preprocessed":
            y = [
                *_elems(lam * e + xc_dot),
                *_elems(lam * e_dot + xc_ddot),
                *pose(xc),
                *_elems(xc_dot),
                *_elems(xc_ddot),
            ]
        else:
            y = [
                *_elems(lam * e_dot + xc_ddot),
                *_elems(lam * e + xc_dot),
                *pose(xc),
                *_elems(xc_dot),
            ]
        dt = P["period"]
        f_hat = SX.zeros(n)
        sq = SX(0)
        updates = []
        for j, (_, idx) in enumerate(_nets(spec, n)):
            V, W = S[f"nn{j}_V"], S[f"nn{j}_W"]
            ybar = ca.vertcat(1.0, *[y[i] for i in idx])
            a = ca.mtimes(V.T, ybar)
            s = 1.0 / (1.0 + ca.exp(-a))
            sig = ca.vertcat(1.0, s)
            f_hat = f_hat + ca.mtimes(W.T, sig)
            sq = sq + (ca.sumsqr(V) + ca.sumsqr(W))
            updates.append((j, V, W, ybar, a, s, sig))
        z = ca.sqrt(sq)
        robust = P["nn_rho"] * (z + P["nn_ZM"]) * r
        nr = ca.sqrt(ca.dot(r, r))
        k, eta1, eta2 = P["nn_k"], P["nn_eta1"], P["nn_eta2"]

        def decay_gain(c: SX) -> tuple[SX, SX]:
            xx = c * dt
            small = xx < 1e-12
            return ca.if_else(small, 1.0, ca.exp(-xx)), ca.if_else(small, dt, -ca.expm1(-xx) / c)

        beta_w, gain_w = decay_gain(k * eta2 * nr)
        beta_v, gain_v = decay_gain(k * eta1 * nr)
        for j, V, W, ybar, a, s, _sig in updates:
            ds = (1.0 - s) * s
            gW = ca.vertcat(1.0, s - ds * a)
            BW = ca.mtimes(gW, r.T)
            hV = ca.mtimes(W[1:, :], r) * ds
            BV = ca.mtimes(ybar, hV.T)
            out[f"nn{j}_W"] = W * beta_w + BW * (gain_w * eta2)
            out[f"nn{j}_V"] = V * beta_v + BV * (gain_v * eta1)
        return r, f_hat, robust, z

    # ------------------------------------------------------------------ law
    def build(
        self, x: SX, xdot: SX, F: SX, x_env: SX, t: SX, P: dict[str, SX], S: dict[str, SX]
    ) -> dict[str, SX]:
        """Everything of one controller tick; returns a dict of expressions.

        Keys: ``tau`` (commanded torques), ``ok`` (actuation not singular),
        ``converged`` (tracker), ``xd``, ``xc``, the signal names of
        :func:`signal_names`, and ``state:<slot>`` for the next state.
        """
        spec, n, robot = self.spec, self.n, self.robot
        out: dict[str, SX] = {}
        xd, xd_dot, xd_ddot = self.trajectory(t, P)
        res: dict[str, SX] = {"xd": xd}
        if spec.kind == "none":
            res.update(tau=SX.zeros(robot.n_act), ok=SX(1), converged=SX(1), xc=xd)
            return res
        k_hat: dict[int, SX] = {}
        for i in spec.force_axes:
            k_hat[i] = self.estimator(i, x[i] - x_env[i], xdot[i], F[i], P["period"], P, S, out)
        if spec.impedance:
            xc, xc_dot, xc_ddot = self.impedance_filter(
                xd, xd_dot, xd_ddot, F, x_env, k_hat, P, S, out
            )
        else:
            xc, xc_dot, xc_ddot = xd, xd_dot, xd_ddot
        q, Smap, converged = self.track(x, S, out)
        J = Smap[self.act, :]
        if spec.kind == "pd":
            e = xc - x
            e_dot = xc_dot - xdot
            v = xc_ddot + P["kv"] * e_dot + P["kp"] * e
            Mbar, hbar = self.task_dynamics(q, self._A, Smap, xdot)
            Ft = ca.mtimes(Mbar, v) + hbar
            Ft = ca.if_else(P["force_ff"] > 0.5, Ft + F, Ft)
            res.update(e=e, F_task=Ft)
        else:
            sc = P["nn_scale"]
            e = sc * (xc - x)
            e_dot = sc * (xc_dot - xdot)
            r, f_hat, robust, z = self.nn(e, e_dot, sc * xc, sc * xc_dot, sc * xc_ddot, P, S, out)
            Ft = sc * (f_hat + P["nn_Kv"] * r + robust)
            res.update(r=r, e=e, f_hat=f_hat, robust=robust, z_norm=z, F_task=Ft)
            if spec.force_axes:
                res["k_hat"] = ca.vertcat(
                    *[k_hat[i] if i in k_hat else SX(np.nan) for i in range(n)]
                )
        tau, ok = self.distribute(t, J, Ft, P)
        res.update(tau=tau, ok=ok, converged=converged, xc=xc)
        for key, val in out.items():
            res[f"state:{key}"] = val
        return res


__all__ = [
    "TRACKER_ITERATIONS",
    "ControllerSpec",
    "SymbolicController",
    "controller_parameters",
    "controller_state",
    "signal_names",
]
