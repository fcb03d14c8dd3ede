"""The content of ``report.html`` / ``report.md``: sections, tables, figures, captions.

Captions state what the paper reported and what we measured; numbers come
from the runs (:class:`~ccrobot.report.results.Results`) and the claims.
Optional parts written by other modules are used when importable:
``ccrobot.experiments.fixed_point.fixed_point_demo`` (fixed-point vn
demonstration), ``ccrobot.viz.workspace.workspace_figure`` (workspace map;
otherwise :func:`ccrobot.report.figures.workspace_map`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ccrobot.report import figures as F
from ccrobot.report.claims import impedance_achievable
from ccrobot.report.claims.verdicts import verdict_text
from ccrobot.report.html import Code, Document, Fig, Link, Para, Section, Table
from ccrobot.report.results import Results
from ccrobot.report.runset import GROUPS, RunSpec


@dataclass
class SessionInfo:
    """What the report says about how it was produced."""

    quick: bool
    executor: str
    engine: str
    engine_note: str
    runs_wall_s: float
    executed: int
    resumed: int
    ccrobot_version: str
    git: str | None
    animations: dict[str, str]  # run name → relative path of its animation HTML
    animation_note: str | None = None
    earlier_sessions: list[dict[str, Any]] = field(
        default_factory=list
    )  # manifest "sessions" before this one


def fmt(v: Any, digits: int = 3) -> str:
    """Compact number formatting; ``None`` → ``—``."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(float(v)):
            return str(v)
        return f"{float(v):.{digits}g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x, digits) for x in v) + "]"
    return str(v)


def _mm(R: Results, name: str, key: str) -> str:
    v = R.metric(name, key)
    return fmt(None if v is None else 1e3 * v)


def _fig(name: str, fig: Figure | None, caption: str, missing: str) -> list:
    if fig is None:
        return [Para(f"{name}: no figure ({missing}).")]
    return [Fig(name, caption, F.png_bytes(fig))]


def _claim_cells(c: dict[str, Any]) -> tuple[str, str]:
    m, t, o, pv = c["measured"], c["threshold"], c["op"], c.get("part_verdicts", {})
    if len(m) <= 6:
        meas = (
            "; ".join(f"{k} = {fmt(v)}" + ("" if k in t else " (reported)") for k, v in m.items())
            or "nothing measured"
        )
        thr = "; ".join(f"{k} {o[k]} {fmt(t[k])}" for k in m if k in t)
        return meas, thr
    n_pass = sum(1 for v in pv.values() if v == "PASS")
    failing = [k for k, v in pv.items() if v != "PASS"]
    meas = f"{n_pass}/{len(m)} parts pass" + (
        f"; failing: {', '.join(failing[:6])}" + (" …" if len(failing) > 6 else "")
        if failing
        else ""
    )
    rules = sorted(
        {
            f"{k.split('.')[-1]} {o[k]} "
            + ("scaled" if "_scaled." in k and o[k] != "==" else fmt(t[k]))
            for k in m
            if k in t
        }
    )
    return meas, "; ".join(rules)


def claims_table(claims: list[dict[str, Any]]) -> Table:
    rows = []
    for c in claims:
        meas, thr = _claim_cells(c)
        w = c.get("eval_window_s")
        win = f"[{fmt(w[0])}, {fmt(w[1])}]" if w else "—"
        rows.append([c["id"], c["claim"], c["paper_says"], meas, thr, win, verdict_text(c)])
    return Table(
        ["id", "claim (rule)", "paper says", "measured", "threshold", "window [s]", "verdict"],
        rows,
        verdict_column=6,
    )


#: Runs whose first 2 s are reported (headline runs and the shipped actuator-failure scenario).
TRANSIENT_RUNS: tuple[tuple[str, str], ...] = (
    ("C2", "fig2_pd"),
    ("C2", "fig3_nn_position"),
    ("C2", "fig3_nn_position_frozen"),
    ("C6", "fig4_nn_force"),
    ("C7", "free_to_contact"),
    ("C9", "fault_4rrr_aware"),
    ("C9", "fault_4rrr_aware_qp"),
)


def transients_table(claims: list[dict[str, Any]]) -> Table:
    """The first 2 s of the headline runs (from the claims' ``first_2s`` evidence)."""
    rows = []
    by_id = {c["id"]: c for c in claims}
    for cid, name in TRANSIENT_RUNS:
        tr = (by_id.get(cid, {}).get("evidence", {}).get("first_2s") or {}).get(name)
        if tr is None:
            continue
        settle = tr.get("force_settling_s")
        rows.append(
            [
                name,
                fmt(tr["window_s"]),
                fmt(tr.get("max_error_mm")),
                fmt(tr.get("rms_error_mm")),
                fmt(tr.get("force_overshoot_N")),
                "not settled" if tr.get("force_settled") is False else fmt(settle),
            ]
        )
    return Table(
        [
            "run",
            "window [s]",
            "max error [mm]",
            "RMS error [mm]",
            "force overshoot [N]",
            "force settling [s] (5 % of F_d)",
        ],
        rows,
    )


def _c2_table(c2: dict[str, Any]) -> Table:
    """C2 on equal terms: RMS position error per setting and controller (environment (44))."""
    rows = []
    for setting in ("tracking", "impedance"):
        e = c2["evidence"].get(setting) or {}
        errs = e.get("rms_position_error_mm", {})
        rows.append(
            [
                setting,
                f"x_{e.get('error_against', '?')[-1]}",
                *(fmt(v) for v in errs.values()),
                fmt(c2["measured"].get(f"nn_over_pd_{setting}")),
                fmt(c2["measured"].get(f"nn_over_frozen_{setting}")),
            ]
        )
    return Table(
        [
            "setting (env. 44)",
            "error against",
            "NN [mm]",
            "FL-PD [mm]",
            "frozen [mm]",
            "NN / PD (judged)",
            "NN / frozen (reported)",
        ],
        rows,
    )


def _window_text(R: Results, name: str) -> str:
    o = R[name]
    w = (o.metrics or {}).get("eval_window_s") if o is not None else None
    return f"window [{fmt(w[0])}, {fmt(w[1])}] s" if w else "no window"


def _claim(claims: list[dict[str, Any]], cid: str) -> dict[str, Any]:
    return next(c for c in claims if c["id"] == cid)


def _durations_table(specs: list[RunSpec], R: Results) -> Table:
    rows = []
    for g in GROUPS:
        runs = [s for s in specs if s.group == g]
        if not runs:
            continue
        durs = sorted({float(R[s.name].config["duration"]) for s in runs})
        evs = sorted({float(R[s.name].config["metrics.eval_start"]) for s in runs})
        notes = sorted({s.note for s in runs if s.note})
        rows.append(
            [
                g,
                str(len(runs)),
                ", ".join(f"{d:g}" for d in durs),
                ", ".join(f"{e:g}" for e in evs),
                "; ".join(notes) or "",
            ]
        )
    return Table(["group", "runs", "duration [s]", "eval window start [s]", "note"], rows)


def _section2(quick: bool, n_instances: int) -> list:
    from ccrobot.symbolic.section2 import CONVENTIONS, EQUATIONS, HOLD_TOLERANCE, verify_section2

    rep = verify_section2(n_instances=n_instances, seed=0)
    rows = []
    for conv in CONVENTIONS:
        for eq in EQUATIONS:
            v = rep.verdict(eq, conv)
            rows.append(
                [
                    f"({eq})",
                    conv,
                    "holds" if v.holds_as_printed else "FAILS",
                    f"{v.max_residual:.2e}",
                    v.corrected or "—",
                    f"{v.corrected_max_residual:.2e}",
                ]
            )
    blocks: list = [
        Para(
            f"Paper Section 2 (eqs. 12–21) checked with CasADi against the exact coupled robot–environment dynamics on "
            f"{n_instances} random instances per sign convention (seed 0); an equation holds as printed when its relative "
            f"residual is ≤ {HOLD_TOLERANCE:g} on every instance. 'paper': τf = +Jhᵀ F as printed; 'reaction': F is the "
            f"force on the environment (ccrobot's convention)."
        ),
        Table(
            [
                "eq.",
                "convention",
                "as printed",
                "max residual",
                "corrected form",
                "corrected residual",
            ],
            rows,
        ),
        Para(
            f"PD law (16), free motion, SPD gains: stable as printed: {rep.pd_law_16.stable_as_printed} "
            f"(max Re λ = {rep.pd_law_16.max_real_eig_printed:.3g} 1/s); stable form: {rep.pd_law_16.stable_form} "
            f"(max Re λ = {rep.pd_law_16.max_real_eig_stable:.3g} 1/s)."
        ),
    ]
    blocks += [Para("Ω: " + n) for n in rep.omega_notes]
    blocks.append(Code(json.dumps(rep.to_json_dict(), indent=1)))
    return blocks


#: Report inputs that are pure functions of the robot file or the run-set size, computed once
#: per process (a resumed reproduction, or a test session, rebuilds the document several times).
_MEMO: dict[tuple, Any] = {}


def _memo(key: tuple, compute: Callable[[], Any]) -> Any:
    if key not in _MEMO:
        _MEMO[key] = compute()
    return _MEMO[key]


def _workspace_grid(robot: Any) -> Any:
    """The workspace grid of ``robot`` at its home yaw (keyed by the robot file's digest)."""
    import hashlib

    from ccrobot.viz.workspace import workspace_grid

    digest = hashlib.sha256(robot.description.xml.encode("utf-8")).hexdigest()
    return _memo(("workspace_grid", digest), lambda: workspace_grid(robot))


def _fixed_point(quick: bool) -> list:
    try:
        from ccrobot.experiments.fixed_point import fixed_point_demo
    except ImportError:
        return [
            Para(
                "Fixed-point vn force-tracking demonstration: not available in this build (ccrobot.experiments.fixed_point is not installed)."
            )
        ]
    try:
        demo = _memo((fixed_point_demo, bool(quick)), lambda: fixed_point_demo(quick))
        summary = demo.get("summary", {})
        draw: Callable[[Figure], Any] = demo["figure"]
        fig = Figure(figsize=(7.5, 4.5))
        draw(fig)
        png = F.png_bytes(fig)
    except Exception as exc:  # another module's failure is reported, not fatal
        return [Para(f"Fixed-point vn demonstration failed: {type(exc).__name__}: {exc}")]
    rows = [[str(k), fmt(v) if not isinstance(v, str) else v] for k, v in summary.items()]
    verdict = next((v for v in summary.values() if isinstance(v, str)), "")
    return [
        Table(["quantity", "value"], rows),
        Fig(
            "fixed_point_vn",
            "Paper Sec. 2, eq. (17): an appropriate vn approaching Δ forces F → Fd. Measured on the plant with the "
            f"closed-form fixed point vn = Δ(vn) of the corrected Δ (reaction convention, environment (44)): {verdict}",
            png,
        ),
    ]


def _workspace(specs: list[RunSpec], R: Results, n_grid: int) -> list:
    from ccrobot.experiments.trajectory import trajectory_from_config
    from ccrobot.model.loader import load_scenario_robot

    ref = R["fig3_nn_position"] or next(iter(R.outcomes.values()), None)
    if ref is None:
        return [Para("no runs: no workspace map")]
    robot = load_scenario_robot(ref.config)
    trajs: dict[str, np.ndarray] = {}
    for name, label in (
        ("fig3_nn_position", "x_d, eqs. (41)–(43) (Fig. 2, 3)"),
        ("fig4_nn_force", "Fig. 4: X, Ψ tracked, y at the force set-point"),
    ):
        o = R[name]
        if o is None:
            continue
        tr = trajectory_from_config(o.config, robot)
        trajs[label] = np.array([tr(float(t))[0] for t in np.linspace(0.0, 1.0, 101)])
    pts = next(iter(trajs.values()), np.array([robot.home_pose]))
    worst = F.trajectory_condition(robot, pts)
    note = ""
    fig = None
    try:
        from ccrobot.viz.workspace import workspace_figure

        fig = workspace_figure(robot, pts, grid=_workspace_grid(robot))
        summary = None
    except ImportError:
        pass
    except Exception as exc:
        note = f" (ccrobot.viz.workspace failed: {type(exc).__name__}: {exc}; our own map instead)"
    if fig is None:
        fig, summary = F.workspace_map(robot, trajs, n_grid)
    cap = (
        f"Workspace and actuation conditioning of {robot.name} (the paper gives no geometry; ours is in the URDF). "
        f"The paper's trajectory (41)–(43) has a largest actuation condition number of {worst:.3g} along it (yaw "
        f"column scaled by L = {robot.characteristic_length:.3g} m)."
    )
    if summary:
        cap += f" Grid {summary['grid_points']} points at ψ = π/2: {100 * summary['reachable_fraction']:.0f} % reachable, median condition number {summary['median_condition_number']:.3g}."
    return [Fig("workspace", cap + note, F.png_bytes(fig))]


def _n_task(cfg: Any) -> int:
    """Task dimension of a run's robot."""
    from ccrobot.model.loader import load_scenario_robot

    return load_scenario_robot(cfg).n_task


def _yaw_gain(cfg: Any) -> tuple[float, float]:
    """``(K_ψ, s_ψ)``: the zero-weight NN's yaw damping ``(K_v + ρ Z_M) s²`` and its task scale."""
    from ccrobot.experiments.config import vector

    n = _n_task(cfg)
    kv, rho, s = (
        vector(cfg[k], n, k) for k in ("controller.kv", "controller.rho", "controller.task_scale")
    )
    zm = float(cfg["controller.zm"])
    return float((kv[-1] + rho[-1] * zm) * s[-1] ** 2), float(s[-1])


def _sampling_rate(R: Results) -> list:
    """The sampling-rate study: spectral radius and measured error per rate, and what follows."""
    from ccrobot.experiments.stability import NYQUIST_MARGIN, zero_weight_loop

    runs = sorted(R.group("sampling_rate"), key=lambda o: float(o.spec.params["rate_hz"]))
    if not runs:
        return [Para("No sampling-rate run in this set.")]
    rows = []
    J = K = None
    for o in runs:
        loop = zero_weight_loop(o.config)
        J = float(loop.mass[-1, -1])
        K, _ = _yaw_gain(o.config)
        m = o.metrics or {}
        rows.append(
            [
                f"{float(o.spec.params['rate_hz']):g}",
                fmt(1e3 * loop.period),
                fmt(loop.spectral_radius, 4),
                fmt(K * loop.period / J),
                fmt(float(np.min(loop.eigenvalues.real)), 3),
                o.status,
                _mm(R, o.spec.name, "rms_position_error_m"),
                _mm(R, o.spec.name, "max_position_error_m"),
                _mm(R, o.spec.name, "rms_orientation_error_rad"),
                fmt(m.get("saturation_events")),
            ]
        )
    spec0 = runs[0].spec
    skip = ("duration", "control.rate_hz", "plant.dt", "metrics.eval_start", "metrics.eval_end")
    sets = " ".join(f"--set {k}={v}" for k, v in spec0.overrides if k not in skip)
    rates = " ".join(f"--rate {float(o.spec.params['rate_hz']):g}" for o in runs)
    moved = [
        f"{o.spec.name} ({o.spec.note})"
        for o in R.outcomes.values()
        if o.spec.note.startswith("run at ") and o.spec.group != "sampling_rate"
    ]
    ftc = R["free_to_contact"]
    k_s, s_psi = _yaw_gain(ftc.config) if ftc is not None else (None, None)
    return _fig(
        "sampling_rate",
        F.sampling_rate(R),
        "The paper states no control rate (1 kHz is ccrobot's choice). With the paper's isotropic gains and no "
        f"environment the zero-weight yaw loop is u_ψ = K_ψ r_ψ with K_ψ = K_v + ρ Z_M = {fmt(K)} N m s/rad on the "
        f"platform's yaw inertia J_ψ = {fmt(J, 3)} kg m²: sampled with a zero-order hold the yaw-rate mode sits near "
        "z = 1 − K_ψ T / J_ψ, unstable once K_ψ T / J_ψ > 2. Spectral radius (top) and measured error (bottom) per "
        "rate; each run's window as the other runs.",
        "no sampling-rate run has a result",
    ) + [
        Table(
            [
                "rate [Hz]",
                "T [ms]",
                "spectral radius",
                "K_ψ T / J_ψ",
                "most negative real eigenvalue",
                "status",
                "RMS position [mm]",
                "max position [mm]",
                "RMS orientation [mrad]",
                "saturation events",
            ],
            rows,
        ),
        Para(
            "The spectral radius is the one the command below prints (zero weights, linearized about rest at home, "
            "exact ZOH of the plant; --learning adds the first-order weight update):"
        ),
        Code(f"ccrobot stability {spec0.scenario} {sets} {rates}"),
        Para(
            "A stable linear loop can still ring: an eigenvalue near −1 is a mode that alternates sign tick to tick, "
            "which friction and the torque limits keep exciting (the saturation events). Consequence for the runs: "
            "free_to_contact and the environment grid points run at the lowest studied rate whose zero-weight loop is "
            f"stable with margin (spectral radius < 1 and no eigenvalue below {NYQUIST_MARGIN:g}), computed per run, "
            "without task_scale: "
            + ("; ".join(moved) if moved else "none needed a higher rate")
            + ". controller.task_scale stays an option, and it is a gain change, not only a change of coordinates: the "
            "law works in s ⊙ x with the wrench s ⊙ F', so every yaw gain is multiplied by s² (s = 0.06: K_ψ = "
            f"{fmt(K)} → {fmt(K * 0.06**2 if K is not None else None)} N m s/rad)."
            + (
                f" (free_to_contact here: s_ψ = {fmt(s_psi)}, K_ψ = {fmt(k_s)}.)"
                if s_psi is not None
                else ""
            )
        ),
    ]


def _xy_stiffness(cfg: Any) -> float:
    """The zero-weight NN's stiffness on x: ``(K_v + ρ Z_M) Λ s²`` [N/m]."""
    from ccrobot.experiments.config import vector

    n = _n_task(cfg)
    kv, rho, lam, s = (
        vector(cfg[k], n, k)
        for k in ("controller.kv", "controller.rho", "controller.lambda", "controller.task_scale")
    )
    return float((kv[0] + rho[0] * float(cfg["controller.zm"])) * lam[0] * s[0] ** 2)


#: Rows of the variants table: run name → what it is.
_VARIANT_ROWS = {
    "fig3_nn_position": "paper's single NN (Fig. 3)",
    "fig3_nn_position_frozen": "its frozen twin (eta1 = eta2 = 0)",
    "ablation_no_fhat": "single NN, f_hat left out of the force",
    "ablation_fixed_robust_gain": "single NN, robust gain frozen at rho*Z_M",
    "variant_nn_partitioned": "paper's partitioned NN (three networks, eq. 33), same gains",
    "nn_tuned": "nn_tuned: partitioned, per-axis gains (beyond the paper)",
    "nn_tuned_frozen": "nn_tuned frozen twin",
    "nn_tuned_free": "nn_tuned without environment (error against x_d)",
}


def _variants(R: Results, claims: list[dict[str, Any]]) -> list:
    """Learning ablations and NN variants side by side, and the nn_tuned targets."""
    from ccrobot.experiments.stability import zero_weight_loop
    from ccrobot.report.claims.thresholds import TUNED_FROZEN_RATIO, TUNED_RMS_MM

    base = R.metric("fig3_nn_position", "rms_position_error_m")
    rows = []
    for name, what in _VARIANT_ROWS.items():
        o = R[name]
        if o is None:
            continue
        e = o.metric("rms_position_error_m")
        rows.append(
            [
                name,
                what,
                o.status,
                _mm(R, name, "rms_position_error_m"),
                _mm(R, name, "rms_position_error_desired_m"),
                _mm(R, name, "rms_orientation_error_rad"),
                fmt((o.metrics or {}).get("saturation_events")),
                fmt(None if e is None or not base else e / base),
                _window_text(R, name),
            ]
        )
    if not rows:
        return [Para("No variant run in this set.")]
    c8 = _claim(claims, "C8")
    tuned, frozen, free = (R[n] for n in ("nn_tuned", "nn_tuned_frozen", "nn_tuned_free"))
    parts = []
    if tuned is not None and frozen is not None and free is not None:
        e = tuned.metric("rms_position_error_m")
        ef = frozen.metric("rms_position_error_m")
        efree = free.metric("rms_position_error_desired_m")
        ratio = None if e is None or ef is None or not e > 0 else ef / e
        checks = [
            (
                f"RMS error against x_c {fmt(None if e is None else 1e3 * e)} mm ≤ {TUNED_RMS_MM:g} mm",
                e is not None and 1e3 * e <= TUNED_RMS_MM,
            ),
            (
                f"frozen twin {fmt(ratio)}× worse ≥ {TUNED_FROZEN_RATIO:g}×",
                ratio is not None and ratio >= TUNED_FROZEN_RATIO,
            ),
            (
                f"free space: RMS error against x_d {fmt(None if efree is None else 1e3 * efree)} mm ≤ "
                f"{TUNED_RMS_MM:g} mm, status {free.status}",
                efree is not None and 1e3 * efree <= TUNED_RMS_MM and free.status == "complete",
            ),
        ]
        w = (tuned.metrics or {}).get("eval_window_s")
        indicative = "" if w == [2.0, 10.0] else " (indicative: the targets are set for [2, 10] s)"
        log = R.log("nn_tuned_free")
        step = (
            1e3 * float(np.max(np.linalg.norm(np.diff(log["xd"][:, :2], axis=0), axis=1)))
            if log is not None and log["xd"].shape[0] > 1
            else None
        )
        k_psi, _ = _yaw_gain(free.config)
        loop = zero_weight_loop(free.config)
        J, T = float(loop.mass[-1, -1]), loop.period
        stiff = (
            _xy_stiffness(tuned.config) / _xy_stiffness(R["fig3_nn_position"].config)
            if R["fig3_nn_position"] is not None
            else None
        )
        parts.append(
            Para(
                f"nn_tuned targets{indicative}: "
                + "; ".join(f"{t}: {'PASS' if ok else 'FAIL'}" for t, ok in checks)
                + f". The reference moves up to {fmt(step)} mm per control tick; there is no prediction term "
                f"(the learned f_hat and the feedback on r = ė + Λe carry the tracking). Its yaw gain K_v + ρ Z_M = "
                f"{fmt(k_psi)} N m s/rad keeps the free-space yaw loop stable at {1.0 / T:g} Hz (K T / J = "
                f"{fmt(k_psi * T / J)}, spectral radius {fmt(loop.spectral_radius, 4)}); its x, y zero-weight "
                f"stiffness (K_v + ρ Z_M) Λ is {fmt(stiff)}× the paper's."
            )
        )
    return [
        Para(
            "Learning separated from gain (C8) and the NN variants, each against the paper's single NN "
            f"(last column: RMS error / single NN's). C8 ablation parts: f_hat left out "
            f"{fmt(c8['measured'].get('ablation_no_fhat_over_nn'))}×, robust gain frozen "
            f"{fmt(c8['measured'].get('ablation_fixed_robust_gain_over_nn'))}× (C8 {c8['verdict']})."
        ),
        Table(
            [
                "run",
                "what",
                "status",
                "RMS vs x_c [mm]",
                "RMS vs x_d [mm]",
                "RMS orientation [mrad]",
                "saturation events",
                "/ single NN",
                "window",
            ],
            rows,
        ),
        *parts,
    ]


#: Row labels of the spatial comparison by run role (``RunSpec.params["role"]``).
_SPATIAL_ROLES = {
    "pd": "FL-PD",
    "nn": "NN (the paper's single network)",
    "frozen": "NN frozen twin (η1 = η2 = 0: the robust PD it starts as)",
    "partitioned": "NN partitioned (one network per term of eq. 33, gravity network where gravity acts)",
}


def _controlled_rms(o: Any, axes: list[int], task: tuple[str, ...]) -> float | None:
    """RMS of ``‖x − x_c‖`` over ``axes`` from the per-axis metrics (``None`` without a result)."""
    from ccrobot.experiments.runner import axis_metric_key

    vals = [o.metric(axis_metric_key(task[i])) for i in axes]
    if not axes or any(v is None for v in vals):
        return None
    return math.sqrt(sum(v * v for v in vals))


def _zero_weight_stiffness(cfg: Any, n: int) -> np.ndarray:
    """The NN at zero weights, per axis: ``(K_v + ρ Z_M) Λ s²`` [N/m, N m/rad]."""
    from ccrobot.experiments.config import vector

    kv, rho, lam, s = (
        vector(cfg[k], n, k)
        for k in ("controller.kv", "controller.rho", "controller.lambda", "controller.task_scale")
    )
    return (kv + rho * float(cfg["controller.zm"])) * lam * s**2


def _flpd_stiffness(cfg: Any, robot: Any) -> np.ndarray:
    """FL-PD at home, per axis: ``diag(M̄) K_p`` [N/m, N m/rad] (the nominal model)."""
    from ccrobot.experiments.config import vector

    n = robot.n_task
    Mbar = robot.task_dynamics(robot.q_home, np.zeros(n))[0]
    return np.diag(Mbar) * vector(cfg["controller.kp"], n, "controller.kp")


def _force_unit(task: tuple[str, ...], axis: int | None) -> str:
    """The unit of the wrench on task axis ``axis``: N on ``x y z``, N m on an angle."""
    return "N" if axis is None else F.wrench_unit(task[axis])


def _gains_text(pd_cfg: Any, nn_cfg: Any) -> str:
    """The pair's gains as its scenarios give them (scalars or per axis)."""

    def g(cfg: Any, key: str) -> str:
        return fmt(cfg[key], 4)

    return (
        f"gains: FL-PD K_p = {g(pd_cfg, 'controller.kp')}, K_v = {g(pd_cfg, 'controller.kv')}; "
        f"NN Λ = {g(nn_cfg, 'controller.lambda')}, K_v = {g(nn_cfg, 'controller.kv')}, "
        f"ρ = {g(nn_cfg, 'controller.rho')}, Z_M = {g(nn_cfg, 'controller.zm')}, "
        f"η1 = {g(nn_cfg, 'controller.eta1')}, η2 = {g(nn_cfg, 'controller.eta2')}, "
        f"{nn_cfg['controller.hidden']} hidden neurons"
    )


def _spatial_pair(R: Results, pd: str, nn: str) -> list:
    """One robot's FL-PD vs NN comparison: the table, the figure, the numbers; missing runs say so."""
    from ccrobot.experiments.runner import axis_metric_key
    from ccrobot.model.loader import load_scenario_robot
    from ccrobot.report.runset import SPATIAL_VARIANTS

    names = [pd, nn, *(f"{nn}_{k}" for k in SPATIAL_VARIANTS)]
    present = [n for n in names if R[n] is not None]
    absent = [n for n in (pd, nn) if R[n] is None]
    head = f"{pd} vs {nn}"
    if not present:
        return [Para(f"{head}: not run in this set.")]
    blocks: list = []
    if absent:
        blocks.append(Para(f"{head}: {', '.join(absent)} not run in this set."))
    ref = R[nn] or R[pd]
    cfg = ref.config
    robot = load_scenario_robot(cfg)
    task = robot.task_coordinates
    axes = F.controlled_axes(cfg)
    pos, ang, force = axes["position"], axes["angle"], axes["force"]
    fd_axis = force[0] if force else None
    pos_names = " ".join(task[i] for i in pos)
    ang_names = " ".join(task[i] for i in ang)
    header = ["run", "controller", "status", "window"]
    header += [f"RMS error on {pos_names} [mm]"] if pos else []
    header += [f"RMS error on {ang_names} [mrad]"] if ang else []
    header += ["RMS error per axis [mm, mrad]"]
    f_unit = _force_unit(task, fd_axis)
    if fd_axis is not None:
        header += [f"RMS force error on {task[fd_axis]} [{f_unit}]", f"mean force [{f_unit}]"]
    header += ["max |τ| [N m]", "saturation events"]
    rows = []
    for n in present:
        o = R[n]
        m = o.metrics or {}
        per_axis = ", ".join(
            f"{c} {fmt(None if (v := o.metric(axis_metric_key(c))) is None else 1e3 * v)}"
            for c in task
        )
        row = [
            n,
            _SPATIAL_ROLES.get(o.spec.params.get("role", ""), o.config["controller.type"]),
            o.status,
            _window_text(R, n),
        ]
        for idx in (pos, ang):
            if idx:
                e = _controlled_rms(o, idx, task)
                row.append(fmt(None if e is None else 1e3 * e))
        row.append(per_axis)
        if fd_axis is not None:
            row += [fmt(o.metric("rms_force_error_N")), fmt(o.metric("mean_force_N"))]
        row += [fmt(m.get("max_torque_Nm")), fmt(m.get("saturation_events"))]
        rows.append(row)
    table = Table(header, rows)
    # the measured comparison and the gains that explain it
    o_pd, o_nn = R[pd], R[nn]
    parts = []
    if o_pd is not None and o_nn is not None:
        for names_k, idx, unit in ((pos_names, pos, "mm"), (ang_names, ang, "mrad")):
            a, b = _controlled_rms(o_pd, idx, task), _controlled_rms(o_nn, idx, task)
            if idx and a is not None and b is not None:
                parts.append(
                    f"RMS error on {names_k}: FL-PD {fmt(1e3 * a)} {unit}, NN {fmt(1e3 * b)} "
                    f"{unit} (NN / FL-PD {fmt(b / a if a > 0 else None)})"
                )
        if fd_axis is not None:
            fa, fb = o_pd.metric("rms_force_error_N"), o_nn.metric("rms_force_error_N")
            fd = float(np.asarray(o_nn.config["impedance.Fd"], dtype=float).ravel()[fd_axis])
            parts.append(
                f"RMS force error on {task[fd_axis]} (F_d = {fmt(fd)} {f_unit}): FL-PD {fmt(fa)} "
                f"{f_unit} (mean {fmt(o_pd.metric('mean_force_N'))} {f_unit}), NN {fmt(fb)} "
                f"{f_unit} (mean {fmt(o_nn.metric('mean_force_N'))} {f_unit})"
            )
        frozen = R[f"{nn}_frozen"]
        for names_k, idx in ((pos_names, pos), (ang_names, ang)):
            if frozen is None or not idx:
                continue
            ef, en = _controlled_rms(frozen, idx, task), _controlled_rms(o_nn, idx, task)
            if ef is not None and en is not None and en > 0:
                parts.append(
                    f"learning: the frozen twin's error on {names_k} is {fmt(ef / en)}× the NN's"
                )
        parts.append(_gains_text(o_pd.config, o_nn.config))
        k_nn = _zero_weight_stiffness(o_nn.config, robot.n_task)
        k_pd = _flpd_stiffness(o_pd.config, robot)
        gains = (
            "zero-weight NN stiffness (K_v + ρ Z_M) Λ per axis "
            + ", ".join(f"{c} {v:.4g}" for c, v in zip(task, k_nn, strict=True))
            + "; FL-PD diag(M̄) K_p at home "
            + ", ".join(f"{c} {v:.4g}" for c, v in zip(task, k_pd, strict=True))
            + " [N/m, N m/rad]"
        )
        if np.allclose(k_pd, k_nn, rtol=1e-3):
            gains += " (the same loop at home: the pair differs in the model and the learning)"
        if fd_axis is not None and k_pd[fd_axis] < 0.9 * k_nn[fd_axis]:  # clearly softer
            gains += (
                f" (on {task[fd_axis]} the contact force deflects the softer FL-PD loop from "
                "x_c, and the filter's proportional force correction leaves part of that in "
                "the force)"
            )
        parts.append(gains)
    env = cfg["environment.kind"]
    controlled = " ".join(task[i] for i in (*pos, *ang))
    caption = (
        f"{robot.name} (task {' '.join(task)}): position-controlled {controlled}"
        + (f", force-controlled {task[fd_axis]}" if fd_axis is not None else "")
        + f"; environment {env}; error against the commanded x_c. "
        + ("; ".join(p for p in parts if p) + "." if parts else "")
    )
    fig = F.spatial_pair(R, present)
    blocks += _fig(f"spatial_{nn}", fig, caption, "no run of the pair has a result")
    if fig is None:
        blocks.append(Para(caption))
    blocks.append(table)
    return blocks


def _spatial(R: Results) -> list:
    """The section "Beyond the paper: spatial robots" (every pair of ``SPATIAL_PAIRS``)."""
    from ccrobot.report.runset import SPATIAL_PAIRS

    blocks: list = [
        Para(
            "Beyond the paper: no claim of the paper is attached to these runs (its robot is "
            "planar, its gravity part zero; the thresholds of claims.json do not judge them). "
            "Each robot repeats the FL-PD vs NN comparison on equal terms: the two shipped "
            "scenarios of a pair differ only in [controller], with the same robot, environment, "
            "reference, impedance filter and force set-point, evaluation window and disturbance. "
            "Each pair's caption states its gains and the two loops' stiffness at zero weights; "
            "the NN starts from zero weights."
        )
    ]
    for pd, nn in SPATIAL_PAIRS:
        blocks += _spatial_pair(R, pd, nn)
    return blocks


def _history(info: SessionInfo) -> list[Para]:
    """Earlier sessions that computed runs (their wall times are the ones that measure the set)."""
    rows = [
        f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(x['started_unix']))}: {x.get('written', x.get('executed'))} runs "
        f"computed in {x['runs_wall_s']:.1f} s (total {x.get('wall_time_s', float('nan')):.1f} s) on {x.get('executor')}"
        for x in info.earlier_sessions
        if x.get("executed") and x.get("runs_wall_s") is not None
    ]
    if not rows:
        return []
    return [Para("Earlier sessions in this directory: " + "; ".join(rows[-5:]) + ".")]


def build_document(
    specs: list[RunSpec],
    R: Results,
    claims: list[dict[str, Any]],
    info: SessionInfo,
    section2_instances: int,
    workspace_grid: int,
) -> Document:
    """The whole report."""
    doc = Document(
        "ccrobot reproduce: Mesbah-Nejad & Moallem (IFAC 2005), NN impedance control of a redundantly actuated closed-chain robot"
    )
    n_status: dict[str, int] = {}
    for o in R.outcomes.values():
        n_status[o.status] = n_status.get(o.status, 0) + 1
    verdicts = {v: sum(1 for c in claims if c["verdict"] == v) for v in ("PASS", "PARTIAL", "FAIL")}
    unjudged = [c["id"] for c in claims if c.get("not_run")]
    doc.sections.append(
        Section(
            "Summary",
            [
                Para(
                    f"ccrobot {info.ccrobot_version} (git {info.git or 'unknown'}), {'QUICK (reduced test set)' if info.quick else 'full'} run set, "
                    f"generated {time.strftime('%Y-%m-%d %H:%M:%S %Z')}. {len(specs)} runs: "
                    + ", ".join(f"{k} {v}" for k, v in sorted(n_status.items()))
                    + f"; this session computed {info.executed} and resumed {info.resumed}. Executor: {info.executor}; "
                    f"{info.engine_note}. Wall time of this session's runs: {info.runs_wall_s:.1f} s (the command prints the total)."
                ),
                *_history(info),
                Para(
                    f"Claims: {verdicts['PASS']} PASS, {verdicts['PARTIAL']} PARTIAL, {verdicts['FAIL']} FAIL. Thresholds are fixed in ccrobot/report/claims/thresholds.py and stated in every claim; verdicts follow mechanically."
                    + (
                        f" Not judged (runs they need are not in this set): {', '.join(unjudged)}."
                        if unjudged
                        else ""
                    )
                ),
                Para(
                    "Durations: the paper does not state simulation lengths. Headline runs and sweeps are budgeted for about 5 minutes on 2 cores with the numpy engine (≈ 1× real time):"
                ),
                _durations_table(specs, R),
            ],
        )
    )
    doc.sections.append(
        Section(
            "Claims",
            [claims_table(claims), Para("Details and evidence of every claim: claims.json.")],
        )
    )

    c1 = _claim(claims, "C1")
    doc.sections.append(
        Section(
            "Fig. 2: feedback-linearized PD",
            _fig(
                "fig2_pd",
                F.fig2_pd(R),
                f"Paper Fig. 2: FL-PD with Kp = 200, Kv = 10 on trajectory (41)–(43); the paper says the error decreases with Kp and "
                f"< 1 mm needs Kp ≥ 400. Measured (Kp = 200): RMS position error {_mm(R, 'fig2_pd', 'rms_position_error_m')} mm, "
                f"orientation {_mm(R, 'fig2_pd', 'rms_orientation_error_rad')} mrad ({_window_text(R, 'fig2_pd')}).",
                "run fig2_pd has no result",
            )
            + _fig(
                "fig2_kp_sweep",
                F.kp_sweep(R),
                f"Paper: Kp ≥ 400 for an error below 1 mm. Measured: the RMS error crosses 1 mm at Kp = "
                f"{fmt(c1['measured'].get('kp_at_1mm'))} (log-log interpolation; smallest sweep Kp from which it stays below: "
                f"{fmt(c1['evidence'].get('smallest_kp_below_1mm'))}; RMS error per Kp [mm]: "
                + ", ".join(
                    f"{k}: {fmt(v)}"
                    for k, v in c1["evidence"].get("rms_position_error_mm_by_kp", {}).items()
                )
                + f"); verdict {c1['verdict']}.",
                "no Kp sweep result",
            ),
        )
    )
    c2, c8 = _claim(claims, "C2"), _claim(claims, "C8")
    doc.sections.append(
        Section(
            "Fig. 3: NN impedance position control",
            _fig(
                "fig3_nn_position",
                F.fig3_nn(R),
                "Paper Fig. 3: the NN impedance position controller (10 hidden neurons, Λ = 100, Kv = 10, ρ = 1, ZM = 10, η1 = 50, "
                "η2 = 10, k = 0.1, impedance (45), environment (44)) tracks better than PD and needs no offline training. "
                f"Measured: RMS position error {_mm(R, 'fig3_nn_position', 'rms_position_error_m')} mm against x_c "
                f"(frozen twin {_mm(R, 'fig3_nn_position_frozen', 'rms_position_error_m')} mm, PD of Fig. 2 in free space "
                f"{_mm(R, 'fig2_pd', 'rms_position_error_m')} mm; {_window_text(R, 'fig3_nn_position')}). On equal terms (C2, "
                f"table below): NN/PD {fmt(c2['measured'].get('nn_over_pd_tracking'))} tracking x_d without the filter, "
                f"{fmt(c2['measured'].get('nn_over_pd_impedance'))} behind filter (45); NN/frozen "
                f"{fmt(c2['measured'].get('nn_over_frozen_tracking'))} / {fmt(c2['measured'].get('nn_over_frozen_impedance'))}; "
                f"C2 {c2['verdict']}. Learning: first/last window RMS "
                f"{fmt(c8['evidence'].get('nn_first_window_rms_mm'))} / {fmt(c8['evidence'].get('nn_last_window_rms_mm'))} mm; C8 {c8['verdict']}.",
                "run fig3_nn_position has no result",
            )
            + [_c2_table(c2)],
        )
    )
    c6 = _claim(claims, "C6")
    doc.sections.append(
        Section(
            "Fig. 4: NN impedance position/force control",
            _fig(
                "fig4_nn_force",
                F.fig4_force(R),
                "Paper Fig. 4: force in Y (FY = 1 N) with X and Ψ tracking (41), (43), desired force divided by the online stiffness "
                f"estimate. Measured: mean F_y = {fmt(c6['evidence'].get('mean_force_N'))} N (RMS force error "
                f"{fmt(c6['measured'].get('force_rms_error_N'))} N), RMS x error {fmt(c6['measured'].get('x_rms_error_mm'))} mm, "
                f"ψ error {fmt(c6['measured'].get('psi_rms_error_mrad'))} mrad ({_window_text(R, 'fig4_nn_force')}); C6 {c6['verdict']}.",
                "run fig4_nn_force has no result",
            ),
        )
    )
    from ccrobot.report.runset import ROBUSTNESS

    c3, c4 = _claim(claims, "C3"), _claim(claims, "C4")
    rob_rows = []
    for ctrl in ("nn", "frozen", "pd"):
        for v in ROBUSTNESS:
            n = f"robust_{ctrl}_{v}"
            o = R[n]
            if o is None:
                continue
            rob_rows.append(
                [
                    n,
                    o.status,
                    _mm(R, n, "rms_position_error_m"),
                    _mm(R, n, "rms_orientation_error_rad"),
                    fmt((o.metrics or {}).get("saturation_events")),
                ]
            )
    doc.sections.append(
        Section(
            "Robustness: disturbances and mass scaling",
            _fig(
                "robustness",
                F.robustness(R),
                "Paper Sec. 4: with τd = 0.2 N m and 0.2 sin(20πt) N m the NN controller is 'robust to unknown but bounded "
                "disturbances'; with M and N 'reduced by 80 %' the response is 'almost identical'; the PD 'is not able to track "
                f"the inputs very well'. Measured: C3 {c3['verdict']} (NN ratios "
                + ", ".join(f"{k} {fmt(v)}" for k, v in c3["measured"].items())
                + f"); C4 {c4['verdict']} (NN ratios "
                + ", ".join(f"{k} {fmt(v)}" for k, v in c4["measured"].items())
                + "). The NN, its frozen twin and the FL-PD all run in environment (44) behind filter (45); frozen and PD "
                "ratios are in claims.json.",
                "no robustness result",
            )
            + [
                Table(
                    [
                        "run",
                        "status",
                        "RMS position [mm]",
                        "RMS orientation [mrad]",
                        "saturation events",
                    ],
                    rob_rows,
                )
            ],
        )
    )
    c5 = _claim(claims, "C5")
    env = R.group("environment")
    grid = [o for o in env if "amplitude_scale" not in o.spec.params]
    achievable = {o.spec.name: impedance_achievable(o.config) for o in env}
    env_rows = [
        [
            o.spec.name,
            fmt(o.spec.params["Me"]),
            fmt(o.spec.params["Be"]),
            fmt(o.spec.params["Ke"]),
            "yes" if achievable[o.spec.name][0] else "no",
            fmt(achievable[o.spec.name][1]),
            o.status,
            _mm(R, o.spec.name, "rms_position_error_m"),
            _mm(R, o.spec.name, "rms_orientation_error_rad"),
            fmt((o.metrics or {}).get("saturation_events")),
            fmt(o.spec.params.get("amplitude_scale", 1.0)),
            o.spec.note,
        ]
        for o in env
    ]
    doc.sections.append(
        Section(
            "Environment sweep",
            _fig(
                "environment_sweep",
                F.environment(R, {k: v[0] for k, v in achievable.items()}),
                "Paper Sec. 4: Me, Be, Ke varied from 0 to 0.9, 0 to 100 and 0 to 18: 'as long as the desired impedance is "
                "achievable, the controller is able to control the system'. Achievable here: the minimum-norm actuator torque for "
                "the desired motion against the environment stays within the effort limit. "
                f"Measured: C5 {c5['verdict']} ({sum(1 for v in c5['part_verdicts'].values() if v == 'PASS')}/{len(c5['measured'])} parts pass). "
                f"At the paper's amplitude {sum(1 for o in grid if achievable[o.spec.name][0])} of {len(grid)} grid points are "
                f"achievable; each of the others is judged again at amplitude × limit / (1.1 × predicted peak torque) (runs *_scaled, "
                f"'×s' in the figure) with the thresholds scaled alike and no saturation event.",
                "no environment result",
            )
            + [
                Table(
                    [
                        "run",
                        "Me",
                        "Be",
                        "Ke",
                        "achievable",
                        "peak τ / limit",
                        "status",
                        "RMS position [mm]",
                        "RMS orientation [mrad]",
                        "saturation events",
                        "amplitude scale",
                        "note",
                    ],
                    env_rows,
                )
            ],
        )
    )
    doc.sections.append(
        Section("Sampling rate: the paper's gains in free space", _sampling_rate(R))
    )
    doc.sections.append(
        Section("Beyond the paper: learning ablations and NN variants", _variants(R, claims))
    )
    doc.sections.append(Section("Beyond the paper: spatial robots", _spatial(R)))
    c7 = _claim(claims, "C7")
    doc.sections.append(
        Section(
            "Free space → contact",
            _fig(
                "free_to_contact",
                F.free_to_contact(R),
                "Paper Sec. 3: in free space the impedance filter is bypassed (no force), in contact it comes into service, so "
                "'there is no need to design two separate algorithms ... and no need to switch between them'. Measured: first "
                f"contact at {fmt(c7['evidence'].get('first_contact_s'))} s, in contact {fmt(100 * (c7['measured'].get('contact_fraction') or 0))} % of the window, "
                f"max error free {fmt(c7['measured'].get('free_max_error_mm'))} mm / in contact {fmt(c7['measured'].get('contact_max_error_mm'))} mm, "
                f"peak force {fmt(c7['evidence'].get('peak_contact_force_N'))} N; C7 {c7['verdict']}.",
                "run free_to_contact has no result",
            ),
        )
    )
    c9 = _claim(claims, "C9")
    doc.sections.append(
        Section(
            "Loss of an actuator (beyond the paper)",
            _fig(
                "faults",
                F.faults(R),
                "Redundant actuation as fault tolerance: actuator 2 free-wheels halfway through. Measured RMS error after the "
                f"failure: aware + torque-limit QP {fmt(c9['evidence'].get('aware_qp.after_rms_mm'))} mm, aware + min-norm "
                f"{fmt(c9['evidence'].get('aware.after_rms_mm'))} mm, not aware {fmt(c9['evidence'].get('unaware.after_rms_mm'))} mm, "
                f"3RRR {fmt(c9['evidence'].get('3rrr_unaware.after_rms_mm'))} mm (before: "
                f"{fmt(c9['evidence'].get('aware_qp.before_rms_mm'))} mm); C9 {c9['verdict']}.",
                "no fault run has a result",
            ),
        )
    )
    doc.sections.append(
        Section(
            "Transients: the first 2 s",
            [
                Para(
                    "Every evaluation window starts at 2 s (the claims state theirs); these are the learning and estimator "
                    "transients before it: position error against x_c, and on the force-controlled axis the overshoot "
                    "max(0, max sign(F_d)(F − F_d)) and the time after which |F − F_d| stays within 5 % of F_d (— where "
                    "there is no force reference)."
                ),
                transients_table(claims),
            ],
        )
    )
    doc.sections.append(
        Section(
            "Section 2: the derivation, checked",
            _section2(info.quick, section2_instances) + _fixed_point(info.quick),
        )
    )
    doc.sections.append(
        Section("Workspace and singularity map", _workspace(specs, R, workspace_grid))
    )

    run_rows = []
    for s in specs:
        o = R[s.name]
        m = o.metrics or {}
        anim: str | Link = (
            Link("animation", info.animations[s.name]) if s.name in info.animations else ""
        )
        ov = ", ".join(f"{k}={v}" for k, v in s.overrides if k != "duration")
        run_rows.append(
            [
                s.name,
                s.group,
                s.scenario,
                ov,
                fmt(float(o.config["duration"])),
                o.status + (f": {o.error}" if o.error else ""),
                _mm(R, s.name, "rms_position_error_m"),
                _mm(R, s.name, "rms_orientation_error_rad"),
                fmt(m.get("wall_time_s")),
                o.config.config_hash()[:12],
                anim,
                s.note,
            ]
        )
    blocks: list = [
        Table(
            [
                "run",
                "group",
                "scenario",
                "overrides",
                "duration [s]",
                "status",
                "RMS pos. [mm]",
                "RMS orient. [mrad]",
                "wall [s]",
                "config hash",
                "animation",
                "note",
            ],
            run_rows,
        )
    ]
    if info.animation_note:
        blocks.append(Para(info.animation_note))
    blocks.append(
        Para(
            "Every run directory runs/<name>/ holds config.toml, log.npz, metrics.json, provenance.json and COMPLETE; re-run one with ccrobot run runs/<name>/config.toml."
        )
    )
    blocks.append(
        Code(
            "ccrobot reproduce --out DIR"
            + (" --quick" if info.quick else "")
            + "   # resumes; --force recomputes"
        )
    )
    doc.sections.append(Section("Runs", blocks))
    return doc
