"""Tests of ccrobot.symbolic.dynamics: CasADi SX model vs the Pinocchio RobotModel.

Every symbolic quantity is cross-checked against the numeric model at 20
random closed configurations per robot (task poses within ±5 cm, ±0.2 rad of
home, random velocities), with the error measured as
``max|sym − num| / max(1, max|num|)`` (relative for large entries, absolute
for small ones).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ccrobot
from ccrobot.model.loader import robot_directory
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import parse_robot_description
from ccrobot.symbolic.dynamics import SymbolicRobot

ROBOTS = ("planar_4rrr", "planar_3rrr", "five_bar")
N_STATES = 20
TOL = 1e-9


def err(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def arr(x) -> np.ndarray:
    a = np.array(x, dtype=float)
    return a.ravel() if a.ndim == 2 and a.shape[1] == 1 else a


@pytest.fixture(scope="module")
def syms(robots) -> dict[str, SymbolicRobot]:
    return {name: SymbolicRobot(robots[name]) for name in ROBOTS}


def random_states(robot: RobotModel, seed: int, n: int = N_STATES):
    """``n`` closed configurations near home with random task and tree velocities."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        dx = np.concatenate([rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.2, 0.2, robot.n_task - 2)])
        q = robot.inverse_kinematics(robot.home_pose + dx)
        out.append((q, rng.normal(size=robot.n_task), rng.normal(size=robot.n_tree)))
    return out


def cross_check(robot: RobotModel, sym: SymbolicRobot, seed: int) -> dict[str, float]:
    worst: dict[str, float] = {}
    for q, xdot, v in random_states(robot, seed):
        Mbar, hbar = robot.task_dynamics(q, xdot)
        dc, dt = robot.acceleration_drift(q, v)
        smb, shb = sym.task_dynamics_fn(q, xdot)
        sdc, sdt = sym.drift_fn(q, v)
        pairs = {
            "M": (sym.mass_matrix_fn(q), robot.mass_matrix(q)),
            "h": (sym.bias_fn(q, v), robot.bias_forces(q, v)),
            "c": (sym.constraint_fn(q), robot.constraint(q)),
            "x": (sym.task_pose_fn(q), robot.task_pose(q)),
            "Jc": (sym.constraint_jacobian_fn(q), robot.constraint_jacobian(q)),
            "Jt": (sym.task_jacobian_fn(q), robot.task_jacobian(q)),
            "Jc_dot_v": (sdc, dc),
            "Jt_dot_v": (sdt, dt),
            "S": (sym.velocity_map_fn(q), robot.velocity_map_tree_from_task(q)),
            "J": (sym.jacobian_fn(q), robot.jacobian_actuated_from_task(q)),
            "Mbar": (smb, Mbar),
            "hbar": (shb, hbar),
        }
        for key, (a, b) in pairs.items():
            worst[key] = max(worst.get(key, 0.0), err(arr(a), b))
    return worst


@pytest.mark.parametrize("name", ROBOTS)
def test_cross_check_against_pinocchio(name, robots, syms):
    worst = cross_check(robots[name], syms[name], seed=11)
    bad = {k: v for k, v in worst.items() if v > TOL}
    assert not bad, f"{name}: symbolic vs numeric mismatch {bad} (all: {worst})"


@pytest.mark.parametrize("name", ROBOTS)
def test_reduction_identities(name, robots, syms):
    """``J_c S = 0`` and ``J_t S = I`` at closed configurations."""
    sym, robot = syms[name], robots[name]
    for q, _, _ in random_states(robot, seed=5, n=5):
        S = arr(sym.velocity_map_fn(q))
        Jc, Jt = arr(sym.constraint_jacobian_fn(q)), arr(sym.task_jacobian_fn(q))
        assert np.max(np.abs(Jc @ S)) < 1e-12
        assert np.max(np.abs(Jt @ S - np.eye(robot.n_task))) < 1e-12


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrices_symmetric_positive_definite(name, robots, syms):
    sym, robot = syms[name], robots[name]
    for q, xdot, _ in random_states(robot, seed=3, n=5):
        M = arr(sym.mass_matrix_fn(q))
        Mbar = arr(sym.task_dynamics_fn(q, xdot)[0])
        for A in (M, Mbar):
            assert np.max(np.abs(A - A.T)) <= 1e-14 * np.max(np.abs(A))
            assert np.min(np.linalg.eigvalsh(A)) > 0.0


@pytest.mark.parametrize("name", ROBOTS)
def test_drift_matches_finite_differences(name, robots, syms):
    """``J̇_c v = d/dε J_c(q + ε v) v`` by central differences (any q, closed or not)."""
    sym = syms[name]
    rng = np.random.default_rng(7)
    eps = 1e-6
    for _ in range(5):
        q = rng.uniform(-0.3, 0.3, sym.n_tree)
        v = rng.normal(size=sym.n_tree)
        dc, dt = (arr(a) for a in sym.drift_fn(q, v))
        Jc_p, Jc_m = (
            arr(sym.constraint_jacobian_fn(q + eps * v)),
            arr(sym.constraint_jacobian_fn(q - eps * v)),
        )
        Jt_p, Jt_m = arr(sym.task_jacobian_fn(q + eps * v)), arr(sym.task_jacobian_fn(q - eps * v))
        assert err(dc, (Jc_p - Jc_m) @ v / (2 * eps)) < 1e-7
        assert err(dt, (Jt_p - Jt_m) @ v / (2 * eps)) < 1e-7


@pytest.mark.parametrize("name", ROBOTS)
def test_inverse_dynamics_is_M_a_plus_h(name, robots, syms):
    sym, robot = syms[name], robots[name]
    rng = np.random.default_rng(2)
    q, v, a = (rng.normal(size=sym.n_tree) for _ in range(3))
    tau = arr(sym.inverse_dynamics_fn(q, v, a))
    assert err(tau, robot.mass_matrix(q) @ a + robot.bias_forces(q, v)) < 1e-12


def test_kinetic_energy_rate_is_power(syms):
    """Passivity: ``d/dt (½ vᵀ M v) = vᵀ (τ − h) + ½ vᵀ Ṁ v`` reduces to ``vᵀ τ`` for h's Coriolis part."""
    sym = syms["planar_4rrr"]
    rng = np.random.default_rng(4)
    q, v = rng.normal(size=sym.n_tree), rng.normal(size=sym.n_tree)
    eps = 1e-6
    Mdot = (arr(sym.mass_matrix_fn(q + eps * v)) - arr(sym.mass_matrix_fn(q - eps * v))) / (2 * eps)
    h = arr(sym.bias_fn(q, v))  # gravity does no work in the plane
    # vᵀ (½ Ṁ v − C v) = 0 (skew-symmetry of Ṁ − 2C)
    assert abs(v @ (0.5 * Mdot @ v - h)) < 1e-8 * max(1.0, abs(v @ h))


def test_generic_joint_axis(robots, tmp_path: Path):
    """An elbow axis flipped to −z (a RevoluteUnaligned joint in Pinocchio) still matches."""
    text = (robot_directory() / "five_bar.urdf").read_text()
    i = text.index('<axis xyz="0 0 1"/>', text.index("left_elbow"))
    flipped = text[:i] + '<axis xyz="0 0 -1"/>' + text[i + len('<axis xyz="0 0 1"/>') :]
    path = tmp_path / "five_bar_flipped.urdf"
    path.write_text(flipped)
    robot = RobotModel(parse_robot_description(flipped, str(path)))
    kinds = {robot.model.joints[j].shortname() for j in range(1, robot.model.njoints)}
    assert "JointModelRevoluteUnaligned" in kinds
    worst = cross_check(robot, SymbolicRobot(robot), seed=1)
    assert max(worst.values()) < TOL, worst


def test_mass_scale_is_carried_over(robots):
    base = robots["five_bar"]
    heavy = base.with_mass_scale(2.0)
    q = base.inverse_kinematics(base.home_pose)
    M1 = arr(SymbolicRobot(base).mass_matrix_fn(q))
    M2 = arr(SymbolicRobot(heavy).mass_matrix_fn(q))
    assert err(M2, 2.0 * M1) < 1e-14


def test_symbols_are_public(syms):
    sym = syms["planar_3rrr"]
    assert sym.q.shape == (7, 1) and sym.v.shape == (7, 1) and sym.xdot.shape == (3, 1)
    assert sym.Mbar.shape == (3, 3) and sym.hbar.shape == (3, 1) and sym.J.shape == (3, 3)
    assert sym.task_dynamics_fn.name_in() == ["q", "xdot"]
    assert sym.task_dynamics_fn.name_out() == ["Mbar", "hbar"]
    assert "planar_3rrr" in repr(sym)
    assert isinstance(ccrobot.symbolic.SymbolicRobot(sym.robot), SymbolicRobot)
