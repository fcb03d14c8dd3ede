"""``ccrobot reproduce`` end to end (quick set), resume, refusal, claims, and the Dask path."""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import shutil
from pathlib import Path

import pytest

from ccrobot.cli import main
from ccrobot.report import paper_run_set, reproduce
from ccrobot.report.claims import CLAIMS, ClaimsError, compare, validate_claims, verdict
from ccrobot.report.manifest import LOCK_NAME, MANIFEST_NAME, RUN_FILES, Manifest, RunSink
from ccrobot.report.tasks import execute_task, make_task

QUICK_SPECS = paper_run_set(quick=True)
FIGURES = (
    "fig2_pd",
    "fig2_kp_sweep",
    "fig3_nn_position",
    "fig4_nn_force",
    "robustness",
    "environment_sweep",
    "free_to_contact",
    "workspace",
    "spatial_delta_nn",
    "spatial_ankle_nn",
)
REMOTE = re.compile(
    r"""(?:\b(?:src|href)\s*=\s*["']?\s*|url\(\s*["']?\s*)(?:https?:|//)""", re.IGNORECASE
)


def _cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def quick(quick_reproduction):
    """The session's `ccrobot reproduce --quick --workers 2` run (tests/conftest.py)."""
    return quick_reproduction


def _tree(d: Path, skip: tuple[str, ...] = ()) -> dict[str, float]:
    """Every path under ``d`` with its modification time (``skip``: names left out)."""
    return {str(p.relative_to(d)): p.stat().st_mtime_ns for p in d.rglob("*") if p.name not in skip}


# ----------------------------------------------------------------------------- end to end
def test_quick_run_writes_everything(quick):
    out, rc, stdout, stderr = quick
    assert rc == 0, stderr
    for f in ("report.html", "report.md", "claims.json", MANIFEST_NAME):
        assert (out / f).is_file(), f
    for name in FIGURES:
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000, name
    for spec in QUICK_SPECS:
        for f in RUN_FILES:
            assert (out / "runs" / spec.name / f).is_file(), (spec.name, f)
    assert "wall time" in stdout and (
        "compile caches" in stdout or "numpy engine, no compilation" in stdout
    )
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert manifest["tool"] == "ccrobot reproduce"
    assert set(manifest["runs"]) == {s.name for s in QUICK_SPECS}
    for name, e in manifest["runs"].items():
        assert e["status"] in ("complete", "diverged"), (name, e)
        assert (out / "runs" / name / "COMPLETE").read_text().strip() == e["config_hash"]
        assert set(e["files"]) == set(RUN_FILES)


def test_html_is_self_contained_and_md_matches(quick):
    out = quick[0]
    html = (out / "report.html").read_text()
    assert not REMOTE.search(html), REMOTE.search(html).group(0)
    imgs = re.findall(r"<img [^>]*src=\"([^\"]*)\"", html)
    assert len(imgs) >= len(FIGURES) and all(s.startswith("data:image/png;base64,") for s in imgs)
    assert "<script" not in html.lower()
    md = (out / "report.md").read_text()
    refs = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    assert set(refs) == {f"figures/{p.name}" for p in (out / "figures").glob("*.png")}
    for cid in (c.id for c in CLAIMS):
        assert cid in html and cid in md
    # captions say what the paper reported and what we measured
    assert html.count("Measured") >= 6 and md.count("Measured") >= 6


def test_claims_validate_and_verdicts_follow_from_numbers(quick):
    out = quick[0]
    claims = json.loads((out / "claims.json").read_text())
    validate_claims(claims)
    assert [c["id"] for c in claims] == [f"C{i}" for i in range(1, 10)]
    for c in claims:
        judged = {k: c["measured"][k] for k in c["threshold"]}
        assert set(judged) | set(c["reported"]) == set(c["measured"]), c["id"]
        assert c["verdict"] == verdict(judged, c["threshold"], c["op"]), c["id"]
        for part, pv in c["part_verdicts"].items():
            assert pv == (
                "PASS"
                if compare(c["measured"][part], c["threshold"][part], c["op"][part])
                else "FAIL"
            )
    by_id = {c["id"]: c for c in claims}
    # C1 recomputed from the run directories: smallest Kp from which on every Kp is < 1 mm
    errs = {}
    for s in QUICK_SPECS:
        if s.group == "kp_sweep":
            errs[s.params["kp"]] = json.loads((out / "runs" / s.name / "metrics.json").read_text())[
                "rms_position_error_m"
            ]
    kps = sorted(errs)
    expect = next((k for i, k in enumerate(kps) if all(errs[j] < 1e-3 for j in kps[i:])), None)
    assert by_id["C1"]["evidence"]["smallest_kp_below_1mm"] == expect
    # C1 crossing: log-log between the bracketing sweep points, recomputed here
    k_cross = by_id["C1"]["measured"]["kp_at_1mm"]
    if expect is not None and expect != kps[0]:
        k0, k1 = kps[kps.index(expect) - 1], expect
        e0, e1 = errs[k0], errs[k1]
        lk = math.log(k0) + math.log(1e-3 / e0) * math.log(k1 / k0) / math.log(e1 / e0)
        assert k_cross == pytest.approx(math.exp(lk), rel=1e-12)
        assert k0 < k_cross <= k1
    else:
        assert k_cross is None
    # C1 is judged on the full run's window (quick sweeps are not indicative)
    assert by_id["C1"]["eval_window_s"] == [2.0, 5.0]
    # C2 ratios from metrics.json, both settings in environment (44)
    m = {
        n: json.loads((out / "runs" / n / "metrics.json").read_text())
        for n in (
            "fig3_nn_position",
            "fig3_nn_position_frozen",
            "c2_pd_impedance",
            "c2_nn_tracking",
            "c2_pd_tracking",
            "c2_frozen_tracking",
        )
    }
    c2 = by_id["C2"]
    key = "rms_position_error_m"
    imp = m["fig3_nn_position"][key] / m["c2_pd_impedance"][key]
    assert c2["measured"]["nn_over_pd_impedance"] == pytest.approx(imp, rel=1e-12)
    key = "rms_position_error_desired_m"
    trk = m["c2_nn_tracking"][key] / m["c2_pd_tracking"][key]
    assert c2["measured"]["nn_over_pd_tracking"] == pytest.approx(trk, rel=1e-12)
    frz = m["c2_nn_tracking"][key] / m["c2_frozen_tracking"][key]
    assert c2["measured"]["nn_over_frozen_tracking"] == pytest.approx(frz, rel=1e-12)
    assert set(c2["threshold"]) == {"nn_over_pd_tracking", "nn_over_pd_impedance"}
    assert set(c2["reported"]) == {"nn_over_frozen_tracking", "nn_over_frozen_impedance"}
    # C3: the one-actuator parts and the frozen-twin comparison are judged
    c3 = by_id["C3"]
    assert c3["op"]["one_actuator.dist_constant.position_ratio"] == "<="
    assert c3["threshold"]["dist_sine.orientation_ratio_over_frozen"] == pytest.approx(1.1)
    # C6 force errors from metrics.json
    f = json.loads((out / "runs" / "fig4_nn_force" / "metrics.json").read_text())
    c6 = by_id["C6"]["measured"]
    assert c6["force_mean_error_N"] == pytest.approx(abs(f["mean_force_N"] - 1.0), abs=1e-12)
    assert c6["force_rms_error_N"] == pytest.approx(f["rms_force_error_N"], abs=1e-12)
    # every claim states its window; headline runs report their first 2 s
    for c in claims:
        w = c["eval_window_s"]
        assert isinstance(w, list) and len(w) == 2 and 0.0 <= w[0] < w[1], c["id"]
    for cid, name in (("C2", "fig2_pd"), ("C6", "fig4_nn_force"), ("C7", "free_to_contact")):
        tr = by_id[cid]["evidence"]["first_2s"][name]
        assert tr["window_s"][0] == 0.0 and tr["max_error_mm"] >= tr["rms_error_mm"] > 0.0
    assert by_id["C6"]["evidence"]["first_2s"]["fig4_nn_force"]["force_overshoot_N"] is not None
    assert by_id["C7"]["evidence"]["first_2s"]["free_to_contact"]["force_overshoot_N"] is None
    # C5: every not-achievable grid point is judged at its scaled amplitude
    c5 = by_id["C5"]
    for name in c5["evidence"]["not achievable at the paper's amplitude (not judged there)"]:
        assert c5["op"][f"{name}_scaled.saturation_events"] == "=="


def test_spatial_section_reports_the_runs_numbers_and_no_claim(quick):
    """The Delta and ankle pairs are in the quick set; the section quotes metrics.json, attached
    to no claim (the Delta: x y tracked [mm], z force-controlled [N]; the ankle: roll tracked
    [mrad], pitch moment-controlled [N m])."""
    out = quick[0]
    md = (out / "report.md").read_text()
    section = md.split("## Beyond the paper: spatial robots", 1)[1].split("\n## ", 1)[0]
    assert "no claim of the paper is attached" in section
    tracked = {
        "delta": lambda mm: 1e3 * math.hypot(mm["rms_error_x_m"], mm["rms_error_y_m"]),
        "ankle": lambda mm: 1e3 * mm["rms_error_roll_rad"],
    }
    for robot, names in (
        ("delta", ("delta_pd_contact", "delta_nn")),
        ("ankle", ("ankle_pd_contact", "ankle_nn")),
    ):
        for n in names:
            mm = json.loads((out / "runs" / n / "metrics.json").read_text())
            assert f"| {n} |" in section and f"| {tracked[robot](mm):.3g} |" in section, n
            assert f"| {mm['rms_force_error_N']:.3g} |" in section, n
    assert "RMS force error on pitch [N m]" in section and "RMS error on roll [mrad]" in section
    assert "NN Λ = [25, 25]" in section or "NN Λ = 25" in section
    claims = json.loads((out / "claims.json").read_text())
    assert "delta_nn" not in json.dumps(claims) and "ankle_nn" not in json.dumps(claims)


def test_claims_table_script_on_the_quick_claims(quick, tmp_path, capsys):
    import importlib.util

    from ccrobot.report.claims.markdown import BEGIN, END

    out = quick[0]
    claims = json.loads((out / "claims.json").read_text())
    path = Path(__file__).resolve().parents[2] / "scripts" / "claims_table.py"
    spec = importlib.util.spec_from_file_location("claims_table_script", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert script.main([str(out)]) == 0
    table = capsys.readouterr().out
    rows = [line for line in table.splitlines() if line.startswith("| C")]
    assert [row.split("|")[1].strip() for row in rows] == [c["id"] for c in claims]
    for row, c in zip(rows, claims, strict=True):
        assert row.rstrip().endswith(f"**{c['verdict']}** |")
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n{BEGIN}\nold\n{END}\n")
    assert script.main([str(out), "--check", str(readme)]) == 1
    assert script.main([str(out), "--write", str(readme)]) == 0
    assert script.main([str(out), "--check", str(readme)]) == 0
    assert table in readme.read_text()
    assert script.main([str(tmp_path / "missing")]) == 2


def test_validator_rejects_inconsistent_claims(quick):
    claims = json.loads((quick[0] / "claims.json").read_text())
    bad = json.loads(json.dumps(claims))
    bad[0]["verdict"] = {"PASS": "FAIL", "FAIL": "PASS", "PARTIAL": "PASS"}[bad[0]["verdict"]]
    with pytest.raises(ClaimsError, match="verdict"):
        validate_claims(bad)
    bad = json.loads(json.dumps(claims))
    del bad[1]["paper_says"]
    with pytest.raises(ClaimsError, match="paper_says"):
        validate_claims(bad)
    bad = json.loads(json.dumps(claims))
    bad[2]["verdict"] = "MAYBE"
    with pytest.raises(ClaimsError):
        validate_claims(bad)


def test_verdict_known_answers():
    assert verdict(0.5, 1.0, "<") == "PASS"
    assert verdict(1.0, 1.0, "<") == "FAIL"
    assert verdict(None, 1.0, "<") == "FAIL"
    assert verdict(400.0, [300.0, 500.0], "in") == "PASS"
    assert verdict({"a": 1.0, "b": 3.0}, {"a": 2.0, "b": 2.0}, "<=") == "PARTIAL"
    assert verdict({"a": 1.0, "b": None}, {"a": 2.0, "b": 2.0}, {"a": "<=", "b": ">="}) == "PARTIAL"
    assert verdict({"a": 3.0}, {"a": 2.0}, "<=") == "FAIL"
    assert verdict({}, {}, "<=") == "FAIL"
    with pytest.raises(ClaimsError):
        verdict({"a": 1.0}, {"b": 1.0}, "<")


# ----------------------------------------------------------------------------- resume and refusal
def test_resume_does_no_work(quick):
    out = quick[0]
    before = json.loads((out / MANIFEST_NAME).read_text())["runs"]
    runs_before = _tree(out / "runs")
    report_before = _tree(out, skip=(MANIFEST_NAME, LOCK_NAME))
    s = reproduce(out, quick=True, workers=2, progress=False)
    assert (s.executed, s.written, s.resumed) == (0, 0, len(QUICK_SPECS))
    assert _tree(out / "runs") == runs_before
    # nothing computed, the same runs and code: the report stands, byte for byte
    assert s.report_kept and _tree(out, skip=(MANIFEST_NAME, LOCK_NAME)) == report_before
    after = json.loads((out / MANIFEST_NAME).read_text())["runs"]
    assert {k: v["completed_unix"] for k, v in after.items()} == {
        k: v["completed_unix"] for k, v in before.items()
    }
    validate_claims(json.loads((out / "claims.json").read_text()))


def test_a_kept_report_needs_every_recorded_output_intact(quick, tmp_path):
    """Resume keeps the report only if its recorded files still have their SHA-256 (an edited
    or deleted report file is rebuilt; the rebuild itself: test_tampered_run_is_recomputed)."""
    from ccrobot.report.reproduce import _outputs_intact

    out = tmp_path / "copy"
    shutil.copytree(quick[0], out, ignore=shutil.ignore_patterns("runs"))
    m = Manifest.open(out, quick=True)
    assert "report.md" in m.data["outputs"] and _outputs_intact(m)
    (out / "report.md").write_text("edited by hand\n")
    assert not _outputs_intact(m)
    shutil.copy(quick[0] / "report.md", out / "report.md")
    assert _outputs_intact(m)
    (out / "claims.json").unlink()
    assert not _outputs_intact(m)


def test_report_key_follows_runs_engine_set_and_source(tmp_path):
    from ccrobot.report.reproduce import report_key

    runs = {s.name: {"config_hash": "h", "status": "complete", "files": {}} for s in QUICK_SPECS}
    src = tmp_path / "src"
    src.mkdir()
    (src / "a.py").write_text("x = 1\n")
    k = report_key(QUICK_SPECS, runs, True, "compiled", src)
    assert k == report_key(QUICK_SPECS, runs, True, "compiled", src)
    runs2 = {**runs, QUICK_SPECS[0].name: {**runs[QUICK_SPECS[0].name], "config_hash": "g"}}
    assert report_key(QUICK_SPECS, runs2, True, "compiled", src) != k
    assert report_key(QUICK_SPECS, runs, True, "numpy", src) != k
    assert report_key(QUICK_SPECS[1:], runs, True, "compiled", src) != k
    (src / "a.py").write_text("x = 2\n")  # the code changed
    assert report_key(QUICK_SPECS, runs, True, "compiled", src) != k
    assert report_key(QUICK_SPECS, runs, True, "compiled") != k  # default: the installed package


def test_tampered_run_is_recomputed(quick, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(quick[0], out)
    victim = "kp_sweep_400"
    (out / "runs" / victim / "metrics.json").write_text("{}\n")
    s = reproduce(out, quick=True, workers=1, progress=False)
    assert (s.executed, s.written, s.resumed) == (1, 1, len(QUICK_SPECS) - 1)
    assert not s.report_kept
    m = Manifest.open(out, quick=True)
    assert m.is_complete(victim, m.runs[victim]["config_hash"], m.runs[victim]["engine"])


def test_refuses_non_empty_directory_without_manifest(tmp_path):
    d = tmp_path / "foreign"
    d.mkdir()
    (d / "notes.txt").write_text("not ours\n")
    before = _tree(d)
    rc, stdout, stderr = _cli("reproduce", "--out", str(d), "--quick", "--workers", "1", "--quiet")
    assert rc == 2
    assert stderr.startswith("error:") and stderr.count("\n") == 1 and "manifest" in stderr
    assert _tree(d) == before
    rc, _, _ = _cli("reproduce", "--out", str(d), "--quick", "--force", "--quiet")
    assert rc == 2 and _tree(d) == before


@pytest.mark.parametrize(
    "args", [("--workers", "0"), ("--workers", "2", "--scheduler", "tcp://127.0.0.1:1")]
)
def test_bad_options_exit_2(tmp_path, args):
    rc, _, stderr = _cli("reproduce", "--out", str(tmp_path / "o"), "--quick", "--quiet", *args)
    assert rc == 2 and stderr.startswith("error:")
    assert not (tmp_path / "o").exists()


def test_second_session_on_a_locked_directory_is_refused(quick, tmp_path):
    from ccrobot.errors import OutputError

    out = tmp_path / "locked"
    shutil.copytree(quick[0], out)
    holder = Manifest.open(out, quick=True)
    holder.lock()
    try:
        with pytest.raises(OutputError, match="another ccrobot reproduce"):
            reproduce(out, quick=True, workers=1, progress=False)
    finally:
        holder.unlock()


def test_unreachable_scheduler_writes_nothing(tmp_path):
    pytest.importorskip(
        "distributed", reason="dask[distributed] is not installed (pip install '.[dev]')"
    )
    from ccrobot.report.tasks import DaskExecutor, SchedulerUnavailable

    out = tmp_path / "never"
    ex = DaskExecutor("tcp://127.0.0.1:1", timeout_s=0.5)
    with pytest.raises(SchedulerUnavailable, match="127.0.0.1:1"):
        reproduce(out, quick=True, executor=ex, specs=_tiny_specs(), progress=False)
    assert not out.exists()


# ----------------------------------------------------------------------------- Dask
@pytest.fixture(scope="module")
def cluster():
    pytest.importorskip(
        "distributed", reason="dask[distributed] is not installed (pip install '.[dev]')"
    )
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as c:
        yield c


def _tiny_specs():
    by_name = {s.name: s for s in QUICK_SPECS}
    return [
        by_name[n].with_overrides({"duration": 0.2, "metrics.eval_start": 0.1})
        for n in ("fig2_pd", "fig3_nn_position", "kp_sweep_400")
    ]


def test_dask_path(cluster, tmp_path):
    out = tmp_path / "dask"
    specs = _tiny_specs()
    s = reproduce(out, quick=True, scheduler=cluster.scheduler_address, specs=specs, progress=False)
    assert (s.executed, s.written, s.duplicates, s.failed) == (3, 3, 0, [])
    assert "Dask" in s.executor
    for spec in specs:
        assert (out / "runs" / spec.name / "COMPLETE").is_file()
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert {k: v["status"] for k, v in manifest["runs"].items()} == dict.fromkeys(
        (sp.name for sp in specs), "complete"
    )
    validate_claims(json.loads((out / "claims.json").read_text()))
    # the workers returned the results; the client wrote them (different processes)
    pids = {v["worker"]["pid"] for v in manifest["runs"].values()}
    import os

    assert os.getpid() not in pids


def test_duplicate_execution_gives_one_record(cluster, tmp_path):
    from ccrobot.report.tasks import DaskExecutor

    spec = _tiny_specs()[0]
    cfg = spec.config()
    task = make_task(spec.name, cfg)
    out = tmp_path / "dup"
    out.mkdir()
    manifest = Manifest.open(out, quick=True)
    sink = RunSink(manifest, {spec.name: cfg}, {spec.name: spec.scenario})
    ex = DaskExecutor(cluster.scheduler_address)
    try:
        payloads = list(ex.run(execute_task, [task, task]))
    finally:
        ex.close()
    assert len(payloads) == 2 and payloads[0]["execution_id"] != payloads[1]["execution_id"]
    statuses = [sink.accept(p) for p in payloads]
    assert sorted(statuses) == ["duplicate", "written"]
    assert (sink.written, sink.duplicates) == (1, 1)
    runs = json.loads((out / MANIFEST_NAME).read_text())["runs"]
    assert list(runs) == [spec.name]
    first = payloads[statuses.index("written")]
    assert runs[spec.name]["execution_id"] == first["execution_id"]
    assert [p.name for p in (out / "runs").iterdir()] == [spec.name]
    prov = json.loads((out / "runs" / spec.name / "provenance.json").read_text())
    assert prov["reproduce"]["execution_id"] == first["execution_id"]


# ----------------------------------------------------------------------------- optional parts
def test_fixed_point_demo_is_used_when_available(monkeypatch):

    from ccrobot.report.document import _fixed_point
    from ccrobot.report.html import Fig, Table

    def draw(fig):
        ax = fig.subplots()
        ax.plot([0, 1], [1, 0])

    import ccrobot.experiments.fixed_point as fp

    monkeypatch.setattr(
        fp,
        "fixed_point_demo",
        lambda quick: {
            "summary": {"iterations": 7, "force_error_N": 1e-9, "verdict": "F -> Fd"},
            "figure": draw,
        },
    )
    blocks = _fixed_point(True)
    assert isinstance(blocks[0], Table) and ["iterations", "7"] in blocks[0].rows
    assert (
        isinstance(blocks[1], Fig)
        and blocks[1].png.startswith(b"\x89PNG")
        and "F -> Fd" in blocks[1].caption
    )


def test_own_workspace_map(robot4):
    import numpy as np

    from ccrobot.report.figures import workspace_map

    pts = np.array([[x, 0.4 + x, np.pi / 2] for x in np.linspace(-0.1, 0.1, 5)])
    fig, summary = workspace_map(robot4, {"x_d": pts}, n_grid=7)
    assert 0.0 < summary["reachable_fraction"] < 1.0
    assert summary["min_condition_number"] >= 1.0
    assert fig.axes


def test_only_selects_runs_by_name_or_group(tmp_path, capsys):
    from ccrobot.report import paper_run_set
    from ccrobot.report.runset import select_runs

    quick = paper_run_set(quick=True)
    picked = select_runs(quick, "fig2_pd, kp_sweep_*,faults")
    names = [s.name for s in picked]
    assert names[0] == "fig2_pd" and {s.group for s in picked} == {"fig2", "kp_sweep", "faults"}
    assert len(names) == 1 + 3 + 4 and names == [s.name for s in quick if s.name in names]
    # a pattern that matches nothing: exit 2 before anything is written, groups listed
    assert main(["reproduce", "--quick", "--only", "fig9_*", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "matches no run" in err and "robustness" in err and not (tmp_path / "r").exists()
