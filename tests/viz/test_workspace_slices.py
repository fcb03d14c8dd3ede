"""ccrobot.viz.workspace on any task: slices over two task coordinates, and ``ccrobot workspace``.

Known answers: the pre-slice planar map of the 4RRR (``tests/data/workspace_planar_4rrr_default.npz``,
written by ``workspace_grid(load_robot("planar_4rrr"))`` at commit e4d6e5f, before the slices);
the Delta's closed-form inverse kinematics (as in ``tests/model/test_delta.py``); the ankle's
left–right mirror symmetry.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import ccrobot
from ccrobot.cli import main
from ccrobot.errors import ConfigError
from ccrobot.viz.workspace import (
    DEFAULT_ANGLE_RESOLUTION,
    WorkspaceGrid,
    base_pivots,
    default_resolution,
    workspace_figure,
    workspace_grid,
)

DATA = Path(__file__).resolve().parents[1] / "data"

# The Delta's sizes (urdf/delta.urdf, scripts/make_urdfs.py delta()).
RB, RP, LA, LF, ARM0 = 0.20, 0.05, 0.20, 0.50, math.radians(30.0)


def delta_legs(p: np.ndarray) -> list[tuple[float, float, float]]:
    """Per leg ``(a, b, K)`` of ``a cos θ + b sin θ = K`` (tests/model/test_delta.py)."""
    z = np.array([0.0, 0.0, 1.0])
    out = []
    for k in range(3):
        phi = 2 * math.pi * k / 3
        er = np.array([math.cos(phi), math.sin(phi), 0.0])
        D = p + RP * er - RB * er
        out.append((float(D @ er), float(-(D @ z)), float((D @ D + LA**2 - LF**2) / (2 * LA))))
    return out


def delta_margin(p: np.ndarray) -> float:
    """``min_k (√(a²+b²) − |K|)`` [m]: ≥ 0 iff every leg closes (the closed form exists)."""
    return min(math.hypot(a, b) - abs(K) for a, b, K in delta_legs(p))


def delta_motors(p: np.ndarray) -> np.ndarray:
    """Closed-form motor angles [rad], elbows out (the shipped working mode)."""
    return np.array(
        [math.atan2(b, a) - math.acos(K / math.hypot(a, b)) - ARM0 for a, b, K in delta_legs(p)]
    )


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def delta():
    return ccrobot.load_robot("delta")


@pytest.fixture(scope="module")
def ankle():
    return ccrobot.load_robot("ankle")


@pytest.fixture(scope="module")
def delta_xy(delta):
    """The Delta's x–y slice at the home z, 4 cm cells, bounds well past the reach (0.7 m legs)."""
    return workspace_grid(
        delta, resolution=0.04, bounds=(-0.8, 0.8, -0.8, 0.8), configurations=True
    )


@pytest.fixture(scope="module")
def ankle_rp(ankle):
    return workspace_grid(ankle, resolution=0.15, configurations=True)


# ----------------------------------------------------------------------------- planar: unchanged
def test_planar_4rrr_default_grid_is_the_pre_slice_grid(robot4):
    ref = np.load(DATA / "workspace_planar_4rrr_default.npz")
    g = workspace_grid(robot4)
    xs, ys, cond = g  # still unpacks as the 3-tuple
    assert xs.shape == ref["xs"].shape and ys.shape == ref["ys"].shape
    np.testing.assert_allclose(xs, ref["xs"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ys, ref["ys"], rtol=0, atol=1e-12)
    assert np.array_equal(np.isnan(cond), np.isnan(ref["cond"]))
    np.testing.assert_allclose(cond, ref["cond"], rtol=1e-12, equal_nan=True)
    assert g.axes == ("x", "y") and g.units == ("m", "m")
    assert dict(g.fixed) == {"yaw": robot4.home_pose[2]}
    assert g.resolution == (default_resolution(robot4), default_resolution(robot4))


def test_yaw_is_shorthand_for_at(robot4):
    yaw = float(robot4.home_pose[2]) + 0.1
    kw = {"resolution": 0.04, "bounds": (-0.1, 0.1, 0.3, 0.5)}
    a = workspace_grid(robot4, yaw=yaw, **kw)
    b = workspace_grid(robot4, at={"yaw": yaw}, **kw)
    assert np.array_equal(a.cond, b.cond, equal_nan=True) and dict(a.fixed) == {"yaw": yaw}


def test_planar_x_yaw_slice_mixed_units(robot4):
    h = (0.04, 0.2)
    g = workspace_grid(robot4, axes="x yaw", resolution=h, bounds=(-0.2, 0.2, 1.0, 2.2))
    assert g.axes == ("x", "yaw") and g.units == ("m", "rad") and set(g.fixed) == {"y"}
    np.testing.assert_allclose(np.diff(g.xs), 0.04, rtol=1e-12)
    np.testing.assert_allclose(np.diff(g.ys), 0.2, rtol=1e-12)
    i = int(np.argmin(np.abs(g.ys - 1.0 - 0.2 * 2)))
    j = int(np.argmin(np.abs(g.xs - 0.08)))
    x = np.array([g.xs[j], robot4.home_pose[1], g.ys[i]])
    assert g.cond[i, j] == pytest.approx(
        robot4.singularity_measure(robot4.inverse_kinematics(x)), rel=1e-7
    )
    with pytest.raises(ConfigError, match="different units"):
        workspace_grid(robot4, axes="x yaw", resolution=0.04)
    # the default spacings: R/40 m on x, 1/40 rad on yaw
    assert DEFAULT_ANGLE_RESOLUTION == pytest.approx(1 / 40)


# ----------------------------------------------------------------------------- the Delta
def test_delta_default_axes_and_fixed_z(delta, delta_xy):
    assert delta_xy.axes == ("x", "y") and delta_xy.units == ("m", "m")
    assert dict(delta_xy.fixed) == {"z": delta.home_pose[2]}
    # the 3-D size: the largest distance from the platform to a joint at home, an elbow
    # (radius RB + LA cos 30°, height −LA sin 30°): 0.534 m
    R = math.hypot(RB + LA * math.cos(ARM0), delta.home_pose[2] + LA * math.sin(ARM0))
    assert default_resolution(delta) == pytest.approx(R / 40, rel=1e-9)


def test_delta_cells_reproduce_their_pose(delta, delta_xy):
    xs, ys, cond = delta_xy
    Q = delta_xy.configurations
    z = delta_xy.fixed["z"]
    reach = np.argwhere(~np.isnan(cond))
    assert len(reach) > 100
    for i, j in reach:
        q = Q[i, j]
        np.testing.assert_allclose(delta.task_pose(q), [xs[j], ys[i], z], rtol=0, atol=1e-9)
        assert delta.constraint_residual(q) < 1e-9
        assert cond[i, j] == delta.singularity_measure(q)
        # the closed form's elbows-out branch: the working mode of the shipped Delta
        np.testing.assert_allclose(
            q[[delta.joint_names.index(f"leg{k}_motor") for k in (1, 2, 3)]],
            delta_motors(np.array([xs[j], ys[i], z])),
            atol=1e-9,
        )


def test_delta_reachable_cells_are_the_closed_forms(delta, delta_xy):
    xs, ys, cond = delta_xy
    z = delta_xy.fixed["z"]
    margin = np.array([[delta_margin(np.array([x, y, z])) for x in xs] for y in ys])
    reach = ~np.isnan(cond)
    clear = np.abs(margin) > 1e-4  # cells within 0.1 mm of the boundary could go either way
    assert np.array_equal(reach[clear], (margin >= 0)[clear])
    # cells just inside: the last closed-form cell along +x through home is reached, the next is not
    i0 = int(np.argmin(np.abs(ys)))
    row = np.flatnonzero(margin[i0] >= 0)
    assert reach[i0, row[-1]] and not reach[i0, row[-1] + 1]
    # far outside: 0.8 m from the axis, beyond arm + forearm (0.7 m) of every leg
    j = int(np.argmin(np.abs(xs - 0.8)))
    p = np.array([xs[j], 0.0, z])
    ers = [np.array([math.cos(a), math.sin(a), 0.0]) for a in 2 * np.pi * np.arange(3) / 3]
    assert min(np.linalg.norm(p + RP * er - RB * er) for er in ers) > LA + LF
    assert np.isnan(cond[i0, j]) and not delta.is_reachable(p)
    assert np.nanmin(cond) == pytest.approx(delta.singularity_measure(delta.q_home), rel=1e-9)


def test_delta_x_z_figure_projects_the_pivots(delta):
    g = workspace_grid(delta, axes=("x", "z"), resolution=0.06, bounds=(-0.3, 0.3, -0.7, -0.3))
    assert g.axes == ("x", "z") and set(g.fixed) == {"y"} and g.fixed["y"] == 0.0
    fig = workspace_figure(delta, grid=g)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "z [m]"
    assert "x–z at y = 0 m" in ax.get_title()
    lines = {line.get_label(): line for line in ax.lines}
    piv = lines["base pivots (actuators)"].get_xydata()
    np.testing.assert_allclose(piv, base_pivots(delta, ("x", "z")), atol=1e-12)
    np.testing.assert_allclose(
        sorted(piv[:, 0]), sorted(RB * np.cos(2 * np.pi * np.arange(3) / 3)), atol=1e-12
    )
    np.testing.assert_allclose(piv[:, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(
        lines["home"].get_xydata(), [[delta.home_pose[0], delta.home_pose[2]]]
    )
    assert ax.get_aspect() == 1.0
    fig.canvas.draw()


def test_delta_figure_title_and_trajectory_columns(delta):
    g = workspace_grid(delta, resolution=0.08)
    t = np.linspace(0, 2 * math.pi, 20)
    poses = np.c_[0.05 * np.cos(t), 0.03 * np.sin(t), delta.home_pose[2] + 0.01 * np.sin(t)]
    fig = workspace_figure(delta, poses, grid=g)
    ax = fig.axes[0]
    z = _minus(f"{delta.home_pose[2]:.4g}")
    assert ax.get_title().startswith(f"delta: workspace slice x–y at z = {z} m")
    lines = {line.get_label(): line for line in ax.lines}
    np.testing.assert_allclose(lines["trajectory"].get_xydata(), poses[:, :2])
    gz = workspace_grid(delta, axes="x z", resolution=0.08, bounds=(-0.2, 0.2, -0.6, -0.4))
    fig = workspace_figure(delta, poses, grid=gz)
    lines = {line.get_label(): line for line in fig.axes[0].lines}
    np.testing.assert_allclose(lines["trajectory"].get_xydata(), poses[:, [0, 2]])


def _minus(s: str) -> str:
    return s.replace("-", "−")


# ----------------------------------------------------------------------------- the ankle
def test_ankle_is_mirror_symmetric(ankle):
    """The precondition of the symmetry test: the mechanism is its own mirror image in y.

    The left and right rods attach at (−0.06, ±0.05, −0.02) on the foot with their cranks
    (axis y) at (·, ±0.05, 0.28) pointing along −x; the universal joint turns the foot by
    ``Ry(pitch) Rx(roll)``, and ``diag(1, −1, 1) Ry(θ) Rx(φ) diag(1, −1, 1) = Ry(θ) Rx(−φ)``:
    the mirror swaps the two legs and maps (roll, pitch) to (−roll, pitch). Swapping two
    rows of the actuation Jacobian and negating its roll column leaves its singular values.
    """
    piv = base_pivots(ankle, ("y", "z"))
    np.testing.assert_allclose(sorted(piv[:, 0]), [-0.05, 0.05], atol=1e-12)
    np.testing.assert_allclose(piv[:, 1], 0.28, atol=1e-12)
    for roll, pitch in ((0.2, 0.1), (0.35, -0.25), (0.1, 0.4)):
        c = [
            ankle.singularity_measure(ankle.inverse_kinematics(np.array([s * roll, pitch])))
            for s in (1, -1)
        ]
        assert c[0] == pytest.approx(c[1], rel=1e-9)
        assert c[0] != pytest.approx(ankle.singularity_measure(ankle.q_home), rel=1e-3)


def test_ankle_roll_pitch_slice(ankle, ankle_rp):
    g = ankle_rp
    xs, ys, cond = g
    assert g.axes == ("roll", "pitch") and g.units == ("rad", "rad") and dict(g.fixed) == {}
    i0, j0 = int(np.argmin(np.abs(ys))), int(np.argmin(np.abs(xs)))
    assert xs[j0] == 0.0 and ys[i0] == 0.0
    assert cond[i0, j0] == pytest.approx(ankle.singularity_measure(ankle.q_home), rel=1e-12)
    reach = ~np.isnan(cond)
    assert reach.sum() > 100
    # the lattice through roll = 0 is symmetric, and so are the reachable set and κ
    np.testing.assert_allclose(xs, -xs[::-1], atol=1e-12)
    assert np.array_equal(reach, reach[:, ::-1])
    np.testing.assert_allclose(cond[reach], cond[:, ::-1][reach], rtol=1e-6)
    Q = g.configurations
    for i, j in np.argwhere(reach)[::7]:
        np.testing.assert_allclose(ankle.task_pose(Q[i, j]), [xs[j], ys[i]], atol=1e-9)


def test_ankle_figure_labels_and_no_pivots(ankle, ankle_rp):
    fig = workspace_figure(ankle, np.zeros((3, 2)), grid=ankle_rp)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "roll [rad]" and ax.get_ylabel() == "pitch [rad]"
    labels = {line.get_label() for line in ax.lines}
    assert "base pivots (actuators)" not in labels and {"home", "trajectory"} <= labels
    assert ax.get_title().startswith("ankle: workspace slice roll–pitch")
    assert "(roll" not in fig.axes[1].get_ylabel()  # all-angle task: κ is not rescaled
    fig.canvas.draw()


def test_mixed_units_figure_aspect_is_free(robot4):
    g = workspace_grid(robot4, axes="x yaw", resolution=(0.05, 0.3), bounds=(-0.1, 0.1, 1.0, 2.2))
    ax = workspace_figure(robot4, grid=g).axes[0]
    assert ax.get_aspect() == "auto"
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "yaw [rad]"
    assert "at y = 0.4 m" in ax.get_title()


# ----------------------------------------------------------------------------- errors
def test_argument_errors_name_the_coordinates(robot4, delta, ankle):
    with pytest.raises(ConfigError, match=r"'w'.*valid are x y z"):
        workspace_grid(delta, axes="x w")
    with pytest.raises(ConfigError, match=r"must differ.*'x'"):
        workspace_grid(delta, axes=("x", "x"))
    with pytest.raises(ConfigError, match="two task coordinates"):
        workspace_grid(delta, axes="x y z")
    with pytest.raises(ConfigError, match=r"at\['z'\].*grid axis of the slice x–z"):
        workspace_grid(delta, axes="x z", at={"z": -0.5})
    with pytest.raises(ConfigError, match=r"at\['roll'\].*valid are z"):
        workspace_grid(delta, at={"roll": 0.1})
    with pytest.raises(ConfigError, match=r"at\['z'\].*finite"):
        workspace_grid(delta, at={"z": math.nan})
    with pytest.raises(ConfigError, match="no yaw coordinate"):
        workspace_grid(delta, yaw=0.3)
    with pytest.raises(ConfigError, match="no yaw coordinate"):
        workspace_grid(ankle, yaw=0.3)
    with pytest.raises(ConfigError, match="yaw is a grid axis"):
        workspace_grid(robot4, axes="x yaw", yaw=1.0)
    with pytest.raises(ConfigError, match="give the yaw once"):
        workspace_grid(robot4, yaw=1.0, at={"yaw": 1.2})
    with pytest.raises(ConfigError, match="resolution"):
        workspace_grid(ankle, resolution=(0.1, -0.1))
    with pytest.raises(ConfigError, match=r"bounds.*roll_min < roll_max"):
        workspace_grid(ankle, resolution=0.1, bounds=(0.1, -0.1, 0.0, 1.0))
    with pytest.raises(ConfigError, match="unreachable"):
        workspace_grid(delta, at={"z": -2.0})
    with pytest.raises(ConfigError, match="WorkspaceGrid.cond"):
        WorkspaceGrid(np.zeros(2), np.zeros(3), np.zeros((2, 2)))


def test_one_coordinate_task_is_refused():
    robot = ccrobot.load_robot("five_bar", coordinates="x")
    with pytest.raises(ConfigError, match=r"one task coordinate \('x',\).*needs two"):
        workspace_grid(robot)


# ----------------------------------------------------------------------------- the command
def test_cli_writes_the_png_and_prints_the_summary(tmp_path):
    out = tmp_path / "map.png"
    rc, so, se = run_cli("workspace", "delta", "--resolution", "0.08", "--out", str(out))
    assert rc == 0, se
    data = out.read_bytes()
    assert len(data) > 1000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    assert "slice x–y at z = -0.4815 m" in so
    assert "reachable cells:" in so and "condition number: min 1.669 at x = 0, y = 0" in so


def test_cli_json_and_the_default_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, so, se = run_cli(
        "workspace", "ankle", "--resolution", "0.2", "--bounds", "-0.6 0.6 -0.6 0.6", "--json"
    )
    assert rc == 0, se
    d = json.loads(so)
    assert d["axes"] == ["roll", "pitch"] and d["fixed"] == {} and d["resolution"] == [0.2, 0.2]
    assert d["n_reachable"] == 49 and d["n_singular"] == 0
    assert d["cond_min"] <= 1.2 <= d["cond_max"] and d["xs"] == pytest.approx([-0.6, 0.6])
    assert (tmp_path / "workspace_ankle_roll_pitch.png").read_bytes()[:4] == b"\x89PNG"
    assert d["out"] == "workspace_ankle_roll_pitch.png"


def test_cli_at_and_axes(tmp_path):
    out = tmp_path / "xz.png"
    rc, so, se = run_cli(
        "workspace",
        "delta",
        "--axes",
        "x z",
        "--at",
        "y=0.02",
        "--resolution",
        "0.1",
        "--bounds",
        "-0.3 0.3 -0.7 -0.3",
        "--out",
        str(out),
        "--json",
    )
    assert rc == 0, se
    d = json.loads(so)
    assert d["axes"] == ["x", "z"] and d["fixed"] == {"y": 0.02} and d["units"] == ["m", "m"]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["delta", "--axes", "x w"], "'w'"),
        (["delta", "--axes", "x x"], "must differ"),
        (["delta", "--axes", "x z", "--at", "z=-0.5"], "grid axis"),
        (["delta", "--at", "q=1"], "at['q']"),
        (["delta", "--at", "z"], "NAME=VALUE"),
        (["delta", "--resolution", "abc"], "--resolution"),
        (["planar_4rrr", "--axes", "x yaw", "--resolution", "0.01"], "different units"),
        (["five_bar", "--coordinates", "x"], "one task coordinate"),
        (["no_such_robot"], "no_such_robot"),
    ],
)
def test_cli_errors_exit_2_with_one_error_line(tmp_path, argv, needle):
    rc, so, se = run_cli("workspace", *argv, "--out", str(tmp_path / "m.png"))
    assert rc == 2 and so == ""
    assert se.startswith("error: ") and needle in se and "Traceback" not in se
    assert not (tmp_path / "m.png").exists()


def test_cli_refuses_a_directory_as_the_png_before_the_map(tmp_path):
    rc, so, se = run_cli("workspace", "ankle", "--out", str(tmp_path))
    assert rc == 2 and so == "" and se.startswith("error: ") and "not a regular file" in se


def test_figure_takes_a_plain_planar_tuple(robot4):
    g = workspace_grid(robot4, resolution=0.05)
    fig = workspace_figure(robot4, grid=(g.xs, g.ys, g.cond))
    title = fig.axes[0].get_title()
    assert "x–y at yaw ψ = 1.571 rad" in title and "h = 50 mm" in title
