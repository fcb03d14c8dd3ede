"""Accuracy of every plant on the same open-loop torque sequence (free space, no friction).

MuJoCo has no tanh friction law, so friction is off; the figures are the
largest loop residual and the largest task deviation from a tight reference
(the numpy plant with a 0.1 ms step).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ccrobot.bench._common import open_loop_torques, paper_plant_config
from ccrobot.bench.plant import CompiledPlant, mujoco_model


def plant_accuracy(
    duration: float = 0.5, mujoco_timesteps: tuple[float, ...] = (1e-3, 2.5e-4, 1e-4)
) -> dict[str, Any]:
    """Loop residual and task deviation of every plant on the same torque sequence (free space, no friction).

    Reference: the numpy plant with a 0.1 ms RK4 step (ten sub-steps per tick).
    """
    from ccrobot.model.loader import load_robot
    from ccrobot.sim import Plant

    n_ms = int(round(duration / 1e-3))
    r = load_robot("planar_4rrr")
    taus = open_loop_torques(n_ms, r.n_act, scale=0.3)
    x0 = r.home_pose

    def numpy_run(dt: float) -> tuple[np.ndarray, float]:
        pl = Plant(r, environment=None, friction=False, dt=dt)
        pl.reset(x0)
        X, res = [], 0.0
        for tau in taus:
            pl.step(tau, 1e-3)
            X.append(r.task_pose(pl.q))
            res = max(res, pl.constraint_residual())
        return np.array(X), res

    ref, _ = numpy_run(1e-4)
    out: dict[str, Any] = {
        "duration_s": duration,
        "reference": "numpy plant, RK4 at 0.1 ms",
        "plants": {},
    }

    def dev(X: np.ndarray) -> float:
        return float(np.max(np.linalg.norm(X[:, :2] - ref[:, :2], axis=1)))

    Xn, rn = numpy_run(1e-3)
    out["plants"]["ccrobot_numpy"] = {"max_loop_residual_m": rn, "max_task_deviation_m": dev(Xn)}
    cp = CompiledPlant(paper_plant_config(duration, friction=False, env=False))
    Xc, rc = [], 0.0
    for tau in taus:
        _, res, fail = cp.step(tau)
        if fail:
            break
        q = cp.q
        Xc.append(r.task_pose(q))
        rc = max(rc, r.constraint_residual(q))
    out["plants"]["ccrobot_compiled"] = {
        "max_loop_residual_m": rc,
        "max_task_deviation_m": dev(np.array(Xc)),
    }
    try:
        import mujoco
    except ImportError:
        out["plants"]["mujoco"] = {"skipped": "mujoco not installed (pip install 'ccrobot[bench]')"}
        return out
    for ts in mujoco_timesteps:
        m, d, _ = mujoco_model(ts, False)
        nsub = max(1, round(1e-3 / ts))
        q = r.inverse_kinematics(x0)
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        Xm, rm = [], 0.0
        for tau in taus:
            d.ctrl[:] = tau
            mujoco.mj_step(m, d, nsub)
            qm = np.array(d.qpos)
            Xm.append(r.task_pose(qm))
            rm = max(rm, r.constraint_residual(qm))
        out["plants"][f"mujoco_{ts * 1e3:g}ms"] = {
            "max_loop_residual_m": rm,
            "max_task_deviation_m": dev(np.array(Xm)),
            "timestep": ts,
        }
    return out


__all__ = ["plant_accuracy"]
