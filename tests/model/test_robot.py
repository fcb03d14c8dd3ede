"""RobotModel: known answers (five-bar), invariants (round trips, finite
differences, SPD mass matrices, agreement with Pinocchio's constrained
dynamics) and the null-space direction of the actuation."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ccrobot
from ccrobot.errors import (
    ConfigError,
    InconsistentActuation,
    UnreachablePose,
)

ROBOTS = ["planar_4rrr", "planar_3rrr", "five_bar"]


def random_poses(robot, n, seed, span=(0.04, 0.04, 0.2)):
    rng = np.random.default_rng(seed)
    scale = np.array(span[: robot.n_task])
    return [robot.home_pose + scale * rng.uniform(-1, 1, robot.n_task) for _ in range(n)]


# ----------------------------------------------------------------------------- five-bar closed forms
L = 0.25
A_LEFT, A_RIGHT = np.array([-0.1, 0.0]), np.array([0.1, 0.0])


def _elbow(a, p, outward_left):
    d = np.linalg.norm(p - a)
    u = (p - a) / d
    h = math.sqrt(L**2 - (d / 2) ** 2)
    perp = np.array([-u[1], u[0]])
    cands = [a + u * d / 2 + h * perp, a + u * d / 2 - h * perp]
    return min(cands, key=lambda e: e[0]) if outward_left else max(cands, key=lambda e: e[0])


def _angles(p):
    """Absolute proximal angle and distal angle of both legs for tool point p."""
    out = []
    for a, left in ((A_LEFT, True), (A_RIGHT, False)):
        e = _elbow(a, p, left)
        out.append((math.atan2(*(e - a)[::-1]), math.atan2(*(p - e)[::-1]), e))
    return out


HOME = np.array([0.0, 0.3])


def five_bar_ik_closed_form(p):
    """Tree q = (left_actuator, left_elbow, right_actuator, right_elbow), zero at home."""
    (l1, l2, _), (r1, r2, _) = _angles(p)
    (l1h, l2h, _), (r1h, r2h, _) = _angles(HOME)
    return np.array([l1 - l1h, (l2 - l1) - (l2h - l1h), r1 - r1h, (r2 - r1) - (r2h - r1h)])


def five_bar_fk_closed_form(qa):
    (l1h, _, _), (r1h, _, _) = _angles(HOME)
    e1 = A_LEFT + L * np.array([math.cos(l1h + qa[0]), math.sin(l1h + qa[0])])
    e2 = A_RIGHT + L * np.array([math.cos(r1h + qa[1]), math.sin(r1h + qa[1])])
    m = (e1 + e2) / 2
    d = np.linalg.norm(e2 - e1)
    u = (e2 - e1) / d
    h = math.sqrt(L**2 - (d / 2) ** 2)
    return m + h * np.array([-u[1], u[0]])  # the upper intersection (tool above the base)


def five_bar_jacobian_closed_form(p):
    """q̇_a = J ṗ: each leg's distal link is rigid: (p − e)·(ṗ − ė) = 0 with ė = θ̇ k×(e − a)."""
    rows = []
    for a, (_, _, e) in zip((A_LEFT, A_RIGHT), _angles(p), strict=True):
        r = p - e
        de = np.array([-(e - a)[1], (e - a)[0]])
        rows.append(r / (r @ de))
    return np.array(rows)


def test_five_bar_ik_fk_jacobian_match_closed_form(five_bar):
    for x in random_poses(five_bar, 20, seed=1, span=(0.06, 0.06)):
        q = five_bar.inverse_kinematics(x)
        np.testing.assert_allclose(q, five_bar_ik_closed_form(x), atol=1e-10)
        np.testing.assert_allclose(
            five_bar.forward_kinematics(q[five_bar.actuated_index])[five_bar.actuated_index],
            q[five_bar.actuated_index],
            atol=1e-10,
        )
        np.testing.assert_allclose(
            five_bar.task_pose(five_bar.forward_kinematics(q[five_bar.actuated_index])),
            five_bar_fk_closed_form(q[five_bar.actuated_index]),
            atol=1e-10,
        )
        np.testing.assert_allclose(
            five_bar.jacobian_actuated_from_task(q),
            five_bar_jacobian_closed_form(x),
            rtol=1e-9,
            atol=1e-9,
        )


# ----------------------------------------------------------------------------- all robots
@pytest.mark.parametrize("name", ROBOTS)
def test_ik_fk_round_trip_and_residual(robots, name):
    robot = robots[name]
    for x in random_poses(robot, 15, seed=2):
        q = robot.inverse_kinematics(x)
        assert robot.constraint_residual(q) <= 1e-10
        np.testing.assert_allclose(robot.task_pose(q), x, atol=1e-10)
        q2 = robot.forward_kinematics(robot.actuated_positions(q))
        np.testing.assert_allclose(robot.task_pose(q2), x, atol=1e-10)
        np.testing.assert_allclose(q2, q, atol=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobians_match_finite_differences_of_ik(robots, name):
    robot = robots[name]
    h = 1e-6
    for x in random_poses(robot, 5, seed=3):
        q = robot.inverse_kinematics(x)
        S = robot.velocity_map_tree_from_task(q)
        S_fd = np.empty_like(S)
        for k in range(robot.n_task):
            dx = np.zeros(robot.n_task)
            dx[k] = h
            S_fd[:, k] = (
                robot.inverse_kinematics(x + dx, q) - robot.inverse_kinematics(x - dx, q)
            ) / (2 * h)
        # central differences: truncation O(h^2) ~ 1e-12, rounding ~ 1e-10 / h
        assert np.max(np.abs(S - S_fd)) <= 1e-6 * np.max(np.abs(S))
        np.testing.assert_allclose(
            robot.jacobian_actuated_from_task(q), S[robot.actuated_index], atol=0
        )


@pytest.mark.parametrize("name", ROBOTS)
def test_task_mass_matrix_spd(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(4)
    for x in random_poses(robot, 10, seed=4):
        q = robot.inverse_kinematics(x)
        Mbar, hbar = robot.task_dynamics(q, rng.normal(size=robot.n_task))
        np.testing.assert_allclose(Mbar, Mbar.T, atol=1e-14)
        assert np.min(np.linalg.eigvalsh(Mbar)) > 0


def _pinocchio_task_acceleration(robot, q, xdot, tau_a):
    """Constrained forward dynamics of the full tree with Pinocchio (CONTACT_3D loops)."""
    model, data = robot.model, robot.data
    cms = robot.constraint_models
    cds = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, cms, cds)
    prox = pin.ProximalSettings(1e-14, 1e-10, 50)
    v = robot.velocity_map_tree_from_task(q) @ xdot
    tau = robot.B.T @ tau_a
    ddq = pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox).copy()
    Jt = robot.task_jacobian(q)
    _, dJt_v = robot.acceleration_drift(q, v)
    return Jt @ ddq + dJt_v


@pytest.mark.parametrize("name", ROBOTS)
def test_task_dynamics_matches_pinocchio_constraint_dynamics(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(5)
    for x in random_poses(robot, 8, seed=5):
        q = robot.inverse_kinematics(x)
        xdot = rng.normal(scale=0.3, size=robot.n_task)
        tau_a = rng.normal(scale=0.5, size=robot.n_act)
        Mbar, hbar = robot.task_dynamics(q, xdot)
        J = robot.jacobian_actuated_from_task(q)
        xdd = np.linalg.solve(Mbar, J.T @ tau_a - hbar)
        xdd_pin = _pinocchio_task_acceleration(robot, q, xdot, tau_a)
        np.testing.assert_allclose(
            xdd, xdd_pin, rtol=0, atol=1e-8 * max(1.0, np.max(np.abs(xdd_pin)))
        )


def test_task_dynamics_home_values(robot4):
    """At home the 4RRR is symmetric: Mbar diagonal, (1.6, 1.6, 0.0054) to 3 digits."""
    Mbar, hbar = robot4.task_dynamics(robot4.q_home, np.zeros(3))
    np.testing.assert_allclose(np.diag(Mbar), [1.6013, 1.6013, 0.00544], rtol=1e-3)
    assert np.max(np.abs(Mbar - np.diag(np.diag(Mbar)))) < 1e-12
    np.testing.assert_allclose(hbar, 0.0, atol=1e-12)


def test_dimensions_and_names(robot4):
    assert robot4.n_tree == 9 and robot4.n_act == 4 and robot4.n_task == 3 and robot4.n_loops == 3
    assert robot4.actuated_joint_names == tuple(f"leg{i}_actuator" for i in range(1, 5))
    assert robot4.joint_names[:3] == ("leg1_actuator", "leg1_elbow", "leg1_platform")
    np.testing.assert_allclose(robot4.effort_limit, 10.0)
    np.testing.assert_allclose(robot4.home_pose, [0.0, 0.4, math.pi / 2])
    np.testing.assert_allclose(robot4.task_pose(robot4.q_home), robot4.home_pose, atol=1e-14)


def test_mass_scale_scales_task_inertia(robot4):
    scaled = robot4.with_mass_scale(0.2)
    q = robot4.inverse_kinematics(robot4.home_pose + [0.02, -0.01, 0.05])
    M1, _ = robot4.task_dynamics(q, np.zeros(3))
    M2, _ = scaled.task_dynamics(q, np.zeros(3))
    np.testing.assert_allclose(M2, 0.2 * M1, rtol=1e-12, atol=1e-15)


# ----------------------------------------------------------------------------- null space
def test_null_space_direction(robot4):
    """Unit, Jᵀ n = 0, largest entry positive; with a precomputed J and with a failed actuator."""
    q = robot4.inverse_kinematics(robot4.home_pose + [0.01, 0.02, -0.05])
    J = robot4.jacobian_actuated_from_task(q)
    n = robot4.null_space_direction(q)
    np.testing.assert_allclose(J.T @ n, 0.0, atol=1e-12)
    assert abs(np.linalg.norm(n) - 1) < 1e-12 and n[np.argmax(np.abs(n))] > 0
    np.testing.assert_array_equal(robot4.null_space_direction(None, J=J), n)
    with pytest.raises(ConfigError, match="null space"):
        robot4.null_space_direction(q, active=np.array([True, False, True, True]))


# ----------------------------------------------------------------------------- errors and singularity
def test_unreachable_pose_is_a_value_error(robot4):
    with pytest.raises(UnreachablePose, match="not reachable") as exc:
        robot4.inverse_kinematics([0.0, 2.0, math.pi / 2])
    assert isinstance(exc.value, ValueError)
    assert not robot4.is_reachable([0.0, 2.0, math.pi / 2])
    assert robot4.is_reachable(robot4.home_pose)


def test_inconsistent_actuation(robot4):
    qa = robot4.actuated_positions(robot4.q_home) + np.array([0.0, 0.0, 0.0, 0.1])
    with pytest.raises(InconsistentActuation):
        robot4.forward_kinematics(qa)


def test_bad_shapes_are_config_errors(robot4):
    with pytest.raises(ConfigError):
        robot4.task_pose(np.zeros(3))
    with pytest.raises(ConfigError):
        robot4.inverse_kinematics([0.0, np.nan, 1.0])


def test_singularity_measure_grows_towards_the_workspace_boundary(robot4):
    c0 = robot4.singularity_measure(robot4.q_home)
    assert 1.0 <= c0 < 2.0
    cs = []
    for y in (0.4, 0.5, 0.6):
        q = robot4.inverse_kinematics([0.0, y, math.pi / 2])
        cs.append(robot4.singularity_measure(q))
    assert cs[0] < cs[1] < cs[2]


def test_load_robot_by_path_and_unknown_name(tmp_path):
    from ccrobot.model.loader import robot_directory

    robot = ccrobot.load_robot(robot_directory() / "five_bar.urdf")
    assert robot.n_act == 2
    with pytest.raises(ccrobot.CcrobotError, match="shipped robots"):
        ccrobot.load_robot("no_such_robot")
