"""The beam readings of a one-piece wheel: the ``fused`` clamp (position by hand on a
straight radial spring, the root compliance in the end elements) and the ``plate`` width law
(limits, the boundary-value problem it solves, the element factors)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from inwheel.beam.model import build_beam_model
from inwheel.beam.width import anticlastic_g, clamp_decay, plate_factor, plate_lambda
from inwheel.design import Design
from inwheel.geometry.spoke import ROOT_LENGTH, build_spoke

NU = 0.35


def test_anticlastic_g_limits() -> None:
    # λ → 0: the strip bends freely (plane stress); λ → ∞: plane strain but for an edge zone
    assert anticlastic_g(0.0) == pytest.approx(1.0, abs=1e-15)
    assert anticlastic_g(1e-3) == pytest.approx(1.0, abs=1e-9)
    for lam in (25.0, 60.0):
        assert anticlastic_g(lam) * lam == pytest.approx(1.0, rel=1e-12)
    # the closed form and the asymptote meet at the switch (e^{-2λ} terms are 1e-17 there)
    assert anticlastic_g(19.999) == pytest.approx(1.0 / 19.999, rel=1e-12)
    lam = np.linspace(1e-3, 30.0, 400)
    g = anticlastic_g(lam)
    assert np.all(np.diff(g) < 0) and np.all((g > 0) & (g <= 1.0))
    f = plate_factor(np.full(5, 1 / 40.0), 40.0, np.array([0.5, 1, 2, 4, 8]), NU)
    assert np.all((f >= 1.0) & (f <= 1.0 / (1.0 - NU**2)))


@pytest.mark.parametrize("lam", [0.4, 1.3, 3.0])
def test_anticlastic_g_solves_the_strip_equation(lam: float) -> None:
    """g from the closed form against a numerical solution of D w'''' + (EH/R²) w = 0 on
    z ∈ [0, B/2] (symmetry at 0, free edge at B/2: w'' = −νκ, w''' = 0), in units β = 1:
    w'''' + 4 w = 0 and g = −w'(λ)/(ν κ λ) (the module doc's moment)."""
    nk = 1.0  # ν κ / β² in these units

    def f(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.vstack([y[1], y[2], y[3], -4.0 * y[0]])

    def bc(ya: np.ndarray, yb: np.ndarray) -> np.ndarray:
        return np.array([ya[1], ya[3], yb[2] + nk, yb[3]])

    x = np.linspace(0.0, lam, 200)
    sol = solve_bvp(f, bc, x, np.zeros((4, x.size)), tol=1e-10, max_nodes=100000)
    assert sol.success
    g_num = -sol.sol(lam)[1] / (nk * lam)
    assert anticlastic_g(lam) == pytest.approx(g_num, rel=1e-6)


def test_clamp_decay_root() -> None:
    """μ₁ = 1/(2 ℓ/B) solves (3 + ν) sin 2μ = 2 (1 − ν) μ, the free-edge plate strip's
    symmetric edge solution e^{−γs}(A cos γz + C γz sin γz) (M_z = V_z = 0 at z = ±B/2)."""
    for nu in (0.0, 0.3, 0.35, 0.45):
        mu = 0.5 / clamp_decay(nu)
        assert (3 + nu) * math.sin(2 * mu) == pytest.approx(2 * (1 - nu) * mu, abs=1e-12)
    assert clamp_decay(NU) == pytest.approx(0.5 / 1.3052315, rel=1e-6)
    # the edge conditions themselves, in the mode with γ b = μ (b = B/2 = 1)
    mu, nu = 0.5 / clamp_decay(NU), NU
    # M_z ∝ w_zz + ν w_ss, V_z ∝ w_zzz + (2 − ν) w_ssz for w = e^{−μs}(A cos μz + C μz sin μz)
    c, s = math.cos(mu), math.sin(mu)
    m = np.array([
        [-mu**2 * c + nu * mu**2 * c, mu**2 * (2 * c - mu * s) + nu * mu**3 * s],
        [mu**3 * s + (2 - nu) * (-mu**3 * s),
         mu**3 * (-3 * s - mu * c) + (2 - nu) * mu**3 * (s + mu * c)]])
    assert abs(np.linalg.det(m)) < 1e-9 * np.abs(m).max() ** 2


def test_plate_lambda_by_hand() -> None:
    # β⁴ = 3(1 − ν²)/(R² H²): R = 50, H = 2, B = 40
    beta = (3 * (1 - NU**2) / (50.0**2 * 2.0**2)) ** 0.25
    assert plate_lambda(1 / 50.0, 40.0, 2.0, NU) == pytest.approx(20.0 * beta, rel=1e-14)
    assert plate_lambda(-1 / 50.0, 40.0, 2.0, NU) == pytest.approx(20.0 * beta, rel=1e-14)


def _radial(fixed_design: Design, clamp: str, wedge: float, h: float = 2.0) -> Design:
    """A straight radial spring of constant height h on the x axis (slopes 0, no offset)."""
    return fixed_design.with_changes(**{
        "spoke.slope_rim": 0.0, "spoke.slope_hub": 0.0, "spoke.offset": 0.0,
        "spoke.heights.rim": h, "spoke.heights.mid": h, "spoke.heights.hub": h,
        "joints.clamp": clamp, "joints.wedge_gap": wedge, "wheel.n_spokes": 3})


@pytest.mark.parametrize("wedge", [0.0, 0.4])
def test_fused_clamp_on_a_straight_radial_spring(fixed_design: Design, wedge: float) -> None:
    """Near fibres at (x, ±H/2): at the rim the gap R_b − √(x² + H²/4) = c H, at the hub
    √(x² + H²/4) − R_hb = c H; s runs from the rim keypoint (x = R_R)."""
    d = _radial(fixed_design, "fused", wedge)
    sp = build_spoke(d)
    w, h = d.wheel, 2.0
    x_rim = math.sqrt((w.rim_body - wedge * h) ** 2 - h * h / 4)
    x_hub = math.sqrt((w.hub_body + wedge * h) ** 2 - h * h / 4)
    assert sp.length == pytest.approx(w.rim_radius - w.hub_radius, rel=1e-9)
    assert sp.s_rim == pytest.approx(w.rim_radius - x_rim, abs=2e-4)
    assert sp.s_hub == pytest.approx(w.rim_radius - x_hub, abs=2e-4)
    assert sp.root_rim == pytest.approx(ROOT_LENGTH * h, rel=1e-12)
    assert sp.root_hub == pytest.approx(ROOT_LENGTH * h, rel=1e-12)
    assert ROOT_LENGTH == pytest.approx(0.4422, abs=1e-4)  # O'Donnell: 16.67 / (12 π)
    # the other readings carry no root compliance
    assert build_spoke(_radial(fixed_design, "embedded", 0.0)).root_rim == 0.0


def test_fused_clamp_on_tangential_ends_sits_before_the_centerline_exit(
        fixed_design: Design) -> None:
    emb = build_spoke(fixed_design.with_changes(**{"joints.clamp": "embedded"}))
    fus = build_spoke(fixed_design.with_changes(**{"joints.clamp": "fused"}))
    # the near fibre of a tangential end reaches the body long before the centerline does
    assert fus.s_rim > emb.s_rim + 5.0 and fus.s_hub < emb.s_hub - 1.0
    # the clamp section's near fibre lies wedge_gap × H inside the rim body circle
    c, n = fus.spline.frame_at(np.array([fus.s_rim]))
    hh = 0.5 * float(fus.height_at(fus.s_rim))
    r = max(np.linalg.norm(c[0] + hh * n[0]), np.linalg.norm(c[0] - hh * n[0]))
    gap = fixed_design.joints.wedge_gap * 2 * hh
    assert r == pytest.approx(fixed_design.wheel.rim_body - gap, abs=2e-3)


def test_element_factors(fixed_design: Design) -> None:
    """The root compliance goes into the end elements (EI L/(L + ΔL)); the plate factor is
    the closed form at each element's curvature and clamp distance."""
    mat = fixed_design.material
    d = _radial(fixed_design, "fused", 0.0)
    sp = build_spoke(d)
    plane = build_beam_model(sp, mat, 20)
    ei0 = mat.E * 40.0 * 2.0**3 / 12
    L = (sp.s_hub - sp.s_rim) / 20
    assert plane.EI[0] == pytest.approx(ei0 * L / (L + sp.root_rim), rel=1e-12)
    assert plane.EI[-1] == pytest.approx(ei0 * L / (L + sp.root_hub), rel=1e-12)
    assert np.allclose(plane.EI[1:-1], ei0, rtol=1e-12)
    # a straight spring in plate mode: only the clamps' restraint, decaying over 0.383 B
    emb = build_spoke(_radial(fixed_design, "embedded", 0.0))
    plate = build_beam_model(emb, mat, 20, width="plate")
    s_mid = 0.5 * (plate.s[:-1] + plate.s[1:])
    dist = np.minimum(s_mid - emb.s_rim, emb.s_hub - s_mid)
    want = (1 - NU**2 * (1 - np.exp(-dist / (clamp_decay(NU) * 40.0)))) / (1 - NU**2)
    assert np.allclose(plate.EI / ei0, want, rtol=1e-9)
    # curved: the thesis spring's plate factor exceeds the clamp-only one mid-spring
    cur = build_beam_model(build_spoke(fixed_design), mat, 50, width="plate")
    base = build_beam_model(build_spoke(fixed_design), mat, 50)
    ratio = cur.EI / base.EI
    assert np.all((ratio > 1.0) & (ratio <= 1 / (1 - NU**2) + 1e-12))


def test_winkler_factor() -> None:
    """The curved bar's inner-fibre factor: 1 + H/(3R) for H ≪ R, and by hand at
    H/R = 0.6 (R = 1): r_i = 0.7, r_o = 1.3, r_n = 0.6/ln(13/7), e = 1 − r_n,
    k = (r_n − r_i) H / (6 e r_i)."""
    from inwheel.beam.model import winkler_factor

    assert winkler_factor(np.array([0.0]), np.array([2.0]))[0] == 1.0
    assert winkler_factor(np.array([1e-4]), np.array([2.0]))[0] == pytest.approx(
        1 + 2e-4 / 3, abs=1e-8)
    # smooth and monotonic from the straight bar up (no cancellation at small H/R)
    k = winkler_factor(np.geomspace(1e-5, 0.5, 200), np.ones(200))
    assert np.all(np.diff(k) > 0)
    slope = (k - 1) / np.geomspace(1e-5, 0.5, 200)
    assert slope[0] == pytest.approx(1 / 3, rel=1e-4)
    assert np.all((slope > 1 / 3 - 1e-5) & (slope < 0.40))
    rn = 0.6 / math.log(1.3 / 0.7)
    want = (rn - 0.7) * 0.6 / (6 * (1 - rn) * 0.7)
    assert winkler_factor(np.array([-0.3]), np.array([2.0]))[0] == pytest.approx(want,
                                                                                 rel=1e-12)
    assert want == pytest.approx(1.2506, abs=1e-4)
