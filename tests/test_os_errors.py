"""Every OS-level failure is one clear line and exit code 2, never "internal error" (exit 3).

Cases: output directories on special or read-only file systems (``/proc``,
``/sys``, a path under a file, a device), a full disk while a run or a sweep
is written (ENOSPC from the kernel: the writer is pointed at ``/dev/full``),
the output directory or a completed run removed while ``reproduce`` runs, an
OS error no command names itself. Completed runs stay; the run being written
leaves nothing behind; a removed directory is not re-created.
"""

from __future__ import annotations

import contextlib
import errno
import importlib
import io
import json
import os
import shutil
import stat
from pathlib import Path

import numpy as np
import pytest

from ccrobot.cli import main
from ccrobot.errors import OutputError
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import load_run, run_scenario, write_run
from ccrobot.report import paper_run_set
from ccrobot.report.manifest import MANIFEST_NAME, Manifest, RunSink

LINUX_SPECIAL = Path("/proc").is_dir() and Path("/sys").is_dir()
needs_linux = pytest.mark.skipif(not LINUX_SPECIAL, reason="needs Linux /proc and /sys")
needs_dev_full = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
RUN = ["run", "pd", "--duration", "0.05", "--engine", "numpy", "--quiet"]
TINY = ("fig2_pd", "kp_sweep_400", "kp_sweep_800")


def cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


def one_error_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr
    return lines[0]


def leftovers(parent: Path) -> list[str]:
    """Temporary files or directories a writer left in ``parent``."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


@pytest.fixture()
def disk_full_after(monkeypatch):
    """``disk_full_after(n)``: the (n+1)-th ``np.savez_compressed`` writes to /dev/full (ENOSPC)."""
    real = np.savez_compressed
    calls = {"n": 0}

    def arm(n_ok: int) -> dict[str, int]:
        def savez(file, *args, **kwargs):
            calls["n"] += 1
            if calls["n"] <= n_ok:
                return real(file, *args, **kwargs)
            with open("/dev/full", "wb") as f:  # the kernel's "No space left on device"
                real(f, *args, **kwargs)
                f.flush()

        monkeypatch.setattr(np, "savez_compressed", savez)
        return calls

    return arm


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    res = run_scenario(load_scenario("pd", {"duration": 0.1}))
    return write_run(res, tmp_path_factory.mktemp("os_errors") / "pd")


# ----------------------------------------------------------------------------- output directories
@needs_linux
@pytest.mark.parametrize(
    ("out", "fragment"),
    [
        ("/proc/ccrobot-test-run", "cannot write in /proc"),
        ("/sys/ccrobot-test-run", "cannot write in /sys"),
        ("/proc/self", "directory is not empty"),
        ("/dev/null/run", "/dev/null is a file, not a directory"),
        ("/dev/full", "exists and is not a directory"),
    ],
)
def test_run_into_special_directory_exits_2(out, fragment):
    rc, _, stderr = cli(*RUN, "--out", out)
    line = one_error_line(stderr)
    assert rc == 2 and out in line and fragment in line and "--out" in line, line


@needs_linux
def test_run_into_special_directory_with_force_exits_2():
    rc, _, stderr = cli(*RUN, "--out", "/proc/self", "--force")
    line = one_error_line(stderr)
    assert rc == 2 and "/proc/self: cannot write here" in line and "choose another --out" in line


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_run_into_read_only_directory_exits_2(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        rc, _, stderr = cli(*RUN, "--out", str(ro / "run"))
    finally:
        ro.chmod(stat.S_IRWXU)
    line = one_error_line(stderr)
    assert rc == 2 and str(ro / "run") in line and "permission denied" in line
    assert list(ro.iterdir()) == []


def test_read_only_file_system_message(tmp_path, monkeypatch):
    """EROFS (a read-only mount; root cannot be stopped by permissions) names the path and the fix."""
    import tempfile

    real = tempfile.mkstemp

    def mkstemp(*args, **kwargs):
        if Path(kwargs.get("dir", "")) == tmp_path:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(tmp_path))
        return real(*args, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    rc, _, stderr = cli(*RUN, "--out", str(tmp_path / "run"))
    line = one_error_line(stderr)
    assert rc == 2 and str(tmp_path / "run") in line
    assert "read-only file system" in line and "writable file system" in line
    assert not (tmp_path / "run").exists()


@needs_linux
@pytest.mark.parametrize("out", ["/proc/ccrobot-test-reproduce", "/sys/ccrobot-test-reproduce"])
def test_reproduce_into_special_directory_exits_2(out):
    rc, _, stderr = cli("reproduce", "--out", out, "--quick", "--quiet", "--engine", "numpy")
    line = one_error_line(stderr)
    assert rc == 2 and out in line and "choose another --out" in line


@needs_linux
@pytest.mark.parametrize(
    ("html", "fragment"),
    [
        ("/proc/ccrobot-test.html", "cannot write the animation"),
        ("/sys/ccrobot-test.html", "cannot write the animation"),
        ("/dev/full", "exists and is not a regular file"),
    ],
)
def test_animate_into_special_file_exits_2(run_dir, html, fragment):
    rc, _, stderr = cli("animate", str(run_dir), "--html", html)
    line = one_error_line(stderr)
    assert rc == 2 and html in line and fragment in line and "--html" in line, line
    if html == "/dev/full":
        assert stat.S_ISCHR(os.stat(html).st_mode)  # the device was not replaced by a page


@needs_linux
@pytest.mark.parametrize(
    ("out", "fragment"),
    [
        ("/proc/ccrobot-test.xml", "cannot write in /proc"),
        ("/sys/ccrobot-test.xml", "cannot write in /sys"),
        ("/dev/full", "exists and is not a regular file"),
        ("/proc", "exists and is not a regular file"),
    ],
)
def test_export_mjcf_into_special_file_exits_2(out, fragment):
    rc, stdout, stderr = cli("export-mjcf", "five_bar", "--out", out)
    line = one_error_line(stderr)
    assert rc == 2 and out in line and fragment in line and "--out FILE" in line, line
    assert stdout == ""
    if out == "/dev/full":
        assert stat.S_ISCHR(os.stat(out).st_mode)


# ----------------------------------------------------------------------------- full disk
@needs_dev_full
def test_full_disk_while_writing_a_run_exits_2_and_writes_nothing(tmp_path, disk_full_after):
    out = tmp_path / "run"
    disk_full_after(0)
    rc, _, stderr = cli(*RUN, "--out", str(out))
    line = one_error_line(stderr)
    assert rc == 2 and str(out) in line
    assert "no space left on device" in line and "free disk space" in line
    assert not out.exists() and leftovers(tmp_path) == []


@needs_dev_full
def test_full_disk_keeps_the_previous_run(tmp_path, run_dir, disk_full_after):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    disk_full_after(0)
    rc, _, stderr = cli(*RUN, "--out", str(out), "--force")
    assert rc == 2 and "no space left on device" in one_error_line(stderr)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert leftovers(tmp_path) == []
    load_run(out)


@pytest.fixture()
def tiny_set(monkeypatch):
    """``ccrobot reproduce --quick`` runs three 0.05 s runs (in this process with --workers 1)."""
    by_name = {s.name: s for s in paper_run_set(quick=True)}
    specs = [by_name[n].with_overrides({"duration": 0.05, "metrics.eval_start": 0.0}) for n in TINY]
    module = importlib.import_module(
        "ccrobot.report.reproduce"
    )  # the package exports a function of that name
    monkeypatch.setattr(module, "paper_run_set", lambda quick: list(specs))
    return specs


def reproduce_tiny(out: Path) -> tuple[int, str, str]:
    return cli(
        "reproduce", "--out", str(out), "--quick", "--workers", "1", "--engine", "numpy", "--quiet"
    )


def recorded(out: Path) -> dict[str, str]:
    return {
        k: v["status"] for k, v in json.loads((out / MANIFEST_NAME).read_text())["runs"].items()
    }


@needs_dev_full
def test_full_disk_during_reproduce_keeps_completed_runs(tmp_path, tiny_set, disk_full_after):
    out = tmp_path / "results"
    disk_full_after(1)  # the first run is written, the second hits a full disk
    rc, _, stderr = reproduce_tiny(out)
    line = one_error_line(stderr)
    assert rc == 2 and "no space left on device" in line and str(out / "runs") in line
    done = recorded(out)
    assert list(done.values()) == ["complete"]
    (first,) = done
    assert (out / "runs" / first / "COMPLETE").is_file()
    assert sorted(p.name for p in (out / "runs").iterdir()) == [first]  # nothing half-written
    m = Manifest.open(out, quick=True)
    assert m.is_complete(first, m.runs[first]["config_hash"], "numpy")


# ----------------------------------------------------------------------------- removed while running
@pytest.fixture()
def remove_after_first_run(monkeypatch):
    """``remove_after_first_run(target)``: ``target(out)`` is deleted once the first run is recorded."""

    def arm(target):
        real = RunSink.accept

        def accept(self, payload):
            status = real(self, payload)
            if self.written == 1 and status == "written":
                shutil.rmtree(target(self.manifest.out))
            return status

        monkeypatch.setattr(RunSink, "accept", accept)

    return arm


def test_output_directory_removed_during_reproduce_exits_2(
    tmp_path, tiny_set, remove_after_first_run
):
    out = tmp_path / "results"
    remove_after_first_run(lambda d: d)
    rc, _, stderr = reproduce_tiny(out)
    line = one_error_line(stderr)
    assert rc == 2 and f"{out}: removed while ccrobot was writing it" in line
    assert "run the command again" in line
    assert not out.exists()  # not re-created


def test_completed_run_removed_during_reproduce_exits_2(tmp_path, tiny_set, remove_after_first_run):
    out = tmp_path / "results"
    removed: list[Path] = []

    def first_run(d: Path) -> Path:
        (victim,) = [p for p in (d / "runs").iterdir() if not p.name.startswith(".")]
        removed.append(victim)
        return victim

    remove_after_first_run(first_run)
    rc, _, stderr = reproduce_tiny(out)
    line = one_error_line(stderr)
    assert rc == 2 and f"{removed[0]}: removed while ccrobot was writing" in line
    assert "same --out" in line
    # the run is not resumed as complete: the next session recomputes it
    m = Manifest.open(out, quick=True)
    name = removed[0].name
    assert not m.is_complete(name, m.runs[name]["config_hash"], "numpy")


def test_directory_removed_during_sweep_raises_output_error(tmp_path):
    from ccrobot.report.tasks import InlineExecutor, sweep

    out = tmp_path / "sweep"
    configs = [load_scenario("pd", {"duration": 0.1, "name": f"pd_{i}"}) for i in range(3)]

    def on_result(payload, status):
        if status == "written" and out.exists():
            shutil.rmtree(out)

    with pytest.raises(OutputError, match="removed while ccrobot was writing it"):
        sweep(out, configs, InlineExecutor(), engine="numpy", on_result=on_result)
    assert not out.exists()


# ----------------------------------------------------------------------------- compile cache
@needs_linux
@pytest.mark.slow
def test_unusable_cache_directory_warns_and_the_compiled_run_goes_on(tmp_path):
    """End to end (a cold compilation, ~20 s): tests/symbolic/test_codegen_cache_dir.py is the quick variant."""
    import subprocess
    import sys

    from ccrobot.symbolic.codegen import CACHE_ENV

    unusable = "/proc/ccrobot-test-cache"
    out = tmp_path / "run"
    env = dict(os.environ, **{CACHE_ENV: unusable})
    res = subprocess.run(
        [sys.executable, "-m", "ccrobot.cli", *RUN[:-3], "--engine", "compiled", "--quiet"]
        + ["--out", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert res.returncode == 0, res.stderr
    assert f"cache directory {unusable} is not usable" in res.stderr
    assert "compiling in the temporary directory" in res.stderr and "Traceback" not in res.stderr
    engine = json.loads((out / "provenance.json").read_text())["engine"]
    assert engine["name"] == "compiled"


# ----------------------------------------------------------------------------- the safety net
def test_unnamed_os_error_is_one_line_exit_2(monkeypatch):
    import ccrobot.commands.list as list_command

    def broken(args):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), "/some/where/file.toml")

    monkeypatch.setattr(list_command, "run", broken)
    rc, _, stderr = cli("list")
    line = one_error_line(stderr)
    assert (
        rc == 2 and "/some/where/file.toml: permission denied" in line and "choose another" in line
    )


def test_a_closed_pipe_stops_quietly():
    """`ccrobot list | head -1`: the reader leaves early; no error line, no traceback, exit 141
    (128 + SIGPIPE, what a shell reports for a command killed by the signal)."""
    import subprocess
    import sys

    code = (  # one line, then (after the reader has gone) the command's output
        "import sys, time; from ccrobot.cli import main\n"
        "print('ready', flush=True); time.sleep(1.0)\n"
        "sys.exit(main(['show', 'pd']))\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.readline()
    proc.stdout.close()  # the reader goes away
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141, err
    assert "error" not in err and "Traceback" not in err and "Exception ignored" not in err
