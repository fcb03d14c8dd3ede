"""The shipped spatial Deltas (``urdf/delta.urdf``, 3-RUU, and ``urdf/delta_redundant.urdf``,
4-RUU at 90°; task ``x y z``).

Known answer: the Delta's closed-form inverse kinematics. Per leg ``k`` of ``n``
(motor at ``P = R_b e_r``, ``e_r`` at angle ``2πk/n``, axis ``t = z × e_r``), the
elbow is ``E = P + L_a (cos θ e_r − sin θ z)`` with ``θ = 30° + q_k`` and the
forearm joins it to ``A = p + R_p e_r`` with ``|A − E| = L_f``:

.. math:: a \\cos θ + b \\sin θ = K,\\quad a = D·e_r,\\ b = −D·z,\\
          K = (|D|² + L_a² − L_f²)/(2 L_a),\\ D = A − P.

The passive joints follow from the forearm direction ``u = (A − E)/L_f``: the
elbow's first joint (about ``t``) and the motor turn the forearm's home
direction ``f₀`` about ``t`` by ``α``, the second (about ``w = f₀ × t``) tilts it
out of that plane by ``β``, so ``u = cos β R_t(α) f₀ + sin β t``:
``β = asin(u·t)``, ``α`` the signed angle about ``t`` from ``f₀`` to
``u − (u·t) t``; elbow ``t`` = ``α − q_k``, elbow ``w`` = ``β``, platform ``w`` =
``−β`` and (leg 1, which carries the platform) platform ``t`` = ``−α``: the
platform does not rotate.

Also: the platform does not rotate (≤ 1e-12 rad), the actuation Jacobian
against finite differences of the closed form, Pinocchio vs CasADi task-space
dynamics, the plant's energy under gravity and the loop residual, and an FL-PD
run on the numpy engine.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import ccrobot
from ccrobot.model.check import check_robot
from ccrobot.sim import Plant

RB, RP, LA, LF, ARM0 = 0.20, 0.05, 0.20, 0.50, math.radians(30.0)
#: Legs of each shipped Delta.
LEGS = {"delta": 3, "delta_redundant": 4}


@pytest.fixture(scope="module")
def delta():
    return ccrobot.load_robot("delta")


@pytest.fixture(scope="module")
def delta4():
    return ccrobot.load_robot("delta_redundant")


@pytest.fixture(params=sorted(LEGS))
def any_delta(request, delta, delta4):
    """``(robot, legs)`` of each shipped Delta."""
    return {"delta": delta, "delta_redundant": delta4}[request.param], LEGS[request.param]


def _leg_axes(k: int, legs: int) -> tuple[np.ndarray, np.ndarray]:
    """``(e_r, t)`` of leg ``k`` (0-based)."""
    phi = 2 * math.pi * k / legs
    return np.array([math.cos(phi), math.sin(phi), 0.0]), np.array(
        [-math.sin(phi), math.cos(phi), 0.0]
    )


def _motor_angle(p: np.ndarray, er: np.ndarray) -> float:
    z = np.array([0.0, 0.0, 1.0])
    D = p + RP * er - RB * er
    a, b = D @ er, -(D @ z)
    K = (D @ D + LA**2 - LF**2) / (2 * LA)
    base = math.atan2(b, a)
    return base - math.acos(K / math.hypot(a, b)) - ARM0  # the branch with the elbow outside


def closed_form_ik(p: np.ndarray, legs: int = 3) -> np.ndarray:
    """Motor angles (legs,) [rad] placing the platform centre at ``p`` (elbows out)."""
    return np.array([_motor_angle(p, _leg_axes(k, legs)[0]) for k in range(legs)])


def closed_form_joints(p: np.ndarray, legs: int = 3) -> dict[str, float]:
    """Every tree joint angle [rad] (by joint name) placing the platform centre at ``p``."""
    z = np.array([0.0, 0.0, 1.0])
    c, s = math.cos(ARM0), math.sin(ARM0)
    radial = RB + LA * c - RP
    home = np.array([0.0, 0.0, -(LA * s + math.sqrt(LF**2 - radial**2))])
    out = {}
    for k in range(legs):
        er, t = _leg_axes(k, legs)
        qm = _motor_angle(p, er)
        f0 = (home + RP * er - (RB + LA * c) * er + LA * s * z) / LF  # forearm at home
        th = ARM0 + qm
        E = RB * er + LA * (math.cos(th) * er - math.sin(th) * z)
        u = (p + RP * er - E) / LF
        beta = math.asin(u @ t)
        v = u - (u @ t) * t
        alpha = math.atan2(t @ np.cross(f0, v), f0 @ v)
        n = f"leg{k + 1}"
        out[f"{n}_motor"] = qm
        out[f"{n}_elbow_t"] = alpha - qm
        out[f"{n}_elbow_w"] = beta
        out[f"{n}_platform_w"] = -beta
        if k == 0:
            out["leg1_platform_t"] = -alpha
    return out


def closed_form_q(robot, p: np.ndarray, legs: int) -> np.ndarray:
    """The closed-form configuration in ``robot``'s joint order, shape (n_tree,)."""
    j = closed_form_joints(p, legs)
    assert set(j) == set(robot.joint_names)
    return np.array([j[n] for n in robot.joint_names])


def test_check_passes(delta):
    rep = check_robot("delta")
    assert rep.exit_code == 0, rep.problems
    assert (rep.n_tree_dof, rep.n_loops, rep.n_constraints, rep.mobility) == (13, 2, 10, 3)
    assert rep.residual_at_home_m <= 1e-12
    assert delta.closure.n_full_rows == 10  # two revolute cuts, 5 rows each, all independent
    assert delta.plane_normal is None


def test_home_is_q_zero_and_closed_form_ik(delta):
    np.testing.assert_allclose(closed_form_ik(delta.home_pose), 0.0, atol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(8):
        x = delta.home_pose + rng.uniform(-0.04, 0.04, 3)
        q = delta.inverse_kinematics(x)
        assert delta.constraint_residual(q) <= 1e-12
        np.testing.assert_allclose(delta.actuated_positions(q), closed_form_ik(x), atol=1e-9)
        # translational: the platform frame keeps the base orientation
        pin.framesForwardKinematics(delta.model, delta.data, q)
        R = delta.data.oMf[delta.task_frame_id].rotation
        assert np.linalg.norm(pin.log3(R)) <= 1e-12


def test_redundant_delta_check_passes(delta4):
    """Four legs: 15 closure rows of rank 14 (one couple of the fourth leg repeats the other
    legs' three), mobility 3, redundancy 1."""
    rep = check_robot("delta_redundant")
    assert rep.exit_code == 0, rep.problems
    assert (rep.n_tree_dof, rep.n_loops, rep.n_constraints, rep.mobility) == (17, 3, 14, 3)
    assert (rep.n_actuated, rep.redundancy) == (4, 1)
    assert rep.residual_at_home_m <= 1e-12
    assert delta4.closure.n_full_rows == 15 and delta4.n_constraint_rows == 14
    np.testing.assert_allclose(closed_form_ik(delta4.home_pose, 4), 0.0, atol=1e-12)


def test_closed_form_gives_every_joint(any_delta):
    """20 random poses within ±0.04 m of home: Newton's full q equals the closed form within
    1e-9 rad on every joint, all closure rows (dropped ones included) vanish, the platform keeps
    the base orientation within 1e-12 rad."""
    robot, legs = any_delta
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(20):
        x = robot.home_pose + rng.uniform(-0.04, 0.04, 3)
        q = robot.inverse_kinematics(x)
        worst = max(worst, float(np.max(np.abs(q - closed_form_q(robot, x, legs)))))
        assert np.max(np.abs(robot.loop_closure_rows(q))) <= 1e-12
        pin.framesForwardKinematics(robot.model, robot.data, q)
        R = robot.data.oMf[robot.task_frame_id].rotation
        assert np.linalg.norm(pin.log3(R)) <= 1e-12
    assert worst <= 1e-9, worst


def test_actuation_jacobian_vs_closed_form(any_delta):
    robot, legs = any_delta
    h = 1e-6
    for dx in ([0.02, -0.01, 0.015], [-0.03, 0.025, -0.02]):
        x = robot.home_pose + np.array(dx)
        J = robot.jacobian_actuated_from_task(robot.inverse_kinematics(x))
        J_fd = np.column_stack(
            [
                (closed_form_ik(x + h * e, legs) - closed_form_ik(x - h * e, legs)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        assert np.max(np.abs(J - J_fd)) <= 1e-7
        assert np.max(np.abs(J - J_fd)) <= 1e-6 * np.max(np.abs(J))


def test_pinocchio_and_casadi_task_dynamics_agree(any_delta):
    from ccrobot.symbolic.dynamics import SymbolicRobot

    robot, _ = any_delta
    sym = SymbolicRobot(robot)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = robot.inverse_kinematics(robot.home_pose + rng.uniform(-0.03, 0.03, 3))
        xd = rng.normal(size=3) * 0.2
        Mb, hb = robot.task_dynamics(q, xd)
        sMb, shb, sJ = (np.array(a, dtype=float) for a in sym.reduction_fn(q, xd))
        assert np.max(np.abs(sMb - Mb)) <= 1e-12
        assert np.max(np.abs(shb.ravel() - hb)) <= 1e-12
        assert np.max(np.abs(sJ - robot.jacobian_actuated_from_task(q))) <= 1e-12
    # gravity is in hbar: holding the platform at rest at home needs J^T tau = hbar(q, 0),
    # vertical by symmetry, more than the platform's weight (0.3 kg) and less than the total
    _, hb = robot.task_dynamics(robot.q_home, np.zeros(3))
    assert np.max(np.abs(hb[:2])) <= 1e-12
    assert 0.3 * 9.81 < hb[2] < 9.81 * robot.total_mass


def test_plant_energy_and_residual_under_gravity(any_delta, passive_swing):
    """Unactuated, frictionless: the Delta falls; T + V is conserved, loops stay closed."""
    robot, _ = any_delta
    p = Plant(robot, friction=False)
    p.reset(robot.home_pose, np.zeros(3))
    kin, drift, res = passive_swing(p)
    assert kin > 1e-3  # gravity did work [J]
    assert drift <= 1e-7 * kin
    assert res <= 1e-9


def test_flpd_tracks_a_small_3d_path(delta):
    cfg = ccrobot.load_scenario("delta_pd", {"duration": 0.6, "metrics.eval_start": 0.3})
    from ccrobot.experiments import run

    res = run(cfg, engine="numpy")
    m = res.metrics
    assert not m["diverged"]
    assert m["rms_position_error_m"] < 5e-3
    assert m["max_constraint_residual_m"] <= 1e-9
    assert m["rms_orientation_error_rad"] is None


def test_flpd_tracks_with_four_legs():
    """delta_redundant_pd (the delta_pd ellipse, torques split by minimum norm) over 0.2 s
    (measured 2.7 mm RMS over [1, 3] s)."""
    from ccrobot.experiments import run

    cfg = ccrobot.load_scenario("delta_redundant_pd", {"duration": 0.2, "metrics.eval_start": 0.1})
    m = run(cfg, engine="numpy").metrics
    assert not m["diverged"]
    assert m["rms_position_error_m"] < 5e-3
    assert m["max_constraint_residual_m"] <= 1e-9
    assert m["rms_orientation_error_rad"] is None


@pytest.mark.slow
def test_engines_agree_on_the_delta():
    from ccrobot.experiments import run

    cfg = ccrobot.load_scenario("delta_pd", {"duration": 1.0, "metrics.eval_start": 0.5})
    a, b = run(cfg, engine="numpy"), run(cfg, engine="compiled")
    assert b.provenance["engine"]["name"] == "compiled"
    assert np.max(np.abs(a.log["x"] - b.log["x"])) <= 1e-9
