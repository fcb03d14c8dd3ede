"""``report.html`` of the quick reproduction in headless Chromium, offline.

Checked in the rendered page: no ``console.error``, no uncaught exception, no
network request, every figure decoded (``naturalWidth > 0``; as many as
``figures/*.png``) and one claims-table row per claim of ``claims.json`` with
its verdict. Two mutated copies prove the checks can fail: the images removed
(or corrupted), and an external ``<script src>``.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

#: Per figure: (alt, complete, naturalWidth); per claims-table row: (id, verdict).
_PAGE_FACTS = """() => {
  const figures = Array.from(document.querySelectorAll("figure")).map(f => {
    const img = f.querySelector("img");
    return img ? [img.alt, img.complete, img.naturalWidth] : [f.id, false, 0];
  });
  const tables = Array.from(document.querySelectorAll("table")).filter(t => {
    const h = Array.from(t.querySelectorAll("th")).map(th => th.textContent.trim());
    return h[0] === "id" && h.includes("verdict");
  });
  const rows = tables.flatMap(t => {
    const h = Array.from(t.querySelectorAll("th")).map(th => th.textContent.trim());
    const v = h.indexOf("verdict");
    return Array.from(t.querySelectorAll("tr")).filter(r => r.querySelector("td")).map(r => {
      const c = r.querySelectorAll("td");
      return [c[0].textContent.trim(), c[v] ? c[v].textContent.trim() : null];
    });
  });
  return {figures: figures, claimsTables: tables.length, claimRows: rows};
}"""


def report_problems(visit: Any, claims: list[dict[str, Any]], n_figures: int) -> list[str]:
    """Everything wrong with an opened report page (empty when it is fine)."""
    facts = visit.page.evaluate(_PAGE_FACTS)
    problems = visit.problems()
    decoded = [f for f in facts["figures"] if f[1] and f[2] > 0]
    problems += [f"figure {f[0]!r} not decoded" for f in facts["figures"] if f not in decoded]
    if len(decoded) != n_figures:
        problems.append(f"{len(decoded)} figures decoded, {n_figures} expected")
    if facts["claimsTables"] != 1:
        problems.append(f"{facts['claimsTables']} claims tables, 1 expected")
    rows = Counter(cid for cid, _ in facts["claimRows"])
    for c in claims:
        if rows[c["id"]] != 1:
            problems.append(f"claim {c['id']}: {rows[c['id']]} table rows, 1 expected")
    extra = set(rows) - {c["id"] for c in claims}
    if extra:
        problems.append(f"claims table rows for unknown claims {sorted(extra)}")
    verdicts = dict(facts["claimRows"])
    for c in claims:
        if c["id"] in verdicts and verdicts[c["id"]] != c["verdict"]:
            problems.append(f"claim {c['id']}: verdict {verdicts[c['id']]!r}, not {c['verdict']!r}")
    return problems


@pytest.fixture(scope="module")
def expected(reproduction: Path) -> tuple[list[dict[str, Any]], int]:
    claims = json.loads((reproduction / "claims.json").read_text())
    n_figures = len(list((reproduction / "figures").glob("*.png")))
    assert claims and n_figures > 0
    return claims, n_figures


def test_report_renders_offline(open_page, reproduction, expected):
    claims, n_figures = expected
    with open_page(reproduction / "report.html") as visit:
        assert report_problems(visit, claims, n_figures) == []


@pytest.mark.parametrize("how", ["removed", "corrupted"])
def test_mutation_report_without_images_fails(open_page, reproduction, expected, tmp_path, how):
    claims, n_figures = expected
    html = (reproduction / "report.html").read_text(encoding="utf-8")
    if how == "removed":
        bad, n = re.subn(r"<img [^>]*>", "", html)
    else:  # valid base64, not a PNG
        bad, n = re.subn(
            r"data:image/png;base64,[A-Za-z0-9+/=]+", "data:image/png;base64,AAAA", html
        )
    assert n == n_figures
    copy = tmp_path / "report.html"
    copy.write_text(bad, encoding="utf-8")
    with open_page(copy) as visit:
        problems = report_problems(visit, claims, n_figures)
    assert f"0 figures decoded, {n_figures} expected" in problems
    assert sum("not decoded" in p for p in problems) == n_figures


def test_mutation_report_with_external_script_fails(open_page, reproduction, expected, tmp_path):
    claims, n_figures = expected
    html = (reproduction / "report.html").read_text(encoding="utf-8")
    url = "https://cdn.example.invalid/tracker.js"
    bad = html.replace("</head>", f'<script src="{url}"></script></head>', 1)
    assert bad != html
    copy = tmp_path / "report.html"
    copy.write_text(bad, encoding="utf-8")
    with open_page(copy) as visit:
        problems = report_problems(visit, claims, n_figures)
    assert f"network request: {url}" in problems
    # the figures and the claims table are still fine: only the request is reported
    assert all(p.startswith(("network request", "console.error")) for p in problems), problems
