"""Closed-loop realtime factors of ``nn_position``: numpy runner, compiled per tick, compiled batched.

Batched: :data:`ccrobot.experiments.compiled.FOLD_BATCH` ticks per call,
metrics only (and 100 ticks per call with the log).
"""

from __future__ import annotations

import math
import time
from typing import Any

from ccrobot.errors import ConfigError


def bench_closed_loop(duration: float = 2.0, numpy_duration: float = 0.5) -> dict[str, Any]:
    """Realtime factors of ``nn_position``: numpy, compiled per tick, compiled batched (metrics only)."""
    from ccrobot.experiments.compiled import FOLD_BATCH, prepare, run_prepared
    from ccrobot.experiments.config import load_scenario
    from ccrobot.experiments.runner import run_scenario

    cfg = load_scenario("nn_position", {"duration": numpy_duration})
    t0 = time.process_time()
    res = run_scenario(cfg, check=False, log=False)
    rt_np = numpy_duration / (time.process_time() - t0)
    cfgc = load_scenario("nn_position", {"duration": duration})
    prep = prepare(cfgc, check=False)
    out: dict[str, Any] = {
        "numpy_realtime_factor": rt_np,
        "numpy_realtime_factor_wall": res.metrics["realtime_factor"],
    }
    for label, log, batch, mode in (
        ("per_tick", False, 1, None),
        ("per_tick_with_log", True, 1, None),
        ("batched", False, FOLD_BATCH, None),
        ("batched_with_log", True, 100, None),
        ("batched_casadi_mapaccum", True, 100, "mapaccum"),
    ):
        run_prepared(prep, log=log, batch=batch, mode=mode)  # compile / warm up
        best = math.inf
        for _ in range(5):
            c0 = time.process_time()
            r = run_prepared(prep, log=log, batch=batch, mode=mode)
            best = min(best, time.process_time() - c0)
        if r["fail"]:
            raise ConfigError("the closed-loop benchmark diverged")
        out[f"{label}_realtime_factor"] = duration / best
        out[f"{label}_us_per_tick"] = 1e6 * best / prep.n_ticks
    return out


__all__ = ["bench_closed_loop"]
