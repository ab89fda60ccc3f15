"""A design file's ``[requirements]`` table is kept in the Design: read, written back
(``save_design`` / ``dumps_design``) and read again unchanged, changed with ``with_changes``,
and used by ``inwheel requirements DESIGN`` without a requirements file."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
import tomli_w

from inwheel.cli import main
from inwheel.design import design_from_dict, dumps_design, load_design, save_design
from inwheel.errors import InputError
from inwheel.requirements import load_requirements, requirements_from_dict
from inwheel.requirements.spec import requirements_to_dict

ROOT = Path(__file__).resolve().parents[2]
LIST = ROOT / "examples" / "requirements_handtruck.toml"


def test_the_bundled_list_round_trips() -> None:
    reqs = load_requirements(LIST)
    text = tomli_w.dumps({"requirements": requirements_to_dict(reqs)})
    again = requirements_from_dict(tomllib.loads(text)["requirements"])
    assert again == reqs
    assert again.items == reqs.items  # every field of every requirement, in file order


def test_design_keeps_and_writes_its_table(tmp_path: Path) -> None:
    text = (ROOT / "examples" / "handtruck_revolute.toml").read_text("utf-8")
    src = tmp_path / "d.toml"
    src.write_text(text + "\n" + LIST.read_text("utf-8").split("\n", 6)[-1], "utf-8")
    d = load_design(src)
    assert d.requirements is not None
    assert d.requirements == load_requirements(LIST)
    out = tmp_path / "again.toml"
    save_design(d, out)
    d2 = load_design(out)
    assert d2 == d and hash(d2) == hash(d)
    assert d2.requirements == d.requirements
    assert design_from_dict(tomllib.loads(dumps_design(d2))) == d
    # a design without the table writes none
    plain = load_design(ROOT / "examples" / "handtruck_revolute.toml")
    assert plain.requirements is None and "requirements" not in dumps_design(plain)


def test_with_changes_sets_and_removes_it() -> None:
    d = load_design(ROOT / "examples" / "handtruck_fixed.toml")
    reqs = load_requirements(LIST)
    d2 = d.with_changes(requirements=reqs)
    assert d2.requirements == reqs
    d3 = d2.with_changes(requirements={"k": {"kind": "stiffness", "min": 20.0}})
    assert d3.requirements is not None and [r.name for r in d3.requirements.items] == ["k"]
    assert d2.with_changes(requirements=None).requirements is None
    with pytest.raises(InputError) as e:
        d.with_changes(requirements={"k": {"kind": "stiffness"}})
    assert e.value.field == "requirements.k.min"


def test_command_uses_the_design_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    d = load_design(ROOT / "examples" / "handtruck_fixed.toml").with_mesh(elements=20)
    d = d.with_changes(requirements={"k": {"kind": "stiffness", "min": 10.0}})
    p = tmp_path / "d.toml"
    save_design(d, p)
    assert main(["requirements", str(p)]) == 0
    text = capsys.readouterr().out
    assert "requirements of the design's [requirements]" in text and "k " in text
    save_design(d.with_changes(requirements=None), p)
    assert main(["requirements", str(p)]) == 2
    err = capsys.readouterr().err
    assert "has no [requirements] table" in err and len(err.strip().splitlines()) == 1
