"""ccrobot: model-based control of redundantly actuated closed-chain robots.

Quick start::

    import ccrobot
    robot = ccrobot.load_robot("planar_4rrr")
    q = robot.inverse_kinematics(robot.home_pose)
"""

from __future__ import annotations

__version__ = "0.1.0"

from ccrobot.errors import CcrobotError  # noqa: E402
from ccrobot.model import RobotModel, available_robots, load_robot  # noqa: E402


def __getattr__(name: str):
    # run_scenario / load_run pull in the simulation stack: import it on first use only
    if name in ("run_scenario", "load_run", "load_scenario"):
        from ccrobot import experiments

        return getattr(experiments, name)
    raise AttributeError(f"module 'ccrobot' has no attribute {name!r}")


__all__ = [
    "CcrobotError",
    "RobotModel",
    "__version__",
    "available_robots",
    "load_robot",
    "load_run",
    "load_scenario",
    "run_scenario",
]
