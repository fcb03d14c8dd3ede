"""Tests of ccrobot/report/runset.py: the run set's groups and the rates it computes."""

from __future__ import annotations

import pytest

from ccrobot.report.runset import (
    ABLATION,
    FAULTS,
    SAMPLING_RATES_HZ,
    VARIANTS,
    paper_run_set,
    stable_rate_overrides,
)


@pytest.fixture(scope="module")
def quick_specs():
    return {s.name: s for s in paper_run_set(quick=True)}


def test_sampling_rate_group_and_computed_rates(quick_specs):
    specs = quick_specs
    rates = sorted(
        dict(s.overrides)["control.rate_hz"] for s in specs.values() if s.group == "sampling_rate"
    )
    assert rates == sorted(SAMPLING_RATES_HZ)
    for s in specs.values():
        ov = dict(s.overrides)
        if s.group == "sampling_rate":
            assert ov["plant.dt"] == 1.0 / ov["control.rate_hz"]
            assert ov["environment.kind"] == "none" and ov["controller.task_scale"] == 1.0
    # free_to_contact without task scaling, and the Me = Be = 0 grid points: 5 kHz (computed:
    # the lowest studied rate stable with the Nyquist margin)
    ftc = dict(specs["free_to_contact"].overrides)
    assert ftc["controller.task_scale"] == 1.0 and ftc["control.rate_hz"] == 5000.0
    assert "spectral radius" in specs["free_to_contact"].note
    for name, s in specs.items():
        if s.group == "environment" and not name.endswith("_scaled"):
            rate = dict(s.overrides).get("control.rate_hz", 1000.0)
            me, be = s.params["Me"], s.params["Be"]
            assert rate == (5000.0 if me == 0 and be == 0 else 1000.0), name
    # at the scenario's own rate nothing is added
    assert stable_rate_overrides("nn_position", {}) == ({}, "")


def test_ablation_and_fault_runs(quick_specs):
    specs = quick_specs
    fig3 = dict(specs["fig3_nn_position"].overrides)
    for name, ablation in ABLATION.items():
        ov = dict(specs[name].overrides)
        assert specs[name].scenario == "nn_position" and ov["controller.ablation"] == ablation
        assert ov["duration"] == fig3["duration"]
        assert ov.get("metrics.eval_start") == fig3.get("metrics.eval_start")
    # the shipped actuator_failure uses the bounded QP; every fault run names its split
    assert {n: ov["redundancy.method"] for n, ov in FAULTS.items()} == {
        "fault_4rrr_aware": "min_norm",
        "fault_4rrr_aware_qp": "bounded_qp",
        "fault_4rrr_unaware": "min_norm",
        "fault_3rrr_unaware": "min_norm",
    }
    assert specs["fault_4rrr_aware_qp"].config()["redundancy.method"] == "bounded_qp"


def test_variant_runs(quick_specs):
    specs = {n: s for n, s in quick_specs.items() if s.group == "variants"}
    assert set(specs) == set(VARIANTS)
    assert specs["variant_nn_partitioned"].config()["controller.partitioned"] is True
    frozen = specs["nn_tuned_frozen"].config()
    assert frozen["controller.eta1"] == 0.0 and frozen["controller.eta2"] == 0.0
    assert specs["nn_tuned_free"].config()["environment.kind"] == "none"


def test_spatial_pairs_differ_only_in_the_controller(quick_specs):
    """Equal terms: each pair's scenarios share every key outside controller.* (the report's promise)."""
    from ccrobot.report.runset import FULL, SPATIAL_PAIRS, SPATIAL_VARIANTS, spatial_runs

    for pd, nn in SPATIAL_PAIRS:
        a, b = quick_specs[pd].config(), quick_specs[nn].config()
        assert a["controller.type"] == "pd" and b["controller.type"] == "nn"
        differ = {k for k in a.values if a[k] != b[k] and not k.startswith("controller.")}
        assert differ <= {"name", "description"}, differ
        assert quick_specs[pd].group == quick_specs[nn].group == "spatial"
    quick = [s.name for s in quick_specs.values() if s.group == "spatial"]
    assert len(quick) == 2 * len(SPATIAL_PAIRS)  # the quick set stays small
    full = {s.name: s for s in spatial_runs(FULL)}
    for _, nn in SPATIAL_PAIRS:
        for k, ov in SPATIAL_VARIANTS.items():
            assert dict(full[f"{nn}_{k}"].overrides).items() >= ov.items()
            assert full[f"{nn}_{k}"].params == {"pair": nn, "role": k}
