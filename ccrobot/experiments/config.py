"""Scenario configuration: TOML files, dotted keys, validation.

A scenario is a TOML document whose tables map onto dotted keys
(``[controller] kp = 200`` is ``controller.kp``). Every key has a default, a
type and a valid range (:data:`SCHEMA`); ``ccrobot show SCENARIO`` prints them.
Unknown keys, wrong types and out-of-range values raise
:class:`~ccrobot.errors.ConfigError` naming the key (with a did-you-mean for
unknown keys). Shipped scenarios live in ``ccrobot/scenarios/*.toml``.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ccrobot.errors import CcrobotError, ConfigError
from ccrobot.keys import Key as Key
from ccrobot.keys import _is_number
from ccrobot.keys import matrix as matrix
from ccrobot.keys import vector as vector

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PI = math.pi


_MODES = ("position", "force")

#: Every scenario key, its default and its valid range.
_BASE_SCHEMA: dict[str, Key] = {
    "name": Key("custom", "str", "scenario name"),
    "description": Key("", "str", "one-line description"),
    "robot": Key(
        "planar_4rrr",
        "str",
        "shipped robot name or robot file (.urdf, .urdf + sidecar .yaml, .xml MJCF)",
    ),
    "robot_options.task": Key(
        "",
        "str",
        "task frame (link, URDF joint frame, MJCF site or body) for a file that names none; '' = the file's",
    ),
    "robot_options.coordinates": Key(
        "", "str", "task coordinates, a subset of 'x y z roll pitch yaw'; '' = the file's"
    ),
    "robot_options.actuated": Key(
        "", "str", "actuated joints in actuator order, space-separated; '' = the file's"
    ),
    "seed": Key(0, "int", "seed of every random generator (sensor noise)", lo=0),
    "duration": Key(10.0, "float", "simulated time [s]", lo=0.0, lo_open=True),
    "control.rate_hz": Key(1000.0, "float", "controller rate [Hz]", lo=0.0, lo_open=True),
    "plant.dt": Key(
        0.001,
        "float",
        "plant integration step [s]; the control period must be a multiple",
        lo=0.0,
        lo_open=True,
    ),
    "plant.initial": Key(
        "on_trajectory",
        "str",
        "initial state: x(0)=xd(0), xdot(0)=xd_dot(0), or at rest",
        choices=("on_trajectory", "rest"),
    ),
    "plant.mass_scale": Key(
        1.0,
        "float",
        "plant link masses/inertias multiplied by this (controller model unchanged)",
        lo=0.0,
        lo_open=True,
    ),
    "plant.friction": Key(True, "bool", "joint friction from the URDF in the plant"),
    "plant.gravity": Key(
        [0.0, 0.0, -9.81],
        "vector",
        "plant gravity in world coordinates [m/s²] (the controllers' model keeps (0, 0, -9.81))",
    ),
    "environment.kind": Key(
        "none",
        "str",
        "environment model (registered kinds: ccrobot.sim.registry)",
        choices=("none", "mass_spring_damper", "wall"),
    ),
    "disturbance.kind": Key(
        "none",
        "str",
        "actuator-torque disturbance tau_d (paper eq. 5)",
        choices=("none", "constant", "sine"),
    ),
    "disturbance.amplitude": Key(0.2, "vector", "per-actuator amplitude [N m] (scalar broadcasts)"),
    "disturbance.frequency_hz": Key(
        10.0, "float", "sine frequency [Hz] (paper: 0.2 sin(20 pi t))", lo=0.0
    ),
    "sensors.position_noise_std": Key(0.0, "float", "task pose noise std [m, rad]", lo=0.0),
    "sensors.velocity_noise_std": Key(0.0, "float", "task velocity noise std [m/s, rad/s]", lo=0.0),
    "sensors.force_noise_std": Key(0.0, "float", "force sensor noise std [N, N m]", lo=0.0),
    "sensors.force_offset": Key(0.0, "vector", "force-sensor offset (bias) per task axis [N, N m]"),
    "sensors.dropout_time": Key(
        0.0, "float", "sensor dropout onset [s] (all channels hold their last value)", lo=0.0
    ),
    "sensors.dropout_duration": Key(
        0.0, "float", "sensor dropout length [s]; 0 = no dropout", lo=0.0
    ),
    "faults.actuators": Key(
        [],
        "vector",
        "failing actuators, 1-based transmission order (e.g. [2]); empty = none",
        lo=1.0,
    ),
    "faults.kind": Key(
        "free",
        "str",
        "actuator fault: free-wheeling, stuck at a torque, reduced torque limit, locked joint (brake)",
        choices=("free", "stuck", "limit", "locked"),
    ),
    "faults.time": Key(2.5, "float", "fault onset [s]", lo=0.0),
    "faults.value": Key(0.0, "float", "stuck torque or reduced limit [N m]"),
    "faults.controller_aware": Key(
        False,
        "bool",
        "the controller knows the failed actuators from faults.time on and redistributes the task wrench over the others",
    ),
    "trajectory.kind": Key(
        "sine",
        "str",
        "desired trajectory: center + amplitude sin(2 pi f t + phase)",
        choices=("sine", "constant"),
    ),
    "trajectory.center": Key(
        [], "vector", "center pose (paper eqs. 41-43) [m, rad]; empty = the robot's home pose"
    ),
    "trajectory.amplitude": Key(
        [],
        "vector",
        "amplitude per task coordinate [m, rad]; empty = the paper's: 0.1 m on x y z, pi/20 rad on roll pitch yaw",
    ),
    "trajectory.frequency_hz": Key(1.0, "vector", "frequency per task coordinate [Hz]", lo=0.0),
    "trajectory.phase": Key(0.0, "vector", "phase per task coordinate [rad]"),
    "trajectory.ramp_s": Key(
        0.0, "float", "smooth (C2) ramp-in time of the oscillation [s]; 0 = none", lo=0.0
    ),
    "controller.type": Key("pd", "str", "controller type (ccrobot.control.registry)"),
    "impedance.enabled": Key(
        False, "bool", "impedance filter (paper eqs. 23/24) turns xd into the commanded xc"
    ),
    "impedance.Md": Key(1.0, "matrix", "desired inertia (eq. 45)", spd="pd"),
    "impedance.Bd": Key(20.0, "matrix", "desired damping (eq. 45)", spd="psd"),
    "impedance.Kd": Key(500.0, "matrix", "desired stiffness (eq. 45)", spd="pd"),
    "impedance.mode": Key(
        [],
        "strlist",
        "per task axis: position (eq. 23) or force (eq. 24); empty = position on every axis",
        choices=_MODES,
    ),
    "impedance.Fd": Key(0.0, "vector", "desired contact force on force axes [N, N m]"),
    "estimator.initial_stiffness": Key(
        5.0, "float", "initial environment stiffness estimate [N/m]", lo=0.0, lo_open=True
    ),
    "estimator.lower_bound": Key(
        1.0, "float", "lower bound of the stiffness estimate [N/m]", lo=0.0, lo_open=True
    ),
    "estimator.forgetting": Key(
        0.9995, "float", "RLS forgetting factor", lo=0.0, lo_open=True, hi=1.0
    ),
    "estimator.bandwidth": Key(
        30.0, "float", "state-variable filter bandwidth [rad/s]", lo=0.0, lo_open=True
    ),
    "redundancy.weights": Key(
        [], "vector", "actuator weights W (empty = ones)", lo=0.0, lo_open=True
    ),
    "redundancy.method": Key(
        "min_norm",
        "str",
        "minimum weighted norm, or torque-limit-aware QP (load sharing)",
        choices=("min_norm", "bounded_qp"),
    ),
    "redundancy.preload": Key(0.0, "float", "internal preload along the null space [N m]"),
    "log.constraint_forces": Key(
        False,
        "bool",
        "log the loop-closure multipliers, one per kept closure row [N, N m] "
        "(log constraint_force, labels constraint_force_labels, units constraint_force_units)",
    ),
    "metrics.eval_start": Key(2.0, "float", "evaluation window start [s]", lo=0.0),
    "metrics.eval_end": Key(0.0, "float", "evaluation window end [s]; 0 = end of run", lo=0.0),
}


class _Schema(Mapping[str, Key]):
    """The scenario schema: the base keys plus every registered controller's ``controller.*``
    and environment's ``environment.*`` keys.

    Re-assembled when a controller type or an environment kind is registered
    (the single list of keys: each controller or environment module supplies
    its own).
    """

    def __init__(self) -> None:
        self._version: Any = -1
        self._keys: dict[str, Key] = {}

    def _current(self) -> dict[str, Key]:
        from ccrobot.control.registry import controller_keys, controller_types, registry_version
        from ccrobot.sim.registry import environment_keys, environment_types
        from ccrobot.sim.registry import registry_version as environment_version

        v = (registry_version(), environment_version())
        if v != self._version:
            out: dict[str, Key] = {}
            for k, key in _BASE_SCHEMA.items():
                if k == "controller.type":
                    names = tuple(controller_types())
                    out[k] = dataclasses.replace(key, choices=names)
                    out.update(controller_keys())
                elif k == "environment.kind":
                    out[k] = dataclasses.replace(key, choices=tuple(environment_types()))
                    out.update(environment_keys())
                else:
                    out[k] = key
            self._keys, self._version = out, v
        return self._keys

    def __getitem__(self, key: str) -> Key:
        return self._current()[key]

    def __iter__(self):
        return iter(self._current())

    def __len__(self) -> int:
        return len(self._current())


#: Every configuration key with its default, type and range.
SCHEMA: Mapping[str, Key] = _Schema()


_FINGERPRINT: list[str] = []


def code_fingerprint() -> str:
    """SHA-256 over the package's source, scenario and URDF files (computed once per process)."""
    if not _FINGERPRINT:
        from ccrobot.model.loader import robot_directory

        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        files = sorted(p for ext in ("*.py", "*.toml") for p in root.rglob(ext))
        try:
            files += sorted(robot_directory().glob("*.urdf"))
        except CcrobotError:
            pass
        for p in files:
            h.update(str(p.relative_to(p.parents[1])).encode())
            h.update(p.read_bytes())
        _FINGERPRINT.append(h.hexdigest())
    return _FINGERPRINT[0]


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _nest(flat: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in flat.items():
        parts = k.split(".")
        d = out
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = v
    return out


def _unknown(key: str, where: str) -> ConfigError:
    close = difflib.get_close_matches(key, list(SCHEMA), n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else f"; valid keys: {', '.join(SCHEMA)}"
    return ConfigError(f"{where}: unknown key {key!r}{hint}")


def _check_value(key: str, spec: Key, value: Any, where: str) -> Any:
    """Type and range check of one value; returns it normalised (floats, lists)."""

    def bad(why: str = "") -> ConfigError:
        got = json.dumps(value) if _jsonable(value) else repr(value)
        return ConfigError(f"{where}: {key} = {got} is invalid{why}; valid: {spec.valid_text()}")

    def num(x: Any) -> float:
        if not _is_number(x):
            raise bad()
        xf = float(x)
        if not math.isfinite(xf):
            raise bad(" (not finite)")
        if spec.lo is not None and (xf < spec.lo or (spec.lo_open and xf == spec.lo)):
            raise bad()
        if spec.hi is not None and xf > spec.hi:
            raise bad()
        return xf

    k = spec.kind
    if k == "bool":
        if not isinstance(value, bool):
            raise bad()
        return value
    if k == "str":
        if not isinstance(value, str):
            raise bad()
        if spec.choices and value not in spec.choices:
            raise bad()
        return value
    if k == "strlist":
        vals = [value] if isinstance(value, str) else value
        if not isinstance(vals, list) or not all(isinstance(v, str) for v in vals):
            raise bad()
        if spec.choices and any(v not in spec.choices for v in vals):
            raise bad()
        return list(vals)
    if k == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad()
        num(value)
        return int(value)
    if k == "float":
        return num(value)
    if k == "vector":
        if isinstance(value, list):
            return [num(v) for v in value]
        return num(value)
    if k == "matrix":
        if _is_number(value):
            return num(value)
        if isinstance(value, list) and value and all(_is_number(v) for v in value):
            return [num(v) for v in value]
        if (
            isinstance(value, list)
            and value
            and all(isinstance(r, list) and r and all(_is_number(v) for v in r) for r in value)
        ):
            return [[num(v) for v in r] for r in value]
        raise bad()
    raise AssertionError(k)  # pragma: no cover


def _jsonable(v: Any) -> bool:
    try:
        json.dumps(v)
    except (TypeError, ValueError):
        return False
    return True


def parse_set_value(text: str) -> Any:
    """Value of ``--set key=VALUE``: a TOML value (number, bool, list, quoted string), else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


@dataclass(frozen=True)
class ScenarioConfig:
    """A fully resolved scenario: every key of :data:`SCHEMA` with its value."""

    values: dict[str, Any]
    source: str = "<defaults>"
    overrides: tuple[str, ...] = field(default_factory=tuple)

    def __getitem__(self, key: str) -> Any:
        if key not in self.values:
            raise _unknown(key, self.source)
        return self.values[key]

    @property
    def name(self) -> str:
        return str(self.values["name"])

    def with_overrides(self, overrides: Mapping[str, Any], where: str = "--set") -> ScenarioConfig:
        vals = dict(self.values)
        for k, v in overrides.items():
            if k not in SCHEMA:
                raise _unknown(k, where)
            vals[k] = _check_value(k, SCHEMA[k], v, where)
        cfg = ScenarioConfig(
            vals, self.source, self.overrides + tuple(f"{k}={v!r}" for k, v in overrides.items())
        )
        cfg.validate()
        return cfg

    def to_nested(self) -> dict[str, Any]:
        return _nest(self.values)

    def to_toml(self) -> str:
        import tomli_w

        return tomli_w.dumps(self.to_nested())

    def config_hash(self) -> str:
        """SHA-256 of the canonical values, the ccrobot version and a fingerprint of its code.

        The code fingerprint (every ``.py``, ``.toml`` and ``.urdf`` file of the
        installed package) makes ``reproduce`` recompute results produced by
        different code even when the version number did not change.
        """
        from ccrobot._version import __version__

        blob = json.dumps(
            {"values": self.values, "version": __version__, "code": code_fingerprint()},
            sort_keys=True,
        )
        return hashlib.sha256(blob.encode()).hexdigest()

    @property
    def control_period(self) -> float:
        return 1.0 / float(self.values["control.rate_hz"])

    @property
    def plant_substeps(self) -> int:
        return int(round(self.control_period / float(self.values["plant.dt"])))

    def validate(self) -> None:
        """Cross-key checks (what single-key checks cannot see)."""
        v = self.values
        where = self.source
        period = 1.0 / v["control.rate_hz"]
        ratio = period / v["plant.dt"]
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ConfigError(
                f"{where}: control period 1/control.rate_hz = {period:g} s must be a positive integer multiple of plant.dt = {v['plant.dt']:g} s"
            )
        if v["duration"] < period:
            raise ConfigError(
                f"{where}: duration = {v['duration']:g} s is shorter than one control period ({period:g} s)"
            )
        if v["metrics.eval_end"] and v["metrics.eval_end"] <= v["metrics.eval_start"]:
            raise ConfigError(
                f"{where}: metrics.eval_end must be 0 (end of run) or > metrics.eval_start"
            )
        if v["metrics.eval_start"] >= v["duration"]:
            # keep short runs usable: the window then starts at 0
            pass
        for key, spec in SCHEMA.items():
            if spec.kind == "matrix" and spec.spd:
                val = v[key]
                matrix(val, len(val) if isinstance(val, list) else 1, f"{where}: {key}", spec.spd)
        modes = v["impedance.mode"]
        if "force" in modes and v["impedance.enabled"]:
            if v["environment.kind"] == "none":
                raise ConfigError(
                    f"{where}: impedance.mode has a force axis but environment.kind = 'none' (force control needs contact)"
                )
        if v["controller.type"] == "pd" and v["impedance.enabled"] and "force" in modes:
            pass


def defaults() -> ScenarioConfig:
    return ScenarioConfig({k: s.default for k, s in SCHEMA.items()})


def load_scenario_text(text: str, source: str) -> ScenarioConfig:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML ({exc})") from None
    flat = _flatten(data)
    vals = {k: s.default for k, s in SCHEMA.items()}
    for k, v in flat.items():
        if k not in SCHEMA:
            raise _unknown(k, source)
        vals[k] = _check_value(k, SCHEMA[k], v, source)
    cfg = ScenarioConfig(vals, source)
    cfg.validate()
    return cfg


def scenario_names() -> list[str]:
    """Names of the shipped scenarios."""
    d = resources.files("ccrobot") / "scenarios"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def load_scenario(
    name_or_path: str | Path, overrides: Mapping[str, Any] | None = None
) -> ScenarioConfig:
    """Load a shipped scenario by name or a TOML file, then apply ``overrides`` (dotted keys)."""
    s = str(name_or_path)
    p = Path(s)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise ConfigError(f"{s}: no such scenario file")
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{s}: cannot read ({exc})") from None
        cfg = load_scenario_text(text, s)
        if cfg.values["name"] == "custom":
            cfg = ScenarioConfig({**cfg.values, "name": p.stem}, s)
    else:
        names = scenario_names()
        if s not in names:
            close = difflib.get_close_matches(s, names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(
                f"unknown scenario {s!r}{hint}; available: {', '.join(names)} (or give a .toml path)"
            )
        text = (resources.files("ccrobot") / "scenarios" / f"{s}.toml").read_text(encoding="utf-8")
        cfg = load_scenario_text(text, f"scenario {s}")
    if overrides:
        cfg = cfg.with_overrides(overrides)
    return cfg


def parse_set_options(items: list[str] | None) -> dict[str, Any]:
    """``["a.b=1", ...]`` → ``{"a.b": 1}``; malformed items raise ConfigError."""
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE, e.g. --set controller.kp=400")
        k, _, v = item.partition("=")
        k = k.strip()
        if k not in SCHEMA:
            raise _unknown(k, "--set")
        out[k] = parse_set_value(v.strip())
    return out


def describe(cfg: ScenarioConfig) -> str:
    """Every key with its value, default and valid range (``ccrobot show``)."""
    lines = [f"# scenario {cfg.name} ({cfg.source})"]
    if cfg.values.get("description"):
        lines.append(f"# {cfg.values['description']}")
    w = max(len(k) for k in SCHEMA)
    for k, spec in SCHEMA.items():
        val = json.dumps(cfg.values[k])
        default = json.dumps(spec.default)
        mark = " " if cfg.values[k] == spec.default else "*"
        lines.append(
            f"{mark} {k:<{w}} = {val:<28} default {default:<22} valid: {spec.valid_text()} — {spec.doc}"
        )
    return "\n".join(lines)


Validator = Callable[[ScenarioConfig], None]
