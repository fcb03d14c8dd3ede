"""Tests of ccrobot.experiments.engines: the front door ``run(cfg, engine=)`` over both engines."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.errors import ConfigError
from ccrobot.experiments import ENGINES, compiler_available, default_engine, run
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import run_scenario


def test_engine_names_and_unknown_engine():
    assert ENGINES == ("numpy", "compiled")
    with pytest.raises(ConfigError, match="valid: numpy, compiled"):
        run(load_scenario("pd", {"duration": 0.01}), "fortran")


def test_numpy_engine_is_the_reference_runner():
    cfg = load_scenario("pd", {"duration": 0.02})
    res = run(cfg, "numpy", progress=False, batch=10)  # batch is the compiled engine's, ignored
    ref = run_scenario(cfg, progress=False)
    np.testing.assert_array_equal(res.log["x"], ref.log["x"])
    assert res.provenance["engine"]["name"] == "numpy"  # with its Newton-convergence counts
    assert res.provenance["engine"]["tracker_unconverged_ticks"] == 0


def test_default_engine_follows_the_compiler(tmp_path, monkeypatch, capsys):
    ok, _ = compiler_available()
    assert default_engine(notify=False) == ("compiled" if ok else "numpy")
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    assert compiler_available()[0] is False
    assert default_engine() == "numpy"
    assert "no C compiler" in capsys.readouterr().err
    cfg = load_scenario("pd", {"duration": 0.01})
    res = run(cfg, progress=False)  # engine=None: the default, here numpy
    assert res.provenance["engine"]["name"] == "numpy"
    np.testing.assert_array_equal(res.log["x"], run_scenario(cfg, progress=False).log["x"])
