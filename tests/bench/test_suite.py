"""Tests of ccrobot.bench.suite and ``ccrobot bench``: one JSON object with every figure (values are benchmarks, not asserted).

Only physics is asserted (accuracy numbers are deterministic): the compiled
plant's loop residual stays below 1e-9 m and it tracks the tight reference as
well as the numpy plant.
"""

from __future__ import annotations

import contextlib
import io
import json
import math

import pytest

from ccrobot.cli import main
from ccrobot.experiments import compiler_available

pytestmark = pytest.mark.skipif(not compiler_available()[0], reason="no C compiler on this machine")


@pytest.fixture(scope="module")
def quick_bench():
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["bench", "--quick", "--json"])
    return code, out.getvalue(), err.getvalue()


def test_bench_quick_json_is_one_object_with_the_figures(quick_bench):
    code, out, err = quick_bench
    assert code == 0, err
    lines = out.strip().splitlines()
    assert len(lines) == 1
    r = json.loads(lines[0])
    p = r["plant"]
    for key in ("compiled", "numpy", "pinocchio_constraint_dynamics", "ratios"):
        assert key in p
    assert p["compiled"]["us_per_sim_ms"] > 0 and p["numpy"]["us_per_sim_ms"] > 0
    assert p["pinocchio_constraint_dynamics"]["us_per_call"] > 0
    assert "compiled_vs_numpy" in p["ratios"]
    for section, keys in {
        "model": ("inverse_kinematics_warm_us", "task_dynamics_us"),
        "flpd": ("fastcall_us", "numeric_us"),
        "controller_tick": ("numpy_us", "compiled_us"),
        "closed_loop": (
            "numpy_realtime_factor",
            "per_tick_realtime_factor",
            "batched_realtime_factor",
        ),
        "sweep": ("episodes_per_hour", "workers"),
    }.items():
        for k in keys:
            assert math.isfinite(r[section][k]) and r[section][k] > 0, (section, k)
    plants = r["accuracy"]["plants"]
    comp, ref = plants["ccrobot_compiled"], plants["ccrobot_numpy"]
    assert comp["max_loop_residual_m"] <= 1e-9
    assert comp["max_task_deviation_m"] <= max(10 * ref["max_task_deviation_m"], 1e-12)


def test_bench_mujoco_section(quick_bench):
    r = json.loads(quick_bench[1])
    try:
        import mujoco  # noqa: F401
    except ImportError:
        assert r["plant"]["mujoco"] is None and any("mujoco" in n for n in r["notices"])
        return
    assert r["plant"]["mujoco"]["us_per_sim_ms"] > 0
    assert r["plant"]["ratios"]["compiled_vs_mujoco"] > 0
    assert any(k.startswith("mujoco_") for k in r["accuracy"]["plants"])


def test_bench_script_is_a_thin_wrapper():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "bench.py"
    spec = importlib.util.spec_from_file_location("bench_script", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    with pytest.raises(SystemExit) as exc, contextlib.redirect_stdout(io.StringIO()):
        mod.main(["--help"])
    assert exc.value.code == 0


def test_bench_robot_five_bar_runs_compiled_numpy_and_mujoco(capsys):
    """``ccrobot bench --robot five_bar --quick --json``: the three plants on one robot, all closed."""
    pytest.importorskip("mujoco")
    from ccrobot.bench.plant import mujoco_model

    assert main(["bench", "--robot", "five_bar", "--quick", "--json"]) == 0
    r = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    p = r["plant"]
    assert r["robot"] == "five_bar"
    assert p["compiled"]["final_constraint_residual_m"] <= 1e-9
    assert p["compiled"]["us_per_sim_ms"] > 0 and p["mujoco"]["us_per_sim_ms"] > 0
    assert p["ratios"]["compiled_vs_mujoco"] > 0 and p["ratios"]["compiled_vs_numpy"] > 0
    m, d, robot = mujoco_model(1e-3, True, robot="five_bar")
    assert m.nq == robot.n_tree and m.nu == robot.n_act
