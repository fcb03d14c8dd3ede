"""Benchmark of :class:`~ccrobot.sim.Plant`: CPU time per simulated millisecond.

The configuration is the paper's closed loop without the controller: the
4RRR with joint friction and the attached paper environment (eq. 44,
``Me = 0.5 I``, ``Be = I``, ``Ke = 10 I``), stepped at the 1 kHz control
tick with the default plant step. Speed goals live here, not in tests.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.model.robot import load_robot
from ccrobot.sim.environment import MassSpringDamper
from ccrobot.sim.plant import DEFAULT_DT, Plant

#: Cost goal of the plant [CPU µs per simulated ms].
GOAL_US_PER_SIM_MS = 60.0


def bench_plant(n_ms: int = 1000, robot: str = "planar_4rrr") -> dict[str, float | int | str]:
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
    plant = Plant(model, environment=MassSpringDamper.paper(), friction=True, dt=DEFAULT_DT)
    tick = 1e-3
    k = np.arange(model.n_act)
    taus = [0.5 * np.sin(2 * np.pi * (1.0 + 0.3 * k) * i * tick + k) for i in range(n_ms)]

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
        plant._solve(plant._stage(0.0, q, v), tau0)  # the benchmark measures the private hot path
    cpu_eval = time.process_time() - t0

    sub_per_ms = max(1, math.ceil(tick / plant.substep - 1e-9))
    return {
        "robot": robot,
        "environment": "MassSpringDamper.paper() attached, friction on",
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


__all__ = ["GOAL_US_PER_SIM_MS", "bench_plant"]
