"""Robot models: URDF + loop closures -> Pinocchio, kinematics, task dynamics."""

from ccrobot.model.robot import RobotModel, available_robots, load_robot, resolve_robot_path

__all__ = ["RobotModel", "available_robots", "load_robot", "resolve_robot_path"]
