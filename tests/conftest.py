"""Shared fixtures: robots are loaded once per test session."""

from __future__ import annotations

import pytest

import ccrobot


@pytest.fixture(scope="session")
def robot4():
    return ccrobot.load_robot("planar_4rrr")


@pytest.fixture(scope="session")
def robot3():
    return ccrobot.load_robot("planar_3rrr")


@pytest.fixture(scope="session")
def five_bar():
    return ccrobot.load_robot("five_bar")


@pytest.fixture(scope="session")
def robots(robot4, robot3, five_bar):
    return {"planar_4rrr": robot4, "planar_3rrr": robot3, "five_bar": five_bar}
