"""Torque-limit-aware redundancy resolution vs minimum norm in a saturation-heavy run.

Actuator 2 of the 4RRR can only give 1 N m (a reduced-limit fault from t = 0) while the
NN impedance controller tracks the paper trajectory (Fig. 3 setting).
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.experiments import load_scenario, run


def _run(method: str, aware: bool, log_lambda: bool = False, duration: float = 1.5):
    cfg = load_scenario(
        "nn_position",
        {
            "duration": duration,
            "metrics.eval_start": 0.5,
            "faults.actuators": [2],
            "faults.kind": "limit",
            "faults.value": 1.0,
            "faults.time": 0.0,
            "faults.controller_aware": aware,
            "redundancy.method": method,
            "log.constraint_forces": log_lambda,
        },
    )
    # default engine: compiled where it can (log.constraint_forces runs on numpy)
    return run(cfg, check=False)


@pytest.fixture(scope="module")
def runs():
    return {
        ("min_norm", False): _run("min_norm", False),
        ("min_norm", True): _run("min_norm", True),
        ("bounded_qp", True): _run("bounded_qp", True),
    }


@pytest.fixture(scope="module")
def logged():
    """0.3 s of the QP run with the loop multipliers logged (numpy engine: the compiled one
    does not log them)."""
    return _run("bounded_qp", True, log_lambda=True, duration=0.3)


def test_load_sharing_beats_min_norm_under_a_weak_actuator(runs):
    mn, qp = runs[("min_norm", False)], runs[("bounded_qp", True)]
    e = {k: r.metrics["rms_position_error_m"] for k, r in runs.items()}
    # measured (1.5 s): min-norm 58 mm with ~700 saturated ticks; dropping the weak actuator 6 mm; QP 2.2 mm, none
    assert mn.metrics["saturation_events"] > 100
    assert qp.metrics["saturation_events"] == 0
    assert e[("bounded_qp", True)] < 0.5 * e[("min_norm", True)] < 0.5 * e[("min_norm", False)]
    assert e[("bounded_qp", True)] < 3e-3
    assert not any(r.diverged for r in runs.values())
    # the weak actuator is used within its reduced limit, not dropped
    tau2 = np.abs(qp.log["tau_applied"][:, 1])
    assert tau2.max() <= 1.0 + 1e-9 and tau2.max() > 0.5


def test_constraint_forces_are_logged(logged):
    qp = logged
    lam = qp.log["constraint_force"]
    assert lam.shape == (len(qp.log["t"]), 6) and np.all(np.isfinite(lam))
    assert list(qp.log["constraint_force_units"]) == ["N"] * 6
    assert len(qp.log["constraint_force_labels"]) == 6
    assert np.max(np.abs(lam)) > 0.1  # the loops carry load while the platform accelerates
