"""Headless Chromium (Debian's ``chromium``) driven by playwright, offline.

The browser is the system one (``executable_path``; playwright's own browser
download is never used). Without playwright or Chromium the browser tests skip
with the reason, unless ``CCROBOT_REQUIRE_BROWSER=1`` (set by ``.ci/run``),
which turns the skip into a failure.

Every page is opened from ``file://`` with the network blocked: a request for
anything that is not ``file:``, ``data:`` or ``blob:`` is aborted and recorded
as a problem, as is every ``console.error`` and uncaught exception.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

REQUIRE_ENV = "CCROBOT_REQUIRE_BROWSER"
#: Software WebGL (SwiftShader) must be asked for explicitly in recent headless Chromium; the
#: networking switches stop Chromium's own background requests (updates, sync, QUIC probes).
CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
LOCAL_SCHEMES = ("file:", "data:", "blob:")
VIEWPORT = {"width": 800, "height": 600}


def _unavailable(reason: str) -> None:
    if os.environ.get(REQUIRE_ENV) == "1":
        pytest.fail(f"{reason}; {REQUIRE_ENV}=1 requires the browser tests to run", pytrace=False)
    pytest.skip(f"{reason} (browser tests skipped)")


def chromium_executable() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless Chromium (a playwright ``Browser``) for one test module.

    Module scope, not session: while playwright's synchronous API is active its
    event loop counts as running in the main thread, and ``asyncio.run`` in
    later tests (tests/viz) would fail.
    """
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("the playwright package is not installed (pip install '.[dev]')")
    exe = chromium_executable()
    if exe is None:
        _unavailable("no chromium on PATH (Debian: apt-get install chromium)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=list(CHROMIUM_ARGS))
        try:
            yield b
        finally:
            b.close()


@dataclass
class Visit:
    """One page opened offline, with what went wrong while it ran.

    Attributes:
        page: The playwright ``Page``.
        console_errors: Text of every ``console.error``.
        page_errors: Every uncaught exception.
        requests: Every blocked (non-local) request URL.
    """

    page: Any
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def problems(self) -> list[str]:
        return (
            [f"console.error: {t}" for t in self.console_errors]
            + [f"uncaught exception: {t}" for t in self.page_errors]
            + [f"network request: {u}" for u in self.requests]
        )


@contextlib.contextmanager
def open_offline(browser: Any, path: Path) -> Iterator[Visit]:
    """Open ``path`` from ``file://`` in a fresh context with the network blocked."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    try:
        page = context.new_page()
        visit = Visit(page)

        def route(r: Any) -> None:
            url = r.request.url
            if url.startswith(LOCAL_SCHEMES):
                r.continue_()
            else:
                visit.requests.append(url)
                r.abort()

        page.route("**/*", route)
        page.on(
            "console",
            lambda m: visit.console_errors.append(m.text) if m.type == "error" else None,
        )
        page.on("pageerror", lambda e: visit.page_errors.append(str(e)))
        page.goto(path.resolve().as_uri(), wait_until="load")
        yield visit
    finally:
        context.close()


@pytest.fixture(scope="module")
def open_page(browser: Any) -> Any:
    """``open_page(path)``: :func:`open_offline` in the session's browser (a context manager)."""
    return lambda path: open_offline(browser, path)


@pytest.fixture(scope="session")
def reproduction(quick_reproduction) -> Path:
    """The session's quick reproduction directory (it must have succeeded)."""
    out, rc, _, stderr = quick_reproduction
    assert rc == 0, stderr
    return out
