"""Shared fixtures: robots are loaded and the quick reproduction is built once per test session."""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import pytest

import ccrobot

# The suite compiles some twenty engine structures on a cold cache; -O0 builds them about three
# times faster than the -O2 default (the flags are part of the cache key, the numbers agree to
# rounding). Set CCROBOT_COMPILE_OPT=-O2 to test the shipped flags.
os.environ.setdefault("CCROBOT_COMPILE_OPT", "-O0")


def _passive_swing(plant, n_steps: int = 100, dt: float = 1e-3) -> tuple[float, float, float]:
    """Step ``plant`` unactuated from its current state: ``(peak kinetic energy [J], peak
    |E(t) − E(0)| [J], peak closure residual [m])`` over ``n_steps`` ticks of ``dt``."""
    import numpy as np

    robot = plant.robot
    e0 = plant.energy()
    zero = np.zeros(robot.n_act)
    kin, drift, res = 0.0, 0.0, 0.0
    for _ in range(n_steps):
        plant.step(zero, dt)
        v = plant.v
        kin = max(kin, 0.5 * float(v @ robot.mass_matrix(plant.q) @ v))
        drift = max(drift, abs(plant.energy() - e0))
        res = max(res, plant.constraint_residual())
    return kin, drift, res


@pytest.fixture(scope="session")
def passive_swing():
    """:func:`_passive_swing`: the energy and closure check of an unactuated plant."""
    return _passive_swing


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
def robot_delta():
    return ccrobot.load_robot("delta")


@pytest.fixture(scope="session")
def robots(robot4, robot3, five_bar):
    return {"planar_4rrr": robot4, "planar_3rrr": robot3, "five_bar": five_bar}


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory) -> tuple[Path, int, str, str]:
    """One ``ccrobot reproduce --quick --workers 2`` run shared by the session.

    Returns ``(out, exit code, stdout, stderr)``; used by tests/report (contents,
    resume) and tests/browser (the report and an animation in Chromium).
    """
    from ccrobot.cli import main

    out = tmp_path_factory.mktemp("reproduce") / "results"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        rc = main(["reproduce", "--out", str(out), "--quick", "--workers", "2", "--quiet"])
    return out, rc, stdout.getvalue(), stderr.getvalue()


def pytest_collection_modifyitems(config, items):
    """Groups for ``pytest -n 2 --dist loadgroup`` (pytest-xdist): one worker per test file, so
    module fixtures are built once, and one worker for every user of the shared quick
    reproduction, so it is built once. Without xdist the marks do nothing."""
    for item in items:
        if "quick_reproduction" in getattr(item, "fixturenames", ()):
            group = "quick_reproduction"
        else:
            group = item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))
