"""Lewis NN impedance controller (paper Sections 3–4, eqs. 29–40).

The impedance filter (eqs. 23/24) gives the commanded trajectory ``x_c``;
the NN law tracks it:

.. math::

    e = x_c - x,\\quad r = \\dot e + Λ e,\\quad
    F = \\hat W^T σ(\\hat V^T y) + K_v r + ρ(\\lVert\\hat Z\\rVert_F + Z_M) r,

with the weights tuned online by (39)–(40) (:mod:`ccrobot.control.nn`),
zero initial weights and no offline training; ``F`` is mapped to the
actuators by the redundancy resolution. The law is
:func:`ccrobot.laws.nn.nn_task_force` (the compiled engine traces the same
function); this class holds the weights and the command generator. The
controller needs the nominal model only for kinematics (``q(x)`` and
``J``), not for dynamics.

Departures from the paper (options; the defaults are the paper's law):

* ``ρ`` may be given per axis (robustifying term ``diag(ρ)(‖Ẑ‖_F + Z_M) r``).
* ``task_scale`` ``s``: the law runs in scaled coordinates ``x' = s ⊙ x`` with
  the dual wrench ``F = s ⊙ F'`` (power ``F'ᵀẋ' = Fᵀẋ`` is preserved), so
  ``e' = s ⊙ e``, ``r' = s ⊙ r``, the NN input and the learning all use
  scaled quantities. The platform's rotational inertia (≈ 0.0054 kg m² at
  home) is ~300× smaller than the translational one (≈ 1.6 kg); in
  coordinates ``(x, y, L ψ)`` with ``L ≈ 0.06 m`` the yaw inertia becomes
  ``0.0054 / L² ≈ 1.5 kg`` and the paper's isotropic gains fit every axis.
  Without it, in free space, the paper's gains make the sampled yaw loop
  unstable at 1 kHz (task damping ``K_v + ρ Z_M = 20`` on 0.0054 kg m²:
  ``20 · T / 0.0054 ≈ 3.7 > 2``); with environment (44) attached
  (``M_e = 0.5`` on ψ) they are stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ccrobot.control.base import (
    CommandGenerator,
    ConfigurationTracker,
    RedundancyConfig,
    TorqueDistributor,
)
from ccrobot.control.nn import NNConfig, make_network
from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.nn import NNParams, nn_task_force
from ccrobot.model.robot import RobotModel
from ccrobot.types import FloatArray, Measurement


@dataclass(frozen=True)
class NNImpedanceConfig:
    """NN law gains plus per-axis robustifying gain and redundancy settings."""

    nn: NNConfig
    rho: tuple[float, ...] | float = 1.0
    task_scale: tuple[float, ...] | float = 1.0

    def rho_vector(self, n: int) -> FloatArray:
        v = np.atleast_1d(np.asarray(self.rho, dtype=float))
        if v.size == 1:
            v = np.full(n, v[0])
        if v.shape != (n,) or not np.all(np.isfinite(v)) or np.any(v < 0):
            raise ConfigError(f"controller.rho = {v.tolist()}: needs 1 or {n} finite entries >= 0")
        return v


class NNImpedanceController:
    """Lewis NN position tracker of the impedance-filtered trajectory."""

    def __init__(
        self,
        robot: RobotModel,
        config: NNImpedanceConfig,
        command: CommandGenerator,
        dt: float,
        redundancy: RedundancyConfig | None = None,
    ):
        self.robot = robot
        self.config = config
        self.command = command
        self.dt = dt
        n = robot.n_task
        self.n = n
        cfg = config.nn
        self.Lambda = cfg.lambda_vector(n)
        self.Kv = cfg.kv_vector(n)
        self.rho = config.rho_vector(n)
        s = np.atleast_1d(np.asarray(config.task_scale, dtype=float))
        self.scale = np.full(n, s[0]) if s.size == 1 else s
        if (
            self.scale.shape != (n,)
            or not np.all(np.isfinite(self.scale))
            or np.any(self.scale <= 0)
        ):
            raise ConfigError(
                f"controller.task_scale = {s.tolist()}: needs 1 or {n} finite entries > 0"
            )
        self.net = make_network(cfg, n)
        self.params = NNParams(
            Lambda=self.Lambda,
            Kv=self.Kv,
            rho=self.rho,
            scale=self.scale,
            ZM=cfg.ZM,
            eta1=cfg.eta1,
            eta2=cfg.eta2,
            k=cfg.k,
            n_task=n,
            n_hidden=cfg.n_hidden,
            input_mode=cfg.input_mode,
            angular=cfg.angular_coordinates,
            ablation=cfg.ablation,
            gravity=cfg.gravity_net,
        )
        self.distribute = TorqueDistributor(robot, redundancy)
        self.tracker = ConfigurationTracker(robot)
        self._sig: dict[str, FloatArray | float] = {}

    def reset(self, t0: float, measurement: Measurement) -> None:
        self.net.reset()
        self.tracker.reset(measurement.x)
        self.command.reset(t0, measurement)

    def task_force(self, t: float, m: Measurement) -> FloatArray:
        """Task wrench for this tick; advances the weights to the next tick."""
        xc, xc_dot, xc_ddot = self.command.step(t, m)
        F, weights, sig = nn_task_force(
            NUMPY, self.params, self.net.weights, m.x, m.xdot, xc, xc_dot, xc_ddot, self.dt
        )
        self.net.set_weight_list(weights)
        self._sig = {"xc": xc, **sig, "F_task": F}
        return F

    def step(self, t: float, measurement: Measurement) -> FloatArray:
        F = self.task_force(t, measurement)
        self.tracker.update(measurement.x)
        J = self.tracker.jacobian
        return self.distribute(t, J, F)

    def signals(self) -> dict[str, FloatArray | float]:
        sig = dict(self._sig)
        if self.command.estimators:
            sig["k_hat"] = self.command.k_hat.copy()
        return sig
