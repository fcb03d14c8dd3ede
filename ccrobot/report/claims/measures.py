"""The measure functions of the claims: runs in, named numbers (one per judged part) and evidence out."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ccrobot.report.claims.achievability import impedance_achievable
from ccrobot.report.claims.thresholds import (
    ONE_MM,
    PAPER_KP,
    SETTLE_FRACTION,
    START_WINDOW_S,
    TRANSIENT_WINDOW_S,
)
from ccrobot.report.claims.verdicts import Number
from ccrobot.report.results import Results, RunOutcome


# ----------------------------------------------------------------------------- helpers
def _mm(v: Number) -> Number:
    return None if v is None else 1e3 * v


def _ratio(a: Number, b: Number) -> Number:
    if a is None or b is None or not b > 0:
        return None
    return a / b


#: The status ``evidence["runs"]`` gives a run the set does not contain (``reproduce --only``).
NOT_IN_SET = "not in the run set"


def _status(o: RunOutcome | None) -> str:
    if o is None:
        return NOT_IN_SET
    return o.status + (f" ({o.error})" if o.error else "")


def _runs(R: Results, names: list[str]) -> dict[str, str]:
    return {n: _status(R[n]) for n in names}


def _group_runs(R: Results, group: str, runs: list[RunOutcome] | None = None) -> dict[str, str]:
    """:func:`_runs` of a run group's ``runs`` (default: the group's, in set order); a group
    absent from the set is one entry ``group <name>``."""
    names = [o.spec.name for o in (R.group(group) if runs is None else runs)]
    return _runs(R, names) if names else {f"group {group}": NOT_IN_SET}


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


def _force_axes(o: RunOutcome) -> list[int]:
    if not o.config["impedance.enabled"]:
        return []
    return [i for i, m in enumerate(o.config["impedance.mode"]) if m == "force"]


def transients(
    R: Results, name: str, window_s: float = TRANSIENT_WINDOW_S
) -> dict[str, Any] | None:
    """The first ``window_s`` of a run: position error and force transient.

    * ``max_error_mm`` / ``rms_error_mm``: ``‖(x, y) − (x_c, y_c)‖`` over ``[0, min(window_s, T)]``;
    * ``force_overshoot_N``: ``max(0, max sign(F_d)·(F − F_d))`` over that window on the first
      force-controlled axis (true contact force), ``force_overshoot_fraction`` the same over ``|F_d|``;
    * ``force_settling_s``: the time after which ``|F − F_d| ≤ SETTLE_FRACTION·|F_d|`` for the rest
      of the run (``None`` and ``force_settled = False`` if the last sample is outside the band).

    Force entries are ``None`` where the run has no force reference. ``None`` for a run without a log.
    """
    o = R[name]
    log = R.log(name) if o is not None and o.metrics is not None else None
    if o is None or log is None or not log["t"].size:
        return None
    t = log["t"]
    t1 = min(window_s, float(t[-1]))
    m = t <= t1 + 1e-12
    e = _pos_err(log)[m]
    out: dict[str, Any] = {
        "window_s": [0.0, t1],
        "max_error_mm": _mm(_max(e)),
        "rms_error_mm": _mm(_rms(e)),
        "force_overshoot_N": None,
        "force_overshoot_fraction": None,
        "force_settling_s": None,
        "force_settled": None,
    }
    axes = _force_axes(o)
    if axes and "Fd" in log:
        i = axes[0]
        fd, f = log["Fd"][:, i], log["F"][:, i]
        if np.all(np.abs(fd) > 0):
            over = max(0.0, float(np.max(np.sign(fd[m]) * (f[m] - fd[m]))))
            outside = np.abs(f - fd) > SETTLE_FRACTION * np.abs(fd)
            out["force_overshoot_N"] = over
            out["force_overshoot_fraction"] = over / float(np.max(np.abs(fd[m])))
            out["force_settled"] = not bool(outside[-1])
            if not outside.any():
                out["force_settling_s"] = float(t[0])
            elif not outside[-1]:
                out["force_settling_s"] = float(t[int(np.flatnonzero(outside)[-1]) + 1])
    return out


def _first_2s(R: Results, names: list[str]) -> dict[str, Any]:
    return {n: transients(R, n) for n in names}


# ----------------------------------------------------------------------------- measures
Measure = Callable[[Results], tuple[dict[str, Number], dict[str, Any]]]


def _kp_sweep(R: Results) -> list[RunOutcome]:
    return sorted(R.group("kp_sweep"), key=lambda o: float(o.spec.params["kp"]))


def crossing_kp(kps: list[float], errs: list[Number], level: float = ONE_MM) -> Number:
    """The Kp at which the RMS error crosses ``level`` [m], log-log interpolated.

    The bracket is the last sweep step where the error goes from ``≥ level`` to
    ``< level`` and stays below for every larger Kp:
    ``ln Kp = ln K_0 + (ln level − ln e_0)(ln K_1 − ln K_0)/(ln e_1 − ln e_0)``.
    ``None`` when the sweep never stays below ``level``, when it is below already at its
    smallest Kp (no extrapolation), or when an error in the bracket is missing.
    """
    i = next(
        (j for j in range(len(kps)) if all(e is not None and e < level for e in errs[j:])), None
    )
    if i is None or i == 0 or errs[i - 1] is None or not errs[i - 1] > 0 or not errs[i] > 0:
        return None
    k0, k1, e0, e1 = kps[i - 1], kps[i], float(errs[i - 1]), float(errs[i])
    if e0 == e1:
        return None
    lk = np.log(k0) + (np.log(level) - np.log(e0)) * (np.log(k1) - np.log(k0)) / (
        np.log(e1) - np.log(e0)
    )
    return float(np.exp(lk))


def measure_c1(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    runs = _kp_sweep(R)
    kps = [float(o.spec.params["kp"]) for o in runs]
    errs = [o.metric("rms_position_error_m") for o in runs]
    kp_min: Number = None
    for i, o in enumerate(runs):
        if all(e is not None and e < ONE_MM for e in errs[i:]):
            kp_min = float(o.spec.params["kp"])
            break
    k_cross = crossing_kp(kps, errs)
    ev = {
        "rms_position_error_mm_by_kp": {
            f"{o.spec.params['kp']:g}": _mm(e) for o, e in zip(runs, errs, strict=True)
        },
        "smallest_kp_below_1mm": kp_min,
        "eval_window_s": runs[0].metrics.get("eval_window_s") if runs and runs[0].metrics else None,
        "runs": _group_runs(R, "kp_sweep", runs),
        "rule": "Kp where the RMS error crosses 1 mm, log-log interpolated between the bracketing sweep "
        "points (from there on every larger Kp stays below 1 mm)",
    }
    return {"kp_at_1mm": k_cross, "kp_at_1mm_in_sweep": k_cross}, ev


def kp_band(R: Results) -> list[float]:
    """``[lo, hi]``: the sweep neighbours of 400 (one sweep step either side)."""
    kps = [float(o.spec.params["kp"]) for o in _kp_sweep(R)]
    lo = max((k for k in kps if k < PAPER_KP), default=PAPER_KP)
    hi = min((k for k in kps if k > PAPER_KP), default=PAPER_KP)
    return [lo, hi]


def kp_range(R: Results) -> list[float]:
    kps = [float(o.spec.params["kp"]) for o in _kp_sweep(R)] or [PAPER_KP]
    return [min(kps), max(kps)]


#: Claim C2 settings: setting → (metric, {controller: run}); every run in environment (44).
C2_SETTINGS: dict[str, tuple[str, dict[str, str]]] = {
    "tracking": (
        "rms_position_error_desired_m",
        {"nn": "c2_nn_tracking", "pd": "c2_pd_tracking", "frozen": "c2_frozen_tracking"},
    ),
    "impedance": (
        "rms_position_error_m",
        {"nn": "fig3_nn_position", "pd": "c2_pd_impedance", "frozen": "fig3_nn_position_frozen"},
    ),
}


def measure_c2(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    """NN vs FL-PD on equal terms (both in environment (44)): tracking x_d without the impedance
    filter, and x_c behind the same filter (45); the frozen twin isolates learning from gain."""
    measured: dict[str, Number] = {}
    ev: dict[str, Any] = {}
    names: list[str] = []
    for setting, (key, runs) in C2_SETTINGS.items():
        err = {c: R.metric(n, key) for c, n in runs.items()}
        measured[f"nn_over_pd_{setting}"] = _ratio(err["nn"], err["pd"])
        measured[f"nn_over_frozen_{setting}"] = _ratio(err["nn"], err["frozen"])
        ev[setting] = {
            "error_against": "x_d" if key.endswith("desired_m") else "x_c",
            "rms_position_error_mm": {runs[c]: _mm(v) for c, v in err.items()},
            "rms_orientation_error_mrad": {
                n: _mm(
                    R.metric(
                        n,
                        "rms_orientation_error_desired_rad"
                        if key.endswith("desired_m")
                        else "rms_orientation_error_rad",
                    )
                )
                for n in runs.values()
            },
        }
        names += list(runs.values())
    paper = ["fig2_pd", "fig3_nn_position", "fig3_nn_position_frozen"]
    ev["fig3_setting (PD in free space against x_d, NN against x_c)"] = {
        "rms_position_error_mm": {n: _mm(R.metric(n, "rms_position_error_m")) for n in paper},
        "nn_over_pd": _ratio(
            R.metric("fig3_nn_position", "rms_position_error_m"),
            R.metric("fig2_pd", "rms_position_error_m"),
        ),
    }
    ev["first_2s"] = _first_2s(R, paper)
    ev["runs"] = _runs(R, list(dict.fromkeys(names + paper)))
    ev["note"] = (
        "verdict parts: nn_over_pd_* (the paper's claim); nn_over_frozen_* are reported, not judged "
        "(learning vs the robust PD's gain, ≈ 1000 N/m against the FL-PD's ≈ 320 N/m)"
    )
    return measured, ev


def _part(variant: str) -> str:
    """Measured-part prefix of a robustness variant (``one_dist_sine`` → ``one_actuator.dist_sine``)."""
    return "one_actuator." + variant[4:] if variant.startswith("one_") else variant


def _robust(R: Results, variants: tuple[str, ...]) -> tuple[dict[str, Number], dict[str, Any]]:
    """NN perturbed/unperturbed ratios (judged ≤ ROBUST_RATIO) and their ratio to the frozen
    twin's (judged ≤ FROZEN_MARGIN); FL-PD ratios in the same environment as evidence."""
    measured: dict[str, Number] = {}
    ev: dict[str, Any] = {"absolute": {}, "frozen_ratios": {}, "pd_ratios": {}}
    names = []
    for v in variants:
        for q, key in (
            ("position", "rms_position_error_m"),
            ("orientation", "rms_orientation_error_rad"),
        ):
            r = {
                c: _ratio(R.metric(f"robust_{c}_{v}", key), R.metric(f"robust_{c}_nominal", key))
                for c in ("nn", "frozen", "pd")
            }
            measured[f"{_part(v)}.{q}_ratio"] = r["nn"]
            measured[f"{_part(v)}.{q}_ratio_over_frozen"] = _ratio(r["nn"], r["frozen"])
            ev["frozen_ratios"][f"{_part(v)}.{q}_ratio"] = r["frozen"]
            ev["pd_ratios"][f"{_part(v)}.{q}_ratio"] = r["pd"]
    for ctrl in ("nn", "frozen", "pd"):
        names += [f"robust_{ctrl}_nominal"] + [f"robust_{ctrl}_{v}" for v in variants]
    ev["setting"] = (
        "NN, frozen twin and FL-PD all in environment (44) behind impedance filter (45), errors against x_c"
    )
    for n in names:
        ev["absolute"][n] = {
            "rms_position_error_mm": _mm(R.metric(n, "rms_position_error_m")),
            "rms_orientation_error_mrad": _mm(R.metric(n, "rms_orientation_error_rad")),
        }
    ev["runs"] = _runs(R, names)
    return measured, ev


def measure_c3(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    return _robust(R, ("dist_constant", "dist_sine", "one_dist_constant", "one_dist_sine"))


def measure_c4(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    return _robust(R, ("mass_0.2", "mass_0.8"))


def measure_c5(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    """Achievable grid points at the paper's amplitude; the others at the scaled amplitude
    (``*_scaled``: thresholds × ``amplitude_scale``, no saturation event allowed)."""
    measured: dict[str, Number] = {}
    judged, not_achievable, scaled = {}, {}, {}
    for o in R.group("environment"):
        ok, peak = impedance_achievable(o.config)
        if "amplitude_scale" in o.spec.params:
            s = float(o.spec.params["amplitude_scale"])
            sat = (o.metrics or {}).get("saturation_events") if o.ok else None
            scaled[o.spec.name] = {
                "Me": o.spec.params["Me"],
                "Be": o.spec.params["Be"],
                "Ke": o.spec.params["Ke"],
                "amplitude_scale": s,
                "paper_amplitude_peak_torque_over_limit": o.spec.params.get("peak_over_limit"),
                "peak_torque_over_limit": peak,
                "rms_position_error_mm": _mm(o.metric("rms_position_error_m")),
                "rms_orientation_error_mrad": _mm(o.metric("rms_orientation_error_rad")),
                "saturation_events": sat,
                "status": _status(o),
                **({"note": o.spec.note} if o.spec.note else {}),
            }
            measured[f"{o.spec.name}.position_mm"] = _mm(o.metric("rms_position_error_m"))
            measured[f"{o.spec.name}.orientation_mrad"] = _mm(o.metric("rms_orientation_error_rad"))
            measured[f"{o.spec.name}.saturation_events"] = None if sat is None else float(sat)
            continue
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
        "not achievable at the paper's amplitude (not judged there)": not_achievable,
        "judged at the scaled amplitude": scaled,
        "achievability": "peak min-norm actuator torque for nominal inverse dynamics + environment wrench along x_d <= effort limit",
        "scaled_rule": "amplitude x limit / (1.1 x predicted peak torque); thresholds x the same factor; no saturation event",
        "runs": _group_runs(R, "environment"),
    }
    return measured, ev


def measure_c6(R: Results) -> tuple[dict[str, Number], dict[str, Any]]:
    name = "fig4_nn_force"
    o = R[name]
    measured: dict[str, Number] = {
        "force_mean_error_N": None,
        "force_rms_error_N": None,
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
        measured["force_rms_error_N"] = o.metric("rms_force_error_N")
        measured["x_rms_error_mm"] = _mm(_rms(log["x"][w, 0] - log["xc"][w, 0]))
        measured["psi_rms_error_mrad"] = _mm(_rms(log["x"][w, 2] - log["xc"][w, 2]))
        ev.update(
            {
                "mean_force_N": mean_f,
                "desired_force_N": float(fd[1]),
                "x_rms_error_vs_desired_mm": _mm(_rms(log["x"][w, 0] - log["xd"][w, 0])),
                "psi_rms_error_vs_desired_mrad": _mm(_rms(log["x"][w, 2] - log["xd"][w, 2])),
                "eval_window_s": o.metrics.get("eval_window_s") if o.metrics else None,
                "first_2s": _first_2s(R, [name]),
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
                "first_2s": _first_2s(R, [name]),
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
        ev["eval_window_s"] = [0.0, T]  # first and last windows of the whole run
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
    ev: dict[str, Any] = {"runs": _runs(R, names), "first_2s": _first_2s(R, names[:2])}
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
            ev["eval_window_s"] = [tf, float(log["t"][-1]) if log["t"].size else tf]
            measured["aware_qp.after_rms_mm"] = _mm(after)
            measured["aware_qp.diverged"] = 1.0 if o.status == "diverged" else 0.0
    return measured, ev
