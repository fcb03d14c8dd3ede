"""Tests of ccrobot.control.zero: the zero controller commands no torque."""

from __future__ import annotations

import numpy as np

from ccrobot.control.zero import ZeroController
from ccrobot.experiments.build import controller_from_config, robots_for, trajectory_from_config
from ccrobot.experiments.config import load_scenario


def test_zero_controller_commands_no_torque():
    ctrl = ZeroController(4)
    tau = ctrl.step(0.0, None)
    np.testing.assert_array_equal(tau, np.zeros(4))
    tau[0] = 1.0  # a copy: the next step is still zero
    np.testing.assert_array_equal(ctrl.step(1e-3, None), np.zeros(4))
    assert ctrl.signals() == {}


def test_passive_scenario_builds_the_zero_controller():
    cfg = load_scenario("passive", {"duration": 0.01})
    robot = robots_for(cfg)
    ctrl = controller_from_config(cfg, robot, trajectory_from_config(cfg, robot))
    assert isinstance(ctrl, ZeroController)
