"""Reliability (issue 8, section 3): determinism, no pickle, escaped reports, loopback-only
servers, bounded long runs.

Related tests elsewhere:

* kill/resume of ``ccrobot reproduce``: ``tests/report/test_kill_resume.py``;
* a Dask sweep with a killed worker: ``tests/report/test_dask_sweep.py``;
* the meshcat viewer listens on 127.0.0.1 only (HTTP and ZMQ, checked against the
  OS's socket table): ``tests/viz/test_animate.py::test_live_viewer_binds_loopback_only``
  — here only a source scan that no other module opens a server.
"""

from __future__ import annotations

import ast
import html
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ccrobot
from ccrobot.errors import CcrobotError, ConfigError
from ccrobot.experiments.build import robots_for
from ccrobot.experiments.config import load_scenario, parse_set_options
from ccrobot.experiments.runner import load_run, run_scenario, write_run

#: The NN runs never command beyond the effort limit (measured max |τ_cmd| 6.07 and 9.78 of 10 N m).
TAU_CMD_BOUND = 1.0

PKG = Path(ccrobot.__file__).resolve().parent
REPO = PKG.parent
SOURCES = sorted(PKG.rglob("*.py"))

XSS = "<script>alert(1)</script>"
ATTR = '"onload=alert(1)'
#: A run name with markup (a run name is a file name: no '/').
EVIL_NAME = 'evil"onload=alert(1)<img src=x onerror=alert(1)>'
#: A Markdown link injection.
MD_LINK = "[x](javascript:alert(1))"


def _log(d: Path) -> dict[str, np.ndarray]:
    with np.load(d / "log.npz", allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


# ----------------------------------------------------------------------------- determinism
NOISY = {"seed": 7, "sensors.position_noise_std": 1e-5, "duration": 0.3}


@pytest.fixture(scope="module")
def noisy_runs(tmp_path_factory):
    """The same noisy scenario in this process and in a fresh ``ccrobot run``; seed 8 too."""
    base = tmp_path_factory.mktemp("determinism")
    dirs = {}
    for tag, seed in (("a", 7), ("other_seed", 8)):
        cfg = load_scenario("nn_position", {**NOISY, "seed": seed})
        dirs[tag] = write_run(run_scenario(cfg), base / tag)
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])),
    )
    env["PYTHONHASHSEED"] = "12345"  # a different hash seed than this process (most likely)
    cmd = [sys.executable, "-m", "ccrobot.cli", "run", "nn_position", "--engine", "numpy"]
    cmd += ["--set", "seed=7", "--set", "sensors.position_noise_std=1e-5", "--duration", "0.3"]
    cmd += ["--out", str(base / "b"), "--quiet"]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    dirs["b"] = base / "b"
    return dirs


def test_same_seed_gives_bit_identical_logs(noisy_runs):
    a, b = _log(noisy_runs["a"]), _log(noisy_runs["b"])
    # same resolved config (the hash covers every value and the code fingerprint)
    assert (noisy_runs["a"] / "COMPLETE").read_text() == (noisy_runs["b"] / "COMPLETE").read_text()
    assert sorted(a) == sorted(b) and len(a) >= 12
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, k
        assert a[k].tobytes() == b[k].tobytes(), f"{k} differs between two runs with seed 7"
    assert a["t"].size == 300


def test_different_seeds_differ(noisy_runs):
    a, c = _log(noisy_runs["a"]), _log(noisy_runs["other_seed"])
    assert np.array_equal(a["t"], c["t"]) and np.array_equal(a["xd"], c["xd"])
    for k in ("x", "q", "tau_applied", "signal.z_norm"):
        assert not np.array_equal(a[k], c[k]), k
    # the difference is the 10 µm noise, not a different run
    assert 0 < np.max(np.abs(a["x"] - c["x"])) < 1e-3


# ----------------------------------------------------------------------------- no pickle
_PICKLE_MODULES = {
    "pickle",
    "cPickle",
    "_pickle",
    "dill",
    "cloudpickle",
    "joblib",
    "shelve",
    "marshal",
}


def _pickle_uses(text: str, label: str) -> list[str]:
    """Pickle imports/calls and ``np.load`` without ``allow_pickle=False`` in ``text``."""
    bad = []
    for node in ast.walk(ast.parse(text, label)):
        where = f"{label}:{getattr(node, 'lineno', '?')}"
        if isinstance(node, ast.Import):
            bad += [
                f"{where}: import {a.name}"
                for a in node.names
                if a.name.split(".")[0] in _PICKLE_MODULES
            ]
        elif (
            isinstance(node, ast.ImportFrom)
            and (node.module or "").split(".")[0] in _PICKLE_MODULES
        ):
            bad.append(f"{where}: from {node.module} import")
        elif isinstance(node, ast.Call):
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", "")
            owner = (
                fn.value.id
                if isinstance(fn, ast.Attribute) and isinstance(fn.value, ast.Name)
                else ""
            )
            kw = {k.arg: k.value for k in node.keywords}
            ap = kw.get("allow_pickle")
            if ap is not None and not (isinstance(ap, ast.Constant) and ap.value is False):
                bad.append(f"{where}: allow_pickle={ast.unparse(ap)}")
            if name == "load" and owner in ("np", "numpy"):
                if not (isinstance(ap, ast.Constant) and ap.value is False):
                    bad.append(f"{where}: {ast.unparse(node)[:80]} without allow_pickle=False")
            if name in ("read_pickle", "to_pickle") or (owner == "torch" and name == "load"):
                bad.append(f"{where}: {owner}.{name}")
            if name in ("load", "loads", "Unpickler") and owner in _PICKLE_MODULES:
                bad.append(f"{where}: {owner}.{name}")
    return bad


def test_no_pickle_anywhere_in_the_package():
    assert len(SOURCES) > 40
    bad = [
        b
        for p in SOURCES
        for b in _pickle_uses(p.read_text(encoding="utf-8"), str(p.relative_to(REPO)))
    ]
    assert not bad, "\n".join(bad)
    text = "\n".join(p.read_text(encoding="utf-8") for p in SOURCES)
    for s in ("allow_pickle=True", "pickle.load", "pickle.loads", "np.load(z", "read_pickle"):
        assert s not in text, s
    # every np.load in the package says allow_pickle=False
    loads = re.findall(r"np\.load\([^)]*\)", text)
    assert loads and all("allow_pickle=False" in c for c in loads), loads


def test_the_scanner_finds_pickle():
    probe = (
        "import pickle\nimport numpy as np\nnp.load('a')\nnp.load('b', allow_pickle=True)\n"
        "pickle.loads(b'')\nnp.load('c', allow_pickle=False)\nfrom joblib import load\n"
    )
    bad = _pickle_uses(probe, "probe.py")
    assert len(bad) == 6, bad  # import, np.load x2 (+ allow_pickle=True), pickle.loads, joblib
    assert not any(":6:" in b for b in bad)


def test_a_pickled_log_is_refused_without_unpickling(noisy_runs, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(noisy_runs["a"], d)
    sentinel = tmp_path / "pwned"

    class Boom:
        def __reduce__(self):
            return (Path.touch, (sentinel,))

    log = _log(d)
    log["evil"] = np.array([Boom()], dtype=object)
    np.savez(d / "log.npz", **log)  # pickles the object array
    with pytest.raises(CcrobotError, match="cannot read the run"):
        load_run(d)
    assert not sentinel.exists()


# ----------------------------------------------------------------------------- escaping
def test_html_renderer_escapes_every_string():
    from ccrobot.report.html import (
        Code,
        Document,
        Fig,
        Link,
        Para,
        Section,
        Table,
        to_html,
        to_markdown,
    )

    png = b"\x89PNG\r\n\x1a\n"
    doc = Document(
        f"title {XSS}{ATTR}",
        [
            Section(
                f"section {XSS}",
                [
                    Para(f"para {XSS} {ATTR} [click](javascript:alert(1))"),
                    Code(f"code {XSS}"),
                    Table(
                        [f"h{XSS}", "verdict"],
                        [[f"cell{ATTR}", "PASS"], [Link(f"l{XSS}", "runs/x.html"), f"{ATTR}>"]],
                        1,
                    ),
                    Fig(f"fig{ATTR}", f"caption {XSS}", png),
                ],
            )
        ],
    )
    page = to_html(doc)
    assert XSS not in page and ATTR not in page and "<script" not in page.lower()
    assert "onload=" not in page.replace("&quot;onload=", "")  # only inside escaped text
    assert page.count(html.escape(XSS)) == 8  # title twice, section, para, code, th, link, caption
    md = to_markdown(doc)
    prose = re.sub(r"^(`{3,}).*?^\1", "", md, flags=re.S | re.M)  # code fences show text as is
    assert "```" in md and "<" not in prose.replace("&lt;", "")
    assert "](javascript:" not in md and "[click]\\(javascript:" in md  # no link injection
    for href in ("javascript:alert(1)", "https://evil.example/x", "/etc/passwd", "../up.html"):
        with pytest.raises(ConfigError):
            Link("x", href)


@pytest.fixture(scope="module")
def evil_report(tmp_path_factory):
    """``reproduce`` with a user description (``--set``), a note and a run name carrying markup."""
    from ccrobot.report import paper_run_set, reproduce
    from ccrobot.report.runset import RunSpec

    out = tmp_path_factory.mktemp("evil") / "results"
    ov = parse_set_options(
        [f"description={XSS}{ATTR}{MD_LINK}", "duration=0.1", "metrics.eval_start=0.05"]
    )
    fig2 = {s.name: s for s in paper_run_set(quick=True)}["fig2_pd"]
    specs = [
        fig2.with_overrides(ov, note=f"note {XSS}{ATTR}"),
        RunSpec(EVIL_NAME, "pd", tuple(ov.items()), "kp_sweep", params={"kp": 200.0}),
    ]
    s = reproduce(out, quick=True, workers=1, specs=specs, progress=False)
    assert s.written == 2 and not s.failed
    return out


def test_reproduce_report_escapes_user_strings(evil_report):
    page = (evil_report / "report.html").read_text()
    for raw in (XSS, ATTR, EVIL_NAME, "<img src=x"):
        assert raw not in page, raw
    assert html.escape(f"description={XSS}{ATTR}{MD_LINK}") in page  # shown, escaped
    assert html.escape(EVIL_NAME) in page
    assert "<script" not in page.lower()
    md = (evil_report / "report.md").read_text()
    for raw in (XSS, EVIL_NAME, "<img src=x", MD_LINK):
        assert raw not in md, raw
    # the run name survives as a directory with its record
    assert (evil_report / "runs" / EVIL_NAME / "COMPLETE").is_file()


def test_animation_page_escapes_the_run_name(evil_report, tmp_path):
    from ccrobot.viz.animate import write_html

    page = write_html(evil_report / "runs" / EVIL_NAME, tmp_path / "a.html", fps=10).read_text()
    markup = re.sub(r"<script\b.*?</script>", "", page, flags=re.S | re.I)  # text outside scripts
    assert EVIL_NAME not in markup and "<img" not in markup
    assert html.escape(EVIL_NAME) in markup
    # the name also sits in the scene JSON: inert data that cannot end its <script> block
    scene = re.search(
        r'<script type="application/json" id="ccrobot-scene">(.*?)</script>', page, re.S
    )
    assert scene and "</" not in scene.group(1) and "<!--" not in scene.group(1)
    assert json.loads(scene.group(1))["scenario"] == EVIL_NAME


def test_comparison_table_escapes_run_names(evil_report):
    from ccrobot.viz.compare import metrics_table

    runs = [load_run(evil_report / "runs" / n) for n in ("fig2_pd", EVIL_NAME)]
    table = metrics_table(runs, ["fig2_pd", EVIL_NAME])
    assert "<img" not in table and EVIL_NAME not in table


# ----------------------------------------------------------------------------- servers
_SERVER = re.compile(
    r"\.listen\(|socket\.socket\(|\.bind\(\s*[(\"']|create_server|HTTPServer|serve_forever|"
    r"LocalCluster\(|Scheduler\(|0\.0\.0\.0|websockets\.serve|zmq\.(?:REP|PUB|ROUTER)"
)


def test_no_other_module_opens_a_server():
    """Only ccrobot.viz.animate serves (127.0.0.1, tested in tests/viz/test_animate.py)."""
    allowed = {PKG / "viz" / "animate.py"}
    hits = []
    for p in SOURCES:
        if p in allowed:
            continue
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if _SERVER.search(line.split("#")[0]):
                hits.append(f"{p.relative_to(REPO)}:{i}: {line.strip()}")
    assert not hits, "\n".join(hits)
    # meshcat.Visualizer() without window= or zmq_url= would start meshcat's own server
    # (HTTP on every interface); the package never calls it that way
    calls = []
    for p in SOURCES:
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "Visualizer":
                kw = {k.arg: ast.unparse(k.value) for k in node.keywords}
                calls.append((p.name, kw))
                assert "window" in kw or kw.get("zmq_url", "None").startswith("self."), (p, kw)
    assert len(calls) == 2, calls
    text = (PKG / "viz" / "animate.py").read_text(encoding="utf-8")
    assert 'LOOPBACK = "127.0.0.1"' in text and "address=self.address" in text


# ----------------------------------------------------------------------------- bounded long runs
def _bounded(scenario: str, duration: float) -> dict[str, float]:
    """Run ``scenario`` for ``duration`` (default engine) and check it stays bounded; returns the numbers."""
    from ccrobot.experiments import run

    cfg = load_scenario(scenario, {"duration": duration})
    res = run(cfg)
    m, log = res.metrics, res.log
    assert not res.diverged and res.error is None, res.error
    assert m["simulated_s"] == pytest.approx(duration)
    assert m["max_constraint_residual_m"] <= 1e-9
    assert float(np.max(log["residual"])) <= 1e-9
    limit = robots_for(cfg).effort_limit
    assert np.all(limit > 0)
    for k in ("tau_applied", "tau_cmd", "x", "xdot", "q", "signal.z_norm", "F"):
        assert np.all(np.isfinite(log[k])), k
    # the controller's command itself stays bounded (the applied torque is clipped by construction)
    assert float(np.max(np.abs(log["tau_cmd"]))) <= TAU_CMD_BOUND * float(np.max(limit))
    z = log["signal.z_norm"]
    n = z.size
    z_first, z_last = float(np.max(z[: n // 2])), float(np.max(z[n // 2 :]))
    out = {
        "z_max": float(np.max(z)),
        "z_first_half": z_first,
        "z_second_half": z_last,
        "max_torque_Nm": float(m["max_torque_Nm"]),
        "torque_limit_Nm": float(np.min(limit)),
        "saturation_events": int(m["saturation_events"]),
        "max_residual_m": float(m["max_constraint_residual_m"]),
        "rms_position_error_m": float(m["rms_position_error_m"]),
        "max_position_error_m": float(m["max_position_error_m"]),
        "max_actuation_condition": float(m["max_actuation_condition"]),
        "wall_s": float(m["wall_time_s"]),
    }
    return out


#: Bounds (measured values in the comments, numpy engine).
BOUNDS = {
    # scenario: (weight norm ||Z||_F bound, position error bound [m])
    "nn_position": (20.0, 0.01),
    "nn_force": (20.0, 0.01),
}


def _check_bounds(scenario: str, r: dict[str, float], long: bool) -> None:
    z_bound, e_bound = BOUNDS[scenario]
    assert r["z_max"] < z_bound, r
    assert r["saturation_events"] == 0, r
    assert r["max_position_error_m"] < e_bound, r
    assert r["max_actuation_condition"] < 100, r
    if long:  # no drift: the second half's weights are no larger than the first half's by much
        assert r["z_second_half"] <= 1.5 * r["z_first_half"], r


@pytest.mark.parametrize("scenario", ["nn_position", "nn_force"])
def test_5s_runs_stay_bounded(scenario):
    # measured (5 s): nn_position ||Z|| 4.52, max |tau| 6.07 N m, residual 1.3e-12 m, max error 4.4 mm;
    # nn_force ||Z|| 5.63, max |tau| 9.78 N m, residual 1.3e-12 m, max error 3.9 mm, mean F_y 0.998 N
    _check_bounds(scenario, _bounded(scenario, 5.0), long=False)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["nn_position", "nn_force"])
def test_60s_runs_stay_bounded(scenario):
    # measured (60 s, numpy engine, ~52 s wall each): nn_position ||Z|| max 6.31 (halves 6.27 / 6.31,
    # final 6.25), max |tau| 6.07 N m of 10, 0 saturations, residual 1.3e-12 m, RMS error 1.37 mm
    # (max 4.4 mm); nn_force ||Z|| max 5.63 (final 5.41), max |tau| 9.78 N m, 0 saturations,
    # residual 1.3e-12 m, RMS error 1.08 mm, mean F_y 0.9992 N (RMS force error 0.029 N)
    r = _bounded(scenario, 60.0)
    _check_bounds(scenario, r, long=True)
    print(f"\n{scenario} 60 s: {r}")
