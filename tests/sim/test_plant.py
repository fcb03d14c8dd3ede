"""Independent physics checks of :class:`ccrobot.sim.Plant`.

Reference quantities come from RobotModel (task-space dynamics, IK),
Pinocchio's own constrained dynamics and scipy's tight ODE solver, never
from the plant's own code paths.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.errors import CcrobotError, ConfigError, SimulationDiverged, UnreachablePose
from ccrobot.laws.friction import FrictionParams, friction_torque
from ccrobot.laws.xp import NUMPY
from ccrobot.sim import (
    DEFAULT_DT,
    DisturbanceConfig,
    MassSpringDamper,
    Plant,
    SensorConfig,
)
from ccrobot.sim.plant import MAX_JOINT_SPEED

OFF_HOME = np.array([0.03, -0.02, 0.15])  # a pose offset away from the symmetric home
XDOT = np.array([0.2, -0.1, 0.5])


def _sine_torque(robot, t: float) -> np.ndarray:
    """An exciting, smooth actuator-torque pattern [N m]."""
    k = np.arange(robot.n_act)
    return 0.4 * np.sin(2 * np.pi * (0.7 + 0.3 * k) * t + k)


@pytest.fixture(scope="module")
def free_plant(robot4):
    return Plant(robot4, friction=False)


# ---------------------------------------------------------------- instantaneous dynamics
def test_kkt_matches_pinocchio_constraint_dynamics(robot4, free_plant):
    p = free_plant
    p.reset(robot4.home_pose + OFF_HOME, XDOT)
    tau = np.array([0.3, -0.2, 0.5, 0.1])
    a = p.tree_acceleration(tau)
    m = robot4.model
    d = m.createData()
    cms = pin.StdVec_RigidConstraintModel()
    for c in robot4.constraint_models:
        cms.append(c)
    cds = pin.StdVec_RigidConstraintData()
    for c in robot4.constraint_models:
        cds.append(c.createData())
    pin.initConstraintDynamics(m, d, cms, cds)
    ddq = pin.constraintDynamics(
        m, d, p.q, p.v, robot4.B.T @ tau, cms, cds, pin.ProximalSettings(1e-12, 1e-8, 10)
    )
    assert np.max(np.abs(a)) > 1.0  # a real motion, not a trivial zero
    assert np.max(np.abs(ddq - a)) <= 1e-8


@pytest.mark.parametrize("xdot", [np.zeros(3), XDOT])
def test_task_acceleration_matches_task_dynamics(robot4, free_plant, xdot):
    p = free_plant
    x0 = robot4.home_pose + OFF_HOME
    p.reset(x0, xdot)
    tau = np.array([0.3, -0.2, 0.5, 0.1])
    q = robot4.inverse_kinematics(x0)
    Mbar, hbar = robot4.task_dynamics(q, xdot)
    J = robot4.jacobian_actuated_from_task(q)
    expected = np.linalg.solve(Mbar, J.T @ tau - hbar)
    got = p.task_acceleration(tau)
    assert np.max(np.abs(got - expected)) <= 1e-8
    assert p.t == 0.0 and p.saturation_events == 0  # no side effects


@pytest.mark.parametrize("s", [0.2, 0.8])
def test_mass_scale_scales_acceleration(robot4, s):
    tau = np.array([0.3, -0.2, 0.5, 0.1])
    p1 = Plant(robot4, friction=False)
    ps = Plant(robot4, friction=False, mass_scale=s)
    for p in (p1, ps):
        p.reset(robot4.home_pose + OFF_HOME)
    a1, a_s = p1.task_acceleration(tau), ps.task_acceleration(tau)
    assert np.max(np.abs(a_s * s - a1)) <= 1e-12 * np.max(np.abs(a1))
    # friction is not scaled: the nominal robot keeps its own URDF friction
    assert np.array_equal(ps.robot.joint_friction, robot4.joint_friction)


# ---------------------------------------------------------------- energy
def test_passive_energy_is_conserved(robot4):
    p = Plant(robot4, friction=False)
    p.reset(robot4.home_pose, [0.05, -0.03, 0.2])
    e0 = p.energy()
    zero = np.zeros(robot4.n_act)
    drift = 0.0
    for _ in range(250):
        p.step(zero, 0.01)
        drift = max(drift, abs(p.energy() - e0) / e0)
    assert p.t == pytest.approx(2.5)
    assert drift <= 1e-4
    assert p.constraint_residual() <= 1e-9


def _friction_power(robot, q, v) -> float:
    """Independent friction dissipation Σ f(ω) ω at tree and loop joints [W]."""
    from ccrobot.sim import FRICTION_VELOCITY_SCALE

    # written out here on purpose (an oracle independent of ccrobot.laws.friction)
    w_loop = robot.loop_joint_rate_jacobian(q) @ v
    ws = FRICTION_VELOCITY_SCALE
    f_tree = robot.joint_friction * np.tanh(v / ws) + robot.joint_damping * v
    f_loop = robot.loop_friction * np.tanh(w_loop / ws) + robot.loop_damping * w_loop
    return float(f_tree @ v + f_loop @ w_loop)


def test_energy_balance_with_friction_torques_environment_disturbance(robot4):
    env = MassSpringDamper.paper()
    dist = DisturbanceConfig(kind="sine", amplitude=0.2, frequency_hz=10.0)
    p = Plant(robot4, environment=env, friction=True, disturbance=dist)
    p.reset(robot4.home_pose, [0.05, 0.0, 0.3])
    e0 = p.energy()
    Be = np.eye(3)
    T, h = 1.0, 1e-3
    act = robot4.actuated_index
    # Independent trapezoid over the 1 ms ZOH intervals from the plant's states.
    trap = {"actuator": 0.0, "disturbance": 0.0, "friction": 0.0, "environment": 0.0}

    def powers(tau, t):
        q, v = p.q, p.v
        xd = robot4.task_jacobian(q) @ v
        taud = 0.2 * math.sin(20 * math.pi * t) * np.ones(robot4.n_act)
        return {
            "actuator": float(tau @ v[act]),
            "disturbance": -float(taud @ v[act]),
            "friction": _friction_power(robot4, q, v),
            "environment": float(xd @ Be @ xd),
        }

    for k in range(int(round(T / h))):
        tau = _sine_torque(robot4, k * h)
        p0 = powers(tau, p.t)
        p.step(tau, h)
        p1 = powers(tau, p.t)
        for key in trap:
            trap[key] += 0.5 * h * (p0[key] + p1[key])
    led = p.work()
    dE = p.energy() - e0
    total = abs(led.actuator) + abs(led.disturbance) + led.friction + led.environment
    assert led.friction > 0 and led.environment > 0
    assert abs(led.friction) > 0.05 * total  # friction matters in this test
    # RK4-quadrature ledger (same quadrature as the state): tight.
    assert abs(dE - led.net) <= 1e-6 * total
    # Independent trapezoid from the state and the URDF friction law.
    trap_net = trap["actuator"] + trap["disturbance"] - trap["friction"] - trap["environment"]
    assert abs(dE - trap_net) <= 1e-3 * total
    for key in trap:
        assert abs(trap[key] - getattr(led, key)) <= 1e-3 * total


def test_friction_never_injects_energy(robot4):
    """Passive robot with friction only: energy decreases monotonically, no chatter."""
    p = Plant(robot4, friction=True)
    p.reset(robot4.home_pose, [0.1, -0.05, 0.5])
    zero = np.zeros(robot4.n_act)
    e0 = e_prev = p.energy()
    for _ in range(600):
        p.step(zero, DEFAULT_DT)
        e = p.energy()
        assert e <= e_prev + 1e-15 * e0
        e_prev = e
    assert e_prev < 1e-12 * e0  # comes to rest (the tanh law has no stick phase to hold it)
    assert p.work().friction == pytest.approx(e0, rel=1e-6)


@settings(max_examples=200, deadline=None)
@given(
    w=st.floats(-1e3, 1e3, allow_nan=False),
    fc=st.floats(0, 10),
    b=st.floats(0, 10),
    ws=st.floats(1e-4, 1.0),
)
def test_regularized_friction_is_dissipative(w, fc, b, ws):
    p = FrictionParams(np.array([fc]), np.array([b]), 1.0 / ws)
    f = friction_torque(NUMPY, p, np.array([w]))
    assert f[0] * w >= 0.0
    assert abs(f[0]) <= fc + b * abs(w) + 1e-12


# ---------------------------------------------------------------- constraints and accuracy
@pytest.mark.parametrize(
    "seconds", [3.0, pytest.param(10.0, marks=pytest.mark.slow)], ids=["3s", "10s"]
)
def test_loop_residual_stays_tiny(robot4, seconds):
    p = Plant(robot4, environment=MassSpringDamper.paper(), friction=True)
    p.reset()
    worst = 0.0
    for k in range(round(100 * seconds)):
        p.step(3.0 * _sine_torque(robot4, 0.01 * k), 0.01)
        worst = max(worst, p.constraint_residual())
    travel = np.max(np.abs(p.task_state().x - robot4.home_pose))
    assert travel > 1e-3  # the trajectory really moved
    assert worst <= 1e-9


@pytest.fixture(scope="module")
def accuracy_case(robot4):
    """Constant torques from rest: the platform travels 0.17 m and 0.22 rad in 0.5 s (0.55 m/s)."""
    q0 = robot4.inverse_kinematics(robot4.home_pose)
    tau = resolve_redundancy(robot4, q0, np.array([2.0, 1.0, 0.02]))
    ts = np.linspace(0.0, 0.5, 51)
    qs = [q0.copy()]

    def rhs(t, y):
        x, xd = y[:3], y[3:]
        q = robot4.inverse_kinematics(x, qs[-1])
        qs.append(q)
        Mbar, hbar = robot4.task_dynamics(q, xd)
        J = robot4.jacobian_actuated_from_task(q)
        return np.concatenate([xd, np.linalg.solve(Mbar, J.T @ tau - hbar)])

    y0 = np.concatenate([robot4.home_pose, np.zeros(3)])
    sol = solve_ivp(rhs, (0.0, 0.5), y0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=ts)
    assert sol.success
    return tau, ts, sol.y[:3].T


def test_integration_accuracy_against_tight_reference(robot4, accuracy_case):
    tau, ts, X_ref = accuracy_case
    p = Plant(robot4, friction=False)
    assert p.dt == DEFAULT_DT
    err = 0.0
    for k in range(1, len(ts)):
        p.step(tau, ts[k] - ts[k - 1])
        err = max(err, float(np.max(np.abs(p.task_state().x - X_ref[k]))))
    assert np.max(np.abs(X_ref[-1] - X_ref[0])[:2]) > 0.1  # a large motion
    assert err <= 1e-6


# ---------------------------------------------------------------- sensors and replay
def test_sensor_noise_is_seeded_and_has_configured_std(robot4):
    cfg = SensorConfig(std={"x": 1e-4, "force": 0.05}, bias={"qdot_a": 0.01}, seed=7)
    p1 = Plant(robot4, sensors=cfg, environment=MassSpringDamper.paper())
    p2 = Plant(robot4, sensors=cfg, environment=MassSpringDamper.paper())
    exact = p1.task_state().x
    a = np.array([p1.measure().x for _ in range(4000)])
    b = np.array([p2.measure().x for _ in range(4000)])
    assert np.array_equal(a, b)
    err = a - exact
    assert np.all(np.abs(err.std(axis=0) / 1e-4 - 1.0) < 0.05)
    assert np.all(np.abs(err.mean(axis=0)) < 5 * 1e-4 / math.sqrt(4000))
    m = p1.measure()
    assert np.allclose(m.qdot_a, 0.01, atol=0, rtol=1e-12)  # at rest: bias only
    assert np.array_equal(m.q_a, p1.q[robot4.actuated_index])  # noiseless channel is exact
    p3 = Plant(robot4, sensors=SensorConfig(std={"x": 1e-4}, seed=8))
    assert not np.array_equal(p3.measure().x, Plant(robot4, sensors=cfg).measure().x)


def test_get_set_state_replays_bit_for_bit(robot4):
    p = Plant(
        robot4,
        environment=MassSpringDamper.paper(),
        disturbance=DisturbanceConfig(kind="sine"),
        sensors=SensorConfig(std={"x": 1e-5, "xdot": 1e-3, "force": 0.01}, seed=3),
    )
    p.reset(robot4.home_pose, XDOT * 0.1)
    for k in range(50):
        p.step(_sine_torque(robot4, 0.002 * k), 0.002)
        p.measure()
    s = p.get_state()

    def run():
        rows = []
        for k in range(50):
            p.step(200 * _sine_torque(robot4, 0.1 + 0.002 * k), 0.002)  # saturating too
            m = p.measure()
            rows.append(np.concatenate([[m.t], m.x, m.xdot, m.force, p.q, p.v, [p.energy()]]))
        return np.array(rows), p.saturation_events, p.work()

    A, na, wa = run()
    p.set_state(s)
    B, nb, wb = run()
    assert np.array_equal(A, B) and na == nb and wa == wb
    assert na > s.saturation_events
    # measuring (whose evaluation the next step reuses) does not change the trajectory
    p.set_state(s)
    for k in range(50):
        p.step(200 * _sine_torque(robot4, 0.1 + 0.002 * k), 0.002)
    assert np.array_equal(p.q, A[-1, 10:19]) and np.array_equal(p.v, A[-1, 19:28])


# ---------------------------------------------------------------- disturbance
def test_disturbance_subtracts_from_actuator_torque(robot4):
    tau = np.array([0.3, -0.2, 0.5, 0.1])
    p0 = Plant(robot4, friction=False)
    pd = Plant(
        robot4, friction=False, disturbance=DisturbanceConfig(kind="constant", amplitude=0.2)
    )
    for p in (p0, pd):
        p.reset(robot4.home_pose + OFF_HOME, XDOT)
    assert np.allclose(
        pd.task_acceleration(tau), p0.task_acceleration(tau - 0.2), rtol=0, atol=1e-12
    )
    ps = Plant(robot4, friction=False, disturbance=DisturbanceConfig(kind="sine", amplitude=0.2))
    ps.step(np.zeros(4), 0.025)  # sin(20π · 0.025) = 1
    p0.reset()
    p0.step(np.full(4, -0.2), 0.025)
    assert np.max(np.abs(ps.v)) > 0  # the sine does move it
    n = robot4.null_space_direction(robot4.q_home)
    pn = Plant(
        robot4, friction=False, disturbance=DisturbanceConfig(kind="constant", amplitude=tuple(n))
    )
    p0.reset()
    assert np.max(np.abs(pn.task_acceleration(tau) - p0.task_acceleration(tau))) <= 1e-12


# ---------------------------------------------------------------- errors and saturation
def test_bad_inputs_raise_config_error(robot4, free_plant):
    p = free_plant
    p.reset()
    with pytest.raises(ConfigError):
        p.step([np.nan, 0, 0, 0], 1e-3)
    with pytest.raises(ConfigError):
        p.step([0.0, 0.0, 0.0], 1e-3)
    for dur in (0.0, -1e-3, math.nan, math.inf):
        with pytest.raises(ConfigError):
            p.step(np.zeros(4), dur)
    with pytest.raises(ConfigError):
        p.task_acceleration(np.zeros(5))
    with pytest.raises(UnreachablePose):
        p.reset([2.0, 2.0, 0.0])
    with pytest.raises(ConfigError):
        p.reset([0.0, 0.4])
    for kw in ({"mass_scale": 0.0}, {"dt": -1.0}, {"friction_velocity_scale": 0.0}):
        with pytest.raises(ConfigError):
            Plant(robot4, **kw)
    with pytest.raises(ConfigError):
        Plant(robot4, disturbance=DisturbanceConfig(kind="constant", amplitude=(0.1, 0.2)))
    with pytest.raises(ConfigError):
        DisturbanceConfig(kind="square")
    with pytest.raises(ConfigError):
        SensorConfig(std={"torque": 1.0})
    assert issubclass(ConfigError, CcrobotError)
    assert p.t == 0.0  # nothing above moved the plant


def test_saturation_clips_and_counts(robot4):
    p = Plant(robot4, friction=False)
    big = np.array([100.0, -100.0, 3.0, 0.0])
    for _ in range(3):
        p.step(big, 5e-3)  # 5 sub-steps, counted once per call
    assert p.saturation_events == 3
    assert np.array_equal(p.tau_applied, [10.0, -10.0, 3.0, 0.0])
    p.step(np.zeros(4), 1e-3)
    assert p.saturation_events == 3
    q = Plant(robot4, friction=False)
    assert np.array_equal(q.task_acceleration(big), q.task_acceleration([10.0, -10.0, 3.0, 0.0]))


def test_divergence_raises_simulation_diverged(robot4):
    p = Plant(robot4, friction=False, saturate=False)
    p.step(np.zeros(4), 2e-3)
    with pytest.raises(SimulationDiverged) as info:
        for _ in range(100):
            p.step(np.array([1e7, 1e7, -1e7, 1e7]), 1e-3)
    err = info.value
    assert err.t is not None and err.state is not None
    assert np.all(np.isfinite(err.state.q)) and np.max(np.abs(err.state.v)) <= MAX_JOINT_SPEED
    assert np.all(np.isfinite(p.q)) and p.t == pytest.approx(err.state.t)


# ---------------------------------------------------------------- measurement
def test_measure_and_task_state(robot4):
    p = Plant(robot4, friction=False)
    p.reset(robot4.home_pose + OFF_HOME, XDOT)
    m = p.measure()
    assert m.t == 0.0
    assert np.allclose(m.x, robot4.home_pose + OFF_HOME, atol=1e-12)
    assert np.allclose(m.xdot, XDOT, atol=1e-12)
    assert np.array_equal(m.q_a, p.q[robot4.actuated_index])
    assert np.array_equal(m.force, np.zeros(3))
    assert np.array_equal(m.x_env, robot4.home_pose)
    ts = p.task_state()
    assert np.array_equal(ts.x, m.x) and np.array_equal(ts.xdot, m.xdot)
    p.step(np.zeros(4), 0.0123)
    assert p.t == 0.0123


@pytest.mark.parametrize("name", ["planar_3rrr", "five_bar"])
def test_other_shipped_robots(robots, name):
    r = robots[name]
    p = Plant(r, friction=False)
    xd = np.full(r.n_task, 0.1)
    p.reset(r.home_pose, xd)
    Mbar, hbar = r.task_dynamics(p.q, xd)
    J = r.jacobian_actuated_from_task(p.q)
    tau = np.linspace(0.1, 0.3, r.n_act)
    assert (
        np.max(np.abs(p.task_acceleration(tau) - np.linalg.solve(Mbar, J.T @ tau - hbar))) <= 1e-8
    )
    e0 = p.energy()
    for _ in range(50):
        p.step(np.zeros(r.n_act), 0.01)
    assert abs(p.energy() - e0) <= 1e-6 * e0
    assert p.constraint_residual() <= 1e-9
