"""Finding and loading robots: shipped names and robot files → :class:`~ccrobot.model.robot.RobotModel`.

Formats, chosen by the file:

* ``.urdf`` with ``<loop_joint>``/``<task>``: the project URDF
  (:mod:`ccrobot.model.urdf`);
* ``.urdf`` with URDF+ ``<loop>`` cuts (read as a third-party file: the task and
  the actuated joints may come from the keyword arguments);
* ``.urdf`` with a sidecar ``<stem>.yaml`` or ``robot.yaml`` beside it: the
  Gepetto layout of toolbox-parallel-robots (:mod:`ccrobot.model.sidecar`);
* ``.xml``/``.mjcf``: MJCF with ``<equality><connect|weld>`` loops
  (:mod:`ccrobot.model.mjcf_import`).

What a file lacks (third-party formats name no task frame) is given by the
keyword arguments of :func:`load_robot`, which also override the file.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ccrobot.errors import UrdfError
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import (
    RobotDescription,
    TaskSpec,
    check_actuated,
    read_robot_description,
    task_coordinates,
)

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
    """The description of a robot file in any supported format (see the module docstring)."""
    p = Path(path)
    if p.suffix.lower() in MJCF_SUFFIXES:
        from ccrobot.model.mjcf_import import read_mjcf_description

        return read_mjcf_description(p)
    if p.is_file():
        from ccrobot.model.sidecar import read_sidecar_robot, sidecar_path

        side = sidecar_path(p)
        if side is not None and "<loop_joint" not in p.read_text(
            encoding="utf-8", errors="replace"
        ):
            return read_sidecar_robot(p, side)
    return read_robot_description(p)


def _words(v: str | Sequence[str] | None, what: str) -> tuple[str, ...] | None:
    if v is None:
        return None
    if isinstance(v, str):
        out = tuple(v.replace(",", " ").split())
    elif isinstance(v, Sequence) and all(isinstance(w, str) for w in v):
        out = tuple(v)
    else:
        raise UrdfError(f"{what} must be a string of names or a list of names, got {v!r}")
    if not out:
        raise UrdfError(f"{what} is empty")
    return out


def apply_options(
    desc: RobotDescription,
    *,
    task: str | None = None,
    coordinates: str | Sequence[str] | None = None,
    actuated: str | Sequence[str] | None = None,
) -> RobotDescription:
    """``desc`` with the task frame, task coordinates and actuated joints supplied or replaced.

    Args:
        task: A link name or a named frame of the file (a URDF joint, an MJCF site).
        coordinates: A subset of ``x y z roll pitch yaw`` (any order, e.g. ``"x y z"``).
        actuated: Joint names in actuator order.

    Raises:
        UrdfError: a name is unknown (the valid ones are listed), or the file
            names no task and ``task``/``coordinates`` do not supply one.
    """
    where = desc.path
    coords = _words(coordinates, "coordinates")
    if coords is not None:
        coords = task_coordinates(coords, f"{where}: coordinates")
    spec = desc.task
    if task is not None:
        if task in desc.links:
            link, T = task, np.eye(4)
        elif task in desc.frames:
            link, T = desc.frames[task]
        else:
            some = sorted(desc.frames)[:12]
            raise UrdfError(
                f"{where}: task {task!r} is neither a link nor a frame of the robot; links: "
                f"{', '.join(desc.links[:12])}{' ...' if len(desc.links) > 12 else ''}; frames: "
                f"{', '.join(some)}{' ...' if len(desc.frames) > 12 else ''}"
            )
        if coords is None and spec is None:
            raise UrdfError(
                f'{where}: give the task coordinates as well (e.g. coordinates="x y z")'
            )
        spec = TaskSpec(link, coords or spec.coordinates, None, np.array(T, dtype=float))
    elif coords is not None:
        if spec is None:
            raise UrdfError(
                f"{where}: the file names no task frame; give task=LINK_OR_FRAME as well"
            )
        spec = TaskSpec(
            spec.link, coords, spec.home if coords == spec.coordinates else None, spec.origin
        )
    if spec is None:
        raise UrdfError(
            f"{where}: the file names no task frame; give one (load_robot(..., task=NAME, "
            'coordinates="x y z"); ccrobot check PATH --task NAME --coordinates "x y z"; '
            "scenario robot_options.task / robot_options.coordinates)"
        )
    names = _words(actuated, "actuated")
    act = desc.actuated
    if names is not None:
        check_actuated(desc, names, where, "actuated joint")
        act = names
    return dataclasses.replace(desc, task=spec, actuated=tuple(act))


def load_robot(
    name_or_path: str | Path = "planar_4rrr",
    task: str | None = None,
    coordinates: str | Sequence[str] | None = None,
    actuated: str | Sequence[str] | None = None,
) -> RobotModel:
    """Load a shipped robot by name or a robot file (URDF, URDF + sidecar YAML, MJCF).

    Args:
        name_or_path: ``planar_4rrr``, ``delta``, ... or a path.
        task: Task frame (a link, a URDF joint frame, an MJCF site or body),
            for files that name none or to override the file's.
        coordinates: Task coordinates, e.g. ``"x y z"`` or ``["roll", "pitch"]``.
        actuated: Actuated joints in actuator order (overrides the file's).

    A model whose loops are open at ``q = 0`` is assembled
    (:mod:`ccrobot.model.assembly`). Notes about the file (a missing mesh)
    are emitted as :class:`UserWarning`.

    Raises:
        UrdfError: no model can be built (missing/invalid file or element, unknown name).
    """
    desc = read_description(resolve_robot_path(name_or_path))
    desc = apply_options(desc, task=task, coordinates=coordinates, actuated=actuated)
    for note in desc.notes:
        warnings.warn(f"{desc.path}: {note}", UserWarning, stacklevel=2)
    return RobotModel(desc)


def load_scenario_robot(config: Any) -> RobotModel:
    """The robot of a scenario configuration: ``robot`` and ``robot_options.*`` (``''`` = the file's)."""

    def opt(key: str) -> str | None:
        try:
            v = config[f"robot_options.{key}"]
        except (KeyError, LookupError):  # a log written before these keys existed
            v = ""
        return str(v) if v else None

    return load_robot(
        str(config["robot"]),
        task=opt("task"),
        coordinates=opt("coordinates"),
        actuated=opt("actuated"),
    )


__all__ = [
    "apply_options",
    "load_scenario_robot",
    "available_robots",
    "load_robot",
    "read_description",
    "resolve_robot_path",
    "robot_directory",
]
