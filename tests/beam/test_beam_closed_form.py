"""The beam solver against closed-form solutions, formulas written in the assertions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inwheel.beam import solve_spring

E, B, H, L = 3100.0, 10.0, 2.0, 100.0
A = B * H
I = B * H**3 / 12.0
EI = E * I


def straight(n: int, length: float = L) -> np.ndarray:
    return np.stack([np.linspace(0.0, length, n + 1), np.zeros(n + 1)], axis=1)


def test_cantilever_tip_load_small_deflection() -> None:
    P = 1e-4  # N: linear range
    tip = solve_spring(straight(20), E * A, EI, None, (0.0, -P, 0.0)).displacements[-1]
    assert tip[1] == pytest.approx(-P * L**3 / (3 * EI), rel=1e-6)
    assert tip[2] == pytest.approx(-P * L**2 / (2 * EI), rel=1e-6)


def test_cantilever_timoshenko_shear_term() -> None:
    # a stubby beam (L/H = 5) where shear is ~5 % of the deflection
    length, h = 10.0, 2.0
    a, i = B * h, B * h**3 / 12.0
    nu = 0.35
    G = E / (2 * (1 + nu))
    kGA = 5.0 / 6.0 * G * a
    P = 1e-4
    tip = solve_spring(straight(10, length), E * a, E * i, kGA, (0.0, -P, 0.0)).displacements[-1]
    assert tip[1] == pytest.approx(-(P * length**3 / (3 * E * i) + P * length / kGA), rel=1e-6)


def test_tip_load_elastica() -> None:
    # PL²/EI = 1: tip deflection 0.30172 L down, 0.05643 L in (Bisshopp & Drucker 1945)
    P = EI / L**2
    tip = solve_spring(straight(80), 1e3 * E * A, EI, None, (0.0, -P, 0.0),
                       n_steps=4).displacements[-1]
    assert -tip[1] / L == pytest.approx(0.30172, abs=2e-5)
    assert -tip[0] / L == pytest.approx(0.05643, abs=2e-5)


@pytest.mark.parametrize("turns", [0.5, 1.0])
def test_end_moment_rolls_beam_into_circle(turns: float) -> None:
    # ML/EI = 2π·turns: the beam bends into a circle of radius R = EI/M
    n = 40
    M = 2 * math.pi * turns * EI / L
    res = solve_spring(straight(n), E * A, EI, None, (0.0, 0.0, M), n_steps=8)
    tip = res.displacements[-1]
    R, theta = EI / M, M * L / EI
    x_tip, y_tip = L + tip[0], tip[1]
    assert tip[2] == pytest.approx(theta, rel=1e-9)
    # continuum circle, to the O(h²) error of chords inscribed in it (≈ θ_e²/24 relative;
    # bounded here by twice that)
    tol = 2 * (theta / n) ** 2 / 24 * 2 * R + 1e-9 * L
    assert x_tip == pytest.approx(R * math.sin(theta), abs=tol)
    assert y_tip == pytest.approx(R * (1 - math.cos(theta)), abs=tol)
    # and exactly (to round-off) the polygon of n chords of length L/n turning θ/n each
    Rp = (L / n) / (2 * math.sin(theta / (2 * n)))
    assert y_tip == pytest.approx(Rp * (1 - math.cos(theta)), abs=1e-9 * L)
    assert x_tip == pytest.approx(Rp * math.sin(theta), abs=1e-9 * L)


def test_euler_buckling_of_a_cantilever_column() -> None:
    # clamped-free column: P_cr = π²EI/(4L²); the lateral tangent at the tip turns singular
    Pcr = math.pi**2 * EI / (4 * L**2)

    def lateral_det(P: float) -> float:
        k = solve_spring(straight(40), E * A, EI, None, (-P, 0.0, 0.0)).tip_stiffness
        return float(np.linalg.det(k[1:, 1:]))

    assert lateral_det(0.99 * Pcr) > 0
    assert lateral_det(1.01 * Pcr) < 0
    lo, hi = 0.9 * Pcr, 1.1 * Pcr
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if lateral_det(mid) > 0 else (lo, mid)
    assert 0.5 * (lo + hi) == pytest.approx(Pcr, rel=1e-3)


def test_fine_mesh_curved_cantilever_converges_to_castigliano() -> None:
    # quarter circle clamped at (R, 0), tip load P along y at (0, R): δ_y = πPR³/(4EI)
    # (bending only; axial adds ~ I/(A R²) = 1e-4 relative). 600 elements: round-off must
    # not stall Newton on short elements.
    R, n, P = 50.0, 600, 0.01
    th = np.linspace(0.0, math.pi / 2, n + 1)
    pts = np.stack([R * np.cos(th), R * np.sin(th)], axis=1)
    tip = solve_spring(pts, E * A, EI, None, (0.0, -P, 0.0)).displacements[-1]
    assert -tip[1] == pytest.approx(math.pi * P * R**3 / (4 * EI), rel=1e-3)
