"""The simulated robot: constrained dynamics, friction, disturbance, environment, sensors.

Quick start::

    import ccrobot
    from ccrobot.control.redundancy import resolve_redundancy
    from ccrobot.sim import MassSpringDamper, Plant

    robot = ccrobot.load_robot("planar_4rrr")
    plant = Plant(robot, environment=MassSpringDamper.paper())
    plant.step(resolve_redundancy(robot, plant.q, [1.0, 0.0, 0.0]), 1e-3)
    meas = plant.measure()
"""

from ccrobot.laws.friction import FRICTION_VELOCITY_SCALE, friction_torque
from ccrobot.sim.disturbance import DISTURBANCE_KINDS, DisturbanceConfig
from ccrobot.sim.environment import BoundEnvironment, MassSpringDamper, Wall
from ccrobot.sim.faults import ACTUATOR_FAULT_KINDS, ActuatorFault, FaultConfig, SensorDropout
from ccrobot.sim.plant import DEFAULT_DT, EnergyLedger, Plant, PlantState
from ccrobot.sim.sensors import CHANNELS, SensorConfig

__all__ = [
    "ACTUATOR_FAULT_KINDS",
    "ActuatorFault",
    "FaultConfig",
    "SensorDropout",
    "CHANNELS",
    "DEFAULT_DT",
    "DISTURBANCE_KINDS",
    "FRICTION_VELOCITY_SCALE",
    "BoundEnvironment",
    "DisturbanceConfig",
    "EnergyLedger",
    "MassSpringDamper",
    "Plant",
    "PlantState",
    "SensorConfig",
    "Wall",
    "friction_torque",
]
