"""Finding and loading robots: shipped names and URDF paths → :class:`~ccrobot.model.robot.RobotModel`."""

from __future__ import annotations

from pathlib import Path

from ccrobot.errors import UrdfError
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import RobotDescription, read_robot_description

#: File suffixes read as MJCF.
MJCF_SUFFIXES = (".xml", ".mjcf")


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
    """Path of a shipped robot name, or the given robot file path."""
    s = str(name_or_path)
    p = Path(s)
    if p.suffix.lower() in (".urdf", *MJCF_SUFFIXES) or p.exists() or "/" in s or "\\" in s:
        return p
    cand = robot_directory() / f"{s}.urdf"
    if cand.is_file():
        return cand
    raise UrdfError(
        f"unknown robot {s!r}; shipped robots: {', '.join(available_robots())} "
        "(or give a .urdf, .xml or .mjcf path)"
    )


def read_description(path: str | Path) -> RobotDescription:
    """The description of a robot file: MJCF for :data:`MJCF_SUFFIXES`, else the project URDF."""
    p = Path(path)
    if p.suffix.lower() in MJCF_SUFFIXES:
        from ccrobot.model.mjcf_import import read_mjcf_description

        return read_mjcf_description(p)
    return read_robot_description(p)


def load_robot(name_or_path: str | Path = "planar_4rrr") -> RobotModel:
    """Load a shipped robot by name (``planar_4rrr``, ``planar_3rrr``, ``five_bar``) or a URDF path.

    Raises:
        UrdfError: no model can be built (missing/invalid file or element).
    """
    return RobotModel(read_description(resolve_robot_path(name_or_path)))


__all__ = ["available_robots", "load_robot", "resolve_robot_path", "robot_directory"]
