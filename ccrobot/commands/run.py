"""``ccrobot run SCENARIO [--duration S] [--set K=V ...] [--out DIR] [--force] [--json] [--quiet] [--engine numpy|compiled]``."""

from __future__ import annotations

import argparse
import json

NAME = "run"
HELP = "Run one closed-loop scenario and write config, log, metrics and provenance to a directory."


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenario", help="shipped scenario name (see `ccrobot list`) or a .toml file"
    )
    parser.add_argument("--duration", type=float, help="override the simulated time [s]")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        default=[],
        help="override a key, e.g. controller.kp=400 (repeatable)",
    )
    parser.add_argument("--out", help="output directory (default runs/<scenario>-<timestamp>)")
    parser.add_argument(
        "--force", action="store_true", help="overwrite a non-empty output directory"
    )
    parser.add_argument("--json", action="store_true", help="print only the metrics JSON object")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--engine",
        help="numpy (reference) or compiled (generated C); default compiled when a C compiler is available",
    )


def run(args: argparse.Namespace) -> int:
    import re
    import sys
    import time
    from pathlib import Path

    from ccrobot.errors import ConfigError
    from ccrobot.experiments import ENGINES, default_engine
    from ccrobot.experiments import run as run_experiment
    from ccrobot.experiments.config import load_scenario, parse_set_options
    from ccrobot.experiments.runner import _clean, prepare_output_dir, write_run

    engine = args.engine if args.engine is not None else default_engine()
    if engine not in ENGINES:
        raise ConfigError(f"--engine {engine!r} is unknown; valid: {', '.join(ENGINES)}")

    overrides = parse_set_options(args.set)
    if args.duration is not None:
        overrides["duration"] = args.duration
    cfg = load_scenario(args.scenario, overrides)
    # the scenario name is free text: only safe characters go into the default path
    safe = re.sub(r"[^A-Za-z0-9_.+-]", "_", cfg.name).lstrip(".") or "run"
    out = Path(args.out) if args.out else Path("runs") / f"{safe}-{time.strftime('%Y%m%d-%H%M%S')}"
    prepare_output_dir(out, args.force)  # fail before the run, not after it
    result = run_experiment(cfg, engine, progress=not (args.quiet or args.json))
    write_run(result, out, force=args.force)
    m = result.metrics
    if args.json:
        print(json.dumps(_clean(m)))
    else:
        print(f"run {cfg.name}: {out}")
        for k in (
            "rms_position_error_m",
            "rms_orientation_error_rad",
            "rms_force_error_N",
            "mean_force_N",
            "max_constraint_residual_m",
            "max_torque_Nm",
            "saturation_events",
            "energy_drift_rel",
            "realtime_factor",
        ):
            v = m.get(k)
            if v is not None:
                print(f"  {k:<28} {v:.6g}" if isinstance(v, float) else f"  {k:<28} {v}")
    if result.diverged:
        print(f"error: {cfg.name} diverged: {result.error}", file=sys.stderr)
        return 1
    return 0
