"""A Dask sweep of 50 short episodes survives a killed worker with one record per episode.

The sweep goes through the code path ``reproduce`` uses
(:func:`ccrobot.report.tasks.sweep` → :func:`~ccrobot.report.tasks.dispatch` →
:class:`~ccrobot.report.tasks.DaskExecutor` → :class:`~ccrobot.report.manifest.RunSink`).
Mid-sweep one worker process is SIGKILLed while it runs an episode; its
nanny restarts it and the scheduler re-runs the lost task(s) (issue 8, section 3).

Measured on 2 busy cores: 17–36 s for 200 episodes of 0.02 s, the kill after
60 results, 201 executions (only the episode in flight ran twice), 200 records,
0 duplicates; the default suite runs 50 episodes (kill after 15) to save time. Before :class:`DaskExecutor` released collected futures, the same
kill re-ran all 33 episodes the dead worker had computed.
"""

from __future__ import annotations

import json
import os
import signal
import time
from collections import Counter
from pathlib import Path

import pytest

from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import load_run
from ccrobot.report.manifest import MANIFEST_NAME, Manifest
from ccrobot.report.tasks import DaskExecutor, execute_task, sweep

distributed = pytest.importorskip(
    "distributed", reason="dask[distributed] is not installed (pip install '.[dev]')"
)

N_EPISODES = 50
KILL_AFTER = 15
DURATION_S = 0.02


def _episodes() -> list:
    """Half NN impedance with sensor noise (the seed matters), half FL-PD over Kp."""
    cfgs = []
    for i in range(N_EPISODES):
        if i % 2:
            ov = {"seed": i, "sensors.position_noise_std": 1e-5}
            cfgs.append(load_scenario("nn_position", {"name": f"ep{i:03d}_nn", **ov}))
        else:
            ov = {"controller.kp": 100.0 + i}
            cfgs.append(load_scenario("pd", {"name": f"ep{i:03d}_pd", **ov}))
    return [c.with_overrides({"duration": DURATION_S, "metrics.eval_start": 0.0}) for c in cfgs]


def _counting(marks: Path):
    """``execute_task`` leaving ``<name>.<pid>.<n>.start`` / ``.done`` files (pickled by value)."""

    def run(task):
        import os as _os
        import uuid as _uuid

        tag = f"{task['name']}.{_os.getpid()}.{_uuid.uuid4().hex[:8]}"
        (marks / f"{tag}.start").touch()
        payload = execute_task(task)
        (marks / f"{tag}.done").touch()
        return payload

    return run


def _in_flight(marks: Path) -> dict[int, list[str]]:
    """pid → episodes started and not finished."""
    started = {p.name[: -len(".start")] for p in marks.glob("*.start")}
    done = {p.name[: -len(".done")] for p in marks.glob("*.done")}
    out: dict[int, list[str]] = {}
    for tag in started - done:
        name, pid, _ = tag.rsplit(".", 2)
        out.setdefault(int(pid), []).append(name)
    return out


@pytest.fixture
def cluster():
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as c:
        yield c


def test_sweep_with_a_killed_worker_has_one_record_per_episode(cluster, tmp_path):
    from distributed import Client

    cfgs = _episodes()
    names = [c.name for c in cfgs]
    assert len(set(names)) == N_EPISODES
    out = tmp_path / "sweep"
    marks = tmp_path / "marks"
    marks.mkdir()
    with Client(cluster.scheduler_address, set_as_default=False) as admin:
        worker_pids = set(admin.run(os.getpid).values())
    assert len(worker_pids) == 2

    received = Counter()
    killed: dict[str, object] = {}

    def on_result(payload, status):
        received[payload["name"]] += 1
        assert status == "written", (payload["name"], status, payload.get("error"))
        if killed or sum(received.values()) < KILL_AFTER:
            return
        busy = _in_flight(marks)
        for pid in sorted(worker_pids):
            if busy.get(pid):  # kill a worker while it runs an episode
                os.kill(pid, signal.SIGKILL)
                killed.update(
                    pid=pid, at=sum(received.values()), running=busy[pid], seen=set(received)
                )
                return

    t0 = time.perf_counter()
    s = sweep(
        out, cfgs, DaskExecutor(cluster.scheduler_address), fn=_counting(marks), on_result=on_result
    )
    wall = time.perf_counter() - t0

    assert killed, "no worker was caught running an episode"
    with pytest.raises(ProcessLookupError):
        os.kill(int(killed["pid"]), 0)  # really dead (the nanny reaped it)
    # exactly one result per episode reached the writer, one record each
    assert (s.n_runs, s.received, s.written, s.duplicates, s.failed) == (
        N_EPISODES,
        N_EPISODES,
        N_EPISODES,
        0,
        [],
    )
    assert set(received) == set(names) and set(received.values()) == {1}
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert sorted(manifest["runs"]) == sorted(names)
    visible = sorted(p.name for p in (out / "runs").iterdir() if not p.name.startswith("."))
    assert visible == sorted(names)
    m = Manifest.open(out, quick=False)
    for c in cfgs:
        e = m.runs[c.name]
        assert e["status"] == "complete", (c.name, e.get("error"))
        assert m.is_complete(c.name, c.config_hash(), "numpy"), c.name
    for name in names[:: N_EPISODES // 10]:  # spot-check contents
        r = load_run(out / "runs" / name)
        assert r.log["t"].size == round(DURATION_S * 1000)
        assert r.provenance["reproduce"]["execution_id"] == manifest["runs"][name]["execution_id"]
    # Dask re-executed the episode the killed worker was running
    starts = Counter(p.name.split(".")[0] for p in marks.glob("*.start"))
    assert set(starts) == set(names)
    rerun = sorted(n for n, k in starts.items() if k > 1)
    assert set(killed["running"]) <= set(rerun), (killed, rerun)
    # ... and nothing the client had already collected (collected futures are released;
    # before that fix every result the killed worker had computed was recomputed)
    assert not set(rerun) & killed["seen"], (set(rerun) & killed["seen"], killed["running"])
    pids = {e["worker"]["pid"] for e in manifest["runs"].values()}
    assert int(killed["pid"]) not in {
        e["worker"]["pid"] for n, e in manifest["runs"].items() if n in killed["running"]
    }
    print(
        f"\n{N_EPISODES} episodes in {wall:.1f} s; worker {killed['pid']} killed after "
        f"{killed['at']} results while running {killed['running']}; executions "
        f"{sum(starts.values())}, re-executed {rerun}; worker pids in records {len(pids)}; "
        f"records {len(manifest['runs'])}, duplicates {s.duplicates}"
    )
