"""Tracking metrics and the actuation condition number, written once.

Per control tick in the evaluation window ``[t0, t1]`` (``metrics.eval_start``,
``metrics.eval_end``), :func:`accumulate` adds the squared errors to running
sums; :func:`finish` turns them into the metrics of ``metrics.json``. Every
metric covers the task coordinates present (any subset of ``x y z roll pitch
yaw``), with the unit of its axes in its name; a metric whose axes are absent
is null:

* ``rms_position_error_m`` = RMS of ``‖p − p_c‖`` over the position axes present
  (``x y z``; ``x y`` on a planar robot), ``max_position_error_m`` its maximum,
  ``rms_position_error_desired_m`` against ``x_d``;
* ``rms_orientation_error_rad`` = RMS of ``‖θ − θ_c‖`` over the angle axes present
  (``roll pitch yaw``; ``ψ − ψ_c`` on a planar robot) and
  ``rms_orientation_error_desired_rad`` against ``θ_d``;
* ``rms_error_<axis>_<unit>`` per task coordinate (``rms_error_x_m``,
  ``rms_error_yaw_rad``): RMS of ``x_i − x_{c,i}``;
* ``rms_force_error_N`` and ``mean_force_N`` on the first force-controlled
  axis (true contact force against ``F_d``).

The numpy runner feeds its log rows through :func:`accumulate`; the compiled
engine traces it into its tick and keeps the sums in its state
(:func:`accumulator_names`).

:func:`actuation_condition` is the condition number of the actuation map
``J`` (angle columns divided by a characteristic length) from the closed-form
eigenvalues of ``JᵀJ`` (1 to 3 task coordinates; more on numpy by SVD).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.laws.params import runtime, structural

#: Accumulator names of every task (the engine's state slots are ``m_<name>``);
#: :func:`accumulator_names` adds one per task axis.
ACCUMULATORS = ("n", "ep2", "epmax", "ed2", "ey2", "eyd2", "ef2", "f")

METRIC_KEYS = (
    "rms_position_error_m",
    "max_position_error_m",
    "rms_position_error_desired_m",
    "rms_orientation_error_rad",
    "rms_orientation_error_desired_rad",
    "rms_force_error_N",
    "mean_force_N",
)

#: Task coordinates measured in metres (the others are angles in radians).
POSITION_COORDINATES = ("x", "y", "z")
#: Task coordinates that are angles [rad].
ANGLE_COORDINATES = ("roll", "pitch", "yaw")


def axis_unit(coordinate: str) -> str:
    """``"m"`` for ``x y z``, ``"rad"`` for ``roll pitch yaw``."""
    return "m" if coordinate in POSITION_COORDINATES else "rad"


def axis_metric_key(coordinate: str) -> str:
    """The per-axis metric of one task coordinate, e.g. ``rms_error_z_m``."""
    return f"rms_error_{coordinate}_{axis_unit(coordinate)}"


@dataclass(frozen=True)
class MetricParams:
    """What the metrics measure.

    Attributes:
        window: ``[t0, t1]`` [s].
        fd: Desired force on the first force axis [N] (0 without one).
        position_axes: Task indices of ``x y z`` present.
        angle_axes: Task indices of ``roll pitch yaw`` present.
        force_axis: First force-controlled task axis (-1: none).
        coordinates: Names of the task coordinates (one per-axis metric each; empty: none).
    """

    window: Any = runtime()
    fd: Any = runtime()
    position_axes: tuple[int, ...] = structural()
    angle_axes: tuple[int, ...] = structural(default=())
    force_axis: int = structural(default=-1)
    coordinates: tuple[str, ...] = structural(default=())

    @staticmethod
    def for_task(
        coordinates: Sequence[str], force_axes: Sequence[int], window: Any, fd: float
    ) -> MetricParams:
        """The axes of the task coordinates (``x y z``; ``roll pitch yaw``) and the first force axis."""
        coords = tuple(coordinates)
        return MetricParams(
            window=window,
            fd=fd,
            position_axes=tuple(i for i, c in enumerate(coords) if c in POSITION_COORDINATES),
            angle_axes=tuple(i for i, c in enumerate(coords) if c in ANGLE_COORDINATES),
            force_axis=force_axes[0] if force_axes else -1,
            coordinates=coords,
        )


def accumulator_names(p: MetricParams) -> tuple[str, ...]:
    """:data:`ACCUMULATORS` and one squared-error sum ``e2_<axis>`` per task coordinate."""
    return ACCUMULATORS + tuple(f"e2_{c}" for c in p.coordinates)


def evaluation_window(
    start: float, end: float, duration: float, t_last: float | None
) -> list[float]:
    """``[t0, t1]``: ``end = 0`` means the duration; a start after the last sample means 0."""
    t0 = float(start)
    t1 = float(end) or float(duration)
    if t_last is not None and t0 >= t_last:
        t0 = 0.0
    return [t0, t1]


def initial_accumulators(p: MetricParams | None = None) -> dict[str, float]:
    """Zero sums (:func:`accumulator_names` of ``p``; :data:`ACCUMULATORS` without it)."""
    return dict.fromkeys(ACCUMULATORS if p is None else accumulator_names(p), 0.0)


def _sumsq_error(xp: Any, x: Any, ref: Any, axes: Sequence[int]) -> Any:
    """``Σ_i (x_i − ref_i)²`` over ``axes`` (one axis: the square itself, bit for bit)."""
    total: Any = 0.0
    for k, i in enumerate(axes):
        sq = (x[i] - ref[i]) ** 2
        total = sq if k == 0 else total + sq
    return total


def accumulate(
    xp: Any,
    p: MetricParams,
    acc: dict[str, Any],
    t: Any,
    x: Any,
    xc: Any,
    xd: Any,
    F: Any,
    counted: Any,
) -> dict[str, Any]:
    """The sums after one tick (``counted``: the tick produced a logged row).

    ``acc`` holds :func:`accumulator_names` of ``p``.
    """
    inwin = xp.logical_and(
        counted, xp.logical_and(t >= p.window[0] - 1e-12, t <= p.window[1] + 1e-12)
    )
    pos = list(p.position_axes)
    if pos:
        ep = xp.norm(xp.take(x, pos) - xp.take(xc, pos))
        ed = xp.norm(xp.take(x, pos) - xp.take(xd, pos))
    else:
        ep = ed = 0.0
    ang = list(p.angle_axes)
    ey2, eyd2 = _sumsq_error(xp, x, xc, ang), _sumsq_error(xp, x, xd, ang)
    fval = F[p.force_axis] if p.force_axis >= 0 else 0.0
    terms = {
        "n": 1.0,
        "ep2": ep**2,
        "ed2": ed**2,
        "ey2": ey2,
        "eyd2": eyd2,
        "ef2": (fval - p.fd) ** 2,
        "f": fval,
    }
    for i, c in enumerate(p.coordinates):
        terms[f"e2_{c}"] = (x[i] - xc[i]) ** 2
    out = {k: xp.where(inwin, acc[k] + v, acc[k]) for k, v in terms.items()}
    out["epmax"] = xp.where(inwin, xp.maximum(acc["epmax"], ep), acc["epmax"])
    return out


def metric_keys(p: MetricParams) -> tuple[str, ...]:
    """Every key :func:`finish` returns: :data:`METRIC_KEYS` and the per-axis ones."""
    return METRIC_KEYS + tuple(axis_metric_key(c) for c in p.coordinates)


def finish(p: MetricParams, acc: dict[str, float]) -> dict[str, float | None]:
    """Metric values from the sums (null where undefined: no sample, or no axis of that kind)."""
    m = float(acc["n"])
    if m <= 0:
        return dict.fromkeys(metric_keys(p))

    def rms(key: str) -> float:
        return math.sqrt(float(acc[key]) / m)

    out: dict[str, float | None] = dict.fromkeys(METRIC_KEYS)
    if p.position_axes:
        out["rms_position_error_m"] = rms("ep2")
        out["max_position_error_m"] = float(acc["epmax"])
        out["rms_position_error_desired_m"] = rms("ed2")
    if p.angle_axes:
        out["rms_orientation_error_rad"] = rms("ey2")
        out["rms_orientation_error_desired_rad"] = rms("eyd2")
    if p.force_axis >= 0:
        out["rms_force_error_N"] = rms("ef2")
        out["mean_force_N"] = float(acc["f"]) / m
    for c in p.coordinates:
        out[axis_metric_key(c)] = rms(f"e2_{c}")
    return out


#: Relative size of ``λ_min(JᵀJ)`` below which the actuation map counts as singular (cond > 1e7).
SINGULAR_EIGENVALUE_RTOL = 1e-14


def _det2(a: Any, b: Any, c: Any, d: Any) -> Any:
    return a * d - b * c


def actuation_condition(xp: Any, J: Any, angle_axes: Sequence[int], char_length: Any) -> Any:
    """``σ_max/σ_min`` of ``J`` (n_act, n_task) with the angle columns divided by ``char_length``.

    From the eigenvalues of ``G = JᵀJ`` (n_task ≤ 3): the largest (and, for 3
    coordinates, the middle one) in closed form, the smallest as
    ``det G / (λ_max λ_mid)`` with ``det G`` by the Cauchy–Binet formula (sum of
    the squared maximal minors of ``J``), which keeps its relative accuracy near
    ``ε cond²`` instead of the ``ε cond⁴`` of the closed-form smallest root.
    ``inf`` when ``λ_min ≤`` :data:`SINGULAR_EIGENVALUE_RTOL` ``λ_max`` (cond
    above 1e7). More than 3 coordinates: numpy only, by SVD with the same rule
    (the compiled engine takes 2 or 3).

    Args:
        angle_axes: Task indices of the angle coordinates (``roll pitch yaw``; the
            yaw index alone on a planar robot).
        char_length: Characteristic length [m] (rad → m on the angle columns).
    """
    n_act, nt = J.shape
    cols = [J[:, i] for i in range(nt)]
    for i in angle_axes:
        cols[i] = cols[i] / char_length
    Js = xp.hstack(cols)
    if nt > 3 and not xp.symbolic:
        sv = np.linalg.svd(np.asarray(Js, dtype=float), compute_uv=False)
        lmax, lmin = float(sv[0]) ** 2, float(sv[-1]) ** 2
        if lmin <= SINGULAR_EIGENVALUE_RTOL * max(lmax, 1e-300):
            return math.inf
        return math.sqrt(lmax / lmin)
    G = xp.mm(xp.tr(Js), Js)
    if nt == 1:
        return 1.0
    rows = range(n_act)
    if nt == 2:
        tr = G[0, 0] + G[1, 1]
        disc = xp.sqrt(((G[0, 0] - G[1, 1]) / 2) ** 2 + G[0, 1] ** 2)
        lmax = tr / 2 + disc
        det = 0.0
        for i in rows:
            for j in range(i + 1, n_act):
                det = det + _det2(Js[i, 0], Js[i, 1], Js[j, 0], Js[j, 1]) ** 2
        lmid = 1.0
    elif nt == 3:
        # largest and middle eigenvalues of a symmetric 3x3 matrix (trigonometric form)
        p1 = G[0, 1] ** 2 + G[0, 2] ** 2 + G[1, 2] ** 2
        qm = (G[0, 0] + G[1, 1] + G[2, 2]) / 3
        p2 = (G[0, 0] - qm) ** 2 + (G[1, 1] - qm) ** 2 + (G[2, 2] - qm) ** 2 + 2 * p1
        pp = xp.sqrt(p2 / 6)
        iso = p2 <= 1e-300
        B = (G - qm * xp.eye(3)) / xp.where(iso, 1.0, pp)
        detB = (
            B[0, 0] * (B[1, 1] * B[2, 2] - B[1, 2] * B[2, 1])
            - B[0, 1] * (B[1, 0] * B[2, 2] - B[1, 2] * B[2, 0])
            + B[0, 2] * (B[1, 0] * B[2, 1] - B[1, 1] * B[2, 0])
        )
        r = xp.minimum(1.0, xp.maximum(-1.0, detB / 2))
        phi = xp.acos(r) / 3
        lmax = xp.where(iso, qm, qm + 2 * pp * xp.cos(phi))
        lsmall = xp.where(iso, qm, qm + 2 * pp * xp.cos(phi + 2 * math.pi / 3))
        lmid = xp.maximum(3 * qm - lmax - lsmall, lsmall)
        det = 0.0
        for i in rows:
            for j in range(i + 1, n_act):
                for k in range(j + 1, n_act):
                    m = (
                        Js[i, 0] * _det2(Js[j, 1], Js[j, 2], Js[k, 1], Js[k, 2])
                        - Js[i, 1] * _det2(Js[j, 0], Js[j, 2], Js[k, 0], Js[k, 2])
                        + Js[i, 2] * _det2(Js[j, 0], Js[j, 1], Js[k, 0], Js[k, 1])
                    )
                    det = det + m**2
    else:
        raise ValueError(
            f"actuation_condition traces 1 to 3 task coordinates, got {nt} (numpy takes any)"
        )
    denom = lmax * lmid
    lmin = det / xp.where(denom > 0, denom, 1.0)
    singular = lmin <= SINGULAR_EIGENVALUE_RTOL * xp.maximum(lmax, 1e-300)
    return xp.where(singular, xp.inf, xp.sqrt(lmax / xp.where(singular, 1.0, lmin)))


__all__ = [
    "ACCUMULATORS",
    "ANGLE_COORDINATES",
    "METRIC_KEYS",
    "POSITION_COORDINATES",
    "SINGULAR_EIGENVALUE_RTOL",
    "MetricParams",
    "accumulate",
    "accumulator_names",
    "actuation_condition",
    "axis_metric_key",
    "axis_unit",
    "evaluation_window",
    "finish",
    "initial_accumulators",
    "metric_keys",
]
