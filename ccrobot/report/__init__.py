"""Reproduction of the paper: run set, tasks, manifest, claims, figures, HTML/Markdown report.

Quick start::

    from ccrobot.report import reproduce
    summary = reproduce("results", quick=True, workers=2)
    for c in summary.claims:
        print(c["id"], c["verdict"])
"""

from ccrobot.report.claims import CLAIMS, CLAIMS_SCHEMA, evaluate_claims, validate_claims, verdict
from ccrobot.report.manifest import Manifest, RunSink
from ccrobot.report.reproduce import ReproduceSummary, reproduce
from ccrobot.report.runset import RunSpec, paper_run_set
from ccrobot.report.tasks import (
    DaskExecutor,
    InlineExecutor,
    ProcessExecutor,
    SweepSummary,
    dispatch,
    execute_task,
    make_executor,
    make_task,
    run_config,
    sweep,
)

__all__ = [
    "CLAIMS",
    "CLAIMS_SCHEMA",
    "DaskExecutor",
    "InlineExecutor",
    "Manifest",
    "ProcessExecutor",
    "ReproduceSummary",
    "RunSink",
    "RunSpec",
    "SweepSummary",
    "dispatch",
    "evaluate_claims",
    "execute_task",
    "make_executor",
    "make_task",
    "paper_run_set",
    "reproduce",
    "run_config",
    "sweep",
    "validate_claims",
    "verdict",
]
