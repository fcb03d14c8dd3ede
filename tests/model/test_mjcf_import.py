"""Tests of ccrobot.model.mjcf_import (MJCF → RobotDescription).

Known answers first: the round trip of every shipped robot through the MJCF
export (mass matrix, task Jacobian, constraint rank and task-space dynamics
equal to the original's to 1e-9; measured ~1e-14), the closed-form inertia
of a box and of a capsule; then MuJoCo itself as the oracle for a
hand-written file (body and site placements after ``mj_kinematics`` at
random ``qpos`` to 1e-12, measured ~4e-16; compiled body masses and
inertias to 1e-9 relative), and the errors and notes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

import ccrobot
from ccrobot.errors import UrdfError
from ccrobot.model.loader import load_robot, resolve_robot_path
from ccrobot.model.mjcf import mjcf_string
from ccrobot.model.mjcf_import import parse_mjcf_description, read_mjcf_description
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import TaskSpec

SHIPPED = ["planar_4rrr", "planar_3rrr", "five_bar", "delta"]

FIXTURE = """
<mujoco model="fixture">
  <compiler angle="degree"/>
  <default>
    <joint damping="0.1" frictionloss="0.02"/>
    <geom density="500" contype="0" conaffinity="0"/>
    <default class="light">
      <geom density="200" rgba="0.8 0.2 0.2 1"/>
      <joint damping="0.05" axis="0 0 1"/>
    </default>
  </default>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <site name="base_site" pos="0 0 0.1" euler="0 0 45"/>
    <body name="crank" pos="0.1 0 0" euler="0 0 30">
      <joint name="j_crank" axis="0 0 1"/>
      <geom type="box" size="0.05 0.01 0.02" pos="0.05 0 0"/>
      <body name="coupler" pos="0.1 0 0" euler="10 20 30">
        <joint name="j_u1" axis="0 0 1" pos="0.01 0 0"/>
        <joint name="j_u2" axis="0 1 1" pos="0.01 0.005 0" ref="20" range="-90 90"/>
        <geom type="capsule" fromto="0.01 0 0 0.21 0 0" size="0.01"/>
        <site name="c_end" pos="0.2 0 0"/>
      </body>
    </body>
    <body name="rocker" pos="0.3 0.05 0" childclass="light">
      <joint name="j_rocker"/>
      <geom type="capsule" size="0.01 0.05" euler="0 90 0" pos="0.05 0 0"/>
      <geom type="sphere" size="0.015" pos="0.1 0 0" class="main"/>
      <site name="r_end" pos="0.1 0 0"/>
      <frame pos="0.1 0 0" axisangle="0 0 1 90">
        <body name="tool" pos="0.02 0 0" xyaxes="0 1 0 -1 0 0">
          <geom type="cylinder" size="0.01 0.02" zaxis="1 0 0"/>
          <geom type="ellipsoid" size="0.01 0.02 0.03" pos="0 0 0.03" mass="0.05"/>
          <site name="task" pos="0.01 0 0" quat="0.9 0.1 0.2 0.3"/>
        </body>
      </frame>
    </body>
    <body name="floater" pos="0 0.3 0.1">
      <joint name="j_f" axis="1 0 0" pos="0 0 0.02"/>
      <inertial pos="0 0 0.05" mass="0.5" diaginertia="1e-3 2e-3 3e-3" euler="0 0 45"/>
    </body>
  </worldbody>
  <equality>
    <connect name="cl" site1="c_end" site2="r_end"/>
    <weld name="w" body1="floater" body2="tool"/>
  </equality>
  <actuator>
    <motor name="m_crank" joint="j_crank" gear="2" ctrlrange="-1.5 1.5"/>
    <position name="p_rocker" joint="j_rocker" kp="10"/>
    <motor name="m_f" joint="j_f" forcerange="-3 4"/>
  </actuator>
</mujoco>
"""


def _mjcf(worldbody: str, extra: str = "", compiler: str = "") -> str:
    return f"<mujoco>{compiler}<worldbody>{worldbody}</worldbody>{extra}</mujoco>"


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def fixture():
    desc = parse_mjcf_description(FIXTURE, "fixture.xml")
    return desc, RobotModel(desc)


# ---------------------------------------------------------------- round trip
@pytest.mark.parametrize("name", SHIPPED)
def test_round_trip_through_the_export_reproduces_the_robot(name):
    robot = ccrobot.load_robot(name)
    desc = parse_mjcf_description(mjcf_string(robot), f"{name}.xml")
    assert desc.task is not None and desc.notes == ()
    desc = dataclasses.replace(
        desc, task=TaskSpec(desc.task.link, robot.task_coordinates, None, desc.task.origin)
    )
    back = RobotModel(desc)
    assert back.actuated_joint_names == robot.actuated_joint_names
    np.testing.assert_array_equal(back.effort_limit, robot.effort_limit)
    perm = [back.joint_names.index(j) for j in robot.joint_names]  # Pinocchio orders by name
    np.testing.assert_array_equal(back.joint_damping[perm], robot.joint_damping)
    np.testing.assert_array_equal(back.joint_friction[perm], robot.joint_friction)
    assert all(lp.type == "spherical" for lp in back.description.loops)
    assert back.n_constraint_rows == robot.n_constraint_rows
    if name == "delta":  # two connects per revolute cut: 12 rows, 10 independent
        assert (back.closure.n_full_rows, back.n_constraint_rows) == (12, 10)
    rng = np.random.default_rng(7)
    qs = [robot.q_home] + [
        robot.inverse_kinematics(robot.home_pose + rng.normal(scale=0.01, size=robot.n_task))
        for _ in range(3)
    ]
    for q in qs:
        qb = np.empty(back.n_tree)
        qb[perm] = q
        assert back.constraint_residual(qb) < 1e-12
        M, Mb = robot.mass_matrix(q), back.mass_matrix(qb)[np.ix_(perm, perm)]
        np.testing.assert_allclose(Mb, M, rtol=0, atol=1e-9 * np.abs(M).max())
        J, Jb = robot.task_jacobian(q), back.task_jacobian(qb)[:, perm]
        np.testing.assert_allclose(Jb, J, rtol=0, atol=1e-9 * np.abs(J).max())
        rank = np.linalg.matrix_rank
        assert rank(back.constraint_jacobian(qb)) == rank(robot.constraint_jacobian(q))
        xdot = rng.normal(scale=0.2, size=robot.n_task)
        (A, h), (Ab, hb) = robot.task_dynamics(q, xdot), back.task_dynamics(qb, xdot)
        np.testing.assert_allclose(Ab, A, rtol=0, atol=1e-9 * np.abs(A).max())
        np.testing.assert_allclose(hb, h, rtol=0, atol=1e-9 * max(np.abs(h).max(), 1.0))


# ------------------------------------------------------------------- fixture
def test_fixture_description(fixture):
    desc, robot = fixture
    assert desc.name == "fixture"
    assert {"world", "crank", "coupler", "rocker", "tool", "floater"} <= set(desc.links)
    js = desc.joints
    assert (js["j_crank"].damping, js["j_crank"].friction) == (0.1, 0.02)
    assert js["j_rocker"].damping == 0.05  # childclass "light"
    assert js["tool__fixed"].type == "fixed"  # a body without joints is welded
    # two hinges in one body: the chain rocker-free coupler__j_u1 -> coupler__j_u2 -> coupler
    assert (js["j_u1"].child, js["j_u2"].parent, js["coupler__fixed"].child) == (
        "coupler__j_u1",
        "coupler__j_u1",
        "coupler",
    )
    m = robot.model
    assert m.inertias[m.getJointId("j_u1")].mass == 0.0  # the massless intermediate link
    assert desc.actuated == ("j_crank", "j_f")
    assert (js["j_crank"].effort, js["j_f"].effort) == (3.0, 4.0)  # gear 2 x 1.5; forcerange
    np.testing.assert_array_equal(robot.effort_limit, [3.0, 4.0])
    loops = {lp.name: lp for lp in desc.loops}
    assert (loops["cl"].type, loops["w"].type) == ("spherical", "fixed")
    assert any("'p_rocker'" in n and "skipped" in n for n in desc.notes)
    assert any("'cl' is open at qpos0" in n for n in desc.notes)
    assert desc.task is not None and desc.task.link == "tool"
    assert set(desc.frames) == {"base_site", "c_end", "r_end", "task"}
    assert desc.frames["base_site"][0] == "world"
    # the weld was defined at qpos0 (= 0 here for the bodies it joins): its 6 rows vanish
    rows = robot.loop_closure_rows(np.zeros(robot.n_tree))
    labels = robot.closure.full_row_labels
    assert max(abs(r) for r, lab in zip(rows, labels, strict=True) if lab.startswith("w[")) < 1e-15


def test_fixture_inertia_closed_forms(fixture, mujoco):
    desc, robot = fixture
    m = robot.model
    # box 0.1 x 0.02 x 0.04 m at density 500 (main class), centre (0.05, 0, 0) in the crank frame
    a, b, c = 0.05, 0.01, 0.02
    mass = 500 * 8 * a * b * c
    I = m.inertias[m.getJointId("j_crank")]
    assert I.mass == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(I.lever, [0.05, 0, 0], atol=1e-15)
    box = mass / 3 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(I.inertia, box, rtol=0, atol=1e-12 * box.max())
    # capsule r = 0.01 from x = 0.01 to 0.21 in the coupler frame, density 500: a cylinder of
    # length L plus two hemispheres (centroid 3r/8 from the face, own moment 83/320 m r²)
    r, L, rho = 0.01, 0.2, 500.0
    m_c, m_h = rho * math.pi * r * r * L, rho * 2 / 3 * math.pi * r**3
    axial = m_c * r * r / 2 + 2 * (2 / 5 * m_h * r * r)
    dh = L / 2 + 3 * r / 8
    transverse = m_c * (3 * r * r + L * L) / 12 + 2 * (83 / 320 * m_h * r * r + m_h * dh * dh)
    Ic = m.inertias[m.getJointId("j_u2")]  # the coupler (via its fixed joint) on hinge j_u2
    assert Ic.mass == pytest.approx(m_c + 2 * m_h, rel=1e-12)
    cap = np.diag([axial, transverse, transverse])  # capsule axis along the coupler's x
    # j_u2's frame: at the hinge's pos and turned by -ref about its axis
    Xc = m.frames[m.getFrameId("coupler", pin.FrameType.BODY)].placement
    lever = Xc.act(np.array([0.11, 0.0, 0.0]))
    np.testing.assert_allclose(Ic.lever, lever, atol=1e-15)
    Rc = Xc.rotation
    np.testing.assert_allclose(Ic.inertia, Rc @ cap @ Rc.T, rtol=0, atol=1e-12 * transverse)
    # and MuJoCo's compiled body mass and principal inertia
    mm = mujoco.MjModel.from_xml_string(FIXTURE)
    for body, total, moments in (("crank", mass, box), ("coupler", m_c + 2 * m_h, cap)):
        bid = mm.body(body).id
        assert mm.body_mass[bid] == pytest.approx(total, rel=1e-9)
        np.testing.assert_allclose(
            np.sort(mm.body_inertia[bid]), np.sort(np.diag(moments)), rtol=1e-9
        )


def _body_inertias_world(mujoco, mm, md):
    """MuJoCo's body inertias in the world frame, ``name → pin.Inertia``."""
    out = {}
    for b in range(1, mm.nbody):
        R = md.ximat[b].reshape(3, 3)
        out[mm.body(b).name] = pin.Inertia(
            float(mm.body_mass[b]), md.xipos[b].copy(), R @ np.diag(mm.body_inertia[b]) @ R.T
        )
    return out


@pytest.mark.parametrize("model_text", [FIXTURE], ids=["fixture"])
def test_kinematics_and_inertias_match_mujoco(mujoco, model_text):
    desc = parse_mjcf_description(model_text)
    mm = mujoco.MjModel.from_xml_string(model_text)
    md = mujoco.MjData(mm)
    pm = pin.buildModelFromXML(desc.xml)
    pd = pm.createData()
    rng = np.random.default_rng(11)
    for trial in range(6):
        qpos = mm.qpos0.copy() if trial == 0 else rng.uniform(-math.pi, math.pi, mm.nq)
        md.qpos[:] = qpos
        mujoco.mj_kinematics(mm, md)
        q = np.zeros(pm.nq)
        for j in range(mm.njnt):  # ccrobot's q is MuJoCo's qpos, joint by joint
            q[pm.idx_qs[pm.getJointId(mm.joint(j).name)]] = qpos[mm.jnt_qposadr[j]]
        pin.framesForwardKinematics(pm, pd, q)
        for b in range(1, mm.nbody):  # every body's link frame is its MuJoCo frame
            T = pd.oMf[pm.getFrameId(mm.body(b).name, pin.FrameType.BODY)]
            np.testing.assert_allclose(T.translation, md.xpos[b], rtol=0, atol=1e-12)
            np.testing.assert_allclose(T.rotation, md.xmat[b].reshape(3, 3), rtol=0, atol=1e-12)
        for s in range(mm.nsite):
            link, P = desc.frames[mm.site(s).name]
            T = pd.oMf[pm.getFrameId(link, pin.FrameType.BODY)].homogeneous @ P
            np.testing.assert_allclose(T[:3, 3], md.site_xpos[s], rtol=0, atol=1e-12)
            np.testing.assert_allclose(T[:3, :3], md.site_xmat[s].reshape(3, 3), atol=1e-12)
        # inertias: the sum of the MuJoCo bodies on each Pinocchio joint, in world axes
        expected: dict[int, pin.Inertia] = {}
        for name, I in _body_inertias_world(mujoco, mm, md).items():
            j = pm.frames[pm.getFrameId(name, pin.FrameType.BODY)].parentJoint
            expected[j] = expected.get(j, pin.Inertia.Zero()) + I
        for j, I in expected.items():
            ours = pd.oMi[j].act(pm.inertias[j])
            np.testing.assert_allclose(
                ours.matrix(), I.matrix(), rtol=0, atol=1e-9 * np.abs(I.matrix()).max()
            )


@pytest.mark.parametrize("seq", ["xyz", "XYZ", "zyx", "ZxY"])
@pytest.mark.parametrize("angle", ["degree", "radian"])
def test_orientation_forms_match_mujoco(mujoco, seq, angle):
    a = 1.0 if angle == "radian" else 57.29577951308232
    sites = [
        f'<site name="e" euler="{0.3 * a} {-1.1 * a} {2.0 * a}"/>',
        f'<site name="aa" axisangle="1 2 -0.5 {0.7 * a}"/>',
        '<site name="xy" xyaxes="1 1 0 0 1 1"/>',
        '<site name="z" zaxis="0.2 -0.3 1"/>',
        '<site name="zdown" zaxis="0 0 -1"/>',
        '<site name="q" quat="2 0.3 -0.4 1"/>',
        '<site name="ft" type="capsule" fromto="0 0 0 0.1 -0.2 0.3" size="0.01"/>',
    ]
    text = _mjcf("".join(sites), compiler=f'<compiler angle="{angle}" eulerseq="{seq}"/>')
    desc = parse_mjcf_description(text)
    mm = mujoco.MjModel.from_xml_string(text)
    md = mujoco.MjData(mm)
    mujoco.mj_kinematics(mm, md)
    for s in range(mm.nsite):
        link, P = desc.frames[mm.site(s).name]
        assert link == "world"
        np.testing.assert_allclose(P[:3, :3], md.site_xmat[s].reshape(3, 3), atol=1e-14)
        np.testing.assert_allclose(P[:3, 3], md.site_xpos[s], atol=1e-15)


def test_connect_and_weld_anchors_follow_mujoco(mujoco):
    """Body forms: body2's side is computed from qpos0 (connect) and from relpose (weld)."""
    text = _mjcf(
        """
        <body name="a" pos="0.1 0 0"><joint name="ja" axis="0 0 1"/>
          <geom size="0.01" pos="0.1 0 0"/>
          <body name="b" pos="0.2 0 0" euler="0 0 60"><joint name="jb" axis="0 0 1" pos="0.01 0 0"/>
            <geom size="0.01" pos="0.1 0 0"/>
          </body>
        </body>
        <body name="c" pos="0 0.2 0" euler="0 30 0"><joint name="jc" axis="0 1 0"/>
          <geom size="0.01" pos="0 0 0.1"/>
        </body>""",
        """<equality>
          <connect name="k" body1="b" body2="c" anchor="0.15 0.02 0"/>
          <connect name="kw" body1="b" anchor="0.1 0 0"/>
          <weld name="w" body1="a" body2="c" anchor="0.01 0.02 0.03" relpose="0.1 0.2 0.3 1 0.2 0 0"/>
          <weld name="w0" body1="a" body2="c" anchor="0.01 0.02 0.03"/>
        </equality>""",
    )
    desc = parse_mjcf_description(text)
    mm = mujoco.MjModel.from_xml_string(text)
    loops = {lp.name: lp for lp in desc.loops}
    assert loops["kw"].link2 == "world"
    for name in ("k", "kw"):
        data = mm.eq_data[mm.equality(name).id]
        np.testing.assert_allclose(loops[name].origin1[:3, 3], data[:3], atol=1e-15)
        np.testing.assert_allclose(loops[name].origin2[:3, 3], data[3:6], atol=1e-14)
    for name in ("w", "w0"):
        lp, data = loops[name], mm.eq_data[mm.equality(name).id]
        np.testing.assert_allclose(lp.origin2[:3, 3], data[:3], atol=1e-15)  # anchor in body2
        np.testing.assert_allclose(lp.origin1[:3, 3], data[3:6], atol=1e-14)  # point in body1
        quat = data[6:10] / np.linalg.norm(data[6:10])  # body2's orientation in body1
        R = pin.Quaternion(quat[0], *quat[1:]).toRotationMatrix()
        np.testing.assert_allclose(lp.origin1[:3, :3] @ lp.origin2[:3, :3].T, R, atol=1e-14)
    assert not any("'k'" in n or "'w0'" in n for n in desc.notes)  # closed at qpos0
    assert any("'w' is open at qpos0" in n for n in desc.notes)  # relpose differs from qpos0


def test_several_top_level_bodies_hang_from_a_world_link():
    text = _mjcf(
        '<body name="p"><joint name="jp"/><geom size="0.01" pos="0.1 0 0"/></body>'
        '<body name="s" pos="1 0 0"><geom size="0.02"/></body>'
        '<body name="r" pos="0 1 0"><joint name="jr"/><geom size="0.01" pos="0.1 0 0"/></body>'
    )
    desc = parse_mjcf_description(text)
    assert [js.parent for js in desc.joints.values()] == ["world"] * 3
    m = pin.buildModelFromXML(desc.xml)
    assert sorted(m.names[1:]) == ["jp", "jr"]
    assert m.inertias[0].mass == pytest.approx(1000 * 4 / 3 * math.pi * 0.02**3)  # s is welded


def test_include_and_mesh_notes(tmp_path):
    (tmp_path / "part.xml").write_text(
        '<mujoco><body name="b"><joint name="j"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<geom type="mesh" mesh="shell"/><geom type="mesh" mesh="present"/></body></mujoco>'
    )
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "present.stl").write_text("solid x\nendsolid x\n")
    main = tmp_path / "robot.xml"
    main.write_text(
        '<mujoco><compiler meshdir="meshes"/><asset><mesh file="shell.stl"/>'
        '<mesh file="present.stl"/></asset>'
        '<worldbody><include file="part.xml"/><site name="task" pos="0 0 1"/></worldbody></mujoco>'
    )
    desc = read_mjcf_description(main)
    assert desc.notes == (
        f"mesh 'shell' not found ({tmp_path / 'meshes' / 'shell.stl'}); drawn as primitives",
    )
    assert str((tmp_path / "meshes" / "present.stl").resolve()) in desc.xml  # drawn as a mesh
    assert desc.joints["j"].parent == "world"


def test_gravity_and_spring_notes():
    desc = parse_mjcf_description(
        '<mujoco><option gravity="0 0 -1.62"/><worldbody><body><joint stiffness="3" armature="0.1"/>'
        '<geom size="0.1"/></body></worldbody></mujoco>'
    )
    assert any("gravity is (0.0 0.0 -1.62)" in n and "plant.gravity" in n for n in desc.notes)
    assert any("spring" in n for n in desc.notes) and any("armature" in n for n in desc.notes)


# -------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("body", "extra", "fragments"),
    [
        (
            '<body name="c"><joint name="s" type="slide"/><geom size="1"/></body>',
            "",
            ["<joint name='s'>", "slide", "hinge", ":1:"],
        ),
        ('<body name="c"><joint type="ball"/><geom size="1"/></body>', "", ["ball joint"]),
        ('<body name="c"><freejoint/><geom size="1"/></body>', "", ["<freejoint>", "free joint"]),
        (
            '<body name="c"><joint/><geom size="0.1 abc"/></body>',
            "",
            ["<geom>", "size='0.1 abc'", "numbers"],
        ),
        (
            '<body name="c"><joint axis="0 1"/><geom size="1"/></body>',
            "",
            ["<joint>", "axis='0 1'", "3 numbers"],
        ),
        (
            '<body name="c"><joint axis="0 0 0"/><geom size="1"/></body>',
            "",
            ["<joint>", "axis", "zero"],
        ),
        (
            '<body name="c"><joint/><geom type="cube" size="1"/></body>',
            "",
            ["<geom>", "type='cube'", "box"],
        ),
        (
            '<body name="c"><joint/><geom class="nope" size="1"/></body>',
            "",
            ["class='nope'", "main"],
        ),
        (
            '<body name="c"><joint/><geom type="box" size="1 1"/></body>',
            "",
            ["size='1 1'", "3 positive"],
        ),
        (
            '<body name="c"><joint damping="-1"/><geom size="1"/></body>',
            "",
            ["damping='-1'", ">= 0"],
        ),
        (
            '<body name="c"><joint/><geom size="1" quat="1 0 0 0" euler="0 0 1"/></body>',
            "",
            ["quat and euler", "at most one"],
        ),
        (
            '<body name="c"><joint/><composite type="grid" count="2 2 1"/></body>',
            "",
            ["<composite>", "not supported"],
        ),
        (
            '<body name="c"><joint name="a"/><joint name="a"/><geom size="1"/></body>',
            "",
            ["'a' is used twice"],
        ),
        (
            '<body name="c"><joint name="j"/><geom size="1"/></body>',
            '<equality><joint joint1="j"/></equality>',
            ["<joint>", "<connect>", "<weld>"],
        ),
        (
            '<body name="c"><joint name="j"/><geom size="1"/></body>',
            '<equality><connect body1="c" body2="x" anchor="0 0 0"/></equality>',
            ["body2='x'", "not a body"],
        ),
        (
            '<body name="c"><joint name="j"/><geom size="1"/></body>',
            '<actuator><motor joint="q"/></actuator>',
            ["joint='q'", "hinges: j"],
        ),
        (
            '<body name="c"><joint name="j"/><geom size="1"/></body>',
            '<actuator><motor joint="j" ctrlrange="1 -1"/></actuator>',
            ["ctrlrange='1 -1'"],
        ),
    ],
)
def test_unsupported_or_bad_content_raises_naming_the_element(body, extra, fragments):
    with pytest.raises(UrdfError) as info:
        parse_mjcf_description(_mjcf(body, extra), "bad.xml")
    msg = str(info.value)
    assert msg.startswith("bad.xml:") and all(f in msg for f in fragments), msg
    assert info.value.exit_code == 2


def test_inertia_from_meshes_raises(tmp_path):
    body = '<body name="arm"><joint/><geom type="mesh" mesh="m"/></body>'
    text = f'<mujoco><asset><mesh name="m" file="arm.stl"/></asset><worldbody>{body}</worldbody></mujoco>'
    with pytest.raises(
        UrdfError, match=r"body 'arm': its inertia would come from a missing mesh 'm'"
    ):
        parse_mjcf_description(text, str(tmp_path / "r.xml"))
    (tmp_path / "arm.stl").write_text("solid x\nendsolid x\n")
    with pytest.raises(UrdfError, match=r"body 'arm': inertia from mesh 'm' .* <inertial>"):
        parse_mjcf_description(text, str(tmp_path / "r.xml"))


def test_not_mjcf_raises(tmp_path):
    with pytest.raises(UrdfError, match="not well-formed XML"):
        parse_mjcf_description("<mujoco><worldbody>")
    with pytest.raises(UrdfError, match="<mujoco>"):
        parse_mjcf_description("<robot/>")
    with pytest.raises(UrdfError, match="no such MJCF file"):
        read_mjcf_description(tmp_path / "none.xml")


# -------------------------------------------------------------------- loader
def test_load_robot_reads_mjcf_paths(tmp_path):
    path = tmp_path / "fixture.xml"
    path.write_text(FIXTURE)
    assert resolve_robot_path("robot.xml").name == "robot.xml"
    robot = load_robot(path)
    assert robot.n_tree == 5 and robot.task_coordinates == ("x", "y", "z")
    (tmp_path / "notask.mjcf").write_text(FIXTURE.replace('name="task"', 'name="tip"'))
    with pytest.raises(UrdfError, match="names no task frame"):
        load_robot(tmp_path / "notask.mjcf")
