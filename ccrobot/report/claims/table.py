"""The claim table :data:`CLAIMS`: each claim's text with its rule, what the paper says, the
metric, its measure function and its rules ``(part pattern, op, threshold)``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ccrobot.report.claims.measures import (
    Measure,
    ablation_no_fhat_ratio,
    kp_range,
    measure_c1,
    measure_c2,
    measure_c3,
    measure_c4,
    measure_c5,
    measure_c6,
    measure_c7,
    measure_c8,
    measure_c9,
)
from ccrobot.report.claims.thresholds import (
    BOUNDED_MM,
    FORCE_RMS_TOLERANCE_N,
    FORCE_TOLERANCE_N,
    FROZEN_MARGIN,
    KP_BAND_FRACTION,
    LEARNING_MATTERS_RATIO,
    PAPER_KP,
    ROBUST_RATIO,
    START_BAND,
    START_WINDOW_S,
    TRACK_MM,
    TRACK_MRAD,
)


@dataclass(frozen=True)
class Rule:
    """Threshold of every measured part whose name matches ``parts`` (fnmatch; the first match wins).

    ``op = None`` marks the matching parts as *reported*, not judged.
    ``threshold`` is a value or a callable ``(Results) -> value``;
    ``(Results, part) -> value`` when ``per_part``.
    """

    parts: str
    op: str | None
    threshold: Any
    per_part: bool = False


@dataclass(frozen=True)
class ClaimSpec:
    id: str
    claim: str
    paper_says: str
    metric: str
    measure: Measure
    rules: tuple[Rule, ...]


_RULE_TEXT = "PASS if every part meets its threshold, PARTIAL if some do, FAIL if none (a missing measurement fails)."

#: C1: the 1 mm crossing within ±KP_BAND_FRACTION of the paper's Kp.
KP_BAND = [PAPER_KP * (1.0 - KP_BAND_FRACTION), PAPER_KP * (1.0 + KP_BAND_FRACTION)]


def _scaled_threshold(base: float) -> Any:
    """Per-part threshold of a ``<run>_scaled.*`` part: ``base`` × the run's amplitude scale."""

    def threshold(R: Any, part: str) -> float | None:
        o = R[part.rsplit(".", 1)[0]]
        return None if o is None else base * float(o.spec.params["amplitude_scale"])

    return threshold


#: Every claim, its rule and its thresholds.
CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec(
        "C1",
        f"FL-PD (Kv = 10) needs Kp >= 400 for an RMS position error below 1 mm. Measured: the Kp at which the RMS "
        f"error crosses 1 mm, interpolated log-log between the bracketing sweep points (from there on every larger Kp "
        f"of the sweep stays below 1 mm). PASS if it lies within ±{100 * KP_BAND_FRACTION:g} % of {PAPER_KP:g} "
        f"({KP_BAND[0]:g}–{KP_BAND[1]:g}); PARTIAL if it lies elsewhere inside the sweep; FAIL if the sweep does not "
        f"cross 1 mm.",
        "Sec. 4: 'for achieving a tracking error of less than a millimeter, a relatively large proportional gain "
        "should be selected (Kp >= 400)'; Fig. 2 uses Kp = 200, Kv = 10.",
        "RMS of ||(x, y) - (x_d, y_d)|| over the evaluation window, per Kp [1/s^2]; Kp at 1 mm [1/s^2]",
        measure_c1,
        (Rule("kp_at_1mm", "in", KP_BAND), Rule("kp_at_1mm_in_sweep", "in", kp_range)),
    ),
    ClaimSpec(
        "C2",
        "The NN impedance controller tracks better than the FL-PD of Fig. 2 (Kp = 200, Kv = 10, no force "
        "feed-forward), on equal terms: both in environment (44), (a) tracking: no impedance filter, RMS error "
        "against x_d; (b) impedance: the same filter (45) in front of both, RMS error against x_c. Judged: NN/PD "
        "RMS position error ratio < 1 in both settings. Reported, not judged: NN over its frozen-weight twin "
        "(eta1 = eta2 = 0) in each setting, which separates learning from the robust PD's larger gain. "
        + _RULE_TEXT,
        "Sec. 4 / Conclusion: 'the proposed controller can perform better than standard PD controller in terms of "
        "tracking error'; 'able to achieve arbitrary small overshoot, undershoot, and tracking errors'.",
        "ratio of RMS position errors over the evaluation window (tracking: against x_d; impedance: against x_c)",
        measure_c2,
        (Rule("nn_over_pd_*", "<", 1.0), Rule("nn_over_frozen_*", None, None)),
    ),
    ClaimSpec(
        "C3",
        f"The NN controller is robust to the disturbances tau_d = 0.2 N m and 0.2 sin(20 pi t) N m, on every actuator "
        f"(the paper's; at home a pure yaw moment) and on actuator 1 only (parts one_actuator.*): RMS position and "
        f"orientation errors at most {ROBUST_RATIO:g}x those of the undisturbed twin of the same duration, and that "
        f"ratio at most {FROZEN_MARGIN:g}x the frozen-weight twin's (learning must not cost robustness). The FL-PD in "
        f"the same environment (44) behind filter (45) is evidence. " + _RULE_TEXT,
        "Sec. 4: 'The results indicate that the controller is robust to unknown but bounded disturbances' "
        "(and the PD 'is not able to track the inputs very well').",
        "disturbed / undisturbed RMS error (position, orientation), NN controller, and its ratio to the frozen twin's; "
        "frozen and PD ratios in the evidence",
        measure_c3,
        (Rule("*_over_frozen", "<=", FROZEN_MARGIN), Rule("*", "<=", ROBUST_RATIO)),
    ),
    ClaimSpec(
        "C4",
        f"The NN controller is robust to the M, N reduction by '80 %' under both readings (plant.mass_scale 0.2 and "
        f"0.8): RMS position and orientation errors at most {ROBUST_RATIO:g}x those of the nominal twin, and that ratio "
        f"at most {FROZEN_MARGIN:g}x the frozen-weight twin's for the same mass reading. "
        + _RULE_TEXT,
        "Sec. 4: 'M and N are reduced by a factor of 80% in the robot simulator. The response is almost identical "
        "to the one shown in Figure 3'.",
        "mass-scaled / nominal RMS error (position, orientation), NN controller, and its ratio to the frozen twin's; "
        "frozen and PD ratios in the evidence",
        measure_c4,
        (Rule("*_over_frozen", "<=", FROZEN_MARGIN), Rule("*", "<=", ROBUST_RATIO)),
    ),
    ClaimSpec(
        "C5",
        f"Across the environment grid (Me, Be, Ke) the NN controller tracks wherever the impedance is achievable "
        f"(min-norm actuator torque for the desired motion against the environment within the effort limit): RMS "
        f"position error <= {TRACK_MM:g} mm and orientation error <= {TRACK_MRAD:.3g} mrad (5 % of the amplitudes) at "
        f"every achievable grid point. A grid point not achievable at the paper's amplitude is run again at amplitude x "
        f"limit / (1.1 x predicted peak torque) (runs *_scaled) and judged with both thresholds scaled by the same "
        f"factor and no saturation event, so every grid point is tested. " + _RULE_TEXT,
        "Sec. 4: Me, Be, Ke changed from 0 to 0.9, 0 to 100 and 0 to 18: 'as long as the desired impedance is "
        "achievable, the controller is able to control the system with significant changes in characteristics of "
        "the environment'.",
        "RMS position [mm] / orientation [mrad] error against x_c per achievable grid point; scaled points also "
        "saturation events",
        measure_c5,
        (
            Rule("*_scaled.position_mm", "<=", _scaled_threshold(TRACK_MM), per_part=True),
            Rule("*_scaled.orientation_mrad", "<=", _scaled_threshold(TRACK_MRAD), per_part=True),
            Rule("*_scaled.saturation_events", "==", 0.0),
            Rule("*.position_mm", "<=", TRACK_MM),
            Rule("*.orientation_mrad", "<=", TRACK_MRAD),
        ),
    ),
    ClaimSpec(
        "C6",
        f"NN impedance position/force control tracks FY = 1 N (|mean F_y - 1| <= {FORCE_TOLERANCE_N:g} N and RMS "
        f"force error <= {FORCE_RMS_TOLERANCE_N:g} N) while X "
        f"and Psi track (RMS error <= {TRACK_MM:g} mm and <= {TRACK_MRAD:.3g} mrad against x_c). "
        + _RULE_TEXT,
        "Sec. 4, Fig. 4: force in Y (FY = 1 N), position in X and orientation tracked; 'force and position "
        "controllers are robust'.",
        "|mean F_y - F_d| and RMS(F_y - F_d) [N] (true contact force), RMS x and psi errors against x_c over the "
        "evaluation window",
        measure_c6,
        (
            Rule("force_mean_error_N", "<=", FORCE_TOLERANCE_N),
            Rule("force_rms_error_N", "<=", FORCE_RMS_TOLERANCE_N),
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
        f"one trajectory period, at most a quarter of the run). Learning is separated from the feedback gain that "
        f"grows with ||Z|| by two ablations of the same run (same window): leaving f_hat out of the force (weights "
        f"still tuned, robust term unchanged) makes the RMS error at least {LEARNING_MATTERS_RATIO:g}x the full NN's "
        f"(learning matters), and keeping f_hat with the robust gain frozen at rho*Z_M costs less than dropping "
        f"f_hat (f_hat, not the growing gain, carries most of the improvement). " + _RULE_TEXT,
        "Sec. 3: 'At the beginning of the control process where all the weights of the NN controller are zero, the "
        "controller acts like a robust PD controller. The performance improves over time as the NN controller is trained.'",
        "||Z(0)||_F; RMS position error ratios over windows; ablation / full NN RMS error ratios (evaluation window)",
        measure_c8,
        (
            Rule("initial_weight_norm", "<=", 0.0),
            Rule("start_error_nn_over_frozen", "in", list(START_BAND)),
            Rule("last_over_first_window", "<", 1.0),
            Rule("last_window_nn_over_frozen", "<", 1.0),
            Rule("ablation_no_fhat_over_nn", ">=", LEARNING_MATTERS_RATIO),
            Rule("ablation_fixed_robust_gain_over_nn", "<", ablation_no_fhat_ratio),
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
