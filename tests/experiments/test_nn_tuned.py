"""The shipped ``nn_tuned`` scenario (beyond the paper) meets its targets over [2, 10] s.

Targets (issue 13, fixed before tuning): RMS position error against x_c at most 0.5 mm with
environment (44) and impedance (45); the frozen twin (eta1 = eta2 = 0) at least 1.5x worse;
in free space (``environment.kind = "none"``) RMS error against x_d at most 0.5 mm and no
divergence. Measured (compiled engine): 0.359 mm, frozen 0.638 mm (1.78x), free 0.302 mm.
"""

from __future__ import annotations

import pytest

from ccrobot.experiments import default_engine, run
from ccrobot.experiments.config import load_scenario
from ccrobot.report.claims.thresholds import TUNED_FROZEN_RATIO, TUNED_RMS_MM


@pytest.mark.slow
def test_nn_tuned_meets_its_targets():
    engine = default_engine()
    m = run(load_scenario("nn_tuned"), engine).metrics
    frozen = run(
        load_scenario("nn_tuned", {"controller.eta1": 0.0, "controller.eta2": 0.0}), engine
    ).metrics
    free = run(load_scenario("nn_tuned", {"environment.kind": "none"}), engine).metrics
    assert m["eval_window_s"] == [2.0, 10.0]
    assert not m["diverged"] and not frozen["diverged"]
    assert 1e3 * m["rms_position_error_m"] <= TUNED_RMS_MM, m["rms_position_error_m"]
    ratio = frozen["rms_position_error_m"] / m["rms_position_error_m"]
    assert ratio >= TUNED_FROZEN_RATIO, ratio
    assert 1e3 * free["rms_position_error_desired_m"] <= TUNED_RMS_MM
    assert not free["diverged"]


def test_nn_tuned_yaw_loop_is_stable_with_and_without_the_environment():
    """The per-axis yaw gains keep the zero-weight sampled loop stable at 1 kHz in both settings
    (the paper's gains: spectral radius 2.76 without the environment)."""
    from ccrobot.experiments.stability import zero_weight_spectral_radius

    for ov in ({}, {"environment.kind": "none"}):
        assert zero_weight_spectral_radius(load_scenario("nn_tuned", ov)) < 1.0, ov
