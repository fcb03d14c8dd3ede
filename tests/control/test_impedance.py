"""Tests of ccrobot/control/impedance.py (paper eqs. 22-24)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from ccrobot.control.impedance import ImpedanceConfig, ImpedanceFilter
from ccrobot.errors import ConfigError

DT = 1e-3
W = 2.0 * np.pi
CENTER = np.array([0.0, 0.4, np.pi / 2])
AMPL = np.array([0.1, 0.1, np.pi / 20])


def paper_trajectory(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Paper eqs. (41)-(43) and their derivatives."""
    s, c = np.sin(W * t), np.cos(W * t)
    return CENTER + AMPL * s, AMPL * W * c, -AMPL * W * W * s


def random_spd(rng: np.random.Generator, n: int, lo: float, hi: float) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Q @ np.diag(rng.uniform(lo, hi, size=n)) @ Q.T


def coupled_config(rng: np.random.Generator, n: int = 3) -> ImpedanceConfig:
    return ImpedanceConfig(
        Md=random_spd(rng, n, 0.5, 2.0),
        Bd=random_spd(rng, n, 10.0, 30.0),
        Kd=random_spd(rng, n, 200.0, 800.0),
    )


# ---------------------------------------------------------------------- config
def test_defaults_are_paper_eq_45_for_three_axes():
    Md, Bd, Kd = ImpedanceConfig().matrices(3)
    np.testing.assert_array_equal(Md, np.eye(3))
    np.testing.assert_array_equal(Bd, 20.0 * np.eye(3))
    np.testing.assert_array_equal(Kd, 500.0 * np.eye(3))


def test_gains_broadcast_from_scalar_diagonal_and_matrix():
    cfg = ImpedanceConfig(Md=2.0, Bd=[1.0, 2.0], Kd=[[300.0, 10.0], [10.0, 400.0]])
    Md, Bd, Kd = cfg.matrices(2)
    np.testing.assert_array_equal(Md, 2.0 * np.eye(2))
    np.testing.assert_array_equal(Bd, np.diag([1.0, 2.0]))
    np.testing.assert_array_equal(Kd, [[300.0, 10.0], [10.0, 400.0]])
    with pytest.raises(ConfigError, match="Bd"):
        cfg.matrices(3)
    # frozen and hashable (normalized to tuples)
    assert hash(cfg) == hash(ImpedanceConfig(Md=2, Bd=(1, 2), Kd=((300, 10), (10, 400))))
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.Md = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"Md": 0.0}, "Md"),
        ({"Md": [1.0, -1.0]}, "Md"),
        ({"Kd": [[1.0, 2.0], [0.0, 1.0]]}, "Kd"),  # not symmetric
        ({"Kd": [[1.0, 2.0], [2.0, 1.0]]}, "Kd"),  # indefinite
        ({"Bd": -1.0}, "Bd"),
        ({"Bd": float("nan")}, "Bd"),
        ({"Kd": np.ones((2, 2, 2))}, "Kd"),
        ({"force_error_gain": -1.0}, "force_error_gain"),
    ],
)
def test_invalid_gains_raise_config_error_naming_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        ImpedanceConfig(**kwargs)


def test_undamped_filter_and_bad_arguments_are_rejected():
    with pytest.raises(ConfigError, match="asymptotically stable"):
        ImpedanceFilter(ImpedanceConfig(Bd=0.0), DT, 3)
    with pytest.raises(ConfigError, match="dt"):
        ImpedanceFilter(ImpedanceConfig(), 0.0, 3)
    with pytest.raises(ConfigError, match="n"):
        ImpedanceFilter(ImpedanceConfig(), DT, 0)
    with pytest.raises(ConfigError, match="deviation, zoh"):
        ImpedanceFilter(ImpedanceConfig(), DT, 3, discretization="euler")  # type: ignore[arg-type]


# ---------------------------------------------------------------------- discretization
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 4), dt=st.floats(1e-4, 1e-2))
def test_discrete_matrices_satisfy_zoh_identities(seed, n, dt):
    """Φ = e^{A dt} and Γ = A^{-1} (Φ - I) B for the (invertible) filter matrix A."""
    rng = np.random.default_rng(seed)
    filt = ImpedanceFilter(coupled_config(rng, n), dt, n)
    Md, Bd, Kd = filt.matrices
    Minv = np.linalg.inv(Md)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kd, -Minv @ Bd]])
    B = np.vstack([np.zeros((n, n)), Minv])
    Phi, Gamma = filt.discrete_matrices
    np.testing.assert_allclose(Phi, scipy.linalg.expm(A * dt), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        Gamma, np.linalg.solve(A, (Phi - np.eye(2 * n)) @ B), rtol=1e-8, atol=1e-13
    )


def _integrate(rhs, z0, t0, t1):
    sol = solve_ivp(rhs, (t0, t1), z0, method="DOP853", rtol=1e-11, atol=1e-14)
    assert sol.success
    return sol.y[:, -1]


def test_deviation_discretization_matches_continuous_eq_23():
    """x_c equals the continuous solution of (23) for the smooth x_d and a ZOH force."""
    rng = np.random.default_rng(1)
    n = 3
    cfg = coupled_config(rng, n)
    filt = ImpedanceFilter(cfg, DT, n)
    Md, Bd, Kd = cfg.matrices(n)
    Minv = np.linalg.inv(Md)
    forces = rng.normal(scale=5.0, size=(150, n))

    xd0, vd0, _ = paper_trajectory(0.0)
    filt.reset(xd0, vd0)
    z = np.concatenate([xd0, vd0])
    worst = 0.0
    for k, Fk in enumerate(forces):
        t0 = k * DT
        xd, vd, ad = paper_trajectory(t0)
        xc, xc_dot, xc_ddot = filt.step(xd, vd, ad, Fk)
        worst = max(worst, np.max(np.abs(xc - z[:n])), np.max(np.abs(xc_dot - z[n:])) * DT)
        # ẍc from the ODE at t_k with the held input F_k
        acc = Minv @ (Md @ ad + Bd @ vd + Kd @ xd - Fk - Bd @ z[n:] - Kd @ z[:n])
        np.testing.assert_allclose(xc_ddot, acc, rtol=0, atol=1e-8)

        def rhs(t, zz, Fk=Fk):
            x_d, v_d, a_d = paper_trajectory(t)
            u = Md @ a_d + Bd @ v_d + Kd @ x_d - Fk  # paper eq. (23), F_e = -F
            return np.concatenate([zz[n:], Minv @ (u - Bd @ zz[n:] - Kd @ zz[:n])])

        z = _integrate(rhs, z, t0, t0 + DT)
    assert worst <= 1e-9


def test_zoh_discretization_matches_continuous_solution_with_held_input():
    rng = np.random.default_rng(2)
    n = 3
    cfg = coupled_config(rng, n)
    filt = ImpedanceFilter(cfg, DT, n, discretization="zoh")
    Md, Bd, Kd = cfg.matrices(n)
    Minv = np.linalg.inv(Md)
    xd0, vd0, _ = paper_trajectory(0.0)
    filt.reset(xd0, vd0)
    z = np.concatenate([xd0, vd0])
    worst = 0.0
    for k in range(150):
        xd, vd, ad = paper_trajectory(k * DT)
        Fk = rng.normal(scale=5.0, size=n)
        xc, xc_dot, _ = filt.step(xd, vd, ad, Fk)
        worst = max(worst, np.max(np.abs(xc - z[:n])), np.max(np.abs(xc_dot - z[n:])) * DT)
        u = Md @ ad + Bd @ vd + Kd @ xd - Fk

        def rhs(t, zz, u=u):
            return np.concatenate([zz[n:], Minv @ (u - Bd @ zz[n:] - Kd @ zz[:n])])

        z = _integrate(rhs, z, k * DT, (k + 1) * DT)
    assert worst <= 1e-9


def test_mixed_force_axis_matches_continuous_eq_24_with_held_force_reference():
    """Y in force mode (held reference x_env + Fd/K̂e, moving x_env, varying K̂e)."""
    rng = np.random.default_rng(3)
    n = 3
    cfg = dataclasses.replace(coupled_config(rng, n), force_error_gain=2.0)
    filt = ImpedanceFilter(cfg, DT, n)
    Md, Bd, Kd = cfg.matrices(n)
    Minv = np.linalg.inv(Md)
    mask = np.array([False, True, False])
    Fd = 1.0
    xd0, vd0, _ = paper_trajectory(0.0)
    filt.reset(xd0, vd0)
    z = np.concatenate([xd0, vd0])
    worst = 0.0
    for k in range(150):
        t0 = k * DT
        xd, vd, ad = paper_trajectory(t0)
        Fk = rng.normal(scale=2.0, size=n)
        xe = np.array([0.0, 0.3 + 0.01 * np.sin(3 * t0), 0.0])
        xe_dot = np.array([0.0, 0.03 * np.cos(3 * t0), 0.0])
        ke = 10.0 + rng.uniform(-1, 1)
        xc, xc_dot, _ = filt.step(
            xd,
            vd,
            ad,
            Fk,
            force_axes=mask,
            Fd=Fd,
            x_env=xe,
            stiffness_estimate=ke,
            x_env_dot=xe_dot,
        )
        worst = max(worst, np.max(np.abs(xc - z[:n])), np.max(np.abs(xc_dot - z[n:])) * DT)
        w = -Fk.copy()
        w[1] = 2.0 * (Fd - Fk[1])
        xr_held, vr_held = xe[1] + Fd / ke, xe_dot[1]

        def rhs(t, zz, w=w, xr_held=xr_held, vr_held=vr_held):
            x_r, v_r, a_r = paper_trajectory(t)
            x_r, v_r, a_r = x_r.copy(), v_r.copy(), a_r.copy()
            x_r[1], v_r[1], a_r[1] = xr_held, vr_held, 0.0
            u = Md @ a_r + Bd @ v_r + Kd @ x_r + w
            return np.concatenate([zz[n:], Minv @ (u - Bd @ zz[n:] - Kd @ zz[:n])])

        z = _integrate(rhs, z, t0, t0 + DT)
    assert worst <= 1e-9


# ---------------------------------------------------------------------- behaviour
@pytest.mark.parametrize("discretization", ["deviation", "zoh"])
def test_initial_condition_is_the_desired_state(discretization):
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3, discretization=discretization)
    xd, vd, ad = paper_trajectory(0.0)
    filt.reset(xd, vd)
    xc, xc_dot, _ = filt.step(xd, vd, ad, np.zeros(3))
    np.testing.assert_array_equal(xc, xd)
    np.testing.assert_array_equal(xc_dot, vd)
    # without an explicit reset the first step starts at the desired state too
    filt2 = ImpedanceFilter(ImpedanceConfig(), DT, 3, discretization=discretization)
    xc2, xc2_dot, _ = filt2.step(xd, vd, ad, np.zeros(3))
    np.testing.assert_array_equal(xc2, xd)
    np.testing.assert_array_equal(xc2_dot, vd)


def test_free_space_deviation_filter_is_bypassed_exactly():
    """F = 0: x_c = x_d for the paper trajectories (41)-(43), to rounding."""
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    xd, vd, _ = paper_trajectory(0.0)
    filt.reset(xd, vd)
    worst = 0.0
    for k in range(3000):
        xd, vd, ad = paper_trajectory(k * DT)
        xc, xc_dot, xc_ddot = filt.step(xd, vd, ad, np.zeros(3))
        worst = max(worst, *np.abs(xc - xd), *np.abs(xc_dot - vd), *np.abs(xc_ddot - ad))
    assert worst <= 1e-13


def test_free_space_zoh_filter_lags_by_half_a_sample():
    """F = 0, textbook ZOH: after transients |x_c - x_d| ≈ (dt/2) max|ẋ_d| per axis."""
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3, discretization="zoh")
    xd, vd, _ = paper_trajectory(0.0)
    filt.reset(xd, vd)
    err = []
    for k in range(3000):
        xd, vd, ad = paper_trajectory(k * DT)
        xc, _, _ = filt.step(xd, vd, ad, np.zeros(3))
        if k * DT >= 1.0:
            err.append(np.abs(xc - xd))
    worst = np.max(err, axis=0)
    expected = 0.5 * DT * AMPL * W  # 0.31 mm, 0.31 mm, 0.49 mrad
    np.testing.assert_allclose(worst, expected, rtol=0.05)


def test_constant_force_gives_compliant_steady_state():
    """x_d, F constant: x_c -> x_d - Kd^{-1} F (pushing in makes x_c retreat)."""
    rng = np.random.default_rng(4)
    cfg = coupled_config(rng, 3)
    filt = ImpedanceFilter(cfg, DT, 3)
    xd = np.array([0.1, 0.4, 1.0])
    F = np.array([3.0, -2.0, 0.5])
    filt.reset(xd)
    for _ in range(20000):
        xc, xc_dot, xc_ddot = filt.step(xd, np.zeros(3), np.zeros(3), F)
    Kd = cfg.matrices(3)[2]
    np.testing.assert_allclose(xc, xd - np.linalg.solve(Kd, F), rtol=0, atol=1e-12)
    np.testing.assert_allclose(xc_dot, 0.0, atol=1e-12)
    np.testing.assert_allclose(xc_ddot, 0.0, atol=1e-9)
    # paper defaults: a push of +5 N along y moves x_c by -1 cm
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    filt.reset(xd)
    for _ in range(5000):
        xc, _, _ = filt.step(xd, np.zeros(3), np.zeros(3), np.array([0.0, 5.0, 0.0]))
    np.testing.assert_allclose(xc - xd, [0.0, -0.01, 0.0], atol=1e-12)


def _contact_loop(filt, ke_true, ke_hat, steps=20000, be=1.0, me=0.5):
    """Ideal tracking x = x_c; environment on y: F = Me ẍ + Be ẋ + Ke (x - x_env)."""
    xe = np.array([0.0, 0.3, 0.0])
    F = np.zeros(3)
    xd0, vd0, _ = paper_trajectory(0.0)
    # paper: x_c(0) = x_d(0) on position axes, x_c(0) = x_e(0) on the force axis
    filt.reset([xd0[0], xe[1], xd0[2]], [vd0[0], 0.0, vd0[2]])
    hist = []
    for k in range(steps):
        xd, vd, ad = paper_trajectory(k * DT)
        xc, xc_dot, xc_ddot = filt.step(
            xd, vd, ad, F, force_axes=[1], Fd=1.0, x_env=xe, stiffness_estimate=ke_hat
        )
        hist.append((xc.copy(), xd.copy()))
        F = np.zeros(3)
        F[1] = me * xc_ddot[1] + be * xc_dot[1] + ke_true * (xc[1] - xe[1])
    return F, hist


def test_force_mode_with_true_stiffness_reaches_the_desired_force():
    """Paper Sec. 4 position/force case: force in Y (Fd = 1 N), position in X and Ψ."""
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    F, hist = _contact_loop(filt, ke_true=10.0, ke_hat=10.0)
    assert abs(F[1] - 1.0) <= 1e-9
    xc, xd = hist[-1]
    assert abs(xc[1] - 0.4) <= 1e-9  # x_env + Fd / Ke
    # X and Ψ: no force on those axes and diagonal gains, so they track x_d exactly
    assert np.max(np.abs(np.array([h[0][[0, 2]] - h[1][[0, 2]] for h in hist]))) <= 1e-12


@pytest.mark.parametrize(("gain", "me"), [(0.0, 0.5), (1.0, 0.5), (1.8, 0.5), (50.0, 0.0)])
@pytest.mark.parametrize("ke_hat", [5.0, 20.0])
def test_force_mode_sensitivity_to_a_wrong_stiffness_estimate(gain, me, ke_hat):
    """F/Fd = (Kd Ke/K̂e + g Ke) / (Kd + g Ke) (module docstring).

    The sampled loop needs g Me < Md (the measured inertial reaction is fed
    back one sample late), hence Me = 0 for the large gain.
    """
    kd, ke = 500.0, 10.0
    filt = ImpedanceFilter(ImpedanceConfig(force_error_gain=gain), DT, 3)
    # 8 s: the slowest case (g = 1.8) is within 1e-13 after 6 s (measured; 2.7e-7 after 3 s)
    F, _ = _contact_loop(filt, ke_true=ke, ke_hat=ke_hat, steps=8000, me=me)
    expected = (kd * ke / ke_hat + gain * ke) / (kd + gain * ke)
    assert F[1] == pytest.approx(expected, rel=1e-10)
    # g = 50 halves the force error of the paper's pure reference generation (g = 0)
    if gain == 50.0:
        assert abs(expected - 1.0) == pytest.approx(0.5 * abs(ke / ke_hat - 1.0))


def test_force_feedback_of_environment_inertia_needs_g_me_below_md():
    """g Me > Md: the one-sample-late inertial force makes the sampled loop diverge."""
    filt = ImpedanceFilter(ImpedanceConfig(force_error_gain=4.0), DT, 3)
    with np.errstate(all="ignore"):
        F, _ = _contact_loop(filt, ke_true=10.0, ke_hat=10.0, steps=2000, me=0.5)
    assert not np.all(np.abs(F) < 1e3)


def test_mode_switch_keeps_the_commanded_trajectory_continuous():
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    xd, vd, _ = paper_trajectory(0.0)
    filt.reset(xd, vd)
    xe = np.array([0.0, 0.35, 0.0])
    out = []
    for k in range(2000):
        xd, vd, ad = paper_trajectory(k * DT)
        axes = [1] if 500 <= k < 1500 else None  # position -> force -> position
        out.append(
            filt.step(
                xd, vd, ad, np.zeros(3), force_axes=axes, Fd=1.0, x_env=xe, stiffness_estimate=10.0
            )
        )
    xc, xc_dot, xc_ddot = (np.array(a) for a in zip(*out, strict=True))
    a_max = np.max(np.abs(xc_ddot))
    assert a_max > 10.0  # the switch does excite the filter...
    # ...but x_c and ẋ_c stay continuous: second-order Taylor steps only
    taylor = np.abs(xc[1:] - xc[:-1] - xc_dot[:-1] * DT)
    assert np.max(taylor) <= 0.5 * a_max * DT**2 * 1.01
    assert np.max(np.abs(np.diff(xc_dot, axis=0))) <= a_max * DT * 1.01


def test_five_bar_two_axes():
    filt = ImpedanceFilter(ImpedanceConfig(Kd=[400.0, 600.0]), DT, 2)
    filt.reset([0.0, 0.2])
    for _ in range(10000):
        xc, _, _ = filt.step([0.0, 0.2], [0.0, 0.0], [0.0, 0.0], [4.0, 6.0])
    np.testing.assert_allclose(xc, [-0.01, 0.19], atol=1e-12)


def test_force_mode_argument_errors():
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    z = np.zeros(3)
    with pytest.raises(ConfigError, match="Fd"):
        filt.step(z, z, z, z, force_axes=[1])
    with pytest.raises(ConfigError, match="stiffness_estimate"):
        filt.step(z, z, z, z, force_axes=[1], Fd=1.0, x_env=z, stiffness_estimate=0.0)
    with pytest.raises(ConfigError, match="force_axes"):
        filt.step(z, z, z, z, force_axes=[3], Fd=1.0, x_env=z, stiffness_estimate=1.0)
    with pytest.raises(ConfigError, match="force_axes"):
        filt.step(z, z, z, z, force_axes=np.array([True, False]), Fd=1.0, x_env=z)


@pytest.mark.parametrize("ke_hat", [2000.0, 1000.0])
def test_force_on_z_of_a_spatial_task_against_a_floor(ke_hat):
    """x y z task, force on z against a floor spring at z = o (F_z = k (z − o) < 0 when pressed):
    F_d = −5 N is reached with the true stiffness, the docstring's ratio with a wrong one; x y
    (position axes, no force) follow x_d exactly. Ideal tracking x = x_c, 3 s at 1 kHz."""
    kd, k, o, fd = 500.0, 2000.0, -0.484, -5.0
    filt = ImpedanceFilter(ImpedanceConfig(), DT, 3)
    omega = 2 * np.pi
    filt.reset([0.0, 0.03, o], [0.03 * omega, 0.0, 0.0])
    F = np.zeros(3)
    worst_xy = 0.0
    for i in range(3000):
        t = i * DT
        xd = np.array([0.03 * np.sin(omega * t), 0.03 * np.cos(omega * t), -0.48])
        vd = 0.03 * omega * np.array([np.cos(omega * t), -np.sin(omega * t), 0.0])
        ad = -(omega**2) * np.array([xd[0], xd[1], 0.0])
        x_env = np.array([0.0, 0.0, o])
        xc, _, _ = filt.step(
            xd, vd, ad, F, force_axes=[2], Fd=[0.0, 0.0, fd], x_env=x_env, stiffness_estimate=ke_hat
        )
        worst_xy = max(worst_xy, float(np.max(np.abs(xc[:2] - xd[:2]))))
        F = np.array([0.0, 0.0, min(0.0, k * (xc[2] - o))])  # a floor never pulls
    expected = fd * (kd * k / ke_hat + k) / (kd + k)  # g = 1
    assert F[2] == pytest.approx(expected, rel=1e-9)
    assert worst_xy <= 1e-12
