"""Pieces several sub-commands share: the robot-file options and the output-file check."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_robot_options(parser: argparse.ArgumentParser) -> None:
    """``--task``, ``--coordinates``, ``--actuated``: what a robot file lacks (``load_robot``'s keywords)."""
    parser.add_argument(
        "--task",
        help="task frame (link, URDF joint frame, MJCF site or body) if the file names none",
    )
    parser.add_argument(
        "--coordinates", help='task coordinates, a subset of "x y z roll pitch yaw" (e.g. "x y z")'
    )
    parser.add_argument("--actuated", help='actuated joints in actuator order (e.g. "mot1 mot2")')


def check_output_file(out: Path) -> None:
    """Refuse a directory or a device as ``--out`` and an unwritable directory, before any work.

    Raises:
        OutputError: naming the path and what to do.
    """
    from ccrobot.errors import OutputError
    from ccrobot.experiments.runner import probe_writable

    try:
        special = out.is_dir() or (out.exists() and not out.is_file())
    except OSError as exc:
        raise OutputError.from_os_error(out, exc, "use it", "--out FILE") from None
    if special:  # never replace a directory or a device (/dev/full) by the output
        raise OutputError(f"{out}: exists and is not a regular file; choose another --out FILE")
    probe_writable(out.parent, "--out FILE", target=out)
