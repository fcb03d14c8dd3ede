"""Tests of the ccrobot.symbolic.section2 package: the paper's Section 2 as a checked derivation.

Every verdict of the report is recomputed here on fresh random instances
(seeds other than the report's 0) with an independent numpy reference of the
true coupled dynamics and numpy transcriptions of the printed and corrected
equations.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ccrobot.cli import main as cli_main
from ccrobot.errors import CcrobotError, ConfigError
from ccrobot.symbolic import section2 as s2

FRESH_SEED = 20240917
N_FRESH = 80
SIGMA = {"paper": 1.0, "reaction": -1.0}


# ---------------------------------------------------------------------------
# Independent numpy reference
# ---------------------------------------------------------------------------


def numpy_truth(p: dict[str, np.ndarray], sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """True (F, X_ddot) from (1), (5), (6), (9) with tau (13), v (16); eliminated by hand."""
    n = p["Jh"].shape[0]
    e, e_dot = p["Xd"] - p["X"], p["Xd_dot"] - p["X_dot"]
    A = p["Jh"] @ np.linalg.solve(p["M"], p["Jh"].T)
    v = A @ (p["Fd"] - p["vn"]) - p["Kv"] @ e_dot - p["Kp"] @ e
    tau = p["N"] + p["M"] @ np.linalg.solve(p["Jh"], v - p["Jh_dot_q_dot"])
    z = np.zeros((n, n))
    K = np.block(
        [[p["M"], z, -sigma * p["Jh"].T], [z, p["Me"], -np.eye(n)], [p["Jh"], -p["Ji"], z]]
    )
    b = np.concatenate(
        [
            tau - p["N"],
            -p["Be"] @ p["delta_dot"] - p["Ke"] @ p["delta"],
            p["Ji_dot_delta_dot"] - p["Jh_dot_q_dot"],
        ]
    )
    sol = np.linalg.solve(K, b)
    q_ddot, force = sol[:n], sol[2 * n :]
    return force, p["Jh"] @ q_ddot + p["Jh_dot_q_dot"]


def numpy_sides(p, force, x_ddot, eq: str, sigma: float | None):
    """(lhs, rhs) of an equation: printed when sigma is None, else consistent with sigma."""
    s = 1.0 if sigma is None else sigma
    e, e_dot = p["Xd"] - p["X"], p["Xd_dot"] - p["X_dot"]
    Minv = np.linalg.inv(p["M"])
    A = p["Jh"] @ Minv @ p["Jh"].T
    B = p["Ji"] @ np.linalg.inv(p["Me"])
    c = B @ (p["Be"] @ p["delta_dot"] + p["Ke"] @ p["delta"]) - p["Ji_dot_delta_dot"]
    omega = np.linalg.inv(B - s * A)
    v = A @ (p["Fd"] - p["vn"]) - p["Kv"] @ e_dot - p["Kp"] @ e
    tau = p["N"] + p["M"] @ np.linalg.solve(p["Jh"], v - p["Jh_dot_q_dot"])
    delta = (
        (omega @ A - np.eye(3)) @ (p["Fd"] - p["vn"])
        - omega @ (p["Kv"] @ e_dot + p["Kp"] @ e)
        + omega @ c
    )
    err = x_ddot + p["Kv"] @ e_dot + p["Kp"] @ e
    f_sign = -1.0 if sigma is None else sigma  # printed (14), (18) carry -F
    if eq == "12":
        rhs = omega @ (
            p["Jh"] @ Minv @ (tau - p["N"])
            + B @ (p["Be"] @ p["delta_dot"] + p["Ke"] @ p["delta"])
            + p["Jh_dot_q_dot"]
            - p["Ji_dot_delta_dot"]
        )
        return force, rhs
    if eq == "14":
        return x_ddot, v + f_sign * A @ force
    if eq == "15":
        return force, omega @ (v + c)
    if eq == "17":
        return p["Fd"] - force, p["vn"] - delta
    if eq == "20":
        return delta, p["vn"] - p["Fd"] + force
    if eq == "18":
        return err, A @ (p["Fd"] + f_sign * force - p["vn"])
    if eq == "21":
        if sigma is None:
            return err, -A @ p["vn"]
        return err, A @ ((1 + s) * (p["Fd"] - p["vn"]) + s * delta)
    raise AssertionError(eq)


def rel(lhs, rhs) -> float:
    lhs = np.asarray(lhs, dtype=float).ravel()
    rhs = np.asarray(rhs, dtype=float).ravel()
    return float(np.linalg.norm(lhs - rhs) / max(np.linalg.norm(lhs), np.linalg.norm(rhs), 1e-300))


@pytest.fixture(scope="module")
def report() -> s2.Section2Report:
    return s2.verify_section2(n_instances=200, seed=0)


@pytest.fixture(scope="module")
def fresh() -> list[dict[str, np.ndarray]]:
    return s2.random_instances(N_FRESH, FRESH_SEED)


@pytest.fixture(scope="module")
def fresh_truth(fresh):
    return {conv: [numpy_truth(p, SIGMA[conv]) for p in fresh] for conv in s2.CONVENTIONS}


# ---------------------------------------------------------------------------
# True dynamics
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("convention", s2.CONVENTIONS)
def test_casadi_true_dynamics_matches_numpy_reference(convention, fresh, fresh_truth):
    for p, (force, x_ddot) in zip(fresh, fresh_truth[convention], strict=True):
        got = s2.solve_true_dynamics(p, convention)
        assert rel(got["F"], force) < 1e-11
        assert rel(got["X_ddot"], x_ddot) < 1e-11
        # the solution satisfies (1) and (9) themselves
        f_env = p["Me"] @ got["delta_ddot"] + p["Be"] @ p["delta_dot"] + p["Ke"] @ p["delta"]
        assert rel(f_env, got["F"]) < 1e-11
        lhs9 = p["Jh"] @ got["q_ddot"] + p["Jh_dot_q_dot"]
        rhs9 = p["Ji"] @ got["delta_ddot"] + p["Ji_dot_delta_dot"]
        assert rel(lhs9, rhs9) < 1e-11


def test_true_dynamics_singular_raises():
    p = s2.random_instances(1, 3)[0]
    p = dict(p, Jh=np.eye(3), Ji=np.eye(3), Me=p["M"].copy())  # paper: Me⁻¹ − M⁻¹ = 0
    with pytest.raises(s2.Section2SingularError):
        s2.solve_true_dynamics(p, "paper")
    s2.solve_true_dynamics(p, "reaction")  # well posed


# ---------------------------------------------------------------------------
# Verdicts, recomputed on fresh instances
# ---------------------------------------------------------------------------

EXPECTED_HOLDS = {
    "paper": {
        "12": True,
        "14": False,
        "15": True,
        "17": True,
        "18": False,
        "20": True,
        "21": False,
    },
    "reaction": {
        "12": False,
        "14": True,
        "15": False,
        "17": False,
        "18": True,
        "20": False,
        "21": False,
    },
}


@pytest.mark.parametrize("convention", s2.CONVENTIONS)
@pytest.mark.parametrize("eq", s2.EQUATIONS)
def test_printed_verdict_recomputed_on_fresh_instances(report, fresh, fresh_truth, convention, eq):
    residuals = [
        rel(*numpy_sides(p, force, x_ddot, eq, None))
        for p, (force, x_ddot) in zip(fresh, fresh_truth[convention], strict=True)
    ]
    holds = max(residuals) <= s2.HOLD_TOLERANCE
    verdict = report.verdict(eq, convention)
    assert verdict.holds_as_printed is holds is EXPECTED_HOLDS[convention][eq]
    if not holds:
        # wrong equations are wrong by O(1), not by round-off
        assert min(max(residuals), verdict.max_residual) > 1e-2
        assert verdict.corrected is not None and verdict.corrected_latex is not None
    else:
        assert verdict.max_residual <= s2.HOLD_TOLERANCE
        assert verdict.corrected is None


@pytest.mark.parametrize("convention", s2.CONVENTIONS)
@pytest.mark.parametrize("eq", s2.EQUATIONS)
def test_corrected_form_holds_on_fresh_instances(report, fresh, fresh_truth, convention, eq):
    sigma = SIGMA[convention]
    worst_numpy = max(
        rel(*numpy_sides(p, force, x_ddot, eq, sigma))
        for p, (force, x_ddot) in zip(fresh, fresh_truth[convention], strict=True)
    )
    assert worst_numpy <= s2.CORRECTED_TOLERANCE
    # the CasADi encoding of the corrected form, evaluated on the same fresh instances
    lhs, rhs = s2.equation_sides(eq, convention, printed=False)
    fun = ca.Function("f", s2.SYMBOLS.inputs(), [lhs, rhs], list(s2.SYMBOLS.names), ["l", "r"])
    for p, (force, x_ddot) in zip(fresh, fresh_truth[convention], strict=True):
        out = fun.call(dict(p, F=force, X_ddot=x_ddot))
        assert rel(np.asarray(out["l"]), np.asarray(out["r"])) <= s2.CORRECTED_TOLERANCE
    assert report.verdict(eq, convention).corrected_max_residual <= s2.CORRECTED_TOLERANCE


def test_casadi_printed_forms_agree_with_numpy_transcription(fresh, fresh_truth):
    for eq in s2.EQUATIONS:
        lhs, rhs = s2.equation_sides(eq, "paper", printed=True)
        fun = ca.Function("f", s2.SYMBOLS.inputs(), [lhs, rhs], list(s2.SYMBOLS.names), ["l", "r"])
        for p, (force, x_ddot) in zip(fresh[:10], fresh_truth["reaction"][:10], strict=True):
            out = fun.call(dict(p, F=force, X_ddot=x_ddot))
            ref_l, ref_r = numpy_sides(p, force, x_ddot, eq, None)
            assert rel(np.asarray(out["l"]), ref_l) < 1e-11
            assert rel(np.asarray(out["r"]), ref_r) < 1e-11


def test_report_verdicts_do_not_depend_on_seed(report):
    other = s2.verify_section2(n_instances=40, seed=FRESH_SEED)
    for conv in s2.CONVENTIONS:
        for eq in s2.EQUATIONS:
            a, b = report.verdict(eq, conv), other.verdict(eq, conv)
            assert (a.holds_as_printed, a.corrected) == (b.holds_as_printed, b.corrected)
    assert other.pd_law_16.to_json_dict() == report.pd_law_16.to_json_dict()


def test_eq17_and_eq20_share_their_verdict(report):
    for conv in s2.CONVENTIONS:
        assert (
            report.verdict("17", conv).holds_as_printed
            == report.verdict("20", conv).holds_as_printed
        )


# ---------------------------------------------------------------------------
# PD law (16)
# ---------------------------------------------------------------------------


def test_pd_law_16_unstable_as_printed_and_stable_form_hurwitz(report):
    rng = np.random.default_rng(FRESH_SEED)
    fun = s2.pd_closed_loop_function()
    n = 3
    for p in s2.random_instances(30, FRESH_SEED + 1):
        kp = s2.random_spd(rng, n, 1.0, 100.0)
        kv = s2.random_spd(rng, n, 1.0, 30.0)
        printed = np.block([[np.zeros((n, n)), np.eye(n)], [kp, kv]])  # ë = Kv ė + Kp e
        stable = np.block([[np.zeros((n, n)), np.eye(n)], [-kp, -kv]])  # ë = −Kv ė − Kp e
        assert np.linalg.eigvals(printed).real.max() > 0.0
        assert np.linalg.eigvals(stable).real.max() < 0.0
        out = fun.call({name: dict(p, Kp=kp, Kv=kv)[name] for name in fun.name_in()})
        np.testing.assert_allclose(np.asarray(out["A_printed"]), printed, atol=1e-9)
        np.testing.assert_allclose(np.asarray(out["A_stable"]), stable, atol=1e-9)
    assert report.pd_law_16.stable_as_printed is False
    assert report.pd_law_16.max_real_eig_printed > 0.0
    assert report.pd_law_16.max_real_eig_stable < 0.0
    assert "Ẍd + Kv ė + Kp e" in report.pd_law_16.stable_form


# ---------------------------------------------------------------------------
# Omega, Delta, reduced-coordinate helpers
# ---------------------------------------------------------------------------


def test_module_level_symbolic_objects():
    assert isinstance(s2.Omega, ca.SX) and s2.Omega.shape == (3, 3)
    assert isinstance(s2.Delta, ca.SX) and s2.Delta.shape == (3, 1)
    p = s2.random_instances(1, 5)[0]
    f_paper = s2.delta_function("paper")
    f_printed = ca.Function("d", s2.SYMBOLS.inputs(f_paper.name_in()), [s2.Delta])
    args = [p[name] for name in f_paper.name_in()]
    assert rel(f_printed(*args), f_paper(*args)) < 1e-14
    om = ca.Function(
        "o", s2.SYMBOLS.inputs(("Jh", "Ji", "M", "Me")), [s2.Omega_corrected("reaction")]
    )
    ref = np.linalg.inv(
        p["Ji"] @ np.linalg.inv(p["Me"]) + p["Jh"] @ np.linalg.inv(p["M"]) @ p["Jh"].T
    )
    assert rel(om(p["Jh"], p["Ji"], p["M"], p["Me"]), ref) < 1e-12
    assert rel(s2.omega_function("reaction")(p["Jh"], p["Ji"], p["M"], p["Me"]), ref) < 1e-12
    assert s2.Delta_corrected("paper").shape == (3, 1)


def _reduced(rng):
    mbar, me = s2.random_spd(rng, 3), s2.random_spd(rng, 3)
    mats = {k: rng.standard_normal((3, 3)) for k in ("Be", "Ke", "Kp", "Kv")}
    vecs = {k: rng.standard_normal(3) for k in ("Fd", "e", "e_dot", "delta", "delta_dot")}
    return mbar, me, mats, vecs


@pytest.mark.parametrize("convention", s2.CONVENTIONS)
def test_omega_and_delta_numeric_match_formula(convention):
    rng = np.random.default_rng(FRESH_SEED + 2)
    sigma = SIGMA[convention]
    for _ in range(20):
        mbar, me, mats, vecs = _reduced(rng)
        if np.linalg.cond(np.linalg.inv(me) - np.linalg.inv(mbar)) > 1e3:
            continue
        omega = s2.omega_numeric(mbar, me, convention)
        ref = np.linalg.inv(np.linalg.inv(me) - sigma * np.linalg.inv(mbar))
        assert rel(omega, ref) < 1e-12
        vn = rng.standard_normal(3)
        got = s2.delta_numeric(mbar, me, **mats, vn=vn, convention=convention, **vecs)
        want = (
            (ref @ np.linalg.inv(mbar) - np.eye(3)) @ (vecs["Fd"] - vn)
            - ref @ (mats["Kv"] @ vecs["e_dot"] + mats["Kp"] @ vecs["e"])
            + ref @ np.linalg.solve(me, mats["Be"] @ vecs["delta_dot"] + mats["Ke"] @ vecs["delta"])
        )
        assert rel(got, want) < 1e-11


def test_reaction_omega_is_spd():
    rng = np.random.default_rng(FRESH_SEED + 3)
    for _ in range(20):
        omega = s2.omega_numeric(s2.random_spd(rng, 3), s2.random_spd(rng, 3))
        np.testing.assert_allclose(omega, omega.T, atol=1e-12)
        assert np.linalg.eigvalsh((omega + omega.T) / 2).min() > 0.0


def test_omega_singular_cases_raise():
    rng = np.random.default_rng(FRESH_SEED + 4)
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    mbar = q @ np.diag([1.0, 2.0, 3.0]) @ q.T
    shared = q @ np.diag([1.0, 5.0, 7.0]) @ q.T  # Mbar⁻¹ and Me⁻¹ share the eigenpair (1, q[:, 0])
    with pytest.raises(s2.Section2SingularError, match="Me⁻¹ is undefined"):
        s2.omega_numeric(mbar, np.zeros((3, 3)))
    with pytest.raises(s2.Section2SingularError, match="Me⁻¹ is undefined"):
        s2.omega_numeric(mbar, np.zeros((3, 3)), "paper")
    with pytest.raises(s2.Section2SingularError, match="Mbar − Me is singular"):
        s2.omega_numeric(mbar, mbar, "paper")
    with pytest.raises(s2.Section2SingularError, match="share"):
        s2.omega_numeric(mbar, shared, "paper")
    # the reaction convention has no such singularity
    assert np.isfinite(s2.omega_numeric(mbar, mbar)).all()
    assert np.isfinite(s2.omega_numeric(mbar, shared)).all()
    err = pytest.raises(s2.Section2SingularError, s2.omega_numeric, mbar, mbar, "paper").value
    assert isinstance(err, CcrobotError) and isinstance(err, ValueError)
    kw = dict(
        Be=np.eye(3), Ke=np.eye(3), Kp=np.eye(3), Kv=np.eye(3), Fd=np.ones(3), e=np.zeros(3),
        e_dot=np.zeros(3), delta=np.zeros(3), delta_dot=np.zeros(3),
    )  # fmt: skip
    with pytest.raises(s2.Section2SingularError):
        s2.fixed_point_vn(mbar, shared, convention="paper", **kw)
    with pytest.raises(s2.Section2SingularError):
        s2.delta_numeric(mbar, np.zeros((3, 3)), vn=np.zeros(3), **kw)


def test_bad_inputs_raise_config_error():
    mbar = np.eye(3)
    with pytest.raises(ConfigError, match="convention"):
        s2.omega_numeric(mbar, 2 * mbar, "action")
    with pytest.raises(ConfigError, match="symmetric positive definite"):
        s2.omega_numeric(mbar, -np.eye(3))
    with pytest.raises(ConfigError, match="symmetric"):
        s2.omega_numeric(mbar, np.triu(np.ones((3, 3))))
    with pytest.raises(ConfigError, match="shape"):
        s2.omega_numeric(mbar, np.eye(2))
    with pytest.raises(ConfigError, match="equation"):
        s2.equation_sides("13", "paper", printed=True)
    with pytest.raises(ConfigError, match="n_instances"):
        s2.verify_section2(n_instances=0)


@pytest.mark.parametrize("convention", s2.CONVENTIONS)
def test_fixed_point_vn_tracks_force_in_true_dynamics(convention):
    rng = np.random.default_rng(FRESH_SEED + 5)
    sigma = SIGMA[convention]
    checked = 0
    while checked < 25:
        mbar, me, mats, vecs = _reduced(rng)
        if np.linalg.cond(np.linalg.inv(me) - sigma * np.linalg.inv(mbar)) > 1e3:
            continue
        vn = s2.fixed_point_vn(mbar, me, **mats, convention=convention, **vecs)
        delta = s2.delta_numeric(mbar, me, **mats, vn=vn, convention=convention, **vecs)
        assert rel(vn, delta) <= 1e-10
        closed = (1 + sigma) * vecs["Fd"] + mbar @ (
            np.linalg.solve(
                me,
                mats["Be"] @ vecs["delta_dot"] + mats["Ke"] @ vecs["delta"] - vecs["Fd"],
            )
            - mats["Kv"] @ vecs["e_dot"]
            - mats["Kp"] @ vecs["e"]
        )
        assert rel(vn, closed) <= 1e-10
        # true dynamics in reduced task coordinates: Jh = Ji = I, M = Mbar, J̇ terms zero
        p = {
            "Jh": np.eye(3), "Ji": np.eye(3), "M": mbar, "Me": me, **mats,
            "N": rng.standard_normal(3), "vn": vn, "Fd": vecs["Fd"],
            "Xd": vecs["e"], "X": np.zeros(3), "Xd_dot": vecs["e_dot"], "X_dot": np.zeros(3),
            "delta": vecs["delta"], "delta_dot": vecs["delta_dot"],
            "Jh_dot_q_dot": np.zeros(3), "Ji_dot_delta_dot": np.zeros(3),
        }  # fmt: skip
        force, _ = numpy_truth(p, sigma)
        assert rel(force, vecs["Fd"]) <= 1e-9
        checked += 1


# ---------------------------------------------------------------------------
# Report rendering, CLI, script
# ---------------------------------------------------------------------------


def test_json_schema(report):
    d = report.to_json_dict()
    assert set(d) == {"conventions", "pd_law_16", "robot"} and d["robot"] is None
    assert set(d["conventions"]) == {"paper", "reaction"}
    for rows in d["conventions"].values():
        assert [r["equation"] for r in rows] == list(s2.EQUATIONS)
        for r in rows:
            assert set(r) == {"equation", "holds_as_printed", "max_residual", "corrected"}
            assert isinstance(r["holds_as_printed"], bool)
            assert isinstance(r["max_residual"], float)
            assert r["corrected"] is None or isinstance(r["corrected"], str)
    assert set(d["pd_law_16"]) == {"stable_as_printed", "stable_form"}


def test_text(report):
    text = report.to_text()
    assert "Ω = (Ji Me⁻¹ − Jh M⁻¹ Jhᵀ)⁻¹" in text and "Ω = (Ji Me⁻¹ + Jh M⁻¹ Jhᵀ)⁻¹" in text
    assert "FAILS" in text and "(21)" in text


def test_cli_json_is_one_object(capsys):
    assert cli_main(["derive", "--json", "--instances", "20", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    obj, end = json.JSONDecoder().raw_decode(out)
    assert out[end:].strip() == ""
    assert set(obj) == {"conventions", "pd_law_16", "robot"}
    assert [r["equation"] for r in obj["conventions"]["reaction"]] == list(s2.EQUATIONS)
    for conv in s2.CONVENTIONS:
        for r in obj["conventions"][conv]:
            assert r["holds_as_printed"] is EXPECTED_HOLDS[conv][r["equation"]]
    assert obj["pd_law_16"]["stable_as_printed"] is False


def test_cli_text_and_bad_instances(capsys):
    assert cli_main(["derive", "--instances", "5"]) == 0
    assert "Convention 'reaction'" in capsys.readouterr().out
    assert cli_main(["derive", "--instances", "0"]) == 2
    assert "--instances" in capsys.readouterr().err


def test_script_writes_markdown(tmp_path):
    path = Path(__file__).resolve().parents[2] / "scripts" / "derive_section2.py"
    spec = importlib.util.spec_from_file_location("derive_section2", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "s2.md"
    assert mod.main(["--out", str(out), "--instances", "5"]) == 0
    assert out.read_text(encoding="utf-8").startswith("# Paper Section 2")


@pytest.mark.parametrize("name", ["ankle", "delta"])
def test_derive_on_a_robots_own_model_gives_the_same_verdicts(name):
    """``derive --robot``: J_h, M from the robot at random closed states; same verdicts as random matrices.

    Independent check of an instance at home: ``(J_h M⁻¹ J_hᵀ)⁻¹`` is the robot's task
    inertia ``M̄`` in the scaled units (angles × L, masses / mean eigenvalue), 1e-10 relative.
    """
    from ccrobot.model import load_robot
    from ccrobot.symbolic.section2 import verify_section2
    from ccrobot.symbolic.section2.instances import robot_instances

    robot = load_robot(name)
    rep = verify_section2(n_instances=15, seed=3, robot=robot)
    ref = verify_section2(n_instances=15, seed=3)
    assert rep.robot == name and rep.to_json_dict()["robot"] == name
    for conv in ("paper", "reaction"):
        for eq in ("12", "14", "15", "17", "18", "20", "21"):
            a, b = rep.verdict(eq, conv), ref.verdict(eq, conv)
            assert a.holds_as_printed is b.holds_as_printed, (conv, eq)
            assert a.corrected_max_residual <= 1e-10
    assert rep.pd_law_16.stable_as_printed is ref.pd_law_16.stable_as_printed

    class AtHome:  # the same robot, every random pose drawn at home
        def __init__(self, r):
            self._r = r

        def __getattr__(self, k):
            return getattr(self._r, k)

        def inverse_kinematics(self, x):
            return self._r.q_home

    inst = robot_instances(AtHome(robot), 1, 1)[0]
    L = robot.characteristic_length
    D = np.diag([L if c in ("roll", "pitch", "yaw") else 1.0 for c in robot.task_coordinates])
    Mbar, _ = robot.task_dynamics(robot.q_home, np.zeros(robot.n_task))
    Ms = np.linalg.inv(D) @ Mbar @ np.linalg.inv(D)
    Ms /= np.mean(np.linalg.eigvalsh(Ms))
    got = np.linalg.inv(inst["Jh"] @ np.linalg.solve(inst["M"], inst["Jh"].T))
    assert np.max(np.abs(got - Ms)) <= 1e-10 * np.max(np.abs(Ms))
