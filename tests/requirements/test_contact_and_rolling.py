"""Contact geometry against closed forms, and the rolling history's symmetry against direct
solves."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from inwheel.design import load_design
from inwheel.requirements.contact import polyline_clearance
from inwheel.requirements.probe import Probe

ROOT = Path(__file__).resolve().parents[2]


def strip(y: float, n: int = 41, x0: float = 0.0, x1: float = 50.0) -> np.ndarray:
    x = np.linspace(x0, x1, n)
    return np.stack([x, np.full(n, y)], axis=1)


@pytest.mark.parametrize("d, h1, h2", [(5.0, 2.0, 3.0), (2.5, 2.0, 3.0), (1.0, 2.0, 3.0)])
def test_parallel_strips(d: float, h1: float, h2: float) -> None:
    # two parallel straight strips d apart: the clearance is d − (h1 + h2)/2 everywhere over
    # the overlap (negative = overlapping sections), from either side
    a, b = strip(0.0), strip(d, n=17, x0=-10.0, x1=60.0)
    c = polyline_clearance(a, np.full(len(a), h1), b, np.full(len(b), h2))
    exact = d - 0.5 * (h1 + h2)
    reach = 0.5 * (h1 + h2) + 0.5 * 70.0 / 16  # half heights + half the longest segment
    if d < reach:  # points that could touch: exact
        assert np.allclose(c, exact, atol=1e-12)
    else:  # far points: a positive lower bound (all a contact check needs)
        assert np.all(c > 0) and np.all(c <= exact + 1e-12)


def test_strips_closing_touch_at_computable_travel() -> None:
    # one strip moved toward the other by u: they touch at u = g0 − (h1 + h2)/2, the second
    # strip tapered (height interpolated along its segments)
    g0, h1 = 6.0, 1.0
    a = strip(0.0, n=11, x0=20.0, x1=30.0)
    hb = np.linspace(2.0, 4.0, 51)  # along x from 0 to 50: 2.0 + x/25
    us = np.linspace(0.0, 5.0, 5001)
    first = None
    for u in us:
        b = strip(g0 - u, n=51)
        if polyline_clearance(a, np.full(len(a), h1), b, hb).min() <= 0:
            first = u
            break
    # the thickest part over the first strip is at x = 30: h = 3.2
    expect = g0 - 0.5 * (h1 + 3.2)
    assert first is not None and abs(first - expect) <= (us[1] - us[0]) + 1e-12


def test_rolling_history_by_symmetry_equals_direct_solves() -> None:
    # spring 0 with the load at θ + k·pitch is spring (−k mod N) at θ: what rolling_fatigue
    # assembles, checked against solving spring 0 directly at those angles
    d = load_design(ROOT / "examples" / "handtruck_revolute.toml").with_mesh(elements=20)
    p = Probe(d)
    n = d.wheel.n_spokes
    pitch = 360.0 / n
    theta = 0.3 * pitch
    base = p.at_force(1113.0, theta)
    for k in (1, 3, 5):
        direct = p.at_force(1113.0, theta + k * pitch)
        assert np.allclose(direct.fibre_MPa[0], base.fibre_MPa[(-k) % n],
                           atol=1e-7 * base.peak_MPa)
    assert math.isfinite(base.peak_MPa)


def test_first_contact_does_not_move_with_the_mesh() -> None:
    # the joint zone ends where the section is clear of the body by half its height,
    # interpolated between nodes: the first contact converges with the mesh (measured on the
    # revolute wheel at 12.9°: 13.874, 13.852, 13.848, 13.848 mm at 40, 80, 150, 300 elements)
    from inwheel.requirements.contact import first_contact

    t = []
    for el in (40, 80):
        d = load_design(ROOT / "examples" / "handtruck_revolute.toml").with_mesh(elements=el)
        c = first_contact(Probe(d), 180.0 / 7, 89.0)
        assert c.travel_mm is not None
        t.append(c.travel_mm)
    assert t[0] == pytest.approx(t[1], rel=5e-3)


def test_pruned_clearance_equals_the_dense_one() -> None:
    # the compiled, pruned search (bounding circles of segment chunks) against the dense
    # point × segment computation, on random polylines of 2-200 points
    rng = np.random.default_rng(7)
    for _ in range(100):
        m, k = int(rng.integers(2, 200)), int(rng.integers(2, 200))
        P = np.cumsum(rng.normal(size=(m, 2)), axis=0)
        Q = np.cumsum(rng.normal(size=(k, 2)), axis=0) + 3.0 * rng.normal(size=2)
        hp, hq = 2.0 * rng.random(m), 2.0 * rng.random(k)
        A, AB = Q[:-1], Q[1:] - Q[:-1]
        t = np.clip(np.einsum("mkj,kj->mk", P[:, None, :] - A[None], AB)
                    / np.einsum("ij,ij->i", AB, AB), 0.0, 1.0)
        dist = np.linalg.norm(P[:, None, :] - (A[None] + t[..., None] * AB[None]), axis=-1)
        h = hq[:-1][None] + t * (hq[1:] - hq[:-1])[None]
        dense = np.min(dist - 0.5 * (hp[:, None] + h), axis=1)
        assert np.allclose(polyline_clearance(P, hp, Q, hq), dense, rtol=0, atol=1e-12)
