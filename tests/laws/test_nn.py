"""Tests of ccrobot/laws/nn.py: numpy and SX evaluations of the Lewis NN law agree."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.nn import (
    NNParams,
    decay_and_gain,
    input_size,
    net_forward,
    net_update,
    nn_input,
    nn_task_force,
    partition_indices,
    subnetwork_inputs,
    weight_derivatives,
)

from .sx import assert_agree, sx_evaluate


def random_params(rng, n, mode, angular, n_hidden=4, eta=(50.0, 10.0), k=0.1, gravity=False):
    return NNParams(
        Lambda=rng.uniform(1.0, 100.0, n),
        Kv=rng.uniform(1.0, 20.0, n),
        rho=rng.uniform(0.0, 2.0, n),
        scale=rng.uniform(0.05, 1.5, n),
        ZM=10.0,
        eta1=eta[0],
        eta2=eta[1],
        k=k,
        n_task=n,
        n_hidden=n_hidden,
        input_mode=mode,
        angular=tuple(angular),
        gravity=gravity,
    )


def random_weights(rng, p, scale=0.5):
    return [
        (rng.normal(scale=scale, size=sv), rng.normal(scale=scale, size=sw))
        for sv, sw in p.weight_shapes()
    ]


def task_force_flat(n_nets):
    """``nn_task_force`` with the weights as separate inputs and flat outputs (for sx_evaluate)."""

    def law(xp, p, *u):
        weights = [(u[2 * j], u[2 * j + 1]) for j in range(n_nets)]
        x, xdot, xc, xc_dot, xc_ddot, dt = u[2 * n_nets :]
        F, nxt, sig = nn_task_force(xp, p, weights, x, xdot, xc, xc_dot, xc_ddot, dt)
        out = [F, sig["r"], sig["e"], sig["f_hat"], sig["robust"], sig["z_norm"]]
        for V, W in nxt:
            out += [V, W]
        return out

    return law


@pytest.mark.parametrize(
    ("n", "mode", "angular", "gravity"),
    [
        (3, "paper", (), False),
        (3, "preprocessed", (), False),
        (3, "preprocessed", (2,), False),
        (3, "partitioned", (2,), False),
        (2, "paper", (), False),
        (2, "partitioned", (), False),
        (3, "partitioned", (), True),  # the Delta (x y z) with its gravity network
        (2, "preprocessed", (0, 1), False),  # an ankle (roll pitch): both angles as sin/cos
        (2, "partitioned", (0, 1), True),
    ],
)
def test_task_force_and_weight_update_agree(n, mode, angular, gravity):
    rng = np.random.default_rng(len(mode) + 10 * n + len(angular) + 100 * gravity)
    hidden = (3, 4, 2, 3)[: 3 + gravity] if mode == "partitioned" else 4
    p = random_params(rng, n, mode, angular, n_hidden=hidden, gravity=gravity)
    n_nets = len(subnetwork_inputs(n, mode, angular, gravity))
    assert n_nets == (3 + gravity if mode == "partitioned" else 1)
    law = task_force_flat(n_nets)
    for trial in range(4):
        weights = random_weights(rng, p) if trial else p.zero_weights()
        x, xdot, xc, xc_dot, xc_ddot = (rng.normal(scale=0.3, size=n) for _ in range(5))
        xc_dot = xc_dot * (10.0 if trial == 3 else 1.0)  # large r: the decay matters
        inputs = [u for pair in weights for u in pair] + [x, xdot, xc, xc_dot, xc_ddot, 1e-3]
        ref = law(NUMPY, p, *inputs)
        assert_agree(ref, sx_evaluate(law, p, inputs))


def test_zero_weights_give_the_scaled_robust_pd():
    rng = np.random.default_rng(1)
    p = random_params(rng, 3, "preprocessed", (2,))
    x, xdot, xc, xc_dot, xc_ddot = (rng.normal(size=3) for _ in range(5))
    F, nxt, sig = nn_task_force(NUMPY, p, p.zero_weights(), x, xdot, xc, xc_dot, xc_ddot, 1e-3)
    s = p.scale
    r = s * (xc_dot - xdot) + p.Lambda * s * (xc - x)
    np.testing.assert_allclose(F, s * (p.Kv + p.rho * p.ZM) * r, rtol=1e-14)
    assert sig["z_norm"] == 0.0
    assert any(np.any(W != 0) for _, W in nxt)  # the first tick already learns


def test_frozen_and_limit_cases_agree():
    """η = 0 freezes the weights exactly; r = 0 (c = 0) takes the c → 0 branch in both namespaces."""
    rng = np.random.default_rng(2)
    p = random_params(rng, 3, "paper", (), eta=(0.0, 0.0))
    V, W = random_weights(rng, p)[0]
    y = rng.normal(size=input_size(3, "paper"))
    r = rng.normal(size=3)
    V1, W1 = net_update(NUMPY, V, W, y, r, 1e-3, 0.0, 0.0, 0.1)
    np.testing.assert_array_equal(V1, V)
    np.testing.assert_array_equal(W1, W)

    def upd(xp, _p, V, W, y, r, dt, eta1, eta2, k):
        return list(net_update(xp, V, W, y, r, dt, eta1, eta2, k))

    for rr, k in ((np.zeros(3), 0.1), (r, 0.0), (r, 0.1)):
        inputs = [V, W, y, rr, 1e-3, 50.0, 10.0, k]
        assert_agree(upd(NUMPY, p, *inputs), sx_evaluate(upd, p, inputs))
    assert decay_and_gain(NUMPY, 0.0, 1e-3) == (1.0, 1e-3)


def test_pieces_agree():
    rng = np.random.default_rng(3)
    n, ang = 3, (2,)
    p = random_params(rng, n, "preprocessed", ang)
    V, W = random_weights(rng, p)[0]
    y = rng.normal(size=input_size(n, "preprocessed", ang))
    r = rng.normal(size=n)

    def pieces(xp, _p, V, W, y, r):
        return [net_forward(xp, V, W, y), *weight_derivatives(xp, V, W, y, r, 50.0, 10.0, 0.1)]

    inputs = [V, W, y, r]
    assert_agree(pieces(NUMPY, p, *inputs), sx_evaluate(pieces, p, inputs))
    for mode in ("paper", "preprocessed", "partitioned"):

        def inp(xp, _p, e, ed, xd, vd, ad, lam, mode=mode):
            return [nn_input(xp, mode, ang, e, ed, xd, vd, ad, lam)]

        vals = [rng.normal(size=n) for _ in range(5)] + [rng.uniform(1, 100, n)]
        ref = inp(NUMPY, p, *vals)
        assert ref[0].shape == (input_size(n, mode, ang),)
        assert_agree(ref, sx_evaluate(inp, p, vals))


@pytest.mark.parametrize("ablation", ["no_fhat", "fixed_robust_gain"])
def test_ablations_agree_and_change_only_the_force(ablation):
    """Numpy and SX agree for each ablation; the weights update exactly as without it.

    ``no_fhat``: ``F = s (K_v r + ρ(‖Ẑ‖+Z_M) r)``; ``fixed_robust_gain``:
    ``F = s (f̂ + K_v r + ρ Z_M r)`` (both to 1e-14 relative against the formula).
    """
    rng = np.random.default_rng(7)
    n, mode, ang = 3, "preprocessed", (2,)
    base = random_params(rng, n, mode, ang)
    p = dataclasses.replace(base, ablation=ablation)
    weights = random_weights(rng, p)
    x, xdot, xc, xc_dot, xc_ddot = (rng.normal(scale=0.3, size=n) for _ in range(5))
    law = task_force_flat(1)
    inputs = [u for pair in weights for u in pair] + [x, xdot, xc, xc_dot, xc_ddot, 1e-3]
    ref = law(NUMPY, p, *inputs)
    assert_agree(ref, sx_evaluate(law, p, inputs))
    F0, nxt0, sig0 = nn_task_force(NUMPY, base, weights, x, xdot, xc, xc_dot, xc_ddot, 1e-3)
    F, nxt, sig = nn_task_force(NUMPY, p, weights, x, xdot, xc, xc_dot, xc_ddot, 1e-3)
    for (V0, W0), (V1, W1) in zip(nxt0, nxt, strict=True):
        np.testing.assert_array_equal(V0, V1)
        np.testing.assert_array_equal(W0, W1)
    np.testing.assert_array_equal(sig["f_hat"], sig0["f_hat"])
    r, z, s = sig["r"], sig["z_norm"], p.scale
    assert z > 0
    if ablation == "no_fhat":
        expect = s * (p.Kv * r + p.rho * (z + p.ZM) * r)
    else:
        expect = s * (sig["f_hat"] + p.Kv * r + p.rho * p.ZM * r)
    np.testing.assert_allclose(F, expect, rtol=1e-14, atol=1e-14)
    assert not np.allclose(F, F0)


def test_unknown_ablation_is_rejected():
    with pytest.raises(ConfigError, match="ablation"):
        NNParams.template(3, ablation="nothing")


def test_gravity_network_sees_the_pose_only():
    """Paper eq. (33): Ḡ(x) depends on the pose; the fourth set is the p(x_d) block, sized by the task."""
    for n, ang in ((3, ()), (2, (0, 1)), (6, (3, 4, 5))):
        n_pose = n + len(ang)
        sets = partition_indices(n, n_pose, gravity=True)
        assert len(sets) == 4 and sets[:3] == partition_indices(n, n_pose)
        assert sets[3] == tuple(range(2 * n, 2 * n + n_pose))
        p = NNParams.template(n, (5, 5, 5, 7), "partitioned", ang, gravity=True)
        assert p.weight_shapes()[3] == ((n_pose + 1, 7), (8, n))
        assert input_size(n, "partitioned", ang) == 3 * n + n_pose
    with pytest.raises(ConfigError, match="partitioned"):
        NNParams.template(3, 10, "preprocessed", (), gravity=True)


def test_gravity_network_learns_a_constant_load():
    """A constant task load (the Delta's weight on z) is what the gravity net can represent:
    with weights that output it and zero elsewhere, F is that load plus the robust PD."""
    rng = np.random.default_rng(7)
    p = random_params(rng, 3, "partitioned", (), n_hidden=2, gravity=True)
    weights = p.zero_weights()
    load = np.array([0.0, 0.0, 8.86])
    V, W = weights[3]
    W = W.copy()
    W[0] = load  # the hidden bias row: a constant output
    weights[3] = (V, W)
    x = xc = rng.normal(size=3)
    F, _, sig = nn_task_force(NUMPY, p, weights, x, np.zeros(3), xc, np.zeros(3), np.zeros(3), 1e-3)
    np.testing.assert_allclose(sig["f_hat"], load, rtol=1e-15)
    np.testing.assert_allclose(F, p.scale * load, rtol=1e-15)  # r = 0: no feedback
