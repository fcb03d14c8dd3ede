"""``ccrobot check``: is a robot model usable?

Exit codes: 0 usable; 1 model built but unusable (no closed configuration
found by assembly, under-actuated, mobility ≤ 0, singular home, rpy-singular
task frame); 2 no model can be built (:class:`~ccrobot.errors.UrdfError`).

A model whose loops are open at ``q = 0`` (third-party files) is assembled
first (:mod:`ccrobot.model.assembly`); the report says whether that was
needed (``assembled``: a closed configuration was found; ``q_home``: where).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ccrobot.errors import UnreachablePose, UrdfError
from ccrobot.model.loader import load_robot
from ccrobot.model.robot import RANK_RTOL, RobotModel

#: Loop mismatch at q_home above which the loops "do not close at home" [m].
HOME_RESIDUAL_TOL = 1e-9
#: Actuation condition number above which the home pose counts as singular.
SINGULAR_CONDITION = 1e6


@dataclass
class CheckReport:
    """Result of :func:`check_robot` (the keys of ``ccrobot check --json``)."""

    name: str
    n_tree_dof: int | None = None
    n_loops: int | None = None
    n_constraints: int | None = None
    mobility: int | None = None
    n_idle: int | None = None
    n_actuated: int | None = None
    redundancy: int | None = None
    task_coordinates: list[str] | None = None
    home_pose: list[float] | None = None
    residual_at_home_m: float | None = None
    assembled: bool | None = None
    q_home: list[float] | None = None
    closed_at_zero: bool | None = None
    actuation_condition_at_home: float | None = None
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    exit_code: int = 0

    def to_json_dict(self) -> dict:
        d = asdict(self)
        d.pop("exit_code")
        c = d["actuation_condition_at_home"]
        if c is not None and not math.isfinite(c):
            d["actuation_condition_at_home"] = None  # JSON has no inf
        return d

    def to_text(self) -> str:
        if self.n_tree_dof is None:
            return f"{self.name}: no model could be built\n  problem: {self.problems[0]}"

        def fmt(v: float | None, spec: str) -> str:
            return "n/a" if v is None else format(v, spec)

        lines = [
            f"robot {self.name}",
            f"  tree DOF            {self.n_tree_dof}",
            f"  loops               {self.n_loops} (independent constraints {self.n_constraints})",
            f"  mobility            {self.mobility}"
            + (f" ({self.n_idle} idle DOFs)" if self.n_idle else ""),
            f"  actuated            {self.n_actuated} (redundancy {self.redundancy})",
            f"  task coordinates    {' '.join(self.task_coordinates or [])}",
            f"  home pose           {np.round(self.home_pose, 6).tolist() if self.home_pose else None}",
            f"  residual at home    {fmt(self.residual_at_home_m, '.3e')} m",
            "  assembled           "
            + (
                "no closed configuration found"
                if not self.assembled
                else "yes (closed at q = 0)"
                if self.closed_at_zero
                else f"yes, q_home = {np.round(self.q_home or [], 6).tolist()} rad"
            ),
            f"  actuation cond.     {fmt(self.actuation_condition_at_home, '.4g')}",
        ]
        lines += [f"  note: {n}" for n in self.notes]
        if self.problems:
            lines.append("  UNUSABLE:")
            lines += [f"    - {p}" for p in self.problems]
        else:
            lines.append("  usable: yes")
        return "\n".join(lines)


def check_model(robot: RobotModel) -> CheckReport:
    """Check a built model; see module docstring."""
    rep = CheckReport(name=robot.name)
    rep.n_tree_dof = robot.n_tree
    rep.n_loops = robot.n_loops
    rep.n_actuated = robot.n_act
    rep.task_coordinates = list(robot.task_coordinates)
    q0 = robot.q_home
    rep.assembled = bool(robot.assembly.converged)
    rep.closed_at_zero = bool(robot.assembly.converged and not np.any(q0))
    rep.q_home = [float(v) for v in q0]
    rep.residual_at_home_m = float(robot.assembly.residual)
    problems = list(robot.model_problems)
    if problems:
        rep.problems = [f"{robot.description.path}: {p}" for p in problems]
        rep.exit_code = 1
        return rep
    # Numerical rank of the (reduced) loop Jacobian at home: singular values
    # above RANK_RTOL * sigma_max count (RANK_RTOL = 1e-9); the reduction kept
    # exactly that many of the cuts' rows.
    if robot.n_loops:
        Jc = robot.constraint_jacobian(q0)
        s = np.linalg.svd(Jc, compute_uv=False)
        rank = int(np.sum(s > RANK_RTOL * max(float(s[0]), 1e-300))) if s.size else 0
    else:
        rank = 0
    rep.n_constraints = rank
    rep.mobility = robot.n_tree - rank
    rep.n_idle = robot.n_idle
    effective = rep.mobility - robot.n_idle  # the DOFs an actuator or the task sees
    rep.redundancy = robot.n_act - effective
    res = robot.constraint_residual(q0)
    rep.residual_at_home_m = res
    if res > HOME_RESIDUAL_TOL:
        problems.append(
            f"loops do not close at q_home (mismatch {res:.3e} m or rad > {HOME_RESIDUAL_TOL:g})"
        )
    if rep.mobility <= 0:
        problems.append(
            f"mobility {rep.mobility} <= 0: the loops lock the mechanism (too many loop closures for the tree)"
        )
    elif effective != robot.n_task:
        idle = f" minus {robot.n_idle} idle DOFs" if robot.n_idle else ""
        problems.append(
            f"mobility {rep.mobility}{idle} differs from the {robot.n_task} task coordinates {list(robot.task_coordinates)}"
        )
    if robot.n_act < max(effective, 0):
        problems.append(f"under-actuated: {robot.n_act} actuators for mobility {effective}")
    cond = math.inf
    if not problems:
        try:
            cond = robot.singularity_measure(q0)
        except np.linalg.LinAlgError:
            cond = math.inf
        if not (cond < SINGULAR_CONDITION):
            problems.append(
                f"the home configuration is singular (actuation condition number {cond:.3g} >= {SINGULAR_CONDITION:g})"
            )
        else:
            home = robot.home_pose
            try:
                q_home = robot.inverse_kinematics(home)
                rep.residual_at_home_m = max(res, robot.constraint_residual(q_home))
            except UnreachablePose as exc:
                problems.append(f"<task> home {np.round(home, 6).tolist()} is not reachable: {exc}")
    rep.actuation_condition_at_home = cond
    rep.home_pose = [float(v) for v in robot.home_pose]
    rep.problems = [f"{robot.description.path}: {p}" for p in problems]
    rep.exit_code = 1 if problems else 0
    return rep


def check_robot(
    name_or_path: str | Path,
    task: str | None = None,
    coordinates: str | None = None,
    actuated: str | None = None,
) -> CheckReport:
    """Load and check a robot; never raises for a bad file (exit_code 2 instead).

    ``task``, ``coordinates``, ``actuated``: as for :func:`ccrobot.load_robot`.
    """
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            robot = load_robot(name_or_path, task=task, coordinates=coordinates, actuated=actuated)
    except UrdfError as exc:
        return CheckReport(name=Path(str(name_or_path)).stem, problems=[str(exc)], exit_code=2)
    rep = check_model(robot)
    rep.notes = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    return rep
