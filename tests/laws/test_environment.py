"""Tests of ccrobot/laws/environment.py: spring-damper and wall wrench, yaw wrap, potential, pose.

Known answers from the formulas of the module docstring and of
:mod:`ccrobot.sim.environment` (re-typed here), and numpy vs SX agreement of
every function.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.environment import (
    EnvironmentParams,
    deflection,
    environment_force,
    environment_pose,
    environment_potential,
)
from ccrobot.sim.environment import MassSpringDamper, Wall
from ccrobot.sim.params import environment_params

from .envref import reference_environment
from .sx import assert_agree, sx_evaluate


def law(xp, p, x, xdot):
    F, P = environment_force(xp, p, x, xdot)
    return [F, P, environment_potential(xp, p, x), environment_pose(xp, p, x), deflection(xp, p, x)]


def spd(rng, n, scale):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T + 0.1 * np.eye(n))


def spring_params(rng, n=3, angles=(2,)):
    return EnvironmentParams(
        Me=spd(rng, n, 0.5),
        Be=spd(rng, n, 1.0),
        Ke=spd(rng, n, 10.0),
        rest=rng.normal(scale=0.3, size=n),
        wall_normal=np.zeros(n),
        wall_stiffness=0.0,
        wall_damping=0.0,
        wall_offset=0.0,
        wall=0.0,
        pose_default=rng.normal(size=n),
        angle_indices=tuple(angles),
    )


def wall_params(normal, offset, k, b, n=3):
    z = np.zeros((n, n))
    nt = np.zeros(n)
    nt[:2] = np.asarray(normal) / np.linalg.norm(normal)
    return EnvironmentParams(z, z, z, np.zeros(n), nt, k, b, offset, 1.0, np.zeros(n), (2,))


def py_wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize("angles", [(2,), (), (1, 2)])
def test_spring_damper_against_formula_and_sx(angles):
    """Planar (yaw), the Delta (no angle) and a task with two angles (e.g. an ankle's roll, pitch)."""
    rng = np.random.default_rng(3 + len(angles))
    p = spring_params(rng, angles=angles)
    for k in range(6):
        x = rng.normal(size=3)
        x[1:] += 4.0 * k  # angles far from the rest pose: the wrap matters
        xdot = rng.normal(size=3)
        d = x - p.rest
        for i in angles:
            d[i] = py_wrap(d[i])
        out = law(NUMPY, p, x, xdot)
        np.testing.assert_allclose(out[0], p.Be @ xdot + p.Ke @ d, rtol=0, atol=1e-13)
        assert out[1] == pytest.approx(float(xdot @ p.Be @ xdot), rel=1e-13)
        assert out[2] == pytest.approx(0.5 * float(d @ p.Ke @ d), rel=1e-13)
        np.testing.assert_array_equal(out[3], p.pose_default)  # no wall: the default pose
        np.testing.assert_allclose(out[4], d, rtol=0, atol=1e-15)
        assert_agree(out, sx_evaluate(law, p, [x, xdot]))


@pytest.mark.parametrize(
    ("dyaw", "wrapped"),
    [
        (1.5 * math.pi, -0.5 * math.pi),
        (-1.5 * math.pi, 0.5 * math.pi),
        (math.pi, -math.pi),  # [-π, π): +π maps to -π (Python's % semantics)
        (-math.pi, -math.pi),
        (0.25, 0.25),
        (7 * math.pi + 0.1, -math.pi + 0.1),
    ],
)
def test_yaw_wrap(dyaw, wrapped):
    rng = np.random.default_rng(0)
    p = spring_params(rng)
    x = p.rest + np.array([0.01, -0.02, dyaw])
    for out in (law(NUMPY, p, x, np.zeros(3)), sx_evaluate(law, p, [x, np.zeros(3)])):
        assert out[4][2] == pytest.approx(wrapped, abs=1e-12)
        assert out[4][2] == pytest.approx(py_wrap(dyaw), abs=1e-12)
        np.testing.assert_allclose(out[4][:2], [0.01, -0.02], atol=1e-15)


def test_wall_outside_inside_and_clamped():
    k, b, offset = 1000.0, 20.0, 0.4
    n2 = np.array([0.6, -0.8])
    p = wall_params(n2, offset, k, b)
    n = p.wall_normal
    rng = np.random.default_rng(1)
    cases = {
        "outside": (n * (offset + 0.01), rng.normal(size=3)),
        "inside, pressing": (n * (offset - 0.01), -0.1 * n),
        "inside, leaving slowly": (n * (offset - 0.01), 0.2 * n),
        "inside, leaving fast (clamped)": (n * (offset - 0.01), 1.0 * n),
    }
    for what, (x, xdot) in cases.items():
        x = x + np.array([0.0, 0.0, 0.3])  # yaw plays no part
        F, P, V, pose, _ = out = law(NUMPY, p, x, xdot)
        d = offset - float(n @ x)
        dd = -float(n @ xdot)
        if d > 0:
            f = max(0.0, k * d + b * dd)
            power, energy = (f - k * d) * dd, 0.5 * k * d * d
        else:
            f, power, energy = 0.0, 0.0, 0.0
        np.testing.assert_allclose(F, -f * n, rtol=0, atol=1e-12, err_msg=what)
        assert P == pytest.approx(power, abs=1e-12), what
        assert P >= -1e-12, what  # the wall never generates energy
        assert V == pytest.approx(energy, abs=1e-15), what
        np.testing.assert_allclose(pose, x + d * n, atol=1e-15, err_msg=what)
        assert float(n @ pose) == pytest.approx(offset, abs=1e-15)  # on the surface
        if what.endswith("(clamped)"):
            assert f == 0.0 and k * d + b * dd < 0  # the case exercises the clamp
        elif what.startswith("inside"):
            assert f > 0
        assert_agree(out, sx_evaluate(law, p, [x, xdot]))


def test_bound_sim_environments_agree(robot4):
    """The law with each bound sim environment's parameters gives the sim module's formulas."""
    rng = np.random.default_rng(2)
    home = robot4.home_pose
    envs = [
        MassSpringDamper.paper().bind(robot4),
        MassSpringDamper.paper(rest_pose=tuple(home + [0.01, 0.0, 0.1])).bind(robot4),
        MassSpringDamper.paper(attached=False).bind(robot4),
        Wall(normal=(0.0, -1.0), offset=-home[1], stiffness=2000.0, damping=15.0).bind(robot4),
    ]
    for env in envs:
        p = environment_params(robot4, env)
        for _ in range(6):
            x = home + np.array([0.02, 0.02, 0.3]) * rng.normal(size=3)
            xdot = rng.normal(scale=0.1, size=3)
            F, P = p.force(NUMPY, x, xdot)
            F_ref, P_ref, V_ref, pose_ref = reference_environment(env, x.copy(), xdot)
            np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-12)
            assert P == pytest.approx(P_ref, abs=1e-12)
            assert p.potential(NUMPY, x) == pytest.approx(V_ref, abs=1e-14)
            np.testing.assert_allclose(p.pose(NUMPY, x), pose_ref, atol=1e-15)
        if env.mass is not None:
            np.testing.assert_array_equal(p.Me, env.mass)
        else:
            np.testing.assert_array_equal(p.Me, np.zeros((3, 3)))


def test_floor_under_a_spatial_task():
    """A floor n = (0, 0, 1) in an x y z task: F = (0, 0, −f), contact pose on the floor, the SX law agrees."""
    k, b, offset = 1500.0, 30.0, -0.49
    z3 = np.zeros((3, 3))
    p = EnvironmentParams(
        z3, z3, z3, np.zeros(3), np.array([0.0, 0.0, 1.0]), k, b, offset, 1.0, np.zeros(3), ()
    )
    x, xdot = np.array([0.02, -0.01, offset - 0.004]), np.array([0.3, 0.1, -0.05])
    F, P, V, pose, _ = out = law(NUMPY, p, x, xdot)
    f = k * 0.004 + b * 0.05
    np.testing.assert_allclose(F, [0.0, 0.0, -f], rtol=1e-13, atol=1e-15)
    assert V == pytest.approx(0.5 * k * 0.004**2, rel=1e-12)
    assert P == pytest.approx(b * 0.05**2, rel=1e-12)  # the damper's share only
    np.testing.assert_allclose(pose, [x[0], x[1], offset], atol=1e-15)
    assert_agree(out, sx_evaluate(law, p, [x, xdot]))
