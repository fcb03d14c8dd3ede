"""The pre-run trajectory check: reachability, singularity and torque, sampled per fastest period."""

from __future__ import annotations

import pytest

from ccrobot.errors import ConfigError
from ccrobot.experiments.build import check_trajectory
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.trajectory import trajectory_from_config

SLOW_WIDE = {"trajectory.amplitude": [0.5, 0.0, 0.0], "trajectory.frequency_hz": 0.1}


def _check(robot4, overrides):
    cfg = load_scenario("pd", overrides)
    return check_trajectory(cfg, robot4, trajectory_from_config(cfg, robot4))


def test_unreachable_pose_is_found_with_its_time(robot4):
    # x = 0.5 sin(2π 0.1 t): slow enough for the motors, out of the workspace before t = 2.5 s
    with pytest.raises(ConfigError, match=r"at t = [0-9.]+ s is not reachable"):
        _check(robot4, SLOW_WIDE)


def test_a_short_run_checks_only_its_own_horizon(robot4):
    """0.02 s of the same trajectory stays within 7 mm of the center: accepted."""
    out = _check(robot4, {**SLOW_WIDE, "duration": 0.02})
    assert out["max_condition"] < 50.0 and out["max_torque_ratio"] < 1.0


def test_excess_torque_is_found(robot4):
    # the paper's amplitude at 8 Hz needs ~64x the 1 Hz accelerations
    with pytest.raises(ConfigError, match=r"above the effort limits"):
        _check(robot4, {"trajectory.frequency_hz": 8.0})


def test_verdicts_are_memoized_per_trajectory_and_horizon(robot4):
    """The same check twice returns the same numbers; a longer horizon of it is checked anew."""
    short = _check(robot4, {**SLOW_WIDE, "duration": 0.02})
    assert _check(robot4, {**SLOW_WIDE, "duration": 0.02}) == short
    with pytest.raises(ConfigError, match="not reachable"):
        _check(robot4, SLOW_WIDE)  # not served from the short run's entry
