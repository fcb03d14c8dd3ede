"""``ccrobot bench [--json] [--quick] [--no-sweep] [--robot NAME]``: compiled engine vs numpy/Pinocchio and MuJoCo."""

from __future__ import annotations

import argparse
import json

NAME = "bench"
HELP = "Benchmark the compiled engine against the numpy/Pinocchio plant, Pinocchio and MuJoCo (plant, controller, closed loop, sweep, accuracy)."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object with every figure"
    )
    parser.add_argument(
        "--quick", action="store_true", help="shorter runs (a few seconds of measurements)"
    )
    parser.add_argument(
        "--no-sweep", action="store_true", help="skip the multi-process sweep throughput"
    )
    parser.add_argument(
        "--robot",
        help="only the plant figures of this robot (shipped name or robot file): compiled vs numpy "
        "and MuJoCo on its exported MJCF",
    )


def run(args: argparse.Namespace) -> int:
    from ccrobot.bench import format_report, run_bench
    from ccrobot.bench.suite import bench_robot, format_robot_report
    from ccrobot.experiments.runner import _clean

    if args.robot:
        res = bench_robot(args.robot, quick=args.quick)
        report = format_robot_report
    else:
        res = run_bench(quick=args.quick, sweep=not args.no_sweep)
        report = format_report
    if args.json:
        print(json.dumps(_clean(res)))
    else:
        print(report(res), end="")
    return 0
