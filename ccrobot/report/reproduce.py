"""``reproduce``: run the paper's experiment set and write the report.

Steps: open (or refuse) the output directory's manifest → resolve the run set
→ skip runs with verified results (resume) → execute the rest as independent
tasks (local processes or a Dask cluster), writing each returned result once
and the manifest after each → claims, figures, ``report.html``,
``report.md``, ``claims.json``.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ccrobot.report.claims import evaluate_claims, validate_claims
from ccrobot.report.document import SessionInfo, build_document
from ccrobot.report.html import to_html, to_markdown
from ccrobot.report.manifest import (
    Manifest,
    RunSink,
    atomic_write_bytes,
    atomic_write_text,
    sha256_file,
)
from ccrobot.report.results import Results
from ccrobot.report.runset import (
    RunSpec,
    check_unique,
    durations_for,
    estimated_cost,
    paper_run_set,
)
from ccrobot.report.tasks import (
    ENGINE_NOTES,
    Executor,
    check_engine,
    dispatch,
    execute_task,
    make_executor,
    make_task,
)

#: Runs whose animation is linked from the report (when ccrobot.viz.animate exists).
ANIMATED = ("fig2_pd", "fig3_nn_position", "fig4_nn_force", "free_to_contact")


@dataclass
class ReproduceSummary:
    """What one ``reproduce`` call did.

    Attributes:
        out: Output directory.
        n_runs: Runs in the set.
        executed: Task results received this session (a duplicate execution counts).
        written: Run records written this session.
        resumed: Runs skipped because their verified result was already there.
        duplicates: Results dropped because their run was already recorded.
        failed: Runs whose task failed (no result).
        diverged: Runs that diverged (a result; claims judge it).
        wall_time_s: Total wall time of the call [s].
        runs_wall_s: Wall time of the run phase [s].
        engine_note: e.g. "numpy engine, no compilation".
        executor: Description of the executor.
        claims: The claims.json entries.
        files: Report files written (or kept).
        report_kept: Nothing was computed and the runs, the code and so the claims are
            those the written report was made of (:func:`report_key`): it was kept as is.
    """

    out: Path
    n_runs: int
    executed: int
    written: int
    resumed: int
    duplicates: int
    failed: list[str]
    diverged: list[str]
    wall_time_s: float
    runs_wall_s: float
    engine_note: str
    executor: str
    claims: list[dict[str, Any]] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    report_kept: bool = False


def _engine_note(out: Path, engine: str, computed: list[str]) -> str:
    """What the engine did about compilation in this session (warm or cold caches)."""
    note = ENGINE_NOTES.get(engine, engine)
    if engine != "compiled" or not computed:
        return note
    statuses: list[str] = []
    compile_s = 0.0
    fallbacks = 0
    for name in computed:
        try:
            prov = json.loads((out / "runs" / name / "provenance.json").read_text())
        except (OSError, ValueError):
            continue
        eng = prov.get("engine") or {}
        if eng.get("name") != "compiled":
            fallbacks += 1
            continue
        cache = eng.get("cache")
        statuses.append(
            "hit"
            if all(c == "hit" for c in (cache if isinstance(cache, list) else [cache]))
            else "cold"
        )
        compile_s += float(eng.get("compile_s") or 0.0)
    cold = sum(1 for st in statuses if st != "hit")
    text = f"{note}, compile caches {'warm' if cold == 0 else f'cold for {cold} run(s), {compile_s:.1f} s compiling'}"
    if fallbacks:
        text += f"; {fallbacks} run(s) on the numpy engine (unsupported features)"
    return text


def _animations(out: Path, R: Results) -> tuple[dict[str, str], str | None]:
    try:
        from ccrobot.viz.animate import write_html
    except ImportError:
        return (
            {},
            "Animations: ccrobot.viz.animate is not available in this build (ccrobot animate RUN_DIR --html FILE makes one later).",
        )
    links: dict[str, str] = {}
    errors = []
    for name in ANIMATED:
        o = R[name]
        if o is None or o.metrics is None:
            continue
        target = out / "animations" / f"{name}.html"
        try:
            if (
                not target.is_file()
                or target.stat().st_mtime < (o.directory / "COMPLETE").stat().st_mtime
            ):
                target.parent.mkdir(parents=True, exist_ok=True)
                write_html(o.directory, target)
            links[name] = f"animations/{name}.html"
        except Exception as exc:  # another module's failure is reported, not fatal
            errors.append(f"{name}: {type(exc).__name__}: {exc}")
    return links, ("Animation errors: " + "; ".join(errors)) if errors else None


def reproduce(
    out: str | Path = "results",
    *,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    progress: bool = True,
    engine: str | None = None,
    specs: list[RunSpec] | None = None,
    executor: Executor | None = None,
) -> ReproduceSummary:
    """Run the paper's experiment set into ``out`` and write the report.

    Args:
        out: Output directory (created; an existing one must be empty or a reproduce directory).
        quick: The reduced test set (:data:`ccrobot.report.runset.QUICK`).
        workers: Local processes (default ``os.cpu_count()``; 1 = this process).
        scheduler: Address of an existing Dask scheduler (exclusive with ``workers``).
        force: Recompute every run, even with a verified result.
        progress: tqdm bar over runs on stderr.
        engine: Simulation engine (:data:`ccrobot.report.tasks.ENGINES`); default
            ``compiled`` when a C compiler is available, else ``numpy``.
        specs: Run set to use instead of :func:`paper_run_set` (tests, subsets).
        executor: Executor to use instead of the one ``workers``/``scheduler`` select.

    Raises:
        OutputError: ``out`` is unusable (non-empty without a manifest, a file, not writable).
        ConfigError: invalid options or run set.
        SchedulerUnavailable: the Dask scheduler cannot be reached.
    """
    t_start = time.perf_counter()
    out = Path(out)
    manifest = Manifest.open(out, quick)  # refuses before anything is written
    if engine is None:
        from ccrobot.experiments import default_engine

        engine = default_engine()
    check_engine(engine)
    specs = list(specs) if specs is not None else paper_run_set(quick)
    check_unique(specs)
    configs = {s.name: s.config() for s in specs}
    ex = executor if executor is not None else make_executor(workers, scheduler)

    todo = [
        s
        for s in specs
        if force or not manifest.is_complete(s.name, configs[s.name].config_hash(), engine)
    ]
    todo.sort(key=lambda s: estimated_cost(s, configs[s.name]), reverse=True)
    resumed = len(specs) - len(todo)
    plan = _Plan(
        out, manifest, specs, configs, todo, resumed, ex, engine, force, progress, quick, t_start
    )
    if todo:
        ex.open()  # e.g. connect to the scheduler before anything is written
    try:
        manifest.lock()
        try:
            return _write_session(plan)
        finally:
            manifest.unlock()
    finally:
        ex.close()


@dataclass
class _Plan:
    out: Path
    manifest: Manifest
    specs: list[RunSpec]
    configs: dict[str, Any]
    todo: list[RunSpec]
    resumed: int
    ex: Executor
    engine: str
    force: bool
    progress: bool
    quick: bool
    t_start: float


def _write_report(
    plan: _Plan,
    R: Results,
    claims: list[dict[str, Any]],
    engine_note: str,
    runs_wall: float,
    executed: int,
    d: Any,
) -> list[Path]:
    """Animations, figures, claims.json, report.md and report.html; returns the files written."""
    from ccrobot._version import __version__
    from ccrobot.experiments.runner import _git_hash

    out, manifest, specs, quick = plan.out, plan.manifest, plan.specs, plan.quick
    links, anim_note = _animations(out, R)
    info = SessionInfo(
        quick=quick,
        executor=plan.ex.description,
        engine=plan.engine,
        engine_note=engine_note,
        runs_wall_s=runs_wall,
        executed=executed,
        resumed=plan.resumed,
        ccrobot_version=__version__,
        git=_git_hash(),
        animations=links,
        animation_note=anim_note,
        earlier_sessions=list(manifest.data["sessions"][:-1]),
    )
    doc = build_document(specs, R, claims, info, d.section2_instances, d.workspace_grid)

    files: list[Path] = []
    for fig in doc.figures():
        p = out / "figures" / f"{fig.name}.png"
        atomic_write_bytes(p, fig.png)
        files.append(p)
    for name, text in (
        ("claims.json", json.dumps(claims, indent=2) + "\n"),
        ("report.md", to_markdown(doc)),
        ("report.html", to_html(doc)),
    ):
        p = out / name
        atomic_write_text(p, text)
        files.append(p)
    for rel in links.values():
        files.append(out / rel)

    return files


def _outputs_intact(manifest: Manifest) -> bool:
    """Every recorded report file is present with its recorded SHA-256."""
    outputs = manifest.data.get("outputs") or {}
    try:
        return bool(outputs) and all(
            sha256_file(manifest.out / rel) == h for rel, h in outputs.items()
        )
    except OSError:
        return False


def report_key(
    specs: list[RunSpec],
    runs: dict[str, dict[str, Any]],
    quick: bool,
    engine: str,
    source: Path | None = None,
) -> str:
    """What the report is made of: the set's runs (name, config hash, status, recorded files),
    the set kind, the engine and the code (every ``.py`` file under ``source``, default the
    ccrobot package), as one SHA-256. A resume that computes nothing and finds the key
    unchanged keeps the report."""
    import hashlib

    import ccrobot

    root = Path(ccrobot.__file__).parent if source is None else Path(source)
    h = hashlib.sha256()
    h.update(json.dumps([quick, engine], sort_keys=True).encode())
    for s in specs:
        e = runs.get(s.name) or {}
        h.update(
            json.dumps(
                [s.name, e.get("config_hash"), e.get("status"), e.get("files")], sort_keys=True
            ).encode()
        )
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def _write_session(plan: _Plan) -> ReproduceSummary:
    """The part of :func:`reproduce` that writes (executor open, directory locked)."""
    out, manifest, specs, configs, todo, ex, engine = (
        plan.out,
        plan.manifest,
        plan.specs,
        plan.configs,
        plan.todo,
        plan.ex,
        plan.engine,
    )
    resumed, force, progress, quick, t_start = (
        plan.resumed,
        plan.force,
        plan.progress,
        plan.quick,
        plan.t_start,
    )
    d = durations_for(quick)
    manifest.remove_stale_temporaries()
    session: dict[str, Any] = {
        "started_unix": time.time(),
        "executor": ex.description,
        "engine": engine,
        "force": force,
        "planned": [s.name for s in todo],
        "resumed": resumed,
    }
    manifest.data["sessions"].append(session)
    manifest.save()

    sink = RunSink(manifest, configs, {s.name: s.scenario for s in specs})
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=len(specs),
            initial=resumed,
            desc="reproduce",
            unit="run",
            file=sys.stderr,
            mininterval=0.5,
        )
    t_runs = time.perf_counter()

    def on_result(payload: dict[str, Any], status: str) -> None:
        if bar is not None and status in ("written", "failed"):
            bar.set_postfix_str(f"{payload.get('name')}: {payload.get('status')}", refresh=False)
            bar.update(1)

    try:
        dispatch(
            ex,
            [make_task(s.name, configs[s.name], engine) for s in todo],
            sink,
            fn=execute_task,
            on_result=on_result,
        )
    finally:
        if bar is not None:
            bar.close()
    runs_wall = time.perf_counter() - t_runs
    sink.check_intact()  # a run removed meanwhile is an error, not a "missing" result

    R = Results.from_directory(out, specs, configs, manifest.runs)
    engine_note = _engine_note(out, engine, [s.name for s in todo])
    claims = evaluate_claims(R)
    validate_claims(claims)
    key = report_key(specs, manifest.runs, quick, engine)
    if sink.received == 0 and manifest.data.get("report_key") == key and _outputs_intact(manifest):
        # nothing computed, the same runs, code and claims: the written report stands
        files = [out / rel for rel in manifest.data["outputs"]]
        report_kept = True
    else:
        files = _write_report(plan, R, claims, engine_note, runs_wall, sink.received, d)
        manifest.data["report_key"] = key
        report_kept = False

    wall = time.perf_counter() - t_start
    wall = time.perf_counter() - t_start
    failed = sorted(o.spec.name for o in R.outcomes.values() if o.status in ("failed", "missing"))
    diverged = sorted(o.spec.name for o in R.outcomes.values() if o.status == "diverged")
    session.update(
        {
            "finished_unix": time.time(),
            "executed": sink.received,
            "written": sink.written,
            "duplicates": sink.duplicates,
            "failed": failed,
            "runs_wall_s": runs_wall,
            "wall_time_s": wall,
        }
    )
    manifest.record_outputs(files)
    manifest.save()
    return ReproduceSummary(
        out=out,
        n_runs=len(specs),
        executed=sink.received,
        written=sink.written,
        resumed=resumed,
        duplicates=sink.duplicates,
        failed=failed,
        diverged=diverged,
        wall_time_s=wall,
        runs_wall_s=runs_wall,
        engine_note=engine_note,
        executor=ex.description,
        claims=claims,
        files=files,
        report_kept=report_kept,
    )
