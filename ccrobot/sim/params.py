"""The plant law's parameters (:class:`ccrobot.laws.plant.PlantParams`) from the plant's configuration objects.

Built once, consumed by both engines: :class:`ccrobot.sim.Plant` evaluates
the law with them, the compiled engine packs their runtime fields into its
parameter vector.
"""

from __future__ import annotations

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws.actuation import FAULT_CODES, ActuationParams
from ccrobot.laws.disturbance import DisturbanceParams
from ccrobot.laws.environment import EnvironmentParams
from ccrobot.laws.friction import FrictionParams
from ccrobot.laws.plant import PlantParams
from ccrobot.model.robot import RobotModel
from ccrobot.sim.disturbance import DisturbanceConfig
from ccrobot.sim.environment import BoundEnvironment, BoundMassSpringDamper, BoundWall
from ccrobot.sim.faults import FaultConfig


def environment_params(robot: RobotModel, env: BoundEnvironment | None) -> EnvironmentParams:
    """Spring-damper / wall parameters (zeros for the parts not present)."""
    nt = robot.n_task
    z = np.zeros((nt, nt))
    yaw = robot.task_coordinates.index("yaw") if "yaw" in robot.task_coordinates else -1
    vals = dict(
        Me=z,
        Be=z,
        Ke=z,
        rest=np.array(robot.home_pose, dtype=float),
        wall_normal=np.zeros(nt),
        wall_stiffness=0.0,
        wall_damping=0.0,
        wall_offset=0.0,
        wall=0.0,
        pose_default=np.array(robot.home_pose, dtype=float),
    )
    if isinstance(env, BoundMassSpringDamper):
        vals["rest"] = vals["pose_default"] = np.array(env.rest_pose, dtype=float)
        if env.attached:
            vals["Be"], vals["Ke"] = np.array(env.Be), np.array(env.Ke)
            if env.mass is not None:
                vals["Me"] = np.array(env.mass)
    elif isinstance(env, BoundWall):
        vals.update(
            wall_normal=np.array(env.nt),
            wall_stiffness=float(env.k),
            wall_damping=float(env.b),
            wall_offset=float(env.offset),
            wall=1.0,
        )
    elif env is not None:
        raise ConfigError(f"unknown environment {type(env).__name__}")
    return EnvironmentParams(**vals, yaw_index=yaw)


def actuation_params(
    robot: RobotModel, faults: FaultConfig | None, saturate: bool
) -> ActuationParams:
    """Effort limits (``inf`` when not saturating) and one fault slot per actuator.

    Raises:
        ConfigError: two different faults on one actuator.
    """
    na = robot.n_act
    limit = np.asarray(robot.effort_limit, dtype=float).copy() if saturate else np.full(na, np.inf)
    kind, time, value = np.zeros(na), np.full(na, np.inf), np.zeros(na)
    seen: dict[int, tuple] = {}
    for f in faults.actuators if faults is not None else ():
        key = (f.kind, f.time, f.value)
        if f.actuator in seen and seen[f.actuator] != key:
            raise ConfigError(
                f"actuator {f.actuator}: two different faults {seen[f.actuator]} and {key}; "
                "one fault per actuator is supported"
            )
        seen[f.actuator] = key
        kind[f.actuator] = FAULT_CODES[f.kind]
        time[f.actuator] = f.time
        value[f.actuator] = f.value
    return ActuationParams(limit, kind, time, value)


def plant_params(
    robot: RobotModel,
    environment: BoundEnvironment | None,
    *,
    friction: bool,
    velocity_scale: float,
    mass_scale: float,
    disturbance: DisturbanceConfig | None,
    faults: FaultConfig | None,
    saturate: bool,
) -> PlantParams:
    """The plant law's parameters (``robot`` nominal: the mass scale is a parameter)."""
    fr = FrictionParams.build(
        np.concatenate([robot.joint_friction, robot.loop_friction]),
        np.concatenate([robot.joint_damping, robot.loop_damping]),
        velocity_scale,
        enabled=friction,
    )
    na = robot.n_act
    if disturbance is None:
        dist = DisturbanceParams.build("none", np.zeros(na), 1.0, 0.0)
    else:
        dist = DisturbanceParams.build(
            disturbance.kind,
            disturbance.amplitude_vector(na),
            disturbance.frequency_hz,
            disturbance.phase,
        )
    return PlantParams(
        friction=fr,
        environment=environment_params(robot, environment),
        disturbance=dist,
        actuation=actuation_params(robot, faults, saturate),
        mass_scale=float(mass_scale),
        actuated_index=tuple(int(i) for i in robot.actuated_index),
    )


__all__ = ["actuation_params", "environment_params", "plant_params"]
