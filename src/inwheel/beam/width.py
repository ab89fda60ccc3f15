"""The real width of a spring: the bending stiffness of a curved strip of width B.

A spring of width B (along the wheel axis z), height H and local initial radius R is a short
cylindrical shell of axial length B; in-plane bending is the shell's hoop bending. The
section's Poisson (anticlastic) curvature needs a radial deflection w(z) ∝ z², and the hoop
curvature 1/R turns it into hoop strain w/R: the shell's membrane resists it. With
``D = E H³ / (12 (1 − ν²))`` the radial equilibrium of the strip, independent of s
(shallow-shell / Ashwell 1950 reading), is

    D w'''' + (E H / R²) w = 0,   β⁴ = 3 (1 − ν²) / (R² H²),

with free edges z = ±B/2: M_z = D (w'' + ν κ) = 0 and Q_z = 0 (κ the hoop curvature
change). The moment per unit width is M_s = D (κ + ν w''), so the section's moment is
M = D B κ (1 − ν² g) with

    g(λ) = (p² + q²) / (2 λ (q F₁ − p F₂)),   λ = β B / 2,
    F₁ = cosh λ cos λ, F₂ = sinh λ sin λ, p = F₁', q = F₂',

g → 1 as λ → 0 (a narrow or straight strip bends freely: EI = E B H³/12) and g → 1/λ as
λ → ∞ (a wide ring: plane strain, EI/(1 − ν²), but for an edge zone of width ~1/β).
Hence

    EI_eff / EI = (1 − ν² g(βB/2)) / (1 − ν²).

Near a clamp (the end section held through the width: the 3D model's clamped face, or the
body of a one-piece wheel) the anticlastic curvature is prevented as well: the section
is in plane strain there, and the restraint decays along the spring over a length set by
the width. The beam model takes it as g_eff(s) = g · (1 − exp(−d / ℓ)), d the arc distance
to the nearest joint end. ℓ is the decay length of the slowest symmetric edge solution of a
flat plate strip with free edges, w = e^{−γ s} (A cos γz + C γz sin γz): the free-edge
conditions M_z = 0, V_z = 0 at z = ±B/2 give (3 + ν) sin 2μ = 2 (1 − ν) μ, μ = γB/2, whose
real root is μ₁ = 1.3052 for ν = 0.35, so ℓ = B / (2 μ₁) = 0.383 B (:func:`clamp_decay`;
docs/analysis.md, *The real width*).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

FloatArray = NDArray[np.float64]

_ASYMPTOTIC = 20.0  # above this λ, g = 1/λ to double precision (the terms are e^{-2λ})


def anticlastic_g(lam: ArrayLike) -> FloatArray:
    """g(λ) of the module doc, λ = βB/2 ≥ 0: the share of the free anticlastic curvature a
    curved strip keeps (1 for λ → 0, 1/λ for λ → ∞)."""
    x = np.asarray(lam, dtype=float)
    out = np.ones_like(x)
    small = x < 1e-3
    # series: g = 1 − λ⁴ (2/45)·... is below 1e-13 here; 1 is exact to double precision
    mid = (~small) & (x < _ASYMPTOTIC)
    big = x >= _ASYMPTOTIC
    if np.any(mid):
        y = x[mid]
        # everything scaled by e^{-λ} (each factor is O(e^λ))
        em = np.exp(-2.0 * y)
        ch = 0.5 * (1.0 + em)   # cosh λ · e^{-λ}
        sh = 0.5 * (1.0 - em)   # sinh λ · e^{-λ}
        c, s = np.cos(y), np.sin(y)
        f1, f2 = ch * c, sh * s
        p = sh * c - ch * s      # (cosh λ cos λ)' · e^{-λ}
        q = ch * s + sh * c      # (sinh λ sin λ)' · e^{-λ}
        out[mid] = (p * p + q * q) / (2.0 * y * (q * f1 - p * f2))
    if np.any(big):
        out[big] = 1.0 / x[big]
    return out


@lru_cache(maxsize=64)
def clamp_decay(nu: float) -> float:
    """ℓ / B, the clamp restraint's decay length in widths: 1/(2 μ₁), μ₁ the real root in
    (π/4, π/2) of (3 + ν) sin 2μ = 2 (1 − ν) μ (module doc); 0.3831 for ν = 0.35."""
    if not -1.0 < nu < 0.5:
        raise ValueError(f"Poisson's ratio {nu} outside (-1, 0.5)")

    def f(m: float) -> float:
        return (3.0 + nu) * math.sin(2.0 * m) - 2.0 * (1.0 - nu) * m

    # f(π/4) = 3 + ν − (1 − ν) π/2 > 0 and f(π/2) = −(1 − ν) π < 0 for ν in (−1, 0.5)
    return 0.5 / brentq(f, 0.25 * math.pi, 0.5 * math.pi, xtol=1e-14)


def plate_lambda(curvature: ArrayLike, width: float, height: ArrayLike, nu: float
                 ) -> FloatArray:
    """λ = βB/2 with β⁴ = 3 (1 − ν²) κ² / H² (κ = 1/R, mm⁻¹; B, H in mm)."""
    k = np.abs(np.asarray(curvature, dtype=float))
    h = np.asarray(height, dtype=float)
    beta = (3.0 * (1.0 - nu * nu)) ** 0.25 * np.sqrt(k / h)
    return 0.5 * beta * width


def plate_factor(curvature: ArrayLike, width: float, height: ArrayLike, nu: float,
                 clamp_distance: ArrayLike | None = None) -> FloatArray:
    """EI_eff / EI of a curved strip (module doc), in [1, 1/(1 − ν²)]. ``clamp_distance``
    (mm): arc distance to the nearest joint end, for the clamp's restraint (None: none)."""
    g = anticlastic_g(plate_lambda(curvature, width, height, nu))
    if clamp_distance is not None:
        d = np.asarray(clamp_distance, dtype=float)
        g = g * (1.0 - np.exp(-d / (clamp_decay(nu) * width)))
    return (1.0 - nu * nu * g) / (1.0 - nu * nu)
