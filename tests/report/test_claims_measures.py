"""Claim measures of issue 13 (fair comparisons): known answers and invariants, no reproduction needed.

The end-to-end checks on a real reproduction are in ``test_reproduce.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ccrobot.experiments.config import load_scenario
from ccrobot.report.claims import ClaimsError, validate_claims
from ccrobot.report.claims.markdown import (
    BEGIN,
    END,
    claims_markdown,
    find_block,
    readme_block,
    replace_block,
)
from ccrobot.report.claims.measures import crossing_kp, transients
from ccrobot.report.runset import ENV_44, IMPEDANCE_45, paper_run_set

ROOT = Path(__file__).resolve().parents[2]
FULL_CLAIMS = ROOT / "tests" / "data" / "reproduce_full" / "claims.json"


# ----------------------------------------------------------------------------- C1
def test_crossing_kp_power_law_is_exact():
    # e = c Kp^-a is a straight line in log-log: the interpolated crossing is exact
    c, a = 0.4, 1.1
    kps = [100.0, 200.0, 400.0, 800.0]
    errs = [c * k**-a for k in kps]
    exact = (c / 1e-3) ** (1 / a)
    assert 200.0 < exact < 400.0
    assert crossing_kp(kps, errs) == pytest.approx(exact, rel=1e-12)


def test_crossing_kp_needs_a_bracket_and_staying_below():
    assert crossing_kp([100.0, 200.0], [2e-3, 1.5e-3]) is None  # never below
    assert crossing_kp([100.0, 200.0], [0.5e-3, 0.4e-3]) is None  # below from the start
    assert crossing_kp([100.0, 200.0, 400.0], [2e-3, 0.9e-3, None]) is None  # missing point
    # dips below, comes back above, then stays below: the last crossing counts
    k = crossing_kp([100.0, 200.0, 300.0, 400.0], [2e-3, 0.9e-3, 1.2e-3, 0.8e-3])
    assert 300.0 < k < 400.0


# ----------------------------------------------------------------------------- transients
class _Outcome:
    def __init__(self, cfg):
        self.config = cfg
        self.metrics = {"eval_window_s": [2.0, 4.0]}


class _Results:
    def __init__(self, name, cfg, log):
        self._o = {name: _Outcome(cfg)}
        self._log = {name: log}

    def __getitem__(self, name):
        return self._o.get(name)

    def log(self, name):
        return self._log.get(name)


def _force_log(t, f):
    n = t.size
    x = np.zeros((n, 3))
    xc = np.zeros((n, 3))
    xc[:, 0] = np.where(t < 1.0, 3e-3, 1e-3)  # 3 mm error for 1 s, then 1 mm
    F = np.zeros((n, 3))
    F[:, 1] = f
    Fd = np.zeros((n, 3))
    Fd[:, 1] = 1.0
    return {"t": t, "x": x, "xc": xc, "F": F, "Fd": Fd}


def test_transients_known_answer():
    t = np.arange(0, 4000) * 1e-3
    # force: 1.3 N overshoot at t = 0.2 s, outside the 5 % band until 1.5 s, inside afterwards
    f = np.where(t < 1.5, 1.0 + 0.3 * np.exp(-((t - 0.2) ** 2) / 1e-3) + 0.2, 1.02)
    f[200] = 1.5  # the peak: overshoot 0.5 N
    cfg = load_scenario("nn_force", {"duration": 4.0})
    R = _Results("run", cfg, _force_log(t, f))
    tr = transients(R, "run")
    assert tr["window_s"] == [0.0, 2.0]
    assert tr["max_error_mm"] == pytest.approx(3.0, abs=1e-9)
    rms = np.sqrt((1000 * 9 + 1001 * 1) / 2001)  # samples in [0, 1) and [1, 2]
    assert tr["rms_error_mm"] == pytest.approx(rms, rel=1e-9)
    assert tr["force_overshoot_N"] == pytest.approx(0.5, abs=1e-12)
    assert tr["force_overshoot_fraction"] == pytest.approx(0.5, abs=1e-12)
    assert tr["force_settling_s"] == pytest.approx(1.5, abs=1e-9)
    assert tr["force_settled"] is True
    # a last sample outside the band: not settled
    f2 = f.copy()
    f2[-1] = 1.2
    tr2 = transients(_Results("run", cfg, _force_log(t, f2)), "run")
    assert tr2["force_settling_s"] is None and tr2["force_settled"] is False
    # no force reference (position mode on every axis): force entries are null
    tr3 = transients(_Results("run", load_scenario("nn_position"), _force_log(t, f)), "run")
    assert tr3["force_overshoot_N"] is None and tr3["force_settling_s"] is None
    assert tr3["max_error_mm"] == pytest.approx(3.0, abs=1e-9)


# ----------------------------------------------------------------------------- run set
@pytest.fixture(scope="module")
def run_sets():
    return {q: {s.name: s for s in paper_run_set(quick=q, budget=False)} for q in (True, False)}


@pytest.mark.parametrize("quick", [True, False])
def test_c2_runs_are_on_equal_terms(run_sets, quick):
    specs = run_sets[quick]
    cfg = {n: specs[n].config() for n in ("c2_pd_tracking", "c2_nn_tracking", "c2_pd_impedance")}
    cfg["fig3"] = specs["fig3_nn_position"].config()
    for name, c in cfg.items():
        for k, v in ENV_44.items():
            assert c[k] == v, (name, k)
        assert c["duration"] == cfg["fig3"]["duration"], name
    for name in ("c2_pd_tracking", "c2_nn_tracking"):
        assert cfg[name]["impedance.enabled"] is False
    for k, v in IMPEDANCE_45.items():
        assert cfg["c2_pd_impedance"][k] == v and cfg["fig3"][k] == v, k
    pd = cfg["c2_pd_impedance"]
    assert (pd["controller.type"], pd["controller.kp"], pd["controller.kv"]) == ("pd", 200.0, 10.0)
    assert pd["controller.force_feedforward"] is False


def test_quick_kp_sweep_uses_the_full_window(run_sets):
    for kp in (200, 400, 800):
        q, f = run_sets[True][f"kp_sweep_{kp}"].config(), run_sets[False][f"kp_sweep_{kp}"].config()
        assert (q["duration"], q["metrics.eval_start"]) == (f["duration"], f["metrics.eval_start"])


def test_scaled_environment_points_are_predicted_achievable(run_sets):
    from ccrobot.report.claims import impedance_achievable
    from ccrobot.report.claims.thresholds import ACHIEVABLE_MARGIN

    specs = run_sets[True]
    scaled = [s for s in specs.values() if s.name.endswith("_scaled")]
    assert scaled, "the quick grid has a not-achievable point (Me 0.9, Be 0, Ke 0)"
    for s in scaled:
        base = specs[s.name.removesuffix("_scaled")]
        ok0, peak0 = impedance_achievable(base.config())
        ok, peak = impedance_achievable(s.config())
        assert not ok0 and ok
        assert s.params["amplitude_scale"] == pytest.approx(1 / (ACHIEVABLE_MARGIN * peak0))
        # the linear prediction is limit / 1.1; the torque grows faster than linearly with the
        # amplitude (pose-dependent inertia), so the scaled point needs less (Me 0.9, Be 0, Ke 0:
        # 1.66x the limit at the paper's amplitude, 0.685x at 0.547 of it)
        assert peak <= 1 / ACHIEVABLE_MARGIN + 1e-9


# ----------------------------------------------------------------------------- FL-PD behind the filter
def test_flpd_tracks_the_impedance_filter_output():
    """With impedance.enabled the FL-PD's error is x_c − x (x_c from filter (45), ≠ x_d), in both engines."""
    from ccrobot.experiments import compiler_available, run

    spec = {s.name: s for s in paper_run_set(quick=True, budget=False)}["c2_pd_impedance"]
    cfg = spec.with_overrides({"duration": 0.3, "metrics.eval_start": 0.1}).config()
    a = run(cfg, engine="numpy")
    la = a.log
    # the filter moves x_c off x_d (the environment pushes back): measured 0.6 mm at 0.3 s
    assert np.max(np.abs(la["xc"][:, :2] - la["xd"][:, :2])) > 1e-4
    np.testing.assert_allclose(la["signal.e"], la["xc"] - la["x"], atol=1e-12)
    if compiler_available()[0]:
        b = run(cfg, engine="compiled")
        np.testing.assert_allclose(b.log["xc"], la["xc"], atol=1e-9)
        np.testing.assert_allclose(b.log["x"], la["x"], atol=1e-9)


# ----------------------------------------------------------------------------- README table
def test_markdown_block_round_trip_and_errors():
    claims = json.loads(FULL_CLAIMS.read_text())
    table = claims_markdown(claims)
    assert table.count("\n") == len(claims) + 2
    for c in claims:
        assert f"| {c['id']} |" in table and f"**{c['verdict']}**" in table
    doc = f"intro\n{BEGIN}\nstale | 1.23 |\n{END}\noutro\n"
    new = replace_block(doc, claims)
    assert new.startswith("intro\n") and new.endswith("\noutro\n")
    assert find_block(new) == readme_block(claims)
    with pytest.raises(ClaimsError, match="exactly one"):
        find_block("no markers here")
    with pytest.raises(ClaimsError):
        find_block(f"{END}\n{BEGIN}")


def test_readme_claims_table_is_generated_from_the_committed_full_run():
    """README.md's block is exactly what scripts/claims_table.py makes of the committed full claims.json."""
    claims = json.loads(FULL_CLAIMS.read_text())
    validate_claims(claims)
    readme = (ROOT / "README.md").read_text()
    assert find_block(readme) == readme_block(claims), (
        "regenerate: python scripts/claims_table.py tests/data/reproduce_full --write README.md"
    )


def test_claims_of_no_runs_are_valid_and_fail():
    """With every run missing (a derived threshold such as C8's has nothing to derive from),
    claims.json still validates and every claim fails: nothing crashes."""
    from ccrobot.report.claims.evaluate import evaluate_claims
    from ccrobot.report.results import Results

    claims = evaluate_claims(Results({}))
    validate_claims(claims)
    assert {c["verdict"] for c in claims} == {"FAIL"}
    c8 = next(c for c in claims if c["id"] == "C8")
    assert c8["threshold"]["ablation_fixed_robust_gain_over_nn"] is None
    # every claim says which of its runs the set lacks, and the reports say "not judged"
    from ccrobot.report.claims.markdown import claims_markdown
    from ccrobot.report.claims.verdicts import verdict_text

    for c in claims:
        assert c["not_run"] and set(c["not_run"]) <= set(c["evidence"]["runs"]), c["id"]
        n = len(c["not_run"])
        assert (
            verdict_text(c) == f"FAIL (not judged: {n} run{'s' if n > 1 else ''} not in this set)"
        )
    assert claims_markdown(claims).count("(not judged: ") == len(claims)


def test_spatial_section_says_what_was_not_run():
    """A pair missing from the set renders one 'not run in this set' line, nothing crashes."""
    from ccrobot.report.document import _spatial
    from ccrobot.report.html import Para
    from ccrobot.report.results import Results
    from ccrobot.report.runset import SPATIAL_PAIRS

    blocks = _spatial(Results({}))
    lines = [b.text for b in blocks if isinstance(b, Para)]
    assert "no claim of the paper is attached" in lines[0]
    for pd, nn in SPATIAL_PAIRS:
        assert f"{pd} vs {nn}: not run in this set." in lines
