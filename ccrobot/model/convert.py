"""Writing any loaded model as a project URDF whose ``q = 0`` is the assembled home.

Re-basing: every revolute joint ``j`` keeps its axis ``a_j`` and gets the
origin ``T_j · Rot(a_j, q_home,j)``; the child link's frame (and everything
placed in it: inertia, visuals, child joints, loop-joint sides, the task
frame) is unchanged, so the new coordinates are ``q' = q − q_home`` and the
new file is closed at ``q' = 0`` (its assembly takes zero steps). The loops,
the actuation and the task are written as ``<loop_joint>``, ``<transmission>``
and ``<task>`` (:mod:`ccrobot.model.urdf`), whatever format they came from.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ccrobot.errors import ModelProblem, OutputError
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import parse_robot_description


def _fmt(*vals: float) -> str:
    return " ".join(repr(0.0 if abs(float(v)) < 1e-300 else float(v)) for v in vals)


def _pose_attrs(T: np.ndarray) -> dict[str, str]:
    rpy = pin.rpy.matrixToRpy(np.asarray(T[:3, :3], dtype=float))
    return {"xyz": _fmt(*T[:3, 3]), "rpy": _fmt(*rpy)}


def _transform(elem: ET.Element | None) -> np.ndarray:
    T = np.eye(4)
    if elem is None:
        return T
    xyz = [float(v) for v in elem.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in elem.get("rpy", "0 0 0").split()]
    T[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    T[:3, 3] = xyz
    return T


def project_urdf(robot: RobotModel) -> str:
    """The project URDF of ``robot`` with ``q = 0`` at its ``q_home`` (see the module docstring)."""
    desc = robot.description
    root = ET.fromstring(desc.xml)
    for tag in ("loop_joint", "loop", "transmission", "task"):
        for e in root.findall(tag):
            root.remove(e)
    q_home = {n: float(v) for n, v in zip(robot.joint_names, robot.q_home, strict=True)}
    for j in root.findall("joint"):
        name = j.get("name", "")
        if j.get("type") != "revolute" or abs(q_home.get(name, 0.0)) == 0.0:
            continue
        ax = j.find("axis")
        a = np.array(
            [float(v) for v in (ax.get("xyz", "1 0 0") if ax is not None else "1 0 0").split()]
        )
        a /= np.linalg.norm(a)
        T = _transform(j.find("origin"))
        R = np.eye(4)
        R[:3, :3] = pin.exp3(a * q_home[name])
        o = j.find("origin")
        if o is None:
            o = ET.SubElement(j, "origin")
        o.attrib.update(_pose_attrs(T @ R))
    for lp in desc.loops:
        e = ET.SubElement(root, "loop_joint", name=lp.name, type=lp.type)
        ET.SubElement(e, "link1", link=lp.link1, **_pose_attrs(lp.origin1))
        ET.SubElement(e, "link2", link=lp.link2, **_pose_attrs(lp.origin2))
        if lp.type == "revolute":
            ET.SubElement(e, "axis", xyz=_fmt(*lp.axis))
            if lp.damping or lp.friction:
                ET.SubElement(e, "dynamics", damping=repr(lp.damping), friction=repr(lp.friction))
    for n in desc.actuated:
        tr = ET.SubElement(root, "transmission", name=f"{n}_transmission")
        ET.SubElement(tr, "type").text = "transmission_interface/SimpleTransmission"
        je = ET.SubElement(tr, "joint", name=n)
        ET.SubElement(je, "hardwareInterface").text = "hardware_interface/EffortJointInterface"
    task = desc.task
    assert task is not None  # a RobotModel always has one
    attrs = {
        "link": task.link,
        "coordinates": " ".join(task.coordinates),
        **_pose_attrs(task.origin),
    }
    if task.home is not None:
        attrs["home"] = _fmt(*task.home)
    ET.SubElement(root, "task", **attrs)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def rebased(robot: RobotModel) -> RobotModel:
    """``robot`` itself if ``q_home = 0``, else the model of :func:`project_urdf` (same mechanism)."""
    if not np.any(robot.q_home):
        return robot
    desc = parse_robot_description(project_urdf(robot), robot.description.path)
    out = RobotModel(desc, mass_scale=robot.mass_scale)
    if out.assembly.iterations != 0:
        raise ModelProblem(
            f"{robot.description.path}: the re-based model is not closed at q = 0 "
            f"(residual {out.assembly.residual:.3e}); the assembly did not converge"
        )
    return out


def write_text_atomically(text: str, out: str | Path, what: str) -> None:
    """Write ``text`` to ``out`` through a temporary file beside it.

    Raises:
        OutputError: ``out`` cannot be written.
    """
    p = Path(out)
    tmp = p.with_name(f".{p.name}.tmp")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text)
        tmp.replace(p)
    except OSError as exc:
        raise OutputError(f"{p}: cannot write the {what} ({exc})") from None


__all__ = ["project_urdf", "rebased", "write_text_atomically"]
