"""Law parameters: one frozen structure per law, each field structural or runtime.

A law's parameters are a frozen dataclass whose fields are declared with
:func:`runtime` or :func:`structural`:

* **structural** fields change the code a law generates (a mode, an index
  list, the number of hidden neurons): they are part of the compiled
  engine's cache key and plain Python values inside the law;
* **runtime** fields are numbers (scalars, vectors, matrices): the compiled
  engine passes them as inputs, so a sweep changes them without
  recompiling; inside a traced law they are ``SX`` symbols.

The structure is built once from the scenario configuration (in
``experiments``) and consumed by both engines: the numpy engine calls the
law with the structure itself; the compiled engine lays its runtime fields
out in the parameter vector (:func:`runtime_values`) and calls the law with
:func:`with_runtime` (the same structure, runtime fields replaced by views
of the symbolic parameter vector).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import numpy as np

from ccrobot.errors import ConfigError

_KIND = "ccrobot_kind"

P = TypeVar("P")


def runtime(**kwargs: Any) -> Any:
    """A runtime field: a number, vector or matrix the compiled engine takes as an input."""
    return dataclasses.field(metadata={_KIND: "runtime"}, **kwargs)


def structural(**kwargs: Any) -> Any:
    """A structural field: part of the generated code and of its cache key."""
    return dataclasses.field(metadata={_KIND: "structural"}, **kwargs)


def nested(**kwargs: Any) -> Any:
    """A field holding another law's parameter structure (its fields keep their kinds)."""
    return dataclasses.field(metadata={_KIND: "nested"}, **kwargs)


def field_kind(f: dataclasses.Field) -> str:
    """``"runtime"`` or ``"structural"`` (a field declared with neither is an error)."""
    kind = f.metadata.get(_KIND)
    if kind is None:
        raise ConfigError(f"parameter field {f.name!r} is neither runtime() nor structural()")
    return str(kind)


def _check(params: Any) -> None:
    if not (dataclasses.is_dataclass(params) and not isinstance(params, type)):
        raise ConfigError(
            f"law parameters must be a dataclass instance, got {type(params).__name__}"
        )


def runtime_values(params: Any, prefix: str = "") -> dict[str, np.ndarray]:
    """Runtime fields as 2-D float arrays ``(rows, cols)`` (scalars ``(1, 1)``, vectors ``(n, 1)``).

    Keys are field names; fields of nested structures are ``outer.inner``.
    """
    _check(params)
    out: dict[str, np.ndarray] = {}
    for f in dataclasses.fields(params):
        kind = field_kind(f)
        if kind == "nested":
            out.update(runtime_values(getattr(params, f.name), f"{prefix}{f.name}."))
            continue
        if kind != "runtime":
            continue
        a = np.asarray(getattr(params, f.name), dtype=float)
        if a.ndim == 0:
            a = a.reshape(1, 1)
        elif a.ndim == 1:
            a = a.reshape(-1, 1)
        elif a.ndim != 2:
            raise ConfigError(f"runtime field {f.name!r} must be at most 2-D, got shape {a.shape}")
        out[prefix + f.name] = a
    return out


def structural_key(params: Any) -> str:
    """Text of the structural fields (and the runtime fields' shapes): the cache-key part."""
    _check(params)
    parts = [type(params).__qualname__]
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        if field_kind(f) == "nested":
            parts.append(f"{f.name}=[{structural_key(v)}]")
        elif field_kind(f) == "structural":
            parts.append(f"{f.name}={v!r}")
        else:
            parts.append(f"{f.name}:{np.shape(v)}")
    return " ".join(parts)


def with_runtime(
    params: P, values: Mapping[str, Any], convert: Callable[[Any, tuple], Any], prefix: str = ""
) -> P:
    """A copy of ``params`` with each runtime field ``name`` replaced by ``convert(values[name], shape)``.

    ``shape`` is the field's numeric shape (``()`` scalar, ``(n,)`` vector,
    ``(n, m)`` matrix). The copy bypasses ``__post_init__`` validation (the
    values may be symbols); structural fields are kept as they are.
    """
    _check(params)
    new = object.__new__(type(params))
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        kind = field_kind(f)
        if kind == "nested":
            v = with_runtime(v, values, convert, f"{prefix}{f.name}.")
        elif kind == "runtime":
            v = convert(values[prefix + f.name], np.shape(v))
        object.__setattr__(new, f.name, v)
    return new


__all__ = [
    "field_kind",
    "nested",
    "runtime",
    "runtime_values",
    "structural",
    "structural_key",
    "with_runtime",
]
