"""Workspace and singularity map of a planar robot at a fixed platform yaw.

The grid is a square lattice of spacing ``h`` through the home pose (so home
is a grid node). Cells are filled by a breadth-first flood from home: each
new cell's inverse kinematics is warm-started from the solution of the
neighbour it was reached from (continuation along rows and columns), so a
cell is *reachable* when it is connected to home through reachable cells in
the working mode. Unreachable cells are ``NaN`` and drawn blank; the flood
stops at them, so each boundary cell costs one failed solve.

The colour is the actuation condition number of
:meth:`ccrobot.model.robot.RobotModel.singularity_measure`,

.. math:: \\kappa(q) = \\sigma_{max}(J') / \\sigma_{min}(J'),

with ``J' = J diag(1, 1, 1/L)`` (yaw column scaled by the characteristic
length ``L``), on a logarithmic scale; ``κ = ∞`` at an actuation singularity.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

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
#: Safety cap on flooded cells (a robot with an unbounded workspace stops here).
MAX_CELLS = 250_000


class WorkspaceGrid(NamedTuple):
    """A workspace map; unpacks as ``xs, ys, cond``.

    Attributes:
        xs: Grid x coordinates, shape (nx,) [m].
        ys: Grid y coordinates, shape (ny,) [m].
        cond: Condition number at ``(ys[i], xs[j])``, shape (ny, nx); ``NaN``
            unreachable, ``inf`` singular.
    """

    xs: FloatArray
    ys: FloatArray
    cond: FloatArray


def base_pivots(robot: RobotModel) -> FloatArray:
    """World (x, y) of the actuated joints at home, shape (n_act, 2) [m]."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.q_home)
    pts = [data.oMi[robot.model.getJointId(n)].translation[:2] for n in robot.actuated_joint_names]
    return np.array(pts, dtype=float).reshape(-1, 2)


def default_resolution(robot: RobotModel) -> float:
    """Grid spacing ``R / 40`` [m], ``R`` the largest in-plane distance from home to a joint at home.

    ``R`` measures the robot's size (0.42 m on the 4RRR, so about 1 cm).
    """
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.q_home)
    joints = np.array([data.oMi[j].translation[:2] for j in range(1, robot.model.njoints)]).reshape(
        -1, 2
    )
    R = (
        float(np.max(np.linalg.norm(joints - np.asarray(robot.home_pose[:2]), axis=1)))
        if len(joints)
        else 0.0
    )
    if not R > 0:
        R = robot.characteristic_length
    return R / DEFAULT_CELLS_ACROSS


def _yaw(robot: RobotModel, yaw: float | None) -> float | None:
    if "yaw" not in robot.task_coordinates:
        if yaw is not None:
            raise ConfigError(
                f"yaw={yaw}: robot {robot.name!r} has no yaw coordinate (task {robot.task_coordinates})"
            )
        return None
    if yaw is None:
        return float(robot.home_pose[robot.task_coordinates.index("yaw")])
    if not math.isfinite(yaw):
        raise ConfigError(f"yaw={yaw}: must be finite [rad]")
    return float(yaw)


def workspace_grid(
    robot: RobotModel,
    *,
    yaw: float | None = None,
    resolution: float | None = None,
    bounds: Sequence[float] | None = None,
) -> WorkspaceGrid:
    """Reachability and condition number over (x, y) at a fixed yaw.

    Args:
        robot: The robot.
        yaw: Platform yaw [rad] (default the home yaw; must be None without a yaw coordinate).
        resolution: Grid spacing [m] (default :func:`default_resolution`).
        bounds: ``(x_min, x_max, y_min, y_max)`` limiting the grid [m]
            (default: wherever the reachable set extends).

    Returns:
        A :class:`WorkspaceGrid` covering the reachable cells (and ``bounds``
        when given); the home pose is the node ``(xs[j0], ys[i0])``.

    Raises:
        ConfigError: bad ``yaw``, ``resolution`` or ``bounds``, or home at the given yaw is unreachable.
    """
    psi = _yaw(robot, yaw)
    h = default_resolution(robot) if resolution is None else float(resolution)
    if not (math.isfinite(h) and h > 0):
        raise ConfigError(f"resolution={resolution}: must be a grid spacing > 0 [m]")
    home = np.asarray(robot.home_pose, dtype=float)
    x0, y0 = float(home[0]), float(home[1])
    lim: tuple[int, int, int, int] | None = None
    if bounds is not None:
        b = [float(v) for v in bounds]
        if len(b) != 4 or not all(map(math.isfinite, b)) or b[0] >= b[1] or b[2] >= b[3]:
            raise ConfigError(
                f"bounds={list(bounds)}: must be finite (x_min < x_max, y_min < y_max) [m]"
            )
        lim = (
            math.ceil((b[0] - x0) / h - 1e-9),
            math.floor((b[1] - x0) / h + 1e-9),
            math.ceil((b[2] - y0) / h - 1e-9),
            math.floor((b[3] - y0) / h + 1e-9),
        )

    def pose(i: int, j: int) -> FloatArray:
        x = home.copy()
        x[0], x[1] = x0 + j * h, y0 + i * h
        if psi is not None:
            x[robot.task_coordinates.index("yaw")] = psi
        return x

    def inside(i: int, j: int) -> bool:
        return lim is None or (lim[0] <= j <= lim[1] and lim[2] <= i <= lim[3])

    cond: dict[tuple[int, int], float] = {}
    if inside(0, 0):
        try:
            q_start = robot.inverse_kinematics(pose(0, 0))
        except UnreachablePose as exc:
            raise ConfigError(f"the home position is unreachable at yaw {psi}: {exc}") from None
        queue: deque[tuple[int, int, FloatArray]] = deque([(0, 0, q_start)])
        seen = {(0, 0)}
        while queue:
            i, j, q = queue.popleft()
            cond[(i, j)] = robot.singularity_measure(q)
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
                    queue.append((a, b, robot.inverse_kinematics(pose(a, b), q)))
                except UnreachablePose:
                    pass
    ii = [k[0] for k in cond] + [0]
    jj = [k[1] for k in cond] + [0]
    i_lo, i_hi = (lim[2], lim[3]) if lim is not None else (min(ii) - 1, max(ii) + 1)
    j_lo, j_hi = (lim[0], lim[1]) if lim is not None else (min(jj) - 1, max(jj) + 1)
    xs = x0 + h * np.arange(j_lo, j_hi + 1)
    ys = y0 + h * np.arange(i_lo, i_hi + 1)
    grid = np.full((len(ys), len(xs)), np.nan)
    for (i, j), c in cond.items():
        grid[i - i_lo, j - j_lo] = c
    return WorkspaceGrid(xs, ys, grid)


def _trajectory(points: ArrayLike | None) -> FloatArray | None:
    if points is None:
        return None
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] < 2 or not np.all(np.isfinite(p[:, :2])):
        raise ConfigError(
            f"trajectory_points must be a finite (N, 2) or (N, 3) array, got shape {p.shape}"
        )
    return p[:, :2]


def workspace_figure(
    robot: RobotModel,
    trajectory_points: ArrayLike | None = None,
    yaw: float | None = None,
    resolution: float | None = None,
    *,
    bounds: Sequence[float] | None = None,
    grid: WorkspaceGrid | None = None,
    title: str | None = None,
) -> Figure:
    """Map of the reachable workspace coloured by the condition number (log scale).

    Marks the base pivots (actuated joints) and the home pose and draws the
    trajectory ``(x, y)`` on top. Uses the Agg canvas (no display needed).

    Args:
        robot: The robot.
        trajectory_points: Task poses, shape (N, 2) or (N, 3); only (x, y) are drawn.
        yaw, resolution, bounds: As :func:`workspace_grid`.
        grid: A precomputed grid (then ``yaw``, ``resolution``, ``bounds`` are ignored).
        title: Axes title (default names the robot and the yaw).

    Returns:
        The matplotlib figure; its first axes holds the map as its first image.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    traj = _trajectory(trajectory_points)
    psi = _yaw(robot, yaw)
    g = (
        grid
        if grid is not None
        else workspace_grid(robot, yaw=yaw, resolution=resolution, bounds=bounds)
    )
    xs, ys, cond = g
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    h = float(xs[1] - xs[0]) if len(xs) > 1 else (float(ys[1] - ys[0]) if len(ys) > 1 else 1.0)
    finite = cond[np.isfinite(cond)]
    vmax = float(finite.max()) if finite.size else 10.0
    vmax = max(vmax, 1.0 + 1e-6)
    import matplotlib

    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=(0.0, 0.0, 0.0, 0.0), over="red")
    shown = np.where(np.isinf(cond), vmax * 10.0, cond)  # singular cells: the "over" colour
    img = ax.imshow(
        np.ma.masked_invalid(shown),
        origin="lower",
        extent=(xs[0] - h / 2, xs[-1] + h / 2, ys[0] - h / 2, ys[-1] + h / 2),
        cmap=cmap,
        norm=LogNorm(vmin=1.0, vmax=vmax),
        interpolation="nearest",
    )
    cb = fig.colorbar(img, ax=ax, shrink=0.85, extend="max" if np.isinf(cond).any() else "neither")
    scaled = " (yaw column / L)" if psi is not None else ""
    cb.set_label(f"actuation condition number κ{scaled}")
    piv = base_pivots(robot)
    ax.plot(piv[:, 0], piv[:, 1], "^", color="black", ms=9, label="base pivots (actuators)")
    home = robot.home_pose
    ax.plot([home[0]], [home[1]], "*", color="white", mec="black", ms=13, label="home")
    if traj is not None:
        ax.plot(traj[:, 0], traj[:, 1], "-", color="tab:red", lw=1.6, label="trajectory")
    pts = [piv, np.array([[xs[0], ys[0]], [xs[-1], ys[-1]]])]
    if traj is not None:
        pts.append(traj)
    allp = np.vstack(pts)
    pad = 0.05 * max(float(np.ptp(allp[:, 0])), float(np.ptp(allp[:, 1])), h)
    ax.set_xlim(allp[:, 0].min() - pad, allp[:, 0].max() + pad)
    ax.set_ylim(allp[:, 1].min() - pad, allp[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.25)
    yaw_txt = f" at ψ = {psi:.4g} rad" if psi is not None else ""
    reach = int(np.isfinite(cond).sum() + np.isinf(cond).sum())
    ax.set_title(
        title
        or f"{robot.name}: reachable workspace{yaw_txt} ({reach} cells, h = {1000 * h:.3g} mm)",
        fontsize=10,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8, frameon=False)
    return fig


__all__ = [
    "DEFAULT_CELLS_ACROSS",
    "WorkspaceGrid",
    "base_pivots",
    "default_resolution",
    "workspace_figure",
    "workspace_grid",
]
