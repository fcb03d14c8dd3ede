"""The spatial pairs (delta_nn / delta_pd_contact, ankle_nn / ankle_pd_contact): set-up,
stability, the ankle pair's equal feedback and (slow) measured numbers.

Engine agreement of every shipped scenario is tests/engine/test_engine.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.experiments import run
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import setup_run
from ccrobot.experiments.stability import zero_weight_loop

TILT = math.radians(10.0)


@pytest.mark.parametrize("name", ["delta_nn", "delta_pd_contact"])
def test_starts_at_rest_on_the_tilted_floor_at_the_force_set_point(name):
    """x(0) = the trajectory centre, 2.6 mm into a floor tilted 10°: F = −f n with F_z = F_d."""
    setup = setup_run(load_scenario(name, {"duration": 0.01}))
    plant = setup.plant
    np.testing.assert_allclose(plant.task_state().xdot, 0.0, atol=1e-12)  # the ramp starts at rest
    F = plant.contact_force()
    assert F[2] == pytest.approx(-5.0, abs=0.01)  # [N]; the centre's depth is rounded to 10 µm
    assert F[0] == pytest.approx(F[2] * math.tan(TILT), rel=1e-9) and F[1] == 0.0
    assert setup.force_axes == [2] and setup.Fd.tolist() == [0.0, 0.0, -5.0]
    m = plant.measure()
    n = np.array([math.sin(TILT), 0.0, math.cos(TILT)])
    assert float(n @ m.x_env) == pytest.approx(-0.484 * math.cos(TILT), abs=1e-12)  # on the floor


def test_zero_weight_loops_are_stable_in_contact():
    for name in ("delta_nn", "delta_pd_contact"):
        loop = zero_weight_loop(load_scenario(name), contact=True)
        assert loop.spectral_radius < 1.0, name


@pytest.mark.slow
def test_nn_tracks_and_holds_the_force_where_the_flpd_does_not():
    """5 s, window [2, 5] s, compiled engine (it agrees with numpy to 3e-16 m over these 5 s).

    Measured: NN 0.376 mm on x y, 0.383 N RMS force error, mean −5.02 N; FL-PD 2.90 mm,
    3.60 N, mean −1.40 N (its zero-weight stiffness M̄ K_p ≈ 155 N/m on z against the
    NN's 2000 N/m). Thresholds ~30 % above the NN's numbers, the FL-PD's below its own.
    """
    m = {
        n: run(load_scenario(n), engine="compiled").metrics
        for n in ("delta_nn", "delta_pd_contact")
    }

    def exy(mm):
        return math.hypot(mm["rms_error_x_m"], mm["rms_error_y_m"])

    nn, pd = m["delta_nn"], m["delta_pd_contact"]
    assert not nn["diverged"] and not pd["diverged"]
    assert exy(nn) < 0.5e-3 and nn["rms_force_error_N"] < 0.5
    assert abs(nn["mean_force_N"] + 5.0) < 0.1
    assert exy(pd) > 2e-3 and pd["rms_force_error_N"] > 3.0
    assert exy(nn) / exy(pd) < 0.2
    assert nn["saturation_events"] == pd["saturation_events"] == 0


ANKLE_PAIR = ("ankle_nn", "ankle_pd_contact")


@pytest.mark.parametrize("name", ANKLE_PAIR)
def test_ankle_starts_at_rest_on_the_toe_pad_at_the_moment_set_point(name):
    """x(0) = the level foot, the pad 0.02 rad compressed: F = K_e δ = (0, 100 × 0.02) N m."""
    setup = setup_run(load_scenario(name, {"duration": 0.01}))
    plant = setup.plant
    np.testing.assert_allclose(plant.task_state().x, 0.0, atol=1e-12)
    np.testing.assert_allclose(plant.task_state().xdot, 0.0, atol=1e-12)
    np.testing.assert_allclose(plant.contact_force(), [0.0, 2.0], rtol=1e-12, atol=1e-12)
    assert setup.force_axes == [1] and setup.Fd.tolist() == [0.0, 2.0]


def test_ankle_nn_feedback_at_zero_weights_is_the_flpd_feedback_at_home():
    """Equal terms: with zero weights the NN applies F = (K_v + ρ Z_M)(ė + Λ e); the FL-PD
    (perfect model) applies M̄(K_v,pd ė + K_p e) plus the model. At home M̄ is diagonal
    (off-diagonal ≤ 1e-12 of the diagonal), so equal stiffness and damping per axis need
    Λ = K_p / K_v,pd and K_v + ρ Z_M = diag(M̄) K_v,pd; the scenario rounds to 5 digits (rel 5e-5).
    """
    from ccrobot.model.loader import load_scenario_robot

    nn, pd = (load_scenario(n) for n in ANKLE_PAIR)
    robot = load_scenario_robot(nn)
    Mbar = robot.task_dynamics(robot.q_home, np.zeros(2))[0]
    assert abs(Mbar[0, 1]) <= 1e-12 * np.min(np.diag(Mbar))
    kp, kv_pd = float(pd["controller.kp"]), float(pd["controller.kv"])
    assert float(nn["controller.lambda"]) == kp / kv_pd
    gain = np.asarray(nn["controller.kv"]) + np.asarray(nn["controller.rho"]) * nn["controller.zm"]
    np.testing.assert_allclose(gain, np.diag(Mbar) * kv_pd, rtol=5e-5)
    for cfg in (nn, pd):
        assert zero_weight_loop(cfg, contact=True).spectral_radius < 1.0


@pytest.mark.slow
def test_ankle_nn_learns_what_the_flpd_and_the_frozen_twin_miss():
    """5 s, window [1, 5] s, compiled engine.

    Measured (2026-12-18): roll RMS error NN 0.864 mrad, FL-PD 5.01 mrad, frozen twin (η = 0,
    the same feedback without learning) 5.03 mrad; pitch moment error NN 0.0013 N m, FL-PD
    0.25 N m (mean 1.75 against F_d = 2 N m), frozen 0.22 N m. The FL-PD's nominal model
    does not know the motors' Coulomb friction (0.05 N m); its loop at home is the frozen
    twin's, so the two agree within 1 %. (With controller.force_feedforward = true the
    FL-PD holds the moment, 1.2e-4 N m, and roll stays 5.0 mrad.) Thresholds ~30 % from
    the measured numbers.
    """
    runs = {n: run(load_scenario(n), engine="compiled").metrics for n in ANKLE_PAIR}
    runs["frozen"] = run(
        load_scenario("ankle_nn", {"controller.eta1": 0.0, "controller.eta2": 0.0}),
        engine="compiled",
    ).metrics
    nn, pd, fr = runs["ankle_nn"], runs["ankle_pd_contact"], runs["frozen"]
    for m in runs.values():
        assert not m["diverged"] and m["saturation_events"] == 0
    assert nn["rms_error_roll_rad"] < 1.2e-3 and pd["rms_error_roll_rad"] > 4e-3
    assert fr["rms_error_roll_rad"] == pytest.approx(pd["rms_error_roll_rad"], rel=0.05)
    assert nn["rms_force_error_N"] < 2e-3 and abs(nn["mean_force_N"] - 2.0) < 1e-3
    assert pd["rms_force_error_N"] > 0.15 and fr["rms_force_error_N"] > 0.15
