"""Idle DOFs: a five-bar whose tips end in revolute joints welded together ('6d' Gepetto pair).

The pair of tip joints turns freely together: a direction of null(J_c) that
moves neither a motor nor the effector. Independent answers:
* ``check``: mobility 3, ``n_idle`` 1, redundancy 0 — counted by hand;
* ``S`` against the issue's formula ``N (NᵀMN)⁻¹ Tᵀ M̄`` with ``N`` from
  ``scipy.linalg.null_space`` (1e-10 relative);
* the task-space reduction against the plant's own KKT dynamics (which never
  uses ``S``): ``ẍ = M̄⁻¹(Jᵀτ − h̄)`` at a state with ``q̇ = S ẋ`` (1e-9 relative);
* passive energy conservation; FL-PD on both engines (≤ 1e-9 m).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from ccrobot.cli import main
from ccrobot.model import load_robot
from ccrobot.model.robot import RobotModel

URDF = Path(__file__).resolve().parents[1] / "data" / "gepetto_five_bar_6d" / "robot.urdf"


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(URDF, task="effector", coordinates="x z")


def test_check_counts_the_idle_dof(capsys):
    code = main(["check", str(URDF), "--task", "effector", "--coordinates", "x z", "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert code == 0, rep["problems"]
    assert (rep["n_tree_dof"], rep["n_constraints"], rep["mobility"], rep["n_idle"]) == (6, 3, 3, 1)
    assert rep["redundancy"] == 0 and rep["assembled"] and rep["residual_at_home_m"] <= 1e-9


def _states(robot: RobotModel, n: int = 4):
    rng = np.random.default_rng(7)
    for _ in range(n):
        x = robot.home_pose + np.array([rng.uniform(-0.03, 0.03), rng.uniform(0.0, 0.04)])
        yield robot.inverse_kinematics(x), rng.uniform(-0.3, 0.3, 2)


def test_velocity_map_is_the_least_kinetic_energy_map(robot):
    for q, _ in _states(robot):
        Jc, Jt, M = robot.constraint_jacobian(q), robot.task_jacobian(q), robot.mass_matrix(q)
        N = scipy.linalg.null_space(Jc)
        assert N.shape[1] == 3
        T = Jt @ N
        A = np.linalg.inv(N.T @ M @ N)
        Mbar = np.linalg.inv(T @ A @ T.T)
        S_ref = N @ A @ T.T @ Mbar
        S = robot.velocity_map_tree_from_task(q)
        assert np.max(np.abs(S - S_ref)) <= 1e-10 * np.max(np.abs(S_ref))
        assert np.max(np.abs(Jc @ S)) <= 1e-12 and np.max(np.abs(Jt @ S - np.eye(2))) <= 1e-12
        Mbar_model, _ = robot.task_dynamics(q, np.zeros(2))
        assert np.max(np.abs(Mbar_model - Mbar)) <= 1e-10 * np.max(np.abs(Mbar))


def test_task_dynamics_predicts_the_constrained_dynamics(robot):
    from ccrobot.sim import Plant

    plant = Plant(robot, friction=False)
    rng = np.random.default_rng(2)
    for q, xd in _states(robot):
        x = robot.task_pose(q)
        plant.reset(x, xd)
        np.testing.assert_allclose(
            plant.v, robot.velocity_map_tree_from_task(plant.q) @ xd, atol=1e-12
        )
        tau = rng.uniform(-1.0, 1.0, robot.n_act)
        Mbar, hbar = robot.task_dynamics(plant.q, xd)
        J = robot.jacobian_actuated_from_task(plant.q)
        xdd_ref = np.linalg.solve(Mbar, J.T @ tau - hbar)
        xdd = plant.task_acceleration(tau)
        assert np.max(np.abs(xdd - xdd_ref)) <= 1e-9 * np.max(np.abs(xdd_ref))


def test_passive_energy_and_both_engines(robot):
    from ccrobot.sim import Plant

    plant = Plant(robot, friction=False)
    plant.reset(robot.home_pose, np.array([0.2, 0.1]))
    E0 = plant.energy()
    T0 = 0.5 * float(plant.v @ robot.mass_matrix(plant.q) @ plant.v)
    for _ in range(200):
        plant.step(np.zeros(robot.n_act), 1e-3)
    assert abs(plant.energy() - E0) <= 1e-6 * T0
    assert robot.constraint_residual(plant.q) <= 1e-9

    from ccrobot.experiments import compiler_available
    from ccrobot.experiments.compiled import run_scenario_compiled
    from ccrobot.experiments.config import load_scenario_text
    from ccrobot.experiments.runner import run_scenario

    text = f"""
name = "idle_five_bar_pd"
robot = "{URDF.as_posix()}"
duration = 0.2
[robot_options]
task = "effector"
coordinates = "x z"
[trajectory]
center = [0.0, -0.38]
amplitude = [0.02, 0.01]
frequency_hz = [1.0, 1.0]
[controller]
type = "pd"
kp = 200.0
kv = 10.0
"""
    cfg = load_scenario_text(text, "idle.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = run_scenario(cfg)
        assert a.error is None and a.metrics["rms_position_error_m"] < 1e-4
        if not compiler_available():
            pytest.skip("no C compiler")
        b = run_scenario_compiled(cfg)
    assert np.max(np.abs(a.log["q"] - b.log["q"])) <= 1e-9
