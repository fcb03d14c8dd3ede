"""Configuration keys: the :class:`Key` record and the value coercions shared by every layer.

A scenario's configuration is one flat mapping ``section.name -> value``
(:mod:`ccrobot.experiments.config` holds the schema). Controllers supply their
own ``controller.*`` keys as :class:`Key` records through their registration
(:mod:`ccrobot.control.registry`), so this leaf module is importable from
``control`` and ``experiments`` alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@dataclass(frozen=True)
class Key:
    """One configuration key.

    Attributes:
        default: Default value (TOML-representable).
        kind: ``float``, ``int``, ``bool``, ``str``, ``vector`` (number or list,
            scalars broadcast), ``matrix`` (number, diagonal list or nested list),
            ``strlist``.
        doc: One-line description with units.
        lo / lo_open / hi: Range of numbers (each element for vectors).
        choices: Valid strings (``str``/``strlist``).
        spd: For matrices: ``"pd"`` positive definite, ``"psd"`` positive semidefinite.
    """

    default: Any
    kind: str
    doc: str
    lo: float | None = None
    lo_open: bool = False
    hi: float | None = None
    choices: tuple[str, ...] | None = None
    spd: str | None = None

    def valid_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        parts = []
        if self.lo is not None:
            parts.append(("> " if self.lo_open else ">= ") + f"{self.lo:g}")
        if self.hi is not None:
            parts.append(f"<= {self.hi:g}")
        rng = " and ".join(parts) if parts else "any finite value"
        if self.kind == "vector":
            return f"a number or list of numbers, each {rng}"
        if self.kind == "matrix":
            what = {"pd": "positive definite", "psd": "positive semidefinite"}.get(
                self.spd or "", ""
            )
            return f"a number, a diagonal list or a symmetric {what} matrix (nested list)".replace(
                "  ", " "
            )
        if self.kind == "int":
            return f"an integer {rng}"
        if self.kind == "str":
            return "a string"
        return f"a number {rng}"


def vector(value: Any, n: int, key: str) -> np.ndarray:
    """Broadcast a ``vector`` key to length ``n``."""
    if isinstance(value, list):
        if len(value) != n:
            raise ConfigError(
                f"{key} = {value} must have {n} entries (one per axis/actuator) or be a single number"
            )
        return np.array(value, dtype=float)
    return np.full(n, float(value))


def matrix(value: Any, n: int, key: str, spd: str | None = None) -> np.ndarray:
    """Broadcast a ``matrix`` key to an n×n symmetric matrix and check definiteness."""
    if _is_number(value):
        M = float(value) * np.eye(n)
    elif value and not isinstance(value[0], list):
        if len(value) != n:
            raise ConfigError(f"{key} = {value}: a diagonal needs {n} entries")
        M = np.diag(np.asarray(value, dtype=float))
    else:
        M = np.asarray(value, dtype=float)
        if M.shape != (n, n):
            raise ConfigError(f"{key}: matrix must be {n}x{n}, got {M.shape}")
        if not np.allclose(M, M.T, rtol=0, atol=1e-12 * max(1.0, float(np.max(np.abs(M))))):
            raise ConfigError(f"{key} = {value} must be symmetric")
    if spd:
        eig = np.linalg.eigvalsh(0.5 * (M + M.T))
        if spd == "pd" and eig[0] <= 0:
            raise ConfigError(
                f"{key} = {value} must be positive definite (eigenvalues {np.round(eig, 9).tolist()})"
            )
        if spd == "psd" and eig[0] < -1e-12 * max(1.0, float(eig[-1])):
            raise ConfigError(
                f"{key} = {value} must be positive semidefinite (eigenvalues {np.round(eig, 9).tolist()})"
            )
    return M


__all__ = ["Key", "matrix", "vector"]
