"""A whole wheel against closed forms: N straight radial springs (PHI = 0, straight chord from
R_H to R_R, both joints fixed and clamped at the keypoints, constant section), N ≥ 3.

Each spring is a straight Timoshenko beam of length L = R_R − R_H clamped at the rim and at
the hub, with EA, EI = E·B·H³/12 and Φ = 12 EI / (κ G A L²), κ = 5/6, G = E / (2 (1 + ν))
(``mesh.shear = true``). Its end stiffness (transverse v, rotation θ at the hub end, rim end
fixed), from the Timoshenko beam stiffness matrix:

    F = EI / (L³ (1 + Φ)) · (12 v + 6 L θ)
    M = EI / (L³ (1 + Φ)) · (6 L v + (4 + Φ) L² θ)

plus the axial force EA/L · (axial displacement).

- Hub translation δ along the load (hub locked, θ = 0): a spring at angle θ_k to the load takes
  δ cos θ_k along its axis and δ sin θ_k across it; summed over N ≥ 3 equally spaced springs
  (Σ cos² = Σ sin² = N/2, Σ sin cos = 0) the wheel is isotropic:
      K = (N/2) (EA/L + 12 EI / (L³ (1 + Φ))).
  Fibre stress of spring k at its clamps: |N|/A + |M|·6/(B H²) with N = EA/L · δ cos θ_k and
  the guided-beam end moment M = 6 EI δ sin θ_k / (L² (1 + Φ)):
      σ_k = (E δ / L) (|cos θ_k| + 3 H |sin θ_k| / (L (1 + Φ))),   δ = F / K.
- Hub free: translation and rotation decouple (Σ over the springs of the coupling terms,
  ∝ Σ sin θ_k or Σ cos θ_k, vanishes), so K is the same and the hub does not turn.
- Hub turned by ψ (translation free, which by symmetry stays zero): each spring's hub end
  (at radius R_H) moves R_H ψ sideways and turns by ψ; the moment about the hub centre is
  M + R_H F per spring:
      K_t = N EI / (L³ (1 + Φ)) (12 R_H² + 12 R_H L + (4 + Φ) L²).

The closed forms are linear theory; the solver is geometrically nonlinear. Its results are
extrapolated to zero load from two loads q and 2q (Richardson): for a quantity f(q) = f₀ (1 +
a qᵖ + O(qᵖ⁺¹)), f₀ = (2ᵖ f(q) − f(2q)) / (2ᵖ − 1) + O(qᵖ⁺¹). For the hub force the leading
nonlinearity is linear in the load (p = 1: a force and its opposite are not mirror images of an
odd pattern, and the springs' axial forces change their bending at first order; for N = 3 K
itself has a first-order term, Σ cos θ_k sin² θ_k ≠ 0, largest with a spring along the load).
For the hub turn it is quadratic (p = 2: ccw and cw are mirror images). At q = 1 N and
ψ = 0.01° the raw deviations are ≤ 1e-5 (stress), 2e-6 (K, N = 3), 5e-6 (K_t: the stretched
springs stiffen, 4.8 % at 1°); after extrapolation the remainder is O(q²) ~ 1e-10 plus the
solver's residual tolerance (1e-9 relative): the tolerance is 1e-8.

Mesh: 4 elements per spring. Each element's (Φ-consistent) Timoshenko stiffness is exact for
end loads on a straight uniform beam, so the assembled spring is exact for any element count;
the test also runs 2 and 16 for one case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from inwheel.design import Design, design_from_dict
from inwheel.response import WheelResponse
from inwheel.solvers import analyze
from inwheel.solvers.beam import prepare

E, NU, B = 3100.0, 0.35, 40.0
KAPPA = 5.0 / 6.0
F_LOAD = 1.0  # N: δ/L ~ 2e-6, the linear regime
PSI_DEG = 0.01  # torsion angle (deg), ψ R_H / L ~ 6e-5
TOL = 1e-8  # after zero-load extrapolation (see the module docstring)


@dataclass(frozen=True)
class Radial:
    n: int
    hub_radius: float
    rim_radius: float
    height: float

    @property
    def L(self) -> float:
        return self.rim_radius - self.hub_radius

    @property
    def A(self) -> float:
        return B * self.height

    @property
    def I(self) -> float:  # noqa: E743 (the usual symbol)
        return B * self.height**3 / 12.0

    @property
    def Phi(self) -> float:
        G = E / (2.0 * (1.0 + NU))
        return 12.0 * E * self.I / (KAPPA * G * self.A * self.L**2)


CASES = [Radial(3, 22.0, 90.0, 2.8), Radial(5, 22.0, 90.0, 2.8),
         Radial(8, 30.0, 60.0, 5.0)]  # the last a stubby spring: Φ = 0.09


def radial_design(c: Radial, hub_rotation: str, load: float, elements: int = 4,
                  angles: int = 3) -> Design:
    raw: dict[str, Any] = {
        "name": f"radial{c.n}",
        "wheel": {"hub_radius": c.hub_radius, "rim_radius": c.rim_radius, "width": B,
                  "n_spokes": c.n},  # body radii default to the keypoint radii
        # radial ends (slopes 0) and the dominating point on the chord (M_V = 0): straight
        "spoke": {"phi": 0.0, "length_fraction": 0.5, "offset": 0.0, "slope_rim": 0.0,
                  "slope_hub": 0.0,
                  "heights": {"rim": c.height, "mid": c.height, "hub": c.height}},
        "joints": {"hub": "fixed", "rim": "fixed", "clamp": "keypoint"},
        "material": {"E": E, "nu": NU},
        "load": {"type": "force", "value": load, "direction": -90.0, "angles": angles,
                 "hub_rotation": hub_rotation},
        # the closed forms are plane-stress straight beams clamped at the keypoints
        "mesh": {"elements": elements, "shear": True, "width": "plane", "curved_stress": False},
    }
    return design_from_dict(raw)


def assert_straight_radial(d: Design, c: Radial) -> None:
    """The centreline (and the beam nodes) lie on the chord from R_H to R_R on +x, the clamps at
    the keypoints."""
    p = prepare(d)
    sp = p.geometry.spoke
    line = sp.centerline(2001)
    assert np.abs(line[:, 1]).max() < 1e-9
    assert line[:, 0].min() >= c.hub_radius - 1e-9 and line[:, 0].max() <= c.rim_radius + 1e-9
    assert np.abs(p.model.X0[:, 1]).max() < 1e-9
    assert sp.length == pytest.approx(c.L, rel=1e-12)
    assert sp.s_rim == 0.0 and sp.s_hub == pytest.approx(c.L, rel=1e-12)


def extrapolate(f1: Any, f2: Any, p: int) -> Any:
    """Zero-load limit from f(q) and f(2q) for a leading nonlinearity of order qᵖ."""
    return (2**p * np.asarray(f1) - np.asarray(f2)) / (2**p - 1)


def closed_form_K(c: Radial) -> float:
    return c.n / 2 * (E * c.A / c.L + 12 * E * c.I / (c.L**3 * (1 + c.Phi)))


def closed_form_peak_stress(c: Radial, r: WheelResponse, load: float) -> np.ndarray:
    """σ per load angle: the most loaded spring's σ_k = (Eδ/L)(|cos θ_k| + 3H|sin θ_k|/(L(1+Φ)))."""
    delta = load / closed_form_K(c)
    out = []
    for off in r.angles_deg:
        theta = 2 * np.pi * np.arange(c.n) / c.n - math.radians(r.load_direction_deg + off)
        out.append(np.max(E * delta / c.L * (np.abs(np.cos(theta)) + 3 * c.height
                                             * np.abs(np.sin(theta)) / (c.L * (1 + c.Phi)))))
    return np.array(out)


def closed_form_Kt(c: Radial) -> float:
    return (c.n * E * c.I / (c.L**3 * (1 + c.Phi))
            * (12 * c.hub_radius**2 + 12 * c.hub_radius * c.L + (4 + c.Phi) * c.L**2))


def responses(c: Radial, hub_rotation: str, elements: int = 4
              ) -> tuple[WheelResponse, WheelResponse]:
    d1 = radial_design(c, hub_rotation, F_LOAD, elements)
    d2 = radial_design(c, hub_rotation, 2 * F_LOAD, elements)
    assert_straight_radial(d1, c)
    return (analyze(d1, curve=False, torsion_angle_deg=PSI_DEG),
            analyze(d2, curve=False, torsion_angle_deg=2 * PSI_DEG))


@pytest.mark.parametrize("hub_rotation", ["locked", "free"])
@pytest.mark.parametrize("c", CASES, ids=lambda c: f"N{c.n}")
def test_radial_wheel_stiffness_and_peak_stress(c: Radial, hub_rotation: str) -> None:
    r1, r2 = responses(c, hub_rotation)
    # K at every load angle (the wheel is isotropic)
    K0 = extrapolate(r1.stiffness_N_per_mm, r2.stiffness_N_per_mm, 1)
    K_cf = c.n / 2 * (E * c.A / c.L + 12 * E * c.I / (c.L**3 * (1 + c.Phi)))
    assert np.abs(K0 / K_cf - 1).max() < TOL
    # the hub moves along the load only
    cross = extrapolate(r1.cross_travel_mm / r1.travel_mm, r2.cross_travel_mm / r2.travel_mm, 1)
    assert np.abs(cross).max() < TOL
    # peak fibre stress per load angle (per unit load, extrapolated), and the overall peak
    s0 = extrapolate(r1.max_stress_by_angle_MPa / F_LOAD,
                     r2.max_stress_by_angle_MPa / (2 * F_LOAD), 1)
    s_cf = closed_form_peak_stress(c, r1, 1.0)
    assert np.abs(s0 / s_cf - 1).max() < TOL
    assert r1.max_stress_MPa == pytest.approx(r1.max_stress_by_angle_MPa.max(), rel=1e-15)
    if hub_rotation == "free":
        # decoupled: the free hub does not turn. Any coupling is of higher order in the load:
        # bounded by (δ/L)² rad (4e-12 for N = 3 at 1 N; measured ~1e-14)
        delta = F_LOAD / K_cf
        assert np.abs(np.radians(r1.hub_rotation_deg)).max() < (delta / c.L) ** 2
    else:
        assert np.all(r1.hub_rotation_deg == 0.0)


@pytest.mark.parametrize("c", CASES, ids=lambda c: f"N{c.n}")
def test_radial_wheel_torsional_stiffness(c: Radial) -> None:
    r1, r2 = responses(c, "locked")
    ccw1, cw1 = r1.torsional_stiffness_ccw_N_mm_per_rad, r1.torsional_stiffness_cw_N_mm_per_rad
    ccw2, cw2 = r2.torsional_stiffness_ccw_N_mm_per_rad, r2.torsional_stiffness_cw_N_mm_per_rad
    assert ccw1 is not None and cw1 is not None
    assert ccw2 is not None and cw2 is not None
    Kt_cf = (c.n * E * c.I / (c.L**3 * (1 + c.Phi))
             * (12 * c.hub_radius**2 + 12 * c.hub_radius * c.L + (4 + c.Phi) * c.L**2))
    for k1, k2 in ((ccw1, ccw2), (cw1, cw2)):
        assert float(extrapolate(k1, k2, 2)) / Kt_cf - 1 == pytest.approx(0.0, abs=TOL)
    # mirror images
    assert ccw1 == pytest.approx(cw1, rel=1e-12)


@pytest.mark.parametrize("elements", [2, 16])
def test_straight_timoshenko_spring_is_exact_for_any_element_count(elements: int) -> None:
    c = CASES[-1]
    r1, r2 = responses(c, "locked", elements)
    assert r1.elements_per_spring == elements
    K0 = extrapolate(r1.stiffness_N_per_mm, r2.stiffness_N_per_mm, 1)
    assert np.abs(K0 / closed_form_K(c) - 1).max() < TOL
    ccw1, ccw2 = r1.torsional_stiffness_ccw_N_mm_per_rad, r2.torsional_stiffness_ccw_N_mm_per_rad
    assert ccw1 is not None and ccw2 is not None
    Kt0 = extrapolate(ccw1, ccw2, 2)
    assert float(Kt0) / closed_form_Kt(c) - 1 == pytest.approx(0.0, abs=TOL)
