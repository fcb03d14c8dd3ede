"""Visualisation of robots and runs: meshcat scenes and animations, workspace maps, run comparisons.

Heavy libraries (meshcat, matplotlib) are imported when the functions run.
"""

from __future__ import annotations

from ccrobot.viz.animate import (
    AnimationResult,
    LocalMeshcatServer,
    animate_run,
    remote_references,
    write_html,
)
from ccrobot.viz.compare import compare_runs, metrics_table
from ccrobot.viz.scene import RobotScene, RunScene, SceneOptions, read_visuals
from ccrobot.viz.workspace import workspace_figure, workspace_grid

__all__ = [
    "AnimationResult",
    "LocalMeshcatServer",
    "RobotScene",
    "RunScene",
    "SceneOptions",
    "animate_run",
    "compare_runs",
    "metrics_table",
    "read_visuals",
    "remote_references",
    "workspace_figure",
    "workspace_grid",
    "write_html",
]
