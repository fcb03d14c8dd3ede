"""Sensor model: per-channel additive bias and seeded Gaussian noise.

Each :class:`~ccrobot.types.Measurement` channel ``c`` is reported as

.. math:: \\tilde y_c = y_c + b_c + \\sigma_c\\, n_c, \\qquad n_c \\sim \\mathcal N(0, I),

with the bias ``b_c`` and standard deviation ``σ_c`` (scalars or one value
per channel entry) from :class:`SensorConfig`. The noise comes from one
``numpy.random.default_rng(seed)`` stream, drawn channel by channel in
:data:`CHANNELS` order, only for channels with a non-zero ``σ``; the stream's
state is part of the plant state, so a saved state replays bit for bit.
The time stamp ``t`` is exact.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ccrobot.errors import ConfigError

FloatArray = NDArray[np.float64]

#: Noisy channels of a Measurement, in RNG draw order.
CHANNELS = ("x", "xdot", "q_a", "qdot_a", "force", "x_env")


def _channel_values(
    values: Any, what: str, nonneg: bool
) -> tuple[tuple[str, float | tuple[float, ...]], ...]:
    if values is None:
        return ()
    items = dict(values).items() if not isinstance(values, tuple) else values
    out = []
    for key, val in items:
        if key not in CHANNELS:
            raise ConfigError(f"{what}: unknown channel {key!r}; valid: {', '.join(CHANNELS)}")
        try:
            a = np.array(val, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"{what}[{key!r}] must be a number or a vector, got {val!r}"
            ) from None
        if a.ndim > 1 or not np.all(np.isfinite(a)):
            raise ConfigError(f"{what}[{key!r}] must be a finite number or vector, got {val!r}")
        if nonneg and np.any(a < 0):
            raise ConfigError(f"{what}[{key!r}] must be >= 0, got {a.tolist()}")
        out.append((key, float(a) if a.ndim == 0 else tuple(float(x) for x in a)))
    return tuple(sorted(out, key=lambda kv: CHANNELS.index(kv[0])))


@dataclass(frozen=True)
class SensorConfig:
    """Noise standard deviation and bias per Measurement channel, and the seed.

    Attributes:
        std: ``{channel: σ}`` with channels from :data:`CHANNELS`; ``σ`` a
            scalar or one value per entry, >= 0 (units of the channel).
        bias: ``{channel: b}``, same shapes.
        seed: Seed of the noise generator (``numpy.random.default_rng``).

    Both mappings are stored as sorted tuples of ``(channel, value)`` pairs so
    the configuration is hashable; read them back with :meth:`std_of` /
    :meth:`bias_of`.
    """

    std: Any = field(default=())
    bias: Any = field(default=())
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "std", _channel_values(self.std, "std", nonneg=True))
        object.__setattr__(self, "bias", _channel_values(self.bias, "bias", nonneg=False))
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or self.seed < 0
        ):
            raise ConfigError(f"seed must be an integer >= 0, got {self.seed!r}")

    def std_of(self, channel: str) -> float | tuple[float, ...]:
        """``σ`` of ``channel`` (0 when not configured)."""
        return dict(self.std).get(channel, 0.0)

    def bias_of(self, channel: str) -> float | tuple[float, ...]:
        """``b`` of ``channel`` (0 when not configured)."""
        return dict(self.bias).get(channel, 0.0)


class Sensors:
    """A :class:`SensorConfig` resolved against channel sizes, with its RNG."""

    def __init__(self, config: SensorConfig | None, sizes: dict[str, int]):
        self.config = config if config is not None else SensorConfig()
        self._std: dict[str, FloatArray] = {}
        self._bias: dict[str, FloatArray] = {}
        for ch in CHANNELS:
            n = sizes[ch]
            for store, val, what in (
                (self._std, self.config.std_of(ch), "std"),
                (self._bias, self.config.bias_of(ch), "bias"),
            ):
                a = np.array(val, dtype=float)
                if a.ndim == 0:
                    a = np.full(n, float(a))
                elif a.shape != (n,):
                    raise ConfigError(
                        f"sensors {what}[{ch!r}] has {a.shape[0]} entries; the channel has {n}"
                    )
                if np.any(a != 0.0):
                    store[ch] = a
        self.rng = np.random.default_rng(self.config.seed)

    @property
    def noisy(self) -> bool:
        """Whether any channel has noise or bias."""
        return bool(self._std or self._bias)

    def reseed(self) -> None:
        """Restart the noise stream from the configured seed."""
        self.rng = np.random.default_rng(self.config.seed)

    def apply(self, channel: str, value: FloatArray) -> FloatArray:
        """``value + b + σ n`` (draws from the stream when ``σ ≠ 0``)."""
        out = value
        s = self._std.get(channel)
        if s is not None:
            out = out + s * self.rng.standard_normal(s.shape[0])
        b = self._bias.get(channel)
        if b is not None:
            out = out + b
        return out

    def get_rng_state(self) -> dict[str, Any]:
        return copy.deepcopy(self.rng.bit_generator.state)

    def set_rng_state(self, state: dict[str, Any]) -> None:
        self.rng.bit_generator.state = copy.deepcopy(state)


__all__ = ["CHANNELS", "SensorConfig", "Sensors"]
