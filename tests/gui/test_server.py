"""The GUI server's functions without a browser: the folder guard, the form built from the
schema, the analysis and export payloads (the library's numbers), the spring view."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("starlette")

from gui_helpers import ROOT  # noqa: E402

from inwheel import design as dm  # noqa: E402
from inwheel.design import load_design  # noqa: E402
from inwheel.errors import InputError  # noqa: E402
from inwheel.gui import server  # noqa: E402
from inwheel.solvers import analyze  # noqa: E402

EXAMPLES = ROOT / "examples"


@pytest.mark.parametrize("name", ["../x.toml", "/etc/x.toml", "a/b.toml", "..toml", "",
                                  ".hidden.toml", "x.txt", None, 3, "x" * 200 + ".toml"])
def test_safe_path_refuses(tmp_path: Path, name: object) -> None:
    with pytest.raises(InputError):
        server.safe_path(tmp_path.resolve(), name, (".toml",))


def test_safe_path_refuses_a_link_out(tmp_path: Path) -> None:
    root = (tmp_path / "root")
    root.mkdir()
    (tmp_path / "outside.toml").write_text("x")
    (root / "link.toml").symlink_to(tmp_path / "outside.toml")
    with pytest.raises(InputError, match="outside"):
        server.safe_path(root.resolve(), "link.toml", (".toml",))
    assert server.safe_path(root.resolve(), "ok.toml", (".toml",)) == root.resolve() / "ok.toml"


def test_form_has_every_field_with_units_and_thesis_names() -> None:
    groups = server.design_form()
    keys = {f["key"] for g in groups for f in g["fields"]}
    # every table of the design file is in the form (the [optimize] table has its own view)
    assert set(dm._TABLES) == {g["table"] for g in groups}
    for prefix in dm._TABLES:
        for k in dm._TABLES[prefix].keys:
            assert (f"{prefix}.{k}" if prefix else k) in keys
    by_key = {f["key"]: f for g in groups for f in g["fields"]}
    # a unit (or what the number counts) beside every field
    assert not [k for k, f in by_key.items() if not f["unit"]]
    assert by_key["spoke.via"]["kind"] == "points"
    tread = next(g for g in groups if g["table"] == "tread")
    assert tread["optional"] and set(tread["needs"]) == {"layer", "o-rings", "linear"}
    from inwheel.tread import elastomers

    assert by_key["tread.material"]["choices"] == sorted(elastomers())
    assert by_key["tread.shape"]["choices"] == ["layer", "o-rings", "linear"]
    assert by_key["spoke.offset"]["aliases"] == ["M_V"]
    assert by_key["spoke.offset"]["unit"] == "mm"
    assert by_key["spoke.heights.rim"]["kind"] == "height"
    assert "delrin-100" in by_key["material.name"]["choices"]
    assert by_key["joints.hub"]["choices"] == ["fixed", "revolute"]


def test_analysis_payload_is_the_librarys() -> None:
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    rec = server.analysis_payload(d, 50)
    ref = analyze(d.with_mesh(elements=50))
    np.testing.assert_allclose(rec["stiffness_N_per_mm"], ref.stiffness_N_per_mm, rtol=1e-12)
    pic = rec["picture"]
    assert len(pic["deformed"]) == d.wheel.n_spokes
    assert len(pic["deformed"][0]) == len(pic["s_mm"]) == len(pic["stress_MPa"][0])
    # the peak drawn is the peak of the first angle's stress field
    assert pic["peak_first_angle"]["stress_MPa"] == pytest.approx(
        float(np.max(ref.stress.stress_MPa)), rel=1e-4)
    # the springs' mass: volume (all springs) times density
    from inwheel.optimize.problem import spring_volume

    assert rec["spring_mass_g"] == pytest.approx(
        spring_volume(d) * d.material.density * 1e-6, rel=1e-9)
    json.loads(server.json_response(rec).body)


def test_quick_analysis_leaves_the_curve_and_torsion_pending() -> None:
    """A dragged slider's analysis: the load angles exactly as the full one (same mesh), the
    force–travel curve, the stress at the maximum load and the torsion left out (None) and
    listed as pending; the outlines the page has are not sent again."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    full = server.analysis_payload(d, 50)
    quick = server.analysis_payload(d, 50, quick=True)
    assert full["pending"] == [] and set(quick["pending"]) == set(server.QUICK_PENDING)
    for k in ("stiffness_N_per_mm", "max_stress_by_angle_MPa", "travel_mm", "cross_travel_mm"):
        np.testing.assert_allclose(quick[k], full[k], rtol=1e-12)
    assert quick["max_stress_MPa"] == pytest.approx(full["max_stress_MPa"], rel=1e-12)
    assert quick["picture"]["stress_MPa"] == full["picture"]["stress_MPa"]
    assert quick["force_travel"] is None and quick["max_load_stress_MPa"] is None
    assert quick["torsional_stiffness_N_mm_per_rad"] is None and quick["warnings"] is None
    assert full["torsional_stiffness_N_mm_per_rad"]["ccw"] > 0
    assert len(full["force_travel"]["force_N"]) == 13  # the curve: 12 load steps from zero
    key = full["picture"]["outlines_key"]
    again = server.analysis_payload(d, 50, quick=True, have_outlines=key)
    assert again["picture"]["outlines"] is None and again["picture"]["outlines_key"] == key
    moved = server.analysis_payload(d.with_changes(H_RIM=3.0), 50, have_outlines=key)
    assert moved["picture"]["outlines"] and moved["picture"]["outlines_key"] != key
    # smaller than the full answer with outlines (the quick one a slider drag gets)
    assert len(server.json_response(again).body) < 0.6 * len(server.json_response(full).body)


def test_tread_analysis_is_the_librarys() -> None:
    d = load_design(EXAMPLES / "handtruck_fixed_tread.toml")
    rec = server.analysis_payload(d)
    ref = analyze(d)
    assert ref.tread is not None
    assert rec["tread"]["mean_plate_stiffness_N_per_mm"] == pytest.approx(
        ref.tread.mean_plate_stiffness_N_per_mm, rel=1e-12)


def _accepted_options(name: str) -> set[str]:
    """The option names algorithm ``name`` accepts, from its own refusal of an unknown one."""
    from inwheel.optimize.algorithm import make_algorithm

    with pytest.raises(InputError) as exc:
        make_algorithm(name, 2, np.full(2, 0.5), 1, {"no_such_option": 1})
    assert exc.value.field == "optimize.options.no_such_option"
    return set(str(exc.value).split("known: ")[1].split(", "))


def test_algorithm_options_are_the_algorithms() -> None:
    from inwheel.optimize.algorithm import REGISTRY, make_algorithm

    table = server.algorithm_options()
    assert set(table) == set(REGISTRY)
    for name, opts in table.items():
        assert {o["name"] for o in opts} == _accepted_options(name), name
        # the defaults shown are values the algorithm takes (given explicitly)
        given: dict[str, object] = {}
        for o in opts:
            if o["kind"] == "int" and o["default"].isdigit():
                given[o["name"]] = int(o["default"])
            elif o["kind"] in ("float", "str"):
                given[o["name"]] = float(o["default"])
            elif o["kind"] == "choice":
                assert o["default"] in o["choices"]
                given[o["name"]] = o["default"]
            elif o["kind"] == "list":
                given[o["name"]] = json.loads(o["default"])
            elif o["kind"] == "bool":
                given[o["name"]] = o["default"] == "true"
        make_algorithm(name, 2, np.full(2, 0.5), 1, given).close()


def test_check_optimize_names_the_field(tmp_path: Path) -> None:
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    opt = {"algorithm": "gradient", "budget": 10, "variables": {"H_RIM": [2.0, 3.5]}}
    ok = server.check_optimize(d.with_changes(optimize=opt), 1)
    assert ok["ok"] and ok["algorithm"] == "gradient" and ok["variables"] == ["H_RIM"]
    bad = [({**opt, "options": {"method": "newton"}}, 1, "optimize.options.method"),
           ({**opt, "options": {"starts": 0}}, 1, "optimize.options.starts"),
           ({**opt, "options": {"popsize": 8}}, 1, "optimize.options.popsize"),
           ({**opt, "variables": {"M_V": [30.0, 150.0]}}, 1, "optimize.variables.M_V"),
           (opt, 99, "workers")]
    for o, workers, field in bad:
        with pytest.raises(InputError) as exc:
            server.check_optimize(d.with_changes(optimize=o), workers)
        assert exc.value.field == field, (o, str(exc.value))
    with pytest.raises(InputError) as exc:
        d.with_changes(optimize={**opt, "budget": 0})
    assert exc.value.field == "optimize.budget"
    assert list(tmp_path.iterdir()) == []  # a check writes nothing


def test_json_response_has_no_nan() -> None:
    body = server.json_response({"a": math.nan, "b": [math.inf, 1.0], "c": np.float64(2)}).body
    assert json.loads(body) == {"a": None, "b": [None, 1.0], "c": 2.0}


def test_design_text_errors_are_input_errors() -> None:
    with pytest.raises(InputError, match="TOML"):
        server.parse_design_text("[wheel\n")
    with pytest.raises(InputError, match="not a design file"):
        server.parse_design_text("[spring]\npoints = [[0, 0], [1, 0]]\n")
    text = (EXAMPLES / "handtruck_fixed.toml").read_text()
    assert server.parse_design_text(text) == load_design(EXAMPLES / "handtruck_fixed.toml")


def test_exports(tmp_path: Path) -> None:
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    data, name = server.export_bytes(d, "toml", tmp_path)
    assert name == "handtruck_fixed.toml" and b"[wheel]" in data
    data, name = server.export_bytes(d, "svg", tmp_path)
    assert data.lstrip().startswith(b"<")
    pytest.importorskip("ezdxf")
    data, name = server.export_bytes(d, "dxf", tmp_path)
    assert name.endswith(".dxf") and b"SECTION" in data
    assert list((tmp_path).iterdir()) == []  # the writer's temporary folder is gone


def test_spring_payload_closed_form() -> None:
    import tomllib

    raw = tomllib.loads((EXAMPLES / "spring_cantilever.toml").read_text())
    out = server.spring_payload(raw)
    # examples/spring_cantilever.toml: tip deflection P L³/(3 E I) = 4.779 mm, root 6.667 MPa
    assert out["max_stress_MPa"] == pytest.approx(6.6667, rel=1e-4)
    assert -out["end_displacement"][1] == pytest.approx(4.779, rel=1e-3)
    assert len(out["drawing"]["center_mm"]) == 201
    shaped = server.spring_payload(raw, "width")
    assert "shaped" in shaped
    with pytest.raises(InputError):
        server.spring_payload(raw, "mass")


@pytest.mark.slow  # build123d meshes the extruded profile: ~45 s on a loaded 2-core machine
def test_step_and_stl_exports(tmp_path: Path) -> None:
    pytest.importorskip("build123d")
    trimesh = pytest.importorskip("trimesh")
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    data, name = server.export_bytes(d, "step", tmp_path)
    assert name == "handtruck_fixed.step" and data.startswith(b"ISO-10303-21;")
    data, name = server.export_bytes(d, "stl", tmp_path)
    (tmp_path / name).write_bytes(data)
    mesh = trimesh.load(tmp_path / name)
    from inwheel.export.profile import build_profile

    # the extruded profile's volume (mm³), as `inwheel export` reports it
    assert mesh.volume == pytest.approx(build_profile(d).volume, rel=1e-2)


def test_requirements_table_survives_the_page_and_save(tmp_path: Path) -> None:
    # the page keeps the design as design_to_dict's mapping and sends it back: a design's
    # [requirements] table (part of the Design) comes back whole, and Save writes it
    text = (EXAMPLES / "optimize_handtruck_requirements.toml").read_text("utf-8")
    d = server.parse_design_text(text)
    assert d.requirements
    page = json.loads(json.dumps(server.design_payload(d)))   # what the browser holds
    back = server.design_of(page)
    assert back.requirements == d.requirements
    dm.save_design(back, tmp_path / "saved.toml")
    assert load_design(tmp_path / "saved.toml").requirements == d.requirements
