"""``inwheel analyze --sensitivities``: the table, the JSON key, and user errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from inwheel.cli import main
from inwheel.design import load_design
from inwheel.sensitivity import sensitivities

FIXED = str(Path(__file__).resolve().parents[2] / "examples" / "handtruck_fixed.toml")


def test_analyze_sensitivities_prints_and_writes_json(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    js = tmp_path / "r.json"
    assert main(["analyze", FIXED, "--angles", "3", "--elements", "40", "--no-curve",
                 "--sensitivities", "M_V,H_MID", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "spoke.offset" in out and "spoke.heights.mid" in out and "dS_KS" in out
    data = json.loads(js.read_text())
    rows = data["sensitivities"]["fields"]
    assert [r["field"] for r in rows] == ["spoke.offset", "spoke.heights.mid"]
    # the JSON holds the library's numbers
    d = load_design(FIXED).with_load(angles=3).with_mesh(elements=40)
    t = sensitivities(d, ["M_V", "H_MID"])
    assert rows[1]["dK_N_per_mm_per_unit"] == pytest.approx(
        list(t.rows[1].dK_N_per_mm_per_unit), rel=1e-12)
    assert rows[0]["unit"] == "mm" and len(rows[0]["dK_N_per_mm_per_unit"]) == 3
    assert "dS_MPa_per_unit" in rows[0] and "ks_stress_MPa" in data["sensitivities"]


def test_unknown_field_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["analyze", FIXED, "--elements", "20", "--no-curve",
                 "--sensitivities", "M_W"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sensitivities" in err[0] and "M_W" in err[0]


def test_tied_height_is_refused() -> None:
    from inwheel.errors import InputError

    with pytest.raises(InputError, match="tied"):
        sensitivities(load_design(FIXED).with_mesh(elements=20), ["H_HUB"])
