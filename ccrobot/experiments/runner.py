"""Closed-loop runs: scenario → plant + controller → log, metrics, run directory.

Every control period ``T = 1/control.rate_hz`` the runner reads the plant's
measurement, asks the controller for torques and holds them (zero-order
hold) over ``T`` in the plant. Row ``k`` of the log is the state at
``t_k = k T`` and the torque applied over ``[t_k, t_k + T)``.

Metrics (window ``[t0, t1]`` = ``[metrics.eval_start, metrics.eval_end or duration]``;
``t0`` falls back to 0 when the run is shorter than ``t0``):

* ``rms_position_error_m`` = RMS over the window of ``‖p − p_c‖`` over the
  position axes present (``x y z``; ``x_c = x_d`` without an impedance filter);
  ``max_position_error_m`` its max; ``rms_position_error_desired_m`` the same
  against ``x_d``; null without a position axis;
* ``rms_orientation_error_rad`` = RMS of ``‖θ − θ_c‖`` over the angle axes present
  (``roll pitch yaw``; ``ψ − ψ_c`` on a planar robot; null without one);
* ``rms_error_<axis>_<unit>`` per task coordinate (e.g. ``rms_error_z_m``);
* ``rms_force_error_N``, ``mean_force_N`` on the first force-controlled axis
  (true contact force against ``F_d``; null without force control);
* ``max_constraint_residual_m`` (plant loop mismatch over the whole run),
  ``max_torque_Nm`` (applied, after saturation), ``saturation_events``;
* ``energy_drift_rel`` = ``|E(T) − E(0)| / max_t T(t)`` for the passive
  scenario (controller ``none``), else null: the energy change over the peak
  kinetic energy of the robot, so the gravity potential's reference point does
  not matter (:func:`energy_drift`; ``max_t`` over the logged samples, or the
  initial and final states when the run keeps no log);
* ``wall_time_s``, ``realtime_factor`` = simulated / wall time, ``diverged``.
"""

from __future__ import annotations

import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ccrobot.errors import (
    CcrobotError,
    ConfigError,
    OutputError,
    SimulationDiverged,
    SingularConfiguration,
)
from ccrobot.experiments.build import (
    check_trajectory,
    controller_from_config,
    plant_from_config,
    robots_for,
    trajectory_from_config,
)
from ccrobot.experiments.config import ScenarioConfig, load_scenario_text, vector
from ccrobot.laws.metrics import (
    MetricParams,
    accumulate,
    actuation_condition,
    evaluation_window,
    finish,
    initial_accumulators,
)
from ccrobot.laws.metrics import axis_metric_key as axis_metric_key  # re-export (report layer)
from ccrobot.laws.xp import NUMPY
from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

#: Version of the log.npz layout (2: ``tau`` replaced by ``tau_applied``, what the plant integrates).
LOG_FORMAT_VERSION = 2
#: Per-tick log channels besides ``t`` (both engines write them; ``signal.*`` follow).
LOG_CHANNELS = (
    "q",
    "x",
    "xdot",
    "xd",
    "xc",
    "x_env",
    "F",
    "F_meas",
    "tau_cmd",
    "tau_applied",
    "residual",
)
#: Actuation condition number above which a running simulation logs a singularity warning.
SINGULARITY_WARNING_CONDITION = 100.0
#: Ticks between singularity checks of the plant configuration.
SINGULARITY_CHECK_EVERY = 20


@dataclass
class RunResult:
    """Result of :func:`run_scenario`.

    Attributes:
        config: The resolved scenario.
        log: Flat arrays (see module docstring), all loadable without pickle.
        metrics: The metrics dictionary (``metrics.json``).
        provenance: Versions, git hash, seed, host.
        error: Divergence message, if the run diverged.
    """

    config: ScenarioConfig
    log: dict[str, np.ndarray]
    metrics: dict[str, Any]
    provenance: dict[str, Any] = field(default_factory=dict)
    error: str | None = None

    @property
    def diverged(self) -> bool:
        return bool(self.metrics.get("diverged"))


def _git_hash() -> str | None:
    try:
        here = Path(__file__).resolve().parents[2]
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5
        )
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def provenance(cfg: ScenarioConfig) -> dict[str, Any]:
    import casadi
    import pinocchio

    from ccrobot._version import __version__

    return {
        "ccrobot": __version__,
        "pinocchio": pinocchio.__version__,
        "casadi": casadi.__version__,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "git": _git_hash(),
        "seed": int(cfg["seed"]),
        "config_hash": cfg.config_hash(),
        "created_unix": time.time(),
    }


def _initial_state(cfg: ScenarioConfig, traj, n: int) -> tuple[np.ndarray, np.ndarray]:
    xd, xd_dot, _ = traj(0.0)
    if cfg["plant.initial"] == "rest":
        return xd, np.zeros(n)
    return xd, xd_dot


@dataclass
class RunSetup:
    """A scenario turned into its parts, reset at t = 0 (shared by both engines)."""

    robot: Any
    trajectory: Any
    plant: Any
    controller: Any
    period: float
    n_ticks: int
    first_measurement: Any
    Fd: np.ndarray
    force_axes: list[int]


def setup_run(cfg: ScenarioConfig, *, check: bool = True, robot: Any = None) -> RunSetup:
    """Build robot, trajectory, plant and controller of ``cfg`` and reset them to ``t = 0``.

    Raises:
        ConfigError / SingularConfiguration: the trajectory check fails (when ``check``).
    """
    robot = robots_for(cfg) if robot is None else robot
    n = robot.n_task
    traj = trajectory_from_config(cfg, robot)
    if check:
        check_trajectory(cfg, robot, traj)
    plant = plant_from_config(cfg, robot)
    controller = controller_from_config(cfg, robot, traj)
    T = cfg.control_period
    n_ticks = int(round(float(cfg["duration"]) / T))
    x0, xdot0 = _initial_state(cfg, traj, n)
    plant.reset(x0, xdot0)
    m0 = plant.measure()
    controller.reset(0.0, m0)
    fd = vector(cfg["impedance.Fd"], n, "impedance.Fd") if cfg["impedance.enabled"] else np.zeros(n)
    force_axes = (
        [i for i, m in enumerate(cfg["impedance.mode"]) if m == "force"]
        if cfg["impedance.enabled"]
        else []
    )
    return RunSetup(robot, traj, plant, controller, T, n_ticks, m0, fd, force_axes)


def run_scenario(
    cfg: ScenarioConfig, *, progress: bool = False, check: bool = True, log: bool = True
) -> RunResult:
    """Run one closed-loop scenario.

    Args:
        cfg: Resolved scenario (:func:`ccrobot.experiments.config.load_scenario`).
        progress: Show a tqdm progress bar on stderr.
        check: Check the desired trajectory first (reachability, singularity, torque).
        log: Keep the full time-series log (``False``: metrics only).

    Returns:
        The :class:`RunResult`; a diverged run has ``metrics["diverged"] = True``
        and the log up to the divergence.
    """
    setup = setup_run(cfg, check=check)
    robot, traj, plant, controller = setup.robot, setup.trajectory, setup.plant, setup.controller
    na = robot.n_act
    T, n_ticks, fd, force_axes = setup.period, setup.n_ticks, setup.Fd, setup.force_axes

    rows: dict[str, list] = {k: [] for k in ("t", *LOG_CHANNELS)}
    sig_rows: dict[str, list] = {}
    log_lambda = bool(cfg["log.constraint_forces"])
    e0 = plant.energy()
    t0_kinetic = kinetic_energy(plant.robot, plant.q, plant.v)
    err: str | None = None
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=n_ticks, desc=cfg.name, unit="tick", mininterval=0.5, file=sys.stderr, leave=False
        )
    angle_axes = MetricParams.for_task(robot.task_coordinates, (), (0.0, 0.0), 0.0).angle_axes
    t_wall = time.perf_counter()
    k = 0
    max_res = 0.0
    max_tau = 0.0
    max_cond = 0.0
    sing_warnings = 0
    try:
        for k in range(n_ticks):
            t = k * T
            m = plant.measure()
            tau_cmd = np.asarray(controller.step(t, m), dtype=float)
            if tau_cmd.shape != (na,) or not np.all(np.isfinite(tau_cmd)):
                raise SimulationDiverged(
                    f"controller returned a non-finite torque at t = {t:.4f} s", t=t
                )
            tau = plant.applied_torque(tau_cmd)
            res = plant.constraint_residual()
            max_res = max(max_res, res)
            max_tau = max(max_tau, float(np.max(np.abs(tau))))
            if log:
                ts = plant.task_state()
                rows["t"].append(t)
                rows["q"].append(plant.q.copy())
                rows["x"].append(ts.x)
                rows["xdot"].append(ts.xdot)
                xd, _, _ = traj(t)
                rows["xd"].append(xd)
                sig = controller.signals()
                rows["xc"].append(np.asarray(sig.get("xc", xd)))
                rows["x_env"].append(m.x_env)
                rows["F"].append(plant.contact_force())
                rows["F_meas"].append(m.force)
                rows["tau_cmd"].append(tau_cmd)
                rows["tau_applied"].append(tau)
                rows["residual"].append(res)
                if log_lambda:
                    rows.setdefault("constraint_force", []).append(
                        plant.constraint_forces(tau_cmd).ravel()
                    )
                for name, val in sig.items():
                    if name in ("xc",):
                        continue
                    sig_rows.setdefault(name, []).append(np.asarray(val, dtype=float))
            if k % SINGULARITY_CHECK_EVERY == 0:
                cond = float(
                    actuation_condition(
                        NUMPY,
                        plant.robot.jacobian_actuated_from_task(plant.q),
                        angle_axes,
                        plant.robot.characteristic_length,
                    )
                )
                max_cond = max(max_cond, cond)
                if not cond < SINGULARITY_WARNING_CONDITION:
                    if sing_warnings == 0:
                        print(
                            f"warning: {cfg.name}: near-singular configuration at t = {t:.3f} s "
                            f"(actuation condition {cond:.3g} >= {SINGULARITY_WARNING_CONDITION:g}); results near it are unreliable",
                            file=sys.stderr,
                        )
                    sing_warnings += 1
            plant.step(tau_cmd, T)
            if bar is not None and (k + 1) % 100 == 0:
                bar.update(100)
        k = n_ticks
    except (SimulationDiverged, SingularConfiguration) as exc:
        # the plant left its manifold, or the controller drove it into a singularity
        err = f"{type(exc).__name__} at t = {k * T:.4f} s: {exc}"
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t_wall
    logd = _finish_log(rows, sig_rows, fd) if log else {}
    if log and log_lambda:
        labels, units = plant.constraint_force_labels()
        logd["constraint_force_labels"] = np.array(labels)
        logd["constraint_force_units"] = np.array(units)
    t_end = k * T
    metrics = compute_metrics(cfg, robot, logd, force_axes, fd) if log else {}
    metrics.update(
        {
            "scenario": cfg.name,
            "duration_s": float(cfg["duration"]),
            "simulated_s": t_end,
            "max_constraint_residual_m": max(max_res, plant.constraint_residual())
            if err is None
            else max_res,
            "max_torque_Nm": max_tau,
            "saturation_events": int(plant.saturation_events),
            "max_actuation_condition": max_cond,
            "singularity_warnings": sing_warnings,
            "energy_drift_rel": energy_drift(
                plant.robot, logd, e0, plant.energy(), t0_kinetic, plant
            )
            if cfg["controller.type"] == "none" and err is None
            else None,
            "wall_time_s": wall,
            "realtime_factor": t_end / wall if wall > 0 else None,
            "diverged": err is not None,
        }
    )
    prov = provenance(cfg)
    tracker = getattr(controller, "tracker", None)
    prov["engine"] = {
        "name": "numpy",
        # the fixed Newton steps (projection, q(x) tracker) that ended above their tolerance
        "projection_unconverged_steps": int(plant.projection_unconverged),
        "tracker_unconverged_ticks": int(getattr(tracker, "unconverged", 0)),
    }
    return RunResult(cfg, logd, metrics, prov, err)


def _finish_log(
    rows: dict[str, list], sig_rows: dict[str, list], fd: np.ndarray
) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for k, v in rows.items():
        out[k] = np.array(v, dtype=float)
    nrow = len(rows["t"])
    out["Fd"] = np.tile(fd, (nrow, 1))
    for name, vals in sig_rows.items():
        if len(vals) == nrow:
            out[f"signal.{name}"] = np.array(vals, dtype=float)
    out["format_version"] = np.array(LOG_FORMAT_VERSION)
    return out


def metric_params(
    cfg: ScenarioConfig, robot, force_axes: list[int], fd: np.ndarray, t_last
) -> MetricParams:
    """The metrics law's parameters of a run (window, desired force, axes)."""
    window = evaluation_window(
        cfg["metrics.eval_start"], cfg["metrics.eval_end"], cfg["duration"], t_last
    )
    fd_axis = float(fd[force_axes[0]]) if force_axes else 0.0
    return MetricParams.for_task(robot.task_coordinates, force_axes, np.array(window), fd_axis)


def kinetic_energy(robot: RobotModel, q: FloatArray, v: FloatArray) -> float:
    """``½ q̇ᵀ M(q) q̇`` of the robot's tree [J]."""
    return 0.5 * float(v @ robot.mass_matrix(q) @ v)


def energy_drift(
    robot: RobotModel,
    log: Mapping[str, Any],
    e0: float,
    e_end: float,
    t0_kinetic: float,
    plant: Any,
) -> float | None:
    """``|E(T) − E(0)| / max_t T(t)``; ``None`` when the robot never moves.

    ``T(t)`` is evaluated on the logged ``q`` and ``ẋ`` (``q̇ = S ẋ``) and at the
    start and the end of the run (``plant`` holds the final state).
    """
    peak = max(t0_kinetic, kinetic_energy(robot, plant.q, plant.v))
    q_log, xd_log = log.get("q"), log.get("xdot")
    if q_log is not None and xd_log is not None:
        for q, xd in zip(np.asarray(q_log), np.asarray(xd_log), strict=True):
            v = robot.velocity_map_tree_from_task(q) @ xd
            peak = max(peak, kinetic_energy(robot, q, v))
    return abs(e_end - e0) / peak if peak > 0 else None


def compute_metrics(
    cfg: ScenarioConfig, robot, log: dict[str, np.ndarray], force_axes: list[int], fd: np.ndarray
) -> dict[str, Any]:
    """Tracking metrics over the evaluation window: the log rows through the metrics law."""
    t = log["t"]
    p = metric_params(cfg, robot, force_axes, fd, float(t[-1]) if t.size else None)
    acc = initial_accumulators(p)
    x, xc, xd, F = log["x"], log["xc"], log["xd"], log["F"]
    for k in range(t.size):
        acc = accumulate(NUMPY, p, acc, float(t[k]), x[k], xc[k], xd[k], F[k], True)
    return {"eval_window_s": [float(v) for v in p.window], **finish(p, acc)}


# ----------------------------------------------------------------------------- run directories
def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def _clean(o: Any) -> Any:
    """NaN/inf → None so metrics.json is strict JSON."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_clean(v) for v in o]
    return o


def probe_writable(out: Path, option: str = "--out", *, target: Path | None = None) -> None:
    """Check that directory ``out`` (existing or not) can be created and written.

    A probe file is created and removed in ``out`` or its nearest existing
    ancestor: a permission check alone passes for root on read-only and special
    file systems (``/proc``, ``/sys``), where every write then fails.

    Args:
        out: The directory.
        option: The option that chose it, named in the advice.
        target: The path the message names (default ``out``; e.g. the file to write in ``out``).

    Raises:
        OutputError: naming ``target``, the reason and what to do.
    """
    out = Path(out)
    named = out if target is None else Path(target)
    try:
        probe = out
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent
        if not probe.is_dir():
            raise OutputError(
                f"{named}: not writable ({probe} is a file, not a directory); choose another {option}"
            )
        fd, name = tempfile.mkstemp(prefix=".ccrobot-probe-", dir=probe)
        os.close(fd)
        os.unlink(name)
    except OutputError:
        raise
    except OSError as exc:
        where = "write here" if probe == named else f"write in {probe}"
        raise OutputError.from_os_error(named, exc, where, option) from None


def prepare_output_dir(out: Path, force: bool) -> None:
    """Refuse a non-empty directory unless ``force``; check it can be written (:func:`probe_writable`)."""
    try:
        if out.exists():
            if not out.is_dir():
                raise OutputError(f"{out}: exists and is not a directory; choose another --out")
            if any(out.iterdir()) and not force:
                raise OutputError(
                    f"{out}: directory is not empty (use --force to overwrite or choose another --out)"
                )
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        raise OutputError.from_os_error(out, exc, "read the directory", "--out") from None
    probe_writable(out)


def write_run(result: RunResult, out: Path, force: bool = False) -> Path:
    """Write ``config.toml``, ``log.npz``, ``metrics.json``, ``provenance.json`` atomically.

    Files go to a temporary sibling directory that replaces ``out`` by a rename,
    so a crash or a failed write (disk full, directory removed) never leaves a
    half-written run directory; an existing ``out`` stays as it was.

    Raises:
        OutputError: ``out`` cannot be written (one line: path, reason, what to do).
    """
    out = Path(out)
    prepare_output_dir(out, force)
    tmp: Path | None = None
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
        (tmp / "config.toml").write_text(result.config.to_toml())
        np.savez_compressed(tmp / "log.npz", **result.log)
        (tmp / "metrics.json").write_text(
            json.dumps(_clean(result.metrics), indent=2, default=_json_default) + "\n"
        )
        prov = dict(result.provenance)
        if result.error:
            prov["error"] = result.error
        (tmp / "provenance.json").write_text(
            json.dumps(_clean(prov), indent=2, default=_json_default) + "\n"
        )
        (tmp / "COMPLETE").write_text(result.config.config_hash() + "\n")
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
            os.replace(out, old / "run")
            try:
                os.replace(tmp, out)
            except OSError:
                os.replace(old / "run", out)  # the previous run stays as it was
                raise
            finally:
                shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except OSError as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError.from_os_error(out, exc, "write the run", "--out") from None
    return out


def load_run(directory: str | Path) -> RunResult:
    """Read a run directory written by :func:`write_run` (no pickle)."""
    d = Path(directory)
    if not (d / "COMPLETE").is_file():
        raise CcrobotError(f"{d}: not a complete ccrobot run directory (missing COMPLETE marker)")
    try:
        cfg = load_scenario_text((d / "config.toml").read_text(), str(d / "config.toml"))
        with np.load(d / "log.npz", allow_pickle=False) as z:
            logd = {k: z[k] for k in z.files}
        version = int(logd["format_version"]) if "format_version" in logd else 0
        if version != LOG_FORMAT_VERSION:
            raise CcrobotError(
                f"{d}: the log has format version {version}; this ccrobot reads version "
                f"{LOG_FORMAT_VERSION} (re-run the scenario to regenerate it)"
            )
        metrics = json.loads((d / "metrics.json").read_text())
        prov = json.loads((d / "provenance.json").read_text())
    except (OSError, ValueError, ConfigError) as exc:
        raise CcrobotError(f"{d}: cannot read the run ({exc})") from None
    return RunResult(cfg, logd, metrics, prov, prov.get("error"))
