"""``ccrobot run`` and the runner (ccrobot/experiments/runner.py): files, logs, metrics, divergence.

One short nn_force run (force axis, impedance filter, estimator: every log
channel is non-trivial) is shared by the module.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from ccrobot.cli import main
from ccrobot.experiments import load_run, run_scenario
from ccrobot.experiments.config import load_scenario

METRIC_KEYS = {
    "scenario",
    "duration_s",
    "eval_window_s",
    "rms_position_error_m",
    "max_position_error_m",
    "rms_position_error_desired_m",
    "rms_orientation_error_rad",
    "rms_force_error_N",
    "mean_force_N",
    "max_constraint_residual_m",
    "max_torque_Nm",
    "saturation_events",
    "energy_drift_rel",
    "wall_time_s",
    "realtime_factor",
    "diverged",
}
LOG_KEYS = {
    "t",
    "q",
    "x",
    "xdot",
    "xd",
    "xc",
    "x_env",
    "F",
    "Fd",
    "tau_cmd",
    "tau_applied",
    "format_version",
}
DURATION = 0.3
EVAL_START = 0.1


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def force_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs") / "nn_force"
    argv = [
        "run",
        "nn_force",
        "--duration",
        str(DURATION),
        "--set",
        f"metrics.eval_start={EVAL_START}",
    ]
    code, out, err = run_cli([*argv, "--out", str(d), "--json"])
    return {"code": code, "out": out, "err": err, "dir": d}


def test_json_prints_exactly_one_metrics_object(force_run):
    assert force_run["code"] == 0, force_run["err"]
    lines = force_run["out"].strip().splitlines()
    assert len(lines) == 1
    metrics = json.loads(lines[0])
    assert METRIC_KEYS <= set(metrics)
    assert metrics["scenario"] == "nn_force" and metrics["diverged"] is False
    assert metrics["eval_window_s"] == [EVAL_START, DURATION]
    assert metrics["mean_force_N"] is not None and metrics["energy_drift_rel"] is None
    assert force_run["err"] == ""  # --json: no progress bar either


def test_run_directory_files(force_run):
    d = force_run["dir"]
    assert {p.name for p in d.iterdir()} == {
        "config.toml",
        "log.npz",
        "metrics.json",
        "provenance.json",
        "COMPLETE",
    }
    assert json.loads((d / "metrics.json").read_text()) == json.loads(force_run["out"])
    prov = json.loads((d / "provenance.json").read_text())
    assert {"ccrobot", "pinocchio", "casadi", "git", "seed"} <= set(prov)
    # nothing but the run directory in its parent (the temporary directory was renamed)
    assert [p.name for p in d.parent.iterdir()] == ["nn_force"]


def test_log_loads_without_pickle_and_has_every_channel(force_run):
    with np.load(force_run["dir"] / "log.npz", allow_pickle=False) as z:
        log = {k: z[k] for k in z.files}
    assert LOG_KEYS <= set(log)
    signals = {k for k in log if k.startswith("signal.")}
    assert {"signal.r", "signal.k_hat", "signal.F_task", "signal.z_norm"} <= signals
    n = len(log["t"])
    assert n == round(DURATION / 1e-3)
    np.testing.assert_allclose(log["t"], np.arange(n) * 1e-3, rtol=0, atol=1e-12)
    for k in ("x", "xdot", "xd", "xc", "x_env", "F", "Fd"):
        assert log[k].shape == (n, 3), k
    assert log["tau_applied"].shape == (n, 4) and log["q"].shape[0] == n
    assert int(log["format_version"]) >= 1
    assert all(log[k].dtype == np.float64 for k in log if k != "format_version")
    np.testing.assert_array_equal(log["Fd"][:, 1], 1.0)


def test_load_run_round_trip(force_run):
    res = load_run(force_run["dir"])
    assert res.metrics == json.loads(force_run["out"])
    assert res.config.name == "nn_force" and res.config["duration"] == DURATION
    with np.load(force_run["dir"] / "log.npz", allow_pickle=False) as z:
        for k in z.files:
            np.testing.assert_array_equal(res.log[k], z[k])
    assert not res.diverged and res.error is None


def test_metrics_recomputed_from_the_log(force_run):
    res = load_run(force_run["dir"])
    log, m = res.log, res.metrics
    t = log["t"]
    w = (t >= EVAL_START - 1e-12) & (t <= DURATION + 1e-12)
    ep = np.linalg.norm(log["x"][w, :2] - log["xc"][w, :2], axis=1)
    ed = np.linalg.norm(log["x"][w, :2] - log["xd"][w, :2], axis=1)
    assert m["rms_position_error_m"] == pytest.approx(np.sqrt(np.mean(ep**2)), rel=1e-12)
    assert m["max_position_error_m"] == pytest.approx(np.max(ep), rel=1e-12)
    assert m["rms_position_error_desired_m"] == pytest.approx(np.sqrt(np.mean(ed**2)), rel=1e-12)
    eo = log["x"][w, 2] - log["xc"][w, 2]
    assert m["rms_orientation_error_rad"] == pytest.approx(np.sqrt(np.mean(eo**2)), rel=1e-12)
    fy = log["F"][w, 1]
    assert m["mean_force_N"] == pytest.approx(np.mean(fy), rel=1e-12)
    assert m["rms_force_error_N"] == pytest.approx(np.sqrt(np.mean((fy - 1.0) ** 2)), rel=1e-12)
    assert m["max_torque_Nm"] == pytest.approx(np.max(np.abs(log["tau_applied"])), rel=1e-12)
    assert (
        m["max_constraint_residual_m"] >= np.max(log["residual"])
        and m["max_constraint_residual_m"] < 1e-9
    )
    assert m["simulated_s"] == pytest.approx(DURATION)


def test_refuses_a_non_empty_directory_without_force(tmp_path):
    d = tmp_path / "busy"
    d.mkdir()
    (d / "keep.txt").write_text("mine")
    code, out, err = run_cli(["run", "pd", "--duration", "0.01", "--out", str(d), "--quiet"])
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "not empty" in err and "--force" in err
    assert [p.name for p in d.iterdir()] == ["keep.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["busy"]
    code, _, err = run_cli(
        ["run", "pd", "--duration", "0.01", "--out", str(d), "--quiet", "--force"]
    )
    assert code == 0, err
    assert (d / "COMPLETE").is_file() and not (d / "keep.txt").exists()


def test_text_output_without_json(tmp_path):
    code, out, _ = run_cli(
        ["run", "pd", "--duration", "0.01", "--out", str(tmp_path / "r"), "--quiet"]
    )
    assert code == 0
    assert out.splitlines()[0].startswith("run pd:") and "rms_position_error_m" in out


def test_same_scenario_and_seed_are_bit_identical():
    over = {
        "duration": 0.1,
        "sensors.position_noise_std": 1e-4,
        "sensors.force_noise_std": 0.01,
        "seed": 4,
    }
    a = run_scenario(load_scenario("nn_force", over))
    b = run_scenario(load_scenario("nn_force", over))
    assert set(a.log) == set(b.log)
    for k in a.log:
        np.testing.assert_array_equal(a.log[k], b.log[k], err_msg=k)
    c = run_scenario(load_scenario("nn_force", {**over, "seed": 5}))
    assert not np.array_equal(a.log["x"], c.log["x"]) or not np.array_equal(
        a.log["tau_applied"], c.log["tau_applied"]
    )
    np.testing.assert_array_equal(a.log["xd"], c.log["xd"])


def test_divergence_truncates_the_log_and_exits_1(tmp_path):
    """A plant 1000x lighter than the controller's model: past 1e3 rad/s after 3 ticks (measured)."""
    d = tmp_path / "boom"
    code, out, err = run_cli(
        [
            "run",
            "pd",
            "--duration",
            "0.5",
            "--set",
            "plant.mass_scale=0.001",
            "--out",
            str(d),
            "--json",
        ]
    )
    assert code == 1
    metrics = json.loads(out)
    assert metrics["diverged"] is True
    assert "diverged" in err and "SimulationDiverged" in err and len(err.strip().splitlines()) == 1
    res = load_run(d)
    assert res.diverged and "SimulationDiverged" in res.error
    n = len(res.log["t"])
    assert 0 < n < 500 and metrics["simulated_s"] < 0.5
    assert np.all(np.isfinite(res.log["x"]))


def test_passive_scenario_conserves_energy():
    res = run_scenario(load_scenario("passive", {"duration": 0.5}))
    drift = res.metrics["energy_drift_rel"]
    assert drift is not None and drift < 1e-9  # measured 3e-15 (RK4 at 1 ms, no friction)
    assert res.metrics["max_torque_Nm"] == 0.0


def test_energy_drift_is_relative_to_the_peak_kinetic_energy():
    """energy_drift_rel = |E(T) − E(0)| / max_t T(t), T recomputed here with pin.computeKineticEnergy."""
    import pinocchio as pin

    from ccrobot.experiments.build import robots_for

    cfg = load_scenario("passive", {"duration": 0.2, "plant.friction": True})
    res = run_scenario(cfg)
    robot = robots_for(cfg)
    peak = 0.0
    for q, xd in zip(res.log["q"], res.log["xdot"], strict=True):
        v = robot.velocity_map_tree_from_task(q) @ xd
        peak = max(peak, float(pin.computeKineticEnergy(robot.model, robot.data, q, v)))
    # with friction the energy falls; the metric is that loss over the peak kinetic energy.
    # E(0), E(T) from a second, hand-stepped plant of the same scenario.
    from ccrobot.experiments.runner import setup_run

    st = setup_run(cfg, check=False)
    e0 = st.plant.energy()
    for _ in range(st.n_ticks):
        st.plant.step(np.zeros(robot.n_act), st.period)
    e1 = st.plant.energy()
    assert peak > 0 and e1 < e0
    assert res.metrics["energy_drift_rel"] == pytest.approx(abs(e1 - e0) / peak, rel=1e-9)


def test_run_result_metrics_only_mode():
    res = run_scenario(load_scenario("pd", {"duration": 0.01}), log=False)
    assert res.log == {} and not res.diverged and res.metrics["simulated_s"] == pytest.approx(0.01)


def test_load_run_rejects_an_incomplete_directory(tmp_path):
    from ccrobot.errors import CcrobotError

    (tmp_path / "config.toml").write_text("")
    with pytest.raises(CcrobotError, match="COMPLETE"):
        load_run(Path(tmp_path))
