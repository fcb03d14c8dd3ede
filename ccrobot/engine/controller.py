"""The controllers of :mod:`ccrobot.control` as CasADi ``SX`` expressions.

One function of the measurement, the controller state and the parameters
gives the actuator torques, the next controller state and the logged
signals. Each piece follows its numpy reference operation by operation
(same discretizations, same update order), so the two engines agree to
rounding:

* desired trajectory: :func:`ccrobot.laws.trajectory.desired_trajectory`
  (slots ``traj_<field>``);
* :class:`~ccrobot.control.base.CommandGenerator`: the impedance filter
  :func:`ccrobot.laws.impedance.impedance_step` (``"deviation"``
  discretization, slots ``imp_<field>``, state ``imp_z``, ``imp_held``) and
  per force axis ``i`` the estimator
  :func:`ccrobot.laws.estimator.estimator_update` (slots ``est_<field>``,
  state ``est<i>_<field>``);
* :class:`~ccrobot.control.base.ConfigurationTracker`: ``q(x)`` by Newton
  from the predicted warm start ``q + S (x − x_prev)``,
  :data:`TRACKER_ITERATIONS` conditional steps (``if_else`` on the
  :data:`ccrobot.model.robot.IK_TOLERANCE` test, the 0.3 rad step clamp),
  ``S`` from the Newton matrix at the solution;
* FL-PD: :func:`ccrobot.laws.flpd.flpd_task_wrench` with ``M̄, h̄`` of
  :class:`~ccrobot.symbolic.dynamics.SymbolicRobot`;
* the Lewis NN: :func:`ccrobot.laws.nn.nn_task_force` (weights as state
  slots ``nn<j>_V``, ``nn<j>_W`` per sub-network);
* redundancy resolution: :func:`ccrobot.laws.distribution.distribute` (the
  active-actuator mask of a controller that knows about failed actuators and
  its singularity test; with ``distribution = "bounded_qp"`` the split within
  the torque limits).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, TypeVar

import casadi as ca
import numpy as np

from ccrobot.control.registry import TaskContext
from ccrobot.engine.layout import Layout
from ccrobot.errors import ConfigError
from ccrobot.laws import casadi_namespace
from ccrobot.laws.distribution import METHODS, DistributionParams, distribute
from ccrobot.laws.estimator import (
    EstimatorParams,
    EstimatorState,
    estimator_initial_state,
    estimator_update,
    stiffness_estimate,
)
from ccrobot.laws.flpd import FLPDParams, flpd_task_wrench
from ccrobot.laws.impedance import ImpedanceParams, ImpedanceState, impedance_step
from ccrobot.laws.nn import INPUT_MODES, NNParams, nn_task_force
from ccrobot.laws.params import runtime_values, with_runtime
from ccrobot.laws.tracker import TRACKER_ITERATIONS, task_dynamics, track
from ccrobot.laws.trajectory import TrajectoryParams, desired_trajectory
from ccrobot.model.robot import RANK_RTOL, RobotModel
from ccrobot.symbolic.dynamics import SymbolicRobot
from ccrobot.symbolic.terms import SymbolicTerms

SX = ca.SX
LawParams = TypeVar("LawParams")

#: Parameter slots of a registered task law (``law.<field>``) and its state (``law_<name>``).
LAW_PREFIX = "law."
LAW_STATE_PREFIX = "law_"


@dataclass(frozen=True)
class ControllerSpec:
    """Structural options of the compiled controller (they change the generated code).

    Attributes:
        kind: ``"pd"``, ``"nn"`` or ``"none"``.
        impedance: Impedance filter on (``x_c`` from the filter) or off (``x_c = x_d``).
        force_axes: Task axes in force mode (each with a stiffness estimator).
        nn_hidden: Hidden neurons (per sub-network when partitioned).
        nn_mode: One of :data:`ccrobot.laws.nn.INPUT_MODES`.
        nn_angular: Task indices fed as sin/cos.
        nn_ablation: One of :data:`ccrobot.laws.nn.ABLATIONS`.
        nn_gravity: Partitioned NN with the gravity sub-network.
        distribution: The torque split's structural ``method``
            (:data:`ccrobot.laws.distribution.METHODS`).
    """

    kind: str
    impedance: bool = False
    force_axes: tuple[int, ...] = ()
    nn_hidden: int = 10
    nn_mode: str = "preprocessed"
    nn_angular: tuple[int, ...] = ()
    #: ``kind == "law"``: the task law, a template of its parameters, its state shapes
    #: ``((name, rows, cols), ...)`` and a text identifying the law's code and structure.
    law: Any = field(default=None, compare=False, repr=False)
    law_params: Any = field(default=None, compare=False, repr=False)
    law_state: tuple[tuple[str, int, int], ...] = ()
    law_key: str = ""
    distribution: str = "min_norm"
    nn_ablation: str = "none"
    nn_gravity: bool = False

    def __post_init__(self) -> None:
        if self.kind not in ("pd", "nn", "none", "law"):
            raise ConfigError(f"controller kind {self.kind!r}: valid are 'pd', 'nn', 'none', 'law'")
        if self.kind == "law" and (self.law is None or self.law_params is None):
            raise ConfigError("a 'law' controller needs its task law and parameter template")
        if self.distribution not in METHODS:
            raise ConfigError(f"distribution {self.distribution!r}: valid are {', '.join(METHODS)}")
        if self.nn_mode not in INPUT_MODES:
            raise ConfigError(f"nn_mode {self.nn_mode!r}: valid are {', '.join(INPUT_MODES)}")
        if self.force_axes and not self.impedance:
            raise ConfigError("force axes need the impedance filter")

    def key(self) -> tuple:
        """Everything structural (the cache-key part)."""
        return (
            self.kind,
            self.impedance,
            self.force_axes,
            self.nn_hidden,
            self.nn_mode,
            self.nn_angular,
            self.law_state,
            self.law_key,
            self.distribution,
            self.nn_ablation,
            self.nn_gravity,
        )


def _nn_template(spec: ControllerSpec, n: int) -> NNParams:
    """The NN law's parameter structure of ``spec`` (zero gains)."""
    return NNParams.template(
        n, spec.nn_hidden, spec.nn_mode, spec.nn_angular, spec.nn_ablation, spec.nn_gravity
    )


def controller_parameters(layout: Layout, robot: RobotModel, spec: ControllerSpec) -> None:
    """Add the controller's runtime parameters to ``layout``."""
    n, na = robot.n_task, robot.n_act
    _add_law_slots(layout, "traj_", TrajectoryParams.template(n))
    _add_law_slots(layout, "", DistributionParams.template(na, RANK_RTOL, spec.distribution))
    if spec.impedance:
        _add_law_slots(layout, "imp_", ImpedanceParams.template(n))
        layout.add("imp_Fd", n)
    if spec.force_axes:
        _add_law_slots(layout, "est_", EstimatorParams.template())
    if spec.kind == "pd":
        _add_law_slots(layout, "", FLPDParams.template(n))
    elif spec.kind == "nn":
        _add_law_slots(layout, "nn_", _nn_template(spec, n))
    elif spec.kind == "law":
        _add_law_slots(layout, LAW_PREFIX, spec.law_params)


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
        for k, v in estimator_initial_state(np.zeros(3), 0.0)._asdict().items():
            layout.add(f"est{i}_{k}", *(np.shape(v) or (1,)))
    if spec.kind == "nn":
        for j, (shape_v, shape_w) in enumerate(_nn_template(spec, nt).weight_shapes()):
            layout.add(f"nn{j}_V", *shape_v)
            layout.add(f"nn{j}_W", *shape_w)
    for name, rows, cols in spec.law_state:
        layout.add(LAW_STATE_PREFIX + name, rows, cols)


def signal_sizes(spec: ControllerSpec, n_task: int) -> dict[str, int]:
    """Length of every logged signal (:func:`signal_names`)."""
    sizes = {s: n_task for s in signal_names(spec)}
    if spec.kind == "nn":
        sizes["z_norm"] = 1
    if spec.kind == "law":
        sizes.update({k: n_task if v == "task" else int(v) for k, v in spec.law.signals.items()})
    return sizes


def signal_names(spec: ControllerSpec) -> list[str]:
    """Logged controller signals (``signal.<name>`` log keys), in the runner's order."""
    if spec.kind == "law":
        return [*spec.law.signals, "F_task"]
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
        self.terms = SymbolicTerms(sym)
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
        P: dict[str, SX],
        S: dict[str, SX],
        out: dict[str, SX],
    ) -> SX:
        """:func:`ccrobot.laws.estimator.estimator_update` on force axis ``i``.

        Writes the next state into ``out`` and returns the bounded estimate.
        """
        xp, pre = casadi_namespace(), f"est{i}_"
        p = _law_params(EstimatorParams.template(), P, "est_")
        state = EstimatorState(*(S[pre + k] for k in EstimatorState._fields))
        nxt = estimator_update(xp, p, state, delta, delta_dot, F)
        for k, v in nxt._asdict().items():
            out[pre + k] = SX(v)
        return stiffness_estimate(xp, nxt, p.lower_bound)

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
        """:func:`ccrobot.laws.impedance.impedance_step` for the structural force axes."""
        force = self.spec.force_axes
        p = _law_params(ImpedanceParams.template(self.n), P, "imp_")
        stiffness = ca.vertcat(*[k_hat.get(i, SX(1.0)) for i in range(self.n)]) if force else None
        xc, xc_dot, xc_ddot, nxt = impedance_step(
            casadi_namespace(),
            p,
            ImpedanceState(S["imp_z"], S["imp_held"]),
            xd,
            xd_dot,
            xd_ddot,
            F,
            force,
            P["imp_Fd"] if force else None,
            x_env,
            stiffness,
        )
        out["imp_z"], out["imp_held"] = SX(nxt.z), SX(nxt.held)
        return xc, xc_dot, xc_ddot

    def track(self, x: SX, S: dict[str, SX], out: dict[str, SX]) -> tuple[SX, SX, SX]:
        """:meth:`ConfigurationTracker.update`: ``(q, S, converged)``."""
        q, Smap, A, converged = track(
            casadi_namespace(), self.terms, S["trk_q"], S["trk_S"], S["trk_x"], x
        )
        out["trk_q"], out["trk_S"], out["trk_x"] = q, ca.densify(Smap), x
        self._A = A
        return q, Smap, converged

    def task_dynamics(self, q: SX, A: SX, Smap: SX, xdot: SX) -> tuple[SX, SX]:
        """``M̄, h̄`` at the tracked ``q``: the reduction law (:func:`ccrobot.laws.tracker.task_dynamics`)."""
        return task_dynamics(casadi_namespace(), self.terms, q, A, Smap, xdot)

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
            k_hat[i] = self.estimator(i, x[i] - x_env[i], xdot[i], F[i], P, S, out)
        if spec.impedance:
            xc, xc_dot, xc_ddot = self.impedance_filter(
                xd, xd_dot, xd_ddot, F, x_env, k_hat, P, S, out
            )
        else:
            xc, xc_dot, xc_ddot = xd, xd_dot, xd_ddot
        q, Smap, converged = self.track(x, S, out)
        J = Smap[self.act, :]
        xp = casadi_namespace()
        if spec.kind == "law":
            p_law = _law_params(spec.law_params, P, LAW_PREFIX)
            state = {name: S[LAW_STATE_PREFIX + name] for name, _, _ in spec.law_state}
            ctx = TaskContext(
                t, P["period"], x, xdot, F, xc, xc_dot, xc_ddot, q, Smap, self._A, self.terms
            )
            Ft, nxt, sig = spec.law.wrench(xp, p_law, state, ctx)
            for name, rows, cols in spec.law_state:
                out[LAW_STATE_PREFIX + name] = ca.reshape(SX(nxt[name]), rows, cols)
            res.update({k: SX(v) for k, v in sig.items()}, F_task=SX(Ft))
        elif spec.kind == "pd":
            Mbar, hbar = self.task_dynamics(q, self._A, Smap, xdot)
            pd = _law_params(FLPDParams.template(n), P, "")
            Ft, e = flpd_task_wrench(xp, pd, x, xdot, xc, xc_dot, xc_ddot, Mbar, hbar, F)
            res.update(e=e, F_task=Ft)
        else:
            tmpl = _nn_template(spec, n)
            nets = range(len(tmpl.weight_shapes()))
            weights = [(S[f"nn{j}_V"], S[f"nn{j}_W"]) for j in nets]
            p_nn = _law_params(tmpl, P, "nn_")
            Ft, nxt, sig = nn_task_force(
                xp, p_nn, weights, x, xdot, xc, xc_dot, xc_ddot, P["period"]
            )
            for j, (V, W) in zip(nets, nxt, strict=True):
                out[f"nn{j}_V"], out[f"nn{j}_W"] = V, W
            res.update(sig, F_task=Ft)
            if spec.force_axes:
                res["k_hat"] = ca.vertcat(
                    *[k_hat[i] if i in k_hat else SX(np.nan) for i in range(n)]
                )
        dist = _law_params(
            DistributionParams.template(robot.n_act, RANK_RTOL, spec.distribution), P, ""
        )
        tau, ok = distribute(xp, dist, t, J, Ft)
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
    "signal_sizes",
]
