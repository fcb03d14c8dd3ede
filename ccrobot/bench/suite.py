"""Every benchmark of :mod:`ccrobot.bench` in one dictionary (:func:`run_bench`) and its text report.

:data:`TARGETS` are the speed goals the report compares against (issue 7);
:func:`format_report` prints the figures side by side.
"""

from __future__ import annotations

import os
import time
from typing import Any

from ccrobot.bench.accuracy import plant_accuracy
from ccrobot.bench.closed_loop import bench_closed_loop
from ccrobot.bench.controller import bench_controller_tick
from ccrobot.bench.flpd import bench_flpd
from ccrobot.bench.model import bench_model
from ccrobot.bench.plant import (
    bench_compiled_plant,
    bench_mujoco,
    bench_pinocchio_constraint_dynamics,
    bench_plant,
)
from ccrobot.bench.sweep import bench_sweep
from ccrobot.errors import ConfigError
from ccrobot.experiments import compiler_available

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


def bench_robot(robot: str, quick: bool = False) -> dict[str, Any]:
    """The plant figures for one robot: compiled vs the numpy plant and MuJoCo on its exported MJCF.

    Free space, friction on, the open-loop torques of :func:`~ccrobot.bench._common.open_loop_torques`;
    ratios are against peers measured in the same run.
    """
    ok, why = compiler_available()
    if not ok:
        raise ConfigError(f"ccrobot bench needs a C compiler ({why})")
    n_ms = 200 if quick else 1000
    rep = 3 if quick else 5
    t0 = time.perf_counter()
    plant: dict[str, Any] = {"compiled": bench_compiled_plant(n_ms, rep, robot=robot)}
    npb = bench_plant(max(50, n_ms // 4) if quick else max(200, n_ms // 2), robot=robot, env=False)
    plant["numpy"] = {
        "us_per_sim_ms": npb["us_per_sim_ms"],
        "us_per_evaluation": npb["us_per_evaluation"],
    }
    notices: list[str] = []
    try:
        import mujoco  # noqa: F401

        plant["mujoco"] = bench_mujoco(n_ms, rep, robot=robot)
    except ImportError:
        notices.append(
            "mujoco not installed: MuJoCo figures skipped (pip install 'ccrobot[bench]')"
        )
        plant["mujoco"] = None
    c = plant["compiled"]["us_per_sim_ms"]
    plant["ratios"] = {"compiled_vs_numpy": plant["numpy"]["us_per_sim_ms"] / c}
    if plant["mujoco"]:
        plant["ratios"]["compiled_vs_mujoco"] = plant["mujoco"]["us_per_sim_ms"] / c
    return {
        "robot": robot,
        "quick": quick,
        "cpu_count": os.cpu_count(),
        "plant": plant,
        "notices": notices,
        "bench_wall_s": time.perf_counter() - t0,
    }


def format_robot_report(r: dict[str, Any]) -> str:
    """The text report of :func:`bench_robot`."""
    p = r["plant"]
    lines = [
        f"ccrobot bench --robot {r['robot']} (free space, friction on, 1 ms ticks; CPU time, best of repeats)",
        f"  compiled plant      {_f(p['compiled']['us_per_sim_ms'], ' us/sim-ms')}",
        f"  numpy plant         {_f(p['numpy']['us_per_sim_ms'], ' us/sim-ms')}",
        f"  MuJoCo (RK4, 1 ms)  {_f(p['mujoco']['us_per_sim_ms'], ' us/sim-ms') if p['mujoco'] else 'n/a'}",
        f"  compiled vs numpy   {_f(p['ratios']['compiled_vs_numpy'], 'x')} faster",
    ]
    if "compiled_vs_mujoco" in p["ratios"]:
        lines.append(
            f"  compiled vs MuJoCo  {_f(p['ratios']['compiled_vs_mujoco'], 'x')} (> 1: compiled faster)"
        )
    lines += [f"  notice: {n}" for n in r["notices"]]
    return "\n".join(lines) + "\n"


def run_bench(quick: bool = False, *, sweep: bool = True) -> dict[str, Any]:
    """Every figure of the module docstring in one dictionary (``quick``: shorter runs)."""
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


__all__ = ["TARGETS", "format_report", "run_bench"]
