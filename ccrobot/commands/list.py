"""``ccrobot list``: shipped scenarios and robots."""

from __future__ import annotations

import argparse

NAME = "list"
HELP = "List the shipped scenarios (and robots)."


def configure(parser: argparse.ArgumentParser) -> None:
    pass


def run(args: argparse.Namespace) -> int:
    from ccrobot.experiments.config import load_scenario, scenario_names
    from ccrobot.model import available_robots

    print("scenarios:")
    for name in scenario_names():
        print(f"  {name:<22} {load_scenario(name)['description']}")
    print("robots:")
    for name in available_robots():
        print(f"  {name}")
    return 0
