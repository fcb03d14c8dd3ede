"""The shipped controller types, registered in :mod:`ccrobot.control.registry`: ``pd``, ``nn``, ``none``.

Each entry holds the type's ``controller.*`` keys, its builder and its
zero-weight linearization (the stability hook). The compiled engine traces
these three itself (``engine="builtin"``: :mod:`ccrobot.engine.controller`,
from the same laws).
"""

from __future__ import annotations

import numpy as np

from ccrobot.control.flpd import FLPDConfig, FLPDController
from ccrobot.control.nn import NNConfig, input_size
from ccrobot.control.nn_impedance import NNImpedanceConfig, NNImpedanceController
from ccrobot.control.registry import (
    BuildContext,
    ControllerType,
    LinearGains,
    register_controller,
    zero_gains,
)
from ccrobot.control.zero import ZeroController
from ccrobot.errors import CcrobotError, ConfigError
from ccrobot.keys import Key, vector
from ccrobot.laws.metrics import ANGLE_COORDINATES, POSITION_COORDINATES
from ccrobot.laws.nn import ABLATIONS
from ccrobot.model.robot import RobotModel

#: Values of ``controller.gravity_net``.
GRAVITY_NET_CHOICES = ("auto", "on", "off")
#: ``gravity_in_task``: task gravity below this fraction of the robot's weight counts as none.
GRAVITY_RTOL = 1e-9

#: ``controller.kv`` is shared by FL-PD and the NN (one definition).
_KV = {
    "controller.kv": Key(
        10.0,
        "vector",
        "FL-PD derivative gain [1/s]; NN: gain Kv on r [N s/m]",
        lo=0.0,
        lo_open=True,
    ),
}

PD_KEYS: dict[str, Key] = {
    "controller.kp": Key(200.0, "vector", "FL-PD proportional gain [1/s^2]", lo=0.0, lo_open=True),
    **_KV,
    "controller.force_feedforward": Key(
        False, "bool", "FL-PD: add the measured contact force to the task wrench"
    ),
}

NN_KEYS: dict[str, Key] = {
    **_KV,
    "controller.lambda": Key(
        100.0,
        "vector",
        "NN: filtered-error gain Lambda [1/s] (r = e_dot + Lambda e)",
        lo=0.0,
        lo_open=True,
    ),
    "controller.rho": Key(1.0, "vector", "NN: robustifying gain rho (eq. 38)", lo=0.0),
    "controller.zm": Key(10.0, "float", "NN: weight bound Z_M (eq. 38)", lo=0.0),
    "controller.eta1": Key(50.0, "float", "NN: learning rate of V (eq. 40)", lo=0.0),
    "controller.eta2": Key(10.0, "float", "NN: learning rate of W (eq. 39)", lo=0.0),
    "controller.k": Key(0.1, "float", "NN: e-modification gain k", lo=0.0),
    "controller.task_scale": Key(
        1.0,
        "vector",
        "NN: per-axis coordinate scale s: the law works in s*x with the wrench F = s*F', so it multiplies every gain of that axis by s^2 (a gain change, not only a change of coordinates); e.g. [1, 1, 0.06] multiplies the yaw gains by 0.0036 [m/rad on yaw]",
        lo=0.0,
        lo_open=True,
    ),
    "controller.hidden": Key(10, "int", "NN: hidden sigmoid neurons", lo=1),
    "controller.preprocess": Key(
        "preprocessed",
        "str",
        "NN input y: paper eq. (34), or (xd_dot + Lambda e), (xd_ddot + Lambda e_dot) in place of e, e_dot (paper Sec. 4)",
        choices=("paper", "preprocessed"),
    ),
    "controller.angle_features": Key(
        False, "bool", "NN: sin/cos of the angle coordinates (roll pitch yaw present) in the input"
    ),
    "controller.partitioned": Key(
        False,
        "bool",
        "NN: one 2-layer NN per term of eq. (33): inertia, Coriolis, friction (and gravity, controller.gravity_net)",
    ),
    "controller.gravity_net": Key(
        "auto",
        "str",
        "NN, partitioned: a fourth NN for the gravity term of eq. (33); auto = when gravity does work in the task on the nominal model (the Delta; not the planar robots, where it is zero)",
        choices=GRAVITY_NET_CHOICES,
    ),
    "controller.ablation": Key(
        "none",
        "str",
        "NN learning ablation: none (paper eq. 35), no_fhat (weights tuned, f_hat left out of F), fixed_robust_gain (robust gain rho*Z_M instead of rho*(||Z|| + Z_M))",
        choices=ABLATIONS,
    ),
}


def build_pd(ctx: BuildContext) -> FLPDController:
    """The paper's feedback-linearized PD (Fig. 2) from ``controller.kp/kv/force_feedforward``."""
    cfg, n = ctx.cfg, ctx.robot.n_task
    kp = vector(cfg["controller.kp"], n, "controller.kp")
    kv = vector(cfg["controller.kv"], n, "controller.kv")
    return FLPDController(
        ctx.robot,
        FLPDConfig(tuple(kp), tuple(kv), bool(cfg["controller.force_feedforward"])),
        ctx.command,
        ctx.redundancy,
    )


def gravity_in_task(robot: RobotModel) -> bool:
    """Whether gravity does work in the task of the nominal model: ``Ḡ(x) ≠ 0`` (paper eq. 33).

    ``Ḡ`` is the task wrench at rest (``h̄(x, 0)``), evaluated at the home pose and at
    a displaced pose (position axes + 0.2 L, angles + 0.1 rad, ``L`` the characteristic
    length; a gravity equilibrium at home does not hide it); it counts when it exceeds
    :data:`GRAVITY_RTOL` times the robot's weight. False for the planar robots (their
    plane is horizontal), true for the Delta.
    """
    weight = float(np.linalg.norm(robot.gravity)) * sum(float(I.mass) for I in robot.model.inertias)
    if not weight > 0:
        return False
    home = np.array(robot.home_pose, dtype=float)
    step = np.array(
        [
            0.2 * robot.characteristic_length if c in POSITION_COORDINATES else 0.1
            for c in robot.task_coordinates
        ]
    )
    zero = np.zeros(robot.n_task)
    configs = [robot.q_home]
    try:
        configs.append(robot.inverse_kinematics(home + step))
    except CcrobotError:  # the displaced pose is out of reach: home alone decides
        pass
    for q in configs:
        g_task = robot.task_dynamics(q, zero)[1]
        if float(np.linalg.norm(g_task)) > GRAVITY_RTOL * weight:
            return True
    return False


def angle_axes(robot: RobotModel) -> tuple[int, ...]:
    """Task indices of the angle coordinates (``roll pitch yaw`` present)."""
    return tuple(i for i, c in enumerate(robot.task_coordinates) if c in ANGLE_COORDINATES)


def build_nn(ctx: BuildContext) -> NNImpedanceController:
    """The Lewis NN impedance controller from its ``controller.*`` keys."""
    cfg, robot = ctx.cfg, ctx.robot
    n = robot.n_task
    lam = vector(cfg["controller.lambda"], n, "controller.lambda")
    kv = vector(cfg["controller.kv"], n, "controller.kv")
    rho = vector(cfg["controller.rho"], n, "controller.rho")
    partitioned = bool(cfg["controller.partitioned"])
    mode = "partitioned" if partitioned else cfg["controller.preprocess"]
    angular = angle_axes(robot) if cfg["controller.angle_features"] else ()
    choice = cfg["controller.gravity_net"]
    if choice == "on" and not partitioned:
        raise ConfigError(
            "controller.gravity_net = 'on' needs controller.partitioned = true "
            "(a single network learns gravity with the rest of f)"
        )
    gravity = partitioned and (choice == "on" or (choice == "auto" and gravity_in_task(robot)))
    nn = NNConfig(
        n_hidden=int(cfg["controller.hidden"]),
        Lambda=tuple(lam),
        Kv=tuple(kv),
        rho=float(np.max(rho)),
        ZM=float(cfg["controller.zm"]),
        eta1=float(cfg["controller.eta1"]),
        eta2=float(cfg["controller.eta2"]),
        k=float(cfg["controller.k"]),
        input_mode=mode,
        angular_coordinates=angular,
        ablation=str(cfg["controller.ablation"]),
        gravity_net=gravity,
    )
    scale = vector(cfg["controller.task_scale"], n, "controller.task_scale")
    return NNImpedanceController(
        robot, NNImpedanceConfig(nn, tuple(rho), tuple(scale)), ctx.command, ctx.dt, ctx.redundancy
    )


def build_none(ctx: BuildContext) -> ZeroController:
    """No control: zero torques."""
    return ZeroController(ctx.robot.n_act)


def nn_gains(ctrl: NNImpedanceController, robot, T: float, learning: bool) -> LinearGains:
    """The NN at zero weights (paper eqs. 35, 38): ``u = s ⊙ (K_v + ρ Z_M) r'``, ``r' = s ⊙ (ė + Λ e)``.

    With ``learning`` the first-order coupling of the weight update (39) (its
    gain per unit ``r`` from one update step at ``y = 0``).
    """
    n = robot.n_task
    S = np.diag(ctrl.scale)
    D = np.diag(ctrl.Kv + ctrl.rho * ctrl.config.nn.ZM)
    Lam = np.diag(ctrl.Lambda)
    K_vel = S @ D @ S
    K_pos = K_vel @ Lam
    Z = np.zeros((n, n))
    learn = None
    if learning:
        nncfg = ctrl.config.nn
        y = np.zeros(input_size(n, nncfg.input_mode, nncfg.angular_coordinates))
        L = np.zeros((n, n))
        eps = 1e-9
        for i in range(n):
            ctrl.net.reset()
            r = np.zeros(n)
            r[i] = eps
            ctrl.net.update(y, r, T, nncfg.eta1, nncfg.eta2, nncfg.k)
            L[:, i] = ctrl.net.forward(y) / eps
        ctrl.net.reset()
        # eta2 = 0 freezes W exactly: no learning state (it would be a spurious eigenvalue 1)
        # "no_fhat" leaves f_hat out of the force: the update does not reach the loop
        learn = (
            (S, L, np.hstack([S @ Lam, S])) if np.any(L) and nncfg.ablation != "no_fhat" else None
        )
    return LinearGains(K_pos, K_vel, Z, Z, learn)


def pd_gains(ctrl: FLPDController, robot, T: float, learning: bool) -> LinearGains:
    """FL-PD with the nominal model at home: ``u = M̄ (ẍ_c + K_v ė + K_p e) (+ F_meas)``."""
    n = robot.n_task
    Mn = robot.task_dynamics(robot.q_home, np.zeros(n))[0]
    Mn = 0.5 * (Mn + Mn.T)
    K_force = np.eye(n) if ctrl.config.force_feedforward else np.zeros((n, n))
    return LinearGains(Mn @ np.diag(ctrl.kp), Mn @ np.diag(ctrl.kv), Mn, K_force)


def none_gains(ctrl: ZeroController, robot, T: float, learning: bool) -> LinearGains:
    return zero_gains(robot.n_task)


for _ct in (
    ControllerType(
        "pd", PD_KEYS, build_pd, "feedback-linearized PD (paper Fig. 2)", pd_gains, engine="builtin"
    ),
    ControllerType(
        "nn",
        NN_KEYS,
        build_nn,
        "Lewis NN impedance controller (paper Sec. 3)",
        nn_gains,
        engine="builtin",
    ),
    ControllerType(
        "none", {}, build_none, "no control (zero torques)", none_gains, engine="builtin"
    ),
):
    register_controller(_ct, replace=True)

__all__ = [
    "GRAVITY_NET_CHOICES",
    "NN_KEYS",
    "PD_KEYS",
    "angle_axes",
    "build_nn",
    "build_none",
    "build_pd",
    "gravity_in_task",
    "nn_gains",
    "pd_gains",
]
