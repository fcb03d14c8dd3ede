"""Evaluation: every claim of the table against the runs, as ``claims.json`` entries."""

from __future__ import annotations

import fnmatch
import math
from typing import Any

import numpy as np

from ccrobot.report.claims.table import CLAIMS, ClaimSpec
from ccrobot.report.claims.verdicts import ClaimsError, compare, verdict
from ccrobot.report.results import Results


def _resolve(spec: ClaimSpec, part: str, R: Results) -> tuple[str, Any]:
    for rule in spec.rules:
        if fnmatch.fnmatchcase(part, rule.parts):
            thr = rule.threshold(R) if callable(rule.threshold) else rule.threshold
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


def evaluate_claim(spec: ClaimSpec, R: Results) -> dict[str, Any]:
    """One claims.json entry."""
    measured, evidence = spec.measure(R)
    measured = {k: _clean_number(v) for k, v in measured.items()}
    ops, thresholds = {}, {}
    for part in measured:
        ops[part], thresholds[part] = _resolve(spec, part, R)
    part_verdicts = {
        k: ("PASS" if compare(measured[k], thresholds[k], ops[k]) else "FAIL") for k in measured
    }
    return {
        "id": spec.id,
        "claim": spec.claim,
        "paper_says": spec.paper_says,
        "measured": measured,
        "metric": spec.metric,
        "threshold": _clean_number(thresholds),
        "op": ops,
        "verdict": verdict(measured, thresholds, ops),
        "part_verdicts": part_verdicts,
        "evidence": _clean_number(evidence),
    }


def evaluate_claims(R: Results) -> list[dict[str, Any]]:
    """Every claim of :data:`CLAIMS` against the runs."""
    return [evaluate_claim(spec, R) for spec in CLAIMS]
