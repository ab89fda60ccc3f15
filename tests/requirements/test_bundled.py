"""The bundled fixed and revolute designs through the thesis's test list (fast meshes), and
the command: rows, statuses, JSON, exit codes."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest

from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.side import SideLoadOptions
from inwheel.calculix.solid import SolidOptions
from inwheel.cli import main
from inwheel.design import Design, dumps_design, load_design
from inwheel.requirements import evaluate, load_requirements
from inwheel.requirements.checks import Row
from inwheel.requirements.spec import NEEDS

ROOT = Path(__file__).resolve().parents[2]
LIST = ROOT / "examples" / "requirements_handtruck.toml"
FAST = 40  # elements per spring
# the side load's 3D run on its coarse mesh (tests/calculix/test_ccx_side_load.py converges it)
SIDE_COARSE = SideLoadOptions(mesh=MeshOptions(aspect=6.0), solid=SolidOptions(layers=1))


@pytest.fixture(scope="module", params=["handtruck_fixed", "handtruck_revolute"])
def design_rows(request: pytest.FixtureRequest) -> tuple[Design, list[Row]]:
    d = load_design(ROOT / "examples" / f"{request.param}.toml").with_mesh(elements=FAST)
    return d, evaluate(d, load_requirements(LIST), SIDE_COARSE)


def test_every_requirement_has_rows(design_rows: tuple[Design, list[Row]]) -> None:
    _, rows = design_rows
    reqs = load_requirements(LIST)
    names = {r.name.split("/")[0] for r in rows}
    assert names == {i.name for i in reqs.items}
    for r in rows:
        assert r.status in ("pass", "fail", "not computed")
        if r.status == "not computed":
            assert r.note.startswith("not computed: needs") and r.margin is None
            continue
        assert r.value is not None and r.limit is not None and r.margin is not None
        assert math.isfinite(r.value) and math.isfinite(r.margin)
        assert (r.margin >= 0) == (r.status == "pass")
        if r.kind != "side_load":
            assert r.model.startswith(f"beam ({FAST} elements/spring)")
    for r in rows:
        if r.kind in NEEDS:
            assert r.status == "not computed"
    # the thesis gives no deflection limit ("measure deflection"): the deflection is reported,
    # not passed; the stress row is computed (with ccx) against yield
    side = next(r for r in rows if r.kind == "side_load")
    if shutil.which("ccx") is None:
        assert side.note == "not computed: needs CalculiX (apt-get install calculix-ccx)"
    else:
        assert side.note.startswith("not computed: needs a deflection limit")
        assert side.value is not None and side.value > 0 and side.model.startswith(
            "calculix-3d linear")
        stress = next(r for r in rows if r.name == f"{side.name}/stress")
        assert stress.status in ("pass", "fail") and stress.model == side.model


def test_physics_of_the_rows(design_rows: tuple[Design, list[Row]]) -> None:
    d, rows = design_rows
    by = {r.name: r for r in rows}
    # the stopper engages at 12 mm: the springs' share plus the stopper's is the load
    s = by["static_1200lb"]
    assert s.extras["spring_force_N"] + s.extras["stopper_force_N"] == pytest.approx(5338.0)
    # a rigid stopper engaged: the springs sit at the gap, as in the engage row
    if s.extras["stopper_force_N"] > 0:
        assert s.extras["travel_mm"] == 12.0
        assert by["static_1200lb/engage"].value == pytest.approx(s.value)
    # impact: springs + stopper = the required energy (when the springs fall short)
    for name, need in (("vertical_impact", 34.0), ("oblique_impact", 69.0)):
        i = by[name]
        if i.status == "fail":
            assert i.extras["spring_energy_J"] + i.extras["stopper_energy_J"] == \
                pytest.approx(need)
    # warmer is softer, less than E falls (the large-deflection wheel is not linear in E)
    k = by["nominal_stiffness"].value
    k40, k60 = by["warm/40C/nominal_stiffness"].value, by["warm/60C/nominal_stiffness"].value
    assert k is not None and k40 is not None and k60 is not None
    assert 0.75 < k60 / k < k40 / k < 1.0
    # a heavier cyclic load is no less damaging
    v = [by[f"dynamic_{lb}lb"].value for lb in (300, 400, 500)]
    assert v[0] <= v[1] <= v[2]  # type: ignore[operator]


def test_command_table_json_and_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                           ) -> None:
    d = load_design(ROOT / "examples" / "handtruck_revolute.toml").with_mesh(elements=FAST)
    dp = tmp_path / "rev.toml"
    dp.write_text(dumps_design(d))
    out = tmp_path / "r.json"
    assert main(["requirements", str(dp), str(LIST), "--json", str(out)]) == 1  # some fail
    cap = capsys.readouterr()
    text = cap.out
    assert "static_1200lb" in text and "not computed" in text, cap.err
    data = json.loads(out.read_text())
    row = data["requirements"][0]
    assert {"name", "kind", "value", "limit", "unit", "margin", "status", "model"} <= set(row)
    # all pass: exit 0 (a list the design meets, in the design's own [requirements] table)
    ok = tmp_path / "ok.toml"
    ok.write_text(dumps_design(d) + '\n[requirements.k]\nkind = "stiffness"\nmin = 100.0\n'
                  'max = 200.0\n')
    assert main(["requirements", str(ok)]) == 0
    # user mistakes: exit 2, one line
    assert main(["requirements", str(dp)]) == 2  # no [requirements] table
    err = capsys.readouterr().err
    assert "no [requirements] table" in err and err.count("\n") == 1
    assert main(["requirements", str(dp), str(tmp_path / "missing.toml")]) == 2
    assert main(["requirements", str(dp), str(LIST), "--json", str(tmp_path / "no/x.json")]) \
        == 2


def test_html_table(design_rows: tuple[Design, list[Row]]) -> None:
    from types import SimpleNamespace

    from inwheel.report import _test_list_html

    _, rows = design_rows
    html = _test_list_html(SimpleNamespace(test_list=tuple(rows),  # type: ignore[arg-type]
                                           test_list_source="requirements_handtruck.toml"))
    assert "Test list: requirements_handtruck.toml" in html
    assert html.count("<tr") == len(rows) + 1
    assert "static_1200lb" in html and "side_load" in html
    assert _test_list_html(SimpleNamespace(test_list=None)) == ""  # type: ignore[arg-type]


@pytest.mark.slow
def test_html_report_has_the_table(tmp_path: Path) -> None:
    from inwheel.report import write_report

    d = load_design(ROOT / "examples" / "handtruck_revolute.toml").with_mesh(elements=FAST)
    dp = tmp_path / "rev.toml"
    dp.write_text(dumps_design(d))
    out = tmp_path / "r.html"
    write_report(dp, out, rank=False, requirements=LIST)
    html = out.read_text()
    assert "Test list: requirements_handtruck.toml" in html
    assert "static_1200lb" in html and "side_load" in html
