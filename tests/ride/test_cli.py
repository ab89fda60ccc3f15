"""``inwheel ride``: one-line errors for every user mistake, the JSON keys of a run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from inwheel.cli import main
from inwheel.errors import InputError
from inwheel.ride.vehicle import load_vehicle, vehicle_from_dict

ROOT = Path(__file__).resolve().parents[2]
DESIGN = str(ROOT / "examples/handtruck_fixed.toml")
TRUCK = str(ROOT / "examples/vehicle_handtruck.toml")
KEYS = {"peak_vertical_acceleration_m_s2", "peak_horizontal_acceleration_m_s2",
        "weighted_rms_vertical_m_s2", "vdv_vertical_m_s1_75", "max_travel_mm",
        "max_stress_MPa", "lost_contact_s"}


@pytest.mark.parametrize("args,words", [
    (["--road", "curb"], "--road"),
    (["--road", "curb:abc"], "expected numbers"),
    (["--road", "iso8608:Z"], "CLASS one of A, B, C, D, E"),
    (["--road", "moon:1"], "unknown road"),
    (["--speed", "-1"], "--speed"),
    (["--sweep", "mass=1:2:3"], "--sweep"),
    (["--sweep", "speed=1:2:500"], "--sweep"),
    (["--compare", "wooden"], "--compare"),
    (["--plot", "x.txt"], "--plot"),
])
def test_mistakes_are_one_line_exit_2(args: list[str], words: str,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ride", DESIGN, TRUCK, *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_vehicle_file_mistakes_name_the_key(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="body.part\\[0\\].mass_kg"):
        vehicle_from_dict({"body": {"part": [{"name": "a", "mass_kg": -1.0,
                                               "position_m": [0, 0]}]},
                           "wheel": [{"position_m": [0, 0]}], "handle": {
                               "position_m": [-1, 1]}})
    with pytest.raises(InputError, match="handle"):
        vehicle_from_dict({"body": {"part": [{"name": "a", "mass_kg": 1.0,
                                               "position_m": [0, 0]}]},
                           "wheel": [{"position_m": [0, 0]}]})
    with pytest.raises(InputError, match="did you mean"):
        vehicle_from_dict({"body": {"part": [{"name": "a", "mass_kg": 1.0,
                                               "position_m": [0, 0]}]},
                           "wheel": [{"position_m": [0, 0], "cont": 2}],
                           "handle": {"position_m": [-1, 1]}})
    for name in ("handtruck", "stroller", "quarter"):
        v = load_vehicle(ROOT / f"examples/vehicle_{name}.toml")
        assert v.name == name


@pytest.mark.slow
def test_quarter_vehicle_run_writes_the_json_keys(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.json"
    assert main(["ride", DESIGN, str(ROOT / "examples/vehicle_quarter.toml"), "--road",
                 "bump:0.01,0.3", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert KEYS <= set(data)
    assert set(data["compare"]) == {"rigid", "pneumatic"}
    for c in data["compare"].values():
        assert KEYS <= set(c)
    # the compliant wheel isolates the load better than the rigid one
    assert data["peak_vertical_acceleration_m_s2"] < \
        data["compare"]["rigid"]["peak_vertical_acceleration_m_s2"]
    assert "W_k weighted" in capsys.readouterr().out
