"""Benchmark the compiled engine (a thin wrapper of ``ccrobot bench``)."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="one JSON object")
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput")
    args = ap.parse_args(argv)
    from ccrobot.cli import main as cli

    return cli(
        [
            "bench",
            *(["--json"] if args.json else []),
            *(["--quick"] if args.quick else []),
            *(["--no-sweep"] if args.no_sweep else []),
        ]
    )


if __name__ == "__main__":
    sys.exit(main())
