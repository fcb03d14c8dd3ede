"""Reference environment wrenches for the law tests, typed from the formulas of ccrobot.sim.environment."""

from __future__ import annotations

import math

import numpy as np


def reference_environment(env, x, xdot):
    """``(F_r, P, V, pose)`` of a bound sim environment, written from the sim module's formulas."""
    if hasattr(env, "nt"):  # wall
        n, k, b = env.nt, env.k, env.b
        d, dd = env.offset - float(n @ x), -float(n @ xdot)
        f = max(0.0, k * d + b * dd) if d > 0 else 0.0
        P = (f - k * d) * dd if d > 0 else 0.0
        return -f * n, P, (0.5 * k * d * d if d > 0 else 0.0), x + d * n
    dlt = x - env.rest_pose
    coords = env._robot.task_coordinates
    if "yaw" in coords:
        i = coords.index("yaw")
        dlt[i] = (dlt[i] + math.pi) % (2 * math.pi) - math.pi
    if not env.attached:
        return np.zeros(len(x)), 0.0, 0.0, env.rest_pose
    return (
        env.Be @ xdot + env.Ke @ dlt,
        float(xdot @ env.Be @ xdot),
        0.5 * dlt @ env.Ke @ dlt,
        env.rest_pose,
    )
