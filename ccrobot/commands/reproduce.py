"""``ccrobot reproduce [--out DIR] [--quick] [--only PATTERNS] [--workers N] [--scheduler ADDRESS] [--force]``."""

from __future__ import annotations

import argparse

NAME = "reproduce"
HELP = "Run the paper's experiment set (resumable, parallel) and write report.html, report.md, figures and claims.json."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        default="results",
        metavar="DIR",
        help="output directory (default: results); re-running resumes",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced set of ~50 mostly 1 s runs (minutes; for tests and a first look)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: all cores; 1 = this process)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="send the runs to an existing Dask distributed scheduler, e.g. tcp://127.0.0.1:8786 (needs ccrobot[distributed])",
    )
    parser.add_argument(
        "--force", action="store_true", help="recompute every run even if its result is complete"
    )
    parser.add_argument(
        "--engine",
        metavar="NAME",
        help="numpy or compiled (default: compiled when a C compiler is available)",
    )
    parser.add_argument(
        "--only",
        metavar="PATTERNS",
        help="run only the runs whose name or group matches one of these comma-separated shell "
        "patterns (e.g. 'fig3_*,comparison'); the report marks the others as not run",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    import sys

    from ccrobot.experiments import default_engine
    from ccrobot.report import paper_run_set
    from ccrobot.report.claims.verdicts import not_judged_note
    from ccrobot.report.reproduce import reproduce
    from ccrobot.report.runset import select_runs
    from ccrobot.report.tasks import check_engine

    engine = args.engine or default_engine()
    check_engine(engine)  # before anything is written
    specs = select_runs(paper_run_set(args.quick), args.only) if args.only else None
    s = reproduce(
        args.out,
        quick=args.quick,
        workers=args.workers,
        scheduler=args.scheduler,
        force=args.force,
        progress=not args.quiet,
        engine=engine,
        specs=specs,
    )
    print(
        f"reproduce: {s.out}  ({s.n_runs} runs: {s.written} computed, {s.resumed} resumed"
        + (f", {s.duplicates} duplicate results dropped" if s.duplicates else "")
        + ")"
    )
    w = max(len(c["id"]) for c in s.claims) if s.claims else 2
    for c in s.claims:
        parts = c["part_verdicts"]
        n_pass = sum(1 for v in parts.values() if v == "PASS")
        print(
            f"  {c['id']:<{w}}  {c['verdict']:<7}  {n_pass}/{len(parts)} parts  {c['claim'][:70]}…"
            + not_judged_note(c)
        )
    kept = (
        " (up to date: nothing computed, the runs and the code unchanged; kept)"
        if s.report_kept
        else ""
    )
    print(
        f"  report: {s.out / 'report.html'}  {s.out / 'report.md'}  claims: {s.out / 'claims.json'}{kept}"
    )
    if s.diverged:
        print(f"  diverged runs (judged by the claims): {', '.join(s.diverged)}")
    print(
        f"wall time {s.wall_time_s:.1f} s (runs {s.runs_wall_s:.1f} s on {s.executor}; {s.engine_note})"
    )
    if s.failed:
        print(
            f"error: {len(s.failed)} run(s) failed without a result: {', '.join(s.failed)} (see manifest.json; re-run to retry)",
            file=sys.stderr,
        )
        return 1
    return 0
