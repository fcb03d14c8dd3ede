"""Parsing and validation of ccrobot's URDF extension.

A ccrobot robot is a standard URDF of the *open tree* plus three kinds of
element that Pinocchio's parser ignores and that are read here with
``xml.etree``:

* ``<loop_joint name type>`` with ``<link1 link xyz rpy/>``,
  ``<link2 link xyz rpy/>``: a cut joint, ``type`` one of ``revolute`` (with
  ``<axis xyz/>`` in frame 1, optionally ``<dynamics damping friction/>``),
  ``spherical`` or ``fixed``; its closure rows are in
  :mod:`ccrobot.model.cuts` (the two frames' origins coincide, and for
  revolute the axes, for fixed the frames, when the loop is closed).
* URDF+ ``<loop name type>`` (Chignoli et al., 2024) with ``<predecessor link/>``,
  ``<successor link/>``, each end placed by ``<predecessor_origin xyz rpy/>`` /
  ``<successor_origin/>`` or an ``<origin/>`` inside it, and ``<axis xyz/>`` in the
  joint frame: the same cut as a ``<loop_joint>`` (predecessor = frame 1).
* standard ``<transmission>`` elements: their ``<joint name>`` children name
  the actuated joints, in actuator order.
* ``<task link coordinates="x y yaw" home="..." [xyz rpy]/>``: the task frame
  (``xyz``/``rpy`` an optional offset in the link frame) and its coordinates,
  a subset of ``x y z roll pitch yaw`` (:mod:`ccrobot.model.rpy`).

Everything that would make a model impossible to build raises
:class:`~ccrobot.errors.UrdfError` (CLI exit code 2) with the file, the
element and what would be valid.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ccrobot.errors import UrdfError
from ccrobot.model.cuts import CUT_ROWS
from ccrobot.model.rpy import TASK_COORDINATES

_TREE_JOINT_TYPES = ("revolute", "fixed")
#: ``<loop_joint type>`` values.
LOOP_JOINT_TYPES = tuple(CUT_ROWS)


@dataclass(frozen=True)
class LoopJoint:
    """A loop-closure (cut) joint.

    Attributes:
        name: Loop joint name.
        link1, link2: The two links it connects.
        origin1, origin2: 4x4 placements of the joint frame in each link frame.
        axis: Joint axis in the link1 joint frame, unit vector (revolute).
        damping: Viscous friction [N m s/rad] (revolute).
        friction: Coulomb friction [N m] (revolute).
        type: ``"revolute"`` (5 closure rows), ``"spherical"`` (3) or ``"fixed"`` (6).
    """

    name: str
    link1: str
    link2: str
    origin1: np.ndarray
    origin2: np.ndarray
    axis: np.ndarray
    damping: float = 0.0
    friction: float = 0.0
    type: str = "revolute"


@dataclass(frozen=True)
class TaskSpec:
    """The ``<task>`` element."""

    link: str
    coordinates: tuple[str, ...]
    home: tuple[float, ...] | None
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))


@dataclass(frozen=True)
class JointSpec:
    """Facts about one tree joint read from the URDF."""

    name: str
    type: str
    parent: str
    child: str
    damping: float
    friction: float
    effort: float


@dataclass(frozen=True)
class RobotDescription:
    """Everything read from a robot file, validated, ready for Pinocchio.

    Every loader (the project URDF here, the Gepetto sidecar in
    :mod:`ccrobot.model.sidecar`, MJCF in :mod:`ccrobot.model.mjcf_import`)
    produces one; ``xml`` is always URDF text of the open tree (what
    ``pin.buildModelFromXML`` reads).

    Attributes:
        task: The task frame and coordinates, ``None`` when the file names none
            (third-party formats; :func:`ccrobot.load_robot`'s ``task=`` and
            ``coordinates=`` supply it).
        frames: Named frames other than links, ``name → (link, 4x4 placement in
            the link)``: URDF joint frames, MJCF sites. Usable as a task frame
            or a loop side.
        notes: Warnings about the file that did not stop loading (e.g. a
            referenced mesh that does not exist); the loader emits them.
    """

    path: str
    name: str
    xml: str
    links: tuple[str, ...]
    joints: dict[str, JointSpec]
    loops: tuple[LoopJoint, ...]
    actuated: tuple[str, ...]
    task: TaskSpec | None
    frames: dict[str, tuple[str, np.ndarray]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def _name(elem: ET.Element, what: str, path: str) -> str:
    """A link/joint name: present, non-empty, no whitespace (URDF parsers disagree on those)."""
    name = elem.get("name")
    if not name:
        raise UrdfError(f"{path}: a <{what}> has no name attribute")
    if name != name.strip() or any(ch.isspace() for ch in name):
        raise UrdfError(
            f"{path}: <{what}> name {name!r} contains whitespace; use names without spaces"
        )
    return name


def _origin(elem: ET.Element | None, where: str, path: str) -> np.ndarray:
    """4x4 homogeneous transform of an ``xyz``/``rpy`` pair (URDF convention)."""
    xyz = _floats(
        elem.get("xyz", "0 0 0") if elem is not None else "0 0 0", 3, f"{where} xyz", path
    )
    rpy = _floats(
        elem.get("rpy", "0 0 0") if elem is not None else "0 0 0", 3, f"{where} rpy", path
    )
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rot = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    T = np.eye(4)
    T[:3, :3] = rot
    T[:3, 3] = xyz
    return T


def _floats(text: str, n: int | None, what: str, path: str) -> list[float]:
    try:
        vals = [float(t) for t in text.split()]
    except ValueError:
        raise UrdfError(f"{path}: {what}={text!r} is not a list of numbers") from None
    if n is not None and len(vals) != n:
        raise UrdfError(f"{path}: {what}={text!r} must have {n} numbers, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise UrdfError(f"{path}: {what}={text!r} must be finite")
    return vals


def _float_attr(elem: ET.Element, attr: str, default: float, what: str, path: str) -> float:
    text = elem.get(attr)
    if text is None:
        return default
    return _floats(text, 1, f"{what} {attr}", path)[0]


def read_robot_description(path: str | Path) -> RobotDescription:
    """Read and validate a ccrobot URDF.

    Args:
        path: URDF file.

    Returns:
        The validated description.

    Raises:
        UrdfError: the file is missing or unreadable, not XML, or describes
            no buildable model (the message names the element).
    """
    p = Path(path)
    spath = str(p)
    if not p.is_file():
        raise UrdfError(
            f"{spath}: no such URDF file (give a shipped robot name or an existing .urdf path)"
        )
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"{spath}: cannot read the file ({exc})") from None
    return parse_robot_description(text, spath, third_party=is_urdf_plus(text))


def is_urdf_plus(text: str) -> bool:
    """A URDF+ file (``<loop>`` cuts, no ``<loop_joint>``): read as written for another tool
    (``third_party``: no ``<task>`` needed, ``continuous`` joints accepted)."""
    return re.search(r"<loop[\s/>]", text) is not None and "<loop_joint" not in text


def parse_robot_description(
    text: str, path: str = "<string>", *, third_party: bool = False
) -> RobotDescription:
    """Validate URDF text; see :func:`read_robot_description`.

    Args:
        text: URDF text.
        path: The file it came from (messages; mesh files are looked up beside it).
        third_party: Read a URDF written for another tool (the Gepetto sidecar
            layout, URDF+): no ``<task>`` is needed, a ``continuous`` joint is read as
            a revolute joint without limits and a joint without ``<limit>`` has
            effort 0 (each said in ``notes``).
    """
    notes: list[str] = []
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfError(
            f"{path}: not well-formed XML ({exc}); a URDF is an XML <robot> document"
        ) from None
    if root.tag != "robot":
        raise UrdfError(f"{path}: root element is <{root.tag}>, a URDF needs <robot>")
    name = root.get("name") or Path(path).stem

    links: list[str] = []
    for link in root.findall("link"):
        lname = _name(link, "link", path)
        if lname in links:
            raise UrdfError(f"{path}: duplicate link name {lname!r}; link names must be unique")
        links.append(lname)
        _check_inertial(link, lname, path)
    if not links:
        raise UrdfError(f"{path}: the robot has no <link>")

    joints: dict[str, JointSpec] = {}
    children: set[str] = set()
    for j in root.findall("joint"):
        jname = _name(j, "joint", path)
        if jname in joints:
            raise UrdfError(f"{path}: duplicate joint name {jname!r}; joint names must be unique")
        jtype = j.get("type", "")
        if third_party and jtype == "continuous":
            j.set("type", "revolute")
            jtype = "revolute"
            lim_e = j.find("limit")
            if lim_e is None:
                lim_e = ET.SubElement(j, "limit", {"effort": "0", "velocity": "0"})
            lim_e.set("lower", "-1e6")
            lim_e.set("upper", "1e6")
            notes.append(f"joint {jname!r} is continuous: read as revolute without position limits")
        if third_party and jtype == "revolute" and j.find("limit") is None:
            ET.SubElement(j, "limit", {"effort": "0", "velocity": "0"})
            notes.append(f"joint {jname!r} has no <limit>: effort limit 0 N m")
        if jtype not in _TREE_JOINT_TYPES:
            raise UrdfError(
                f"{path}: joint {jname!r} has type {jtype!r}; tree joints must be one of "
                f"{', '.join(_TREE_JOINT_TYPES)} (use 'revolute' with limits, not 'continuous')"
            )
        parent_e, child_e = j.find("parent"), j.find("child")
        parent = parent_e.get("link") if parent_e is not None else None
        child = child_e.get("link") if child_e is not None else None
        for role, lk in (("parent", parent), ("child", child)):
            if not lk or lk not in links:
                raise UrdfError(
                    f"{path}: joint {jname!r} names {role} link {lk!r}, which is not a <link> of the robot"
                )
        assert parent is not None and child is not None
        if child in children:
            raise UrdfError(
                f"{path}: link {child!r} is the child of two joints; the tree must be a tree (cut loops with <loop_joint>)"
            )
        children.add(child)
        _origin(j.find("origin"), f"joint {jname!r} origin", path)
        lim = j.find("limit")
        damping, friction = _dynamics(j, f"joint {jname!r}", path)
        effort = (
            _float_attr(lim, "effort", 0.0, f"joint {jname!r} limit", path)
            if lim is not None
            else 0.0
        )
        if jtype == "revolute":
            if lim is None:
                raise UrdfError(
                    f"{path}: revolute joint {jname!r} needs a <limit lower upper effort velocity/> element"
                )
            if effort < 0:
                raise UrdfError(f"{path}: joint {jname!r} limit effort must be >= 0, got {effort}")
            ax = j.find("axis")
            axis = _floats(
                ax.get("xyz", "1 0 0") if ax is not None else "1 0 0",
                3,
                f"joint {jname!r} axis",
                path,
            )
            if np.linalg.norm(axis) < 1e-12:
                raise UrdfError(f"{path}: joint {jname!r} axis is zero; give a unit direction")
        joints[jname] = JointSpec(jname, jtype, parent, child, damping, friction, effort)
    roots = [lk for lk in links if lk not in children]
    if len(roots) != 1:
        raise UrdfError(
            f"{path}: the tree must have exactly one root link, found {len(roots)}: {roots}"
        )

    loops: list[LoopJoint] = []
    loop_names: set[str] = set()
    cuts = [(e, "loop_joint") for e in root.findall("loop_joint")]
    cuts += [(e, "loop") for e in root.findall("loop")]
    for lj, tag in cuts:
        lname = _name(lj, tag, path)
        if lname in loop_names or lname in joints:
            raise UrdfError(
                f"{path}: duplicate joint name {lname!r} ({tag}); joint names must be unique"
            )
        loop_names.add(lname)
        loops.append(_loop_cut(lj, tag, lname, links, path))

    actuated: list[str] = []
    for tr in root.findall("transmission"):
        for je in tr.findall("joint"):
            jn = je.get("name")
            if jn not in joints:
                raise UrdfError(
                    f"{path}: transmission {tr.get('name')!r} names joint {jn!r}, which is not a tree joint "
                    f"(valid: {', '.join(n for n, s in joints.items() if s.type == 'revolute')})"
                )
            if joints[jn].type != "revolute":
                raise UrdfError(
                    f"{path}: transmission {tr.get('name')!r} actuates {jn!r}, a {joints[jn].type} joint; only revolute joints can be actuated"
                )
            if jn in actuated:
                raise UrdfError(f"{path}: joint {jn!r} appears in two transmissions")
            actuated.append(jn)

    tasks = root.findall("task")
    notes += _missing_meshes(root, path)
    xml = ET.tostring(root, encoding="unicode") if third_party else text
    task = None if third_party and not tasks else _task(tasks, links, path)
    return RobotDescription(
        path,
        name,
        xml,
        tuple(links),
        joints,
        tuple(loops),
        tuple(actuated),
        task,
        _joint_frames(joints),
        tuple(notes),
    )


def task_coordinates(coords: Sequence[str], what: str) -> tuple[str, ...]:
    """``coords`` validated (distinct names of :data:`TASK_COORDINATES`) and put in their order.

    Raises:
        UrdfError: ``"{what}={coords}; use distinct names from x y z roll pitch yaw"``.
    """
    if (
        not coords
        or any(c not in TASK_COORDINATES for c in coords)
        or len(set(coords)) != len(coords)
    ):
        raise UrdfError(
            f"{what}={' '.join(coords)!r}; use distinct names from {' '.join(TASK_COORDINATES)}"
        )
    return tuple(c for c in TASK_COORDINATES if c in coords)


def _task(tasks: list[ET.Element], links: list[str], path: str) -> TaskSpec:
    """The one ``<task>`` element, validated."""
    if len(tasks) != 1:
        raise UrdfError(
            f'{path}: need exactly one <task link=... coordinates="x y yaw"/> element, found {len(tasks)}'
        )
    te = tasks[0]
    tlink = te.get("link")
    if not tlink or tlink not in links:
        raise UrdfError(f"{path}: <task> names link {tlink!r}, which is not a <link> of the robot")
    coords = task_coordinates(
        tuple((te.get("coordinates") or "x y yaw").split()), f"{path}: <task> coordinates"
    )
    home = te.get("home")
    home_vals = tuple(_floats(home, len(coords), "<task> home", path)) if home is not None else None
    return TaskSpec(tlink, coords, home_vals, _origin(te, "<task>", path))


def check_actuated(desc: RobotDescription, names: Sequence[str], where: str, what: str) -> None:
    """``names`` must be distinct revolute joints of ``desc``.

    Raises:
        UrdfError: ``"{where}: {what} ..."`` naming the joint and listing the valid ones.
    """
    for n in names:
        js = desc.joints.get(n)
        if js is None or js.type != "revolute":
            valid = [k for k, s in desc.joints.items() if s.type == "revolute"]
            raise UrdfError(
                f"{where}: {what} {n!r} is not a revolute joint of {desc.path} "
                f"(revolute joints: {', '.join(valid)})"
            )
    if len(set(names)) != len(names):
        raise UrdfError(f"{where}: {what} lists a joint twice: {list(names)}")


def _joint_frames(joints: dict[str, JointSpec]) -> dict[str, tuple[str, np.ndarray]]:
    """Every joint's frame: in URDF it is the child link's frame."""
    return {n: (js.child, np.eye(4)) for n, js in joints.items()}


def _missing_meshes(root: ET.Element, path: str) -> list[str]:
    """Notes for ``<mesh filename>`` references that do not resolve to a file.

    ``package://pkg/rest`` and ``package:///rest`` are looked up as ``rest``
    relative to the URDF's directory and its parents (no ROS package path
    here), plain names relative to the URDF's directory.
    """
    base = Path(path).resolve().parent if path != "<string>" else Path.cwd()
    out, seen = [], set()
    for m in root.iter("mesh"):
        fn = m.get("filename") or ""
        if not fn or fn in seen:
            continue
        seen.add(fn)
        rel = fn
        if fn.startswith("package://"):
            rest = fn[len("package://") :].lstrip("/")
            cands = [d / rest for d in (base, *base.parents)]
            parts = rest.split("/", 1)
            if len(parts) == 2:
                cands += [d / parts[1] for d in (base, *base.parents)]
        elif fn.startswith("file://"):
            cands = [Path(fn[len("file://") :])]
        else:
            cands = [base / rel]
        if not any(c.is_file() for c in cands):
            out.append(f"mesh {fn!r} not found: drawn as a primitive in the viewer")
    return out


#: URDF+ ``<loop>`` ends: (element tag, accepted spellings). ACDC4Robot's exporter writes
#: ``<sucessor>``; both spellings are read.
_URDFPLUS_ENDS = (("predecessor", ("predecessor",)), ("successor", ("successor", "sucessor")))


def _loop_ends(
    lj: ET.Element, tag: str, lname: str, links: Sequence[str], path: str
) -> list[tuple[str, np.ndarray]]:
    """The two ``(link, placement)`` ends of a cut.

    ``<loop_joint>`` (Isaac): ``<link1 link xyz rpy/>`` and ``<link2 .../>``. URDF+
    ``<loop>``: ``<predecessor link/>`` and ``<successor link/>`` (``name=`` accepted for
    ``link=``), each end's placement in its link from ``<predecessor_origin xyz rpy/>`` /
    ``<successor_origin .../>`` or an ``<origin/>`` inside the end element (identity
    when neither is given, as a URDF ``<origin>``).
    """
    where = f"{tag} {lname!r}"
    ends: list[tuple[str, np.ndarray]] = []
    if tag == "loop_joint":
        for end in ("link1", "link2"):
            e = lj.find(end)
            if e is None:
                raise UrdfError(f"{path}: {where} needs a <{end} link=... xyz=... rpy=.../> child")
            lk = e.get("link")
            if not lk or lk not in links:
                raise UrdfError(
                    f"{path}: {where} <{end}> names link {lk!r}, which is not a <link> of the robot"
                )
            ends.append((lk, _origin(e, f"{where} {end}", path)))
        return ends
    for end, spellings in _URDFPLUS_ENDS:
        found = [x for sp in spellings for x in lj.findall(sp)]
        if len(found) != 1:
            raise UrdfError(
                f"{path}: {where} needs exactly one <{end} link=.../> child, found {len(found)}"
            )
        e = found[0]
        lk = e.get("link", e.get("name"))
        if not lk or lk not in links:
            raise UrdfError(
                f"{path}: {where} <{end}> names link {lk!r}, which is not a <link> of the robot"
            )
        outer, inner = lj.find(f"{end}_origin"), e.find("origin")
        if outer is not None and inner is not None:
            raise UrdfError(
                f"{path}: {where} gives the {end} placement twice (<{end}_origin> and "
                f"<{end}><origin>); keep one"
            )
        ends.append((lk, _origin(outer if outer is not None else inner, f"{where} {end}", path)))
    return ends


def _loop_cut(lj: ET.Element, tag: str, lname: str, links: Sequence[str], path: str) -> LoopJoint:
    """One cut joint from a ``<loop_joint>`` or a URDF+ ``<loop>`` element."""
    where = f"{tag} {lname!r}"
    ltype = lj.get("type", "")
    if ltype not in LOOP_JOINT_TYPES:
        raise UrdfError(
            f"{path}: {where} has type {ltype!r}; use one of {', '.join(LOOP_JOINT_TYPES)}"
        )
    ends = _loop_ends(lj, tag, lname, links, path)
    if ends[0][0] == ends[1][0]:
        raise UrdfError(f"{path}: {where} connects link {ends[0][0]!r} to itself")
    ax = lj.find("axis")
    axis = np.array(
        _floats(ax.get("xyz", "0 0 1") if ax is not None else "0 0 1", 3, f"{where} axis", path)
    )
    if np.linalg.norm(axis) < 1e-12:
        raise UrdfError(f"{path}: {where} axis is zero; give a unit direction")
    damping, friction = _dynamics(lj, where, path)
    if ltype != "revolute" and (damping or friction):
        raise UrdfError(
            f"{path}: {where} ({ltype}) has <dynamics damping={damping} "
            f"friction={friction}>; joint friction is modelled on revolute loop joints only "
            "(remove it or use 0)"
        )
    return LoopJoint(
        lname,
        ends[0][0],
        ends[1][0],
        ends[0][1],
        ends[1][1],
        axis / np.linalg.norm(axis),
        damping,
        friction,
        ltype,
    )


def _dynamics(elem: ET.Element, what: str, path: str) -> tuple[float, float]:
    """``(damping, friction)`` of an optional ``<dynamics>`` child, both >= 0 (default 0)."""
    dyn = elem.find("dynamics")
    if dyn is None:
        return 0.0, 0.0
    damping = _float_attr(dyn, "damping", 0.0, f"{what} dynamics", path)
    friction = _float_attr(dyn, "friction", 0.0, f"{what} dynamics", path)
    if damping < 0 or friction < 0:
        raise UrdfError(
            f"{path}: {what} dynamics damping/friction must be >= 0, got {damping}, {friction}"
        )
    return damping, friction


def _check_inertial(link: ET.Element, lname: str, path: str) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return  # massless link (e.g. a tool frame), merged by Pinocchio
    m = inertial.find("mass")
    if m is None or m.get("value") is None:
        raise UrdfError(f"{path}: link {lname!r} <inertial> needs <mass value=.../>")
    mass = _floats(m.get("value", ""), 1, f"link {lname!r} mass", path)[0]
    if mass <= 0.0:
        raise UrdfError(
            f"{path}: link {lname!r} has mass {mass}; mass must be > 0 (omit <inertial> for a massless link)"
        )
    ie = inertial.find("inertia")
    if ie is None:
        raise UrdfError(f"{path}: link {lname!r} <inertial> needs an <inertia .../> element")
    vals = {}
    for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        vals[k] = _float_attr(ie, k, 0.0, f"link {lname!r} inertia", path)
    I = np.array(
        [
            [vals["ixx"], vals["ixy"], vals["ixz"]],
            [vals["ixy"], vals["iyy"], vals["iyz"]],
            [vals["ixz"], vals["iyz"], vals["izz"]],
        ]
    )
    eig = np.linalg.eigvalsh(I)
    if eig[0] < -1e-12 * max(abs(float(eig[-1])), 1e-300):
        raise UrdfError(
            f"{path}: link {lname!r} inertia tensor is not positive (semi-)definite (eigenvalues "
            f"{np.round(eig, 12).tolist()}); principal moments must be >= 0"
        )
