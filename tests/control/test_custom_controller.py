"""A controller defined outside the package: one law, one registration, both engines.

Task-space PD with Coriolis/gravity compensation from the nominal model,
``F = K_p e + K_d ė + h̄(q, ẋ)``, written once against the law namespace.
The same run on the numpy and the compiled engine must agree to 1e-9 m
(measured: ~1e-15 m over 2 s); a controller without a traceable law runs on
the numpy engine with a one-line notice when the compiled one is asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import ccrobot
from ccrobot.control.lawcontroller import LawController
from ccrobot.control.registry import ControllerType, register_controller, unregister_controller
from ccrobot.experiments import compiler_available, run
from ccrobot.experiments.config import SCHEMA, describe, load_scenario
from ccrobot.keys import Key, vector
from ccrobot.laws.params import runtime
from ccrobot.laws.tracker import task_dynamics


@dataclass(frozen=True)
class PDGParams:
    kp: Any = runtime()  # [N/m, N m/rad] per task axis
    kd: Any = runtime()  # [N s/m, N m s/rad]


class PDGravity:
    """``F = K_p e + K_d ė + h̄``: numpy or SX alike (the law namespace ``xp``)."""

    signals = {"e": "task"}

    def wrench(self, xp, p, state, ctx):
        e, e_dot = ctx.xc - ctx.x, ctx.xc_dot - ctx.xdot
        _, hbar = task_dynamics(xp, ctx.terms, ctx.q, ctx.A, ctx.S, ctx.xdot)
        return p.kp * e + p.kd * e_dot + hbar, state, {"e": e}


KEYS = {
    "controller.pdg_kp": Key([4000.0, 4000.0, 20.0], "vector", "PD+g stiffness", lo=0.0),
    "controller.pdg_kd": Key([160.0, 160.0, 0.6], "vector", "PD+g damping", lo=0.0),
}


def build(ctx):
    n = ctx.robot.n_task
    params = PDGParams(
        vector(ctx.cfg["controller.pdg_kp"], n, "controller.pdg_kp"),
        vector(ctx.cfg["controller.pdg_kd"], n, "controller.pdg_kd"),
    )
    return LawController(ctx.robot, PDGravity(), params, {}, ctx.command, ctx.dt, ctx.redundancy)


@pytest.fixture()
def pdg():
    register_controller(ControllerType("pdg", KEYS, build, "PD + gravity", task_law=PDGravity()))
    register_controller(ControllerType("pdg_numpy", {}, build, "the same, numpy only"))
    yield
    unregister_controller("pdg")
    unregister_controller("pdg_numpy")


def test_keys_are_in_the_schema_and_listed(pdg):
    assert "controller.pdg_kp" in SCHEMA and "pdg" in SCHEMA["controller.type"].choices
    cfg = load_scenario("pd", {"controller.type": "pdg"})
    assert "controller.pdg_kd" in describe(cfg)
    with pytest.raises(ccrobot.errors.ConfigError, match="pdg"):
        load_scenario("pd", {"controller.type": "pdgg"})


@pytest.mark.skipif(not compiler_available()[0], reason="no C compiler on this machine")
def test_custom_controller_runs_on_both_engines_and_agrees(pdg):
    cfg = load_scenario("pd", {"controller.type": "pdg", "duration": 2.0})
    a = run(cfg, engine="numpy")
    b = run(cfg, engine="compiled")
    assert b.provenance["engine"]["name"] == "compiled"
    for k in ("q", "x", "xc", "signal.e"):
        assert np.max(np.abs(a.log[k] - b.log[k])) <= 1e-9, k
    # a real controller: it tracks the 1 Hz reference (ω_n ≈ 50 rad/s in x, y)
    assert a.metrics["rms_position_error_m"] < 3e-3 and not a.diverged  # measured 1.6 mm


def test_controller_without_a_law_falls_back_to_numpy(pdg, capsys):
    cfg = load_scenario("pd", {"controller.type": "pdg_numpy", "duration": 0.05})
    res = run(cfg, engine="compiled")
    assert res.provenance["engine"]["name"] == "numpy"
    err = capsys.readouterr().err
    assert "no traceable law" in err and len(err.strip().splitlines()) == 1
