"""STEP and STL round trips: re-imported with OCP / trimesh, volume = profile area × B."""

from __future__ import annotations

import pytest

from inwheel.export.profile import ProfileOptions, build_profile

b123 = pytest.importorskip("build123d")
trimesh = pytest.importorskip("trimesh")

from inwheel.export.cad import write_cad  # noqa: E402


def test_annulus_step_and_stl_volumes(annulus_fixed, tmp_path):
    prof = build_profile(annulus_fixed, ProfileOptions(rim_thickness=6.0, bore=16.0))
    step, stl = tmp_path / "w.step", tmp_path / "w.stl"
    write_cad(prof, step, "step")
    write_cad(prof, stl, "stl")
    shape = b123.import_step(step)
    assert len(shape.solids()) == 1
    assert shape.volume == pytest.approx(prof.area * prof.width, rel=1e-3)
    bb = shape.bounding_box(optimal=True)
    assert bb.size.Z == pytest.approx(prof.width, rel=1e-6)
    assert bb.size.X == pytest.approx(2 * prof.rim_outer_radius, rel=1e-6)
    mesh = trimesh.load(stl)
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(prof.area * prof.width, rel=1e-3)


def test_thesis_wheels_step_volume(fixed_design, revolute_design, tmp_path):
    for d in (fixed_design, revolute_design):
        prof = build_profile(d)
        f = tmp_path / f"{d.name}.step"
        write_cad(prof, f, "step")
        shape = b123.import_step(f)
        assert len(shape.solids()) == len(prof.parts)
        assert shape.volume == pytest.approx(prof.volume, rel=1e-3)


@pytest.mark.slow
def test_thesis_wheels_stl_watertight(fixed_design, revolute_design, tmp_path):
    for d in (fixed_design, revolute_design):
        prof = build_profile(d)
        f = tmp_path / f"{d.name}.stl"
        write_cad(prof, f, "stl")
        mesh = trimesh.load(f)
        assert mesh.is_watertight
        assert mesh.volume == pytest.approx(prof.volume, rel=1e-3)
