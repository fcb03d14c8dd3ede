"""Animate a ccrobot run directory with meshcat (offline HTML and/or a live viewer on 127.0.0.1).

Usage (with ccrobot installed, e.g. ``pip install -e .``)::

    python scripts/animate.py runs/nn_force --html nn_force.html
    python scripts/animate.py runs/nn_force --live
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from ccrobot.viz.animate import DEFAULT_FPS, DEFAULT_HTML_NAME, animate_run


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, help="run directory (ccrobot run --out DIR)")
    parser.add_argument(
        "--html", type=Path, help=f"HTML file (default RUN_DIR/{DEFAULT_HTML_NAME} unless --live)"
    )
    parser.add_argument("--live", action="store_true", help="serve on 127.0.0.1 until Ctrl-C")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS, help="frame rate [1/s]")
    parser.add_argument("--loop", action="store_true", help="repeat the animation")
    args = parser.parse_args(argv)
    html = args.html if args.html is not None or args.live else args.run_dir / DEFAULT_HTML_NAME
    res = animate_run(args.run_dir, html=html, live=args.live, fps=args.fps, loop=args.loop)
    if res.html is not None:
        print(f"wrote {res.html} ({res.n_frames} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
