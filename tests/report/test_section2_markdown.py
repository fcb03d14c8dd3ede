"""Tests of ccrobot.report.section2_markdown: the Section 2 verification as Markdown."""

from __future__ import annotations

from ccrobot.report.section2_markdown import section2_markdown
from ccrobot.symbolic.section2 import CONVENTIONS, EQUATIONS, verify_section2


def test_markdown_has_one_table_row_per_equation_and_convention():
    report = verify_section2(n_instances=20, seed=0)
    md = section2_markdown(report)
    assert md.startswith("# Paper Section 2")
    assert r"\Omega" in md and r"\Delta" in md and "| (14) |" in md
    for conv in CONVENTIONS:
        assert f"## Convention `{conv}`" in md
    assert md.count("| (") == len(EQUATIONS) * len(CONVENTIONS)
    assert "**no**" in md  # (21) fails under both conventions
