"""ccrobot.viz.workspace: the reachability / condition-number map."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ccrobot.errors import ConfigError
from ccrobot.viz.workspace import base_pivots, default_resolution, workspace_figure, workspace_grid


@pytest.fixture(scope="module")
def grid4(robot4):
    """The 4RRR map at the default resolution and the home yaw (the figure's default)."""
    return workspace_grid(robot4)


def home_index(grid, robot):
    xs, ys, _ = grid
    j = int(np.argmin(np.abs(xs - robot.home_pose[0])))
    i = int(np.argmin(np.abs(ys - robot.home_pose[1])))
    return i, j


def test_grid_shape_spacing_and_home_node(grid4, robot4):
    xs, ys, cond = grid4
    assert cond.shape == (len(ys), len(xs))
    h = default_resolution(robot4)
    assert 0.005 < h < 0.02  # about 1 cm on the 4RRR
    np.testing.assert_allclose(np.diff(xs), h, rtol=1e-12)
    np.testing.assert_allclose(np.diff(ys), h, rtol=1e-12)
    i, j = home_index(grid4, robot4)
    assert abs(xs[j] - robot4.home_pose[0]) < 1e-12 and abs(ys[i] - robot4.home_pose[1]) < 1e-12


def test_home_reachable_with_the_models_condition_number(grid4, robot4):
    _, _, cond = grid4
    i, j = home_index(grid4, robot4)
    assert np.isfinite(cond[i, j])
    assert cond[i, j] == pytest.approx(robot4.singularity_measure(robot4.q_home), rel=1e-9)


def test_reachable_cells_match_inverse_kinematics(grid4, robot4):
    xs, ys, cond = grid4
    i0, j0 = home_index(grid4, robot4)
    for di, dj in ((3, 2), (-5, 4), (0, -8)):
        x = robot4.home_pose.copy()
        x[0], x[1] = xs[j0 + dj], ys[i0 + di]
        q = robot4.inverse_kinematics(x)
        assert cond[i0 + di, j0 + dj] == pytest.approx(robot4.singularity_measure(q), rel=1e-7)


def test_blank_cells_are_unreachable(grid4, robot4):
    xs, ys, cond = grid4
    reach = np.isfinite(cond)
    assert reach.sum() > 500
    # the grid has a blank ring around the reachable set
    assert (
        not reach[0].any()
        and not reach[-1].any()
        and not reach[:, 0].any()
        and not reach[:, -1].any()
    )
    # a blank cell next to a reachable one along the row through home: IK fails there too
    i0, _ = home_index(grid4, robot4)
    j = int(np.flatnonzero(reach[i0])[-1]) + 1
    x = robot4.home_pose.copy()
    x[0], x[1] = xs[j], ys[i0]
    assert not robot4.is_reachable(x)
    # κ ≥ 1 everywhere it is defined
    assert np.nanmin(cond) >= 1.0 - 1e-12


def test_bounds_and_yaw(robot4):
    h = 0.02
    xs, ys, cond = workspace_grid(robot4, resolution=h, bounds=(-0.1, 0.1, 0.3, 0.5))
    assert (
        xs[0] >= -0.1 - 1e-9
        and xs[-1] <= 0.1 + 1e-9
        and ys[0] >= 0.3 - 1e-9
        and ys[-1] <= 0.5 + 1e-9
    )
    assert cond.shape == (11, 11) and np.isfinite(cond).all()
    yaw = robot4.home_pose[2] + 0.2
    xs2, ys2, cond2 = workspace_grid(robot4, yaw=yaw, resolution=h, bounds=(-0.1, 0.1, 0.3, 0.5))
    x = np.array([xs2[5], ys2[5], yaw])
    assert cond2[5, 5] == pytest.approx(
        robot4.singularity_measure(robot4.inverse_kinematics(x)), rel=1e-7
    )


def test_argument_errors(robot4, five_bar):
    with pytest.raises(ConfigError, match="resolution"):
        workspace_grid(robot4, resolution=0.0)
    with pytest.raises(ConfigError, match="bounds"):
        workspace_grid(robot4, resolution=0.05, bounds=(0.1, -0.1, 0.0, 1.0))
    with pytest.raises(ConfigError, match="no yaw coordinate"):
        workspace_grid(five_bar, yaw=0.3)
    with pytest.raises(ConfigError, match="trajectory_points"):
        workspace_figure(
            robot4, trajectory_points=np.zeros(5), grid=workspace_grid(robot4, resolution=0.05)
        )


def test_five_bar_coarse_grid(five_bar):
    xs, ys, cond = workspace_grid(five_bar, resolution=0.04)
    i = int(np.argmin(np.abs(ys - five_bar.home_pose[1])))
    j = int(np.argmin(np.abs(xs - five_bar.home_pose[0])))
    assert cond[i, j] == pytest.approx(five_bar.singularity_measure(five_bar.q_home), rel=1e-9)


def test_base_pivots_are_the_actuated_joints(robot4):
    piv = base_pivots(robot4)
    assert piv.shape == (4, 2)
    np.testing.assert_allclose(
        sorted(map(tuple, piv)),
        sorted([(-0.3, 0.1), (0.3, 0.1), (0.3, 0.7), (-0.3, 0.7)]),
        atol=1e-12,
    )


def test_figure(grid4, robot4):
    t = np.linspace(0.0, 2 * math.pi, 50)
    traj = np.c_[
        robot4.home_pose[0] + 0.1 * np.sin(t),
        robot4.home_pose[1] + 0.05 * np.sin(2 * t),
        np.full_like(t, robot4.home_pose[2]),
    ]
    fig = workspace_figure(robot4, traj, grid=grid4)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    (img,) = ax.images
    xs, ys, cond = grid4
    assert img.get_array().shape == cond.shape
    assert isinstance(img.norm, LogNorm) and img.norm.vmin == 1.0
    assert np.ma.getmaskarray(img.get_array())[~np.isfinite(cond)].all()  # unreachable cells blank
    labels = {line.get_label(): line for line in ax.lines}
    np.testing.assert_allclose(labels["trajectory"].get_xydata(), traj[:, :2])
    np.testing.assert_allclose(labels["base pivots (actuators)"].get_xydata(), base_pivots(robot4))
    assert "ψ" in ax.get_title()
    fig.canvas.draw()  # renders with Agg
