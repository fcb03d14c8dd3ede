"""MJCF (MuJoCo XML) import: a closed-chain model read into a :class:`RobotDescription`.

MuJoCo writes a closed chain as a kinematic tree of ``<body>`` elements plus
``<equality>`` constraints that close the loops. This module reads that
with ``xml.etree`` (no MuJoCo needed) and produces what every ccrobot loader
produces: URDF text of the open tree (``RobotDescription.xml``, which
Pinocchio reads), the loop cuts, the actuated joints, named frames and
notes. Semantics follow MuJoCo's XML reference:

* **Frames.** ``pos`` plus at most one of ``quat`` (w x y z), ``axisangle``,
  ``euler`` (sequence ``<compiler eulerseq>``, lower case intrinsic, upper
  case extrinsic), ``xyaxes``, ``zaxis``; angles in degrees unless
  ``<compiler angle="radian">`` (MuJoCo's default is degree). ``<frame>``
  meta-elements compose. Geoms and sites may use ``fromto`` (centre between
  the points, z along the segment: towards the *first* point, as MuJoCo's
  compiler does).
* **Defaults.** ``<default>`` classes (nested, inheriting) for ``joint``,
  ``geom``, ``site``, the equality and the actuator elements; the active class
  is the element's ``class``, else the nearest ``childclass`` of an enclosing
  body or frame, else ``main``.
* **Joints.** ``hinge`` only (ccrobot trees are 1-DOF revolute): ``slide``,
  ``ball`` and ``free`` raise :class:`~ccrobot.errors.UrdfError`. A body
  without joints is welded to its parent (a URDF ``fixed`` joint). Several
  hinges in one body are applied in order, each about its axis through its
  ``pos`` in the body frame as moved by the previous ones (a universal joint
  is two). A URDF child frame sits on its joint, so each hinge gets a
  massless link ``<body>__<joint>`` at its ``pos`` and the body's link follows
  the last one by a fixed joint at ``−pos`` (a single hinge at ``pos = 0``
  drives the body's link directly): every body's link frame is its MuJoCo
  body frame, and its inertial, sites and children keep their coordinates.
  ``damping`` → ``JointSpec.damping`` [N m s/rad],
  ``frictionloss`` → ``friction`` [N m]. A hinge's ``ref`` is folded into the
  URDF origin so that ccrobot's ``q`` *is* MuJoCo's ``qpos`` (same angles,
  same ranges); the model is defined at ``q = ref`` (MuJoCo's ``qpos0``).
* **Inertia.** ``<inertial pos [orientation] mass diaginertia|fullinertia>``;
  without it (``<compiler inertiafromgeom="auto">``) the body's mass and
  inertia come from its geoms in ``inertiagrouprange``: sphere, box,
  capsule, cylinder and ellipsoid from ``size`` or ``fromto`` and ``density``
  (default 1000 kg/m³) or ``mass``, summed about the common centre of mass.
  Mesh geoms are not integrated: a body that would take its inertia from a
  mesh raises ``UrdfError`` (give it an ``<inertial>``; a missing mesh file is
  named). ``boundmass``, ``boundinertia``, ``balanceinertia`` and
  ``settotalmass`` are applied as MuJoCo does.
* **Loops** (``<equality>``). ``<connect body1 body2 anchor>``: anchor in
  body1, and the body2 point where the anchor sits at ``qpos0`` → a
  ``spherical`` cut (3 rows); ``<connect site1 site2>``: the two sites' origins.
  ``<weld body1 body2 [anchor] [relpose]>``: body1's point ``relpose[:3]``
  (body1 frame) on body2's ``anchor`` (body2 frame), body2 turned by
  ``relpose[3:]`` relative to body1; both from ``qpos0`` when that quaternion
  is zero → a ``fixed`` cut (6 rows); the site form aligns the two site frames; ``torquescale="0"`` makes it a connect. A
  hinge written as two connects on its axis becomes two spherical cuts: the
  row reduction at home (:mod:`ccrobot.model.closure`) keeps the 5
  independent rows. A body2 left out is the world. Loops may be open at
  ``q = 0`` (third-party files; assembly finds a closed home).
* **Actuation.** ``<motor joint gear ctrlrange|forcerange>`` in file order →
  ``actuated``. ccrobot commands *joint torques*: the gear is folded in, and
  the effort limit is ``|gear| · min(max|ctrlrange|, max|forcerange|)`` over
  the ranges that are limited (and the joint's ``actuatorfrcrange``);
  ``inf`` when none is. Other actuators (``position``, ``velocity``,
  ``general``, …) and motors on tendons or sites are skipped with a note.
* **Frames and task.** Every body is a link; every named site is a frame
  (``frames[name] = (link, placement)``). A site named ``task`` gives a
  default :class:`TaskSpec` (coordinates ``x y z``; callers override them).
* **World.** The URDF root is a link ``world``; each top-level body hangs from
  it (MuJoCo welds a joint-less top-level body to the world; Pinocchio 4.1's
  own MJCF parser keeps only the first top-level body, this reader keeps all).
* **Notes, not errors.** A mesh file that does not exist and is only drawn
  (``mesh X not found; drawn as primitives``), gravity other than
  (0, 0, −9.81) (ccrobot takes gravity from the scenario's
  ``plant.gravity``), ``armature``/``stiffness`` (not modelled), skipped
  actuators, inactive constraints, tendons, loops open at ``qpos0``.

``q`` follows Pinocchio's joint order (depth first, siblings by joint name),
not MuJoCo's ``qpos`` order: map by joint name. Unsupported content
(``slide``/``ball``/``free`` joints, ``<composite>``, ``<flexcomp>``,
``<attach>``, ``<replicate>``, joint/tendon equality constraints, shell
inertia, inertia from meshes or height fields) raises ``UrdfError`` naming
the element and its line; bad attribute values likewise (CLI exit code 2).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ccrobot.errors import UrdfError
from ccrobot.model.urdf import JointSpec, LoopJoint, RobotDescription, TaskSpec

FloatArray = NDArray[np.float64]

#: MuJoCo's default gravity [m/s²] (also ccrobot's).
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
#: MuJoCo's default geom density [kg/m³].
DEFAULT_DENSITY = 1000.0
#: Name of the URDF root link (MuJoCo's world body).
WORLD = "world"
#: Site whose frame becomes the default task frame.
TASK_SITE = "task"
#: Geom masses at or below this do not count (MuJoCo's ``mjEPS``) [kg].
_MJ_EPS = 1e-14
#: URDF limits of an unlimited hinge (ccrobot does not enforce position limits) [rad].
_UNLIMITED = (-math.pi, math.pi)
#: A loop whose sides are farther apart than this at qpos0 gets a note [m].
_OPEN_LOOP_NOTE = 1e-9

_ORIENTATIONS = ("quat", "axisangle", "euler", "xyaxes", "zaxis")
_GEOM_TYPES = (
    "plane",
    "hfield",
    "sphere",
    "capsule",
    "ellipsoid",
    "cylinder",
    "box",
    "mesh",
    "sdf",
)
_ACTUATORS = (
    "general",
    "motor",
    "position",
    "velocity",
    "intvelocity",
    "damper",
    "cylinder",
    "muscle",
    "adhesion",
    "dcmotor",
    "orientation",
    "pid",
    "plugin",
)
_UNSUPPORTED = ("composite", "flexcomp", "attach", "replicate", "skin")
_IGNORED_IN_BODY = ("camera", "light")


# --------------------------------------------------------------------- rotations
def _axis_rotation(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def _quat_matrix(q: FloatArray) -> FloatArray:
    """Rotation of the unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _z_to(v: FloatArray) -> FloatArray:
    """The minimal rotation taking (0, 0, 1) onto the unit ``v`` (MuJoCo's ``zaxis`` rule)."""
    axis = np.cross([0.0, 0.0, 1.0], v)
    s = float(np.linalg.norm(axis))
    # antiparallel: any perpendicular axis; MuJoCo turns about x
    axis = axis / s if s >= 1e-10 else np.array([1.0, 0.0, 0.0])
    return _axis_rotation(axis, math.atan2(s, float(v[2])))


def _rpy(R: FloatArray) -> tuple[float, float, float]:
    """URDF ``(roll, pitch, yaw)`` with ``Rz(yaw) Ry(pitch) Rx(roll) = R``.

    Yaw from the first column, then pitch and roll from what remains after
    undoing it, so the product reproduces ``R`` to rounding even near
    pitch = ±90° (where reading the three angles off independently loses
    digits).
    """
    yaw = math.atan2(R[1, 0], R[0, 0])
    M = _axis_rotation(np.array([0.0, 0.0, 1.0]), -yaw) @ R
    pitch = math.atan2(-M[2, 0], M[0, 0])
    N = _axis_rotation(np.array([0.0, 1.0, 0.0]), -pitch) @ M
    roll = math.atan2(N[2, 1], N[1, 1])
    return roll, pitch, yaw


def _T(R: FloatArray | None = None, p: FloatArray | None = None) -> FloatArray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def _inv(T: FloatArray) -> FloatArray:
    R, p = T[:3, :3], T[:3, 3]
    return _T(R.T, -R.T @ p)


def _fmt(vals: FloatArray | list[float] | tuple[float, ...]) -> str:
    return " ".join(repr(float(v) + 0.0) for v in np.asarray(vals, dtype=float).ravel())


# --------------------------------------------------------------- geom inertia
def _primitive_inertia(
    kind: str, size: FloatArray, density: float, mass: float | None
) -> tuple[float, FloatArray]:
    """``(mass [kg], principal moments [kg m²])`` of a solid primitive about its centre, geom axes.

    ``size`` is MuJoCo's (radii and half-lengths [m]); with ``mass`` given the
    density follows from the volume. The moments are ``m k`` with ``k`` from
    the shape alone. Capsule: a cylinder of length ``L = 2 size[1]`` (mass
    fraction ``f_c``) plus two hemispheres (``f_s``), each with its centroid
    ``3r/8`` from its flat face and its own transverse moment
    ``(2/5 − 9/64) r²`` per unit mass there; shifted by ``L/2 + 3r/8`` to the
    capsule centre they add ``f_s (2r²/5 + L²/4 + 3Lr/8)``.
    """
    if kind == "sphere":
        r = size[0]
        vol, k = 4.0 / 3.0 * math.pi * r**3, np.full(3, 0.4 * r * r)
    elif kind in ("box", "ellipsoid"):
        a, b, c = size[:3]
        box = kind == "box"
        vol = 8.0 * a * b * c if box else 4.0 / 3.0 * math.pi * a * b * c
        k = np.array([b * b + c * c, a * a + c * c, a * a + b * b]) / (3.0 if box else 5.0)
    elif kind == "cylinder":
        r, L = size[0], 2.0 * size[1]
        vol = math.pi * r * r * L
        k = np.array([(3 * r * r + L * L) / 12.0, (3 * r * r + L * L) / 12.0, r * r / 2.0])
    elif kind == "capsule":
        r, L = size[0], 2.0 * size[1]
        v_cyl, v_sph = math.pi * r * r * L, 4.0 / 3.0 * math.pi * r**3
        vol = v_cyl + v_sph
        f_c, f_s = v_cyl / vol, v_sph / vol
        axial = f_c * r * r / 2.0 + f_s * 0.4 * r * r
        transverse = f_c * (r * r / 4.0 + L * L / 12.0) + f_s * (
            0.4 * r * r + L * L / 4.0 + 3.0 * L * r / 8.0
        )
        k = np.array([transverse, transverse, axial])
    else:  # pragma: no cover - callers pass primitives only
        raise ValueError(kind)
    m = density * vol if mass is None else mass
    return m, m * k


# ------------------------------------------------------------------ documents
class _Doc:
    """Parsed XML with the file and line of every element (for messages)."""

    def __init__(self, path: str):
        self.path = path
        self.where: dict[int, tuple[str, int]] = {}
        self._keep: list[ET.Element] = []  # ids stay valid while the elements live

    def parse(self, text: str, file: str) -> ET.Element:
        builder = ET.TreeBuilder()
        parser = xml.parsers.expat.ParserCreate()

        def start(tag: str, attrs: dict[str, str]) -> None:
            elem = builder.start(tag, attrs)
            self.where[id(elem)] = (file, parser.CurrentLineNumber)

        parser.StartElementHandler = start
        parser.EndElementHandler = builder.end
        try:
            parser.Parse(text, True)
        except xml.parsers.expat.ExpatError as exc:
            raise UrdfError(
                f"{file}: not well-formed XML ({exc}); an MJCF file is an XML <mujoco> document"
            ) from None
        root = builder.close()
        self._keep.append(root)
        return root

    def error(self, elem: ET.Element, msg: str) -> UrdfError:
        file, line = self.where.get(id(elem), (self.path, 0))
        name = elem.get("name")
        label = f"<{elem.tag} name={name!r}>" if name else f"<{elem.tag}>"
        return UrdfError(f"{file}:{line}: {label}: {msg}")


def _floats(
    doc: _Doc, elem: ET.Element, key: str, text: str, n: int | tuple[int, int]
) -> FloatArray:
    """``text`` as ``n`` numbers (or between ``n[0]`` and ``n[1]``)."""
    try:
        vals = [float(t) for t in text.split()]
    except ValueError:
        raise doc.error(elem, f"{key}={text!r} is not a list of numbers") from None
    lo, hi = (n, n) if isinstance(n, int) else n
    if not lo <= len(vals) <= hi:
        want = str(lo) if lo == hi else f"{lo} to {hi}"
        raise doc.error(elem, f"{key}={text!r} must have {want} numbers, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise doc.error(elem, f"{key}={text!r} must be finite")
    return np.array(vals, dtype=float)


def _keyword(
    doc: _Doc,
    elem: ET.Element,
    attrs: dict[str, str],
    key: str,
    valid: tuple[str, ...],
    default: str,
) -> str:
    v = attrs.get(key, default)
    if v not in valid:
        raise doc.error(elem, f"{key}={v!r} is not one of {', '.join(valid)}")
    return v


# ------------------------------------------------------------------ the model
@dataclass
class _Hinge:
    name: str
    pos: FloatArray  # in the body frame [m]
    axis: FloatArray  # unit, body frame
    ref: float  # [rad]
    limits: tuple[float, float] | None  # [rad]
    damping: float
    friction: float
    frc_limit: float  # actuatorfrcrange bound [N m] (inf: none)
    elem: ET.Element


@dataclass
class _Body:
    name: str
    parent: _Body | None
    local: FloatArray  # placement in the parent body frame at qpos0
    world: FloatArray  # world placement at qpos0
    hinges: list[_Hinge] = field(default_factory=list)
    mass: float = 0.0
    com: FloatArray = field(default_factory=lambda: np.zeros(3))  # body frame
    inertia: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))  # about com, body axes
    sites: list[tuple[str, FloatArray, ET.Element]] = field(default_factory=list)
    visuals: list[tuple[str, tuple[float, ...], FloatArray, tuple[float, ...]]] = field(
        default_factory=list
    )


@dataclass
class _Compiler:
    degree: bool = True
    eulerseq: str = "xyz"
    meshdir: str | None = None
    assetdir: str | None = None
    strippath: bool = False
    autolimits: bool = True
    inertiafromgeom: str = "auto"
    inertiagrouprange: tuple[int, int] = (0, 5)
    boundmass: float = 0.0
    boundinertia: float = 0.0
    balanceinertia: bool = False
    settotalmass: float = -1.0


class _Reader:
    def __init__(self, text: str, path: str):
        self.path = path
        self.dir = Path(path).parent if path != "<string>" else Path.cwd()
        self.doc = _Doc(path)
        self.root = self.doc.parse(text, path)
        if self.root.tag != "mujoco":
            raise self.doc.error(self.root, "the root element must be <mujoco> for an MJCF file")
        self._expand_includes(
            self.root, {str(Path(path).resolve())} if path != "<string>" else set()
        )
        self.notes: list[str] = []
        self.compiler = _Compiler()
        self.classes: dict[str, dict[str, dict[str, str]]] = {}
        self.meshes: dict[str, tuple[Path | None, ET.Element]] = {}
        self.bodies: list[_Body] = []
        self.by_name: dict[str, _Body] = {}
        self.site_body: dict[str, tuple[_Body, FloatArray, ET.Element]] = {}
        self._missing_meshes: set[str] = set()
        # every name in the file: generated names for unnamed bodies and joints avoid them
        self._names = {e.get("name", "") for e in self.root.iter()}

    # ------------------------------------------------------------ structure
    def _expand_includes(self, parent: ET.Element, seen: set[str]) -> None:
        """Replace every ``<include file>`` by the children of the included file's root."""
        for child in list(parent):
            if child.tag != "include":
                self._expand_includes(child, seen)
                continue
            name = child.get("file")
            if not name:
                raise self.doc.error(child, "needs a file attribute")
            p = Path(name) if Path(name).is_absolute() else self.dir / name
            key = str(p.resolve())
            if key in seen:
                raise self.doc.error(
                    child, f"includes {p} a second time (MuJoCo allows each file once)"
                )
            seen.add(key)
            try:
                text = p.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise self.doc.error(child, f"cannot read the included file {p} ({exc})") from None
            inc = self.doc.parse(text, str(p))
            self._expand_includes(inc, seen)
            at = list(parent).index(child)
            parent.remove(child)
            for k, e in enumerate(list(inc)):
                parent.insert(at + k, e)

    def _num(
        self,
        elem: ET.Element,
        attrs: dict[str, str],
        key: str,
        default: float,
        *,
        lo: float | None = None,
    ) -> float:
        text = attrs.get(key)
        if text is None:
            return default
        v = float(_floats(self.doc, elem, key, text, 1)[0])
        if lo is not None and v < lo:
            raise self.doc.error(elem, f"{key}={text!r} must be >= {lo:g}")
        return v

    def _vec(
        self,
        elem: ET.Element,
        attrs: dict[str, str],
        key: str,
        n: int | tuple[int, int],
        default: list[float] | None = None,
    ) -> FloatArray:
        """Attribute ``key`` as ``n`` numbers; ``default`` when absent (None: required)."""
        text = attrs.get(key)
        if text is None:
            if default is None:
                raise self.doc.error(elem, f"needs {key}")
            return np.array(default, dtype=float)
        v = _floats(self.doc, elem, key, text, n)
        if default is not None and v.size < len(default):  # MuJoCo pads short vectors
            v = np.concatenate([v, np.array(default[v.size :], dtype=float)])
        return v

    def _angle(self, v: float) -> float:
        return math.radians(v) if self.compiler.degree else v

    def _read_compiler(self) -> None:
        c = self.compiler
        for e in self.root.findall("compiler"):
            a = e.attrib
            if a.get("coordinate", "local") != "local":
                raise self.doc.error(
                    e, "coordinate='global' is no longer supported by MuJoCo; use local frames"
                )
            if "angle" in a:
                c.degree = (
                    _keyword(self.doc, e, a, "angle", ("radian", "degree"), "degree") == "degree"
                )
            if "eulerseq" in a:
                seq = a["eulerseq"]
                if len(seq) != 3 or any(ch not in "xyzXYZ" for ch in seq):
                    raise self.doc.error(e, f"eulerseq={seq!r} must be 3 characters from xyzXYZ")
                c.eulerseq = seq
            c.meshdir = a.get("meshdir", c.meshdir)
            c.assetdir = a.get("assetdir", c.assetdir)
            if "strippath" in a:
                c.strippath = (
                    _keyword(self.doc, e, a, "strippath", ("false", "true"), "false") == "true"
                )
            if "autolimits" in a:
                c.autolimits = (
                    _keyword(self.doc, e, a, "autolimits", ("false", "true"), "true") == "true"
                )
            if "inertiafromgeom" in a:
                c.inertiafromgeom = _keyword(
                    self.doc, e, a, "inertiafromgeom", ("false", "true", "auto"), "auto"
                )
            if "inertiagrouprange" in a:
                g = _floats(self.doc, e, "inertiagrouprange", a["inertiagrouprange"], 2)
                c.inertiagrouprange = (int(g[0]), int(g[1]))
            c.boundmass = self._num(e, a, "boundmass", c.boundmass, lo=0.0)
            c.boundinertia = self._num(e, a, "boundinertia", c.boundinertia, lo=0.0)
            if "balanceinertia" in a:
                c.balanceinertia = (
                    _keyword(self.doc, e, a, "balanceinertia", ("false", "true"), "false") == "true"
                )
            c.settotalmass = self._num(e, a, "settotalmass", c.settotalmass)

    def _read_defaults(self) -> None:
        """Default classes: ``class → element kind → attributes`` (children inherit)."""
        kinds = {
            "joint": "joint",
            "geom": "geom",
            "site": "site",
            "mesh": "mesh",
            "equality": "equality",
        }
        kinds.update({a: "actuator" for a in _ACTUATORS})
        main: dict[str, dict[str, str]] = {}
        self.classes["main"] = main

        def read(section: ET.Element, own: dict[str, dict[str, str]]) -> None:
            for e in section:
                kind = kinds.get(e.tag)
                if kind is not None:
                    attrs = {k: v for k, v in e.attrib.items() if k not in ("name", "class")}
                    if kind == "actuator":  # all shortcuts set the class's one actuator, in order
                        attrs = {
                            k: v for k, v in attrs.items() if k not in ("joint", "tendon", "site")
                        }
                    own.setdefault(kind, {}).update(attrs)
            for e in section:
                if e.tag == "default":
                    name = e.get("class")
                    if not name:
                        raise self.doc.error(e, "a nested <default> needs a class name")
                    if name in self.classes:
                        raise self.doc.error(e, f"default class {name!r} is defined twice")
                    child = {k: dict(v) for k, v in own.items()}
                    self.classes[name] = child
                    read(e, child)

        for section in self.root.findall("default"):
            top = section.get("class")
            if top not in (None, "main"):
                raise self.doc.error(
                    section, "the top-level default class is 'main' and cannot be renamed"
                )
            read(section, main)

    def _attrs(self, elem: ET.Element, kind: str, cls: str) -> dict[str, str]:
        name = elem.get("class", cls)
        if name not in self.classes:
            raise self.doc.error(
                elem,
                f"class={name!r} is not a <default> class (defined: {', '.join(sorted(self.classes))})",
            )
        d = self.classes[name].get(kind, {})
        if any(k in elem.attrib for k in _ORIENTATIONS + ("fromto",)):
            # the element's own frame wins over a default one
            d = {k: v for k, v in d.items() if k not in _ORIENTATIONS + ("fromto",)}
        return {**d, **elem.attrib}

    def _read_assets(self) -> None:
        c = self.compiler
        mdir = c.meshdir if c.meshdir is not None else c.assetdir
        for asset in self.root.findall("asset"):
            for m in asset.findall("mesh"):
                file = m.get("file")
                name = m.get("name") or (Path(file).stem if file else None)
                if not name:
                    raise self.doc.error(m, "a <mesh> needs a name or a file")
                if name in self.meshes:
                    raise self.doc.error(m, f"mesh name {name!r} is used twice")
                p: Path | None = None
                if file is not None:
                    f = Path(Path(file).name) if c.strippath else Path(file)
                    if f.is_absolute():
                        p = f
                    elif mdir is not None and Path(mdir).is_absolute():
                        p = Path(mdir) / f
                    else:
                        p = self.dir / (mdir or "") / f
                self.meshes[name] = (p, m)

    # ---------------------------------------------------------------- frames
    def _frame(self, elem: ET.Element, attrs: dict[str, str]) -> FloatArray:
        """Placement from ``pos`` and one orientation attribute (MuJoCo's frame rules)."""
        pos = self._vec(elem, attrs, "pos", 3, [0.0, 0.0, 0.0])
        given = [k for k in _ORIENTATIONS if k in attrs]
        if len(given) > 1:
            raise self.doc.error(elem, f"has {' and '.join(given)}; give at most one orientation")
        R = np.eye(3)
        if given:
            key = given[0]
            if key == "quat":
                q = self._vec(elem, attrs, key, 4)
                nq = float(np.linalg.norm(q))
                if nq < 1e-14:
                    raise self.doc.error(
                        elem, f"quat={attrs[key]!r} is zero; give a unit quaternion w x y z"
                    )
                R = _quat_matrix(q / nq)
            elif key == "axisangle":
                v = self._vec(elem, attrs, key, 4)
                na = float(np.linalg.norm(v[:3]))
                if na < 1e-14:
                    raise self.doc.error(elem, f"axisangle={attrs[key]!r} has a zero axis")
                R = _axis_rotation(v[:3] / na, self._angle(float(v[3])))
            elif key == "euler":
                v = self._vec(elem, attrs, key, 3)
                for ch, ang in zip(self.compiler.eulerseq, v, strict=True):
                    Ri = _axis_rotation(np.eye(3)["xyz".index(ch.lower())], self._angle(float(ang)))
                    # lower case: about the rotated (intrinsic) axis, upper case: the fixed one
                    R = R @ Ri if ch.islower() else Ri @ R
            elif key == "xyaxes":
                v = self._vec(elem, attrs, key, 6)
                x, y = v[:3], v[3:]
                nx = float(np.linalg.norm(x))
                y = y - x * (x @ y) / (nx * nx) if nx >= 1e-14 else y
                ny = float(np.linalg.norm(y))
                if nx < 1e-14 or ny < 1e-14:
                    raise self.doc.error(
                        elem, f"xyaxes={attrs[key]!r}: the axes are zero or parallel"
                    )
                x, y = x / nx, y / ny
                R = np.column_stack([x, y, np.cross(x, y)])
            else:
                v = self._vec(elem, attrs, key, 3)
                nz = float(np.linalg.norm(v))
                if nz < 1e-14:
                    raise self.doc.error(elem, f"zaxis={attrs[key]!r} is zero")
                R = _z_to(v / nz)
        return _T(R, pos)

    def _geom_frame(
        self, elem: ET.Element, attrs: dict[str, str], size: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """``(placement, size)`` of a geom or site, ``fromto`` overriding pos/orientation."""
        if "fromto" not in attrs:
            return self._frame(elem, attrs), size
        kind = attrs.get("type", "sphere")
        if kind not in ("capsule", "cylinder", "box", "ellipsoid"):
            raise self.doc.error(
                elem, f"fromto needs type capsule, cylinder, box or ellipsoid, not {kind!r}"
            )
        if np.any(self._vec(elem, attrs, "pos", 3, [0.0, 0.0, 0.0])):
            raise self.doc.error(elem, "has both pos and fromto; give one")
        ft = self._vec(elem, attrs, "fromto", 6)
        # MuJoCo's compiler turns z towards the *first* point (its docs say the second)
        d = ft[:3] - ft[3:]
        L = float(np.linalg.norm(d))
        if L < 1e-14:
            raise self.doc.error(elem, f"fromto={attrs['fromto']!r}: the two points coincide")
        size = size.copy()
        if kind in ("box", "ellipsoid"):
            size[1], size[2] = size[0], L / 2.0
        else:
            size[1] = L / 2.0
        return _T(_z_to(d / L), (ft[:3] + ft[3:]) / 2.0), size

    # ---------------------------------------------------------------- bodies
    def _read_world(self) -> None:
        world = _Body(WORLD, None, np.eye(4), np.eye(4))
        self.bodies.append(world)
        self.by_name[WORLD] = world
        for wb in self.root.findall("worldbody"):
            geoms: list[tuple] = []
            self._contents(wb, world, np.eye(4), "main", geoms)
            for g in geoms:  # the world body takes no part in mass computations
                self._check_mesh(world, *g[:3])
                self._visual(world, *g)

    def _new_body(self, elem: ET.Element, parent: _Body, T: FloatArray, cls: str) -> None:
        name = elem.get("name") or _unique(f"body{len(self.bodies)}", self._names)
        if name in self.by_name:
            raise self.doc.error(elem, f"body name {name!r} is used twice")
        if any(ch.isspace() for ch in name):
            raise self.doc.error(elem, "a body name must not contain whitespace (URDF link names)")
        local = T @ self._frame(elem, elem.attrib)
        body = _Body(name, parent, local, parent.world @ local)
        self.bodies.append(body)
        self.by_name[name] = body
        if elem.get("mocap", "false") == "true":
            self.notes.append(f"body {name!r} is a mocap body: welded to the world")
        if self._num(elem, elem.attrib, "gravcomp", 0.0) != 0:
            self.notes.append(f"body {name!r}: gravcomp is not modelled (full gravity acts)")
        cls = elem.get("childclass", cls)
        if cls not in self.classes:
            raise self.doc.error(elem, f"childclass={cls!r} is not a <default> class")
        geoms: list[tuple] = []
        inertial = self._contents(elem, body, np.eye(4), cls, geoms)
        self._inertia(body, inertial, geoms)

    def _contents(
        self, container: ET.Element, body: _Body, T: FloatArray, cls: str, geoms: list
    ) -> tuple[ET.Element, FloatArray] | None:
        """Read the children of a body (or ``<frame>``, ``<worldbody>``) in order.

        Geoms are appended to ``geoms`` (their inertia needs the whole body);
        returns the body's ``<inertial>`` and the frame it sits in.
        """
        inertial = None
        for e in container:
            tag = e.tag
            if tag == "body":
                self._new_body(e, body, T, cls)
            elif tag == "frame":
                if e.get("childclass") and e.get("childclass") not in self.classes:
                    raise self.doc.error(
                        e, f"childclass={e.get('childclass')!r} is not a <default> class"
                    )
                inner = self._contents(
                    e, body, T @ self._frame(e, e.attrib), e.get("childclass", cls), geoms
                )
                inertial = inertial if inner is None else inner
            elif tag in ("joint", "freejoint"):
                self._joint(e, body, T, cls)
            elif tag == "geom":
                a = self._attrs(e, "geom", cls)
                kind = _keyword(self.doc, e, a, "type", _GEOM_TYPES, "sphere")
                size = self._vec(e, a, "size", (1, 3), [0.0, 0.0, 0.0])
                G, size = self._geom_frame(e, a, size)
                geoms.append((e, a, kind, T @ G, size))
            elif tag == "site":
                a = self._attrs(e, "site", cls)
                G, _ = self._geom_frame(e, a, np.zeros(3))
                name = e.get("name")
                if name:
                    if name in self.site_body:
                        raise self.doc.error(e, f"site name {name!r} is used twice")
                    body.sites.append((name, T @ G, e))
                    self.site_body[name] = (body, T @ G, e)
            elif tag == "inertial":
                if body.parent is None:
                    raise self.doc.error(e, "the world body cannot have an <inertial>")
                inertial = (e, T)
            elif tag in _UNSUPPORTED:
                raise self.doc.error(
                    e,
                    f"is not supported by ccrobot's MJCF reader (in body {body.name!r}); expand it in MuJoCo and save the model",
                )
            elif tag == "plugin":
                self.notes.append(f"body {body.name!r}: <plugin> ignored")
            elif tag not in _IGNORED_IN_BODY:
                self.notes.append(f"body {body.name!r}: <{tag}> ignored")
        return inertial

    def _joint(self, e: ET.Element, body: _Body, T: FloatArray, cls: str) -> None:
        if body.parent is None:
            raise self.doc.error(e, "joints cannot be defined in the world body")
        a = {"type": "free"} if e.tag == "freejoint" else self._attrs(e, "joint", cls)
        kind = _keyword(self.doc, e, a, "type", ("free", "ball", "slide", "hinge"), "hinge")
        if kind != "hinge":
            raise self.doc.error(
                e,
                f"in body {body.name!r} is a {kind} joint; ccrobot trees have 1-DOF revolute joints "
                "only (MJCF type='hinge'); weld the body (no joint) or model the DOF as hinges",
            )
        name = e.get("name") or _unique(f"{body.name}__hinge{len(body.hinges)}", self._names)
        if any(ch.isspace() for ch in name):
            raise self.doc.error(e, "a joint name must not contain whitespace (URDF joint names)")
        pos = T[:3, :3] @ self._vec(e, a, "pos", 3, [0.0, 0.0, 0.0]) + T[:3, 3]
        axis = T[:3, :3] @ self._vec(e, a, "axis", 3, [0.0, 0.0, 1.0])
        n = float(np.linalg.norm(axis))
        if n < 1e-14:
            raise self.doc.error(e, f"axis={a.get('axis')!r} is zero; give a direction")
        limited = self._limited(e, a, "limited", "range")
        rng = self._vec(e, a, "range", 2, [0.0, 0.0])
        limits = (self._angle(float(rng[0])), self._angle(float(rng[1]))) if limited else None
        if limits is not None and limits[0] >= limits[1]:
            raise self.doc.error(
                e, f"range={a.get('range')!r}: the lower limit must be below the upper"
            )
        damping = self._vec(e, a, "damping", (1, 3), [0.0, 0.0, 0.0])
        stiffness = self._vec(e, a, "stiffness", (1, 3), [0.0, 0.0, 0.0])
        if np.any(damping < 0):
            raise self.doc.error(e, f"damping={a.get('damping')!r} must be >= 0")
        if np.any(damping[1:] != 0):
            raise self.doc.error(
                e,
                f"damping={a.get('damping')!r}: polynomial damping is not supported (give one coefficient)",
            )
        friction = self._num(e, a, "frictionloss", 0.0, lo=0.0)
        if np.any(stiffness != 0) or any(
            float(x) != 0 for x in a.get("springdamper", "0 0").split()
        ):
            self.notes.append(
                f"joint {name!r}: the joint spring (stiffness/springdamper) is not modelled"
            )
        if self._num(e, a, "armature", 0.0) != 0:
            self.notes.append(f"joint {name!r}: armature (rotor inertia) is not modelled")
        frc = math.inf
        if self._limited(e, a, "actuatorfrclimited", "actuatorfrcrange"):
            fr = self._vec(e, a, "actuatorfrcrange", 2, [0.0, 0.0])
            frc = float(np.max(np.abs(fr)))
        body.hinges.append(
            _Hinge(
                name,
                pos,
                axis / n,
                self._angle(self._num(e, a, "ref", 0.0)),
                limits,
                float(damping[0]),
                friction,
                frc,
                e,
            )
        )

    def _limited(self, e: ET.Element, a: dict[str, str], flag: str, rng: str) -> bool:
        v = _keyword(self.doc, e, a, flag, ("false", "true", "auto"), "auto")
        if v == "auto":
            if not self.compiler.autolimits and rng in a:
                raise self.doc.error(
                    e, f"has {rng} but no {flag}; with <compiler autolimits='false'> set {flag}"
                )
            return self.compiler.autolimits and rng in a
        if v == "true" and rng not in a:
            raise self.doc.error(e, f"{flag}='true' needs {rng}")
        return v == "true"

    # --------------------------------------------------------------- inertia
    def _inertia(
        self, body: _Body, inertial: tuple[ET.Element, FloatArray] | None, geoms: list
    ) -> None:
        c = self.compiler
        from_geoms = c.inertiafromgeom == "true" or (
            c.inertiafromgeom == "auto" and inertial is None
        )
        parts = []
        for e, a, kind, G, size in geoms:
            self._check_mesh(body, e, a, kind)
            group = int(self._num(e, a, "group", 0.0))
            if from_geoms and c.inertiagrouprange[0] <= group <= c.inertiagrouprange[1]:
                part = self._geom_part(body, e, a, kind, G, size)
                if part is not None:
                    parts.append(part)
            self._visual(body, e, a, kind, G, size)
        if from_geoms:
            parts = [p for p in parts if p[0] > _MJ_EPS]
            m = sum(p[0] for p in parts)
            if m > 0:
                com = sum(p[0] * p[1] for p in parts) / m
                inertia = np.zeros((3, 3))
                for mi, ci, Ii in parts:
                    d = ci - com
                    inertia += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
                body.mass, body.com, body.inertia = m, com, inertia
        elif inertial is not None:
            self._explicit_inertial(body, *inertial)
        self._bound(body)

    def _check_mesh(self, body: _Body, e: ET.Element, a: dict[str, str], kind: str) -> None:
        mesh = a.get("mesh")
        if mesh is not None and mesh not in self.meshes:
            raise self.doc.error(
                e, f"in body {body.name!r} names mesh {mesh!r}, which is not an <asset><mesh>"
            )
        if kind == "mesh" and mesh is None:
            raise self.doc.error(
                e, f"in body {body.name!r} is a mesh geom without a mesh attribute"
            )

    def _geom_part(
        self,
        body: _Body,
        e: ET.Element,
        a: dict[str, str],
        kind: str,
        G: FloatArray,
        size: FloatArray,
    ) -> tuple[float, FloatArray, FloatArray] | None:
        """``(mass, centre, inertia about the centre in body axes)`` of a counted geom (None: massless)."""
        mesh = a.get("mesh")
        mass = self._num(e, a, "mass", 0.0, lo=0.0) if "mass" in a else None
        density = self._num(e, a, "density", DEFAULT_DENSITY, lo=0.0)
        if mass == 0.0 or (mass is None and density == 0.0) or kind == "plane":
            return None
        if a.get("shellinertia", "false") == "true":
            raise self.doc.error(
                e,
                f"in body {body.name!r}: shellinertia is not supported; give the body an <inertial>",
            )
        if mesh is not None:  # a mesh geom, or a primitive fitted to a mesh
            p = self.meshes[mesh][0]
            if p is not None and not p.is_file():
                raise self.doc.error(
                    e,
                    f"body {body.name!r}: its inertia would come from a missing mesh {mesh!r} ({p}); "
                    "give the body an <inertial> element or provide the mesh file",
                )
            raise self.doc.error(
                e,
                f"body {body.name!r}: inertia from mesh {mesh!r} is not computed by ccrobot; give the "
                "body an <inertial> element (MuJoCo writes them: load the model and save it with "
                "<compiler saveinertial='true'>)",
            )
        if kind in ("hfield", "sdf"):
            raise self.doc.error(
                e,
                f"body {body.name!r}: inertia from a {kind} geom is not supported; give the body an <inertial>",
            )
        need = {"sphere": 1, "capsule": 2, "cylinder": 2, "box": 3, "ellipsoid": 3}[kind]
        if np.any(size[:need] <= 0):
            raise self.doc.error(
                e, f"size={a.get('size')!r}: a {kind} needs {need} positive size values"
            )
        m, moments = _primitive_inertia(kind, size, density, mass)
        R = G[:3, :3]
        return m, G[:3, 3].copy(), R @ np.diag(moments) @ R.T

    def _explicit_inertial(self, body: _Body, e: ET.Element, frame: FloatArray) -> None:
        a = e.attrib
        if "pos" not in a or "mass" not in a:
            raise self.doc.error(e, f"in body {body.name!r} needs pos and mass")
        T = frame @ self._frame(e, a)
        mass = self._num(e, a, "mass", 0.0, lo=0.0)
        if "fullinertia" in a:
            if "diaginertia" in a:
                raise self.doc.error(e, "give diaginertia or fullinertia, not both")
            if any(k in a for k in _ORIENTATIONS):
                raise self.doc.error(
                    e, "fullinertia and an inertial orientation cannot both be given"
                )
            f = self._vec(e, a, "fullinertia", 6)
            Ii = np.array([[f[0], f[3], f[4]], [f[3], f[1], f[5]], [f[4], f[5], f[2]]])
            if np.linalg.eigvalsh(Ii)[0] <= 0:
                raise self.doc.error(
                    e, f"fullinertia={a['fullinertia']!r} is not positive definite"
                )
        elif "diaginertia" in a:
            dgn = self._vec(e, a, "diaginertia", 3)
            if np.any(dgn < 0):
                raise self.doc.error(e, f"diaginertia={a['diaginertia']!r} must be >= 0")
            Ii = np.diag(dgn)
        else:
            raise self.doc.error(e, f"in body {body.name!r} needs diaginertia or fullinertia")
        R = T[:3, :3]
        body.mass, body.com, body.inertia = mass, T[:3, 3].copy(), R @ Ii @ R.T

    def _bound(self, body: _Body) -> None:
        """``boundmass``/``boundinertia``/``balanceinertia`` on the principal moments."""
        c = self.compiler
        if not (c.boundmass > 0 or c.boundinertia > 0 or c.balanceinertia):
            return
        body.mass = max(body.mass, c.boundmass)
        w, V = np.linalg.eigh(0.5 * (body.inertia + body.inertia.T))
        w = np.maximum(w, c.boundinertia)
        if c.balanceinertia and (w[0] + w[1] < w[2]):
            w = np.full(3, w.mean())
        body.inertia = V @ np.diag(w) @ V.T

    def _visual(
        self,
        body: _Body,
        e: ET.Element,
        a: dict[str, str],
        kind: str,
        G: FloatArray,
        size: FloatArray,
    ) -> None:
        """URDF visuals of the drawn geoms (groups 0-2, MuJoCo's visible ones)."""
        group = int(self._num(e, a, "group", 0.0))
        rgba = tuple(float(x) for x in self._vec(e, a, "rgba", 4, [0.5, 0.5, 0.5, 1.0]))
        mesh = a.get("mesh")
        if mesh is not None:
            p = self.meshes[mesh][0]
            if p is not None and not p.is_file():
                if mesh not in self._missing_meshes:
                    self._missing_meshes.add(mesh)
                    self.notes.append(f"mesh {mesh!r} not found ({p}); drawn as primitives")
                return
            if kind == "mesh" and p is not None and group <= 2 and rgba[3] > 0:
                scale = self._vec(
                    self.meshes[mesh][1],
                    self._attrs(self.meshes[mesh][1], "mesh", "main"),
                    "scale",
                    3,
                    [1.0, 1.0, 1.0],
                )
                body.visuals.append(("mesh", (str(p.resolve()), *scale), G, rgba))
            return
        if group > 2 or rgba[3] <= 0 or kind not in ("sphere", "box", "cylinder", "capsule"):
            return
        if kind == "sphere":
            body.visuals.append(("sphere", (size[0],), G, rgba))
        elif kind == "box":
            body.visuals.append(("box", tuple(2.0 * size[:3]), G, rgba))
        else:
            body.visuals.append(("cylinder", (size[0], 2.0 * size[1]), G, rgba))
            if kind == "capsule":  # URDF has no capsule: a cylinder and two spheres
                for s in (1.0, -1.0):
                    body.visuals.append(
                        ("sphere", (size[0],), G @ _T(p=[0.0, 0.0, s * size[1]]), rgba)
                    )

    def _set_total_mass(self) -> None:
        total = sum(b.mass for b in self.bodies[1:])
        if self.compiler.settotalmass > 0 and total > 0:
            s = self.compiler.settotalmass / total
            for b in self.bodies[1:]:
                b.mass *= s
                b.inertia = b.inertia * s

    # ------------------------------------------------------------------ tree
    def _build_tree(self) -> None:
        """URDF links and joints; every body's link frame is its MuJoCo body frame.

        A URDF child frame sits on its joint: hinge ``k`` of a body gets a
        massless link ``<body>__<joint>`` at its ``pos`` (the body's own link
        when it is the last hinge and ``pos = 0``), and the body's link follows
        the last one by a fixed joint at ``−pos``. In link ``k`` the body frame
        (as moved by hinges ``1..k``) is at ``−pos_k``, so hinge ``k+1``'s
        origin is ``T(pos_{k+1} − pos_k) · R(a_{k+1}, −ref_{k+1})``.
        """
        hinge_names: set[str] = set()
        for b in self.bodies:
            for h in b.hinges:
                if h.name in hinge_names:
                    raise self.doc.error(h.elem, f"joint name {h.name!r} is used twice")
                hinge_names.add(h.name)
        links = {b.name for b in self.bodies}
        joints = set(hinge_names)
        self.links: list[str] = [WORLD]
        self.link_body: dict[str, _Body] = {WORLD: self.bodies[0]}
        self.urdf_joints: list[tuple[str, str, str, str, FloatArray, _Hinge | None]] = []
        for body in self.bodies[1:]:
            assert body.parent is not None
            prev, X = body.parent.name, body.local  # the body frame (at qpos0) in link `prev`
            for k, h in enumerate(body.hinges):
                on_body = k == len(body.hinges) - 1 and not np.any(h.pos)
                child = body.name if on_body else _unique(f"{body.name}__{h.name}", links)
                # R(a, -ref): MuJoCo turns a hinge by qpos - ref, so q = qpos
                origin = X @ _T(p=h.pos) @ _T(_axis_rotation(h.axis, -h.ref))
                self.urdf_joints.append((h.name, "revolute", prev, child, origin, h))
                if not on_body:
                    self.links.append(child)
                prev, X = child, _T(p=-h.pos)
            if prev != body.name:  # a joint-less body is welded; or the body after its last hinge
                name = _unique(f"{body.name}__fixed", joints)
                self.urdf_joints.append((name, "fixed", prev, body.name, X, None))
            self.links.append(body.name)
            self.link_body[body.name] = body

    # ----------------------------------------------------------------- loops
    def _body(self, e: ET.Element, key: str, default: str | None = None) -> _Body:
        name = e.get(key, default)
        if name is None:
            raise self.doc.error(e, f"needs {key}")
        if name not in self.by_name:
            raise self.doc.error(e, f"{key}={name!r} is not a body of the model")
        return self.by_name[name]

    def _site(self, e: ET.Element, key: str) -> tuple[_Body, FloatArray]:
        name = e.get(key)
        if name not in self.site_body:
            raise self.doc.error(e, f"{key}={name!r} is not a named site of the model")
        body, T, _ = self.site_body[name]
        return body, T

    def _read_loops(self) -> None:
        self.loops: list[LoopJoint] = []
        names = {name for name, *_ in self.urdf_joints}
        for section in self.root.findall("equality"):
            for k, e in enumerate(section):
                a = self._attrs(e, "equality", "main")
                label = e.get("name") or f"{e.tag}{k}"
                if _keyword(self.doc, e, a, "active", ("false", "true"), "true") == "false":
                    self.notes.append(
                        f"<{e.tag}> {label!r} is inactive (active='false'): not a loop"
                    )
                    continue
                if e.tag not in ("connect", "weld"):
                    raise self.doc.error(
                        e,
                        "is not supported: ccrobot closes loops with <connect> (ball joint) and "
                        "<weld> (rigid) constraints only",
                    )
                if e.tag == "connect":
                    if "body1" in e.attrib and "anchor" in e.attrib:
                        b1, b2 = self._body(e, "body1"), self._body(e, "body2", WORLD)
                        anchor = self._vec(e, e.attrib, "anchor", 3)
                        # body2's point is where the anchor sits at qpos0 (MuJoCo's rule)
                        F2 = _inv(b2.world) @ b1.world @ _T(p=anchor)
                        F1 = _T(p=anchor)
                    elif "site1" in e.attrib and "site2" in e.attrib:
                        (b1, F1), (b2, F2) = self._site(e, "site1"), self._site(e, "site2")
                    else:
                        raise self.doc.error(
                            e, "needs body1 and anchor (body2 optional) or site1 and site2"
                        )
                    kind = "spherical"
                else:
                    if "body1" in e.attrib:
                        b1, b2 = self._body(e, "body1"), self._body(e, "body2", WORLD)
                        anchor = self._vec(e, e.attrib, "anchor", 3, [0.0, 0.0, 0.0])
                        rel = self._vec(
                            e, e.attrib, "relpose", 7, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
                        )
                        F2 = _T(p=anchor)
                        if (
                            np.linalg.norm(rel[3:]) > 0
                        ):  # body1's point and body2's orientation in body1
                            F1 = _T(_quat_matrix(rel[3:] / np.linalg.norm(rel[3:])), rel[:3])
                        else:  # both from qpos0
                            F1 = _inv(b1.world) @ b2.world @ F2
                    elif "site1" in e.attrib and "site2" in e.attrib:
                        (b1, F1), (b2, F2) = self._site(e, "site1"), self._site(e, "site2")
                    else:
                        raise self.doc.error(
                            e, "needs body1 (body2, anchor, relpose optional) or site1 and site2"
                        )
                    ts = self._num(e, e.attrib, "torquescale", 1.0)
                    kind = "fixed" if ts != 0 else "spherical"  # torquescale 0: a connect
                if b1 is b2:
                    raise self.doc.error(e, f"connects body {b1.name!r} to itself")
                W1, W2 = b1.world @ F1, b2.world @ F2
                gap = float(np.linalg.norm(W1[:3, 3] - W2[:3, 3]))
                if kind == "fixed":
                    c = (np.trace(W1[:3, :3].T @ W2[:3, :3]) - 1.0) / 2.0
                    gap = max(gap, math.acos(max(-1.0, min(1.0, c))))
                if gap > _OPEN_LOOP_NOTE:
                    self.notes.append(f"loop {label!r} is open at qpos0 (gap {gap:.3g} m or rad)")
                name = _unique(label, names)
                self.loops.append(
                    LoopJoint(
                        name,
                        b1.name,
                        b2.name,
                        F1,
                        F2,
                        np.array([0.0, 0.0, 1.0]),
                        type=kind,
                    )
                )

    # ------------------------------------------------------------- actuators
    def _read_actuators(self) -> None:
        hinges = {h.name: h for b in self.bodies for h in b.hinges}
        self.actuated: list[str] = []
        self.effort: dict[str, float] = {}
        for section in self.root.findall("actuator"):
            for k, e in enumerate(section):
                label = e.get("name") or f"{e.tag}{k}"
                if e.tag not in _ACTUATORS:
                    raise self.doc.error(
                        e, f"is not an actuator element (valid: {', '.join(_ACTUATORS)})"
                    )
                if e.tag != "motor":
                    self.notes.append(
                        f"actuator {label!r} (<{e.tag}>) skipped: ccrobot's actuators are joint-torque motors"
                    )
                    continue
                joint = e.get("joint")
                if joint is None:
                    self.notes.append(f"motor {label!r} skipped: it does not drive a joint")
                    continue
                if joint not in hinges:
                    raise self.doc.error(
                        e,
                        f"joint={joint!r} is not a hinge of the model (hinges: {', '.join(hinges)})",
                    )
                if joint in self.effort:
                    raise self.doc.error(
                        e, f"joint {joint!r} already has a motor; one motor per joint"
                    )
                a = self._attrs(e, "actuator", "main")
                gear = abs(float(self._vec(e, a, "gear", (1, 6), [1.0, 0, 0, 0, 0, 0])[0]))
                bounds = [hinges[joint].frc_limit]
                for flag, key in (("ctrllimited", "ctrlrange"), ("forcelimited", "forcerange")):
                    if self._limited(e, a, flag, key):
                        r = self._vec(e, a, key, 2)
                        if r[0] > r[1]:
                            raise self.doc.error(
                                e, f"{key}={a[key]!r}: the first value must not exceed the second"
                            )
                        bounds.append(gear * float(np.max(np.abs(r))))
                effort = min(bounds)
                if math.isinf(effort):
                    self.notes.append(
                        f"motor {label!r} has no ctrlrange or forcerange: its torque is unbounded"
                    )
                self.actuated.append(joint)
                self.effort[joint] = effort

    # ----------------------------------------------------------------- URDF
    def _urdf(self, name: str) -> str:
        robot = ET.Element("robot", name=name)
        for link in self.links:
            le = ET.SubElement(robot, "link", name=link)
            body = self.link_body.get(link)
            if body is None:
                continue  # the massless link between two hinges of one body
            if body.mass > 0:
                I = body.inertia
                ie = ET.SubElement(le, "inertial")
                ET.SubElement(ie, "origin", xyz=_fmt(body.com), rpy="0 0 0")
                ET.SubElement(ie, "mass", value=repr(float(body.mass)))
                ET.SubElement(
                    ie,
                    "inertia",
                    ixx=repr(float(I[0, 0])),
                    ixy=repr(float(I[0, 1])),
                    ixz=repr(float(I[0, 2])),
                    iyy=repr(float(I[1, 1])),
                    iyz=repr(float(I[1, 2])),
                    izz=repr(float(I[2, 2])),
                )
            for k, (kind, params, G, rgba) in enumerate(body.visuals):
                ve = ET.SubElement(le, "visual")
                _origin(ve, G)
                ge = ET.SubElement(ET.SubElement(ve, "geometry"), kind)
                if kind == "sphere":
                    ge.set("radius", repr(float(params[0])))
                elif kind == "box":
                    ge.set("size", _fmt(params))
                elif kind == "cylinder":
                    ge.set("radius", repr(float(params[0])))
                    ge.set("length", repr(float(params[1])))
                else:
                    ge.set("filename", str(params[0]))
                    ge.set("scale", _fmt(params[1:]))
                me = ET.SubElement(ve, "material", name=f"{link}__visual{k}")
                ET.SubElement(me, "color", rgba=_fmt(rgba))
        for jname, jtype, parent, child, origin, h in self.urdf_joints:
            je = ET.SubElement(robot, "joint", name=jname, type=jtype)
            ET.SubElement(je, "parent", link=parent)
            ET.SubElement(je, "child", link=child)
            _origin(je, origin)
            if h is not None:
                lo, hi = h.limits if h.limits is not None else _UNLIMITED
                effort = self.effort.get(jname, 0.0)
                ET.SubElement(je, "axis", xyz=_fmt(h.axis))
                ET.SubElement(
                    je,
                    "limit",
                    lower=repr(lo),
                    upper=repr(hi),
                    effort=repr(effort if math.isfinite(effort) else 0.0),
                    velocity="0.0",
                )
                ET.SubElement(je, "dynamics", damping=repr(h.damping), friction=repr(h.friction))
        ET.indent(robot)
        return ET.tostring(robot, encoding="unicode") + "\n"

    # ------------------------------------------------------------------ all
    def read(self) -> RobotDescription:
        self._read_compiler()
        self._read_defaults()
        self._read_assets()
        self._read_world()
        self._set_total_mass()
        self._build_tree()
        self._read_loops()
        self._read_actuators()
        self._read_options()
        name = self.root.get("model") or (
            Path(self.path).stem if self.path != "<string>" else "mjcf"
        )
        joints: dict[str, JointSpec] = {}
        for jname, jtype, parent, child, _, h in self.urdf_joints:
            joints[jname] = JointSpec(
                jname,
                jtype,
                parent,
                child,
                h.damping if h is not None else 0.0,
                h.friction if h is not None else 0.0,
                self.effort.get(jname, 0.0),
            )
        frames = {sname: (body.name, T) for body in self.bodies for sname, T, _ in body.sites}
        task = None
        if TASK_SITE in frames:
            link, T = frames[TASK_SITE]
            task = TaskSpec(link, ("x", "y", "z"), None, T)
        return RobotDescription(
            self.path,
            name,
            self._urdf(name),
            tuple(self.links),
            joints,
            tuple(self.loops),
            tuple(self.actuated),
            task,
            frames,
            tuple(self.notes),
        )

    def _read_options(self) -> None:
        g = np.array(DEFAULT_GRAVITY)
        disabled = False
        for opt in self.root.findall("option"):
            if "gravity" in opt.attrib:
                g = self._vec(opt, opt.attrib, "gravity", 3)
            for flag in opt.findall("flag"):
                if "gravity" in flag.attrib:
                    disabled = flag.get("gravity") == "disable"
                if flag.get("equality") == "disable":
                    self.notes.append(
                        "equality constraints are disabled in the file (<flag equality>); ccrobot closes the loops"
                    )
        if disabled:
            g = np.zeros(3)
        if np.linalg.norm(g - np.array(DEFAULT_GRAVITY)) > 0:
            self.notes.append(
                f"gravity is ({_fmt(g)}) m/s² in the file; ccrobot takes gravity from the scenario's "
                "plant.gravity (default 0 0 -9.81)"
            )
        n_tendons = sum(len(t) for t in self.root.findall("tendon"))
        if n_tendons:
            self.notes.append(f"{n_tendons} tendon(s) ignored: ccrobot does not model tendons")


def _unique(base: str, taken: set[str]) -> str:
    """``base``, or ``base_2``, ``base_3``, … whichever is free; reserves it in ``taken``."""
    name, k = base, 2
    while name in taken:
        name, k = f"{base}_{k}", k + 1
    taken.add(name)
    return name


def _origin(parent: ET.Element, T: FloatArray) -> None:
    r, p, y = _rpy(T[:3, :3])
    ET.SubElement(parent, "origin", xyz=_fmt(T[:3, 3]), rpy=_fmt([r, p, y]))


def parse_mjcf_description(text: str, path: str = "<string>") -> RobotDescription:
    """Read MJCF text; see :func:`read_mjcf_description`.

    Args:
        text: The MJCF document.
        path: Its file name, for messages and for relative mesh and include
            paths (``"<string>"``: relative to the working directory).
    """
    return _Reader(text, path).read()


def read_mjcf_description(path: str | Path) -> RobotDescription:
    """Read an MJCF (MuJoCo XML) closed-chain model (see the module docstring).

    Args:
        path: The ``.xml``/``.mjcf`` file.

    Returns:
        The description: URDF text of the open tree in ``xml``, the loops
        (``<connect>`` → spherical, ``<weld>`` → fixed), the motors' joints in
        ``actuated``, the sites in ``frames``, the ``task`` site as ``task``
        (else ``None``) and the warnings in ``notes``.

    Raises:
        UrdfError: the file is missing, not MJCF, or uses what ccrobot cannot
            model (the message names the element and its line).
    """
    p = Path(path)
    if not p.is_file():
        raise UrdfError(f"{p}: no such MJCF file (give an existing .xml path)")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"{p}: cannot read the file ({exc})") from None
    return parse_mjcf_description(text, str(p))


__all__ = ["DEFAULT_DENSITY", "parse_mjcf_description", "read_mjcf_description"]
