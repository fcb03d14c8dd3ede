"""A registry of named extensions (controller types, environment kinds) with configuration keys.

One mechanism behind :mod:`ccrobot.control.registry` and
:mod:`ccrobot.sim.registry`: registration with clash checks on the keys,
removal, third-party entry points (loaded once, a broken one skipped with a
warning), lookup with a did-you-mean hint, the union of the keys, and a
version number that changes with every (un)registration (the scenario schema
re-assembles on it).
"""

from __future__ import annotations

import difflib
import sys
from collections.abc import Callable, Mapping
from typing import Any, Generic, TypeVar

from ccrobot.errors import ConfigError
from ccrobot.keys import Key

T = TypeVar("T")


class Registry(Generic[T]):
    """Named items of one class, each with ``keys`` (name → :class:`~ccrobot.keys.Key`).

    Args:
        what: What an item is, for messages (``"controller"``).
        key_name: The configuration key that selects an item (``"controller.type"``).
        item_type: The class every item must be.
        name_of: The item's name.
        entry_point_group: Entry-point group of third-party items.
        shipped: Names that cannot be removed.
        load_shipped: Imports the module that registers the shipped items.
    """

    def __init__(
        self,
        what: str,
        key_name: str,
        item_type: type,
        name_of: Callable[[Any], str],
        entry_point_group: str,
        shipped: tuple[str, ...],
        load_shipped: Callable[[], None],
    ):
        self.what, self.key_name, self.item_type = what, key_name, item_type
        self._name_of, self.group, self.shipped = name_of, entry_point_group, shipped
        self._load_shipped = load_shipped
        self._items: dict[str, T] = {}
        self._version = 0
        self._entry_points_loaded = False

    def register(self, item: T, *, replace: bool = False) -> T:
        """Add ``item`` (``replace=True`` to override a registered one of the same name).

        Raises:
            ConfigError: not an item, the name is taken, or a key clashes with another
                item's key of the same name but a different kind or default.
        """
        if not isinstance(item, self.item_type):
            raise ConfigError(
                f"registering a {self.what} needs a {self.item_type.__name__}, got {type(item).__name__}"
            )
        name = self._name_of(item)
        if name in self._items and not replace:
            raise ConfigError(f"{self.what} {name!r} is already registered")
        for other in self._items.values():
            other_name = self._name_of(other)
            if other_name == name:
                continue
            for k, key in item.keys.items():  # type: ignore[attr-defined]
                o = other.keys.get(k)  # type: ignore[attr-defined]
                if o is not None and (o.kind, o.default) != (key.kind, key.default):
                    raise ConfigError(
                        f"{self.what} {name!r}: key {k!r} clashes with {self.what} {other_name!r} "
                        f"(kind/default {key.kind}/{key.default!r} vs {o.kind}/{o.default!r})"
                    )
        self._items[name] = item
        self._version += 1
        return item

    def unregister(self, name: str) -> None:
        """Remove a registered item (tests; the shipped ones cannot be removed)."""
        if name in self.shipped:
            raise ConfigError(f"the shipped {self.what} {name!r} cannot be unregistered")
        if self._items.pop(name, None) is not None:
            self._version += 1

    def _load_entry_points(self) -> None:
        if self._entry_points_loaded:
            return
        self._entry_points_loaded = True
        from importlib.metadata import entry_points

        for ep in entry_points(group=self.group):
            try:
                item = ep.load()()
                if not isinstance(item, self.item_type):
                    raise TypeError(f"it returned a {type(item).__name__}")
            except Exception as exc:  # a broken plug-in must not break ccrobot
                print(
                    f"warning: {self.what} entry point {ep.name!r} could not be loaded ({exc}); skipped",
                    file=sys.stderr,
                )
                continue
            if self._name_of(item) not in self._items:
                self.register(item)

    def items(self) -> dict[str, T]:
        """Every registered item (shipped, then entry points, then registered at run time)."""
        self._load_shipped()
        self._load_entry_points()
        return dict(self._items)

    def get(self, name: str) -> T:
        """The item ``name``.

        Raises:
            ConfigError: unknown name (with the closest match and the valid names).
        """
        items = self.items()
        item = items.get(name)
        if item is None:
            close = difflib.get_close_matches(str(name), list(items), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(
                f"{self.key_name} = {name!r} is not a registered {self.what}{hint} "
                f"(valid: {', '.join(sorted(items))})"
            )
        return item

    def keys(self) -> dict[str, Key]:
        """The keys of every registered item (the first definition of a shared key wins)."""
        out: dict[str, Key] = {}
        for item in self.items().values():
            for k, key in item.keys.items():  # type: ignore[attr-defined]
                out.setdefault(k, key)
        return out

    def version(self) -> int:
        """Changes whenever an item is (un)registered."""
        self.items()
        return self._version


def check_keys(what: str, name: str, keys: Mapping[str, Key], prefix: str, selector: str) -> None:
    """Every key is ``prefix<name>`` (not the selector key itself) and a :class:`Key`."""
    for k, key in keys.items():
        if not k.startswith(prefix) or k == selector:
            raise ConfigError(
                f"{what} {name!r}: key {k!r} must start with {prefix!r} (and not be {selector})"
            )
        if not isinstance(key, Key):
            raise ConfigError(f"{what} {name!r}: key {k!r} must be a ccrobot.keys.Key")


__all__ = ["Registry", "check_keys"]
