"""Tests of ccrobot.model.mjcf and ``ccrobot export-mjcf``.

The exported model's constrained task acceleration must match the rigid
model (RobotModel.task_dynamics) to 2e-3 relative despite MuJoCo's soft
equality constraints (measured ~1e-5 with the exported solref/solimp).
"""

from __future__ import annotations

import contextlib
import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ccrobot
from ccrobot.cli import main
from ccrobot.model.mjcf import export_mjcf, mjcf_string

ROBOTS = ["planar_4rrr", "planar_3rrr", "five_bar"]


@pytest.mark.parametrize("name", ROBOTS)
def test_mjcf_structure(robots, name):
    robot = robots[name]
    root = ET.fromstring(mjcf_string(robot))
    joints = [j.get("name") for j in root.iter("joint")]
    assert joints == list(robot.joint_names)
    assert len(list(root.iter("connect"))) == robot.n_loops
    motors = [m.get("joint") for m in root.iter("motor")]
    assert motors == list(robot.actuated_joint_names)
    by_name = {j.get("name"): j for j in root.iter("joint")}
    for jn, b, fc in zip(robot.joint_names, robot.joint_damping, robot.joint_friction, strict=True):
        assert (
            float(by_name[jn].get("damping")) == b and float(by_name[jn].get("frictionloss")) == fc
        )
    masses = sorted(float(i.get("mass")) for i in root.iter("inertial"))
    assert masses == pytest.approx(
        sorted(robot.model.inertias[j].mass for j in range(1, robot.model.njoints))
    )
    assert [s.get("name") for s in root.iter("site")] == ["task"]
    assert "damping" not in {
        k for j in ET.fromstring(mjcf_string(robot, friction=False)).iter("joint") for k in j.attrib
    }


def _mujoco_task_acceleration(mujoco, m, q, v, tau):
    """``ẍ = J_site q̈ + J̇_site v`` (J̇ v by a forward difference of the site Jacobian along v)."""
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "task")

    def jac(qq):
        d = mujoco.MjData(m)
        d.qpos[:] = qq
        mujoco.mj_forward(m, d)
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, jr, sid)
        return jp, jr

    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.ctrl[:] = q, v, tau
    mujoco.mj_forward(m, d)
    eps = 1e-7
    jp0, jr0 = jac(q)
    jp1, jr1 = jac(q + eps * v)
    lin = jp0 @ d.qacc + (jp1 - jp0) @ v / eps
    ang = jr0 @ d.qacc + (jr1 - jr0) @ v / eps
    return lin, ang


def _check_task_acceleration(mujoco, robot):
    m = mujoco.MjModel.from_xml_string(mjcf_string(robot, friction=False))
    assert (m.nq, m.nu) == (robot.n_tree, robot.n_act)
    rng = np.random.default_rng(3)
    coords = robot.task_coordinates
    n = robot.plane_normal
    if n is not None:
        e1 = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = e1 - n * (e1 @ n)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
    for _ in range(5):
        x = robot.home_pose + rng.normal(scale=0.01, size=robot.n_task)
        q = robot.inverse_kinematics(x)
        xdot = rng.normal(scale=0.2, size=robot.n_task)
        v = robot.velocity_map_tree_from_task(q) @ xdot
        tau = rng.uniform(-0.5, 0.5, robot.n_act)
        Mbar, hbar = robot.task_dynamics(q, xdot)
        xdd = np.linalg.solve(Mbar, robot.jacobian_actuated_from_task(q).T @ tau - hbar)
        lin, ang = _mujoco_task_acceleration(mujoco, m, q, v, tau)
        if n is not None:
            xdd_mj = np.array(
                [e1 @ lin if c == "x" else e2 @ lin if c == "y" else n @ ang for c in coords]
            )
        else:  # the Delta's task is x y z
            xdd_mj = np.array([lin["xyz".index(c)] for c in coords])
        assert np.linalg.norm(xdd_mj - xdd) <= 2e-3 * np.linalg.norm(xdd)


@pytest.mark.parametrize("name", ROBOTS)
def test_mujoco_task_acceleration_matches_the_model(robots, name):
    mujoco = pytest.importorskip("mujoco")
    robot = robots[name]
    assert mujoco.MjModel.from_xml_string(mjcf_string(robot)).neq == robot.n_loops
    _check_task_acceleration(mujoco, robot)


def test_mujoco_spatial_robot_keeps_the_revolute_cut_axes():
    """The Delta's revolute cuts are two <connect> each (one would free the cut's axis rows)."""
    mujoco = pytest.importorskip("mujoco")
    delta = ccrobot.load_robot("delta")
    root = ET.fromstring(mjcf_string(delta))
    assert len(list(root.iter("connect"))) == 2 * delta.n_loops
    m = mujoco.MjModel.from_xml_string(mjcf_string(delta))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)  # q = 0 is assembled: all 12 connect rows vanish
    assert d.ne == 12 and np.max(np.abs(d.efc_pos[: d.ne])) < 1e-12
    _check_task_acceleration(mujoco, delta)


def test_export_mjcf_cli(tmp_path):
    out_file = tmp_path / "sub" / "robot.xml"
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        code = main(["export-mjcf", "planar_4rrr", "--out", str(out_file)])
    assert code == 0 and out_file.is_file() and "3 connect constraints" in buf.getvalue()
    ET.fromstring(out_file.read_text())
    with contextlib.redirect_stdout(io.StringIO()) as so, contextlib.redirect_stderr(io.StringIO()):
        assert main(["export-mjcf", "five_bar"]) == 0
    assert so.getvalue().startswith("<mujoco")
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as se:
        assert main(["export-mjcf", "no_such_robot"]) == 2
    assert "shipped robots" in se.getvalue()


def test_export_mjcf_loads_from_file(robot4, tmp_path):
    mujoco = pytest.importorskip("mujoco")
    path = tmp_path / "r.xml"
    export_mjcf(robot4, path, timestep=5e-4, integrator="Euler")
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.opt.timestep == 5e-4
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)  # q = 0 is the assembled home configuration: constraints satisfied
    assert np.max(np.abs(d.efc_pos[: 3 * robot4.n_loops])) < 1e-12
