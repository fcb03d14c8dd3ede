"""Every bad input is one clear line, the right exit code, no traceback and nothing written.

One row per case: (command line, expected exit code, fragment the message must contain).
``{out}`` is replaced by a fresh output directory that must not exist afterwards
(or must be left exactly as it was); ``{file}`` by an existing regular file.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from ccrobot.cli import main

DATA = Path(__file__).resolve().parent / "data"
_spec = importlib.util.spec_from_file_location("make_broken", DATA / "make_broken.py")
make_broken = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_broken)

RUN = ["run", "nn_position", "--duration", "0.01", "--quiet", "--out", "{out}"]

CASES = [
    # --- URDF (ccrobot check; a run on a broken robot fails the same way)
    *[
        (["check", str(DATA / "broken" / f)], code, frag)
        for f, (code, frag) in sorted(make_broken.EXPECTED.items())
    ],
    (["check", "{out}/missing.urdf"], 2, "no such URDF file"),
    (
        [
            "run",
            "pd",
            "--quiet",
            "--out",
            "{out}",
            "--set",
            f'robot="{DATA / "broken" / "zero_mass.urdf"}"',
        ],
        2,
        "mass must be > 0",
    ),
    # --- scenario keys and values
    ([*RUN, "--set", "controller.kpp=400"], 2, "did you mean 'controller.kp'"),
    ([*RUN, "--set", "controller.kp=fast"], 2, "controller.kp"),
    ([*RUN, "--set", "controller.lambda=-1"], 2, "controller.lambda"),
    ([*RUN, "--set", "controller.kv=0"], 2, "controller.kv"),
    ([*RUN, "--set", "impedance.Kd=0"], 2, "impedance.Kd"),
    ([*RUN, "--set", "impedance.Md=[[1.0, 2.0], [2.0, 1.0]]"], 2, "positive definite"),
    ([*RUN, "--set", "environment.Me=-0.5"], 2, "environment.Me"),
    ([*RUN, "--set", "environment.Ke=[[1.0, 0.0], [0.0, -2.0]]"], 2, "positive semidefinite"),
    ([*RUN, "--set", "controller.kp=nan"], 2, "not finite"),
    ([*RUN, "--set", "controller.kv=inf"], 2, "not finite"),
    ([*RUN, "--set", 'controller.type="lqr"'], 2, "'pd', 'nn', 'none'"),
    ([*RUN, "--set", "plant.dt=0.0003"], 2, "multiple"),
    (["run", "nn_position", "--duration", "0", "--quiet", "--out", "{out}"], 2, "duration"),
    (["run", "nn_position", "--duration", "-1", "--quiet", "--out", "{out}"], 2, "duration"),
    (["run", "nn_positon", "--quiet", "--out", "{out}"], 2, "available"),
    (
        [
            "run",
            "nn_force",
            "--duration",
            "0.01",
            "--quiet",
            "--out",
            "{out}",
            "--set",
            "environment.Ke=0",
        ],
        2,
        "Ke",
    ),
    ([*RUN, "--set", "faults.actuators=[7]"], 2, "faults.actuators"),
    ([*RUN, "--set", "controller.kp"], 2, "KEY=VALUE"),
    # --- CLI / output
    (
        ["run", "nn_position", "--duration", "0.01", "--quiet", "--out", "{file}/sub"],
        2,
        "not writable",
    ),
    (["show", "nn_force", "--set", "controller.kpp=1"], 2, "did you mean"),
    (["no-such-command"], 2, "invalid choice"),
]


@pytest.mark.parametrize(
    ("argv", "code", "fragment"),
    CASES,
    ids=[" ".join(c[0][:3]) + f" #{i}" for i, c in enumerate(CASES)],
)
def test_bad_input(tmp_path, capsys, argv, code, fragment):
    out = tmp_path / "out"
    afile = tmp_path / "a_file"
    afile.write_text("x")
    argv = [a.replace("{out}", str(out)).replace("{file}", str(afile)) for a in argv]
    rc = main(argv)
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert rc == code, text
    assert "Traceback" not in text
    assert fragment in text, text
    if code == 2 and not argv[0] == "check":
        err_lines = [ln for ln in captured.err.splitlines() if ln.strip()]
        assert len(err_lines) == 1, captured.err
    assert not out.exists(), "nothing may be written on bad input"


def test_existing_non_empty_output_dir_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("user data")
    rc = main(["run", "nn_position", "--duration", "0.01", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "not empty" in err and "--force" in err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "user data"


def test_zero_is_valid_where_the_issue_says_so(tmp_path, capsys):
    """rho, ZM, k, eta, Me, Be, Ke may be 0 (Me = 0 turns the environment into a spring-damper)."""
    out = tmp_path / "ok"
    rc = main(
        [
            "run",
            "nn_position",
            "--duration",
            "0.02",
            "--quiet",
            "--json",
            "--out",
            str(out),
            "--set",
            "controller.rho=0",
            "--set",
            "controller.zm=0",
            "--set",
            "controller.k=0",
            "--set",
            "controller.eta1=0",
            "--set",
            "controller.eta2=0",
            "--set",
            "environment.Me=0",
            "--set",
            "environment.Be=0",
            "--set",
            "environment.Ke=0",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    assert (out / "COMPLETE").is_file()
