"""The paper's claims, measured: one table of definitions, mechanical verdicts.

Every claim is a row of :data:`CLAIMS` (:mod:`~ccrobot.report.claims.table`): its
text (with the rule), what the paper says, the metric, a *measure* function
(:mod:`~ccrobot.report.claims.measures`) that turns the runs into named numbers
(``measured``, one entry per judged part) plus evidence, and rules
``(part pattern, op, threshold)``. The thresholds are fixed in
:mod:`~ccrobot.report.claims.thresholds` before any run. :func:`verdict`
(:mod:`~ccrobot.report.claims.verdicts`) compares every part with its threshold:

* ``PASS`` – every part meets its threshold;
* ``PARTIAL`` – some parts do, some do not;
* ``FAIL`` – no part does (or nothing could be measured; a missing
  measurement, e.g. a diverged or failed run, fails its part).

:func:`evaluate_claims` (:mod:`~ccrobot.report.claims.evaluate`) applies the
table to the runs. The output (``claims.json``) is a list of
:data:`CLAIM_SCHEMA` objects; :func:`validate_claims`
(:mod:`~ccrobot.report.claims.schema`) checks it. Whether an impedance is
achievable at all (claim C5) is :mod:`~ccrobot.report.claims.achievability`.
"""

from ccrobot.report.claims.achievability import impedance_achievable
from ccrobot.report.claims.evaluate import evaluate_claim, evaluate_claims
from ccrobot.report.claims.measures import (
    Measure,
    kp_band,
    kp_range,
    measure_c1,
    measure_c2,
    measure_c3,
    measure_c4,
    measure_c5,
    measure_c6,
    measure_c7,
    measure_c8,
    measure_c9,
)
from ccrobot.report.claims.schema import CLAIM_SCHEMA, CLAIMS_SCHEMA, schema_errors, validate_claims
from ccrobot.report.claims.table import CLAIMS, ClaimSpec, Rule
from ccrobot.report.claims.thresholds import (
    BOUNDED_FRACTION,
    BOUNDED_MM,
    FORCE_TOLERANCE_N,
    ONE_MM,
    PAPER_AMPLITUDE_M,
    PAPER_AMPLITUDE_RAD,
    PAPER_KP,
    ROBUST_RATIO,
    START_BAND,
    START_WINDOW_S,
    TRACK_FRACTION,
    TRACK_MM,
    TRACK_MRAD,
)
from ccrobot.report.claims.verdicts import OPS, VERDICTS, ClaimsError, Number, compare, verdict

__all__ = [
    "BOUNDED_FRACTION",
    "BOUNDED_MM",
    "CLAIMS",
    "CLAIMS_SCHEMA",
    "CLAIM_SCHEMA",
    "ClaimSpec",
    "ClaimsError",
    "FORCE_TOLERANCE_N",
    "Measure",
    "Number",
    "ONE_MM",
    "OPS",
    "PAPER_AMPLITUDE_M",
    "PAPER_AMPLITUDE_RAD",
    "PAPER_KP",
    "ROBUST_RATIO",
    "Rule",
    "START_BAND",
    "START_WINDOW_S",
    "TRACK_FRACTION",
    "TRACK_MM",
    "TRACK_MRAD",
    "VERDICTS",
    "compare",
    "evaluate_claim",
    "evaluate_claims",
    "impedance_achievable",
    "kp_band",
    "kp_range",
    "measure_c1",
    "measure_c2",
    "measure_c3",
    "measure_c4",
    "measure_c5",
    "measure_c6",
    "measure_c7",
    "measure_c8",
    "measure_c9",
    "schema_errors",
    "validate_claims",
    "verdict",
]
