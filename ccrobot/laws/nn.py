r"""The Lewis two-layer NN task-force law and its weight update (paper eqs. 29–40), written once.

A network is a pair of weight matrices ``(V̂, Ŵ)``: ``V̂`` is
``(n_in + 1, n_h)`` (row 0 multiplies the input bias), ``Ŵ`` is
``(n_h + 1, n_out)`` (row 0 multiplies the hidden bias), and

.. math::

    \hat f(y) = \hat W^T σ̂(\hat V^T ȳ),\quad ȳ = [1; y],\quad
    σ̂ = [1; s(a)],\ a = \hat V^T ȳ \qquad \text{(paper eq. 37)}

with the logistic sigmoid ``s``. The tuning law (39)–(40) with the
e-modification is integrated over one control period by exponential Euler
(:func:`net_update`; stable for any ``‖r‖``, see :mod:`ccrobot.control.nn`):

.. math::

    Z_{k+1} = e^{-c Δt} Z_k + \frac{1 - e^{-c Δt}}{c}\, η B_k,\qquad c = k η \lVert r\rVert,

``B_W = (σ̂ − σ̂' a) rᵀ``, ``B_V = ȳ (σ̂'ᵀ Ŵ r)ᵀ`` (both from the weights at
``t_k``). The controller law (:func:`nn_task_force`, the paper's Sections
3–4 with two options) runs in scaled task coordinates ``x' = s ⊙ x`` and
returns the dual wrench:

.. math::

    e = s ⊙ (x_c − x),\quad r = \dot e + Λ e \ \text{(30)},\quad
    F = s ⊙ \big(\hat f(y) + K_v r + ρ ⊙ (\lVert \hat Z\rVert_F + Z_M)\, r\big)
    \ \text{(35, 38)}.

Ablations (``NNParams.ablation``, :data:`ABLATIONS`) separate what ``f̂``
learns from the feedback gain that grows with ``‖Ẑ‖``: ``"no_fhat"`` drops
``f̂`` from ``F`` (weights still tuned, robust gain still ``ρ(‖Ẑ‖+Z_M)``),
``"fixed_robust_gain"`` keeps ``f̂`` and freezes the robust gain at ``ρ Z_M``.

Input vector ``y`` (:func:`nn_input`, paper eq. 34 and the Sec. 4
preprocessing; ``p(x)`` is ``x`` with each angular coordinate replaced by
its sine and cosine):

=================  ==========================================================
``"paper"``        ``y = [e, ė, p(x_d), ẋ_d, ẍ_d]``
``"preprocessed"`` ``y = [ẋ_d + Λe, ẍ_d + Λė, p(x_d), ẋ_d, ẍ_d]``
``"partitioned"``  ``y = [ẍ_d + Λė, ẋ_d + Λe, p(x_d), ẋ_d]``, three
                   sub-networks (mass, Coriolis, friction) on the index sets
                   of :func:`subnetwork_inputs`, outputs summed; with
                   ``gravity`` a fourth (gravity, on ``p(x_d)``) for a task in
                   which gravity does work (the paper's planar robot has none)
=================  ==========================================================

Every size follows the task: ``n = n_task`` inputs per block, ``n_task``
outputs, ``p(x)`` with one sine and cosine per angle coordinate listed in
``angular`` (any of ``roll pitch yaw``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws.params import runtime, structural

#: Input vector layouts of :func:`nn_input`.
INPUT_MODES = ("paper", "preprocessed", "partitioned")

#: Learning ablations of :func:`nn_task_force` (``NNParams.ablation``): ``"none"`` is the
#: paper's law; ``"no_fhat"`` keeps the weight updates and the robust term but drops
#: ``f̂`` from the force; ``"fixed_robust_gain"`` keeps ``f̂`` with the robust gain
#: frozen at ``ρ Z_M`` (instead of ``ρ (‖Ẑ‖_F + Z_M)``).
ABLATIONS = ("none", "no_fhat", "fixed_robust_gain")

#: Names of the sub-networks of the ``"partitioned"`` mode (paper eq. 33 terms); the
#: gravity network is the fourth, present only with ``NNParams.gravity``.
PARTITION_NAMES = ("mass", "coriolis", "friction", "gravity")

#: Largest exponent of :func:`sigmoid` (``e^{700}`` is finite in double precision).
SIGMOID_EXP_LIMIT = 700.0

#: Below this ``c Δt`` the decay is taken as 1 and the gain as ``Δt`` (the ``c → 0`` limit).
SMALL_DECAY = 1e-12

Weights = Sequence[tuple[Any, Any]]


# ---------------------------------------------------------------------- structure
def _check_mode(mode: str) -> None:
    if mode not in INPUT_MODES:
        raise ConfigError(f"mode: got {mode!r}; valid: {', '.join(INPUT_MODES)}")


def _check_ablation(ablation: str) -> None:
    if ablation not in ABLATIONS:
        raise ConfigError(f"ablation: got {ablation!r}; valid: {', '.join(ABLATIONS)}")


def input_size(n_task: int, mode: str = "paper", angular: Sequence[int] = ()) -> int:
    """Length of ``y`` from :func:`nn_input` (without the bias)."""
    _check_mode(mode)
    n_pose = n_task + len(angular)
    return (3 if mode == "partitioned" else 4) * n_task + n_pose


def _check_gravity(mode: str, gravity: bool) -> None:
    if gravity and mode != "partitioned":
        raise ConfigError(
            f"gravity: a gravity sub-network needs the partitioned mode, got mode {mode!r} "
            "(a single network learns gravity with the rest of f)"
        )


def subnetwork_inputs(
    n_task: int, mode: str, angular: Sequence[int] = (), gravity: bool = False
) -> tuple[tuple[int, ...], ...]:
    """Indices of ``y`` fed to each sub-network: one set (all of ``y``) unless partitioned.

    Partitioned (order of :data:`PARTITION_NAMES`): mass ``[ẍ_d + Λė, p(x_d)]``,
    Coriolis ``[ẋ_d + Λe, ẋ_d, p(x_d)]``, friction ``[ẋ_d]`` and, with
    ``gravity``, gravity ``[p(x_d)]`` (paper eq. 33: ``Ḡ`` depends on the pose only).
    """
    _check_gravity(mode, gravity)
    if mode != "partitioned":
        return (tuple(range(input_size(n_task, mode, angular))),)
    return partition_indices(n_task, n_task + len(angular), gravity)


def partition_indices(
    n_task: int, n_pose: int, gravity: bool = False
) -> tuple[tuple[int, ...], ...]:
    """The partitioned sub-networks' index sets for a pose block of length ``n_pose``.

    Three sets (mass, Coriolis, friction), four with ``gravity`` (the pose block).
    """
    n = n_task
    acc = tuple(range(0, n))
    vel_ref = tuple(range(n, 2 * n))
    pose = tuple(range(2 * n, 2 * n + n_pose))
    vel = tuple(range(2 * n + n_pose, 3 * n + n_pose))
    sets = (acc + pose, vel_ref + vel + pose, vel)
    return sets + ((pose,) if gravity else ())


def hidden_sizes(n_hidden: int | Sequence[int], n_nets: int) -> tuple[int, ...]:
    """Hidden neurons per sub-network from an int (all the same) or one int per sub-network."""
    if isinstance(n_hidden, (int, np.integer)):
        return (int(n_hidden),) * n_nets
    nh = tuple(int(h) for h in n_hidden)
    if len(nh) != n_nets:
        raise ConfigError(f"n_hidden: got {n_hidden!r}; give an int or {n_nets} ints")
    return nh


@dataclass(frozen=True)
class NNParams:
    """Gains and structure of the NN impedance task-force law.

    Attributes:
        Lambda: ``Λ`` of ``r = ė + Λe`` per axis, (n_task,) [1/s].
        Kv: Feedback gain ``K_v`` per axis, (n_task,) [N s/m].
        rho: Robustifying gain ``ρ`` per axis, (n_task,).
        scale: Task scale ``s`` per axis, (n_task,) (ones: the paper's law).
        ZM: Weight bound ``Z_M``.
        eta1: Hidden-layer learning rate ``η1`` (0 freezes ``V̂``).
        eta2: Output-layer learning rate ``η2`` (0 freezes ``Ŵ``).
        k: e-modification gain.
        n_task: Task dimension.
        n_hidden: Hidden neurons (per sub-network when partitioned: an int or one per
            sub-network).
        input_mode: One of :data:`INPUT_MODES`.
        angular: Task indices fed as sine and cosine.
        ablation: One of :data:`ABLATIONS` (what of the learning reaches the force).
        gravity: Partitioned only: a fourth sub-network for the gravity term ``Ḡ``.
    """

    Lambda: Any = runtime()
    Kv: Any = runtime()
    rho: Any = runtime()
    scale: Any = runtime()
    ZM: Any = runtime()
    eta1: Any = runtime()
    eta2: Any = runtime()
    k: Any = runtime()
    n_task: int = structural(default=3)
    n_hidden: int | tuple[int, ...] = structural(default=10)
    input_mode: str = structural(default="paper")
    angular: tuple[int, ...] = structural(default=())
    ablation: str = structural(default="none")
    gravity: bool = structural(default=False)

    def __post_init__(self) -> None:
        _check_ablation(self.ablation)
        _check_gravity(self.input_mode, self.gravity)

    @staticmethod
    def template(
        n_task: int,
        n_hidden: int | Sequence[int] = 10,
        input_mode: str = "paper",
        angular: Sequence[int] = (),
        ablation: str = "none",
        gravity: bool = False,
    ) -> NNParams:
        """Zero gains of the right shapes for this structure (slot layout)."""
        z = np.zeros(n_task)
        nh = (
            n_hidden if isinstance(n_hidden, (int, np.integer)) else tuple(int(h) for h in n_hidden)
        )
        return NNParams(
            z,
            z,
            z,
            z,
            0.0,
            0.0,
            0.0,
            0.0,
            int(n_task),
            nh,
            input_mode,
            tuple(angular),
            ablation,
            bool(gravity),
        )

    def subnetworks(self) -> tuple[tuple[int, ...], ...]:
        """:func:`subnetwork_inputs` of this structure."""
        return subnetwork_inputs(self.n_task, self.input_mode, self.angular, self.gravity)

    def weight_shapes(self) -> list[tuple[tuple[int, int], tuple[int, int]]]:
        """``(V̂ shape, Ŵ shape)`` of every sub-network."""
        idx = self.subnetworks()
        nh = hidden_sizes(self.n_hidden, len(idx))
        return [((len(i) + 1, h), (h + 1, self.n_task)) for i, h in zip(idx, nh, strict=True)]

    def zero_weights(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """All-zero weights (the paper's untrained start), numpy."""
        return [(np.zeros(sv), np.zeros(sw)) for sv, sw in self.weight_shapes()]


# ---------------------------------------------------------------------- inputs
def pose_features(xp: Any, x: Any, angular: Sequence[int]) -> Any:
    """``p(x) = [x(non-angular), sin x(angular), cos x(angular)]``, (n + n_angular,)."""
    ang = list(angular)
    if not ang:
        return x
    non_ang = [i for i in range(xp.size(x)) if i not in ang]
    xa = xp.take(x, ang)
    return xp.concat([xp.take(x, non_ang), xp.sin(xa), xp.cos(xa)])


def nn_input(
    xp: Any,
    mode: str,
    angular: Sequence[int],
    e: Any,
    e_dot: Any,
    xd: Any,
    xd_dot: Any,
    xd_ddot: Any,
    Lambda: Any,
) -> Any:
    """NN input ``y`` (paper eq. 34 and the Sec. 4 preprocessing; layouts in the module docstring).

    Args:
        mode: One of :data:`INPUT_MODES` (structural).
        angular: Indices of the angular task coordinates (structural).
        e, e_dot: Tracking error ``x_d − x`` and its rate, (n,).
        xd, xd_dot, xd_ddot: Tracked trajectory, (n,).
        Lambda: ``Λ``, scalar or (n,).
    """
    _check_mode(mode)
    pose = pose_features(xp, xd, angular)
    if mode == "paper":
        return xp.concat([e, e_dot, pose, xd_dot, xd_ddot])
    if mode == "preprocessed":
        return xp.concat([Lambda * e + xd_dot, Lambda * e_dot + xd_ddot, pose, xd_dot, xd_ddot])
    return xp.concat([Lambda * e_dot + xd_ddot, Lambda * e + xd_dot, pose, xd_dot])


# ---------------------------------------------------------------------- one network
def sigmoid(xp: Any, a: Any) -> Any:
    """Logistic sigmoid ``s(a) = 1 / (1 + e^{−a})`` elementwise.

    The exponent is capped at :data:`SIGMOID_EXP_LIMIT` (``s ≈ 1e-304``
    instead of an overflow to ``e^{−a} = inf`` for ``a < −709``).
    """
    return 1.0 / (1.0 + xp.exp(xp.minimum(-a, SIGMOID_EXP_LIMIT)))


def hidden_layer(xp: Any, a: Any) -> Any:
    """``σ̂ = [1; s(a)]``, (n_h + 1,)."""
    return xp.concat([1.0, sigmoid(xp, a)])


def _pre_activation(xp: Any, V: Any, y: Any) -> tuple[Any, Any]:
    ybar = xp.concat([1.0, y])
    return ybar, xp.mv(xp.tr(V), ybar)


def net_forward(xp: Any, V: Any, W: Any, y: Any) -> Any:
    """``f̂(y) = Ŵᵀ σ̂(V̂ᵀ ȳ)`` (paper eq. 37), (n_out,)."""
    _, a = _pre_activation(xp, V, y)
    return xp.mv(xp.tr(W), hidden_layer(xp, a))


def backprop_terms(xp: Any, V: Any, W: Any, y: Any, r: Any) -> tuple[Any, Any]:
    """``(B_V, B_W)`` of (40) and (39) at the weights ``(V̂, Ŵ)``.

    ``B_W = (σ̂ − σ̂' V̂ᵀȳ) rᵀ`` and ``B_V = ȳ (σ̂'ᵀ Ŵ r)ᵀ``, where ``σ̂'`` is a
    zero bias row over ``diag(s (1 − s))`` (so the bias row of ``Ŵ`` drops
    out of ``σ̂'ᵀ Ŵ r``).
    """
    ybar, a = _pre_activation(xp, V, y)
    s = sigmoid(xp, a)
    ds = (1.0 - s) * s
    BW = xp.outer(xp.concat([1.0, s - ds * a]), r)
    hV = xp.mv(W[1:, :], r) * ds
    BV = xp.outer(ybar, hV)
    return BV, BW


def weight_derivatives(
    xp: Any, V: Any, W: Any, y: Any, r: Any, eta1: Any, eta2: Any, k: Any
) -> tuple[Any, Any]:
    """Right-hand sides ``(V̂̇, Ŵ̇)`` of (40) and (39) (the continuous-time tuning law)."""
    BV, BW = backprop_terms(xp, V, W, y, r)
    nr = xp.norm(r)
    return eta1 * BV - k * eta1 * nr * V, eta2 * BW - k * eta2 * nr * W


def decay_and_gain(xp: Any, c: Any, dt: Any) -> tuple[Any, Any]:
    """``(e^{−c Δt}, (1 − e^{−c Δt}) / c)`` with the ``c → 0`` limit ``(1, Δt)``."""
    x = c * dt
    small = x < SMALL_DECAY
    c_safe = xp.where(small, 1.0, c)  # keeps the unused branch finite
    return xp.where(small, 1.0, xp.exp(-x)), xp.where(small, dt, -xp.expm1(-x) / c_safe)


def net_update(
    xp: Any, V: Any, W: Any, y: Any, r: Any, dt: Any, eta1: Any, eta2: Any, k: Any
) -> tuple[Any, Any]:
    """``(V̂, Ŵ)`` after one step ``dt`` of (39)–(40) (exponential Euler, module docstring).

    With ``η = 0`` the weights are returned unchanged to the bit; with
    ``k = 0`` the step is explicit Euler of the backpropagation terms.
    """
    BV, BW = backprop_terms(xp, V, W, y, r)
    nr = xp.norm(r)
    beta_w, gain_w = decay_and_gain(xp, k * eta2 * nr, dt)
    beta_v, gain_v = decay_and_gain(xp, k * eta1 * nr, dt)
    return V * beta_v + BV * (gain_v * eta1), W * beta_w + BW * (gain_w * eta2)


def squared_norm(xp: Any, weights: Weights) -> Any:
    """``‖Ẑ‖_F²`` of ``Ẑ = blockdiag(V̂₁, Ŵ₁, V̂₂, …)``."""
    total = None
    for V, W in weights:
        sq = xp.sumsq(V) + xp.sumsq(W)
        total = sq if total is None else total + sq
    return total


# ---------------------------------------------------------------------- task force
def robustifying_term(xp: Any, z_norm: Any, r: Any, rho: Any, ZM: Any) -> Any:
    """``v = ρ (‖Ẑ‖_F + Z_M) r`` (paper eq. 38; ``ρ`` scalar or per axis)."""
    return rho * (z_norm + ZM) * r


def lewis_force(
    xp: Any, f_hat: Any, z_norm: Any, r: Any, Kv: Any, rho: Any, ZM: Any
) -> tuple[Any, Any, Any]:
    """``(F, K_v r, v)`` with ``F = f̂ + K_v r + v`` (paper eq. 35)."""
    feedback = Kv * r
    robust = robustifying_term(xp, z_norm, r, rho, ZM)
    return f_hat + feedback + robust, feedback, robust


def networks_forward(
    xp: Any, weights: Weights, subnets: Sequence[Sequence[int]], y: Any
) -> tuple[Any, list[Any]]:
    """Sum of the sub-network outputs and each sub-network's input."""
    n_y = xp.size(y)
    f_hat = None
    inputs = []
    for (V, W), idx in zip(weights, subnets, strict=True):
        yj = y if tuple(idx) == tuple(range(n_y)) else xp.take(y, idx)
        f = net_forward(xp, V, W, yj)
        f_hat = f if f_hat is None else f_hat + f
        inputs.append(yj)
    return f_hat, inputs


def nn_task_force(
    xp: Any,
    p: NNParams,
    weights: Weights,
    x: Any,
    xdot: Any,
    xc: Any,
    xc_dot: Any,
    xc_ddot: Any,
    dt: Any,
) -> tuple[Any, list[tuple[Any, Any]], dict[str, Any]]:
    """One tick of the NN impedance tracker: task force and the weights for the next tick.

    Args:
        p: Gains and structure.
        weights: ``(V̂, Ŵ)`` per sub-network (shapes :meth:`NNParams.weight_shapes`).
        x, xdot: Measured task pose and rate, (n,).
        xc, xc_dot, xc_ddot: Commanded trajectory (the impedance filter's output), (n,).
        dt: Control period [s] (the weight step).

    Returns:
        ``(F, next_weights, signals)``: ``F`` the task wrench (n,) [N, N m];
        ``signals`` holds ``r``, ``e`` (scaled), ``f_hat``, ``robust`` and
        ``z_norm`` (all in scaled coordinates). ``f_hat`` is the network's
        output also when ``p.ablation = "no_fhat"`` leaves it out of ``F``;
        ``robust`` is the term ``F`` contains.
    """
    s = p.scale
    e = s * (xc - x)
    e_dot = s * (xc_dot - xdot)
    r = e_dot + p.Lambda * e
    y = nn_input(xp, p.input_mode, p.angular, e, e_dot, s * xc, s * xc_dot, s * xc_ddot, p.Lambda)
    f_hat, inputs = networks_forward(xp, weights, p.subnetworks(), y)
    z = xp.sqrt(squared_norm(xp, weights))
    # ablations (structural): what of the learning reaches the force; the weights are
    # updated the same way in every case
    z_gain = 0.0 if p.ablation == "fixed_robust_gain" else z
    F_scaled, feedback, robust = lewis_force(xp, f_hat, z_gain, r, p.Kv, p.rho, p.ZM)
    if p.ablation == "no_fhat":
        F_scaled = feedback + robust
    # weights for the next tick: (39)-(40) integrated over one control period
    nxt = [
        net_update(xp, V, W, yj, r, dt, p.eta1, p.eta2, p.k)
        for (V, W), yj in zip(weights, inputs, strict=True)
    ]
    signals = {"r": r, "e": e, "f_hat": f_hat, "robust": robust, "z_norm": z}
    return s * F_scaled, nxt, signals


__all__ = [
    "ABLATIONS",
    "INPUT_MODES",
    "PARTITION_NAMES",
    "SIGMOID_EXP_LIMIT",
    "NNParams",
    "backprop_terms",
    "decay_and_gain",
    "hidden_layer",
    "hidden_sizes",
    "input_size",
    "lewis_force",
    "net_forward",
    "net_update",
    "networks_forward",
    "partition_indices",
    "nn_input",
    "nn_task_force",
    "pose_features",
    "robustifying_term",
    "sigmoid",
    "squared_norm",
    "subnetwork_inputs",
    "weight_derivatives",
]
