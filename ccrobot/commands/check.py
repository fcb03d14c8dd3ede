"""``ccrobot check ROBOT [--json]``."""

from __future__ import annotations

import argparse
import json

NAME = "check"
HELP = "Check that a robot (shipped name or URDF path) gives a usable closed-chain model."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot",
        help="shipped robot name (ccrobot list robots) or a robot file: .urdf (a sidecar .yaml beside "
        "it is read), .xml/.mjcf",
    )
    parser.add_argument(
        "--task",
        help="task frame (link, URDF joint frame, MJCF site or body) if the file names none",
    )
    parser.add_argument(
        "--coordinates", help='task coordinates, a subset of "x y z roll pitch yaw" (e.g. "x y z")'
    )
    parser.add_argument("--actuated", help='actuated joints in actuator order (e.g. "mot1 mot2")')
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
