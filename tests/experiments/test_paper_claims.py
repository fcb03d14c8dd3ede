"""What issue 5 must show: the paper's Section 4 claims, measured.

Full-duration (10 s) versions are ``@pytest.mark.slow``; the quick variants
run in CI on 1.5–3 s horizons with thresholds justified by the full runs.
Claims that do not hold in this simulation are ``xfail(strict=True)`` with
the measured number, so an improvement shows up as XPASS (update the note).

Measured with the shipped scenarios (10 s, window [2, 10] s; errors against
``x_c``, the impedance filter's output, as the issue defines them):

=============================  ===========  =========  ==============================
run                            RMS (x, y)   RMS ψ      note
=============================  ===========  =========  ==============================
nn_position                    1.755 mm     0.35 mrad  goal 1 mm: FAIL (1.29 mm at 30 s)
nn_position, Λ = 200           0.856 mm     0.17 mrad  reaches the goal
nn_position_frozen             3.954 mm     0.67 mrad  learning ratio 0.44 ≤ 0.5: PASS
pd (Kp 200)                    2.417 mm     3.98 mrad
pd_kp400                       1.265 mm     2.09 mrad  paper "< 1 mm for Kp ≥ 400": FAIL
pd Kp 500 / 600                1.008 / 0.824 mm        crosses 1 mm at Kp ≈ 505
nn_force                       mean F_y 0.998 N        within 0.05 N: PASS; X 1.73 mm
=============================  ===========  =========  ==============================

The PD error is friction the nominal model does not have (with friction off
and Kp 400 the residual is 4e-5 m, tests/control/test_controllers.py).
Robustness (nn_position): disturbances and mass_scale 0.2/0.8 barely change
the error; Me = 0 is the unstable free-space yaw loop (spectral radius 2.6);
Me = 0.9 and Be = 100 need more torque than the URDF's 10 N m effort limit
on the desired trajectory itself (12.4 and 175 N m) and saturate. None diverges.
"""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.control.redundancy import resolve_redundancy
from ccrobot.experiments.build import robots_for, trajectory_from_config
from ccrobot.experiments.config import load_scenario, matrix
from ccrobot.experiments.engines import run
from ccrobot.experiments.stability import zero_weight_spectral_radius

_CACHE: dict[tuple, dict] = {}


def measure(
    scenario: str, duration: float | None = None, eval_start: float | None = None, **overrides
) -> dict:
    """Run once per session; metrics plus per-axis errors over the evaluation window.

    The default engine (compiled when a C compiler exists; it agrees with numpy to ~1e-15 m,
    tests/engine) keeps these end-to-end runs short."""
    over = {k.replace("__", "."): v for k, v in overrides.items()}
    if duration is not None:
        over["duration"] = duration
    if eval_start is not None:
        over["metrics.eval_start"] = eval_start
    key = (scenario, tuple(sorted((k, repr(v)) for k, v in over.items())))
    if key not in _CACHE:
        cfg = load_scenario(scenario, over)
        res = run(cfg)
        m = dict(res.metrics)
        log = res.log
        t0 = m["eval_window_s"][0]
        w = log["t"] >= t0 - 1e-12
        m["rms_x_axis_m"] = float(np.sqrt(np.mean((log["x"][w, 0] - log["xc"][w, 0]) ** 2)))
        if "signal.k_hat" in log:
            m["k_hat_end"] = log["signal.k_hat"][-1].tolist()
        m["spectral_radius"] = zero_weight_spectral_radius(cfg)
        m["torque_ratio"] = required_torque_ratio(cfg)
        _CACHE[key] = m
        print(
            f"[claims] {scenario} {over}: pos {m['rms_position_error_m'] * 1e3:.3f} mm, "
            f"psi {m['rms_orientation_error_rad'] * 1e3:.3f} mrad, F {m['mean_force_N']}, "
            f"sat {m['saturation_events']}, diverged {m['diverged']}"
        )
    return _CACHE[key]


def required_torque_ratio(cfg) -> float:
    """Peak nominal torque / effort limit to follow x_d exactly with the environment attached.

    ``F = (M̄ + M_e) ẍ_d + h̄ + B_e ẋ_d + K_e (x_d − x_env)`` over one period,
    resolved with minimum norm; > 1 means no controller can track x_d.
    """
    robot = robots_for(cfg)
    n = robot.n_task
    traj = trajectory_from_config(cfg, robot)
    Z = np.zeros((n, n))
    Me = Be = Ke = Z
    if cfg["environment.kind"] == "mass_spring_damper" and cfg["environment.attached"]:
        Me, Be, Ke = (matrix(cfg[f"environment.{k}"], n, k) for k in ("Me", "Be", "Ke"))
    rest = np.asarray(cfg["environment.rest_pose"] or robot.home_pose, dtype=float)
    q, worst = None, 0.0
    for t in np.linspace(0.0, 1.0, 101):
        xd, v, a = traj(float(t))
        q = robot.inverse_kinematics(xd, q)
        M, h = robot.task_dynamics(q, v)
        tau = resolve_redundancy(robot, q, (M + Me) @ a + h + Be @ v + Ke @ (xd - rest))
        worst = max(worst, float(np.max(np.abs(tau) / robot.effort_limit)))
    return worst


# ================================================================== quick variants (CI)
QUICK = 3.0  # s, window [2, 3]


def test_learning_beats_its_frozen_robust_pd_quick():
    """3 s: learning is still in progress. Measured 2.16 vs 3.95 mm (0.55); at 10 s 0.44."""
    learn = measure("nn_position", QUICK)
    frozen = measure("nn_position_frozen", QUICK)
    assert not learn["diverged"] and not frozen["diverged"]
    assert learn["rms_position_error_m"] <= 0.6 * frozen["rms_position_error_m"]
    assert learn["rms_orientation_error_rad"] <= 0.7 * frozen["rms_orientation_error_rad"]


def test_pd_kp_threshold_quick():
    """After the 2 s window start the PD error is periodic: 3 s gives the 10 s numbers to 1e-6.

    Measured RMS: Kp 200 2.417 mm, 400 1.265 mm, 500 1.008 mm, 600 0.824 mm.
    The error scales like 1/Kp (friction the nominal model lacks); 1 mm is
    crossed at Kp ≈ 505, not at the paper's 400.
    """
    e = {
        kp: measure("pd", QUICK, controller__kp=float(kp))["rms_position_error_m"]
        for kp in (200, 400, 600)
    }
    assert e[200] > e[400] > e[600]
    assert e[400] > 1e-3 > e[600]
    assert (
        load_scenario("pd")["controller.kp"] == 200.0
        and load_scenario("pd_kp400")["controller.kp"] == 400.0
    )
    assert e[200] / e[400] == pytest.approx(2.0, rel=0.1)  # ~1/Kp


@pytest.mark.xfail(
    strict=True, reason="paper: Kp >= 400 gives < 1 mm; measured 1.265 mm (threshold Kp ~ 505)"
)
def test_paper_claim_kp400_below_1mm():
    assert measure("pd", QUICK, controller__kp=400.0)["rms_position_error_m"] < 1e-3


def test_nn_force_quick():
    """3 s: F_y over [2, 3] s averages 0.9993 N, K̂e = 10.015 (true 10), X 2.4 mm, ψ 0.57 mrad."""
    m = measure("nn_force", QUICK)
    assert not m["diverged"] and m["saturation_events"] == 0
    assert abs(m["mean_force_N"] - 1.0) <= 0.05
    assert m["k_hat_end"][1] == pytest.approx(10.0, rel=0.05)
    assert m["rms_x_axis_m"] < 3e-3  # of a 100 mm, 1 Hz motion
    assert m["rms_orientation_error_rad"] < 1e-3  # of a 157 mrad, 1 Hz motion


ROBUST_QUICK = {"duration": 1.5, "eval_start": 1.0}


@pytest.mark.parametrize(
    "overrides",
    [
        {"disturbance__kind": "constant"},
        {"disturbance__kind": "sine"},
        {"plant__mass_scale": 0.2},
        {"plant__mass_scale": 0.8},
    ],
    ids=["dist_const", "dist_sine", "mass0.2", "mass0.8"],
)
def test_nn_robust_to_disturbance_and_mass_quick(overrides):
    """1.5 s, window [1, 1.5] s: nominal 1.53 mm; measured 1.60 (constant τd), 0.73 (mass 0.2)."""
    nominal = measure("nn_position", **ROBUST_QUICK)
    m = measure("nn_position", **ROBUST_QUICK, **overrides)
    assert not m["diverged"] and m["saturation_events"] == 0
    assert m["rms_position_error_m"] <= 1.25 * nominal["rms_position_error_m"]
    assert m["rms_orientation_error_rad"] <= 1.25 * nominal["rms_orientation_error_rad"]


def test_pd_is_not_robust_where_the_nn_is_quick():
    """Paper: 'the PD controller is not able to track the inputs very well' under τd and mass change.

    Measured ψ error with τd = 0.2 N m: PD 114 mrad, NN 0.34 mrad (the FL-PD
    yaw stiffness is M̄_ψψ Kp = 1.1 N m/rad); (x, y) with mass_scale 0.2:
    PD 15.7 mm, NN 0.73 mm.
    """
    nn_d = measure("nn_position", **ROBUST_QUICK, disturbance__kind="constant")
    pd_d = measure("pd", **ROBUST_QUICK, disturbance__kind="constant")
    assert pd_d["rms_orientation_error_rad"] > 100 * nn_d["rms_orientation_error_rad"]
    nn_m = measure("nn_position", **ROBUST_QUICK, plant__mass_scale=0.2)
    pd_m = measure("pd", **ROBUST_QUICK, plant__mass_scale=0.2)
    assert pd_m["rms_position_error_m"] > 10 * nn_m["rms_position_error_m"]


@pytest.mark.parametrize(
    ("overrides", "feasible", "stable"),
    [
        ({}, True, True),
        ({"environment.Me": 0.0}, True, False),
        ({"environment.Me": 0.9}, False, True),
        ({"environment.Be": 0.0}, True, True),
        ({"environment.Be": 100.0}, False, True),
        ({"environment.Ke": 0.0}, True, True),
        ({"environment.Ke": 18.0}, True, True),
    ],
)
def test_why_some_environments_fail(overrides, feasible, stable):
    """No simulation: the torque the desired trajectory needs, and the zero-weight loop.

    Needed peak torque (10 N m limit): (44) 5.7, Me = 0.9 12.4, Be = 100 175,
    Ke = 0 9.9 N m (spring and inertia no longer cancel partly at 1 Hz).
    Me = 0 removes the 0.5 kg m² that makes the paper's yaw gains stable.
    """
    cfg = load_scenario("nn_position", overrides)
    assert (required_torque_ratio(cfg) <= 1.0) == feasible
    assert (zero_weight_spectral_radius(cfg) < 1.0) == stable


# ================================================================== full duration (slow)
@pytest.mark.slow
@pytest.mark.xfail(
    strict=True, reason="goal <= 1 mm; measured 1.755 mm at 10 s (1.29 mm after 30 s)"
)
def test_nn_position_one_millimetre_goal():
    assert measure("nn_position")["rms_position_error_m"] <= 1e-3


@pytest.mark.slow
def test_nn_position_measured_error_and_a_setting_that_reaches_1mm():
    m = measure("nn_position")
    assert not m["diverged"] and m["saturation_events"] == 0
    assert m["rms_position_error_m"] < 2e-3  # measured 1.755 mm
    lam = measure("nn_position", controller__lambda=200.0)  # spectral radius 0.9936
    assert lam["spectral_radius"] < 1.0 and not lam["diverged"]
    assert lam["rms_position_error_m"] <= 1e-3  # measured 0.856 mm


@pytest.mark.slow
def test_learning_halves_the_frozen_error():
    learn, frozen = measure("nn_position"), measure("nn_position_frozen")
    assert (
        learn["rms_position_error_m"] <= 0.5 * frozen["rms_position_error_m"]
    )  # 1.755 / 3.954 = 0.44


@pytest.mark.slow
def test_nn_position_beats_pd_as_in_the_paper():
    nn, pd = measure("nn_position"), measure("pd")
    assert nn["rms_position_error_m"] < pd["rms_position_error_m"]  # 1.76 vs 2.42 mm
    assert (
        nn["rms_orientation_error_rad"] < 0.2 * pd["rms_orientation_error_rad"]
    )  # 0.35 vs 3.98 mrad


@pytest.mark.slow
def test_kp_sweep():
    kps = (100, 200, 300, 400, 500, 600, 800)
    e = np.array([measure("pd", controller__kp=float(kp))["rms_position_error_m"] for kp in kps])
    assert np.all(np.diff(e) < 0)
    below = [kp for kp, ei in zip(kps, e, strict=True) if ei < 1e-3]
    assert below[0] in (500, 600) and e[kps.index(400)] > 1e-3
    # log-log interpolation of the 1 mm crossing: measured ~505
    i = int(np.flatnonzero(e < 1e-3)[0])
    k_cross = np.exp(np.interp(np.log(1e-3), np.log(e[[i, i - 1]]), np.log([kps[i], kps[i - 1]])))
    print(
        f"[claims] FL-PD error crosses 1 mm at Kp ~ {k_cross:.0f}; errors {dict(zip(kps, e, strict=True))}"
    )
    assert 400 < k_cross < 600


@pytest.mark.slow
def test_nn_force_full():
    m = measure("nn_force")
    assert abs(m["mean_force_N"] - 1.0) <= 0.05  # measured 0.998 N, RMS force error 0.050 N
    assert m["rms_x_axis_m"] < 2e-3  # 1.73 mm
    assert m["rms_orientation_error_rad"] < 1e-3  # 0.44 mrad


ROBUSTNESS = [
    ("nn_position", {"disturbance.kind": "constant"}),
    ("nn_position", {"disturbance.kind": "sine"}),
    ("nn_position", {"plant.mass_scale": 0.2}),
    ("nn_position", {"plant.mass_scale": 0.8}),
    ("nn_position", {"environment.Me": 0.0}),
    ("nn_position", {"environment.Me": 0.9}),
    ("nn_position", {"environment.Be": 0.0}),
    ("nn_position", {"environment.Be": 100.0}),
    ("nn_position", {"environment.Ke": 0.0}),
    ("nn_position", {"environment.Ke": 18.0}),
    ("nn_force", {"disturbance.kind": "constant"}),
    ("nn_force", {"disturbance.kind": "sine"}),
    ("nn_force", {"plant.mass_scale": 0.2}),
    ("nn_force", {"plant.mass_scale": 0.8}),
]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("scenario", "overrides"), ROBUSTNESS, ids=[f"{s}-{o}" for s, o in ROBUSTNESS]
)
def test_robustness_full(scenario, overrides):
    """No divergence anywhere; where the setting is feasible and stable the error stays near nominal.

    Measured (x, y) / ψ: Me = 0 21 mm (saturated chatter, unstable loop),
    Me = 0.9 48 mm, Be = 100 102 mm (torque-infeasible), Ke = 0 3.2 mm with
    1549 saturated ticks (needs 9.9 of 10 N m); none of the others is more
    than 10 % worse than nominal, and nn_force keeps F_y within 0.002 N of 1 N.
    """
    nominal = measure(scenario)
    m = measure(scenario, **{k.replace(".", "__"): v for k, v in overrides.items()})
    assert not m["diverged"]
    if m["spectral_radius"] < 1.0 and m["torque_ratio"] < 0.9:
        assert m["saturation_events"] == 0
        assert m["rms_position_error_m"] <= 1.25 * nominal["rms_position_error_m"]
        if scenario == "nn_force":
            assert abs(m["mean_force_N"] - 1.0) <= 0.05
    else:
        # the failure has the predicted cause: the actuators run into their limits
        assert m["saturation_events"] > 0
