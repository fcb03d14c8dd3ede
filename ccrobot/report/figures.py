"""Report figures (matplotlib, Agg; no pyplot, no global state).

Every function takes the run :class:`~ccrobot.report.results.Results` (or a
robot) and returns a :class:`matplotlib.figure.Figure`, or ``None`` when its
runs have no result. :func:`png_bytes` renders a figure.
"""

from __future__ import annotations

import io
import math

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ccrobot.report.results import Results

_LABELS = ("x [m]", "y [m]", "ψ [rad]")
DPI = 100


def png_bytes(fig: Figure) -> bytes:
    """The figure as PNG bytes (Agg)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    return buf.getvalue()


def windowed_rms(t: np.ndarray, e: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """RMS of ``e`` over consecutive windows of ``window`` seconds; returns (window centres, RMS)."""
    if t.size == 0 or window <= 0:
        return np.zeros(0), np.zeros(0)
    idx = np.floor((t - t[0]) / window + 1e-9).astype(int)
    n = int(idx.max()) + 1
    sums = np.bincount(idx, weights=e**2, minlength=n)
    counts = np.bincount(idx, minlength=n)
    ok = counts > 0
    centres = t[0] + (np.arange(n) + 0.5) * window
    return centres[ok], np.sqrt(sums[ok] / counts[ok])


def _pos_err_mm(log) -> np.ndarray:
    return 1e3 * np.linalg.norm(log["x"][:, :2] - log["xc"][:, :2], axis=1)


def _tracking_axes(fig: Figure, axes, log, t_show: float, title: str) -> None:
    t = log["t"]
    m = t <= t_show
    for i, ax in enumerate(axes):
        ax.plot(t[m], log["xd"][m, i], "k--", lw=1.0, label="desired $x_d$")
        if not np.allclose(log["xc"][m, i], log["xd"][m, i]):
            ax.plot(t[m], log["xc"][m, i], color="tab:orange", lw=1.0, label="commanded $x_c$")
        ax.plot(t[m], log["x"][m, i], color="tab:blue", lw=1.0, label="actual $x$")
        ax.set_ylabel(_LABELS[i])
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(loc="upper right", fontsize=7)


def _window(R: Results, name: str) -> float:
    o = R[name]
    T = float(o.config["duration"]) if o is not None else 1.0
    f = (
        np.asarray(o.config["trajectory.frequency_hz"], dtype=float)
        if o is not None
        else np.ones(1)
    )
    period = 1.0 / float(np.max(f)) if np.max(f) > 0 else T
    return min(period, T / 4)


def fig2_pd(R: Results) -> Figure | None:
    log = R.log("fig2_pd")
    if log is None:
        return None
    fig = Figure(figsize=(7.5, 8))
    axes = fig.subplots(4, 1, sharex=False)
    t = log["t"]
    _tracking_axes(
        fig, axes[:3], log, min(2.0, float(t[-1])), "FL-PD, Kp = 200, Kv = 10 (first 2 s)"
    )
    axes[3].plot(t, _pos_err_mm(log), lw=0.8)
    axes[3].axhline(1.0, color="r", ls=":", lw=1, label="1 mm")
    axes[3].set_ylabel("‖e_xy‖ [mm]")
    axes[3].set_xlabel("t [s]")
    axes[3].legend(fontsize=7)
    axes[3].grid(alpha=0.3)
    fig.tight_layout()
    return fig


def kp_sweep(R: Results) -> Figure | None:
    runs = sorted(R.group("kp_sweep"), key=lambda o: float(o.spec.params["kp"]))
    pts = [(float(o.spec.params["kp"]), o.metric("rms_position_error_m")) for o in runs]
    pts = [(k, 1e3 * e) for k, e in pts if e is not None]
    if not pts:
        return None
    fig = Figure(figsize=(6, 3.8))
    ax = fig.subplots()
    k, e = zip(*pts, strict=True)
    ax.semilogy(k, e, "o-", label="measured RMS error")
    ax.axhline(1.0, color="r", ls=":", label="1 mm")
    ax.axvline(400.0, color="gray", ls="--", label="paper: Kp ≥ 400")
    ax.set_xlabel("Kp [1/s²]")
    ax.set_ylabel("RMS position error [mm]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("FL-PD Kp sweep (Kv = 10)")
    fig.tight_layout()
    return fig


def fig3_nn(R: Results) -> Figure | None:
    log = R.log("fig3_nn_position")
    if log is None:
        return None
    fig = Figure(figsize=(7.5, 10))
    axes = fig.subplots(5, 1)
    t = log["t"]
    _tracking_axes(
        fig, axes[:3], log, min(2.0, float(t[-1])), "NN impedance position control (first 2 s)"
    )
    w = _window(R, "fig3_nn_position")
    for name, label, style in (
        ("fig3_nn_position", "NN (learning)", "-"),
        ("fig3_nn_position_frozen", "NN frozen (robust PD)", "--"),
        ("fig2_pd", "FL-PD Kp = 200", ":"),
    ):
        lg = R.log(name)
        if lg is None:
            continue
        c, r = windowed_rms(lg["t"], _pos_err_mm(lg), w)
        axes[3].plot(c, r, style, marker="o", ms=3, label=label)
    axes[3].set_ylabel(f"RMS ‖e‖ per {w:g} s [mm]")
    axes[3].legend(fontsize=7)
    axes[3].grid(alpha=0.3)
    if "signal.z_norm" in log:
        axes[4].plot(t, log["signal.z_norm"], lw=1)
    axes[4].set_ylabel("‖Ẑ‖_F")
    axes[4].set_xlabel("t [s]")
    axes[4].grid(alpha=0.3)
    fig.tight_layout()
    return fig


def fig4_force(R: Results) -> Figure | None:
    log = R.log("fig4_nn_force")
    if log is None:
        return None
    fig = Figure(figsize=(7.5, 7))
    axes = fig.subplots(3, 1)
    t = log["t"]
    axes[0].plot(t, log["F"][:, 1], lw=1, label="$F_y$ (true)")
    axes[0].plot(t, log["Fd"][:, 1], "k--", lw=1, label="$F_d$")
    axes[0].set_ylabel("F_y [N]")
    axes[0].legend(fontsize=7)
    axes[0].set_title("NN impedance position/force control, FY = 1 N")
    lo, hi = np.percentile(log["F"][:, 1], [1, 99]) if t.size else (0, 2)
    axes[0].set_ylim(min(lo, 0.5) - 0.1, max(hi, 1.5) + 0.1)
    m = t <= min(2.0, float(t[-1]))
    for ax, i in ((axes[1], 0), (axes[2], 2)):
        ax.plot(t[m], log["xd"][m, i], "k--", lw=1, label="$x_d$")
        ax.plot(t[m], log["xc"][m, i], color="tab:orange", lw=1, label="$x_c$")
        ax.plot(t[m], log["x"][m, i], color="tab:blue", lw=1, label="$x$")
        ax.set_ylabel(_LABELS[i])
        ax.legend(fontsize=7, loc="upper right")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def robustness(R: Results) -> Figure | None:
    from ccrobot.report.runset import ROBUSTNESS

    variants = list(ROBUSTNESS)
    if not any(R[f"robust_{c}_{v}"] is not None for c in ("pd", "nn") for v in variants):
        return None
    fig = Figure(figsize=(8, 3.8))
    axes = fig.subplots(1, 2)
    x = np.arange(len(variants))
    for ax, key, scale, unit in (
        (axes[0], "rms_position_error_m", 1e3, "RMS position error [mm]"),
        (axes[1], "rms_orientation_error_rad", 1e3, "RMS orientation error [mrad]"),
    ):
        for j, (ctrl, label) in enumerate((("pd", "FL-PD Kp = 200"), ("nn", "NN impedance"))):
            vals = [R.metric(f"robust_{ctrl}_{v}", key) for v in variants]
            h = [scale * v if v is not None else np.nan for v in vals]
            ax.bar(x + (j - 0.5) * 0.38, h, width=0.38, label=label)
        ax.set_xticks(x, [v.replace("_", " ") for v in variants], rotation=30, fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3, axis="y", which="both")
    axes[0].legend(fontsize=7)
    fig.suptitle("Robustness: disturbances and plant mass scaling")
    fig.tight_layout()
    return fig


def environment(R: Results, achievable: dict[str, bool]) -> Figure | None:
    """RMS error per grid point at the paper's amplitude; a not-achievable point also shows its
    scaled-amplitude re-run (``<point>_scaled``, claim C5) as ``×s: error``."""
    runs = [o for o in R.group("environment") if "amplitude_scale" not in o.spec.params]
    if not runs:
        return None
    Mes = sorted({float(o.spec.params["Me"]) for o in runs})
    Bes = sorted({float(o.spec.params["Be"]) for o in runs})
    Kes = sorted({float(o.spec.params["Ke"]) for o in runs})
    vals = [1e3 * v for o in runs if (v := o.metric("rms_position_error_m")) is not None]
    norm = LogNorm(vmin=max(min(vals), 1e-3), vmax=max(max(vals), 1e-2)) if vals else None
    fig = Figure(figsize=(3.2 * len(Kes) + 1.2, 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(Kes)))
    im = None
    for ax, ke in zip(axes, Kes, strict=True):
        grid = np.full((len(Mes), len(Bes)), np.nan)
        for o in runs:
            if float(o.spec.params["Ke"]) != ke:
                continue
            i, j = Mes.index(float(o.spec.params["Me"])), Bes.index(float(o.spec.params["Be"]))
            v = o.metric("rms_position_error_m")
            if v is not None:
                grid[i, j] = 1e3 * v
            txt = "div." if v is None else f"{1e3 * v:.3g}"
            if not achievable.get(o.spec.name, True):
                txt += "\n(n/a)"
                sc = R[f"{o.spec.name}_scaled"]
                if sc is not None:
                    vs = sc.metric("rms_position_error_m")
                    s_amp = float(sc.spec.params["amplitude_scale"])
                    txt += f"\n×{s_amp:.2g}: " + ("div." if vs is None else f"{1e3 * vs:.3g}")
            ax.text(
                j,
                i,
                txt,
                ha="center",
                va="center",
                fontsize=7,
                color="k",
                bbox={"facecolor": "white", "alpha": 0.7, "lw": 0, "pad": 1.5},
            )
        im = ax.imshow(grid, origin="lower", cmap="viridis_r", norm=norm, aspect="auto")
        ax.set_xticks(range(len(Bes)), [f"{b:g}" for b in Bes])
        ax.set_yticks(range(len(Mes)), [f"{m:g}" for m in Mes])
        ax.set_xlabel("Be [N s/m]")
        ax.set_title(f"Ke = {ke:g} N/m", fontsize=9)
    axes[0].set_ylabel("Me [kg]")
    if im is not None and norm is not None:
        fig.colorbar(im, ax=list(axes), label="RMS position error [mm]")
    fig.suptitle(
        "Environment sweep, NN impedance position control ((n/a): impedance not achievable)",
        fontsize=9,
    )
    return fig


def free_to_contact(R: Results) -> Figure | None:
    log = R.log("free_to_contact")
    o = R["free_to_contact"]
    if log is None or o is None:
        return None
    fig = Figure(figsize=(7.5, 7))
    axes = fig.subplots(3, 1, sharex=True)
    t = log["t"]
    contact = np.linalg.norm(log["F"], axis=1) > 0
    wall_y = (
        -float(o.config["environment.wall_offset"])
        if o.config["environment.kind"] == "wall"
        else None
    )
    axes[0].plot(t, log["xd"][:, 1], "k--", lw=1, label="$y_d$")
    axes[0].plot(t, log["xc"][:, 1], color="tab:orange", lw=1, label="$y_c$")
    axes[0].plot(t, log["x"][:, 1], color="tab:blue", lw=1, label="$y$")
    if wall_y is not None and list(o.config["environment.wall_normal"]) == [0.0, -1.0]:
        axes[0].axhline(wall_y, color="brown", lw=1.5, label="wall")
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=7, loc="upper right")
    axes[1].plot(t, np.linalg.norm(log["F"], axis=1), lw=1)
    axes[1].set_ylabel("‖F‖ [N]")
    axes[2].plot(t, _pos_err_mm(log), lw=0.8)
    axes[2].set_ylabel("‖x − x_c‖ [mm]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.fill_between(
            t,
            0,
            1,
            where=contact,
            color="tab:red",
            alpha=0.08,
            transform=ax.get_xaxis_transform(),
            label=None,
        )
        ax.grid(alpha=0.3)
    axes[0].set_title("Free space → wall contact, one NN impedance controller (shaded: in contact)")
    fig.tight_layout()
    return fig


def faults(R: Results) -> Figure | None:
    """Position error of the actuator-failure runs, failure time marked."""
    names = {
        "fault_4rrr_aware_qp": "4RRR, aware, torque-limit QP",
        "fault_4rrr_aware": "4RRR, aware, min-norm",
        "fault_4rrr_unaware": "4RRR, not aware",
        "fault_3rrr_unaware": "3RRR (no redundancy)",
    }
    logs = {k: R.log(k) for k in names}
    if all(v is None for v in logs.values()):
        return None
    fig = Figure(figsize=(7.5, 4))
    ax = fig.subplots()
    tf = None
    for k, label in names.items():
        log = logs[k]
        if log is None or not log["t"].size:
            continue
        ax.semilogy(log["t"], np.maximum(_pos_err_mm(log), 1e-3), lw=0.8, label=label)
        o = R[k]
        tf = float(o.config["faults.time"]) if o is not None else tf
    if tf is not None:
        ax.axvline(tf, color="k", ls=":", lw=1, label="actuator 2 fails")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖(x, y) − (x_c, y_c)‖ [mm]")
    ax.set_title("Loss of one actuator: redistribution over the remaining ones")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def workspace_map(
    robot, trajectories: dict[str, np.ndarray], n_grid: int, yaw: float = math.pi / 2
) -> tuple[Figure, dict[str, float]]:
    """Actuation condition number over an (x, y) grid at fixed ``yaw`` with trajectories drawn on it.

    Unreachable poses (no loop-closing configuration in the working mode)
    stay blank. Returns the figure and summary numbers.
    """
    from ccrobot.errors import CcrobotError

    home = np.asarray(robot.home_pose, dtype=float)
    half = 0.3
    xs = np.linspace(home[0] - half, home[0] + half, n_grid)
    ys = np.linspace(home[1] - half, home[1] + half, n_grid)
    cond = np.full((n_grid, n_grid), np.nan)
    for i, y in enumerate(ys):
        q_guess = None
        for j, x in enumerate(xs):
            pose = home.copy()
            pose[0], pose[1] = x, y
            if pose.size > 2:
                pose[2] = yaw
            try:
                q = robot.inverse_kinematics(pose, q_guess=q_guess)
                c = robot.singularity_measure(q)
                q_guess = q
            except CcrobotError:
                q_guess = None
                continue
            if math.isfinite(c):
                cond[i, j] = c
    fig = Figure(figsize=(6.5, 5.5))
    ax = fig.subplots()
    finite = cond[np.isfinite(cond)]
    norm = (
        LogNorm(
            vmin=max(1.0, float(finite.min())), vmax=max(10.0, float(np.percentile(finite, 99)))
        )
        if finite.size
        else None
    )
    im = ax.pcolormesh(xs, ys, cond, cmap="magma_r", norm=norm, shading="nearest")
    fig.colorbar(im, ax=ax, label="actuation condition number (yaw column / L)")
    for (label, pts), color in zip(
        trajectories.items(), ("cyan", "lime", "white", "yellow"), strict=False
    ):
        ax.plot(pts[:, 0], pts[:, 1], color=color, lw=2, label=label)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(f"{robot.name}: workspace at ψ = {yaw:.4g} rad (blank: unreachable)", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    summary = {
        "grid_points": int(n_grid * n_grid),
        "reachable_fraction": float(np.mean(np.isfinite(cond))),
        "min_condition_number": float(finite.min()) if finite.size else float("nan"),
        "median_condition_number": float(np.median(finite)) if finite.size else float("nan"),
    }
    return fig, summary


def trajectory_condition(robot, pts: np.ndarray) -> float:
    """Largest actuation condition number along poses ``pts`` (shape (N, n_task))."""
    worst, q = 0.0, None
    for p in pts:
        q = robot.inverse_kinematics(p, q_guess=q)
        worst = max(worst, robot.singularity_measure(q))
    return worst


def sampling_rate(R: Results) -> Figure | None:
    """The paper's gains in free space at each studied rate: spectral radius and measured error."""
    from ccrobot.experiments.stability import zero_weight_loop

    runs = sorted(R.group("sampling_rate"), key=lambda o: float(o.spec.params["rate_hz"]))
    if not runs:
        return None
    hz = np.array([float(o.spec.params["rate_hz"]) for o in runs])
    loops = [zero_weight_loop(o.config) for o in runs]
    rho = np.array([loop.spectral_radius for loop in loops])
    ring = np.array([float(np.min(loop.eigenvalues.real)) for loop in loops])
    rms = np.array([1e3 * (o.metric("rms_position_error_m") or np.nan) for o in runs])
    mx = np.array([1e3 * (o.metric("max_position_error_m") or np.nan) for o in runs])
    fig = Figure(figsize=(7.5, 5.5))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.semilogx(hz, rho, "o-", color="tab:purple", label="spectral radius max |z|")
    ax1.semilogx(hz, ring, "v--", color="tab:red", label="most negative real eigenvalue")
    for level in (1.0, -1.0):
        ax1.axhline(level, color="k", ls=":", lw=1)
    ax1.set_ylabel("zero-weight loop")
    ax1.legend(fontsize=7)
    ax1.set_title("Paper's gains in free space (no environment, no task scaling)")
    ax2.loglog(hz, rms, "o-", label="RMS ‖(x, y) − (x_c, y_c)‖")
    ax2.loglog(hz, mx, "s--", label="max")
    for o, h, e in zip(runs, hz, rms, strict=True):
        sat = (o.metrics or {}).get("saturation_events")
        tag = "diverged" if o.status == "diverged" else f"{sat} sat." if sat else ""
        if tag and np.isfinite(e):
            ax2.annotate(tag, (h, e), textcoords="offset points", xytext=(4, 6), fontsize=7)
    ax2.set_xlabel("control rate [Hz] (plant.dt = 1/rate)")
    ax2.set_ylabel("position error [mm]")
    ax2.legend(fontsize=7)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def wrench_unit(coordinate: str) -> str:
    """The unit of the wrench on a task coordinate: N on ``x y z``, N m on an angle."""
    return "N" if coordinate in ("x", "y", "z") else "N m"


def controlled_axes(config) -> dict[str, list[int]]:
    """A run's task axes by role: ``position`` / ``angle`` (position-controlled, by unit), ``force``.

    From the run's robot and ``impedance.mode`` (every axis is position-controlled
    without the impedance filter).
    """
    from ccrobot.experiments.build import impedance_modes
    from ccrobot.model.loader import load_scenario_robot

    robot = load_scenario_robot(config)
    modes = impedance_modes(config, robot) if config["impedance.enabled"] else []
    modes = modes or ["position"] * robot.n_task
    out: dict[str, list[int]] = {"position": [], "angle": [], "force": []}
    for i, (c, m) in enumerate(zip(robot.task_coordinates, modes, strict=True)):
        if m == "force":
            out["force"].append(i)
        else:
            out["position" if c in ("x", "y", "z") else "angle"].append(i)
    return out


#: Line styles of the spatial comparison by run role (``RunSpec.params["role"]``).
_SPATIAL_STYLES = {
    "pd": ("FL-PD", "tab:red", "-"),
    "nn": ("NN", "tab:blue", "-"),
    "frozen": ("NN frozen (η = 0)", "tab:gray", "--"),
    "partitioned": ("NN partitioned", "tab:green", ":"),
}


def spatial_pair(R: Results, names: list[str]) -> Figure | None:
    """FL-PD vs NN on one spatial robot: tracking error of the position-controlled axes, force.

    ``names``: the pair's runs (and variants) in :data:`_SPATIAL_STYLES` roles; runs
    without a result are left out. Top: ``‖x − x_c‖`` over the position-controlled
    position axes [mm] (and angle axes [mrad], when present); bottom: the first
    force-controlled axis' contact force against ``F_d`` [N].
    """
    from ccrobot.model.loader import load_scenario_robot

    runs = [(n, R[n]) for n in names if R[n] is not None and R.log(n) is not None]
    if not runs:
        return None
    first = runs[0][1].config
    task = load_scenario_robot(first).task_coordinates
    axes_of = controlled_axes(first)
    panels = [k for k in ("position", "angle", "force") if axes_of[k]]
    fig = Figure(figsize=(7.5, 2.6 * len(panels)))
    axes = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True))
    for name, o in runs:
        log = R.log(name)
        label, color, style = _SPATIAL_STYLES.get(o.spec.params.get("role", ""), (name, None, "-"))
        t = log["t"]
        for ax, kind in zip(axes, panels, strict=True):
            idx = axes_of[kind]
            if kind == "force":
                i = idx[0]
                ax.plot(t, log["F"][:, i], style, color=color, lw=0.9, label=label)
                continue
            e = np.linalg.norm(log["x"][:, idx] - log["xc"][:, idx], axis=1)
            ax.plot(t, 1e3 * e, style, color=color, lw=0.9, label=label)
    t0 = float((runs[0][1].metrics or {}).get("eval_window_s", [0.0])[0])
    for ax, kind in zip(axes, panels, strict=True):
        names_k = " ".join(task[i] for i in axes_of[kind])
        if kind == "force":
            fd = R.log(runs[0][0])["Fd"][:, axes_of["force"][0]]
            ax.plot(R.log(runs[0][0])["t"], fd, "k--", lw=1.0, label="$F_d$")
            c = task[axes_of["force"][0]]  # the axis drawn
            ax.set_ylabel(f"F on {c} [{wrench_unit(c)}]")
        else:
            unit = "mm" if kind == "position" else "mrad"
            ax.set_ylabel(f"‖x − x_c‖ on {names_k} [{unit}]")
            ax.set_yscale("log")
            top = ax.get_ylim()[1]
            ax.set_ylim(top * 1e-4, top)  # the runs start on x_c: no decades of zeros
        if t0 > 0:
            ax.axvline(t0, color="gray", lw=0.8, ls=":", label="window start")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    robot = str(first["robot"])
    axes[0].set_title(f"{robot}: FL-PD vs NN impedance control (error against x_c)")
    fig.tight_layout()
    return fig
