"""Tests of ccrobot/laws/metrics.py: accumulated metrics vs direct numpy statistics; the actuation condition.

``accumulate``/``finish`` over random logs against RMS / max / mean
computed from the whole arrays; ``actuation_condition`` (closed-form
eigenvalues of ``JᵀJ``) against ``numpy.linalg.cond`` (SVD) of the scaled
``J``; numpy vs SX for both.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.laws import NUMPY
from ccrobot.laws.metrics import (
    ACCUMULATORS,
    METRIC_KEYS,
    MetricParams,
    accumulate,
    accumulator_names,
    actuation_condition,
    evaluation_window,
    finish,
    initial_accumulators,
    metric_keys,
)

from .sx import assert_agree, sx_evaluate

#: actuation_condition vs numpy.linalg.cond (relative), for condition numbers up to ~100.
COND_RTOL = 1e-10


def random_log(rng, n_rows, n_task):
    t = np.linspace(0.0, 4.0, n_rows)
    x, xc, xd, F = (rng.normal(scale=0.05, size=(n_rows, n_task)) for _ in range(4))
    F = 10.0 * F
    return t, x, xc, xd, F


def run(p, t, x, xc, xd, F, counted=None):
    acc = initial_accumulators(p)
    for k in range(len(t)):
        ok = True if counted is None else bool(counted[k])
        acc = accumulate(NUMPY, p, acc, float(t[k]), x[k], xc[k], xd[k], F[k], ok)
    return finish(p, acc)


#: Task coordinate sets: the planar robots, the five-bar, the Delta, an ankle, a full 6-D task.
TASKS = {
    "planar": ("x", "y", "yaw"),
    "five_bar": ("x", "y"),
    "delta": ("x", "y", "z"),
    "ankle": ("roll", "pitch"),
    "six": ("x", "y", "z", "roll", "pitch", "yaw"),
}


@pytest.mark.parametrize(
    ("task", "force_axis"),
    [
        ("planar", -1),
        ("planar", 1),
        ("five_bar", -1),
        ("five_bar", 0),
        ("delta", 2),
        ("ankle", -1),
        ("ankle", 1),
        ("six", 2),
    ],
)
def test_metrics_against_direct_statistics(task, force_axis):
    """Each metric over the axes of its kind present, in the unit of those axes; absent kinds null."""
    coords = TASKS[task]
    n_task = len(coords)
    rng = np.random.default_rng(10 * n_task + force_axis)
    t, x, xc, xd, F = random_log(rng, 200, n_task)
    force = (force_axis,) if force_axis >= 0 else ()
    p = MetricParams.for_task(coords, force, [1.0, 3.0], 1.5)
    pos = [i for i, c in enumerate(coords) if c in ("x", "y", "z")]
    ang = [i for i, c in enumerate(coords) if c in ("roll", "pitch", "yaw")]
    assert p.position_axes == tuple(pos) and p.angle_axes == tuple(ang)
    counted = rng.uniform(size=t.size) > 0.2  # ticks without a logged row do not count
    m = run(p, t, x, xc, xd, F, counted)
    sel = (t >= 1.0) & (t <= 3.0) & counted
    expected: dict[str, float | None] = dict.fromkeys(METRIC_KEYS)
    if pos:
        ep = np.linalg.norm(x[sel][:, pos] - xc[sel][:, pos], axis=1)
        ed = np.linalg.norm(x[sel][:, pos] - xd[sel][:, pos], axis=1)
        expected["rms_position_error_m"] = math.sqrt(np.mean(ep**2))
        expected["max_position_error_m"] = float(np.max(ep))
        expected["rms_position_error_desired_m"] = math.sqrt(np.mean(ed**2))
    if ang:
        ea = np.linalg.norm(x[sel][:, ang] - xc[sel][:, ang], axis=1)
        ead = np.linalg.norm(x[sel][:, ang] - xd[sel][:, ang], axis=1)
        expected["rms_orientation_error_rad"] = math.sqrt(np.mean(ea**2))
        expected["rms_orientation_error_desired_rad"] = math.sqrt(np.mean(ead**2))
    if force_axis >= 0:
        f = F[sel, force_axis]
        expected["rms_force_error_N"] = math.sqrt(np.mean((f - 1.5) ** 2))
        expected["mean_force_N"] = float(np.mean(f))
    for i, c in enumerate(coords):
        unit = "m" if c in ("x", "y", "z") else "rad"
        expected[f"rms_error_{c}_{unit}"] = math.sqrt(np.mean((x[sel, i] - xc[sel, i]) ** 2))
    assert set(m) == set(expected) == set(metric_keys(p))
    for key, val in expected.items():
        if val is None:
            assert m[key] is None, key
        else:
            assert m[key] == pytest.approx(val, rel=1e-12), key


def test_one_angle_axis_is_the_square_bit_for_bit():
    """A planar task's orientation sum is (ψ − ψ_c)² itself (the planar results do not move)."""
    p = MetricParams.for_task(("x", "y", "yaw"), (), [0.0, 1.0], 0.0)
    x, xc = np.array([0.1, 0.2, 1.3]), np.array([0.0, 0.1, 1.2999])
    acc = accumulate(NUMPY, p, initial_accumulators(p), 0.5, x, xc, xc, np.zeros(3), True)
    assert acc["ey2"] == (x[2] - xc[2]) ** 2
    assert acc["e2_yaw"] == acc["ey2"]


def test_window_edges_and_empty_window():
    p = MetricParams(window=[1.0, 2.0], fd=0.0, position_axes=(0, 1), angle_axes=(2,))
    t = np.array([1.0 - 2e-12, 1.0 - 5e-13, 1.5, 2.0 + 5e-13, 2.0 + 2e-12])
    x = np.zeros((5, 3))
    xc = np.zeros((5, 3))
    xc[:, 0] = [100.0, 3.0, 4.0, 0.0, 100.0]  # the outer two are outside the window
    m = run(p, t, x, xc, xc, x)
    assert m["max_position_error_m"] == 4.0
    assert m["rms_position_error_m"] == pytest.approx(math.sqrt(25.0 / 3.0), rel=1e-15)
    empty = run(MetricParams([5.0, 6.0], 0.0, (0, 1)), t, x, xc, xc, x)
    assert empty == dict.fromkeys(METRIC_KEYS)
    assert evaluation_window(2.0, 0.0, 10.0, 9.9) == [2.0, 10.0]
    assert evaluation_window(2.0, 5.0, 10.0, 1.5) == [0.0, 5.0]  # a start after the last sample


def test_accumulate_numpy_and_sx_agree():
    rng = np.random.default_rng(5)
    p = MetricParams.for_task(("x", "y", "roll", "yaw"), (1,), [0.5, 2.0], -0.7)
    names = accumulator_names(p)
    assert names[: len(ACCUMULATORS)] == ACCUMULATORS and len(names) == len(ACCUMULATORS) + 4

    def law(xp, p, *u):
        acc = dict(zip(names, u[: len(names)], strict=True))
        out = accumulate(xp, p, acc, *u[len(names) :])
        return [out[k] for k in names]

    for t, counted in ((1.0, 1.0), (1.0, 0.0), (0.2, 1.0), (2.0 + 1e-13, 1.0)):
        acc = list(rng.uniform(0.0, 2.0, len(names)))
        x, xc, xd, F = (rng.normal(size=4) for _ in range(4))
        inputs = [*acc, t, x, xc, xd, F, counted]
        ref = law(NUMPY, p, *inputs)
        assert_agree(ref, sx_evaluate(law, p, inputs))
        changed = [float(a) != b for a, b in zip(ref, acc, strict=True)]
        assert any(changed) == (counted == 1.0 and 0.5 <= t <= 2.0 + 1e-12)


def condition_law(angle_axes, char_length):
    def law(xp, _p, J):
        return [actuation_condition(xp, J, angle_axes, char_length)]

    return law


def reference_condition(J, angle_axes, char_length):
    Js = J.copy()
    for i in angle_axes:
        Js[:, i] /= char_length
    return float(np.linalg.cond(Js))


def matrix_with_singular_values(rng, n_act, sigmas):
    U, _ = np.linalg.qr(rng.normal(size=(n_act, n_act)))
    V, _ = np.linalg.qr(rng.normal(size=(len(sigmas), len(sigmas))))
    return U[:, : len(sigmas)] @ np.diag(sigmas) @ V.T


@pytest.mark.parametrize(
    ("n_act", "n_task", "angles"),
    [
        (2, 2, ()),
        (4, 2, ()),
        (3, 3, (2,)),
        (4, 3, (2,)),
        (4, 3, ()),
        (2, 2, (0, 1)),  # an ankle (roll, pitch)
        (3, 3, (0, 1, 2)),  # a spherical wrist
    ],
)
def test_actuation_condition_against_svd(n_act, n_task, angles):
    rng = np.random.default_rng(n_act * 10 + n_task)
    p = MetricParams([0.0, 1.0], 0.0, (0, 1))
    L = 0.15
    law = condition_law(angles, L)
    worst = worst_sx = 0.0
    for trial in range(12):
        if trial < 6:
            J = rng.normal(size=(n_act, n_task))
        else:  # a controlled spread of the scaled J's singular values, condition up to 30
            sig = np.sort(rng.uniform(1.0, 30.0, n_task))[::-1]
            sig[-1] = 1.0
            J = matrix_with_singular_values(rng, n_act, sig)
            for i in angles:
                J[:, i] *= L
        ref = reference_condition(J, angles, L)
        if ref > 30.0:
            continue
        val = float(law(NUMPY, p, J)[0])
        sx = float(sx_evaluate(law, p, [J])[0][0])
        worst = max(worst, abs(val - ref) / ref)
        worst_sx = max(worst_sx, abs(sx - val) / val)
    print(n_act, n_task, f"actuation_condition vs cond {worst:.1e}, numpy vs SX {worst_sx:.1e}")
    assert worst <= COND_RTOL
    # the trigonometric eigenvalue formula amplifies rounding: numpy and SX agree to COND_RTOL,
    # not to 1e-12 (measured 1e-12 at condition 27)
    assert worst_sx <= COND_RTOL


def test_actuation_condition_ill_conditioned():
    rng = np.random.default_rng(1)
    p = MetricParams([0.0, 1.0], 0.0, (0, 1))
    law = condition_law((), 1.0)
    for _ in range(20):
        J = matrix_with_singular_values(rng, 4, [1e3, float(rng.uniform(1.0, 1e3)), 1.0])
        ref = reference_condition(J, (), 1.0)
        assert float(law(NUMPY, p, J)[0]) == pytest.approx(ref, rel=COND_RTOL)


@pytest.mark.parametrize("n_task", [2, 3])
def test_actuation_condition_isotropic(n_task):
    """Orthonormal columns (times a scale): condition 1, the isotropic branch of the 3x3 formula."""
    rng = np.random.default_rng(n_task)
    p = MetricParams([0.0, 1.0], 0.0, (0, 1))
    law = condition_law((), 1.0)
    for scale in (1.0, 3.7, 1e-3):
        Q, _ = np.linalg.qr(rng.normal(size=(4, n_task)))
        J = scale * Q
        val = float(law(NUMPY, p, J)[0])
        assert val == pytest.approx(1.0, abs=1e-12)
        assert val == pytest.approx(reference_condition(J, (), 1.0), abs=1e-12)
        assert float(sx_evaluate(law, p, [J])[0][0]) == pytest.approx(1.0, abs=1e-12)
    # the yaw scaling makes a column of length L isotropic (exactly: p2 = 0 in the 3x3 formula)
    J = np.zeros((3, n_task))
    for i in range(n_task):
        J[i, i] = 2.0
    J[n_task - 1, n_task - 1] = 0.3
    law = condition_law((n_task - 1,), 0.15)
    assert float(law(NUMPY, p, J)[0]) == 1.0
    assert float(sx_evaluate(law, p, [J])[0][0]) == 1.0


def singular_matrices(rng, n_task):
    zero_col = rng.normal(size=(4, n_task))
    zero_col[:, -1] = 0.0
    repeated = rng.normal(size=(4, n_task))
    repeated[:, 1] = repeated[:, 0]
    return {"zero column": zero_col, "repeated column": repeated, "zero": np.zeros((4, n_task))}


@pytest.mark.parametrize("n_task", [2, 3])
def test_actuation_condition_singular(n_task):
    """Rank-deficient J: far above the runner's warning level (100) in both namespaces; inf for 2 coordinates."""
    p = MetricParams([0.0, 1.0], 0.0, (0, 1))
    law = condition_law((), 1.0)
    for what, J in singular_matrices(np.random.default_rng(9), n_task).items():
        assert reference_condition(J, (), 1.0) > 1e15, what
        for val in (float(law(NUMPY, p, J)[0]), float(sx_evaluate(law, p, [J])[0][0])):
            assert val > 1e7, what
            if n_task == 2 or what == "zero":
                assert val == math.inf, what


def test_actuation_condition_singular_three_coordinates_is_inf():
    p = MetricParams([0.0, 1.0], 0.0, (0, 1))
    law = condition_law((), 1.0)
    for J in singular_matrices(np.random.default_rng(9), 3).values():
        assert float(law(NUMPY, p, J)[0]) == math.inf


def test_actuation_condition_of_more_than_three_coordinates_on_numpy():
    """Six coordinates (numpy only: SVD), angle columns scaled; singular gives inf."""
    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 6))
    angles, L = (3, 4, 5), 0.2
    assert actuation_condition(NUMPY, J, angles, L) == pytest.approx(
        reference_condition(J, angles, L), rel=1e-12
    )
    J[:, 5] = 0.0
    assert actuation_condition(NUMPY, J, angles, L) == math.inf
