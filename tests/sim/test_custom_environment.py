"""An environment defined outside the package: one law, one registration, both engines.

A hardening spring-damper on the task position, ``F_r = (k₁ + k₃‖δ‖²) δ + b δ̇``
with ``δ = p − p_rest`` (x, y only), stored energy ``½k₁‖δ‖² + ¼k₃‖δ‖⁴``,
written once against the law namespace. Checked: the keys enter the schema,
the plant's energy ledger closes with the law's potential and dissipation
(so ``force`` and ``potential`` agree), the numpy and compiled engines agree
to 1e-9 m, and the zero-weight stability analysis uses its linearization.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import ccrobot
from ccrobot.experiments import compiler_available, run
from ccrobot.experiments.config import SCHEMA, describe, load_scenario
from ccrobot.experiments.stability import zero_weight_loop
from ccrobot.keys import Key
from ccrobot.laws.params import runtime
from ccrobot.sim.registry import EnvironmentType, register_environment, unregister_environment


@dataclass(frozen=True)
class HardeningParams:
    Me: Any = runtime()  # no attached inertia: zeros (n_task, n_task)
    S: Any = runtime()  # selection of x, y (2, n_task)
    rest: Any = runtime()  # rest position (2,) [m]
    k1: Any = runtime()  # [N/m]
    k3: Any = runtime()  # [N/m³]
    b: Any = runtime()  # [N s/m]

    def _delta(self, xp, x):
        return xp.mv(self.S, x) - self.rest

    def force(self, xp, x, xdot):
        d, dd = self._delta(xp, x), xp.mv(self.S, xdot)
        f = (self.k1 + self.k3 * xp.dot(d, d)) * d + self.b * dd
        return xp.mv(xp.tr(self.S), f), self.b * xp.dot(dd, dd)

    def potential(self, xp, x):
        r2 = xp.dot(self._delta(xp, x), self._delta(xp, x))
        return 0.5 * self.k1 * r2 + 0.25 * self.k3 * r2 * r2

    def pose(self, xp, x):
        return x


class BoundHardening:
    mass = None

    def __init__(self, spring, robot):
        n, c = robot.n_task, robot.task_coordinates
        self.S = np.zeros((2, n))
        self.S[0, c.index("x")] = self.S[1, c.index("y")] = 1.0
        self.spring, self.n = spring, n
        self.rest = self.S @ robot.home_pose

    def law_params(self):
        s = self.spring
        return HardeningParams(np.zeros((self.n, self.n)), self.S, self.rest, s.k1, s.k3, s.b)

    def linearization(self):
        return self.spring.k1 * self.S.T @ self.S, self.spring.b * self.S.T @ self.S


@dataclass(frozen=True)
class HardeningSpring:
    k1: float
    k3: float
    b: float

    def bind(self, robot):
        return BoundHardening(self, robot)


KEYS = {
    "environment.hard_k1": Key(50.0, "float", "hardening spring: linear stiffness [N/m]", lo=0.0),
    "environment.hard_k3": Key(2e5, "float", "hardening spring: cubic stiffness [N/m^3]", lo=0.0),
    "environment.hard_b": Key(2.0, "float", "hardening spring: damping [N s/m]", lo=0.0),
}


def build(cfg, robot):
    return HardeningSpring(
        float(cfg["environment.hard_k1"]),
        float(cfg["environment.hard_k3"]),
        float(cfg["environment.hard_b"]),
    )


@pytest.fixture()
def hardening():
    register_environment(EnvironmentType("hardening", build, KEYS, "hardening spring"))
    yield
    unregister_environment("hardening")


def test_keys_are_in_the_schema_and_listed(hardening):
    assert "environment.hard_k3" in SCHEMA and "hardening" in SCHEMA["environment.kind"].choices
    cfg = load_scenario("pd", {"environment.kind": "hardening"})
    assert "environment.hard_k1" in describe(cfg)
    with pytest.raises(ccrobot.errors.ConfigError, match="hardening"):
        load_scenario("pd", {"environment.kind": "hardenning"})


def test_energy_ledger_closes_with_the_law(hardening):
    """E(T) − E(0) = actuator + disturbance − friction − environment work, to 1e-6 of the work done."""
    from ccrobot.experiments.build import plant_from_config

    cfg = load_scenario("pd", {"environment.kind": "hardening", "plant.friction": False})
    robot = ccrobot.load_robot(cfg["robot"])
    plant = plant_from_config(cfg, robot)
    plant.reset(robot.home_pose + np.array([0.02, -0.015, 0.0]))
    E0 = plant.energy()
    tau = np.zeros(robot.n_act)
    for _ in range(300):  # 0.3 s of free oscillation against the spring
        plant.step(tau, 1e-3)
    ledger = plant.work()
    assert ledger.environment > 1e-4  # the damper dissipates
    scale = abs(E0)
    assert abs(plant.energy() - E0 - ledger.net) <= 1e-6 * scale, (plant.energy(), E0, ledger)


@pytest.mark.skipif(not compiler_available()[0], reason="no C compiler on this machine")
def test_custom_environment_runs_on_both_engines_and_agrees(hardening):
    cfg = load_scenario("pd", {"environment.kind": "hardening", "duration": 1.0})
    a = run(cfg, engine="numpy")
    b = run(cfg, engine="compiled")
    assert b.provenance["engine"]["name"] == "compiled"
    for k in ("q", "x", "F"):
        assert np.max(np.abs(a.log[k] - b.log[k])) <= 1e-9, k
    assert np.max(np.abs(a.log["F"][:, :2])) > 0.5  # the spring pushes back (N)


def test_stability_analysis_uses_the_linearization(hardening):
    cfg = load_scenario("nn_position", {"environment.kind": "hardening"})
    loop = zero_weight_loop(cfg)
    assert loop.contact == "hardening"
    K = loop.env_stiffness
    np.testing.assert_allclose(np.diag(K), [50.0, 50.0, 0.0], atol=1e-12)
