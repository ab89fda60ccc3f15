"""The requirements file format: the bundled list reads; every broken field is one InputError
naming the field and the fix."""

from __future__ import annotations

from pathlib import Path

import pytest

from inwheel.design import load_design
from inwheel.errors import InputError
from inwheel.requirements import load_requirements, requirements_from_dict

ROOT = Path(__file__).resolve().parents[2]
HANDTRUCK = ROOT / "examples" / "requirements_handtruck.toml"


def test_bundled_list_reads() -> None:
    r = load_requirements(HANDTRUCK)
    kinds = [i.kind for i in r.items]
    for k in ("stiffness", "travel", "stopper", "contact", "cyclic", "rolling_fatigue",
              "impact", "temperature", "side_load", "restitution"):
        assert k in kinds
    assert r.stopper_gap == 12.0 and r.stopper_stiffness == 0.0 and r.wheel_diameter == 254.0
    static = next(i for i in r.items if i.name == "static_1200lb")
    assert static.load == pytest.approx(1200 * 4.44822, rel=1e-3)


def ok(**extra: object) -> dict[str, object]:
    return {"stopper_gap": 10.0, "a": {"kind": "stiffness", "min": 100.0, **extra}}


@pytest.mark.parametrize("raw, field, words", [
    ({"a": {"kind": "stifness", "min": 1.0}}, "requirements.a.kind", "one of"),
    ({"a": {"kind": "stiffness", "mni": 1.0}}, "requirements.a.mni", "did you mean"),
    ({"a": {"kind": "stiffness", "energy": 1.0, "min": 1.0}}, "requirements.a.energy",
     "not used by a stiffness requirement"),
    ({"a": {"kind": "stiffness"}}, "requirements.a.min", "needs min or max"),
    ({"a": {"kind": "stiffness", "min": 2.0, "max": 1.0}}, "requirements.a.min", "above max"),
    ({"a": {"kind": "stiffness", "min": -1.0}}, "requirements.a.min", "> 0"),
    ({"a": {"kind": "stopper", "load": 100.0}}, "requirements.stopper_gap", "stopper_gap"),
    ({"a": {"kind": "contact", "load": 1.0, "travel": 2.0}}, "requirements.a.travel",
     "not both"),
    ({"a": {"kind": "cyclic", "load": 1.0}}, "requirements.a.cycles", "needs cycles"),
    ({"a": {"kind": "temperature", "temperatures": []}}, "requirements.a.temperatures",
     "at least one"),
    ({"a": {"kind": "impact", "energy": "34 J"}}, "requirements.a.energy", "number"),
    ({"stoper_gap": 1.0, **ok()}, "requirements.stoper_gap", "stopper_gap"),
    ({"stopper_gap": 0.0, "a": {"kind": "travel", "max": 1.0}}, "requirements.stopper_gap",
     "> 0 mm"),
    ({}, "requirements", "no requirement"),
    ({"a": 3}, "requirements.a", "table"),
])
def test_broken_field_names_field(raw: dict[str, object], field: str, words: str) -> None:
    with pytest.raises(InputError) as e:
        requirements_from_dict(raw)
    assert e.value.field == field
    assert words.lower() in str(e.value).lower()
    assert "\n" not in str(e.value)


def test_table_in_a_design_file(tmp_path: Path) -> None:
    text = (ROOT / "examples" / "handtruck_fixed.toml").read_text()
    good = tmp_path / "d.toml"
    good.write_text(text + '\n[requirements.k]\nkind = "stiffness"\nmin = 20.0\n')
    d = load_design(good)  # the design reads with its [requirements] table
    assert d.name == "handtruck_fixed"
    r = load_requirements(good)
    assert [(i.name, i.kind, i.min) for i in r.items] == [("k", "stiffness", 20.0)]
    bad = tmp_path / "bad.toml"
    bad.write_text(text + '\n[requirements.k]\nkind = "stiffness"\nmin = "x"\n')
    with pytest.raises(InputError) as e:  # a broken table fails every command, not only one
        load_design(bad)
    assert e.value.field == "requirements.k.min"


def test_file_without_table(tmp_path: Path) -> None:
    p = tmp_path / "r.toml"
    p.write_text("[other]\nx = 1\n")
    with pytest.raises(InputError, match=r"no \[requirements\] table"):
        load_requirements(p)
    p.write_text("[requirements\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_requirements(p)
