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
    for prefix in ("", "wheel", "spoke", "spoke.heights", "joints", "material", "load", "mesh",
                   "solver"):
        for k in dm._TABLES[prefix].keys:
            assert (f"{prefix}.{k}" if prefix else k) in keys
    by_key = {f["key"]: f for g in groups for f in g["fields"]}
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
