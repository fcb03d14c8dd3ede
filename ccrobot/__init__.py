"""ccrobot: model-based control of redundantly actuated closed-chain robots.

Quick start::

    import ccrobot
    robot = ccrobot.load_robot("planar_4rrr")
    q = robot.inverse_kinematics(robot.home_pose)
"""

from __future__ import annotations

from ccrobot._version import __version__
from ccrobot.errors import CcrobotError
from ccrobot.model import RobotModel, available_robots, load_robot


def __getattr__(name: str):
    # run_scenario / load_run pull in the simulation stack: import it on first use only
    if name in ("run_scenario", "load_run", "load_scenario"):
        from ccrobot import experiments

        return getattr(experiments, name)
    if name == "experiments":
        import ccrobot.experiments as experiments

        return experiments
    if name == "register_controller":
        from ccrobot.control.registry import register_controller

        return register_controller
    if name == "register_environment":
        from ccrobot.sim.registry import register_environment

        return register_environment
    raise AttributeError(f"module 'ccrobot' has no attribute {name!r}")


__all__ = [
    "CcrobotError",
    "RobotModel",
    "__version__",
    "available_robots",
    "load_robot",
    "load_run",
    "load_scenario",
    "register_controller",
    "register_environment",
    "run_scenario",
]
