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
from ccrobot.sim.environment import MassSpringDamper, Wall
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
        [0.0, -1.0],
        "vector",
        "wall normal in the (x, y) plane pointing into free space (normalised)",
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


def build_wall(cfg: Mapping[str, Any], robot: RobotModel) -> Wall:
    """A half-plane wall from ``environment.wall_*``."""
    normal = vector(cfg["environment.wall_normal"], 2, "environment.wall_normal")
    if np.linalg.norm(normal) < 1e-12:
        raise ConfigError("environment.wall_normal must be a non-zero (x, y) vector")
    return Wall(
        normal=(float(normal[0]), float(normal[1])),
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
register_environment(EnvironmentType("wall", build_wall, WALL_KEYS, "unilateral half-plane wall"))

__all__ = ["MASS_SPRING_DAMPER_KEYS", "WALL_KEYS", "build_mass_spring_damper", "build_wall"]
