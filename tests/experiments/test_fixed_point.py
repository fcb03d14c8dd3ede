"""Section 2 on the real robot: the corrected Ω, Δ and the fixed-point v_n against the plant."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.experiments.fixed_point import (
    omega_reaction,
    predicted_motion,
    run_fixed_point,
    section2_terms,
)
from ccrobot.symbolic.section2 import Section2SingularError


@pytest.fixture(scope="module")
def fp_runs():
    return {
        "fixed_point": run_fixed_point("fixed_point", duration=0.3),
        "zero": run_fixed_point("zero", duration=0.3),
        "fixed_point_fast": run_fixed_point("fixed_point", duration=0.3, rate_hz=4000.0),
    }


def test_fixed_point_vn_gives_exact_force_tracking(fp_runs):
    run = fp_runs["fixed_point"]
    # the plant's own KKT force for the commanded torque equals F_d at every control instant
    np.testing.assert_allclose(run.F, np.tile([0.0, 1.0, 0.0], (len(run.t), 1)), atol=1e-9)
    assert run.summary["max_eq21_residual"] < 1e-9


def test_fixed_point_motion_is_the_environment_response(fp_runs):
    """Between control instants the held torque lets F drift: the error is O(T) (ZOH), so 4x the rate gives ~4x less."""
    e1 = np.max(np.abs(fp_runs["fixed_point"].x - predicted_motion(fp_runs["fixed_point"])))
    e4 = np.max(
        np.abs(fp_runs["fixed_point_fast"].x - predicted_motion(fp_runs["fixed_point_fast"]))
    )
    assert e1 < 5e-4
    assert 3.0 < e1 / e4 < 5.0


def test_zero_vn_force_and_motion_errors_are_predicted(fp_runs):
    run = fp_runs["zero"]
    assert run.summary["max_force_prediction_error_N"] < 1e-9  # corrected (15)
    assert run.summary["max_eq21_residual"] < 1e-9  # corrected (21): ë + Kv ė + Kp e = A Δ
    assert run.summary["max_force_tracking_error_N"] > 0.5  # without v_n the force is not tracked


def test_fixed_point_satisfies_vn_equals_delta():
    rng = np.random.default_rng(11)
    A = rng.normal(size=(3, 3))
    Mbar = A @ A.T + 0.5 * np.eye(3)
    Me, Be, Ke = 0.5 * np.eye(3), np.eye(3), 10 * np.eye(3)
    kw = dict(
        Fd=rng.normal(size=3),
        e=rng.normal(size=3),
        e_dot=rng.normal(size=3),
        xd_ddot=rng.normal(size=3),
        delta=rng.normal(size=3),
        delta_dot=rng.normal(size=3),
    )
    base = section2_terms(Mbar, Me, Be, Ke, 200 * np.eye(3), 10 * np.eye(3), vn=np.zeros(3), **kw)
    at = section2_terms(
        Mbar, Me, Be, Ke, 200 * np.eye(3), 10 * np.eye(3), vn=base.vn_fixed_point, **kw
    )
    np.testing.assert_allclose(at.delta, base.vn_fixed_point, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(at.force_predicted, kw["Fd"], rtol=1e-10, atol=1e-10)
    # Ω is SPD under the reaction convention
    assert np.min(np.linalg.eigvalsh(0.5 * (at.omega + at.omega.T))) > 0


def test_omega_undefined_for_massless_environment():
    with pytest.raises(Section2SingularError, match="Me"):
        omega_reaction(np.eye(3), np.zeros((3, 3)))
