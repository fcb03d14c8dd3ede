"""Plant step cost per simulated millisecond: numpy/Pinocchio, compiled, Pinocchio alone, MuJoCo.

* :func:`bench_plant` — :class:`~ccrobot.sim.Plant` (numpy/Pinocchio): the
  paper's closed loop without the controller, the 4RRR with joint friction and
  the attached paper environment (eq. 44, ``Me = 0.5 I``, ``Be = I``,
  ``Ke = 10 I``), stepped at the 1 kHz control tick with the default plant step;
* :func:`bench_compiled_plant` — the compiled plant (:class:`CompiledPlant`,
  one call per ms from Python: stage, RK4, projection), same scenario;
* :func:`bench_pinocchio_constraint_dynamics` — Pinocchio
  ``constraintDynamics`` alone (µs per call; an RK4 ms needs four);
* :func:`bench_mujoco` — MuJoCo ``mj_step`` on the MJCF exported by
  :mod:`ccrobot.model.mjcf` (robot only; needs the ``bench`` extra).

Speed goals live here, not in tests.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ccrobot.bench._common import cpu_best, paper_plant_config, robot_torques
from ccrobot.errors import ConfigError
from ccrobot.model.loader import load_robot
from ccrobot.sim.environment import MassSpringDamper
from ccrobot.sim.plant import DEFAULT_DT, Plant

#: Cost goal of the plant [CPU µs per simulated ms].
GOAL_US_PER_SIM_MS = 60.0


def bench_plant(
    n_ms: int = 1000, robot: str = "planar_4rrr", env: bool = True
) -> dict[str, float | int | str]:
    """CPU µs per simulated ms of :class:`Plant` at the default ``dt``.

    Runs ``n_ms`` control ticks of 1 ms (``step`` with smooth sinusoidal
    torques), first without and then with a :meth:`Plant.measure` per tick,
    timed with ``time.process_time``.

    Args:
        n_ms: Simulated milliseconds per timed run, >= 10.
        robot: Shipped robot name.

    Returns:
        ``robot``, ``dt``, ``substep`` [s], ``n_ms``, ``us_per_sim_ms``
        (step only), ``us_per_sim_ms_with_measure``, ``us_per_evaluation``
        (one KKT dynamics evaluation), ``rk4_evaluations_per_sim_ms``,
        ``goal_us_per_sim_ms`` and ``max_constraint_residual_m``.
    """
    if not isinstance(n_ms, int) or n_ms < 10:
        raise ConfigError(f"n_ms must be an integer >= 10, got {n_ms!r}")
    model = load_robot(robot)
    environment = MassSpringDamper.paper() if env else None
    plant = Plant(model, environment=environment, friction=True, dt=DEFAULT_DT)
    tick = 1e-3
    taus = list(robot_torques(model, n_ms))

    for tau in taus[:10]:  # warm-up (allocations, caches)
        plant.step(tau, tick)

    plant.reset()
    t0 = time.process_time()
    for tau in taus:
        plant.step(tau, tick)
    cpu_step = time.process_time() - t0
    residual = plant.constraint_residual()

    plant.reset()
    t0 = time.process_time()
    for tau in taus:
        plant.step(tau, tick)
        plant.measure()
    cpu_measure = time.process_time() - t0

    n_eval = max(200, n_ms)
    q, v, tau0 = plant.q, plant.v, taus[0]
    t0 = time.process_time()
    for _ in range(n_eval):
        plant.dynamics(0.0, q, v, tau0)  # one dynamics evaluation (stage + solve), as in RK4
    cpu_eval = time.process_time() - t0

    sub_per_ms = max(1, math.ceil(tick / plant.substep - 1e-9))
    return {
        "robot": robot,
        "environment": ("MassSpringDamper.paper() attached" if env else "free space")
        + ", friction on",
        "dt": plant.dt,
        "substep": plant.substep,
        "n_ms": n_ms,
        "us_per_sim_ms": 1e6 * cpu_step / n_ms,
        "us_per_sim_ms_with_measure": 1e6 * cpu_measure / n_ms,
        "us_per_evaluation": 1e6 * cpu_eval / n_eval,
        "rk4_evaluations_per_sim_ms": 4 * sub_per_ms,
        "goal_us_per_sim_ms": GOAL_US_PER_SIM_MS,
        "max_constraint_residual_m": residual,
    }


class CompiledPlant:
    """The compiled plant of a scenario, stepped one control period per call."""

    def __init__(self, cfg: Any):
        from ccrobot.experiments.compiled import prepare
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


def bench_compiled_plant(
    n_ms: int = 1000, repeat: int = 5, robot: str = "planar_4rrr"
) -> dict[str, Any]:
    """µs per simulated ms of the compiled plant (friction; the 4RRR in the paper environment), one call per ms."""
    cfg = paper_plant_config(1.0, robot=robot)
    cp = CompiledPlant(cfg)
    taus = robot_torques(cp.prep.robot, n_ms)
    fc = cp.fc
    arg_tau, arg_y = fc.args[1], fc.args[0]
    y_out = fc.results[0]

    def run() -> None:
        cp.reset()
        for tau in taus:
            arg_tau[:] = tau
            fc.call()
            arg_y[:] = y_out

    us = 1e6 * cpu_best(run, 1, repeat) / n_ms
    cp.reset()
    # the same evaluation without the Python loop and copies (C time + ~0.1 us call overhead)
    us_call = 1e6 * cpu_best(fc.call, n_ms, repeat)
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
    us = 1e6 * cpu_best(
        lambda: pin.constraintDynamics(m, d, q, v, tau, cms, cds, prox), number, repeat
    )
    return {
        "us_per_call": us,
        "us_per_sim_ms_rk4": 4 * us,
        "note": "one evaluation; an RK4 ms needs 4",
    }


def mujoco_model(
    timestep: float, friction: bool, integrator: str = "RK4", robot: str = "planar_4rrr"
) -> tuple[Any, Any, Any]:
    """``(MjModel, MjData, RobotModel)`` of a robot from its MJCF export (:mod:`ccrobot.model.mjcf`)."""
    import mujoco

    from ccrobot.model.convert import rebased
    from ccrobot.model.mjcf import mjcf_string

    r = rebased(load_robot(robot))  # MuJoCo's qpos = 0 closed
    m = mujoco.MjModel.from_xml_string(
        mjcf_string(r, friction=friction, timestep=timestep, integrator=integrator)
    )
    return m, mujoco.MjData(m), r


def bench_mujoco(
    n_ms: int = 1000,
    repeat: int = 5,
    timestep: float = 1e-3,
    integrator: str = "RK4",
    robot: str = "planar_4rrr",
) -> dict[str, Any]:
    """µs per simulated ms of MuJoCo ``mj_step`` on the exported MJCF (friction on)."""
    import mujoco

    m, d, r = mujoco_model(timestep, True, integrator, robot)
    q0 = r.q_home
    taus = robot_torques(r, n_ms)
    nsub = max(1, round(1e-3 / timestep))

    def run() -> None:
        mujoco.mj_resetData(m, d)
        d.qpos[:] = q0
        for tau in taus:
            d.ctrl[:] = tau
            mujoco.mj_step(m, d, nsub)

    us = 1e6 * cpu_best(run, 1, repeat) / n_ms
    return {
        "us_per_sim_ms": us,
        "timestep": timestep,
        "integrator": integrator,
        "version": mujoco.__version__,
    }


def main() -> None:  # pragma: no cover - manual use
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-ms", type=int, default=1000)
    ap.add_argument("--robot", default="planar_4rrr")
    args = ap.parse_args()
    print(json.dumps(bench_plant(args.n_ms, args.robot), indent=2))


if __name__ == "__main__":  # pragma: no cover
    main()


__all__ = [
    "GOAL_US_PER_SIM_MS",
    "CompiledPlant",
    "bench_compiled_plant",
    "bench_mujoco",
    "bench_pinocchio_constraint_dynamics",
    "bench_plant",
]
