"""The check / analyze / import commands, including every class of user error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from inwheel.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

FIXED = str(EXAMPLES / "handtruck_fixed.toml")


def test_check_prints_geometry(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", FIXED]) == 0
    out = capsys.readouterr().out
    assert "valid design" in out and "spring length" in out and "clearance" in out


def test_analyze_writes_json_and_plot(tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    js, png = tmp_path / "r.json", tmp_path / "r.png"
    assert main(["analyze", FIXED, "--angles", "3", "--hub", "free", "--elements", "40",
                 "--json", str(js), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "fluctuation" in out and "peak stress" in out and "hub rotation free" in out
    data = json.loads(js.read_text())
    for key in ("stiffness_N_per_mm", "angles_deg", "max_stress_MPa", "hub_rotation",
                "solver", "converged"):
        assert key in data
    assert len(data["stiffness_N_per_mm"]) == len(data["angles_deg"]) == 3
    assert data["hub_rotation"] == "free" and data["solver"] == "beam" and data["converged"]
    assert png.stat().st_size > 20_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_analyze_clamp_override_changes_the_answer(capsys: pytest.CaptureFixture[str],
                                                    tmp_path: Path) -> None:
    res = {}
    for clamp in ("keypoint", "embedded"):
        js = tmp_path / f"{clamp}.json"
        assert main(["analyze", FIXED, "--angles", "1", "--no-curve", "--elements", "40",
                     "--clamp", clamp, "--json", str(js)]) == 0
        res[clamp] = json.loads(js.read_text())
    assert res["keypoint"]["clamp"] == "keypoint"
    # the buried length of the spring is rigid: embedded is stiffer
    assert res["embedded"]["stiffness_N_per_mm"][0] > res["keypoint"]["stiffness_N_per_mm"][0]


def test_import_writes_a_design_analyze_accepts(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    params = tmp_path / "PARAMS.DAT"
    params.write_text("L_R=3.292384e-001\nM_V=5.3e+001\nN_EL=40\n")
    out = tmp_path / "imported.toml"
    assert main(["import", str(params), "--out", str(out)]) == 0
    assert main(["analyze", str(out), "--angles", "1", "--no-curve"]) == 0
    assert main(["import", str(params), "--out", str(out)]) == 2  # no silent overwrite
    assert "exists" in capsys.readouterr().err


def write(tmp_path: Path, text: str) -> str:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return str(p)


BASE = Path(FIXED).read_text()


@pytest.mark.parametrize("kind, make, words", [
    ("bad field", lambda t: write(t, BASE.replace("offset = 53.0", "ofset = 53.0")),
     "spoke.ofset: unknown field"),
    ("bad value", lambda t: write(t, BASE.replace("n_spokes = 7", "n_spokes = -1")),
     "wheel.n_spokes"),
    ("missing file", lambda t: str(t / "nope.toml"), "no such design file"),
    ("invalid geometry", lambda t: write(t, BASE.replace("offset = 53.0", "offset = 95.0")),
     "leaves the annulus"),
    ("bad TOML", lambda t: write(t, BASE + "\n[wheel\n"), "not valid TOML"),
    ("bad type", lambda t: write(t, BASE.replace('hub = "fixed"', 'hub = "glued"')),
     "joints.hub"),
])
def test_user_errors_give_one_line_and_exit_2(tmp_path: Path, kind: str, make,  # type: ignore[no-untyped-def]
                                               words: str) -> None:
    path = make(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "inwheel.cli", "analyze", path, "--no-curve"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, (kind, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and words in lines[0], (kind, proc.stderr)


def test_unwritable_output_is_a_user_error(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["analyze", FIXED, "--json", str(tmp_path / "no" / "dir" / "r.json")]) == 2
    assert "--json" in capsys.readouterr().err
    assert main(["analyze", FIXED, "--plot", str(tmp_path / "r.gif")]) == 2
