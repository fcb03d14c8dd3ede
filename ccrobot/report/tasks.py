"""Runs as independent tasks: the worker function and the executors.

A task is a plain dict ``{"name", "values", "config_hash", "engine"}``
(``values`` = :attr:`ScenarioConfig.values`). :func:`execute_task` runs it
wherever it lands (this process, a local worker process, a Dask worker) and
**returns** the result as a payload dict — metrics, the log as a dict of
numpy arrays, provenance — so workers need no shared filesystem; only the
client writes files (:mod:`ccrobot.report.manifest`).

Executors share one method, ``run(fn, tasks) -> Iterator[payload]``, yielding
payloads as they complete:

* :class:`InlineExecutor` – this process (``--workers 1``);
* :class:`ProcessExecutor` – a ``ProcessPoolExecutor`` with the ``spawn``
  context (``--workers N``);
* :class:`DaskExecutor` – an existing Dask distributed cluster
  (``--scheduler ADDRESS``), the only network address ccrobot talks to.

An executor never raises for a failing task: the payload then has
``status = "failed"`` and the error text.

:func:`dispatch` is the client loop (executor → :class:`~ccrobot.report.manifest.RunSink`,
the one writer) that ``reproduce`` uses; :func:`sweep` runs any list of
scenarios the same way into ``out/runs/<name>`` without a report.
"""

from __future__ import annotations

import os
import socket
import time
import uuid
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ccrobot.errors import CcrobotError, ConfigError
from ccrobot.experiments.config import ScenarioConfig
from ccrobot.experiments.runner import RunResult
from ccrobot.report.manifest import Manifest, RunSink

Task = dict[str, Any]
Payload = dict[str, Any]


def _run_numpy(cfg: ScenarioConfig) -> RunResult:
    from ccrobot.experiments.runner import run_scenario

    return run_scenario(cfg, progress=False, check=True, log=True)


def _run_compiled(cfg: ScenarioConfig) -> RunResult:
    from ccrobot.experiments import run

    return run(cfg, "compiled", progress=False, check=True, log=True)


#: Simulation engines: name → function running one resolved scenario.
ENGINES: dict[str, Callable[[ScenarioConfig], RunResult]] = {
    "numpy": _run_numpy,
    "compiled": _run_compiled,
}

#: What each engine reports about compilation (printed with the wall time).
ENGINE_NOTES: dict[str, str] = {
    "numpy": "numpy engine, no compilation",
    "compiled": "compiled engine",
}


def check_engine(engine: str) -> None:
    """Raise :class:`ConfigError` unless ``engine`` is one of :data:`ENGINES`."""
    if engine not in ENGINES:
        raise ConfigError(f"engine {engine!r} is unknown; valid: {', '.join(sorted(ENGINES))}")


def run_config(cfg: ScenarioConfig, engine: str = "numpy") -> RunResult:
    """Run one scenario with ``engine`` (the single place reproduce calls the simulator)."""
    check_engine(engine)
    return ENGINES[engine](cfg)


def make_task(name: str, cfg: ScenarioConfig, engine: str = "numpy") -> Task:
    """The picklable task of one run."""
    check_engine(engine)
    return {
        "name": name,
        "values": dict(cfg.values),
        "config_hash": cfg.config_hash(),
        "engine": engine,
    }


def _base(task: Task) -> Payload:
    return {
        "name": task.get("name"),
        "config_hash": task.get("config_hash"),
        "engine": task.get("engine"),
        "execution_id": uuid.uuid4().hex,
        "worker": {"host": socket.gethostname(), "pid": os.getpid()},
    }


def failed_payload(task: Task, error: str) -> Payload:
    """Payload of a task that produced no result."""
    return {
        **_base(task),
        "status": "failed",
        "error": error,
        "metrics": None,
        "log": None,
        "provenance": None,
        "task_wall_s": None,
    }


def execute_task(task: Task) -> Payload:
    """Run one task and return its payload (the worker side; never raises).

    The worker recomputes the config hash (values + its own ccrobot version);
    a mismatch with the client's hash (different ccrobot versions) fails the
    task instead of producing a record under the wrong key.

    Returns:
        ``{"name", "config_hash", "engine", "execution_id", "worker", "status"
        ("complete" | "diverged" | "failed"), "error", "metrics", "log" (dict
        of numpy arrays), "provenance", "task_wall_s"}``.
    """
    t0 = time.perf_counter()
    try:
        cfg = ScenarioConfig(dict(task["values"]), source=f"reproduce task {task['name']}")
        cfg.validate()
        h = cfg.config_hash()
        if h != task["config_hash"]:
            from ccrobot._version import __version__

            return failed_payload(
                task,
                f"config hash on the worker ({h[:12]}, ccrobot {__version__}) differs from the client's "
                f"({str(task['config_hash'])[:12]}): install the same ccrobot version on the workers",
            )
        res = run_config(cfg, str(task["engine"]))
    except Exception as exc:  # a task never takes the whole set down; the client reports it
        return failed_payload(task, f"{type(exc).__name__}: {exc}")
    return {
        **_base(task),
        "status": "diverged" if res.diverged else "complete",
        "error": res.error,
        "metrics": res.metrics,
        "log": res.log,
        "provenance": res.provenance,
        "task_wall_s": time.perf_counter() - t0,
    }


class Executor(Protocol):
    """Runs tasks; yields payloads as they complete.

    ``open()`` acquires what the executor needs (e.g. the scheduler
    connection) so that failures show before anything is written;
    ``close()`` releases it. ``run`` opens on demand.
    """

    description: str

    def open(self) -> None: ...

    def close(self) -> None: ...

    def run(self, fn: Callable[[Task], Payload], tasks: Iterable[Task]) -> Iterator[Payload]: ...


class _NoResources:
    def open(self) -> None:
        pass

    def close(self) -> None:
        pass


class InlineExecutor(_NoResources):
    """Runs every task in this process, in order."""

    description = "in-process (1 worker)"

    def run(self, fn: Callable[[Task], Payload], tasks: Iterable[Task]) -> Iterator[Payload]:
        for t in tasks:
            try:
                yield fn(t)
            except Exception as exc:
                yield failed_payload(t, f"{type(exc).__name__}: {exc}")


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: on Linux, get SIGTERM when the client process dies.

    Without it a killed client leaves its workers blocked on a full result
    pipe forever.
    """
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
        if os.getppid() != parent_pid:  # the parent died before prctl took effect
            os._exit(1)
    except (OSError, AttributeError):
        pass


class ProcessExecutor(_NoResources):
    """Local worker processes (``concurrent.futures``, ``spawn`` context).

    Args:
        workers: Number of processes (>= 1).
    """

    def __init__(self, workers: int):
        if not isinstance(workers, int) or workers < 1:
            raise ConfigError(f"--workers must be an integer >= 1; got {workers!r}")
        self.workers = workers
        self.description = f"{workers} local processes"

    def run(self, fn: Callable[[Task], Payload], tasks: Iterable[Task]) -> Iterator[Payload]:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        tasks = list(tasks)
        if not tasks:
            return
        pool = ProcessPoolExecutor(
            max_workers=min(self.workers, len(tasks)),
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_die_with_parent,
            initargs=(os.getpid(),),
        )
        clean = False
        try:
            futures = {pool.submit(fn, t): t for t in tasks}
            for fut in as_completed(futures):
                try:
                    yield fut.result()
                except Exception as exc:  # e.g. BrokenProcessPool: a worker died
                    yield failed_payload(futures[fut], f"{type(exc).__name__}: {exc}")
            clean = True
        finally:
            pool.shutdown(wait=clean, cancel_futures=True)


class DaskExecutor:
    """Tasks on an existing Dask distributed cluster.

    Every task is submitted with ``pure=False`` and a unique key, so a task
    submitted twice really runs twice; deduplication is the client's job
    (:class:`ccrobot.report.manifest.RunSink`), which also covers Dask's own
    re-execution after a lost worker.

    Args:
        address: Scheduler address, e.g. ``tcp://127.0.0.1:8786``.
        timeout_s: Connection timeout [s].
    """

    def __init__(self, address: str, timeout_s: float = 20.0):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ConfigError(
                "--scheduler needs Dask distributed: pip install 'ccrobot[distributed]'"
            ) from None
        if not isinstance(address, str) or not address.strip():
            raise ConfigError(
                f"--scheduler needs an address such as tcp://127.0.0.1:8786; got {address!r}"
            )
        self.address = address.strip()
        self.timeout_s = timeout_s
        self.description = f"Dask cluster at {self.address}"
        self._client: Any = None

    def open(self) -> None:
        """Connect to the scheduler (idempotent)."""
        if self._client is not None:
            return
        from distributed import Client

        try:
            self._client = Client(
                self.address, timeout=f"{self.timeout_s:g}s", set_as_default=False
            )
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerUnavailable(
                f"cannot connect to the Dask scheduler at {self.address}: {exc}"
            ) from None

    def close(self) -> None:
        if self._client is not None:
            client, self._client = self._client, None
            client.close()

    def run(self, fn: Callable[[Task], Payload], tasks: Iterable[Task]) -> Iterator[Payload]:
        from distributed import as_completed

        tasks = list(tasks)
        if not tasks:
            return
        self.open()
        client = self._client
        futures: dict[Any, Task] = {}
        try:
            for t in tasks:
                key = f"ccrobot-run-{t['name']}-{str(t['config_hash'])[:12]}-{uuid.uuid4().hex[:8]}"
                futures[client.submit(fn, t, key=key, pure=False)] = t
            for fut in as_completed(list(futures), loop=client.loop):
                task = futures.pop(fut)
                try:
                    payload = fut.result()
                except (
                    Exception
                ) as exc:  # worker-side import error, lost worker beyond retries, ...
                    payload = failed_payload(task, f"{type(exc).__name__}: {exc}")
                # Release the collected result: otherwise it stays in the workers'
                # memory until the end, and a lost worker makes the scheduler
                # recompute every result it held that the client still refers to.
                fut.release()
                del fut
                yield payload
        finally:
            client.cancel(list(futures))  # the ones not collected (an abandoned iteration)


class SchedulerUnavailable(CcrobotError, ConnectionError):
    """The Dask scheduler given with ``--scheduler`` cannot be reached (exit code 2)."""


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor for ``--workers N`` / ``--scheduler ADDRESS``.

    ``workers`` defaults to ``os.cpu_count()``; ``workers = 1`` runs in this
    process. ``scheduler`` and ``workers`` are exclusive.
    """
    if scheduler is not None:
        if workers is not None:
            raise ConfigError(
                "--workers and --scheduler are exclusive (the cluster decides the workers)"
            )
        return DaskExecutor(scheduler)
    n = (os.cpu_count() or 1) if workers is None else workers
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ConfigError(f"--workers must be an integer >= 1; got {workers!r}")
    return InlineExecutor() if n == 1 else ProcessExecutor(n)


# ----------------------------------------------------------------------------- the client loop
def dispatch(
    executor: Executor,
    tasks: Iterable[Task],
    sink: RunSink,
    *,
    fn: Callable[[Task], Payload] = execute_task,
    on_result: Callable[[Payload, str], None] | None = None,
) -> None:
    """Execute ``tasks`` on ``executor`` and hand every payload to ``sink``.

    The sink is the only writer and keeps one record per ``(run name, config
    hash)``: a payload of a task executed twice (Dask re-running it after a
    lost worker, or a task submitted twice) is counted as a duplicate and
    dropped. ``on_result(payload, status)`` is called after each payload
    (status as returned by :meth:`RunSink.accept`), e.g. for a progress bar.
    """
    for payload in executor.run(fn, tasks):
        status = sink.accept(payload)
        if on_result is not None:
            on_result(payload, status)


@dataclass
class SweepSummary:
    """What one :func:`sweep` call did (counters as in :class:`RunSink`)."""

    out: Path
    n_runs: int
    resumed: int
    received: int
    written: int
    duplicates: int
    failed: list[str]
    wall_time_s: float


def sweep(
    out: str | Path,
    configs: Iterable[ScenarioConfig],
    executor: Executor,
    *,
    engine: str = "numpy",
    force: bool = False,
    fn: Callable[[Task], Payload] = execute_task,
    on_result: Callable[[Payload, str], None] | None = None,
) -> SweepSummary:
    """Run independent scenarios as tasks into ``out/runs/<config name>`` (no report).

    The same machinery as ``reproduce``: one writer, one record per run,
    ``manifest.json`` replaced after each, resume of verified runs (``force``
    recomputes), the directory locked while written. The executor is opened
    before anything is written and closed at the end.

    Raises:
        ConfigError: two configs share a name, or a name is not a file name.
        OutputError: ``out`` is unusable or locked by another session.
    """
    t0 = time.perf_counter()
    configs = list(configs)
    by_name: dict[str, ScenarioConfig] = {}
    for c in configs:
        if not c.name or any(ch in c.name for ch in "/\\") or c.name.startswith("."):
            raise ConfigError(
                f"sweep: run name {c.name!r} must be a file name (no '/', no leading '.')"
            )
        if c.name in by_name:
            raise ConfigError(f"sweep: duplicate run name {c.name!r}")
        by_name[c.name] = c
    check_engine(engine)
    manifest = Manifest.open(out, quick=False)
    todo = [
        c for c in configs if force or not manifest.is_complete(c.name, c.config_hash(), engine)
    ]
    if todo:
        executor.open()
    try:
        manifest.lock()
        try:
            manifest.remove_stale_temporaries()
            session: dict[str, Any] = {
                "started_unix": time.time(),
                "executor": executor.description,
                "engine": engine,
                "force": force,
                "planned": [c.name for c in todo],
                "resumed": len(configs) - len(todo),
            }
            manifest.data["sessions"].append(session)
            manifest.save()
            sink = RunSink(manifest, by_name)
            tasks = [make_task(c.name, c, engine) for c in todo]
            dispatch(executor, tasks, sink, fn=fn, on_result=on_result)
            sink.check_intact()
            failed = sorted(
                c.name for c in todo if manifest.runs.get(c.name, {}).get("status") == "failed"
            )
            session.update(
                {
                    "finished_unix": time.time(),
                    "executed": sink.received,
                    "written": sink.written,
                    "duplicates": sink.duplicates,
                    "failed": failed,
                }
            )
            manifest.save()
        finally:
            manifest.unlock()
    finally:
        executor.close()
    return SweepSummary(
        out=Path(out),
        n_runs=len(configs),
        resumed=len(configs) - len(todo),
        received=sink.received,
        written=sink.written,
        duplicates=sink.duplicates,
        failed=failed,
        wall_time_s=time.perf_counter() - t0,
    )
