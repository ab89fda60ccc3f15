"""The planar ride model against closed forms: a linear quarter vehicle's steady response to
a sine road (transmissibility), the energy balance of an undamped run over a curb, and the
circle-vs-polyline contact at a curb's corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inwheel.ride.model import Body, Hand, Model, Wheel, simulate
from inwheel.ride.roads import Contact, sine, step
from inwheel.ride.wheel_force import LinearWheelForce

MS, MU = 40.0, 2.0          # kg: sprung (body) and unsprung (rim) masses
K, C = 4.0e4, 400.0         # N/m, N·s/m: the wheel's spring and damper
KT, CT = 2.0e5, 60.0        # N/m, N·s/m: the tread


def linear_quarter(road, speed: float) -> Model:  # type: ignore[no-untyped-def]
    w = Wheel("w", (0.0, 0.0), 1, 0.1, lambda d: KT * 1e-3 * d if d > 0 else 0.0, CT,
              LinearWheelForce(K * 1e-3), C, MU, 0.0,
              lambda d: 0.5 * KT * 1e-3 * max(d, 0.0) ** 2 * 1e-3)
    return Model(Body(MS, 1.0, (0.0, 0.3), (0.0, 0.3)), [w], None, road, speed,
                 vertical=True, pointwise=True)


def closed_form(omega: float) -> complex:
    """Y_body / Z_road of the two-mass quarter car (complex amplitude)."""
    s = 1j * omega
    a = np.array([[MS * s**2 + C * s + K, -(C * s + K)],
                  [-(C * s + K), MU * s**2 + (C + CT) * s + K + KT]], dtype=complex)
    return complex(np.linalg.solve(a, np.array([0.0, KT + CT * s]))[0])


def amplitude(t: np.ndarray, y: np.ndarray, omega: float) -> complex:
    """Complex amplitude at ω by least squares on a + b cos ωt + c sin ωt."""
    a = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    c = np.linalg.lstsq(a, y, rcond=None)[0]
    return complex(c[1], -c[2])


@pytest.mark.parametrize("f_hz", [1.2, 4.0, 9.0])
def test_linear_quarter_vehicle_transmissibility(f_hz: float) -> None:
    # road z = A sin(2π x/λ) met at speed v: f = v/λ; after the transients (ζ ≈ 0.16 on the
    # body mode: e^-10 after 2 s) the body's motion matches the closed form to 0.5 % in
    # amplitude and 0.5° in phase (measured: 1e-8 and 1e-5°, the integrator's tolerance)
    amp, speed = 0.002, 1.0
    lam = speed / f_hz
    x0 = 0.05
    length = 200.0 * lam
    m = linear_quarter(sine(amp, lam, length, x0), speed)
    h = simulate(m, 3.5, sample_hz=400.0, max_step=1e-3, rtol=1e-8, atol=1e-12)
    om = 2 * math.pi * f_hz
    sel = h.t_s > 2.0
    got = amplitude(h.t_s[sel], h.y_m[sel], om)
    # the road under the wheel: z(t) = A sin(ω t − ω x0/v) for the rim at x = v t
    zt = amp * np.exp(-1j * om * x0 / speed) / 1j  # complex amplitude of A sin(ωt − φ)
    want = closed_form(om) * zt
    assert abs(got) == pytest.approx(abs(want), rel=5e-3)
    assert math.degrees(abs(np.angle(got / want))) < 0.5


def test_energy_balance_of_an_undamped_run_over_a_curb() -> None:
    # a planar body on two undamped linear wheels and a hand spring, coasting off a 30 mm
    # curb with a nonlinear (Hertz-like) tread law, both axles leaving the road and landing:
    # T + V stays within 1e-6 of the kinetic energy (measured 1.2e-7 at rtol 1e-8; the
    # integrator's tolerance)
    def law(d: float) -> float:
        return 300.0 * d**1.5 if d > 0 else 0.0

    def energy(d: float) -> float:
        return 300.0 * d**2.5 / 2.5 * 1e-3 if d > 0 else 0.0

    wheels = [Wheel(n, (x, 0.0), 2, 0.1, law, 0.0, LinearWheelForce(30.0), 0.0, 0.3, 0.1,
                    energy) for n, x in (("rear", 0.0), ("front", 0.6))]
    hand = Hand((-0.6, 0.9), 0.0, 0.0, 2000.0, 0.0)
    m = Model(Body(40.0, 2.5, (0.25, 0.4), (0.25, 0.4)), wheels, hand,
              step(-0.03, 0.9), 1.2)
    h = simulate(m, 1.0, sample_hz=250.0, max_step=2e-3, rtol=1e-8, atol=1e-11,
                 energy=True)
    assert h.energy_J is not None
    ke = 0.5 * 40.8 * 1.2**2
    assert np.any(~h.in_contact)  # it did leave the road: the test covers the impacts
    assert float(np.max(np.abs(h.energy_J - h.energy_J[0]))) < 1e-6 * ke


def test_circle_on_a_curb_corner() -> None:
    road = step(0.05, 1.0)
    c = Contact(road)
    r = 0.1
    # centre above the lower road, behind the corner: touches the ground and the corner
    xc = 1.0 - math.sqrt(r**2 - (r - 0.05 - 0.001) ** 2) + 0.002
    got = c.contacts(xc, r - 0.001, r)
    assert len(got) == 2
    ground = [g for g in got if abs(g[2] - 1.0) < 1e-12]
    assert ground and ground[0][0] == pytest.approx(0.001)
    corner = [g for g in got if g is not ground[0]][0]
    d = math.hypot(xc - 1.0, r - 0.001 - 0.05)
    assert corner[0] == pytest.approx(r - d)
    assert corner[1] == pytest.approx((xc - 1.0) / d)  # normal from the corner to the centre
    # on the upper road just past the corner: the segment, not the vertex as well
    got = c.contacts(1.05, 0.05 + r - 0.002, r)
    assert len(got) == 1 and got[0][0] == pytest.approx(0.002)
    # exactly over the corner: one contact (the vertex is not counted twice)
    got = c.contacts(1.0, 0.05 + r - 0.002, r)
    assert len(got) == 1


def test_roads_parse_and_place() -> None:
    from inwheel.errors import InputError
    from inwheel.ride.roads import parse_road

    r = parse_road("curb:0.05", 1.0)
    assert r.height_m(0.99) == 0.0 and r.height_m(1.01) == pytest.approx(0.05)
    assert parse_road("drop:0.05", 1.0).height_m(1.01) == pytest.approx(-0.05)
    b = parse_road("bump:0.02,0.4", 1.0)
    assert b.height_m(1.2) == pytest.approx(0.02) and b.features_end_m == pytest.approx(1.4)
    j = parse_road("joints:0.005,0.01,1.5,4", 1.0)
    assert j.height_m(1.005) == pytest.approx(-0.005) and j.height_m(1.02) == 0.0
    assert j.height_m(1.0 + 4.5 + 0.005) == pytest.approx(-0.005)
    a = parse_road("iso8608:A,30,2", 0.5)
    c = parse_road("iso8608:C,30,2", 0.5)
    # same seed: class C is class A scaled by √(256/16) = 4
    assert np.std(c.y_m) == pytest.approx(4.0 * np.std(a.y_m), rel=1e-9)
    for bad in ("curb:0", "bump:0.1,-1", "joints:1,2,1,3", "iso8608:C,0.5"):
        with pytest.raises(InputError):
            parse_road(bad, 0.0)
