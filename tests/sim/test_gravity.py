"""Gravity: the gravity map Γ(q), the plant's ``gravity`` and the energy it stores.

Independent answers: Pinocchio's RNEA with the model's gravity changed (``h(q, 0)
= −Γ(q) g`` for any ``g``), finite differences of the potential
``V = −m gᵀ com(q)`` (``Γ g = −∂V/∂q``), the CasADi gravity map, and energy
conservation of a frictionless passive plant under an in-plane gravity.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ccrobot
from ccrobot.errors import ConfigError
from ccrobot.model.terms import PinocchioTerms
from ccrobot.sim import Plant


def test_gravity_map_against_rnea_and_the_potential(robot4):
    r = robot4
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, r.n_tree)
    Gam = r.gravity_map(q)
    # h(q, 0) = −Γ g for the model's gravity and for another one (RNEA, independent)
    np.testing.assert_allclose(r.bias_forces(q, np.zeros(r.n_tree)), -Gam @ r.gravity, atol=1e-12)
    m = r.model.copy()
    g = np.array([1.5, -2.0, 0.7])
    m.gravity.linear = g
    d = m.createData()
    h = pin.rnea(m, d, q, np.zeros(r.n_tree), np.zeros(r.n_tree))
    np.testing.assert_allclose(h, -Gam @ g, atol=1e-12)
    # Γ g = −∂V/∂q, V = −m gᵀ com(q) (central differences, step 1e-6: error O(h²) ≈ 1e-12)
    eps = 1e-6
    V = lambda qq: -r.total_mass * g @ r.center_of_mass(qq)  # noqa: E731
    dV = np.array([(V(q + eps * e) - V(q - eps * e)) / (2 * eps) for e in np.eye(r.n_tree)])
    np.testing.assert_allclose(Gam @ g, -dV, atol=1e-9)
    # the numeric robot terms carry the same map
    T = PinocchioTerms(r).stage_terms(q, rng.normal(size=r.n_tree))
    np.testing.assert_allclose(T.gravity_map, Gam, atol=1e-13)


def test_symbolic_gravity_map_agrees(robot4):
    from ccrobot.symbolic.dynamics import SymbolicRobot
    from ccrobot.symbolic.terms import SymbolicTerms

    sym = SymbolicRobot(robot4)
    st = SymbolicTerms(sym)
    q = np.random.default_rng(1).uniform(-1, 1, robot4.n_tree)
    import casadi as ca

    f = ca.Function("g", [sym.q, sym.v], [st.stage_terms(sym.q, sym.v).gravity_map])
    np.testing.assert_allclose(
        np.array(f(q, np.zeros(robot4.n_tree))), robot4.gravity_map(q), atol=1e-12
    )


def test_default_gravity_changes_nothing_on_a_horizontal_planar_robot(robot4):
    a, b = Plant(robot4, friction=False), Plant(robot4, friction=False, gravity=(0, 0, -9.81))
    x0 = robot4.home_pose + np.array([0.02, -0.01, 0.1])
    for p in (a, b):
        p.reset(x0, [0.05, -0.03, 0.2])
    tau = np.array([0.2, -0.1, 0.3, 0.05])
    for _ in range(20):
        a.step(tau, 1e-3)
        b.step(tau, 1e-3)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.v, b.v)
    # vertical gravity does no work in the horizontal plane: no potential term
    assert b.energy() == a.energy()


def test_in_plane_gravity_is_conservative(robot4):
    """Frictionless, unactuated 4RRR under g = (0, −2, 0): E = T + V conserved, V = −m gᵀΔcom."""
    p = Plant(robot4, friction=False, gravity=(0.0, -2.0, 0.0))
    p.reset(robot4.home_pose, np.zeros(3))
    e0 = p.energy()
    zero = np.zeros(robot4.n_act)
    kinetic_max, drift = 0.0, 0.0
    for _ in range(300):
        p.step(zero, 1e-3)
        v = p.v
        kinetic_max = max(kinetic_max, 0.5 * float(v @ robot4.mass_matrix(p.q) @ v))
        drift = max(drift, abs(p.energy() - e0))
    assert kinetic_max > 1e-3  # it falls: gravity did work [J]
    assert drift <= 1e-7 * kinetic_max
    assert p.constraint_residual() <= 1e-9


def test_gravity_validation_and_scenario_key(robot4):
    with pytest.raises(ConfigError, match="gravity"):
        Plant(robot4, gravity=(0.0, -9.81))
    with pytest.raises(ConfigError, match="gravity"):
        Plant(robot4, gravity=(0.0, float("nan"), 0.0))
    from ccrobot.experiments.build import plant_from_config

    cfg = ccrobot.load_scenario("passive", {"plant.gravity": [0.0, -1.0, 0.0]})
    plant = plant_from_config(cfg, robot4)
    np.testing.assert_array_equal(plant.gravity, [0.0, -1.0, 0.0])
    np.testing.assert_array_equal(plant.params.gravity, [0.0, -1.0, 0.0])
    assert plant.params.model_gravity == (0.0, 0.0, -9.81)
