"""The wheel as a force element: the tabulated hub–rim force against direct beam solves,
and the masses from the geometry."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from inwheel.design import load_design
from inwheel.ride.wheel_force import (
    CompliantWheelForce,
    WheelTable,
    interpolation_error,
    tabulate,
    wheel_masses,
)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fixed() -> tuple[object, WheelTable]:
    d = load_design(ROOT / "examples/handtruck_fixed.toml")
    return d, tabulate(d, n_r=24, n_theta=6, cache=False)  # the vehicles' default grid


def test_table_spans_the_gap_and_starts_at_the_small_load_stiffness(fixed) -> None:  # type: ignore[no-untyped-def]
    d, t = fixed
    assert t.r_max_mm == pytest.approx(d.wheel.rim_body - d.wheel.hub_body)  # the free gap
    assert not t.notes
    # the first contact in the deformed wheel (the requirements work): a spring reaches the
    # rim body well inside the gap
    assert t.contact_mm is not None and 5.0 < t.contact_mm < 0.5 * t.r_max_mm
    assert "rim body" in t.contact_what
    # r = 0 row: the small-displacement stiffness, isotropic for N ≥ 3 springs
    assert max(t.q_radial_N_per_mm[0]) - min(t.q_radial_N_per_mm[0]) < 1e-6
    w = CompliantWheelForce(t)
    fx, fy = w.force_N(0.0, -1e-3)
    assert -fy / 1e-3 == pytest.approx(t.stiffness_N_per_mm, rel=1e-6)


def test_interpolation_error_against_direct_solves(fixed) -> None:  # type: ignore[no-untyped-def]
    # measured on this grid (24 radii, denser near 0, × 6 angles over a pitch) at 30 random
    # points: in the ride's range (r ≤ 0.3 r_max, 20 mm: stresses to about 80 MPa) the force
    # to 8e-7, the stress to 0.8 %; over the whole gap (to 63 mm, where the springs reach
    # 1 GPa) 0.3 % and 1.1 %
    d, t = fixed
    near = interpolation_error(d, t, points=5, seed=1, span=0.3)
    assert near["force_rel"] < 1e-5
    assert near["stress_rel"] < 0.01
    far = interpolation_error(d, t, points=5, seed=2, span=0.95)
    assert far["force_rel"] < 0.005
    assert far["stress_rel"] < 0.015


def test_force_is_periodic_over_a_pitch(fixed) -> None:  # type: ignore[no-untyped-def]
    _, t = fixed
    w = CompliantWheelForce(t)
    r, th = 7.0, 0.3
    pitch = 2 * math.pi / 7
    a = w.force_N(r * math.cos(th), r * math.sin(th))
    b = w.force_N(r * math.cos(th + pitch), r * math.sin(th + pitch))
    # the same force turned by one pitch
    c, s = math.cos(pitch), math.sin(pitch)
    assert b[0] == pytest.approx(c * a[0] - s * a[1], rel=1e-9, abs=1e-9)
    assert b[1] == pytest.approx(s * a[0] + c * a[1], rel=1e-9, abs=1e-9)


def test_masses_from_geometry() -> None:
    d = load_design(ROOT / "examples/handtruck_fixed.toml")
    m = wheel_masses(d, 96.0, 6.0)
    rho, b = 1420.0, 0.040
    ring = math.pi * (0.096**2 - 0.090**2) * b * rho  # the rim ring, no tread
    hub = math.pi * 0.0235**2 * b * rho
    assert m.rim_kg == pytest.approx(ring + 0.5 * m.springs_kg)
    assert m.hub_kg == pytest.approx(hub + 0.5 * m.springs_kg)
    # seven springs of the flexible length, between the thinnest (1.8 mm) and the thickest
    # (2.8 mm) section
    from inwheel import analyze

    length = analyze(d, curve=False, torsion=False).flexible_length_mm * 1e-3
    assert 7 * rho * b * length * 1.8e-3 < m.springs_kg < 7 * rho * b * length * 2.8e-3
