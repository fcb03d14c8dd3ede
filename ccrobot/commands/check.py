"""``ccrobot check ROBOT [--json]``."""

from __future__ import annotations

import argparse
import json

NAME = "check"
HELP = "Check that a robot (shipped name or URDF path) gives a usable closed-chain model."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot",
        help="shipped robot name (planar_4rrr, planar_3rrr, five_bar, delta, delta_redundant, ankle, ankle_redundant; ccrobot list) or a .urdf path",
    )
    parser.add_argument("--json", action="store_true", help="print exactly one JSON object")


def run(args: argparse.Namespace) -> int:
    import sys

    from ccrobot.model.check import check_robot

    rep = check_robot(args.robot)
    if args.json:
        print(json.dumps(rep.to_json_dict()))
    elif rep.exit_code == 2:
        print(f"error: {rep.problems[0]}", file=sys.stderr)
    else:
        print(rep.to_text())
    return rep.exit_code
