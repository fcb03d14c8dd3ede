"""The shipped parallel ankles (``urdf/ankle.urdf``, ``urdf/ankle_redundant.urdf``; task ``roll pitch``).

Known answer: the ankle's closed-form inverse kinematics, written here from
the geometry (not from the URDF or its generator). The shank frame is the
world, origin at the ankle centre; the foot turns about ``y`` (pitch) then
``x`` (roll), ``R = R_y(pitch) R_x(roll)``. Rod ``k`` is attached to the foot
at ``f_k`` (foot frame), so its lower end is at ``p = R f_k``; its crank
pivots about ``y`` at ``C_k`` and its end is ``E(θ) = C + r s (cos θ, 0, −sin θ)``
(crank length ``r``, ``s = ±1`` the crank's direction along ``x`` at home).
The rod length ``L`` fixes θ:

.. math:: a \\cos θ + b \\sin θ = K,\\quad D = p − C,\\ a = s D_x,\\ b = −s D_z,\\
          K = (|D|² + r² − L²)/(2r),

    θ = \\operatorname{atan2}(b, a) − s \\arccos(K/\\sqrt{a² + b²}),

the working mode being the root whose crank end stays on its home side of the
line from the pivot to ``p`` (``((E − C) × D)·y`` has the sign of ``s``). The
rod's universal joint (``y`` then ``x``) points it along ``d = (p − E)/L =
R_y(α) R_x(β)(−z) = (−sin α cos β, sin β, −cos α cos β)``: ``β = asin d_y``,
``α = atan2(−d_x, −d_z)``; the joints are ``rod_pitch = α − θ``,
``rod_roll = β``. So the closed form gives every tree joint.

Poses: ``roll`` uniform in ±0.25 rad, ``pitch`` in ±0.4 rad (a humanoid
ankle's range; the actuation condition stays below 2 there). Tolerances:
every joint within 1e-9 rad of Newton's solution (measured 1.3e-11: Newton
stops at a residual of 1e-12), the foot's
rpy (Pinocchio's ``matrixToRpy``) equal to ``(roll, pitch, 0)`` within 1e-12
rad, the actuation Jacobian within 1e-6 (relative) of central differences of
the closed form (step 1e-6 rad: truncation ~1e-12, rounding ~1e-10).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ccrobot
from ccrobot.sim import Plant

#: Crank length r and rod length L [m].
CRANK, ROD = 0.06, 0.30
#: Rods: name -> (attachment f_k on the foot [m], crank direction s_k along x at home).
RODS = {
    "left": (np.array([-0.06, 0.05, -0.02]), -1.0),
    "right": (np.array([-0.06, -0.05, -0.02]), -1.0),
}
RODS_REDUNDANT = {**RODS, "front": (np.array([0.06, 0.0, -0.02]), 1.0)}
#: (rods, tree DOF, independent constraints) of each shipped ankle.
ANKLES = {"ankle": (RODS, 8, 6), "ankle_redundant": (RODS_REDUNDANT, 11, 9)}
#: Pose range of the random tests [rad].
ROLL_RANGE, PITCH_RANGE = 0.25, 0.4


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def pivot(f: np.ndarray, s: float) -> np.ndarray:
    """Crank pivot ``C`` [m]: at home the crank is horizontal and the rod vertical."""
    return f - CRANK * np.array([s, 0.0, 0.0]) + np.array([0.0, 0.0, ROD])


def closed_form_joints(x: np.ndarray, rods: dict) -> dict[str, float]:
    """Every tree joint angle [rad] (by joint name) placing the foot at ``x = (roll, pitch)``."""
    roll, pitch = float(x[0]), float(x[1])
    R = _ry(pitch) @ _rx(roll)
    out = {"ankle_pitch": pitch, "ankle_roll": roll}
    for name, (f, s) in rods.items():
        C = pivot(f, s)
        p = R @ f
        D = p - C
        a, b = s * D[0], -s * D[2]
        K = (D @ D + CRANK**2 - ROD**2) / (2 * CRANK)
        th = math.atan2(b, a) - s * math.acos(K / math.hypot(a, b))
        E = C + CRANK * s * np.array([math.cos(th), 0.0, -math.sin(th)])
        assert np.sign(np.cross(E - C, D)[1]) == s  # the working mode (see the docstring)
        d = (p - E) / ROD
        alpha, beta = math.atan2(-d[0], -d[2]), math.asin(d[1])
        out[f"{name}_crank"] = th
        out[f"{name}_rod_pitch"] = alpha - th
        out[f"{name}_rod_roll"] = beta
    return out


def closed_form_q(robot, x: np.ndarray, rods: dict) -> np.ndarray:
    """The closed-form configuration in ``robot``'s joint order, shape (n_tree,)."""
    j = closed_form_joints(x, rods)
    assert set(j) == set(robot.joint_names)
    return np.array([j[n] for n in robot.joint_names])


def closed_form_actuated(robot, x: np.ndarray, rods: dict) -> np.ndarray:
    """The crank angles in actuator order, shape (n_act,) [rad]."""
    j = closed_form_joints(x, rods)
    return np.array([j[n] for n in robot.actuated_joint_names])


def random_poses(seed: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform([-ROLL_RANGE, -PITCH_RANGE], [ROLL_RANGE, PITCH_RANGE], (n, 2))


@pytest.fixture(scope="module", params=sorted(ANKLES))
def ankle(request):
    return request.param, ccrobot.load_robot(request.param)


def test_check_counts(ankle):
    from ccrobot.model.check import check_robot

    name, robot = ankle
    rods, n_tree, n_c = ANKLES[name]
    rep = check_robot(name)
    assert rep.exit_code == 0, rep.problems
    assert (rep.n_tree_dof, rep.n_loops, rep.n_constraints, rep.mobility) == (
        n_tree,
        len(rods),
        n_c,
        2,
    )
    assert rep.redundancy == len(rods) - 2
    assert rep.residual_at_home_m <= 1e-12
    assert robot.closure.n_full_rows == 3 * len(rods)  # spherical cuts, all rows independent
    assert robot.plane_normal is None
    assert robot.task_coordinates == ("roll", "pitch")
    # every tree joint is either the foot's universal joint or one of a rod's three
    assert len(robot.joint_names) == 2 + 3 * len(rods)


def test_home_is_q_zero(ankle):
    name, robot = ankle
    np.testing.assert_array_equal(robot.home_pose, [0.0, 0.0])
    np.testing.assert_allclose(
        closed_form_q(robot, robot.home_pose, ANKLES[name][0]), 0, atol=1e-15
    )


def test_closed_form_ik_gives_every_joint(ankle):
    """24 random poses: Newton's full q equals the closed form within 1e-9 rad on every joint."""
    name, robot = ankle
    rods = ANKLES[name][0]
    worst = 0.0
    for x in random_poses(0, 24):
        q = robot.inverse_kinematics(x)
        assert robot.constraint_residual(q) <= 1e-12
        worst = max(worst, float(np.max(np.abs(q - closed_form_q(robot, x, rods)))))
        # the foot's URDF rpy is exactly (roll, pitch, 0)
        pin.framesForwardKinematics(robot.model, robot.data, q)
        rpy = pin.rpy.matrixToRpy(robot.data.oMf[robot.task_frame_id].rotation)
        np.testing.assert_allclose(rpy, [x[0], x[1], 0.0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.task_pose(q), x, rtol=0, atol=1e-12)
    assert worst <= 1e-9, worst


def test_actuation_jacobian_vs_closed_form(ankle):
    name, robot = ankle
    rods = ANKLES[name][0]
    h = 1e-6
    for x in random_poses(1, 4):
        J = robot.jacobian_actuated_from_task(robot.inverse_kinematics(x))
        J_fd = np.column_stack(
            [
                (
                    closed_form_actuated(robot, x + h * e, rods)
                    - closed_form_actuated(robot, x - h * e, rods)
                )
                / (2 * h)
                for e in np.eye(2)
            ]
        )
        assert np.max(np.abs(J - J_fd)) <= 1e-6 * np.max(np.abs(J))


def test_pinocchio_and_casadi_task_dynamics_agree(ankle):
    from ccrobot.symbolic.dynamics import SymbolicRobot

    _, robot = ankle
    sym = SymbolicRobot(robot)
    rng = np.random.default_rng(2)
    for x in random_poses(2, 3):
        q = robot.inverse_kinematics(x)
        xd = rng.normal(size=2)
        Mb, hb = robot.task_dynamics(q, xd)
        sMb, shb, sJ = (np.array(a, dtype=float) for a in sym.reduction_fn(q, xd))
        assert np.max(np.abs(sMb - Mb)) <= 1e-12
        assert np.max(np.abs(shb.ravel() - hb)) <= 1e-12
        assert np.max(np.abs(sJ - robot.jacobian_actuated_from_task(q))) <= 1e-12
    Mb, hb = robot.task_dynamics(robot.q_home, np.zeros(2))
    assert np.all(np.linalg.eigvalsh(Mb) > 0)
    # gravity at rest at home: the foot's centre of mass is ahead of the ankle (pitch torque,
    # its weight times less than its 0.04 m lever plus the cranks'), no roll torque by symmetry
    assert abs(hb[0]) <= 1e-12
    assert -9.81 * robot.total_mass * 0.04 < hb[1] < 0.0


def test_plant_energy_and_residual_under_gravity(ankle, passive_swing):
    """Unactuated, frictionless: the foot swings; T + V is conserved and the loops stay closed
    (the delta's tolerances: drift ≤ 1e-7 of the kinetic energy reached, residual ≤ 1e-9 m)."""
    _, robot = ankle
    p = Plant(robot, friction=False)
    p.reset(np.array([0.05, -0.1]), np.array([1.0, -0.5]))
    kin, drift, res = passive_swing(p)
    assert kin > 1e-3  # [J]
    assert drift <= 1e-7 * kin
    assert res <= 1e-9


def test_flpd_tracks_roll_and_pitch():
    """ankle_pd over 0.2 s on the numpy engine: the orientation metric covers roll and pitch
    (measured 3.5e-3 rad RMS over [1, 3] s, from the motors' uncompensated friction; 1.1e-4
    without friction), the position metrics are null, the loops stay closed."""
    from ccrobot.experiments import run

    cfg = ccrobot.load_scenario("ankle_pd", {"duration": 0.2, "metrics.eval_start": 0.1})
    m = run(cfg, engine="numpy").metrics
    assert not m["diverged"]
    assert m["rms_position_error_m"] is None and m["max_position_error_m"] is None
    assert 0.0 < m["rms_orientation_error_rad"] < 1e-2
    assert m["max_constraint_residual_m"] <= 1e-9
    assert m["saturation_events"] == 0
