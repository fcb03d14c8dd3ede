"""Sweep throughput: 10 s metrics-only episodes per hour on all cores.

Local worker processes (``spawn``), gains and environment varied per episode
as runtime parameters (no recompilation).
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np


def _sweep_worker(args: tuple[int, float, int]) -> dict[str, Any]:
    """Run ``n`` metrics-only episodes of ``duration`` s with varied gains (worker process)."""
    n, duration, seed = args
    from ccrobot.experiments.compiled import prepare, run_prepared
    from ccrobot.experiments.config import load_scenario

    cfg = load_scenario("nn_position", {"duration": duration})
    prep = prepare(cfg, check=False)
    rng = np.random.default_rng(seed)
    run_prepared(prep, log=False)  # load / warm up
    times, rms = [], []
    for _ in range(n):
        point = prep.with_params(
            {"plant.environment.Ke": np.diag(rng.uniform(5.0, 20.0, 3))},
            nn_Kv=rng.uniform(8.0, 12.0, 3),
        )
        c0, w0 = time.process_time(), time.perf_counter()
        out = run_prepared(point, log=False)
        times.append((time.process_time() - c0, time.perf_counter() - w0))
        s = out["state"]
        S = prep.engine.S
        m = float(S.get(s, "m_n")[0])
        rms.append(math.sqrt(float(S.get(s, "m_ep2")[0]) / m) if m else float("nan"))
    return {
        "cpu_s": [t[0] for t in times],
        "wall_s": [t[1] for t in times],
        "rms_position_error_m": rms,
    }


def bench_sweep(
    episodes_per_worker: int = 4, duration: float = 10.0, workers: int | None = None
) -> dict[str, Any]:
    """10 s metrics-only episodes per hour with one worker process per core."""
    import concurrent.futures as cf
    import multiprocessing as mp

    workers = workers or os.cpu_count() or 1
    ctx = mp.get_context("spawn")
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(workers, mp_context=ctx) as ex:
        results = list(
            ex.map(
                _sweep_worker, [(episodes_per_worker, duration, 100 + i) for i in range(workers)]
            )
        )
    wall = time.perf_counter() - t0
    per_episode_wall = [w for r in results for w in r["wall_s"]]
    per_episode_cpu = [c for r in results for c in r["cpu_s"]]
    mean_wall = float(np.mean(per_episode_wall))
    return {
        "workers": workers,
        "episode_s": duration,
        "episodes": workers * episodes_per_worker,
        "episodes_per_hour": workers * 3600.0 / mean_wall,
        "episodes_per_hour_cpu": workers * 3600.0 / float(np.mean(per_episode_cpu)),
        "mean_episode_wall_s": mean_wall,
        "wall_including_startup_s": wall,
        "rms_position_error_m_range": [
            float(np.nanmin([x for r in results for x in r["rms_position_error_m"]])),
            float(np.nanmax([x for r in results for x in r["rms_position_error_m"]])),
        ],
        "note": "gains/environment varied per episode as runtime inputs (no recompilation); "
        "episodes/hour from the per-episode wall time with all workers busy",
    }


__all__ = ["bench_sweep"]
