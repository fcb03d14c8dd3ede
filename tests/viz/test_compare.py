"""ccrobot.viz.compare and scripts/compare_report.py, scripts/animate.py."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from ccrobot.errors import CcrobotError, OutputError
from ccrobot.experiments import run
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import load_run, run_scenario, write_run
from ccrobot.viz.compare import (
    FORCE_PNG,
    MARKDOWN_NAME,
    POSITION_PNG,
    compare_runs,
    metrics_table,
    run_labels,
)

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def load_script(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory) -> list[Path]:
    """1 s runs of the FL-PD and the NN position scenarios."""
    base = tmp_path_factory.mktemp("compare_runs")
    return [
        write_run(run(load_scenario(n, {"duration": 1.0})), base / n)  # default engine
        for n in ("pd", "nn_position")
    ]


def row(md: str, key: str) -> list[str]:
    (line,) = [ln for ln in md.splitlines() if ln.startswith(f"| {key} |")]
    return [c.strip() for c in line.strip().strip("|").split("|")][1:]


def test_compare_runs_writes_table_with_both_runs(two_runs, tmp_path):
    md_path = compare_runs(two_runs, tmp_path / "cmp")
    assert md_path == tmp_path / "cmp" / MARKDOWN_NAME
    md = md_path.read_text()
    header = [ln for ln in md.splitlines() if ln.startswith("| |")][0]
    assert "pd" in header and "nn_position" in header
    runs = [load_run(d) for d in two_runs]
    assert row(md, "scenario") == ["pd", "nn_position"]
    for key in ("rms_position_error_m", "max_torque_Nm", "max_constraint_residual_m"):
        cells = [c.strip("*") for c in row(md, key)]
        assert cells == [f"{r.metrics[key]:.4g}" for r in runs], key
    # the smaller RMS error is bold, the other is not
    cells = row(md, "rms_position_error_m")
    best = min(range(2), key=lambda k: runs[k].metrics["rms_position_error_m"])
    assert cells[best].startswith("**") and not cells[1 - best].startswith("**")
    assert row(md, "rms_force_error_N") == ["–", "–"]  # no force control in either run
    for png in (POSITION_PNG, FORCE_PNG):
        assert (tmp_path / "cmp" / png).read_bytes()[:8] == PNG_MAGIC
        assert f"]({png})" in md


def test_metrics_table_and_labels(two_runs):
    runs = [load_run(d) for d in two_runs]
    table = metrics_table(runs, ["A", "B"])
    lines = table.splitlines()
    assert lines[0] == "| | A | B |" and lines[1] == "|---|---:|---:|"
    assert all(ln.count("|") == 4 for ln in lines)
    assert run_labels(["x/a/run", "y/b/run"]) == ["a/run", "b/run"]
    assert len(set(run_labels(["same", "same"]))) == 2


def test_errors(two_runs, tmp_path):
    with pytest.raises(OutputError, match="no such run directory"):
        compare_runs([two_runs[0], tmp_path / "missing"], tmp_path / "out")
    with pytest.raises(CcrobotError, match="not a complete"):
        compare_runs([two_runs[0], tmp_path], tmp_path / "out")


def test_compare_report_script(two_runs, tmp_path, capsys):
    mod = load_script("compare_report")
    assert mod.main([str(d) for d in two_runs] + ["--out-dir", str(tmp_path / "c1")]) == 0
    out = capsys.readouterr().out
    assert "| rms_position_error_m |" in out and "nn_position" in out
    target = tmp_path / "table.md"
    assert (
        mod.main(
            [str(d) for d in two_runs] + ["--out-dir", str(tmp_path / "c2"), "--out", str(target)]
        )
        == 0
    )
    assert "| rms_position_error_m |" in target.read_text()
    assert (
        mod.main([str(two_runs[0]), str(tmp_path / "missing"), "--out-dir", str(tmp_path / "c3")])
        == 2
    )
    assert capsys.readouterr().err.startswith("error:")
    with pytest.raises(SystemExit):
        mod.main([str(two_runs[0])])  # one run is not a comparison


def test_animate_script(two_runs, tmp_path):
    mod = load_script("animate")
    out = tmp_path / "a.html"
    assert mod.main([str(two_runs[1]), "--html", str(out), "--fps", "10"]) == 0
    assert out.stat().st_size > 100_000 and "leg1_proximal" in out.read_text()


def test_compare_a_planar_and_a_spatial_run(two_runs, tmp_path):
    """Axes of every run present: the Delta's z error and F_z next to the planar run's x y ψ."""
    delta = write_run(
        run_scenario(load_scenario("delta_nn", {"duration": 0.2, "metrics.eval_start": 0.1})),
        tmp_path / "delta_nn",
    )
    md = compare_runs([two_runs[0], delta], tmp_path / "cmp").read_text()
    z = row(md, "rms_error_z_m")
    assert z[0] == "–" and float(z[1].strip("*")) > 0  # planar: no z; Delta: measured
    assert row(md, "rms_orientation_error_rad")[1] == "–"  # the Delta has no angle axis
    for name in (POSITION_PNG, FORCE_PNG):
        assert (tmp_path / "cmp" / name).read_bytes().startswith(PNG_MAGIC)
