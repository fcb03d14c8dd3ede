"""``ccrobot export-mjcf ROBOT [--out FILE] [--no-friction] [--timestep S] [--integrator NAME]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ccrobot.commands._common import check_output_file

NAME = "export-mjcf"
HELP = "Write the MJCF (MuJoCo) model of a robot: the tree, <connect>/<weld> loop constraints, inertias, friction, motors."

_INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot",
        help="shipped robot name or a robot file (.urdf with <loop_joint> or URDF+ <loop>, .urdf + sidecar .yaml, .xml/.mjcf)",
    )
    parser.add_argument("--out", help="output file (default: print to stdout)")
    parser.add_argument(
        "--no-friction", action="store_true", help="omit joint damping and frictionloss"
    )
    parser.add_argument(
        "--timestep", type=float, default=1e-3, help="MuJoCo timestep [s] (default 0.001)"
    )
    parser.add_argument(
        "--integrator",
        default="RK4",
        help=f"MuJoCo integrator: {', '.join(_INTEGRATORS)} (default RK4)",
    )


def run(args: argparse.Namespace) -> int:
    import math

    from ccrobot.errors import ConfigError
    from ccrobot.model.loader import load_robot
    from ccrobot.model.mjcf import export_mjcf

    if not (math.isfinite(args.timestep) and args.timestep > 0):
        raise ConfigError(f"--timestep {args.timestep}: must be a finite number > 0 [s]")
    if args.integrator not in _INTEGRATORS:
        raise ConfigError(f"--integrator {args.integrator!r}: valid are {', '.join(_INTEGRATORS)}")
    from ccrobot.model.convert import rebased

    robot = rebased(load_robot(args.robot))  # MuJoCo's qpos0 = 0 must be closed
    if args.out:
        check_output_file(Path(args.out))
    text = export_mjcf(
        robot,
        args.out,
        friction=not args.no_friction,
        timestep=args.timestep,
        integrator=args.integrator,
    )
    if args.out:
        # a revolute cut of a spatial robot is two <connect>, a fixed cut a <weld>
        n_connect, n_weld = text.count("<connect "), text.count("<weld ")
        welds = f", {n_weld} weld constraints" if n_weld else ""
        print(
            f"mjcf: {args.out} ({robot.name}: {robot.n_tree} joints, {n_connect} connect constraints{welds}, {robot.n_act} motors)"
        )
    else:
        print(text, end="")
    return 0
