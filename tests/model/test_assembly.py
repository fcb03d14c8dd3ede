"""Assembly of models whose loops are open at ``q = 0``, and the Gepetto sidecar format.

Independent answers:
* stationarity of ``½‖q‖²`` on ``c(q) = 0`` checked through the KKT
  condition (``q_home`` in the row space of ``J_c``, least-squares residual
  ≤ 1e-9) and by scipy's SLSQP restarted near ``q_home`` (same point to 1e-6);
* the Gepetto five-bar's loop closed by a hand-written planar forward
  kinematics (tips coincide to 1e-9 m);
* the same mechanism as the shipped ``five_bar``-style model rebuilt with
  joint zeros rotated away from the assembled pose: the same task-space
  mass matrix at the same task pose (1e-9 relative).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

from ccrobot.cli import main
from ccrobot.errors import UrdfError
from ccrobot.model import load_robot
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import parse_robot_description

DATA = Path(__file__).resolve().parents[1] / "data"
GEPETTO = DATA / "gepetto_five_bar" / "robot.urdf"
SHIPPED = ["planar_4rrr", "planar_3rrr", "five_bar", "delta"]


def _gepetto() -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(GEPETTO, task="effector", coordinates="x z")


def _kkt_residual(robot: RobotModel) -> float:
    """‖q − J_cᵀλ‖∞ for the best λ: 0 at a stationary point of ½‖q‖² on c = 0."""
    J = robot._assembly_rows(robot.q_home)[1]
    lam = np.linalg.lstsq(J.T, robot.q_home, rcond=None)[0]
    return float(np.max(np.abs(robot.q_home - J.T @ lam)))


@pytest.mark.parametrize("name", SHIPPED)
def test_project_urdfs_are_closed_at_zero(robots, name):
    robot = robots[name] if name in robots else load_robot(name)
    a = robot.assembly
    assert a.converged and a.iterations == 0
    assert np.all(robot.q_home == 0.0)  # q_home = 0 holds exactly for the project URDFs
    assert a.residual <= 1e-12


def test_open_project_urdf_is_assembled(robots):
    """planar_4rrr with one distal link 1 cm longer: open at 0, closed at a nearby q_home."""
    src = Path(robots["planar_4rrr"].description.path).read_text()
    text, n = re.subn(
        r'<link1 link="leg3_distal" xyz="0.3 0.0 0.0"',
        '<link1 link="leg3_distal" xyz="0.31 0.0 0.0"',
        src,
    )
    assert n == 1
    robot = RobotModel(parse_robot_description(text, "long_leg3.urdf"))
    a = robot.assembly
    assert a.converged and a.iterations > 0
    assert robot.constraint_residual(np.zeros(robot.n_tree)) > 1e-3  # open at q = 0
    assert robot.constraint_residual(robot.q_home) <= 1e-9
    assert a.projected_gradient <= 1e-9
    assert _kkt_residual(robot) <= 1e-9
    assert robot.model_problems == []


def test_gepetto_sidecar_check(capsys):
    code = main(["check", str(GEPETTO), "--task", "effector", "--coordinates", "x z", "--json"])
    import json

    rep = json.loads(capsys.readouterr().out)
    assert code == 0, rep["problems"]
    assert rep["assembled"] is True and rep["closed_at_zero"] is False
    assert rep["residual_at_home_m"] <= 1e-9
    assert (rep["n_tree_dof"], rep["n_constraints"], rep["mobility"], rep["redundancy"]) == (
        4,
        2,
        2,
        0,
    )
    assert rep["task_coordinates"] == ["x", "z"]
    assert any("built.stl' not found" in n for n in rep["notes"])
    # without a task the file cannot be used: exit 2, one line naming the options
    assert main(["check", str(GEPETTO)]) == 2
    err = capsys.readouterr().err
    assert "names no task frame" in err and "--task" in err and len(err.strip().splitlines()) == 1


def test_gepetto_assembly_is_a_closed_local_minimum():
    robot = _gepetto()
    q = robot.q_home
    assert robot.assembly.converged

    # independent forward kinematics of the two legs in the x-z plane (rotation about +y:
    # a link pointing along −z turns towards −x for a positive angle)
    def tip(x0: float, a1: float, a2: float) -> np.ndarray:
        d1 = np.array([-np.sin(a1), -np.cos(a1)])
        d2 = np.array([-np.sin(a1 + a2), -np.cos(a1 + a2)])
        return np.array([x0, 0.0]) + 0.2 * d1 + 0.25 * d2

    names = list(robot.joint_names)
    ang = {n: q[i] for i, n in enumerate(names)}
    # joint zeros of the file: mot ±0.3 rad, free ∓0.9 rad about y
    t1 = tip(-0.1, ang["mot1"] + 0.3, ang["free1"] - 0.9)
    t2 = tip(0.1, ang["mot2"] - 0.3, ang["free2"] + 0.9)
    assert np.max(np.abs(t1 - t2)) <= 1e-9
    assert np.max(np.abs(robot.task_pose(q) - t1)) <= 1e-9  # the task frame is leg 1's tip
    assert _kkt_residual(robot) <= 1e-9
    # scipy's SLSQP from perturbed starts returns to the same minimum (1e-6)
    rng = np.random.default_rng(3)
    # (the reduced rows: SLSQP needs independent constraints; the planar cut's third row is dependent)
    cons = {"type": "eq", "fun": robot.constraint, "jac": robot.constraint_jacobian}
    for _ in range(3):
        q0 = q + 0.02 * rng.standard_normal(q.size)
        res = minimize(
            lambda qq: 0.5 * qq @ qq,
            q0,
            jac=lambda qq: qq,
            constraints=[cons],
            method="SLSQP",
            options={"ftol": 1e-14, "maxiter": 200},
        )
        assert res.success and np.max(np.abs(res.x - q)) <= 1e-6


def test_gepetto_five_bar_simulates_with_energy_conserved():
    """Passive 0.3 s from a moving start, gravity in the x-z plane: energy kept to 1e-6 of the kinetic scale."""
    from ccrobot.sim import Plant

    robot = _gepetto()
    plant = Plant(robot, friction=False)
    plant.reset(robot.home_pose, np.array([0.3, -0.2]))
    E0 = plant.energy()
    T0 = 0.5 * float(plant.v @ robot.mass_matrix(plant.q) @ plant.v)
    for _ in range(300):
        plant.step(np.zeros(robot.n_act), 1e-3)
    assert robot.constraint_residual(plant.q) <= 1e-9
    assert abs(plant.energy() - E0) <= 1e-6 * T0


def test_rebased_joint_zeros_give_the_same_mechanism(robots):
    """five_bar with every revolute joint's zero turned by δ about its axis (open at q = 0).

    The mechanism is the same, only the joint coordinates shift by δ; after
    assembly, the task-space mass matrix and bias at the same task pose and
    velocity match the shipped model's (1e-9 relative).
    """
    ref = robots["five_bar"]
    src = Path(ref.description.path).read_text()
    deltas = iter([0.3, -0.2, 0.25, 0.15])

    def turn(m: re.Match) -> str:
        return f'{m.group(1)}{float(m.group(2)) + next(deltas)!r}"'

    text, n = re.subn(
        r'(<joint name="\w+" type="revolute">\s*<parent link="\w+"/>\s*<child link="\w+"/>\s*'
        r'<origin xyz="[^"]*" rpy="0.0 0.0 )([-\d.e]+)"',
        turn,
        src,
    )
    assert n == 4, n
    moved = RobotModel(parse_robot_description(text, "five_bar_rebased.urdf"))
    assert moved.assembly.converged and moved.assembly.iterations > 0
    assert moved.constraint_residual(np.zeros(moved.n_tree)) > 1e-2
    x = ref.home_pose + np.array([0.01, -0.02])
    xd = np.array([0.1, 0.05])
    q_ref = ref.inverse_kinematics(x)
    q_mov = moved.inverse_kinematics(x, q_ref - np.array([0.3, -0.2, 0.25, 0.15]))
    M1, h1 = ref.task_dynamics(q_ref, xd)
    M2, h2 = moved.task_dynamics(q_mov, xd)
    assert np.max(np.abs(M1 - M2)) <= 1e-9 * np.max(np.abs(M1))
    assert np.max(np.abs(h1 - h2)) <= 1e-9 * np.max(np.abs(h1))


def test_sidecar_errors(tmp_path):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(GEPETTO.read_text())
    cases = {
        "closed_loop: [['closedloop1_A', 'nope']]\ntype: ['3d']\nname_mot: ['mot1', 'mot2']\n": "'nope'",
        "closed_loop: [['closedloop1_A', 'closedloop1_B']]\ntype: ['4d']\nname_mot: ['mot1', 'mot2']\n": "'4d'",
        "closed_loop: [['closedloop1_A', 'closedloop1_B']]\ntype: ['3d']\nname_mot: ['mot9']\n": "'mot9'",
        "closed_loop: [['closedloop1_A', 'closedloop1_B']]\ntype: ['3d', '6d']\nname_mot: []\n": "one per pair",
        "closed_loop: [['closedloop1_A', 'closedloop1_B']]\ntype: ['3d']\nname_mot: ['mot1']\n"
        "joint_name: ['free1']\njoint_type: ['SPHERICAL']\n": "1-DOF revolute",
        "closed_loop: [[: oops\n": "not valid YAML",
    }
    for text, fragment in cases.items():
        (tmp_path / "robot.yaml").write_text(text)
        with pytest.raises(UrdfError, match=re.escape(fragment)), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            load_robot(urdf, task="effector", coordinates="x z")


def test_load_options_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(UrdfError, match="neither a link nor a frame"):
            load_robot(GEPETTO, task="hand", coordinates="x z")
        with pytest.raises(UrdfError, match="distinct names"):
            load_robot(GEPETTO, task="effector", coordinates="x q")
        with pytest.raises(UrdfError, match="coordinates as well"):
            load_robot(GEPETTO, task="effector")
        with pytest.raises(UrdfError, match="not a revolute joint"):
            load_robot(GEPETTO, task="effector", coordinates="x z", actuated="mot1 effector_frame")
    # overriding a project URDF's actuation: 3 of the 4RRR's 4 motors
    robot = load_robot("planar_4rrr", actuated="leg1_actuator leg2_actuator leg3_actuator")
    assert robot.n_act == 3


SCENARIO = """
name = "gepetto_five_bar_pd"
robot = "{robot}"
duration = 0.2

[robot_options]
task = "effector"
coordinates = "x z"

[trajectory]
center = [0.0, -0.36]
amplitude = [0.02, 0.01]
frequency_hz = [1.0, 1.0]
phase = [0.0, 1.5707963267948966]

[controller]
type = "pd"
kp = 200.0
kv = 10.0
"""


@pytest.mark.slow  # the idle-DOF five-bar (test_idle.py) runs the same path in the default suite
def test_third_party_scenario_runs_on_both_engines():
    """FL-PD on the assembled Gepetto five-bar through a scenario's robot_options: engines agree ≤ 1e-9 m."""
    from ccrobot.experiments import compiler_available
    from ccrobot.experiments.compiled import run_scenario_compiled
    from ccrobot.experiments.config import load_scenario_text
    from ccrobot.experiments.runner import run_scenario

    cfg = load_scenario_text(SCENARIO.format(robot=GEPETTO.as_posix()), "gepetto.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = run_scenario(cfg)
        assert (
            a.error is None and a.metrics["rms_position_error_m"] < 1e-4
        )  # measured 4.5e-6 m over 1 s
        assert a.metrics["max_constraint_residual_m"] <= 1e-9
        if not compiler_available():
            pytest.skip("no C compiler")
        b = run_scenario_compiled(cfg)
    assert np.max(np.abs(a.log["q"] - b.log["q"])) <= 1e-9
