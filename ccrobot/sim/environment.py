"""Environments the end-effector touches: an attached mass-spring-damper and a wall.

Sign convention (used everywhere in ccrobot)
--------------------------------------------
``F`` is the wrench the **end-effector exerts on the environment**, in task
coordinates (``(f_x, f_y, m_ψ)`` [N, N, N m] on a planar robot, ``(f_x, f_y, f_z)``
[N] on the Delta). The robot feels ``-F``: its
tree dynamics carry the generalized force ``-J_tᵀ F`` (paper eq. 6 with the
environment's reaction), so the task-space balance reads

.. math:: \\bar M \\ddot x + \\bar h = J^T \\tau_{net} - F .

Pushing into a spring environment gives ``F = K_e δ`` with ``δ > 0``.

Environments
------------
:class:`MassSpringDamper` is paper eq. (1),

.. math:: F = M_e \\ddot\\delta + B_e \\dot\\delta + K_e \\delta,
          \\qquad \\delta = x - x_{env},

with ``x_env`` the environment's rest pose (default: the robot's home pose)
and the angle components of ``δ`` (roll, pitch, yaw) wrapped to ``[-π, π)``.
*Attached* (the paper's contact condition, eq. 7) means the contact point moves with the task frame,
so ``δ̇ = ẋ``, ``δ̈ = ẍ`` and the environment mass adds to the robot's
inertia exactly: the plant puts ``J_tᵀ M_e J_t`` into its mass matrix.
A detached environment (``attached=False``) is inert: it rests at
``x_env``, exerts no force and stores no energy (useful to hand a controller
an environment pose in free space); free-space → contact transitions are
modelled with :class:`Wall`.

:class:`Wall` is a massless unilateral half-space bounded by a plane (a line
for a task with two position axes), in the task's position axes (any of
``x y z`` present), with unit outward normal ``n`` (pointing from the wall
into free space) and surface ``n·p = offset``: a wall in front of a planar
robot, a floor ``n = (0, 0, 1)`` under the Delta. With the penetration
``d = offset − n·p`` of the task point ``p`` (Kelvin–Voigt contact, clamped
so the wall never pulls):

.. math:: f = \\max(0,\\; k d + b \\dot d)\\ \\text{if}\\ d > 0\\ \\text{else}\\ 0,
          \\qquad F = -f\\, n\\ (\\text{no moment}),

i.e. ``F`` points into the wall and the robot is pushed out along ``+n``.
Its potential ``½ k d²`` (``d > 0``) counts in the plant's energy; the
dissipated power ``(f − k d) ḋ ≥ 0`` (``d > 0``) is reported for energy
balances.

Both classes are frozen, validated configurations. :meth:`bind` resolves
them against a robot (task dimension, home pose) into a
:class:`BoundEnvironment`, whose law parameters the plant evaluates with the
law of :mod:`ccrobot.laws.environment` (the formulas above, written once).
Other environment models register in :mod:`ccrobot.sim.registry`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError
from ccrobot.laws.environment import EnvironmentLaw, EnvironmentParams
from ccrobot.laws.metrics import ANGLE_COORDINATES, POSITION_COORDINATES
from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

#: Relative eigenvalue tolerance of the positive-semidefinite checks.
PSD_RTOL = 1e-12

_Nested = float | tuple[float, ...] | tuple[tuple[float, ...], ...]


def _matrix_field(value: ArrayLike, name: str) -> _Nested:
    """Validate a scalar / diagonal / symmetric PSD matrix; return it as nested tuples."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            f"{name} must be a number, a diagonal vector or a square matrix, got {value!r}"
        ) from None
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{name} must be finite, got {a.tolist()}")
    if a.ndim == 0:
        if a < 0:
            raise ConfigError(f"{name}={float(a)} must be >= 0 (positive semidefinite)")
        return float(a)
    if a.ndim == 1:
        if np.any(a < 0):
            raise ConfigError(f"{name} diagonal {a.tolist()} must be >= 0 (positive semidefinite)")
        return tuple(float(x) for x in a)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ConfigError(
            f"{name} must be a scalar, a vector or a square matrix, got shape {a.shape}"
        )
    scale = max(float(np.max(np.abs(a))), 1e-300)
    if np.max(np.abs(a - a.T)) > 1e-12 * scale:
        raise ConfigError(f"{name} must be symmetric, got {a.tolist()}")
    w = np.linalg.eigvalsh(0.5 * (a + a.T))
    if w[0] < -PSD_RTOL * scale:
        raise ConfigError(f"{name} must be positive semidefinite, smallest eigenvalue {w[0]:.3g}")
    return tuple(tuple(float(x) for x in row) for row in a)


def _as_matrix(value: _Nested, n: int, name: str) -> FloatArray:
    a = np.array(value, dtype=float)
    if a.ndim == 0:
        return float(a) * np.eye(n)
    if a.ndim == 1:
        if a.shape != (n,):
            raise ConfigError(
                f"{name} diagonal must have {n} entries (one per task coordinate), got {a.shape[0]}"
            )
        return np.diag(a)
    if a.shape != (n, n):
        raise ConfigError(f"{name} must be {n}x{n} (task coordinates), got {a.shape}")
    return 0.5 * (a + a.T)


class BoundEnvironment(Protocol):
    """An environment resolved against a robot: what :class:`~ccrobot.sim.Plant` takes.

    The environment's wrench, stored energy and reported pose are a law
    (:class:`~ccrobot.laws.environment.EnvironmentLaw`) that both engines
    evaluate; the bound environment supplies that law's parameters and the
    numbers the plant needs before it runs.

    Attributes:
        mass: Attached task-space mass ``M_e``, shape (n_task, n_task), or
            ``None`` when the environment adds no inertia.
    """

    mass: FloatArray | None

    def law_params(self) -> EnvironmentLaw:
        """The law's parameter structure (its ``Me`` is ``mass`` or zeros)."""
        ...

    def linearization(self) -> tuple[FloatArray, FloatArray]:
        """Worst-case task stiffness and damping ``(K, D)`` (step-size selection, stability analysis)."""
        ...


def environment_law_params(robot: RobotModel, **values: object) -> EnvironmentParams:
    """:class:`~ccrobot.laws.environment.EnvironmentParams` for ``robot`` (zeros: no environment).

    Keyword arguments override fields (``Be=..., wall=1.0``).
    """
    nt = robot.n_task
    z = np.zeros((nt, nt))
    home = np.array(robot.home_pose, dtype=float)
    vals: dict[str, object] = dict(
        Me=z,
        Be=z,
        Ke=z,
        rest=home,
        wall_normal=np.zeros(nt),
        wall_stiffness=0.0,
        wall_damping=0.0,
        wall_offset=0.0,
        wall=0.0,
        pose_default=home,
    )
    vals.update(values)
    angles = tuple(i for i, c in enumerate(robot.task_coordinates) if c in ANGLE_COORDINATES)
    return EnvironmentParams(**vals, angle_indices=angles)  # type: ignore[arg-type]


@dataclass(frozen=True)
class MassSpringDamper:
    """Paper eq. (1): ``F = M_e δ̈ + B_e δ̇ + K_e δ`` with ``δ = x − x_env``.

    Every matrix may be given as a scalar (times identity), a diagonal vector
    or a full symmetric matrix, shape (n_task, n_task); each must be positive
    semidefinite. ``Me = 0`` gives a massless spring-damper.

    Attributes:
        Me: Environment mass [kg, kg m²].
        Be: Environment damping [N s/m, N m s/rad].
        Ke: Environment stiffness [N/m, N m/rad].
        rest_pose: Rest pose ``x_env``, shape (n_task,) [m, rad]; ``None``
            means the robot's home pose.
        attached: The contact point moves with the task frame (paper eq. 7);
            ``False`` makes the environment inert (no force, no energy).
    """

    Me: _Nested = 0.0
    Be: _Nested = 0.0
    Ke: _Nested = 0.0
    rest_pose: tuple[float, ...] | None = None
    attached: bool = True

    def __post_init__(self) -> None:
        for name in ("Me", "Be", "Ke"):
            object.__setattr__(self, name, _matrix_field(getattr(self, name), name))
        if self.rest_pose is not None:
            r = np.asarray(self.rest_pose, dtype=float)
            if r.ndim != 1 or not np.all(np.isfinite(r)):
                raise ConfigError(
                    f"rest_pose must be a finite task pose vector, got {self.rest_pose!r}"
                )
            object.__setattr__(self, "rest_pose", tuple(float(x) for x in r))
        if not isinstance(self.attached, bool):
            raise ConfigError(f"attached must be True or False, got {self.attached!r}")

    @classmethod
    def paper(cls, **overrides: object) -> MassSpringDamper:
        """The paper's environment, eq. (44): ``Me = 0.5 I``, ``Be = I``, ``Ke = 10 I``."""
        kw: dict[str, object] = {"Me": 0.5, "Be": 1.0, "Ke": 10.0}
        kw.update(overrides)
        return cls(**kw)  # type: ignore[arg-type]

    def bind(self, robot: RobotModel) -> BoundMassSpringDamper:
        """Resolve against ``robot`` (task dimension and default rest pose)."""
        return BoundMassSpringDamper(self, robot)


class BoundMassSpringDamper:
    """:class:`MassSpringDamper` resolved against a robot (see :class:`BoundEnvironment`)."""

    def __init__(self, cfg: MassSpringDamper, robot: RobotModel):
        n = robot.n_task
        self.config = cfg
        self.n_task = n
        self._robot = robot
        Me = _as_matrix(cfg.Me, n, "Me")
        self.Be = _as_matrix(cfg.Be, n, "Be")
        self.Ke = _as_matrix(cfg.Ke, n, "Ke")
        if cfg.rest_pose is None:
            self.rest_pose = np.array(robot.home_pose, dtype=float)
        else:
            self.rest_pose = np.array(cfg.rest_pose, dtype=float)
            if self.rest_pose.shape != (n,):
                raise ConfigError(
                    f"rest_pose must have {n} entries {robot.task_coordinates}, got {self.rest_pose.shape[0]}"
                )
        self.attached = cfg.attached
        self.mass: FloatArray | None = Me if (cfg.attached and np.any(Me != 0.0)) else None

    def law_params(self) -> EnvironmentParams:
        """Spring-damper parameters; a detached environment keeps only its rest pose."""
        rest = self.rest_pose.copy()
        if not self.attached:
            return environment_law_params(self._robot, rest=rest, pose_default=rest)
        Me = self.mass if self.mass is not None else np.zeros((self.n_task, self.n_task))
        return environment_law_params(
            self._robot,
            Me=np.array(Me),
            Be=self.Be.copy(),
            Ke=self.Ke.copy(),
            rest=rest,
            pose_default=rest.copy(),
        )

    def linearization(self) -> tuple[FloatArray, FloatArray]:
        if not self.attached:
            return np.zeros((self.n_task, self.n_task)), np.zeros((self.n_task, self.n_task))
        return self.Ke.copy(), self.Be.copy()


def position_axes(robot: RobotModel) -> tuple[str, ...]:
    """The position coordinates of the robot's task (``x y z`` present, in task order)."""
    return tuple(c for c in robot.task_coordinates if c in POSITION_COORDINATES)


def wall_normal_in_task(
    normal: ArrayLike, robot: RobotModel, name: str = "normal", normalize: bool = True
) -> FloatArray:
    """A wall normal as a unit vector in task coordinates, shape (n_task,).

    ``normal`` has one entry per position axis present (in task order: ``(x, y)`` on
    a planar robot, ``(x, y, z)`` on the Delta, ``(x, z)`` on a vertical five-bar) or
    three entries in world axes ``(x, y, z)`` whose components along the position
    axes the task lacks are zero. Angle axes get zero. ``normalize=False`` keeps
    an already normalized ``normal`` bit for bit.

    Raises:
        ConfigError: no position axis, a wrong length, a component along an absent
            axis, or a zero vector.
    """
    coords = robot.task_coordinates
    present = position_axes(robot)
    if not present:
        raise ConfigError(
            f"{name}: a wall needs a position coordinate (x, y or z); the task of "
            f"{robot.name} is {' '.join(coords)}"
        )
    n = np.asarray(normal, dtype=float).ravel()
    if n.shape == (len(present),):
        world = dict(zip(present, n, strict=True))
    elif n.shape == (3,):
        world = dict(zip(POSITION_COORDINATES, n, strict=True))
        absent = [c for c in POSITION_COORDINATES if c not in present and world[c] != 0.0]
        if absent:
            raise ConfigError(
                f"{name} = {n.tolist()} has a component along {', '.join(absent)}, which the task "
                f"({' '.join(coords)}) does not have; give it in the position axes "
                f"({', '.join(present)}) or with zeros there"
            )
    else:
        raise ConfigError(
            f"{name} = {n.tolist()}: give {len(present)} entries (the position axes "
            f"{', '.join(present)} of the task) or 3 (world x, y, z)"
        )
    if not all(math.isfinite(v) for v in world.values()):
        raise ConfigError(f"{name} = {n.tolist()} must be finite")
    nt = np.zeros(robot.n_task)
    for c in present:
        nt[coords.index(c)] = world[c]
    norm = float(np.linalg.norm(nt))
    if norm < 1e-12:
        raise ConfigError(f"{name} = {n.tolist()} must be a non-zero vector")
    return nt / norm if normalize else nt


def default_wall_normal(robot: RobotModel, gravity: ArrayLike = (0.0, 0.0, -9.81)) -> FloatArray:
    """The default wall normal in task coordinates: a floor against ``gravity``, or ``−y``.

    ``−gravity`` (world "up") on the position axes present when gravity has a
    component along them (the Delta: the floor normal ``(0, 0, 1)``); for a robot
    whose position axes are all horizontal (the planar robots) the paper-setting
    wall facing ``−y`` (``(0, −1)``: a wall ahead of the platform along ``+y``).

    Raises:
        ConfigError: the task has no position axis, or neither rule applies.
    """
    present = position_axes(robot)
    up = -np.asarray(gravity, dtype=float)
    world = dict(zip(POSITION_COORDINATES, up, strict=True))
    along = np.array([world[c] for c in present]) if present else np.zeros(0)
    if along.size and float(np.linalg.norm(along)) > 1e-9 * max(float(np.linalg.norm(up)), 1e-300):
        return wall_normal_in_task(along, robot, "default wall normal (against gravity)")
    if "y" in present:
        return wall_normal_in_task([0.0 if c != "y" else -1.0 for c in present], robot)
    raise ConfigError(
        f"no default wall normal for the task {' '.join(robot.task_coordinates)} of {robot.name} "
        "(gravity does not act along its position axes and it has no y); give environment.wall_normal"
    )


@dataclass(frozen=True)
class Wall:
    """A massless unilateral half-space ``n·p ≥ offset`` of the task's position axes.

    Attributes:
        normal: Outward normal (from the wall into free space): one entry per
            position axis of the task (``(x, y)`` on a planar robot) or three in
            world axes ``(x, y, z)`` (zero along the axes the task lacks);
            normalized on construction and embedded at :meth:`bind`
            (:func:`wall_normal_in_task`).
        offset: Position of the surface along ``normal`` [m].
        stiffness: Contact stiffness ``k`` [N/m], > 0.
        damping: Contact damping ``b`` [N s/m], >= 0.
    """

    normal: tuple[float, ...] = (0.0, -1.0)
    offset: float = 0.0
    stiffness: float = 1000.0
    damping: float = 0.0

    def __post_init__(self) -> None:
        try:
            nrm = np.asarray(self.normal, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(f"normal must be a vector of numbers, got {self.normal!r}") from None
        if (
            nrm.ndim != 1
            or nrm.shape[0] not in (1, 2, 3)
            or not np.all(np.isfinite(nrm))
            or np.linalg.norm(nrm) < 1e-12
        ):
            raise ConfigError(
                f"normal must be a non-zero finite vector of 1 to 3 entries (the task's position "
                f"axes, or world x, y, z), got {self.normal!r}"
            )
        nrm = nrm / np.linalg.norm(nrm)
        object.__setattr__(self, "normal", tuple(float(v) for v in nrm))
        for name, lo_ok in (("offset", None), ("stiffness", "gt"), ("damping", "ge")):
            val = getattr(self, name)
            try:
                f = float(val)
            except (TypeError, ValueError):
                raise ConfigError(f"{name} must be a number, got {val!r}") from None
            if not math.isfinite(f):
                raise ConfigError(f"{name} must be finite, got {f}")
            if lo_ok == "gt" and f <= 0:
                raise ConfigError(f"{name}={f} must be > 0 [N/m]")
            if lo_ok == "ge" and f < 0:
                raise ConfigError(f"{name}={f} must be >= 0 [N s/m]")
            object.__setattr__(self, name, f)

    def bind(self, robot: RobotModel) -> BoundWall:
        """Resolve against ``robot`` (needs a position coordinate: ``x``, ``y`` or ``z``)."""
        return BoundWall(self, robot)


class BoundWall:
    """:class:`Wall` resolved against a robot (see :class:`BoundEnvironment`)."""

    mass = None

    def __init__(self, cfg: Wall, robot: RobotModel):
        self.config = cfg
        self.n_task = robot.n_task
        self._robot = robot
        # Normal embedded in task coordinates: d = offset - nt·x, F = -f nt.
        self.nt = wall_normal_in_task(cfg.normal, robot, normalize=False)
        self.k, self.b, self.offset = cfg.stiffness, cfg.damping, cfg.offset
        self.rest_pose = np.array(robot.home_pose, dtype=float)

    def law_params(self) -> EnvironmentParams:
        """Wall parameters (the reported pose is the contact pose)."""
        return environment_law_params(
            self._robot,
            wall_normal=self.nt.copy(),
            wall_stiffness=float(self.k),
            wall_damping=float(self.b),
            wall_offset=float(self.offset),
            wall=1.0,
        )

    def linearization(self) -> tuple[FloatArray, FloatArray]:
        nn = np.outer(self.nt, self.nt)
        return self.k * nn, self.b * nn


Environment = MassSpringDamper | Wall

__all__ = [
    "BoundEnvironment",
    "default_wall_normal",
    "position_axes",
    "wall_normal_in_task",
    "environment_law_params",
    "BoundMassSpringDamper",
    "BoundWall",
    "Environment",
    "MassSpringDamper",
    "Wall",
]
