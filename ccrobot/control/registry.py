"""Controller registry: one module plus one registration per ``controller.type``.

A controller type is a :class:`ControllerType`:

* ``keys`` — its ``controller.*`` configuration keys (:class:`ccrobot.keys.Key`),
  assembled into the scenario schema and listed by ``ccrobot show``;
* ``build`` — ``build(ctx) -> Controller`` from a :class:`BuildContext`
  (the resolved configuration, the nominal robot, the command generator,
  the control period and the torque distribution);
* ``stability`` — optional hook ``stability(controller, robot, T, learning) ->
  LinearGains`` for the zero-weight stability analysis of
  :mod:`ccrobot.experiments.stability` (the framework lives there);
* ``task_law`` — optional traceable law (:class:`TaskLaw`): with one, the
  compiled engine runs the controller; without one, a run that asks for the
  compiled engine falls back to numpy with a one-line notice.

The shipped types (``pd``, ``nn``, ``none``) register in
:mod:`ccrobot.control.builtin`. Controllers outside the package register with
:func:`register_controller` or through the entry-point group
``ccrobot.controllers`` (each entry point is a zero-argument callable that
returns a :class:`ControllerType`, loaded the first time the registry is read).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.keys import Key
from ccrobot.plugins import Registry, check_keys
from ccrobot.types import FloatArray

#: Entry-point group of third-party controllers.
ENTRY_POINT_GROUP = "ccrobot.controllers"


@dataclass(frozen=True)
class BuildContext:
    """What a controller builder receives.

    Attributes:
        cfg: The resolved configuration (``cfg["controller.kp"]``).
        robot: The nominal :class:`~ccrobot.model.RobotModel`.
        command: The :class:`~ccrobot.control.base.CommandGenerator` (``x_c`` from
            the trajectory and the impedance filter), or ``None`` for ``none``.
        dt: Control period [s].
        redundancy: The :class:`~ccrobot.control.base.RedundancyConfig`.
    """

    cfg: Mapping[str, Any]
    robot: Any
    command: Any
    dt: float
    redundancy: Any


@dataclass(frozen=True)
class LinearGains:
    """The zero-weight controller linearized about rest: ``u = K_pos e + K_vel ė + K_acc ẍ_c + K_force F``.

    ``learning`` is the NN's first-order weight-update coupling (or ``None``).
    """

    K_pos: FloatArray
    K_vel: FloatArray
    K_acc: FloatArray
    K_force: FloatArray
    learning: Any = None


@dataclass(frozen=True)
class TaskContext:
    """Inputs of a task law at one control tick (numpy arrays or ``SX``).

    Attributes:
        t: Control time [s].
        dt: Control period [s].
        x, xdot: Measured task pose and velocity.
        force: Measured contact wrench.
        xc, xc_dot, xc_ddot: Commanded motion (impedance filter output or ``x_d``).
        q, S, A: Tracked closed configuration, velocity map ``q̇ = S ẋ`` and
            ``A = [J_c; J_t]`` of the nominal model.
        terms: The nominal model's robot terms (:class:`ccrobot.laws.terms.RobotTerms`).
    """

    t: Any
    dt: Any
    x: Any
    xdot: Any
    force: Any
    xc: Any
    xc_dot: Any
    xc_ddot: Any
    q: Any
    S: Any
    A: Any
    terms: Any


class TaskLaw(Protocol):
    """A controller's task-wrench law, traceable by the compiled engine.

    ``params`` is a frozen parameter structure (:mod:`ccrobot.laws.params`);
    ``state`` a dict of arrays (possibly empty) the law maps to its next value.
    """

    #: Logged signals: name -> length (an int, or ``"task"`` for the number of task coordinates).
    signals: Mapping[str, int | str]

    def wrench(
        self, xp: Any, params: Any, state: dict[str, Any], ctx: TaskContext
    ) -> tuple[Any, dict[str, Any], dict[str, Any]]:
        """``(F_task, next state, signals)``."""
        ...


@dataclass(frozen=True)
class ControllerType:
    """One registered ``controller.type`` (see the module docstring).

    Attributes:
        name: The ``controller.type`` value.
        keys: Its ``controller.<name>`` keys.
        build: ``build(ctx) -> Controller``.
        description: One line for ``ccrobot show``.
        stability: Optional zero-weight linearization hook.
        task_law: Optional traceable law (a controller built by ``build`` must then
            expose ``law_params`` and ``law_state()``).
        engine: ``"builtin"`` for the shipped controllers the engine traces itself,
            else ``"law"`` (traced through ``task_law``) or ``"numpy"``.
    """

    name: str
    keys: Mapping[str, Key]
    build: Callable[[BuildContext], Any]
    description: str = ""
    stability: Callable[..., LinearGains] | None = None
    task_law: TaskLaw | None = None
    engine: str = field(default="")

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").isalnum():
            raise ConfigError(f"controller type name {self.name!r} must be a non-empty identifier")
        check_keys("controller", self.name, self.keys, "controller.", "controller.type")
        if not self.engine:
            object.__setattr__(self, "engine", "law" if self.task_law is not None else "numpy")
        if self.engine not in ("builtin", "law", "numpy"):
            raise ConfigError(f"controller {self.name!r}: engine {self.engine!r} is unknown")


def _load_shipped() -> None:
    import ccrobot.control.builtin  # noqa: F401 - registers pd, nn, none


_REGISTRY: Registry[ControllerType] = Registry(
    "controller",
    "controller.type",
    ControllerType,
    lambda ct: ct.name,
    ENTRY_POINT_GROUP,
    ("pd", "nn", "none"),
    _load_shipped,
)


def register_controller(ct: ControllerType, *, replace: bool = False) -> ControllerType:
    """Register ``ct`` under ``ct.name`` (``replace=True`` to override an existing one).

    Raises:
        ConfigError: the name is taken, or a key clashes with another type's
            key of the same name but a different kind or default.
    """
    return _REGISTRY.register(ct, replace=replace)


def unregister_controller(name: str) -> None:
    """Remove a registered type (tests; the shipped types cannot be removed)."""
    _REGISTRY.unregister(name)


def controller_types() -> dict[str, ControllerType]:
    """Every registered controller type (shipped, then entry points, then registered at run time)."""
    return _REGISTRY.items()


def registry_version() -> int:
    """Changes whenever a type is (un)registered (schema caches key on it)."""
    return _REGISTRY.version()


def get_controller_type(name: str) -> ControllerType:
    """The registered type ``name``.

    Raises:
        ConfigError: unknown name (with the closest match and the valid names).
    """
    return _REGISTRY.get(name)


def controller_keys() -> dict[str, Key]:
    """The ``controller.*`` keys of every registered type (the first definition of a shared key wins)."""
    return _REGISTRY.keys()


def zero_gains(n: int) -> LinearGains:
    """The gains of a controller that applies no torque."""
    Z = np.zeros((n, n))
    return LinearGains(Z, Z, Z, Z)


__all__ = [
    "ENTRY_POINT_GROUP",
    "BuildContext",
    "ControllerType",
    "LinearGains",
    "TaskContext",
    "TaskLaw",
    "controller_keys",
    "controller_types",
    "get_controller_type",
    "register_controller",
    "registry_version",
    "unregister_controller",
    "zero_gains",
]
