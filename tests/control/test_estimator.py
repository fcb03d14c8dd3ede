"""Tests of ccrobot/control/estimator.py (environment of paper eq. 44)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ccrobot.control.estimator import StiffnessEstimator, StiffnessEstimatorConfig
from ccrobot.errors import ConfigError

DT = 1e-3
W = 2.0 * np.pi  # 1 Hz
ME, BE, KE = 0.5, 1.0, 10.0  # paper eq. (44)


def contact_data(t, d0, a, me=ME, be=BE, ke=KE):
    """δ = d0 + a sin(ωt), its rate, and F = Me δ̈ + Be δ̇ + Ke δ."""
    d = d0 + a * np.sin(W * t)
    v = a * W * np.cos(W * t)
    acc = -a * W * W * np.sin(W * t)
    return d, v, me * acc + be * v + ke * d


def run(config, d0, a, seconds=20.0, noise=0.0, seed=0, **env):
    est = StiffnessEstimator(config)
    rng = np.random.default_rng(seed)
    lowest = np.inf
    for k in range(int(round(seconds / DT)) + 1):
        d, v, F = contact_data(k * DT, d0, a, **env)
        lowest = min(lowest, est.update(d, v, F + noise * rng.normal(), DT))
    return est, lowest


def filter_gain(lam):
    """|H(jω)| of H(s) = λ²/(s+λ)²."""
    return lam * lam / (lam * lam + W * W)


# ---------------------------------------------------------------------- config
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"initial_stiffness": 0.0}, "initial_stiffness"),
        ({"stiffness_lower_bound": -1.0}, "stiffness_lower_bound"),
        ({"forgetting_factor": 0.0}, "forgetting_factor"),
        ({"forgetting_factor": 1.01}, "forgetting_factor"),
        ({"initial_covariance": 0.0}, "initial_covariance"),
        ({"filter_bandwidth": float("inf")}, "filter_bandwidth"),
        ({"initial_damping": float("nan")}, "initial_damping"),
        ({"covariance_max": 10.0}, "covariance_max"),
        ({"model": "linear"}, "mass_spring_damper, spring_damper, spring"),
    ],
)
def test_invalid_config_raises_config_error(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        StiffnessEstimatorConfig(**kwargs)


def test_valid_edge_config_and_initial_estimate():
    cfg = StiffnessEstimatorConfig(forgetting_factor=1.0, initial_stiffness=0.5)
    est = StiffnessEstimator(cfg)
    assert est.stiffness == 0.5
    assert est.estimate == cfg.stiffness_lower_bound == 1.0  # bounded from the start
    np.testing.assert_array_equal(est.theta, [0.5, 0.0, 0.0])
    est.update(0.0, 0.0, 0.0, DT)  # first sample only starts the filters
    with pytest.raises(ConfigError, match="dt"):
        est.update(0.0, 0.0, 0.0, 0.0)


# ---------------------------------------------------------------------- filter
def test_state_variable_filter_is_exact_for_cubic_penetration_and_linear_force():
    """Hermite/linear interpolation + expm: the filter equals the continuous one."""
    lam = 40.0
    est = StiffnessEstimator(StiffnessEstimatorConfig(filter_bandwidth=lam))
    c = np.array([0.01, 0.05, -0.3, 0.4])  # δ(t) = Σ c_j t^j

    def delta(t):
        return c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3

    def delta_dot(t):
        return c[1] + 2 * c[2] * t + 3 * c[3] * t**2

    def force(t):
        return 2.0 - 3.0 * t

    def rhs(t, s):
        d, f = delta(t), force(t)
        return [
            s[1],
            lam**2 * (d - s[0]) - 2 * lam * s[1],
            s[3],
            lam**2 * (f - s[2]) - 2 * lam * s[3],
        ]

    # the estimator starts its filters at rest on the first sample
    dts = np.array([1e-3, 2e-3, 0.5e-3] * 100)
    t = 0.0
    est.update(delta(t), delta_dot(t), force(t), DT)
    s = np.array([delta(0.0), 0.0, force(0.0), 0.0])
    for dt in dts:
        sol = solve_ivp(rhs, (t, t + dt), s, method="DOP853", rtol=1e-12, atol=1e-15)
        s = sol.y[:, -1]
        t += dt
        est.update(delta(t), delta_dot(t), force(t), dt)
        d_f, d_f_dot, d_f_ddot, f_f = est.filtered_signals
        assert d_f == pytest.approx(s[0], abs=1e-12)
        assert d_f_dot == pytest.approx(s[1], abs=1e-10)
        assert d_f_ddot == pytest.approx(lam**2 * (delta(t) - s[0]) - 2 * lam * s[1], abs=1e-8)
        assert f_f == pytest.approx(s[2], abs=1e-11)


# ---------------------------------------------------------------------- estimation
def test_converges_to_paper_environment_under_1hz_motion():
    """δ = 5 mm + 10 mm sin(2πt), Me = 0.5, Be = 1, Ke = 10 (paper eq. 44)."""
    est, lowest = run(StiffnessEstimatorConfig(), d0=0.005, a=0.01)
    assert abs(est.stiffness - KE) / KE <= 0.01
    assert abs(est.damping - BE) / BE <= 0.01
    assert abs(est.inertia - ME) / ME <= 0.01
    # noise-free data: far better than the 1 % requirement
    np.testing.assert_allclose(est.theta, [KE, BE, ME], rtol=1e-4)
    assert est.estimate == pytest.approx(KE, rel=1e-6)
    assert lowest >= est.config.stiffness_lower_bound


def test_naive_stiffness_fit_is_negative_on_the_same_data():
    """F ≈ K̂e δ: Me ω² = 19.7 > Ke drives the fit below zero."""
    d0, a = 0.005, 0.01
    lam = StiffnessEstimatorConfig().filter_bandwidth
    naive, lowest = run(
        StiffnessEstimatorConfig(model="spring", forgetting_factor=1.0), d0, a, seconds=40.2
    )
    # 40 whole periods after the 0.2 s warm-up; least squares on the filtered signals gives
    # (Ke d0² + (Ke - Me ω²)|H|² a²/2) / (d0² + |H|² a²/2)
    h2 = filter_gain(lam) ** 2
    expected = (KE * d0**2 + (KE - ME * W**2) * h2 * a**2 / 2) / (d0**2 + h2 * a**2 / 2)
    assert expected == pytest.approx(-3.02, abs=0.01)
    assert naive.stiffness == pytest.approx(expected, rel=0.01)
    assert naive.stiffness < 0.0
    # the lower bound protects the impedance filter's division by K̂e
    assert naive.estimate == lowest == naive.config.stiffness_lower_bound
    # the same bias without any filter: batch least squares on the raw samples
    t = np.arange(0.0, 40.0, DT)
    d, _, F = contact_data(t, d0, a)
    k_raw = float(np.linalg.lstsq(d[:, None], F, rcond=None)[0][0])
    assert k_raw == pytest.approx(-3.159, abs=0.01)
    # and the full model on these data recovers Ke
    full, _ = run(StiffnessEstimatorConfig(), d0, a)
    assert full.stiffness == pytest.approx(KE, rel=0.01)


def test_pure_sinusoid_identifies_only_the_dynamic_stiffness():
    """No preload: only Ke - Me ω² (= -9.74) and Be are excited."""
    naive, _ = run(StiffnessEstimatorConfig(model="spring", forgetting_factor=1.0), 0.0, 0.01)
    assert naive.stiffness == pytest.approx(KE - ME * W**2, rel=0.01)
    full, _ = run(StiffnessEstimatorConfig(), 0.0, 0.01)
    assert full.stiffness - full.inertia * W**2 == pytest.approx(KE - ME * W**2, rel=1e-4)
    assert full.damping == pytest.approx(BE, rel=1e-4)


def test_converges_with_realistic_preload_noise_and_irregular_sampling():
    """δ = 0.1 + 0.02 sin(2πt) (Fd = 1 N at Ke = 10), noisy F, jittered dt."""
    rng = np.random.default_rng(7)
    est = StiffnessEstimator(StiffnessEstimatorConfig(forgetting_factor=0.9999))
    t = 0.0
    for _ in range(30000):
        d, v, F = contact_data(t, 0.1, 0.02)
        est.update(d, v, F + 0.005 * rng.normal(), DT)
        t += DT * rng.uniform(0.8, 1.2)
    assert est.stiffness == pytest.approx(KE, rel=0.01)
    assert est.damping == pytest.approx(BE, rel=0.05)
    assert est.inertia == pytest.approx(ME, rel=0.05)


@pytest.mark.parametrize("model", ["mass_spring_damper", "spring_damper"])
def test_zero_stiffness_environment_keeps_the_estimate_at_the_lower_bound(model):
    """Ke = 0 (pure mass-damper) or no force at all: estimate = lower bound."""
    lb = 2.0
    cfg = StiffnessEstimatorConfig(stiffness_lower_bound=lb, model=model)
    est, _ = run(cfg, 0.005, 0.01, ke=0.0, me=ME if model == "mass_spring_damper" else 0.0)
    assert abs(est.stiffness) <= 1e-3
    assert est.estimate == lb
    est, _ = run(cfg, 0.005, 0.01, ke=0.0, be=0.0, me=0.0)  # F ≡ 0
    assert abs(est.stiffness) <= 1e-6
    assert est.estimate == lb


def test_covariance_does_not_wind_up_without_excitation():
    cfg = StiffnessEstimatorConfig(forgetting_factor=0.99, covariance_max=1e6)
    est = StiffnessEstimator(cfg)
    for _ in range(20000):  # 0.99^-20000 would be 1e87
        est.update(0.0, 0.0, 0.0, DT)
    assert np.trace(est.covariance) <= cfg.covariance_max
    assert np.all(np.isfinite(est.theta))
    assert est.stiffness == cfg.initial_stiffness  # nothing to learn from zeros


def test_reset_restores_the_initial_state():
    est, _ = run(StiffnessEstimatorConfig(), 0.005, 0.01, seconds=2.0)
    assert est.n_updates > 0
    est.reset()
    assert est.stiffness == est.config.initial_stiffness
    np.testing.assert_array_equal(est.covariance, est.config.initial_covariance * np.eye(3))
    assert est.n_updates == 0
