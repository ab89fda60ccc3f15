"""SVG output parses, has a group per layer and a path per part."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from inwheel.export.profile import build_profile
from inwheel.export.svg import write_svg

NS = {"svg": "http://www.w3.org/2000/svg"}


def test_svg_parses_with_layers_and_parts(revolute_design, tmp_path):
    prof = build_profile(revolute_design)
    f = tmp_path / "w.svg"
    write_svg(prof, f)
    root = ET.parse(f).getroot()
    groups = {g.get("id") for g in root.iter("{http://www.w3.org/2000/svg}g") if g.get("id")}
    assert groups == set(prof.layers())
    part_ids = {p.get("id") for p in root.iter("{http://www.w3.org/2000/svg}path")
                if p.get("id")}
    assert part_ids == {p.name for p in prof.parts}
    assert root.get("width", "").endswith("mm")


def test_svg_geometry_reads_back(fixed_design, tmp_path):
    svgelements = pytest.importorskip("svgelements")
    prof = build_profile(fixed_design)
    f = tmp_path / "w.svg"
    write_svg(prof, f)
    doc = svgelements.SVG.parse(str(f))
    paths = [e for e in doc.elements() if isinstance(e, svgelements.Path)]
    assert len(paths) == 1
    x0, y0, x1, y1 = paths[0].bbox()
    # the viewBox is in mm and the drawing is the rim's outer circle wide
    scale = doc.width / doc.viewbox.width
    assert (x1 - x0) / scale == pytest.approx(2 * prof.rim_outer_radius, rel=1e-4)
    assert (y1 - y0) / scale == pytest.approx(2 * prof.rim_outer_radius, rel=1e-4)
