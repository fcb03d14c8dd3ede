"""``ccrobot stability SCENARIO [--set K=V ...] [--rate HZ ...] [--learning] [--json]``.

The spectral radius of the scenario's zero-weight discrete closed loop
(:func:`ccrobot.experiments.stability.zero_weight_loop`): ``< 1`` stable,
``> 1`` the sampled loop grows. ``--rate`` sets ``control.rate_hz`` and a
matching ``plant.dt`` (repeatable: one line per rate). Wall scenarios are
linearized in free space and in contact.
"""

from __future__ import annotations

import argparse
import json

NAME = "stability"
HELP = "Spectral radius of a scenario's zero-weight sampled closed loop (< 1: stable) at one or more control rates."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="shipped scenario name or .toml file")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        default=[],
        help='override a key, e.g. environment.kind="none" (repeatable)',
    )
    parser.add_argument(
        "--rate",
        action="append",
        type=float,
        default=[],
        metavar="HZ",
        help="control rate [Hz] with plant.dt = 1/HZ (repeatable; default: the scenario's)",
    )
    parser.add_argument(
        "--learning",
        action="store_true",
        help="include the first-order weight update (39) of the NN",
    )
    parser.add_argument("--json", action="store_true", help="print a JSON list instead")


def run(args: argparse.Namespace) -> int:
    from ccrobot.experiments.config import load_scenario, parse_set_options
    from ccrobot.experiments.stability import rate_overrides, scenario_loops

    overrides = parse_set_options(args.set)
    rows = []
    for hz in args.rate or [None]:
        cfg = load_scenario(args.scenario, {**overrides, **(rate_overrides(hz) if hz else {})})
        for loop in scenario_loops(cfg, learning=args.learning):
            rows.append(loop)
            if not args.json:
                print(loop.summary())
    if args.json:
        print(
            json.dumps(
                [
                    {
                        "scenario": r.scenario,
                        "controller": r.controller,
                        "contact": r.contact,
                        "period_s": r.period,
                        "rate_hz": 1.0 / r.period,
                        "spectral_radius": r.spectral_radius,
                        "stable": r.stable,
                        "learning": r.learning,
                    }
                    for r in rows
                ]
            )
        )
    return 0
