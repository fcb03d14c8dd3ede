"""Tests of ccrobot/laws/params.py: runtime values, structural keys and runtime substitution, nested too."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.laws.params import (
    field_kind,
    nested,
    runtime,
    runtime_values,
    structural,
    structural_key,
    with_runtime,
)


@dataclass(frozen=True)
class Inner:
    gain: Any = runtime()
    matrix: Any = runtime()
    mode: str = structural(default="a")


@dataclass(frozen=True)
class Outer:
    scale: Any = runtime()
    vector: Any = runtime()
    inner: Inner = nested()
    other: Inner = nested()
    index: tuple[int, ...] = structural(default=(0, 2))


@dataclass(frozen=True)
class Validated:
    positive: Any = runtime()

    def __post_init__(self) -> None:
        if not self.positive > 0:
            raise ConfigError(f"positive={self.positive} must be > 0")


def example() -> Outer:
    return Outer(
        scale=2.5,
        vector=np.array([1.0, 2.0, 3.0]),
        inner=Inner(0.5, np.arange(6.0).reshape(2, 3), "b"),
        other=Inner(np.array([7.0]), np.eye(2)),
    )


def test_runtime_values_shapes_and_nested_names():
    vals = runtime_values(example())
    assert list(vals) == [
        "scale",
        "vector",
        "inner.gain",
        "inner.matrix",
        "other.gain",
        "other.matrix",
    ]
    np.testing.assert_array_equal(vals["scale"], [[2.5]])
    np.testing.assert_array_equal(vals["vector"], [[1.0], [2.0], [3.0]])
    np.testing.assert_array_equal(vals["inner.gain"], [[0.5]])
    np.testing.assert_array_equal(vals["inner.matrix"], np.arange(6.0).reshape(2, 3))
    np.testing.assert_array_equal(vals["other.gain"], [[7.0]])
    for v in vals.values():
        assert v.ndim == 2 and v.dtype == np.float64
    assert not any("mode" in k or "index" in k for k in vals)  # structural fields are not inputs
    assert list(runtime_values(example(), prefix="plant.")) == ["plant." + k for k in vals]


def test_runtime_values_refuses_bad_fields_and_objects():
    @dataclass(frozen=True)
    class Plain:
        x: float = 1.0

    @dataclass(frozen=True)
    class Cube:
        t: Any = runtime()

    with pytest.raises(ConfigError, match="neither runtime"):
        runtime_values(Plain())
    with pytest.raises(ConfigError, match="at most 2-D"):
        runtime_values(Cube(np.zeros((2, 2, 2))))
    for bad in ({"a": 1.0}, Outer):
        with pytest.raises(ConfigError, match="dataclass instance"):
            runtime_values(bad)
        with pytest.raises(ConfigError, match="dataclass instance"):
            structural_key(bad)
    assert field_kind(dataclasses.fields(Outer)[0]) == "runtime"
    assert field_kind(dataclasses.fields(Outer)[2]) == "nested"
    assert field_kind(dataclasses.fields(Outer)[4]) == "structural"
    with pytest.raises(ConfigError):
        field_kind(dataclasses.fields(Plain)[0])


def test_structural_key():
    base = example()
    key = structural_key(base)
    assert key.startswith("Outer ")
    assert "index=(0, 2)" in key and "mode='b'" in key and "mode='a'" in key
    assert "vector:(3,)" in key and "scale:()" in key and "matrix:(2, 3)" in key
    # runtime values do not change the key ...
    same = dataclasses.replace(
        base, scale=-1.0, inner=dataclasses.replace(base.inner, matrix=np.ones((2, 3)))
    )
    assert structural_key(same) == key
    # ... structural values and runtime shapes do, at every level
    for changed in (
        dataclasses.replace(base, index=(0, 1)),
        dataclasses.replace(base, inner=dataclasses.replace(base.inner, mode="c")),
        dataclasses.replace(base, vector=np.zeros(4)),
        dataclasses.replace(base, other=dataclasses.replace(base.other, matrix=np.eye(3))),
    ):
        assert structural_key(changed) != key
    # the two nested structures are told apart by their field names
    swapped = dataclasses.replace(base, inner=base.other, other=base.inner)
    assert structural_key(swapped) != key


def test_with_runtime_substitutes_every_runtime_field_and_keeps_the_rest():
    base = example()
    vals = runtime_values(base)
    seen = {}

    def convert(value, shape):
        seen[id(value)] = shape
        return ("converted", shape, np.asarray(value).sum())

    new = with_runtime(base, vals, convert)
    assert type(new) is Outer and type(new.inner) is Inner and type(new.other) is Inner
    assert new.scale == ("converted", (), 2.5)
    assert new.vector == ("converted", (3,), 6.0)
    assert new.inner.gain == ("converted", (), 0.5)
    assert new.inner.matrix == ("converted", (2, 3), 15.0)
    assert new.other.gain == ("converted", (1,), 7.0)
    assert new.other.matrix == ("converted", (2, 2), 2.0)
    assert (new.index, new.inner.mode, new.other.mode) == ((0, 2), "b", "a")
    assert len(seen) == len(vals)
    # the original is untouched; a missing value is an error
    assert base.scale == 2.5
    with pytest.raises(KeyError):
        with_runtime(base, {k: v for k, v in vals.items() if k != "other.gain"}, convert)


def test_with_runtime_round_trip_and_no_validation():
    base = example()
    back = with_runtime(base, runtime_values(base), lambda v, shape: np.reshape(v, shape))
    for a, b in zip(
        (base.scale, base.vector, base.inner.gain, base.inner.matrix, base.other.gain),
        (back.scale, back.vector, back.inner.gain, back.inner.matrix, back.other.gain),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
        assert np.shape(a) == np.shape(b)
    assert structural_key(back) == structural_key(base)
    # symbols (here: a string) bypass __post_init__ validation
    v = with_runtime(Validated(1.0), {"positive": None}, lambda _v, _s: "symbol")
    assert v.positive == "symbol"
    with pytest.raises(ConfigError):
        Validated(-1.0)
