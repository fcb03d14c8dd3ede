"""The registry behind controller types and environment kinds (ccrobot.plugins)."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from ccrobot.errors import ConfigError
from ccrobot.keys import Key
from ccrobot.plugins import Registry


@dataclass(frozen=True)
class Item:
    name: str
    keys: dict = field(default_factory=dict)


class _EP:
    def __init__(self, name, fn):
        self.name, self._fn = name, fn

    def load(self):
        return self._fn


def _registry(shipped=("a",)):
    reg: Registry[Item] = Registry(
        "widget", "widget.kind", Item, lambda i: i.name, "g", shipped, lambda: None
    )
    reg.register(Item("a", {"widget.k": Key(1.0, "float", "k")}))
    return reg


def test_register_get_keys_version_and_errors():
    reg = _registry()
    v = reg.version()
    reg.register(Item("b", {"widget.k": Key(1.0, "float", "same key, same default")}))
    assert reg.version() == v + 1 and set(reg.items()) == {"a", "b"}
    assert list(reg.keys()) == ["widget.k"]
    with pytest.raises(ConfigError, match="clashes with widget 'a'"):
        reg.register(Item("c", {"widget.k": Key(2.0, "float", "other default")}))
    with pytest.raises(ConfigError, match="already registered"):
        reg.register(Item("b"))
    with pytest.raises(ConfigError, match="did you mean 'b'"):
        reg.get("bb")
    with pytest.raises(ConfigError, match="shipped"):
        reg.unregister("a")
    with pytest.raises(ConfigError, match="needs a Item"):
        reg.register("not an item")  # type: ignore[arg-type]
    reg.unregister("b")
    assert set(reg.items()) == {"a"}


def test_entry_points_load_once_and_a_broken_one_is_skipped(monkeypatch, capsys):
    import importlib.metadata

    eps = [
        _EP("good", lambda: Item("good")),
        _EP("broken", lambda: 1 / 0),
        _EP("wrong_type", lambda: "text"),
    ]
    calls = []

    def fake(group):
        calls.append(group)
        return eps

    monkeypatch.setattr(importlib.metadata, "entry_points", fake)
    reg = _registry()
    assert set(reg.items()) == {"a", "good"}
    assert set(reg.items()) == {"a", "good"} and calls == ["g"]  # loaded once
    err = capsys.readouterr().err
    assert "'broken' could not be loaded" in err and "'wrong_type' could not be loaded" in err
