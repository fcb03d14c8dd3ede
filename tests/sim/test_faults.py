"""Fault injection: torque faults act from their onset, sensor dropout holds the last value."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.sim import ActuatorFault, FaultConfig, MassSpringDamper, Plant, SensorDropout

T = 1e-3


def _plant(robot, faults):
    p = Plant(robot, environment=MassSpringDamper.paper(), friction=False, faults=faults)
    p.reset()
    return p


@pytest.mark.parametrize(
    ("kind", "value", "expected"),
    [("free", 0.0, 0.0), ("stuck", 0.7, 0.7), ("limit", 0.3, 0.3)],
)
def test_actuator_fault_acts_from_onset(robot4, kind, value, expected):
    plant = _plant(robot4, FaultConfig((ActuatorFault(1, kind, time=0.002, value=value),)))
    tau = np.array([0.5, 0.5, -0.5, 0.5])
    plant.step(tau, T)
    plant.step(tau, T)
    np.testing.assert_array_equal(plant.tau_applied, tau)  # before the onset
    plant.step(tau, T)  # starts at t = 0.002
    applied = plant.tau_applied
    assert applied[1] == pytest.approx(expected, abs=1e-15)
    np.testing.assert_array_equal(applied[[0, 2, 3]], tau[[0, 2, 3]])


def test_free_fault_changes_the_motion_like_zero_torque(robot4):
    tau = np.array([0.5, 0.5, -0.5, 0.5])
    a = _plant(robot4, FaultConfig((ActuatorFault(1, "free", time=0.0),)))
    b = _plant(robot4, None)
    for _ in range(20):
        a.step(tau, T)
        b.step(tau * np.array([1, 0, 1, 1]), T)
    np.testing.assert_array_equal(a.q, b.q)


def test_sensor_dropout_holds_last_value_and_replays(robot4):
    plant = _plant(robot4, FaultConfig(dropout=SensorDropout(time=0.003, duration=0.004)))
    tau = np.array([0.5, 0.5, -0.5, 0.5])
    seen = []
    for _ in range(10):
        seen.append(plant.measure())
        plant.step(tau, T)
    held = seen[2]  # last measurement before t = 0.003
    for m in seen[3:7]:
        np.testing.assert_array_equal(m.x, held.x)
        np.testing.assert_array_equal(m.force, held.force)
    assert not np.array_equal(seen[7].x, held.x)  # dropout over
    # bit-for-bit replay including the held measurement
    p2 = _plant(robot4, FaultConfig(dropout=SensorDropout(time=0.003, duration=0.004)))
    for _ in range(4):
        p2.measure()
        p2.step(tau, T)
    s = p2.get_state()
    xs1 = [(p2.measure().x.copy(), p2.step(tau, T))[0] for _ in range(5)]
    p2.set_state(s)
    xs2 = [(p2.measure().x.copy(), p2.step(tau, T))[0] for _ in range(5)]
    np.testing.assert_array_equal(np.array(xs1), np.array(xs2))


def test_bad_faults_are_config_errors(robot4):
    with pytest.raises(ConfigError):
        ActuatorFault(0, "melted")
    with pytest.raises(ConfigError):
        ActuatorFault(0, "limit", value=0.0)
    with pytest.raises(ConfigError):
        Plant(robot4, faults=FaultConfig((ActuatorFault(7, "free"),)))


def test_constraint_forces_match_pinocchio_multipliers(robot4):
    """Loop forces from the plant's KKT equal the norms of Pinocchio's CONTACT_3D multipliers (frame-independent)."""
    import pinocchio as pin

    plant = Plant(robot4, friction=False)
    x = robot4.home_pose + np.array([0.02, -0.01, 0.05])
    plant.reset(x, np.array([0.1, -0.05, 0.2]))
    tau = np.array([0.4, -0.3, 0.2, 0.1])
    f = plant.constraint_forces(tau)
    labels, units = plant.constraint_force_labels()
    assert f.shape == (6,) and units == ("N",) * 6
    # planar: the two kept rows of each revolute cut are its in-plane position rows
    assert labels == tuple(f"{lp.name}[{i}]" for lp in robot4.description.loops for i in (0, 1))
    f = f.reshape(3, 2)
    model, data = robot4.model, robot4.model.createData()
    cms = robot4.constraint_models
    cds = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, cms, cds)
    pin.constraintDynamics(
        model,
        data,
        plant.q,
        plant.v,
        robot4.B.T @ tau,
        cms,
        cds,
        pin.ProximalSettings(1e-14, 1e-10, 50),
    )
    lam = np.asarray(data.lambda_c).reshape(3, 3)
    np.testing.assert_allclose(
        np.linalg.norm(f, axis=1), np.linalg.norm(lam, axis=1), rtol=1e-7, atol=1e-9
    )
    assert np.max(np.abs(lam[:, 2])) < 1e-9  # planar: no out-of-plane loop force
    # the tree feels Jc^T f: with it the unconstrained dynamics reproduce the plant's acceleration
    M = robot4.mass_matrix(plant.q)
    h = robot4.bias_forces(plant.q, plant.v)
    Jc = robot4.constraint_jacobian(plant.q)
    qdd = np.linalg.solve(M, robot4.B.T @ tau - h + Jc.T @ f.ravel())
    np.testing.assert_allclose(qdd, plant.tree_acceleration(tau), rtol=1e-9, atol=1e-9)


def test_locked_joint_holds_its_angle_and_the_loops_stay_closed(robot4):
    plant = _plant(robot4, FaultConfig((ActuatorFault(2, "locked", time=0.005),)))
    plant.reset(robot4.home_pose, np.array([0.05, -0.03, 0.2]))
    tau = np.array([0.3, -0.2, 0.4, 0.1])
    for _ in range(5):
        plant.step(tau, T)
    i = int(robot4.actuated_index[2])
    assert abs(plant.v[i]) > 1e-3  # moving before the lock
    for _ in range(300):
        plant.step(tau, T)
        assert abs(plant.v[i]) < 1e-10
    q_lock = plant.q[i]
    assert plant.constraint_residual() < 1e-9
    s = plant.get_state()
    for _ in range(50):
        plant.step(tau, T)
    assert abs(plant.q[i] - q_lock) < 1e-12
    assert plant.tau_applied[2] == 0.0
    # the other joints keep moving (3 DOF - 1 lock = 2 DOF left)
    plant.set_state(s)
    q_before = plant.q.copy()
    plant.step(tau, 0.05)
    assert np.max(np.abs(plant.q - q_before)) > 1e-4
