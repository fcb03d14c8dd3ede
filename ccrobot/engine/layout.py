"""Named slots in one flat float vector (the engine's parameter and state vectors).

A compiled function takes few, large inputs: every runtime parameter lives
in one vector ``p`` and the whole closed-loop state in one vector ``s``, so a
call binds two buffers instead of dozens. :class:`Layout` assigns each named
quantity a slice; matrices are stored **column-major** (CasADi's order), so
``layout.sx(vector)[name]`` and ``layout.pack({...})`` agree.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Slot:
    """One quantity: its offset in the vector and its shape ``(rows, cols)``."""

    offset: int
    rows: int
    cols: int

    @property
    def size(self) -> int:
        return self.rows * self.cols

    @property
    def stop(self) -> int:
        return self.offset + self.size


class Layout:
    """An ordered set of named slots (see the module docstring)."""

    def __init__(self, name: str):
        self.name = name
        self.slots: dict[str, Slot] = {}
        self.size = 0

    def add(self, key: str, rows: int, cols: int = 1) -> Slot:
        """Append the slot ``key`` of shape ``(rows, cols)``."""
        if key in self.slots:
            raise ConfigError(f"{self.name}: slot {key!r} defined twice")
        s = Slot(self.size, int(rows), int(cols))
        self.slots[key] = s
        self.size += s.size
        return s

    def __contains__(self, key: str) -> bool:
        return key in self.slots

    def sx(self, vec: Any) -> dict[str, Any]:
        """Views of the SX or MX vector ``vec`` (length :attr:`size`) by slot name."""
        out = {}
        for k, s in self.slots.items():
            part = vec[s.offset : s.stop]
            out[k] = part if s.cols == 1 else ca.reshape(part, s.rows, s.cols)
        return out

    def assemble(self, parts: Mapping[str, ca.SX]) -> ca.SX:
        """The SX vector from expressions for every slot (column-major for matrices)."""
        cols = []
        for k, s in self.slots.items():
            e = parts[k]
            if e.shape != (s.rows, s.cols):
                raise ConfigError(
                    f"{self.name}: slot {k!r} needs shape {(s.rows, s.cols)}, got {e.shape}"
                )
            cols.append(ca.vec(e))
        return ca.vertcat(*cols) if cols else ca.SX(0, 1)

    def pack(self, values: Mapping[str, ArrayLike], out: FloatArray | None = None) -> FloatArray:
        """A numpy vector with ``values`` (other slots zero, or unchanged in ``out``)."""
        vec = np.zeros(self.size) if out is None else out
        for k, v in values.items():
            s = self.slots.get(k)
            if s is None:
                raise ConfigError(
                    f"{self.name}: unknown slot {k!r}; valid: {', '.join(self.slots)}"
                )
            a = np.asarray(v, dtype=float)
            if a.size != s.size:
                raise ConfigError(
                    f"{self.name}: slot {k!r} needs {s.size} values {(s.rows, s.cols)}, got {a.shape}"
                )
            vec[s.offset : s.stop] = (
                a.reshape((s.rows, s.cols)).ravel(order="F") if s.cols > 1 else a.ravel()
            )
        return vec

    def get(self, vec: FloatArray, key: str) -> FloatArray:
        """Slot ``key`` of a numpy vector (a copy, matrices as ``(rows, cols)``)."""
        s = self.slots[key]
        part = np.array(vec[..., s.offset : s.stop])
        return part.reshape(*part.shape[:-1], s.rows, s.cols, order="F") if s.cols > 1 else part

    def view(self, vec: FloatArray, key: str) -> FloatArray:
        """Slot ``key`` of a 1-D numpy vector as a view (vectors only)."""
        s = self.slots[key]
        return vec[s.offset : s.stop]

    def describe(self) -> str:
        """One line per slot: ``name offset (rows, cols)`` (for cache keys and debugging)."""
        return ";".join(f"{k}@{s.offset}:{s.rows}x{s.cols}" for k, s in self.slots.items())


__all__ = ["Layout", "Slot"]
