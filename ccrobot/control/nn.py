r"""Lewis two-layer neural-network task-force law (paper eqs. 34–40).

Building blocks of the paper's NN impedance controller (after Lewis,
Yesildirek & Liu 1996). With the tracking error of the commanded trajectory
``e = x_d - x`` (paper eq. 29; ``x_d`` is whatever is tracked, the impedance
filter's ``x_c`` in the impedance controllers) and the filtered error

.. math::

    r = \dot e + Λ e \qquad \text{(paper eq. 30)},

the task force is

.. math::

    F = \hat f(y) + K_v r + v, \qquad                                  \text{(35)}\\
    \hat f(y) = \hat W^T σ(\hat V^T y), \qquad                        \text{(37)}\\
    v = ρ\,(\lVert \hat Z \rVert_F + Z_M)\, r, \qquad                 \text{(38)}\\
    \dot{\hat W} = η_2 \hat σ r^T - η_2 \hat σ' \hat V^T y\, r^T
                   - k η_2 \lVert r \rVert \hat W, \qquad             \text{(39)}\\
    \dot{\hat V} = η_1 y (\hat σ'^T \hat W r)^T - k η_1 \lVert r \rVert \hat V.
                                                                      \qquad \text{(40)}

Biases (as in Lewis et al.): ``y`` is augmented to ``ȳ = [1; y]`` so
``V̂`` is ``(n_in + 1, n_hidden)``, and the hidden output to
``σ̂ = [1; s(V̂^T ȳ)]`` so ``Ŵ`` is ``(n_hidden + 1, n_out)``; ``s`` is the
logistic sigmoid. ``σ̂'`` is the ``(n_hidden + 1, n_hidden)`` Jacobian of
``σ̂`` with respect to the pre-activation ``a = V̂^T ȳ``: a zero first row
(the constant bias) over ``diag(s (1 - s))``. ``Ẑ = blockdiag(V̂, Ŵ)``, so
``‖Ẑ‖_F² = ‖V̂‖_F² + ‖Ŵ‖_F²``. All weights start at zero (no offline
training): then ``F = (K_v + ρ Z_M) r``, the robust PD the paper mentions.

Notes on the paper's parameters
-------------------------------
* The paper gives ``η1 = 50 I_{10×10}`` and ``η2 = 10 I_{10×10}``. In (40)
  ``η1`` multiplies ``y``, whose dimension is ``5 n = 15`` (16 with the
  bias) for ``n = 3``, not 10; in (39) ``η2`` multiplies ``σ̂``, 10 hidden
  units (11 with the bias). Neither size is consistent, so the learning
  rates here are scalars ``η I`` of the right sizes.
* Theorem 1 asks for ``ρ > α8 = [1 + (1 + ς_max(Λ)) / ς_min(Λ)] Z_M``
  (:func:`alpha8`). The paper's ``Λ = 100 I``, ``Z_M = 10`` give
  ``α8 = 20.1``, but it uses ``ρ = 1``: the simulations run outside the
  theorem's sufficient condition. The defaults reproduce the paper.

Weight integration at the control rate
--------------------------------------
Each weight ODE has the form ``Ż = η B(Z) - c Z`` with the
e-modification rate ``c = k η ‖r‖ >= 0``. Over one sample ``B`` (the
backpropagation terms, evaluated with the weights at ``t_k``, both layers
from the same old weights) is held and the linear decay is integrated
exactly (exponential Euler):

.. math::

    Z_{k+1} = e^{-c Δt} Z_k + \frac{1 - e^{-c Δt}}{c} η B_k
    \quad (\to Z_k + Δt\, η B_k \text{ for } c = 0).

Why this is stable for any ``‖r‖`` (``k > 0``): ``Z_{k+1}`` is the convex
combination ``β Z_k + (1 - β) B_k / (k ‖r‖)`` with ``β = e^{-cΔt} ∈ (0, 1]``,
and ``B/‖r‖`` is bounded independently of ``r``: for ``Ŵ``,
``‖B_W‖/‖r‖ = ‖σ̂ - σ̂' a‖ <= sqrt(n_h + 1) (1 + 0.224)`` because
``|a s'(a)| < 0.224``; for ``V̂``, ``‖B_V‖/‖r‖ <= ‖ȳ‖ ‖Ŵ‖ / 4``. Hence
``‖Ŵ_k‖ <= max(‖Ŵ_0‖, 1.23 sqrt(n_h+1) / k)`` for every ``dt`` and every
error sequence, and ``V̂`` stays bounded whenever ``y`` is; explicit Euler
instead diverges once ``k η ‖r‖ Δt > 2``. With ``η = 0`` the weights are
frozen exactly; with ``k = 0`` the scheme is explicit Euler of the
backpropagation terms (no such guarantee, as in continuous time).

Input preprocessing (paper Sec. 4)
----------------------------------
``build_input`` forms (all blocks of length ``n`` except the pose block):

=================  ==========================================================
``"paper"``        ``y = [e, ė, p(x_d), ẋ_d, ẍ_d]``  (paper eq. 34)
``"preprocessed"`` ``y = [ẋ_d + Λe, ẍ_d + Λė, p(x_d), ẋ_d, ẍ_d]``
``"partitioned"``  ``y = [ẍ_d + Λė, ẋ_d + Λe, p(x_d), ẋ_d]`` for
                   :class:`PartitionedNN`
=================  ==========================================================

``p(x_d)`` is ``x_d`` with each angular coordinate (indices in ``angular``)
replaced by its sine and cosine: ``[x_d(non-angular), sin x_d(ang),
cos x_d(ang)]``, length ``n + n_ang``.

Partitioned network
-------------------
The function to learn (paper eq. 33) is
``f = M̄(x)(ẍ_d + Λė) + V̄(x, ẋ)(ẋ_d + Λe) + F̄_r(ẋ) + Ḡ(x)``. The paper's
planar robot has ``Ḡ = 0`` ("the gravity part is zero as the manipulator is
planar") and three networks; a task in which gravity does work (the Delta's
``z``) gets the fourth. :class:`PartitionedNN` has one two-layer net per
term, each fed only the features its term depends on (all functions of the
paper's ``y``, so the boundedness argument is unchanged):

* mass-matrix net:         ``[ẍ_d + Λė, p(x_d)]``
* Coriolis/centrifugal net: ``[ẋ_d + Λe, ẋ_d, p(x_d)]``
* friction net:            ``[ẋ_d]``
* gravity net (``gravity=True``): ``[p(x_d)]``

Their outputs are summed; each sub-network is tuned with (39)–(40) on its
own input and the common ``r``; ``Ẑ`` is the block diagonal of all their
weight matrices. Every size follows the task dimension ``n``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws import nn as law
from ccrobot.laws.nn import ABLATIONS, INPUT_MODES

FloatArray = NDArray[np.float64]


# ---------------------------------------------------------------------- config
def _positive_vector(name: str, value: object) -> float | tuple[float, ...]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}: got {value!r}; expected a number > 0 or a vector") from exc
    if arr.ndim > 1 or arr.size == 0:
        raise ConfigError(f"{name}: got {value!r}; expected a scalar or a per-axis vector")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ConfigError(f"{name}: got {value!r}; every entry must be finite and > 0")
    return float(arr) if arr.ndim == 0 else tuple(float(v) for v in arr)


def _nonnegative(name: str, value: object, meaning: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(f"{name}: got {value!r}; must be a finite number >= 0 ({meaning})")
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ConfigError(f"{name}: got {value!r}; must be a finite number >= 0 ({meaning})")
    return v


def _broadcast(name: str, value: float | tuple[float, ...], n: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ConfigError(f"{name}: has {arr.size} entries but the task has n = {n}")
    return arr.copy()


@dataclass(frozen=True)
class NNConfig:
    """Gains of the Lewis NN law; defaults are the paper's Sec. 4 values.

    Attributes:
        n_hidden: Hidden sigmoid neurons per network (paper: 10), >= 1.
        Lambda: ``Λ`` of ``r = ė + Λe`` [1/s]; scalar or per-axis, > 0 (paper: 100).
        Kv: Feedback gain ``K_v`` [N s/m]; scalar or per-axis, > 0 (paper: 10).
        rho: Robustifying gain ``ρ >= 0`` (paper: 1; see :func:`alpha8`).
        ZM: Weight bound ``Z_M >= 0`` (paper: 10).
        eta1: Hidden-layer learning rate ``η1 >= 0`` (paper: 50; 0 freezes ``V̂``).
        eta2: Output-layer learning rate ``η2 >= 0`` (paper: 10; 0 freezes ``Ŵ``).
        k: e-modification gain ``k >= 0`` (paper: 0.1).
        input_mode: One of :data:`INPUT_MODES`.
        angular_coordinates: Task indices that are angles (fed as sin/cos).
        ablation: One of :data:`ccrobot.laws.nn.ABLATIONS` (``"none"``: the paper's law).
        gravity_net: ``"partitioned"`` only: a fourth sub-network for the gravity
            term ``Ḡ(x)`` of eq. (33) (the paper's planar robot needs none).
    """

    n_hidden: int = 10
    Lambda: float | tuple[float, ...] = 100.0
    Kv: float | tuple[float, ...] = 10.0
    rho: float = 1.0
    ZM: float = 10.0
    eta1: float = 50.0
    eta2: float = 10.0
    k: float = 0.1
    input_mode: str = "paper"
    angular_coordinates: tuple[int, ...] = ()
    ablation: str = "none"
    gravity_net: bool = False

    def __post_init__(self) -> None:
        nh = self.n_hidden
        if isinstance(nh, bool) or not isinstance(nh, (int, np.integer)) or nh < 1:
            raise ConfigError(f"n_hidden: got {nh!r}; must be an integer >= 1")
        object.__setattr__(self, "n_hidden", int(nh))
        object.__setattr__(self, "Lambda", _positive_vector("Lambda", self.Lambda))
        object.__setattr__(self, "Kv", _positive_vector("Kv", self.Kv))
        for name, meaning in (
            ("rho", "robustifying gain"),
            ("ZM", "weight bound"),
            ("eta1", "learning rate, 0 freezes V"),
            ("eta2", "learning rate, 0 freezes W"),
            ("k", "e-modification gain"),
        ):
            object.__setattr__(self, name, _nonnegative(name, getattr(self, name), meaning))
        if self.input_mode not in INPUT_MODES:
            raise ConfigError(
                f"input_mode: got {self.input_mode!r}; valid: {', '.join(INPUT_MODES)}"
            )
        object.__setattr__(
            self, "angular_coordinates", _angular_indices(self.angular_coordinates, None)
        )
        if self.ablation not in ABLATIONS:
            raise ConfigError(f"ablation: got {self.ablation!r}; valid: {', '.join(ABLATIONS)}")
        if not isinstance(self.gravity_net, (bool, np.bool_)):
            raise ConfigError(f"gravity_net: got {self.gravity_net!r}; must be True or False")
        object.__setattr__(self, "gravity_net", bool(self.gravity_net))
        if self.gravity_net and self.input_mode != "partitioned":
            raise ConfigError(
                f"gravity_net: needs input_mode 'partitioned', got {self.input_mode!r} "
                "(a single network learns gravity with the rest of f)"
            )

    def lambda_vector(self, n: int) -> FloatArray:
        """``Λ`` as a per-axis vector, (n,)."""
        return _broadcast("Lambda", self.Lambda, n)

    def kv_vector(self, n: int) -> FloatArray:
        """``K_v`` as a per-axis vector, (n,)."""
        return _broadcast("Kv", self.Kv, n)


def alpha8(Lambda: ArrayLike, ZM: float) -> float:
    """Theorem 1's bound ``α8 = [1 + (1 + ς_max(Λ)) / ς_min(Λ)] Z_M``.

    Args:
        Lambda: ``Λ`` as a scalar (times identity), diagonal (n,) or matrix (n, n).
        ZM: Weight bound ``Z_M``.

    Returns:
        ``α8``; the theorem needs ``ρ > α8`` (paper: 20.1 vs ``ρ = 1``).
    """
    lam = np.asarray(Lambda, dtype=float)
    if lam.ndim == 0:
        sv = np.abs(np.atleast_1d(lam))
    elif lam.ndim == 1:
        sv = np.abs(lam)
    else:
        sv = np.linalg.svd(lam, compute_uv=False)
    if sv.size == 0 or float(np.min(sv)) <= 0.0:
        raise ConfigError(f"Lambda: got {Lambda!r}; must be nonsingular")
    return float((1.0 + (1.0 + np.max(sv)) / np.min(sv)) * ZM)


# ---------------------------------------------------------------------- inputs
def _angular_indices(angular: Sequence[int] | ArrayLike, n: int | None) -> tuple[int, ...]:
    try:
        idx = tuple(int(i) for i in np.atleast_1d(np.asarray(angular)).ravel())
        raw = np.atleast_1d(np.asarray(angular, dtype=float)).ravel()
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"angular_coordinates: got {angular!r}; expected axis indices") from exc
    if np.any(raw != np.asarray(idx, dtype=float)) or len(set(idx)) != len(idx):
        raise ConfigError(f"angular_coordinates: got {angular!r}; expected distinct integers")
    hi = n - 1 if n is not None else None
    if any(i < 0 or (hi is not None and i > hi) for i in idx):
        rng = f"0..{hi}" if hi is not None else ">= 0"
        raise ConfigError(f"angular_coordinates: got {angular!r}; indices must be in {rng}")
    return idx


def input_size(n_task: int, mode: str = "paper", angular: Sequence[int] = ()) -> int:
    """Length of ``y`` from :func:`build_input` (without the bias)."""
    if mode not in INPUT_MODES:
        raise ConfigError(f"mode: got {mode!r}; valid: {', '.join(INPUT_MODES)}")
    return law.input_size(n_task, mode, _angular_indices(angular, n_task))


def build_input(
    e: ArrayLike,
    e_dot: ArrayLike,
    xd: ArrayLike,
    xd_dot: ArrayLike,
    xd_ddot: ArrayLike,
    Lambda: ArrayLike,
    mode: str = "paper",
    angular: Sequence[int] = (),
    out: FloatArray | None = None,
) -> FloatArray:
    """NN input ``y`` (paper eq. 34 and the Sec. 4 preprocessing): :func:`ccrobot.laws.nn.nn_input`.

    Layouts are in the module docstring.

    Args:
        e, e_dot: Tracking error ``x_d - x`` and its rate, (n,).
        xd, xd_dot, xd_ddot: Tracked trajectory, (n,).
        Lambda: ``Λ``, scalar or (n,).
        mode: One of :data:`INPUT_MODES`.
        angular: Indices of angular coordinates (pose block gets sin/cos).
        out: Optional preallocated output of length :func:`input_size`.

    Returns:
        ``y``, shape (input_size(n, mode, angular),).
    """
    xd = np.asarray(xd, dtype=float)
    n = xd.shape[0]
    size = input_size(n, mode, angular)
    if out is not None and out.shape != (size,):
        raise ConfigError(f"out: has shape {out.shape}; expected ({size},)")
    vec = [np.asarray(v, dtype=float) for v in (e, e_dot, xd, xd_dot, xd_ddot)]
    lam = np.asarray(Lambda, dtype=float)
    y = law.nn_input(NUMPY, mode, _angular_indices(angular, n), *vec, lam)
    if out is None:
        return y
    out[:] = y
    return out


# ---------------------------------------------------------------------- layers
def hidden_layer(a: ArrayLike, out: FloatArray | None = None) -> FloatArray:
    """``σ̂ = [1; s(a)]`` with the logistic sigmoid ``s``, shape (n_h + 1,)."""
    sig = law.hidden_layer(NUMPY, np.asarray(a, dtype=float))
    if out is None:
        return sig
    out[:] = sig
    return out


def hidden_layer_jacobian(a: ArrayLike) -> FloatArray:
    """``σ̂' = ∂σ̂/∂a``, shape (n_h + 1, n_h): zero bias row over ``diag(s(1-s))``."""
    a = np.asarray(a, dtype=float)
    s = law.sigmoid(NUMPY, a)
    jac = np.zeros((a.shape[0] + 1, a.shape[0]))
    jac[1:, :] = np.diag(s * (1.0 - s))
    return jac


class TwoLayerNN:
    """Two-layer sigmoid network ``f̂(y) = Ŵ^T σ̂(V̂^T ȳ)`` with zero initial weights.

    Holds the weights; the arithmetic is :mod:`ccrobot.laws.nn`.

    Args:
        n_in: Input size (without the bias).
        n_hidden: Hidden neurons.
        n_out: Outputs (the task dimension).
    """

    def __init__(self, n_in: int, n_hidden: int, n_out: int) -> None:
        for name, v in (("n_in", n_in), ("n_hidden", n_hidden), ("n_out", n_out)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ConfigError(f"{name}: got {v!r}; must be an integer >= 1")
        self._n_in, self._nh, self._n_out = int(n_in), int(n_hidden), int(n_out)
        self._V = np.zeros((self._n_in + 1, self._nh))
        self._W = np.zeros((self._nh + 1, self._n_out))

    # ------------------------------------------------------------------ shape/state
    @property
    def n_in(self) -> int:
        return self._n_in

    @property
    def n_hidden(self) -> int:
        return self._nh

    @property
    def n_out(self) -> int:
        return self._n_out

    @property
    def V(self) -> FloatArray:
        """``V̂``, (n_in + 1, n_hidden); row 0 multiplies the input bias (copy)."""
        return self._V.copy()

    @property
    def W(self) -> FloatArray:
        """``Ŵ``, (n_hidden + 1, n_out); row 0 multiplies the hidden bias (copy)."""
        return self._W.copy()

    @property
    def weights(self) -> list[tuple[FloatArray, FloatArray]]:
        """``[(V̂, Ŵ)]``: the law's weight list (the arrays themselves, not copies)."""
        return [(self._V, self._W)]

    def set_weights(self, V: ArrayLike, W: ArrayLike) -> None:
        """Overwrite the weights (shapes as :attr:`V`, :attr:`W`)."""
        V = np.asarray(V, dtype=float)
        W = np.asarray(W, dtype=float)
        if V.shape != self._V.shape or W.shape != self._W.shape:
            raise ConfigError(
                f"set_weights: got V {V.shape}, W {W.shape}; expected {self._V.shape}, "
                f"{self._W.shape}"
            )
        self._V[:] = V
        self._W[:] = W

    def set_weight_list(self, weights: Sequence[tuple[ArrayLike, ArrayLike]]) -> None:
        """Overwrite the weights from a list like :attr:`weights`."""
        ((V, W),) = weights
        self.set_weights(V, W)

    def reset(self) -> None:
        """Zero all weights (the paper's untrained start)."""
        self._V[:] = 0.0
        self._W[:] = 0.0

    def frobenius_norm(self) -> float:
        """``‖blockdiag(V̂, Ŵ)‖_F = sqrt(‖V̂‖_F² + ‖Ŵ‖_F²)``."""
        return math.sqrt(self.squared_norm())

    def squared_norm(self) -> float:
        """``‖V̂‖_F² + ‖Ŵ‖_F²``."""
        return float(law.squared_norm(NUMPY, self.weights))

    # ------------------------------------------------------------------ evaluation
    def _pre_activation(self, y: ArrayLike) -> FloatArray:
        return self._V.T @ np.concatenate([[1.0], np.asarray(y, dtype=float)])

    def forward(self, y: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """``f̂(y) = Ŵ^T σ̂(V̂^T ȳ)`` (paper eq. 37), shape (n_out,)."""
        f = law.net_forward(NUMPY, self._V, self._W, np.asarray(y, dtype=float))
        if out is None:
            return f
        out[:] = f
        return out

    def hidden(self, y: ArrayLike) -> FloatArray:
        """``σ̂ = [1; s(V̂^T ȳ)]``, (n_hidden + 1,)."""
        return hidden_layer(self._pre_activation(y))

    def hidden_jacobian(self, y: ArrayLike) -> FloatArray:
        """``σ̂'`` at ``a = V̂^T ȳ``, (n_hidden + 1, n_hidden)."""
        return hidden_layer_jacobian(self._pre_activation(y))

    def weight_derivatives(
        self, y: ArrayLike, r: ArrayLike, eta1: float, eta2: float, k: float
    ) -> tuple[FloatArray, FloatArray]:
        """Right-hand sides of (40) and (39) at the current weights.

        Returns:
            ``(V̂̇, Ŵ̇)`` with the shapes of ``V̂`` and ``Ŵ`` (new arrays).
        """
        y = np.asarray(y, dtype=float)
        r = np.asarray(r, dtype=float)
        return law.weight_derivatives(NUMPY, self._V, self._W, y, r, eta1, eta2, k)

    def update(
        self, y: ArrayLike, r: ArrayLike, dt: float, eta1: float, eta2: float, k: float
    ) -> None:
        """Advance ``V̂, Ŵ`` by ``dt`` with (39)–(40) (:func:`ccrobot.laws.nn.net_update`).

        Args:
            y: NN input, (n_in,).
            r: Filtered tracking error, (n_out,).
            dt: Step [s].
            eta1, eta2: Learning rates (scalars ``>= 0``).
            k: e-modification gain ``>= 0``.
        """
        y = np.asarray(y, dtype=float)
        r = np.asarray(r, dtype=float)
        self._V, self._W = law.net_update(NUMPY, self._V, self._W, y, r, dt, eta1, eta2, k)


class PartitionedNN:
    """Sum of three (four with ``gravity``) two-layer nets, one per term of paper eq. (33).

    Expects ``y`` from :func:`build_input` with ``mode="partitioned"``:
    ``[ẍ_d + Λė (n), ẋ_d + Λe (n), p(x_d) (n_pose), ẋ_d (n)]``. See the
    module docstring for which features each sub-network sees.

    Args:
        n_task: Task dimension ``n``.
        n_pose: Length of the pose block ``n + n_angular``.
        n_hidden: Hidden neurons per sub-network, an int or one per sub-network
            (``(mass, coriolis, friction[, gravity])``).
        gravity: Add the gravity network (input ``p(x_d)``).
    """

    def __init__(
        self,
        n_task: int,
        n_pose: int,
        n_hidden: int | Sequence[int] = 10,
        gravity: bool = False,
    ) -> None:
        if isinstance(n_task, bool) or not isinstance(n_task, (int, np.integer)) or n_task < 1:
            raise ConfigError(f"n_task: got {n_task!r}; must be an integer >= 1")
        if not isinstance(n_pose, (int, np.integer)) or n_pose < n_task:
            raise ConfigError(f"n_pose: got {n_pose!r}; must be an integer >= n_task ({n_task})")
        n, p = int(n_task), int(n_pose)
        sets = law.partition_indices(n, p, bool(gravity))
        nh = law.hidden_sizes(n_hidden, len(sets))
        #: Sub-network names (order of the weight list).
        self.names = law.PARTITION_NAMES[: len(sets)]
        self._index = tuple(np.array(i, dtype=np.intp) for i in sets)
        self._n_in = 3 * n + p
        self._n_out = n
        self._nets = tuple(
            TwoLayerNN(idx.size, int(h), n) for idx, h in zip(self._index, nh, strict=True)
        )

    @property
    def n_in(self) -> int:
        return self._n_in

    @property
    def n_out(self) -> int:
        return self._n_out

    @property
    def networks(self) -> dict[str, TwoLayerNN]:
        """Sub-networks by name (``mass``, ``coriolis``, ``friction``[, ``gravity``])."""
        return dict(zip(self.names, self._nets, strict=True))

    @property
    def input_indices(self) -> dict[str, NDArray[np.intp]]:
        """Indices of ``y`` fed to each sub-network (copies)."""
        return {name: idx.copy() for name, idx in zip(self.names, self._index, strict=True)}

    @property
    def weights(self) -> list[tuple[FloatArray, FloatArray]]:
        """``[(V̂, Ŵ)]`` per sub-network (the law's weight list; the arrays themselves)."""
        return [pair for net in self._nets for pair in net.weights]

    def set_weight_list(self, weights: Sequence[tuple[ArrayLike, ArrayLike]]) -> None:
        """Overwrite the weights from a list like :attr:`weights`."""
        if len(weights) != len(self._nets):
            raise ConfigError(f"weights: got {len(weights)} pairs; expected {len(self._nets)}")
        for net, (V, W) in zip(self._nets, weights, strict=True):
            net.set_weights(V, W)

    def reset(self) -> None:
        for net in self._nets:
            net.reset()

    def _check(self, y: ArrayLike) -> FloatArray:
        y = np.asarray(y, dtype=float)
        if y.shape != (self._n_in,):
            raise ConfigError(f"y: has shape {y.shape}; expected ({self._n_in},)")
        return y

    def forward(self, y: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Sum of the three sub-network outputs, (n_task,)."""
        f, _ = law.networks_forward(NUMPY, self.weights, self._index, self._check(y))
        if out is None:
            return f
        out[:] = f
        return out

    def update(
        self, y: ArrayLike, r: ArrayLike, dt: float, eta1: float, eta2: float, k: float
    ) -> None:
        """Tune every sub-network with (39)–(40) on its input and the common ``r``."""
        y = self._check(y)
        for net, idx in zip(self._nets, self._index, strict=True):
            net.update(y[idx], r, dt, eta1, eta2, k)

    def squared_norm(self) -> float:
        """Squared Frobenius norm of the block diagonal of all the weight matrices."""
        return float(law.squared_norm(NUMPY, self.weights))

    def frobenius_norm(self) -> float:
        """Frobenius norm of the block diagonal of all the weight matrices."""
        return math.sqrt(self.squared_norm())


class TaskNetwork(Protocol):
    """What :func:`lewis_task_force` needs from a network."""

    @property
    def n_out(self) -> int: ...

    def forward(self, y: ArrayLike, out: FloatArray | None = None) -> FloatArray: ...

    def frobenius_norm(self) -> float: ...

    def update(
        self, y: ArrayLike, r: ArrayLike, dt: float, eta1: float, eta2: float, k: float
    ) -> None: ...


def make_network(config: NNConfig, n_task: int) -> TwoLayerNN | PartitionedNN:
    """The zero-weight network matching ``config.input_mode`` for a task of size ``n_task``."""
    n_in = input_size(n_task, config.input_mode, config.angular_coordinates)
    if config.input_mode == "partitioned":
        n_pose = n_task + len(config.angular_coordinates)
        return PartitionedNN(n_task, n_pose, config.n_hidden, config.gravity_net)
    return TwoLayerNN(n_in, config.n_hidden, n_task)


# ---------------------------------------------------------------------- control law
def robustifying_term(
    Z_norm: float, r: ArrayLike, rho: float, ZM: float, out: FloatArray | None = None
) -> FloatArray:
    """``v = ρ (‖Ẑ‖_F + Z_M) r`` (paper eq. 38), shape of ``r``."""
    v = law.robustifying_term(NUMPY, Z_norm, np.asarray(r, dtype=float), rho, ZM)
    if out is None:
        return v
    out[:] = v
    return out


@dataclass(frozen=True)
class LewisForceTerms:
    """The parts of ``F = f̂ + K_v r + v`` (paper eq. 35), each (n,) [N, N m].

    Attributes:
        f_hat: NN estimate ``f̂(y)``.
        feedback: ``K_v r``.
        robust: ``v = ρ (‖Ẑ‖_F + Z_M) r``.
        z_norm: ``‖Ẑ‖_F``.
    """

    f_hat: FloatArray
    feedback: FloatArray
    robust: FloatArray
    z_norm: float


def lewis_task_force(
    nn: TaskNetwork, y: ArrayLike, r: ArrayLike, cfg: NNConfig
) -> tuple[FloatArray, LewisForceTerms]:
    """Task force ``F = f̂(y) + K_v r + v`` (paper eq. 35; :func:`ccrobot.laws.nn.lewis_force`).

    Does not change the weights (call ``nn.update`` for that). With zero
    weights ``F = (K_v + ρ Z_M) r`` exactly.

    Args:
        nn: :class:`TwoLayerNN` or :class:`PartitionedNN`.
        y: NN input.
        r: Filtered tracking error ``ė + Λe``, (n,).
        cfg: Gains ``K_v``, ``ρ``, ``Z_M``.

    Returns:
        ``(F, terms)``; ``F`` has shape (n,).
    """
    r = np.asarray(r, dtype=float)
    n = r.shape[0]
    f_hat = nn.forward(y)
    z_norm = nn.frobenius_norm()
    F, feedback, robust = law.lewis_force(
        NUMPY, f_hat, z_norm, r, cfg.kv_vector(n), cfg.rho, cfg.ZM
    )
    return F, LewisForceTerms(f_hat=f_hat, feedback=feedback, robust=robust, z_norm=z_norm)


__all__ = [
    "INPUT_MODES",
    "LewisForceTerms",
    "NNConfig",
    "PartitionedNN",
    "TaskNetwork",
    "TwoLayerNN",
    "alpha8",
    "build_input",
    "hidden_layer",
    "hidden_layer_jacobian",
    "input_size",
    "lewis_task_force",
    "make_network",
    "robustifying_term",
]
