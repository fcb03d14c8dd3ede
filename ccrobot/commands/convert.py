"""``ccrobot convert IN OUT [--task NAME --coordinates "..." --actuated "..."]``."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "convert"
HELP = (
    "Write a robot (any format) as a project URDF (.urdf: q = 0 re-based to the assembled home) "
    "or as MJCF (.xml/.mjcf)."
)


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "input",
        help="shipped robot name or robot file (.urdf with <loop_joint> or URDF+ <loop>, .urdf + sidecar .yaml, .xml/.mjcf)",
    )
    parser.add_argument("output", help="output file: .urdf (project URDF) or .xml/.mjcf (MJCF)")
    parser.add_argument("--task", help="task frame if the input names none")
    parser.add_argument("--coordinates", help='task coordinates, e.g. "x y z"')
    parser.add_argument("--actuated", help="actuated joints in actuator order")


def run(args: argparse.Namespace) -> int:
    from ccrobot.commands._common import check_output_file
    from ccrobot.errors import ConfigError
    from ccrobot.model.convert import project_urdf, rebased, write_text_atomically
    from ccrobot.model.loader import MJCF_SUFFIXES, load_robot
    from ccrobot.model.mjcf import mjcf_string

    out = Path(args.output)
    suffix = out.suffix.lower()
    if suffix not in (".urdf", *MJCF_SUFFIXES):
        raise ConfigError(
            f"{out}: the output must end in .urdf, .xml or .mjcf (the format is chosen by it)"
        )
    robot = load_robot(
        args.input, task=args.task, coordinates=args.coordinates, actuated=args.actuated
    )
    check_output_file(out)
    if suffix == ".urdf":
        write_text_atomically(project_urdf(robot), out, "URDF file")
        what = "project URDF"
    else:
        write_text_atomically(mjcf_string(rebased(robot)), out, "MJCF file")
        what = "MJCF"
    moved = "re-based to q_home" if robot.q_home.any() else "closed at q = 0 already"
    print(
        f"{what}: {out} ({robot.name}: {robot.n_tree} joints, {robot.n_loops} loops, {robot.n_act} motors; "
        f"joint zeros {moved})"
    )
    return 0
