"""``delta_redundant_failure``: the 4-leg Delta keeps tracking after losing a motor.

Compared on equal terms (same robot, reference, evaluation window [1.5, 2] s,
no disturbance): the fault-aware bounded-QP split after motor 1 free-wheels at
1.5 s tracks within 1 % of the run without a failure (measured over [1.5, 3] s:
2.69182 vs 2.69181 mm RMS); a controller unaware of the fault, splitting by
minimum norm over all four motors, is more than 5× worse (measured 59.3 mm).
"""

from __future__ import annotations

import pytest

from ccrobot.experiments import compiler_available, run
from ccrobot.experiments.config import load_scenario

WINDOW = {"duration": 2.0, "metrics.eval_start": 1.5}


@pytest.mark.skipif(not compiler_available()[0], reason="no C compiler")
def test_tracking_after_the_failure_stays_within_10_percent_of_the_healthy_error():
    """Default suite: the failure run alone (the engine the per-scenario agreement test builds)
    against 1.1 × the healthy run's error measured on equal terms (2.69181 mm, slow test below)."""
    failed = run(load_scenario("delta_redundant_failure", WINDOW), engine="compiled")
    assert not failed.diverged and failed.metrics["max_constraint_residual_m"] <= 1e-9
    assert failed.metrics["rms_position_error_m"] <= 1.1 * 2.69181e-3


@pytest.mark.slow
@pytest.mark.skipif(not compiler_available()[0], reason="no C compiler")
def test_redundant_delta_keeps_tracking_after_losing_a_motor():
    failed = run(load_scenario("delta_redundant_failure", WINDOW), engine="compiled")
    healthy = run(
        load_scenario("delta_redundant_failure", {**WINDOW, "faults.actuators": []}),
        engine="compiled",
    )
    unaware = run(
        load_scenario(
            "delta_redundant_failure",
            {**WINDOW, "faults.controller_aware": False, "redundancy.method": "min_norm"},
        ),
        engine="compiled",
    )
    e_f, e_h = failed.metrics["rms_position_error_m"], healthy.metrics["rms_position_error_m"]
    assert not failed.diverged and failed.metrics["max_constraint_residual_m"] <= 1e-9
    assert e_f <= 1.01 * e_h
    assert unaware.metrics["rms_position_error_m"] >= 5.0 * e_h
