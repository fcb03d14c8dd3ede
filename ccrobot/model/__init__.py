"""Robot models: URDF + loop closures -> Pinocchio, kinematics, task dynamics.

Submodules: :mod:`~ccrobot.model.urdf` (the URDF extension, read),
:mod:`~ccrobot.model.robot` (:class:`RobotModel`), :mod:`~ccrobot.model.loader`
(shipped names and paths), :mod:`~ccrobot.model.check`
(``ccrobot check``), :mod:`~ccrobot.model.mjcf` (MJCF export, ``ccrobot export-mjcf``),
:mod:`~ccrobot.model.mjcf_import` (MJCF import).
"""

from ccrobot.model.loader import available_robots, load_robot, resolve_robot_path
from ccrobot.model.robot import RobotModel

__all__ = ["RobotModel", "available_robots", "load_robot", "resolve_robot_path"]
