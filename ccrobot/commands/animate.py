"""``ccrobot animate RUN_DIR [--html [FILE]] [--live] [--fps N] [--loop]``."""

from __future__ import annotations

import argparse

NAME = "animate"
HELP = "Animate a run directory with meshcat: a self-contained offline HTML file and/or a live viewer on 127.0.0.1."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "run_dir", metavar="RUN_DIR", help="run directory written by `ccrobot run --out DIR`"
    )
    parser.add_argument(
        "--html",
        nargs="?",
        const="",
        metavar="FILE",
        help="write a self-contained HTML file (default RUN_DIR/animation.html; also the default without --live)",
    )
    parser.add_argument(
        "--live",
        action="store_true",
        help="serve a live viewer on 127.0.0.1, print its URL, run until Ctrl-C",
    )
    parser.add_argument(
        "--fps",
        type=float,
        default=30.0,
        help="animation frame rate; the log is decimated to it (default 30)",
    )
    parser.add_argument(
        "--loop", action="store_true", help="repeat the animation instead of playing it once"
    )


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ccrobot.errors import OutputError
    from ccrobot.viz.animate import DEFAULT_HTML_NAME, animate_run

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise OutputError(f"{run_dir}: no such run directory")
    html: Path | None = None
    if args.html is not None or not args.live:
        html = Path(args.html) if args.html else run_dir / DEFAULT_HTML_NAME
    if args.live:
        _stop_on_first_sigint()
    res = animate_run(run_dir, html=html, live=args.live, fps=args.fps, loop=args.loop)
    if res.html is not None:
        size = res.html.stat().st_size / 1e6
        print(
            f"animation: {res.html} ({res.n_frames} frames at {res.fps:g} fps, {size:.2f} MB, self-contained)"
        )
    return 0


def _stop_on_first_sigint() -> None:
    """The first Ctrl-C stops the viewer (exit 0); later ones are ignored while the process exits."""
    import signal

    def handler(signum: int, frame: object) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
