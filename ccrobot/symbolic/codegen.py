"""Cached C code generation for CasADi functions, and a low-overhead caller.

:func:`compile_function` turns a :class:`casadi.Function` into generated C,
compiles it with the system C compiler into a shared library and loads it
with :func:`casadi.external`. Libraries live in a cache directory
(``$CCROBOT_CACHE_DIR``, default ``~/.cache/ccrobot``) under a key that
hashes everything the binary depends on:

* the function itself (a hash of ``Function.serialize()``: any change of the
  formulas, the URDF numbers or the options changes the key, even without a
  version bump),
* ``key_extra`` supplied by the caller (e.g. the URDF bytes and options),
* the CasADi version, the compiler command, path and ``--version`` banner,
  the compiler flags, and the ccrobot version.

Robustness:

* **Atomic writes.** Code is generated and compiled in a private temporary
  directory inside the cache, then moved into place with :func:`os.replace`,
  the library first and its SHA-256 sidecar second. Several processes
  compiling the same key at once each produce a complete file; the last
  rename wins and every process loads a complete library.
* **Corruption.** A library whose checksum does not match its sidecar, or that
  fails to load, is recompiled (never a crash).
* **Unusable cache directory.** If the cache directory cannot be created or
  written (read-only, a special file system, a file), the function is
  compiled in a private temporary directory of the process instead (removed
  at exit) with a one-line :class:`RuntimeWarning` per directory: the run goes
  on at compiled speed, only the compiled code is not kept.
* **No compiler.** If no working compiler is found (``$CC``, else ``cc``,
  ``gcc``, ``clang`` on ``PATH``) or compilation fails, the CasADi virtual
  machine (the original function) is returned with a one-line
  :class:`RuntimeWarning`; results are identical, only slower.

:class:`FastCall` evaluates any function through ``Function.buffer()``: the
inputs and outputs are bound once to preallocated numpy arrays, so one call is
a few hundred nanoseconds instead of the ~20-35 µs per argument of a regular
Python call.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import CompilerUnavailable, ConfigError

FloatArray = NDArray[np.float64]

__all__ = [
    "CACHE_ENV",
    "DEFAULT_FLAGS",
    "CompileResult",
    "Compiler",
    "FastCall",
    "cache_dir",
    "compile_function",
    "compile_function_info",
    "find_compiler",
]

CACHE_ENV = "CCROBOT_CACHE_DIR"
"""Environment variable naming the cache directory."""

DEFAULT_FLAGS: tuple[str, ...] = ("-O2", "-fPIC", "-shared")
"""Compiler flags for the shared libraries."""

_FORMAT = "ccrobot-codegen-1"  # bump when the cache layout or the build recipe changes
_CANDIDATES = ("cc", "gcc", "clang")

Status = Literal["hit", "compiled", "vm"]


def cache_dir() -> Path:
    """The code-generation cache directory (``$CCROBOT_CACHE_DIR`` or ``~/.cache/ccrobot``)."""
    env = os.environ.get(CACHE_ENV)
    return Path(env).expanduser() if env else Path.home() / ".cache" / "ccrobot"


@dataclass(frozen=True)
class Compiler:
    """A working C compiler.

    Attributes:
        command: The command prefix, e.g. ``("/usr/bin/gcc",)`` or ``("ccache", "gcc")``.
        path: Resolved path of the executable (first word of ``command``).
        version: First line of ``--version``.
    """

    command: tuple[str, ...]
    path: str
    version: str


@functools.lru_cache(maxsize=16)
def _banner(command: tuple[str, ...], mtime_ns: int, size: int) -> str:
    # mtime/size are part of the cache key so an upgraded compiler is re-queried.
    del mtime_ns, size
    try:
        out = subprocess.run(
            [*command, "--version"], capture_output=True, text=True, timeout=30, check=False
        )
    except (OSError, subprocess.SubprocessError) as exc:
        raise CompilerUnavailable(
            f"C compiler {' '.join(command)!r} cannot be run ({exc})"
        ) from None
    if out.returncode != 0:
        raise CompilerUnavailable(
            f"C compiler {' '.join(command)!r} --version exited with {out.returncode}: {out.stderr.strip()[:200]}"
        )
    lines = (out.stdout or out.stderr).strip().splitlines()
    return lines[0] if lines else "unknown"


def find_compiler() -> Compiler:
    """The C compiler to use: ``$CC`` if set (may carry a prefix such as ``ccache``), else the first of
    ``cc``, ``gcc``, ``clang`` on ``PATH``.

    Raises:
        CompilerUnavailable: ``$CC`` names no executable, or none of the candidates exists/runs.
    """
    env = os.environ.get("CC", "").strip()
    if env:
        command = tuple(shlex.split(env))
        path = shutil.which(command[0])
        if path is None:
            raise CompilerUnavailable(f"CC={env!r}: {command[0]!r} is not an executable on PATH")
        candidates = [(command, path)]
    else:
        candidates = [((name,), p) for name in _CANDIDATES if (p := shutil.which(name)) is not None]
        if not candidates:
            raise CompilerUnavailable(
                f"no C compiler found on PATH (tried {', '.join(_CANDIDATES)}; set CC)"
            )
    problems = []
    for command, path in candidates:
        st = os.stat(path)
        resolved = (path, *command[1:]) if len(command) == 1 else command
        try:
            return Compiler(
                tuple(resolved), path, _banner(tuple(resolved), st.st_mtime_ns, st.st_size)
            )
        except CompilerUnavailable as exc:
            problems.append(str(exc))
    raise CompilerUnavailable("; ".join(problems))


@dataclass(frozen=True)
class CompileResult:
    """Outcome of :func:`compile_function_info`.

    Attributes:
        function: The function to call (external C, or the original on ``"vm"``).
        status: ``"hit"`` (loaded from the cache), ``"compiled"`` (built now),
            or ``"vm"`` (fallback to the CasADi virtual machine).
        key: Cache key (hex), ``""`` when no key could be formed (no compiler).
        library: Path of the shared library, ``None`` on ``"vm"``.
        reason: Why it was (re)compiled or fell back, ``""`` on a clean hit.
    """

    function: ca.Function
    status: Status
    key: str
    library: Path | None
    reason: str = ""


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _key(f: ca.Function, key_extra: str, compiler: Compiler, flags: Sequence[str]) -> str:
    from ccrobot._version import __version__

    h = hashlib.sha256()
    for part in (
        _FORMAT,
        f.name(),
        hashlib.sha256(f.serialize().encode()).hexdigest(),
        key_extra,
        ca.__version__,
        " ".join(compiler.command),
        compiler.path,
        compiler.version,
        " ".join(flags),
        __version__,
    ):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def _try_load(name: str, lib: Path, sidecar: Path) -> tuple[ca.Function | None, str]:
    """Load a cached library if it is intact; ``(None, reason)`` otherwise."""
    if not lib.is_file():
        return None, "not in cache"
    try:
        expected = sidecar.read_text().strip()
    except OSError:
        return None, "checksum file missing"
    try:
        actual = _sha256_file(lib)
    except OSError as exc:
        return None, f"cannot read {lib.name} ({exc})"
    if actual != expected:
        return None, f"checksum mismatch for {lib.name} (corrupted cache entry)"
    try:
        return ca.external(name, str(lib)), ""
    except RuntimeError as exc:
        return None, f"cached {lib.name} failed to load ({str(exc).splitlines()[0][:120]})"


def _build(
    f: ca.Function, directory: Path, stem: str, compiler: Compiler, flags: Sequence[str]
) -> None:
    """Generate, compile and atomically install ``stem.so`` and ``stem.so.sha256``."""
    # The directory name must not contain "<stem>.c" (CodeGenerator.generate rejects such prefixes).
    tmp = Path(tempfile.mkdtemp(prefix=".build-", dir=directory))
    try:
        cg = ca.CodeGenerator(f"{stem}.c", {"with_header": False})
        cg.add(f)
        cg.generate(str(tmp) + os.sep)
        src, out = tmp / f"{stem}.c", tmp / f"{stem}.so"
        cmd = [*compiler.command, *flags, str(src), "-o", str(out), "-lm"]
        try:
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=False)
        except (OSError, subprocess.SubprocessError) as exc:
            raise CompilerUnavailable(f"running {' '.join(cmd)!r} failed ({exc})") from None
        if res.returncode != 0 or not out.is_file():
            raise CompilerUnavailable(
                f"{compiler.path} exited with {res.returncode} compiling {f.name()}: {res.stderr.strip()[:300]}"
            )
        digest = _sha256_file(out)
        (tmp / "sha256").write_text(digest + "\n")
        os.replace(out, directory / f"{stem}.so")
        os.replace(tmp / "sha256", directory / f"{stem}.so.sha256")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def compile_function_info(
    f: ca.Function,
    key_extra: str = "",
    *,
    directory: str | os.PathLike[str] | None = None,
    flags: Sequence[str] = DEFAULT_FLAGS,
    fallback: bool = True,
) -> CompileResult:
    """Compiled version of ``f`` from the cache, building it on a miss; see :func:`compile_function`.

    Returns:
        A :class:`CompileResult` telling whether it was a cache hit, a fresh
        compilation or the virtual-machine fallback.

    Raises:
        CompilerUnavailable: only with ``fallback=False``, when no compiler works.
    """
    if not isinstance(f, ca.Function):
        raise ConfigError(f"compile_function needs a casadi.Function, got {type(f).__name__}")
    name = f.name()
    try:
        compiler = find_compiler()
    except CompilerUnavailable as exc:
        return _fallback(f, str(exc), "", fallback)
    key = _key(f, key_extra, compiler, flags)
    d = Path(directory).expanduser() if directory is not None else cache_dir()
    stem = f"{name}_{key[:24]}"  # a C identifier (CodeGenerator requires one)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return _compile_elsewhere(f, d, exc, stem, key, compiler, flags, fallback)
    lib, sidecar = d / f"{stem}.so", d / f"{stem}.so.sha256"
    loaded, reason = _try_load(name, lib, sidecar)
    if loaded is not None:
        return CompileResult(loaded, "hit", key, lib)
    try:
        _build(f, d, stem, compiler, flags)
    except CompilerUnavailable as exc:
        return _fallback(f, str(exc), key, fallback)
    except OSError as exc:  # read-only, full, removed meanwhile, ...
        return _compile_elsewhere(f, d, exc, stem, key, compiler, flags, fallback)
    loaded, why = _try_load(name, lib, sidecar)
    if loaded is None:
        # Another process replaced the entry between our rename and load with a differing
        # build; that file is complete too, so load it without the checksum check.
        try:
            loaded = ca.external(name, str(lib))
        except RuntimeError:
            return _fallback(f, f"freshly compiled {lib.name} does not load ({why})", key, fallback)
    return CompileResult(loaded, "compiled", key, lib, reason)


@functools.lru_cache(maxsize=1)
def _process_temporary_dir() -> Path:
    """This process's private compile directory (removed at exit), for an unusable cache."""
    import atexit

    d = Path(tempfile.mkdtemp(prefix="ccrobot-codegen-"))
    atexit.register(shutil.rmtree, d, ignore_errors=True)
    return d


#: Cache directories already reported unusable by this process (one warning each).
_REPORTED_UNUSABLE: set[str] = set()


def _compile_elsewhere(
    f: ca.Function,
    unusable: Path,
    exc: OSError,
    stem: str,
    key: str,
    compiler: Compiler,
    flags: Sequence[str],
    fallback: bool,
) -> CompileResult:
    """Compile ``f`` in :func:`_process_temporary_dir` because ``unusable`` cannot be written."""
    reason = f"cache directory {unusable} is not usable ({(exc.strerror or str(exc)).lower()})"
    try:
        d = _process_temporary_dir()
    except OSError as exc2:
        return _fallback(f, f"{reason}, nor is a temporary directory ({exc2})", key, fallback)
    if str(unusable) not in _REPORTED_UNUSABLE:
        _REPORTED_UNUSABLE.add(str(unusable))
        warnings.warn(
            f"ccrobot: {reason}; compiling in the temporary directory {d} instead "
            f"(removed at exit: set {CACHE_ENV} to a writable directory to keep the compiled code)",
            RuntimeWarning,
            stacklevel=3,
        )
    name = f.name()
    lib, sidecar = d / f"{stem}.so", d / f"{stem}.so.sha256"
    loaded, _ = _try_load(name, lib, sidecar)
    if loaded is not None:  # compiled earlier in this process
        return CompileResult(loaded, "hit", key, lib, reason)
    try:
        _build(f, d, stem, compiler, flags)
    except CompilerUnavailable as exc2:
        return _fallback(f, str(exc2), key, fallback)
    except OSError as exc2:
        return _fallback(f, f"{reason}, nor is {d} ({exc2})", key, fallback)
    loaded, why = _try_load(name, lib, sidecar)
    if loaded is None:
        return _fallback(f, f"freshly compiled {lib.name} does not load ({why})", key, fallback)
    return CompileResult(loaded, "compiled", key, lib, reason)


def _fallback(f: ca.Function, reason: str, key: str, fallback: bool) -> CompileResult:
    if not fallback:
        raise CompilerUnavailable(f"cannot compile {f.name()!r}: {reason}")
    warnings.warn(
        f"ccrobot: {reason}; evaluating {f.name()!r} in the CasADi virtual machine (same results, slower)",
        RuntimeWarning,
        stacklevel=3,
    )
    return CompileResult(f, "vm", key, None, reason)


def compile_function(
    f: ca.Function,
    key_extra: str = "",
    *,
    directory: str | os.PathLike[str] | None = None,
    flags: Sequence[str] = DEFAULT_FLAGS,
    fallback: bool = True,
) -> ca.Function:
    """``f`` as generated, compiled and cached C code (loaded with :func:`casadi.external`).

    Args:
        f: Any CasADi function (SX or MX) that supports code generation.
        key_extra: Extra text hashed into the cache key (e.g. a digest of the
            URDF bytes and build options).
        directory: Cache directory (default :func:`cache_dir`).
        flags: Compiler flags.
        fallback: On a missing/broken compiler return ``f`` itself with a
            :class:`RuntimeWarning` (default) instead of raising.

    Returns:
        A function with the same inputs and outputs as ``f``.

    Raises:
        CompilerUnavailable: only with ``fallback=False``.
    """
    return compile_function_info(
        f, key_extra, directory=directory, flags=flags, fallback=fallback
    ).function


class FastCall:
    """Call a :class:`casadi.Function` through bound numpy buffers (no per-call allocation).

    The arrays in :attr:`args` and :attr:`results` are bound once to the
    function's buffer; column vectors are 1-D arrays ``(n,)`` and matrices are
    column-major ``(n, m)`` views. Either write into :attr:`args` and call
    :meth:`call`, or pass arrays to ``__call__`` which copies them in first.

    The returned arrays are the bound output buffers themselves: they are
    overwritten by the next call (copy them to keep a value).

    Sparse inputs/outputs are gathered/scattered from/to dense arrays (slower);
    dense ones are bound directly.

    Example::

        fc = FastCall(compile_function(f))
        tau, F = fc(q, x, xdot, ...)
    """

    def __init__(self, f: ca.Function):
        self.function = f  # the buffer refers into f: keep it alive as long as self
        self._buf, self._trigger = f.buffer()
        self.args: list[FloatArray] = []
        self.results: list[FloatArray] = []
        self._in_flat: list[FloatArray] = []
        self._out_flat: list[FloatArray] = []
        self._in_sparse: list[tuple[FloatArray, NDArray[np.intp]] | None] = []
        self._out_sparse: list[tuple[FloatArray, NDArray[np.intp]] | None] = []
        for i in range(f.n_in()):
            sp = f.sparsity_in(i)
            view, flat, sparse = self._alloc(sp)
            self._buf.set_arg(i, memoryview(flat))
            self.args.append(view)
            self._in_flat.append(flat)
            self._in_sparse.append(sparse)
        for i in range(f.n_out()):
            sp = f.sparsity_out(i)
            view, flat, sparse = self._alloc(sp)
            self._buf.set_res(i, memoryview(flat))
            self.results.append(view)
            self._out_flat.append(flat)
            self._out_sparse.append(sparse)
        self._any_sparse_in = any(s is not None for s in self._in_sparse)
        self._any_sparse_out = any(s is not None for s in self._out_sparse)
        self._results = tuple(self.results)
        self.n_in = f.n_in()

    @staticmethod
    def _alloc(
        sp: ca.Sparsity,
    ) -> tuple[FloatArray, FloatArray, tuple[FloatArray, NDArray[np.intp]] | None]:
        n, m = sp.size1(), sp.size2()
        nnz = max(sp.nnz(), 1)  # zero-size buffers cannot be bound
        if sp.is_dense():
            flat = np.zeros(max(n * m, 1))
            view = flat[: n * m] if m == 1 else flat.reshape((n, m), order="F")
            return view, flat, None
        flat = np.zeros(nnz)
        dense = np.zeros(n) if m == 1 else np.zeros((n, m), order="F")
        idx = np.asarray(sp.find(), dtype=np.intp)  # column-major linear indices of the nonzeros
        return dense, flat, (dense, idx)

    def call(self) -> tuple[FloatArray, ...]:
        """Evaluate with the values currently in :attr:`args`; returns :attr:`results`."""
        if self._any_sparse_in:
            self._gather()
        self._trigger()
        if self._any_sparse_out:
            self._scatter()
        return self._results

    def __call__(self, *arrays: ArrayLike | None) -> tuple[FloatArray, ...]:
        """Copy ``arrays`` into the bound inputs (``None`` keeps the previous value) and evaluate.

        Raises:
            ConfigError: wrong number of arguments (the message lists the input names).
        """
        if len(arrays) != self.n_in:
            names = ", ".join(self.function.name_in())
            raise ConfigError(
                f"{self.function.name()} takes {self.n_in} inputs ({names}), got {len(arrays)}"
            )
        for dst, a in zip(self.args, arrays, strict=True):
            if a is not None:
                dst[...] = a
        return self.call()

    def _gather(self) -> None:
        for flat, sparse in zip(self._in_flat, self._in_sparse, strict=True):
            if sparse is not None:
                dense, idx = sparse
                flat[: idx.size] = dense.ravel(order="F")[idx]

    def _scatter(self) -> None:
        for flat, sparse in zip(self._out_flat, self._out_sparse, strict=True):
            if sparse is not None:
                dense, idx = sparse
                d = dense.reshape(-1, order="F") if dense.ndim == 2 else dense
                d[:] = 0.0
                d[idx] = flat[: idx.size]
                if dense.ndim == 2:
                    dense[...] = d.reshape(dense.shape, order="F")

    def __repr__(self) -> str:
        return f"FastCall({self.function.name()!r}, n_in={self.function.n_in()}, n_out={self.function.n_out()})"
