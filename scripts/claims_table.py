"""Print the README's claims table (Markdown) from a reproduce directory's claims.json.

Usage (with ccrobot installed)::

    python scripts/claims_table.py results                     # the table to stdout
    python scripts/claims_table.py results --write README.md   # regenerate the README block
    python scripts/claims_table.py results --check README.md   # exit 1 if the block differs

``RESULTS_DIR`` is a ``ccrobot reproduce --out`` directory (or a claims.json file).
The block sits between the marker comments of :mod:`ccrobot.report.claims.markdown`.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from ccrobot.errors import CcrobotError
from ccrobot.report.claims import validate_claims
from ccrobot.report.claims.markdown import claims_markdown, find_block, readme_block, replace_block


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "results", type=Path, metavar="RESULTS_DIR", help="reproduce directory or claims.json"
    )
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--write", type=Path, metavar="README", help="replace the claims block of this file"
    )
    group.add_argument(
        "--check", type=Path, metavar="README", help="exit 1 if this file's block differs"
    )
    args = parser.parse_args(argv)
    path = args.results / "claims.json" if args.results.is_dir() else args.results
    try:
        claims = json.loads(path.read_text(encoding="utf-8"))
        validate_claims(claims)
        if args.write is not None:
            text = args.write.read_text(encoding="utf-8")
            args.write.write_text(replace_block(text, claims), encoding="utf-8")
        elif args.check is not None:
            if find_block(args.check.read_text(encoding="utf-8")) != readme_block(claims):
                print(f"{args.check}: claims table differs from {path}", file=sys.stderr)
                return 1
        else:
            sys.stdout.write(claims_markdown(claims))
    except (OSError, json.JSONDecodeError, CcrobotError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
