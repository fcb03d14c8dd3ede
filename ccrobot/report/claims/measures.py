"""The measure functions of the claims: runs in, named numbers (one per judged part) and evidence out."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ccrobot.report.claims.achievability import impedance_achievable
from ccrobot.report.claims.thresholds import ONE_MM, PAPER_KP, START_WINDOW_S
from ccrobot.report.claims.verdicts import Number
from ccrobot.report.results import Results, RunOutcome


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
    measured.update(_ablation_measures(R, ev))
    return measured, ev


#: Learning ablations of claim C8: measured part → run (``ablation`` group).
ABLATION_RUNS = {
    "ablation_no_fhat_over_nn": "ablation_no_fhat",
    "ablation_fixed_robust_gain_over_nn": "ablation_fixed_robust_gain",
}


def _ablation_measures(R: Results, ev: dict[str, Any]) -> dict[str, Number]:
    """RMS position error (vs x_c, the runs' evaluation window) of each ablation over the Fig. 3 NN's."""
    nn = "fig3_nn_position"
    base = R.metric(nn, "rms_position_error_m")
    measured: dict[str, Number] = {}
    detail: dict[str, Any] = {"rms_position_error_mm": {nn: _mm(base)}}
    o = R[nn]
    detail["eval_window_s"] = (o.metrics or {}).get("eval_window_s") if o is not None else None
    for part, name in ABLATION_RUNS.items():
        err = R.metric(name, "rms_position_error_m")
        measured[part] = _ratio(err, base)
        detail["rms_position_error_mm"][name] = _mm(err)
    detail["runs"] = _runs(R, [nn, *ABLATION_RUNS.values()])
    ev["ablation"] = detail
    return measured


def ablation_no_fhat_ratio(R: Results) -> Number:
    """The measured ``ablation_no_fhat_over_nn`` (threshold of the fixed-gain part of C8)."""
    return _ablation_measures(R, {})["ablation_no_fhat_over_nn"]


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
