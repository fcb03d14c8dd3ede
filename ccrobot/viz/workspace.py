"""Workspace and singularity map of a robot: a 2-D slice through its task space.

The slice spans two task coordinates (the *axes*, e.g. ``x y`` of a planar
robot or of the Delta, ``x z`` of the Delta, ``roll pitch`` of the ankle); every
other task coordinate is held fixed (default: its home value, e.g. the
4RRR's yaw or the Delta's ``z``). The grid is a lattice of spacings
``(h_a, h_b)`` through the home pose's projection on the axes (so that point
is a grid node). Cells are filled by a breadth-first flood from it: each new
cell's inverse kinematics is warm-started from the solution of the neighbour
it was reached from (continuation along rows and columns), so a cell is
*reachable* when it is connected to the start through reachable cells in the
working mode. Unreachable cells are ``NaN`` and drawn blank; the flood stops at
them, so each boundary cell costs one failed solve.

The colour is the actuation condition number of
:meth:`ccrobot.model.robot.RobotModel.singularity_measure`,

.. math:: \\kappa(q) = \\sigma_{max}(J') / \\sigma_{min}(J'),

with ``J' = J D``, ``D`` dividing the angle columns (roll, pitch, yaw) by the
characteristic length ``L``, on a logarithmic scale; ``κ = ∞`` at an actuation
singularity.

Units: ``x y z`` in metres, ``roll pitch yaw`` in radians. Default spacings:
``R / 40`` on a position axis (:func:`default_resolution`, ``R`` the robot's
size), ``1 / 40`` rad (1.43°) on an angle axis
(:data:`DEFAULT_ANGLE_RESOLUTION`): both about 40 cells per robot size or per
radian.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError, UnreachablePose

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

#: Default grid spacings per robot size ``R`` (see :func:`default_resolution`).
DEFAULT_CELLS_ACROSS = 40
#: Default grid spacing on an angle axis [rad]: 1/40 rad = 1.43°.
DEFAULT_ANGLE_RESOLUTION = 1.0 / DEFAULT_CELLS_ACROSS
#: Safety cap on flooded cells (a robot with an unbounded workspace stops here).
MAX_CELLS = 250_000
#: World position coordinates (index into a world point) and the unit of each task coordinate.
POSITION_AXES = {"x": 0, "y": 1, "z": 2}
UNITS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
_SYMBOL = {"roll": "φ", "pitch": "θ", "yaw": "ψ"}


@dataclass(frozen=True, eq=False)
class WorkspaceGrid:
    """A workspace slice; unpacks as ``xs, ys, cond`` (as the planar map's 3-tuple did).

    Attributes:
        xs: Grid values of the first axis ``axes[0]``, shape (nx,) [``units[0]``].
        ys: Grid values of the second axis ``axes[1]``, shape (ny,) [``units[1]``].
        cond: Condition number at ``(ys[i], xs[j])``, shape (ny, nx); ``NaN``
            unreachable, ``inf`` singular.
        axes: The two task coordinates spanned, e.g. ``("x", "y")``.
        fixed: Every other task coordinate and the value it is held at [m, rad].
        units: Units of ``axes`` (``"m"`` or ``"rad"``).
        resolution: Grid spacings ``(h_a, h_b)`` [``units``] (``None``: from ``xs``, ``ys``).
        configurations: The flood's solution ``q`` per cell, shape (ny, nx, n_tree),
            ``NaN`` where unreachable (only when asked for, else ``None``).
    """

    xs: FloatArray
    ys: FloatArray
    cond: FloatArray
    axes: tuple[str, str] = ("x", "y")
    fixed: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    units: tuple[str, str] = ("m", "m")
    resolution: tuple[float, float] | None = None
    configurations: FloatArray | None = None

    def __post_init__(self) -> None:
        shape = (len(self.ys), len(self.xs))
        if np.shape(self.cond) != shape:
            raise ConfigError(
                f"WorkspaceGrid.cond must have shape (len(ys), len(xs)) = {shape}, got {np.shape(self.cond)}"
            )
        if len(self.axes) != 2 or len(self.units) != 2:
            raise ConfigError(
                f"WorkspaceGrid.axes and .units must be pairs, got {self.axes}, {self.units}"
            )

    def __iter__(self) -> Iterator[FloatArray]:
        return iter((self.xs, self.ys, self.cond))

    def spacing(self) -> tuple[float, float]:
        """Grid spacings ``(h_a, h_b)`` [``units``] (from the coordinates if not recorded)."""
        if self.resolution is not None:
            return self.resolution
        ha = float(self.xs[1] - self.xs[0]) if len(self.xs) > 1 else math.nan
        hb = float(self.ys[1] - self.ys[0]) if len(self.ys) > 1 else math.nan
        ha = hb if math.isnan(ha) else ha
        hb = ha if math.isnan(hb) else hb
        return (1.0, 1.0) if math.isnan(ha) else (ha, hb)

    def summary(self) -> dict[str, Any]:
        """Counts and condition-number range, JSON-ready.

        Returns:
            ``axes``, ``units``, ``fixed``, ``resolution``, ``shape`` (ny, nx),
            ``n_reachable`` (cells with a working-mode solution, singular ones
            included), ``n_singular`` (``κ = ∞``), ``cond_min``/``cond_max``
            (finite ``κ``; ``None`` without any) with ``cond_min_at``/``cond_max_at``
            (the cell's axis values), ``xs``/``ys`` (first and last grid value).
        """
        c = self.cond
        finite = np.isfinite(c)
        out: dict[str, Any] = {
            "axes": list(self.axes),
            "units": list(self.units),
            "fixed": {k: float(v) for k, v in self.fixed.items()},
            "resolution": [float(h) for h in self.spacing()],
            "shape": [int(c.shape[0]), int(c.shape[1])],
            "n_reachable": int(finite.sum() + np.isinf(c).sum()),
            "n_singular": int(np.isinf(c).sum()),
            "cond_min": None,
            "cond_min_at": None,
            "cond_max": None,
            "cond_max_at": None,
            "xs": [float(self.xs[0]), float(self.xs[-1])],
            "ys": [float(self.ys[0]), float(self.ys[-1])],
        }
        if finite.any():
            vals = np.where(finite, c, np.nan)
            for key, k in (("min", np.nanargmin(vals)), ("max", np.nanargmax(vals))):
                i, j = np.unravel_index(int(k), c.shape)
                out[f"cond_{key}"] = float(c[i, j])
                out[f"cond_{key}_at"] = {
                    self.axes[0]: float(self.xs[j]),
                    self.axes[1]: float(self.ys[i]),
                }
        return out


def _home_point(robot: RobotModel) -> FloatArray:
    """World position of the task point at home, shape (3,) [m]: ``home_pose``'s x y z where it has them."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.q_home)
    p = np.array(data.oMf[robot.task_frame_id].translation, dtype=float)
    for name, k in POSITION_AXES.items():
        if name in robot.task_coordinates:
            p[k] = float(robot.home_pose[robot.task_coordinates.index(name)])
    return p


def _check_axes(robot: RobotModel, axes: str | Sequence[str] | None) -> tuple[str, str]:
    task = tuple(robot.task_coordinates)
    if len(task) < 2:
        raise ConfigError(
            f"robot {robot.name!r} has one task coordinate {task}: a workspace slice needs two"
        )
    if axes is None:
        return ("x", "y") if "x" in task and "y" in task else (task[0], task[1])
    names = axes.replace(",", " ").split() if isinstance(axes, str) else [str(a) for a in axes]
    if len(names) != 2:
        raise ConfigError(
            f"axes={axes!r}: give two task coordinates of robot {robot.name!r}, from {' '.join(task)}"
        )
    bad = [n for n in names if n not in task]
    if bad:
        raise ConfigError(
            f"axes={axes!r}: {', '.join(map(repr, bad))} is not a task coordinate of robot "
            f"{robot.name!r}; valid are {' '.join(task)}"
        )
    if names[0] == names[1]:
        raise ConfigError(
            f"axes={axes!r}: the two axes must differ (both {names[0]!r}); valid are {' '.join(task)}"
        )
    return names[0], names[1]


def _check_fixed(
    robot: RobotModel,
    axes: tuple[str, str],
    at: Mapping[str, float] | None,
    yaw: float | None,
) -> dict[str, float]:
    """Every non-axis task coordinate → its value (``at``, ``yaw``, else home)."""
    task = tuple(robot.task_coordinates)
    given: dict[str, Any] = dict(at) if at is not None else {}
    if yaw is not None:
        if "yaw" not in task:
            raise ConfigError(
                f"yaw={yaw}: robot {robot.name!r} has no yaw coordinate (task {task})"
            )
        if "yaw" in axes:
            raise ConfigError(
                f"yaw={yaw}: yaw is a grid axis of the slice {axes[0]}–{axes[1]}; fix only the "
                f"other coordinates ({' '.join(n for n in task if n not in axes) or 'none'})"
            )
        if "yaw" in given:
            raise ConfigError(
                f"yaw={yaw} and at['yaw']={given['yaw']}: give the yaw once (yaw= is short for at={{'yaw': ...}})"
            )
        given["yaw"] = yaw
    for name, value in given.items():
        if name not in task:
            raise ConfigError(
                f"at[{name!r}]: not a task coordinate of robot {robot.name!r}; valid are "
                f"{' '.join(n for n in task if n not in axes) or 'none'} (the task is "
                f"{' '.join(task)}, the slice {axes[0]}–{axes[1]})"
            )
        if name in axes:
            raise ConfigError(
                f"at[{name!r}]: {name!r} is a grid axis of the slice {axes[0]}–{axes[1]}; fix only "
                f"the other coordinates ({' '.join(n for n in task if n not in axes) or 'none'})"
            )
        try:
            v = float(value)
        except (TypeError, ValueError):
            v = math.nan
        if not math.isfinite(v):
            raise ConfigError(f"at[{name!r}]={value!r}: must be a finite number [{UNITS[name]}]")
        given[name] = v
    home = robot.home_pose
    return {
        n: float(given[n]) if n in given else float(home[k])
        for k, n in enumerate(task)
        if n not in axes
    }


def default_resolution(robot: RobotModel) -> float:
    """Grid spacing ``R / 40`` [m] on a position axis.

    ``R`` is the largest distance from the task point at home to a joint at
    home, in 3-D (0.42 m on the 4RRR, about 1 cm spacing; 0.53 m on the Delta,
    13 mm). A planar robot's joints lie in the task point's plane, so ``R`` is
    the in-plane distance.
    """
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.q_home)
    joints = np.array([data.oMi[j].translation for j in range(1, robot.model.njoints)]).reshape(
        -1, 3
    )
    R = float(np.max(np.linalg.norm(joints - _home_point(robot), axis=1))) if len(joints) else 0.0
    if not R > 0:
        R = robot.characteristic_length
    return R / DEFAULT_CELLS_ACROSS


def _check_resolution(
    robot: RobotModel, axes: tuple[str, str], resolution: float | Sequence[float] | None
) -> tuple[float, float]:
    units = (UNITS[axes[0]], UNITS[axes[1]])
    if resolution is None:
        pos = default_resolution(robot) if "m" in units else math.nan
        h = tuple(pos if u == "m" else DEFAULT_ANGLE_RESOLUTION for u in units)
        return h[0], h[1]
    unit_txt = f"[{units[0]}]" if units[0] == units[1] else f"[{units[0]}, {units[1]}]"
    if isinstance(resolution, str):
        vals: list[Any] = resolution.replace(",", " ").split()
    elif isinstance(resolution, Sequence | np.ndarray):
        vals = list(resolution)
    else:
        vals = [resolution]
    try:
        hs = [float(v) for v in vals]
    except (TypeError, ValueError):
        hs = []
    if len(hs) == 1 and units[0] != units[1]:
        raise ConfigError(
            f"resolution={resolution}: the axes {axes[0]} [{units[0]}] and {axes[1]} [{units[1]}] have "
            f"different units; give a pair (h_{axes[0]}, h_{axes[1]}) {unit_txt}"
        )
    if len(hs) == 1:
        hs = hs * 2
    if len(hs) != 2 or not all(math.isfinite(h) and h > 0 for h in hs):
        raise ConfigError(
            f"resolution={resolution}: must be a grid spacing > 0 {unit_txt} or a pair "
            f"(h_{axes[0]}, h_{axes[1]}) of them"
        )
    return hs[0], hs[1]


def workspace_grid(
    robot: RobotModel,
    *,
    axes: str | Sequence[str] | None = None,
    at: Mapping[str, float] | None = None,
    yaw: float | None = None,
    resolution: float | Sequence[float] | None = None,
    bounds: Sequence[float] | None = None,
    configurations: bool = False,
) -> WorkspaceGrid:
    """Reachability and condition number over a slice spanned by two task coordinates.

    Args:
        robot: The robot (two task coordinates or more).
        axes: The two task coordinates spanned, ``"x z"`` or ``("x", "z")``
            (default ``x y`` when the task has both, else its first two, e.g.
            the ankle's ``roll pitch``).
        at: Values of the other task coordinates, name → value [m, rad]
            (default: each at its home value).
        yaw: Planar shorthand for ``at={"yaw": yaw}`` [rad].
        resolution: Grid spacing in the axes' unit, or a pair ``(h_a, h_b)``
            (required when one axis is a position and the other an angle).
            Default ``R / 40`` m (:func:`default_resolution`) on a position axis
            and :data:`DEFAULT_ANGLE_RESOLUTION` rad on an angle axis.
        bounds: ``(a_min, a_max, b_min, b_max)`` limiting the grid, in the axes'
            units (default: wherever the reachable set extends).
        configurations: Keep each cell's solution ``q`` in
            :attr:`WorkspaceGrid.configurations` (memory ``8 n_tree`` bytes per cell).

    Returns:
        A :class:`WorkspaceGrid` covering the reachable cells (and ``bounds``
        when given); the start (home's values on the axes) is the node
        ``(xs[j0], ys[i0])``.

    Raises:
        ConfigError: bad ``axes``, ``at``, ``yaw``, ``resolution`` or ``bounds``,
            a robot with fewer than two task coordinates, or the start of the
            slice is unreachable.
    """
    ax = _check_axes(robot, axes)
    fixed = _check_fixed(robot, ax, at, yaw)
    ha, hb = _check_resolution(robot, ax, resolution)
    task = tuple(robot.task_coordinates)
    ia, ib = task.index(ax[0]), task.index(ax[1])
    home = np.asarray(robot.home_pose, dtype=float)
    base = home.copy()
    for name, v in fixed.items():
        base[task.index(name)] = v
    a0, b0 = float(home[ia]), float(home[ib])
    lim: tuple[int, int, int, int] | None = None
    if bounds is not None:
        b = [float(v) for v in bounds]
        if len(b) != 4 or not all(map(math.isfinite, b)) or b[0] >= b[1] or b[2] >= b[3]:
            raise ConfigError(
                f"bounds={list(bounds)}: must be finite ({ax[0]}_min < {ax[0]}_max, "
                f"{ax[1]}_min < {ax[1]}_max) [{UNITS[ax[0]]}, {UNITS[ax[1]]}]"
            )
        lim = (
            math.ceil((b[0] - a0) / ha - 1e-9),
            math.floor((b[1] - a0) / ha + 1e-9),
            math.ceil((b[2] - b0) / hb - 1e-9),
            math.floor((b[3] - b0) / hb + 1e-9),
        )

    def pose(i: int, j: int) -> FloatArray:
        x = base.copy()
        x[ia], x[ib] = a0 + j * ha, b0 + i * hb
        return x

    def inside(i: int, j: int) -> bool:
        return lim is None or (lim[0] <= j <= lim[1] and lim[2] <= i <= lim[3])

    cond: dict[tuple[int, int], float] = {}
    qs: dict[tuple[int, int], FloatArray] = {}
    if inside(0, 0):
        try:
            q_start = robot.inverse_kinematics(pose(0, 0))
        except UnreachablePose as exc:
            where = ", ".join(f"{n} = {v:.6g}" for n, v in fixed.items()) or "home"
            raise ConfigError(
                f"the home position ({ax[0]} = {a0:.6g}, {ax[1]} = {b0:.6g}) is unreachable at "
                f"{where}: {exc}; choose other fixed values (at=)"
            ) from None
        queue: deque[tuple[int, int, FloatArray]] = deque([(0, 0, q_start)])
        seen = {(0, 0)}
        while queue:
            i, j, q = queue.popleft()
            cond[(i, j)] = robot.singularity_measure(q)
            if configurations:
                qs[(i, j)] = q
            if len(seen) >= MAX_CELLS:
                warnings.warn(
                    f"workspace flood stopped at {MAX_CELLS} cells; pass bounds or a coarser resolution",
                    stacklevel=2,
                )
                break
            for a, b in ((i, j + 1), (i, j - 1), (i + 1, j), (i - 1, j)):
                if (a, b) in seen or not inside(a, b):
                    continue
                seen.add((a, b))
                try:
                    # a failed step from the neighbour is the boundary (or a singularity): no path from home
                    queue.append(
                        (a, b, robot.inverse_kinematics(pose(a, b), q, continuation=False))
                    )
                except UnreachablePose:
                    pass
    ii = [k[0] for k in cond] + [0]
    jj = [k[1] for k in cond] + [0]
    i_lo, i_hi = (lim[2], lim[3]) if lim is not None else (min(ii) - 1, max(ii) + 1)
    j_lo, j_hi = (lim[0], lim[1]) if lim is not None else (min(jj) - 1, max(jj) + 1)
    xs = a0 + ha * np.arange(j_lo, j_hi + 1)
    ys = b0 + hb * np.arange(i_lo, i_hi + 1)
    grid = np.full((len(ys), len(xs)), np.nan)
    for (i, j), c in cond.items():
        grid[i - i_lo, j - j_lo] = c
    Q = None
    if configurations:
        Q = np.full((len(ys), len(xs), robot.n_tree), np.nan)
        for (i, j), q in qs.items():
            Q[i - i_lo, j - j_lo] = q
    return WorkspaceGrid(
        xs, ys, grid, ax, MappingProxyType(fixed), (UNITS[ax[0]], UNITS[ax[1]]), (ha, hb), Q
    )


def base_pivots(robot: RobotModel, axes: Sequence[str] = ("x", "y")) -> FloatArray:
    """World coordinates of the actuated joints at home on two position axes, shape (n_act, 2) [m].

    Args:
        robot: The robot.
        axes: Two of ``x y z`` (default ``x y``: the projection on the floor plane).
    """
    if len(axes) != 2 or any(a not in POSITION_AXES for a in axes):
        raise ConfigError(f"axes={tuple(axes)}: base pivots need two world axes of x y z")
    cols = [POSITION_AXES[a] for a in axes]
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.q_home)
    pts = [
        data.oMi[robot.model.getJointId(n)].translation[cols] for n in robot.actuated_joint_names
    ]
    return np.array(pts, dtype=float).reshape(-1, 2)


def _trajectory(
    robot: RobotModel, points: ArrayLike | None, axes: tuple[str, str]
) -> FloatArray | None:
    """The axis columns of task poses (N, n_task), or (N, 2) already on the axes."""
    if points is None:
        return None
    p = np.asarray(points, dtype=float)
    n = robot.n_task
    task = tuple(robot.task_coordinates)
    if p.ndim == 2 and p.shape[1] >= n:
        cols = [task.index(axes[0]), task.index(axes[1])]
    elif p.ndim == 2 and p.shape[1] == 2:
        cols = [0, 1]
    else:
        cols = []
    if not cols or not np.all(np.isfinite(p[:, cols])):
        raise ConfigError(
            f"trajectory_points must be a finite (N, {n}) array of task poses ({' '.join(task)}) "
            f"or (N, 2) on the axes {axes[0]} {axes[1]}, got shape {p.shape}"
        )
    return p[:, cols]


def _number(v: float) -> str:
    return f"{v:.4g}".replace("-", "−")


def _step(h: float, unit: str) -> str:
    return f"{1000 * h:.3g} mm" if unit == "m" else f"{math.degrees(h):.3g}°"


def _fixed_text(fixed: Mapping[str, float]) -> str:
    parts = []
    for name, v in fixed.items():
        sym = f" {_SYMBOL[name]}" if name in _SYMBOL else ""
        parts.append(f"{name}{sym} = {_number(v)} {UNITS[name]}")
    return ", ".join(parts)


def workspace_figure(
    robot: RobotModel,
    trajectory_points: ArrayLike | None = None,
    yaw: float | None = None,
    resolution: float | Sequence[float] | None = None,
    *,
    axes: str | Sequence[str] | None = None,
    at: Mapping[str, float] | None = None,
    bounds: Sequence[float] | None = None,
    grid: WorkspaceGrid | tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
    title: str | None = None,
) -> Figure:
    """Map of a workspace slice coloured by the condition number (log scale).

    Marks home (its values on the axes) and, when both axes are world
    positions, the base pivots (actuated joints) projected on them; draws the
    trajectory on top. The aspect ratio is equal when both axes share a unit.
    Uses the Agg canvas (no display needed).

    Args:
        robot: The robot.
        trajectory_points: Task poses, shape (N, n_task) (only the axes'
            columns are drawn), or (N, 2) values on the axes.
        yaw, resolution, axes, at, bounds: As :func:`workspace_grid`.
        grid: A precomputed grid (then ``yaw``, ``resolution``, ``axes``,
            ``at``, ``bounds`` are ignored); a plain ``(xs, ys, cond)`` is taken
            as the default slice at the home values.
        title: Axes title (default names the robot, the slice and the fixed values).

    Returns:
        The matplotlib figure; its first axes holds the map as its first image.
    """
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    if grid is None:
        g = workspace_grid(robot, axes=axes, at=at, yaw=yaw, resolution=resolution, bounds=bounds)
    elif isinstance(grid, WorkspaceGrid):
        g = grid
    else:  # a plain (xs, ys, cond) of the planar map: x–y at the home values of the rest
        xs0, ys0, cond0 = grid
        ax0 = _check_axes(robot, None)
        g = WorkspaceGrid(
            np.asarray(xs0, dtype=float),
            np.asarray(ys0, dtype=float),
            np.asarray(cond0, dtype=float),
            ax0,
            MappingProxyType(_check_fixed(robot, ax0, None, None)),
            (UNITS[ax0[0]], UNITS[ax0[1]]),
        )
    a, b = g.axes
    ua, ub = g.units
    traj = _trajectory(robot, trajectory_points, g.axes)
    xs, ys, cond = g.xs, g.ys, g.cond
    ha, hb = g.spacing()
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    finite = cond[np.isfinite(cond)]
    vmax = float(finite.max()) if finite.size else 10.0
    vmax = max(vmax, 1.0 + 1e-6)
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=(0.0, 0.0, 0.0, 0.0), over="red")
    shown = np.where(np.isinf(cond), vmax * 10.0, cond)  # singular cells: the "over" colour
    img = ax.imshow(
        np.ma.masked_invalid(shown),
        origin="lower",
        extent=(xs[0] - ha / 2, xs[-1] + ha / 2, ys[0] - hb / 2, ys[-1] + hb / 2),
        cmap=cmap,
        norm=LogNorm(vmin=1.0, vmax=vmax),
        interpolation="nearest",
        aspect="equal" if ua == ub else "auto",
    )
    cb = fig.colorbar(img, ax=ax, shrink=0.85, extend="max" if np.isinf(cond).any() else "neither")
    task = tuple(robot.task_coordinates)
    angles = [n for n in task if UNITS[n] == "rad"]
    scaled = ""
    if angles and len(angles) < len(task):  # mixed units: the angle columns are scaled by 1/L
        cols = "column" if len(angles) == 1 else "columns"
        scaled = f" ({'/'.join(angles)} {cols} / L)"
    cb.set_label(f"actuation condition number κ{scaled}")
    pts = [np.array([[xs[0], ys[0]], [xs[-1], ys[-1]]])]
    if a in POSITION_AXES and b in POSITION_AXES:
        piv = base_pivots(robot, (a, b))
        ax.plot(piv[:, 0], piv[:, 1], "^", color="black", ms=9, label="base pivots (actuators)")
        pts.append(piv)
    home = robot.home_pose
    ha_home, hb_home = float(home[task.index(a)]), float(home[task.index(b)])
    ax.plot([ha_home], [hb_home], "*", color="white", mec="black", ms=13, label="home")
    if traj is not None:
        ax.plot(traj[:, 0], traj[:, 1], "-", color="tab:red", lw=1.6, label="trajectory")
        pts.append(traj)
    allp = np.vstack(pts)
    span_a, span_b = float(np.ptp(allp[:, 0])), float(np.ptp(allp[:, 1]))
    if ua == ub:
        pad_a = pad_b = 0.05 * max(span_a, span_b, ha)
    else:
        pad_a, pad_b = 0.05 * max(span_a, ha), 0.05 * max(span_b, hb)
    ax.set_xlim(allp[:, 0].min() - pad_a, allp[:, 0].max() + pad_a)
    ax.set_ylim(allp[:, 1].min() - pad_b, allp[:, 1].max() + pad_b)
    ax.set_aspect("equal" if ua == ub else "auto")
    if ua == ub:  # a wide or tall map: fit the figure to it (the colour bar follows the axes)
        r = (span_b + 2 * pad_b) / max(span_a + 2 * pad_a, 1e-300)
        if not 0.8 <= r <= 1.25:
            fig.set_size_inches(6.4, float(np.clip(4.6 * r + 1.6, 3.4, 9.0)))
    ax.set_xlabel(f"{a} [{ua}]")
    ax.set_ylabel(f"{b} [{ub}]")
    ax.grid(True, alpha=0.25)
    reach = int(np.isfinite(cond).sum() + np.isinf(cond).sum())
    steps = _step(ha, ua) if (ua, ha) == (ub, hb) else f"{_step(ha, ua)} × {_step(hb, ub)}"
    at_txt = f" at {_fixed_text(g.fixed)}" if g.fixed else ""
    head = f"{robot.name}: workspace slice {a}–{b}{at_txt}"
    tail = f"({reach} cells, h = {steps})"
    ax.set_title(
        title or (f"{head} {tail}" if len(head) + len(tail) <= 70 else f"{head}\n{tail}"),
        fontsize=10,
    )
    fig.legend(loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    return fig


__all__ = [
    "DEFAULT_ANGLE_RESOLUTION",
    "DEFAULT_CELLS_ACROSS",
    "UNITS",
    "WorkspaceGrid",
    "base_pivots",
    "default_resolution",
    "workspace_figure",
    "workspace_grid",
]
