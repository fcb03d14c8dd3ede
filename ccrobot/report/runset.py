"""The paper's experiment set as independent runs.

:func:`paper_run_set` lists every run of ``ccrobot reproduce`` as a
:class:`RunSpec` (a shipped scenario plus dotted-key overrides). The full set
(durations in :data:`FULL`) is budgeted for about 5 minutes on 2 cores with the
numpy engine (≈ 1× real time); ``quick`` (:data:`QUICK`) is a reduced set for
tests.

Groups (paper section in brackets):

* ``fig2`` – FL-PD with Kp = 200 (Fig. 2);
* ``kp_sweep`` – FL-PD Kp sweep: where the RMS error drops below 1 mm (Sec. 4);
* ``fig3`` – NN impedance position control and its frozen-weight twin (Fig. 3);
* ``fig4`` – NN impedance position/force control, FY = 1 N (Fig. 4);
* ``comparison`` – claim C2 on equal terms: the Fig. 2 FL-PD, the NN and its
  frozen twin all in environment (44), (a) *tracking*: no impedance filter,
  against x_d; (b) *impedance*: filter (45) in front of every controller,
  against x_c (the NN and frozen runs of (b) are ``fig3_*``);
* ``robustness`` – constant and sine disturbances on every actuator (the
  paper's) and the same amplitude on actuator 1 only (``one_*``),
  ``plant.mass_scale`` 0.2 and 0.8 (both readings of "reduced by 80 %"), for
  the NN, its frozen twin and the FL-PD, all in environment (44) behind filter
  (45), each with a nominal twin of the same duration;
* ``environment`` – grid over Me, Be, Ke on ``nn_position``; a grid point whose
  impedance is not achievable at the paper's amplitude
  (:func:`~ccrobot.report.claims.achievability.impedance_achievable`) is also
  run at amplitude × limit / (1.1 × predicted peak torque) (``*_scaled``);
* ``free_to_contact`` – free motion into a wall with the same controller;
* ``faults`` – actuator 2 free-wheels halfway through (``actuator_failure``):
  4RRR with fault-aware redistribution (min-norm and torque-limit-aware QP),
  without it, and the non-redundant 3RRR under the same failure.
* ``ablation`` – the Fig. 3 NN with ``f̂`` left out of the force, and with the
  robust gain frozen at ``ρ Z_M`` (claim C8: learning separated from gain).
* ``sampling_rate`` – the paper's gains in free space (no environment, no task
  scaling) at :data:`SAMPLING_RATES_HZ`. ``free_to_contact`` (without
  ``task_scale``) and every environment grid point run at the lowest studied
  rate whose zero-weight loop is stable with margin (spectral radius < 1 and
  no eigenvalue below :data:`~ccrobot.experiments.stability.NYQUIST_MARGIN`;
  computed, :func:`stable_rate_overrides`).
* ``variants`` – the paper's partitioned NN (three networks) on the Fig. 3
  setting, and the per-axis tuned ``nn_tuned`` with its frozen twin and in free
  space (beyond the paper).
* ``spatial`` – beyond the paper, no claim attached: the same FL-PD vs NN
  comparison on spatial robots, one pair of shipped scenarios per robot in
  :data:`SPATIAL_PAIRS` (the Delta: ``delta_pd_contact``, ``delta_nn``; the
  ankle: ``ankle_pd_contact``, ``ankle_nn``); the
  full set adds the NN's frozen twin and its partitioned variant
  (``<nn>_frozen``, ``<nn>_partitioned``).

Budget rule: a sweep run whose plant needs more than
:data:`STIFF_SUBSTEPS` RK4 sub-steps per control period (a stiff
environment, e.g. a massless damper ``Me = 0, Be > 0`` against the light
platform rotation) costs that many times more CPU; it is shortened to
``short_s`` seconds (evaluated from ``short_eval_start_s``) and flagged.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from ccrobot.errors import ConfigError
from ccrobot.experiments.config import ScenarioConfig, load_scenario
from ccrobot.experiments.stability import NYQUIST_MARGIN, rate_overrides

#: Sub-steps per control period above which a sweep run counts as stiff (budget rule).
STIFF_SUBSTEPS = 4.0


@dataclass(frozen=True)
class Durations:
    """Simulated durations of a run set.

    Attributes:
        headline_s: Fig. 2–4 and free-to-contact runs [s].
        sweep_s: Kp sweep, robustness and environment runs [s].
        short_s: Stiff sweep runs (budget rule) [s].
        eval_start_s: ``metrics.eval_start`` of every run; ``None`` keeps the
            scenario's value [s].
        short_eval_start_s: ``metrics.eval_start`` of shortened runs [s].
        free_to_contact_s: Duration of ``free_to_contact`` [s].
        kp_values: Kp of the FL-PD sweep [1/s²].
        kp_sweep_s: Duration of the Kp sweep runs [s] (both sets: the full evaluation window).
        kp_eval_start_s: ``metrics.eval_start`` of the Kp sweep runs; ``None`` keeps the scenario's [s].
        env_Me / env_Be / env_Ke: Environment grid (isotropic, paper eq. 44 form).
        section2_instances: Random instances of the Section-2 verification.
        workspace_grid: Points per side of the workspace map.
        spatial_s: Duration of the spatial-robot runs [s].
        spatial_variants: Add each spatial NN's frozen twin and partitioned variant.
    """

    headline_s: float
    sweep_s: float
    short_s: float
    eval_start_s: float | None
    short_eval_start_s: float
    free_to_contact_s: float
    kp_values: tuple[float, ...]
    kp_sweep_s: float
    kp_eval_start_s: float | None
    env_Me: tuple[float, ...]  # noqa: N815 - paper symbol
    env_Be: tuple[float, ...]  # noqa: N815 - paper symbol
    env_Ke: tuple[float, ...]  # noqa: N815 - paper symbol
    section2_instances: int
    workspace_grid: int
    spatial_s: float
    spatial_variants: bool


FULL = Durations(
    headline_s=10.0,
    sweep_s=5.0,
    short_s=0.5,
    eval_start_s=None,
    short_eval_start_s=0.25,
    free_to_contact_s=10.0,
    kp_values=(100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0),
    kp_sweep_s=5.0,
    kp_eval_start_s=None,
    env_Me=(0.0, 0.45, 0.9),
    env_Be=(0.0, 50.0, 100.0),
    env_Ke=(0.0, 9.0, 18.0),
    section2_instances=200,
    workspace_grid=41,
    spatial_s=10.0,
    spatial_variants=True,
)

QUICK = Durations(
    headline_s=1.0,
    sweep_s=1.0,
    short_s=0.5,
    eval_start_s=0.5,
    short_eval_start_s=0.25,
    free_to_contact_s=1.5,
    kp_values=(200.0, 400.0, 800.0),
    # C1 is judged on the full run's window [2, 5] s (FL-PD runs are cheap)
    kp_sweep_s=5.0,
    kp_eval_start_s=None,
    env_Me=(0.0, 0.9),
    env_Be=(0.0,),
    env_Ke=(0.0, 18.0),
    section2_instances=20,
    workspace_grid=21,
    # two short runs: the Delta pair (the section's figures and table in every set)
    spatial_s=1.0,
    spatial_variants=False,
)

#: Robustness variants: name → overrides (paper Sec. 4).
ROBUSTNESS: dict[str, dict[str, Any]] = {
    "nominal": {},
    "dist_constant": {"disturbance.kind": "constant", "disturbance.amplitude": 0.2},
    "dist_sine": {
        "disturbance.kind": "sine",
        "disturbance.amplitude": 0.2,
        "disturbance.frequency_hz": 10.0,
    },
    "one_dist_constant": {
        "disturbance.kind": "constant",
        "disturbance.amplitude": [0.2, 0.0, 0.0, 0.0],
    },
    "one_dist_sine": {
        "disturbance.kind": "sine",
        "disturbance.amplitude": [0.2, 0.0, 0.0, 0.0],
        "disturbance.frequency_hz": 10.0,
    },
    "mass_0.2": {"plant.mass_scale": 0.2},
    "mass_0.8": {"plant.mass_scale": 0.8},
}

#: Environment (44) attached and impedance (45), the Fig. 3 setting (paper Sec. 4).
ENV_44: dict[str, Any] = {
    "environment.kind": "mass_spring_damper",
    "environment.Me": 0.5,
    "environment.Be": 1.0,
    "environment.Ke": 10.0,
    "environment.attached": True,
}
IMPEDANCE_45: dict[str, Any] = {
    "impedance.enabled": True,
    "impedance.Md": 1.0,
    "impedance.Bd": 20.0,
    "impedance.Kd": 500.0,
}

#: Robustness controllers: short name → (shipped scenario, overrides); all in
#: environment (44) behind filter (45), so they differ only in the controller.
ROBUST_CONTROLLERS: dict[str, tuple[str, dict[str, Any]]] = {
    "nn": ("nn_position", {}),
    "frozen": ("nn_position_frozen", {}),
    "pd": ("pd", {**ENV_44, **IMPEDANCE_45}),
}

#: Claim C2 on equal terms: run name → (shipped scenario, overrides), all in environment (44).
#: The impedance setting's NN and frozen runs are the headline ``fig3_*`` runs.
COMPARISON: dict[str, tuple[str, dict[str, Any]]] = {
    "c2_pd_tracking": ("pd", {**ENV_44, "impedance.enabled": False}),
    "c2_nn_tracking": ("nn_position", {"impedance.enabled": False}),
    "c2_frozen_tracking": ("nn_position_frozen", {"impedance.enabled": False}),
    "c2_pd_impedance": ("pd", {**ENV_44, **IMPEDANCE_45}),
}

#: Headline runs: run name → shipped scenario.
HEADLINE: dict[str, tuple[str, str]] = {
    "fig2_pd": ("pd", "fig2"),
    "fig3_nn_position": ("nn_position", "fig3"),
    "fig3_nn_position_frozen": ("nn_position_frozen", "fig3"),
    "fig4_nn_force": ("nn_force", "fig4"),
    "free_to_contact": ("free_to_contact", "free_to_contact"),
}

GROUPS: tuple[str, ...] = (
    "fig2",
    "kp_sweep",
    "comparison",
    "fig3",
    "fig4",
    "robustness",
    "environment",
    "free_to_contact",
    "faults",
    "ablation",
    "sampling_rate",
    "variants",
    "spatial",
)

#: Beyond the paper, on spatial robots: ``(FL-PD scenario, NN scenario)`` per robot, shipped
#: scenarios that differ only in ``[controller]`` (run names = scenario names). The report's
#: section "Beyond the paper: spatial robots" shows every pair; add another robot's pair
#: the same way.
SPATIAL_PAIRS: tuple[tuple[str, str], ...] = (
    ("delta_pd_contact", "delta_nn"),
    ("ankle_pd_contact", "ankle_nn"),
)

#: Full set only: variants of each spatial NN run, name suffix → overrides (learning
#: separated from gain; the partitioned NN with its gravity network where gravity acts).
SPATIAL_VARIANTS: dict[str, dict[str, Any]] = {
    "frozen": {"controller.eta1": 0.0, "controller.eta2": 0.0},
    "partitioned": {"controller.partitioned": True},
}

#: NN variants next to the paper's single network: run name → (shipped scenario, overrides).
#: ``nn_tuned`` is judged on its own targets (``TUNED_*`` in ``claims/thresholds.py``).
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "variant_nn_partitioned": ("nn_position", {"controller.partitioned": True}),
    "nn_tuned": ("nn_tuned", {}),
    "nn_tuned_frozen": ("nn_tuned", {"controller.eta1": 0.0, "controller.eta2": 0.0}),
    "nn_tuned_free": ("nn_tuned", {"environment.kind": "none"}),
}

#: Learning ablations of the Fig. 3 NN (claim C8): run name → ``controller.ablation``
#: (same scenario, duration and window as ``fig3_nn_position``).
ABLATION: dict[str, str] = {
    "ablation_no_fhat": "no_fhat",
    "ablation_fixed_robust_gain": "fixed_robust_gain",
}

#: Control rates of the sampling-rate study [Hz] (``plant.dt`` follows: one plant step per tick).
SAMPLING_RATES_HZ: tuple[float, ...] = (1000.0, 2000.0, 5000.0)
#: The paper's gains in free space: no environment, no task scaling (sampling-rate study).
FREE_SPACE: dict[str, Any] = {"environment.kind": "none", "controller.task_scale": 1.0}
#: ``free_to_contact`` without the yaw task scaling of the shipped scenario.
FREE_TO_CONTACT: dict[str, Any] = {"controller.task_scale": 1.0}


@functools.lru_cache(maxsize=256)
def _stable_rate(
    scenario: str, overrides: tuple[tuple[str, Any], ...]
) -> tuple[float | None, tuple[tuple[float, float], ...], float]:
    from ccrobot.experiments.stability import lowest_stable_rate

    rate, radii = lowest_stable_rate(scenario, dict(overrides), SAMPLING_RATES_HZ)
    own = float(load_scenario(scenario, dict(overrides))["control.rate_hz"])
    return rate, tuple(radii.items()), own


def stable_rate_overrides(
    scenario: str, overrides: Mapping[str, Any]
) -> tuple[dict[str, float], str]:
    """Rate keys of the lowest :data:`SAMPLING_RATES_HZ` rate whose zero-weight loop is stable with margin.

    The spectral radius is computed (:func:`~ccrobot.experiments.stability.lowest_stable_rate`),
    not assumed. Returns ``({}, "")`` when that is the scenario's own rate (or no
    studied rate is stable: then the note says so), else the rate keys and a note.
    """
    rate, radii, own = _stable_rate(scenario, tuple(sorted(overrides.items())))
    text = ", ".join(f"{hz / 1e3:g} kHz: {r:.4g}" for hz, r in radii)
    if rate is None:
        return {}, f"no studied rate gives a stable zero-weight loop (spectral radius {text})"
    if rate == own:
        return {}, ""
    return rate_overrides(rate), (
        f"run at {rate / 1e3:g} kHz, the lowest studied rate whose zero-weight loop is stable with "
        f"margin (spectral radius < 1, no eigenvalue below {NYQUIST_MARGIN:g}; spectral radius {text})"
    )


#: Fault runs: name → overrides of the shipped ``actuator_failure`` scenario (issue 8, claim C9).
#: The shipped scenario uses the bounded QP; the min-norm variants are the comparison
#: (every split is named, so the set does not depend on the scenario's default).
FAULTS: dict[str, dict[str, Any]] = {
    "fault_4rrr_aware": {"redundancy.method": "min_norm"},
    "fault_4rrr_aware_qp": {"redundancy.method": "bounded_qp"},
    "fault_4rrr_unaware": {"redundancy.method": "min_norm", "faults.controller_aware": False},
    "fault_3rrr_unaware": {
        "robot": "planar_3rrr",
        "redundancy.method": "min_norm",
        "faults.controller_aware": False,
    },
}


@dataclass(frozen=True)
class RunSpec:
    """One run of the set: a shipped scenario plus overrides.

    Attributes:
        name: Unique run name (directory ``runs/<name>``; also the config's ``name``).
        scenario: Shipped scenario name.
        overrides: Dotted-key overrides, applied in order.
        group: One of :data:`GROUPS`.
        headline: A headline run (full figures, animation).
        params: Sweep parameters (e.g. ``{"kp": 400.0}``) for figures and claims.
        note: Why the run deviates from its group (e.g. shortened by the budget rule).
        substeps: Plant RK4 sub-steps per control period (cost factor; 1 unless measured).
    """

    name: str
    scenario: str
    overrides: tuple[tuple[str, Any], ...]
    group: str
    headline: bool = False
    params: Mapping[str, Any] = field(default_factory=dict)
    note: str = ""
    substeps: float = 1.0

    def __post_init__(self) -> None:
        if self.group not in GROUPS:
            raise ConfigError(
                f"run {self.name!r}: group {self.group!r} is not one of {', '.join(GROUPS)}"
            )
        if not self.name or any(c in self.name for c in "/\\") or self.name.startswith("."):
            raise ConfigError(
                f"run name {self.name!r} must be a non-empty file name (no '/', no leading '.')"
            )

    def config(self) -> ScenarioConfig:
        """The resolved scenario; its ``name`` is the run name."""
        return load_scenario(self.scenario, {"name": self.name, **dict(self.overrides)})

    def with_overrides(self, overrides: Mapping[str, Any], note: str = "") -> RunSpec:
        """A copy with extra overrides (later keys win)."""
        merged = dict(self.overrides)
        merged.update(overrides)
        return replace(self, overrides=tuple(merged.items()), note=note or self.note)


def _eval(d: Durations) -> dict[str, Any]:
    return {} if d.eval_start_s is None else {"metrics.eval_start": d.eval_start_s}


def substeps_per_period(cfg: ScenarioConfig) -> float:
    """RK4 sub-steps the plant takes per control period (cost factor ≈ CPU / real time)."""
    from ccrobot.experiments.build import plant_from_config, robots_for, trajectory_from_config

    robot = robots_for(cfg)
    plant = plant_from_config(cfg, robot)
    xd, xd_dot, _ = trajectory_from_config(cfg, robot)(0.0)
    plant.reset(xd, xd_dot)
    return float(cfg.control_period / plant.substep)


def apply_budget(spec: RunSpec, d: Durations) -> RunSpec:
    """Shorten a stiff sweep run (see the module docstring); other runs unchanged."""
    if spec.headline:
        return spec
    cfg = spec.config()
    n_sub = math.ceil(substeps_per_period(cfg) - 1e-9)
    spec = replace(spec, substeps=float(n_sub))
    if n_sub <= STIFF_SUBSTEPS or float(cfg["duration"]) <= d.short_s:
        return spec
    return spec.with_overrides(
        {"duration": d.short_s, "metrics.eval_start": d.short_eval_start_s},
        note=f"stiff plant ({n_sub} RK4 sub-steps per control period): shortened to {d.short_s:g} s by the budget rule",
    )


def paper_run_set(quick: bool = False, budget: bool = True) -> list[RunSpec]:
    """Every run of ``ccrobot reproduce`` (``quick``: the reduced test set).

    Args:
        quick: Use :data:`QUICK` instead of :data:`FULL`.
        budget: Apply the stiff-run budget rule (:func:`apply_budget`).
    """
    d = QUICK if quick else FULL
    ev = _eval(d)
    specs: list[RunSpec] = []
    for name, (scenario, group) in HEADLINE.items():
        dur = d.free_to_contact_s if name == "free_to_contact" else d.headline_s
        extra, note = (
            stable_rate_overrides(scenario, FREE_TO_CONTACT)
            if name == "free_to_contact"
            else ({}, "")
        )
        if name == "free_to_contact":
            extra = {**FREE_TO_CONTACT, **extra}
        over = {"duration": dur, **extra, **ev}
        specs.append(RunSpec(name, scenario, tuple(over.items()), group, headline=True, note=note))
    for name, (scenario, ov) in COMPARISON.items():
        specs.append(
            RunSpec(
                name,
                scenario,
                tuple({"duration": d.headline_s, **ov, **ev}.items()),
                "comparison",
                params={"setting": name.rsplit("_", 1)[1]},
            )
        )
    kp_ev = {} if d.kp_eval_start_s is None else {"metrics.eval_start": d.kp_eval_start_s}
    for kp in d.kp_values:
        specs.append(
            RunSpec(
                f"kp_sweep_{kp:g}",
                "pd",
                tuple({"duration": d.kp_sweep_s, "controller.kp": kp, **kp_ev}.items()),
                "kp_sweep",
                params={"kp": kp},
            )
        )
    for ctrl, (scenario, ctrl_ov) in ROBUST_CONTROLLERS.items():
        for variant, ov in ROBUSTNESS.items():
            specs.append(
                RunSpec(
                    f"robust_{ctrl}_{variant}",
                    scenario,
                    tuple({"duration": d.sweep_s, **ctrl_ov, **ov, **ev}.items()),
                    "robustness",
                    params={"controller": ctrl, "variant": variant},
                )
            )
    for me, be, ke in itertools.product(d.env_Me, d.env_Be, d.env_Ke):
        point = {"environment.Me": me, "environment.Be": be, "environment.Ke": ke}
        rate, note = stable_rate_overrides("nn_position", point)
        ov = {"duration": d.sweep_s, **point, **rate, **ev}
        specs.append(
            RunSpec(
                f"env_Me{me:g}_Be{be:g}_Ke{ke:g}",
                "nn_position",
                tuple(ov.items()),
                "environment",
                params={"Me": me, "Be": be, "Ke": ke},
                note=note,
            )
        )
    specs += scaled_environment_runs([s for s in specs if s.group == "environment"])
    for name, ov in FAULTS.items():
        over = {"duration": d.sweep_s, "faults.time": d.sweep_s / 2, **ov, **ev}
        specs.append(
            RunSpec(
                name,
                "actuator_failure",
                tuple(over.items()),
                "faults",
                params={"fault_time": d.sweep_s / 2},
            )
        )
    for hz in SAMPLING_RATES_HZ:
        over = {"duration": d.sweep_s, **FREE_SPACE, **rate_overrides(hz), **ev}
        specs.append(
            RunSpec(
                f"sampling_rate_{hz / 1e3:g}khz",
                "nn_position",
                tuple(over.items()),
                "sampling_rate",
                params={"rate_hz": hz},
            )
        )
    for name, (scenario, ov) in VARIANTS.items():
        over = {"duration": d.headline_s, **ov, **ev}
        specs.append(RunSpec(name, scenario, tuple(over.items()), "variants"))
    for name, ablation in ABLATION.items():
        over = {"duration": d.headline_s, "controller.ablation": ablation, **ev}
        specs.append(
            RunSpec(
                name, "nn_position", tuple(over.items()), "ablation", params={"ablation": ablation}
            )
        )
    specs += spatial_runs(d)
    if budget:
        specs = [apply_budget(s, d) for s in specs]
    check_unique(specs)
    return specs


def spatial_runs(d: Durations) -> list[RunSpec]:
    """The ``spatial`` group: every pair of :data:`SPATIAL_PAIRS` (and, with
    ``d.spatial_variants``, each NN's :data:`SPATIAL_VARIANTS`), ``d.spatial_s`` long.

    ``params``: ``pair`` (the NN scenario, naming the pair) and ``role`` (``pd``,
    ``nn`` or a variant's suffix). The window is the scenario's own (``metrics.eval_start``)
    in the full set and the quick set's in the quick one.
    """
    ev = _eval(d)
    out: list[RunSpec] = []
    for pd, nn in SPATIAL_PAIRS:
        roles = [(pd, pd, "pd", {}), (nn, nn, "nn", {})]
        if d.spatial_variants:
            roles += [(f"{nn}_{k}", nn, k, ov) for k, ov in SPATIAL_VARIANTS.items()]
        for name, scenario, role, ov in roles:
            over = {"duration": d.spatial_s, **ov, **ev}
            out.append(
                RunSpec(
                    name,
                    scenario,
                    tuple(over.items()),
                    "spatial",
                    params={"pair": nn, "role": role},
                )
            )
    return out


def scaled_environment_runs(grid: list[RunSpec]) -> list[RunSpec]:
    """Claim C5: every grid point whose impedance is not achievable at the paper's amplitude, again
    at amplitude × s with ``s = 1 / (ACHIEVABLE_MARGIN × peak torque / limit)`` (name ``<point>_scaled``).

    The required torque is nearly linear in the amplitude (inertial, damping and
    spring terms; the velocity-quadratic bias is small), so the scaled point is
    predicted to need ≈ limit / 1.1. ``params`` carry ``amplitude_scale`` (s) and
    ``peak_over_limit`` at the paper's amplitude.
    """
    from ccrobot.experiments.build import robots_for, trajectory_from_config
    from ccrobot.report.claims.achievability import impedance_achievable
    from ccrobot.report.claims.thresholds import ACHIEVABLE_MARGIN

    out: list[RunSpec] = []
    for spec in grid:
        cfg = spec.config()
        ok, peak = impedance_achievable(cfg)
        if ok or not peak > 0:
            continue
        scale = 1.0 / (ACHIEVABLE_MARGIN * peak)
        amp = trajectory_from_config(cfg, robots_for(cfg)).amplitude
        out.append(
            replace(
                spec.with_overrides({"trajectory.amplitude": [float(a) * scale for a in amp]}),
                name=f"{spec.name}_scaled",
                params={**spec.params, "amplitude_scale": scale, "peak_over_limit": peak},
            )
        )
    return out


def check_unique(specs: list[RunSpec]) -> None:
    """Raise :class:`ConfigError` if two specs share a name."""
    seen: set[str] = set()
    for s in specs:
        if s.name in seen:
            raise ConfigError(f"run set: duplicate run name {s.name!r}")
        seen.add(s.name)


def durations_for(quick: bool) -> Durations:
    return QUICK if quick else FULL


def estimated_cost(spec: RunSpec, cfg: ScenarioConfig) -> float:
    """Rough CPU seconds of a run with the numpy engine (to schedule the longest first)."""
    factor = 1.2 if cfg["controller.type"] == "nn" else 1.0
    ticks = float(cfg["control.rate_hz"]) / 1000.0  # control ticks per simulated ms
    return float(cfg["duration"]) * factor * ticks * max(1.0, spec.substeps)


def select_runs(specs: Sequence[RunSpec], patterns: str) -> list[RunSpec]:
    """The runs whose name or group matches one of the comma-separated shell ``patterns``.

    Raises:
        ConfigError: a pattern matches no run (the groups are listed).
    """
    import fnmatch

    pats = [p.strip() for p in patterns.split(",") if p.strip()]
    if not pats:
        raise ConfigError("--only: give at least one run-name or group pattern")
    keep: set[str] = set()
    for p in pats:
        hit = {
            s.name
            for s in specs
            if fnmatch.fnmatchcase(s.name, p) or fnmatch.fnmatchcase(s.group, p)
        }
        if not hit:
            groups = ", ".join(sorted({s.group for s in specs}))
            raise ConfigError(f"--only {p!r} matches no run of this set; groups: {groups}")
        keep |= hit
    return [s for s in specs if s.name in keep]
