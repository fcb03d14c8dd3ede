"""Micro-benchmark of one FL-PD evaluation (:mod:`ccrobot.symbolic.flpd`) on the three back ends.

* ``fastcall_us``: compiled C through :class:`~ccrobot.symbolic.codegen.FastCall`,
  copying all ten inputs in (the Python-side cost a controller pays);
* ``fastcall_inplace_us``: the same with the inputs written in place
  (``FastCall.call``), i.e. the C evaluation plus the buffer trigger;
* ``vm_us``: the plain ``casadi.Function`` called from Python with numpy arguments;
* ``numeric_us``: :func:`~ccrobot.symbolic.flpd.flpd_numeric` (numpy/Pinocchio).

Figures are the best of several repeats of the mean time per call [µs].
"""

from __future__ import annotations

import os
import timeit
from typing import Any

import numpy as np

from ccrobot.model.loader import load_robot
from ccrobot.model.robot import RobotModel
from ccrobot.symbolic.codegen import FastCall
from ccrobot.symbolic.flpd import flpd_compiled_info, flpd_function, flpd_numeric

__all__ = ["bench_flpd"]


def _best_us(fn: Any, number: int, repeat: int) -> float:
    return 1e6 * min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def bench_flpd(
    robot: RobotModel | str = "planar_4rrr",
    *,
    number: int = 2000,
    repeat: int = 5,
    directory: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Time one FL-PD evaluation per back end.

    Args:
        robot: Model or shipped robot name.
        number: Calls per timing repeat for the compiled path (the slower paths
            use ``number // 20``, at least 10).
        repeat: Timing repeats (the best is reported).
        directory: Code-generation cache directory (default the user cache).

    Returns:
        ``{"robot", "status", "fastcall_us", "fastcall_inplace_us", "vm_us",
        "numeric_us", "max_abs_diff"}``: ``status`` is the cache outcome
        (``"hit"``, ``"compiled"`` or ``"vm"`` when no compiler was found) and
        ``max_abs_diff`` the largest difference between the compiled and the
        numeric torques [N m].
    """
    model = load_robot(robot) if isinstance(robot, str) else robot
    info = flpd_compiled_info(model, directory=directory)
    vm = flpd_function(model)
    fast = FastCall(info.function)
    rng = np.random.default_rng(0)
    n = model.n_task
    x0 = model.home_pose
    q = model.inverse_kinematics(x0 + 0.01 * rng.standard_normal(n))
    x = model.task_pose(q)
    args = (
        q,
        x,
        0.1 * rng.standard_normal(n),
        x0,
        0.1 * rng.standard_normal(n),
        rng.standard_normal(n),
        np.full(n, 400.0),
        np.full(n, 40.0),
        np.zeros(n),
        np.ones(model.n_act),
    )
    tau_c, _ = fast(*args)
    tau_n, _ = flpd_numeric(model, *args)
    slow = max(10, number // 20)
    return {
        "robot": model.name,
        "status": info.status,
        "fastcall_us": _best_us(lambda: fast(*args), number, repeat),
        "fastcall_inplace_us": _best_us(fast.call, number, repeat),
        "vm_us": _best_us(lambda: vm(*args), slow, repeat),
        "numeric_us": _best_us(lambda: flpd_numeric(model, *args), slow, repeat),
        "max_abs_diff": float(np.max(np.abs(tau_c - tau_n))),
    }
