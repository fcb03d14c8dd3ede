"""Tests of ccrobot.bench.flpd: one FL-PD evaluation timed on every back end (figures not asserted)."""

from __future__ import annotations

import numpy as np
import pytest

from ccrobot.bench.flpd import bench_flpd
from ccrobot.symbolic.codegen import CACHE_ENV


@pytest.fixture(scope="module")
def session_cache(tmp_path_factory):
    # the directory tests/symbolic/test_flpd.py compiles into: a hit when it ran first
    d = tmp_path_factory.getbasetemp() / "ccrobot-cache"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(d))
        yield d


def test_bench_flpd(five_bar, session_cache):
    res = bench_flpd(five_bar, number=200, repeat=2)
    assert res["status"] in ("compiled", "hit", "vm")
    for k in ("fastcall_us", "fastcall_inplace_us", "vm_us", "numeric_us"):
        assert np.isfinite(res[k]) and res[k] > 0
    assert res["max_abs_diff"] < 1e-10
