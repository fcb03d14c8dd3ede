"""Environments: validation, sign convention, attached mass, walls (independent checks)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.errors import ConfigError
from ccrobot.sim import MassSpringDamper, Plant, Wall
from ccrobot.sim.environment import default_wall_normal, wall_normal_in_task

TAU = np.array([0.3, -0.2, 0.5, 0.1])


def _robot_side_residual(robot, plant, tau):
    """``Mbar ẍ + hbar − Jᵀτ + F`` from RobotModel's rigid-body task dynamics."""
    q = plant.q
    ts = plant.task_state()
    Mbar, hbar = robot.task_dynamics(q, ts.xdot)
    J = robot.jacobian_actuated_from_task(q)
    return Mbar @ plant.task_acceleration(tau) + hbar - J.T @ tau + plant.contact_force()


# ---------------------------------------------------------------- configuration
def test_mass_spring_damper_validation_names_the_field(robot4):
    with pytest.raises(ConfigError, match="Ke"):
        MassSpringDamper(Ke=-1.0)
    with pytest.raises(ConfigError, match="Be"):
        MassSpringDamper(Be=[[1.0, 2.0], [2.0, 1.0]])  # symmetric, indefinite
    with pytest.raises(ConfigError, match="Me"):
        MassSpringDamper(Me=[[1.0, 0.5], [0.0, 1.0]])  # not symmetric
    with pytest.raises(ConfigError, match="Me"):
        MassSpringDamper(Me=float("nan"))
    with pytest.raises(ConfigError, match="Ke"):
        MassSpringDamper(Ke=[1.0, 2.0]).bind(robot4)  # 2 entries for 3 task coordinates
    with pytest.raises(ConfigError, match="rest_pose"):
        MassSpringDamper(rest_pose=(0.0, 0.4)).bind(robot4)
    env = MassSpringDamper(Me=0.0, Be=[1.0, 2.0, 3.0], Ke=10.0).bind(robot4)
    assert env.mass is None  # Me = 0: a massless spring-damper
    assert np.array_equal(env.Be, np.diag([1.0, 2.0, 3.0])) and np.array_equal(
        env.Ke, 10 * np.eye(3)
    )
    assert np.array_equal(env.rest_pose, robot4.home_pose)
    assert MassSpringDamper.paper() == MassSpringDamper(Me=0.5, Be=1.0, Ke=10.0)


def test_wall_validation():
    with pytest.raises(ConfigError, match="normal"):
        Wall(normal=(0.0, 0.0))
    with pytest.raises(ConfigError, match="stiffness"):
        Wall(stiffness=0.0)
    with pytest.raises(ConfigError, match="damping"):
        Wall(damping=-1.0)
    assert Wall(normal=(0.0, 3.0)).normal == (0.0, 1.0)
    assert Wall(normal=(0.0, 0.0, 2.0)).normal == (0.0, 0.0, 1.0)
    with pytest.raises(ConfigError, match="normal"):
        Wall(normal=(1.0, 0.0, 0.0, 0.0))


def _task(*coords):
    """A stand-in robot with only a task (what the wall-normal functions read)."""
    return SimpleNamespace(name="stub", task_coordinates=coords, n_task=len(coords))


def test_wall_normal_over_the_position_axes_present(robot4, robot_delta):
    """One entry per position axis present (task order), or world (x, y, z) with zeros on absent axes."""
    np.testing.assert_array_equal(wall_normal_in_task([0.0, -2.0], robot4), [0.0, -1.0, 0.0])
    np.testing.assert_array_equal(wall_normal_in_task([0.0, -2.0, 0.0], robot4), [0.0, -1.0, 0.0])
    np.testing.assert_array_equal(wall_normal_in_task([0.0, 0.0, 5.0], robot_delta), [0, 0, 1])
    s = 1.0 / np.sqrt(2.0)
    np.testing.assert_allclose(wall_normal_in_task([1.0, 0.0, 1.0], robot_delta), [s, 0, s])
    # a vertical five-bar (x z): its two entries are (x, z)
    np.testing.assert_array_equal(wall_normal_in_task([0.0, 1.0], _task("x", "z")), [0.0, 1.0])
    np.testing.assert_array_equal(wall_normal_in_task([0.0, 0.0, 1.0], _task("x", "z")), [0, 1])
    np.testing.assert_array_equal(
        wall_normal_in_task([0.0, 1.0], _task("x", "z", "pitch")), [0.0, 1.0, 0.0]
    )
    with pytest.raises(ConfigError, match="along z"):
        wall_normal_in_task([0.0, 0.6, 0.8], robot4)
    with pytest.raises(ConfigError, match="3 entries"):
        wall_normal_in_task([0.0, 1.0], robot_delta)
    with pytest.raises(ConfigError, match="non-zero"):
        wall_normal_in_task([0.0, 0.0], robot4)
    with pytest.raises(ConfigError, match="position coordinate"):
        wall_normal_in_task([1.0, 0.0], _task("roll", "pitch"))


def test_default_wall_normal_from_the_robot(robot4, robot_delta, five_bar):
    """Against gravity (a floor) when gravity acts along a position axis, else the planar −y wall."""
    np.testing.assert_array_equal(default_wall_normal(robot_delta), [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(default_wall_normal(robot4), [0.0, -1.0, 0.0])
    np.testing.assert_array_equal(default_wall_normal(five_bar), [0.0, -1.0])
    np.testing.assert_array_equal(default_wall_normal(_task("x", "z")), [0.0, 1.0])
    # a planar robot under gravity along -x (its plane tilted): the floor faces +x
    np.testing.assert_array_equal(default_wall_normal(robot4, (-9.81, 0.0, 0.0)), [1.0, 0, 0])
    with pytest.raises(ConfigError, match="wall_normal"):
        default_wall_normal(_task("x", "roll"))


def test_floor_under_the_delta(robot_delta):
    """A floor 5 mm above the home pose: F = (0, 0, −k d), contact pose on the floor, energy ½ k d²."""
    home = robot_delta.home_pose
    floor = Wall(normal=(0.0, 0.0, 1.0), offset=float(home[2]) + 0.005, stiffness=1500.0)
    p = Plant(robot_delta, environment=floor, friction=False)
    p.reset(home)
    np.testing.assert_allclose(p.contact_force(), [0.0, 0.0, -7.5], rtol=1e-10, atol=1e-12)
    m = p.measure()
    np.testing.assert_allclose(m.x_env, [home[0], home[1], home[2] + 0.005], atol=1e-15)
    free = Plant(robot_delta, friction=False)
    free.reset(home)
    assert p.energy() - free.energy() == pytest.approx(0.5 * 1500.0 * 0.005**2, rel=1e-9)
    tau = np.array([0.2, -0.1, 0.3])
    assert np.max(np.abs(_robot_side_residual(robot_delta, p, tau))) <= 1e-9


# ---------------------------------------------------------------- mass-spring-damper
def test_sign_convention_pushing_in_gives_positive_force(robot4):
    env = MassSpringDamper(Ke=[10.0, 20.0, 0.5])
    p = Plant(robot4, environment=env, friction=False)
    delta = np.array([0.01, -0.02, 0.05])
    p.reset(robot4.home_pose + delta)
    assert np.allclose(p.contact_force(), [0.1, -0.4, 0.025], rtol=1e-12, atol=1e-14)
    assert p.energy() == pytest.approx(
        0.5 * (10 * 0.01**2 + 20 * 0.02**2 + 0.5 * 0.05**2), rel=1e-12
    )
    m = p.measure()
    assert np.array_equal(m.force, p.contact_force()) and np.array_equal(m.x_env, robot4.home_pose)


def test_attached_mass_adds_to_task_inertia(robot4):
    Me = np.diag([0.5, 0.7, 0.01])
    p = Plant(robot4, environment=MassSpringDamper(Me=Me, Be=3.0, Ke=10.0), friction=False)
    q = robot4.inverse_kinematics(robot4.home_pose)
    Mbar, _ = robot4.task_dynamics(q, np.zeros(3))
    J = robot4.jacobian_actuated_from_task(q)
    expected = np.linalg.solve(Mbar + Me, J.T @ TAU)  # at rest at the rest pose: δ = δ̇ = 0
    assert np.max(np.abs(p.task_acceleration(TAU) - expected)) <= 1e-10


def test_attached_environment_robot_side_balance(robot4):
    """Logged F satisfies Mbar ẍ + hbar − Jᵀτ = −F (RobotModel's rigid robot, no Me inside)."""
    env = MassSpringDamper.paper()
    p = Plant(robot4, environment=env, friction=False)
    p.reset(robot4.home_pose + np.array([0.01, -0.02, 0.1]), [0.1, 0.05, -0.3])
    worst = 0.0
    for k in range(40):
        tau = 2.0 * np.sin(np.arange(4) + 0.3 * k)
        p.step(tau, 5e-3)
        F = p.contact_force()
        assert np.max(np.abs(F)) > 0.05
        worst = max(worst, float(np.max(np.abs(_robot_side_residual(robot4, p, tau)))))
    assert worst <= 1e-6
    # ẍ is the plant's actual motion: second-order one-sided finite difference of ẋ.
    s = p.get_state()
    h = 1e-4
    xd = [p.task_state().xdot]
    acc = p.task_acceleration(tau)
    for _ in range(2):
        p.step(tau, h)
        xd.append(p.task_state().xdot)
    fd = (-3 * xd[0] + 4 * xd[1] - xd[2]) / (2 * h)
    assert np.max(np.abs(fd - acc)) <= 1e-5 * max(1.0, np.max(np.abs(acc)))
    p.set_state(s)
    # eq. (1) itself, F = Me ẍ + Be ẋ + Ke δ
    ts = p.task_state()
    eq1 = 0.5 * acc + ts.xdot + 10.0 * (ts.x - robot4.home_pose)
    assert np.max(np.abs(p.contact_force() - eq1)) <= 1e-10


def test_static_equilibrium_under_constant_task_force(robot4):
    Ke = 100.0
    Be = np.diag([29.0, 29.0, 14.0])  # about critical for Mbar + Me
    p = Plant(robot4, environment=MassSpringDamper(Me=0.5, Be=Be, Ke=Ke), friction=False)
    F0 = np.array([1.0, -0.5, 0.02])
    # start 1 % short of the predicted equilibrium (1e-4 m): 2 s of damping shrink the gap
    # ~1e4-fold, below 1e-7 (measured: 1 s shrinks it 125-fold); a wrong equilibrium stays off
    p.reset(robot4.home_pose + 0.99 * F0 / Ke)
    for _ in range(400):
        p.step(resolve_redundancy(robot4, p.q, F0), 5e-3)
    delta = p.task_state().x - robot4.home_pose
    assert np.max(np.abs(delta - F0 / Ke)) <= 1e-7
    assert np.max(np.abs(p.contact_force() - F0)) <= 1e-5


def test_detached_environment_is_inert(robot4):
    env = MassSpringDamper(Me=0.5, Be=1.0, Ke=10.0, attached=False, rest_pose=(0.0, 0.45, 1.5))
    p = Plant(robot4, environment=env, friction=False)
    free = Plant(robot4, friction=False)
    for pl in (p, free):
        pl.reset(robot4.home_pose + np.array([0.01, 0.0, 0.0]), [0.1, 0.0, 0.0])
    assert np.array_equal(p.contact_force(), np.zeros(3))
    assert np.max(np.abs(p.task_acceleration(TAU) - free.task_acceleration(TAU))) <= 1e-13
    assert p.energy() == pytest.approx(free.energy(), rel=1e-14)
    assert np.array_equal(p.measure().x_env, [0.0, 0.45, 1.5])


def test_stiff_massless_damper_gets_a_stable_substep(robot4):
    """Me = 0, Be = 100 against the 0.0054 kg m² platform rotation: ρ ≈ 2e4 1/s."""
    p = Plant(robot4, environment=MassSpringDamper(Me=0.0, Be=100.0, Ke=18.0))
    assert p.substep < 2e-5
    p.reset(robot4.home_pose, [0.0, 0.0, 1.0])
    e0 = p.energy()
    for _ in range(4):
        p.step(TAU, 5e-3)
    led = p.work()
    assert np.all(np.isfinite(p.v)) and np.max(np.abs(p.task_state().xdot)) < 0.1
    total = abs(led.actuator) + led.friction + led.environment
    assert abs(p.energy() - e0 - led.net) <= 1e-3 * total  # measured 2e-4: stiff decay at h ρ = 0.3


# ---------------------------------------------------------------- wall
WALL = Wall(normal=(0.0, 1.0), offset=0.35, stiffness=2000.0, damping=0.0)  # free space: y >= 0.35


def test_wall_no_force_when_away(robot4):
    p = Plant(robot4, environment=WALL, friction=False)
    free = Plant(robot4, friction=False)
    for pl in (p, free):
        pl.reset(robot4.home_pose, [0.1, -0.1, 0.2])
    assert np.array_equal(p.contact_force(), np.zeros(3))
    assert np.array_equal(p.task_acceleration(TAU), free.task_acceleration(TAU))
    assert p.energy() == free.energy()


def test_wall_penetration_force_matches_k_d(robot4):
    wall = Wall(normal=(0.0, 1.0), offset=0.35, stiffness=2000.0, damping=50.0)
    p = Plant(robot4, environment=wall, friction=False)
    x = robot4.home_pose + np.array([0.02, -0.06, 0.1])  # y = 0.34: d = 0.01 m
    p.reset(x)
    F = p.contact_force()
    assert np.allclose(F, [0.0, -20.0, 0.0], rtol=1e-10, atol=1e-10)  # into the wall, no moment
    assert np.max(np.abs(_robot_side_residual(robot4, p, TAU))) <= 1e-9
    assert p.energy() == pytest.approx(0.5 * 2000.0 * 0.01**2, rel=1e-9)
    m = p.measure()
    assert m.x_env[1] == pytest.approx(0.35, abs=1e-12) and m.x_env[0] == pytest.approx(
        x[0], abs=1e-12
    )
    # moving further in: damping adds b ḋ
    p.reset(x, [0.0, -0.1, 0.0])
    assert p.contact_force()[1] == pytest.approx(-(20.0 + 50.0 * 0.1), rel=1e-9)
    # pulling out fast: the wall never pulls
    p.reset(x, [0.0, 1.0, 0.0])
    assert np.array_equal(p.contact_force(), np.zeros(3))


@pytest.mark.parametrize("damping", [0.0, 20.0])
def test_wall_bounce_energy_bounded(robot4, damping):
    wall = Wall(normal=(0.0, 1.0), offset=0.35, stiffness=2000.0, damping=damping)
    p = Plant(robot4, environment=wall, friction=False)
    p.reset(robot4.home_pose, [0.0, -0.2, 0.0])
    e0 = p.energy()
    zero = np.zeros(4)
    energies, ys, forces = [], [], []
    for _ in range(120):
        p.step(zero, 5e-3)
        energies.append(p.energy())
        ys.append(p.task_state().x[1])
        forces.append(p.contact_force()[1])
    energies = np.array(energies)
    assert min(ys) < 0.35 and min(forces) < -1.0  # it did hit the wall
    assert max(ys) > 0.35 and p.task_state().xdot[1] > 0  # and came back out
    assert max(forces) <= 0.0  # F always points into the wall
    led = p.work()
    # The contact onset is a kink (b = 0) or a jump (b > 0) of the force inside an
    # RK4 step, so the energy error is first/second order there: ~2e-5 of e0.
    assert np.max(energies) <= e0 * (1 + 1e-4)
    assert abs(energies[-1] - e0 + led.environment) <= 1e-4 * e0
    if damping == 0.0:
        assert np.max(np.abs(energies - e0)) <= 1e-4 * e0
    else:
        assert led.environment > 0.05 * e0 and np.all(np.diff(energies) <= 1e-12 * e0)


def test_wall_normal_key_defaults_to_the_robot(robot4, robot_delta):
    """``environment.wall_normal = []``: the Delta's floor, the planar −y wall; a wrong length names the key."""
    from ccrobot.experiments.build import environment_from_config, wall_normal_world
    from ccrobot.experiments.config import load_scenario

    floor = load_scenario("delta_pd", {"environment.kind": "wall", "environment.wall_offset": -0.6})
    env = environment_from_config(floor, robot_delta).bind(robot_delta)
    np.testing.assert_array_equal(env.nt, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(wall_normal_world(floor, robot_delta), [0.0, 0.0, 1.0])
    planar = load_scenario("pd", {"environment.kind": "wall"})
    np.testing.assert_array_equal(environment_from_config(planar, robot4).normal, (0.0, -1.0))
    shipped = load_scenario("free_to_contact")
    np.testing.assert_array_equal(environment_from_config(shipped, robot4).normal, (0.0, -1.0))
    bad = load_scenario("delta_pd", {"environment.kind": "wall", "environment.wall_normal": [0, 1]})
    with pytest.raises(ConfigError, match="environment.wall_normal.*3 entries"):
        environment_from_config(bad, robot_delta)
