"""``ccrobot show SCENARIO [--set K=V ...]``: every key with value, default and valid range."""

from __future__ import annotations

import argparse

NAME = "show"
HELP = "Print every key of a scenario with its value, default and valid range."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="shipped scenario name or .toml file")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", default=[])
    parser.add_argument(
        "--toml", action="store_true", help="print the resolved scenario as TOML instead"
    )


def run(args: argparse.Namespace) -> int:
    from ccrobot.experiments.config import describe, load_scenario, parse_set_options

    cfg = load_scenario(args.scenario, parse_set_options(args.set))
    print(cfg.to_toml() if args.toml else describe(cfg))
    return 0
