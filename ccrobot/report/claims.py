"""The paper's claims, measured: one table of definitions, mechanical verdicts.

Every claim is a row of :data:`CLAIMS`: its text (with the rule), what the
paper says, the metric, a *measure* function that turns the runs into named
numbers (``measured``, one entry per judged part) plus evidence, and rules
``(part pattern, op, threshold)``. :func:`verdict` compares every part with
its threshold:

* ``PASS`` – every part meets its threshold;
* ``PARTIAL`` – some parts do, some do not;
* ``FAIL`` – no part does (or nothing could be measured; a missing
  measurement, e.g. a diverged or failed run, fails its part).

Thresholds (fixed here, before looking at any run):

* "< 1 mm" is the paper's own criterion (:data:`ONE_MM`);
* "tracks" = RMS error at most :data:`TRACK_FRACTION` (5 %) of the paper's
  trajectory amplitude, 0.1 m and π/20 rad (eqs. 41–43): 5 mm, 7.85 mrad;
* "bounded" = maximum error at most :data:`BOUNDED_FRACTION` (10 %) of the
  amplitude: 10 mm;
* "robust" = error with the perturbation at most :data:`ROBUST_RATIO`
  (1.5×) the error of the unperturbed twin of the same duration;
* force tracking: ``|mean F_y − F_d| ≤`` :data:`FORCE_TOLERANCE_N` (0.05 N).

The output (``claims.json``) is a list of :data:`CLAIM_SCHEMA` objects;
:func:`validate_claims` checks it.
"""

from __future__ import annotations

import fnmatch
import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.errors import CcrobotError
from ccrobot.report.results import Results, RunOutcome

#: The paper's error criterion for FL-PD [m].
ONE_MM = 1e-3
#: The Kp from which the paper says FL-PD error is below 1 mm [1/s²].
PAPER_KP = 400.0
#: Paper trajectory amplitudes (eqs. 41–43): position [m], orientation [rad].
PAPER_AMPLITUDE_M = 0.1
PAPER_AMPLITUDE_RAD = math.pi / 20
#: "tracks": RMS error ≤ this fraction of the amplitude.
TRACK_FRACTION = 0.05
#: "bounded": max error ≤ this fraction of the amplitude.
BOUNDED_FRACTION = 0.10
#: "robust": perturbed error ≤ this × unperturbed error.
ROBUST_RATIO = 1.5
#: Force tracking tolerance on |mean F − F_d| [N].
FORCE_TOLERANCE_N = 0.05
#: "starts as the robust PD": NN / frozen error over the first START_WINDOW_S within this band.
START_BAND = (0.9, 1.1)
START_WINDOW_S = 0.1

TRACK_MM = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_M
TRACK_MRAD = 1e3 * TRACK_FRACTION * PAPER_AMPLITUDE_RAD
BOUNDED_MM = 1e3 * BOUNDED_FRACTION * PAPER_AMPLITUDE_M

VERDICTS = ("PASS", "FAIL", "PARTIAL")
OPS = ("<", "<=", ">", ">=", "==", "in")

Number = float | None


class ClaimsError(CcrobotError, ValueError):
    """claims.json does not follow :data:`CLAIM_SCHEMA`, or a claim definition is inconsistent."""


# ----------------------------------------------------------------------------- verdicts
def compare(measured: Number, threshold: Any, op: str) -> bool:
    """``measured op threshold``; ``None`` (not measured) never passes. ``in``: closed interval ``[lo, hi]``."""
    if op not in OPS:
        raise ClaimsError(f"op {op!r} is not one of {', '.join(OPS)}")
    if measured is None or (isinstance(measured, float) and not math.isfinite(measured)):
        return False
    m = float(measured)
    if op == "in":
        lo, hi = threshold
        return float(lo) <= m <= float(hi)
    t = float(threshold)
    return {"<": m < t, "<=": m <= t, ">": m > t, ">=": m >= t, "==": m == t}[op]


def verdict(
    measured: Number | Mapping[str, Number], threshold: Any, op: str | Mapping[str, str]
) -> str:
    """PASS / PARTIAL / FAIL from numbers and thresholds (see the module docstring).

    Args:
        measured: One number, or part name → number (``None`` = not measured).
        threshold: One threshold, or part name → threshold (same keys).
        op: One operator for all parts, or part name → operator.

    Returns:
        ``"PASS"`` if every part passes, ``"PARTIAL"`` if some do, else ``"FAIL"``
        (also for no parts at all).
    """
    if not isinstance(measured, Mapping):
        if isinstance(op, Mapping):
            raise ClaimsError("a single measured value needs a single op")
        return "PASS" if compare(measured, threshold, op) else "FAIL"
    if not isinstance(threshold, Mapping) or set(threshold) != set(measured):
        raise ClaimsError(
            f"threshold parts {sorted(threshold) if isinstance(threshold, Mapping) else threshold!r} do not match measured parts {sorted(measured)}"
        )
    ok = [
        compare(measured[k], threshold[k], op[k] if isinstance(op, Mapping) else op)
        for k in measured
    ]
    if ok and all(ok):
        return "PASS"
    return "PARTIAL" if any(ok) else "FAIL"


# ----------------------------------------------------------------------------- helpers
def _mm(v: Number) -> Number:
    return None if v is None else 1e3 * v


def _ratio(a: Number, b: Number) -> Number:
    if a is None or b is None or not b > 0:
        return None
    return a / b


def _status(o: RunOutcome | None) -> str:
    if o is None:
        return "not in the run set"
    return o.status + (f" ({o.error})" if o.error else "")


def _runs(R: Results, names: list[str]) -> dict[str, str]:
    return {n: _status(R[n]) for n in names}


def _window_mask(log: dict[str, np.ndarray], o: RunOutcome) -> np.ndarray:
    t = log["t"]
    t0, t1 = (o.metrics or {}).get("eval_window_s") or [0.0, float(t[-1]) if t.size else 0.0]
    return (t >= t0 - 1e-12) & (t <= t1 + 1e-12)


def _pos_err(log: dict[str, np.ndarray], ref: str = "xc") -> np.ndarray:
    return np.linalg.norm(log["x"][:, :2] - log[ref][:, :2], axis=1)


def _rms(a: np.ndarray) -> Number:
    return float(np.sqrt(np.mean(a**2))) if a.size else None


def _max(a: np.ndarray) -> Number:
    return float(np.max(a)) if a.size else None


# ----------------------------------------------------------------------------- measures
Measure = Callable[[Results], tuple[dict[str, Number], dict[str, Any]]]


def _kp_sweep(R: Results) -> list[RunOutcome]:
    return sorted(R.group("kp_sweep"), key=lambda o: float(o.spec.params["kp"]))


def measure_c1(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    runs = _kp_sweep(R)
    errs = [o.metric("rms_position_error_m") for o in runs]
    kp_min: Number = None
    for i, o in enumerate(runs):
        if all(e is not None and e < ONE_MM for e in errs[i:]):
            kp_min = float(o.spec.params["kp"])
            break
    ev = {
        "rms_position_error_mm_by_kp": {
            f"{o.spec.params['kp']:g}": _mm(e) for o, e in zip(runs, errs, strict=True)
        },
        "eval_window_s": runs[0].metrics.get("eval_window_s") if runs and runs[0].metrics else None,
        "runs": _runs(R, [o.spec.name for o in runs]),
        "rule": "smallest Kp from which on every larger Kp of the sweep gives RMS error < 1 mm",
    }
    return {"smallest_kp_below_1mm": kp_min, "any_kp_below_1mm": kp_min}, ev


def kp_band(R: Results) -> list[float]:
    """``[lo, hi]``: the sweep neighbours of 400 (one sweep step either side)."""
    kps = [float(o.spec.params["kp"]) for o in _kp_sweep(R)]
    lo = max((k for k in kps if k < PAPER_KP), default=PAPER_KP)
    hi = min((k for k in kps if k > PAPER_KP), default=PAPER_KP)
    return [lo, hi]


def kp_range(R: Results) -> list[float]:
    kps = [float(o.spec.params["kp"]) for o in _kp_sweep(R)] or [PAPER_KP]
    return [min(kps), max(kps)]


def measure_c2(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    names = ["fig3_nn_position", "fig2_pd", "fig3_nn_position_frozen"]
    nn, pd, fr = (R.metric(n, "rms_position_error_m") for n in names)
    ev = {
        "rms_position_error_mm": {n: _mm(R.metric(n, "rms_position_error_m")) for n in names},
        "rms_position_error_vs_desired_mm": {
            n: _mm(R.metric(n, "rms_position_error_desired_m")) for n in names
        },
        "rms_orientation_error_mrad": {
            n: _mm(R.metric(n, "rms_orientation_error_rad")) for n in names
        },
        "runs": _runs(R, names),
        "note": "errors against the commanded trajectory x_c each controller tracks (x_c = x_d for PD)",
    }
    return {"nn_over_pd": _ratio(nn, pd), "nn_over_frozen": _ratio(nn, fr)}, ev


def _robust(R: Results, variants: tuple[str, ...]) -> tuple[dict[str, Number], dict[str, Any]]:
    measured: dict[str, Number] = {}
    ev: dict[str, Any] = {"absolute": {}, "pd_ratios": {}}
    names = []
    for ctrl in ("nn", "pd"):
        base = f"robust_{ctrl}_nominal"
        names.append(base)
        for v in variants:
            name = f"robust_{ctrl}_{v}"
            names.append(name)
            for q, key in (
                ("position", "rms_position_error_m"),
                ("orientation", "rms_orientation_error_rad"),
            ):
                r = _ratio(R.metric(name, key), R.metric(base, key))
                if ctrl == "nn":
                    measured[f"{v}.{q}_ratio"] = r
                else:
                    ev["pd_ratios"][f"{v}.{q}_ratio"] = r
    for n in names:
        ev["absolute"][n] = {
            "rms_position_error_mm": _mm(R.metric(n, "rms_position_error_m")),
            "rms_orientation_error_mrad": _mm(R.metric(n, "rms_orientation_error_rad")),
        }
    ev["runs"] = _runs(R, names)
    return measured, ev


def measure_c3(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    return _robust(R, ("dist_constant", "dist_sine"))


def measure_c4(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    return _robust(R, ("mass_0.2", "mass_0.8"))


@functools.lru_cache(maxsize=8)
def _trajectory_dynamics(values_key: str, robot_name: str, n_samples: int):
    """q, ẋ_d, ẍ_d, M̄, h̄ along one period of a sine trajectory (cached per trajectory)."""
    import json

    from ccrobot.experiments.config import ScenarioConfig
    from ccrobot.experiments.trajectory import trajectory_from_config
    from ccrobot.model import load_robot

    values = json.loads(values_key)
    robot = load_robot(robot_name)
    traj = trajectory_from_config(ScenarioConfig(values), robot.n_task)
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
        tau = robot.resolve_redundancy(q, wrench)
        peak = max(peak, float(np.max(np.abs(tau) / limit)))
    return peak <= 1.0, peak


def measure_c5(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    measured: dict[str, Number] = {}
    judged, not_achievable = {}, {}
    for o in R.group("environment"):
        ok, peak = impedance_achievable(o.config)
        row = {
            "Me": o.spec.params["Me"],
            "Be": o.spec.params["Be"],
            "Ke": o.spec.params["Ke"],
            "peak_torque_over_limit": peak,
            "rms_position_error_mm": _mm(o.metric("rms_position_error_m")),
            "rms_orientation_error_mrad": _mm(o.metric("rms_orientation_error_rad")),
            "saturation_events": (o.metrics or {}).get("saturation_events"),
            "status": _status(o),
        }
        if o.spec.note:
            row["note"] = o.spec.note
        if ok:
            judged[o.spec.name] = row
            measured[f"{o.spec.name}.position_mm"] = row["rms_position_error_mm"]
            measured[f"{o.spec.name}.orientation_mrad"] = row["rms_orientation_error_mrad"]
        else:
            not_achievable[o.spec.name] = row
    ev = {
        "judged (impedance achievable)": judged,
        "not judged (impedance not achievable)": not_achievable,
        "achievability": "peak min-norm actuator torque for nominal inverse dynamics + environment wrench along x_d <= effort limit",
    }
    return measured, ev


def measure_c6(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    name = "fig4_nn_force"
    o = R[name]
    measured: dict[str, Number] = {
        "force_mean_error_N": None,
        "x_rms_error_mm": None,
        "psi_rms_error_mrad": None,
    }
    ev: dict[str, Any] = {"runs": _runs(R, [name])}
    log = R.log(name) if o is not None and o.ok else None
    if o is not None and log is not None:
        from ccrobot.experiments.config import vector

        fd = vector(o.config["impedance.Fd"], 3, "impedance.Fd")
        mean_f = o.metric("mean_force_N")
        w = _window_mask(log, o)
        measured["force_mean_error_N"] = None if mean_f is None else abs(mean_f - float(fd[1]))
        measured["x_rms_error_mm"] = _mm(_rms(log["x"][w, 0] - log["xc"][w, 0]))
        measured["psi_rms_error_mrad"] = _mm(_rms(log["x"][w, 2] - log["xc"][w, 2]))
        ev.update(
            {
                "mean_force_N": mean_f,
                "desired_force_N": float(fd[1]),
                "rms_force_error_N": o.metric("rms_force_error_N"),
                "x_rms_error_vs_desired_mm": _mm(_rms(log["x"][w, 0] - log["xd"][w, 0])),
                "psi_rms_error_vs_desired_mrad": _mm(_rms(log["x"][w, 2] - log["xd"][w, 2])),
                "eval_window_s": o.metrics.get("eval_window_s") if o.metrics else None,
            }
        )
    return measured, ev


def measure_c7(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    name = "free_to_contact"
    o = R[name]
    measured: dict[str, Number] = {
        "free_max_error_mm": None,
        "contact_max_error_mm": None,
        "contact_fraction": None,
        "diverged": None,
    }
    ev: dict[str, Any] = {"runs": _runs(R, [name])}
    log = R.log(name) if o is not None and o.metrics is not None else None
    if o is not None and log is not None:
        w = _window_mask(log, o)
        contact = np.linalg.norm(log["F"], axis=1) > 0.0
        e = _pos_err(log)
        free_w, cont_w = w & ~contact, w & contact
        measured["diverged"] = 1.0 if o.status == "diverged" else 0.0
        measured["contact_fraction"] = float(np.mean(contact[w])) if w.any() else None
        measured["free_max_error_mm"] = _mm(_max(e[free_w]))
        measured["contact_max_error_mm"] = _mm(_max(e[cont_w]))
        ev.update(
            {
                "free_rms_error_mm": _mm(_rms(e[free_w])),
                "contact_rms_error_mm": _mm(_rms(e[cont_w])),
                "first_contact_s": float(log["t"][np.argmax(contact)]) if contact.any() else None,
                "peak_contact_force_N": float(np.max(np.linalg.norm(log["F"], axis=1)))
                if log["F"].size
                else None,
                "eval_window_s": o.metrics.get("eval_window_s") if o.metrics else None,
                "controller": f"{o.config['controller.type']} with impedance filter enabled = {o.config['impedance.enabled']} for the whole run (no mode switch)",
            }
        )
    return measured, ev


def _window_rms(log: dict[str, np.ndarray], t0: float, t1: float) -> Number:
    t = log["t"]
    m = (t >= t0 - 1e-12) & (t < t1 - 1e-12)
    return _rms(_pos_err(log)[m])


def measure_c8(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    nn, fr = "fig3_nn_position", "fig3_nn_position_frozen"
    measured: dict[str, Number] = {
        "initial_weight_norm": None,
        "start_error_nn_over_frozen": None,
        "last_over_first_window": None,
        "last_window_nn_over_frozen": None,
    }
    ev: dict[str, Any] = {"runs": _runs(R, [nn, fr])}
    o, of = R[nn], R[fr]
    ln = R.log(nn) if o is not None and o.ok else None
    lf = R.log(fr) if of is not None and of.ok else None
    if o is not None and ln is not None:
        T = float(o.config["duration"])
        f = np.asarray(o.config["trajectory.frequency_hz"], dtype=float)
        period = 1.0 / float(np.max(f)) if np.max(f) > 0 else T
        W = min(period, T / 4)
        first, last = _window_rms(ln, 0.0, W), _window_rms(ln, T - W, T + 1e-9)
        if "signal.z_norm" in ln:
            measured["initial_weight_norm"] = float(ln["signal.z_norm"][0])
        measured["last_over_first_window"] = _ratio(last, first)
        ev.update(
            {
                "window_s": W,
                "nn_first_window_rms_mm": _mm(first),
                "nn_last_window_rms_mm": _mm(last),
            }
        )
        if lf is not None:
            last_f = _window_rms(lf, T - W, T + 1e-9)
            start_n, start_f = (
                _window_rms(ln, 0.0, START_WINDOW_S),
                _window_rms(lf, 0.0, START_WINDOW_S),
            )
            measured["start_error_nn_over_frozen"] = _ratio(start_n, start_f)
            measured["last_window_nn_over_frozen"] = _ratio(last, last_f)
            ev.update(
                {
                    "frozen_last_window_rms_mm": _mm(last_f),
                    "start_window_s": START_WINDOW_S,
                    "nn_start_rms_mm": _mm(start_n),
                    "frozen_start_rms_mm": _mm(start_f),
                }
            )
    return measured, ev


def measure_c9(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    """Tracking before / after the failure of actuator 2 (``faults`` group)."""
    measured: dict[str, Number] = {"aware_qp.after_rms_mm": None, "aware_qp.diverged": None}
    names = ["fault_4rrr_aware", "fault_4rrr_aware_qp", "fault_4rrr_unaware", "fault_3rrr_unaware"]
    ev: dict[str, Any] = {"runs": _runs(R, names)}
    for name in names:
        o = R[name]
        log = R.log(name) if o is not None and o.metrics is not None else None
        key = name.replace("fault_4rrr_", "").replace("fault_", "")
        if o is None or log is None:
            continue
        tf = float(o.config["faults.time"])
        t0 = float(o.config["metrics.eval_start"])
        t0 = t0 if t0 < tf else 0.0
        t_end = float(log["t"][-1]) + 1e-9 if log["t"].size else tf
        before, after = _window_rms(log, t0, tf), _window_rms(log, tf, t_end)
        ev[f"{key}.before_rms_mm"] = _mm(before)
        ev[f"{key}.after_rms_mm"] = _mm(after)
        ev[f"{key}.saturation_events"] = o.metrics.get("saturation_events") if o.metrics else None
        ev[f"{key}.diverged"] = o.status == "diverged"
        if key == "aware_qp":
            measured["aware_qp.after_rms_mm"] = _mm(after)
            measured["aware_qp.diverged"] = 1.0 if o.status == "diverged" else 0.0
    return measured, ev


# ----------------------------------------------------------------------------- the table
@dataclass(frozen=True)
class Rule:
    """Threshold of every measured part whose name matches ``parts`` (fnmatch)."""

    parts: str
    op: str
    threshold: Any  # a value, or a callable(Results) -> value


@dataclass(frozen=True)
class ClaimSpec:
    id: str
    claim: str
    paper_says: str
    metric: str
    measure: Measure
    rules: tuple[Rule, ...]


_RULE_TEXT = "PASS if every part meets its threshold, PARTIAL if some do, FAIL if none (a missing measurement fails)."

#: Every claim, its rule and its thresholds.
CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec(
        "C1",
        "FL-PD (Kv = 10) needs Kp >= 400 for an RMS position error below 1 mm. Measured: the smallest Kp of the "
        "sweep from which on every Kp gives < 1 mm. PASS if it is 400 or a sweep neighbour of 400 (one sweep step); "
        "PARTIAL if some Kp of the sweep reaches < 1 mm further away; FAIL if none does.",
        "Sec. 4: 'for achieving a tracking error of less than a millimeter, a relatively large proportional gain "
        "should be selected (Kp >= 400)'; Fig. 2 uses Kp = 200, Kv = 10.",
        "RMS of ||(x, y) - (x_d, y_d)|| over the evaluation window, per Kp [1/s^2]",
        measure_c1,
        (Rule("smallest_kp_below_1mm", "in", kp_band), Rule("any_kp_below_1mm", "in", kp_range)),
    ),
    ClaimSpec(
        "C2",
        "The NN impedance controller tracks better than the FL-PD of Fig. 2 (Kp = 200) and better than its "
        "frozen-weight twin: RMS position error ratios < 1. " + _RULE_TEXT,
        "Sec. 4 / Conclusion: 'the proposed controller can perform better than standard PD controller in terms of "
        "tracking error'; 'able to achieve arbitrary small overshoot, undershoot, and tracking errors'.",
        "ratio of RMS position errors (against each controller's commanded trajectory) over the evaluation window",
        measure_c2,
        (Rule("*", "<", 1.0),),
    ),
    ClaimSpec(
        "C3",
        f"The NN controller is robust to the disturbances tau_d = 0.2 N m and 0.2 sin(20 pi t) N m: RMS position and "
        f"orientation errors at most {ROBUST_RATIO:g}x those of the undisturbed twin of the same duration. "
        + _RULE_TEXT,
        "Sec. 4: 'The results indicate that the controller is robust to unknown but bounded disturbances' "
        "(and the PD 'is not able to track the inputs very well').",
        "disturbed / undisturbed RMS error (position, orientation), NN controller; PD ratios in the evidence",
        measure_c3,
        (Rule("*", "<=", ROBUST_RATIO),),
    ),
    ClaimSpec(
        "C4",
        f"The NN controller is robust to the M, N reduction by '80 %' under both readings (plant.mass_scale 0.2 and "
        f"0.8): RMS position and orientation errors at most {ROBUST_RATIO:g}x those of the nominal twin. "
        + _RULE_TEXT,
        "Sec. 4: 'M and N are reduced by a factor of 80% in the robot simulator. The response is almost identical "
        "to the one shown in Figure 3'.",
        "mass-scaled / nominal RMS error (position, orientation), NN controller; PD ratios in the evidence",
        measure_c4,
        (Rule("*", "<=", ROBUST_RATIO),),
    ),
    ClaimSpec(
        "C5",
        f"Across the environment grid (Me, Be, Ke) the NN controller tracks wherever the impedance is achievable "
        f"(min-norm actuator torque for the desired motion against the environment within the effort limit): RMS "
        f"position error <= {TRACK_MM:g} mm and orientation error <= {TRACK_MRAD:.3g} mrad (5 % of the amplitudes) at "
        f"every achievable grid point. " + _RULE_TEXT,
        "Sec. 4: Me, Be, Ke changed from 0 to 0.9, 0 to 100 and 0 to 18: 'as long as the desired impedance is "
        "achievable, the controller is able to control the system with significant changes in characteristics of "
        "the environment'.",
        "RMS position [mm] / orientation [mrad] error against x_c per achievable grid point",
        measure_c5,
        (Rule("*.position_mm", "<=", TRACK_MM), Rule("*.orientation_mrad", "<=", TRACK_MRAD)),
    ),
    ClaimSpec(
        "C6",
        f"NN impedance position/force control tracks FY = 1 N (|mean F_y - 1| <= {FORCE_TOLERANCE_N:g} N) while X "
        f"and Psi track (RMS error <= {TRACK_MM:g} mm and <= {TRACK_MRAD:.3g} mrad against x_c). "
        + _RULE_TEXT,
        "Sec. 4, Fig. 4: force in Y (FY = 1 N), position in X and orientation tracked; 'force and position "
        "controllers are robust'.",
        "|mean F_y - F_d| [N], RMS x and psi errors against x_c over the evaluation window",
        measure_c6,
        (
            Rule("force_mean_error_N", "<=", FORCE_TOLERANCE_N),
            Rule("x_rms_error_mm", "<=", TRACK_MM),
            Rule("psi_rms_error_mrad", "<=", TRACK_MRAD),
        ),
    ),
    ClaimSpec(
        "C7",
        f"The same controller (no switching) moves from free space into contact with a wall: contact happens, the run "
        f"does not diverge and the maximum position error stays bounded (<= {BOUNDED_MM:g} mm, 10 % of the amplitude) "
        f"both in free space and in contact. " + _RULE_TEXT,
        "Sec. 3: 'there is no need to design two separate algorithms for free space movement and constrained "
        "space movement and no need to switch between them'.",
        "max ||(x, y) - (x_c, y_c)|| in free-space and in contact samples of the evaluation window; contact fraction; diverged (0/1)",
        measure_c7,
        (
            Rule("free_max_error_mm", "<=", BOUNDED_MM),
            Rule("contact_max_error_mm", "<=", BOUNDED_MM),
            Rule("contact_fraction", ">", 0.0),
            Rule("diverged", "==", 0.0),
        ),
    ),
    ClaimSpec(
        "C8",
        f"The NN controller starts as a robust PD (all weights zero: ||Z|| = 0 at t = 0 and, over the first "
        f"{START_WINDOW_S:g} s, the error within {START_BAND[0]:g}-{START_BAND[1]:g}x that of the frozen twin) and "
        f"improves (last-window RMS error below the first window's, and below the frozen twin's last window; window = "
        f"one trajectory period, at most a quarter of the run). " + _RULE_TEXT,
        "Sec. 3: 'At the beginning of the control process where all the weights of the NN controller are zero, the "
        "controller acts like a robust PD controller. The performance improves over time as the NN controller is trained.'",
        "||Z(0)||_F; RMS position error ratios over windows",
        measure_c8,
        (
            Rule("initial_weight_norm", "<=", 0.0),
            Rule("start_error_nn_over_frozen", "in", list(START_BAND)),
            Rule("last_over_first_window", "<", 1.0),
            Rule("last_window_nn_over_frozen", "<", 1.0),
        ),
    ),
    ClaimSpec(
        "C9",
        f"Tracking survives the loss of one actuator: on the redundant 4RRR, actuator 2 free-wheels halfway through "
        f"the run; with fault-aware, torque-limit-aware redistribution over the remaining three the RMS position error "
        f"after the failure stays within the tracking threshold ({TRACK_MM:g} mm) and the run does not diverge. "
        f"Evidence also reports min-norm redistribution, no redistribution, and the non-redundant 3RRR. "
        + _RULE_TEXT,
        "Not in the paper (ccrobot's extension): a 4-actuator robot controlling 3 DOF can survive the loss of one actuator.",
        "RMS ||(x, y) - (x_c, y_c)|| from the failure time to the end of the run; diverged (0/1)",
        measure_c9,
        (
            Rule("aware_qp.after_rms_mm", "<=", TRACK_MM),
            Rule("aware_qp.diverged", "==", 0.0),
        ),
    ),
)


def _resolve(spec: ClaimSpec, part: str, R: Results) -> tuple[str, Any]:
    for rule in spec.rules:
        if fnmatch.fnmatchcase(part, rule.parts):
            thr = rule.threshold(R) if callable(rule.threshold) else rule.threshold
            return rule.op, thr
    raise ClaimsError(f"claim {spec.id}: no rule for measured part {part!r}")


def _clean_number(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, dict):
        return {str(k): _clean_number(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean_number(x) for x in v]
    return v


def evaluate_claim(spec: ClaimSpec, R: Results) -> dict[str, Any]:
    """One claims.json entry."""
    measured, evidence = spec.measure(R)
    measured = {k: _clean_number(v) for k, v in measured.items()}
    ops, thresholds = {}, {}
    for part in measured:
        ops[part], thresholds[part] = _resolve(spec, part, R)
    part_verdicts = {
        k: ("PASS" if compare(measured[k], thresholds[k], ops[k]) else "FAIL") for k in measured
    }
    return {
        "id": spec.id,
        "claim": spec.claim,
        "paper_says": spec.paper_says,
        "measured": measured,
        "metric": spec.metric,
        "threshold": _clean_number(thresholds),
        "op": ops,
        "verdict": verdict(measured, thresholds, ops),
        "part_verdicts": part_verdicts,
        "evidence": _clean_number(evidence),
    }


def evaluate_claims(R: Results) -> list[dict[str, Any]]:
    """Every claim of :data:`CLAIMS` against the runs."""
    return [evaluate_claim(spec, R) for spec in CLAIMS]


# ----------------------------------------------------------------------------- schema
_NUM_OR_NULL = {"type": ["number", "null"]}
CLAIM_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": [
        "id",
        "claim",
        "paper_says",
        "measured",
        "metric",
        "threshold",
        "op",
        "verdict",
        "evidence",
    ],
    "properties": {
        "id": {"type": "string", "pattern": r"^C[0-9]+$"},
        "claim": {"type": "string", "minLength": 1},
        "paper_says": {"type": "string", "minLength": 1},
        "metric": {"type": "string", "minLength": 1},
        "measured": {"type": "object", "additionalProperties": _NUM_OR_NULL},
        "threshold": {
            "type": "object",
            "additionalProperties": {
                "type": ["number", "array"],
                "items": {"type": "number"},
                "minItems": 2,
                "maxItems": 2,
            },
        },
        "op": {"type": "object", "additionalProperties": {"type": "string", "enum": list(OPS)}},
        "verdict": {"type": "string", "enum": list(VERDICTS)},
        "part_verdicts": {
            "type": "object",
            "additionalProperties": {"type": "string", "enum": ["PASS", "FAIL"]},
        },
        "evidence": {"type": "object"},
    },
}
CLAIMS_SCHEMA: dict[str, Any] = {"type": "array", "minItems": 1, "items": CLAIM_SCHEMA}

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "number": lambda v: (
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ),
    "null": lambda v: v is None,
    "boolean": lambda v: isinstance(v, bool),
}


def schema_errors(instance: Any, schema: Mapping[str, Any], path: str = "$") -> list[str]:
    """Errors of ``instance`` against a JSON-Schema subset (type, required, properties,
    additionalProperties, items, enum, pattern, minLength, minItems, maxItems)."""
    import re

    errs: list[str] = []
    types = schema.get("type")
    if types is not None:
        tl = [types] if isinstance(types, str) else list(types)
        if not any(_TYPES[t](instance) for t in tl):
            return [
                f"{path}: expected {' or '.join(tl)}, got {type(instance).__name__} {instance!r:.60}"
            ]
    if "enum" in schema and instance not in schema["enum"]:
        errs.append(f"{path}: {instance!r} not one of {schema['enum']}")
    if isinstance(instance, str):
        if len(instance) < schema.get("minLength", 0):
            errs.append(f"{path}: shorter than {schema['minLength']}")
        if "pattern" in schema and not re.search(schema["pattern"], instance):
            errs.append(f"{path}: {instance!r} does not match {schema['pattern']}")
    if isinstance(instance, list):
        if len(instance) < schema.get("minItems", 0):
            errs.append(f"{path}: fewer than {schema['minItems']} items")
        if "maxItems" in schema and len(instance) > schema["maxItems"]:
            errs.append(f"{path}: more than {schema['maxItems']} items")
        if "items" in schema:
            for i, v in enumerate(instance):
                errs += schema_errors(v, schema["items"], f"{path}[{i}]")
    if isinstance(instance, dict):
        for k in schema.get("required", []):
            if k not in instance:
                errs.append(f"{path}: missing {k!r}")
        props = schema.get("properties", {})
        for k, v in instance.items():
            if k in props:
                errs += schema_errors(v, props[k], f"{path}.{k}")
            elif "additionalProperties" in schema:
                errs += schema_errors(v, schema["additionalProperties"], f"{path}.{k}")
    return errs


def validate_claims(claims: Any) -> None:
    """Check a claims.json document against :data:`CLAIMS_SCHEMA` and its own consistency.

    Beyond the schema: ``threshold`` and ``op`` have exactly the parts of
    ``measured``, ids are unique, and every ``verdict`` (and part verdict) is
    what :func:`verdict` gives for the numbers.

    Raises:
        ClaimsError: listing every problem found.
    """
    errs = schema_errors(claims, CLAIMS_SCHEMA)
    if not errs:
        ids = [c["id"] for c in claims]
        if len(set(ids)) != len(ids):
            errs.append(f"$: duplicate claim ids {ids}")
        for i, c in enumerate(claims):
            m, t, o = c["measured"], c["threshold"], c["op"]
            if set(t) != set(m) or set(o) != set(m):
                errs.append(f"$[{i}] ({c['id']}): measured, threshold and op parts differ")
                continue
            for k in m:
                if o[k] == "in" and not isinstance(t[k], list):
                    errs.append(f"$[{i}].threshold.{k}: op 'in' needs [lo, hi]")
                if o[k] != "in" and isinstance(t[k], list):
                    errs.append(f"$[{i}].threshold.{k}: op {o[k]!r} needs a number")
            if errs:
                continue
            expect = verdict(m, t, o)
            if c["verdict"] != expect:
                errs.append(
                    f"$[{i}] ({c['id']}): verdict {c['verdict']} but the numbers give {expect}"
                )
            for k, pv in (c.get("part_verdicts") or {}).items():
                if k not in m or pv != ("PASS" if compare(m[k], t[k], o[k]) else "FAIL"):
                    errs.append(f"$[{i}].part_verdicts.{k}: {pv} inconsistent")
    if errs:
        raise ClaimsError(
            "claims.json is invalid: "
            + "; ".join(errs[:20])
            + (f" (+{len(errs) - 20} more)" if len(errs) > 20 else "")
        )
