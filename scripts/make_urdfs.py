"""Regenerate the shipped URDFs in ``urdf/`` from the geometry in the issue.

The URDF files are the single source of truth at run time; this script only
documents how their numbers were obtained (home-pose joint origins computed
from the base pivots, link lengths and the working-mode rule). Run it after
changing a parameter below and commit the regenerated files.

    python scripts/make_urdfs.py [--out urdf]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np


def _f(*vals: float) -> str:
    return " ".join(repr(0.0 if abs(v) < 1e-15 else float(v)) for v in vals)


def _inertial(mass: float, com_x: float, izz: float) -> str:
    if mass <= 0.0:
        return ""
    # Planar robots: only Izz matters; Ixx/Iyy are chosen to keep the tensor
    # positive definite (a thin bar along x).
    ixx, iyy = izz / 10.0, izz
    return (
        f'    <inertial><origin xyz="{_f(com_x, 0, 0)}" rpy="0 0 0"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/></inertial>\n'
    )


def _bar_visual(length: float, color: str) -> str:
    return (
        f'    <visual><origin xyz="{_f(length / 2, 0, 0)}" rpy="0 0 0"/>'
        f'<geometry><box size="{_f(length, 0.02, 0.01)}"/></geometry>'
        f'<material name="{color}"/></visual>\n'
    )


def _header(name: str) -> str:
    """The XML declaration, the ``<robot>`` opening and the three materials every robot uses."""
    return (
        f'<?xml version="1.0"?>\n<robot name="{name}">\n'
        '  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>\n'
        '  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>\n'
        '  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>\n'
    )


def _link(name: str, body: str = "") -> str:
    return f'  <link name="{name}">\n{body}  </link>\n'


def _joint(
    name: str,
    parent: str,
    child: str,
    xyz,
    yaw: float,
    *,
    actuated: bool,
    coulomb: float,
    viscous: float,
    effort: float,
    jtype: str = "revolute",
) -> str:
    s = (
        f'  <joint name="{name}" type="{jtype}">\n'
        f'    <parent link="{parent}"/><child link="{child}"/>\n'
        f'    <origin xyz="{_f(*xyz)}" rpy="{_f(0, 0, yaw)}"/>\n'
    )
    if jtype == "revolute":
        s += (
            '    <axis xyz="0 0 1"/>\n'
            f'    <limit lower="{_f(-2 * math.pi)}" upper="{_f(2 * math.pi)}" effort="{_f(effort)}" velocity="50"/>\n'
            f'    <dynamics damping="{_f(viscous)}" friction="{_f(coulomb)}"/>\n'
        )
    return s + "  </joint>\n"


def _transmission(joint: str) -> str:
    return (
        f'  <transmission name="{joint}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>\n'
        f'    <actuator name="{joint}_motor"><mechanicalReduction>1</mechanicalReduction></actuator>\n'
        "  </transmission>\n"
    )


def _elbow(a: np.ndarray, b: np.ndarray, l1: float, l2: float, left: bool) -> np.ndarray:
    """Elbow point of a 2R leg from base pivot a to distal end b."""
    d = float(np.linalg.norm(b - a))
    u = (b - a) / d
    along = (l1**2 - l2**2 + d**2) / (2 * d)
    h = math.sqrt(l1**2 - along**2)
    perp = np.array([-u[1], u[0]]) * (1.0 if left else -1.0)
    return a + along * u + h * perp


def _angle(v: np.ndarray) -> float:
    return math.atan2(float(v[1]), float(v[0]))


def parallel_rrr(
    name: str,
    pivots,
    anchors_deg,
    home,
    *,
    l1=0.3,
    l2=0.3,
    m1=0.4,
    m2=0.3,
    i1=0.003,
    i2=0.00225,
    mp=0.5,
    ip=0.001,
    radius=0.06,
) -> str:
    xh, yh, psih = home
    center = np.array([xh, yh])
    n = len(pivots)
    out = [
        _header(name),
    ]
    base_vis = "".join(
        f'    <visual><origin xyz="{_f(p[0], p[1], 0)}" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry><material name="grey"/></visual>\n'
        for p in pivots
    )
    out.append(_link("base", base_vis))
    anchors_world = []
    for k in range(n):
        ang = math.radians(anchors_deg[k]) + psih
        anchors_world.append(center + radius * np.array([math.cos(ang), math.sin(ang)]))
    loops = []
    for k in range(n):
        i = k + 1
        a = np.asarray(pivots[k], float)
        b = anchors_world[k]
        e = _elbow(a, b, l1, l2, left=True)
        th1 = _angle(e - a)
        th2 = _angle(b - e)
        out.append(_link(f"leg{i}_proximal", _inertial(m1, l1 / 2, i1) + _bar_visual(l1, "blue")))
        out.append(_link(f"leg{i}_distal", _inertial(m2, l2 / 2, i2) + _bar_visual(l2, "orange")))
        out.append(
            _joint(
                f"leg{i}_actuator",
                "base",
                f"leg{i}_proximal",
                (a[0], a[1], 0),
                th1,
                actuated=True,
                coulomb=0.05,
                viscous=0.01,
                effort=10.0,
            )
        )
        out.append(
            _joint(
                f"leg{i}_elbow",
                f"leg{i}_proximal",
                f"leg{i}_distal",
                (l1, 0, 0),
                th2 - th1,
                actuated=False,
                coulomb=0.005,
                viscous=0.0,
                effort=0.0,
            )
        )
        if i == 1:
            # The revolute joint sits at anchor B1; a massless pivot link carries
            # the platform whose origin (COM = tool point) is the platform centre.
            out.append(_link("leg1_platform_pivot"))
            out.append(
                _joint(
                    "leg1_platform",
                    "leg1_distal",
                    "leg1_platform_pivot",
                    (l2, 0, 0),
                    psih - th2,
                    actuated=False,
                    coulomb=0.005,
                    viscous=0.0,
                    effort=0.0,
                )
            )
            ang = math.radians(anchors_deg[0])
            off = -radius * np.array([math.cos(ang), math.sin(ang)])
            plat_vis = (
                '    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="'
                f'{_f(radius)}" length="0.01"/></geometry><material name="grey"/></visual>\n'
            )
            out.append(_link("platform", _inertial(mp, 0.0, ip) + plat_vis))
            out.append(
                _joint(
                    "platform_mount",
                    "leg1_platform_pivot",
                    "platform",
                    (off[0], off[1], 0),
                    0.0,
                    actuated=False,
                    coulomb=0,
                    viscous=0,
                    effort=0,
                    jtype="fixed",
                )
            )
        else:
            ang = math.radians(anchors_deg[k])
            loops.append(
                f'  <loop_joint name="leg{i}_platform" type="revolute">\n'
                f'    <link1 link="leg{i}_distal" xyz="{_f(l2, 0, 0)}" rpy="0 0 0"/>\n'
                f'    <link2 link="platform" xyz="{_f(radius * math.cos(ang), radius * math.sin(ang), 0)}" rpy="0 0 0"/>\n'
                '    <axis xyz="0 0 1"/>\n'
                '    <dynamics damping="0" friction="0.005"/>\n'
                "  </loop_joint>\n"
            )
    out.extend(loops)
    out.extend(_transmission(f"leg{k + 1}_actuator") for k in range(n))
    out.append(f'  <task link="platform" coordinates="x y yaw" home="{_f(*home)}"/>\n</robot>\n')
    return "".join(out)


def five_bar() -> str:
    l, m = 0.25, 0.1
    izz = m * l**2 / 12.0
    home = np.array([0.0, 0.3])
    out = [
        _header("five_bar"),
    ]
    out.append(
        _link(
            "base",
            '    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="grey"/></visual>\n',
        )
    )
    for side, ax in (("left", -0.1), ("right", 0.1)):
        a = np.array([ax, 0.0])
        # Elbows outward: the left elbow left of the base, the right one right of it.
        cand = [_elbow(a, home, l, l, left=True), _elbow(a, home, l, l, left=False)]
        e = min(cand, key=lambda p: p[0]) if side == "left" else max(cand, key=lambda p: p[0])
        th1, th2 = _angle(e - a), _angle(home - e)
        out.append(_link(f"{side}_proximal", _inertial(m, l / 2, izz) + _bar_visual(l, "blue")))
        out.append(_link(f"{side}_distal", _inertial(m, l / 2, izz) + _bar_visual(l, "orange")))
        out.append(
            _joint(
                f"{side}_actuator",
                "base",
                f"{side}_proximal",
                (a[0], 0, 0),
                th1,
                actuated=True,
                coulomb=0.01,
                viscous=0.001,
                effort=2.0,
            )
        )
        out.append(
            _joint(
                f"{side}_elbow",
                f"{side}_proximal",
                f"{side}_distal",
                (l, 0, 0),
                th2 - th1,
                actuated=False,
                coulomb=0.0,
                viscous=0.0,
                effort=0.0,
            )
        )
    out.append(_link("tool"))
    out.append(
        _joint(
            "tool_mount",
            "left_distal",
            "tool",
            (l, 0, 0),
            0.0,
            actuated=False,
            coulomb=0,
            viscous=0,
            effort=0,
            jtype="fixed",
        )
    )
    out.append(
        '  <loop_joint name="distal_joint" type="revolute">\n'
        f'    <link1 link="right_distal" xyz="{_f(l, 0, 0)}" rpy="0 0 0"/>\n'
        f'    <link2 link="left_distal" xyz="{_f(l, 0, 0)}" rpy="0 0 0"/>\n'
        '    <axis xyz="0 0 1"/>\n  </loop_joint>\n'
    )
    out.extend(_transmission(j) for j in ("left_actuator", "right_actuator"))
    out.append(f'  <task link="tool" coordinates="x y" home="{_f(*home)}"/>\n</robot>\n')
    return "".join(out)


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy of a rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return (
        math.atan2(R[2, 1], R[2, 2]),
        math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])),
        math.atan2(R[1, 0], R[0, 0]),
    )


def _origin(T: np.ndarray) -> str:
    return f'<origin xyz="{_f(*T[:3, 3])}" rpy="{_f(*_rpy(T[:3, :3]))}"/>'


def _frame(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _inertia(mass: float, com, ixx: float, iyy: float, izz: float) -> str:
    return (
        f'    <inertial><origin xyz="{_f(*com)}" rpy="0 0 0"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/></inertial>\n'
    )


def delta(
    name="delta",
    *,
    legs=3,
    base_radius=0.20,
    platform_radius=0.05,
    arm=0.20,
    forearm=0.50,
    arm_angle_deg=30.0,
    m_arm=0.25,
    m_forearm=0.10,
    m_cross=0.02,
    m_platform=0.30,
    effort=10.0,
) -> str:
    """A Delta (Clavel) with ``legs`` legs as its exact n-RUU equivalent, assembled at ``q = 0``.

    Per leg ``k`` (motor at angle ``360°/legs · k`` on the base circle, axis ``t``
    tangent): motor R(t) → upper arm → U(t, w) at the elbow → forearm → U(w, t) at
    the platform, ``w = f × t`` (``f`` the forearm direction). The actuated, first
    elbow and platform-side axes are parallel (``t``), the two inner ones parallel
    (``w``): the forearm parallelogram's kinematics, so the platform only
    translates. Leg 1 carries the platform in the tree; legs 2 to ``legs`` end at
    their platform-side U cross and close on the platform with a revolute cut
    about ``t`` (5 rows each). Three legs (``delta``): 13 tree joints, 10
    constraints, mobility 3. Four legs at 90° (``delta_redundant``): 17 tree
    joints, 15 closure rows of rank 14 (each leg forbids one platform rotation,
    and three legs already forbid all three: one row of the fourth leg's cut is
    dependent everywhere and is dropped at build time), mobility 3, one
    redundant motor.

    Home: arms 30° below the horizontal, forearms in the legs' radial planes.
    Sizes of a small pick-and-place Delta (base radius 0.2 m, arm 0.2 m,
    forearm 0.5 m, platform radius 0.05 m); carbon-tube arms 0.25 kg, forearm
    pairs 0.1 kg, platform with gripper 0.3 kg; 10 N m geared motors.
    """
    if legs < 3:
        raise ValueError(
            f"legs={legs}: a Delta needs at least 3 legs to stop the platform rotating"
        )
    c, s = math.cos(math.radians(arm_angle_deg)), math.sin(math.radians(arm_angle_deg))
    z = np.array([0.0, 0.0, 1.0])
    radial = base_radius + arm * c - platform_radius
    h = arm * s + math.sqrt(forearm**2 - radial**2)  # platform centre depth below the base
    center = np.array([0.0, 0.0, -h])
    out = [
        _header(name),
        _link(
            "base",
            f'    <visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="{_f(base_radius + 0.03)}" length="0.02"/></geometry><material name="grey"/></visual>\n',
        ),
    ]
    joints, loops = [], []
    world = {}
    lim = f'<limit lower="{_f(-math.pi)}" upper="{_f(math.pi)}" effort="{{e}}" velocity="50"/>'
    for k in range(legs):
        phi = 2 * math.pi * k / legs
        er = np.array([math.cos(phi), math.sin(phi), 0.0])
        t = np.array([-math.sin(phi), math.cos(phi), 0.0])
        P = base_radius * er
        a_dir = c * er - s * z
        E = P + arm * a_dir
        A = center + platform_radius * er
        f = (A - E) / forearm
        w = np.cross(f, t)
        R_arm = np.column_stack([a_dir, t, np.cross(a_dir, t)])  # x along the arm, y = t
        R_leg = np.column_stack([f, t, w])  # x along the forearm, y = t, z = w
        T_arm, T_elb, T_pla = _frame(R_arm, P), _frame(R_leg, E), _frame(R_leg, A)
        n = f"leg{k + 1}"
        world[n] = (T_pla, t)
        out.append(
            _link(
                f"{n}_arm",
                _inertia(m_arm, (arm / 2, 0, 0), 1e-5, m_arm * arm**2 / 12, m_arm * arm**2 / 12)
                + f'    <visual><origin xyz="{_f(arm / 2, 0, 0)}" rpy="0 0 0"/><geometry><box size="{_f(arm, 0.02, 0.02)}"/></geometry><material name="blue"/></visual>\n',
            )
        )
        out.append(_link(f"{n}_elbow_cross", _inertia(m_cross, (0, 0, 0), 2e-6, 2e-6, 2e-6)))
        i_perp = m_forearm * forearm**2 / 12
        i_pair = m_forearm * 0.025**2  # two rods 5 cm apart along t
        out.append(
            _link(
                f"{n}_forearm",
                _inertia(m_forearm, (forearm / 2, 0, 0), i_pair, i_perp, i_perp + i_pair)
                + f'    <visual><origin xyz="{_f(forearm / 2, 0, 0)}" rpy="0 0 0"/><geometry><box size="{_f(forearm, 0.05, 0.01)}"/></geometry><material name="orange"/></visual>\n',
            )
        )
        out.append(_link(f"{n}_platform_cross", _inertia(m_cross, (0, 0, 0), 2e-6, 2e-6, 2e-6)))
        chain = [
            (f"{n}_motor", "base", f"{n}_arm", T_arm, effort, 0.005, 0.02),
            (
                f"{n}_elbow_t",
                f"{n}_arm",
                f"{n}_elbow_cross",
                np.linalg.inv(T_arm) @ T_elb,
                0.0,
                0.0,
                0.002,
            ),
            (f"{n}_elbow_w", f"{n}_elbow_cross", f"{n}_forearm", np.eye(4), 0.0, 0.0, 0.002),
            (
                f"{n}_platform_w",
                f"{n}_forearm",
                f"{n}_platform_cross",
                np.linalg.inv(T_elb) @ T_pla,
                0.0,
                0.0,
                0.002,
            ),
        ]
        axes = ["0 1 0", "0 1 0", "0 0 1", "0 0 1"]
        for (jn, par, chi, T, eff, visc, coul), ax in zip(chain, axes, strict=True):
            joints.append(
                f'  <joint name="{jn}" type="revolute">\n    <parent link="{par}"/><child link="{chi}"/>\n'
                f'    {_origin(T)}\n    <axis xyz="{ax}"/>\n    {lim.format(e=_f(eff))}\n'
                f'    <dynamics damping="{_f(visc)}" friction="{_f(coul)}"/>\n  </joint>\n'
            )
    # The platform frame: at leg 1's platform-side joint, world-aligned; leg 1's last
    # joint (axis t1) carries it; the other legs close on it with revolute cuts about t.
    T1, t1 = world["leg1"]
    T_platform = _frame(np.eye(3), T1[:3, 3])
    ip = m_platform * 0.06**2
    com = center - T1[:3, 3]
    out.append(
        _link(
            "platform",
            _inertia(m_platform, com, ip / 4 + 1e-5, ip / 4 + 1e-5, ip / 2)
            + f'    <visual><origin xyz="{_f(*com)}" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.01"/></geometry><material name="grey"/></visual>\n',
        )
    )
    joints.append(
        '  <joint name="leg1_platform_t" type="revolute">\n    <parent link="leg1_platform_cross"/><child link="platform"/>\n'
        f'    {_origin(np.linalg.inv(T1) @ T_platform)}\n    <axis xyz="{_f(*t1)}"/>\n    {lim.format(e="0.0")}\n'
        '    <dynamics damping="0.0" friction="0.002"/>\n  </joint>\n'
    )
    for k in range(2, legs + 1):
        Tk, _ = world[f"leg{k}"]
        T2 = np.linalg.inv(T_platform) @ Tk  # frame 2 = frame 1 at home
        loops.append(
            f'  <loop_joint name="leg{k}_platform_t" type="revolute">\n'
            f'    <link1 link="leg{k}_platform_cross" xyz="0 0 0" rpy="0 0 0"/>\n'
            f'    <link2 link="platform" xyz="{_f(*T2[:3, 3])}" rpy="{_f(*_rpy(T2[:3, :3]))}"/>\n'
            '    <axis xyz="0 1 0"/>\n    <dynamics damping="0.0" friction="0.002"/>\n  </loop_joint>\n'
        )
    out += joints + loops
    out.extend(_transmission(f"leg{k}_motor") for k in range(1, legs + 1))
    out.append(
        f'  <task link="platform" coordinates="x y z" xyz="{_f(*com)}" rpy="0 0 0" home="{_f(*center)}"/>\n</robot>\n'
    )
    return "".join(out)


#: Rods of the parallel ankles: name -> (attachment point on the foot in the foot
#: frame [m], crank direction at home along x: -1 backward, +1 forward).
ANKLE_RODS = {
    "left": ((-0.06, 0.05, -0.02), -1),
    "right": ((-0.06, -0.05, -0.02), -1),
}
#: The redundant ankle adds a third rod in front of the ankle on the foot's midline.
ANKLE_REDUNDANT_RODS = {**ANKLE_RODS, "front": ((0.06, 0.0, -0.02), 1)}


def ankle(
    name="ankle",
    rods=ANKLE_RODS,
    *,
    crank=0.06,
    rod=0.30,
    m_foot=1.0,
    foot_com=(0.04, 0.0, -0.05),
    foot_box=(0.22, 0.10, 0.06),
    m_ankle_cross=0.05,
    m_crank=0.12,
    i_motor=2e-3,
    m_rod=0.06,
    m_rod_cross=0.01,
    effort=40.0,
) -> str:
    """A humanoid parallel ankle: a foot on a universal joint driven by cranks and U–S rods.

    The shank (root link, world frame, origin at the ankle centre, z up) carries
    the foot through ``ankle_pitch`` (axis y) then ``ankle_roll`` (axis x), so the
    foot's world rotation is ``R = Ry(pitch) Rx(roll)`` and its URDF rpy is
    exactly ``(roll, pitch, 0)`` (task ``roll pitch``). Each rod ``k`` runs from
    a crank on the shank to the foot: ``{k}_crank`` (actuated, axis y, pivot
    ``C_k``) → crank of length ``crank`` → universal joint ``{k}_rod_pitch``
    (axis y) then ``{k}_rod_roll`` (axis x) at the crank end → rod of length
    ``rod`` (along −z of its frame) → spherical cut ``{k}_rod_foot`` on the foot
    at ``f_k`` (3 rows). The universal joint at the top stops the rod spinning
    about its own axis (an S–S rod would, and its mass matrix would be
    singular). Per rod 3 tree joints and 3 closure rows: two rods give 8 tree
    joints, 6 constraints, mobility 2; three rods (``ankle_redundant``) 11, 9, 2,
    one redundant motor.

    Home (``q = 0``, every joint frame world-aligned): foot level, cranks
    horizontal (``crank`` along ``∓x`` from the pivot), rods vertical, so the
    crank-to-rod transmission angle is 90° and the pivots sit at
    ``C_k = f_k − crank·u_k + rod·z``: 0.28 m above the ankle, ±0.05 m left and
    right of it. Actuation condition at home 1.2 (the roll lever 0.05 m against
    the pitch lever 0.06 m).

    Sizes and masses of a ~1.6 m humanoid's ankle: rods 0.30 m (0.06 kg
    aluminium tubes with rod ends, ``I = m L²/12`` across, 1e-6 kg m² about the
    axis), cranks 0.06 m (0.12 kg; ``i_motor`` = 2e-3 kg m² about the crank axis
    lumps the crank and the gearbox output with the rotor's reflected inertia),
    U-joint crosses 0.01 kg, ankle cross 0.05 kg, foot 1 kg with its centre of
    mass 0.04 m ahead of and 0.05 m below the ankle (a 0.22 × 0.10 × 0.06 m box).
    Motors: 40 N m peak torque, Coulomb 0.05 N m and viscous 0.01 N m s/rad;
    passive tree joints Coulomb 0.002 N m (spherical cuts carry no friction
    model).
    """
    z = np.array([0.0, 0.0, 1.0])
    lim = f'<limit lower="{_f(-math.pi)}" upper="{_f(math.pi)}" effort="{{e}}" velocity="30"/>'

    def joint(
        jn: str, parent: str, child: str, xyz, axis: str, eff: float, visc: float, coul: float
    ) -> str:
        return (
            f'  <joint name="{jn}" type="revolute">\n    <parent link="{parent}"/><child link="{child}"/>\n'
            f'    <origin xyz="{_f(*xyz)}" rpy="0 0 0"/>\n    <axis xyz="{axis}"/>\n'
            f"    {lim.format(e=_f(eff))}\n"
            f'    <dynamics damping="{_f(visc)}" friction="{_f(coul)}"/>\n  </joint>\n'
        )

    fx, fy, fz = foot_box
    ic = m_foot / 12.0
    out = [
        _header(name),
        _link(
            "shank",
            f'    <visual><origin xyz="0 0 {_f(rod / 2 + 0.02)}" rpy="0 0 0"/><geometry><cylinder radius="0.025" length="{_f(rod + 0.04)}"/></geometry><material name="grey"/></visual>\n',
        ),
        _link("ankle_cross", _inertia(m_ankle_cross, (0, 0, 0), 1e-5, 1e-5, 1e-5)),
        _link(
            "foot",
            _inertia(
                m_foot, foot_com, ic * (fy**2 + fz**2), ic * (fx**2 + fz**2), ic * (fx**2 + fy**2)
            )
            + f'    <visual><origin xyz="{_f(*foot_com)}" rpy="0 0 0"/><geometry><box size="{_f(*foot_box)}"/></geometry><material name="grey"/></visual>\n',
        ),
    ]
    joints = [
        joint("ankle_pitch", "shank", "ankle_cross", (0, 0, 0), "0 1 0", 0.0, 0.0, 0.002),
        joint("ankle_roll", "ankle_cross", "foot", (0, 0, 0), "1 0 0", 0.0, 0.0, 0.002),
    ]
    loops = []
    i_rod = m_rod * rod**2 / 12
    for n, (f, side) in rods.items():
        f = np.asarray(f, dtype=float)
        u = np.array([float(side), 0.0, 0.0])
        C = f - crank * u + rod * z
        out.append(
            _link(
                f"{n}_crank",
                _inertia(m_crank, crank * u / 2, 1e-5, i_motor, i_motor)
                + f'    <visual><origin xyz="{_f(*(crank * u / 2))}" rpy="0 0 0"/><geometry><box size="{_f(crank, 0.015, 0.015)}"/></geometry><material name="blue"/></visual>\n',
            )
        )
        out.append(_link(f"{n}_rod_cross", _inertia(m_rod_cross, (0, 0, 0), 1e-6, 1e-6, 1e-6)))
        out.append(
            _link(
                f"{n}_rod",
                _inertia(m_rod, (0, 0, -rod / 2), i_rod, i_rod, 1e-6)
                + f'    <visual><origin xyz="{_f(0, 0, -rod / 2)}" rpy="0 0 0"/><geometry><cylinder radius="0.005" length="{_f(rod)}"/></geometry><material name="orange"/></visual>\n',
            )
        )
        joints += [
            joint(f"{n}_crank", "shank", f"{n}_crank", C, "0 1 0", effort, 0.01, 0.05),
            joint(
                f"{n}_rod_pitch",
                f"{n}_crank",
                f"{n}_rod_cross",
                crank * u,
                "0 1 0",
                0.0,
                0.0,
                0.002,
            ),
            joint(
                f"{n}_rod_roll", f"{n}_rod_cross", f"{n}_rod", (0, 0, 0), "1 0 0", 0.0, 0.0, 0.002
            ),
        ]
        loops.append(
            f'  <loop_joint name="{n}_rod_foot" type="spherical">\n'
            f'    <link1 link="{n}_rod" xyz="{_f(0, 0, -rod)}" rpy="0 0 0"/>\n'
            f'    <link2 link="foot" xyz="{_f(*f)}" rpy="0 0 0"/>\n  </loop_joint>\n'
        )
    out += joints + loops
    out.extend(_transmission(f"{n}_crank") for n in rods)
    out.append('  <task link="foot" coordinates="roll pitch" home="0 0"/>\n</robot>\n')
    return "".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "urdf"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    home = (0.0, 0.4, math.pi / 2)
    (out / "planar_4rrr.urdf").write_text(
        parallel_rrr(
            "planar_4rrr",
            [(-0.3, 0.1), (0.3, 0.1), (0.3, 0.7), (-0.3, 0.7)],
            [135, 225, 315, 45],
            home,
        )
    )
    c = np.array([0.0, 0.4])
    piv3 = [
        tuple(c + 0.4243 * np.array([math.cos(math.radians(a)), math.sin(math.radians(a))]))
        for a in (210, 330, 90)
    ]
    (out / "planar_3rrr.urdf").write_text(parallel_rrr("planar_3rrr", piv3, [120, 240, 0], home))
    (out / "five_bar.urdf").write_text(five_bar())
    (out / "delta.urdf").write_text(delta())
    (out / "delta_redundant.urdf").write_text(delta("delta_redundant", legs=4))
    (out / "ankle.urdf").write_text(ankle())
    (out / "ankle_redundant.urdf").write_text(ankle("ankle_redundant", ANKLE_REDUNDANT_RODS))
    print(f"wrote URDFs to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
