"""Fixtures of the law tests: the robot-terms pair of every shipped robot, built once per session."""

from __future__ import annotations

import pytest

from ccrobot.model.robot import RobotModel
from ccrobot.model.terms import PinocchioTerms
from ccrobot.symbolic.dynamics import SymbolicRobot
from ccrobot.symbolic.terms import SymbolicTerms

ROBOTS = ("planar_4rrr", "planar_3rrr", "five_bar")


@pytest.fixture(scope="session")
def term_pairs(robots) -> dict[str, tuple[RobotModel, PinocchioTerms, SymbolicTerms]]:
    """``name -> (robot, PinocchioTerms, SymbolicTerms)`` (one SymbolicRobot per robot)."""
    return {
        name: (
            robots[name],
            PinocchioTerms(robots[name]),
            SymbolicTerms(SymbolicRobot(robots[name])),
        )
        for name in ROBOTS
    }
