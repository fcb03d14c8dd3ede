"""Discrete-time stability of the zero-weight closed loop (ccrobot.experiments.stability).

Known answers first (exact ZOH of a double integrator, the yaw loop by hand),
then every shipped scenario, then the linear model against the nonlinear
plant: small perturbations follow the linear prediction, the setting it
calls unstable saturates, and in wall contact its verdict decides between
bouncing and settling.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ccrobot.errors import ConfigError
from ccrobot.experiments.build import (
    controller_from_config,
    plant_from_config,
    robots_for,
    trajectory_from_config,
)
from ccrobot.experiments.config import load_scenario, scenario_names
from ccrobot.experiments.runner import run_scenario
from ccrobot.experiments.stability import (
    lowest_stable_rate,
    plant_discretization,
    rate_overrides,
    spectral_radii,
    zero_weight_loop,
    zero_weight_spectral_radius,
)

T = 1e-3
#: the paper's isotropic NN gains in free space (issue 5: "Discrete-time stability is real here")
PAPER_FREE_SPACE = {"environment.kind": "none", "controller.task_scale": 1.0}
#: a position-mode hold at home, friction off: the linear model's own assumptions
HOLD = {"trajectory.kind": "constant", "plant.friction": False}


def perturbed_run(cfg, dx, steps):
    """Task-pose deviation from home of the nonlinear plant + controller started at home + dx at rest."""
    robot = robots_for(cfg)
    n = robot.n_task
    plant = plant_from_config(cfg, robot)
    ctrl = controller_from_config(cfg, robot, trajectory_from_config(cfg, robot))
    plant.reset(robot.home_pose + dx, np.zeros(n))
    ctrl.reset(0.0, plant.measure())
    Tc = cfg.control_period
    out = [plant.task_state().x - robot.home_pose]
    for k in range(steps):
        plant.step(ctrl.step(k * Tc, plant.measure()), Tc)
        out.append(plant.task_state().x - robot.home_pose)
    return np.array(out)


# ------------------------------------------------------------------ known answers
def test_plant_discretization_double_integrator_closed_form():
    M = np.diag([1.6, 2.0])
    Z = np.zeros((2, 2))
    Phi, Gamma = plant_discretization(M, Z, Z, T)
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(
        Phi, np.block([[np.eye(2), T * np.eye(2)], [Z, np.eye(2)]]), atol=1e-15
    )
    np.testing.assert_allclose(Gamma, np.vstack([0.5 * T**2 * Minv, T * Minv]), rtol=1e-12)


def test_plant_discretization_matches_ode_solution():
    rng = np.random.default_rng(0)
    A = rng.standard_normal((3, 3))
    M = A @ A.T + 0.5 * np.eye(3)
    B = np.diag([1.0, 5.0, 0.2])
    K = np.diag([10.0, 0.0, 300.0])
    z0, u = rng.standard_normal(6), rng.standard_normal(3)
    h = 0.01
    Phi, Gamma = plant_discretization(M, B, K, h)

    def f(_t, z):
        return np.concatenate([z[3:], np.linalg.solve(M, u - B @ z[3:] - K @ z[:3])])

    ref = solve_ivp(f, (0.0, h), z0, rtol=1e-12, atol=1e-14).y[:, -1]
    np.testing.assert_allclose(Phi @ z0 + Gamma @ u, ref, rtol=1e-9, atol=1e-12)


def test_paper_free_space_yaw_loop_by_hand():
    """Isotropic gains in free space: the yaw axis decouples and is the 2x2 loop of the issue text."""
    cfg = load_scenario("nn_position", {"environment.kind": "none"})
    loop = zero_weight_loop(cfg)
    robot = robots_for(cfg)
    m = robot.task_dynamics(robot.q_home, np.zeros(3))[0][2, 2]
    assert m == pytest.approx(0.00544, rel=1e-2)
    c, lam = 10.0 + 1.0 * 10.0, 100.0  # Kv + rho ZM, Lambda
    # u = -c (v + lam p) held over T on a double integrator of inertia m
    A = np.array(
        [[1 - c * lam * T**2 / (2 * m), T - c * T**2 / (2 * m)], [-c * lam * T / m, 1 - c * T / m]]
    )
    by_hand = np.linalg.eigvals(A)
    for ev in by_hand:
        assert np.min(np.abs(loop.eigenvalues - ev)) < 1e-9
    assert loop.spectral_radius == pytest.approx(np.max(np.abs(by_hand)), rel=1e-9)
    # the damping alone violates the explicit-Euler-like bound c T / m < 2 by ~1.8x
    assert c * T / m > 3.5 and loop.spectral_radius > 2.7


# ------------------------------------------------------------------ shipped scenarios
@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_is_stable_at_home(name):
    cfg = load_scenario(name)
    loop = zero_weight_loop(cfg)
    if cfg["controller.type"] == "none":
        # no controller: the free rigid body, double eigenvalue 1 (marginal, nothing to stabilise)
        assert loop.spectral_radius == pytest.approx(1.0, abs=1e-12)
        return
    assert loop.spectral_radius < 1.0, loop.summary()
    assert zero_weight_spectral_radius(cfg) == loop.spectral_radius
    if cfg["controller.type"] == "nn" and cfg["controller.eta2"] > 0:
        # the first-order learning term (an integral action on r) keeps it stable
        assert zero_weight_loop(cfg, learning=True).spectral_radius < 1.0


def test_paper_isotropic_gains_unstable_in_free_space_stable_with_environment_44():
    """The paper's own setting, reported honestly: unstable at 1 kHz in free space."""
    free = zero_weight_spectral_radius(load_scenario("free_to_contact", PAPER_FREE_SPACE))
    assert free > 2.5
    # nn_position has the same gains with environment (44) attached: Me = 0.5 adds to the yaw inertia
    assert zero_weight_spectral_radius(load_scenario("nn_position")) < 1.0
    # ... and so does a ten times faster loop (c T / m = 0.37 < 2)
    fast = load_scenario(
        "free_to_contact", {**PAPER_FREE_SPACE, "control.rate_hz": 10000.0, "plant.dt": 1e-4}
    )
    assert zero_weight_spectral_radius(fast) < 1.0


def test_plant_mass_scale_and_environment_enter_the_model():
    base = zero_weight_loop(load_scenario("nn_position"))
    light = zero_weight_loop(load_scenario("nn_position", {"plant.mass_scale": 0.2}))
    Me = 0.5 * np.eye(3)
    np.testing.assert_allclose(light.mass - Me, 0.2 * (base.mass - Me), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(base.env_stiffness, 10.0 * np.eye(3))
    assert base.contact == "attached" and "u_prev" in base.blocks and "e_filter" in base.blocks


# ------------------------------------------------------------------ against the nonlinear plant
@pytest.mark.parametrize(
    ("name", "learning"),
    [("nn_position", True), ("nn_position_frozen", False), ("pd", False)],
)
def test_small_perturbation_follows_the_linear_model(name, learning):
    """0.3 s from home + (0.1 mm, -0.1 mm, 1 mrad): nonlinear run vs A^k X0.

    Measured relative deviation 2.5e-4 (nn_position), ~1e-6 (pd, exact
    feedback linearization) at this amplitude, ten times smaller at a ten times
    smaller perturbation (second-order terms), so 2e-3 is a tight bound.
    """
    cfg = load_scenario(name, HOLD)
    loop = zero_weight_loop(cfg, learning=learning)
    dx = np.array([1e-4, -1e-4, 1e-3])
    steps = 300
    sim = perturbed_run(cfg, dx, steps)
    lin = loop.simulate(loop.initial_state(dx), steps)[:, loop.blocks["x"]]
    rel = np.max(np.abs(sim - lin), axis=0) / np.max(np.abs(lin), axis=0)
    assert np.all(rel < 2e-3), rel
    assert loop.stable
    assert np.all(np.abs(sim[-1]) < 0.25 * np.abs(dx))  # it decays


def test_frozen_linearization_misses_the_learning_term():
    """With learning on, the frozen model is visibly worse: the integral action is real."""
    cfg = load_scenario("nn_position", HOLD)
    dx = np.array([1e-4, -1e-4, 1e-3])
    sim = perturbed_run(cfg, dx, 300)
    frozen = zero_weight_loop(cfg)
    lin = frozen.simulate(frozen.initial_state(dx), 300)[:, frozen.blocks["x"]]
    rel = np.max(np.abs(sim - lin), axis=0) / np.max(np.abs(lin), axis=0)
    assert np.max(rel) > 1e-2


def test_unstable_setting_grows_as_predicted_until_the_torque_limit():
    """Paper gains in free space: a 0.1 urad yaw offset grows by |λ| = 2.76 per tick, as predicted.

    Measured: the nonlinear run follows A^k X0 to 1.3e-4 (relative to the
    largest value so far) for 11 ticks, a 7e4-fold growth; at tick 12 the
    10 N m effort limit is reached and the run departs from the linear model.
    """
    cfg = load_scenario("free_to_contact", {**PAPER_FREE_SPACE, **HOLD})
    loop = zero_weight_loop(cfg, learning=True)  # eta > 0 in this scenario
    lam = loop.eigenvalues[np.argmax(np.abs(loop.eigenvalues))]
    assert lam.real < -2.5  # a sign-alternating (Nyquist-frequency) mode
    dx = np.array([0.0, 0.0, 1e-7])
    sim = perturbed_run(cfg, dx, 12)
    lin = loop.simulate(loop.initial_state(dx), 12)[:, loop.blocks["x"]]
    scale = np.maximum.accumulate(np.abs(lin[:, 2]))
    assert np.all(np.abs(sim[:12, 2] - lin[:12, 2]) < 1e-3 * scale[:12])
    assert abs(sim[11, 2]) > 1e3 * dx[2]
    assert abs(sim[12, 2] - lin[12, 2]) > 0.5 * abs(lin[12, 2])  # saturated


@pytest.fixture(scope="module")
def free_space_runs():
    """0.5 s of the shipped trajectory in free space: paper isotropic gains vs the shipped task_scale."""
    over = {"environment.kind": "none", "duration": 0.5}
    paper = run_scenario(load_scenario("free_to_contact", {**over, "controller.task_scale": 1.0}))
    shipped = run_scenario(load_scenario("free_to_contact", over))
    return paper, shipped


def test_paper_free_space_run_saturates_and_tracks_badly(free_space_runs):
    paper, shipped = free_space_runs
    ticks = len(paper.log["t"])
    # measured: 486/500 ticks saturated, 17.5 mm RMS against 2.1 mm with the shipped scaling
    assert paper.diverged or paper.metrics["saturation_events"] > 0.8 * ticks
    assert shipped.metrics["saturation_events"] == 0 and not shipped.diverged
    assert paper.metrics["rms_position_error_m"] > 4 * shipped.metrics["rms_position_error_m"]


def _wall_push(damping: float):
    # held 2 mm inside the wall from rest, 1.5 s, no friction
    cfg = load_scenario(
        "free_to_contact",
        {
            **HOLD,
            "trajectory.center": [0.0, 0.452, np.pi / 2],
            "plant.initial": "rest",
            "duration": 1.5,
            "environment.wall_damping": damping,
        },
    )
    res = run_scenario(cfg)
    t, fy = res.log["t"], res.log["F"][:, 1]
    late = t >= 1.2
    return zero_weight_spectral_radius(cfg, contact=True), float(np.mean(fy[late] > 0)), fy[late]


@pytest.mark.parametrize("damping", [5.0, 50.0])
def test_wall_contact_verdict_decides_bouncing_or_settling(damping):
    """In wall contact a 2000 N/m wall with 5 N s/m damping is linearly unstable (the shipped scenario uses 50 N s/m).

    The unstable pair s = +6.2 ± 47j 1/s is a continuous-time instability
    (the impedance filter's 50 rad/s contact mode with a ~35 rad/s tracker),
    not a sampling effect: it persists at 10 kHz. The unilateral wall turns it
    into a bouncing limit cycle; with 50 N s/m wall damping the loop is stable
    and the contact settles.
    """
    rho, contact_fraction, fy = _wall_push(damping)
    if rho > 1.0:
        assert contact_fraction < 0.9 and np.max(fy) > 3.0  # measured: 0.36, 9.9 N
    else:
        assert contact_fraction == 1.0 and np.max(fy) < 2.0  # measured: 1.0, max 1.4 N
    if damping == 5.0:
        assert rho > 1.0  # documents the shipped scenario (see the report of issue 5)


def test_sampling_rate_known_answers():
    """The paper's free-space gains: the yaw-rate mode ``z ≈ 1 − K T / J`` (K = 20, J = 0.00544)
    leaves the unit circle at 1 kHz (z ≈ −2.76) and is inside from 2 kHz (z ≈ −0.83);
    the lowest stable studied rate is 2 kHz, and with environment (44) attached 1 kHz."""
    rates = (1000.0, 2000.0, 5000.0)
    # the spectral radius alone picks 2 kHz; with the Nyquist margin (no eigenvalue below
    # −0.5: the yaw-rate mode z ≈ 1 − K T / J is −0.83 at 2 kHz, +0.27 at 5 kHz) 5 kHz
    rate, radii = lowest_stable_rate("nn_position", PAPER_FREE_SPACE, rates, min_real=None)
    assert rate == 2000.0
    assert lowest_stable_rate("nn_position", PAPER_FREE_SPACE, rates)[0] == 5000.0
    assert radii[1000.0] == pytest.approx(2.7633, abs=1e-3)
    assert radii[2000.0] < 1.0
    loop = zero_weight_loop(
        load_scenario("nn_position", {**PAPER_FREE_SPACE, **rate_overrides(2e3)})
    )
    K, J = 20.0, float(loop.mass[2, 2])
    # forward-Euler estimate of the yaw-rate mode: 1 − K T / J = −0.84 (measured −0.834)
    assert float(np.min(loop.eigenvalues.real)) == pytest.approx(1.0 - K * 5e-4 / J, abs=0.02)
    assert lowest_stable_rate("nn_position", {}, rates)[0] == 1000.0
    # wall scenarios: both contact states are checked
    cfg = load_scenario("free_to_contact", {"controller.task_scale": 1.0, **rate_overrides(2e3)})
    assert set(spectral_radii(cfg)) == {"free", "wall"}
    assert lowest_stable_rate("nn_position", PAPER_FREE_SPACE, (1000.0,)) == (
        None,
        {1000.0: radii[1000.0]},
    )
    with pytest.raises(ConfigError, match="rate_hz"):
        rate_overrides(0.0)


def test_stability_command(capsys):
    from ccrobot.cli import main

    rc = main(
        [
            "stability",
            "nn_position",
            "--set",
            "environment.kind=none",
            "--rate",
            "1000",
            "--rate",
            "2000",
        ]
    )
    out = capsys.readouterr().out.splitlines()
    assert rc == 0 and len(out) == 2
    assert "T = 0.001 s: spectral radius 2.76" in out[0] and "UNSTABLE" in out[0]
    assert "T = 0.0005 s" in out[1] and "(stable)" in out[1]
    rc = main(["stability", "free_to_contact", "--json"])
    rows = __import__("json").loads(capsys.readouterr().out)
    assert rc == 0 and [r["contact"] for r in rows] == ["free", "wall"]
    assert all(r["stable"] for r in rows)  # the shipped scenario (task_scale on yaw) at 1 kHz
