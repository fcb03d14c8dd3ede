"""meshcat scene of a robot and of a logged run.

Geometry comes from the URDF ``<visual>`` elements (read with yourdfpy: boxes,
cylinders, spheres, meshes; colours from ``<material>``), each attached to the
Pinocchio BODY frame of its link. Link placements for a tree configuration
``q`` are ``data.oMf`` after ``pinocchio.framesForwardKinematics``.

Scene tree (under the visualizer's path, default ``/meshcat``)::

    ccrobot/robot/<link>/visual_<k>       URDF visuals (static offsets)
    ccrobot/robot/task_point              sphere and axes of the task frame
    ccrobot/environment/wall              box behind the wall surface  n·p = offset
    ccrobot/environment/rest              translucent disk at the rest pose x_env
    ccrobot/environment/spring            line from the rest pose to the task point
    ccrobot/trajectory/{desired,commanded,actual}   polylines of x_d, x_c, x
    ccrobot/force/{shaft,head}            arrow of F (force on the environment)

The ``ccrobot`` node is shifted by the robot's home (x, y) so the home sits at
meshcat's orbit centre (the world origin). Moving nodes are posed by :meth:`RunScene.pose` either on a live
``meshcat.Visualizer`` or on one frame of a ``meshcat.animation.Animation``.
The plane is the world x–y plane, gravity along −z (DESIGN.md); meshcat's
grid is the same plane. Paths, the task point, the spring and the force arrow
are drawn in 3-D (:class:`TaskPoints`): a planar robot's just above its plane, a
spatial robot's where they are, an angles-only task (the ankle) by the tip of a
pointer along the task frame's x axis; moments are not drawn.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ccrobot.errors import ConfigError, UrdfError

if TYPE_CHECKING:
    from ccrobot.experiments.runner import RunResult
    from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

#: Root node of everything ccrobot draws.
ROOT = "ccrobot"
#: Scale of the force arrow [m/N].
DEFAULT_FORCE_SCALE = 0.05
#: Longest arrow the automatic force scale allows for the 99th-percentile force [m].
MAX_TYPICAL_ARROW = 0.25
#: Height of trajectories, task point and arrow above the plane [m] (above 1 cm thick links).
OVERLAY_HEIGHT = 0.012
#: Forces below this magnitude draw no arrow [N].
FORCE_THRESHOLD = 1e-3

_COLORS = {
    "desired": 0x2CA02C,
    "commanded": 0xD62728,
    "actual": 0x222222,
    "force": 0xE377C2,
    "wall": 0x8C8C8C,
    "environment": 0x17BECF,
    "task_point": 0x111111,
}
# meshcat cylinders lie along their y axis, URDF cylinders along z.
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
# rotation taking meshcat's y axis onto x (arrow shaft and head along +x).
_Y_TO_X = np.array([[0, 1.0, 0, 0], [-1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])
#: Arrow shaft radius, head radius and head length [m].
ARROW_SHAFT_RADIUS, ARROW_HEAD_RADIUS, ARROW_HEAD_LENGTH = 0.003, 0.008, 0.02
_TINY = 1e-6  # scale of hidden nodes (zero scale makes singular matrices in three.js)


@dataclass(frozen=True)
class VisualShape:
    """One URDF ``<visual>`` of a link.

    Attributes:
        link: Link name.
        name: Node name under the link (``visual_<k>``).
        kind: ``"box"``, ``"cylinder"``, ``"sphere"`` or ``"mesh"``.
        size: Box ``(x, y, z)``, cylinder ``(radius, length)``, sphere
            ``(radius,)``, mesh scale ``(sx, sy, sz)`` [m or 1].
        origin: Link-to-visual transform, shape (4, 4).
        rgba: Colour, each in [0, 1].
        mesh_file: Mesh file of a ``"mesh"`` visual.
    """

    link: str
    name: str
    kind: str
    size: tuple[float, ...]
    origin: FloatArray = field(repr=False)
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    mesh_file: Path | None = None

    def describe(self) -> dict[str, Any]:
        """JSON-friendly summary (link, kind, size, colour)."""
        d: dict[str, Any] = {
            "link": self.link,
            "kind": self.kind,
            "size": [float(s) for s in self.size],
            "rgba": list(self.rgba),
        }
        if self.mesh_file is not None:
            d["mesh_file"] = str(self.mesh_file)
        return d


def meshcat_module() -> Any:
    """``import meshcat`` without its import-time DeprecationWarning.

    meshcat 0.3.2 imports pyzmq's deprecated ``zmq.eventloop.ioloop`` when
    the package loads; the warning is about meshcat, not about ccrobot's use.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
        import meshcat.animation
        import meshcat.geometry

    return meshcat


def _mesh_path(filename: str, urdf_dir: Path) -> Path:
    name = filename
    if name.startswith("file://"):
        name = name[len("file://") :]
    elif name.startswith("package://"):  # no ROS package index: look next to the URDF
        name = name[len("package://") :].split("/", 1)[-1]
    p = Path(name)
    return p if p.is_absolute() else urdf_dir / p


def read_visuals(robot: RobotModel) -> tuple[VisualShape, ...]:
    """The URDF visual geometry of ``robot``, in URDF order.

    Raises:
        UrdfError: yourdfpy cannot parse the robot's URDF.
    """
    import io

    import yourdfpy

    path = Path(robot.description.path)
    try:
        urdf = yourdfpy.URDF.load(
            io.BytesIO(robot.description.xml.encode("utf-8")),  # any format's URDF of the tree
            load_meshes=False,
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises many types for bad files
        raise UrdfError(
            f"{path}: cannot read the visual geometry ({type(exc).__name__}: {exc})"
        ) from None
    named = {m.name: m for m in urdf.robot.materials if m.name}
    shapes: list[VisualShape] = []
    missing: set[str] = set()
    for link in urdf.robot.links:
        for k, vis in enumerate(link.visuals):
            origin = np.array(vis.origin, dtype=float) if vis.origin is not None else np.eye(4)
            rgba = (0.7, 0.7, 0.7, 1.0)
            mat = vis.material
            if mat is not None:
                color = (
                    mat.color
                    if mat.color is not None
                    else getattr(named.get(mat.name), "color", None)
                )
                if color is not None:
                    rgba = tuple(float(c) for c in np.clip(color.rgba, 0.0, 1.0))  # type: ignore[assignment]
            g = vis.geometry
            name = f"visual_{k}"
            if g.box is not None:
                shapes.append(
                    VisualShape(
                        link.name, name, "box", tuple(float(s) for s in g.box.size), origin, rgba
                    )
                )
            elif g.cylinder is not None:
                shapes.append(
                    VisualShape(
                        link.name,
                        name,
                        "cylinder",
                        (float(g.cylinder.radius), float(g.cylinder.length)),
                        origin,
                        rgba,
                    )
                )
            elif g.sphere is not None:
                shapes.append(
                    VisualShape(link.name, name, "sphere", (float(g.sphere.radius),), origin, rgba)
                )
            elif g.mesh is not None:
                scale = g.mesh.scale
                s = (
                    (1.0, 1.0, 1.0)
                    if scale is None
                    else tuple(float(v) for v in np.broadcast_to(scale, (3,)))
                )
                mesh_file = _mesh_path(g.mesh.filename, path.parent)
                if mesh_file.is_file() or mesh_file.suffix.lower() not in _MESH_SUFFIXES:
                    shapes.append(
                        VisualShape(link.name, name, "mesh", s, origin, rgba, mesh_file=mesh_file)
                    )
                else:
                    missing.add(link.name)
    # primitives where geometry is missing: links whose meshes are absent, or every link
    # of a model that has no drawable visual at all
    drawn = {sh.link for sh in shapes}
    bare = (missing - drawn) if drawn else {lk.name for lk in urdf.robot.links}
    return tuple(shapes) + _sticks(robot, urdf, bare)


#: Mesh formats the viewer draws.
_MESH_SUFFIXES = (".stl", ".obj", ".dae")
#: Radius of the primitive sticks drawn for links without geometry [m].
STICK_RADIUS = 0.006


def _stick(link: str, name: str, p: FloatArray) -> VisualShape | None:
    """A cylinder from the link origin to ``p`` (link frame), or ``None`` for a point."""
    length = float(np.linalg.norm(p))
    if length < 1e-6:
        return None
    z = p / length
    a = np.cross([0.0, 0.0, 1.0], z)
    if np.linalg.norm(a) < 1e-12:
        R = np.eye(3) if z[2] > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        R = pin.exp3(a / np.linalg.norm(a) * math.acos(float(np.clip(z[2], -1.0, 1.0))))
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = 0.5 * p
    return VisualShape(link, name, "cylinder", (STICK_RADIUS, length), T, (0.55, 0.6, 0.7, 1.0))


def _sticks(robot: RobotModel, urdf: Any, bare: set[str]) -> tuple[VisualShape, ...]:
    """Primitives for links without drawable geometry (no visual, or its mesh file is missing).

    Each such link gets a sphere at its origin and a stick to every child
    joint and loop-joint side it carries, so third-party models whose meshes
    are absent still show their skeleton.
    """
    out: list[VisualShape] = []
    ends: dict[str, list[FloatArray]] = {lk: [] for lk in bare}
    for j in urdf.robot.joints:
        if j.parent in ends and j.origin is not None:
            ends[j.parent].append(np.asarray(j.origin, dtype=float)[:3, 3])
    for lp in robot.description.loops:
        for lk, T in ((lp.link1, lp.origin1), (lp.link2, lp.origin2)):
            if lk in ends:
                ends[lk].append(np.asarray(T, dtype=float)[:3, 3])
    for lk, pts in ends.items():
        if not pts:
            continue  # a frame-only link (tool, cut side): nothing to draw
        out.append(
            VisualShape(
                lk,
                "stick_origin",
                "sphere",
                (1.6 * STICK_RADIUS,),
                np.eye(4),
                (0.4, 0.45, 0.55, 1.0),
            )
        )
        for k, p in enumerate(pts):
            st = _stick(lk, f"stick_{k}", p)
            if st is not None:
                out.append(st)
    return tuple(out)


def _hex(rgba: Sequence[float]) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _material(rgba: Sequence[float]) -> Any:
    mg = meshcat_module().geometry

    return mg.MeshLambertMaterial(color=_hex(rgba), opacity=float(rgba[3]))


def _geometry(shape: VisualShape) -> tuple[Any, FloatArray] | None:
    """meshcat geometry of a shape and the extra transform it needs (None: not drawable)."""
    mg = meshcat_module().geometry

    if shape.kind == "box":
        return mg.Box(list(shape.size)), np.eye(4)
    if shape.kind == "cylinder":
        radius, length = shape.size
        return mg.Cylinder(length, radius), _Y_TO_Z
    if shape.kind == "sphere":
        return mg.Sphere(shape.size[0]), np.eye(4)
    if shape.mesh_file is None:
        return None
    loaders = {".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry, ".dae": mg.DaeMeshGeometry}
    loader = loaders.get(shape.mesh_file.suffix.lower())
    if loader is None or not shape.mesh_file.is_file():
        why = (
            "missing"
            if loader is not None
            else f"unsupported format (supported: {', '.join(loaders)})"
        )
        warnings.warn(
            f"{shape.link}/{shape.name}: mesh {shape.mesh_file} not drawn ({why})", stacklevel=3
        )
        return None
    return loader.from_file(str(shape.mesh_file)), np.diag([*shape.size, 1.0])


def _rot_z(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array(
        [[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )


def _translation(p: Sequence[float]) -> FloatArray:
    T = np.eye(4)
    T[: len(p), 3] = p
    return T


def _is_frame(target: Any) -> bool:
    """Whether ``target`` is one frame of a meshcat animation (not a live visualizer)."""
    return isinstance(target, meshcat_module().animation.AnimationFrameVisualizer)


def set_pose(target: Any, matrix: FloatArray, scale: Sequence[float] | None = None) -> None:
    """Set a rigid transform (and optionally a scale) on a visualizer node or animation frame.

    Animation frames get separate ``position``/``quaternion``/``scale`` tracks
    (meshcat's animation tracks cannot carry a scaled matrix); a live node
    gets the product ``matrix · diag(scale)``.
    """
    if _is_frame(target):
        target.set_transform(matrix)
        if scale is not None:
            target.set_property("scale", "vector3", [float(s) for s in scale])
    else:
        M = matrix if scale is None else matrix @ np.diag([*map(float, scale), 1.0])
        target.set_transform(M)


def _set_position(target: Any, p: Sequence[float], scale: Sequence[float]) -> None:
    if _is_frame(target):
        target.set_property("position", "vector3", [float(v) for v in p])
        target.set_property("scale", "vector3", [float(s) for s in scale])
    else:
        target.set_transform(_translation(p) @ np.diag([*map(float, scale), 1.0]))


class RobotScene:
    """The URDF visuals of a robot attached to its Pinocchio BODY frames.

    Args:
        robot: The robot.
        shapes: Visuals to draw (default :func:`read_visuals`).
    """

    def __init__(self, robot: RobotModel, shapes: Sequence[VisualShape] | None = None):
        self.robot = robot
        self.shapes = tuple(read_visuals(robot) if shapes is None else shapes)
        model = robot.model
        self._data = model.createData()
        self.link_frame_ids: dict[str, int] = {}
        for shape in self.shapes:
            if shape.link in self.link_frame_ids:
                continue
            if not model.existFrame(shape.link, pin.FrameType.BODY):
                raise UrdfError(
                    f"{robot.description.path}: visual of link {shape.link!r} has no Pinocchio body frame"
                )
            self.link_frame_ids[shape.link] = model.getFrameId(shape.link, pin.FrameType.BODY)
        #: Links whose frame moves with q (not welded to the universe).
        self.moving_links = tuple(
            n for n, f in self.link_frame_ids.items() if model.frames[f].parentJoint != 0
        )
        #: How task coordinates are drawn (the task point, the paths).
        self.points = TaskPoints(robot, self.placements(robot.q_home)[1])

    @property
    def link_names(self) -> tuple[str, ...]:
        """Links with visual geometry."""
        return tuple(self.link_frame_ids)

    def placements(self, q: FloatArray) -> tuple[dict[str, FloatArray], FloatArray]:
        """World placements of the visual links and of the task frame at ``q``.

        Returns:
            ``({link: (4, 4)}, (4, 4))``.
        """
        model, data = self.robot.model, self._data
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        links = {n: data.oMf[f].homogeneous.copy() for n, f in self.link_frame_ids.items()}
        return links, data.oMf[self.robot.task_frame_id].homogeneous.copy()

    def draw(self, vis: Any) -> None:
        """Create the link nodes under ``vis`` (e.g. ``viewer["ccrobot/robot"]``)."""
        mg = meshcat_module().geometry

        for shape in self.shapes:
            made = _geometry(shape)
            if made is None:
                continue
            geom, extra = made
            node = vis[shape.link][shape.name]
            node.set_object(geom, _material(shape.rgba))
            node.set_transform(shape.origin @ extra)
        radius = 0.006
        vis["task_point"].set_object(
            mg.Sphere(radius), mg.MeshLambertMaterial(color=_COLORS["task_point"])
        )
        # the task-frame axes (x red, y green) show the platform yaw
        vis["task_point"]["axes"].set_object(mg.triad(0.05))

    def pose(self, vis: Any, q: FloatArray, *, moving_only: bool = False) -> FloatArray:
        """Place the link nodes for configuration ``q``; returns the task-frame placement (4, 4)."""
        links, task = self.placements(q)
        for name, M in links.items():
            if moving_only and name not in self.moving_links:
                continue
            set_pose(vis[name], M)
        marker = task.copy()
        marker[:3, 3] = self.points.of_frame(task)
        set_pose(vis["task_point"], marker)
        return task


@dataclass(frozen=True)
class SceneOptions:
    """Appearance of a run scene.

    Attributes:
        force_scale: Arrow length per unit force [m/N]; ``None`` picks
            :data:`DEFAULT_FORCE_SCALE` unless the 99th percentile of ``|F|``
            would then be longer than :data:`MAX_TYPICAL_ARROW`, in which
            case the largest 1-2-5 step keeping it shorter.
        show_actual: Draw the measured path ``x`` as well as ``x_d``, ``x_c``.
        max_polyline_points: Polylines are decimated to at most this many vertices.
        wall_length: Length of the wall box along the surface [m] (0: from the robot's size).
    """

    force_scale: float | None = None
    show_actual: bool = True
    max_polyline_points: int = 2000
    wall_length: float = 0.0

    def __post_init__(self) -> None:
        if self.force_scale is not None and not (
            math.isfinite(self.force_scale) and self.force_scale > 0
        ):
            raise ConfigError(f"force_scale={self.force_scale}: must be a finite number > 0 [m/N]")
        if self.max_polyline_points < 2:
            raise ConfigError(f"max_polyline_points={self.max_polyline_points}: must be >= 2")
        if not (math.isfinite(self.wall_length) and self.wall_length >= 0):
            raise ConfigError(f"wall_length={self.wall_length}: must be a finite number >= 0 [m]")


def _decimated(n: int, max_points: int) -> NDArray[np.int64]:
    """At most ``max_points`` row indices spread evenly over ``n`` rows (first and last kept)."""
    if not n:
        return np.zeros(0, dtype=np.int64)
    return np.unique(np.linspace(0, n - 1, min(n, max_points)).round().astype(np.int64))


def _polyline(points: FloatArray, color: int) -> Any:
    """A line through world points ``points`` (N, 3) [m]."""
    mg = meshcat_module().geometry

    pts = np.asarray(points, dtype=np.float32).T.copy()
    return mg.Line(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=color, linewidth=2.0))


def _frame_along(d: FloatArray) -> FloatArray:
    """A rotation (3, 3) whose x axis is the unit vector ``d``; its y axis is horizontal
    (``ẑ × d``) unless ``d`` is vertical, so an in-plane ``d`` gives the rotation about z."""
    x = np.asarray(d, dtype=float)
    y = np.array([-x[1], x[0], 0.0])
    if np.linalg.norm(y) < 1e-9:
        y = np.array([0.0, 1.0, 0.0]) - x[1] * x
    y = y / np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


class TaskPoints:
    """World points [m] that draw task coordinates, for any task.

    With position axes in the task, the point is the task-frame origin: the
    coordinates present replace those of the home origin, and an absent ``z``
    (a planar robot) is lifted by :data:`OVERLAY_HEIGHT` above it. A task of
    angles only (the ankle: ``roll pitch``) is drawn by the tip of a pointer of the
    robot's characteristic length ``L`` ahead of and below the task frame (where a
    foot's toe is): ``p₀ + R(rpy) L (1, 0, −1)/√2``, the angles present replacing
    those of home. Any rotation moves the tip except one about the pointer itself
    (a pointer along x would not show roll).

    Args:
        robot: The robot.
        home: Task-frame placement at ``q_home`` (4, 4).
    """

    def __init__(self, robot: RobotModel, home: FloatArray):
        from ccrobot.model.rpy import TASK_COORDINATES, rpy_of

        coords = robot.task_coordinates
        self.p0 = np.asarray(home[:3, 3], dtype=float).copy()
        self.rpy0 = rpy_of(np.asarray(home[:3, :3], dtype=float))
        # (task index, world axis) of x y z; (task index, rpy index) of roll pitch yaw
        where = [(i, TASK_COORDINATES.index(c)) for i, c in enumerate(coords)]
        self.pos = [(i, k) for i, k in where if k < 3]
        self.ang = [(i, k - 3) for i, k in where if k >= 3]
        #: Pointer of an angles-only task in the task frame [m] (zero with position axes).
        self.pointer = (
            np.zeros(3)
            if self.pos
            else float(robot.characteristic_length) * np.array([1.0, 0.0, -1.0]) / math.sqrt(2.0)
        )
        self.lift = OVERLAY_HEIGHT if self.pos and "z" not in coords else 0.0

    def of_coordinates(self, X: FloatArray) -> FloatArray:
        """Points (N, 3) of task coordinates ``X`` (N, n_task)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        p = np.tile(self.p0, (len(X), 1))
        for i, a in self.pos:
            p[:, a] = X[:, i]
        if not self.pos:
            rpy = np.tile(self.rpy0, (len(X), 1))
            for i, a in self.ang:
                rpy[:, a] = X[:, i]
            p += np.array([pin.rpy.rpyToMatrix(*r) @ self.pointer for r in rpy])
        p[:, 2] += self.lift
        return p

    def of_frame(self, T: FloatArray) -> FloatArray:
        """The point (3,) of a task-frame placement ``T`` (4, 4)."""
        p = np.asarray(T[:3, 3], dtype=float) + T[:3, :3] @ self.pointer
        return p + np.array([0.0, 0.0, self.lift])

    def force(self, F: FloatArray) -> FloatArray:
        """The force (..., 3) in world axes from task wrenches ``F`` (..., n_task): their
        position entries (moments on angle axes are not drawn)."""
        F = np.asarray(F, dtype=float)
        f = np.zeros(F.shape[:-1] + (3,))
        for i, a in self.pos:
            f[..., a] = F[..., i]
        return f


class RunScene:
    """Everything :mod:`ccrobot.viz.animate` draws for one run.

    Args:
        run: A loaded run (:func:`ccrobot.experiments.runner.load_run`).
        robot: Its robot (default: ``load_scenario_robot(run.config)``).
        options: Appearance.

    Raises:
        ConfigError: the log lacks ``t``/``q``/``x`` or its ``q`` does not fit the robot.
    """

    def __init__(
        self, run: RunResult, robot: RobotModel | None = None, options: SceneOptions | None = None
    ):
        from ccrobot.model.loader import load_scenario_robot

        self.run = run
        self.robot = robot if robot is not None else load_scenario_robot(run.config)
        self.options = options or SceneOptions()
        log = run.log
        for key in ("t", "q", "x"):
            if key not in log:
                raise ConfigError(f"the run log has no {key!r} array (keys: {sorted(log)})")
        self.t = np.asarray(log["t"], dtype=float)
        self.q = np.asarray(log["q"], dtype=float)
        if self.q.ndim != 2 or self.q.shape[1] != self.robot.n_tree or len(self.q) != len(self.t):
            raise ConfigError(
                f"log q has shape {self.q.shape}; robot {self.robot.name!r} needs ({len(self.t)}, {self.robot.n_tree})"
            )
        self.robot_scene = RobotScene(self.robot)
        n_task = self.robot.n_task
        self.F = (
            np.asarray(log["F"], dtype=float) if "F" in log else np.zeros((len(self.t), n_task))
        )
        self.env_kind = str(run.config["environment.kind"])
        self.points = self.robot_scene.points
        #: Arrow length per unit force [m/N].
        self.force_scale = self.options.force_scale or auto_force_scale(self.points.force(self.F))
        #: Environment rest pose x_env (mass-spring-damper) [m, rad].
        self.rest_pose = self._rest_pose()
        # a detached mass-spring-damper is inert (sim/environment): no spring to draw
        self._spring = self.env_kind == "mass_spring_damper" and bool(
            run.config["environment.attached"]
        )

    @property
    def n_samples(self) -> int:
        return len(self.t)

    def sample_indices(self, fps: float) -> NDArray[np.int64]:
        """Log rows nearest to the frame times ``k / fps`` over the run."""
        if not (math.isfinite(fps) and fps > 0):
            raise ConfigError(f"fps={fps}: must be a finite number > 0")
        if self.n_samples == 0:
            return np.zeros(0, dtype=np.int64)
        t0, t1 = float(self.t[0]), float(self.t[-1])
        frames = t0 + np.arange(int(math.floor((t1 - t0) * fps + 1e-9)) + 1) / fps
        idx = np.clip(np.searchsorted(self.t, frames), 0, self.n_samples - 1)
        prev = np.clip(idx - 1, 0, self.n_samples - 1)
        closer = np.abs(self.t[prev] - frames) < np.abs(self.t[idx] - frames)
        return np.where(closer, prev, idx).astype(np.int64)

    # ------------------------------------------------------------------ static parts
    def _extent(self) -> float:
        q0 = self.q[0] if self.n_samples else self.robot.q_home
        links, _ = self.robot_scene.placements(q0)
        home = self.points.of_coordinates(self.robot.home_pose)[0]
        pts = np.array([M[:3, 3] for M in links.values()] + [home])
        return float(max(*np.ptp(pts, axis=0), 0.2))

    def _rest_pose(self) -> FloatArray:
        rest = list(self.run.config["environment.rest_pose"])
        if rest:
            return np.asarray(rest, dtype=float)
        if "x_env" in self.run.log and len(self.run.log["x_env"]):
            return np.asarray(self.run.log["x_env"][0], dtype=float)
        return np.asarray(self.robot.home_pose, dtype=float)

    def wall_transform(self) -> tuple[FloatArray, tuple[float, float, float]]:
        """Placement and size of the wall box: its face on ``n·p = offset``, behind it.

        A wall with a vertical component in its normal (a floor under the Delta) is a
        plate of the same size with its face on the surface; a vertical wall (the
        planar robots') stands on the plane of motion.
        """
        from ccrobot.experiments.build import wall_normal_world

        n3 = wall_normal_world(self.run.config, self.robot)
        offset = float(self.run.config["environment.wall_offset"])
        if abs(float(n3[2])) > 1e-12:
            return self._floor_transform(n3, offset)
        n = n3[:2] / float(np.linalg.norm(n3[:2]))
        coords = self.robot.task_coordinates
        home = np.array(
            [float(self.robot.home_pose[coords.index(c)]) if c in coords else 0.0 for c in "xy"]
        )
        foot = home + (offset - n @ home) * n  # point of the surface nearest home
        thickness, height = 0.02, 0.04
        length = self.options.wall_length or 1.5 * self._extent()
        T = np.eye(4)
        T[:2, 0] = n
        T[:2, 1] = [-n[1], n[0]]
        T[:2, 3] = foot - 0.5 * thickness * n
        T[2, 3] = 0.5 * height - 0.01
        return T, (thickness, length, height)

    def _floor_transform(
        self, n: FloatArray, offset: float
    ) -> tuple[FloatArray, tuple[float, float, float]]:
        """A plate whose face lies on ``n·p = offset`` (``n`` in world axes, not horizontal)."""
        coords = self.robot.task_coordinates
        home = np.array(
            [float(self.robot.home_pose[coords.index(c)]) if c in coords else 0.0 for c in "xyz"]
        )
        foot = home + (offset - n @ home) * n
        # two unit vectors in the plate: world x made orthogonal to n, and n × that
        u = np.array([1.0, 0.0, 0.0]) - n[0] * n
        if np.linalg.norm(u) < 1e-9:
            u = np.array([0.0, 1.0, 0.0]) - n[1] * n
        u = u / np.linalg.norm(u)
        thickness = 0.02
        length = self.options.wall_length or 1.5 * self._extent()
        T = np.eye(4)
        T[:3, 0] = n
        T[:3, 1] = u
        T[:3, 2] = np.cross(n, u)
        T[:3, 3] = foot - 0.5 * thickness * n
        return T, (thickness, length, length)

    def draw(self, vis: Any) -> None:
        """Create every node under ``vis`` and pose it at the first sample."""
        mg = meshcat_module().geometry

        root = vis[ROOT]
        self.robot_scene.draw(root["robot"])
        env = root["environment"]
        if self.env_kind == "wall":
            T, size = self.wall_transform()
            env["wall"].set_object(
                mg.Box(list(size)), mg.MeshLambertMaterial(color=_COLORS["wall"], opacity=0.6)
            )
            env["wall"].set_transform(T)
        elif self.env_kind == "mass_spring_damper":
            rest = self.rest_pose
            radius = 0.04
            env["rest"].set_object(
                mg.Cylinder(0.004, radius),
                mg.MeshLambertMaterial(color=_COLORS["environment"], opacity=0.35),
            )
            yaw = (
                float(rest[self.robot.task_coordinates.index("yaw")])
                if "yaw" in self.robot.task_coordinates
                else 0.0
            )
            env["rest"].set_transform(
                _translation(self.points.of_coordinates(rest)[0]) @ _rot_z(yaw) @ _Y_TO_Z
            )
        if self._spring:
            unit = np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]], dtype=np.float32)
            env["spring"].set_object(
                mg.Line(
                    mg.PointsGeometry(unit),
                    mg.LineBasicMaterial(color=_COLORS["environment"], linewidth=2.0),
                )
            )
        traj = root["trajectory"]
        log = self.run.log
        m = self.options.max_polyline_points
        rows = _decimated(self.n_samples, m)

        def path(key: str) -> FloatArray:
            return self.points.of_coordinates(np.asarray(log[key])[rows])

        if "xd" in log:
            traj["desired"].set_object(_polyline(path("xd"), _COLORS["desired"]))
        if "xc" in log and not ("xd" in log and np.allclose(log["xc"], log["xd"])):
            traj["commanded"].set_object(_polyline(path("xc"), _COLORS["commanded"]))
        if self.options.show_actual:
            traj["actual"].set_object(_polyline(path("x"), _COLORS["actual"]))
        force = root["force"]
        shaft_r, head_r, head_len = ARROW_SHAFT_RADIUS, ARROW_HEAD_RADIUS, ARROW_HEAD_LENGTH
        mat = mg.MeshLambertMaterial(color=_COLORS["force"])
        force["shaft"]["geometry"].set_object(mg.Cylinder(1.0, shaft_r), mat)
        force["shaft"]["geometry"].set_transform(_translation([0.5, 0.0, 0.0]) @ _Y_TO_X)
        force["head"]["geometry"].set_object(
            mg.Cylinder(head_len, radiusTop=0.0, radiusBottom=head_r), mat
        )
        force["head"]["geometry"].set_transform(_translation([0.5 * head_len, 0.0, 0.0]) @ _Y_TO_X)
        home = self.points.of_coordinates(self.robot.home_pose)[0]
        root.set_transform(_translation([-float(home[0]), -float(home[1]), 0.0]))
        set_camera(vis, self._extent())
        if self.n_samples:
            self.pose(vis, 0, moving_only=False)

    # ------------------------------------------------------------------ moving parts
    def pose(self, vis: Any, k: int, *, moving_only: bool = True) -> None:
        """Pose every moving node at log row ``k`` on a visualizer or an animation frame."""
        root = vis[ROOT]
        task = self.robot_scene.pose(root["robot"], self.q[k], moving_only=moving_only)
        p = self.points.of_frame(task)
        if self._spring:
            rest = self.points.of_coordinates(self.rest_pose)[0]
            d = p - rest
            length = float(np.linalg.norm(d))
            T = _translation(rest)
            if length > 0:
                T[:3, :3] = _frame_along(d / length)
            set_pose(root["environment"]["spring"], T, [max(length, _TINY), 1.0, 1.0])
        self._pose_force(root["force"], p, self.F[k])

    def _pose_force(self, node: Any, p: FloatArray, F: FloatArray) -> None:
        f = self.points.force(F)
        mag = float(np.linalg.norm(f))
        length = self.force_scale * mag if mag > FORCE_THRESHOLD else 0.0
        head_len = ARROW_HEAD_LENGTH
        head = min(1.0, length / head_len) if length > 0 else _TINY
        shaft = max(length - head_len, _TINY)
        T = _translation(p)
        if mag > 0:
            T[:3, :3] = _frame_along(f / mag)
        set_pose(node, T)
        set_pose(node["shaft"], np.eye(4), [shaft, 1.0, 1.0])
        _set_position(
            node["head"], [max(length - head * head_len, 0.0), 0.0, 0.0], [head, head, head]
        )

    def summary(self) -> dict[str, Any]:
        """JSON-friendly description of the scene (robot, links and visual sizes, environment)."""
        return {
            "robot": self.robot.name,
            "scenario": self.run.config.name,
            "links": list(self.robot_scene.link_names),
            "visuals": [s.describe() for s in self.robot_scene.shapes],
            "environment": self.env_kind,
            "duration_s": float(self.t[-1] - self.t[0]) if self.n_samples else 0.0,
            "force_scale_m_per_N": self.force_scale,
        }


def auto_force_scale(forces: FloatArray) -> float:
    """Arrow scale for forces ``forces`` (N, k) [N], k ≤ 3 components: see :class:`SceneOptions` [m/N]."""
    f = np.asarray(forces, dtype=float).reshape(len(forces), -1)
    mags = np.linalg.norm(f, axis=1) if f.shape[1] else np.zeros(0)
    mags = mags[np.isfinite(mags)]
    typical = float(np.percentile(mags, 99)) if mags.size else 0.0
    if typical * DEFAULT_FORCE_SCALE <= MAX_TYPICAL_ARROW:
        return DEFAULT_FORCE_SCALE
    limit = MAX_TYPICAL_ARROW / typical
    exp = math.floor(math.log10(limit))
    step = max(m for m in (1.0, 2.0, 5.0) if m * 10.0**exp <= limit * (1 + 1e-12))
    return step * 10.0**exp


def set_camera(vis: Any, extent: float) -> None:
    """Look at the world origin from above and in front (−y), far enough to see ``extent`` [m].

    meshcat's orbit controls always turn about the world origin, so
    :meth:`RunScene.draw` shifts its root node to put the robot's home there.
    The camera lives under ``/Cameras/default/rotated``, a y-up frame
    (three.js convention) rotated into the z-up world: its ``(x, up, toward
    the viewer)`` position ``(0, 0.9 d, 0.6 d)`` is ``(0, −0.6 d, 0.9 d)`` in the world.
    """
    d = 1.4 * float(extent)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.9 * d, 0.6 * d])


__all__ = [
    "DEFAULT_FORCE_SCALE",
    "ROOT",
    "RobotScene",
    "RunScene",
    "SceneOptions",
    "VisualShape",
    "auto_force_scale",
    "meshcat_module",
    "read_visuals",
    "set_camera",
    "set_pose",
]
