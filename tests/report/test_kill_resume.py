"""Nothing lost: SIGKILL ``ccrobot reproduce`` mid-way, then resume (issue 8, section 3).

``reproduce --quick --only robustness,fig2_pd --workers 2`` (22 runs) runs in its own
process group (session). The
tests kill it after some runs are recorded and check that

* no process of the group survives (the workers die with their parent);
* every run directory marked COMPLETE loads and matches the manifest's SHA-256,
  no half-written run directory is visible (temporaries start with ``.``);
* a second ``reproduce`` computes only the runs that were not recorded and
  writes the report.

Measured on 2 busy cores (numpy engine): the group kill lands after 5 of the 26
quick runs (~8 s in); nothing survives it; the resume computes the other 21 in
18–29 s and resumes the 5. Killing only the parent: its 3 children (2 pool
workers, the resource tracker) are gone 0.06 s later.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

import ccrobot
from ccrobot.cli import main
from ccrobot.experiments import compiler_available
from ccrobot.experiments.runner import load_run
from ccrobot.report import paper_run_set
from ccrobot.report.manifest import MANIFEST_NAME, RESULT_STATUSES, Manifest, sha256_file
from ccrobot.report.runset import select_runs

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="needs /proc and PR_SET_PDEATHSIG (Linux)"
)

#: The subset of the quick set these tests run (``reproduce --only``): 22 runs, enough for a
#: kill mid-way, without recomputing the whole quick set twice.
ONLY = "robustness,fig2_pd"
QUICK = select_runs(paper_run_set(quick=True), ONLY)
HASHES = {s.name: s.config().config_hash() for s in QUICK}
REPO = Path(ccrobot.__file__).resolve().parents[1]
MARKER_VAR = "CCROBOT_KILL_TEST_MARKER"
#: The compiled engine when a compiler exists: the session's shared quick reproduction (the
#: autouse fixture below) has already built every engine of the set into the same cache, so
#: these runs load libraries instead of simulating at numpy speed.
ENGINE = "compiled" if compiler_available()[0] else "numpy"
#: Recorded runs before the group kill.
KILL_AFTER = 5
STARTUP_TIMEOUT_S = 120.0
#: How long the killed processes may take to disappear.
DEATH_TIMEOUT_S = 5.0


@pytest.fixture(autouse=True)
def _warm_cache(quick_reproduction):
    """The compile cache holds the quick set's engines (and this file joins its xdist group)."""
    out, rc, _, err = quick_reproduction
    assert rc == 0, err


def _cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


def _start(out: Path, logs: Path) -> tuple[subprocess.Popen, str]:
    """``python -m ccrobot.cli reproduce --quick --workers 2`` in a new session."""
    marker = uuid.uuid4().hex
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    env[MARKER_VAR] = marker  # inherited by every descendant, whatever its session
    cmd = [
        sys.executable,
        "-m",
        "ccrobot.cli",
        "reproduce",
        "--quick",
        "--only",
        ONLY,
        "--out",
        str(out),
    ]
    cmd += ["--workers", "2", "--engine", ENGINE, "--quiet"]
    with open(logs / "stdout.txt", "wb") as so, open(logs / "stderr.txt", "wb") as se:
        proc = subprocess.Popen(
            cmd,
            cwd=str(logs),
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=so,
            stderr=se,
            start_new_session=True,
        )
    return proc, marker


def _recorded(out: Path) -> dict[str, dict]:
    """Manifest entries with a result (the manifest is replaced atomically: always whole)."""
    try:
        runs = json.loads((out / MANIFEST_NAME).read_text())["runs"]
    except (OSError, ValueError, KeyError):
        return {}
    return {k: v for k, v in runs.items() if v.get("status") in RESULT_STATUSES}


def _wait_for_runs(out: Path, proc: subprocess.Popen, at_least: int, logs: Path) -> int:
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    while time.monotonic() < deadline:
        n = len(_recorded(out))
        if n >= at_least:
            return n
        if proc.poll() is not None:
            pytest.fail(
                f"reproduce exited (rc {proc.returncode}) before {at_least} runs were recorded: "
                + (logs / "stderr.txt").read_text()[-2000:]
            )
        time.sleep(0.05)
    pytest.fail(f"fewer than {at_least} runs recorded after {STARTUP_TIMEOUT_S:g} s")


def _ours(pgid: int, marker: str, out: Path) -> dict[int, str]:
    """Live (non-zombie) processes of the group, carrying the marker, or naming ``out``.

    A zombie is dead (only its exit status waits for a reaper, which inside a
    container may be an init that never reaps), so it does not count.
    """
    found: dict[int, str] = {}
    me = os.getpid()
    needle_env = f"{MARKER_VAR}={marker}".encode()
    needle_out = str(out).encode()
    for p in Path("/proc").iterdir():
        if not p.name.isdigit() or int(p.name) == me:
            continue
        try:
            stat = (p / "stat").read_text()
            fields = stat[stat.rindex(")") + 2 :].split()
            state, group = fields[0], int(fields[2])
            if state in ("Z", "X"):
                continue
            cmdline = (p / "cmdline").read_bytes()
            try:
                environ = (p / "environ").read_bytes()
            except PermissionError:
                environ = b""
        except (OSError, ValueError, IndexError):  # exited while we looked
            continue
        why = []
        if group == pgid:
            why.append("in the process group")
        if needle_env in environ:
            why.append("carries the marker")
        if needle_out in cmdline:
            why.append("cmdline names the output directory")
        if why:
            cmd = cmdline.replace(bytes(1), b" ")[:120].decode(errors="replace")
            found[int(p.name)] = f"{cmd}: {', '.join(why)}"
    return found


def _group_states(pgid: int) -> set[str]:
    states = set()
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                stat = (p / "stat").read_text()
                fields = stat[stat.rindex(")") + 2 :].split()
            except (OSError, ValueError):
                continue
            if int(fields[2]) == pgid:
                states.add(fields[0])
    return states


def _wait_all_dead(pgid: int, marker: str, out: Path) -> float:
    """Seconds until nothing of ours is alive; fails after :data:`DEATH_TIMEOUT_S`."""
    t0 = time.monotonic()
    while True:
        alive = _ours(pgid, marker, out)
        if not alive:
            return time.monotonic() - t0
        if time.monotonic() - t0 > DEATH_TIMEOUT_S:
            pytest.fail(f"processes outlived the kill by {DEATH_TIMEOUT_S:g} s: {alive}")
        time.sleep(0.05)


def _check_directory(out: Path) -> set[str]:
    """Integrity after a kill; returns the runs with a verified result."""
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    runs = out / "runs"
    visible = (
        sorted(p for p in runs.iterdir() if not p.name.startswith(".")) if runs.is_dir() else []
    )
    # no half-written run directory is visible: only complete ones carry a plain name
    half = [p.name for p in visible if not (p / "COMPLETE").is_file()]
    assert not half, f"visible run directories without COMPLETE: {half}"
    for d in visible:
        assert d.name in HASHES, d.name
        res = load_run(d)  # no pickle, every file readable
        assert res.config.name == d.name
        assert (d / "COMPLETE").read_text().strip() == HASHES[d.name] == res.config.config_hash()
        assert res.log["t"].size > 0 and res.metrics["simulated_s"] > 0
        entry = manifest["runs"].get(d.name)
        if entry and entry.get("files"):
            for f, h in entry["files"].items():
                assert sha256_file(d / f) == h, (d.name, f)
    # the manifest never claims a result that is not on disk
    m = Manifest.open(out, quick=True)
    verified = {n for n in HASHES if m.is_complete(n, HASHES[n], ENGINE)}
    assert verified == set(_recorded(out)), set(_recorded(out)) ^ verified
    assert verified <= {p.name for p in visible}
    return verified


def _kill_group(pgid: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pgid, signal.SIGKILL)


def test_sigkill_group_then_resume_computes_only_the_rest(tmp_path):
    out = tmp_path / "results"
    logs = tmp_path / "logs"
    logs.mkdir()
    proc, marker = _start(out, logs)
    pgid = os.getpgid(proc.pid)
    assert pgid == proc.pid != os.getpgid(0)
    try:
        seen = _wait_for_runs(out, proc, KILL_AFTER, logs)
        os.killpg(pgid, signal.SIGKILL)
        proc.wait(timeout=DEATH_TIMEOUT_S)
        assert proc.returncode == -signal.SIGKILL
        dead_after = _wait_all_dead(pgid, marker, out)
    finally:
        _kill_group(pgid)
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        pass  # the group is gone
    else:  # only zombies may remain: dead, waiting for a reaper
        # a SIGKILLed process still tearing down its memory shows as R for a moment on a
        # loaded machine (its /proc cmdline already unreadable): allow DEATH_TIMEOUT_S for it
        deadline = time.monotonic() + DEATH_TIMEOUT_S
        while not _group_states(pgid) <= {"Z", "X"} and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _group_states(pgid) <= {"Z", "X"}, _group_states(pgid)

    done = _check_directory(out)
    assert seen <= len(done) < len(QUICK), (seen, len(done))
    assert not (out / "report.html").exists()  # killed before the report
    before = {n: sha256_file(out / "runs" / n / "log.npz") for n in done}
    ids = {n: e["execution_id"] for n, e in _recorded(out).items()}

    t0 = time.perf_counter()
    rc, stdout, stderr = _cli(
        "reproduce",
        "--quick",
        "--only",
        ONLY,
        "--out",
        str(out),
        "--workers",
        "2",
        "--engine",
        ENGINE,
        "--quiet",
    )
    resume_s = time.perf_counter() - t0
    assert rc == 0, stderr
    m = re.search(r"\((\d+) runs: (\d+) computed, (\d+) resumed", stdout)
    assert m, stdout
    assert tuple(map(int, m.groups())) == (len(QUICK), len(QUICK) - len(done), len(done))
    assert "duplicate" not in stdout

    manifest = json.loads((out / MANIFEST_NAME).read_text())
    killed, resumed = manifest["sessions"][-2], manifest["sessions"][-1]
    assert "finished_unix" not in killed  # the killed session never finished
    assert set(resumed["planned"]) == set(HASHES) - done
    assert resumed["resumed"] == len(done) and resumed["duplicates"] == 0
    assert resumed["written"] == resumed["executed"] == len(QUICK) - len(done)
    assert _check_directory(out) == set(HASHES)
    # resumed runs untouched, the others recomputed this session
    for n in done:
        assert sha256_file(out / "runs" / n / "log.npz") == before[n]
        assert manifest["runs"][n]["execution_id"] == ids[n]
    assert not [p.name for p in (out / "runs").iterdir() if p.name.startswith(".")]
    for f in ("report.html", "report.md", "claims.json"):
        assert (out / f).stat().st_size > 0, f
    assert set(manifest["outputs"]) >= {"report.html", "report.md", "claims.json"}
    print(
        f"\nkill after {seen} recorded (verified {len(done)}/{len(QUICK)}); processes gone "
        f"{dead_after:.2f} s after SIGKILL; resume computed {len(QUICK) - len(done)} in {resume_s:.1f} s"
    )


def test_workers_die_with_their_parent(tmp_path):
    """SIGKILL of the client alone: its worker processes follow (PR_SET_PDEATHSIG)."""
    out = tmp_path / "results"
    logs = tmp_path / "logs"
    logs.mkdir()
    proc, marker = _start(out, logs)
    pgid = os.getpgid(proc.pid)
    try:
        _wait_for_runs(out, proc, 1, logs)
        workers = {p for p in _ours(pgid, marker, out) if p != proc.pid}
        assert len(workers) >= 2, workers  # the two pool processes (+ resource tracker)
        os.kill(proc.pid, signal.SIGKILL)  # the parent only
        proc.wait(timeout=DEATH_TIMEOUT_S)
        dead_after = _wait_all_dead(pgid, marker, out)
    finally:
        _kill_group(pgid)
    _check_directory(out)
    print(f"\n{len(workers)} worker processes gone {dead_after:.2f} s after their parent")
