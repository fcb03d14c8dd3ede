"""Run a scenario on the compiled engine: same log keys and metrics as the numpy runner.

The scenario side of :mod:`ccrobot.engine`: the engine traces and compiles
the loop and knows no scenario; this module reads the scenario schema, builds
the plant and controller objects and packs them into the engine's vectors
(reached through :func:`ccrobot.experiments.run` with ``engine="compiled"``).

:func:`run_scenario_compiled` mirrors
:func:`ccrobot.experiments.runner.run_scenario`: the scenario is built with
:mod:`ccrobot.experiments.build` (the numpy plant and controller objects
give the initial state, the sub-step, the filter matrices, ...), the
runtime parameter vector is packed from them, and the compiled tick runs
the loop. Scenarios using a feature the engine does not implement (sensor
noise, sensor dropout, a redundancy preload, non-square closed chains) fall
back to the numpy engine with a one-line notice on stderr
(:func:`unsupported_features`).

Modes: ``log=True`` calls the compiled ``map`` batch (:data:`LOG_BATCH`
ticks per call, :meth:`ccrobot.engine.loop.Engine.batch_function`) and
fills the log from the returned rows; ``log=False`` (metrics only) calls the
``fold`` batch (:data:`FOLD_BATCH` ticks) and reads the metric sums from the
state. The remainder of a run goes tick by tick; ``batch=1`` forces one call
per tick. Sweeps change runtime parameters with :meth:`Prepared.with_params`
(no recompilation).

Fixed Newton steps (projection, ``q(x)`` tracker) reproduce the numpy
engine's "iterate to 1e-12" whenever that converges within them; when they
do not (violent motion), a one-line notice says so and the provenance counts
the ticks. In a closed loop that amplifies rounding (e.g. ``actuator_failure``
after the fault, where the torques chatter tick to tick) the two engines agree
only as long as the amplified rounding stays small (1e-14 m at the fault,
1e-6 m 1.3 s later): this is the loop's own sensitivity, not an engine
difference.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.control.registry import get_controller_type
from ccrobot.engine.controller import LAW_PREFIX, LAW_STATE_PREFIX, ControllerSpec
from ccrobot.engine.loop import METRICS_PREFIX, Engine, EngineSpec, get_engine
from ccrobot.engine.plant import FAIL_MESSAGES, plant_values
from ccrobot.errors import ConfigError
from ccrobot.experiments.build import (
    robots_for,
)
from ccrobot.experiments.config import ScenarioConfig, vector
from ccrobot.experiments.runner import (
    LOG_CHANNELS,
    LOG_FORMAT_VERSION,
    SINGULARITY_CHECK_EVERY,
    SINGULARITY_WARNING_CONDITION,
    RunResult,
    compute_metrics,
    energy_drift,
    kinetic_energy,
    metric_params,
    provenance,
    run_scenario,
)
from ccrobot.laws.distribution import DistributionParams
from ccrobot.laws.environment import EnvironmentParams
from ccrobot.laws.metrics import accumulator_names, finish
from ccrobot.laws.params import runtime_values, structural_key
from ccrobot.model.robot import RANK_RTOL, RobotModel
from ccrobot.sim.plant import NEWTON_TOLERANCE
from ccrobot.symbolic.codegen import FastCall

#: Ticks per compiled call in the full-log mode.
LOG_BATCH = 100
#: Ticks per compiled call in the metrics-only mode.
FOLD_BATCH = 1000


def unsupported_features(cfg: ScenarioConfig, robot: RobotModel | None = None) -> list[str]:
    """Features of ``cfg`` the compiled engine does not implement (empty: it runs compiled)."""
    out = []
    for key in (
        "sensors.position_noise_std",
        "sensors.velocity_noise_std",
        "sensors.force_noise_std",
    ):
        if cfg[key] > 0:
            out.append(f"sensor noise ({key})")
    if _has(cfg, "sensors.dropout_duration") and cfg["sensors.dropout_duration"] > 0:
        out.append("sensor dropout")
    if cfg["redundancy.preload"] != 0:
        out.append("redundancy.preload")
    if (
        _has(cfg, "faults.kind")
        and cfg["faults.kind"] == "locked"
        and cfg["faults.actuators"] != []
    ):
        out.append("faults.kind = 'locked'")
    if _has(cfg, "log.constraint_forces") and cfg["log.constraint_forces"]:
        out.append("log.constraint_forces")
    if _has(cfg, "faults.actuators"):
        acts = (
            cfg["faults.actuators"]
            if isinstance(cfg["faults.actuators"], list)
            else [cfg["faults.actuators"]]
        )
        if len(set(acts)) != len(acts):
            out.append("repeated faults.actuators")
    if robot is not None:
        if robot.n_constraint_rows + robot.n_task != robot.n_tree or robot.n_task not in (2, 3):
            out.append(
                f"robot {robot.name} (the engine needs a square [Jc; Jt] and 2 or 3 task coordinates)"
            )
    ct = get_controller_type(cfg["controller.type"])
    if ct.engine == "numpy":
        out.append(f"controller.type = {ct.name!r} (no traceable law)")
    return out


def _has(cfg: ScenarioConfig, key: str) -> bool:
    return key in cfg.values


# ---------------------------------------------------------------------------- preparation
@dataclass
class Prepared:
    """A scenario ready for the compiled engine.

    Attributes:
        engine: The engine (structure).
        params: Runtime parameter vector ``p``.
        state: Initial state ``s₀``.
        n_ticks: Control ticks of the run.
        period: Control period [s].
        plant: The numpy plant (initial state set; used for the energy of passive runs).
        robot: Nominal model.
        force_axes, fd: Force-controlled axes and desired forces (metrics).
        energy0: ``plant.energy()`` at the start.
        trajectory: The desired trajectory.
    """

    engine: Engine
    params: np.ndarray
    state: np.ndarray
    n_ticks: int
    period: float
    plant: Any
    robot: RobotModel
    force_axes: list[int]
    fd: np.ndarray
    energy0: float
    trajectory: Any

    def with_params(self, values: dict[str, Any] | None = None, **more: Any) -> Prepared:
        """A copy with runtime parameters replaced by slot name (no recompilation).

        Example: ``prep.with_params({"plant.environment.Ke": np.diag([20, 10, 10])}, nn_Kv=[12, 12, 12])``.
        Slots are those of ``engine.P`` (``engine.P.slots``); matrices as (n, n).
        Quantities derived from others (the filter's ``imp_Phi``/``imp_Gamma``
        from ``imp_Md/Bd/Kd``, the sub-step from the stiffness) are not
        recomputed: for those build a new scenario with :func:`prepare`
        (same structure: the compiled engine is reused, ~0.1 s).
        """
        p = self.params.copy()
        self.engine.P.pack({**(values or {}), **more}, out=p)
        return dataclasses.replace(self, params=p)


def engine_spec(cfg: ScenarioConfig, robot: RobotModel, plant: Any, controller: Any) -> EngineSpec:
    """The structural options of ``cfg`` (what a sweep over numbers keeps fixed)."""
    kind = cfg["controller.type"]
    imp = bool(cfg["impedance.enabled"]) and kind != "none"
    force_axes = (
        tuple(i for i, m in enumerate(cfg["impedance.mode"]) if m == "force") if imp else ()
    )
    ct = get_controller_type(kind)
    if kind == "nn":
        nn = controller.config.nn
        cspec = ControllerSpec(
            "nn",
            imp,
            force_axes,
            nn.n_hidden,
            nn.input_mode,
            tuple(nn.angular_coordinates),
            nn_ablation=nn.ablation,
            nn_gravity=nn.gravity_net,
        )
    elif ct.engine == "law":
        state = controller.law_state()
        shapes = tuple(
            (k, *(np.shape(v) + (1, 1))[:2]) if np.ndim(v) < 2 else (k, *np.shape(v))
            for k, v in state.items()
        )
        cspec = ControllerSpec(
            "law",
            imp,
            force_axes,
            law=ct.task_law,
            law_params=controller.law_params,
            law_state=shapes,
            law_key=f"{kind}:{_code_key(ct.task_law)}:{structural_key(controller.law_params)}",
        )
    else:
        cspec = ControllerSpec(kind, imp, force_axes)
    if kind != "none":
        cspec = dataclasses.replace(cspec, distribution=controller.distribute.params.method)
    T = cfg.control_period
    nsub = max(1, math.ceil(T / plant.substep - 1e-9))
    env = plant.params.environment
    if isinstance(env, EnvironmentParams):  # the built-in law: every kind shares one engine
        return EngineSpec(cspec, nsub, SINGULARITY_CHECK_EVERY)
    env_key = f"{_code_key(env)}:{structural_key(env)}"  # structural_key names the class
    return EngineSpec(cspec, nsub, SINGULARITY_CHECK_EVERY, env, env_key)


def _plant_values(
    cfg: ScenarioConfig, plant: Any, robot: RobotModel, T: float, nsub: int
) -> dict[str, Any]:
    """The plant law's parameters (the numpy plant's own structure) plus sampling and sensor bias."""
    nt = plant.robot.n_task
    vals: dict[str, Any] = dict(plant_values(plant.params))
    vals["h"] = T / nsub
    vals["period"] = T
    if cfg.values.get("sensors.force_offset") is not None:
        vals["bias_force"] = vector(cfg["sensors.force_offset"], nt, "sensors.force_offset")
    return vals


def _law_values(prefix: str, params: Any) -> dict[str, np.ndarray]:
    """The runtime fields of a law's parameter structure by engine slot name (``prefix + field``)."""
    return {prefix + name: v for name, v in runtime_values(params).items()}


def _controller_values(
    spec: ControllerSpec, controller: Any, traj: Any, T: float, robot: RobotModel
) -> dict[str, Any]:
    vals: dict[str, Any] = {
        **_law_values("traj_", traj.params),
        **_law_values("", DistributionParams.template(robot.n_act, RANK_RTOL)),
    }
    if spec.kind == "none":
        return vals
    vals.update(_law_values("", controller.distribute.params))
    cmd = controller.command
    if spec.impedance:
        if cmd.filter.params.hold_all:
            raise ConfigError(
                "the compiled engine implements the 'deviation' impedance filter only"
            )
        vals.update(_law_values("imp_", cmd.filter.params), imp_Fd=cmd.Fd)
    if spec.force_axes:
        est = next(iter(cmd.estimators.values())).config.law_params(T)
        if est.n_params != 3:
            raise ConfigError(
                "the compiled engine implements the mass_spring_damper estimator only"
            )
        vals.update(_law_values("est_", est))
    if spec.kind == "pd":
        vals.update(_law_values("", controller.params))
    elif spec.kind == "law":
        vals.update(_law_values(LAW_PREFIX, controller.law_params))
    else:
        vals.update(_law_values("nn_", controller.params))
    return vals


def _code_key(law: Any) -> str:
    """Digest of the source of a law's class (the compiled code depends on it)."""
    import hashlib
    import inspect

    try:
        src = inspect.getsource(type(law))
    except (OSError, TypeError):
        src = repr(type(law))
    return hashlib.sha256(src.encode("utf-8")).hexdigest()[:16]


def _initial_state(
    engine: Engine, plant: Any, controller: Any, traj: Any, m0: Any, spec: ControllerSpec
) -> np.ndarray:
    vals: dict[str, Any] = {"q": plant.q, "v": plant.v, "t": plant.t, "tau_prev": plant.tau_applied}
    if spec.kind != "none":
        trk = controller.tracker
        vals.update(trk_q=trk.q, trk_S=trk.S, trk_x=trk.x)
    if spec.impedance:  # the numpy filter's state after its reset
        st = controller.command.filter.state
        vals["imp_z"], vals["imp_held"] = st.z, st.held
    for i in spec.force_axes:  # the numpy estimators' states after their reset
        st = controller.command.estimators[i].state
        vals.update({f"est{i}_{k}": v for k, v in st._asdict().items()})
    if spec.kind == "law":
        vals.update({LAW_STATE_PREFIX + k: v for k, v in controller.law_state().items()})
    return engine.S.pack(vals)


def prepare(
    cfg: ScenarioConfig, *, check: bool = True, robot: RobotModel | None = None
) -> Prepared:
    """Build the numpy scenario objects and the compiled engine's ``(p, s₀)``.

    Raises:
        ConfigError: the scenario uses a feature the engine does not support
            (:func:`unsupported_features`), or the usual scenario errors.
    """
    from ccrobot.experiments.runner import setup_run

    robot = robots_for(cfg) if robot is None else robot
    bad = unsupported_features(cfg, robot)
    if bad:
        raise ConfigError(f"the compiled engine does not support {', '.join(bad)}")
    setup = setup_run(cfg, check=check, robot=robot)
    traj, plant, controller = setup.trajectory, setup.plant, setup.controller
    T, n_ticks, m0 = setup.period, setup.n_ticks, setup.first_measurement
    spec = engine_spec(cfg, robot, plant, controller)
    engine = get_engine(robot, spec)
    vals = _plant_values(cfg, plant, robot, T, spec.substeps)
    vals.update(_controller_values(spec.controller, controller, traj, T, robot))
    fd, force_axes = setup.Fd, setup.force_axes
    t_last = (n_ticks - 1) * T if n_ticks else None
    mparams = metric_params(cfg, robot, force_axes, fd, t_last)
    vals.update(_law_values(METRICS_PREFIX, mparams))
    vals["char_length"] = plant.robot.characteristic_length
    params = engine.P.pack(vals)
    state = _initial_state(engine, plant, controller, traj, m0, spec.controller)
    return Prepared(
        engine, params, state, n_ticks, T, plant, robot, force_axes, fd, plant.energy(), traj
    )


# ---------------------------------------------------------------------------- running
def _fail_message(code: int, k: int, T: float) -> str:
    name, text = FAIL_MESSAGES.get(code, ("SimulationDiverged", "failure"))
    return f"{name} at t = {k * T:.4f} s: {text} (compiled engine)"


def _plan(n_ticks: int, log: bool, batch: int | None) -> tuple[str, int]:
    """``(mode, ticks per call)`` of the bulk of a run (the remainder runs tick by tick)."""
    if batch is None:
        batch = LOG_BATCH if log else FOLD_BATCH
    if batch <= 1 or n_ticks < batch:
        return "tick", 1
    return ("map" if log else "fold"), batch


def run_prepared(
    prep: Prepared,
    *,
    log: bool = True,
    batch: int | None = None,
    progress: bool = False,
    mode: str | None = None,
) -> dict[str, Any]:
    """Run the compiled loop from ``prep.state``.

    Full batches of ``batch`` ticks (fixed sizes, so one library per mode
    serves every duration), the remainder one tick per call.

    Returns:
        ``{"state", "rows" (None without log), "wall", "n_logged", "fail", "fail_k", "compile"}``.
    """
    eng = prep.engine
    S = eng.S
    n_ticks = prep.n_ticks
    planned, size = _plan(n_ticks, log, batch)
    if mode is None or planned == "tick":
        mode = planned
    infos = []
    t_c = time.perf_counter()
    bulk = None
    if mode != "tick":
        infos.append(eng.compiled(mode, size))
        bulk = FastCall(infos[-1].function)
    single = None
    if n_ticks % size or mode == "tick":
        infos.append(eng.compiled("tick", 1))
        single = FastCall(infos[-1].function)
    t_compile = time.perf_counter() - t_c
    s = prep.state.copy()
    rows = np.empty((n_ticks, eng.R.size)) if log else None
    fk = S.slots["fail"].offset
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_ticks, unit="tick", mininterval=0.5, file=sys.stderr, leave=False)
    for fc in (bulk, single):
        if fc is not None:
            fc.args[1][:] = prep.params
    t_wall = time.perf_counter()
    k = 0
    n_bulk = (n_ticks // size) * size if bulk is not None else 0
    # failures are sticky in the state, so checking every ~100 ticks loses nothing
    if bulk is not None:
        arg, call = bulk.args[0], bulk.call
        arg[:] = s
        every = max(1, 100 // size)
        while k < n_bulk:
            out = call()
            if rows is not None:
                rows[k : k + size] = out[1].T
            arg[:] = out[0]
            k += size
            if bar is not None:
                bar.update(size)
            if (k // size) % every == 0 and arg[fk] > 0:
                break
        s = arg
    if single is not None and k < n_ticks and not s[fk] > 0:
        arg, res, call = single.args[0], single.results[0], single.call
        arg[:] = s
        row = single.results[1]
        while k < n_ticks:  # tight loop: one call and one state copy per tick
            call()
            if rows is not None:
                rows[k] = row
            arg[:] = res
            k += 1
            if k % 100 == 0:
                if bar is not None:
                    bar.update(100)
                if arg[fk] > 0:
                    break
        s = arg
    s = s.copy()
    wall = time.perf_counter() - t_wall
    if bar is not None:
        bar.close()
    fail = int(s[fk])
    fail_k = int(S.get(s, "fail_k")[0]) if fail else None
    n_logged = n_ticks if fail_k is None else min(n_ticks, fail_k + (0 if fail == 5 else 1))
    return {
        "state": s,
        "rows": rows[:n_logged] if rows is not None else None,
        "wall": wall,
        "n_logged": n_logged,
        "fail": fail,
        "fail_k": fail_k,
        "compile": {
            "status": [i.status for i in infos],
            "libraries": [str(i.library) for i in infos if i.library],
            "seconds": t_compile,
            "mode": mode,
            "ticks_per_call": size,
        },
    }


def _log_from_rows(
    eng: Engine, rows: np.ndarray, T: float, fd: np.ndarray
) -> dict[str, np.ndarray]:
    R = eng.R
    nrow = rows.shape[0]
    out: dict[str, np.ndarray] = {"t": np.arange(nrow) * T}
    for key in LOG_CHANNELS:
        out[key] = R.get(rows, key) if key != "residual" else R.get(rows, key)[:, 0]
    out["Fd"] = np.tile(fd, (nrow, 1))
    for sig in eng.signals:
        v = R.get(rows, f"signal.{sig}")
        out[f"signal.{sig}"] = v[:, 0] if v.ndim == 2 and v.shape[1] == 1 else v
    out["format_version"] = np.array(LOG_FORMAT_VERSION)
    return out


def run_scenario_compiled(
    cfg: ScenarioConfig,
    *,
    progress: bool = False,
    check: bool = True,
    log: bool = True,
    batch: int | None = None,
) -> RunResult:
    """Run one scenario on the compiled engine (same log keys and metrics as ``run_scenario``).

    Args:
        cfg: Resolved scenario.
        progress: tqdm progress bar on stderr.
        check: Check the desired trajectory first.
        log: Full time-series log (``False``: metrics only, accumulated in the compiled state).
        batch: Ticks per compiled call (default :data:`LOG_BATCH` / :data:`FOLD_BATCH`; 1 = per tick).

    Returns:
        A :class:`~ccrobot.experiments.runner.RunResult`; its provenance has
        an ``engine`` entry (compiled, cache status, compile time).
        Unsupported scenarios run on the numpy engine (notice on stderr).
    """
    robot = robots_for(cfg)
    bad = unsupported_features(cfg, robot)
    if bad:
        print(
            f"notice: compiled engine: {', '.join(bad)} not supported; running {cfg.name} on the numpy engine",
            file=sys.stderr,
        )
        res = run_scenario(cfg, progress=progress, check=check, log=log)
        res.provenance["engine"] = {"name": "numpy", "fallback_reason": ", ".join(bad)}
        return res
    t_prep = time.perf_counter()
    prep = prepare(cfg, check=check, robot=robot)
    eng = prep.engine
    t_build = time.perf_counter() - t_prep
    out = run_prepared(prep, log=log, batch=batch, progress=progress)
    for w in eng.compile_warnings:
        print(f"notice: {w}", file=sys.stderr)
    eng.compile_warnings.clear()
    s = out["state"]
    S = eng.S
    T = prep.period
    err = _fail_message(out["fail"], out["fail_k"], T) if out["fail"] else None
    n_logged = out["n_logged"]
    t_end = (out["fail_k"] if err else prep.n_ticks) * T
    if log:
        logd = _log_from_rows(eng, out["rows"], T, prep.fd)
        metrics = compute_metrics(cfg, prep.robot, logd, prep.force_axes, prep.fd)
    else:
        logd = {}
        metrics = _metrics_from_state(cfg, eng, s, prep, n_logged)
    plant = prep.plant
    q_end, v_end = S.get(s, "q"), S.get(s, "v")
    final_res = plant.robot.constraint_residual(q_end) if err is None else 0.0
    max_res = float(S.get(s, "max_res")[0])
    sing_n = int(S.get(s, "sing_n")[0])
    if sing_n:
        print(
            f"warning: {cfg.name}: near-singular configuration at t = {float(S.get(s, 'sing_t')[0]):.3f} s "
            f"(actuation condition {float(S.get(s, 'sing_c')[0]):.3g} >= {SINGULARITY_WARNING_CONDITION:g}); results near it are unreliable",
            file=sys.stderr,
        )
    energy = None
    if cfg["controller.type"] == "none" and err is None:
        st0 = plant.get_state()
        t0_kinetic = kinetic_energy(plant.robot, st0.q, st0.v)
        plant.set_state(dataclasses.replace(st0, q=q_end, v=v_end, t=float(S.get(s, "t")[0])))
        energy = energy_drift(plant.robot, logd, prep.energy0, plant.energy(), t0_kinetic, plant)
    unconverged = int(S.get(s, "unconverged")[0])
    proj = float(S.get(s, "max_proj_res")[0])
    if err is None and (unconverged or proj > NEWTON_TOLERANCE):
        print(
            f"notice: compiled engine: {cfg.name}: the fixed Newton steps did not reach {NEWTON_TOLERANCE:g} "
            f"(q(x) tracker on {unconverged} ticks, projection residual up to {proj:.2g} m); "
            "results may deviate from the numpy engine there",
            file=sys.stderr,
        )
    wall = out["wall"]
    metrics.update(
        {
            "scenario": cfg.name,
            "duration_s": float(cfg["duration"]),
            "simulated_s": t_end,
            "max_constraint_residual_m": max(max_res, final_res) if err is None else max_res,
            "max_torque_Nm": float(S.get(s, "max_tau")[0]),
            "saturation_events": int(S.get(s, "sat")[0]),
            "max_actuation_condition": float(S.get(s, "max_cond")[0]),
            "singularity_warnings": sing_n,
            "energy_drift_rel": energy,
            "wall_time_s": wall,
            "realtime_factor": t_end / wall if wall > 0 else None,
            "diverged": err is not None,
        }
    )
    prov = provenance(cfg)
    prov["engine"] = {
        "name": "compiled",
        "cache": out["compile"]["status"],
        "libraries": out["compile"]["libraries"],
        "compile_s": out["compile"]["seconds"],
        "build_s": t_build,
        "mode": out["compile"]["mode"],
        "ticks_per_call": out["compile"]["ticks_per_call"],
        "substeps": eng.spec.substeps,
        "max_projection_residual_m": float(S.get(s, "max_proj_res")[0]),
        "tracker_unconverged_ticks": int(S.get(s, "unconverged")[0]),
    }
    return RunResult(cfg, logd, metrics, prov, err)


def _metrics_from_state(
    cfg: ScenarioConfig, eng: Engine, s: np.ndarray, prep: Prepared, n_logged: int
) -> dict[str, Any]:
    """:func:`compute_metrics` from the accumulated sums (metrics-only mode)."""
    S = eng.S

    def g(k: str) -> float:
        return float(S.get(s, k)[0])

    p = metric_params(
        cfg,
        prep.robot,
        prep.force_axes,
        prep.fd,
        (prep.n_ticks - 1) * prep.period if prep.n_ticks else None,
    )
    acc = {k: g(f"m_{k}") for k in accumulator_names(p)}
    return {"eval_window_s": [float(v) for v in p.window], **finish(p, acc)}


__all__ = [
    "FOLD_BATCH",
    "LOG_BATCH",
    "Prepared",
    "prepare",
    "run_prepared",
    "run_scenario_compiled",
    "unsupported_features",
]
