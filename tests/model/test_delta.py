"""The shipped spatial Delta (``urdf/delta.urdf``, 3-RUU, task ``x y z``).

Known answer: the Delta's closed-form inverse kinematics. Per leg ``k``
(motor at ``P = R_b e_r``, axis ``t = z × e_r``), the elbow is
``E = P + L_a (cos θ e_r − sin θ z)`` with ``θ = 30° + q_k`` and the forearm
joins it to ``A = p + R_p e_r`` with ``|A − E| = L_f``:

.. math:: a \\cos θ + b \\sin θ = K,\\quad a = D·e_r,\\ b = −D·z,\\
          K = (|D|² + L_a² − L_f²)/(2 L_a),\\ D = A − P.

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


@pytest.fixture(scope="module")
def delta():
    return ccrobot.load_robot("delta")


def closed_form_ik(p: np.ndarray) -> np.ndarray:
    """Motor angles (3,) [rad] placing the platform centre at ``p`` (elbows out)."""
    z = np.array([0.0, 0.0, 1.0])
    out = []
    for k in range(3):
        phi = 2 * math.pi * k / 3
        er = np.array([math.cos(phi), math.sin(phi), 0.0])
        D = p + RP * er - RB * er
        a, b = D @ er, -(D @ z)
        K = (D @ D + LA**2 - LF**2) / (2 * LA)
        base = math.atan2(b, a)
        th = base - math.acos(K / math.hypot(a, b))  # the branch with the elbow outside
        out.append(th - ARM0)
    return np.array(out)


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


def test_actuation_jacobian_vs_closed_form(delta):
    x = delta.home_pose + np.array([0.02, -0.01, 0.015])
    J = delta.jacobian_actuated_from_task(delta.inverse_kinematics(x))
    h = 1e-6
    J_fd = np.column_stack(
        [(closed_form_ik(x + h * e) - closed_form_ik(x - h * e)) / (2 * h) for e in np.eye(3)]
    )
    assert np.max(np.abs(J - J_fd)) <= 1e-7


def test_pinocchio_and_casadi_task_dynamics_agree(delta):
    from ccrobot.symbolic.dynamics import SymbolicRobot

    sym = SymbolicRobot(delta)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = delta.inverse_kinematics(delta.home_pose + rng.uniform(-0.03, 0.03, 3))
        xd = rng.normal(size=3) * 0.2
        Mb, hb = delta.task_dynamics(q, xd)
        sMb, shb, sJ = (np.array(a, dtype=float) for a in sym.reduction_fn(q, xd))
        assert np.max(np.abs(sMb - Mb)) <= 1e-12
        assert np.max(np.abs(shb.ravel() - hb)) <= 1e-12
        assert np.max(np.abs(sJ - delta.jacobian_actuated_from_task(q))) <= 1e-12
    # gravity is in hbar: holding the platform at rest at home needs J^T tau = hbar(q, 0),
    # vertical by symmetry, more than the platform's weight (0.3 kg) and less than the total
    _, hb = delta.task_dynamics(delta.q_home, np.zeros(3))
    assert np.max(np.abs(hb[:2])) <= 1e-12
    assert 0.3 * 9.81 < hb[2] < 9.81 * delta.total_mass


def test_plant_energy_and_residual_under_gravity(delta):
    """Unactuated, frictionless: the Delta falls; T + V is conserved, loops stay closed."""
    p = Plant(delta, friction=False)
    p.reset(delta.home_pose, np.zeros(3))
    e0 = p.energy()
    zero = np.zeros(3)
    kin, drift, res = 0.0, 0.0, 0.0
    for _ in range(100):
        p.step(zero, 1e-3)
        v = p.v
        kin = max(kin, 0.5 * float(v @ delta.mass_matrix(p.q) @ v))
        drift = max(drift, abs(p.energy() - e0))
        res = max(res, p.constraint_residual())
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


@pytest.mark.slow
def test_engines_agree_on_the_delta():
    from ccrobot.experiments import run

    cfg = ccrobot.load_scenario("delta_pd", {"duration": 1.0, "metrics.eval_start": 0.5})
    a, b = run(cfg, engine="numpy"), run(cfg, engine="compiled")
    assert b.provenance["engine"]["name"] == "compiled"
    assert np.max(np.abs(a.log["x"] - b.log["x"])) <= 1e-9
