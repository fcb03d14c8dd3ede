"""An unusable compile cache (``CCROBOT_CACHE_DIR`` read-only, special or a file) is not fatal.

ccrobot warns once per directory and compiles in a private temporary directory
of the process instead: the result is compiled C (not the slower virtual
machine), identical to the function, and nothing is written into the cache.
"""

from __future__ import annotations

import errno
import os
import tempfile
import uuid
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ccrobot.errors import CompilerUnavailable
from ccrobot.symbolic import codegen
from ccrobot.symbolic.codegen import CACHE_ENV, compile_function_info, find_compiler

try:
    find_compiler()
    HAVE_CC = True
except CompilerUnavailable:
    HAVE_CC = False

pytestmark = pytest.mark.skipif(not HAVE_CC, reason="no C compiler on this machine")


def make_function(tag: str) -> ca.Function:
    """``f(x) = sin(x) |x|² + len(tag)``; ``tag`` makes the cache key unique per test."""
    x = ca.SX.sym("x", 3)
    return ca.Function("fcache", [x], [ca.sin(x) * ca.sumsqr(x) + len(tag)], ["x"], ["y"])


X = np.array([0.3, -1.2, 2.0])


def compile_warned(f: ca.Function):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = compile_function_info(f)
    return res, [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]


def check_compiled_elsewhere(res, messages: list[str], unusable: Path, f: ca.Function) -> None:
    assert res.status == "compiled" and res.library is not None
    assert res.library.parent == codegen._process_temporary_dir()
    assert not res.library.is_relative_to(unusable)
    (msg,) = messages
    assert f"cache directory {unusable} is not usable" in msg
    assert "compiling in the temporary directory" in msg and CACHE_ENV in msg
    np.testing.assert_allclose(
        np.array(res.function(X), dtype=float), np.array(f(X), dtype=float), rtol=0, atol=1e-15
    )


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc")
def test_special_file_system_cache_compiles_in_a_temporary_directory(monkeypatch):
    unusable = Path("/proc") / f"ccrobot-cache-{uuid.uuid4().hex[:8]}"
    monkeypatch.setenv(CACHE_ENV, str(unusable))
    f = make_function("special" + uuid.uuid4().hex)
    res, messages = compile_warned(f)
    check_compiled_elsewhere(res, messages, unusable, f)
    # the second function of the same process: no second warning, nothing rebuilt needlessly
    res2, messages2 = compile_warned(f)
    assert messages2 == [] and res2.status == "hit" and res2.library == res.library


def test_cache_that_is_a_file(tmp_path, monkeypatch):
    unusable = tmp_path / "cache"
    unusable.write_text("not a directory\n")
    monkeypatch.setenv(CACHE_ENV, str(unusable))
    f = make_function("file" + uuid.uuid4().hex)
    res, messages = compile_warned(f)
    check_compiled_elsewhere(res, messages, unusable, f)
    assert unusable.read_text() == "not a directory\n"


def test_read_only_cache(tmp_path, monkeypatch):
    """A read-only directory (EROFS from the build's temporary directory, also for root)."""
    unusable = tmp_path / "ro-cache"
    unusable.mkdir()
    real = tempfile.mkdtemp

    def mkdtemp(*args, **kwargs):
        if Path(kwargs.get("dir") or "") == unusable:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(unusable))
        return real(*args, **kwargs)

    monkeypatch.setattr(tempfile, "mkdtemp", mkdtemp)
    monkeypatch.setenv(CACHE_ENV, str(unusable))
    f = make_function("ro" + uuid.uuid4().hex)
    res, messages = compile_warned(f)
    check_compiled_elsewhere(res, messages, unusable, f)
    assert "read-only file system" in messages[0]
    assert list(unusable.iterdir()) == []
