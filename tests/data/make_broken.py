"""Regenerate the broken URDFs in tests/data/broken/ from urdf/planar_4rrr.urdf.

Each file breaks exactly one rule; EXPECTED maps file name -> (exit code of
``ccrobot check``, fragment the message must contain).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SRC = (HERE.parents[1] / "urdf" / "planar_4rrr.urdf").read_text()

EXPECTED = {
    "not_xml.urdf": (2, "not well-formed XML"),
    "truncated.urdf": (2, "not well-formed XML"),
    "loop_missing_link.urdf": (2, "leg9_distal"),
    "loop_prismatic.urdf": (2, "use one of revolute, spherical, fixed"),
    "loop_spherical_friction.urdf": (2, "friction is modelled on revolute loop joints only"),
    "duplicate_link.urdf": (2, "duplicate link name"),
    "duplicate_joint.urdf": (2, "duplicate joint name"),
    "zero_mass.urdf": (2, "mass must be > 0"),
    "negative_mass.urdf": (2, "mass must be > 0"),
    "inertia_not_pd.urdf": (2, "not positive (semi-)definite"),
    "task_missing_link.urdf": (2, "<task> names link"),
    "transmission_missing_joint.urdf": (2, "leg7_actuator"),
    "continuous_joint.urdf": (2, "continuous"),
    # a loop joint's axes tilted against the plane: no closed configuration exists
    "loop_axes_misaligned.urdf": (1, "no closed configuration found"),
    "under_actuated.urdf": (1, "under-actuated"),
    "too_many_loops.urdf": (1, "mobility"),
    # a tilted actuator axis is a legal spatial model; here it leaves 7 independent
    # closure rows (mobility 2) for a 3-coordinate task
    "non_planar.urdf": (1, "mobility 2 differs"),
}


def _sub(pattern: str, repl: str, count: int = 1) -> str:
    out, n = re.subn(pattern, repl, SRC, count=count)
    if n != count:
        raise SystemExit(f"pattern not found in planar_4rrr.urdf: {pattern}")
    return out


def build() -> dict[str, str]:
    files = {
        "not_xml.urdf": "this is not a robot description\n",
        "truncated.urdf": SRC[: len(SRC) // 2],
        "loop_missing_link.urdf": _sub(r'<link1 link="leg2_distal"', '<link1 link="leg9_distal"'),
        "loop_prismatic.urdf": _sub(
            r'<loop_joint name="leg3_platform" type="revolute"',
            '<loop_joint name="leg3_platform" type="prismatic"',
        ),
        "duplicate_link.urdf": _sub(r'<link name="leg2_distal">', '<link name="leg2_proximal">'),
        "duplicate_joint.urdf": _sub(r'<joint name="leg3_elbow"', '<joint name="leg2_elbow"'),
        "zero_mass.urdf": _sub(r'<mass value="0.3"/>', '<mass value="0"/>', 1),
        "negative_mass.urdf": _sub(r'<mass value="0.5"/>', '<mass value="-0.5"/>'),
        "inertia_not_pd.urdf": _sub(r'izz="0.001"', 'izz="-0.001"'),
        "task_missing_link.urdf": _sub(r'<task link="platform"', '<task link="end_effector"'),
        "transmission_missing_joint.urdf": _sub(
            r'<joint name="leg4_actuator"><hardwareInterface>',
            '<joint name="leg7_actuator"><hardwareInterface>',
        ),
        "continuous_joint.urdf": _sub(
            r'<joint name="leg2_elbow" type="revolute">',
            '<joint name="leg2_elbow" type="continuous">',
        ),
        "loop_spherical_friction.urdf": _sub(
            r'<loop_joint name="leg3_platform" type="revolute"',
            '<loop_joint name="leg3_platform" type="spherical"',
        ),
        "loop_axes_misaligned.urdf": _sub(
            r'<link2 link="platform" xyz="0.04242640687119284 -0.04242640687119286 0.0" rpy="0 0 0"/>',
            '<link2 link="platform" xyz="0.04242640687119284 -0.04242640687119286 0.0" rpy="0.01 0 0"/>',
        ),
        "non_planar.urdf": _sub(r'<axis xyz="0 0 1"/>', '<axis xyz="1 0 0"/>'),
    }
    ua = SRC
    for k in (3, 4):
        ua = re.sub(
            rf'  <transmission name="leg{k}_actuator_transmission">.*?</transmission>\n',
            "",
            ua,
            flags=re.S,
        )
    files["under_actuated.urdf"] = ua
    # Pin the middle of every proximal link to the base: closed at home, but
    # 6 + 8 independent constraints on 9 tree joints lock the mechanism.
    import pinocchio as pin

    model = pin.buildModelFromXML(SRC)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    extra = ""
    for k in range(1, 5):
        body = data.oMf[model.getFrameId(f"leg{k}_proximal")]
        p = body.act(np.array([0.15, 0.0, 0.0]))
        extra += (
            f'  <loop_joint name="extra{k}" type="revolute">\n'
            f'    <link1 link="leg{k}_proximal" xyz="0.15 0 0" rpy="0 0 0"/>\n'
            f'    <link2 link="base" xyz="{float(p[0])!r} {float(p[1])!r} 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n  </loop_joint>\n'
        )
    files["too_many_loops.urdf"] = SRC.replace("  <transmission", extra + "  <transmission", 1)
    return files


def main() -> None:
    out = HERE / "broken"
    out.mkdir(exist_ok=True)
    for name, text in build().items():
        (out / name).write_text(text)
    print(f"wrote {len(EXPECTED)} files to {out}")


if __name__ == "__main__":
    main()
