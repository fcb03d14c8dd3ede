r"""Discrete-time stability of the zero-weight closed loop of a scenario (issue 5).

Part of the experiment layer: it builds the scenario's controller with
:mod:`ccrobot.experiments.build` and reads the environment from the scenario
(``ccrobot.control`` knows no scenario).

The controllers run at the control period ``T`` (zero-order hold), and the
planar platform's yaw inertia is tiny (``M̄_ψψ ≈ 0.0054 kg m²`` at home
against ``≈ 1.6 kg`` in x, y), so a gain that is harmless in continuous time
can make the *sampled* loop unstable. This module builds the exact linear
discrete closed loop of a scenario about rest at the home pose and reports
its spectral radius ``max |eig|`` (``< 1``: asymptotically stable).

Linear model
------------
Plant (task space, about rest at the home pose; :class:`~ccrobot.model.RobotModel`
documents ``M̄ ẍ + h̄ = Jᵀτ − F``):

.. math::

    (\bar M + M_e)\, \ddot x = u - B_e \dot x - K_e (x - x_{env}),
    \qquad u = J^T τ,

with ``M̄`` the task inertia of the *plant* (the nominal model's, times
``plant.mass_scale``), and ``M_e, B_e, K_e`` of an attached
``environment.kind = "mass_spring_damper"`` (zeros for ``none``, a detached
environment or a wall out of contact; ``K_e = k n nᵀ``, ``B_e = b n nᵀ``,
``M_e = 0`` for a wall in contact). ``h̄`` is quadratic in ``ẋ`` and
vanishes to first order at rest. **Ignored:** joint friction (its
linearization only adds damping to the continuous plant), torque
saturation, sensor noise, and the stiffness estimator's dynamics on force
axes (its estimate only shifts the force-axis reference, a constant). The
redundancy resolution gives ``Jᵀτ = F_task`` exactly, so ``u`` is the
controller's task wrench.

Discretization: exact ZOH of the continuous plant over ``T``,
``expm([[A, B], [0, 0]] T)``, the same construction as
:class:`~ccrobot.control.impedance.ImpedanceFilter` (whose own ``(Φ, Γ)`` are
used for the filter).

Measured force. :meth:`ccrobot.sim.Plant.contact_force` evaluates
``F = M_e ẍ + B_e ẋ + K_e δ`` with the state at ``t_k`` and the torque held
over the *previous* period, so ``ẍ(t_k^-) = (M̄ + M_e)^{-1}(u_{k-1} − B_e ẋ_k
− K_e δ_k)``: the measured force carries a one-sample delayed copy of the
control through ``M_e``. The loop therefore has the state

.. math:: X_k = [δx_k,\; δ\dot x_k,\; u_{k-1},\; e_{f,k},\; \dot e_{f,k},\; \hat f_k],

(filter deviation ``e_f`` only with ``impedance.enabled``, ``f̂`` only with
``learning=True``) and ``X_{k+1} = A X_k`` exactly for the linear plant.

Controllers at zero weights (learning frozen unless ``learning=True``):

* NN (paper eqs. 35, 38 at ``Ŵ = V̂ = 0``) in scaled coordinates ``s``:
  ``u = s ⊙ (K_v + ρ Z_M) r'``, ``r' = s ⊙ (ė + Λ e)``, ``e = x_c − x``.
* FL-PD: ``u = M̄_{nom} (ẍ_c + K_v ė + K_p e) (+ F_meas)`` (``ë + K_v ė + K_p e = 0``
  in continuous time for a perfect model, sampled here).
* ``controller.type = "none"``: ``u = 0``; the free rigid body has the
  double eigenvalue 1 (marginal, spectral radius exactly 1).

Impedance filter perturbation (both modes): ``M_d \ddot e_f + B_d \dot e_f
+ K_d e_f = −G F`` with ``G = I`` on position axes and
``force_error_gain`` on force axes, ``δx_c = e_f``.

``learning=True`` adds the first-order effect of the weight update (39) at
zero weights: with ``V̂ = 0`` the hidden output is the constant ``σ̂_0``
(bias 1 and ``s(0) = 1/2``), so one control period of (39) changes ``f̂`` by
``T η_2 ‖σ̂_0‖² r'`` (an integral action on ``r'``); (40) and the
e-modification are second order. The gain is measured on the controller's
own network (one update with a tiny ``r``), so the linearization follows the
implemented scheme.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from ccrobot.control.registry import get_controller_type
from ccrobot.errors import ConfigError
from ccrobot.experiments.build import controller_from_config, robots_for, trajectory_from_config
from ccrobot.experiments.config import ScenarioConfig, matrix
from ccrobot.types import FloatArray

__all__ = [
    "ZeroWeightLoop",
    "closed_loop_matrix",
    "NYQUIST_MARGIN",
    "lowest_stable_rate",
    "plant_discretization",
    "rate_overrides",
    "scenario_loops",
    "spectral_radii",
    "stability_margins",
    "zero_weight_loop",
    "zero_weight_spectral_radius",
]


def plant_discretization(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray, T: float
) -> tuple[FloatArray, FloatArray]:
    """Exact ZOH of ``M ẍ + B ẋ + K x = u`` over ``T``.

    Args:
        mass: ``M`` (n, n), positive definite [kg, kg m²].
        damping: ``B`` (n, n) [N s/m].
        stiffness: ``K`` (n, n) [N/m].
        T: Sample time [s].

    Returns:
        ``(Φ, Γ)`` of ``[x; ẋ]_{k+1} = Φ [x; ẋ]_k + Γ u_k``: (2n, 2n), (2n, n).
    """
    n = mass.shape[0]
    Minv = np.linalg.inv(mass)
    aug = np.zeros((3 * n, 3 * n))
    aug[:n, n : 2 * n] = np.eye(n)
    aug[n : 2 * n, :n] = -Minv @ stiffness
    aug[n : 2 * n, n : 2 * n] = -Minv @ damping
    aug[n : 2 * n, 2 * n :] = Minv
    E = scipy.linalg.expm(aug * T)
    return E[: 2 * n, : 2 * n], E[: 2 * n, 2 * n :]


@dataclass(frozen=True)
class ZeroWeightLoop:
    """The linearized zero-weight discrete closed loop of a scenario.

    Attributes:
        scenario: Scenario name.
        controller: ``"nn"``, ``"pd"`` or ``"none"``.
        contact: ``"free"``, ``"attached"`` (mass-spring-damper), ``"wall"`` or a registered kind.
        period: Control period ``T`` [s].
        A: Discrete transition ``X_{k+1} = A X_k``, (N, N).
        blocks: State blocks in order, name → slice of ``X``
            (``x``, ``xdot``, ``u_prev``, and ``e_filter``, ``e_filter_dot``,
            ``f_hat`` when present).
        mass: Plant task inertia ``M̄ + M_e`` used, (n, n).
        env_damping: ``B_e`` used, (n, n).
        env_stiffness: ``K_e`` used, (n, n).
        eigenvalues: Eigenvalues of ``A``, (N,).
        spectral_radius: ``max |eig(A)|``.
        learning: Whether the first-order weight update is included.
    """

    scenario: str
    controller: str
    contact: str
    period: float
    A: FloatArray
    blocks: dict[str, slice]
    mass: FloatArray
    env_damping: FloatArray
    env_stiffness: FloatArray
    eigenvalues: FloatArray
    spectral_radius: float
    learning: bool = False

    @property
    def stable(self) -> bool:
        """``spectral_radius < 1`` (asymptotically stable)."""
        return self.spectral_radius < 1.0

    def initial_state(self, dx: FloatArray, dxdot: FloatArray | None = None) -> FloatArray:
        """State vector for a pose/velocity perturbation with everything else at rest, (N,)."""
        X = np.zeros(self.A.shape[0])
        X[self.blocks["x"]] = dx
        if dxdot is not None:
            X[self.blocks["xdot"]] = dxdot
        return X

    def simulate(self, X0: FloatArray, steps: int) -> FloatArray:
        """``X_0 … X_steps`` of the linear loop, (steps + 1, N)."""
        out = np.empty((steps + 1, X0.shape[0]))
        out[0] = X0
        for k in range(steps):
            out[k + 1] = self.A @ out[k]
        return out

    def summary(self) -> str:
        if abs(self.spectral_radius - 1.0) <= 1e-9:
            verdict = "marginal"
        else:
            verdict = "stable" if self.stable else "UNSTABLE"
        return (
            f"{self.scenario}: {self.controller} controller, {self.contact}, T = {self.period:g} s: "
            f"spectral radius {self.spectral_radius:.6f} ({verdict})"
        )


def closed_loop_matrix(
    *,
    mass: FloatArray,
    env_mass: FloatArray,
    env_damping: FloatArray,
    env_stiffness: FloatArray,
    T: float,
    K_pos: FloatArray,
    K_vel: FloatArray,
    K_acc: FloatArray,
    K_force: FloatArray,
    filter_matrices: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]
    | None = None,
    force_gain: FloatArray | None = None,
    learning: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> tuple[FloatArray, dict[str, slice]]:
    """Discrete closed loop of a linear task-space controller (module docstring).

    The controller is ``u = K_pos e + K_vel ė + K_acc ẍ_c + K_force F + K_f f̂``
    with ``e = x_c − x`` and ``x_c`` the (perturbed) filter output.

    Args:
        mass: Robot task inertia ``M̄`` (n, n).
        env_mass, env_damping, env_stiffness: ``M_e, B_e, K_e`` (n, n).
        T: Control period [s].
        K_pos, K_vel, K_acc, K_force: Controller gains (n, n).
        filter_matrices: ``(M_d, B_d, K_d, Φ_f, Γ_f)`` of the impedance filter, or ``None``.
        force_gain: ``G`` (n, n), filter forcing ``−G F`` (default ``I``).
        learning: ``(K_f, L, R)``: ``u += K_f f̂`` and ``f̂_{k+1} = f̂_k + L R_x [e; ė]``
            where ``R = [R_e, R_ė]`` (n, 2n) gives the learning signal
            ``r' = R_e e + R_ė ė``; ``None`` freezes the weights.

    Returns:
        ``(A, blocks)``.
    """
    n = mass.shape[0]
    I = np.eye(n)
    Mt = mass + env_mass
    blocks: dict[str, slice] = {}
    names = ["x", "xdot", "u_prev"]
    if filter_matrices is not None:
        names += ["e_filter", "e_filter_dot"]
    if learning is not None:
        names.append("f_hat")
    for i, name in enumerate(names):
        blocks[name] = slice(i * n, (i + 1) * n)
    N = n * len(names)

    def sel(name: str) -> FloatArray:
        C = np.zeros((n, N))
        C[:, blocks[name]] = I
        return C

    Cx, Cv, Cu = sel("x"), sel("xdot"), sel("u_prev")
    # measured force at t_k with the torque of the previous period (plant.contact_force)
    MeMt = env_mass @ np.linalg.inv(Mt)
    CF = (
        (env_stiffness - MeMt @ env_stiffness) @ Cx
        + (env_damping - MeMt @ env_damping) @ Cv
        + MeMt @ Cu
    )
    if filter_matrices is not None:
        Md, Bd, Kd, Phi_f, Gamma_f = filter_matrices
        G = I if force_gain is None else force_gain
        Ce, Ced = sel("e_filter"), sel("e_filter_dot")
        Cw = -G @ CF
        Cxc, Cxc_dot = Ce, Ced
        Cxc_ddot = np.linalg.solve(Md, Cw - Bd @ Ced - Kd @ Ce)
    else:
        Cxc = Cxc_dot = Cxc_ddot = np.zeros((n, N))
    Ce_track = Cxc - Cx
    Ced_track = Cxc_dot - Cv
    Cctrl = K_pos @ Ce_track + K_vel @ Ced_track + K_acc @ Cxc_ddot + K_force @ CF
    if learning is not None:
        K_f, L, R = learning
        Cctrl = Cctrl + K_f @ sel("f_hat")
    Phi_p, Gamma_p = plant_discretization(Mt, env_damping, env_stiffness, T)
    A = np.zeros((N, N))
    pv = slice(0, 2 * n)
    A[pv] = Phi_p @ np.vstack([Cx, Cv]) + Gamma_p @ Cctrl
    A[blocks["u_prev"]] = Cctrl
    if filter_matrices is not None:
        ef = slice(blocks["e_filter"].start, blocks["e_filter_dot"].stop)
        A[ef] = Phi_f @ np.vstack([Ce, Ced]) + Gamma_f @ Cw
    if learning is not None:
        A[blocks["f_hat"]] = sel("f_hat") + L @ (R[:, :n] @ Ce_track + R[:, n:] @ Ced_track)
    return A, blocks


def _environment(
    cfg: ScenarioConfig, robot: Any, contact: bool | None
) -> tuple[str, FloatArray, FloatArray, FloatArray]:
    n = robot.n_task
    Z = np.zeros((n, n))
    kind = cfg["environment.kind"]
    if kind == "mass_spring_damper" and cfg["environment.attached"]:
        return (
            "attached",
            matrix(cfg["environment.Me"], n, "environment.Me", "psd"),
            matrix(cfg["environment.Be"], n, "environment.Be", "psd"),
            matrix(cfg["environment.Ke"], n, "environment.Ke", "psd"),
        )
    if kind == "wall":
        from ccrobot.sim.builtin import wall_normal_from_config
        from ccrobot.sim.environment import wall_normal_in_task

        # the plant's normal in task coordinates (any position axes present; zero on angles)
        nn_ = wall_normal_in_task(wall_normal_from_config(cfg, robot), robot)
        if contact is None:
            contact = float(nn_ @ robot.home_pose) < float(cfg["environment.wall_offset"])
        if contact:
            P = np.outer(nn_, nn_)
            return (
                "wall",
                Z,
                float(cfg["environment.wall_damping"]) * P,
                float(cfg["environment.wall_stiffness"]) * P,
            )
    if kind not in ("none", "mass_spring_damper", "wall"):  # a registered kind: its linearization
        from ccrobot.experiments.build import environment_from_config

        env = environment_from_config(cfg, robot)
        if env is not None:
            bound = env.bind(robot)
            K, D = bound.linearization()
            Me = bound.mass if bound.mass is not None else Z
            return kind, np.asarray(Me, float), np.asarray(D, float), np.asarray(K, float)
    return "free", Z, Z.copy(), Z.copy()


def zero_weight_loop(
    cfg: ScenarioConfig, *, contact: bool | None = None, learning: bool = False
) -> ZeroWeightLoop:
    """The linearized zero-weight discrete closed loop of a scenario at the home pose.

    Args:
        cfg: Resolved scenario.
        contact: Wall scenarios only: linearize in contact (``True``) or in
            free space (``False``); default: whichever holds at the home pose.
        learning: Include the first-order weight update (39) (NN only).

    Returns:
        The :class:`ZeroWeightLoop` (matrix, eigenvalues, spectral radius).

    Raises:
        ConfigError: what building the scenario's controller raises.
    """
    robot = robots_for(cfg)
    n = robot.n_task
    T = cfg.control_period
    traj = trajectory_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, traj)
    s = float(cfg["plant.mass_scale"])
    plant_robot = robot if s == 1.0 else robot.with_mass_scale(s)
    Mbar = plant_robot.task_dynamics(plant_robot.q_home, np.zeros(n))[0]
    Mbar = 0.5 * (Mbar + Mbar.T)
    where, Me, Be, Ke = _environment(cfg, robot, contact)
    kind = cfg["controller.type"]
    filt = None
    G = None
    ct = get_controller_type(kind)
    if ct.stability is None:
        raise ConfigError(
            f"controller.type = {kind!r} provides no stability hook (ControllerType.stability)"
        )
    gains = ct.stability(ctrl, robot, T, learning)
    K_pos, K_vel, K_acc, K_force = gains.K_pos, gains.K_vel, gains.K_acc, gains.K_force
    learn = gains.learning
    command = getattr(ctrl, "command", None)
    if command is not None and command.filter is not None:
        f = command.filter
        Md, Bd, Kd = f.matrices
        Phi_f, Gamma_f = f.discrete_matrices
        filt = (Md, Bd, Kd, Phi_f, Gamma_f)
        g = np.where(command.force_mask, f.config.force_error_gain, 1.0)
        G = np.diag(g)
    A, blocks = closed_loop_matrix(
        mass=Mbar, env_mass=Me, env_damping=Be, env_stiffness=Ke, T=T,
        K_pos=K_pos, K_vel=K_vel, K_acc=K_acc, K_force=K_force,
        filter_matrices=filt, force_gain=G, learning=learn,
    )  # fmt: skip
    eig = np.linalg.eigvals(A)
    if not np.all(np.isfinite(eig)):  # pragma: no cover - defensive
        raise ConfigError(f"{cfg.name}: the linearized closed loop is not finite")
    return ZeroWeightLoop(
        scenario=cfg.name,
        controller=kind,
        contact=where,
        period=T,
        A=A,
        blocks=blocks,
        mass=Mbar + Me,
        env_damping=Be,
        env_stiffness=Ke,
        eigenvalues=eig,
        spectral_radius=float(np.max(np.abs(eig))),
        learning=learning,
    )


def zero_weight_spectral_radius(cfg: ScenarioConfig, *, contact: bool | None = None) -> float:
    """Spectral radius of the linearized zero-weight discrete closed loop (:func:`zero_weight_loop`).

    ``< 1``: the sampled loop is asymptotically stable about rest at home;
    ``> 1``: it is unstable (the run grows until saturation or divergence);
    exactly 1 for ``controller.type = "none"`` (free rigid body).
    """
    return zero_weight_loop(cfg, contact=contact).spectral_radius


# ---------------------------------------------------------------------------- sampling rate
def rate_overrides(rate_hz: float) -> dict[str, float]:
    """``control.rate_hz`` and a matching ``plant.dt`` (one plant step per control period)."""
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ConfigError(f"rate_hz: got {rate_hz!r}; must be a finite number > 0 [Hz]")
    return {"control.rate_hz": float(rate_hz), "plant.dt": 1.0 / float(rate_hz)}


def scenario_loops(cfg: ScenarioConfig, *, learning: bool = False) -> list[ZeroWeightLoop]:
    """The zero-weight loop of every contact state the scenario can be in.

    A wall scenario can be in free space and in contact: both linearizations
    (``"free"``, ``"wall"``); any other scenario has one (its contact label).
    """
    contacts = (False, True) if cfg["environment.kind"] == "wall" else (None,)
    return [zero_weight_loop(cfg, contact=c, learning=learning) for c in contacts]


def spectral_radii(cfg: ScenarioConfig) -> dict[str, float]:
    """Zero-weight spectral radius per contact state (:func:`scenario_loops`)."""
    return {loop.contact: loop.spectral_radius for loop in scenario_loops(cfg)}


#: Smallest real part a zero-weight eigenvalue may have for a rate to count as stable with
#: margin. A mode with ``z < −0.5`` lies near the Nyquist frequency: it flips sign every tick
#: and decays by less than half per tick, and friction and the torque limits (outside the
#: linear loop) keep exciting it. Measured on ``free_to_contact`` without ``task_scale``
#: (10 s): at 2 kHz (``z = −0.83``, spectral radius 0.997) 17314 saturation events and a
#: 16.8 mm maximum error; at 5 kHz (``z ≥ 0.27``) none and 7.3 mm.
NYQUIST_MARGIN = -0.5


def stability_margins(cfg: ScenarioConfig) -> tuple[float, float]:
    """``(worst spectral radius, smallest real part of an eigenvalue)`` over :func:`scenario_loops`."""
    loops = scenario_loops(cfg)
    return (
        max(loop.spectral_radius for loop in loops),
        min(float(np.min(loop.eigenvalues.real)) for loop in loops),
    )


def lowest_stable_rate(
    scenario: str,
    overrides: Mapping[str, Any],
    rates_hz: Sequence[float],
    min_real: float | None = NYQUIST_MARGIN,
) -> tuple[float | None, dict[float, float]]:
    """The lowest of ``rates_hz`` at which every zero-weight loop of the scenario is stable with margin.

    Stable with margin: spectral radius ``< 1`` and no eigenvalue with real part
    below ``min_real`` (:data:`NYQUIST_MARGIN`; ``None``: the spectral radius alone).

    Args:
        scenario: Shipped scenario name or TOML path.
        overrides: Dotted-key overrides (without the rate keys).
        rates_hz: Candidate control rates [Hz] (``plant.dt`` follows, :func:`rate_overrides`).
        min_real: Smallest allowed real part of an eigenvalue.

    Returns:
        ``(rate or None if none qualifies, {rate: worst spectral radius})``.
    """
    from ccrobot.experiments.config import load_scenario

    radii: dict[float, float] = {}
    for hz in sorted(float(r) for r in rates_hz):
        cfg = load_scenario(scenario, {**dict(overrides), **rate_overrides(hz)})
        radius, lowest = stability_margins(cfg)
        radii[hz] = radius
        if radius < 1.0 and (min_real is None or lowest >= min_real):
            return hz, radii
    return None, radii
