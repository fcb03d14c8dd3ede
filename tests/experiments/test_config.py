"""Scenario configuration (ccrobot/experiments/config.py) through the CLI and the library.

Every bad input is exit code 2 with exactly one line on stderr (no
traceback) that names the key; zero is a valid value where the issue says so.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from ccrobot.cli import main
from ccrobot.errors import ConfigError
from ccrobot.experiments.build import command_from_config, robots_for, trajectory_from_config
from ccrobot.experiments.config import (
    SCHEMA,
    defaults,
    load_scenario,
    load_scenario_text,
    scenario_names,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

NOT_PD = "[[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"  # eigenvalues -1, 1, 3
NOT_PSD = "[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]"  # eigenvalues -1, 0, 1


def cli_error(capsys, argv: list[str], *needles: str) -> str:
    """Run the CLI, expect exit 2 and one stderr line containing every needle."""
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (code, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and lines[0].startswith("error:")
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def show(capsys, *args: str) -> str:
    code = main(["show", *args])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


# ------------------------------------------------------------------ keys and types
def test_unknown_key_has_a_did_you_mean(capsys):
    cli_error(
        capsys,
        ["show", "pd", "--set", "controller.kpp=400"],
        "controller.kpp",
        "did you mean 'controller.kp'",
    )
    cli_error(capsys, ["run", "pd", "--set", "enviroment.Ke=3"], "did you mean 'environment.Ke'")


def test_unknown_key_in_a_toml_file(capsys, tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text('[controller]\ntype = "pd"\nkvv = 10.0\n')
    cli_error(capsys, ["show", str(p)], str(p), "controller.kvv", "did you mean 'controller.kv'")


@pytest.mark.parametrize(
    ("item", "key"),
    [
        ('controller.kp="high"', "controller.kp"),
        ("plant.friction=1", "plant.friction"),
        ("controller.hidden=2.5", "controller.hidden"),
        ('controller.type="lqr"', "controller.type"),
        ('impedance.mode=["position", "torque", "position"]', "impedance.mode"),
        ("environment.Ke=[[1.0, 2.0], 3.0]", "environment.Ke"),
    ],
)
def test_wrong_type_names_the_key_and_the_valid_range(capsys, item, key):
    line = cli_error(capsys, ["show", "nn_position", "--set", item], key, "valid:")
    assert "is invalid" in line


def test_malformed_set_item(capsys):
    cli_error(capsys, ["show", "pd", "--set", "controller.kp"], "expected KEY=VALUE")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_values_are_rejected(capsys, value):
    cli_error(
        capsys, ["show", "pd", "--set", f"controller.kp={value}"], "controller.kp", "not finite"
    )
    cli_error(capsys, ["show", "nn_position", "--set", f"environment.Ke={value}"], "environment.Ke")


# ------------------------------------------------------------------ ranges
@pytest.mark.parametrize("key", ["controller.lambda", "controller.kv", "controller.kp"])
@pytest.mark.parametrize("value", ["0.0", "-1.0", "[100.0, 0.0, 100.0]"])
def test_gains_that_must_be_positive(capsys, key, value):
    cli_error(capsys, ["show", "nn_position", "--set", f"{key}={value}"], key, "> 0")


@pytest.mark.parametrize("key", ["impedance.Kd", "impedance.Md"])
@pytest.mark.parametrize("value", ["0.0", "-500.0", "[500.0, 500.0, 0.0]", NOT_PD])
def test_impedance_stiffness_and_inertia_must_be_positive_definite(capsys, key, value):
    cli_error(capsys, ["show", "nn_position", "--set", f"{key}={value}"], key, "positive definite")


@pytest.mark.parametrize(
    "key", ["environment.Me", "environment.Be", "environment.Ke", "impedance.Bd"]
)
@pytest.mark.parametrize("value", ["-0.1", "[1.0, -1.0, 1.0]", NOT_PSD])
def test_environment_matrices_must_be_positive_semidefinite(capsys, key, value):
    cli_error(
        capsys, ["show", "nn_position", "--set", f"{key}={value}"], key, "positive semidefinite"
    )


def test_non_symmetric_matrix(capsys):
    cli_error(
        capsys,
        [
            "show",
            "nn_position",
            "--set",
            "impedance.Kd=[[500.0, 1.0, 0.0], [0.0, 500.0, 0.0], [0.0, 0.0, 500.0]]",
        ],
        "impedance.Kd",
        "symmetric",
    )


@pytest.mark.parametrize(
    "key",
    [
        "controller.rho",
        "controller.zm",
        "controller.k",
        "controller.eta1",
        "controller.eta2",
        "environment.Me",
        "environment.Be",
        "environment.Ke",
    ],
)
def test_zero_is_valid(capsys, key):
    out = show(capsys, "nn_position", "--set", f"{key}=0.0")
    line = next(ln for ln in out.splitlines() if f" {key} " in ln)
    assert line.startswith("*") and "= 0.0" in line
    assert load_scenario("nn_position", {key: 0.0})[key] == 0.0


@pytest.mark.parametrize("duration", ["0", "-1", "0.0005"])
def test_duration_must_be_positive_and_at_least_one_period(capsys, duration, tmp_path):
    out = tmp_path / "run"
    cli_error(capsys, ["run", "pd", f"--duration={duration}", "--out", str(out)], "duration")
    assert not out.exists()


@pytest.mark.parametrize(
    "items",
    [["control.rate_hz=300"], ["control.rate_hz=2000"], ["plant.dt=0.0003"]],
)
def test_control_period_must_be_a_multiple_of_the_plant_step(capsys, items):
    argv = ["show", "pd"]
    for item in items:
        argv += ["--set", item]
    cli_error(capsys, argv, "control period", "plant.dt")


def test_a_valid_period_ratio_is_accepted():
    cfg = load_scenario("pd", {"control.rate_hz": 500.0, "plant.dt": 0.0005})
    assert cfg.plant_substeps == 4


def test_unknown_scenario_lists_the_available_ones(capsys):
    line = cli_error(
        capsys, ["run", "nn_positon"], "unknown scenario 'nn_positon'", "did you mean 'nn_position'"
    )
    for name in scenario_names():
        assert name in line
    cli_error(capsys, ["show", "no/such/file.toml"], "no such scenario file")


# ------------------------------------------------------------------ force mode needs a stiff environment
def test_force_mode_with_zero_stiffness_is_rejected_before_any_output(capsys, tmp_path):
    """Raised by experiments.build.command_from_config, inside run_scenario but before write_run."""
    out = tmp_path / "force-run"
    cli_error(
        capsys,
        ["run", "nn_force", "--set", "environment.Ke=0", "--out", str(out), "--quiet"],
        "force control on axis 'y'",
        "environment.Ke[1,1] = 0",
    )
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary directory left either


def test_force_mode_stiffness_is_checked_on_the_force_axis_only(robot4):
    def build(ke):
        cfg = load_scenario("nn_force", {"environment.Ke": ke})
        robot = robots_for(cfg)
        return command_from_config(
            cfg, robot, trajectory_from_config(cfg, robot), cfg.control_period
        )

    with pytest.raises(ConfigError, match="environment.Ke"):
        build([10.0, 0.0, 10.0])
    cmd = build([0.0, 10.0, 0.0])  # x and yaw are position axes: no stiffness needed there
    assert cmd.force_mask.tolist() == [False, True, False]


def test_force_mode_needs_an_environment(capsys):
    cli_error(
        capsys,
        ["show", "nn_force", "--set", 'environment.kind="none"'],
        "force axis",
        "environment.kind",
    )


# ------------------------------------------------------------------ show / --set / config.toml
def test_show_prints_every_key_with_value_default_and_range(capsys):
    for name in scenario_names():
        out = show(capsys, name)
        lines = out.splitlines()
        assert lines[0].startswith(f"# scenario {name}")
        for key, spec in SCHEMA.items():
            line = next((ln for ln in lines if ln[2:].split(" ")[0] == key), None)
            assert line is not None, (name, key)
            assert "default" in line and "valid:" in line and spec.doc in line


def test_set_round_trip_through_show_toml(capsys):
    items = [
        "controller.kp=[400.0, 300.0, 200.0]",
        "plant.initial='rest'",
        "trajectory.ramp_s=0.5",
        "impedance.Kd=[[500.0, 1.0, 0.0], [1.0, 500.0, 0.0], [0.0, 0.0, 50.0]]",
        "seed=7",
    ]
    argv = ["pd"]
    for item in items:
        argv += ["--set", item]
    text = show(capsys, *argv, "--toml")
    reloaded = load_scenario_text(text, "<show --toml>")
    direct = load_scenario(
        "pd",
        {
            "controller.kp": [400.0, 300.0, 200.0],
            "plant.initial": "rest",
            "trajectory.ramp_s": 0.5,
            "impedance.Kd": [[500.0, 1.0, 0.0], [1.0, 500.0, 0.0], [0.0, 0.0, 50.0]],
            "seed": 7,
        },
    )
    assert reloaded.values == direct.values
    assert reloaded.config_hash() == direct.config_hash()
    assert tomllib.loads(text)["controller"]["kp"] == [400.0, 300.0, 200.0]


@pytest.mark.parametrize("name", scenario_names())
def test_shipped_scenarios_round_trip_through_toml(name):
    cfg = load_scenario(name)
    again = load_scenario_text(cfg.to_toml(), "<roundtrip>")
    assert again.values == cfg.values and again.config_hash() == cfg.config_hash()


def test_config_toml_of_a_run_reloads_to_the_identical_config(capsys, tmp_path):
    out = tmp_path / "run"
    items = ["controller.kp=[400.0, 350.0, 300.0]", "sensors.position_noise_std=1e-5", "seed=3"]
    argv = ["run", "pd", "--duration", "0.02", "--out", str(out), "--json"]
    for item in items:
        argv += ["--set", item]
    assert main(argv) == 0
    capsys.readouterr()
    cfg = load_scenario(
        "pd",
        {
            "controller.kp": [400.0, 350.0, 300.0],
            "sensors.position_noise_std": 1e-5,
            "seed": 3,
            "duration": 0.02,
        },
    )
    text = (out / "config.toml").read_text()
    reloaded = load_scenario_text(text, str(out / "config.toml"))
    assert reloaded.values == cfg.values
    assert reloaded.config_hash() == cfg.config_hash()
    assert (out / "COMPLETE").read_text().strip() == cfg.config_hash()
    # and it is re-runnable as a scenario file
    assert main(["show", str(out / "config.toml")]) == 0
    capsys.readouterr()


def test_overrides_do_not_leak_between_loads():
    a = load_scenario("pd", {"controller.kp": 999.0})
    b = load_scenario("pd")
    assert a["controller.kp"] == 999.0 and b["controller.kp"] == 200.0
    assert np.isclose(b.control_period, 1e-3)


def test_library_errors_are_config_errors():
    with pytest.raises(ConfigError, match="did you mean"):
        load_scenario("pd", {"controler.kp": 1.0})
    with pytest.raises(ConfigError, match="unknown scenario"):
        load_scenario("nope")
    with pytest.raises(ConfigError, match="no such scenario file"):
        load_scenario(Path("/nonexistent/x.toml"))


def test_task_sized_defaults_come_from_the_robot(robot4, robot_delta):
    """trajectory.center = home, amplitude = the paper's per axis kind, impedance.mode = position."""
    import math

    from ccrobot.experiments.build import impedance_modes

    d = defaults()
    assert d["trajectory.center"] == [] and d["trajectory.amplitude"] == []
    assert d["impedance.mode"] == [] and d["environment.wall_normal"] == []
    planar = trajectory_from_config(d, robot4)
    # the planar robots' values of the old fixed defaults, bit for bit (eqs. 41-43)
    assert planar.center.tolist() == [0.0, 0.4, math.pi / 2]
    assert planar.amplitude.tolist() == [0.1, 0.1, math.pi / 20]
    spatial = trajectory_from_config(d, robot_delta)
    np.testing.assert_array_equal(spatial.center, robot_delta.home_pose)
    assert spatial.amplitude.tolist() == [0.1, 0.1, 0.1]
    assert impedance_modes(d, robot_delta) == ["position"] * 3
    assert impedance_modes(d, robot4) == ["position"] * 3
    given = d.with_overrides({"impedance.mode": ["position", "position", "force"]})
    assert impedance_modes(given, robot_delta) == ["position", "position", "force"]
    with pytest.raises(ConfigError, match=r"impedance.mode.*3 entries .* or none"):
        impedance_modes(d.with_overrides({"impedance.mode": ["force"]}), robot_delta)
    with pytest.raises(ConfigError, match="trajectory.center"):
        trajectory_from_config(d, 3)  # the robot's default needs the robot
    explicit = d.with_overrides(
        {"trajectory.center": [0.0, 0.0, -0.5], "trajectory.amplitude": 0.01}
    )
    assert trajectory_from_config(explicit, 3).center.tolist() == [0.0, 0.0, -0.5]
