"""The Gepetto sidecar format (toolbox-parallel-robots): ``robot.urdf`` + ``robot.yaml``.

The URDF describes the open tree (a third-party URDF: no ``<loop_joint>``,
no ``<task>``, often not assembled at ``q = 0``); the YAML file beside it
closes the loops and names the motors::

    closed_loop: [['closedloop1_A', 'closedloop1_B'], ...]   # frame pairs
    type: ['6d', '3d', ...]                                  # per pair
    name_mot: ['mot1', 'mot2', ...]                          # actuated joints
    joint_name: []                                           # spherical tree joints
    joint_type: []

A frame is a link name or a joint name (a URDF joint's frame is its child
link's frame, so the pair's frames coincide when the loop is closed). Pair
type ``3d`` is a point contact — a ``spherical`` cut, 3 rows — and ``6d`` a
rigid one — a ``fixed`` cut, 6 rows (:mod:`ccrobot.model.cuts`).
``joint_name``/``joint_type`` list tree joints that the toolbox replaces by
spherical joints; ccrobot trees are 1-DOF revolute, so a non-empty list is an
error that says so.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ccrobot.errors import UrdfError
from ccrobot.model.urdf import LoopJoint, RobotDescription, check_actuated, parse_robot_description

#: Sidecar pair type → loop cut type.
PAIR_TYPES = {"3d": "spherical", "6d": "fixed"}


def sidecar_path(urdf: str | Path) -> Path | None:
    """The sidecar beside ``urdf``: ``<stem>.yaml``, else ``robot.yaml``; ``None`` if neither exists."""
    p = Path(urdf)
    for cand in (p.with_suffix(".yaml"), p.parent / "robot.yaml"):
        if cand.is_file():
            return cand
    return None


def _load_yaml(path: Path) -> dict:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"{path}: cannot read the sidecar ({exc})") from None
    except yaml.YAMLError as exc:
        raise UrdfError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise UrdfError(
            f"{path}: the sidecar must be a YAML mapping with closed_loop, type, name_mot"
        )
    return data


def _string_list(data: dict, key: str, path: Path, *, required: bool) -> list:
    v = data.get(key)
    if v is None:
        if required:
            raise UrdfError(f"{path}: the sidecar has no {key!r} list")
        return []
    if not isinstance(v, list):
        raise UrdfError(f"{path}: {key!r} must be a list, got {type(v).__name__}")
    return v


def apply_sidecar(desc: RobotDescription, yaml_path: str | Path) -> RobotDescription:
    """The description of a third-party URDF with the sidecar's loops and motors.

    Raises:
        UrdfError: the sidecar is malformed or names a frame or joint the URDF lacks.
    """
    path = Path(yaml_path)
    data = _load_yaml(path)
    pairs = _string_list(data, "closed_loop", path, required=True)
    types = _string_list(data, "type", path, required=False) or ["6d"] * len(pairs)
    motors = _string_list(data, "name_mot", path, required=True)
    spherical = _string_list(data, "joint_name", path, required=False)
    if spherical:
        raise UrdfError(
            f"{path}: joint_name lists tree joints {spherical} to be made spherical; ccrobot trees have "
            "1-DOF revolute joints only (write each spherical joint as three revolute joints)"
        )
    if len(types) != len(pairs):
        raise UrdfError(
            f"{path}: {len(pairs)} closed_loop pairs but {len(types)} entries in 'type' (one per pair)"
        )
    frames = {lk: (lk, np.eye(4)) for lk in desc.links}
    frames.update(desc.frames)
    loops = []
    used: set[str] = set()
    for k, (pair, t) in enumerate(zip(pairs, types, strict=True), start=1):
        if not (
            isinstance(pair, list) and len(pair) == 2 and all(isinstance(f, str) for f in pair)
        ):
            raise UrdfError(f"{path}: closed_loop entry {k} is {pair!r}; give two frame names")
        if t not in PAIR_TYPES:
            raise UrdfError(
                f"{path}: type {t!r} of closed_loop pair {k}; use one of {', '.join(PAIR_TYPES)}"
            )
        ends = []
        for f in pair:
            if f not in frames:
                raise UrdfError(
                    f"{path}: closed_loop pair {k} names frame {f!r}, which is neither a link nor a joint "
                    f"of {desc.path}"
                )
            ends.append(frames[f])
        (l1, T1), (l2, T2) = ends
        if l1 == l2:
            raise UrdfError(
                f"{path}: closed_loop pair {k} ({pair[0]}, {pair[1]}) lies on one link {l1!r}"
            )
        name = f"loop{k}_{pair[0]}_{pair[1]}"
        if name in used:
            raise UrdfError(f"{path}: closed_loop pair {k} repeats {pair}")
        used.add(name)
        loops.append(LoopJoint(name, l1, l2, T1, T2, np.array([0.0, 0.0, 1.0]), type=PAIR_TYPES[t]))
    check_actuated(desc, motors, str(path), "name_mot joint")
    return RobotDescription(
        desc.path,
        desc.name,
        desc.xml,
        desc.links,
        desc.joints,
        desc.loops + tuple(loops),
        tuple(motors),
        desc.task,
        desc.frames,
        desc.notes,
    )


def read_sidecar_robot(urdf: str | Path, yaml_path: str | Path) -> RobotDescription:
    """Read ``urdf`` as a third-party URDF and close it with the sidecar ``yaml_path``."""
    p = Path(urdf)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"{p}: cannot read the file ({exc})") from None
    return apply_sidecar(parse_robot_description(text, str(p), third_party=True), yaml_path)


__all__ = ["PAIR_TYPES", "apply_sidecar", "read_sidecar_robot", "sidecar_path"]
