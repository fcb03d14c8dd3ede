"""Model call cost: ``RobotModel.inverse_kinematics`` (warm start) and ``task_dynamics``."""

from __future__ import annotations

from typing import Any

import numpy as np

from ccrobot.bench._common import cpu_best


def bench_model(number: int = 2000, repeat: int = 5) -> dict[str, Any]:
    """``RobotModel.inverse_kinematics`` (warm start) and ``task_dynamics`` on the 4RRR [µs]."""
    from ccrobot.model.loader import load_robot

    r = load_robot("planar_4rrr")
    x = r.home_pose + np.array([0.01, -0.02, 0.03])
    q = r.inverse_kinematics(x)
    x2 = x + 1e-4
    xdot = np.array([0.1, -0.1, 0.2])
    ik = 1e6 * cpu_best(lambda: r.inverse_kinematics(x2, q), number // 4, repeat)
    td = 1e6 * cpu_best(lambda: r.task_dynamics(q, xdot), number // 4, repeat)
    return {
        "inverse_kinematics_warm_us": ik,
        "task_dynamics_us": td,
        "goal_ik_us": 50.0,
        "goal_task_dynamics_us": 100.0,
    }


__all__ = ["bench_model"]
