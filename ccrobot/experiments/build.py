"""Turn a :class:`ScenarioConfig` into a plant, a controller and a trajectory."""

from __future__ import annotations

import math

import numpy as np

from ccrobot.control.base import CommandConfig, CommandGenerator, Controller
from ccrobot.control.estimator import StiffnessEstimatorConfig
from ccrobot.control.impedance import ImpedanceConfig
from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.control.registry import BuildContext, get_controller_type
from ccrobot.control.zero import ZeroController
from ccrobot.errors import ConfigError, SingularConfiguration
from ccrobot.experiments.config import ScenarioConfig, matrix, vector
from ccrobot.experiments.trajectory import SineTrajectory, trajectory_from_config
from ccrobot.model.loader import load_scenario_robot
from ccrobot.model.robot import RobotModel


def _tuple(v) -> tuple[float, ...] | float:
    return tuple(float(a) for a in v) if isinstance(v, list) else float(v)


def environment_from_config(cfg: ScenarioConfig, robot: RobotModel):
    """The environment of ``environment.kind`` (registered in :mod:`ccrobot.sim.registry`), or ``None``."""
    from ccrobot.sim.registry import get_environment_type

    return get_environment_type(cfg["environment.kind"]).build(cfg, robot)


def wall_normal_world(cfg: ScenarioConfig, robot: RobotModel) -> np.ndarray:
    """The unit wall normal of ``environment.wall_*`` in world axes ``(x, y, z)``, shape (3,).

    The plant's normal (the key, or the robot's default: against gravity, or ``−y``
    on a planar robot), zero along the world axes the task has no position
    coordinate for.
    """
    from ccrobot.sim.builtin import wall_normal_from_config
    from ccrobot.sim.environment import wall_normal_in_task

    nt = wall_normal_in_task(wall_normal_from_config(cfg, robot), robot)
    coords = robot.task_coordinates
    return np.array([nt[coords.index(c)] if c in coords else 0.0 for c in ("x", "y", "z")])


def plant_from_config(cfg: ScenarioConfig, robot: RobotModel):
    from ccrobot.sim import DisturbanceConfig, Plant, SensorConfig

    dist = None
    if cfg["disturbance.kind"] != "none":
        amp = cfg["disturbance.amplitude"]
        vector(amp, robot.n_act, "disturbance.amplitude")  # shape check with the key name
        dist = DisturbanceConfig(
            kind=cfg["disturbance.kind"],
            amplitude=_tuple(amp),
            frequency_hz=float(cfg["disturbance.frequency_hz"]),
        )
    std = {}
    for ch, key in (
        ("x", "sensors.position_noise_std"),
        ("xdot", "sensors.velocity_noise_std"),
        ("force", "sensors.force_noise_std"),
    ):
        if cfg[key] > 0:
            std[ch] = float(cfg[key])
    bias = {}
    offset = vector(cfg["sensors.force_offset"], robot.n_task, "sensors.force_offset")
    if np.any(offset != 0):
        bias["force"] = tuple(float(v) for v in offset)
    sensors = SensorConfig(std=std, bias=bias, seed=int(cfg["seed"])) if (std or bias) else None
    return Plant(
        robot,
        environment=environment_from_config(cfg, robot),
        friction=bool(cfg["plant.friction"]),
        mass_scale=float(cfg["plant.mass_scale"]),
        disturbance=dist,
        sensors=sensors,
        dt=float(cfg["plant.dt"]),
        faults=faults_from_config(cfg, robot),
        gravity=tuple(float(v) for v in vector(cfg["plant.gravity"], 3, "plant.gravity")),
    )


def failed_actuators(cfg: ScenarioConfig, robot: RobotModel) -> list[int]:
    """0-based indices of the actuators listed in ``faults.actuators`` (1-based)."""
    out = []
    for a in (
        cfg["faults.actuators"]
        if isinstance(cfg["faults.actuators"], list)
        else [cfg["faults.actuators"]]
    ):
        if float(a) != int(a) or not 1 <= int(a) <= robot.n_act:
            raise ConfigError(
                f"faults.actuators = {cfg['faults.actuators']}: entries must be integers 1..{robot.n_act} "
                f"(actuators {list(robot.actuated_joint_names)})"
            )
        out.append(int(a) - 1)
    return out


def faults_from_config(cfg: ScenarioConfig, robot: RobotModel):
    from ccrobot.sim import ActuatorFault, FaultConfig, SensorDropout

    kind = cfg["faults.kind"]
    acts = tuple(
        ActuatorFault(i, kind, float(cfg["faults.time"]), float(cfg["faults.value"]))
        for i in failed_actuators(cfg, robot)
    )
    dropout = None
    if cfg["sensors.dropout_duration"] > 0:
        dropout = SensorDropout(
            float(cfg["sensors.dropout_time"]), float(cfg["sensors.dropout_duration"])
        )
    if not acts and dropout is None:
        return None
    return FaultConfig(acts, dropout)


def redundancy_from_config(cfg: ScenarioConfig, robot: RobotModel):
    """The controllers' torque distribution: method, weights, preload, known failures."""
    from ccrobot.control.base import RedundancyConfig

    w = cfg["redundancy.weights"]
    weights = None if w == [] else tuple(vector(w, robot.n_act, "redundancy.weights"))
    preload = float(cfg["redundancy.preload"])
    if preload and robot.n_act <= robot.n_task:
        raise ConfigError(
            f"redundancy.preload = {preload} needs a redundantly actuated robot; {robot.name} has none"
        )
    failed = tuple(failed_actuators(cfg, robot)) if cfg["faults.controller_aware"] else ()
    reduced = float(cfg["faults.value"]) if failed and cfg["faults.kind"] == "limit" else None
    return RedundancyConfig(
        cfg["redundancy.method"], weights, preload, failed, float(cfg["faults.time"]), reduced
    )


def impedance_modes(cfg: ScenarioConfig, robot: RobotModel) -> list[str]:
    """``impedance.mode`` per task axis: the list given (one entry per axis) or, empty, position everywhere."""
    modes = list(cfg["impedance.mode"])
    n = robot.n_task
    if not modes:
        return ["position"] * n
    if len(modes) != n:
        raise ConfigError(
            f"impedance.mode = {modes} needs {n} entries (one per task axis {list(robot.task_coordinates)}) "
            "or none (position on every axis)"
        )
    return modes


def command_from_config(
    cfg: ScenarioConfig, robot: RobotModel, trajectory: SineTrajectory, dt: float
) -> CommandGenerator:
    n = robot.n_task
    imp = None
    force_axes: tuple[bool, ...] = ()
    fd: tuple[float, ...] = ()
    est = None
    if cfg["impedance.enabled"]:
        imp = ImpedanceConfig(
            Md=matrix(cfg["impedance.Md"], n, "impedance.Md", "pd"),
            Bd=matrix(cfg["impedance.Bd"], n, "impedance.Bd", "psd"),
            Kd=matrix(cfg["impedance.Kd"], n, "impedance.Kd", "pd"),
        )
        modes = impedance_modes(cfg, robot)
        force_axes = tuple(m == "force" for m in modes)
        fd = tuple(vector(cfg["impedance.Fd"], n, "impedance.Fd"))
        if any(force_axes):
            if cfg["environment.kind"] == "mass_spring_damper":
                Ke = matrix(cfg["environment.Ke"], n, "environment.Ke", "psd")
                for i in np.flatnonzero(force_axes):
                    if Ke[i, i] <= 0:
                        raise ConfigError(
                            f"force control on axis {robot.task_coordinates[i]!r} needs a stiff environment: environment.Ke[{i},{i}] = 0 "
                            "gives no force for any position (use impedance.mode = position there)"
                        )
            est = StiffnessEstimatorConfig(
                initial_stiffness=float(cfg["estimator.initial_stiffness"]),
                stiffness_lower_bound=float(cfg["estimator.lower_bound"]),
                forgetting_factor=float(cfg["estimator.forgetting"]),
                filter_bandwidth=float(cfg["estimator.bandwidth"]),
            )
    elif "force" in cfg["impedance.mode"]:
        raise ConfigError("impedance.mode has a force axis but impedance.enabled = false")
    return CommandGenerator(n, dt, trajectory, CommandConfig(imp, force_axes, fd, est))


def controller_from_config(
    cfg: ScenarioConfig, robot: RobotModel, trajectory: SineTrajectory
) -> Controller:
    """Controller on the nominal ``robot``: the builder registered for ``controller.type``."""
    ct = get_controller_type(cfg["controller.type"])
    dt = cfg.control_period
    if ct.name == "none":
        return ct.build(BuildContext(cfg, robot, None, dt, None))
    red = redundancy_from_config(cfg, robot)
    command = command_from_config(cfg, robot, trajectory, dt)
    return ct.build(BuildContext(cfg, robot, command, dt, red))


def check_trajectory(
    cfg: ScenarioConfig,
    robot: RobotModel,
    trajectory: SineTrajectory,
    *,
    n_samples: int = 200,
    max_condition: float = 50.0,
) -> dict[str, float]:
    """Before running: the desired trajectory must be reachable, away from singularities and within torque limits.

    Samples one period of the slowest oscillation (or the run, if shorter),
    ``n_samples`` points per period of the fastest one (at least 20). The torque
    check uses the nominal rigid-body model: the task wrench
    ``Mbar ẍ_d + hbar`` resolved with minimum norm must stay below the
    effort limits.

    Raises:
        ConfigError: naming the time and what fails.
    """
    key = _trajectory_check_key(cfg, robot, trajectory, n_samples, max_condition)
    hit = _CHECKED.get(key)
    if hit is not None:
        return dict(hit)
    out = _check_trajectory(cfg, robot, trajectory, n_samples, max_condition)
    if len(_CHECKED) >= 256:
        _CHECKED.clear()
    _CHECKED[key] = dict(out)
    return out


#: Verdicts of :func:`check_trajectory` already computed in this process (the quick
#: reproduction's 21 robustness runs share one trajectory): key → result.
_CHECKED: dict[tuple, dict[str, float]] = {}


def _trajectory_check_key(
    cfg: ScenarioConfig, robot: RobotModel, trajectory: SineTrajectory, n: int, cond: float
) -> tuple:
    """Everything the check depends on: the nominal model, the trajectory, the horizon."""
    d = robot.description
    traj = tuple(
        tuple(float(v) for v in a)
        for a in (
            trajectory.center,
            trajectory.amplitude,
            trajectory.frequency_hz,
            trajectory.phase,
        )
    )
    task = d.task
    return (
        d.path,
        hash(d.xml),
        None if task is None else (task.link, task.coordinates, task.home, task.origin.tobytes()),
        d.actuated,
        robot.mass_scale,
        traj,
        float(trajectory.ramp_s),
        float(cfg["duration"]),
        n,
        cond,
    )


def _check_trajectory(
    cfg: ScenarioConfig,
    robot: RobotModel,
    trajectory: SineTrajectory,
    n_samples: int,
    max_condition: float,
) -> dict[str, float]:
    from ccrobot.errors import UnreachablePose

    f = trajectory.frequency_hz[trajectory.frequency_hz > 0]
    horizon = (
        min(float(cfg["duration"]), 1.0 / float(np.min(f)) if f.size else 0.0) + trajectory.ramp_s
    )
    # n_samples per period of the fastest oscillation (at least 20 points): a short run checks
    # the part of the trajectory it uses as densely as a full period is checked
    fast = float(np.max(f)) if f.size else 0.0
    n = (
        n_samples
        if fast == 0.0
        else int(min(n_samples, max(20, math.ceil(n_samples * horizon * fast))))
    )
    times = np.linspace(0.0, max(horizon, 0.0), n)
    q = None
    worst_cond, worst_tau = 0.0, 0.0
    limit = robot.effort_limit
    for t in times:
        xd, xd_dot, xd_ddot = trajectory(float(t))
        try:
            q = robot.inverse_kinematics(xd, q)
        except UnreachablePose as exc:
            raise ConfigError(
                f"trajectory: desired pose at t = {t:.3f} s is not reachable ({exc})"
            ) from None
        cond = robot.singularity_measure(q)
        worst_cond = max(worst_cond, cond)
        if not cond < max_condition:
            raise SingularConfiguration(
                f"trajectory: at t = {t:.3f} s the robot is near a singularity (actuation condition {cond:.3g} > {max_condition:g}); "
                "reduce trajectory.amplitude or move trajectory.center"
            )
        Mbar, hbar = robot.task_dynamics(q, xd_dot)
        tau = resolve_redundancy(robot, q, Mbar @ xd_ddot + hbar)
        ratio = float(np.max(np.abs(tau) / np.where(limit > 0, limit, math.inf)))
        worst_tau = max(worst_tau, ratio)
        if ratio > 1.0:
            raise ConfigError(
                f"trajectory: at t = {t:.3f} s the nominal torque needed is {np.round(tau, 3).tolist()} N m, above the effort limits "
                f"{limit.tolist()}; slow the trajectory down"
            )
    return {"max_condition": worst_cond, "max_torque_ratio": worst_tau}


def robots_for(cfg: ScenarioConfig) -> RobotModel:
    """The nominal model of the scenario's robot (also the plant's before mass scaling)."""
    return load_scenario_robot(cfg)


__all__ = [
    "ZeroController",
    "check_trajectory",
    "command_from_config",
    "controller_from_config",
    "environment_from_config",
    "impedance_modes",
    "plant_from_config",
    "resolve_redundancy",
    "robots_for",
    "wall_normal_world",
    "trajectory_from_config",
]
