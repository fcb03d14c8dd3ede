"""Write the Markdown report of the paper's Section 2 verification.

Usage (with ccrobot installed, e.g. ``pip install -e .``)::

    python scripts/derive_section2.py --out section2.md
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from ccrobot.errors import OutputError
from ccrobot.report.section2_markdown import section2_markdown
from ccrobot.symbolic.section2 import verify_section2


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("section2.md"), help="Markdown file")
    parser.add_argument("--instances", type=int, default=200, help="random instances")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    args = parser.parse_args(argv)
    report = verify_section2(n_instances=args.instances, seed=args.seed)
    try:
        args.out.write_text(section2_markdown(report), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"cannot write {args.out}: {exc}") from exc
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
