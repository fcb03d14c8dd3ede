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

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ccrobot.errors import ConfigError
from ccrobot.keys import Key
from ccrobot.plugins import Registry, check_keys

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
        check_keys("environment", self.kind, self.keys, "environment.", "environment.kind")


def _load_shipped() -> None:
    import ccrobot.sim.builtin  # noqa: F401 - registers none, mass_spring_damper, wall


_REGISTRY: Registry[EnvironmentType] = Registry(
    "environment",
    "environment.kind",
    EnvironmentType,
    lambda et: et.kind,
    ENTRY_POINT_GROUP,
    SHIPPED,
    _load_shipped,
)


def register_environment(et: EnvironmentType, *, replace: bool = False) -> EnvironmentType:
    """Register ``et`` under ``et.kind`` (``replace=True`` to override a registered one).

    Raises:
        ConfigError: the kind is taken, or a key clashes with another kind's
            key of the same name but a different kind or default.
    """
    return _REGISTRY.register(et, replace=replace)


def unregister_environment(kind: str) -> None:
    """Remove a registered kind (tests; the shipped kinds cannot be removed)."""
    _REGISTRY.unregister(kind)


def environment_types() -> dict[str, EnvironmentType]:
    """Every registered kind (shipped, then entry points, then registered at run time)."""
    return _REGISTRY.items()


def get_environment_type(kind: str) -> EnvironmentType:
    """The registered :class:`EnvironmentType` of ``kind``.

    Raises:
        ConfigError: no such kind (with the closest registered name).
    """
    return _REGISTRY.get(kind)


def environment_keys() -> dict[str, Key]:
    """The ``environment.*`` keys of every registered kind (each once)."""
    return _REGISTRY.keys()


def registry_version() -> int:
    """Changes whenever a kind is registered or removed (the schema re-assembles)."""
    return _REGISTRY.version()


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
