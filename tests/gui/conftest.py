"""The GUI's browser tests: a real ``inwheel gui`` server started in a temporary folder on a
free port, and the system Chromium driven headless by Playwright (nothing is downloaded:
the browser is launched by its path). Skipped, with the reason, without either."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from typing import Any

import pytest
from gui_helpers import start_server, stop_server


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    pytest.importorskip("starlette")
    pytest.importorskip("uvicorn")
    folder = tmp_path_factory.mktemp("guifolder")
    proc, url = start_server(folder)
    info: dict[str, Any] = {"url": url, "folder": folder, "proc": proc}
    yield info
    code, out = stop_server(proc)
    info["exit"] = (code, out)
    assert code == 0, out
    assert "stopped" in out
    assert "Traceback" not in out, out


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    sync_api = pytest.importorskip("playwright.sync_api")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("no system chromium (apt-get install chromium)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(browser: Any, server: dict[str, Any]) -> Iterator[Any]:
    """One page for the module's tests (loading Plotly.js and the first analysis takes
    seconds on a loaded machine); each test opens its tab and its design."""
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(server["url"])
    pg.wait_for_selector("body[data-ready='1']", timeout=60_000)
    # the first analysis: in a fresh checkout numba compiles the beam kernels first (its
    # cache is cold), which takes a minute on a loaded machine; later ones take milliseconds
    pg.wait_for_function("window.inwheel.drawnSeq > 0", timeout=240_000)
    pg.errors = errors
    yield pg
    ctx.close()
    assert not errors, errors
