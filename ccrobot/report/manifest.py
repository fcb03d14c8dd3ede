"""The output directory of ``ccrobot reproduce``: manifest, resume, one record per run.

``DIR/manifest.json`` identifies a reproduce directory and records, per run,
its config hash (which includes the ccrobot version), status and the SHA-256
of its files::

    {"tool": "ccrobot reproduce", "format_version": 1, "ccrobot_version": "0.1.0",
     "created_unix": ..., "updated_unix": ..., "quick": false,
     "runs": {"fig2_pd": {"scenario": "pd", "config_hash": "…", "engine": "numpy",
                          "status": "complete" | "diverged" | "failed", "error": null,
                          "files": {"config.toml": "<sha256>", ...},
                          "completed_unix": ..., "task_wall_s": ..., "worker": {...},
                          "execution_id": "…"}},
     "outputs": {"report.html": "<sha256>", ...}, "sessions": [...]}

Rules:

* a non-empty directory without a reproduce manifest is refused
  (:class:`~ccrobot.errors.OutputError`, exit code 2) before anything is written;
* a run is resumed (skipped) when its manifest entry has the same config hash
  and engine, a result status, ``runs/<name>/COMPLETE`` holds the hash and
  every recorded file still has its SHA-256;
* the manifest is replaced atomically (temporary file + ``os.replace``) after
  every completed run, so a kill loses at most the runs in flight;
* :class:`RunSink` writes each ``(run name, config hash)`` at most once per
  session: a duplicate payload (a task executed twice) is counted and dropped;
* an OS-level failure (disk full, read-only or special file system, the
  directory or a completed run removed while the session runs) is an
  :class:`~ccrobot.errors.OutputError` naming the path and what to do; the
  runs completed before it stay recorded, the one being written leaves
  nothing behind, and a removed directory is never re-created.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import time
import uuid
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ccrobot.errors import OutputError
from ccrobot.experiments.config import ScenarioConfig
from ccrobot.experiments.runner import (
    RunResult,
    _clean,
    _json_default,
    probe_writable,
    write_run,
)

MANIFEST_NAME = "manifest.json"
#: Lock file held (``flock``) while a reproduce session writes the directory.
LOCK_NAME = ".reproduce.lock"
TOOL = "ccrobot reproduce"
FORMAT_VERSION = 1
RUN_FILES = ("config.toml", "log.npz", "metrics.json", "provenance.json", "COMPLETE")
#: Statuses that mean "a result exists" (a diverged run is a result: claims judge it).
RESULT_STATUSES = ("complete", "diverged")


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary sibling and ``os.replace`` (mode 0666 & ~umask).

    Raises:
        OutputError: the file cannot be written (disk full, read-only, ...); ``path``
            is then unchanged and no temporary file is left.
    """
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:12]}.tmp"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise OutputError.from_os_error(path, exc, "write", "--out") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OutputError.from_os_error(path, exc, "write", "--out") from None
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


class Manifest:
    """The manifest of one output directory (see the module docstring)."""

    def __init__(self, out: Path, data: dict[str, Any]):
        self.out = out
        self.data = data

    @property
    def path(self) -> Path:
        return self.out / MANIFEST_NAME

    @property
    def runs(self) -> dict[str, dict[str, Any]]:
        return self.data["runs"]

    @classmethod
    def open(cls, out: str | Path, quick: bool) -> Manifest:
        """Read ``out/manifest.json`` or start a new manifest; writes nothing.

        Raises:
            OutputError: ``out`` is a file, not writable, non-empty without a
                reproduce manifest, or its manifest is unreadable.
        """
        from ccrobot._version import __version__

        out = Path(out)
        now = time.time()
        fresh = {
            "tool": TOOL,
            "format_version": FORMAT_VERSION,
            "ccrobot_version": __version__,
            "created_unix": now,
            "updated_unix": now,
            "quick": bool(quick),
            "runs": {},
            "outputs": {},
            "sessions": [],
        }
        try:
            if out.exists() and not out.is_dir():
                raise OutputError(f"{out}: exists and is not a directory; choose another --out")
            probe_writable(out)
            if not out.exists() or not any(p.name != LOCK_NAME for p in out.iterdir()):
                return cls(out, fresh)
        except OSError as exc:
            if isinstance(exc, OutputError):
                raise
            raise OutputError.from_os_error(out, exc, "read the directory", "--out") from None
        mpath = out / MANIFEST_NAME
        if not mpath.is_file():
            raise OutputError(
                f"{out}: directory is not empty and has no {MANIFEST_NAME} from ccrobot reproduce; "
                "refusing to write into it (choose an empty or new --out)"
            )
        try:
            data = json.loads(mpath.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise OutputError(
                f"{mpath}: unreadable manifest ({exc}); refusing to write into {out}"
            ) from None
        if (
            not isinstance(data, dict)
            or data.get("tool") != TOOL
            or not isinstance(data.get("runs"), dict)
        ):
            raise OutputError(
                f"{mpath}: not a ccrobot reproduce manifest; refusing to write into {out}"
            )
        if data.get("format_version") != FORMAT_VERSION:
            raise OutputError(
                f"{mpath}: manifest format {data.get('format_version')!r} is not {FORMAT_VERSION}; use a new --out"
            )
        data.setdefault("outputs", {})
        data.setdefault("sessions", [])
        data["ccrobot_version"] = __version__
        data["quick"] = bool(quick)
        return cls(out, data)

    def lock(self) -> None:
        """Take the directory's exclusive lock (released when the process exits).

        Raises:
            OutputError: another ``ccrobot reproduce`` is writing this directory.
        """
        try:
            import fcntl
        except ImportError:  # pragma: no cover - no flock (Windows): no protection
            return
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            f = open(self.out / LOCK_NAME, "a+")  # noqa: SIM115 - held for the session
            st = os.stat(self.out)
        except OSError as exc:
            raise OutputError.from_os_error(self.out, exc, "write the directory", "--out") from None
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            raise OutputError(
                f"{self.out}: another ccrobot reproduce is writing this directory"
            ) from None
        self._lock = f
        self._identity = (st.st_dev, st.st_ino)

    def unlock(self) -> None:
        f = getattr(self, "_lock", None)
        if f is not None:
            self._lock = None
            f.close()

    def remove_stale_temporaries(self) -> None:
        """Delete half-written run directories left by a killed session (``runs/.<name>.*``)."""
        import shutil

        runs = self.out / "runs"
        try:
            stale = [p for p in runs.iterdir() if p.name.startswith(".") and p.is_dir()]
        except OSError:  # no runs/ yet (or unreadable: writing it will say so)
            return
        for p in stale:
            shutil.rmtree(p, ignore_errors=True)

    def check_present(self, written: Iterable[str] = ()) -> None:
        """Refuse to go on when the directory, or a run written this session, was removed.

        The directory must still be the one :meth:`lock` opened (same device and
        inode): a removed (or replaced) output directory is never re-created.

        Raises:
            OutputError: naming the removed path and what to do.
        """
        ident = getattr(self, "_identity", None)
        try:
            st = os.stat(self.out)
            gone = not stat.S_ISDIR(st.st_mode) or (
                ident is not None and (st.st_dev, st.st_ino) != ident
            )
        except OSError:
            gone = True
        if gone:
            raise OutputError(
                f"{self.out}: removed while ccrobot was writing it; nothing more was written "
                "(run the command again to start over)"
            )
        for name in written:
            d = self.run_dir(name)
            if not (d / "COMPLETE").is_file():
                raise OutputError(
                    f"{d}: removed while ccrobot was writing {self.out}; run the command again "
                    "with the same --out to recompute it (the other completed runs are kept)"
                )

    def save(self) -> None:
        """Replace ``manifest.json`` atomically (after :meth:`check_present`)."""
        self.check_present()
        self.data["updated_unix"] = time.time()
        text = (
            json.dumps(_clean(self.data), indent=2, sort_keys=False, default=_json_default) + "\n"
        )
        atomic_write_text(self.path, text)

    def run_dir(self, name: str) -> Path:
        return self.out / "runs" / name

    def is_complete(self, name: str, config_hash: str, engine: str) -> bool:
        """Whether run ``name`` has a verified result for ``config_hash`` and ``engine``."""
        e = self.runs.get(name)
        if (
            not e
            or e.get("config_hash") != config_hash
            or e.get("engine") != engine
            or e.get("status") not in RESULT_STATUSES
        ):
            return False
        d = self.run_dir(name)
        try:
            if (d / "COMPLETE").read_text().strip() != config_hash:
                return False
            files = e.get("files") or {}
            if set(files) != set(RUN_FILES):
                return False
            return all(sha256_file(d / f) == h for f, h in files.items())
        except OSError:
            return False

    def record_run(self, name: str, entry: dict[str, Any]) -> None:
        self.runs[name] = entry

    def record_outputs(self, files: list[Path]) -> None:
        self.data["outputs"] = {str(p.relative_to(self.out)): sha256_file(p) for p in sorted(files)}


@dataclass
class RunSink:
    """Client side: turns payloads into run directories and manifest entries.

    Attributes:
        manifest: The directory's manifest (saved after every record).
        configs: Run name → the client's resolved config (the record's config).
        scenarios: Run name → shipped scenario (recorded in the manifest).
        written / duplicates / failed: Counters of this session.
    """

    manifest: Manifest
    configs: dict[str, ScenarioConfig]
    scenarios: dict[str, str] = field(default_factory=dict)
    written: int = 0
    duplicates: int = 0
    failed: int = 0
    received: int = 0
    _done: set[tuple[str, str]] = field(default_factory=set)

    def check_intact(self) -> None:
        """:meth:`Manifest.check_present` for the directory and the runs written this session."""
        self.manifest.check_present(name for name, _ in sorted(self._done))

    def accept(self, payload: dict[str, Any]) -> str:
        """Record one payload; returns ``"written"``, ``"failed"``, ``"duplicate"`` or ``"unknown"``.

        A payload whose ``(name, config_hash)`` was already recorded in this
        session is a duplicate (a re-executed task) and changes nothing; a
        failure never overwrites a result.

        Raises:
            OutputError: the directory or a run written before was removed, or
                the run cannot be written (nothing of it is left behind).
        """
        self.check_intact()
        self.received += 1
        name, h = str(payload.get("name")), str(payload.get("config_hash"))
        cfg = self.configs.get(name)
        if cfg is None or cfg.config_hash() != h:
            return "unknown"
        key = (name, h)
        if key in self._done:
            self.duplicates += 1
            return "duplicate"
        status = payload.get("status")
        entry: dict[str, Any] = {
            "scenario": self.scenarios.get(name),
            "config_hash": h,
            "engine": payload.get("engine"),
            "status": status,
            "error": payload.get("error"),
            "completed_unix": time.time(),
            "task_wall_s": payload.get("task_wall_s"),
            "worker": payload.get("worker"),
            "execution_id": payload.get("execution_id"),
        }
        if status not in RESULT_STATUSES:
            self.failed += 1
            entry["files"] = {}
            self.manifest.record_run(name, entry)
            self.manifest.save()
            return "failed"
        prov = dict(payload.get("provenance") or {})
        prov["reproduce"] = {
            "worker": payload.get("worker"),
            "execution_id": payload.get("execution_id"),
            "engine": payload.get("engine"),
        }
        result = RunResult(cfg, payload["log"], payload["metrics"], prov, payload.get("error"))
        d = write_run(result, self.manifest.run_dir(name), force=True)
        entry["files"] = {f: sha256_file(d / f) for f in RUN_FILES}
        self.manifest.record_run(name, entry)
        self.manifest.save()
        self._done.add(key)
        self.written += 1
        return "written"
