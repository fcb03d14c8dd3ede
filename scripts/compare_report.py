"""Compare two or more ccrobot run directories: a metrics table and overlaid plots.

Usage (with ccrobot installed, e.g. ``pip install -e .``)::

    python scripts/compare_report.py runs/pd runs/nn --out-dir comparison
    python scripts/compare_report.py runs/pd runs/nn --out table.md

The Markdown table goes to stdout (or ``--out FILE``); ``comparison.md``,
``position_error.png`` and ``force.png`` are written to ``--out-dir``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from ccrobot.errors import CcrobotError, OutputError
from ccrobot.viz.compare import compare_runs


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "run_dirs", nargs="+", type=Path, metavar="RUN_DIR", help="two or more run directories"
    )
    parser.add_argument(
        "--out-dir",
        type=Path,
        default=Path("comparison"),
        help="directory for comparison.md and the PNGs",
    )
    parser.add_argument("--out", type=Path, help="write the Markdown here instead of stdout")
    args = parser.parse_args(argv)
    if len(args.run_dirs) < 2:
        parser.error("give two or more run directories to compare")
    try:
        md = compare_runs(args.run_dirs, args.out_dir)
        text = md.read_text(encoding="utf-8")
        if args.out is not None:
            try:
                args.out.write_text(text, encoding="utf-8")
            except OSError as exc:
                raise OutputError(f"cannot write {args.out}: {exc}") from None
            print(f"wrote {args.out} (figures in {args.out_dir})")
        else:
            sys.stdout.write(text)
    except CcrobotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
