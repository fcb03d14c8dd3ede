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

__all__ = ["CcrobotError", "RobotModel", "__version__", "available_robots", "load_robot"]
