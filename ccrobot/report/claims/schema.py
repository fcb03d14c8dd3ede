"""The ``claims.json`` schema (:data:`CLAIMS_SCHEMA`) and :func:`validate_claims`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ccrobot.report.claims.verdicts import OPS, VERDICTS, ClaimsError, compare, verdict

_NUM_OR_NULL = {"type": ["number", "null"]}
CLAIM_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": [
        "id",
        "claim",
        "paper_says",
        "measured",
        "metric",
        "threshold",
        "op",
        "verdict",
        "evidence",
        "eval_window_s",
    ],
    "properties": {
        "id": {"type": "string", "pattern": r"^C[0-9]+$"},
        "claim": {"type": "string", "minLength": 1},
        "paper_says": {"type": "string", "minLength": 1},
        "metric": {"type": "string", "minLength": 1},
        "measured": {"type": "object", "additionalProperties": _NUM_OR_NULL},
        "threshold": {
            "type": "object",
            "additionalProperties": {
                "type": ["number", "array", "null"],
                "items": {"type": "number"},
                "minItems": 2,
                "maxItems": 2,
            },
        },
        "op": {"type": "object", "additionalProperties": {"type": "string", "enum": list(OPS)}},
        "verdict": {"type": "string", "enum": list(VERDICTS)},
        "part_verdicts": {
            "type": "object",
            "additionalProperties": {"type": "string", "enum": ["PASS", "FAIL"]},
        },
        "reported": {"type": "array", "items": {"type": "string"}},
        "not_run": {"type": "array", "items": {"type": "string"}},
        "eval_window_s": {
            "type": ["array", "null"],
            "items": {"type": "number"},
            "minItems": 2,
            "maxItems": 2,
        },
        "evidence": {"type": "object"},
    },
}
CLAIMS_SCHEMA: dict[str, Any] = {"type": "array", "minItems": 1, "items": CLAIM_SCHEMA}

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "number": lambda v: (
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ),
    "null": lambda v: v is None,
    "boolean": lambda v: isinstance(v, bool),
}


def schema_errors(instance: Any, schema: Mapping[str, Any], path: str = "$") -> list[str]:
    """Errors of ``instance`` against a JSON-Schema subset (type, required, properties,
    additionalProperties, items, enum, pattern, minLength, minItems, maxItems)."""
    import re

    errs: list[str] = []
    types = schema.get("type")
    if types is not None:
        tl = [types] if isinstance(types, str) else list(types)
        if not any(_TYPES[t](instance) for t in tl):
            return [
                f"{path}: expected {' or '.join(tl)}, got {type(instance).__name__} {instance!r:.60}"
            ]
    if "enum" in schema and instance not in schema["enum"]:
        errs.append(f"{path}: {instance!r} not one of {schema['enum']}")
    if isinstance(instance, str):
        if len(instance) < schema.get("minLength", 0):
            errs.append(f"{path}: shorter than {schema['minLength']}")
        if "pattern" in schema and not re.search(schema["pattern"], instance):
            errs.append(f"{path}: {instance!r} does not match {schema['pattern']}")
    if isinstance(instance, list):
        if len(instance) < schema.get("minItems", 0):
            errs.append(f"{path}: fewer than {schema['minItems']} items")
        if "maxItems" in schema and len(instance) > schema["maxItems"]:
            errs.append(f"{path}: more than {schema['maxItems']} items")
        if "items" in schema:
            for i, v in enumerate(instance):
                errs += schema_errors(v, schema["items"], f"{path}[{i}]")
    if isinstance(instance, dict):
        for k in schema.get("required", []):
            if k not in instance:
                errs.append(f"{path}: missing {k!r}")
        props = schema.get("properties", {})
        for k, v in instance.items():
            if k in props:
                errs += schema_errors(v, props[k], f"{path}.{k}")
            elif "additionalProperties" in schema:
                errs += schema_errors(v, schema["additionalProperties"], f"{path}.{k}")
    return errs


def validate_claims(claims: Any) -> None:
    """Check a claims.json document against :data:`CLAIMS_SCHEMA` and its own consistency.

    Beyond the schema: ``threshold`` and ``op`` have the same parts, the
    judged ones; every other part of ``measured`` is listed in ``reported``
    (measured, not judged); ids are unique; and every ``verdict`` (and part
    verdict) is what :func:`verdict` gives for the judged numbers.

    Raises:
        ClaimsError: listing every problem found.
    """
    errs = schema_errors(claims, CLAIMS_SCHEMA)
    if not errs:
        ids = [c["id"] for c in claims]
        if len(set(ids)) != len(ids):
            errs.append(f"$: duplicate claim ids {ids}")
        for i, c in enumerate(claims):
            m_all, t, o = c["measured"], c["threshold"], c["op"]
            reported = set(c.get("reported") or [])
            if set(t) != set(o) or set(t) | reported != set(m_all) or set(t) & reported:
                errs.append(
                    f"$[{i}] ({c['id']}): threshold and op parts must be the measured parts not reported"
                )
                continue
            m = {k: m_all[k] for k in t}
            for k in m:
                if o[k] == "in" and not isinstance(t[k], list):
                    errs.append(f"$[{i}].threshold.{k}: op 'in' needs [lo, hi]")
                if t[k] is None:  # a threshold derived from a run that is missing: the part fails
                    continue
                if o[k] != "in" and isinstance(t[k], list):
                    errs.append(f"$[{i}].threshold.{k}: op {o[k]!r} needs a number")
            if errs:
                continue
            expect = verdict(m, t, o)
            if c["verdict"] != expect:
                errs.append(
                    f"$[{i}] ({c['id']}): verdict {c['verdict']} but the numbers give {expect}"
                )
            for k, pv in (c.get("part_verdicts") or {}).items():
                if k not in m or pv != ("PASS" if compare(m[k], t[k], o[k]) else "FAIL"):
                    errs.append(f"$[{i}].part_verdicts.{k}: {pv} inconsistent")
    if errs:
        raise ClaimsError(
            "claims.json is invalid: "
            + "; ".join(errs[:20])
            + (f" (+{len(errs) - 20} more)" if len(errs) > 20 else "")
        )
