"""``ccrobot animate RUN_DIR --live`` stops on SIGINT (Ctrl-C): exit 0 within 2 s, port freed.

The command runs in a subprocess (as a user starts it); after it prints that it
serves, the viewer page is fetched once (the server really serves), SIGINT is
sent (twice, as an impatient user does), and the process must exit with 0
within 2 s and leave the port free to bind again.
"""

from __future__ import annotations

import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import pytest

from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import run_scenario, write_run

#: Seconds the command may take to exit after SIGINT.
STOP_WITHIN_S = 2.0
#: Seconds the command may take to start serving (imports, loading the run, drawing).
START_WITHIN_S = 120.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    res = run_scenario(load_scenario("pd", {"duration": 0.2}))
    return write_run(res, tmp_path_factory.mktemp("live") / "pd")


def _lines(proc: subprocess.Popen) -> queue.Queue:
    """The process's stdout lines, read by a thread (``None`` at end of file)."""
    q: queue.Queue = queue.Queue()

    def pump() -> None:
        for line in proc.stdout:
            q.put(line)
        q.put(None)

    threading.Thread(target=pump, daemon=True).start()
    return q


def _read_until(
    proc: subprocess.Popen, lines: queue.Queue, pattern: str, timeout: float
) -> re.Match:
    """Wait for a stdout line matching ``pattern`` (fail after ``timeout`` or at end of file)."""
    seen = ""
    deadline = time.monotonic() + timeout
    while True:
        try:
            line = lines.get(timeout=max(0.01, deadline - time.monotonic()))
        except queue.Empty:
            line = None
        if line is None:
            break
        seen += line
        m = re.search(pattern, line)
        if m:
            return m
        if time.monotonic() > deadline:
            break
    proc.kill()
    _, err = proc.communicate()
    pytest.fail(
        f"no line matching {pattern!r} within {timeout:g} s; stdout {seen!r} stderr {err!r}"
    )


def _port_is_free(port: int) -> bool:
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        # SO_REUSEADDR as a server sets it: succeeds unless something still listens on the port
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


@pytest.mark.skipif(not hasattr(signal, "SIGINT") or os.name != "posix", reason="POSIX signals")
def test_sigint_exits_0_quickly_and_frees_the_port(run_dir):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "ccrobot.cli", "animate", str(run_dir), "--live"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    lines = _lines(proc)
    try:
        m = _read_until(proc, lines, r"(http://127\.0\.0\.1:(\d+)/static/)", START_WITHIN_S)
        url, port = m.group(1), int(m.group(2))
        _read_until(proc, lines, r"serving; press Ctrl-C to stop", 10.0)
        with urllib.request.urlopen(url, timeout=10) as r:  # it serves the viewer
            assert r.status == 200 and b"<html" in r.read(4096).lower()
        assert not _port_is_free(port)

        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        time.sleep(0.05)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)  # a second Ctrl-C must not spoil the clean stop
        try:
            rc = proc.wait(timeout=STOP_WITHIN_S)
        except subprocess.TimeoutExpired:
            pytest.fail(f"still running {STOP_WITHIN_S:g} s after SIGINT")
        elapsed = time.monotonic() - t0
        err = proc.stderr.read()
        out = "".join(iter(lambda: lines.get(timeout=5), None))
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert rc == 0, (rc, out, err)
    assert elapsed < STOP_WITHIN_S
    assert "stopped" in out and "Traceback" not in err and "interrupted" not in err, err
    assert _port_is_free(port)
