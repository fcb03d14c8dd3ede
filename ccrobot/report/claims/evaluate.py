"""Evaluation: every claim of the table against the runs, as ``claims.json`` entries.

A measured part whose rule has ``op = None`` is *reported*: it stays in ``measured``
but has no threshold, op or part verdict and does not enter the verdict.
Every entry states ``eval_window_s: [start, end]``: the measure's own
``evidence["eval_window_s"]`` when it sets one, else the window of the runs it
names in ``evidence["runs"]`` (the most common one; ``evidence["eval_window_s_by_run"]``
lists every run's when they differ). ``not_run`` lists the runs the claim names that the
run set does not contain (``reproduce --only``): their parts are unmeasured and fail, and
the report says so next to the verdict (:func:`~ccrobot.report.claims.verdicts.verdict_text`).
"""

from __future__ import annotations

import fnmatch
import math
from typing import Any

import numpy as np

from ccrobot.report.claims.measures import NOT_IN_SET
from ccrobot.report.claims.table import CLAIMS, ClaimSpec
from ccrobot.report.claims.verdicts import ClaimsError, compare, verdict
from ccrobot.report.results import Results


def _resolve(spec: ClaimSpec, part: str, R: Results) -> tuple[str, Any]:
    for rule in spec.rules:
        if fnmatch.fnmatchcase(part, rule.parts):
            if rule.op is None:
                return None, None
            thr = rule.threshold
            if callable(thr):
                thr = _clean_number(thr(R, part) if rule.per_part else thr(R))
            return rule.op, thr
    raise ClaimsError(f"claim {spec.id}: no rule for measured part {part!r}")


def _clean_number(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, dict):
        return {str(k): _clean_number(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean_number(x) for x in v]
    return v


def _window(evidence: dict[str, Any], R: Results) -> list[float] | None:
    if evidence.get("eval_window_s") is not None:
        return [float(x) for x in evidence["eval_window_s"]]
    by_run = {}
    for name in evidence.get("runs") or {}:
        o = R[name]
        w = (o.metrics or {}).get("eval_window_s") if o is not None else None
        if w is not None:
            by_run[name] = [float(x) for x in w]
    if not by_run:
        return None
    windows = [tuple(w) for w in by_run.values()]
    common = max(set(windows), key=windows.count)
    if len(set(windows)) > 1:
        evidence["eval_window_s_by_run"] = by_run
    return list(common)


def evaluate_claim(spec: ClaimSpec, R: Results) -> dict[str, Any]:
    """One claims.json entry."""
    measured, evidence = spec.measure(R)
    measured = {k: _clean_number(v) for k, v in measured.items()}
    ops, thresholds = {}, {}
    for part in measured:
        op, thr = _resolve(spec, part, R)
        if op is not None:
            ops[part], thresholds[part] = op, thr
    part_verdicts = {
        k: ("PASS" if compare(measured[k], thresholds[k], ops[k]) else "FAIL") for k in ops
    }
    window = _window(evidence, R)
    not_run = [n for n, st in (evidence.get("runs") or {}).items() if st == NOT_IN_SET]
    return {
        "id": spec.id,
        "claim": spec.claim,
        "paper_says": spec.paper_says,
        "measured": measured,
        "metric": spec.metric,
        "threshold": _clean_number(thresholds),
        "op": ops,
        "verdict": verdict({k: measured[k] for k in ops}, thresholds, ops),
        "part_verdicts": part_verdicts,
        "reported": [k for k in measured if k not in ops],
        "eval_window_s": window,
        "not_run": not_run,
        "evidence": _clean_number(evidence),
    }


def evaluate_claims(R: Results) -> list[dict[str, Any]]:
    """Every claim of :data:`CLAIMS` against the runs."""
    return [evaluate_claim(spec, R) for spec in CLAIMS]
