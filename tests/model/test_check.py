"""``ccrobot check`` on the shipped robots and on one broken file per rule."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from ccrobot.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
_spec = importlib.util.spec_from_file_location("make_broken", DATA / "make_broken.py")
make_broken = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_broken)

EXPECTED_SHIPPED = {
    "planar_4rrr": dict(
        n_tree_dof=9, n_loops=3, n_constraints=6, mobility=3, n_actuated=4, redundancy=1
    ),
    "planar_3rrr": dict(
        n_tree_dof=7, n_loops=2, n_constraints=4, mobility=3, n_actuated=3, redundancy=0
    ),
    "five_bar": dict(
        n_tree_dof=4, n_loops=1, n_constraints=2, mobility=2, n_actuated=2, redundancy=0
    ),
    "delta": dict(
        n_tree_dof=13, n_loops=2, n_constraints=10, mobility=3, n_actuated=3, redundancy=0
    ),
    "delta_redundant": dict(
        n_tree_dof=17, n_loops=3, n_constraints=14, mobility=3, n_actuated=4, redundancy=1
    ),
    "ankle": dict(n_tree_dof=8, n_loops=2, n_constraints=6, mobility=2, n_actuated=2, redundancy=0),
    "ankle_redundant": dict(
        n_tree_dof=11, n_loops=3, n_constraints=9, mobility=2, n_actuated=3, redundancy=1
    ),
}
KEYS = {
    "name",
    "n_tree_dof",
    "n_loops",
    "n_constraints",
    "mobility",
    "n_idle",
    "n_actuated",
    "redundancy",
    "task_coordinates",
    "home_pose",
    "residual_at_home_m",
    "assembled",
    "q_home",
    "closed_at_zero",
    "notes",
    "actuation_condition_at_home",
    "problems",
}


def run_json(capsys, *argv):
    code = main(["check", *argv, "--json"])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, json.loads(out)


@pytest.mark.parametrize("name", sorted(EXPECTED_SHIPPED))
def test_check_shipped_robot(capsys, name):
    code, rep = run_json(capsys, name)
    assert code == 0
    assert set(rep) == KEYS
    for k, v in EXPECTED_SHIPPED[name].items():
        assert rep[k] == v, k
    assert rep["problems"] == []
    assert rep["residual_at_home_m"] <= 1e-12
    assert 1.0 <= rep["actuation_condition_at_home"] < 10.0


def test_broken_files_are_up_to_date():
    for fname, text in make_broken.build().items():
        assert (DATA / "broken" / fname).read_text() == text, (
            f"run python tests/data/make_broken.py ({fname})"
        )


@pytest.mark.parametrize("fname", sorted(make_broken.EXPECTED))
def test_check_broken_file(capsys, fname):
    exit_code, fragment = make_broken.EXPECTED[fname]
    path = str(DATA / "broken" / fname)
    code, rep = run_json(capsys, path)
    assert code == exit_code
    assert set(rep) == KEYS
    assert rep["problems"] and any(fragment in p for p in rep["problems"]), rep["problems"]
    assert all(fname in p for p in rep["problems"])  # each problem names the file
    # human form: one line on stderr for exit 2, a summary for exit 1
    code = main(["check", path])
    out, err = capsys.readouterr()
    assert code == exit_code and "Traceback" not in out + err
    if exit_code == 2:
        assert out == "" and len(err.strip().splitlines()) == 1 and fragment in err


def test_check_missing_file(capsys, tmp_path):
    code, rep = run_json(capsys, str(tmp_path / "missing.urdf"))
    assert code == 2 and "no such URDF file" in rep["problems"][0]


def test_check_human_summary(capsys):
    assert main(["check", "planar_4rrr"]) == 0
    out = capsys.readouterr().out
    assert "mobility            3" in out and "usable: yes" in out


def test_unknown_command_is_exit_2(capsys):
    assert main(["no-such-command"]) == 2
    assert "invalid choice" in capsys.readouterr().err
