"""Tracking metrics and the actuation condition number, written once.

Per control tick in the evaluation window ``[t0, t1]`` (``metrics.eval_start``,
``metrics.eval_end``), :func:`accumulate` adds the squared errors to running
sums; :func:`finish` turns them into the metrics of ``metrics.json``:

* ``rms_position_error_m`` = RMS of ``‖p − p_c‖`` over the position axes present
  (``x y z``; ``x y`` on a planar robot) and
  ``max_position_error_m`` its maximum; ``rms_position_error_desired_m``
  against ``x_d``; null without a position coordinate (an ankle's ``roll pitch``);
* ``rms_orientation_error_rad`` = RMS of ``‖a − a_c‖`` over the angle axes present
  (``roll pitch yaw``; ``ψ − ψ_c`` on a planar robot; and ``…_desired_rad``
  against ``a_d``), null without an angle coordinate;
* ``rms_force_error_N`` and ``mean_force_N`` on the first force-controlled
  axis (true contact force against ``F_d``), null without one.

The numpy runner feeds its log rows through :func:`accumulate`; the compiled
engine traces it into its tick and keeps the sums in its state.

:func:`actuation_condition` is the condition number of the actuation map
``J`` (angle columns divided by a characteristic length, as
``RobotModel.singularity_measure``) from the closed-form eigenvalues of
``JᵀJ`` (1 to 3 task coordinates).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ccrobot.laws.params import runtime, structural

#: Task coordinates that are positions [m] and angles [rad].
POSITION_COORDINATES = ("x", "y", "z")
ANGLE_COORDINATES = ("roll", "pitch", "yaw")

#: Accumulator names (the engine's state slots are ``m_<name>``).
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


@dataclass(frozen=True)
class MetricParams:
    """What the metrics measure.

    Attributes:
        window: ``[t0, t1]`` [s].
        fd: Desired force on the first force axis [N] (0 without one).
        position_axes: Task indices of the position coordinates ``x y z`` present.
        angle_axes: Task indices of the angle coordinates ``roll pitch yaw`` present.
        force_axis: First force-controlled task axis (-1: none).
    """

    window: Any = runtime()
    fd: Any = runtime()
    position_axes: tuple[int, ...] = structural()
    angle_axes: tuple[int, ...] = structural(default=())
    force_axis: int = structural(default=-1)

    @staticmethod
    def for_task(
        coordinates: Sequence[str], force_axes: Sequence[int], window: Any, fd: float
    ) -> MetricParams:
        """The axes from the task coordinates (positions ``x y z``, angles ``roll pitch yaw``)
        and the first force axis."""
        coords = list(coordinates)
        return MetricParams(
            window=window,
            fd=fd,
            position_axes=tuple(i for i, c in enumerate(coords) if c in POSITION_COORDINATES),
            angle_axes=angle_axes(coords),
            force_axis=force_axes[0] if force_axes else -1,
        )


def angle_axes(coordinates: Sequence[str]) -> tuple[int, ...]:
    """Task indices of the angle coordinates (``roll pitch yaw``) among ``coordinates``."""
    return tuple(i for i, c in enumerate(coordinates) if c in ANGLE_COORDINATES)


def evaluation_window(
    start: float, end: float, duration: float, t_last: float | None
) -> list[float]:
    """``[t0, t1]``: ``end = 0`` means the duration; a start after the last sample means 0."""
    t0 = float(start)
    t1 = float(end) or float(duration)
    if t_last is not None and t0 >= t_last:
        t0 = 0.0
    return [t0, t1]


def initial_accumulators() -> dict[str, float]:
    return dict.fromkeys(ACCUMULATORS, 0.0)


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
    """The sums after one tick (``counted``: the tick produced a logged row)."""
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
    if ang:
        # squared norms summed directly: one angle (yaw) gives exactly (ψ − ψ_c)²
        ey2 = xp.sumsq(xp.take(x, ang) - xp.take(xc, ang))
        eyd2 = xp.sumsq(xp.take(x, ang) - xp.take(xd, ang))
    else:
        ey2 = eyd2 = 0.0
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
    out = {k: xp.where(inwin, acc[k] + v, acc[k]) for k, v in terms.items()}
    out["epmax"] = xp.where(inwin, xp.maximum(acc["epmax"], ep), acc["epmax"])
    return out


def finish(p: MetricParams, acc: dict[str, float]) -> dict[str, float | None]:
    """Metric values from the sums (null where undefined)."""
    m = float(acc["n"])
    if m <= 0:
        return dict.fromkeys(METRIC_KEYS)
    out: dict[str, float | None] = {}
    if p.position_axes:
        out["rms_position_error_m"] = math.sqrt(float(acc["ep2"]) / m)
        out["max_position_error_m"] = float(acc["epmax"])
        out["rms_position_error_desired_m"] = math.sqrt(float(acc["ed2"]) / m)
    else:
        out["rms_position_error_m"] = out["max_position_error_m"] = None
        out["rms_position_error_desired_m"] = None
    if p.angle_axes:
        out["rms_orientation_error_rad"] = math.sqrt(float(acc["ey2"]) / m)
        out["rms_orientation_error_desired_rad"] = math.sqrt(float(acc["eyd2"]) / m)
    else:
        out["rms_orientation_error_rad"] = out["rms_orientation_error_desired_rad"] = None
    if p.force_axis >= 0:
        out["rms_force_error_N"] = math.sqrt(float(acc["ef2"]) / m)
        out["mean_force_N"] = float(acc["f"]) / m
    else:
        out["rms_force_error_N"] = out["mean_force_N"] = None
    return out


#: Relative size of ``λ_min(JᵀJ)`` below which the actuation map counts as singular (cond > 1e7).
SINGULAR_EIGENVALUE_RTOL = 1e-14


def _det2(a: Any, b: Any, c: Any, d: Any) -> Any:
    return a * d - b * c


def actuation_condition(xp: Any, J: Any, angle_columns: Sequence[int], char_length: Any) -> Any:
    """``σ_max/σ_min`` of ``J`` (n_act, n_task ≤ 3) with the angle columns divided by ``char_length``.

    ``angle_columns``: the task indices of the angle coordinates (:func:`angle_axes`),
    whose columns [rad/rad] are divided by the characteristic length [m] so every
    column is in rad/m (the yaw column of a planar robot; roll and pitch of an ankle).

    From the eigenvalues of ``G = JᵀJ``: the largest (and, for 3 coordinates, the
    middle one) in closed form, the smallest as ``det G / (λ_max λ_mid)`` with
    ``det G`` by the Cauchy–Binet formula (sum of the squared maximal minors of
    ``J``), which keeps its relative accuracy near ``ε cond²`` instead of the
    ``ε cond⁴`` of the closed-form smallest root. ``inf`` when
    ``λ_min ≤`` :data:`SINGULAR_EIGENVALUE_RTOL` ``λ_max`` (cond above 1e7).
    """
    n_act, nt = J.shape
    cols = [J[:, i] for i in range(nt)]
    for i in angle_columns:
        cols[i] = cols[i] / char_length
    Js = xp.hstack(cols)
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
        raise ValueError(f"actuation_condition supports 1 to 3 task coordinates, got {nt}")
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
    "actuation_condition",
    "angle_axes",
    "evaluation_window",
    "finish",
    "initial_accumulators",
]
