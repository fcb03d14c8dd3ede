"""One mechanism, several loop formats: the ankle as a project URDF, as MJCF and in the Gepetto
layout; the ankle and the Delta with URDF+ ``<loop>`` cuts.

The MJCF is our export (``mjcf_string``) read back by ``mjcf_import``; the
Gepetto form is written here from the URDF: the ``<loop_joint>``s become
fixed-joint frame links ``closedloopN_A/B`` on each side, listed as ``3d``
pairs in ``robot.yaml``, the motors as ``name_mot``, no ``<task>``. All three
must give the same task-space quantities — ``M̄``, ``h̄`` and the actuation
Jacobian at the same task pose and velocity (1e-9 relative), and the same
check counts.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from ccrobot.model import load_robot
from ccrobot.model.mjcf import mjcf_string
from ccrobot.model.robot import RobotModel

# (the sidecar has point and rigid pairs only: robots whose cuts are spherical or fixed)
ROBOTS = ["ankle", "ankle_redundant"]


def _gepetto_form(robot: RobotModel, tmp) -> tuple[str, str]:
    """The URDF without loops/task/transmissions plus a sidecar; returns (path, task link)."""
    root = ET.fromstring(robot.description.xml)
    for tag in ("loop_joint", "task", "transmission"):
        for e in root.findall(tag):
            root.remove(e)
    pairs, kinds = [], []
    for k, lp in enumerate(robot.description.loops, start=1):
        names = []
        for side, link, T in (("A", lp.link1, lp.origin1), ("B", lp.link2, lp.origin2)):
            name = f"closedloop{k}_{side}"
            ET.SubElement(root, "link", name=name)
            j = ET.SubElement(root, "joint", name=f"{name}_frame", type="fixed")
            ET.SubElement(
                j,
                "origin",
                xyz=" ".join(repr(float(v)) for v in T[:3, 3]),
                rpy=" ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(T[:3, :3])),
            )
            ET.SubElement(j, "parent", link=link)
            ET.SubElement(j, "child", link=name)
            names.append(name)
        pairs.append(names)
        kinds.append({"spherical": "3d", "fixed": "6d"}[lp.type])
    d = tmp / robot.name
    d.mkdir()
    (d / "robot.urdf").write_text(ET.tostring(root, encoding="unicode"))
    (d / "robot.yaml").write_text(
        f"closed_loop: {pairs}\ntype: {kinds}\nname_mot: {list(robot.actuated_joint_names)}\n"
        "joint_name: []\njoint_type: []\n"
    )
    return str(d / "robot.urdf"), robot.description.task.link


def _same_task_space(a: RobotModel, b: RobotModel, rng) -> None:
    assert a.task_coordinates == b.task_coordinates and a.n_act == b.n_act
    for _ in range(3):
        x = a.home_pose + rng.uniform(-0.02, 0.02, a.n_task)
        xd = rng.uniform(-0.1, 0.1, a.n_task)
        qa, qb = a.inverse_kinematics(x), b.inverse_kinematics(x)
        Ma, ha = a.task_dynamics(qa, xd)
        Mb, hb = b.task_dynamics(qb, xd)
        Ja, Jb = a.jacobian_actuated_from_task(qa), b.jacobian_actuated_from_task(qb)
        assert np.max(np.abs(Ma - Mb)) <= 1e-9 * np.max(np.abs(Ma))
        assert np.max(np.abs(ha - hb)) <= 1e-9 * np.max(np.abs(ha))
        assert np.max(np.abs(Ja - Jb)) <= 1e-9 * np.max(np.abs(Ja))


@pytest.mark.parametrize("name", ROBOTS)
def test_urdf_mjcf_and_sidecar_forms_agree(robots, name, tmp_path):
    ref = robots[name] if name in robots else load_robot(name)
    rng = np.random.default_rng(11)
    # MJCF (our export, read back)
    xml = tmp_path / f"{name}.xml"
    xml.write_text(mjcf_string(ref))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        via_mjcf = load_robot(xml, coordinates=" ".join(ref.task_coordinates))
    _same_task_space(ref, via_mjcf, rng)
    # Gepetto sidecar
    path, task = _gepetto_form(ref, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        via_yaml = load_robot(path, task=task, coordinates=" ".join(ref.task_coordinates))
    assert via_yaml.n_loops == ref.n_loops and via_yaml.n_constraint_rows == ref.n_constraint_rows
    _same_task_space(ref, via_yaml, rng)


def _xyz_rpy(T: np.ndarray) -> dict[str, str]:
    return {
        "xyz": " ".join(repr(float(v)) for v in T[:3, 3]),
        "rpy": " ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(T[:3, :3])),
    }


def _urdf_plus_form(robot: RobotModel, path, style: str) -> tuple[str, str | None]:
    """The project URDF with its ``<loop_joint>``s written as URDF+ ``<loop>``s.

    ``style``: ``"outer"`` — ``<predecessor link/>``, ``<predecessor_origin/>``, ccrobot's
    ``<task>`` kept; ``"inner"`` (ACDC4Robot's export) — ``<predecessor name><origin/>``,
    ``<sucessor>``, no ``<task>``: the task frame becomes a fixed link ``tool`` (returned,
    for ``load_robot(task=)``). The transmissions stay (URDF+ keeps URDF's elements).
    """
    root = ET.fromstring(robot.description.xml)
    for e in root.findall("loop_joint"):
        root.remove(e)
    tool = None
    if style == "inner":
        root.remove(root.find("task"))
        tool = "tool"
        ET.SubElement(root, "link", name=tool)
        j = ET.SubElement(root, "joint", name="tool_frame", type="fixed")
        ET.SubElement(j, "origin", **_xyz_rpy(robot.description.task.origin))
        ET.SubElement(j, "parent", link=robot.description.task.link)
        ET.SubElement(j, "child", link=tool)
    for lp in robot.description.loops:
        e = ET.SubElement(root, "loop", name=lp.name, type=lp.type)
        for end, link, T in (
            ("predecessor", lp.link1, lp.origin1),
            ("successor", lp.link2, lp.origin2),
        ):
            if style == "outer":
                ET.SubElement(e, end, link=link)
                ET.SubElement(e, f"{end}_origin", **_xyz_rpy(T))
            else:
                tag = "sucessor" if end == "successor" else end
                ET.SubElement(ET.SubElement(e, tag, name=link), "origin", **_xyz_rpy(T))
        ET.SubElement(e, "axis", xyz=" ".join(repr(float(v)) for v in lp.axis))
    path.write_text(ET.tostring(root, encoding="unicode"))
    return str(path), tool


@pytest.mark.parametrize("name", ["delta", "ankle"])
@pytest.mark.parametrize("style", ["outer", "inner"])
def test_urdf_plus_loops_give_the_project_urdfs_dynamics(robots, name, style, tmp_path):
    """Revolute (the Delta: 5-row cuts) and spherical (the ankle) cuts as URDF+ ``<loop>``s:
    the same rows, checks and task-space quantities (1e-9 relative) as the ``<loop_joint>`` file."""
    ref = robots[name] if name in robots else load_robot(name)
    path, tool = _urdf_plus_form(ref, tmp_path / f"{name}.urdf", style)
    if tool is None:
        plus = load_robot(path)
    else:
        with pytest.raises(Exception, match="task"):
            load_robot(path)  # no task frame in the file: the message says to give one
        plus = load_robot(path, task=tool, coordinates=" ".join(ref.task_coordinates))
    assert [lp.type for lp in plus.description.loops] == [lp.type for lp in ref.description.loops]
    assert plus.n_constraint_rows == ref.n_constraint_rows and plus.n_act == ref.n_act
    assert plus.actuated_joint_names == ref.actuated_joint_names
    _same_task_space(ref, plus, np.random.default_rng(5))
    # ccrobot convert writes it as a project URDF (<loop_joint>s, <task>): the same again
    from ccrobot.model.convert import project_urdf
    from ccrobot.model.urdf import parse_robot_description

    text = project_urdf(plus)
    assert "<loop " not in text and text.count("<loop_joint ") == ref.n_loops
    _same_task_space(
        ref, RobotModel(parse_robot_description(text, "converted.urdf")), np.random.default_rng(6)
    )


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda e: e.remove(e.find("successor")), "needs exactly one <successor"),
        (lambda e: e.find("predecessor").set("link", "nowhere"), "names link 'nowhere'"),
        (
            lambda e: ET.SubElement(e.find("predecessor"), "origin", xyz="0 0 0"),
            "gives the predecessor placement twice",
        ),
        (lambda e: e.set("type", "prismatic"), "has type 'prismatic'; use one of"),
    ],
)
def test_urdf_plus_loop_errors_name_the_loop(robots, edit, message, tmp_path):
    from ccrobot.errors import UrdfError
    from ccrobot.model.urdf import read_robot_description

    path = tmp_path / "ankle.urdf"
    _urdf_plus_form(robots["ankle"] if "ankle" in robots else load_robot("ankle"), path, "outer")
    root = ET.fromstring(path.read_text())
    loop = root.find("loop")
    edit(loop)
    path.write_text(ET.tostring(root, encoding="unicode"))
    with pytest.raises(UrdfError, match=message) as err:
        read_robot_description(path)
    assert f"loop {loop.get('name')!r}" in str(err.value)
