"""``ccrobot workspace ROBOT [--axes "x z"] [--at "y=0.01 z=-0.5"] [--resolution H] [--out FILE] [--json]``.

A slice of the robot's workspace coloured by the actuation condition number
(:func:`ccrobot.viz.workspace.workspace_grid`, :func:`~ccrobot.viz.workspace.workspace_figure`):
two task coordinates span the grid, the others are held at ``--at`` (default
home).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ccrobot.commands._common import add_robot_options, check_output_file

NAME = "workspace"
HELP = (
    "Map a 2-D slice of a robot's workspace (reachable cells, actuation condition number) to a PNG."
)


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot",
        help="shipped robot name (ccrobot list robots) or a robot file: .urdf (a sidecar .yaml beside "
        "it is read), .xml/.mjcf",
    )
    parser.add_argument(
        "--axes",
        help='the two task coordinates spanned, e.g. "x z" (default "x y" when the task has both, '
        "else its first two)",
    )
    parser.add_argument(
        "--at",
        metavar='"NAME=VALUE ..."',
        help='values of the other task coordinates [m, rad], e.g. "y=0.01 z=-0.5" (default home)',
    )
    parser.add_argument(
        "--resolution",
        metavar="H",
        help='grid spacing in the axes\' unit, or two "H_A H_B" when one axis is a position [m] and '
        "the other an angle [rad] (default R/40 m, 1/40 rad)",
    )
    parser.add_argument(
        "--bounds",
        metavar='"A_MIN A_MAX B_MIN B_MAX"',
        help="limit the grid (the axes' units; default: wherever the reachable set extends)",
    )
    parser.add_argument(
        "--out", metavar="FILE", help="the PNG (default workspace_<robot>_<a>_<b>.png here)"
    )
    add_robot_options(parser)
    parser.add_argument("--json", action="store_true", help="print exactly one JSON object")


def _numbers(text: str, option: str, count: tuple[int, ...]) -> list[float]:
    from ccrobot.errors import ConfigError

    words = text.replace(",", " ").split()
    try:
        vals = [float(w) for w in words]
    except ValueError:
        vals = []
    if len(vals) not in count or not all(map(math.isfinite, vals)):
        n = " or ".join(map(str, count))
        raise ConfigError(f"{option} {text!r}: give {n} finite numbers separated by spaces")
    return vals


def parse_at(text: str) -> dict[str, float]:
    """``"y=0.01 z=-0.5"`` → ``{"y": 0.01, "z": -0.5}`` (``--at``)."""
    from ccrobot.errors import ConfigError

    out: dict[str, float] = {}
    for word in text.replace(",", " ").split():
        name, sep, value = word.partition("=")
        try:
            v = float(value) if sep and name else math.nan
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            raise ConfigError(
                f'--at {text!r}: {word!r} is not NAME=VALUE with a finite number (e.g. "z=-0.5 yaw=1.2")'
            )
        if name in out:
            raise ConfigError(f"--at {text!r}: {name!r} is given twice")
        out[name] = v
    return out


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def run(args: argparse.Namespace) -> int:
    from ccrobot.errors import OutputError
    from ccrobot.model.loader import load_robot
    from ccrobot.viz.workspace import UNITS, workspace_figure, workspace_grid

    at = parse_at(args.at) if args.at is not None else None
    resolution = (
        _numbers(args.resolution, "--resolution", (1, 2)) if args.resolution is not None else None
    )
    bounds = _numbers(args.bounds, "--bounds", (4,)) if args.bounds is not None else None
    robot = load_robot(
        args.robot, task=args.task, coordinates=args.coordinates, actuated=args.actuated
    )
    if args.out:  # before the map's inverse kinematics (seconds to minutes)
        check_output_file(Path(args.out))
    grid = workspace_grid(robot, axes=args.axes, at=at, resolution=resolution, bounds=bounds)
    a, b = grid.axes
    out = Path(args.out) if args.out else Path(f"workspace_{robot.name}_{a}_{b}.png")
    if not args.out:
        check_output_file(out)
    fig = workspace_figure(robot, grid=grid)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=150)
    except OSError as exc:
        raise OutputError.from_os_error(out, exc, "write the map", "--out FILE") from None
    s = grid.summary()
    if args.json:
        print(json.dumps({"robot": robot.name, "out": str(out), **s}))
        return 0
    ua, ub = grid.units
    fixed = ", ".join(f"{k} = {_fmt(v)} {UNITS[k]}" for k, v in s["fixed"].items())
    ha, hb = s["resolution"]
    print(
        f"workspace: {out} ({robot.name}, slice {a}–{b}"
        + (f" at {fixed}" if fixed else "")
        + f", h = {_fmt(ha)} {ua}"
        + ("" if (ha, ua) == (hb, ub) else f" × {_fmt(hb)} {ub}")
        + f", grid {s['shape'][1]} × {s['shape'][0]})"
    )
    print(
        f"reachable cells: {s['n_reachable']} of {s['shape'][0] * s['shape'][1]} "
        f"({s['n_singular']} singular); {a} in [{_fmt(s['xs'][0])}, {_fmt(s['xs'][1])}] {ua}, "
        f"{b} in [{_fmt(s['ys'][0])}, {_fmt(s['ys'][1])}] {ub}"
    )
    if s["cond_min"] is None:
        print("condition number: no finite value")
    else:
        where = {
            k: ", ".join(f"{n} = {_fmt(v)}" for n, v in s[f"{k}_at"].items())
            for k in ("cond_min", "cond_max")
        }
        print(
            f"condition number: min {_fmt(s['cond_min'])} at {where['cond_min']}; "
            f"max {_fmt(s['cond_max'])} at {where['cond_max']}"
        )
    return 0
