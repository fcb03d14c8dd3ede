"""Side-by-side comparison of run directories: a metrics table and overlaid plots.

:func:`compare_runs` writes into ``out_dir``:

* ``comparison.md``: a Markdown table, one column per run, one row per metric
  (the lowest error of each error row in bold), followed by the figures;
* ``position_error.png``: ``‖p − p_c‖`` over the position axes present
  (``x y z``) [mm] over time, and ``‖θ − θ_c‖`` over the angle axes present
  (``roll pitch yaw``; ``ψ − ψ_c`` on a planar robot) [mrad] where there are any;
* ``force.png``: the contact force ``F`` (the force on the environment) per
  position axis present [N], with the force set-point dashed where force control is on.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ccrobot.errors import ConfigError, OutputError

if TYPE_CHECKING:
    from ccrobot.experiments.runner import RunResult

#: Metric rows in table order; other numeric metrics follow alphabetically.
METRIC_ORDER = (
    "rms_position_error_m",
    "max_position_error_m",
    "rms_position_error_desired_m",
    "rms_orientation_error_rad",
    "rms_orientation_error_desired_rad",
    "rms_force_error_N",
    "mean_force_N",
    "max_torque_Nm",
    "saturation_events",
    "max_constraint_residual_m",
    "energy_drift_rel",
    "simulated_s",
    "realtime_factor",
    "diverged",
)
_SKIP = {"eval_window_s", "scenario", "wall_time_s", "duration_s"}
_BOLD_MIN = ("_error_m", "_error_rad", "_error_N", "_error_desired_m", "_error_desired_rad")

MARKDOWN_NAME = "comparison.md"
POSITION_PNG = "position_error.png"
FORCE_PNG = "force.png"


def run_labels(dirs: Sequence[str | Path]) -> list[str]:
    """Distinct column labels: directory names, prefixed with parents where names repeat."""
    paths = [Path(d).resolve() for d in dirs]
    labels = [p.name for p in paths]
    depth = 1
    while len(set(labels)) < len(labels) and depth < 8:
        depth += 1
        labels = ["/".join(p.parts[-depth:]) for p in paths]
    if len(set(labels)) < len(labels):
        labels = [f"{lab} [{k}]" for k, lab in enumerate(labels)]
    return labels


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "–" if not math.isfinite(v) else f"{v:.4g}"
    # Markdown viewers render inline HTML: escape it (and the table separator)
    return html.escape(str(v), quote=False).replace("|", "\\|")


def _load_all(dirs: Sequence[str | Path]) -> list[RunResult]:
    from ccrobot.experiments.runner import load_run

    if len(dirs) < 1:
        raise ConfigError("compare_runs needs at least one run directory (two or more to compare)")
    runs = []
    for d in dirs:
        if not Path(d).is_dir():
            raise OutputError(f"{d}: no such run directory")
        runs.append(load_run(d))
    return runs


def metrics_table(runs: Sequence[RunResult], labels: Sequence[str]) -> str:
    """Markdown table: a column per run, rows for the configuration and every metric."""
    if len(runs) != len(labels):
        raise ConfigError(f"{len(runs)} runs but {len(labels)} labels")
    keys = [k for k in METRIC_ORDER if any(k in r.metrics for r in runs)]
    extra = sorted(
        {
            k
            for r in runs
            for k, v in r.metrics.items()
            if k not in _SKIP and k not in keys and (v is None or isinstance(v, (int, float)))
        }
    )
    keys += extra
    head = "| | " + " | ".join(_fmt(lab) for lab in labels) + " |"
    rule = "|---|" + "---:|" * len(runs)
    rows = [head, rule]
    info = (
        ("scenario", lambda r: r.config.name),
        ("robot", lambda r: r.config["robot"]),
        ("controller", lambda r: r.config["controller.type"]),
        ("environment", lambda r: r.config["environment.kind"]),
        ("duration_s", lambda r: float(r.config["duration"])),
    )
    for name, get in info:
        rows.append(f"| {name} | " + " | ".join(_fmt(get(r)) for r in runs) + " |")
    for k in keys:
        vals = [r.metrics.get(k) for r in runs]
        cells = [_fmt(v) for v in vals]
        nums = [
            v
            for v in vals
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        ]
        if k.endswith(_BOLD_MIN) and len(runs) > 1 and len(nums) > 1:
            best = min(abs(v) for v in nums)
            cells = [
                f"**{c}**"
                if isinstance(v, (int, float))
                and not isinstance(v, bool)
                and math.isfinite(v)
                and abs(v) == best
                else c
                for c, v in zip(cells, vals, strict=True)
            ]
        rows.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


_POSITION = ("x", "y", "z")
_ANGLES = ("roll", "pitch", "yaw")


def _task_indices(run: RunResult) -> dict[str, int]:
    """Task index of every coordinate of the run's robot."""
    from ccrobot.model.loader import load_scenario_robot

    return {c: i for i, c in enumerate(load_scenario_robot(run.config).task_coordinates)}


def _figures(runs: Sequence[RunResult], labels: Sequence[str], out_dir: Path) -> tuple[Path, Path]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    idx = [_task_indices(r) for r in runs]
    kinds = [
        (names, unit)
        for names, unit in ((_POSITION, "mm"), (_ANGLES, "mrad"))
        if any(c in ix for ix in idx for c in names)
    ]
    fig = Figure(figsize=(8, 2.1 + 2.2 * len(kinds)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(kinds), 1, sharex=True, squeeze=False)[:, 0]
    for r, lab, ix in zip(runs, labels, idx, strict=True):
        t, x, xc = r.log["t"], r.log["x"], r.log["xc"]
        for ax, (names, _) in zip(axes, kinds, strict=True):
            sel = [ix[c] for c in names if c in ix]
            if not sel:
                continue
            if len(sel) == 1 and names is _ANGLES:  # one angle: its signed error
                e = x[:, sel[0]] - xc[:, sel[0]]
            else:
                e = np.linalg.norm(x[:, sel] - xc[:, sel], axis=1)
            ax.plot(t, 1000 * e, lw=1.2, label=lab)
    for ax, (names, unit) in zip(axes, kinds, strict=True):
        present = [c for c in names if any(c in ix for ix in idx)]
        if names is _ANGLES and len(present) == 1:
            sym = {"roll": "φ", "pitch": "θ", "yaw": "ψ"}[present[0]]
            ax.set_ylabel(f"{sym} − {sym}_c [{unit}]")
        else:
            ax.set_ylabel(f"‖e‖ on {' '.join(present)} [{unit}]")
    axes[0].set_title("Tracking error against the commanded trajectory", fontsize=10)
    axes[-1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    p_pos = out_dir / POSITION_PNG
    fig.savefig(p_pos, dpi=110)

    force_axes = [c for c in _POSITION if any(c in ix for ix in idx)] or ["x"]
    fig = Figure(figsize=(8, 0.6 + 2.45 * len(force_axes)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(force_axes), 1, sharex=True, squeeze=False)[:, 0]
    for r, lab, ix in zip(runs, labels, idx, strict=True):
        t, F = r.log["t"], r.log["F"]
        fd = r.log.get("Fd")
        modes = list(r.config["impedance.mode"]) if r.config["impedance.enabled"] else []
        for ax, c in zip(axes, force_axes, strict=True):
            i = ix.get(c)
            if i is None:
                continue
            (line,) = ax.plot(t, F[:, i], lw=1.2, label=lab)
            if fd is not None and i < len(modes) and modes[i] == "force":
                ax.plot(t, fd[:, i], "--", color=line.get_color(), lw=1.0, label=f"{lab}: F_d")
    for ax, c in zip(axes, force_axes, strict=True):
        ax.set_ylabel(f"F_{c} [N]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title("Contact force on the environment", fontsize=10)
    axes[-1].set_xlabel("t [s]")
    p_force = out_dir / FORCE_PNG
    fig.savefig(p_force, dpi=110)
    return p_pos, p_force


def compare_runs(dirs: Sequence[str | Path], out_dir: str | Path) -> Path:
    """Compare run directories side by side.

    Args:
        dirs: Run directories (two or more to compare; one is accepted).
        out_dir: Output directory (created).

    Returns:
        The Markdown file ``out_dir/comparison.md`` (table, then links to the PNGs).

    Raises:
        OutputError: a directory is missing or ``out_dir`` cannot be written.
        CcrobotError: a directory is not a complete run.
    """
    runs = _load_all(dirs)
    labels = run_labels(dirs)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        p_pos, p_force = _figures(runs, labels, out)
        md = [
            f"# Run comparison ({len(runs)} runs)",
            "",
            "Runs: "
            + ", ".join(f"`{lab}` = `{Path(d)}`" for lab, d in zip(labels, dirs, strict=True)),
            "",
            metrics_table(runs, labels),
            "Errors are against the commanded trajectory x_c (x_d without an impedance filter) over each run's "
            "evaluation window; the lowest error in each error row is bold.",
            "",
            f"![position error]({p_pos.name})",
            "",
            f"![contact force]({p_force.name})",
            "",
        ]
        path = out / MARKDOWN_NAME
        path.write_text("\n".join(md), encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"{out}: cannot write the comparison ({exc})") from None
    return path


__all__ = [
    "FORCE_PNG",
    "MARKDOWN_NAME",
    "METRIC_ORDER",
    "POSITION_PNG",
    "compare_runs",
    "metrics_table",
    "run_labels",
]
