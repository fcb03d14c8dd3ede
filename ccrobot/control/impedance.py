"""Impedance filter: the commanded trajectory of paper eqs. (22)–(24).

The filter turns a desired task trajectory ``x_d`` and the measured contact
wrench ``F`` into the commanded trajectory ``x_c`` that a position-tracking
controller (FL-PD, Lewis NN) then follows. It is a pure linear-systems kernel:
it imports neither :mod:`ccrobot.model` nor :mod:`ccrobot.sim`. The per-sample
update is the law :func:`ccrobot.laws.impedance.impedance_step` (the compiled
engine traces the same function); :class:`ImpedanceFilter` validates its
inputs and holds its state.

Sign convention
---------------
``F`` is the wrench the end-effector **exerts on** the environment
(DESIGN.md): pushing a spring environment in gives
``F = K_e (x - x_env) > 0``. The paper's ``F_e`` in (22)–(23) is the force
the environment exerts on the robot, ``F_e = -F``. Written with ``F`` the
position-mode filter (23) is

.. math::

    M_d \\ddot x_c + B_d \\dot x_c + K_d x_c
        = M_d \\ddot x_d + B_d \\dot x_d + K_d x_d - F,

so pushing into the environment makes ``x_c`` retreat (compliance): with
``x_d`` and ``F`` constant the equilibrium is ``x_c = x_d - K_d^{-1} F``.

Unified per-axis form
---------------------
Every axis ``i`` is either a *position* axis (paper eq. 23) or a *force* axis
(paper eq. 24 plus the paper's "desired force divided by the online estimate
of the environment stiffness gives the desired position"). Both are written as

.. math::

    M_d \\ddot x_c + B_d \\dot x_c + K_d x_c
        = M_d \\ddot x_r + B_d \\dot x_r + K_d x_r + w,

with reference ``x_r`` and forcing ``w``:

=============  =================================  ==============================
axis           reference ``x_r``                  forcing ``w``
=============  =================================  ==============================
position       ``x_d``                            ``-F``  (= ``0 - F``)
force          ``x_env + F_d / K̂_e``             ``g (F_d - F)``
=============  =================================  ==============================

On a force axis ``ẋ_r = ẋ_env`` and ``ẍ_r = ẍ_env`` (zero unless given);
like the paper ("the variation of K_e is not very large, so its derivative is
set to zero") the derivatives of ``F_d / K̂_e`` are taken as zero.
``g = ImpedanceConfig.force_error_gain`` (default 1, the impedance law's own
unit gain, the same gain the position axes apply to ``0 - F``).

Force-mode equilibrium. With ideal tracking ``x = x_c``, a spring environment
``F = K_e (x_c - x_env)`` and diagonal (per-axis scalar) ``K_d``, the static
balance ``K_d (x_c - x_r) = g (F_d - F)`` gives

.. math::

    \\frac{F}{F_d} = \\frac{K_d K_e / \\hat K_e + g K_e}{K_d + g K_e},
    \\qquad
    \\frac{F - F_d}{F_d} = \\frac{K_d}{K_d + g K_e}
        \\left(\\frac{K_e}{\\hat K_e} - 1\\right).

So with the true stiffness ``K̂_e = K_e`` the equilibrium force is exactly
``F_d`` for any ``g``; a stiffness error ``K_e/K̂_e - 1`` appears in the force
attenuated by ``K_d / (K_d + g K_e)``. ``g = 0`` is the paper's pure
reference generation (force error = stiffness error, one to one); with the
paper's ``K_d = 500``, ``K_e = 10`` the default ``g = 1`` attenuates it only
to 98 %, a larger ``g`` trades this against a stiffer, more contact-coupled
filter (effective filter stiffness ``K_d + g K_e``, mass ``M_d + g M_e``,
damping ``B_d + g B_e``). Because the measured force contains the
environment's inertial reaction ``M_e ẍ`` and reaches the filter one sample
late, the sampled loop also needs ``g M_e < M_d`` (a neutral delay loop
otherwise: ``ẍ_{c,k} ≈ -(g M_e / M_d) ẍ_{c,k-1}``); the paper's ``M_d = 1``,
``M_e = 0.5`` allow ``g < 2``.

Departures from the paper
-------------------------
* Paper eq. (24) uses ``x_r = x_e`` and forcing ``+F_d`` (no force feedback):
  its equilibrium ``F = K_e K_d^{-1} F_d`` is only right when ``K_d = K_e``,
  the "lack of force tracking" the paper itself mentions. The table above is
  the paper's proposed fix (reference ``x_e + F_d/K̂_e``) with the measured
  force error added as impedance forcing.
* Discretization (below) is exact; the paper integrates numerically.

Discretization
--------------
The filter is linear: ``ż = A z + B u`` with ``z = [x_c; ẋ_c]`` and

.. math::

    A = \\begin{bmatrix} 0 & I \\\\ -M_d^{-1}K_d & -M_d^{-1}B_d \\end{bmatrix},
    \\quad B = \\begin{bmatrix} 0 \\\\ M_d^{-1} \\end{bmatrix},
    \\quad
    \\exp\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} \\Delta t\\right)
    = \\begin{bmatrix} \\Phi & \\Gamma \\\\ 0 & I \\end{bmatrix}

(:func:`scipy.linalg.expm`, computed once). The reference is split into a
*smooth* part ``x_s`` whose derivatives the caller passes exactly and a
*held* part ``x_h`` that is sampled and held (zero-order hold) with its
derivatives, ``x_r = x_s + x_h``. By linearity the deviation
``e = x_c - x_s`` then obeys

.. math::

    M_d \\ddot e + B_d \\dot e + K_d e = w', \\qquad
    w' = M_d \\ddot x_h + B_d \\dot x_h + K_d x_h + w

exactly, for *any* smooth ``x_s``, and with ``w'`` held over the sample its
exact ZOH solution is

.. math::

    [e; \\dot e]_{k+1} = \\Phi\\, [e; \\dot e]_k + \\Gamma\\, w'_k, \\qquad
    x_{c,k} = x_{s,k} + e_k,\\;\\; \\dot x_{c,k} = \\dot x_{s,k} + \\dot e_k,\\;\\;
    \\ddot x_{c,k} = \\ddot x_{s,k} + M_d^{-1}(w'_k - B_d \\dot e_k - K_d e_k).

``discretization="deviation"`` (default)
    ``x_s = x_d`` on position axes (zero on force axes); the force-axis
    reference ``x_env + F_d/K̂_e`` (with ``ẋ_env``, ``ẍ_env``) is held. So
    ``x_c`` is the exact solution of (23)/(24) for the true continuous
    ``x_d`` and the sampled-and-held ``F`` and force reference. In free space
    (``F = 0``, ``x_c(0) = x_d(0)``, ``ẋ_c(0) = ẋ_d(0)``) ``e ≡ 0`` and
    ``x_c = x_d`` to rounding: the paper's "the impedance filter is bypassed
    as there is no force".
``discretization="zoh"``
    The whole reference is held (``x_s = 0``): the textbook ZOH of (23),
    ``u_k = M_d ẍ_d + B_d ẋ_d + K_d x_d - F`` held. A held ``x_d`` is
    inconsistent with its held derivatives, so in free space ``x_c`` lags a
    moving ``x_d`` by about ``Δt/2`` (≈ 0.3 mm at 0.63 m/s and 1 kHz).
    Kept for comparison.

When an axis changes mode, ``e`` is re-based so that ``x_c`` and ``ẋ_c``
are continuous. Timing: ``step`` called with the inputs at ``t_k`` returns
``(x_c, ẋ_c, ẍ_c)`` at ``t_k`` (``ẍ_c`` from the ODE with the input held from
``t_k`` on, so ``F_k`` acts on ``ẍ_c`` at once and on ``x_c`` from ``t_{k+1}``)
and then advances the state to ``t_{k+1}``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.impedance import (
    ImpedanceParams,
    ImpedanceState,
    impedance_initial_state,
    impedance_step,
)

FloatArray = NDArray[np.float64]

#: A gain given as a scalar (times identity), a diagonal, or a full matrix.
MatrixParam = float | tuple[float, ...] | tuple[tuple[float, ...], ...]

DISCRETIZATIONS = ("deviation", "zoh")


def _normalize_gain(name: str, value: ArrayLike, definite: bool) -> MatrixParam:
    """Validate a gain and return it as a hashable float / tuple form.

    Args:
        name: Field name used in error messages.
        value: Scalar, diagonal (n,) or symmetric matrix (n, n).
        definite: ``True`` requires positive definite, ``False`` positive
            semidefinite.
    """
    kind = "positive definite" if definite else "positive semidefinite"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"{name}: cannot read {value!r} as a number or matrix; expected a scalar, "
            f"a diagonal (n,) or a symmetric {kind} (n, n) matrix"
        ) from exc
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name}: got {value!r}; all entries must be finite")
    if arr.ndim == 0:
        v = float(arr)
        if v < 0.0 or (definite and v == 0.0):
            bound = "> 0" if definite else ">= 0"
            raise ConfigError(f"{name}: got {v!r}; a scalar gain must be {bound}")
        return v
    if arr.ndim == 1:
        if arr.size == 0:
            raise ConfigError(f"{name}: got an empty diagonal; need at least one entry")
        bad = arr <= 0.0 if definite else arr < 0.0
        if np.any(bad):
            bound = "> 0" if definite else ">= 0"
            raise ConfigError(f"{name}: got diagonal {arr.tolist()}; every entry must be {bound}")
        return tuple(float(v) for v in arr)
    if arr.ndim == 2:
        if arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
            raise ConfigError(f"{name}: got shape {arr.shape}; a matrix gain must be square (n, n)")
        scale = max(1.0, float(np.max(np.abs(arr))))
        if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * scale):
            raise ConfigError(f"{name}: got {arr.tolist()}; the matrix must be symmetric")
        eig_min = float(np.linalg.eigvalsh(0.5 * (arr + arr.T))[0])
        if eig_min < 0.0 or (definite and eig_min <= 1e-14 * scale):
            raise ConfigError(
                f"{name}: got {arr.tolist()} (smallest eigenvalue {eig_min:.3g}); "
                f"the matrix must be {kind}"
            )
        return tuple(tuple(float(v) for v in row) for row in arr)
    raise ConfigError(
        f"{name}: got an array of shape {arr.shape}; expected a scalar, (n,) or (n, n)"
    )


def _gain_matrix(name: str, value: MatrixParam, n: int) -> FloatArray:
    """Broadcast a normalized gain to an (n, n) matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return float(arr) * np.eye(n)
    if arr.ndim == 1:
        if arr.shape != (n,):
            raise ConfigError(f"{name}: diagonal has {arr.size} entries but the task has n = {n}")
        return np.diag(arr)
    if arr.shape != (n, n):
        raise ConfigError(f"{name}: matrix has shape {arr.shape} but the task needs ({n}, {n})")
    return arr.copy()


@dataclass(frozen=True)
class ImpedanceConfig:
    """Target impedance of paper eq. (22); defaults are paper eq. (45).

    Each gain is a scalar (times the identity), a diagonal ``(n,)`` or a full
    symmetric ``(n, n)`` matrix; scalars make the defaults valid for any
    ``n_task`` (``I``, ``20 I``, ``500 I`` for the paper's ``n = 3``).

    Valid values: ``Md`` and ``Kd`` symmetric positive definite (a unique,
    non-degenerate filter and equilibrium); ``Bd`` symmetric positive
    semidefinite. :class:`ImpedanceFilter` additionally rejects gains whose
    filter is not asymptotically stable (e.g. ``Bd = 0``, undamped).

    Attributes:
        Md: Desired inertia [kg, kg m²].
        Bd: Desired damping [N s/m, N m s/rad].
        Kd: Desired stiffness [N/m, N m/rad].
        force_error_gain: ``g >= 0`` weighting the force error ``F_d - F`` on
            force-controlled axes [-] (see the module docstring).
    """

    Md: MatrixParam = 1.0
    Bd: MatrixParam = 20.0
    Kd: MatrixParam = 500.0
    force_error_gain: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "Md", _normalize_gain("Md", self.Md, definite=True))
        object.__setattr__(self, "Bd", _normalize_gain("Bd", self.Bd, definite=False))
        object.__setattr__(self, "Kd", _normalize_gain("Kd", self.Kd, definite=True))
        g = self.force_error_gain
        if not isinstance(g, (int, float, np.floating, np.integer)) or not np.isfinite(g) or g < 0:
            raise ConfigError(
                f"force_error_gain: got {g!r}; must be a finite number >= 0 "
                "(0 = pure reference generation, 1 = impedance gain)"
            )
        object.__setattr__(self, "force_error_gain", float(g))

    def matrices(self, n: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(Md, Bd, Kd)`` as (n, n) arrays for a task of dimension ``n``."""
        return (
            _gain_matrix("Md", self.Md, n),
            _gain_matrix("Bd", self.Bd, n),
            _gain_matrix("Kd", self.Kd, n),
        )


def _vector(name: str, value: ArrayLike, n: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ConfigError(f"{name}: got shape {arr.shape}; expected a scalar or shape ({n},)")
    return arr


class ImpedanceFilter:
    """Discrete impedance filter producing ``(x_c, ẋ_c, ẍ_c)``.

    Equations, sign convention, force mode and discretization are in the
    module docstring. All arrays have shape ``(n,)``.

    Args:
        config: Target impedance.
        dt: Sample time [s] (the control period).
        n: Task dimension (3 for ``(x, y, ψ)``, 2 for the five-bar).
        discretization: ``"deviation"`` (default, exact for the continuous
            ``x_d``) or ``"zoh"`` (everything held).

    Raises:
        ConfigError: bad ``dt``/``n``/``discretization``, gain shapes that do
            not match ``n``, or a filter that is not asymptotically stable.
    """

    def __init__(
        self,
        config: ImpedanceConfig,
        dt: float,
        n: int,
        discretization: Literal["deviation", "zoh"] = "deviation",
    ) -> None:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ConfigError(f"n: got {n!r}; the task dimension must be an integer >= 1")
        if (
            isinstance(dt, bool)
            or not isinstance(dt, (int, float, np.floating, np.integer))
            or not np.isfinite(dt)
            or dt <= 0
        ):
            raise ConfigError(f"dt: got {dt!r}; the sample time must be a finite number > 0 [s]")
        if discretization not in DISCRETIZATIONS:
            raise ConfigError(
                f"discretization: got {discretization!r}; valid: {', '.join(DISCRETIZATIONS)}"
            )
        n = int(n)
        self._config = config
        self._dt = float(dt)
        self._n = n
        self._discretization = discretization
        Md, Bd, Kd = config.matrices(n)
        self._params = ImpedanceParams.build(
            Md, Bd, Kd, config.force_error_gain, self._dt, hold_all=discretization == "zoh"
        )
        # Deviation z = [e; ė] from the smooth reference and the axes whose reference is held.
        self._state = impedance_initial_state(NUMPY, np.zeros(n), np.zeros(n))
        self._xc = np.zeros(n)
        self._xc_dot = np.zeros(n)
        self._force = np.zeros(n, dtype=bool)
        self._initialized = False

    # ------------------------------------------------------------------ properties
    @property
    def config(self) -> ImpedanceConfig:
        return self._config

    @property
    def dt(self) -> float:
        """Sample time [s]."""
        return self._dt

    @property
    def n(self) -> int:
        """Task dimension."""
        return self._n

    @property
    def discretization(self) -> str:
        return self._discretization

    @property
    def params(self) -> ImpedanceParams:
        """The law's parameters (:class:`ccrobot.laws.impedance.ImpedanceParams`)."""
        return self._params

    @property
    def state(self) -> ImpedanceState:
        """The law's state ``(z, held)`` before the next :meth:`step` (copies)."""
        return ImpedanceState(self._state.z.copy(), self._state.held.copy())

    @property
    def matrices(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(Md, Bd, Kd)``, each (n, n) (copies)."""
        p = self._params
        return p.Md.copy(), p.Bd.copy(), p.Kd.copy()

    @property
    def discrete_matrices(self) -> tuple[FloatArray, FloatArray]:
        """``(Φ, Γ)`` of ``z_{k+1} = Φ z_k + Γ u_k``: (2n, 2n) and (2n, n) (copies)."""
        return self._params.Phi.copy(), self._params.Gamma.copy()

    @property
    def xc(self) -> FloatArray:
        """Commanded pose returned by the last :meth:`step` (or set by reset), (n,)."""
        return self._xc.copy()

    @property
    def xc_dot(self) -> FloatArray:
        """Commanded velocity returned by the last :meth:`step`, (n,)."""
        return self._xc_dot.copy()

    # ------------------------------------------------------------------ API
    def reset(self, xd0: ArrayLike, xd0_dot: ArrayLike | None = None) -> None:
        """Set ``x_c(0) = x_d(0)`` and ``ẋ_c(0) = ẋ_d(0)`` (paper, after eq. 23).

        The next :meth:`step` returns exactly this state. For an axis that
        starts in force mode the paper's initial condition is
        ``x_c(0) = x_e(0)``, ``ẋ_c(0) = ẋ_e(0)``: pass those values there.
        """
        n = self._n
        self._xc = _vector("xd0", xd0, n).copy()
        self._xc_dot = np.zeros(n) if xd0_dot is None else _vector("xd0_dot", xd0_dot, n).copy()
        # Deviation from x_s = 0 (all held): the first step re-bases it.
        self._state = impedance_initial_state(NUMPY, self._xc, self._xc_dot)
        self._initialized = True

    def _parse_force_axes(self, force_axes: ArrayLike | Sequence[int] | None) -> bool:
        mask = self._force
        mask[:] = False
        if force_axes is None:
            return False
        arr = np.asarray(force_axes)
        if arr.dtype == bool:
            if arr.shape != (self._n,):
                raise ConfigError(
                    f"force_axes: boolean mask has shape {arr.shape}; expected ({self._n},)"
                )
            mask[:] = arr
        else:
            flat = arr.ravel()
            idx = flat.astype(int)
            if np.any(idx != flat) or np.any((idx < 0) | (idx >= self._n)):
                raise ConfigError(
                    f"force_axes: got {force_axes!r}; give a boolean mask of length {self._n} "
                    f"or axis indices in 0..{self._n - 1}"
                )
            mask[idx] = True
        return bool(mask.any())

    def step(
        self,
        xd: ArrayLike,
        xd_dot: ArrayLike,
        xd_ddot: ArrayLike,
        F: ArrayLike,
        force_axes: ArrayLike | Sequence[int] | None = None,
        Fd: ArrayLike | None = None,
        x_env: ArrayLike | None = None,
        stiffness_estimate: ArrayLike | None = None,
        x_env_dot: ArrayLike | None = None,
        x_env_ddot: ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return the filter output at ``t_k`` and advance the state to ``t_k + dt``.

        Args:
            xd, xd_dot, xd_ddot: Desired pose, velocity, acceleration at
                ``t_k``, each (n,).
            F: Measured wrench the end-effector exerts on the environment at
                ``t_k``, (n,) [N, N m].
            force_axes: Axes in force mode: boolean mask (n,) or indices;
                ``None`` = all axes in position mode.
            Fd: Desired force on the force axes (scalar or (n,); entries of
                position axes are ignored) [N].
            x_env: Measured environment pose (n,) (needed for force axes).
            stiffness_estimate: ``K̂_e > 0`` per force axis (scalar or (n,))
                [N/m], e.g. ``StiffnessEstimator.estimate``.
            x_env_dot, x_env_ddot: Environment velocity / acceleration
                (default 0).

        Returns:
            ``(x_c, ẋ_c, ẍ_c)`` at ``t_k``, each a new (n,) array.

        Raises:
            ConfigError: wrong shapes, or force axes without ``Fd``,
                ``x_env``, ``stiffness_estimate > 0``.
        """
        n = self._n
        if not self._initialized:
            self.reset(xd, xd_dot)
        force = self._force
        fd = ke = xe = xe_dot = xe_ddot = None
        if self._parse_force_axes(force_axes):
            if Fd is None or x_env is None or stiffness_estimate is None:
                raise ConfigError(
                    "step: force_axes given, so Fd, x_env and stiffness_estimate are required"
                )
            fd = _vector("Fd", Fd, n)
            ke = _vector("stiffness_estimate", stiffness_estimate, n)
            if np.any(~(ke[force] > 0.0)):
                raise ConfigError(
                    f"stiffness_estimate: got {ke[force].tolist()} on the force axes; must be "
                    "> 0 [N/m] (use the estimator's lower-bounded estimate)"
                )
            xe = _vector("x_env", x_env, n)
            xe_dot = None if x_env_dot is None else _vector("x_env_dot", x_env_dot, n)
            xe_ddot = None if x_env_ddot is None else _vector("x_env_ddot", x_env_ddot, n)
        xc, xc_dot, xc_ddot, self._state = impedance_step(
            NUMPY,
            self._params,
            self._state,
            _vector("xd", xd, n),
            _vector("xd_dot", xd_dot, n),
            _vector("xd_ddot", xd_ddot, n),
            _vector("F", F, n),
            tuple(int(i) for i in np.flatnonzero(force)),
            fd,
            xe,
            ke,
            xe_dot,
            xe_ddot,
        )
        self._xc, self._xc_dot = xc, xc_dot
        return xc.copy(), xc_dot.copy(), xc_ddot


__all__ = ["DISCRETIZATIONS", "ImpedanceConfig", "ImpedanceFilter", "MatrixParam"]
