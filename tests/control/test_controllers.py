"""Controllers of issue 5: NN impedance at zero weights, FL-PD, layering, wrench mapping.

Tests ccrobot/control/{base,flpd,nn_impedance}.py against hand-written laws,
the symbolic FL-PD function and the perfect-model closed loop.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ccrobot
from ccrobot.control.base import CommandConfig, CommandGenerator, RedundancyConfig
from ccrobot.control.flpd import FLPDConfig, FLPDController
from ccrobot.control.nn import NNConfig
from ccrobot.control.nn_impedance import NNImpedanceConfig, NNImpedanceController
from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.errors import ConfigError
from ccrobot.experiments import run
from ccrobot.experiments.build import controller_from_config, robots_for
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.trajectory import SineTrajectory, trajectory_from_config
from ccrobot.symbolic.flpd import flpd_function, flpd_numeric
from ccrobot.types import Measurement

T = 1e-3
CONTROL_DIR = Path(ccrobot.__file__).parent / "control"


def paper_trajectory(robot) -> SineTrajectory:
    n = robot.n_task
    return SineTrajectory(
        center=robot.home_pose.copy(),
        amplitude=np.array([0.1, 0.1, np.pi / 20])[:n],
        frequency_hz=np.ones(n),
        phase=np.zeros(n),
    )


def random_measurement(
    robot, rng, t: float, traj: SineTrajectory, force=None, scale: float = 1.0
) -> Measurement:
    """A measurement near the desired pose at ``t`` (``scale`` x a few mm / mrad off, random velocity)."""
    xd, xd_dot, _ = traj(t)
    n = robot.n_task
    x = xd + scale * rng.normal(scale=[3e-3, 3e-3, 2e-2][:n])
    xdot = xd_dot + scale * rng.normal(scale=0.05, size=n)
    q = robot.inverse_kinematics(x)
    qa_dot = robot.jacobian_actuated_from_task(q) @ xdot
    return Measurement(
        t=t,
        x=x,
        xdot=xdot,
        q_a=robot.actuated_positions(q),
        qdot_a=qa_dot,
        force=np.zeros(n) if force is None else np.asarray(force, dtype=float),
        x_env=robot.home_pose.copy(),
    )


# ------------------------------------------------------------------ NN at zero weights
@pytest.mark.parametrize("mode", ["paper", "preprocessed", "partitioned"])
def test_zero_weights_give_exactly_the_robust_pd_torque(robot4, mode):
    """F = s ⊙ (Kv + ρ ZM) r', r' = s ⊙ (ė + Λ e), then the minimum-norm torque (paper: 'a robust PD')."""
    rng = np.random.default_rng(5)
    robot, n = robot4, robot4.n_task
    traj = paper_trajectory(robot)
    Lam, Kv, rho, ZM = (
        np.array([100.0, 80.0, 120.0]),
        np.array([10.0, 12.0, 8.0]),
        np.array([1.0, 0.5, 2.0]),
        10.0,
    )
    scale = np.array([1.0, 1.0, 0.06])
    nn = NNConfig(
        Lambda=tuple(Lam),
        Kv=tuple(Kv),
        rho=1.0,
        ZM=ZM,
        eta1=50.0,
        eta2=10.0,
        k=0.1,
        input_mode=mode,
    )
    cfg = NNImpedanceConfig(nn, rho=tuple(rho), task_scale=tuple(scale))
    ctrl = NNImpedanceController(robot, cfg, CommandGenerator(n, T, traj, CommandConfig()), T)
    t = 0.123
    m = random_measurement(robot, rng, t, traj)
    ctrl.reset(t, m)
    tau = ctrl.step(t, m)
    xd, xd_dot, _ = traj(t)
    e, e_dot = xd - m.x, xd_dot - m.xdot
    r_scaled = scale * (e_dot + Lam * e)
    F = scale * ((Kv + rho * ZM) * r_scaled)
    q = robot.inverse_kinematics(m.x)
    np.testing.assert_allclose(ctrl.signals()["F_task"], F, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(tau, resolve_redundancy(robot, q, F), rtol=1e-9, atol=1e-11)
    assert np.all(ctrl.signals()["f_hat"] == 0.0)
    # learning is on: the next tick is no longer the robust PD
    m2 = random_measurement(robot, rng, t + T, traj)
    ctrl.step(t + T, m2)
    assert np.any(ctrl.signals()["f_hat"] != 0.0)


def test_frozen_weights_stay_the_robust_pd(robot4):
    cfg = load_scenario(
        "nn_position_frozen", {"environment.kind": "none", "impedance.enabled": False}
    )
    robot = robot4
    traj = trajectory_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, traj)
    rng = np.random.default_rng(2)
    m = random_measurement(robot, rng, 0.0, traj)
    ctrl.reset(0.0, m)
    for k in range(5):
        t = k * T
        m = random_measurement(robot, rng, t, traj)
        ctrl.step(t, m)
        xd, xd_dot, _ = traj(t)
        r = (xd_dot - m.xdot) + 100.0 * (xd - m.x)
        np.testing.assert_allclose(ctrl.signals()["F_task"], 20.0 * r, rtol=1e-13, atol=1e-12)
        assert ctrl.signals()["z_norm"] == 0.0


# ------------------------------------------------------------------ FL-PD
@pytest.mark.parametrize("force_feedforward", [False, True])
def test_flpd_torque_equals_the_symbolic_law(robot4, force_feedforward):
    """Same law as ccrobot.symbolic.flpd: its numpy reference and its CasADi function, to 1e-10."""
    rng = np.random.default_rng(11)
    robot, n = robot4, robot4.n_task
    traj = paper_trajectory(robot)
    kp, kv = rng.uniform(100, 800, n), rng.uniform(5, 40, n)
    weights = rng.uniform(0.5, 2.0, robot.n_act)
    ctrl = FLPDController(
        robot,
        FLPDConfig(tuple(kp), tuple(kv), force_feedforward),
        CommandGenerator(n, T, traj, CommandConfig()),
        RedundancyConfig(weights=tuple(weights)),
    )
    t = 0.37
    F_meas = rng.normal(size=n)
    m = random_measurement(robot, rng, t, traj, force=F_meas)
    ctrl.reset(t, m)
    tau = ctrl.step(t, m)
    q = robot.inverse_kinematics(m.x)
    xd, xd_dot, xd_ddot = traj(t)
    F_ff = F_meas if force_feedforward else np.zeros(n)
    args = (q, m.x, m.xdot, xd, xd_dot, xd_ddot, kp, kv, F_ff, weights)
    tau_ref, F_ref = flpd_numeric(robot, *args)
    np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ctrl.signals()["F_task"], F_ref, rtol=0, atol=1e-10)
    tau_sym, F_sym = (np.asarray(v).ravel() for v in flpd_function(robot)(*args))
    np.testing.assert_allclose(tau, tau_sym, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ctrl.signals()["F_task"], F_sym, rtol=0, atol=1e-10)


def _perfect_model_run(rate_hz: float):
    """FL-PD Kp = 400, Kv = 40 (critically damped, 20 rad/s) on a perfect model, 1.5 s.

    Plant friction off, free space, mass_scale 1, sensors exact, started at
    rest on the moving paper trajectory (initial velocity error 0.63 m/s).
    """
    cfg = load_scenario(
        "pd",
        {
            "plant.friction": False,
            "controller.kp": 400.0,
            "controller.kv": 40.0,
            "plant.initial": "rest",
            "duration": 1.5,
            "control.rate_hz": rate_hz,
            "plant.dt": 1.0 / rate_hz,
        },
    )
    return run(cfg)  # the default engine (compiled where a compiler exists: same laws, ≤ 1e-9 m)


@pytest.fixture(scope="module")
def perfect_model_run():
    return _perfect_model_run(1000.0)


def test_flpd_perfect_model_tracks_the_error_ode(perfect_model_run):
    """Early on the error is ë + Kv ė + Kp e = 0 from e(0) = 0, ė(0) = ẋd(0): e(t) = ẋd(0) t e^{-20 t}."""
    log = perfect_model_run.log
    t, x, xd = log["t"], log["x"], log["xd"]
    xd_dot0 = 0.1 * 2 * np.pi
    e_ode = xd_dot0 * t * np.exp(-20.0 * t)
    w = t <= 0.3
    err = (xd - x)[w, 0]
    # sampled-data deviation from the continuous ODE, O(T): measured 1.9 % of the 11.6 mm peak
    assert np.max(np.abs(err - e_ode[w])) < 0.04 * np.max(e_ode)
    assert np.max(np.abs(err)) == pytest.approx(xd_dot0 / (20.0 * np.e), rel=0.03)


def _residual(run) -> float:
    log = run.log
    w = log["t"] >= 1.0
    return float(np.max(np.linalg.norm((log["x"] - log["xd"])[w, :2], axis=1)))


def test_flpd_perfect_model_error_vanishes_to_the_sampled_data_residual(perfect_model_run):
    """After 1 s the transient is e^{-20}-small; what is left is the ZOH residual, O(T).

    The torque is held over T while ẍd keeps changing: an acceleration error
    of about x⃛d T/2 = 0.1 (2π)³ 1e-3 / 2 = 0.012 m/s² per axis, which the PD
    loop attenuates by |−ω² + j Kv ω + Kp| = |360 + 251 j| = 439 at 1 Hz:
    2.8e-5 m per axis, 4e-5 m in (x, y). Measured: 4.1e-5 m over [1, 1.5] s
    (the shipped ``pd_kp400``, friction on, Kv = 10, has 1.3 mm RMS),
    and 2.1e-5 m at 2 kHz: halving T halves it.
    """
    r1 = _residual(perfect_model_run)
    assert r1 < 6e-5
    assert perfect_model_run.metrics["saturation_events"] == 0
    r2 = _residual(_perfect_model_run(2000.0))
    assert 0.4 < r2 / r1 < 0.6


# ------------------------------------------------------------------ layering
CONTROL_MODULES = sorted(p.stem for p in CONTROL_DIR.glob("*.py") if p.stem != "__init__")


def test_controllers_never_import_the_plant_at_import_time():
    code = (
        "import importlib, json, sys\n"
        f"for m in {CONTROL_MODULES!r}:\n"
        "    importlib.import_module('ccrobot.control.' + m)\n"
        "print(json.dumps(sorted(k for k in sys.modules if k.startswith(('ccrobot.sim', 'ccrobot.experiments')))))\n"
    )
    root = Path(ccrobot.__file__).parent.parent
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=root,
        timeout=120,
        check=True,
    )
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []


@pytest.mark.parametrize("module", CONTROL_MODULES)
def test_no_control_module_mentions_ccrobot_sim_in_any_import(module):
    """Also the lazy imports inside functions (ast walk of the whole module)."""
    tree = ast.parse((CONTROL_DIR / f"{module}.py").read_text())
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
            if node.module == "ccrobot":
                names += [f"ccrobot.{a.name}" for a in node.names]
    assert not [n for n in names if n == "ccrobot.sim" or n.startswith("ccrobot.sim.")]


# ------------------------------------------------------------------ wrench mapping
@pytest.mark.parametrize(
    ("scenario", "overrides"),
    [
        ("pd", {}),
        ("pd", {"redundancy.weights": [1.0, 2.0, 0.5, 1.5], "redundancy.preload": 0.3}),
        ("nn_position", {}),
        ("nn_force", {}),
        ("free_to_contact", {"redundancy.weights": [1.0, 2.0, 0.5, 1.5]}),
        ("nn_position", {"redundancy.method": "bounded_qp"}),
        ("pd", {"redundancy.method": "bounded_qp", "redundancy.weights": [1.0, 2.0, 0.5, 1.5]}),
    ],
)
def test_actuator_torques_produce_the_task_wrench(robot4, scenario, overrides):
    """Jᵀτ = F_task for every controller output (J at the measured pose)."""
    cfg = load_scenario(scenario, overrides)
    robot = robots_for(cfg)
    traj = trajectory_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, traj)
    bounded = cfg["redundancy.method"] == "bounded_qp"
    # the QP is exact only while the wrench is within the torque limits: small errors there
    scale = 0.05 if bounded else 1.0
    rng = np.random.default_rng(3)
    m = random_measurement(robot, rng, 0.0, traj, force=rng.normal(size=3), scale=scale)
    ctrl.reset(0.0, m)
    for k in range(4):
        m = random_measurement(robot, rng, k * T, traj, force=rng.normal(size=3), scale=scale)
        tau = ctrl.step(k * T, m)
        J = robot.jacobian_actuated_from_task(robot.inverse_kinematics(m.x))
        F = ctrl.signals()["F_task"]
        np.testing.assert_allclose(
            J.T @ tau, F, rtol=1e-9, atol=1e-10 * max(1.0, np.max(np.abs(F)))
        )
        if bounded:
            assert ctrl.distribute.qp_exact
            assert np.all(np.abs(tau) <= robot.effort_limit + 1e-9)


def test_bounded_distribution_respects_the_limits_when_the_wrench_is_infeasible(robot4):
    cfg = load_scenario("nn_position", {"redundancy.method": "bounded_qp"})
    traj = trajectory_from_config(cfg, robot4)
    ctrl = controller_from_config(cfg, robot4, traj)
    rng = np.random.default_rng(3)
    m = random_measurement(robot4, rng, 0.0, traj, scale=3.0)
    ctrl.reset(0.0, m)
    tau = ctrl.step(0.0, m)
    J = robot4.jacobian_actuated_from_task(robot4.inverse_kinematics(m.x))
    F = ctrl.signals()["F_task"]
    assert not ctrl.distribute.qp_exact
    assert np.all(np.abs(tau) <= robot4.effort_limit + 1e-9)
    assert np.linalg.norm(J.T @ tau - F) < np.linalg.norm(F)


# ------------------------------------------------------------------ spatial tasks
def test_gravity_in_task_is_zero_on_the_planar_robots_only(robot4, robot3, five_bar, robot_delta):
    """Paper: 'the gravity part is zero as the manipulator is planar'; the Delta carries its weight on z."""
    from ccrobot.control.builtin import gravity_in_task

    assert not gravity_in_task(robot4) and not gravity_in_task(robot3)
    assert not gravity_in_task(five_bar)
    assert gravity_in_task(robot_delta)
    g = robot_delta.task_dynamics(robot_delta.q_home, np.zeros(3))[1]
    assert abs(g[0]) < 1e-12 and abs(g[1]) < 1e-12 and 8.0 < g[2] < 10.0  # [N] along +z


@pytest.mark.parametrize(
    ("scenario", "choice", "nets"),
    [
        ("delta_pd", "auto", 4),
        ("delta_pd", "off", 3),
        ("nn_tuned", "auto", 3),  # planar: the paper's three networks, unchanged
        ("nn_tuned", "on", 4),
    ],
)
def test_partitioned_nn_gains_a_gravity_network_where_gravity_acts(scenario, choice, nets):
    over = {
        "controller.type": "nn",
        "controller.partitioned": True,
        "controller.gravity_net": choice,
    }
    cfg = load_scenario(scenario, over)
    robot = robots_for(cfg)
    ctrl = controller_from_config(cfg, robot, trajectory_from_config(cfg, robot))
    n = robot.n_task
    assert len(ctrl.params.weight_shapes()) == nets and ctrl.params.gravity == (nets == 4)
    assert all(sw[1] == n for _, sw in ctrl.params.weight_shapes())  # outputs: one per task axis
    assert ctrl.net.n_in == 4 * n  # [ẍ_d + Λė, ẋ_d + Λe, p(x_d), ẋ_d], no angle on these tasks
    single = load_scenario(scenario, {**over, "controller.partitioned": False})
    if choice == "on":
        with pytest.raises(ConfigError, match="gravity_net.*partitioned"):
            controller_from_config(single, robot, trajectory_from_config(single, robot))
    else:  # auto / off without partitioning: one network, no gravity part
        one = controller_from_config(single, robot, trajectory_from_config(single, robot))
        assert len(one.params.weight_shapes()) == 1 and not one.params.gravity


def test_angle_features_cover_every_angle_coordinate(robot4, robot_delta):
    """sin/cos of roll, pitch and yaw wherever present: yaw on the 4RRR, none on the Delta."""
    from types import SimpleNamespace

    from ccrobot.control.builtin import angle_axes

    assert angle_axes(robot4) == (2,) and angle_axes(robot_delta) == ()
    assert angle_axes(SimpleNamespace(task_coordinates=("roll", "pitch"))) == (0, 1)
    assert angle_axes(SimpleNamespace(task_coordinates=("x", "z", "pitch", "yaw"))) == (2, 3)


def test_command_generator_estimates_the_floor_stiffness_on_z():
    """x y z task, force axis z: one estimator (z only) learns a 2000 N/m floor from a 1000 N/m
    guess and the force reaches F_d; ideal tracking x = x_c, 3 s at 1 kHz (measured: K̂ = 1998.7
    N/m, F_z = −5.0006 N)."""
    from ccrobot.control.estimator import StiffnessEstimatorConfig
    from ccrobot.control.impedance import ImpedanceConfig

    k, b, o, fd = 2000.0, 50.0, -0.484, -5.0
    traj = SineTrajectory(
        center=np.array([0.0, 0.0, o]),
        amplitude=np.array([0.03, 0.03, 0.0]),
        frequency_hz=np.array([1.0, 1.0, 0.0]),
        phase=np.array([0.0, np.pi / 2, 0.0]),
    )
    cfg = CommandConfig(
        ImpedanceConfig(),
        (False, False, True),
        (0.0, 0.0, fd),
        StiffnessEstimatorConfig(initial_stiffness=1000.0, filter_bandwidth=30.0),
    )
    gen = CommandGenerator(3, T, traj, cfg)
    x_env = np.array([0.0, 0.0, o])

    def meas(t, x, xdot):
        F = np.array([0.0, 0.0, min(0.0, k * (x[2] - o) + b * xdot[2])])
        return Measurement(t, x, xdot, np.zeros(3), np.zeros(3), F, x_env.copy())

    x0, v0, _ = traj(0.0)
    x0[2] = o + fd / k  # start pressed in at the set-point
    gen.reset(0.0, meas(0.0, x0, v0))
    x, xdot = x0, v0
    for i in range(3000):
        x, xdot, _ = gen.step(i * T, meas(i * T, x, xdot))
    assert gen.k_hat[2] == pytest.approx(k, rel=1e-3)
    assert np.isnan(gen.k_hat[:2]).all() and set(gen.estimators) == {2}
    assert k * (x[2] - o) + b * xdot[2] == pytest.approx(fd, abs=0.005)
