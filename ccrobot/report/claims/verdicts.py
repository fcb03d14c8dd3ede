"""Mechanical verdicts: :func:`verdict` compares every measured part with its threshold.

* ``PASS`` – every part meets its threshold;
* ``PARTIAL`` – some parts do, some do not;
* ``FAIL`` – no part does (or nothing could be measured; a missing
  measurement, e.g. a diverged or failed run, fails its part).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ccrobot.errors import CcrobotError

VERDICTS = ("PASS", "FAIL", "PARTIAL")
OPS = ("<", "<=", ">", ">=", "==", "in")

Number = float | None


class ClaimsError(CcrobotError, ValueError):
    """claims.json does not follow :data:`CLAIM_SCHEMA`, or a claim definition is inconsistent."""


def compare(measured: Number, threshold: Any, op: str) -> bool:
    """``measured op threshold``; ``None`` (not measured, or a threshold derived from a missing
    measurement) never passes. ``in``: closed interval ``[lo, hi]``."""
    if op not in OPS:
        raise ClaimsError(f"op {op!r} is not one of {', '.join(OPS)}")
    if measured is None or (isinstance(measured, float) and not math.isfinite(measured)):
        return False
    if threshold is None or (isinstance(threshold, float) and not math.isfinite(threshold)):
        return False  # a threshold derived from a missing measurement
    m = float(measured)
    if op == "in":
        lo, hi = threshold
        return float(lo) <= m <= float(hi)
    t = float(threshold)
    return {"<": m < t, "<=": m <= t, ">": m > t, ">=": m >= t, "==": m == t}[op]


def verdict(
    measured: Number | Mapping[str, Number], threshold: Any, op: str | Mapping[str, str]
) -> str:
    """PASS / PARTIAL / FAIL from numbers and thresholds (see the module docstring).

    Args:
        measured: One number, or part name → number (``None`` = not measured).
        threshold: One threshold, or part name → threshold (same keys).
        op: One operator for all parts, or part name → operator.

    Returns:
        ``"PASS"`` if every part passes, ``"PARTIAL"`` if some do, else ``"FAIL"``
        (also for no parts at all).
    """
    if not isinstance(measured, Mapping):
        if isinstance(op, Mapping):
            raise ClaimsError("a single measured value needs a single op")
        return "PASS" if compare(measured, threshold, op) else "FAIL"
    if not isinstance(threshold, Mapping) or set(threshold) != set(measured):
        raise ClaimsError(
            f"threshold parts {sorted(threshold) if isinstance(threshold, Mapping) else threshold!r} do not match measured parts {sorted(measured)}"
        )
    ok = [
        compare(measured[k], threshold[k], op[k] if isinstance(op, Mapping) else op)
        for k in measured
    ]
    if ok and all(ok):
        return "PASS"
    return "PARTIAL" if any(ok) else "FAIL"


def not_judged_note(c: Mapping[str, Any]) -> str:
    """``" (not judged: k runs not in this set)"`` when the set lacks runs the claim needs, else ``""``."""
    n = len(c.get("not_run") or [])
    return f" (not judged: {n} run{'s' if n != 1 else ''} not in this set)" if n else ""


def verdict_text(c: Mapping[str, Any]) -> str:
    """The verdict as reports print it: e.g. ``FAIL (not judged: 2 runs not in this set)``."""
    return c["verdict"] + not_judged_note(c)
