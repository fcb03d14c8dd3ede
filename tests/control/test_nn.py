"""Tests of ccrobot/control/nn.py (paper eqs. 34-40)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from ccrobot.control.nn import (
    NNConfig,
    PartitionedNN,
    TwoLayerNN,
    alpha8,
    build_input,
    hidden_layer,
    hidden_layer_jacobian,
    input_size,
    lewis_task_force,
    make_network,
    robustifying_term,
)
from ccrobot.errors import ConfigError


def sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def random_net(rng, n_in=2, n_hidden=3, n_out=2, scale=0.7) -> TwoLayerNN:
    net = TwoLayerNN(n_in, n_hidden, n_out)
    net.set_weights(
        rng.normal(scale=scale, size=(n_in + 1, n_hidden)),
        rng.normal(scale=scale, size=(n_hidden + 1, n_out)),
    )
    return net


def expected_derivatives(V, W, y, r, eta1, eta2, k):
    """Paper eqs. (39)-(40) written out entry by entry (bias first)."""
    n_in1, nh = V.shape
    n_out = W.shape[1]
    ybar = [1.0, *y]
    a = [sum(V[i, j] * ybar[i] for i in range(n_in1)) for j in range(nh)]
    sig = [1.0] + [sigmoid(a[j]) for j in range(nh)]
    dsig = np.zeros((nh + 1, nh))  # σ̂' : zero bias row, diag s(1-s)
    for j in range(nh):
        dsig[j + 1, j] = sig[j + 1] * (1.0 - sig[j + 1])
    rnorm = math.sqrt(sum(x * x for x in r))
    W_dot = np.zeros_like(W)
    W_bp = np.zeros_like(W)
    for i in range(nh + 1):
        sig_prime_a = sum(dsig[i, j] * a[j] for j in range(nh))  # (σ̂' V̂ᵀ y)_i
        for m in range(n_out):
            W_bp[i, m] = eta2 * sig[i] * r[m] - eta2 * sig_prime_a * r[m]
            W_dot[i, m] = W_bp[i, m] - k * eta2 * rnorm * W[i, m]
    Wr = [sum(W[i, m] * r[m] for m in range(n_out)) for i in range(nh + 1)]
    back = [sum(dsig[i, j] * Wr[i] for i in range(nh + 1)) for j in range(nh)]  # σ̂'ᵀ Ŵ r
    V_dot = np.zeros_like(V)
    V_bp = np.zeros_like(V)
    for i in range(n_in1):
        for j in range(nh):
            V_bp[i, j] = eta1 * ybar[i] * back[j]
            V_dot[i, j] = V_bp[i, j] - k * eta1 * rnorm * V[i, j]
    return V_dot, W_dot, V_bp, W_bp, rnorm


# ---------------------------------------------------------------------- config
def test_defaults_are_the_paper_values():
    cfg = NNConfig()
    assert (cfg.n_hidden, cfg.Lambda, cfg.Kv, cfg.rho, cfg.ZM) == (10, 100.0, 10.0, 1.0, 10.0)
    assert (cfg.eta1, cfg.eta2, cfg.k) == (50.0, 10.0, 0.1)
    np.testing.assert_array_equal(cfg.lambda_vector(3), [100.0] * 3)
    cfg2 = NNConfig(Lambda=[50, 100, 200], Kv=np.array([1.0, 2.0, 3.0]), eta1=0, eta2=0, k=0)
    np.testing.assert_array_equal(cfg2.kv_vector(3), [1.0, 2.0, 3.0])
    assert cfg2.Lambda == (50.0, 100.0, 200.0)
    hash(cfg2)
    with pytest.raises(ConfigError, match="Kv"):
        cfg2.kv_vector(2)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"Lambda": 0.0}, "Lambda"),
        ({"Kv": [1.0, -1.0]}, "Kv"),
        ({"rho": -0.1}, "rho"),
        ({"ZM": float("nan")}, "ZM"),
        ({"eta1": -1.0}, "eta1"),
        ({"k": -1.0}, "k"),
        ({"n_hidden": 0}, "n_hidden"),
        ({"input_mode": "raw"}, "paper, preprocessed, partitioned"),
        ({"angular_coordinates": (2, 2)}, "angular_coordinates"),
    ],
)
def test_invalid_config_raises_config_error(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        NNConfig(**kwargs)


def test_alpha8_shows_the_paper_rho_is_below_the_theorem_bound():
    cfg = NNConfig()
    a8 = alpha8(cfg.Lambda, cfg.ZM)
    assert a8 == pytest.approx((1.0 + 101.0 / 100.0) * 10.0)  # 20.1
    assert cfg.rho < a8
    assert alpha8([50.0, 100.0, 200.0], 10.0) == pytest.approx((1.0 + 201.0 / 50.0) * 10.0)
    lam = np.array([[3.0, 1.0], [0.0, 2.0]])
    sv = np.linalg.svd(lam, compute_uv=False)
    assert alpha8(lam, 2.0) == pytest.approx((1 + (1 + sv.max()) / sv.min()) * 2.0)


# ---------------------------------------------------------------------- layers
def test_hidden_layer_jacobian_matches_finite_differences():
    rng = np.random.default_rng(0)
    a = rng.normal(scale=3.0, size=7)
    jac = hidden_layer_jacobian(a)
    assert jac.shape == (8, 7)
    h = 1e-6
    fd = np.column_stack(
        [(hidden_layer(a + h * e) - hidden_layer(a - h * e)) / (2 * h) for e in np.eye(7)]
    )
    np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(jac[0], 0.0)  # the bias output is constant
    # the network's σ̂' is the Jacobian at its own pre-activation a = V̂ᵀ [1; y]
    net = random_net(rng, n_in=4, n_hidden=7, n_out=2)
    y = rng.normal(size=4)
    a_net = net.V.T @ np.concatenate([[1.0], y])
    np.testing.assert_allclose(net.hidden_jacobian(y), hidden_layer_jacobian(a_net), atol=1e-15)


def test_forward_is_w_transpose_sigma_of_v_transpose_y():
    rng = np.random.default_rng(1)
    net = random_net(rng, n_in=3, n_hidden=4, n_out=2)
    V, W = net.V, net.W
    y = rng.normal(size=3)
    ybar = [1.0, *y]
    sig = [1.0] + [sigmoid(sum(V[i, j] * ybar[i] for i in range(4))) for j in range(4)]
    expected = [sum(W[i, m] * sig[i] for i in range(5)) for m in range(2)]
    np.testing.assert_allclose(net.forward(y), expected, rtol=1e-14)
    np.testing.assert_allclose(net.hidden(y), sig, rtol=1e-15)


def test_zero_initial_weights():
    net = TwoLayerNN(15, 10, 3)
    assert net.V.shape == (16, 10) and net.W.shape == (11, 3)
    assert net.frobenius_norm() == 0.0
    np.testing.assert_array_equal(net.forward(np.ones(15)), 0.0)


# ---------------------------------------------------------------------- tuning law
def test_weight_derivatives_equal_paper_eqs_39_40_on_a_hand_computed_case():
    rng = np.random.default_rng(2)
    net = random_net(rng)
    V0, W0 = net.V, net.W
    y = np.array([0.3, -1.2])
    r = np.array([0.5, -0.25])
    eta1, eta2, k = 50.0, 10.0, 0.1
    V_dot, W_dot, *_ = expected_derivatives(V0, W0, y, r, eta1, eta2, k)
    got_V, got_W = net.weight_derivatives(y, r, eta1, eta2, k)
    np.testing.assert_allclose(got_W, W_dot, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(got_V, V_dot, rtol=1e-13, atol=1e-13)
    # the same in matrix form, with np.outer
    ybar = np.concatenate([[1.0], y])
    a = V0.T @ ybar
    sig = np.concatenate([[1.0], 1 / (1 + np.exp(-a))])
    dsig = np.vstack([np.zeros(3), np.diag(sig[1:] * (1 - sig[1:]))])
    nr = np.linalg.norm(r)
    W_mat = eta2 * np.outer(sig, r) - eta2 * np.outer(dsig @ a, r) - k * eta2 * nr * W0
    V_mat = eta1 * np.outer(ybar, dsig.T @ W0 @ r) - k * eta1 * nr * V0
    np.testing.assert_allclose(W_mat, W_dot, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(V_mat, V_dot, rtol=1e-13, atol=1e-13)


def test_update_is_exponential_euler_of_39_40():
    """Z1 = e^{-c dt} Z0 + (1 - e^{-c dt})/c · (backprop terms at the old weights)."""
    rng = np.random.default_rng(3)
    net = random_net(rng)
    V0, W0 = net.V, net.W
    y = np.array([0.3, -1.2])
    r = np.array([40.0, -25.0])  # large: the decay matters
    eta1, eta2, k, dt = 50.0, 10.0, 0.1, 1e-3
    _, _, V_bp, W_bp, nr = expected_derivatives(V0, W0, y, r, eta1, eta2, k)
    net.update(y, r, dt, eta1, eta2, k)
    cw, cv = k * eta2 * nr, k * eta1 * nr
    W1 = math.exp(-cw * dt) * W0 + (1 - math.exp(-cw * dt)) / cw * W_bp
    V1 = math.exp(-cv * dt) * V0 + (1 - math.exp(-cv * dt)) / cv * V_bp
    np.testing.assert_allclose(net.W, W1, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(net.V, V1, rtol=1e-13, atol=1e-14)
    # consistency with the ODE: (Z1 - Z0)/dt -> Ż as dt -> 0
    net.set_weights(V0, W0)
    V_dot, W_dot = net.weight_derivatives(y, r, eta1, eta2, k)
    h = 1e-8
    net.update(y, r, h, eta1, eta2, k)
    np.testing.assert_allclose((net.W - W0) / h, W_dot, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose((net.V - V0) / h, V_dot, rtol=1e-5, atol=1e-5)


def test_update_with_k_zero_is_explicit_euler():
    rng = np.random.default_rng(4)
    net = random_net(rng)
    V0, W0 = net.V, net.W
    y, r = np.array([1.0, 2.0]), np.array([0.1, 0.2])
    V_dot, W_dot = net.weight_derivatives(y, r, 5.0, 3.0, 0.0)
    net.update(y, r, 0.01, 5.0, 3.0, 0.0)
    np.testing.assert_allclose(net.W, W0 + 0.01 * W_dot, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(net.V, V0 + 0.01 * V_dot, rtol=1e-14, atol=1e-15)


def test_zero_learning_rates_freeze_the_weights():
    rng = np.random.default_rng(5)
    net = random_net(rng, n_in=15, n_hidden=10, n_out=3)
    V0, W0 = net.V, net.W
    for _ in range(100):
        net.update(rng.normal(size=15), rng.normal(scale=10, size=3), 1e-3, 0.0, 0.0, 0.1)
    np.testing.assert_array_equal(net.V, V0)
    np.testing.assert_array_equal(net.W, W0)
    net.update(rng.normal(size=15), rng.normal(size=3), 1e-3, 0.0, 10.0, 0.1)  # η1 = 0 only
    np.testing.assert_array_equal(net.V, V0)
    assert not np.array_equal(net.W, W0)


def test_weights_stay_bounded_for_a_long_random_error_sequence():
    """Exponential Euler keeps ‖Ŵ‖ <= 1.224 sqrt(nh+1)/k for any r; explicit Euler blows up."""
    rng = np.random.default_rng(6)
    cfg = NNConfig()
    n_in, nh, dt = 15, cfg.n_hidden, 1e-3
    ys = rng.normal(size=(20000, n_in))
    rs = rng.normal(size=(20000, 3)) * rng.choice([1.0, 1e2, 1e4], size=(20000, 1))
    net = TwoLayerNN(n_in, nh, 3)
    w_max = v_max = y_max = 0.0
    for y, r in zip(ys, rs, strict=True):
        net.update(y, r, dt, cfg.eta1, cfg.eta2, cfg.k)
        w_max = max(w_max, float(np.linalg.norm(net.W)))
        v_max = max(v_max, float(np.linalg.norm(net.V)))
        y_max = max(y_max, float(np.linalg.norm(np.concatenate([[1.0], y]))))
    w_bound = 1.2241 * math.sqrt(nh + 1) / cfg.k
    assert w_max <= w_bound
    assert v_max <= y_max * w_bound / (4 * cfg.k)
    assert np.all(np.isfinite(net.V)) and np.all(np.isfinite(net.W))

    euler = TwoLayerNN(n_in, nh, 3)
    with np.errstate(all="ignore"):
        for y, r in zip(ys[:200], rs[:200], strict=True):
            V_dot, W_dot = euler.weight_derivatives(y, r, cfg.eta1, cfg.eta2, cfg.k)
            euler.set_weights(euler.V + dt * V_dot, euler.W + dt * W_dot)
    assert not euler.frobenius_norm() < 1e6  # k η ‖r‖ dt >> 2: explicit Euler diverges


def test_frobenius_norm_of_the_block_diagonal():
    rng = np.random.default_rng(7)
    net = random_net(rng, n_in=4, n_hidden=5, n_out=3)
    Z = scipy.linalg.block_diag(net.V, net.W)
    assert net.frobenius_norm() == pytest.approx(np.linalg.norm(Z, "fro"), rel=1e-15)


# ---------------------------------------------------------------------- control law
def test_robustifying_term():
    r = np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(robustifying_term(2.5, r, 1.0, 10.0), 12.5 * r, rtol=1e-15)
    np.testing.assert_array_equal(robustifying_term(2.5, r, 0.0, 10.0), 0.0)


@pytest.mark.parametrize("mode", ["paper", "partitioned"])
def test_zero_weights_give_exactly_the_robust_pd(mode):
    cfg = NNConfig(Kv=[10.0, 20.0, 5.0], input_mode=mode, angular_coordinates=(2,))
    nn = make_network(cfg, 3)
    rng = np.random.default_rng(8)
    r = rng.normal(size=3)
    y = rng.normal(size=input_size(3, mode, (2,)))
    F, terms = lewis_task_force(nn, y, r, cfg)
    np.testing.assert_allclose(F, (cfg.kv_vector(3) + cfg.rho * cfg.ZM) * r, rtol=1e-15)
    np.testing.assert_array_equal(terms.f_hat, 0.0)
    assert terms.z_norm == 0.0
    np.testing.assert_allclose(terms.robust, 10.0 * r, rtol=1e-15)


def test_task_force_with_trained_weights_adds_f_hat_and_weight_norm():
    rng = np.random.default_rng(9)
    cfg = NNConfig()
    net = random_net(rng, n_in=15, n_hidden=10, n_out=3)
    y, r = rng.normal(size=15), rng.normal(size=3)
    F, terms = lewis_task_force(net, y, r, cfg)
    z = net.frobenius_norm()
    np.testing.assert_allclose(F, net.forward(y) + 10.0 * r + (z + 10.0) * r, rtol=1e-14)
    assert terms.z_norm == z


# ---------------------------------------------------------------------- inputs
def test_build_input_layouts():
    e, ed = np.array([0.01, 0.02, 0.03]), np.array([0.1, 0.2, 0.3])
    xd, vd, ad = np.array([0.1, 0.4, 1.5]), np.array([1.0, 2.0, 3.0]), np.array([-4.0, -5.0, -6.0])
    lam = np.array([100.0, 50.0, 10.0])
    y = build_input(e, ed, xd, vd, ad, lam)  # paper eq. (34)
    np.testing.assert_array_equal(y, np.concatenate([e, ed, xd, vd, ad]))
    y = build_input(e, ed, xd, vd, ad, lam, mode="preprocessed")
    np.testing.assert_allclose(y, np.concatenate([vd + lam * e, ad + lam * ed, xd, vd, ad]))
    y = build_input(e, ed, xd, vd, ad, lam, mode="partitioned", angular=[2])
    pose = [0.1, 0.4, np.sin(1.5), np.cos(1.5)]
    np.testing.assert_allclose(y, np.concatenate([ad + lam * ed, vd + lam * e, pose, vd]))
    y = build_input(e, ed, xd, vd, ad, 100.0, angular=[2])
    np.testing.assert_allclose(y, np.concatenate([e, ed, pose, vd, ad]))
    assert input_size(3) == 15 and input_size(3, "partitioned", [2]) == 13
    assert input_size(2, "preprocessed") == 10  # five-bar
    out = np.empty(15)
    assert build_input(e, ed, xd, vd, ad, lam, out=out) is out
    with pytest.raises(ConfigError, match="angular"):
        build_input(e, ed, xd, vd, ad, lam, angular=[3])
    with pytest.raises(ConfigError, match="out"):
        build_input(e, ed, xd, vd, ad, lam, out=np.empty(3))


@pytest.mark.parametrize("gravity", [False, True])
def test_partitioned_network_sums_independently_tuned_nets(gravity):
    """Three nets (the paper's planar robot), four with the gravity net (input p(x_d) only)."""
    rng = np.random.default_rng(10)
    n, n_pose = 3, 4
    pnn = PartitionedNN(n, n_pose, n_hidden=(5, 6, 4, 3)[: 3 + gravity], gravity=gravity)
    idx = pnn.input_indices
    np.testing.assert_array_equal(idx["mass"], [0, 1, 2, 6, 7, 8, 9])
    np.testing.assert_array_equal(idx["coriolis"], [3, 4, 5, 10, 11, 12, 6, 7, 8, 9])
    np.testing.assert_array_equal(idx["friction"], [10, 11, 12])
    assert pnn.names == ("mass", "coriolis", "friction", "gravity")[: 3 + gravity]
    if gravity:
        np.testing.assert_array_equal(idx["gravity"], [6, 7, 8, 9])
    nets = pnn.networks
    twins = {}
    for name, net in nets.items():
        V = rng.normal(scale=0.5, size=net.V.shape)
        W = rng.normal(scale=0.5, size=net.W.shape)
        net.set_weights(V, W)
        twins[name] = TwoLayerNN(net.n_in, net.n_hidden, n)
        twins[name].set_weights(V, W)
    y, r = rng.normal(size=pnn.n_in), rng.normal(size=n)
    expected = sum(twins[name].forward(y[idx[name]]) for name in nets)
    np.testing.assert_allclose(pnn.forward(y), expected, rtol=1e-14)
    pnn.update(y, r, 1e-3, 50.0, 10.0, 0.1)
    for name, net in nets.items():
        twins[name].update(y[idx[name]], r, 1e-3, 50.0, 10.0, 0.1)
        np.testing.assert_allclose(net.V, twins[name].V, rtol=1e-15)
        np.testing.assert_allclose(net.W, twins[name].W, rtol=1e-15)
    norm = math.sqrt(sum(twins[m].frobenius_norm() ** 2 for m in nets))
    assert pnn.frobenius_norm() == pytest.approx(norm, rel=1e-14)
    assert isinstance(make_network(NNConfig(), 3), TwoLayerNN)
    cfg = NNConfig(input_mode="partitioned", gravity_net=gravity)
    assert len(make_network(cfg, 3).weights) == 3 + gravity


def test_gravity_net_needs_the_partitioned_mode():
    with pytest.raises(ConfigError, match="gravity_net.*partitioned"):
        NNConfig(input_mode="preprocessed", gravity_net=True)
    with pytest.raises(ConfigError, match="gravity_net"):
        NNConfig(input_mode="partitioned", gravity_net="yes")


def test_learning_improves_on_the_robust_pd_for_a_one_axis_plant():
    """m ẍ + b ẋ + c sin x = F tracking x_d = 0.5 sin(2πt): NN tuning cuts the error 10x."""
    m, b, c, dt = 1.0, 5.0, 20.0, 1e-3

    def simulate(eta1, eta2):
        cfg = NNConfig(Lambda=10.0, Kv=5.0, rho=0.1, ZM=10.0, eta1=eta1, eta2=eta2, k=0.01)
        net = make_network(cfg, 1)
        x, v = 0.0, 0.5 * 2 * np.pi
        errs = []
        for i in range(8000):
            t = i * dt
            xd = np.array([0.5 * np.sin(2 * np.pi * t)])
            vd = np.array([0.5 * 2 * np.pi * np.cos(2 * np.pi * t)])
            ad = np.array([-0.5 * (2 * np.pi) ** 2 * np.sin(2 * np.pi * t)])
            e, ed = xd - x, vd - v
            r = ed + cfg.lambda_vector(1) * e
            y = build_input(e, ed, xd, vd, ad, cfg.Lambda)
            F, _ = lewis_task_force(net, y, r, cfg)
            net.update(y, r, dt, cfg.eta1, cfg.eta2, cfg.k)
            acc = (F[0] - b * v - c * np.sin(x)) / m
            v += dt * acc
            x += dt * v
            if t >= 6.0:
                errs.append(abs(e[0]))
        return max(errs)

    pd_error = simulate(0.0, 0.0)
    nn_error = simulate(10.0, 20.0)
    assert nn_error < 0.2 * pd_error  # max |e| about 0.024 vs 0.23
