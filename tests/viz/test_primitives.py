"""Viewer geometry of third-party models: missing meshes become primitive sticks; MJCF visuals load.

Known answers: the Gepetto five-bar's rods are 0.2 m and 0.25 m long, so
their sticks are; the world placement of a stick's far end is the child
joint's origin (1e-12 m).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from ccrobot.model import load_robot
from ccrobot.viz.scene import RobotScene, read_visuals

GEPETTO = Path(__file__).resolve().parents[1] / "data" / "gepetto_five_bar" / "robot.urdf"


def test_missing_meshes_are_drawn_as_sticks():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(GEPETTO, task="effector", coordinates="x z")
    shapes = read_visuals(robot)
    assert {s.kind for s in shapes} == {"cylinder", "sphere"}  # every mesh file is missing
    sticks = {(s.link, s.name): s for s in shapes if s.kind == "cylinder"}
    lengths = sorted(round(s.size[1], 12) for (lk, _), s in sticks.items() if lk.startswith("rod"))
    assert lengths == [0.2, 0.2, 0.25, 0.25, 0.25]  # rod1_2 carries the cut frame and the effector
    # the far end of rod1's stick sits on the elbow joint at q_home
    scene = RobotScene(robot, shapes)
    links, _ = scene.placements(robot.q_home)
    st = next(s for (lk, _), s in sticks.items() if lk == "rod1")
    end = links["rod1"] @ st.origin @ np.array([0.0, 0.0, st.size[1] / 2, 1.0])
    import pinocchio as pin

    pin.framesForwardKinematics(robot.model, robot.data, robot.q_home)
    elbow = robot.data.oMf[robot.model.getFrameId("rod1_2", pin.FrameType.BODY)].translation
    assert np.max(np.abs(end[:3] - elbow)) <= 1e-12


def test_mjcf_robot_visuals_come_from_its_description(tmp_path, robots):
    pytest.importorskip("mujoco")
    from ccrobot.model.mjcf import mjcf_string

    xml = tmp_path / "five_bar.xml"
    xml.write_text(mjcf_string(robots["five_bar"]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(xml, coordinates="x y")
    shapes = read_visuals(robot)
    assert shapes and all(s.kind in ("box", "cylinder", "sphere") for s in shapes)
    RobotScene(robot, shapes)  # every visual link has a Pinocchio body frame
