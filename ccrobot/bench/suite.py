"""``ccrobot bench``: the compiled engine against numpy/Pinocchio and MuJoCo, side by side.

One run on the same machine measures (all on the 4RRR at the 1 kHz tick):

* **plant** — CPU µs per simulated ms: the compiled plant (one call per ms
  from Python: stage, RK4, projection), the numpy/Pinocchio plant
  (:func:`ccrobot.sim.bench.bench_plant`), Pinocchio ``constraintDynamics``
  alone (µs per call; an RK4 ms needs four) and MuJoCo ``mj_step`` on the MJCF
  exported by :mod:`ccrobot.model.mjcf` (skipped with a notice without the
  ``bench`` extra). Paper environment attached and friction on for the
  ccrobot plants; MuJoCo has the robot only (its tree is the same);
* **model** — ``RobotModel.inverse_kinematics`` (warm start) and
  ``task_dynamics`` (issue 2's goals 50 µs, 100 µs);
* **flpd** — :func:`ccrobot.symbolic.bench.bench_flpd`;
* **controller tick** — the numpy NN impedance controller (``nn_position``,
  all terms) vs the compiled controller function (measurement, filter, NN,
  tracker, redundancy resolution);
* **closed loop** — realtime factor of ``nn_position``: numpy runner,
  compiled with one call per tick from Python, compiled batched
  (:data:`ccrobot.engine.run.FOLD_BATCH` ticks per call, metrics only);
* **sweep** — 10 s metrics-only episodes per hour on all cores (local
  worker processes, parameters varied at runtime, no recompilation);
* **accuracy** — every plant on the same open-loop torque sequence in free
  space without friction (MuJoCo has no tanh friction law): largest loop
  residual and largest task deviation from a tight reference (numpy plant
  with a 0.1 ms step).

CPU time is ``time.process_time`` (the machine may be shared), the best of a
few repeats. Speed goals live here, never in tests.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError

#: Issue 7 targets.
TARGETS = {
    "compiled_plant_us_per_sim_ms": 1.5,
    "compiled_vs_mujoco_speedup": 5.0,
    "compiled_controller_tick_us": 3.0,
    "numpy_controller_tick_us": 80.0,
    "realtime_factor_per_tick": 200.0,
    "realtime_factor_batched": 300.0,
    "realtime_factor_numpy": 8.0,
    "sweep_episodes_per_hour": 120_000.0,
    "loop_residual_m": 1e-9,
}


def _cpu_best(fn: Callable[[], Any], number: int, repeat: int) -> float:
    """Best CPU seconds per call of ``fn`` over ``repeat`` runs of ``number`` calls."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, time.process_time() - t0)
    return best / number


def _paper_plant_config(duration: float = 1.0, friction: bool = True, env: bool = True) -> Any:
    from ccrobot.experiments.config import load_scenario
    from ccrobot.model.robot import load_robot

    home = [float(v) for v in load_robot("planar_4rrr").home_pose]
    over: dict[str, Any] = {
        "duration": duration,
        "plant.friction": friction,
        "controller.type": "none",
        "trajectory.kind": "constant",
        "trajectory.center": home,
        "robot": "planar_4rrr",
    }
    if env:
        over.update(
            {
                "environment.kind": "mass_spring_damper",
                "environment.Me": 0.5,
                "environment.Be": 1.0,
                "environment.Ke": 10.0,
            }
        )
    else:
        over["environment.kind"] = "none"
    return load_scenario("nn_position", over)


def _torques(n_ms: int, n_act: int, scale: float = 0.5) -> np.ndarray:
    """The open-loop torque sequence of :func:`ccrobot.sim.bench.bench_plant` (N m), shape (n_ms, n_act)."""
    k = np.arange(n_act)
    return np.array(
        [scale * np.sin(2 * np.pi * (1.0 + 0.3 * k) * i * 1e-3 + k) for i in range(n_ms)]
    )


# ---------------------------------------------------------------------------- plants
class CompiledPlant:
    """The compiled plant of a scenario, stepped one control period per call."""

    def __init__(self, cfg: Any):
        from ccrobot.engine.run import prepare
        from ccrobot.symbolic.codegen import FastCall

        self.prep = prepare(cfg, check=False)
        eng = self.prep.engine
        self.info = eng.compiled("plant")
        self.fc = FastCall(self.info.function)
        n = eng.robot.n_tree
        self.n = n
        self.fc.args[2][:] = self.prep.params
        self.reset()

    def reset(self) -> None:
        S = self.prep.engine.S
        y = self.fc.args[0]
        y[: self.n] = S.get(self.prep.state, "q")
        y[self.n : 2 * self.n] = S.get(self.prep.state, "v")
        y[2 * self.n] = 0.0

    def step(self, tau: np.ndarray) -> tuple[np.ndarray, float, float]:
        fc = self.fc
        fc.args[1][:] = tau
        y, res, fail = fc.call()
        fc.args[0][:] = y
        return y, float(res[0]), float(fail[0])

    @property
    def q(self) -> np.ndarray:
        return self.fc.args[0][: self.n].copy()


def bench_compiled_plant(n_ms: int = 1000, repeat: int = 5) -> dict[str, Any]:
    """µs per simulated ms of the compiled plant (paper environment, friction), one call per ms."""
    cfg = _paper_plant_config(1.0)
    cp = CompiledPlant(cfg)
    taus = _torques(n_ms, cp.prep.robot.n_act)
    fc = cp.fc
    arg_tau, arg_y = fc.args[1], fc.args[0]
    y_out = fc.results[0]

    def run() -> None:
        cp.reset()
        for tau in taus:
            arg_tau[:] = tau
            fc.call()
            arg_y[:] = y_out

    us = 1e6 * _cpu_best(run, 1, repeat) / n_ms
    cp.reset()
    # the same evaluation without the Python loop and copies (C time + ~0.1 us call overhead)
    us_call = 1e6 * _cpu_best(fc.call, n_ms, repeat)
    cp.reset()
    worst = 0.0
    for tau in taus:
        _, _, fail = cp.step(tau)
        if fail:
            raise ConfigError("the compiled plant benchmark diverged")
    worst = cp.prep.plant.robot.constraint_residual(cp.q)
    return {
        "us_per_sim_ms": us,
        "us_per_call_in_place": us_call,
        "substeps": cp.prep.engine.spec.substeps,
        "cache": cp.info.status,
        "final_constraint_residual_m": worst,
        "n_ms": n_ms,
    }


def bench_pinocchio_constraint_dynamics(number: int = 2000, repeat: int = 5) -> dict[str, Any]:
    """µs per ``pinocchio.constraintDynamics`` call from Python (4RRR, CONTACT_3D loops)."""
    import pinocchio as pin

    from ccrobot.model.robot import load_robot

    r = load_robot("planar_4rrr")
    m, d = r.model, r.model.createData()
    cms = r.constraint_models
    cds = pin.StdVec_RigidConstraintData()
    for c in cms:
        cds.append(c.createData())
    pin.initConstraintDynamics(m, d, cms, cds)
    prox = pin.ProximalSettings(1e-12, 1e-8, 10)
    q = r.inverse_kinematics(r.home_pose + np.array([0.01, -0.01, 0.02]))
    v = r.velocity_map_tree_from_task(q) @ np.array([0.1, 0.05, -0.2])
    tau = r.B.T @ np.array([0.3, -0.2, 0.5, 0.1])
    us = 1e6 * _cpu_best(
        lambda: pin.constraintDynamics(m, d, q, v, tau, cms, cds, prox), number, repeat
    )
    return {
        "us_per_call": us,
        "us_per_sim_ms_rk4": 4 * us,
        "note": "one evaluation; an RK4 ms needs 4",
    }


def _mujoco_model(timestep: float, friction: bool, integrator: str = "RK4") -> tuple[Any, Any, Any]:
    import mujoco

    from ccrobot.model.mjcf import mjcf_string
    from ccrobot.model.robot import load_robot

    r = load_robot("planar_4rrr")
    m = mujoco.MjModel.from_xml_string(
        mjcf_string(r, friction=friction, timestep=timestep, integrator=integrator)
    )
    return m, mujoco.MjData(m), r


def bench_mujoco(
    n_ms: int = 1000, repeat: int = 5, timestep: float = 1e-3, integrator: str = "RK4"
) -> dict[str, Any]:
    """µs per simulated ms of MuJoCo ``mj_step`` on the exported MJCF (friction on)."""
    import mujoco

    m, d, r = _mujoco_model(timestep, True, integrator)
    q0 = r.q_home
    taus = _torques(n_ms, r.n_act)
    nsub = max(1, round(1e-3 / timestep))

    def run() -> None:
        mujoco.mj_resetData(m, d)
        d.qpos[:] = q0
        for tau in taus:
            d.ctrl[:] = tau
            mujoco.mj_step(m, d, nsub)

    us = 1e6 * _cpu_best(run, 1, repeat) / n_ms
    return {
        "us_per_sim_ms": us,
        "timestep": timestep,
        "integrator": integrator,
        "version": mujoco.__version__,
    }


# ---------------------------------------------------------------------------- accuracy
def _task_xy_yaw(r: Any, q: np.ndarray) -> np.ndarray:
    return r.task_pose(q)


def plant_accuracy(
    duration: float = 0.5, mujoco_timesteps: tuple[float, ...] = (1e-3, 2.5e-4, 1e-4)
) -> dict[str, Any]:
    """Loop residual and task deviation of every plant on the same torque sequence (free space, no friction).

    Reference: the numpy plant with a 0.1 ms RK4 step (ten sub-steps per tick).
    """
    from ccrobot.model.robot import load_robot
    from ccrobot.sim import Plant

    n_ms = int(round(duration / 1e-3))
    r = load_robot("planar_4rrr")
    taus = _torques(n_ms, r.n_act, scale=0.3)
    x0 = r.home_pose

    def numpy_run(dt: float) -> tuple[np.ndarray, float]:
        pl = Plant(r, environment=None, friction=False, dt=dt)
        pl.reset(x0)
        X, res = [], 0.0
        for tau in taus:
            pl.step(tau, 1e-3)
            X.append(r.task_pose(pl.q))
            res = max(res, pl.constraint_residual())
        return np.array(X), res

    ref, _ = numpy_run(1e-4)
    out: dict[str, Any] = {
        "duration_s": duration,
        "reference": "numpy plant, RK4 at 0.1 ms",
        "plants": {},
    }

    def dev(X: np.ndarray) -> float:
        return float(np.max(np.linalg.norm(X[:, :2] - ref[:, :2], axis=1)))

    Xn, rn = numpy_run(1e-3)
    out["plants"]["ccrobot_numpy"] = {"max_loop_residual_m": rn, "max_task_deviation_m": dev(Xn)}
    cp = CompiledPlant(_paper_plant_config(duration, friction=False, env=False))
    Xc, rc = [], 0.0
    for tau in taus:
        _, res, fail = cp.step(tau)
        if fail:
            break
        q = cp.q
        Xc.append(r.task_pose(q))
        rc = max(rc, r.constraint_residual(q))
    out["plants"]["ccrobot_compiled"] = {
        "max_loop_residual_m": rc,
        "max_task_deviation_m": dev(np.array(Xc)),
    }
    try:
        import mujoco
    except ImportError:
        out["plants"]["mujoco"] = {"skipped": "mujoco not installed (pip install 'ccrobot[bench]')"}
        return out
    for ts in mujoco_timesteps:
        m, d, _ = _mujoco_model(ts, False)
        nsub = max(1, round(1e-3 / ts))
        q = r.inverse_kinematics(x0)
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        Xm, rm = [], 0.0
        for tau in taus:
            d.ctrl[:] = tau
            mujoco.mj_step(m, d, nsub)
            qm = np.array(d.qpos)
            Xm.append(r.task_pose(qm))
            rm = max(rm, r.constraint_residual(qm))
        out["plants"][f"mujoco_{ts * 1e3:g}ms"] = {
            "max_loop_residual_m": rm,
            "max_task_deviation_m": dev(np.array(Xm)),
            "timestep": ts,
        }
    return out


# ---------------------------------------------------------------------------- controller, loop
def bench_controller_tick(number: int = 2000, repeat: int = 5) -> dict[str, Any]:
    """NN impedance controller tick: numpy ``controller.step`` vs the compiled controller function."""
    from ccrobot.engine.run import prepare
    from ccrobot.experiments.build import (
        controller_from_config,
        plant_from_config,
        robots_for,
        trajectory_from_config,
    )
    from ccrobot.experiments.config import load_scenario
    from ccrobot.symbolic.codegen import FastCall, compile_function_info

    cfg = load_scenario("nn_position", {"duration": 1.0})
    robot = robots_for(cfg)
    traj = trajectory_from_config(cfg, robot.n_task)
    plant = plant_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, traj)
    x0, xd0, _ = traj(0.0)
    plant.reset(x0, xd0)
    m = plant.measure()
    ctrl.reset(0.0, m)
    t = [0.0]

    def np_step() -> None:
        ctrl.step(t[0], m)
        t[0] += 1e-3

    us_np = 1e6 * _cpu_best(np_step, max(50, number // 20), repeat)
    prep = prepare(cfg, check=False)
    eng = prep.engine
    from ccrobot.engine.loop import ENGINE_FLAGS

    info = compile_function_info(eng.pre_fn, eng.key_extra, flags=ENGINE_FLAGS)
    fc = FastCall(info.function)
    fc.args[0][:] = prep.state
    fc.args[1][:] = prep.params
    st = eng.plant.stage_full(
        S_get(eng, prep.state, "q"), S_get(eng, prep.state, "v"), 0.0, prep.params
    )
    for i, val in enumerate(st):
        fc.args[2 + i][...] = np.array(val).reshape(fc.args[2 + i].shape, order="F")
    us_c = 1e6 * _cpu_best(fc.call, number, repeat)
    return {
        "numpy_us": us_np,
        "compiled_us": us_c,
        "compiled_instructions": eng.pre_fn.n_instructions(),
        "what": "nn_position: measurement, impedance filter, Lewis NN with weight update, q(x) tracker, redundancy",
    }


def S_get(eng: Any, s: np.ndarray, key: str) -> np.ndarray:
    return eng.S.get(s, key)


def bench_closed_loop(duration: float = 2.0, numpy_duration: float = 0.5) -> dict[str, Any]:
    """Realtime factors of ``nn_position``: numpy, compiled per tick, compiled batched (metrics only)."""
    from ccrobot.engine.run import FOLD_BATCH, prepare, run_prepared
    from ccrobot.experiments.config import load_scenario
    from ccrobot.experiments.runner import run_scenario

    cfg = load_scenario("nn_position", {"duration": numpy_duration})
    t0 = time.process_time()
    res = run_scenario(cfg, check=False, log=False)
    rt_np = numpy_duration / (time.process_time() - t0)
    cfgc = load_scenario("nn_position", {"duration": duration})
    prep = prepare(cfgc, check=False)
    out: dict[str, Any] = {
        "numpy_realtime_factor": rt_np,
        "numpy_realtime_factor_wall": res.metrics["realtime_factor"],
    }
    for label, log, batch, mode in (
        ("per_tick", False, 1, None),
        ("per_tick_with_log", True, 1, None),
        ("batched", False, FOLD_BATCH, None),
        ("batched_with_log", True, 100, None),
        ("batched_casadi_mapaccum", True, 100, "mapaccum"),
    ):
        run_prepared(prep, log=log, batch=batch, mode=mode)  # compile / warm up
        best = math.inf
        for _ in range(5):
            c0 = time.process_time()
            r = run_prepared(prep, log=log, batch=batch, mode=mode)
            best = min(best, time.process_time() - c0)
        if r["fail"]:
            raise ConfigError("the closed-loop benchmark diverged")
        out[f"{label}_realtime_factor"] = duration / best
        out[f"{label}_us_per_tick"] = 1e6 * best / prep.n_ticks
    return out


def _sweep_worker(args: tuple[int, float, int]) -> dict[str, Any]:
    """Run ``n`` metrics-only episodes of ``duration`` s with varied gains (worker process)."""
    n, duration, seed = args
    from ccrobot.engine.run import prepare, run_prepared
    from ccrobot.experiments.config import load_scenario

    cfg = load_scenario("nn_position", {"duration": duration})
    prep = prepare(cfg, check=False)
    rng = np.random.default_rng(seed)
    run_prepared(prep, log=False)  # load / warm up
    times, rms = [], []
    for _ in range(n):
        point = prep.with_params(
            Ke=np.diag(rng.uniform(5.0, 20.0, 3)), nn_Kv=rng.uniform(8.0, 12.0, 3)
        )
        c0, w0 = time.process_time(), time.perf_counter()
        out = run_prepared(point, log=False)
        times.append((time.process_time() - c0, time.perf_counter() - w0))
        s = out["state"]
        S = prep.engine.S
        m = float(S.get(s, "m_n")[0])
        rms.append(math.sqrt(float(S.get(s, "m_ep2")[0]) / m) if m else float("nan"))
    return {
        "cpu_s": [t[0] for t in times],
        "wall_s": [t[1] for t in times],
        "rms_position_error_m": rms,
    }


def bench_sweep(
    episodes_per_worker: int = 4, duration: float = 10.0, workers: int | None = None
) -> dict[str, Any]:
    """10 s metrics-only episodes per hour with one worker process per core."""
    import concurrent.futures as cf
    import multiprocessing as mp

    workers = workers or os.cpu_count() or 1
    ctx = mp.get_context("spawn")
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(workers, mp_context=ctx) as ex:
        results = list(
            ex.map(
                _sweep_worker, [(episodes_per_worker, duration, 100 + i) for i in range(workers)]
            )
        )
    wall = time.perf_counter() - t0
    per_episode_wall = [w for r in results for w in r["wall_s"]]
    per_episode_cpu = [c for r in results for c in r["cpu_s"]]
    mean_wall = float(np.mean(per_episode_wall))
    return {
        "workers": workers,
        "episode_s": duration,
        "episodes": workers * episodes_per_worker,
        "episodes_per_hour": workers * 3600.0 / mean_wall,
        "episodes_per_hour_cpu": workers * 3600.0 / float(np.mean(per_episode_cpu)),
        "mean_episode_wall_s": mean_wall,
        "wall_including_startup_s": wall,
        "rms_position_error_m_range": [
            float(np.nanmin([x for r in results for x in r["rms_position_error_m"]])),
            float(np.nanmax([x for r in results for x in r["rms_position_error_m"]])),
        ],
        "note": "gains/environment varied per episode as runtime inputs (no recompilation); "
        "episodes/hour from the per-episode wall time with all workers busy",
    }


def bench_model(number: int = 2000, repeat: int = 5) -> dict[str, Any]:
    """``RobotModel.inverse_kinematics`` (warm start) and ``task_dynamics`` on the 4RRR [µs]."""
    from ccrobot.model.robot import load_robot

    r = load_robot("planar_4rrr")
    x = r.home_pose + np.array([0.01, -0.02, 0.03])
    q = r.inverse_kinematics(x)
    x2 = x + 1e-4
    xdot = np.array([0.1, -0.1, 0.2])
    ik = 1e6 * _cpu_best(lambda: r.inverse_kinematics(x2, q), number // 4, repeat)
    td = 1e6 * _cpu_best(lambda: r.task_dynamics(q, xdot), number // 4, repeat)
    return {
        "inverse_kinematics_warm_us": ik,
        "task_dynamics_us": td,
        "goal_ik_us": 50.0,
        "goal_task_dynamics_us": 100.0,
    }


# ---------------------------------------------------------------------------- all
def run_bench(quick: bool = False, *, sweep: bool = True) -> dict[str, Any]:
    """Every figure of the module docstring in one dictionary (``quick``: shorter runs)."""
    from ccrobot.engine import compiler_available
    from ccrobot.sim.bench import bench_plant
    from ccrobot.symbolic.bench import bench_flpd

    ok, why = compiler_available()
    if not ok:
        raise ConfigError(f"ccrobot bench needs a C compiler ({why})")
    n_ms = 200 if quick else 1000
    rep = 3 if quick else 5
    notices: list[str] = []
    res: dict[str, Any] = {"quick": quick, "cpu_count": os.cpu_count(), "targets": TARGETS}
    t0 = time.perf_counter()
    plant: dict[str, Any] = {"compiled": bench_compiled_plant(n_ms, rep)}
    npb = bench_plant(max(50, n_ms // 4) if quick else n_ms)
    plant["numpy"] = {
        "us_per_sim_ms": npb["us_per_sim_ms"],
        "us_per_evaluation": npb["us_per_evaluation"],
    }
    plant["pinocchio_constraint_dynamics"] = bench_pinocchio_constraint_dynamics(
        500 if quick else 2000, rep
    )
    try:
        import mujoco  # noqa: F401

        plant["mujoco"] = bench_mujoco(n_ms, rep)
        plant["mujoco_euler"] = bench_mujoco(n_ms, rep, integrator="Euler")
    except ImportError:
        notices.append(
            "mujoco not installed: MuJoCo figures skipped (pip install 'ccrobot[bench]')"
        )
        plant["mujoco"] = None
    c = plant["compiled"]["us_per_sim_ms"]
    ratios = {
        "compiled_vs_numpy": plant["numpy"]["us_per_sim_ms"] / c,
        "compiled_vs_pinocchio_rk4": plant["pinocchio_constraint_dynamics"]["us_per_sim_ms_rk4"]
        / c,
    }
    if plant["mujoco"]:
        ratios["compiled_vs_mujoco"] = plant["mujoco"]["us_per_sim_ms"] / c
    plant["ratios"] = ratios
    res["plant"] = plant
    res["model"] = bench_model(400 if quick else 2000, rep)
    res["flpd"] = bench_flpd(number=500 if quick else 2000, repeat=rep)
    res["controller_tick"] = bench_controller_tick(500 if quick else 2000, rep)
    res["closed_loop"] = bench_closed_loop(1.0 if quick else 5.0, 0.2 if quick else 1.0)
    if sweep:
        res["sweep"] = bench_sweep(1 if quick else 4, 10.0)
    res["accuracy"] = plant_accuracy(0.2 if quick else 1.0)
    res["notices"] = notices
    res["bench_wall_s"] = time.perf_counter() - t0
    return res


def _f(v: Any, unit: str = "", digits: int = 3) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.{digits}g}{unit}"
    return f"{v}{unit}"


def format_report(r: dict[str, Any]) -> str:
    """The side-by-side text report of :func:`run_bench`."""
    L: list[str] = []
    p = r["plant"]
    L.append(
        f"ccrobot bench{' (quick)' if r['quick'] else ''}: 4RRR, 1 kHz tick, {r['cpu_count']} cores"
    )
    L.append("plant step per simulated ms (paper environment, friction)       [us]")
    L.append(
        f"  ccrobot compiled (one call per ms from Python)  {_f(p['compiled']['us_per_sim_ms'])}   target <= 1.5 "
        f"(call alone, no Python loop: {_f(p['compiled']['us_per_call_in_place'])})"
    )
    L.append(f"  ccrobot numpy/Pinocchio                         {_f(p['numpy']['us_per_sim_ms'])}")
    pc = p["pinocchio_constraint_dynamics"]
    L.append(
        f"  Pinocchio constraintDynamics alone              {_f(pc['us_per_call'])} per call, {_f(pc['us_per_sim_ms_rk4'])} per RK4 ms"
    )
    if p["mujoco"]:
        L.append(
            f"  MuJoCo {p['mujoco']['version']} mj_step (1 ms, RK4)              {_f(p['mujoco']['us_per_sim_ms'])}"
            f"   (Euler: {_f(p['mujoco_euler']['us_per_sim_ms'])})"
        )
    ra = p["ratios"]
    if "compiled_vs_mujoco" in ra:
        L.append(
            f"  compiled plant is {ra['compiled_vs_mujoco']:.1f}x faster than MuJoCo per simulated ms (target >= 5x)"
        )
    L.append(
        f"  compiled plant is {ra['compiled_vs_numpy']:.0f}x faster than the numpy plant, "
        f"{ra['compiled_vs_pinocchio_rk4']:.0f}x faster than 4 constraintDynamics calls"
    )
    m = r["model"]
    L.append(
        f"model: inverse_kinematics (warm) {_f(m['inverse_kinematics_warm_us'])} us (goal 50), "
        f"task_dynamics {_f(m['task_dynamics_us'])} us (goal 100)"
    )
    fl = r["flpd"]
    L.append(
        f"FL-PD: compiled FastCall {_f(fl['fastcall_us'])} us, in place {_f(fl['fastcall_inplace_us'])} us, "
        f"CasADi VM {_f(fl['vm_us'])} us, numpy {_f(fl['numeric_us'])} us"
    )
    ct = r["controller_tick"]
    L.append(
        f"controller tick (NN impedance, all terms): numpy {_f(ct['numpy_us'])} us (target <= 80), "
        f"compiled {_f(ct['compiled_us'])} us (target <= 3)"
    )
    cl = r["closed_loop"]
    L.append(
        f"closed loop realtime factor: numpy {_f(cl['numpy_realtime_factor'])}x (target >= 8), compiled per tick "
        f"{_f(cl['per_tick_realtime_factor'])}x (target >= 200), batched {_f(cl['batched_realtime_factor'])}x "
        f"(target >= 300); with logs: {_f(cl['per_tick_with_log_realtime_factor'])}x / {_f(cl['batched_with_log_realtime_factor'])}x "
        f"(casadi mapaccum, p repeated per tick: {_f(cl['batched_casadi_mapaccum_realtime_factor'])}x)"
    )
    if "sweep" in r:
        sw = r["sweep"]
        L.append(
            f"sweep: {sw['episodes_per_hour']:.0f} ten-second episodes per hour on {sw['workers']} workers "
            f"(target >= 120000; CPU-time based {sw['episodes_per_hour_cpu']:.0f})"
        )
    acc = r["accuracy"]
    L.append(
        f"accuracy over {acc['duration_s']:g} s (free space, no friction; reference {acc['reference']}):"
    )
    for name, a in acc["plants"].items():
        if "skipped" in a:
            L.append(f"  {name:<20} skipped: {a['skipped']}")
        else:
            L.append(
                f"  {name:<20} loop residual {a['max_loop_residual_m']:.2e} m, task deviation {a['max_task_deviation_m']:.2e} m"
            )
    for n in r.get("notices", []):
        L.append(f"notice: {n}")
    return "\n".join(L) + "\n"


__all__ = [
    "TARGETS",
    "CompiledPlant",
    "bench_closed_loop",
    "bench_compiled_plant",
    "bench_controller_tick",
    "bench_model",
    "bench_mujoco",
    "bench_pinocchio_constraint_dynamics",
    "bench_sweep",
    "format_report",
    "plant_accuracy",
    "run_bench",
]
