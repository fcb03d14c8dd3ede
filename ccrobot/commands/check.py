"""``ccrobot check ROBOT [--json]``."""

from __future__ import annotations

import argparse
import json

from ccrobot.commands._common import add_robot_options

NAME = "check"
HELP = "Check that a robot (shipped name or URDF path) gives a usable closed-chain model."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot",
        help="shipped robot name (ccrobot list robots) or a robot file: .urdf (a sidecar .yaml beside "
        "it is read), .xml/.mjcf",
    )
    add_robot_options(parser)
    parser.add_argument("--json", action="store_true", help="print exactly one JSON object")


def run(args: argparse.Namespace) -> int:
    import sys

    from ccrobot.model.check import check_robot

    rep = check_robot(args.robot, args.task, args.coordinates, args.actuated)
    if args.json:
        print(json.dumps(rep.to_json_dict()))
    elif rep.exit_code == 2:
        print(f"error: {rep.problems[0]}", file=sys.stderr)
    else:
        print(rep.to_text())
    return rep.exit_code
