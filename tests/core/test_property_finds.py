"""Regression tests of what the nightly property run (``HYPOTHESIS_PROFILE=nightly``,
tests/property) found: a negative stiffness reported as a result, a non-finite tread result,
a geometry check that took 50 s for a long spring, minutes of static solve for a heavy
mechanism part, a non-positive-definite assembly stiffness (CMA-ES with one variable and a
non-finite cost: tests/optimize/test_opt_property_finds.py)."""

from __future__ import annotations

import copy
import math
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from inwheel.design import load_design
from inwheel.errors import ConvergenceError, InputError
from inwheel.geometry import build_wheel
from inwheel.geometry import wheel as wheel_mod
from inwheel.response import check_stiffness, fluctuation_angles
from inwheel.solvers import get_solver
from inwheel.thesis_import import design_from_params

ROOT = Path(__file__).resolve().parents[2]


def _solve(design):  # type: ignore[no-untyped-def]
    s = get_solver("beam")
    return s.solve(s.prepare(design), curve=False, torsion=False)


# ------------------------------------------------------------------------------------------
# a. the stiffness at the nominal load must be positive
def test_warm_start_onto_another_branch_is_not_a_result() -> None:
    """A 10 m thesis wheel at 20 elements: the second load angle, warm-started from the first
    angle's equilibrium (and, cold, the first load step) jumped to an equilibrium with the hub
    493 mm *against* the 200 N load (K = -0.41 N/mm was reported). The solver now rejects such
    a step and cuts it; the stiffness is the loading path's, the same as a cold solve of that
    angle alone."""
    d = design_from_params({"R_R": 5000.0}, name="big").with_mesh(elements=20)
    two = _solve(d.with_load(angles=2))
    assert np.all(two.stiffness_N_per_mm > 0), two.stiffness_N_per_mm
    assert np.all(two.travel_mm > 0), two.travel_mm  # along the load
    off = float(fluctuation_angles(d.wheel.n_spokes, 2)[1])
    alone = _solve(d.with_load(angles=1, direction=d.load.direction + off))
    assert two.stiffness_N_per_mm[1] == pytest.approx(alone.stiffness_N_per_mm[0], rel=1e-7)
    # the fine mesh agrees within the mesh error (0.766 vs 0.781 N/mm at 20 vs 240 elements)
    fine = _solve(d.with_mesh(elements=240).with_load(angles=1, direction=d.load.direction
                                                      + off))
    assert two.stiffness_N_per_mm[1] == pytest.approx(fine.stiffness_N_per_mm[0], rel=0.05)


def test_nonpositive_stiffness_is_a_convergence_error() -> None:
    d = load_design(ROOT / "examples" / "handtruck_fixed.toml").with_load(angles=2)
    check_stiffness(d, np.array([3.0, 2.0]), np.array([60.0, 90.0]))  # positive: no error
    for bad in (-0.41, 0.0, math.nan):
        with pytest.raises(ConvergenceError, match="snap-through") as ei:
            check_stiffness(d, np.array([3.0, bad]), np.array([60.0, -493.2]))
        assert "\n" not in str(ei.value)
        assert f"+{180 / d.wheel.n_spokes:.4g}°" in str(ei.value)


# ------------------------------------------------------------------------------------------
def test_tread_of_vanishing_stiffness_is_not_a_finite_result(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``tread.radial_stiffness = 5e-324`` gave an infinite tread deflection in a result."""
    from inwheel.cli import main

    d = load_design(ROOT / "examples" / "handtruck_fixed.toml").with_mesh(elements=20) \
        .with_load(angles=1).with_tread(shape="linear", radial_stiffness=5e-324)
    with pytest.raises(ConvergenceError, match="not finite: tread.deflection_mm"):
        _solve(d)
    from inwheel.design import design_to_dict

    path = tmp_path / "tread.toml"
    path.write_text(tomli_w.dumps(design_to_dict(d)), "utf-8")
    code = main(["analyze", str(path), "--no-curve"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "not finite" in err, err


# ------------------------------------------------------------------------------------------
# d. the geometry check of a long spring took 30-50 s (the k-d tree search of far points)
def test_clearance_of_a_long_spring_is_fast() -> None:
    d = design_from_params({"R_R": 7571.0, "B": 0.01}, name="long")
    t0 = time.perf_counter()
    g = build_wheel(d)
    assert time.perf_counter() - t0 < 15.0  # 30-50 s before, 1-2 s now on two loaded cores
    assert 0.1 < g.clearance_mm < 1e4


def test_touching_long_springs_are_refused_fast() -> None:
    """40 springs of a 20 m wheel cross their neighbours: the inside test of all 200,000
    outline samples against a 50,000-vertex polygon took 189 s; only samples near the outline
    are tested now."""
    from inwheel.errors import GeometryError

    d = design_from_params({"R_R": 10000.0, "N_SPK": 40}, name="crowded")
    t0 = time.perf_counter()
    with pytest.raises(GeometryError, match="outlines touch"):
        build_wheel(d)
    assert time.perf_counter() - t0 < 30.0  # 189 s before, 7 s now on two loaded cores


@pytest.mark.parametrize("params", [{}, {"N_SPK": 12, "M_V": 40.0}, {"R_R": 400.0},
                                    {"N_SPK": 3, "R_R": 150.0}])
def test_bounded_clearance_equals_the_full_search(params: dict[str, float]) -> None:
    """The bounded nearest-vertex search gives the clearance of the full one, exactly."""
    d = design_from_params(params, name="x")
    g = build_wheel(d, check=False)
    spoke, w = g.spoke, d.wheel
    t_end = float(spoke.spline.knots[-1])
    poly, _ = spoke.outline_at_params(np.linspace(0.0, t_end, max(200, int(spoke.length / 0.5))))
    fine, _ = spoke.outline_at_params(np.linspace(0.0, t_end, max(400, int(spoke.length / 0.1))))
    other = fine @ wheel_mod.rotation(2.0 * math.pi / w.n_spokes).T
    rr, ro = np.hypot(*poly.T), np.hypot(*other.T)
    in_free = (rr > w.hub_body + 1e-9) & (rr < w.rim_body - 1e-9)
    pts = other[(ro > w.hub_body + 1e-9) & (ro < w.rim_body - 1e-9)]
    dist, k, found = wheel_mod._polyline_distance(pts, poly)  # unbounded: every point
    assert np.all(found)
    assert g.clearance_mm == float(dist[in_free[k]].min())


# ------------------------------------------------------------------------------------------
# e. a 1e6 kg part made the static solve take minutes (one load step per 10 N of weight)
def _mech_file(tmp_path: Path, **parts: dict[str, float]) -> Path:
    doc = tomllib.loads((ROOT / "examples" / "wheelchair_rps.toml").read_text("utf-8"))
    doc = copy.deepcopy(doc)
    for table, values in parts.items():
        doc.setdefault(table, {}).update(values)
    path = tmp_path / "mech.toml"
    path.write_text(tomli_w.dumps(doc), "utf-8")
    return path


def test_part_mass_is_bounded(tmp_path: Path) -> None:
    from inwheel.dynamics.mechanism import load_mechanism

    with pytest.raises(InputError, match=r"valid: \[0, 1000\] kg") as ei:
        load_mechanism(_mech_file(tmp_path, rim={"mass_kg": 1e6}))
    assert ei.value.field == "rim.mass_kg"


def test_heavy_mechanism_static_solve_is_bounded(tmp_path: Path) -> None:
    from inwheel.dynamics.mechanism import load_mechanism
    from inwheel.dynamics.statics import MAX_STEPS, static_equilibrium

    mech = load_mechanism(_mech_file(tmp_path, rim={"mass_kg": 1000.0},
                                     mechanism={"gravity_m_per_s2": 1000.0, "chains": 12}))
    s = static_equilibrium(mech, (0.0, 0.0))  # 1e5 load steps (one per 10 N) before
    assert s.iterations < 10 * MAX_STEPS
    assert all(math.isfinite(v) for v in (s.x_m, s.y_m, s.psi_rad))
    # the same solution as a solve with more steps (the cap does not move the equilibrium)
    s2 = static_equilibrium(mech, (0.0, 0.0), steps=2 * MAX_STEPS)
    assert s.y_m == pytest.approx(s2.y_m, rel=1e-8, abs=1e-12)


# ------------------------------------------------------------------------------------------
# b. a negative compliance reported for an assembly that is (nearly) a mechanism
def test_assembly_stiffness_not_positive_definite_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """One C spring pinned at the ground, clamped to the body: a mechanism in exact arithmetic
    (the body turns about the ground pin), and round-off decides the sign of the smallest
    eigenvalue of K. A negative one gave a negative compliance as a result; now it is one
    ConvergenceError line (exit 1). Never a compliance with a negative diagonal."""
    from inwheel.castigliano.assembly import Assembly, Member, analyze_assembly
    from inwheel.castigliano.model import EnergyTerms, SectionLaw, SpringDef, Support
    from inwheel.cli import main
    from inwheel.materials import library

    terms = EnergyTerms(axial=False, shear=False)
    refused = 0
    for h in (5.62e-4, 1e-3, 5.62e-3, 1e-2):
        sp = SpringDef(points=((0.0, 0.0), (h, 50.0), (0.0, 100.0)),
                       thickness=SectionLaw.constant(3.0), width=SectionLaw.constant(20.0),
                       material=library()["delrin-100"], start=Support.PINNED,
                       end=Support.CLAMPED)
        try:
            r = analyze_assembly(Assembly((Member(sp),)), terms)
        except ConvergenceError as exc:
            assert "not positive definite" in str(exc) and "\n" not in str(exc)
            refused += 1
            continue
        assert r.compliance is None or np.all(np.diag(r.compliance) > 0), r.compliance
    assert refused >= 1
    doc = {"analysis": {"axial": False, "shear": False}, "material": {"name": "delrin-100"},
           "assembly": {"reference": [0.0, 0.0], "springs": [
               {"name": "c", "points": [[0.0, 0.0], [1e-3, 50.0], [0.0, 100.0]],
                "start": "pinned", "end": "clamped", "body_end": "end", "thickness": 3.0,
                "width": 20.0}]}}
    path = tmp_path / "mechanism_assembly.toml"
    path.write_text(tomli_w.dumps(doc), "utf-8")
    code = main(["spring", str(path)])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "not positive definite" in err, (code, err)


# ------------------------------------------------------------------------------------------
# the second nightly run: spring files
def _spring_file(tmp_path: Path, spring: dict[str, object],
                 analysis: dict[str, object]) -> Path:
    doc = {"name": "found", "material": {"name": "delrin-100"}, "analysis": analysis,
           "spring": spring}
    path = tmp_path / "spring.toml"
    path.write_text(tomli_w.dumps(doc), "utf-8")
    return path


def test_spring_with_a_cusp_is_one_convergence_error(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The end on top of the start (2.35e-123 mm away): the centerline has a cusp, the
    flexibility integrals are NaN; this was an SVD LinAlgError traceback."""
    from inwheel.castigliano import design_file as df
    from inwheel.castigliano.solve import analyze_spring
    from inwheel.cli import main

    path = _spring_file(tmp_path, {"points": [[0.0, 0.0], [0.0, 1.0],
                                              [2.350319503220212e-123, 0.0]],
                                   "thickness": 1.0, "width": 1.0, "start": "clamped",
                                   "end": "clamped"}, {"axial": False, "shear": False})
    f = df.load_spring_file(path)
    assert f.spring is not None
    with pytest.raises(ConvergenceError, match="not finite"):
        analyze_spring(f.spring, f.terms)
    code = main(["spring", str(path)])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "not finite" in err, (code, err)


def test_shear_coefficient_is_bounded(tmp_path: Path) -> None:
    """κ = 5e-324 gave a NaN compliance reported as a result; κ >= 0.01 now."""
    from inwheel.castigliano import design_file as df

    spring = {"points": [[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]], "thickness": 3.0,
              "width": 10.0, "start": "clamped", "end": "free",
              "loads": [{"at": "end", "force": [0.0, -1.0]}]}
    with pytest.raises(InputError, match=r"\[0.01, 1\]") as ei:
        df.load_spring_file(_spring_file(tmp_path, spring,
                                         {"shear": True, "shear_coefficient": 5e-324}))
    assert ei.value.field == "analysis.shear_coefficient"
    f = df.load_spring_file(_spring_file(tmp_path, spring,
                                         {"shear": True, "shear_coefficient": 0.01}))
    assert f.terms.shear_coefficient == 0.01
