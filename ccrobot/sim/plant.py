"""``Plant``: the simulated "real robot" every controller is tested against.

State and dynamics
------------------
The state is the full tree ``(q, v)`` (``n_tree`` each) plus time. Every
evaluation solves the KKT system of the tree with all loop closures (the
in-plane rows ``c(q) = 0`` of :class:`~ccrobot.model.RobotModel`, two per
loop, full rank):

.. math::

    \\begin{bmatrix} M + J_t^T M_e J_t & J_c^T \\\\ J_c & 0 \\end{bmatrix}
    \\begin{bmatrix} \\ddot q \\\\ -\\lambda \\end{bmatrix}
    = \\begin{bmatrix} Q - h(q, v) - J_t^T M_e \\dot J_t v \\\\
                       -\\dot J_c v \\end{bmatrix},

    Q = B^T(\\tau_{sat} - \\tau_d(t)) - f_{tree}(v) - G^T f_{loop}(G v)
        - J_t^T F_r(x, \\dot x),

with ``M, h`` the tree mass matrix and Coriolis/gravity forces, ``B`` the
actuator selection, ``τ_d`` the disturbance of paper eq. (5) (it subtracts),
``f`` the joint friction (:mod:`ccrobot.laws.friction`), ``G`` the loop-joint
rate Jacobian and ``F = M_e ẍ + F_r`` the environment wrench
(:mod:`ccrobot.sim.environment`; an attached mass enters the inertia exactly,
``ẍ = J_t q̈ + J̇_t v``). Gravity: ``h`` holds the model's (−9.81 m/s² along
world z); the plant's own ``gravity`` (default the same) replaces it through
the gravity map, ``Q += s Γ(q)(g − g₀)`` (:mod:`ccrobot.laws.plant`). For a
planar robot in the horizontal plane gravity does no work and has no
potential-energy change.

Integration
-----------
Classical fourth-order Runge–Kutta on ``(q, v)`` (and the work ledger)
with a fixed step, default :data:`DEFAULT_DT` = 1 ms, the 1 kHz control
tick. RK4 was chosen by the accuracy requirement (task trajectory within
1e-6 m of a tight reference over 0.5 s). In a harsh case (constant torques
driving the 4RRR platform 0.16 m and 0.8 rad in 0.5 s, brushing a fully
stretched leg), against a DOP853 (rtol 1e-12) solution of the same tree ODE,
RK4 is 1.7e-9 m off at 1 ms and 3.4e-8 m at 2 ms; RK3 1.7e-7 / 1.4e-6 m and
Heun/midpoint 8e-6 / 3e-5 m. In the test case (0.17 m, 0.22 rad, 0.55 m/s)
RK4 at 1 ms agrees with an independent task-space reference to 9e-11 m, the
reference's own tolerance. A default above 1 ms would not save work in closed
loop (sub-steps never exceed a step's duration, here the control tick).
Cost: four KKT evaluations and one projection per ms, ≈ 0.3 ms of CPU per
simulated ms in this numpy/Pinocchio implementation
(:func:`ccrobot.sim.bench.bench_plant`), five times the 60 µs goal; a
:meth:`Plant.measure` between steps costs almost nothing because its
evaluation is reused as the next step's first RK4 stage. After
EVERY step the state is projected onto the constraint manifold: Newton
(minimum-norm corrections ``Δq = −J_c⁺ c``) until ``max|c| ≤``
:data:`NEWTON_TOLERANCE` (1e-12 m), then the kinetic-energy-metric velocity
projection ``v ← v − M⁻¹J_cᵀ(J_c M⁻¹ J_cᵀ)⁻¹ J_c v`` (it never increases the
kinetic energy). The loop residual therefore stays at ~1e-12 m (measured
≤ 1.4e-12 m over 10 s of excited motion), far below the required 1e-9 m.

Explicit integration needs ``h ρ`` small, where ``ρ`` is the spectral radius
of the linearized task-space system. The plant estimates it at the home pose
and at every reset pose and uses the sub-step

.. math:: h = \\min(dt,\\; 1.0/\\rho_{all},\\; 0.3/\\rho_{lin})

(:data:`STABILITY_LIMIT`, :data:`ACCURACY_LIMIT`): ``ρ_all`` includes the
Coulomb slopes ``F_c/ω_s``, which act only transiently near zero joint speed,
so only stability matters (RK4's stability region contains the left
half-disc of radius 2.6, and its amplification factor stays positive on the
negative real axis: no chatter); ``ρ_lin`` has the persistent linear terms
(viscous friction, environment stiffness and damping) whose decay must also
be accurate (RK4 decay error 3e-5 per step at ``h ρ = 0.3``). With the
shipped 4RRR, friction and the paper environment ``h = dt`` (``ρ_all ≈ 600
1/s``, ``dt ρ_all ≈ 0.6``); a massless damper ``Be = 100`` against the
0.0054 kg m² platform rotation (``ρ ≈ 2e4 1/s``) gets ~16 µs sub-steps,
and is correspondingly slow.

Torques, time and accounting
----------------------------
``step(tau_a, duration)`` holds ``tau_a`` constant (zero-order hold) for
``duration`` seconds in ``ceil(duration / substep)`` equal sub-steps.
Torques are clipped to the URDF effort limit; ``saturation_events`` counts
the ``step`` calls in which at least one actuator was clipped (one per call,
however many actuators or sub-steps). The disturbance is evaluated at every
RK stage time and is not clipped. The plant accumulates, with the same RK4
quadrature as the state, the actuator work ``∫ τ_satᵀ q̇_a``, the
disturbance work ``−∫ τ_dᵀ q̇_a``, the friction dissipation ``∫ Σ f ω`` and
the environment dissipation (:meth:`Plant.work`), so
``energy() − energy(0) = actuator + disturbance − friction − environment``
up to the integration error.

Mass changes
------------
``mass_scale = s`` multiplies every link mass and rotational inertia of the
plant (``RobotModel.with_mass_scale``), hence ``M`` and the Coriolis terms
``N`` by ``s``; friction is NOT scaled (it comes from the URDF joints). The
paper's "M and N reduced by 80 %" is ambiguous; experiments run both
``s = 0.2`` and ``s = 0.8``. Controllers keep their nominal model.

Divergence
----------
A non-finite state, a joint speed above :data:`MAX_JOINT_SPEED`, a singular
KKT matrix or a loop residual above :data:`DIVERGENCE_RESIDUAL` after the
projection raise :class:`~ccrobot.errors.SimulationDiverged` with ``t`` and
``state`` (the :class:`PlantState` at the start of the failing sub-step, the
plant is left in it) instead of returning NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError, ModelProblem, SimulationDiverged
from ccrobot.laws import plant as plant_law
from ccrobot.laws.actuation import applied_torque, clip_to_limit
from ccrobot.laws.friction import FRICTION_VELOCITY_SCALE, check_velocity_scale
from ccrobot.laws.integrator import rk4_step
from ccrobot.laws.plant import DIVERGENCE_RESIDUAL, MAX_JOINT_SPEED, NEWTON_TOLERANCE, Stage
from ccrobot.laws.xp import NUMPY
from ccrobot.model.robot import RobotModel
from ccrobot.model.terms import PinocchioTerms
from ccrobot.sim.disturbance import DisturbanceConfig
from ccrobot.sim.environment import BoundEnvironment
from ccrobot.sim.faults import FaultConfig
from ccrobot.sim.params import plant_params
from ccrobot.sim.sensors import SensorConfig, Sensors
from ccrobot.types import Measurement, TaskState

FloatArray = NDArray[np.float64]

#: Default (largest) integration step [s].
DEFAULT_DT = 1e-3
#: Largest ``substep · ρ`` (RK4 is stable up to ≈ 2.6 in every left-half-plane direction).
STABILITY_LIMIT = 1.0
#: Largest ``substep · ρ`` for the persistent linear terms (RK4 decay error 3e-5 per step at 0.3).
ACCURACY_LIMIT = 0.3


class _LockedTerms:
    """Robot terms with locked joints: extra holonomic rows ``q_i − q_lock = 0`` (brakes)."""

    def __init__(self, terms: PinocchioTerms, locks: NDArray[np.intp], values: FloatArray):
        self._t = terms
        self.n_tree, self.n_task, self.n_act = terms.n_tree, terms.n_task, terms.n_act
        self.n_c = terms.n_c + locks.size
        self.actuated_index = terms.actuated_index
        self._locks, self._values = locks, values
        self._E = np.zeros((locks.size, terms.n_tree))
        self._E[np.arange(locks.size), locks] = 1.0

    def stage_terms(self, q: FloatArray, v: FloatArray) -> Any:
        T = self._t.stage_terms(q, v)
        T.Jc = np.vstack([T.Jc, self._E])
        T.dc = np.concatenate([T.dc, np.zeros(self._locks.size)])
        return T

    def constraint(self, q: FloatArray) -> FloatArray:
        return np.concatenate([self._t.constraint(q), q[self._locks] - self._values])

    def constraint_jacobian(self, q: FloatArray) -> FloatArray:
        return np.vstack([self._t.constraint_jacobian(q), self._E])

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        return self._t.mass_matrix(q)


@dataclass(frozen=True)
class EnergyLedger:
    """Work and dissipation accumulated since the last reset [J].

    Attributes:
        actuator: ``∫ τ_satᵀ q̇_a dt`` (work of the saturated actuator torques).
        disturbance: ``−∫ τ_dᵀ q̇_a dt`` (work of the disturbance, which subtracts).
        friction: ``∫ Σ f(ω) ω dt ≥ 0`` over tree and loop joints (dissipated).
        environment: ``∫`` environment dissipation ``dt ≥ 0`` (dissipated).
    """

    actuator: float
    disturbance: float
    friction: float
    environment: float

    @property
    def net(self) -> float:
        """Energy change these terms predict: ``actuator + disturbance − friction − environment``."""
        return self.actuator + self.disturbance - self.friction - self.environment


@dataclass(frozen=True)
class PlantState:
    """Everything :meth:`Plant.set_state` needs to continue bit for bit.

    The environments are stateless (an attached one is a function of ``x``),
    so the state is the tree state, time, the held torque, the counters and
    the sensor noise stream.
    """

    t: float
    q: FloatArray
    v: FloatArray
    tau_applied: FloatArray
    saturation_events: int
    ledger: FloatArray
    rng_state: dict[str, Any]
    substep: float
    held_measurement: Measurement | None = None
    lock_q: dict[int, float] | None = None


def _float(value: Any, name: str) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {value!r}") from None
    return f


class Plant:
    """Constrained forward dynamics of a closed-chain robot with friction, disturbance, environment and sensors.

    Args:
        robot: The robot (the plant keeps its own Pinocchio data; with
            ``mass_scale != 1`` it uses a scaled copy).
        environment: :class:`~ccrobot.sim.MassSpringDamper`,
            :class:`~ccrobot.sim.Wall`, another environment with
            ``bind(robot)`` (:mod:`ccrobot.sim.registry`) or ``None`` (free space).
        friction: Joint friction from the URDF at tree and loop joints.
        mass_scale: Factor on every link mass and inertia (friction not scaled).
        disturbance: Actuator-torque disturbance ``τ_d(t)`` (paper eq. 5), or ``None``.
        sensors: Sensor noise/bias, or ``None`` (exact measurements).
        dt: Largest integration step [s] (RK4), default :data:`DEFAULT_DT`.
        saturate: Clip torques at the URDF effort limit.
        friction_velocity_scale: ``ω_s`` of the tanh Coulomb friction [rad/s].

    Attributes:
        robot: The plant's (possibly mass-scaled) model.
        t: Simulated time [s].
        dt: Requested largest step [s]; ``substep`` is the one actually used.
        saturation_events: Number of ``step`` calls in which a torque was clipped.
    """

    def __init__(
        self,
        robot: RobotModel,
        environment: Any = None,
        friction: bool = True,
        mass_scale: float = 1.0,
        disturbance: DisturbanceConfig | None = None,
        sensors: SensorConfig | None = None,
        dt: float = DEFAULT_DT,
        *,
        faults: FaultConfig | None = None,
        saturate: bool = True,
        friction_velocity_scale: float = FRICTION_VELOCITY_SCALE,
        gravity: ArrayLike | None = None,
    ):
        if not isinstance(robot, RobotModel):
            raise ConfigError(
                f"robot must be a RobotModel (ccrobot.load_robot), got {type(robot).__name__}"
            )
        if gravity is None:
            g = robot.gravity
        else:
            try:
                g = np.asarray(gravity, dtype=float)
            except (TypeError, ValueError):
                g = np.zeros(0)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise ConfigError(
                    f"gravity={gravity!r} must be 3 finite numbers (world x, y, z) [m/s²]"
                )
        #: The plant's gravity in world coordinates [m/s²] (the controllers' model keeps its own).
        self.gravity = g.copy()
        s = _float(mass_scale, "mass_scale")
        if not (math.isfinite(s) and s > 0):
            raise ConfigError(f"mass_scale={s} must be a finite number > 0")
        dt = _float(dt, "dt")
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError(f"dt={dt} must be a finite number > 0 [s]")
        if environment is not None and not callable(getattr(environment, "bind", None)):
            raise ConfigError(
                "environment must be MassSpringDamper, Wall, another environment with "
                f"bind(robot) (ccrobot.sim.registry) or None, got {type(environment).__name__}"
            )
        if disturbance is not None and not isinstance(disturbance, DisturbanceConfig):
            raise ConfigError(
                f"disturbance must be a DisturbanceConfig or None, got {type(disturbance).__name__}"
            )
        if sensors is not None and not isinstance(sensors, SensorConfig):
            raise ConfigError(
                f"sensors must be a SensorConfig or None, got {type(sensors).__name__}"
            )
        if robot.model.nq != robot.model.nv:
            raise ModelProblem(f"{robot.name}: the plant needs nq == nv (revolute trees)")

        if faults is not None and not isinstance(faults, FaultConfig):
            raise ConfigError(f"faults must be a FaultConfig or None, got {type(faults).__name__}")
        self.faults = faults if faults is not None else FaultConfig()
        self.faults.check(robot.n_act)
        self._held: Measurement | None = None
        self._lock_q: dict[int, float] = {}
        self._no_locks = np.zeros(0, dtype=np.intp)
        self.mass_scale = s
        self.robot = robot if s == 1.0 else robot.with_mass_scale(s)
        self.dt = dt
        self.saturate = bool(saturate)
        self.friction = bool(friction)
        self.friction_velocity_scale = check_velocity_scale(friction_velocity_scale)
        self.environment_config = environment
        self.disturbance = disturbance
        r = self.robot
        self._model = r.model
        self._data = r.model.createData()
        self.n_tree, self.n_act, self.n_task, self.n_loops = r.n_tree, r.n_act, r.n_task, r.n_loops
        self._nc = r.n_constraint_rows
        self._act = np.asarray(r.actuated_index, dtype=int)

        self._env: BoundEnvironment | None = (
            environment.bind(r) if environment is not None else None
        )
        self._Me = None if self._env is None else self._env.mass

        self._fc_tree = np.asarray(r.joint_friction, dtype=float)
        self._b_tree = np.asarray(r.joint_damping, dtype=float)
        self._fc_loop = np.asarray(r.loop_friction, dtype=float)
        self._b_loop = np.asarray(r.loop_damping, dtype=float)
        self._ws = self.friction_velocity_scale
        #: The plant law's parameters (built once; the compiled engine packs the same structure).
        self.params = plant_params(
            robot,
            self._env,
            friction=self.friction,
            velocity_scale=self._ws,
            mass_scale=s,
            disturbance=disturbance,
            faults=self.faults,
            saturate=self.saturate,
            gravity=tuple(float(v) for v in self.gravity),
        )
        # terms of the nominal robot: the law applies the mass scale
        self._terms = PinocchioTerms(robot)
        self.projection_unconverged = 0

        self._sensors = Sensors(
            sensors,
            {
                "x": self.n_task,
                "xdot": self.n_task,
                "q_a": self.n_act,
                "qdot_a": self.n_act,
                "force": self.n_task,
                "x_env": self.n_task,
            },
        )
        self._home_substep = self._stable_step(r.q_home)
        self._com_home = r.center_of_mass(r.q_home)

        self.t = 0.0
        self.saturation_events = 0
        self.substep = min(self.dt, self._home_substep)
        self._q = r.q_home.copy()
        self._v = np.zeros(self.n_tree)
        self._tau = np.zeros(self.n_act)
        self._ledger = np.zeros(4)
        self._version = 0
        self._stage_cache: tuple[int, Stage] | None = None
        self.reset()

    def _stable_step(self, q: FloatArray) -> float:
        """Largest stable and accurate RK4 step of the linearized task-space dynamics at ``q`` [s].

        ``min(STABILITY_LIMIT / ρ_all, ACCURACY_LIMIT / ρ_lin)``: ``ρ_all``
        includes the Coulomb slopes ``F_c/ω_s`` (only felt transiently, near
        zero joint speed, so only stability matters); ``ρ_lin`` has the
        persistent linear terms (viscous friction, environment stiffness and
        damping), whose decay RK4 must also resolve accurately for the energy
        balance.
        """
        r = self.robot
        n = self.n_task
        S = r.velocity_map_tree_from_task(q)
        Mbar, _ = r.task_dynamics(q, np.zeros(n))
        D_lin = np.zeros((n, n))
        D_coul = np.zeros((n, n))
        K = np.zeros((n, n))
        GS = r.loop_joint_rate_jacobian(q) @ S if self.n_loops else np.zeros((0, n))
        if self.friction:
            D_lin += S.T @ (self._b_tree[:, None] * S) + GS.T @ (self._b_loop[:, None] * GS)
            D_coul += S.T @ ((self._fc_tree / self._ws)[:, None] * S)
            D_coul += GS.T @ ((self._fc_loop / self._ws)[:, None] * GS)
        if self._env is not None:
            Ke, De = self._env.linearization()
            K += Ke
            D_lin += De
            if self._Me is not None:
                Mbar = Mbar + self._Me

        def rho(D: FloatArray) -> float:
            A = np.zeros((2 * n, 2 * n))
            A[:n, n:] = np.eye(n)
            A[n:, :n] = -np.linalg.solve(Mbar, K)
            A[n:, n:] = -np.linalg.solve(Mbar, D)
            return float(np.max(np.abs(np.linalg.eigvals(A))))

        r_all, r_lin = rho(D_lin + D_coul), rho(D_lin)
        h_all = STABILITY_LIMIT / r_all if r_all > 0 else math.inf
        h_lin = ACCURACY_LIMIT / r_lin if r_lin > 0 else math.inf
        return min(h_all, h_lin)

    # ------------------------------------------------------------------ dynamics
    def _terms_now(self, t: float) -> Any:
        """The robot terms, with the engaged locks' rows appended."""
        locks = self._lock_index(t)
        if not locks.size:
            return self._terms
        return _LockedTerms(self._terms, locks, np.array([self._lock_q[int(i)] for i in locks]))

    def _stage(self, t: float, q: FloatArray, v: FloatArray) -> Stage:
        """Everything of one dynamics evaluation that does not depend on ``τ_a`` (the plant law).

        The KKT system is factored here; the torque enters only the
        right-hand side (:meth:`_solve`). Every evaluation takes this same
        path, so a stage reused from a measurement is bit-identical to a fresh one.
        """
        st = plant_law.stage(NUMPY, self._terms_now(t), self.params, t, q, v)
        if not st.ok:
            raise SimulationDiverged(
                f"at t={t:.6g} s: {plant_law.FAIL_MESSAGES[4][1]}",
                t=t,
                state=self.get_state(),
            )
        return st

    def _solve(self, st: Stage, tau: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Tree acceleration and powers (actuator, disturbance, friction, environment) [W] for ``tau``."""
        qdd, _ = plant_law.acceleration(NUMPY, self.params, st, tau, self.n_tree)
        va = v[self._act]
        P = np.array([tau @ va, -(st.tau_d @ va), st.P_friction, st.P_environment])
        return qdd, P

    def _current_stage(self) -> Stage:
        """The stage at the current state (cached until the state changes; reused by the next step)."""
        c = self._stage_cache
        if c is not None and c[0] == self._version:
            return c[1]
        st = self._stage(self.t, self._q, self._v)
        self._stage_cache = (self._version, st)
        return st

    def _project(
        self, q: FloatArray, v: FloatArray, t: float
    ) -> tuple[FloatArray, FloatArray, float]:
        """The plant law's projection (:func:`ccrobot.laws.plant.project`), with the divergence checks."""
        if not self.n_loops and not self._lock_q:
            return q, v, 0.0
        q, v, res, ok = plant_law.project(NUMPY, self._terms_now(t), self.params, q, v)
        res = float(res)
        if not math.isfinite(res) or res > DIVERGENCE_RESIDUAL:
            raise SimulationDiverged(
                f"loop residual {res:.3g} m after projection at t={t:.6g} s "
                f"(limit {DIVERGENCE_RESIDUAL:g} m)",
                t=t,
                state=self.get_state(),
            )
        if not ok:
            raise SimulationDiverged(
                f"singular constraint Jacobian at t={t:.6g} s (velocity projection)",
                t=t,
                state=self.get_state(),
            )
        if res > NEWTON_TOLERANCE:
            self.projection_unconverged += 1
        return q, v, res

    def _rk4(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        tau: FloatArray,
        h: float,
        st1: Stage | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """One RK4 step of ``(q, v)`` and the work ledger (:func:`ccrobot.laws.integrator.rk4_step`).

        Returns ``(q_new, v_new, ΔW)``; ``st1`` is a cached first stage.
        """

        def accel(qi: FloatArray, vi: FloatArray, ti: float, st: Stage | None = None):
            a, P = self._solve(st if st is not None else self._stage(ti, qi, vi), tau, vi)
            return a, 1.0, P

        first = accel(q, v, t, st1) if st1 is not None else None
        qn, vn, _, dW = rk4_step(accel, q, v, t, h, first)
        return qn, vn, dW

    # ------------------------------------------------------------------ inputs
    def _check_tau(self, tau_a: ArrayLike) -> FloatArray:
        try:
            tau = np.array(tau_a, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"tau_a must be {self.n_act} actuator torques, got {tau_a!r}"
            ) from None
        if tau.shape != (self.n_act,):
            raise ConfigError(
                f"tau_a must have shape ({self.n_act},) for actuators {list(self.robot.actuated_joint_names)}, "
                f"got {tau.shape}"
            )
        if not np.all(np.isfinite(tau)):
            raise ConfigError(f"tau_a must be finite, got {tau.tolist()}")
        return tau

    def _saturate(self, tau: FloatArray) -> tuple[FloatArray, bool]:
        clipped = clip_to_limit(NUMPY, self.params.actuation, tau)
        return clipped, bool((clipped != tau).any())

    # ------------------------------------------------------------------ public API
    def reset(self, x: ArrayLike | None = None, xdot: ArrayLike | None = None) -> None:
        """Put the robot at task pose ``x`` with task velocity ``xdot`` at ``t = 0``.

        Args:
            x: Task pose, shape (n_task,) [m, rad]; default the home pose.
            xdot: Task velocity, shape (n_task,); default zero.

        Also zeroes the counters and the work ledger, forgets the held
        torque and restarts the sensor noise stream from its seed.

        Raises:
            ConfigError: bad shapes or non-finite values.
            UnreachablePose: no loop-closing configuration reaches ``x``.
        """
        r = self.robot
        xv = np.array(r.home_pose if x is None else x, dtype=float)
        if xv.shape != (self.n_task,) or not np.all(np.isfinite(xv)):
            raise ConfigError(
                f"x must be {self.n_task} finite numbers {r.task_coordinates}, got {xv.tolist()}"
            )
        xd = np.zeros(self.n_task) if xdot is None else np.array(xdot, dtype=float)
        if xd.shape != (self.n_task,) or not np.all(np.isfinite(xd)):
            raise ConfigError(f"xdot must be {self.n_task} finite numbers, got {xd.tolist()}")
        q = r.inverse_kinematics(xv)
        v = r.velocity_map_tree_from_task(q) @ xd
        self.substep = min(self.dt, self._home_substep, self._stable_step(q))
        self._q, self._v = q, v
        self.t = 0.0
        self.saturation_events = 0
        self._tau = np.zeros(self.n_act)
        self._ledger = np.zeros(4)
        self._held = None
        self._lock_q = {}
        self._sensors.reseed()
        self._version += 1

    def step(self, tau_a: ArrayLike, duration: float) -> None:
        """Advance by ``duration`` with ``tau_a`` held constant (ZOH).

        Args:
            tau_a: Actuator torques, shape (n_act,) [N m]; clipped at the
                effort limit when ``saturate``.
            duration: Positive time [s]; split into ``ceil(duration/substep)``
                equal RK4 sub-steps.

        Raises:
            ConfigError: non-finite or wrongly shaped torques, bad duration.
            SimulationDiverged: see the module docstring.
        """
        tau = self._check_tau(tau_a)
        dur = _float(duration, "duration")
        if not (math.isfinite(dur) and dur > 0):
            raise ConfigError(f"duration={dur} must be a finite number > 0 [s]")
        tau, clipped = self._effective_torque(tau)
        if clipped:
            self.saturation_events += 1
        self._tau = tau
        if self.faults.actuators:
            self._engage_locks(self.t)
        n_sub = max(1, math.ceil(dur / self.substep - 1e-9))
        h = dur / n_sub
        t0 = self.t
        c = self._stage_cache
        st1 = c[1] if c is not None and c[0] == self._version else None
        for i in range(n_sub):
            t = t0 + i * h
            qn, vn, dW = self._rk4(t, self._q, self._v, tau, h, st1)
            st1 = None
            t_end = t0 + (i + 1) * h if i + 1 < n_sub else t0 + dur
            if not math.isfinite(float(qn.sum() + vn.sum())):  # NaN and inf propagate through sums
                raise SimulationDiverged(
                    f"non-finite state at t={t_end:.6g} s", t=t_end, state=self.get_state()
                )
            qn, vn, _ = self._project(qn, vn, t_end)
            speed = float(np.abs(vn).max())
            if not speed <= MAX_JOINT_SPEED:
                raise SimulationDiverged(
                    f"joint speed {speed:.3g} rad/s exceeds {MAX_JOINT_SPEED:g} rad/s at t={t_end:.6g} s",
                    t=t_end,
                    state=self.get_state(),
                )
            self._q, self._v = qn, vn
            self._ledger = self._ledger + dW
            self.t = t_end
            self._version += 1

    def _lock_index(self, t: float) -> NDArray[np.intp]:
        """Tree indices of the engaged locks (a lock engages at the start of the first step at ``t ≥`` its onset)."""
        if not self._lock_q:
            return self._no_locks
        return np.array(sorted(self._lock_q), dtype=np.intp)

    def _engage_locks(self, t: float) -> None:
        """Record the lock angle of joints whose lock starts now."""
        for a in self.faults.locked(t):
            i = int(self._act[a])
            if i not in self._lock_q:
                self._lock_q[i] = float(self._q[i])
                self._version += 1  # the dynamics changed: drop the cached stage

    def _effective_torque(self, tau: FloatArray) -> tuple[FloatArray, bool]:
        """Torque the actuators produce for the command ``tau``: faults, then saturation (and reduced limits)."""
        tau, clipped = applied_torque(NUMPY, self.params.actuation, self.t, tau)
        return tau, bool(clipped)

    def dynamics(self, t: float, q: ArrayLike, v: ArrayLike, tau_applied: ArrayLike) -> FloatArray:
        """Tree acceleration ``q̈`` at ``(t, q, v)`` for the applied torque (one RK4 stage; no caching)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        return self._solve(self._stage(t, q, v), np.asarray(tau_applied, dtype=float), v)[0]

    def applied_torque(self, tau_a: ArrayLike) -> FloatArray:
        """What the actuators would produce now for the command ``tau_a`` (faults, saturation), no side effects."""
        return self._effective_torque(self._check_tau(tau_a))[0]

    def constraint_forces(self, tau_a: ArrayLike | None = None) -> FloatArray:
        """Loop-closure multipliers at the current state, one per kept closure row, shape (n_c,).

        Entry ``i`` belongs to row ``robot.closure.row_labels[i]`` (``"loop[k]"``);
        its unit is N for a position row and N m for an angular row
        (``robot.closure.row_units``: m → N, rad → N m). A position row's
        multiplier is the world-axis force that the cut exerts on its ``link1``
        side (the ``link2`` side feels the opposite); they are the KKT
        multipliers, the tree feels ``J_cᵀ f``. ``tau_a`` is the commanded
        torque (faults and saturation applied as in :meth:`step`); default the
        torque held by the last step.
        """
        tau = self._tau if tau_a is None else self._effective_torque(self._check_tau(tau_a))[0]
        st = self._current_stage()
        _, mu = plant_law.acceleration(NUMPY, self.params, st, tau, self.n_tree)
        return -mu[: self._nc]

    def constraint_force_labels(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """``(labels, units)`` of :meth:`constraint_forces`: ``"loop[k]"`` and ``"N"``/``"N m"``."""
        units = tuple("N" if u == "m" else "N m" for u in self.robot.closure.row_units)
        return self.robot.closure.row_labels, units

    def tree_acceleration(self, tau_a: ArrayLike) -> FloatArray:
        """Instantaneous tree acceleration ``q̈`` for ``tau_a`` (saturated, not counted), shape (n_tree,)."""
        tau, _ = self._saturate(self._check_tau(tau_a))
        return self._solve(self._current_stage(), tau, self._v)[0]

    def task_acceleration(self, tau_a: ArrayLike) -> FloatArray:
        """Instantaneous task acceleration ``ẍ = J_t q̈ + J̇_t v`` at the current state, shape (n_task,).

        Includes friction, disturbance (at the current ``t``), environment
        and saturation like :meth:`step`; no side effects.
        """
        tau, _ = self._saturate(self._check_tau(tau_a))
        st = self._current_stage()
        return st.Jt @ self._solve(st, tau, self._v)[0] + st.dt

    def contact_force(self) -> FloatArray:
        """Wrench ``F`` the end-effector exerts on the environment now, shape (n_task,) [N, N m].

        Uses the torque held by the last :meth:`step` (zeros after a reset)
        for the attached mass term ``M_e ẍ``; zeros in free space.
        """
        if self._env is None:
            return np.zeros(self.n_task)
        st = self._current_stage()
        if self._Me is None:
            return st.Fr.copy()
        qdd = self._solve(st, self._tau, self._v)[0]
        return plant_law.contact_wrench(NUMPY, self.params, st, qdd)

    def task_state(self) -> TaskState:
        """Exact task pose and velocity (no sensor model)."""
        st = self._current_stage()
        return TaskState(x=st.x.copy(), xdot=st.xdot.copy())

    def measure(self) -> Measurement:
        """Sensor readings at the current time (noise and bias per :class:`SensorConfig`).

        ``force`` is :meth:`contact_force`; ``x_env`` is the rest pose of a
        :class:`~ccrobot.sim.MassSpringDamper`, the contact pose of a
        :class:`~ccrobot.sim.Wall` (task pose projected onto its surface) or
        the robot's home pose in free space. The dynamics evaluation it needs
        is reused as the first RK4 stage of the next :meth:`step`, so
        measuring is nearly free.
        """
        dropout = self.faults.dropout
        if dropout is not None and dropout.active(self.t) and self._held is not None:
            h = self._held
            return Measurement(self.t, h.x, h.xdot, h.q_a, h.qdot_a, h.force, h.x_env)
        st = self._current_stage()
        x = st.x
        F = self.contact_force()
        x_env = np.array(self.params.environment.pose(NUMPY, x), dtype=float)
        s = self._sensors
        m = Measurement(
            t=self.t,
            x=s.apply("x", x.copy()),
            xdot=s.apply("xdot", st.xdot.copy()),
            q_a=s.apply("q_a", self._q[self._act].copy()),
            qdot_a=s.apply("qdot_a", self._v[self._act].copy()),
            force=s.apply("force", F),
            x_env=s.apply("x_env", x_env),
        )
        self._held = m
        return m

    def energy(self) -> float:
        """Kinetic energy of robot and attached environment mass + gravity and environment potentials [J].

        The gravity potential is ``−s m gᵀ (com(q) − com(q_home))`` (zero at home;
        zero everywhere for a planar robot in the horizontal plane).
        """
        M = self.robot.mass_matrix(self._q)
        E = 0.5 * float(self._v @ M @ self._v)
        r = self.robot  # its masses carry the mass scale
        dcom = r.center_of_mass(self._q) - self._com_home
        E -= r.total_mass * float(self.gravity @ dcom)
        if self._env is not None:
            st = self._current_stage()
            if self._Me is not None:
                E += 0.5 * float(st.xdot @ self._Me @ st.xdot)
            E += float(self.params.environment.potential(NUMPY, st.x))
        return E

    def work(self) -> EnergyLedger:
        """Work and dissipation accumulated since the last reset (RK4 quadrature)."""
        a, d, f, e = (float(w) for w in self._ledger)
        return EnergyLedger(actuator=a, disturbance=d, friction=f, environment=e)

    def constraint_residual(self) -> float:
        """Largest loop-closure position mismatch of the current state [m]."""
        return self.robot.constraint_residual(self._q)

    @property
    def q(self) -> FloatArray:
        """Tree configuration, shape (n_tree,) (a copy)."""
        return self._q.copy()

    @property
    def v(self) -> FloatArray:
        """Tree velocity, shape (n_tree,) (a copy)."""
        return self._v.copy()

    @property
    def tau_applied(self) -> FloatArray:
        """Saturated torque held by the last step, shape (n_act,) [N m] (a copy)."""
        return self._tau.copy()

    def get_state(self) -> PlantState:
        """Snapshot for :meth:`set_state` (time, tree state, counters, sensor stream)."""
        return PlantState(
            t=self.t,
            q=self._q.copy(),
            v=self._v.copy(),
            tau_applied=self._tau.copy(),
            saturation_events=self.saturation_events,
            ledger=self._ledger.copy(),
            rng_state=self._sensors.get_rng_state(),
            substep=self.substep,
            held_measurement=self._held,
            lock_q=dict(self._lock_q),
        )

    def set_state(self, state: PlantState) -> None:
        """Restore a :meth:`get_state` snapshot bit for bit."""
        if not isinstance(state, PlantState):
            raise ConfigError(
                f"state must be a PlantState from Plant.get_state(), got {type(state).__name__}"
            )
        if (
            state.q.shape != (self.n_tree,)
            or state.v.shape != (self.n_tree,)
            or state.tau_applied.shape != (self.n_act,)
        ):
            raise ConfigError("state does not belong to this robot (shape mismatch)")
        self.t = float(state.t)
        self._q = state.q.copy()
        self._v = state.v.copy()
        self._tau = state.tau_applied.copy()
        self.saturation_events = int(state.saturation_events)
        self._ledger = state.ledger.copy()
        self._sensors.set_rng_state(state.rng_state)
        self.substep = float(state.substep)
        self._held = state.held_measurement
        self._lock_q = dict(state.lock_q or {})
        self._version += 1

    def __repr__(self) -> str:
        env = (
            type(self.environment_config).__name__
            if self.environment_config is not None
            else "free space"
        )
        return (
            f"Plant({self.robot.name!r}, {env}, friction={self.friction}, mass_scale={self.mass_scale}, "
            f"dt={self.dt:g}, substep={self.substep:.3g}, t={self.t:.6g})"
        )


__all__ = ["DEFAULT_DT", "EnergyLedger", "Plant", "PlantState"]
