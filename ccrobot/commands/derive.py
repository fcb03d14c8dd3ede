"""``ccrobot derive``: verify the paper's Section 2 derivation (eqs. 12-21)."""

from __future__ import annotations

import argparse
import json

from ccrobot.errors import ConfigError

NAME = "derive"
HELP = "Check the paper's Section 2 equations (12)-(21) against the true contact dynamics."


def configure(parser: argparse.ArgumentParser) -> None:
    """Add ``--json``, ``--instances`` and ``--seed``."""
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object instead of the text report"
    )
    parser.add_argument(
        "--instances",
        type=int,
        default=200,
        metavar="N",
        help="random instances per convention (default: 200)",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    parser.add_argument(
        "--robot",
        help="take J_h and M from this robot's own model at random closed configurations "
        "(shipped name or robot file; default: random matrices, n = 3)",
    )


def run(args: argparse.Namespace) -> int:
    """Run the verification and print the report; returns 0."""
    if args.instances < 1:
        raise ConfigError(f"--instances must be >= 1; got {args.instances}")
    # casadi is heavy: import only when the command runs.
    from ccrobot.symbolic.section2 import verify_section2

    robot = None
    if args.robot:
        from ccrobot.model.loader import load_robot

        robot = load_robot(args.robot)
    report = verify_section2(n_instances=args.instances, seed=args.seed, robot=robot)
    if args.json:
        print(json.dumps(report.to_json_dict()))
    else:
        print(report.to_text(), end="")
    return 0
