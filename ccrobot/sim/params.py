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
from ccrobot.laws.environment import EnvironmentLaw
from ccrobot.laws.friction import FrictionParams
from ccrobot.laws.plant import PlantParams
from ccrobot.model.robot import RobotModel
from ccrobot.sim.disturbance import DisturbanceConfig
from ccrobot.sim.environment import BoundEnvironment, environment_law_params
from ccrobot.sim.faults import FaultConfig


def environment_params(robot: RobotModel, env: BoundEnvironment | None) -> EnvironmentLaw:
    """The environment law's parameters: the bound environment's, or zeros without one."""
    if env is None:
        return environment_law_params(robot)
    law = env.law_params()
    if not isinstance(law, EnvironmentLaw):
        raise ConfigError(
            f"{type(env).__name__}.law_params() returned {type(law).__name__}, which lacks "
            "Me / force / potential / pose (ccrobot.laws.environment.EnvironmentLaw)"
        )
    return law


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
    gravity: tuple[float, float, float] | None = None,
) -> PlantParams:
    """The plant law's parameters (``robot`` nominal: the mass scale is a parameter).

    ``gravity``: the plant's gravity [m/s²] (default: the model's, ``robot.gravity``).
    """
    g0 = tuple(float(v) for v in robot.gravity)
    g = g0 if gravity is None else tuple(float(v) for v in gravity)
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
        gravity=np.array(g),
        model_gravity=g0,  # type: ignore[arg-type]
    )


__all__ = ["actuation_params", "environment_params", "plant_params"]
