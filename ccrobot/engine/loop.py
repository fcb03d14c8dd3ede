"""The fused closed loop: one CasADi function per control tick, compiled to C.

Architecture
------------
One **tick** is the MX function

.. math:: (s_{k+1},\\ \\text{row}_k) = \\text{tick}(s_k, p)

with ``s`` the whole closed-loop state (plant ``q, v, t``, held torque,
controller state: tracked ``q``, ``S``, filter deviation and held flags,
estimator states, NN weights; metric accumulators; failure code and tick)
and ``p`` every runtime parameter (mass scale, friction, environment,
disturbance, effort limits, faults, gains, trajectory, filter ``Φ, Γ``,
estimator discretization, metric window...). Layouts of both vectors:
:class:`~ccrobot.engine.layout.Layout` (``Engine.S``, ``Engine.P``, and
``Engine.R`` for the log row). Its body calls SX functions generated from
:class:`~ccrobot.symbolic.dynamics.SymbolicRobot`:

``stage_full`` (the measurement's dynamics evaluation at ``(q, v, t)``,
reused as the first RK4 stage: ``q̈ = qdd0 + Z τ``) → ``pre``
(measurement, controller, faults, saturation) → three ``accel`` (RK4
stages 2-4) → ``project`` → ``check`` (failure code) per sub-step →
``post`` (next state, metric sums, log row). The actuation condition
number is evaluated every ``singularity_every`` ticks in a short-circuit
branch. Each SX function appears once in the generated C file and is
called from the tick (compact, I-cache friendly code; ~3 s to compile).

Batches: :meth:`Engine.batch_function` nests unrolled calls of the tick
(≤ 10 per level: 1000 = 10·10·10) with ``p`` passed by reference —
the same recursion as ``casadi.Function.mapaccum`` (whose ``base`` is 10),
but ``mapaccum`` maps every non-accumulated input, so ``p`` would be
repeated for every tick (mode ``"mapaccum"`` builds that variant for
comparison). ``fold`` returns the final state only (metrics-only runs),
``map`` also the ``(row, batch)`` log block. All variants are compiled
with :func:`ccrobot.symbolic.codegen.compile_function` (on-disk cache keyed
by the function, the model, the CPU and the compiler) and called through
:class:`~ccrobot.symbolic.codegen.FastCall`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import warnings
from dataclasses import dataclass, field
from typing import Any

import casadi as ca

from ccrobot.engine.controller import (
    ControllerSpec,
    SymbolicController,
    controller_parameters,
    controller_state,
    signal_names,
    signal_sizes,
)
from ccrobot.engine.layout import Layout
from ccrobot.engine.plant import (
    FAIL_ACTUATION,
    PLANT_PREFIX,
    SymbolicPlant,
    plant_parameters,
    symbolic_params,
    template_plant_params,
)
from ccrobot.errors import ConfigError
from ccrobot.laws import plant as plant_law
from ccrobot.laws.actuation import applied_torque, clip_to_limit
from ccrobot.laws.integrator import rk4_step
from ccrobot.laws.metrics import MetricParams, accumulate, accumulator_names, actuation_condition
from ccrobot.laws.params import runtime_values
from ccrobot.laws.tracker import has_idle, velocity_map
from ccrobot.laws.xp import casadi_namespace
from ccrobot.model.robot import RobotModel
from ccrobot.symbolic.codegen import CompileResult, FastCall, compile_function_info
from ccrobot.symbolic.dynamics import SymbolicRobot

SX, MX = ca.SX, ca.MX

#: Compiler flags of the engine library (``-O2``; ``-fno-math-errno`` lets sqrt inline).
ENGINE_FLAGS: tuple[str, ...] = ("-O2", "-march=native", "-fno-math-errno", "-fPIC", "-shared")

#: Environment variable choosing the optimization level of the engine library.
OPT_ENV = "CCROBOT_COMPILE_OPT"
#: Its valid values (``-O0`` compiles ~3x faster and runs several times slower: test suites).
OPT_LEVELS = ("-O0", "-O1", "-O2", "-O3")


def engine_flags() -> tuple[str, ...]:
    """:data:`ENGINE_FLAGS` with the optimization level of ``CCROBOT_COMPILE_OPT`` (default ``-O2``).

    The flags are part of the compile cache key. An invalid value is reported
    once on stderr and ignored.
    """
    import os

    opt = os.environ.get(OPT_ENV, "").strip()
    if not opt:
        return ENGINE_FLAGS
    if opt not in OPT_LEVELS:
        if opt not in _warned_opt:
            _warned_opt.add(opt)
            import sys

            print(
                f"warning: {OPT_ENV}={opt!r} is not one of {', '.join(OPT_LEVELS)}; using -O2",
                file=sys.stderr,
            )
        return ENGINE_FLAGS
    return (opt, *ENGINE_FLAGS[1:])


_warned_opt: set[str] = set()

#: Largest number of RK4 sub-steps per tick unrolled in the tick (more run as a loop).
UNROLL_SUBSTEPS = 4

#: Prefix of the metrics law's slots in the parameter vector.
METRICS_PREFIX = "metrics."

#: Bump when the generated engine changes meaning (part of the cache key).
ENGINE_FORMAT = "ccrobot-engine-1"


@dataclass(frozen=True)
class EngineSpec:
    """Everything structural about a compiled engine (changing it recompiles).

    Attributes:
        controller: Controller structure.
        substeps: RK4 sub-steps per control tick.
        singularity_every: Ticks between actuation condition checks.
        environment: The environment law's parameter structure the plant is
            traced with (values unused; ``None``: the built-in spring-damper
            and wall law, whose kinds share one compiled engine).
        environment_key: Cache-key text of ``environment`` (its law's code
            and structure).
    """

    controller: ControllerSpec
    substeps: int = 1
    singularity_every: int = 20
    environment: Any = field(default=None, compare=False)
    environment_key: str = ""

    def key(self) -> str:
        return repr(
            (self.controller.key(), self.substeps, self.singularity_every, self.environment_key)
        )


def cpu_key() -> str:
    """The CPU the library is built for (``-march=native`` makes the binary CPU specific)."""
    import platform

    info = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.startswith(("model name", "flags", "Features", "CPU part")):
                    info += line.strip() + ";"
                    if info.count(";") >= 2:
                        break
    except OSError:
        pass
    raw = f"{platform.machine()} {platform.processor()} {info}"
    return "cpu=" + hashlib.sha256(raw.encode()).hexdigest()[:16]


def robot_key(robot: RobotModel) -> str:
    """Cache-key text of a robot (URDF digest; the engine takes the mass scale at runtime)."""
    h = hashlib.sha256(robot.description.xml.encode("utf-8")).hexdigest()
    return f"robot={robot.name} urdf={h}"


def _elements(v: Any) -> list[Any]:
    return [v[i] for i in range(v.numel())]


class Engine:
    """The compiled closed loop of one robot and one :class:`EngineSpec`.

    Build with :func:`get_engine` (cached per process). Attributes ``P``,
    ``S`` and ``R`` are the layouts of the parameter vector, the state and
    the log row.
    """

    def __init__(self, robot: RobotModel, spec: EngineSpec):
        if robot.n_constraint_rows + robot.n_task != robot.n_tree:
            raise ConfigError(
                f"{robot.name}: the compiled engine needs a square [Jc; Jt] (n_c + n_task = n_tree)"
            )
        if robot.n_task not in (2, 3):
            raise ConfigError(f"{robot.name}: the compiled engine supports 2 or 3 task coordinates")
        self.robot = robot
        self.spec = spec
        n, na, nt = robot.n_tree, robot.n_act, robot.n_task
        self.sym = SymbolicRobot(robot)
        P = Layout("params")
        plant_parameters(P, robot, spec.environment)
        controller_parameters(P, robot, spec.controller)
        #: The metrics law's parameter structure (shapes and structure; values packed per run).
        self.metric_template = MetricParams.for_task(
            robot.task_coordinates, spec.controller.force_axes, (0.0, 0.0), 0.0
        )
        for name, a in runtime_values(self.metric_template).items():
            P.add(METRICS_PREFIX + name, *a.shape)
        P.add("char_length", 1)
        self.P = P
        S = Layout("state")
        S.add("q", n)
        S.add("v", n)
        S.add("t", 1)  # plant time (accumulated like Plant.t)
        S.add("tau_prev", na)  # torque held by the last step
        S.add("k", 1)  # tick index
        S.add("fail", 1)
        S.add("fail_k", 1)
        controller_state(S, robot, spec.controller)
        for k in (
            "sat",
            "max_res",
            "max_tau",
            "max_proj_res",
            "max_cond",
            "sing_n",
            "sing_t",
            "sing_c",
            "unconverged",
            *(f"m_{a}" for a in accumulator_names(self.metric_template)),
        ):
            S.add(k, 1)
        self.S = S
        R = Layout("row")
        R.add("q", n)
        for k in ("x", "xdot", "xd", "xc", "x_env", "F", "F_meas"):
            R.add(k, nt)
        R.add("tau_cmd", na)
        R.add("tau_applied", na)
        R.add("residual", 1)
        self.signals = signal_names(spec.controller)
        sizes = signal_sizes(spec.controller, nt)
        for s in self.signals:
            R.add(f"signal.{s}", sizes[s])
        self.R = R
        self.plant = SymbolicPlant(robot, self.sym, P, spec.environment)
        self.controller = SymbolicController(robot, self.sym, spec.controller, P, S)
        self.cond_fn = self._cond_function()
        self.pre_fn, self.carry = self._pre_function()
        self.post_fn = self._post_function()
        self.check_fn = self._check_function()
        self._loop_fn: ca.Function | None = None  # the sub-step loop, built on first use
        self.tick = self._tick_function()
        self.key_extra = f"{ENGINE_FORMAT} {cpu_key()} {robot_key(robot)} {spec.key()} {P.describe()} {S.describe()} {R.describe()}"
        self._compiled: dict[str, CompileResult] = {}
        #: Warnings of the compilations not yet reported (the VM fallback notice).
        self.compile_warnings: list[str] = []

    # ------------------------------------------------------------------ SX pieces
    def _cond_function(self) -> ca.Function:
        """Actuation condition number at ``q`` (:func:`ccrobot.laws.metrics.actuation_condition`)."""
        sym, robot = self.sym, self.robot
        xp = casadi_namespace()
        p = self.plant.p
        Pd = self.P.sx(p)
        _, _, A = self.plant.terms.kinematics(sym.q)
        idle = has_idle(sym.n_tree, sym.n_c, sym.n_task)
        M = self.plant.terms.mass_matrix(sym.q) if idle else None
        S = velocity_map(xp, A, sym.n_tree, sym.n_c, sym.n_task, M)
        J = xp.take(S, [int(i) for i in robot.actuated_index])
        cond = actuation_condition(xp, J, self.metric_template.angle_axes, Pd["char_length"])
        return ca.Function(
            "actuation_condition", [sym.q, p], [cond], ["q", "p"], ["cond"], {"cse": True}
        )

    def _pre_function(self) -> tuple[ca.Function, Layout]:
        """Measurement, controller, faults and saturation at the start of a tick."""
        p = self.plant.p
        Pd = self.P.sx(p)
        s = SX.sym("s", self.S.size)
        Sd = self.S.sx(s)
        st_in = [
            SX.sym(nm, *self.plant.stage_full.sparsity_out(i).shape)
            for i, nm in enumerate(self.plant.stage_full.name_out())
        ]
        st = dict(zip(self.plant.stage_full.name_out(), st_in, strict=True))
        # measurement (Plant.measure with the torque held by the last step)
        xp = casadi_namespace()
        pp = self.plant.params_sx
        qdd_prev = plant_law.mapped_acceleration(xp, st["qdd0"], st["Z"], Sd["tau_prev"])
        F_true = plant_law.contact_wrench_of(xp, pp, st["Jt"], st["dtt"], st["Fr"], qdd_prev)
        x_env_true = self.plant.env_pose(st["x"])
        xm = st["x"] + Pd["bias_x"]
        xdm = st["xdot"] + Pd["bias_xdot"]
        Fm = F_true + Pd["bias_force"]
        xem = x_env_true + Pd["bias_x_env"]
        t_ctrl = Sd["k"] * Pd["period"]
        law = self.controller.build(xm, xdm, Fm, xem, t_ctrl, Pd, Sd)
        tau_cmd = law["tau"]
        # what the plant integrates: faults, then saturation (reduced limits last)
        tau_app, clipped = applied_torque(xp, pp.actuation, Sd["t"], tau_cmd)
        carry = Layout("carry")
        parts: dict[str, Any] = {}

        def put(name: str, e: Any) -> None:
            e = ca.densify(SX(e))
            carry.add(name, *e.shape)
            parts[name] = e

        put("tau_cmd", tau_cmd)
        put("tau_app", tau_app)
        put("sat", clipped)
        put("F_true", F_true)
        put("F_meas", Fm)
        put("x_env", xem)
        put("xd", law["xd"])
        put("xc", law["xc"])
        put("ok", law["ok"])
        put("converged", law["converged"])
        for sig in self.signals:
            put(f"signal.{sig}", law[sig])
        for key, slot in self.S.slots.items():
            if f"state:{key}" in law:
                put(f"cs.{key}", ca.reshape(law[f"state:{key}"], slot.rows, slot.cols))
        f = ca.Function(
            "pre",
            [s, p, *st_in],
            [carry.assemble(parts)],
            ["s", "p", *[f"st_{n}" for n in st]],
            ["carry"],
            {"cse": True},
        )
        return f, carry

    def _check_function(self) -> ca.Function:
        """Failure code of one sub-step (:func:`ccrobot.laws.plant.failure_code`)."""
        n = self.robot.n_tree
        q_rk, v_rk, q_new, v_new = (SX.sym(nm, n) for nm in ("q_rk", "v_rk", "q_new", "v_new"))
        res, ok, fail = SX.sym("res"), SX.sym("ok"), SX.sym("fail")
        out = plant_law.failure_code(casadi_namespace(), q_rk, v_rk, v_new, res, ok, fail)
        return ca.Function(
            "check",
            [q_rk, v_rk, q_new, v_new, res, ok, fail],
            [out],
            ["q_rk", "v_rk", "q_new", "v_new", "res", "ok", "fail"],
            ["fail_out"],
        )

    def _post_function(self) -> ca.Function:
        """Next state (metric accumulators, failure code) and the log row."""
        robot, S, C, Pl = self.robot, self.S, self.carry, self.P
        n, nt = robot.n_tree, robot.n_task
        p = self.plant.p
        Pd = Pl.sx(p)
        s = SX.sym("s", S.size)
        Sd = S.sx(s)
        cv = SX.sym("carry", C.size)
        Cd = C.sx(cv)
        q_new, v_new = SX.sym("q_new", n), SX.sym("v_new", n)
        x, xdot, residual = SX.sym("x", nt), SX.sym("xdot", nt), SX.sym("residual")
        fail_plant, proj_res, cond = SX.sym("fail_plant"), SX.sym("proj_res"), SX.sym("cond")
        k = Sd["k"]
        t = k * Pd["period"]
        ctrl_fail = Cd["ok"] < 0.5
        fail_prev = Sd["fail"]
        alive = fail_prev < 0.5
        fail_now = ca.if_else(alive, ca.if_else(ctrl_fail, FAIL_ACTUATION, fail_plant), fail_prev)
        # a row counts when the run was alive and the controller produced a torque (runner semantics)
        logged = ca.logic_and(alive, ca.logic_not(ctrl_fail))
        xc, xd = Cd["xc"], Cd["xd"]
        xp = casadi_namespace()
        mp = symbolic_params(self.metric_template, Pd, METRICS_PREFIX)
        acc_next = accumulate(
            xp,
            mp,
            {a: Sd[f"m_{a}"] for a in accumulator_names(mp)},
            t,
            x,
            xc,
            xd,
            Cd["F_true"],
            logged,
        )
        nxt: dict[str, Any] = {}
        for key in S.slots:
            nxt[key] = Sd[key]
        nxt["q"], nxt["v"] = q_new, v_new
        nxt["t"] = Sd["t"] + Pd["period"]
        nxt["tau_prev"] = Cd["tau_app"]
        nxt["k"] = k + 1
        nxt["fail"] = fail_now
        nxt["fail_k"] = ca.if_else(ca.logic_and(alive, fail_now > 0), k, Sd["fail_k"])
        for key in S.slots:
            if f"cs.{key}" in C:
                nxt[key] = Cd[f"cs.{key}"]

        def acc(name: str, val: Any, cond_: Any) -> None:
            nxt[name] = ca.if_else(cond_, Sd[name] + val, Sd[name])

        def accmax(name: str, val: Any, cond_: Any = logged) -> None:
            nxt[name] = ca.if_else(cond_, ca.fmax(Sd[name], val), Sd[name])

        acc("sat", Cd["sat"], logged)
        accmax("max_res", residual)
        accmax("max_tau", casadi_namespace().max_abs(Cd["tau_app"]))
        accmax("max_proj_res", proj_res)
        every = float(self.spec.singularity_every)
        check = ca.logic_and(logged, ca.fmod(k, every) == 0)
        accmax("max_cond", cond, check)
        warn = ca.logic_and(check, ca.logic_not(cond < 100.0))
        first = ca.logic_and(warn, Sd["sing_n"] < 0.5)
        nxt["sing_t"] = ca.if_else(first, t, Sd["sing_t"])
        nxt["sing_c"] = ca.if_else(first, cond, Sd["sing_c"])
        acc("sing_n", SX(1), warn)
        acc("unconverged", ca.if_else(Cd["converged"] > 0.5, 0, 1), logged)
        for a in accumulator_names(mp):
            nxt[f"m_{a}"] = acc_next[a]
        row = {
            "q": Sd["q"],
            "x": x,
            "xdot": xdot,
            "xd": xd,
            "xc": xc,
            "x_env": Cd["x_env"],
            "F": Cd["F_true"],
            "F_meas": Cd["F_meas"],
            "tau_cmd": Cd["tau_cmd"],
            "tau_applied": Cd["tau_app"],
            "residual": residual,
        }
        for sig in self.signals:
            row[f"signal.{sig}"] = Cd[f"signal.{sig}"]
        inputs = [s, p, cv, q_new, v_new, x, xdot, residual, fail_plant, proj_res, cond]
        names = [
            "s",
            "p",
            "carry",
            "q_new",
            "v_new",
            "x",
            "xdot",
            "residual",
            "fail_plant",
            "proj_res",
            "cond",
        ]
        return ca.Function(
            "post",
            inputs,
            [S.assemble(nxt), self.R.assemble(row)],
            names,
            ["s_next", "row"],
            {"cse": True},
        )

    # ------------------------------------------------------------------ tick
    def _rk4_substep(
        self, q: Any, v: Any, ti: Any, h: Any, tau: Any, p: Any, a1: Any, ok: Any, fail: Any
    ):
        """One RK4 sub-step from the first-stage acceleration ``a1``, then projection and checks.

        Returns ``(q_new, v_new, projection residual, fail)`` (the numpy plant's
        ``_rk4`` + ``_project`` in the same order).
        """
        plant = self.plant

        def accel(qi: Any, vi: Any, tt: Any) -> tuple[Any, Any, None]:
            o = plant.accel(q=qi, v=vi, t=tt, tau=tau, p=p)
            return o["qdd"], o["ok"], None

        q_rk, v_rk, okall, _ = rk4_step(accel, q, v, ti, h, (a1, ok, None))
        pr = plant.project(q=q_rk, v=v_rk, p=p)
        okall = okall * pr["ok"]
        fail = self.check_fn(q_rk, v_rk, pr["q_new"], pr["v_new"], pr["residual"], okall, fail)
        return pr["q_new"], pr["v_new"], pr["residual"], fail

    def _substeps(
        self, q: Any, v: Any, t0: Any, h: Any, tau: Any, p: Any, a1: Any, ok: Any
    ) -> tuple[Any, Any, Any, Any]:
        """All RK4 sub-steps of one control period; the first starts from ``a1`` (stage reuse).

        Returns ``(q, v, max projection residual, fail)``. Up to
        :data:`UNROLL_SUBSTEPS` sub-steps are unrolled; more (a stiff plant:
        hundreds of µs-steps per tick) run as a ``mapaccum`` loop over one
        sub-step function, so the generated code stays small whatever the
        count. The sub-step time is ``t0 + i h`` in both (as in the numpy plant).
        """
        nsub = self.spec.substeps
        q, v, res, fail = self._rk4_substep(q, v, t0, h, tau, p, a1, ok, MX(0))
        proj_res: Any = res
        if nsub <= UNROLL_SUBSTEPS:
            for i in range(1, nsub):
                ti = t0 + i * h
                o = self.plant.accel(q=q, v=v, t=ti, tau=tau, p=p)
                q, v, res, fail = self._rk4_substep(q, v, ti, h, tau, p, o["qdd"], o["ok"], fail)
                proj_res = ca.fmax(proj_res, res)
            return q, v, proj_res, fail
        acc = ca.vertcat(q, v, MX(1), fail, proj_res, t0, h, tau, p)
        out = self._substep_loop()(acc)
        n = self.robot.n_tree
        return out[:n], out[n : 2 * n], out[2 * n + 2], out[2 * n + 1]

    def _substep_loop(self) -> ca.Function:
        """``mapaccum`` of one later sub-step over ``substeps − 1`` iterations (see :meth:`_substeps`)."""
        if self._loop_fn is not None:
            return self._loop_fn
        n, na, npar = self.robot.n_tree, self.robot.n_act, self.P.size
        acc = MX.sym("acc", 2 * n + 5 + na + npar)
        q, v, i = acc[:n], acc[n : 2 * n], acc[2 * n]
        fail, proj_res, t0, h = acc[2 * n + 1], acc[2 * n + 2], acc[2 * n + 3], acc[2 * n + 4]
        tau, p = acc[2 * n + 5 : 2 * n + 5 + na], acc[2 * n + 5 + na :]
        ti = t0 + i * h
        o = self.plant.accel(q=q, v=v, t=ti, tau=tau, p=p)
        q2, v2, res, fail2 = self._rk4_substep(q, v, ti, h, tau, p, o["qdd"], o["ok"], fail)
        nxt = ca.vertcat(q2, v2, i + 1, fail2, ca.fmax(proj_res, res), acc[2 * n + 3 :])
        step = ca.Function("ccrobot_substep", [acc], [nxt], ["acc"], ["acc_next"])
        self._loop_fn = step.fold(self.spec.substeps - 1)
        return self._loop_fn

    def _tick_function(self) -> ca.Function:
        plant, S, Pl = self.plant, self.S, self.P
        s = MX.sym("s", S.size)
        p = MX.sym("p", Pl.size)
        Sd, Pd = S.sx(s), Pl.sx(p)
        q, v, t0 = Sd["q"], Sd["v"], Sd["t"]
        st: Any = plant.stage_full(q=q, v=v, t=t0, p=p)
        names = plant.stage_full.name_out()
        carry = self.pre_fn(s, p, *[st[nm] for nm in names])
        Cd = self.carry.sx(carry)
        tau = Cd["tau_app"]
        a1 = plant_law.mapped_acceleration(casadi_namespace(), st["qdd0"], st["Z"], tau)
        q, v, proj_res, fail = self._substeps(q, v, t0, Pd["h"], tau, p, a1, st["ok"])
        every = float(self.spec.singularity_every)
        cond = ca.if_else(ca.fmod(Sd["k"], every) == 0, self.cond_fn(Sd["q"], p), 0, True)
        s_next, row = self.post_fn(
            s, p, carry, q, v, st["x"], st["xdot"], st["residual"], fail, proj_res, cond
        )
        return ca.Function("ccrobot_tick", [s, p], [s_next, row], ["s", "p"], ["s_next", "row"])

    def plant_function(self) -> ca.Function:
        """The plant alone over one control period: ``(y, tau, p) -> (y_next, residual, fail)``.

        ``y = [q; v; t]``; the same stage, RK4 sub-steps, projection and
        checks as in the tick, with the torque given (no controller, no
        faults; saturated at the effort limit). For benchmarks and for plant
        accuracy comparisons.
        """
        plant, n = self.plant, self.robot.n_tree
        y = MX.sym("y", 2 * n + 1)
        tau_in = MX.sym("tau", self.robot.n_act)
        p = MX.sym("p", self.P.size)
        Pd = self.P.sx(p)
        q, v, t0 = y[:n], y[n : 2 * n], y[2 * n]
        pp = symbolic_params(
            template_plant_params(self.robot, self.spec.environment), Pd, PLANT_PREFIX
        )
        tau = clip_to_limit(casadi_namespace(), pp.actuation, tau_in)
        st = plant.stage_full(q=q, v=v, t=t0, p=p)
        a1 = plant_law.mapped_acceleration(casadi_namespace(), st["qdd0"], st["Z"], tau)
        q, v, proj_res, fail = self._substeps(q, v, t0, Pd["h"], tau, p, a1, st["ok"])
        y_next = ca.vertcat(q, v, t0 + Pd["period"])
        return ca.Function(
            "ccrobot_plant",
            [y, tau_in, p],
            [y_next, proj_res, fail],
            ["y", "tau", "p"],
            ["y_next", "residual", "fail"],
        )

    # ------------------------------------------------------------------ compiled variants
    def batch_function(self, batch: int, rows: bool) -> ca.Function:
        """``batch`` ticks per call: nested unrolled calls of the tick (≤ 10 per level).

        ``p`` is passed by reference to every tick (no per-tick copies, unlike
        ``mapaccum`` with a mapped parameter input). With ``rows`` the log rows
        come back as a ``(row, batch)`` matrix.
        """
        if batch < 1:
            raise ConfigError(f"batch must be >= 1, got {batch}")
        factors = []
        b = batch
        while b > 1:
            d = next((d for d in (10, 9, 8, 7, 6, 5, 4, 3, 2) if b % d == 0), b)
            factors.append(d)
            b //= d
        f = self.tick
        size = 1
        for m in factors:
            s = MX.sym("s", self.S.size)
            p = MX.sym("p", self.P.size)
            st = s
            parts = []
            for _ in range(m):
                o = f.call([st, p])
                st = o[0]
                if rows:
                    parts.append(o[1])
            size *= m
            if rows:
                f = ca.Function(
                    f"ccrobot_map{size}",
                    [s, p],
                    [st, ca.horzcat(*parts)],
                    ["s", "p"],
                    ["s_next", "rows"],
                )
            else:
                f = ca.Function(f"ccrobot_fold{size}", [s, p], [st], ["s", "p"], ["s_next"])
        return f

    def compiled(self, mode: str = "tick", batch: int = 1) -> CompileResult:
        """Compiled ``tick`` (``mode="tick"``), ``fold`` (metrics only) or ``map`` (log rows) over ``batch`` ticks."""
        key = f"{mode}:{batch}"
        if key in self._compiled:
            return dataclasses.replace(
                self._compiled[key], status="hit", reason="loaded in this process"
            )
        if mode == "plant":
            f = self.plant_function()
        elif mode == "tick" or batch == 1:
            f = self.tick
        elif mode in ("fold", "map"):
            f = self.batch_function(batch, rows=mode == "map")
        elif mode == "mapaccum":
            # casadi's own construction; p is a mapped input, so it is repeated per tick
            s, p = self.tick.mx_in(0), self.tick.mx_in(1)
            states, rows = self.tick.mapaccum(f"ccrobot_mapaccum{batch}", batch)(
                s, ca.repmat(p, 1, batch)
            )
            f = ca.Function(
                f"ccrobot_mapaccum{batch}",
                [s, p],
                [states[:, -1], rows],
                ["s", "p"],
                ["s_next", "rows"],
            )
        else:
            raise ConfigError(
                f"mode {mode!r}: valid are 'tick', 'fold', 'map', 'mapaccum', 'plant'"
            )
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            info = compile_function_info(f, self.key_extra, flags=engine_flags())
        self.compile_warnings.extend(str(w.message) for w in caught)
        self._compiled[key] = info
        return info

    def caller(self, mode: str = "tick", batch: int = 1) -> FastCall:
        """A :class:`FastCall` of :meth:`compiled` (inputs ``s``, ``p``)."""
        return FastCall(self.compiled(mode, batch).function)


_ENGINES: dict[tuple[str, str], Engine] = {}


def get_engine(robot: RobotModel, spec: EngineSpec) -> Engine:
    """The :class:`Engine` of ``robot`` and ``spec`` (built once per process)."""
    key = (robot_key(robot), spec.key())
    eng = _ENGINES.get(key)
    if eng is None:
        eng = Engine(robot, spec)
        _ENGINES[key] = eng
    return eng


def clear_engines() -> None:
    """Forget the engines built in this process (the next :func:`get_engine` rebuilds and reloads)."""
    _ENGINES.clear()


__all__ = [
    "ENGINE_FLAGS",
    "OPT_ENV",
    "engine_flags",
    "Engine",
    "EngineSpec",
    "clear_engines",
    "cpu_key",
    "get_engine",
    "robot_key",
]
