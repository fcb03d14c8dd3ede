"""Loop cuts (revolute 5 / spherical 3 / fixed 6 rows) and spatial task coordinates.

A synthetic spatial tree (three branches of six revolute joints with random
axes and offsets, seeded) carries one cut of each type and a 6-coordinate
task frame. Checked, at random (not closed) configurations:

* the rows against their definitions (``p₂ − p₁`` in world axes, ``b·R₁ᵀR₂a``,
  ``log₃(R₁ᵀR₂)``) from Pinocchio's frame placements;
* ``J_c = ∂r/∂q`` and ``J̇_c v`` against central finite differences
  (step 1e-6: error ≤ 1e-7 for J, ≤ 1e-6 for J̇v; both O(h²));
* the task Jacobian ``E(rpy)⁻¹ J_ω`` and its drift against finite
  differences of ``task_pose``;
* Pinocchio vs CasADi (:class:`SymbolicRobot`) to 1e-12, including the fixed
  cut near the identity, where ``log₃``'s series branch is used;
* the row reduction: a planar mechanism keeps 2 rows of 5 per cut, a
  generic spatial one all of them.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pinocchio as pin
import pytest

from ccrobot.errors import UrdfError
from ccrobot.model.robot import RobotModel
from ccrobot.model.rpy import rate_matrix_inverse, rpy_of
from ccrobot.model.urdf import parse_robot_description

FD_STEP = 1e-6
FD_TOL_J = 1e-7
FD_TOL_JDOT = 1e-6
AGREE_TOL = 1e-12


def _f(*v: float) -> str:
    return " ".join(repr(float(x)) for x in v)


def spatial_urdf(
    seed: int = 3, cut_types=("revolute", "spherical", "fixed"), coordinates="x y z roll pitch yaw"
) -> str:
    """Three 6-joint branches with random axes; cuts A6–B6, B6–C6, C6–A6 of the given types."""
    rng = np.random.default_rng(seed)
    links = ['  <link name="base"/>']
    joints = []
    for br in "ABC":
        parent = "base"
        for k in range(1, 7):
            name = f"{br}{k}"
            links.append(
                f'  <link name="{name}"><inertial><origin xyz="{_f(*rng.uniform(-0.05, 0.05, 3))}"/>'
                f'<mass value="{rng.uniform(0.1, 0.5)!r}"/>'
                f'<inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0.0002" izz="0.004"/>'
                f"</inertial></link>"
            )
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            joints.append(
                f'  <joint name="j{name}" type="revolute"><parent link="{parent}"/><child link="{name}"/>'
                f'<origin xyz="{_f(*rng.uniform(-0.2, 0.2, 3))}" rpy="{_f(*rng.uniform(-1, 1, 3))}"/>'
                f'<axis xyz="{_f(*axis)}"/><limit lower="-3" upper="3" effort="10" velocity="10"/></joint>'
            )
            parent = name
    loops = []
    for (l1, l2), kind in zip((("A6", "B6"), ("B6", "C6"), ("C6", "A6")), cut_types, strict=True):
        ax = rng.normal(size=3)
        ax /= np.linalg.norm(ax)
        axis = f'<axis xyz="{_f(*ax)}"/>' if kind == "revolute" else ""
        loops.append(
            f'  <loop_joint name="cut_{l1}_{l2}" type="{kind}">'
            f'<link1 link="{l1}" xyz="{_f(*rng.uniform(-0.1, 0.1, 3))}" rpy="{_f(*rng.uniform(-1, 1, 3))}"/>'
            f'<link2 link="{l2}" xyz="{_f(*rng.uniform(-0.1, 0.1, 3))}" rpy="{_f(*rng.uniform(-1, 1, 3))}"/>'
            f"{axis}</loop_joint>"
        )
    trans = "".join(
        f'  <transmission name="t{b}"><joint name="j{b}1"/></transmission>\n' for b in "ABC"
    )
    task = (
        f'  <task link="A3" coordinates="{coordinates}" xyz="0.01 0.02 0.03" rpy="0.2 -0.3 0.4"/>'
    )
    body = "\n".join(links + joints + loops) + "\n" + trans + task
    return f'<robot name="spatial_test">\n{body}\n</robot>\n'


@pytest.fixture(scope="module")
def spatial() -> RobotModel:
    return RobotModel(parse_robot_description(spatial_urdf()))


def _full_rows_and_jacobian(robot: RobotModel, q):
    m, d = robot.model, robot.data
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    return robot.closure.full_rows(d), robot.closure.jacobians(m, d, full=True)[0]


def test_rows_match_their_definitions(spatial):
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, spatial.n_tree)
    r = spatial.loop_closure_rows(q)
    d = spatial.data
    pin.framesForwardKinematics(spatial.model, d, q)
    expect = []
    for cut, (f1, f2) in zip(spatial.closure.cuts, spatial.loop_frame_ids, strict=True):
        R1, p1, R2, p2 = (
            d.oMf[f1].rotation,
            d.oMf[f1].translation,
            d.oMf[f2].rotation,
            d.oMf[f2].translation,
        )
        expect.extend(p2 - p1)
        if cut.kind == "revolute":
            b, c = cut.bc
            a = cut.axis
            assert abs(a @ b) < 1e-15 and abs(a @ c) < 1e-15 and abs(b @ c) < 1e-15
            expect += [b @ R1.T @ R2 @ a, c @ R1.T @ R2 @ a]
        elif cut.kind == "fixed":
            expect.extend(pin.log3(R1.T @ R2))
    assert spatial.closure.n_full_rows == 5 + 3 + 6 == r.size
    np.testing.assert_allclose(r, expect, rtol=0, atol=1e-15)
    assert spatial.closure.full_row_units == ("m",) * 3 + ("rad",) * 2 + ("m",) * 6 + ("rad",) * 3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_constraint_jacobian_and_drift_vs_finite_differences(spatial, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.5, 1.5, spatial.n_tree)
    v = rng.normal(size=spatial.n_tree)
    h = FD_STEP
    _, J = _full_rows_and_jacobian(spatial, q)
    J_fd = np.empty_like(J)
    for i in range(spatial.n_tree):
        e = np.zeros(spatial.n_tree)
        e[i] = h
        J_fd[:, i] = (spatial.loop_closure_rows(q + e) - spatial.loop_closure_rows(q - e)) / (2 * h)
    assert np.max(np.abs(J - J_fd)) <= FD_TOL_J
    # J̇ v = d/dε [J(q + ε v) v]
    Jp = _full_rows_and_jacobian(spatial, q + h * v)[1]
    Jm = _full_rows_and_jacobian(spatial, q - h * v)[1]
    jdot_fd = (Jp - Jm) @ v / (2 * h)
    m, d = spatial.model, spatial.data
    pin.forwardKinematics(m, d, q, v, np.zeros(spatial.n_tree))
    pin.updateFramePlacements(m, d)
    cl = spatial.closure
    drift = cl.set.drift(*cl._placements(d), *cl._motions(m, d))
    assert np.max(np.abs(drift - jdot_fd)) <= FD_TOL_JDOT
    # the reduced rows are a subset of these
    np.testing.assert_allclose(spatial.acceleration_drift(q, v)[0], drift[cl.rows], atol=1e-14)


def test_reduction_keeps_an_independent_subset(spatial):
    # The planar 4RRR read as a spatial mechanism: 3 revolute cuts give 15 rows of rank 6 at
    # its (assembled) home, where the build-time reduction runs; the kept rows are independent
    # and span the dropped ones. (Position rows are in world axes: their redundancy holds on
    # the closure manifold, which the projection keeps the state on.)
    import ccrobot

    r4 = ccrobot.load_robot("planar_4rrr")
    assert r4.closure.n_full_rows == 15 and r4.n_constraint_rows == 6
    rows, J = _full_rows_and_jacobian(r4, r4.q_home)
    assert np.max(np.abs(rows)) < 1e-12
    s = np.linalg.svd(J, compute_uv=False)
    assert int(np.sum(s > 1e-9 * s[0])) == 6
    Jr = J[r4.closure.rows]
    assert np.linalg.svd(Jr, compute_uv=False)[-1] > 1e-6 * s[0]
    coef = np.linalg.lstsq(Jr.T, J.T, rcond=None)[0]
    assert np.max(np.abs(Jr.T @ coef - J.T)) < 1e-12
    # without the cycle (two cuts: 8 rows) every row is kept
    text = re.sub(r'  <loop_joint name="cut_C6_A6".*?</loop_joint>\n', "", spatial_urdf())
    robot2 = RobotModel(parse_robot_description(text))
    assert robot2.closure.n_full_rows == robot2.n_constraint_rows == 8


@pytest.mark.parametrize("seed", [0, 1])
def test_task_rpy_jacobian_and_drift_vs_finite_differences(spatial, seed):
    rng = np.random.default_rng(10 + seed)
    q = rng.uniform(-1, 1, spatial.n_tree)
    v = rng.normal(size=spatial.n_tree)
    h = FD_STEP
    Jt = spatial.task_jacobian(q)
    Jt_fd = np.empty_like(Jt)
    for i in range(spatial.n_tree):
        e = np.zeros(spatial.n_tree)
        e[i] = h
        Jt_fd[:, i] = (spatial.task_pose(q + e) - spatial.task_pose(q - e)) / (2 * h)
    assert np.max(np.abs(Jt - Jt_fd)) <= FD_TOL_J
    jdot_fd = (spatial.task_jacobian(q + h * v) - spatial.task_jacobian(q - h * v)) @ v / (2 * h)
    assert np.max(np.abs(spatial.acceleration_drift(q, v)[1] - jdot_fd)) <= FD_TOL_JDOT
    # the pose is the URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)
    x = spatial.task_pose(q)
    pin.framesForwardKinematics(spatial.model, spatial.data, q)
    R = spatial.data.oMf[spatial.task_frame_id].rotation
    np.testing.assert_allclose(pin.rpy.rpyToMatrix(*x[3:]), R, atol=1e-14)


def test_rate_matrix_inverse_is_the_inverse():
    rng = np.random.default_rng(4)
    for _ in range(5):
        rpy = rng.uniform(-1.4, 1.4, 3)
        E = pin.rpy.computeRpyJacobian(rpy, pin.ReferenceFrame.WORLD)
        np.testing.assert_allclose(rate_matrix_inverse(rpy) @ E, np.eye(3), atol=1e-13)
        R = pin.rpy.rpyToMatrix(*rpy)
        np.testing.assert_allclose(rpy_of(R), rpy, atol=1e-14)


def _sym_vs_numeric(robot: RobotModel, q, v):
    from ccrobot.symbolic.dynamics import SymbolicRobot

    sym = SymbolicRobot(robot)
    dc, dt = robot.acceleration_drift(q, v)
    sdc, sdt = sym.drift_fn(q, v)
    pairs = {
        "c": (sym.constraint_fn(q), robot.constraint(q)),
        "Jc": (sym.constraint_jacobian_fn(q), robot.constraint_jacobian(q)),
        "x": (sym.task_pose_fn(q), robot.task_pose(q)),
        "Jt": (sym.task_jacobian_fn(q), robot.task_jacobian(q)),
        "dc": (sdc, dc),
        "dt": (sdt, dt),
    }
    return {
        k: float(np.max(np.abs(np.array(a, dtype=float).reshape(np.shape(b)) - b)))
        for k, (a, b) in pairs.items()
    }


@pytest.mark.parametrize("near_identity", [False, True])
def test_pinocchio_and_casadi_agree(near_identity):
    # near_identity: the fixed cut's frames are given the same world pose at q = 0, and q is
    # a 1e-3 perturbation: log3's series branch (angle < 1e-2 rad) in both implementations.
    text = spatial_urdf(seed=5)
    robot = RobotModel(parse_robot_description(text))
    if near_identity:
        q0 = np.zeros(robot.n_tree)  # (the random tree is open at 0; assembly moves q_home)
        pin.framesForwardKinematics(robot.model, robot.data, q0)
        f1, f2 = robot.loop_frame_ids[2]
        M1, M2 = robot.data.oMf[f1], robot.data.oMf[f2]
        lp = robot.description.loops[2]
        # frame 2 placed in its link so that it coincides with frame 1 at q = 0
        T2 = lp.origin2 @ np.linalg.inv(M2.homogeneous) @ M1.homogeneous
        rpy = pin.rpy.matrixToRpy(T2[:3, :3])
        old = text.split('<loop_joint name="cut_C6_A6"')[1].split("<link2 ")[1].split("/>")[0]
        text = text.replace(old, f'link="A6" xyz="{_f(*T2[:3, 3])}" rpy="{_f(*rpy)}"')
        robot = RobotModel(parse_robot_description(text))
        assert np.max(np.abs(robot.loop_closure_rows(q0)[-6:])) < 1e-14
        q = np.random.default_rng(1).uniform(-1e-3, 1e-3, robot.n_tree)
        assert np.linalg.norm(robot.loop_closure_rows(q)[-3:]) < 1e-2
    else:
        q = np.random.default_rng(2).uniform(-1, 1, robot.n_tree)
    v = np.random.default_rng(3).normal(size=robot.n_tree)
    errs = _sym_vs_numeric(robot, q, v)
    assert max(errs.values()) <= AGREE_TOL, errs


def test_planar_mechanism_keeps_two_rows_per_revolute_cut(robot4):
    assert robot4.closure.n_full_rows == 15
    assert robot4.n_constraint_rows == 6
    assert robot4.closure.row_labels == tuple(
        f"leg{k}_platform[{i}]" for k in (2, 3, 4) for i in (0, 1)
    )
    assert robot4.plane_normal is not None and robot4.plane_normal[2] == 1.0


def test_loop_joint_errors():
    text = spatial_urdf()
    with pytest.raises(UrdfError, match="use one of revolute, spherical, fixed"):
        parse_robot_description(text.replace('type="spherical"', 'type="planar"'))
    bad = text.replace(
        'type="spherical">', 'type="spherical"><dynamics damping="0.1" friction="0"/>'
    )
    with pytest.raises(UrdfError, match="revolute loop joints only"):
        parse_robot_description(bad)
    with pytest.raises(UrdfError, match="coordinates"):
        parse_robot_description(
            text.replace('coordinates="x y z roll pitch yaw"', 'coordinates="x q"')
        )


def test_rpy_singular_task_frame_is_a_problem():
    # a task frame pitched by 90 degrees at home: E(rpy) is singular there
    text = spatial_urdf(coordinates="x y z roll pitch yaw")
    robot = RobotModel(parse_robot_description(text))
    pin.framesForwardKinematics(robot.model, robot.data, robot.q_home)
    R_link = robot.data.oMf[robot.model.getFrameId("A3")].rotation
    R_want = pin.rpy.rpyToMatrix(0.0, math.pi / 2, 0.0)
    rpy = pin.rpy.matrixToRpy(R_link.T @ R_want)
    text = text.replace('rpy="0.2 -0.3 0.4"', f'rpy="{_f(*rpy)}"')
    robot = RobotModel(parse_robot_description(text))
    assert any("singular" in p for p in robot.model_problems)
