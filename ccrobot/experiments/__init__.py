"""Scenarios (TOML), the front door ``run(cfg, engine=)``, logs, metrics, stability analysis.

Quick start::

    from ccrobot.experiments import load_scenario, run

    result = run(load_scenario("nn_position", {"duration": 1.0}), engine="numpy")
    print(result.metrics["rms_position_error_m"])

Submodules: :mod:`~ccrobot.experiments.config` (schema, TOML),
:mod:`~ccrobot.experiments.build` (plant, controller, trajectory from a config),
:mod:`~ccrobot.experiments.runner` (the numpy engine, run directories, metrics),
:mod:`~ccrobot.experiments.compiled` (scenarios on the compiled engine),
:mod:`~ccrobot.experiments.engines` (the front door),
:mod:`~ccrobot.experiments.stability` (zero-weight discrete-loop stability),
:mod:`~ccrobot.experiments.fixed_point` (Section 2's fixed-point v_n on the plant).
"""

from ccrobot.experiments.config import ScenarioConfig, load_scenario, scenario_names
from ccrobot.experiments.engines import ENGINES, compiler_available, default_engine, run
from ccrobot.experiments.runner import RunResult, load_run, run_scenario, write_run

__all__ = [
    "ENGINES",
    "RunResult",
    "ScenarioConfig",
    "compiler_available",
    "default_engine",
    "load_run",
    "load_scenario",
    "run",
    "run_scenario",
    "scenario_names",
    "write_run",
]
