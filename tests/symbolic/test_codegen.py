"""Tests of ccrobot.symbolic.codegen: the compile cache, the VM fallback and FastCall.

A small function (dense and structurally sparse outputs, a matrix input) keeps
compilation under a second; every test uses its own temporary cache directory.
"""

from __future__ import annotations

import hashlib
import multiprocessing as mp
import os
import shutil
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ccrobot.errors import CompilerUnavailable, ConfigError
from ccrobot.symbolic import codegen
from ccrobot.symbolic.codegen import (
    CACHE_ENV,
    FastCall,
    cache_dir,
    compile_function,
    compile_function_info,
    find_compiler,
)

try:
    find_compiler()
    HAVE_CC = True
except CompilerUnavailable:
    HAVE_CC = False

needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler on this machine")


def make_function(tag: str = "") -> ca.Function:
    """``f(x, A) -> (A x, sin(x) * |x|², diag-sparse)``; ``tag`` changes the function (and its key)."""
    x = ca.SX.sym("x", 3)
    A = ca.SX.sym("A", 2, 3)
    y = ca.mtimes(A, x)
    s = ca.sin(x) * ca.sumsqr(x) + len(tag)
    d = ca.diag(ca.vertcat(x[0], x[2]))  # 2x2 with structural zeros off the diagonal
    return ca.Function("ftest", [x, A], [y, s, d], ["x", "A"], ["y", "s", "d"])


X = np.array([0.3, -1.2, 2.0])
A = np.arange(6.0).reshape(2, 3)


def vm_values(f: ca.Function):
    return [np.array(r, dtype=float) for r in f(X, A)]


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch) -> Path:
    d = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(d))
    return d


def test_cache_dir_env(monkeypatch, tmp_path):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x"
    monkeypatch.delenv(CACHE_ENV)
    assert cache_dir() == Path.home() / ".cache" / "ccrobot"


@needs_cc
def test_miss_then_hit(cache, monkeypatch):
    f = make_function()
    first = compile_function_info(f, "extra")
    assert first.status == "compiled" and first.library is not None
    assert first.library.parent == cache  # the env variable is honoured
    mtime = first.library.stat().st_mtime_ns

    def no_build(*args, **kwargs):
        raise AssertionError("a cache hit must not compile")

    monkeypatch.setattr(codegen, "_build", no_build)
    second = compile_function_info(make_function(), "extra")
    assert second.status == "hit" and second.reason == ""
    assert second.library == first.library and second.library.stat().st_mtime_ns == mtime
    for a, b in zip(vm_values(second.function), vm_values(f), strict=True):
        np.testing.assert_array_equal(a, b)
    # no temporary build directories are left behind
    assert sorted(p.name for p in cache.iterdir()) == sorted(
        [first.library.name, first.library.name + ".sha256"]
    )


@needs_cc
def test_key_depends_on_function_extra_and_flags(cache):
    base = compile_function_info(make_function(), "a")
    assert compile_function_info(make_function(), "b").key != base.key
    assert compile_function_info(make_function("changed"), "a").key != base.key
    assert (
        compile_function_info(make_function(), "a", flags=("-O1", "-fPIC", "-shared")).key
        != base.key
    )


@needs_cc
def test_corrupted_library_is_rebuilt(cache):
    f = make_function()
    lib = compile_function_info(f).library
    assert lib is not None
    # Truncate (through a new file: the mapped library of this process stays intact).
    data = lib.read_bytes()
    tmp = lib.with_suffix(".tmp")
    tmp.write_bytes(data[: len(data) // 3])
    os.replace(tmp, lib)
    res = compile_function_info(f)
    assert res.status == "compiled" and "checksum" in res.reason
    assert (
        hashlib.sha256(lib.read_bytes()).hexdigest()
        == (lib.parent / (lib.name + ".sha256")).read_text().strip()
    )
    for a, b in zip(vm_values(res.function), vm_values(f), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)


@needs_cc
def test_unloadable_library_with_matching_checksum_is_rebuilt(cache, tmp_path):
    f = make_function("unloadable")
    # Learn the entry's file name in a scratch cache, then plant garbage under it in a fresh one.
    name = compile_function_info(f, directory=tmp_path / "scratch").library.name
    cache.mkdir(parents=True)
    garbage = b"\x7fELF this is not a shared library"
    (cache / name).write_bytes(garbage)
    (cache / (name + ".sha256")).write_text(hashlib.sha256(garbage).hexdigest() + "\n")
    res = compile_function_info(f)
    assert res.status == "compiled" and "failed to load" in res.reason
    np.testing.assert_allclose(vm_values(res.function)[1], vm_values(f)[1], rtol=0, atol=1e-15)


@pytest.mark.parametrize("cc", ["/nonexistent/bin/cc", "false"])
def test_missing_compiler_falls_back_to_vm(cache, monkeypatch, cc):
    monkeypatch.setenv("CC", cc)
    f = make_function()
    with pytest.warns(RuntimeWarning, match="virtual machine") as rec:
        res = compile_function_info(f)
    assert len(rec) == 1 and "\n" not in str(rec[0].message)
    assert res.status == "vm" and res.function is f and res.library is None
    with pytest.warns(RuntimeWarning):
        g = compile_function(f)
    for a, b in zip(vm_values(g), vm_values(f), strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(CompilerUnavailable, match="cannot compile"):
        compile_function(f, fallback=False)
    assert not cache.exists() or not any(cache.iterdir())


@needs_cc
def test_compile_error_falls_back(cache):
    with pytest.warns(RuntimeWarning, match="exited with"):
        res = compile_function_info(
            make_function(), flags=("-O2", "-fPIC", "-shared", "--no-such-flag")
        )
    assert res.status == "vm"


def test_rejects_non_function(cache):
    with pytest.raises(ConfigError, match="casadi.Function"):
        compile_function("not a function")  # type: ignore[arg-type]


def _worker(directory: str, barrier, queue) -> None:
    f = make_function("concurrent")
    barrier.wait()
    res = compile_function_info(f, directory=directory)
    y, s, d = (np.array(r, dtype=float) for r in res.function(X, A))
    queue.put((res.status, y.tolist(), s.ravel().tolist(), d.tolist()))


@needs_cc
def test_concurrent_compilation(tmp_path):
    ctx = mp.get_context("spawn")
    barrier = ctx.Barrier(2)
    queue = ctx.Queue()
    d = str(tmp_path / "shared")
    procs = [ctx.Process(target=_worker, args=(d, barrier, queue)) for _ in range(2)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    ref = [np.array(r, dtype=float) for r in make_function("concurrent")(X, A)]
    for status, y, s, dmat in results:
        assert status in ("compiled", "hit")
        np.testing.assert_allclose(np.array(y).ravel(), ref[0].ravel(), atol=1e-15)
        np.testing.assert_allclose(s, ref[1].ravel(), atol=1e-15)
        np.testing.assert_allclose(dmat, ref[2], atol=1e-15)
    files = sorted(os.listdir(d))
    assert len(files) == 2 and files[1] == files[0] + ".sha256"  # complete entry, no temp dirs
    assert compile_function_info(make_function("concurrent"), directory=d).status == "hit"


@pytest.mark.parametrize("compiled", [False, True])
def test_fastcall(cache, compiled):
    if compiled and not HAVE_CC:
        pytest.skip("no C compiler")
    f = make_function()
    g = compile_function(f) if compiled else f
    fc = FastCall(g)
    ref = vm_values(f)
    y, s, d = fc(X, A)
    assert y.shape == (2,) and s.shape == (3,) and d.shape == (2, 2)
    np.testing.assert_allclose(y, ref[0].ravel(), atol=1e-15)
    np.testing.assert_allclose(s, ref[1].ravel(), atol=1e-15)
    np.testing.assert_allclose(d, ref[2], atol=1e-15)
    # the matrix input is bound column-major
    assert fc.args[1].flags.f_contiguous
    # None keeps the bound value; in-place writes + call() work too
    fc.args[0][:] = -X
    y2, _, _ = fc.call()
    np.testing.assert_allclose(y2, A @ -X, atol=1e-15)
    y3, _, _ = fc(X, None)
    np.testing.assert_allclose(y3, A @ X, atol=1e-15)
    with pytest.raises(ConfigError, match="takes 2 inputs"):
        fc(X)


def test_fastcall_sparse_input():
    x = ca.SX.sym("x", 2)
    D = ca.SX.sym("D", ca.Sparsity.diag(2))
    f = ca.Function("fsp", [x, D], [ca.mtimes(D, x)])
    fc = FastCall(f)
    (y,) = fc(np.array([1.0, 2.0]), np.array([[3.0, 99.0], [99.0, 4.0]]))  # off-diagonal ignored
    np.testing.assert_allclose(y, [3.0, 8.0])


def test_find_compiler_respects_cc(monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/bin/cc")
    with pytest.raises(CompilerUnavailable, match="CC="):
        find_compiler()
    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc:
        monkeypatch.setenv("CC", gcc)
        assert find_compiler().path == gcc
