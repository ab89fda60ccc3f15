"""CalculiX plane-stress springs between rigid bodies against the built-in beam solver, the
mesh convergence of K, and the B32R cross-check. One spring, light load, coarse mesh:
seconds per run. The full seven-spring wheels are ``slow``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from inwheel.calculix import CalculixOptions, CalculixResult, MeshOptions, analyze_calculix
from inwheel.design import THESIS_READING, Design, load_design
from inwheel.response import WheelResponse
from inwheel.solvers import analyze
from inwheel.solvers.beam import prepare

pytestmark = pytest.mark.ccx
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: the thesis's reading (rigid clamps, plane stress, straight-beam stress): the plane CalculiX
#: models are springs between rigid bodies at plane stress, and the beam solver reads the
#: same only so (its default, the one-piece wheel at its real width, is checked against the
#: one-piece 3D models in test_ccx_fused.py)
THESIS = THESIS_READING

# Plane stress vs beam theory for these springs: the section height is small against the
# length (L/H > 40) and the radius of curvature (H/R < 0.1), so the differences a continuum
# adds to Timoshenko theory — curved-beam stress distribution, O((H/R)²), and shear warping
# at the clamped ends, O((H/L)²) — are ~1 % at most; 2 % covers them with the mesh error.
PLANE_TOL = 0.02


# Stress: the continuum's fibre stress of a curved bar exceeds the straight-beam M c / I at the
# inner fibre (and falls short at the outer) by the Winkler curved-beam factor (Boresi &
# Schmidt, Advanced Mechanics of Materials, ch. 9; Roark, Table 9.1). Rectangular section of
# height h, centreline radius ρ: r_i = ρ − h/2, r_o = ρ + h/2, neutral axis r_n = h / ln(r_o/r_i),
# e = ρ − r_n, σ_i = M (r_n − r_i) / (A e r_i), against 6 M / (B h²). The axial part N/A is
# the same in both, so the continuum's peak over the beam's lies within ±(factor − 1). The
# mesh adds its error: the peak moves by 0.1 % from 4 to 8 elements through the section
# (measured, both springs below); margin 0.5 %.
STRESS_MESH_MARGIN = 0.005


def winkler_factor(rho: float, h: float) -> float:
    """σ_i / (6 M / (B h²)) for pure bending of a rectangular curved bar (1 if straight)."""
    if not math.isfinite(rho):
        return 1.0
    r_i, r_o = rho - 0.5 * h, rho + 0.5 * h
    r_n = h / math.log(r_o / r_i)
    e = rho - r_n
    A = h  # per unit width
    return (r_n - r_i) / (A * e * r_i) / (6.0 / h**2)


def winkler_at(d: Design, s_mm: float) -> float:
    """The Winkler factor of the spring's section at arc length s (curvature of the spline,
    section height of the design there)."""
    sp = prepare(d, check=False).geometry.spoke
    kappa = abs(float(sp.spline.curvature_at(np.array([s_mm]))[0]))
    h = float(sp.height_at(np.array([s_mm]))[0])
    return winkler_factor(1.0 / kappa if kappa > 0 else math.inf, h)


def stress_tolerance(d: Design, *s_mm: float) -> float:
    """Winkler factor − 1 (the largest at the given peak locations) + the mesh margin."""
    return max(winkler_at(d, s) for s in s_mm) - 1.0 + STRESS_MESH_MARGIN


def stress_at(res: CalculixResult, s_mm: float) -> float:
    """The continuum's stress distribution along spring 0 at arc length s (MPa): the largest
    node value at each station, nodes of the hub/rim (and the B32R links) left out."""
    st = res.response.stress
    return float(np.interp(s_mm, st.s_mm, st.stress_MPa[0]))


def _one_spring(name: str, load: float, **changes: object):
    d = load_design(EXAMPLES / f"{name}.toml").with_changes(**THESIS)
    return d.with_changes(**{"wheel.n_spokes": 1, "load.value": load, "load.angles": 1,
                             **changes})


@dataclass(frozen=True)
class Run:
    design: Design
    beam: WheelResponse
    res: CalculixResult
    workdir: Path


@pytest.fixture(scope="module")
def fixed_plane(tmp_path_factory: pytest.TempPathFactory) -> Run:
    work = tmp_path_factory.mktemp("fixed_plane")
    d = _one_spring("handtruck_fixed", 10.0, **{"load.max_load": 20.0})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=work), curve=True)
    return Run(d, beam, res, work)


def test_fixed_spring_plane_stress_vs_beam(fixed_plane: Run) -> None:
    d, beam, res = fixed_plane.design, fixed_plane.beam, fixed_plane.res
    k_beam = float(beam.stiffness_N_per_mm[0])
    k_ccx = float(res.response.stiffness_N_per_mm[0])
    assert k_ccx == pytest.approx(k_beam, rel=PLANE_TOL)
    # the fibre stress at the beam's peak section: plane-stress von Mises vs beam
    # |N/A| + |M|c/I, within the Winkler factor there (h/ρ = 0.046: +1.6 %; measured +1.1 %)
    s_pk = beam.max_stress_s_mm
    assert stress_at(res, s_pk) == pytest.approx(beam.max_stress_MPa,
                                                 rel=stress_tolerance(d, s_pk))
    assert res.response.curve_travel_mm.shape[0] >= 3
    assert res.response.curve_force_N[-1] == pytest.approx(20.0)
    assert res.response.stored_energy_mJ == pytest.approx(beam.stored_energy_mJ, rel=PLANE_TOL)
    assert not list(fixed_plane.workdir.iterdir())


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the plane-stress peak (+4.9 % over the beam, Winkler +1.4 %) sits at a 4.2° kink of the "
    "strip's outline at s = 6 H = 16.8 mm, where calculix.mesh._strip_gmsh joins two gmsh "
    "splines (the transition and middle patches, the latter through 12 points 8.8 mm apart) "
    "with different end tangents; the kink's peak grows with refinement (+6.3 % at aspect 1, "
    "+6.5 % at 6 through) and moves with joint_zone"))
def test_fixed_spring_plane_stress_peak_vs_beam(fixed_plane: Run) -> None:
    d, beam, res = fixed_plane.design, fixed_plane.beam, fixed_plane.res
    pk = res.von_mises_no_corners
    assert pk.value == pytest.approx(beam.max_stress_MPa, rel=stress_tolerance(
        d, pk.s_mm, beam.max_stress_s_mm))


def test_mesh_trend_of_K(tmp_path):
    """The cheap default version of the convergence test: 4 and 5 elements through the
    section. Refining lowers K (the coarse quadratic mesh is slightly stiff) by well under
    0.1 % (measured 4 → 6: −0.008 %)."""
    d = _one_spring("handtruck_fixed", 10.0)
    ks = [float(analyze_calculix(d, "calculix", CalculixOptions(
        mesh=MeshOptions(through=through), workdir=tmp_path), curve=False)
        .response.stiffness_N_per_mm[0]) for through in (4, 5)]
    print("mesh trend K (N/mm) through 4, 5:", ks)
    assert ks[1] <= ks[0]
    assert ks[0] / ks[1] - 1.0 < 1e-3
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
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


@pytest.fixture(scope="module")
def fixed_b32r(tmp_path_factory: pytest.TempPathFactory) -> Run:
    work = tmp_path_factory.mktemp("fixed_b32r")
    d = _one_spring("handtruck_fixed", 10.0, **{"mesh.elements": 60})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=work), curve=False)
    return Run(d, beam, res, work)


def test_fixed_spring_b32r_vs_beam(fixed_b32r: Run) -> None:
    """Same centerline, sections and clamp points, 60 elements in both: within 1 % in K
    (measured −0.05 %). The B32R material is Poisson-free with the real E and G (see
    ``beam_model``: ccx's rigid knots otherwise make it 1/(1 − ν²) stiff)."""
    d, beam, res = fixed_b32r.design, fixed_b32r.beam, fixed_b32r.res
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    # the expanded bricks follow the curved centerline: at the beam's peak section the
    # stress is within the Winkler factor there (+1.6 %; measured +0.3 %)
    s_pk = beam.max_stress_s_mm
    assert stress_at(res, s_pk) == pytest.approx(beam.max_stress_MPa,
                                                 rel=stress_tolerance(d, s_pk))
    assert not list(fixed_b32r.workdir.iterdir())


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the B32R peak (+5.3 %) is read in the stiff hub link at the hub centre (x, y = 0, -1.39 "
    "mm; spring -1): calculix.solve._field takes every expanded node of the beam model, "
    "links included; the spring's own peak is +0.7 % (Winkler +1.5 %)"))
def test_fixed_spring_b32r_peak_vs_beam(fixed_b32r: Run) -> None:
    d, beam, res = fixed_b32r.design, fixed_b32r.beam, fixed_b32r.res
    pk = res.von_mises_no_corners
    assert pk.value == pytest.approx(beam.max_stress_MPa, rel=stress_tolerance(
        d, pk.s_mm, beam.max_stress_s_mm))


def _three_revolute_springs(load: float = 100.0, **changes: object):
    """Three springs pinned at both ends (one alone is a mechanism about its chord)."""
    d = load_design(EXAMPLES / "handtruck_revolute.toml").with_changes(**THESIS)
    return d.with_changes(**{"wheel.n_spokes": 3, "load.value": load, "load.angles": 1,
                             **changes})


def test_revolute_springs_plane_stress_vs_beam(tmp_path):
    """Pins at both ends: the part within RJ of each pin is a stiff arm turning about the pin
    node (rim: held; hub: on the hub). Measured +0.48 % in K (3 springs, 100 N)."""
    d = _three_revolute_springs()
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path, initial=0.5,
                                                          maximum=0.5), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    # the peak lies mid-spring, where the C-spring bends tightest (ρ ≈ 17 mm, h/ρ ≈ 0.3):
    # the Winkler factor there is 1.115 (1.087 at the beam's peak, ρ ≈ 21 mm); measured +10.8 %
    pk = res.von_mises_no_corners
    assert 0.3 * beam.spring_length_mm < pk.s_mm < 0.7 * beam.spring_length_mm
    assert pk.value == pytest.approx(beam.max_stress_MPa, rel=stress_tolerance(
        d, pk.s_mm, beam.max_stress_s_mm))
    assert not list(tmp_path.iterdir())


# The free hub's rotation ψ = −M(0)/k_ψ: the hub moment at ψ = 0 and the torsional slope both
# come from the spring stiffnesses, each within the plane-vs-beam tolerance (2 %), so ψ
# within 2 × 2 % = 4 %.
PSI_TOL = 2 * PLANE_TOL


def test_revolute_springs_free_hub_zero_moment_search(tmp_path):
    """Free hub on pins: ccx runs with the hub rotation prescribed and the zero of the hub
    moment is searched outside ccx. K and the hub rotation against the beam solver (free
    hub); measured +0.48 % in K, ψ −0.1870° vs −0.1849° (+1.1 %), 4 ccx runs."""
    d = _three_revolute_springs(**{"load.hub_rotation": "free"})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path, initial=0.5,
                                                          maximum=0.5), curve=False)
    r = res.response
    assert r.hub_rotation == "free"
    assert float(r.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    assert float(r.hub_rotation_deg[0]) == pytest.approx(float(beam.hub_rotation_deg[0]),
                                                         rel=PSI_TOL)
    search = res.hub_search[0]
    assert search is not None
    print("free hub search (psi rad, M N*mm):", list(zip(search.psi_rad, search.moment_Nmm,
                                                         strict=True)))
    # the accepted run: |M| within 1e-6 F R_R, its ψ the reported rotation
    assert abs(search.residual_Nmm[0]) <= search.tolerance_Nmm[0]
    assert search.tolerance_Nmm[0] == pytest.approx(1e-6 * 100.0 * 115.0, rel=1e-3)
    assert float(np.radians(r.hub_rotation_deg[0])) in search.psi_rad
    assert 2 <= search.runs <= 12
    assert res.to_json()["calculix"]["free_hub_search"][0]["ccx_runs"] == search.runs
    assert not list(tmp_path.iterdir())


def test_revolute_springs_b32r_vs_beam(tmp_path):
    """Same, B32R with 20 elements in both (measured −0.20 %; 40 elements: +0.27 %)."""
    d = _three_revolute_springs(**{"mesh.elements": 20})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=tmp_path, initial=0.5,
                                                               maximum=0.5), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["handtruck_fixed", "handtruck_revolute"])
def test_full_wheel_plane_stress_vs_beam(name, tmp_path):
    """Seven springs, nominal load (measured: fixed −0.02 %, 54 s; revolute +0.57 %, 36 s)."""
    d = load_design(EXAMPLES / f"{name}.toml").with_changes(**{**THESIS, "load.angles": 1})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path), curve=False)
    print(name, "K beam", beam.stiffness_N_per_mm[0], "calculix",
          res.response.stiffness_N_per_mm[0])
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_full_revolute_wheel_free_hub_vs_beam(tmp_path):
    """Seven springs pinned at both ends, 1113 N, free hub: the zero-moment search."""
    d = load_design(EXAMPLES / "handtruck_revolute.toml").with_changes(**THESIS).with_changes(
        **{"load.angles": 1, "load.hub_rotation": "free"})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path), curve=False)
    search = res.hub_search[0]
    assert search is not None
    print("free hub K beam", beam.stiffness_N_per_mm[0], "calculix",
          res.response.stiffness_N_per_mm[0], "psi deg beam", beam.hub_rotation_deg[0],
          "calculix", res.response.hub_rotation_deg[0], "runs", search.runs)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    assert abs(search.residual_Nmm[0]) <= search.tolerance_Nmm[0]
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_full_revolute_wheel_b32r_vs_beam(tmp_path):
    """Seven springs pinned at both ends, 1113 N, 40 elements in both (measured +0.38 %,
    about 2 minutes: the B32R knots make each Newton iteration expensive)."""
    d = load_design(EXAMPLES / "handtruck_revolute.toml").with_changes(**THESIS).with_changes(
        **{"load.angles": 1, "mesh.elements": 40})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=tmp_path), curve=False)
    print("revolute B32R K beam", beam.stiffness_N_per_mm[0], "calculix-beam",
          res.response.stiffness_N_per_mm[0])
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    assert not list(tmp_path.iterdir())


# coarse rings (the springs keep H_min/4): the rings' own flexibility is not what is checked
RINGS = {"ring_size": 4.0}


@pytest.mark.slow
def test_one_piece_agrees_with_springs_model_for_inclined_ends(tmp_path):
    """A case where both models must agree: ends inclined at 45° to the rings (a short
    junction, no long partly buried length) and thick rings (rim 30 mm, bore 0.3 × hub).
    What is left is the elastic root of the spring in the ring (extra end rotation, softer)
    against the material the union adds in the obtuse corner (stiffer), each O(H/L) ≈ 2 %;
    measured: one-piece +0.37 % over the springs model."""
    d = _one_spring("handtruck_fixed", 10.0, **{"spoke.slope_rim": 45.0,
                                                  "spoke.slope_hub": 45.0})
    mesh = MeshOptions(rim_thickness=30.0, bore_fraction=0.3, **RINGS)
    opts = CalculixOptions(mesh=mesh, workdir=tmp_path, initial=0.5, maximum=0.5)
    k_sp = analyze_calculix(d, "calculix", opts, curve=False).response.stiffness_N_per_mm[0]
    op = analyze_calculix(d, "calculix-onepiece", opts, curve=False)
    print("45° ends, thick rings: K springs", k_sp, "one-piece", op.response.stiffness_N_per_mm[0])
    assert float(op.response.stiffness_N_per_mm[0]) == pytest.approx(float(k_sp), rel=0.02)
    assert op.von_mises_all.value >= op.von_mises_no_corners.value
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_one_piece_is_stiffer_than_springs_between_rigid_bodies(tmp_path):
    """The example spring arrives tangentially: in the one-piece wheel its outer half is
    fused with the ring over a long length before the centerline enters the body (where the
    `embedded` clamp sits), so the one-piece spring is shorter in effect: measured +19 % in K
    (1.849 → 2.204 N/mm), nearly the same with 30 mm thick rings (2.203): the merge, not
    ring flexibility."""
    d = _one_spring("handtruck_fixed", 10.0)
    opts = CalculixOptions(mesh=MeshOptions(**RINGS), workdir=tmp_path, initial=0.5,
                           maximum=0.5)
    k_sp = analyze_calculix(d, "calculix", opts, curve=False)
    k_op = analyze_calculix(d, "calculix-onepiece", opts, curve=False)
    assert k_op.response.stiffness_N_per_mm[0] > 1.1 * k_sp.response.stiffness_N_per_mm[0]
    assert k_op.von_mises_all.value >= k_op.von_mises_no_corners.value
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_full_fixed_wheel_one_piece_vs_beam(tmp_path):
    """Seven springs cut from one disc (coarse rings): the tangential springs merge into hub
    and rim over a long length, so the one-piece wheel is much stiffer than the `embedded`
    clamp of the beam solver (measured 27.69 vs 22.72 N/mm, +21.9 %; about 3 minutes)."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**{**THESIS, "load.angles": 1})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-onepiece", CalculixOptions(
        mesh=MeshOptions(**RINGS), workdir=tmp_path), curve=False)
    ratio = float(res.response.stiffness_N_per_mm[0] / beam.stiffness_N_per_mm[0])
    print("one-piece K", res.response.stiffness_N_per_mm[0], "beam", beam.stiffness_N_per_mm[0])
    assert 1.1 < ratio < 1.35
    assert res.von_mises_all.value > res.von_mises_no_corners.value
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_full_fixed_wheel_b32r_vs_beam(tmp_path):
    """Seven springs, nominal load, 60 elements in both (measured −0.07 %, about 60 s)."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS).with_changes(
        **{"load.angles": 1, "mesh.elements": 60})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix-beam", CalculixOptions(workdir=tmp_path), curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=0.01)
    assert not list(tmp_path.iterdir())
