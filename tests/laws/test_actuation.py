"""Tests of ccrobot/laws/actuation.py: every fault code before and after its onset, saturation, reduced limit.

Expected torques are written out per case (the fault semantics of
:mod:`ccrobot.sim.faults`); every case is also evaluated traced with SX.
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.actuation import FAULT_CODES, ActuationParams, applied_torque, clip_to_limit
from ccrobot.sim.faults import ActuatorFault, FaultConfig
from ccrobot.sim.params import actuation_params

from .sx import assert_agree, sx_evaluate

LIMIT = np.array([2.0, 3.0, 4.0, 5.0])
ONSET = 1.0


def law(xp, p, t, tau):
    tau_a, sat = applied_torque(xp, p, t, tau)
    return [tau_a, xp.where(sat, 1.0, 0.0), clip_to_limit(xp, p, tau)]


def one_fault(kind, value=0.0, limit=LIMIT, actuator=1):
    kinds = np.zeros(4)
    times = np.full(4, np.inf)
    values = np.zeros(4)
    kinds[actuator], times[actuator], values[actuator] = FAULT_CODES[kind], ONSET, value
    return ActuationParams(np.asarray(limit, dtype=float), kinds, times, values)


def check(p, t, tau, expected, saturated):
    out = law(NUMPY, p, t, tau)
    np.testing.assert_array_equal(out[0], expected)
    assert out[1] == float(saturated)
    np.testing.assert_array_equal(out[2], np.clip(tau, -p.limit, p.limit))
    assert_agree(out, sx_evaluate(law, p, [t, tau]))


# (kind, value, command, expected after onset, saturated after onset)
TAU = np.array([1.0, -2.5, 3.0, 0.5])
CASES = [
    ("none", 0.0, TAU, TAU, False),
    ("free", 0.0, TAU, [1.0, 0.0, 3.0, 0.5], False),
    ("locked", 0.0, TAU, [1.0, 0.0, 3.0, 0.5], False),
    ("stuck", 1.25, TAU, [1.0, 1.25, 3.0, 0.5], False),
    ("stuck", -7.0, TAU, [1.0, -3.0, 3.0, 0.5], True),  # a stuck value beyond the effort limit
    ("limit", 1.5, TAU, [1.0, -1.5, 3.0, 0.5], False),  # the reduced limit does not count
    ("limit", 4.0, TAU, TAU, False),  # a reduced limit above the command changes nothing
]


@pytest.mark.parametrize(("kind", "value", "tau", "after", "sat_after"), CASES)
def test_fault_before_and_after_onset(kind, value, tau, after, sat_after):
    p = one_fault(kind, value)
    for t in (0.0, ONSET - 1e-9):  # before the onset: the command, unchanged
        check(p, t, tau, tau, False)
    for t in (ONSET - 1e-13, ONSET, ONSET + 2.0):  # the onset counts within 1e-12 s
        check(p, t, tau, np.asarray(after, dtype=float), sat_after)


def test_saturation_flag_and_reduced_limit_after_saturation():
    p = one_fault("limit", 2.5)
    tau = np.array([-9.0, 8.0, 0.0, 5.0])
    # before: only the effort limits clip (actuators 0 and 1), 5.0 is exactly at its limit
    check(p, 0.0, tau, np.array([-2.0, 3.0, 0.0, 5.0]), True)
    # after: the effort limit (3) first, then the reduced limit (2.5); still saturated
    check(p, ONSET, tau, np.array([-2.0, 2.5, 0.0, 5.0]), True)
    # without saturation (inf limits) nothing is clipped except by the reduced limit
    p_inf = one_fault("limit", 2.5, limit=np.full(4, np.inf))
    check(p_inf, ONSET, tau, np.array([-9.0, 2.5, 0.0, 5.0]), False)
    check(p_inf, 0.0, tau, tau, False)
    # the flag is per step, on any actuator, both signs
    check(one_fault("none"), 0.0, np.array([0.0, 0.0, 0.0, -5.0 - 1e-12]), [0, 0, 0, -5.0], True)


def test_every_actuator_faulty_at_different_onsets():
    p = ActuationParams(
        LIMIT.copy(),
        np.array([FAULT_CODES[k] for k in ("free", "stuck", "limit", "locked")]),
        np.array([0.5, 1.0, 1.5, 2.0]),
        np.array([0.0, 0.7, 0.2, 0.0]),
    )
    tau = np.array([1.5, -1.0, 3.5, -4.0])
    check(p, 0.0, tau, tau, False)
    check(p, 1.2, tau, np.array([0.0, 0.7, 3.5, -4.0]), False)
    check(p, 3.0, tau, np.array([0.0, 0.7, 0.2, 0.0]), False)


def test_params_from_fault_config_match_sim_faults(robot4):
    """actuation_params builds what FaultConfig.apply_torque describes (sim's own numpy semantics)."""
    faults = FaultConfig(
        actuators=(
            ActuatorFault(0, "stuck", 0.5, 0.3),
            ActuatorFault(2, "limit", 1.0, 0.05),
            ActuatorFault(3, "free", 2.0),
        )
    )
    p = actuation_params(robot4, faults, saturate=False)
    rng = np.random.default_rng(0)
    for t in (0.0, 0.5, 1.0, 1.9999999999999, 3.0):
        tau = rng.normal(size=4)
        ref, lim = faults.apply_torque(t, tau)
        if lim is not None:
            ref = np.clip(ref, -lim, lim)
        out, sat = applied_torque(NUMPY, p, t, tau)
        np.testing.assert_array_equal(out, ref)
        assert not sat
