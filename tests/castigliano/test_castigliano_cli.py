"""``inwheel spring`` end to end: the bundled examples, JSON fields, plots, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from inwheel.cli import main
from inwheel.materials import get_material

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

SPRING = """
[material]
name = "delrin-100"
[spring]
points = {points}
start = "{start}"
end = "{end}"
thickness = {thickness}
width = 10.0
[[spring.loads]]
at = "end"
force = [0.0, -1.0]
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "spring.toml"
    p.write_text(text, encoding="utf-8")
    return p


def run_bad(tmp_path: Path, capsys: pytest.CaptureFixture[str], **kw: str) -> str:
    fields = {"points": "[[0.0, 0.0], [50.0, 10.0], [100.0, 0.0]]", "start": "clamped",
              "end": "free", "thickness": "2.0"} | kw
    code = main(["spring", str(write(tmp_path, SPRING.format(**fields)))])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("inwheel: error: ") and err.count("\n") == 1
    return err


def test_cantilever_example_json_matches_the_closed_form(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    out = tmp_path / "c.json"
    png = tmp_path / "c.png"
    code = main(["spring", str(EXAMPLES / "spring_cantilever.toml"), "--json", str(out),
                 "--plot", str(png)])
    assert code == 0
    text = capsys.readouterr().out
    assert "max stress" in text and "compliance at" in text
    data = json.loads(out.read_text())
    E = get_material("delrin-100").E
    L, b, t = 100.0, 10.0, 3.0
    EI = E * b * t**3 / 12
    C = data["compliance_mm_per_N"]
    assert len(C) == 2 and len(C[0]) == 2
    assert C[1][1] == pytest.approx(L**3 / (3 * EI), rel=1e-8)
    assert data["max_stress_MPa"] == pytest.approx(6 * 1.0 * L / (b * t**2), rel=1e-9)
    assert data["compliance_3x3"][2][2] == pytest.approx(L / EI, rel=1e-8)
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("mode", ["width", "stiffness"])
def test_cantilever_example_optimize(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                     mode: str) -> None:
    out = tmp_path / "o.json"
    assert main(["spring", str(EXAMPLES / "spring_cantilever.toml"), "--optimize", mode,
                 "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    opt = data["optimization"]
    if mode == "width":
        assert opt["variation"] < 0.05
        assert data["max_stress_MPa"] == pytest.approx(opt["target_stress_MPa"], rel=1e-6)
    else:
        assert opt["max_error"] < 1e-5
        assert 1 / data["compliance_mm_per_N"][1][1] == pytest.approx(0.5, rel=1e-5)
    capsys.readouterr()


def test_poc_example_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    out = tmp_path / "p.json"
    png = tmp_path / "p.png"
    assert main(["spring", str(EXAMPLES / "poc_nonrotating.toml"), "--json", str(out),
                 "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "locked" in text and "free" in text
    data = json.loads(out.read_text())
    assert data["kind"] == "assembly"
    kx, ky, kr = data["k_free"]
    assert kx > 0 and ky > 0 and kr > 0
    assert data["compliance_mm_per_N"][1][1] == pytest.approx(1 / ky, rel=1e-9)
    assert 0 < data["max_stress_MPa"] < 55.0  # below Delrin's elastic limit at 200 N
    assert png.stat().st_size > 10_000


def test_coincident_key_points(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = run_bad(tmp_path, capsys, points="[[0.0, 0.0], [50.0, 10.0], [50.0, 10.0], [100, 0]]")
    assert "spring.points" in err and "coincide" in err and "[50.0, 10.0]" in err


def test_zero_thickness(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = run_bad(tmp_path, capsys, thickness="0.0")
    assert "spring.thickness" in err and "> 0" in err
    err = run_bad(tmp_path, capsys, thickness="[2.0, 0.0, 2.0]")
    assert "spring.thickness" in err and "station 1" in err


def test_unconstrained_spring(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = run_bad(tmp_path, capsys, start="pinned", end="free")
    assert "spring.start/end" in err and "unconstrained" in err
    err = run_bad(tmp_path, capsys, start="free", end="free")
    assert "3 rigid-body motion(s) free" in err


def test_unknown_support_and_unknown_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    err = run_bad(tmp_path, capsys, end="welded")
    assert "spring.end" in err and "clamped, pinned, free" in err
    text = SPRING.format(points="[[0, 0], [100, 0]]", start="clamped", end="free",
                         thickness="2.0").replace("width = 10.0", "widht = 10.0")
    assert main(["spring", str(write(tmp_path, text))]) == 2
    err = capsys.readouterr().err
    assert "spring.widht" in err and "did you mean 'width'" in err


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["spring", str(tmp_path / "nope.toml")]) == 2
    assert "no such file" in capsys.readouterr().err
