"""CalculiX plane-stress springs between rigid bodies against the built-in beam solver, the
mesh convergence of K, and the B32R cross-check. One spring, light load, coarse mesh:
seconds per run. The full seven-spring wheels are ``slow``."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from inwheel.analysis import analyze
from inwheel.calculix import CalculixOptions, MeshOptions, analyze_calculix
from inwheel.design import load_design

pytestmark = pytest.mark.skipif(shutil.which("ccx") is None, reason="ccx not installed")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

# Plane stress vs beam theory for these springs: the section height is small against the
# length (L/H > 40) and the radius of curvature (H/R < 0.1), so the differences a continuum
# adds to Timoshenko theory — curved-beam stress distribution, O((H/R)²), and shear warping
# at the clamped ends, O((H/L)²) — are ~1 % at most; 2 % covers them with the mesh error.
PLANE_TOL = 0.02


def _one_spring(name: str, load: float, **changes: object):
    d = load_design(EXAMPLES / f"{name}.toml")
    return d.with_changes(**{"wheel.n_spokes": 1, "load.value": load, "load.angles": 1,
                             **changes})


def test_fixed_spring_plane_stress_vs_beam(tmp_path):
    d = _one_spring("handtruck_fixed", 10.0, **{"load.max_load": 20.0})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path), curve=True)
    k_beam = float(beam.stiffness_N_per_mm[0])
    k_ccx = float(res.response.stiffness_N_per_mm[0])
    assert k_ccx == pytest.approx(k_beam, rel=PLANE_TOL)
    # the peak fibre stress: plane-stress von Mises vs beam |N/A| + |M|c/I, same tolerance
    # widened by the curved-beam inner-fibre factor (≈ 1 + H/(3R), a few %)
    assert res.von_mises_no_corners.value == pytest.approx(beam.max_stress_MPa, rel=0.08)
    assert res.response.curve.shape[0] >= 3
    assert res.response.curve[-1, 1] == pytest.approx(20.0)
    assert res.response.stored_energy_mJ == pytest.approx(beam.stored_energy_mJ, rel=PLANE_TOL)
    assert not list(tmp_path.iterdir())


def test_mesh_convergence_of_K(tmp_path):
    """K with 4, 6 and 8 elements through the section (the element length follows): the
    changes shrink and the values settle to well under 0.5 %."""
    d = _one_spring("handtruck_fixed", 10.0)
    ks = []
    for through in (4, 6, 8):
        opts = CalculixOptions(mesh=MeshOptions(through=through), workdir=tmp_path)
        ks.append(float(analyze_calculix(d, "calculix", opts, curve=False)
                        .response.stiffness_N_per_mm[0]))
    ks_arr = np.array(ks)
    steps = np.abs(np.diff(ks_arr))
    print("mesh convergence K (N/mm) through 4, 6, 8:", ks_arr, "changes", steps)
    assert steps[1] <= steps[0] + 1e-9 * ks_arr[0]
    assert abs(ks_arr[0] / ks_arr[-1] - 1.0) < 5e-3


def test_fixed_spring_b32r_vs_beam(tmp_path):
    """Same centerline, sections and clamp points, 60 elements in both: within 1 % in K
    (measured −0.05 %). The B32R material is Poisson-free with the real E and G (see
    ``beam_model``: ccx's rigid knots otherwise make it 1/(1 − ν²) stiff)."""
    d = _one_spring("handtruck_fixed", 10.0, **{"mesh.elements": 60})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=tmp_path), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    # the expanded bricks follow the curved centerline, so the peak carries the same
    # curved-beam inner-fibre concentration as plane stress (measured +5 %, plane +5 %)
    assert res.von_mises_no_corners.value == pytest.approx(beam.max_stress_MPa, rel=0.08)
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["handtruck_fixed", "handtruck_revolute"])
def test_full_wheel_plane_stress_vs_beam(name, tmp_path):
    d = load_design(EXAMPLES / f"{name}.toml").with_changes(**{"load.angles": 1})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)


@pytest.mark.slow
def test_one_piece_is_stiffer_than_springs_between_rigid_bodies(tmp_path):
    """The one-piece wheel merges the spring ends into elastic rings: the fused outer fibre
    near the tangential joints stiffens, the elastic rings soften; measured net effect."""
    d = _one_spring("handtruck_fixed", 10.0)
    k_sp = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path), curve=False)
    k_op = analyze_calculix(d, "calculix-onepiece", CalculixOptions(workdir=tmp_path),
                            curve=False)
    assert k_op.response.stiffness_N_per_mm[0] > k_sp.response.stiffness_N_per_mm[0]
    assert k_op.von_mises_all.value >= k_op.von_mises_no_corners.value


@pytest.mark.slow
def test_full_fixed_wheel_b32r_vs_beam(tmp_path):
    """Seven springs, nominal load, 60 elements in both (measured −0.07 %, about 60 s)."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(
        **{"load.angles": 1, "mesh.elements": 60})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=tmp_path), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    assert not list(tmp_path.iterdir())
