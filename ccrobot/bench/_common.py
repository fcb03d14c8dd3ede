"""Shared pieces of the benchmarks: CPU timing, the paper's plant-only scenario, open-loop torques.

CPU time is ``time.process_time`` (the machine may be shared), the best of a
few repeats.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np


def cpu_best(fn: Callable[[], Any], number: int, repeat: int) -> float:
    """Best CPU seconds per call of ``fn`` over ``repeat`` runs of ``number`` calls."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, time.process_time() - t0)
    return best / number


def paper_plant_config(
    duration: float = 1.0, friction: bool = True, env: bool = True, robot: str = "planar_4rrr"
) -> Any:
    """The benchmark plant's scenario: ``robot`` at rest at home, no controller (the 4RRR: the
    paper's environment (44) attached when ``env``; other robots: free space)."""
    from ccrobot.experiments.config import load_scenario
    from ccrobot.model.loader import load_robot

    r = load_robot(robot)
    home = [float(v) for v in r.home_pose]
    over: dict[str, Any] = {
        "duration": duration,
        "plant.friction": friction,
        "controller.type": "none",
        "trajectory.kind": "constant",
        "trajectory.center": home,
        "trajectory.amplitude": [0.0] * r.n_task,
        "trajectory.frequency_hz": [0.0] * r.n_task,
        "trajectory.phase": [0.0] * r.n_task,
        "robot": robot,
    }
    env = env and robot == "planar_4rrr"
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


def open_loop_torques(n_ms: int, n_act: int, scale: float = 0.5) -> np.ndarray:
    """The open-loop torque sequence of :func:`ccrobot.bench.plant.bench_plant` (N m), shape (n_ms, n_act)."""
    k = np.arange(n_act)
    return np.array(
        [scale * np.sin(2 * np.pi * (1.0 + 0.3 * k) * i * 1e-3 + k) for i in range(n_ms)]
    )


def robot_torques(robot: Any, n_ms: int, scale: float = 0.5) -> np.ndarray:
    """:func:`open_loop_torques` on top of the torque that holds ``robot`` still at home.

    The holding torque balances gravity there (minimum-norm split of the task-space
    ``h̄(q_home, 0)``; zero for a planar robot in the horizontal plane), so a
    spatial robot does not fall to the edge of its workspace during the benchmark.
    """
    from ccrobot.control.redundancy import resolve_redundancy

    _, hbar = robot.task_dynamics(robot.q_home, np.zeros(robot.n_task))
    hold = resolve_redundancy(robot, robot.q_home, hbar)
    return hold[None, :] + open_loop_torques(n_ms, robot.n_act, scale)


__all__ = ["cpu_best", "open_loop_torques", "paper_plant_config", "robot_torques"]
