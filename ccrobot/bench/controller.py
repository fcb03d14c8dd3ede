"""Controller tick cost: the numpy NN impedance controller vs the compiled controller function.

``nn_position`` with all terms: measurement, impedance filter, Lewis NN with
weight update, ``q(x)`` tracker, redundancy resolution.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ccrobot.bench._common import cpu_best


def bench_controller_tick(number: int = 2000, repeat: int = 5) -> dict[str, Any]:
    """NN impedance controller tick: numpy ``controller.step`` vs the compiled controller function."""
    from ccrobot.experiments.build import (
        controller_from_config,
        plant_from_config,
        robots_for,
        trajectory_from_config,
    )
    from ccrobot.experiments.compiled import prepare
    from ccrobot.experiments.config import load_scenario
    from ccrobot.symbolic.codegen import FastCall, compile_function_info

    cfg = load_scenario("nn_position", {"duration": 1.0})
    robot = robots_for(cfg)
    traj = trajectory_from_config(cfg, robot)
    plant = plant_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, traj)
    x0, xd0, _ = traj(0.0)
    plant.reset(x0, xd0)
    m = plant.measure()
    ctrl.reset(0.0, m)
    t = [0.0]

    def np_step() -> None:
        ctrl.step(t[0], m)
        t[0] += 1e-3

    us_np = 1e6 * cpu_best(np_step, max(50, number // 20), repeat)
    prep = prepare(cfg, check=False)
    eng = prep.engine
    from ccrobot.engine.loop import engine_flags

    info = compile_function_info(eng.pre_fn, eng.key_extra, flags=engine_flags())
    fc = FastCall(info.function)
    fc.args[0][:] = prep.state
    fc.args[1][:] = prep.params
    st = eng.plant.stage_full(
        eng.S.get(prep.state, "q"), eng.S.get(prep.state, "v"), 0.0, prep.params
    )
    for i, val in enumerate(st):
        fc.args[2 + i][...] = np.array(val).reshape(fc.args[2 + i].shape, order="F")
    us_c = 1e6 * cpu_best(fc.call, number, repeat)
    return {
        "numpy_us": us_np,
        "compiled_us": us_c,
        "compiled_instructions": eng.pre_fn.n_instructions(),
        "what": "nn_position: measurement, impedance filter, Lewis NN with weight update, q(x) tracker, redundancy",
    }


__all__ = ["bench_controller_tick"]
