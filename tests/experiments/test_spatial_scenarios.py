"""The spatial scenarios delta_nn and delta_pd_contact: set-up, stability and (slow) measured numbers.

Engine agreement of every shipped scenario is tests/engine/test_engine.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ccrobot.experiments import run
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import setup_run
from ccrobot.experiments.stability import zero_weight_loop

TILT = math.radians(10.0)


@pytest.mark.parametrize("name", ["delta_nn", "delta_pd_contact"])
def test_starts_at_rest_on_the_tilted_floor_at_the_force_set_point(name):
    """x(0) = the trajectory centre, 2.6 mm into a floor tilted 10°: F = −f n with F_z = F_d."""
    setup = setup_run(load_scenario(name, {"duration": 0.01}))
    plant = setup.plant
    np.testing.assert_allclose(plant.task_state().xdot, 0.0, atol=1e-12)  # the ramp starts at rest
    F = plant.contact_force()
    assert F[2] == pytest.approx(-5.0, abs=0.01)  # [N]; the centre's depth is rounded to 10 µm
    assert F[0] == pytest.approx(F[2] * math.tan(TILT), rel=1e-9) and F[1] == 0.0
    assert setup.force_axes == [2] and setup.Fd.tolist() == [0.0, 0.0, -5.0]
    m = plant.measure()
    n = np.array([math.sin(TILT), 0.0, math.cos(TILT)])
    assert float(n @ m.x_env) == pytest.approx(-0.484 * math.cos(TILT), abs=1e-12)  # on the floor


def test_zero_weight_loops_are_stable_in_contact():
    for name in ("delta_nn", "delta_pd_contact"):
        loop = zero_weight_loop(load_scenario(name), contact=True)
        assert loop.spectral_radius < 1.0, name


@pytest.mark.slow
def test_nn_tracks_and_holds_the_force_where_the_flpd_does_not():
    """5 s, window [2, 5] s, compiled engine (it agrees with numpy to 3e-16 m over these 5 s).

    Measured: NN 0.376 mm on x y, 0.383 N RMS force error, mean −5.02 N; FL-PD 2.90 mm,
    3.60 N, mean −1.40 N (its zero-weight stiffness M̄ K_p ≈ 155 N/m on z against the
    NN's 2000 N/m). Thresholds ~30 % above the NN's numbers, the FL-PD's below its own.
    """
    m = {
        n: run(load_scenario(n), engine="compiled").metrics
        for n in ("delta_nn", "delta_pd_contact")
    }

    def exy(mm):
        return math.hypot(mm["rms_error_x_m"], mm["rms_error_y_m"])

    nn, pd = m["delta_nn"], m["delta_pd_contact"]
    assert not nn["diverged"] and not pd["diverged"]
    assert exy(nn) < 0.5e-3 and nn["rms_force_error_N"] < 0.5
    assert abs(nn["mean_force_N"] + 5.0) < 0.1
    assert exy(pd) > 2e-3 and pd["rms_force_error_N"] > 3.0
    assert exy(nn) / exy(pd) < 0.2
    assert nn["saturation_events"] == pd["saturation_events"] == 0
