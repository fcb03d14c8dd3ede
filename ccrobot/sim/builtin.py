"""The shipped environment kinds: ``none``, ``mass_spring_damper`` (paper eq. 1) and ``wall``.

Each is one registration (:mod:`ccrobot.sim.registry`): its
``environment.*`` keys and a builder from the resolved configuration.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.keys import Key, matrix, vector
from ccrobot.model.robot import RobotModel
from ccrobot.sim.environment import (
    MassSpringDamper,
    Wall,
    default_wall_normal,
    position_axes,
    wall_normal_in_task,
)
from ccrobot.sim.registry import EnvironmentType, register_environment

MASS_SPRING_DAMPER_KEYS: dict[str, Key] = {
    "environment.Me": Key(
        0.5, "matrix", "environment mass matrix (paper eq. 44) [kg, kg m^2]", spd="psd"
    ),
    "environment.Be": Key(
        1.0, "matrix", "environment damping matrix [N s/m, N m s/rad]", spd="psd"
    ),
    "environment.Ke": Key(10.0, "matrix", "environment stiffness matrix [N/m, N m/rad]", spd="psd"),
    "environment.attached": Key(
        True, "bool", "contact point moves with the platform (paper eq. 7)"
    ),
    "environment.rest_pose": Key(
        [], "vector", "environment rest pose x_env; empty = robot home pose [m, rad]"
    ),
}

WALL_KEYS: dict[str, Key] = {
    "environment.wall_normal": Key(
        [],
        "vector",
        "wall normal pointing into free space (normalised): one entry per position axis of the task (x y z present, in order) or 3 (world x, y, z); empty = against plant.gravity (a floor, (0, 0, 1) on the Delta), or (0, -1) for a robot moving in the horizontal plane",
    ),
    "environment.wall_offset": Key(
        -0.45, "float", "free space is normal·p >= offset [m] (default: wall at y = 0.45)"
    ),
    "environment.wall_stiffness": Key(2000.0, "float", "wall stiffness [N/m]", lo=0.0),
    "environment.wall_damping": Key(50.0, "float", "wall damping [N s/m]", lo=0.0),
}


def build_mass_spring_damper(cfg: Mapping[str, Any], robot: RobotModel) -> MassSpringDamper:
    """Paper eq. (1) from ``environment.Me/Be/Ke/rest_pose/attached``."""
    n = robot.n_task
    rest = cfg["environment.rest_pose"]
    rest_pose = None if rest == [] else tuple(vector(rest, n, "environment.rest_pose"))
    return MassSpringDamper(
        Me=matrix(cfg["environment.Me"], n, "environment.Me", "psd"),
        Be=matrix(cfg["environment.Be"], n, "environment.Be", "psd"),
        Ke=matrix(cfg["environment.Ke"], n, "environment.Ke", "psd"),
        rest_pose=rest_pose,
        attached=bool(cfg["environment.attached"]),
    )


def wall_normal_from_config(cfg: Mapping[str, Any], robot: RobotModel) -> tuple[float, ...]:
    """``environment.wall_normal`` as given (checked against the task), or the robot's default.

    The default (empty list) is :func:`~ccrobot.sim.environment.default_wall_normal`
    for ``plant.gravity``, on the task's position axes.
    """
    key = "environment.wall_normal"
    value = cfg[key]
    if value == []:
        gravity = vector(cfg["plant.gravity"], 3, "plant.gravity")
        nt = default_wall_normal(robot, gravity)
        return tuple(float(nt[robot.task_coordinates.index(c)]) for c in position_axes(robot))
    normal = np.atleast_1d(np.asarray(value, dtype=float))
    wall_normal_in_task(normal, robot, key)  # the message names the key and the axes
    return tuple(float(v) for v in normal)


def build_wall(cfg: Mapping[str, Any], robot: RobotModel) -> Wall:
    """A unilateral wall (floor) from ``environment.wall_*``."""
    normal = wall_normal_from_config(cfg, robot)
    if np.linalg.norm(normal) < 1e-12:
        raise ConfigError("environment.wall_normal must be a non-zero vector")
    return Wall(
        normal=normal,
        offset=float(cfg["environment.wall_offset"]),
        stiffness=float(cfg["environment.wall_stiffness"]),
        damping=float(cfg["environment.wall_damping"]),
    )


register_environment(EnvironmentType("none", lambda cfg, robot: None, {}, "free space"))
register_environment(
    EnvironmentType(
        "mass_spring_damper",
        build_mass_spring_damper,
        MASS_SPRING_DAMPER_KEYS,
        "attached mass-spring-damper, paper eq. (1)",
    )
)
register_environment(
    EnvironmentType("wall", build_wall, WALL_KEYS, "unilateral wall or floor (half-space)")
)

__all__ = [
    "MASS_SPRING_DAMPER_KEYS",
    "WALL_KEYS",
    "build_mass_spring_damper",
    "build_wall",
    "wall_normal_from_config",
]
