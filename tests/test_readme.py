"""The README's usage blocks run as written and print what their comments say.

The first two ```python blocks of README.md (the planar 4RRR, then the Delta and the ankle)
are executed in one namespace; the numbers their comments quote are checked: loop residuals
~1e-16 m (≤ 1e-12 here), Jᵀτ = [1, 0, 0] (1e-12), the Delta's gravity term ≈ +9.35 N on z
(1e-3 relative) and the ankle's roll error ~8.7e-4 rad and pitch moment error ~1.7e-3 N m
(within 30 %).
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_usage_blocks_run_and_print_what_they_say():
    blocks = _python_blocks(README.read_text(encoding="utf-8"))
    assert len(blocks) >= 2
    ns: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        for code in blocks[:2]:
            exec(compile(code, str(README), "exec"), ns)  # noqa: S102 - our own README
    robot, delta = ns["robot"], ns["delta"]
    assert robot.name == "planar_4rrr" and delta.name == "delta"
    np.testing.assert_allclose(ns["J"].T @ ns["tau"], [1.0, 0.0, 0.0], atol=1e-12)
    assert delta.constraint_residual(ns["q"]) <= 1e-12
    assert ns["hbar"][2] == pytest.approx(9.3475, rel=1e-3)
    m = ns["res"].metrics
    assert abs(m["rms_error_roll_rad"] / 8.7e-4 - 1) < 0.3
    assert abs(m["rms_force_error_N"] / 1.7e-3 - 1) < 0.3
    assert ns["result"].metrics["rms_position_error_m"] is not None
