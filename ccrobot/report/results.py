"""Read-only view of a reproduce directory's runs for claims and figures."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ccrobot.experiments.config import ScenarioConfig
from ccrobot.report.runset import RunSpec


@dataclass
class RunOutcome:
    """One run of the set as found on disk.

    Attributes:
        spec: The run's specification.
        config: Its resolved config.
        status: ``complete``, ``diverged``, ``failed`` or ``missing``.
        metrics: ``metrics.json`` (``None`` without a result).
        error: Divergence or failure message.
        directory: ``runs/<name>``.
    """

    spec: RunSpec
    config: ScenarioConfig
    status: str
    metrics: dict[str, Any] | None
    error: str | None
    directory: Path

    @property
    def ok(self) -> bool:
        """A result exists and did not diverge."""
        return self.status == "complete" and self.metrics is not None

    def metric(self, key: str) -> float | None:
        """A numeric metric of a non-diverged run, else ``None``."""
        if not self.ok:
            return None
        v = self.metrics.get(key) if self.metrics else None
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


@dataclass
class Results:
    """All runs of the set, with lazily loaded logs."""

    outcomes: dict[str, RunOutcome]
    _logs: dict[str, dict[str, np.ndarray] | None] = field(default_factory=dict)

    def __getitem__(self, name: str) -> RunOutcome | None:
        return self.outcomes.get(name)

    def group(self, group: str) -> list[RunOutcome]:
        return [o for o in self.outcomes.values() if o.spec.group == group]

    def metric(self, name: str, key: str) -> float | None:
        o = self.outcomes.get(name)
        return o.metric(key) if o is not None else None

    def log(self, name: str) -> dict[str, np.ndarray] | None:
        """The log of a run with a result (diverged runs included), else ``None``."""
        if name not in self._logs:
            o = self.outcomes.get(name)
            if o is None or o.metrics is None:
                self._logs[name] = None
            else:
                with np.load(o.directory / "log.npz", allow_pickle=False) as z:
                    self._logs[name] = {k: z[k] for k in z.files}
        return self._logs[name]

    @classmethod
    def from_directory(
        cls,
        out: Path,
        specs: list[RunSpec],
        configs: dict[str, ScenarioConfig],
        manifest_runs: dict[str, dict[str, Any]],
    ) -> Results:
        outcomes: dict[str, RunOutcome] = {}
        for s in specs:
            cfg = configs[s.name]
            e = manifest_runs.get(s.name) or {}
            d = out / "runs" / s.name
            status = "missing"
            metrics = None
            error = e.get("error")
            if e.get("config_hash") == cfg.config_hash():
                status = str(e.get("status", "missing"))
                if status in ("complete", "diverged") and (d / "metrics.json").is_file():
                    metrics = json.loads((d / "metrics.json").read_text())
                elif status in ("complete", "diverged"):
                    status = "missing"
            outcomes[s.name] = RunOutcome(s, cfg, status, metrics, error, d)
        return cls(outcomes)
