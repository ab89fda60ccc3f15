"""``inwheel gui`` in a real browser (headless Chromium through Playwright) against a server
the tests start in a temporary folder (see conftest.py).

Screenshots of every view go to the test's temporary folder (and, with
``INWHEEL_GUI_SCREENSHOTS=DIR``, to DIR too: how docs/images/gui/ was made)."""

from __future__ import annotations

import io
import os
import shutil
import socket
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gui_helpers import ROOT, gui_env

from inwheel.design import load_design
from inwheel.solvers import analyze

EXAMPLES = ROOT / "examples"


def shot(page: Any, folder: Path, name: str) -> Path:
    """A screenshot of the page into ``folder`` (and INWHEEL_GUI_SCREENSHOTS), asserted not
    blank: the grey levels vary (a blank or single-colour page has a spread near 0)."""
    from PIL import Image

    path = folder / f"{name}.png"
    data = page.screenshot(path=str(path))
    img = np.asarray(Image.open(io.BytesIO(data)).convert("L"), dtype=float)
    assert img.std() > 5.0, f"{name}: the screenshot looks blank (std {img.std():.1f})"
    # and it holds a picture, not only text: many distinct grey levels
    assert len(np.unique(img.astype(int))) > 64, name
    extra = os.environ.get("INWHEEL_GUI_SCREENSHOTS")
    if extra:
        Path(extra).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(extra) / path.name)
    return path


def drawn(page: Any) -> int:
    return int(page.evaluate("window.inwheel.drawnSeq"))


def wait_idle(page: Any, after: int, timeout: float = 30_000) -> None:
    """Wait until an analysis newer than ``after`` is drawn and none is waiting."""
    page.wait_for_function(
        f"window.inwheel.drawnSeq > {after} && !window.inwheel.inflight && "
        "!window.inwheel.pending && !window.inwheel.drawing && !window.inwheel.toDraw",
        timeout=timeout)


def wheel_data(page: Any) -> list[Any]:
    """The deformed centrelines drawn in the wheel plot (its traces' data)."""
    return page.evaluate("document.getElementById('wheel-plot').data.map(t => [t.x, t.y])")


def tab(page: Any, view: str) -> None:
    page.click(f'#tabs button[data-view="{view}"]')


def open_example(page: Any, name: str = "handtruck_fixed.toml") -> None:
    """The design tab with ``name`` opened and drawn (the analysis of the opened design, not
    one of an edit still under way: leaving a typed-in field fires its change event)."""
    tab(page, "design")
    page.evaluate("window.inwheel.file = null")
    page.select_option("#example-select", name)
    page.click("#open-example")
    page.wait_for_function(f"window.inwheel.file === '{name}'")
    seq = page.evaluate("window.inwheel.seq")  # the opened design's analysis
    wait_idle(page, seq - 1)
    same = page.evaluate("JSON.stringify(window.inwheel.lastDesign) === "
                         "JSON.stringify(window.inwheel.design)")
    assert same, f"{name}: the drawn design is not the one opened"


def set_field(page: Any, key: str, value: str) -> None:
    el = page.locator(f'.field[data-key="{key}"] [data-k]')
    el.fill(value)
    el.dispatch_event("change")


def test_help_does_not_load_the_web_stack() -> None:
    code = ("import sys; from inwheel.cli import build_parser; build_parser(); "
            "print(any(m in sys.modules for m in ('starlette', 'uvicorn', 'plotly')))")
    out = subprocess.run([sys.executable, "-c", code], env=gui_env(), capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "False"


def test_port_in_use_is_one_line(tmp_path: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "inwheel.cli", "gui", "--port", str(port),
                            "--no-browser"], cwd=tmp_path, env=gui_env(), capture_output=True,
                           text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert f"port {port}" in lines[0] and "--port" in lines[0]


def test_design_outside_the_folder_is_refused(tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, "-m", "inwheel.cli", "gui",
                        str(EXAMPLES / "handtruck_fixed.toml"), "--no-browser", "--port", "0"],
                       cwd=tmp_path, env=gui_env(), capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "current folder" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_design_view_matches_the_library(page: Any, tmp_path: Path) -> None:
    open_example(page)
    shown = page.evaluate("window.inwheel.last")
    ref = analyze(load_design(EXAMPLES / "handtruck_fixed.toml"))
    assert shown["elements_per_spring"] == 240  # the design's own mesh at rest
    np.testing.assert_allclose(shown["stiffness_N_per_mm"], ref.stiffness_N_per_mm, rtol=1e-9)
    assert shown["max_stress_MPa"] == pytest.approx(ref.max_stress_MPa, rel=1e-9)
    # what the table prints (5 significant digits) is that number
    assert float(page.inner_text("#k-mean")) == pytest.approx(ref.mean_stiffness_N_per_mm,
                                                               rel=1e-4)
    assert float(page.inner_text("#peak")) == pytest.approx(ref.max_stress_MPa, rel=1e-4)
    # every field of the file is in the form, with its thesis name and unit
    row = page.locator('.field[data-key="spoke.offset"]')
    assert "M_V" in row.inner_text() and "mm" in row.inner_text()
    assert page.locator('.field[data-key="spoke.offset"] [data-k]').input_value() == "53"
    shot(page, tmp_path, "design")


def test_slider_reanalyses_and_latency(page: Any, tmp_path: Path) -> None:
    open_example(page)
    k0 = page.evaluate("window.inwheel.last.mean_stiffness_N_per_mm")
    pic0 = wheel_data(page)
    slider = 'input[data-slider="spoke.heights.rim"]'
    # 20 drag steps: each an input event, then the redrawn picture (latest wins). The page
    # measures each from the input event to the first frame painted after the redraw.
    page.evaluate("window.inwheel.latencies = []; window.inwheel.timings = []")
    for i in range(20):
        after = drawn(page)
        page.evaluate(f"""() => {{ const s = document.querySelector('{slider}');
            s.value = {2.8 + 0.02 * (i + 1)}; s.dispatchEvent(new Event('input')); }}""")
        wait_idle(page, after)
        if i == 0:  # while dragging: the load angles only; the curve and torsion are pending
            assert "pending" in page.inner_text("#torsion")
            assert page.evaluate("window.inwheel.last.pending").count("force_travel") == 1
            shot(page, tmp_path, "design-drag")
    lat = page.evaluate("window.inwheel.latencies")
    parts = page.evaluate("window.inwheel.timings")
    med = statistics.median(lat)
    load = os.getloadavg()[0]
    print(f"\nslider-to-picture latency over {len(lat)} drags at 50 elements per spring "
          f"(load average {load:.2f}): median {med:.1f} ms, worst {max(lat):.1f} ms, "
          f"best {min(lat):.1f} ms")
    print("  of which (median): " + ", ".join(
        f"{k} {statistics.median(t[k] for t in parts):.1f} ms"
        for k in ("fetch_ms", "handler_ms", "server_ms", "plot_ms", "paint_ms")) +
        f"; {sum(t['path'] == 'animate' for t in parts)} of {len(parts)} redrawn by "
        "Plotly.animate")
    assert len(lat) == 20
    live = page.evaluate("window.inwheel.last")
    assert live["elements_per_spring"] == 50
    assert live["mean_stiffness_N_per_mm"] > k0  # a thicker spring is stiffer
    h_rim = page.evaluate("window.inwheel.design.spoke.heights.rim")  # the slider's step
    assert h_rim == pytest.approx(3.2, abs=0.01)
    assert page.evaluate("window.inwheel.design.spoke.heights.hub") == "rim"  # the tie stays
    # the slider held still: the pending figures are filled (same mesh, full analysis)
    page.wait_for_function("window.inwheel.last.pending.length === 0 && "
                           "!window.inwheel.drawing", timeout=30_000)
    filled = page.evaluate("window.inwheel.last")
    assert filled["elements_per_spring"] == 50
    assert filled["mean_stiffness_N_per_mm"] == live["mean_stiffness_N_per_mm"]
    ref50 = analyze(load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(H_RIM=h_rim)
                    .with_mesh(elements=50))
    assert filled["torsional_stiffness_N_mm_per_rad"]["ccw"] == pytest.approx(
        ref50.torsional_stiffness_ccw_N_mm_per_rad, rel=1e-9)
    assert "pending" not in page.inner_text("#results")
    # release: the design's mesh again, picture changed
    after = drawn(page)
    page.dispatch_event(slider, "change")
    wait_idle(page, after)
    rest = page.evaluate("window.inwheel.last")
    assert rest["elements_per_spring"] == 240
    ref = analyze(load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(H_RIM=h_rim))
    np.testing.assert_allclose(rest["stiffness_N_per_mm"], ref.stiffness_N_per_mm, rtol=1e-9)
    assert rest["max_load_stress_MPa"] == pytest.approx(ref.max_load_stress_MPa, rel=1e-9)
    assert wheel_data(page) != pic0
    assert med < 2000  # loose: the machine is shared; the numbers are printed above


def test_invalid_value_shows_the_fields_message(page: Any, tmp_path: Path) -> None:
    open_example(page)
    seq = page.evaluate("window.inwheel.last.picture.hub_radius")
    pic = wheel_data(page)
    set_field(page, "wheel.rim_radius", "20")
    page.wait_for_function("document.querySelector('.field[data-key=\"wheel.rim_radius\"] "
                           ".err').textContent.length > 0")
    err = page.inner_text('.field[data-key="wheel.rim_radius"] .err')
    assert "must exceed hub radius" in err
    assert wheel_data(page) == pic  # the last valid picture stays
    assert page.evaluate("window.inwheel.last.picture.hub_radius") == seq
    shot(page, tmp_path, "design-invalid")
    set_field(page, "spoke.heights.mid", "-1")
    page.wait_for_function("document.querySelector('.field[data-key=\"spoke.heights.mid\"] "
                           ".err').textContent.length > 0")
    assert "section height" in page.inner_text('.field[data-key="spoke.heights.mid"] .err')
    # fixing the value clears the message and draws again
    set_field(page, "spoke.heights.mid", "1.8")
    after = drawn(page)
    set_field(page, "wheel.rim_radius", "90")
    wait_idle(page, after)
    assert page.inner_text('.field[data-key="wheel.rim_radius"] .err') == ""


def test_tread_and_via_in_the_form(page: Any, tmp_path: Path) -> None:
    """The optional [tread]: its rows follow the shape, the plate stiffness is the
    library's, a new shape keeps only the fields it uses; spoke.via is a table of points."""
    open_example(page, "handtruck_fixed_tread.toml")
    d = load_design(EXAMPLES / "handtruck_fixed_tread.toml")
    ref = analyze(d)
    assert ref.tread is not None
    shown = page.evaluate("window.inwheel.last.tread.mean_plate_stiffness_N_per_mm")
    assert shown == pytest.approx(ref.tread.mean_plate_stiffness_N_per_mm, rel=1e-9)
    assert float(page.inner_text("#k-plate")) == pytest.approx(shown, rel=1e-4)
    page.locator('fieldset[data-table="tread"]').scroll_into_view_if_needed()
    shot(page, tmp_path, "design-tread")
    page.evaluate("document.querySelector('#view-design aside').scrollTop = 0")
    visible = page.evaluate("""Array.from(document.querySelectorAll(
        'fieldset[data-table="tread"] .field')).filter(r => !r.hidden).map(r => r.dataset.key)""")
    assert set(visible) == {"tread.shape", "tread.material", "tread.outer_radius",
                            "tread.count", "tread.cord_diameter"}  # o-rings
    # a linear tread: the o-ring fields go, radial_stiffness is required, then analysed
    page.select_option('.field[data-key="tread.shape"] select', "linear")
    page.wait_for_function("document.querySelector('.field[data-key=\"tread.radial_stiffness\"]"
                           " .err').textContent.includes('required')")
    assert page.evaluate("Object.keys(window.inwheel.design.tread).sort()") == \
        ["outer_radius", "shape"]
    after = drawn(page)
    set_field(page, "tread.radial_stiffness", "300")
    wait_idle(page, after)
    lin = analyze(d.with_tread(shape="linear", radial_stiffness=300.0))
    assert lin.tread is not None
    assert page.evaluate("window.inwheel.last.tread.mean_plate_stiffness_N_per_mm") == \
        pytest.approx(lin.tread.mean_plate_stiffness_N_per_mm, rel=1e-9)
    # no tread: the table goes from the design
    after = drawn(page)
    page.uncheck('fieldset[data-table="tread"] [data-table-on]')
    wait_idle(page, after)
    assert page.evaluate("window.inwheel.design.tread === undefined")
    assert page.evaluate("window.inwheel.last.tread") is None
    # spoke.via: a point added is a row; a point the geometry refuses is the field's message
    page.click('.field[data-key="spoke.via"] .pt-add')
    page.wait_for_function("document.querySelector('.field[data-key=\"spoke.via\"] .err')"
                           ".textContent.length > 0 || window.inwheel.design.spoke.via")
    assert page.evaluate("window.inwheel.design.spoke.via") == [[0, 0]]
    page.wait_for_function("!window.inwheel.inflight && !window.inwheel.drawing")
    # (0, 0) is the wheel's centre, inside the hub: the geometry's message (it names no
    # field) goes beside the field that was changed
    assert "leaves the annulus" in page.inner_text('.field[data-key="spoke.via"] .err')
    page.click('.field[data-key="spoke.via"] .pt-del')
    after = drawn(page)
    page.wait_for_function("window.inwheel.design.spoke.via === undefined")
    wait_idle(page, after)
    assert page.inner_text('.field[data-key="spoke.via"] .err') == ""


def test_optimize_options_are_checked(page: Any) -> None:
    """The optimize view: every [optimize] key and the chosen algorithm's own options,
    checked as the CLI checks them (the message beside the field), without starting."""
    open_example(page)
    tab(page, "optimize")
    page.check('#vars tr[data-var="H_RIM"] input[type=checkbox]')
    page.select_option('#opt-form [data-o="algorithm"]', "gradient")
    page.wait_for_function("document.querySelector('#opt-msg').textContent.includes('gradient')")
    names = page.evaluate("Array.from(document.querySelectorAll('#opt-options-rows [data-opt]'))"
                          ".map(e => e.dataset.opt)")
    assert {"method", "starts", "max_evaluations", "stress", "ks_parameter"} <= set(names)
    for key in ("budget", "wall_s", "objective", "penalty_weight", "strict_bounds", "seed"):
        assert page.locator(f'#opt-form [data-o="{key}"]').count() == 1, key
    page.fill('[data-opt="starts"]', "0")
    page.dispatch_event('[data-opt="starts"]', "change")
    row = '[data-okey="optimize.options.starts"]'
    page.wait_for_function(f"document.querySelector('{row} .err').textContent.length > 0")
    assert "whole number" in page.inner_text(f"{row} .err")
    page.fill('[data-opt="starts"]', "2")
    page.select_option('[data-opt="method"]', "SLSQP")
    page.wait_for_function(f"document.querySelector('{row} .err').textContent === '' && "
                           "document.querySelector('#opt-msg').textContent.includes('checked')")
    assert page.evaluate("optimizeTable().options") == {"starts": 2, "method": "SLSQP"}
    # a bound the geometry refuses: the variable's row
    page.fill('#vars tr[data-var="H_RIM"] .hi', "400")
    page.dispatch_event('#vars tr[data-var="H_RIM"] .hi', "change")
    page.wait_for_function("document.querySelector('#var-err').textContent.includes('H_RIM')")
    page.fill('#vars tr[data-var="H_RIM"] .hi', "3.5")
    page.dispatch_event('#vars tr[data-var="H_RIM"] .hi', "change")
    page.wait_for_function("document.querySelector('#var-err').textContent === '' && "
                           "document.querySelector('#opt-msg').textContent.includes('checked')")
    # the algorithm's options follow the algorithm
    page.select_option('#opt-form [data-o="algorithm"]', "cmaes")
    page.wait_for_function("document.querySelector('#opt-options-rows [data-opt=\"sigma0\"]')")


def test_bad_upload_is_a_message(page: Any, tmp_path: Path) -> None:
    tab(page, "design")
    bad = tmp_path / "broken.toml"
    bad.write_text("[wheel\nhub_radius = 22\n")
    page.set_input_files("#upload", str(bad))
    page.wait_for_function("document.querySelector('#open-msg').textContent.includes('TOML')")
    assert "broken.toml" in page.inner_text("#open-msg")
    typo = tmp_path / "typo.toml"
    typo.write_text((EXAMPLES / "handtruck_fixed.toml").read_text()
                    .replace("offset = 53.0", "ofset = 53.0"))
    page.set_input_files("#upload", str(typo))
    page.wait_for_function("document.querySelector('#open-msg').textContent.includes('ofset')")
    assert "did you mean" in page.inner_text("#open-msg").lower()
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 300_000)
    page.set_input_files("#upload", str(big))
    page.wait_for_function("document.querySelector('#open-msg').textContent.includes('large')")
    good = tmp_path / "mine.toml"
    good.write_text((EXAMPLES / "handtruck_revolute.toml").read_text())
    after = drawn(page)
    page.set_input_files("#upload", str(good))
    wait_idle(page, after)
    assert page.evaluate("window.inwheel.last.joints.hub") == "revolute"


def test_paths_outside_the_folder_are_refused(page: Any, server: dict[str, Any]) -> None:
    url = server["url"]
    for name in ("../escape.toml", "/etc/hosts.toml", "sub/x.toml", "..toml"):
        r = page.request.post(url + "api/open", data={"source": "folder", "name": name})
        assert r.status == 422, name
        assert "error" in r.json()
    r = page.request.post(url + "api/save", data={"design": page.evaluate(
        "window.inwheel.design"), "name": "../out.toml"})
    assert r.status == 422
    assert not (server["folder"].parent / "out.toml").exists()
    r = page.request.post(url + "api/upload", data="x" * 400_000)
    assert r.status == 422 and "large" in r.json()["error"]


def test_downloads(page: Any, tmp_path: Path) -> None:
    ezdxf = pytest.importorskip("ezdxf")
    open_example(page)
    with page.expect_download() as dl:
        page.click('button.dl[data-fmt="dxf"]')
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    assert path.name == "handtruck_fixed.dxf"
    doc = ezdxf.readfile(path)
    layers = {e.dxf.layer for e in doc.modelspace()}
    assert len(doc.modelspace()) > 0 and layers
    with page.expect_download() as dl:
        page.click('button.dl[data-fmt="toml"]')
    toml_path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(toml_path)
    d = load_design(toml_path)
    assert d == load_design(EXAMPLES / "handtruck_fixed.toml")
    with page.expect_download() as dl:
        page.click('button.dl[data-fmt="svg"]')
    svg = tmp_path / "w.svg"
    dl.value.save_as(svg)
    assert svg.read_text().lstrip().startswith("<")


@pytest.mark.slow  # the report ranks the materials: ~10 s on a loaded 2-core machine
def test_report_download(page: Any, tmp_path: Path) -> None:
    open_example(page)
    with page.expect_download(timeout=120_000) as dl:
        page.click('button.dl[data-fmt="html"]')
    out = tmp_path / "r.html"
    dl.value.save_as(out)
    text = out.read_text()
    assert "<html" in text.lower() and "handtruck_fixed" in text


def test_save_into_the_folder(page: Any, server: dict[str, Any]) -> None:
    open_example(page)
    page.fill("#save-name", "saved_fixed.toml")
    page.click("#save")
    page.wait_for_function("document.querySelector('#dl-msg').textContent.includes('saved')")
    assert load_design(server["folder"] / "saved_fixed.toml") == \
        load_design(EXAMPLES / "handtruck_fixed.toml")
    page.click("#save")  # exists: a message, not an overwrite
    page.wait_for_function("document.querySelector('#dl-msg').textContent.includes('exists')")


@pytest.mark.slow  # three `inwheel optimize`/`runs show` processes: 30-60 s on 2 loaded cores
def test_optimize_view(page: Any, browser: Any, server: dict[str, Any],
                       tmp_path: Path) -> None:
    open_example(page)
    tab(page, "optimize")
    for name in ("H_RIM", "H_MID"):
        page.check(f'#vars tr[data-var="{name}"] input[type=checkbox]')
    page.fill('#opt-form [data-o="budget"]', "16")
    page.fill("#opt-run", "gui_test.run.db")
    page.click("#opt-start")
    page.wait_for_function("+document.querySelector('#opt-progress').dataset.evaluations > 0",
                           timeout=60_000)
    page.wait_for_function(
        "document.querySelector('#opt-progress').dataset.running === '0' && "
        "+document.querySelector('#opt-progress').dataset.evaluations === 16", timeout=120_000)
    text = page.inner_text("#opt-progress")
    assert "16/16 evaluations" in text and "best cost" in text
    page.wait_for_function("document.getElementById('best-plot').data?.length > 0")
    shot(page, tmp_path, "optimize")
    store = server["folder"] / "gui_test.run.db"
    r = subprocess.run([sys.executable, "-m", "inwheel.cli", "runs", "show", str(store)],
                       env=gui_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "16 evaluations" in r.stdout and "cmaes" in r.stdout
    # a second tab cannot start over the same store
    other = browser.new_page()
    other.goto(server["url"])
    other.wait_for_selector("body[data-ready='1']", timeout=60_000)
    other.click('#tabs button[data-view="optimize"]')
    other.check('#vars tr[data-var="M_V"] input[type=checkbox]')
    other.fill("#opt-run", "gui_test.run.db")
    other.click("#opt-start")
    other.wait_for_function("document.querySelector('#opt-msg').textContent.includes('exists')")
    other.close()
    # resume from the page with a larger budget: the CLI's resume, same store
    page.fill("#opt-resume-budget", "24")
    page.click("#opt-resume")
    page.wait_for_function(
        "document.querySelector('#opt-progress').dataset.running === '0' && "
        "+document.querySelector('#opt-progress').dataset.evaluations === 24", timeout=120_000)
    r = subprocess.run([sys.executable, "-m", "inwheel.cli", "runs", "show", str(store)],
                       env=gui_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "24 evaluations" in r.stdout, r.stdout + r.stderr
    assert "session 2" in r.stdout
    # a long resume: while it runs, the CLI cannot write the store (its lock); Stop ends it
    # as Ctrl-C does, and the CLI resumes it
    page.fill("#opt-resume-budget", "5000")
    page.click("#opt-resume")
    page.wait_for_function(
        "document.querySelector('#opt-progress').dataset.running === '1' && "
        "+document.querySelector('#opt-progress').dataset.evaluations > 30", timeout=120_000)
    cli = [sys.executable, "-m", "inwheel.cli", "optimize", "--resume", str(store), "--quiet",
           "--no-plot"]
    r = subprocess.run(cli, env=gui_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "in use" in r.stderr, r.stderr
    page.click("#opt-stop")
    page.wait_for_function("document.querySelector('#opt-progress').dataset.running === '0'",
                           timeout=60_000)
    assert "interrupted" in page.inner_text("#opt-progress")
    r = subprocess.run([*cli, "--budget", "40"], env=gui_env(), capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "inwheel.cli", "runs", "show", str(store)],
                       env=gui_env(), capture_output=True, text=True, timeout=120)
    assert "interrupted" in r.stdout and "session 4" in r.stdout, r.stdout


def test_spring_view(page: Any, tmp_path: Path) -> None:
    tab(page, "spring")
    page.select_option("#spring-select", "spring_cantilever.toml")
    page.click("#spring-open")
    page.wait_for_function("document.querySelector('#spring-peak')")
    # closed form (examples/spring_cantilever.toml): root stress 6 P L / (b t²) = 6.667 MPa
    assert "6.667" in page.inner_text("#spring-peak")
    assert page.locator("#spring-points tr").count() == 4  # header + 3 key points
    shot(page, tmp_path, "spring")
    # a thicker section in the table: the stress falls as 1/t²
    for i in range(3):
        page.fill(f'#spring-points [data-t="{i}"]', "6")
    page.dispatch_event('#spring-points [data-t="2"]', "change")
    page.wait_for_function("document.querySelector('#spring-peak').textContent.includes('1.667')")


def test_compare_view(page: Any, tmp_path: Path) -> None:
    tab(page, "compare")
    page.click("#compare-go")
    page.wait_for_function("document.querySelectorAll('#compare-table tr').length === 3",
                           timeout=60_000)
    rows = page.inner_text("#compare-table")
    fixed = analyze(load_design(EXAMPLES / "handtruck_fixed.toml"))
    assert f"{fixed.mean_stiffness_N_per_mm:.4g}" in rows
    shot(page, tmp_path, "compare")
