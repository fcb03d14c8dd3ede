"""Tests of ccrobot.engine: the compiled closed loop reproduces the numpy engine.

Tolerances (measured values in comments): positions (``q``, ``x``) agree to
1e-9 m / rad or better — the runs below agree to ~1e-15 (rounding; same
equations, integrator and discretizations) — torques to 1e-7 N m (~1e-11),
and every metric except the wall-clock ones to 1e-9 relative.

Compilation: the engine libraries go to the default cache
(``$CCROBOT_CACHE_DIR`` or ``~/.cache/ccrobot``), so only the first session
compiles (about 3 s per library on this machine: one per controller
structure, ~5 structures); the cache tests use their own temporary
directories.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os

import numpy as np
import pytest

from ccrobot.cli import main
from ccrobot.engine.loop import Engine, clear_engines
from ccrobot.experiments import compiler_available, default_engine
from ccrobot.experiments.compiled import (
    prepare,
    run_prepared,
    run_scenario_compiled,
    unsupported_features,
)
from ccrobot.experiments.config import load_scenario, scenario_names
from ccrobot.experiments.runner import run_scenario

HAVE_CC = compiler_available()[0]
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler on this machine")

POSITION_TOL = 1e-9
TORQUE_TOL = 1e-7
METRIC_RTOL = 1e-9
WALL_KEYS = {"wall_time_s", "realtime_factor"}


def assert_same_run(a, b, *, pos_tol: float = POSITION_TOL) -> dict[str, float]:
    """Same log keys and shapes, positions/torques/metrics within tolerance; returns the max deviations."""
    assert set(a.log) == set(b.log)
    dev = {}
    for k, va in a.log.items():
        vb = b.log[k]
        assert va.shape == vb.shape, k
        if va.dtype.kind != "f" or not va.size:
            continue
        both_nan = np.isnan(va) & np.isnan(vb)
        assert np.array_equal(np.isnan(va), np.isnan(vb)), k
        dev[k] = float(np.max(np.abs(np.where(both_nan, 0.0, va - vb))))
    for k in ("q", "x", "xc", "xd"):
        assert dev[k] <= pos_tol, (k, dev[k])
    assert dev["tau_applied"] <= TORQUE_TOL and dev["tau_cmd"] <= TORQUE_TOL, (
        dev["tau_applied"],
        dev["tau_cmd"],
    )
    assert set(a.metrics) <= set(b.metrics)
    for k, x in a.metrics.items():
        if k in WALL_KEYS:
            continue
        y = b.metrics[k]
        if isinstance(x, float) and isinstance(y, float):
            # the energy drift of the passive run is itself rounding (~1e-12): compare absolutely
            abs_tol = 1e-11 if k == "energy_drift_rel" else 1e-15
            assert y == pytest.approx(x, rel=METRIC_RTOL, abs=abs_tol), k
        else:
            assert x == y, k
    assert a.error is None and b.error is None
    return dev


def _agree(name: str, duration: float) -> None:
    cfg = load_scenario(name, {"duration": duration})
    assert unsupported_features(cfg) == []
    a = run_scenario(cfg)
    b = run_scenario_compiled(cfg)
    assert b.provenance["engine"]["name"] == "compiled"
    dev = assert_same_run(a, b)
    assert dev["q"] < 1e-10, dev["q"]  # measured over 3 s: 1e-16 .. 4e-12 (nn_force)


#: Spatial scenarios checked in the default suite (one per robot family; each spatial engine
#: costs ~20 s of C compilation): the others run in the slow 3 s acceptance test below.
DEFAULT_SPATIAL = {"delta_pd", "ankle_pd"}


def _default_suite_params() -> list:
    planar = ("planar_4rrr", "planar_3rrr", "five_bar")
    out = []
    for name in scenario_names():
        spatial = load_scenario(name)["robot"] not in planar
        slow = spatial and name not in DEFAULT_SPATIAL
        out.append(pytest.param(name, marks=pytest.mark.slow) if slow else name)
    return out


@needs_cc
@pytest.mark.parametrize("name", _default_suite_params())
def test_every_shipped_scenario_agrees(name):
    """Over 0.5 s (the 3 s acceptance run is the slow variant below): positions within 1e-9 m."""
    _agree(name, 0.5)


@needs_cc
@pytest.mark.slow
@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_agrees_over_3s(name):
    _agree(name, 3.0)


@needs_cc
def test_actuator_failure_agrees_as_well_as_numpy_with_itself(monkeypatch):
    """A loop that amplifies rounding after the fault: the engines may differ only as much as
    the numpy engine differs from itself when q(0) moves by 1e-15 (the initial pose by 1e-15 m).

    2 s with the fault at 1 s (the shipped 5 s / 2.5 s amplifies both differences to ~6.5 mm and
    costs 2.5x as much): measured d_engine 4.6e-14 m against d_self 3.9e-14 m."""
    from ccrobot.sim.plant import Plant

    # the min-norm split: its torques chatter tick to tick after the fault
    cfg = load_scenario(
        "actuator_failure",
        {"duration": 2.0, "faults.time": 1.0, "redundancy.method": "min_norm"},
    )
    a = run_scenario(cfg)
    b = run_scenario_compiled(cfg)
    orig = Plant.reset

    def nudged(self, x=None, xdot=None):
        orig(self, x, xdot)
        self.set_state(dataclasses.replace(self.get_state(), q=self.q + 1e-15))

    monkeypatch.setattr(Plant, "reset", nudged)
    c = run_scenario(cfg)
    d_engine = float(np.max(np.abs(a.log["x"] - b.log["x"])))
    d_self = float(np.max(np.abs(a.log["x"] - c.log["x"])))
    assert a.error is None and b.error is None and c.error is None
    assert d_engine <= 10.0 * max(d_self, 1e-15), (d_engine, d_self)


@needs_cc
def test_actuator_failure_bounded_qp_agrees():
    """The torque-limit-aware split (``bounded_qp``, one law in both engines) through the fault."""
    # the fault moved to 0.6 s of a 1.2 s run (the shipped 2.5 s of 5 s is the slow-test horizon)
    cfg = load_scenario(
        "actuator_failure",
        {
            "redundancy.method": "bounded_qp",
            "duration": 1.2,
            "faults.time": 0.6,
            "metrics.eval_start": 0.0,
        },
    )
    assert unsupported_features(cfg) == []
    a = run_scenario(cfg)
    b = run_scenario_compiled(cfg)
    assert b.provenance["engine"]["name"] == "compiled"
    dev = assert_same_run(a, b)
    assert dev["q"] <= 1e-9 and dev["x"] <= 1e-9  # measured 2.2e-15 (q), 2.9e-15 m (x)


@needs_cc
def test_nn_position_one_second_agrees():
    cfg = load_scenario("nn_position", {"duration": 1.0})
    dev = assert_same_run(run_scenario(cfg), run_scenario_compiled(cfg))
    assert dev["x"] < 1e-12  # measured 7e-16


@needs_cc
@pytest.mark.slow
def test_nn_position_five_seconds_agrees():
    """The issue's acceptance run: 5 s of nn_position, positions within 1e-9 m (measured 1.5e-15 m)."""
    cfg = load_scenario("nn_position", {"duration": 5.0})
    dev = assert_same_run(run_scenario(cfg), run_scenario_compiled(cfg))
    assert dev["q"] <= 1e-9 and dev["x"] <= 1e-9


@needs_cc
@pytest.mark.parametrize(
    "overrides",
    [
        {
            "faults.time": 0.1
        },  # free-wheeling actuator 2, controller redistributes (min-norm over 3)
        {
            "faults.time": 0.1,
            "faults.kind": "stuck",
            "faults.value": 0.5,
            "faults.controller_aware": False,
        },
        {"faults.time": 0.1, "faults.kind": "limit", "faults.value": 0.3},
        {
            "disturbance.kind": "sine",
            "plant.mass_scale": 0.8,
            "sensors.force_offset": [0.1, 0.0, 0.0],
        },
        {
            "redundancy.weights": [1.0, 2.0, 3.0, 4.0],
            "controller.partitioned": True,
            "controller.angle_features": True,
        },
        {"controller.preprocess": "paper", "trajectory.ramp_s": 0.1, "plant.initial": "rest"},
    ],
    ids=[
        "fault-free",
        "fault-stuck",
        "fault-limit",
        "disturbance-mass-offset",
        "weights-partitioned",
        "paper-ramp-rest",
    ],
)
def test_features_agree(overrides):
    # min-norm: the feature structures compile once (the bounded QP has its own tests)
    cfg = load_scenario(
        "actuator_failure", {"duration": 0.3, "redundancy.method": "min_norm", **overrides}
    )
    assert_same_run(run_scenario(cfg), run_scenario_compiled(cfg))


@needs_cc
@pytest.mark.parametrize(
    ("scenario", "overrides"),
    [
        (
            "nn_position",
            {"plant.dt": 0.0005},
        ),  # two RK4 sub-steps per tick (measured q deviation 3e-16)
        (
            "pd",
            {
                "robot": "five_bar",
                "trajectory.center": "home",
                "trajectory.amplitude": 0.01,
                "trajectory.phase": 0.0,
                "impedance.mode": ["position", "position"],
            },
        ),  # another robot (2 task coordinates)
    ],
    ids=["substeps", "five_bar"],
)
def test_substeps_and_other_robots_agree(robot4, five_bar, scenario, overrides):
    ov = dict(overrides)
    if ov.get("trajectory.center") == "home":
        ov["trajectory.center"] = [float(v) for v in five_bar.home_pose]
    cfg = load_scenario(scenario, {"duration": 0.2, **ov})
    b = run_scenario_compiled(cfg)
    assert_same_run(run_scenario(cfg), b)
    if "plant.dt" in ov:
        assert b.provenance["engine"]["substeps"] == 2


@needs_cc
def test_fixed_newton_steps_reach_the_tolerance():
    """Two conditional projection steps and two tracker steps suffice: residual ≤ 1e-12 m, no unconverged tick."""
    res = run_scenario_compiled(load_scenario("nn_force", {"duration": 1.0}))
    eng = res.provenance["engine"]
    assert eng["max_projection_residual_m"] <= 1e-12
    assert eng["tracker_unconverged_ticks"] == 0
    assert res.metrics["max_constraint_residual_m"] < 2e-12


@needs_cc
def test_per_tick_batched_and_metrics_only_modes_agree():
    cfg = load_scenario("nn_position", {"duration": 0.35})  # 3 batches of 100 plus a 50-tick tail
    batched = run_scenario_compiled(cfg)
    per_tick = run_scenario_compiled(cfg, batch=1)
    for k in batched.log:
        np.testing.assert_array_equal(batched.log[k], per_tick.log[k])
    metrics_only = run_scenario_compiled(cfg, log=False)
    assert metrics_only.log == {}
    for k, v in batched.metrics.items():
        if k in WALL_KEYS:
            continue
        if isinstance(v, float):
            assert metrics_only.metrics[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
        else:
            assert metrics_only.metrics[k] == v, k


@needs_cc
def test_divergence_is_reported_like_numpy():
    cfg = load_scenario(
        "passive",
        {
            "duration": 0.05,
            "disturbance.kind": "constant",
            "disturbance.amplitude": [3000.0, -3000.0, 3000.0, 3000.0],
        },
    )
    a = run_scenario(cfg, check=False)
    b = run_scenario_compiled(cfg, check=False)
    assert a.diverged and b.diverged
    assert a.error.split(":")[0] == b.error.split(":")[0] == "SimulationDiverged at t = 0.0040 s"
    assert a.metrics["simulated_s"] == b.metrics["simulated_s"]
    assert len(a.log["t"]) == len(b.log["t"])
    np.testing.assert_allclose(a.log["q"], b.log["q"], rtol=0, atol=1e-12)


def test_unsupported_feature_falls_back_to_numpy(capsys):
    cfg = load_scenario("pd", {"duration": 0.02, "sensors.position_noise_std": 1e-4})
    assert unsupported_features(cfg) == ["sensor noise (sensors.position_noise_std)"]
    res = run_scenario_compiled(cfg)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "notice" in err and "numpy engine" in err
    assert res.provenance["engine"]["name"] == "numpy"
    ref = run_scenario(cfg)
    np.testing.assert_array_equal(res.log["x"], ref.log["x"])  # same seed, same numbers


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@needs_cc
def test_cli_engine_option(tmp_path):
    runs = {}
    for engine in ("numpy", "compiled"):
        code, out, err = run_cli(
            [
                "run",
                "pd",
                "--duration",
                "0.05",
                "--engine",
                engine,
                "--out",
                str(tmp_path / engine),
                "--json",
            ]
        )
        assert code == 0, err
        runs[engine] = json.loads(out)
    for k, v in runs["numpy"].items():
        if k not in WALL_KEYS and isinstance(v, float):
            assert runs["compiled"][k] == pytest.approx(v, rel=1e-9), k
    prov = json.loads((tmp_path / "compiled" / "provenance.json").read_text())
    assert prov["engine"]["name"] == "compiled"
    code, _, err = run_cli(
        ["run", "pd", "--duration", "0.05", "--engine", "fortran", "--out", str(tmp_path / "x")]
    )
    assert code == 2 and "valid: numpy, compiled" in err
    assert not (tmp_path / "x").exists()


# ---------------------------------------------------------------------------- cache and compiler
def _fresh_engine(cfg):
    prep = prepare(cfg, check=False)
    return prep, Engine(prep.engine.robot, prep.engine.spec)


@needs_cc
def test_cache_miss_hit_and_corrupted_entry(tmp_path, monkeypatch):
    monkeypatch.setenv("CCROBOT_CACHE_DIR", str(tmp_path / "cache"))
    cfg = load_scenario("passive", {"duration": 0.02})
    prep, eng = _fresh_engine(cfg)
    first = eng.compiled("tick")
    assert first.status == "compiled" and first.library.parent == tmp_path / "cache"
    assert eng.compiled("tick").status == "hit"  # same process
    second = Engine(eng.robot, eng.spec).compiled("tick")
    assert second.status == "hit" and second.library == first.library
    prep.engine = eng
    reference = run_prepared(prep, batch=1)["rows"]
    # replace (never overwrite in place: the library is mapped into this process)
    bad = first.library.with_name("corrupt.tmp")
    bad.write_bytes(b"\x7fELF corrupted")
    os.replace(bad, first.library)
    third_engine = Engine(eng.robot, eng.spec)
    third = third_engine.compiled("tick")
    assert third.status == "compiled" and "checksum" in third.reason
    prep.engine = third_engine
    np.testing.assert_array_equal(run_prepared(prep, batch=1)["rows"], reference)


def test_no_compiler_falls_back(tmp_path, monkeypatch, capsys):
    """CC pointing at a missing binary: the CLI default is numpy (notice); forcing compiled uses the CasADi VM."""
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.setenv("CCROBOT_CACHE_DIR", str(tmp_path / "cache"))
    assert compiler_available()[0] is False
    assert default_engine() == "numpy"
    assert "no C compiler" in capsys.readouterr().err
    clear_engines()
    try:
        cfg = load_scenario("pd", {"duration": 0.01})
        vm = run_scenario_compiled(cfg)
        err = capsys.readouterr().err
        assert err.count("notice:") == 1 and "virtual machine" in err
        assert vm.provenance["engine"]["cache"] == ["vm"]
        ref = run_scenario(cfg)
        assert_same_run(ref, vm)
    finally:
        clear_engines()


@needs_cc
def test_runtime_parameters_need_no_recompilation():
    """A sweep point set through the parameter vector equals a fresh scenario with that value."""
    base = load_scenario("nn_position", {"duration": 0.2})
    prep = prepare(base, check=False)
    point = prep.with_params({"plant.environment.Ke": 20.0 * np.eye(3)}, nn_Kv=[12.0, 12.0, 12.0])
    swept = run_prepared(point)
    assert swept["compile"]["status"] in (["hit"], ["compiled"])  # one library (map over 100 ticks)
    fresh = run_scenario_compiled(
        base.with_overrides({"environment.Ke": 20.0, "controller.kv": 12.0}), check=False
    )
    np.testing.assert_array_equal(prep.engine.R.get(swept["rows"], "x"), fresh.log["x"])
    assert (
        point.engine is prepare(base.with_overrides({"environment.Ke": 20.0}), check=False).engine
    )


@needs_cc
@pytest.mark.parametrize("ablation", ["no_fhat", "fixed_robust_gain"])
def test_nn_ablations_agree(ablation):
    """``controller.ablation`` is structural: each ablation compiles its own code and matches numpy."""
    cfg = load_scenario("nn_position", {"duration": 0.3, "controller.ablation": ablation})
    a, b = run_scenario(cfg), run_scenario_compiled(cfg)
    assert_same_run(a, b)
    ref = run_scenario_compiled(load_scenario("nn_position", {"duration": 0.3}))
    # the ablation changes the run (the weights are not zero after the first tick)
    assert np.max(np.abs(b.log["tau_cmd"] - ref.log["tau_cmd"])) > 1e-6
