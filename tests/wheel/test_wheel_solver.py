"""Wheel-level checks of the beam solver: convergence, symmetry, condensation, controls."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inwheel.beam import HubLoad, solve_wheel
from inwheel.beam.monolithic import solve_monolithic
from inwheel.design import THESIS_READING, Design
from inwheel.errors import ConvergenceError
from inwheel.solvers import analyze
from inwheel.solvers.beam import prepare, strain_energy


def one_angle(d: Design, **changes: object) -> Design:
    return d.with_changes(**{"load.angles": 1, **changes})


def observed_order(ns: list[int], values: list[float], ref: float) -> float:
    err = np.abs(np.array(values) - ref)
    slope = np.polyfit(np.log(ns), np.log(err), 1)[0]
    return float(-slope)


@pytest.mark.parametrize("name", ["fixed_design", "revolute_design"])
def test_mesh_convergence_of_stiffness_is_second_order(name: str,
                                                       request: pytest.FixtureRequest) -> None:
    """The plane-stress beam with rigid clamps (the thesis's reading): second order."""
    d = one_angle(request.getfixturevalue(name), **THESIS_READING)
    ns = [20, 40, 80, 160]
    ks = [analyze(d.with_changes(**{"mesh.elements": n}), curve=False,
                  torsion=False).stiffness_N_per_mm[0] for n in ns]
    ref = analyze(d.with_changes(**{"mesh.elements": 640}), curve=False,
                  torsion=False).stiffness_N_per_mm[0]
    order = observed_order(ns, ks, ref)
    assert 1.7 < order < 2.6, f"observed order {order:.2f}, K = {ks} → {ref}"
    # at the thesis's N_EL the discretization error is far below the model questions
    assert abs(ks[-1] - ref) / ref < 5e-4


def test_mesh_convergence_of_the_as_built_stiffness(fixed_design: Design) -> None:
    """The default reading (fused clamp, plate width) lumps the clamp's root compliance into
    the end elements (EI L/(L + ΔL)) and reads the plate factor at each element's midpoint
    distance from the clamp: both errors are first order in the element length, beside the
    beam's second-order one, so the observed order falls between (measured 1.4 from 20 to
    160 elements). At the example's 240 elements K is within 4e-4 of 1280 elements, far
    below the 3 % the reading holds against CalculiX's one-piece wheel."""
    d = one_angle(fixed_design)
    assert d.joints.clamp == "fused" and d.mesh.width == "plate"
    ns = [20, 40, 80, 160]
    ks = [analyze(d.with_changes(**{"mesh.elements": n}), curve=False,
                  torsion=False).stiffness_N_per_mm[0] for n in ns]
    ref = analyze(d.with_changes(**{"mesh.elements": 1280}), curve=False,
                  torsion=False).stiffness_N_per_mm[0]
    order = observed_order(ns, ks, ref)
    assert 1.0 < order < 2.0, f"observed order {order:.2f}, K = {ks} → {ref}"
    k240 = analyze(d.with_changes(**{"mesh.elements": 240}), curve=False,
                   torsion=False).stiffness_N_per_mm[0]
    assert abs(k240 - ref) / ref < 4e-4


def test_mesh_convergence_of_peak_stress(fixed_design: Design) -> None:
    d = one_angle(fixed_design)
    ns = [20, 40, 80, 160]
    ss = [analyze(d.with_changes(**{"mesh.elements": n}), curve=False,
                  torsion=False).max_stress_MPa for n in ns]
    ref = analyze(d.with_changes(**{"mesh.elements": 640}), curve=False,
                  torsion=False).max_stress_MPa
    order = observed_order(ns, ss, ref)
    assert order > 1.5, f"observed order {order:.2f}, S = {ss} → {ref}"


@pytest.mark.parametrize("hub_free", [False, True])
def test_load_turned_by_one_pitch_gives_same_stiffness(fixed_design: Design,
                                                       hub_free: bool) -> None:
    p = prepare(fixed_design.with_changes(**{"mesh.elements": 40}))
    n = fixed_design.wheel.n_spokes
    a = math.radians(-75.0)
    s1 = solve_wheel(p.model, n, HubLoad.force(a, 200.0, hub_free))
    s2 = solve_wheel(p.model, n, HubLoad.force(a + 2 * math.pi / n, 200.0, hub_free))
    assert s2.z_force[0] / s2.z[0] == pytest.approx(s1.z_force[0] / s1.z[0], rel=1e-10)
    assert s2.z[1] == pytest.approx(s1.z[1], abs=1e-10)
    assert s2.z[2] == pytest.approx(s1.z[2], abs=1e-12)


def mirrored(d: Design) -> Design:
    def flip(slope: float) -> float:
        return slope if slope == 360.0 else (360.0 - slope) % 360.0

    return d.with_changes(**{"spoke.phi": -d.spoke.phi, "spoke.offset": -d.spoke.offset,
                             "spoke.slope_rim": flip(d.spoke.slope_rim),
                             "spoke.slope_hub": flip(d.spoke.slope_hub),
                             "load.direction": -d.load.direction})


@pytest.mark.parametrize("name", ["fixed_design", "revolute_design"])
def test_mirrored_design_gives_mirrored_results(name: str,
                                                request: pytest.FixtureRequest) -> None:
    d = request.getfixturevalue(name).with_changes(
        **{"mesh.elements": 40, "load.angles": 3, "load.hub_rotation": "free",
           "load.direction": -80.0})
    r1 = analyze(d, curve=False, torsion=True)
    r2 = analyze(mirrored(d), curve=False, torsion=True)
    # mirroring also reverses the order of the load offsets: compare K_i with K_i of -offset
    assert r2.stiffness_N_per_mm[0] == pytest.approx(r1.stiffness_N_per_mm[0], rel=1e-9)
    assert r2.cross_travel_mm[0] == pytest.approx(-r1.cross_travel_mm[0], abs=1e-9)
    assert r2.hub_rotation_deg[0] == pytest.approx(-r1.hub_rotation_deg[0], abs=1e-9)
    assert r2.max_stress_by_angle_MPa[0] == pytest.approx(r1.max_stress_by_angle_MPa[0],
                                                          rel=1e-9)
    assert r2.torsional_stiffness_ccw_N_mm_per_rad == pytest.approx(
        r1.torsional_stiffness_cw_N_mm_per_rad, rel=1e-6)


@pytest.mark.parametrize("name", ["fixed_design", "revolute_design"])
@pytest.mark.parametrize("hub_free", [False, True])
def test_condensed_solve_equals_monolithic_solve(name: str, hub_free: bool,
                                                 request: pytest.FixtureRequest) -> None:
    d = request.getfixturevalue(name).with_changes(**{"mesh.elements": 16})
    p = prepare(d)
    load = HubLoad.force(math.radians(-80.0), d.load.value, hub_free)
    s = solve_wheel(p.model, d.wheel.n_spokes, load, tolerance=1e-11)
    H, hub_force, fl = solve_monolithic(p.model, d.wheel.n_spokes, load, tolerance=1e-11)
    scale = np.abs(s.hub[:2]).max()
    assert np.abs(s.hub[:2] - H[:2]).max() < 1e-11 * scale
    assert abs(s.hub[2] - H[2]) < 1e-11 * scale / d.wheel.rim_radius
    assert np.abs(s.element_forces - fl).max() < 1e-9 * np.abs(fl).max()
    assert np.abs(s.hub_force[:2] - hub_force[:2]).max() < 1e-9 * d.load.value


def test_displacement_control_reproduces_force_control(fixed_design: Design) -> None:
    p = prepare(fixed_design.with_changes(**{"mesh.elements": 40}))
    n = fixed_design.wheel.n_spokes
    a = math.radians(-90.0)
    sf = solve_wheel(p.model, n, HubLoad.force(a, 200.0, True), tolerance=1e-12)
    sd = solve_wheel(p.model, n, HubLoad.displacement(a, float(sf.z[0]), True),
                     tolerance=1e-12)
    assert sd.z_force[0] == pytest.approx(200.0, rel=1e-10)
    # the residual tolerance (1e-12 of 200 N) over the stiffness bounds the difference
    assert sd.z[1] == pytest.approx(sf.z[1], abs=1e-10 * sf.z[0])
    assert sd.z[2] == pytest.approx(sf.z[2], abs=1e-10)


def test_stored_energy_equals_work_of_the_load(fixed_design: Design) -> None:
    p = prepare(fixed_design.with_changes(**{"mesh.elements": 40}))
    s = solve_wheel(p.model, 7, HubLoad.force(-math.pi / 2, 200.0, False), steps=40,
                    grow=False)
    travel, force = s.path[:, 0], s.path[:, 1]
    work = float(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(travel)))
    # the locked hub's reaction moment does no work; cross travel is ~0 by symmetry
    assert strain_energy(p.model, s.element_forces) == pytest.approx(work, rel=2e-4)


def test_free_hub_with_revolute_radial_springs_has_no_torsional_stiffness(
        revolute_design: Design, fixed_design: Design) -> None:
    rev = analyze(revolute_design.with_changes(**{"mesh.elements": 40, "load.angles": 2,
                                                  "load.hub_rotation": "free"}), curve=False)
    fix = analyze(fixed_design.with_changes(**{"mesh.elements": 40, "load.angles": 1}),
                  curve=False)
    assert rev.hub_rotation == "free"
    t_rev = rev.torsional_stiffness_ccw_N_mm_per_rad
    t_fix = fix.torsional_stiffness_ccw_N_mm_per_rad
    assert t_rev is not None and t_fix is not None
    # pins on radial chords: the hub turns the springs about their rim pins (a mechanism to
    # first order); what is left comes from the rigid pin rings' offsets
    assert abs(t_rev) < 1e-2 * t_fix
    assert np.all(np.isfinite(rev.stiffness_N_per_mm))


def test_non_convergence_names_the_last_converged_load(fixed_design: Design) -> None:
    d = fixed_design.with_changes(**{"mesh.elements": 20, "solver.max_cuts": 3,
                                     "solver.max_iterations": 4})
    p = prepare(d)
    with pytest.raises(ConvergenceError) as exc:
        solve_wheel(p.model, 7, HubLoad.force(-math.pi / 2, 20000.0, False), steps=1,
                    max_iterations=4, max_cuts=3, load_unit="N", load_scale=20000.0)
    err = exc.value
    assert 0.0 <= err.last_converged < 1.0
    assert err.last_converged_load == pytest.approx(err.last_converged * 20000.0)
    assert f"{err.last_converged_load:.4g} N" in str(err)
