"""Scenarios (TOML), closed-loop runner, logs and metrics."""

from ccrobot.experiments.config import ScenarioConfig, load_scenario, scenario_names
from ccrobot.experiments.runner import RunResult, load_run, run_scenario, write_run

__all__ = [
    "RunResult",
    "ScenarioConfig",
    "load_run",
    "load_scenario",
    "run_scenario",
    "scenario_names",
    "write_run",
]
