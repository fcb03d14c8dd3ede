"""Whether a desired impedance is achievable within the actuators' effort limits (claim C5)."""

from __future__ import annotations

import functools

import numpy as np


@functools.lru_cache(maxsize=8)
def _trajectory_dynamics(values_key: str, robot_name: str, n_samples: int):
    """q, ẋ_d, ẍ_d, M̄, h̄ along one period of a sine trajectory (cached per trajectory)."""
    import json

    from ccrobot.experiments.config import ScenarioConfig
    from ccrobot.experiments.trajectory import trajectory_from_config
    from ccrobot.model import load_robot

    values = json.loads(values_key)
    robot = load_robot(robot_name)
    traj = trajectory_from_config(ScenarioConfig(values), robot)
    f = np.asarray(values["trajectory.frequency_hz"], dtype=float)
    period = 1.0 / float(np.max(f)) if np.max(f) > 0 else 1.0
    rows = []
    q = None
    for t in np.linspace(0.0, period, n_samples, endpoint=False):
        xd, xd_dot, xd_ddot = traj(float(t))
        q = robot.inverse_kinematics(xd, q_guess=q)
        Mbar, hbar = robot.task_dynamics(q, xd_dot)
        rows.append((q, xd, xd_dot, xd_ddot, Mbar, hbar))
    return robot, rows


def impedance_achievable(cfg, n_samples: int = 40) -> tuple[bool, float]:
    """Whether the actuators can impose the desired motion on the environment.

    Along one period of ``x_d`` the nominal inverse dynamics plus the attached
    environment wrench (paper eq. 1, rest pose ``x_env``) need the task
    wrench :math:`\\bar M \\ddot x_d + \\bar h + M_e \\ddot x_d + B_e \\dot x_d
    + K_e (x_d - x_{env})`; resolved to minimum-norm actuator torques it must
    stay within the effort limit (friction neglected).

    Returns:
        ``(achievable, peak torque / effort limit)``.
    """
    import json

    from ccrobot.experiments.build import resolve_redundancy
    from ccrobot.experiments.config import matrix, vector

    keys = (
        "trajectory.kind",
        "trajectory.center",
        "trajectory.amplitude",
        "trajectory.frequency_hz",
        "trajectory.phase",
        "trajectory.ramp_s",
    )
    vals = {k: cfg[k] for k in keys}
    from ccrobot.experiments.config import defaults

    full = dict(defaults().values)
    full.update(vals)
    robot, rows = _trajectory_dynamics(
        json.dumps(full, sort_keys=True), str(cfg["robot"]), n_samples
    )
    n = robot.n_task
    Me = matrix(cfg["environment.Me"], n, "environment.Me")
    Be = matrix(cfg["environment.Be"], n, "environment.Be")
    Ke = matrix(cfg["environment.Ke"], n, "environment.Ke")
    rest = cfg["environment.rest_pose"]
    x_env = robot.home_pose if rest == [] else vector(rest, n, "environment.rest_pose")
    limit = np.where(robot.effort_limit > 0, robot.effort_limit, np.inf)
    peak = 0.0
    for q, xd, xd_dot, xd_ddot, Mbar, hbar in rows:
        wrench = Mbar @ xd_ddot + hbar + Me @ xd_ddot + Be @ xd_dot + Ke @ (xd - x_env)
        tau = resolve_redundancy(robot, q, wrench)
        peak = max(peak, float(np.max(np.abs(tau) / limit)))
    return peak <= 1.0, peak
