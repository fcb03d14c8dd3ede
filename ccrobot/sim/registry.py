"""Environment registry: one module plus one registration per ``environment.kind``.

An environment kind is an :class:`EnvironmentType`:

* ``keys`` — its ``environment.*`` configuration keys
  (:class:`ccrobot.keys.Key`), assembled into the scenario schema and listed
  by ``ccrobot show`` (two kinds may read the same key if they agree on its
  kind and default);
* ``build`` — ``build(cfg, robot) -> environment``: the resolved
  configuration and the nominal robot give a validated environment with
  ``bind(robot) -> BoundEnvironment`` (:class:`ccrobot.sim.environment.BoundEnvironment`),
  or ``None`` for free space.

The bound environment's :meth:`law_params` is a
:class:`~ccrobot.laws.environment.EnvironmentLaw`: its ``force``,
``potential`` and ``pose`` methods are written against the array namespace,
so the numpy plant evaluates them and the compiled engine traces them — one
definition. The shipped kinds (``none``, ``mass_spring_damper``, ``wall``)
register in :mod:`ccrobot.sim.builtin`. Environments outside the package
register with :func:`register_environment` or through the entry-point group
``ccrobot.environments`` (each entry point is a zero-argument callable that
returns an :class:`EnvironmentType`).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ccrobot.errors import ConfigError
from ccrobot.keys import Key

#: Entry-point group of third-party environments.
ENTRY_POINT_GROUP = "ccrobot.environments"

#: The kinds shipped with ccrobot (cannot be unregistered).
SHIPPED = ("none", "mass_spring_damper", "wall")


@dataclass(frozen=True)
class EnvironmentType:
    """One ``environment.kind``.

    Attributes:
        kind: The ``environment.kind`` value.
        build: ``build(cfg, robot)`` → an environment with ``bind(robot)``, or ``None``.
        keys: Its ``environment.*`` keys.
        description: One line for ``ccrobot show``.
    """

    kind: str
    build: Callable[[Mapping[str, Any], Any], Any]
    keys: Mapping[str, Key] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or not self.kind.isidentifier():
            raise ConfigError(f"environment kind must be an identifier, got {self.kind!r}")
        if not callable(self.build):
            raise ConfigError(f"environment {self.kind!r}: build must be callable")
        for k, key in self.keys.items():
            if not k.startswith("environment.") or k == "environment.kind":
                raise ConfigError(
                    f"environment {self.kind!r}: key {k!r} must start with 'environment.' "
                    "(and not be environment.kind)"
                )
            if not isinstance(key, Key):
                raise ConfigError(
                    f"environment {self.kind!r}: key {k!r} must be a ccrobot.keys.Key"
                )


_REGISTRY: dict[str, EnvironmentType] = {}
_state = {"version": 0, "entry_points": False}


def register_environment(et: EnvironmentType, *, replace: bool = False) -> EnvironmentType:
    """Register ``et`` under ``et.kind`` (``replace=True`` to override a registered one).

    Raises:
        ConfigError: the kind is taken, or a key clashes with another kind's
            key of the same name but a different kind or default.
    """
    if not isinstance(et, EnvironmentType):
        raise ConfigError(f"register_environment needs an EnvironmentType, got {type(et).__name__}")
    if et.kind in _REGISTRY and not replace:
        raise ConfigError(f"environment kind {et.kind!r} is already registered")
    if et.kind in SHIPPED and _REGISTRY.get(et.kind) is not None and replace:
        raise ConfigError(f"the shipped environment {et.kind!r} cannot be replaced")
    for other in _REGISTRY.values():
        if other.kind == et.kind:
            continue
        for k, key in et.keys.items():
            o = other.keys.get(k)
            if o is not None and (o.kind, o.default) != (key.kind, key.default):
                raise ConfigError(
                    f"environment {et.kind!r}: key {k!r} clashes with environment {other.kind!r} "
                    f"(kind/default {key.kind}/{key.default!r} vs {o.kind}/{o.default!r})"
                )
    _REGISTRY[et.kind] = et
    _state["version"] += 1
    return et


def unregister_environment(kind: str) -> None:
    """Remove a registered kind (tests; the shipped kinds cannot be removed)."""
    if kind in SHIPPED:
        raise ConfigError(f"the shipped environment {kind!r} cannot be unregistered")
    if _REGISTRY.pop(kind, None) is not None:
        _state["version"] += 1


def _load_entry_points() -> None:
    if _state["entry_points"]:
        return
    _state["entry_points"] = True
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            et = ep.load()()
        except Exception as exc:  # a broken plug-in must not break ccrobot
            import sys

            print(
                f"warning: environment entry point {ep.name!r} could not be loaded ({exc}); skipped",
                file=sys.stderr,
            )
            continue
        if isinstance(et, EnvironmentType) and et.kind not in _REGISTRY:
            register_environment(et)


def environment_types() -> dict[str, EnvironmentType]:
    """Every registered kind (shipped, then entry points, then registered at run time)."""
    import ccrobot.sim.builtin  # noqa: F401 - registers none, mass_spring_damper, wall

    _load_entry_points()
    return dict(_REGISTRY)


def get_environment_type(kind: str) -> EnvironmentType:
    """The registered :class:`EnvironmentType` of ``kind``.

    Raises:
        ConfigError: no such kind (with the closest registered names).
    """
    types = environment_types()
    et = types.get(kind)
    if et is None:
        close = difflib.get_close_matches(str(kind), list(types), n=2)
        hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
        raise ConfigError(
            f"unknown environment.kind {kind!r}{hint}; registered: {', '.join(types)}"
        )
    return et


def environment_keys() -> dict[str, Key]:
    """The ``environment.*`` keys of every registered kind (each once)."""
    out: dict[str, Key] = {}
    for et in environment_types().values():
        for k, key in et.keys.items():
            out.setdefault(k, key)
    return out


def registry_version() -> int:
    """Changes whenever a kind is registered or removed (the schema re-assembles)."""
    environment_types()
    return int(_state["version"])


__all__ = [
    "ENTRY_POINT_GROUP",
    "EnvironmentType",
    "environment_keys",
    "environment_types",
    "get_environment_type",
    "register_environment",
    "registry_version",
    "unregister_environment",
]
