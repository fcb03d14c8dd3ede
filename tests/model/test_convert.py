"""``ccrobot convert``: any model as a project URDF closed at ``q = 0``, and as MJCF.

Independent answers: the converted model is the same mechanism (task-space
mass matrix and bias equal to 1e-9 relative at the same task pose, joint
coordinates shifted by exactly ``q_home``); MuJoCo's own constraint
violation of the exported MJCF at ``qpos = 0`` is ≤ 1e-9 m.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from ccrobot.cli import main
from ccrobot.model import load_robot
from ccrobot.model.convert import project_urdf, rebased
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import parse_robot_description

GEPETTO = Path(__file__).resolve().parents[1] / "data" / "gepetto_five_bar" / "robot.urdf"


def _gepetto() -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(GEPETTO, task="effector", coordinates="x z")


def test_project_urdf_is_closed_at_zero_and_the_same_mechanism():
    src = _gepetto()
    assert np.any(src.q_home)
    out = RobotModel(parse_robot_description(project_urdf(src), "converted.urdf"))
    assert out.assembly.converged and out.assembly.iterations == 0
    assert out.constraint_residual(np.zeros(out.n_tree)) <= 1e-9
    assert out.actuated_joint_names == src.actuated_joint_names
    assert out.task_coordinates == src.task_coordinates
    np.testing.assert_allclose(out.home_pose, src.home_pose, atol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(4):
        # (home is 0.6 mm inside the reach boundary below it: sample upwards)
        x = src.home_pose + np.array([rng.uniform(-0.03, 0.03), rng.uniform(0.01, 0.05)])
        xd = rng.uniform(-0.2, 0.2, 2)
        q_src = src.inverse_kinematics(x)
        q_out = out.inverse_kinematics(x)
        np.testing.assert_allclose(q_out, q_src - src.q_home, atol=1e-9)
        M1, h1 = src.task_dynamics(q_src, xd)
        M2, h2 = out.task_dynamics(q_out, xd)
        assert np.max(np.abs(M1 - M2)) <= 1e-9 * np.max(np.abs(M1))
        assert np.max(np.abs(h1 - h2)) <= 1e-9 * np.max(np.abs(h1))


def test_shipped_robot_converts_to_itself(robots):
    src = robots["planar_4rrr"]
    assert rebased(src) is src
    out = RobotModel(parse_robot_description(project_urdf(src), "again.urdf"))
    q = src.inverse_kinematics(src.home_pose + np.array([0.01, -0.01, 0.05]))
    np.testing.assert_allclose(out.mass_matrix(q), src.mass_matrix(q), atol=1e-14)
    np.testing.assert_allclose(out.constraint_jacobian(q), src.constraint_jacobian(q), atol=1e-14)


def test_convert_command_writes_urdf_and_mjcf(tmp_path, capsys):
    mujoco = pytest.importorskip("mujoco")
    opts = ["--task", "effector", "--coordinates", "x z"]
    urdf, xml = tmp_path / "five.urdf", tmp_path / "five.xml"
    assert main(["convert", str(GEPETTO), str(urdf), *opts]) == 0
    assert main(["convert", str(GEPETTO), str(xml), *opts]) == 0
    out, err = capsys.readouterr()
    assert "re-based to q_home" in out and "warning:" in err and "Traceback" not in err
    assert main(["check", str(urdf), "--json"]) == 0
    m = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(m)
    d.qpos[:] = 0.0
    mujoco.mj_forward(m, d)
    eq_rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq_rows.any() and np.max(np.abs(d.efc_pos[eq_rows])) <= 1e-9
    assert main(["convert", str(GEPETTO), str(tmp_path / "five.sdf"), *opts]) == 2
    assert "must end in .urdf, .xml or .mjcf" in capsys.readouterr().err
