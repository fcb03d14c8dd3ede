"""MJCF (MuJoCo) export of a closed-chain robot: the Pinocchio tree plus ``<connect>`` loops.

The exported model is the same open tree :class:`~ccrobot.model.RobotModel`
simulates — one body per Pinocchio joint (fixed links already merged), the
joint placements, axes and inertias of ``robot.model`` — with:

* every loop closure as equality constraints between the two loop-joint
  frames (anchors in the first side's body; MuJoCo places the second side's
  anchors from the assembled configuration ``q = 0``): a spherical cut is one
  ``<connect>`` (a ball joint); a revolute cut is one ``<connect>`` in a planar
  robot (its axis rows are redundant there) and two ``<connect>`` at
  ``±d`` along the cut axis in a spatial one (``d`` =
  :data:`REVOLUTE_CONNECT_OFFSET` × the characteristic length: two ball joints
  on the axis leave exactly the rotation about it free); a fixed cut is a
  ``<weld>``. MuJoCo's equality
  constraints are *soft*; :data:`LOOP_SOLREF` and :data:`LOOP_SOLIMP` make them
  stiff (time constant 2 ms, impedance 0.9999), so constrained accelerations
  match the rigid model to ~1e-4 relative;
* joint ``damping`` (viscous, the URDF ``<dynamics damping>``) and
  ``frictionloss`` (MuJoCo's dry friction, for the URDF ``friction``; MuJoCo
  has no tanh Coulomb law, and a cut joint has no MuJoCo joint, so loop-joint
  friction is dropped);
* a ``<motor>`` on every actuated joint (gear 1, control range ± the effort
  limit) in transmission order, so ``data.ctrl`` is ``tau_actuated``;
* a ``site`` named ``task`` at the task frame; contacts are disabled (the
  planar mechanism's links overlap in the plane by design);
* gravity of the Pinocchio model (along −z, normal to the plane).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ccrobot.errors import ModelProblem
from ccrobot.model.robot import RobotModel

#: ``solref`` of the loop constraints (time constant [s], damping ratio).
LOOP_SOLREF = (0.002, 1.0)
#: ``solimp`` of the loop constraints (d0, d_width, width, midpoint, power).
LOOP_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
#: Half distance between the two ``<connect>`` of a revolute cut in a spatial
#: robot, as a fraction of ``robot.characteristic_length``.
REVOLUTE_CONNECT_OFFSET = 0.5


def _fmt(a: np.ndarray | list[float] | tuple[float, ...]) -> str:
    return " ".join(
        repr(float(0.0 if abs(x) < 1e-300 else x)) for x in np.asarray(a, dtype=float).ravel()
    )


def _quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix → unit quaternion ``(w, x, y, z)`` (MuJoCo order)."""
    q = pin.Quaternion(np.asarray(R, dtype=float))
    q.normalize()
    return np.array([q.w, q.x, q.y, q.z])


def _joint_axes(model: pin.Model) -> list[np.ndarray]:
    """Axis of every 1-DOF revolute joint in its own frame (from the motion subspace at q = 0)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes = [np.zeros(3)]
    for j in range(1, model.njoints):
        jm = model.joints[j]
        col = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)[:, jm.idx_v]
        lin, ang = col[:3], col[3:]
        if jm.nv != 1 or np.linalg.norm(ang) < 1e-12 or np.linalg.norm(lin) > 1e-12:
            raise ModelProblem(
                f"joint {model.names[j]!r}: MJCF export supports 1-DOF revolute joints only"
            )
        axes.append(ang / np.linalg.norm(ang))
    return axes


def mjcf_string(
    robot: RobotModel,
    *,
    friction: bool = True,
    timestep: float = 1e-3,
    integrator: str = "RK4",
    visual: bool = True,
) -> str:
    """The MJCF document of ``robot`` (see the module docstring).

    Args:
        robot: The model (its current mass scale is exported).
        friction: Export joint damping and frictionloss (``False``: a frictionless model).
        timestep: MuJoCo ``option timestep`` [s].
        integrator: MuJoCo integrator (``Euler``, ``RK4``, ``implicit``, ``implicitfast``).
        visual: Add massless, non-colliding capsules along the links.

    Returns:
        The XML text.
    """
    model = robot.model
    axes = _joint_axes(model)
    root = ET.Element("mujoco", model=robot.name)
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    opt = ET.SubElement(
        root,
        "option",
        timestep=repr(float(timestep)),
        integrator=integrator,
        gravity=_fmt(model.gravity.linear),
    )
    ET.SubElement(opt, "flag", contact="disable")
    world = ET.SubElement(root, "worldbody")
    bodies: dict[int, ET.Element] = {0: world}
    names = {j: f"{model.names[j]}__body" for j in range(1, model.njoints)}
    specs = robot.description.joints
    for j in range(1, model.njoints):
        M = model.jointPlacements[j]
        parent = bodies[model.parents[j]]
        body = ET.SubElement(
            parent, "body", name=names[j], pos=_fmt(M.translation), quat=_fmt(_quat(M.rotation))
        )
        inertia = model.inertias[j]
        I = np.asarray(inertia.inertia)
        ET.SubElement(
            body,
            "inertial",
            pos=_fmt(inertia.lever),
            mass=repr(max(float(inertia.mass), 1e-12)),
            fullinertia=_fmt([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]),
        )
        jname = model.names[j]
        attrs = {"name": jname, "type": "hinge", "axis": _fmt(axes[j])}
        if friction and jname in specs:
            attrs["damping"] = repr(float(specs[jname].damping))
            attrs["frictionloss"] = repr(float(specs[jname].friction))
        ET.SubElement(body, "joint", **attrs)
        bodies[j] = body
    if visual:
        for j in range(1, model.njoints):
            p = model.parents[j]
            if p > 0:
                a = np.asarray(model.jointPlacements[j].translation)
                if np.linalg.norm(a) > 1e-9:
                    ET.SubElement(
                        bodies[p],
                        "geom",
                        type="capsule",
                        size="0.005",
                        fromto=_fmt(np.r_[np.zeros(3), a]),
                        contype="0",
                        conaffinity="0",
                        mass="0",
                        group="1",
                    )
        for f1, _f2 in robot.loop_frame_ids:
            fr = model.frames[f1]
            a = np.asarray(fr.placement.translation)
            if (
                np.linalg.norm(a) <= 1e-9
            ):  # a cut at the joint (the Delta's crosses): no link to draw
                continue
            ET.SubElement(
                bodies[fr.parentJoint],
                "geom",
                type="capsule",
                size="0.005",
                fromto=_fmt(np.r_[np.zeros(3), a]),
                contype="0",
                conaffinity="0",
                mass="0",
                group="1",
            )
    task = model.frames[robot.task_frame_id]
    ET.SubElement(
        bodies[task.parentJoint],
        "site",
        name="task",
        pos=_fmt(task.placement.translation),
        quat=_fmt(_quat(task.placement.rotation)),
        size="0.01",
    )
    if robot.loop_frame_ids:
        eq = ET.SubElement(root, "equality")
        d = REVOLUTE_CONNECT_OFFSET * robot.characteristic_length
        solver = {"solref": _fmt(LOOP_SOLREF), "solimp": _fmt(LOOP_SOLIMP)}
        for k, (lp, (f1, f2)) in enumerate(
            zip(robot.description.loops, robot.loop_frame_ids, strict=True)
        ):
            F1, F2 = model.frames[f1], model.frames[f2]
            # a loop side on the fixed base (Pinocchio's universe) is on MuJoCo's world body
            b1 = names.get(F1.parentJoint, "world")
            b2 = names.get(F2.parentJoint, "world")
            name = f"loop{k}_{lp.name}"
            p1 = np.asarray(F1.placement.translation)
            if lp.type == "fixed":
                ET.SubElement(
                    eq,
                    "weld",
                    name=name,
                    body1=b1,
                    body2=b2,
                    anchor=_fmt(F2.placement.translation),
                    **solver,
                )
            elif lp.type == "revolute" and robot.plane_normal is None:
                a = np.asarray(F1.placement.rotation) @ lp.axis
                for tag, s in (("a", 1.0), ("b", -1.0)):
                    ET.SubElement(
                        eq,
                        "connect",
                        name=f"{name}_{tag}",
                        body1=b1,
                        body2=b2,
                        anchor=_fmt(p1 + s * d * a),
                        **solver,
                    )
            else:
                ET.SubElement(
                    eq, "connect", name=name, body1=b1, body2=b2, anchor=_fmt(p1), **solver
                )
    act = ET.SubElement(root, "actuator")
    for name, lim in zip(robot.actuated_joint_names, robot.effort_limit, strict=True):
        attrs = {"name": f"motor_{name}", "joint": name, "gear": "1"}
        if lim > 0 and math.isfinite(lim):
            attrs["ctrlrange"] = f"{-float(lim)!r} {float(lim)!r}"
        ET.SubElement(act, "motor", **attrs)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def export_mjcf(robot: RobotModel, out: str | Path | None = None, **kw: object) -> str:
    """Write :func:`mjcf_string` to ``out`` (atomically) and return the text.

    Raises:
        OutputError: ``out`` cannot be written.
    """
    from ccrobot.model.convert import write_text_atomically

    text = mjcf_string(robot, **kw)  # type: ignore[arg-type]
    if out is not None:
        write_text_atomically(text, out, "MJCF file")
    return text


def mujoco_joint_order(robot: RobotModel) -> list[str]:
    """Joint names in MuJoCo ``qpos`` order (depth first, like Pinocchio's): equal to ``robot.joint_names``."""
    return list(robot.joint_names)


__all__ = [
    "LOOP_SOLIMP",
    "LOOP_SOLREF",
    "REVOLUTE_CONNECT_OFFSET",
    "export_mjcf",
    "mjcf_string",
    "mujoco_joint_order",
]
