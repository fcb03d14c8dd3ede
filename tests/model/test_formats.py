"""One mechanism, three loop formats: the ankle as a project URDF, as MJCF and in the Gepetto layout.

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
