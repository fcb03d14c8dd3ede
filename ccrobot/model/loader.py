"""Finding and loading robots: shipped names and URDF paths → :class:`~ccrobot.model.robot.RobotModel`."""

from __future__ import annotations

from pathlib import Path

from ccrobot.errors import UrdfError
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import read_robot_description


def robot_directory() -> Path:
    """Directory of the shipped URDFs (installed package data or the checkout's ``urdf/``)."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here / "urdf", here.parent / "urdf"):
        if cand.is_dir():
            return cand
    raise UrdfError("the shipped URDF directory is missing from this installation")


def available_robots() -> list[str]:
    """Names of the shipped robots."""
    try:
        return sorted(p.stem for p in robot_directory().glob("*.urdf"))
    except UrdfError:
        return []


def resolve_robot_path(name_or_path: str | Path) -> Path:
    """Path of a shipped robot name, or the given URDF path."""
    s = str(name_or_path)
    p = Path(s)
    if p.suffix.lower() == ".urdf" or p.exists() or "/" in s or "\\" in s:
        return p
    cand = robot_directory() / f"{s}.urdf"
    if cand.is_file():
        return cand
    raise UrdfError(
        f"unknown robot {s!r}; shipped robots: {', '.join(available_robots())} (or give a .urdf path)"
    )


def load_robot(name_or_path: str | Path = "planar_4rrr") -> RobotModel:
    """Load a shipped robot by name or a URDF path.

    Shipped (:func:`available_robots`): ``planar_4rrr`` (default), ``planar_3rrr``,
    ``five_bar``, ``delta``, ``delta_redundant``, ``ankle``, ``ankle_redundant``.

    Raises:
        UrdfError: no model can be built (missing/invalid file or element).
    """
    return RobotModel(read_robot_description(resolve_robot_path(name_or_path)))


__all__ = ["available_robots", "load_robot", "resolve_robot_path", "robot_directory"]
