"""The plant law (:mod:`ccrobot.laws.plant`) traced with ``SX`` into CasADi functions.

Nothing here restates physics: the stage, the acceleration, the contact
wrench and the projection are the functions of :mod:`ccrobot.laws.plant`
evaluated with the CasADi namespace on :class:`SymbolicTerms` (robot terms
of :class:`~ccrobot.symbolic.dynamics.SymbolicRobot`) and the plant's
parameter structure with its runtime fields replaced by views of the
engine's parameter vector ``p``.

Functions built (inputs and outputs named):

* ``stage_full(q, v, t, p) -> (qdd0, Z, x, xdot, Fr, Jt, dtt, residual, ok)``: the
  torque-independent stage, ``q̈ = qdd0 + Z τ`` (the measurement's
  evaluation, reused as the first RK4 stage);
* ``accel(q, v, t, tau, p) -> (qdd, ok)``: one dynamics evaluation;
* ``project(q, v, p) -> (q_new, v_new, residual, ok)``: the projection
  (:data:`~ccrobot.laws.plant.PROJECTION_ITERATIONS` conditional Newton steps,
  as in the numpy plant).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import casadi as ca
import numpy as np

from ccrobot.engine.layout import Layout
from ccrobot.laws import plant as plant_law
from ccrobot.laws.params import runtime_values, with_runtime
from ccrobot.laws.plant import (
    FAIL_ACTUATION,
    FAIL_KKT,
    FAIL_MESSAGES,
    FAIL_NONFINITE,
    FAIL_RESIDUAL,
    FAIL_SPEED,
    PROJECTION_ITERATIONS,
    PlantParams,
)
from ccrobot.laws.xp import casadi_namespace
from ccrobot.model.robot import RobotModel
from ccrobot.sim.params import plant_params
from ccrobot.symbolic.dynamics import SymbolicRobot
from ccrobot.symbolic.terms import SymbolicTerms

SX = ca.SX

#: Prefix of the plant law's slots in the engine's parameter vector.
PLANT_PREFIX = "plant."


def template_plant_params(robot: RobotModel, environment: Any = None) -> PlantParams:
    """A :class:`PlantParams` of ``robot`` with the right shapes and structure (values unused).

    ``environment``: the environment law's structure (``None``: the built-in law).
    """
    pp = plant_params(
        robot,
        None,
        friction=True,
        velocity_scale=0.01,
        mass_scale=1.0,
        disturbance=None,
        faults=None,
        saturate=True,
    )
    return pp if environment is None else dataclasses.replace(pp, environment=environment)


def plant_parameters(layout: Layout, robot: RobotModel, environment: Any = None) -> None:
    """Add the plant law's runtime fields (``plant.<field>``) and the sampling slots to ``layout``."""
    for name, a in runtime_values(template_plant_params(robot, environment)).items():
        layout.add(PLANT_PREFIX + name, *a.shape)
    nt = robot.n_task
    layout.add("h", 1)  # RK4 sub-step [s]
    layout.add("period", 1)  # control period [s]
    for ch in ("x", "xdot", "force", "x_env"):
        layout.add(f"bias_{ch}", nt)


def plant_values(params: PlantParams) -> dict[str, np.ndarray]:
    """Runtime values of ``params`` keyed by their slots in the parameter vector."""
    return {PLANT_PREFIX + k: v for k, v in runtime_values(params).items()}


def symbolic_params(template: Any, views: dict[str, Any], prefix: str) -> Any:
    """``template`` with its runtime fields replaced by the ``SX`` views ``views[prefix + name]``."""

    def convert(view: Any, shape: tuple) -> Any:
        return view[0] if len(shape) == 0 else view

    sub = {k[len(prefix) :]: v for k, v in views.items() if k.startswith(prefix)}
    return with_runtime(template, sub, convert)


def max_abs(e: SX) -> SX:
    """``max |e|`` (0 for an empty ``e``)."""
    return casadi_namespace().max_abs(e)


class SymbolicPlant:
    """The plant law's SX functions for one robot (see the module docstring).

    Attributes:
        sym: The :class:`SymbolicRobot`.
        terms: Its :class:`SymbolicTerms`.
        params_sx: The plant law's parameters as views of the symbol ``p``.
        stage_full, accel, project: The functions of the module docstring.
    """

    def __init__(
        self, robot: RobotModel, sym: SymbolicRobot, params: Layout, environment: Any = None
    ):
        self.robot = robot
        self.sym = sym
        self.params = params
        self.terms = SymbolicTerms(sym)
        self.n, self.na, self.nt, self.nc = (
            robot.n_tree,
            robot.n_act,
            robot.n_task,
            robot.n_constraint_rows,
        )
        self.act = [int(i) for i in robot.actuated_index]
        self.p = SX.sym("p", params.size)
        self.P = params.sx(self.p)
        self.params_sx: PlantParams = symbolic_params(
            template_plant_params(robot, environment), self.P, PLANT_PREFIX
        )
        self.t = SX.sym("t")
        self.tau = SX.sym("tau", self.na)
        self.stage_full = self._stage_function(full=True)
        self.accel = self._stage_function(full=False)
        self.project = self._project_function()

    def env_pose(self, x: SX) -> SX:
        """The environment pose reported to the controller (the law's)."""
        return self.params_sx.environment.pose(casadi_namespace(), x)

    def _stage_function(self, full: bool) -> ca.Function:
        xp = casadi_namespace()
        sym, pp = self.sym, self.params_sx
        q, v, t = sym.q, sym.v, self.t
        st = plant_law.stage(xp, self.terms, pp, t, q, v)
        if full:
            qdd0 = plant_law.free_acceleration(xp, st)
            Z = plant_law.actuator_map(xp, pp, st, self.n)
            residual = self.terms.loop_mismatch(q)
            outs = [qdd0, Z, st.x, st.xdot, st.Fr, st.Jt, st.dt, residual, st.ok]
            names = ["qdd0", "Z", "x", "xdot", "Fr", "Jt", "dtt", "residual", "ok"]
            return ca.Function(
                "stage_full",
                [q, v, t, self.p],
                [ca.densify(SX(o)) for o in outs],
                ["q", "v", "t", "p"],
                names,
                {"cse": True},
            )
        qdd, _ = plant_law.acceleration(xp, pp, st, self.tau, self.n)
        return ca.Function(
            "accel",
            [q, v, t, self.tau, self.p],
            [ca.densify(qdd), SX(st.ok)],
            ["q", "v", "t", "tau", "p"],
            ["qdd", "ok"],
            {"cse": True},
        )

    def _project_function(self) -> ca.Function:
        xp = casadi_namespace()
        q0, v = self.sym.q, self.sym.v
        q, vn, res, ok = plant_law.project(xp, self.terms, self.params_sx, q0, v)
        return ca.Function(
            "project",
            [q0, v, self.p],
            [ca.densify(SX(q)), ca.densify(SX(vn)), SX(res), SX(ok)],
            ["q", "v", "p"],
            ["q_new", "v_new", "residual", "ok"],
            {"cse": True},
        )


__all__ = [
    "FAIL_ACTUATION",
    "FAIL_KKT",
    "FAIL_MESSAGES",
    "FAIL_NONFINITE",
    "FAIL_RESIDUAL",
    "FAIL_SPEED",
    "PLANT_PREFIX",
    "PROJECTION_ITERATIONS",
    "SymbolicPlant",
    "max_abs",
    "plant_parameters",
    "plant_values",
    "symbolic_params",
    "template_plant_params",
]
