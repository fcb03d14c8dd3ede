"""The desired task trajectory (paper eqs. 41–43 by default), written once.

.. math::

    x_d(t) = c + s(t)\\, a \\odot \\sin(\\omega t + \\phi), \\qquad
    s(t) = 10 u^3 - 15 u^4 + 6 u^5,\\ u = t / T_r \\ (0 \\le t \\le T_r)

per task coordinate, with ``s`` a C2 quintic ramp from 0 (``t ≤ 0``) to 1
(``t ≥ T_r``); ``s ≡ 1`` without ramp (``T_r ≤ 0``). The derivatives are
analytic: ``ẋ_d = ṡ g + s ġ``, ``ẍ_d = s̈ g + 2 ṡ ġ + s g̈`` with
``g = a sin(ω t + φ)``. Validated configurations live in
:mod:`ccrobot.experiments.trajectory`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.laws.params import runtime


@dataclass(frozen=True)
class TrajectoryParams:
    """``c + s(t) a sin(ω t + φ)`` per task coordinate.

    Attributes:
        center: ``c``, shape (n_task,) [m, rad].
        amplitude: ``a``, shape (n_task,) [m, rad].
        omega: ``ω = 2π f``, shape (n_task,) [rad/s].
        phase: ``φ``, shape (n_task,) [rad].
        ramp: Ramp duration ``T_r`` [s] (``≤ 0``: no ramp).
    """

    center: Any = runtime()
    amplitude: Any = runtime()
    omega: Any = runtime()
    phase: Any = runtime()
    ramp: Any = runtime()

    @staticmethod
    def build(
        center: Any, amplitude: Any, frequency_hz: Any, phase: Any, ramp_s: float = 0.0
    ) -> TrajectoryParams:
        """From the frequencies ``f`` [Hz] (``ω = 2π f``)."""
        return TrajectoryParams(
            np.asarray(center, dtype=float),
            np.asarray(amplitude, dtype=float),
            2 * np.pi * np.asarray(frequency_hz, dtype=float),
            np.asarray(phase, dtype=float),
            float(ramp_s),
        )

    @staticmethod
    def template(n: int) -> TrajectoryParams:
        """Zeros of the right shapes for a task of dimension ``n`` (slot layout)."""
        z = np.zeros(n)
        return TrajectoryParams(z, z, z, z, 0.0)


def quintic_ramp(xp: Any, T: Any, t: Any) -> tuple[Any, Any, Any]:
    """``(s, ṡ, s̈)`` of the C2 ramp over ``[0, T]`` at ``t`` (``(1, 0, 0)`` when ``T ≤ 0``)."""
    full = xp.logical_or(T <= 0, t >= T)
    before = t <= 0
    Ts = xp.where(T > 0, T, 1.0)  # keeps the unused branch finite when T ≤ 0
    u = t / Ts
    s_in = 10 * u**3 - 15 * u**4 + 6 * u**5
    ds_in = (30 * u**2 - 60 * u**3 + 30 * u**4) / Ts
    dds_in = (60 * u - 180 * u**2 + 120 * u**3) / Ts**2
    s = xp.where(full, 1.0, xp.where(before, 0.0, s_in))
    ds = xp.where(full, 0.0, xp.where(before, 0.0, ds_in))
    dds = xp.where(full, 0.0, xp.where(before, 0.0, dds_in))
    return s, ds, dds


def desired_trajectory(xp: Any, p: TrajectoryParams, t: Any) -> tuple[Any, Any, Any]:
    """``(x_d, ẋ_d, ẍ_d)`` at time ``t`` [s], each (n_task,)."""
    w = p.omega
    a = p.amplitude
    arg = w * t + p.phase
    sn, cs = xp.sin(arg), xp.cos(arg)
    g = a * sn
    dg = a * w * cs
    ddg = -a * w * w * sn
    s, ds, dds = quintic_ramp(xp, p.ramp, t)
    return p.center + s * g, ds * g + s * dg, dds * g + 2 * ds * dg + s * ddg


__all__ = ["TrajectoryParams", "desired_trajectory", "quintic_ramp"]
