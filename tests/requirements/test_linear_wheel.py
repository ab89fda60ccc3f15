"""Each beam-model kind on a linear spring wheel with a closed form: N = 5 straight radial
springs, K = (N/2)(EA/L + 12EI/(L³(1+Φ))) (tests/requirements/radial.py).

At a hub travel δ the solver departs from linear theory by O((δ/L)²) (measured: 5e-8 in the
energy and 1e-7 in the force at δ = 0.01 mm, L = 68 mm, four times that at 0.02 mm); the
tolerance 1e-6 is 50 (δ/L)². The energy is a trapezoid sum, exact for a linear curve.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from radial import E, radial_design, radial_K

from inwheel.requirements import requirements_from_dict
from inwheel.requirements.checks import Evaluator, Row

GAP = 0.01  # mm
TOL = 1e-6
K = radial_K()


def rows(raw: dict[str, Any], **design: Any) -> dict[str, Row]:
    ev = Evaluator(radial_design(**design), requirements_from_dict(raw))
    return {r.name: r for r in ev.rows()}


def test_stiffness_band_and_travel() -> None:
    r = rows({"k": {"kind": "stiffness", "load": K * GAP, "min": 0.99 * K, "max": 1.02 * K},
              "k_high": {"kind": "stiffness", "load": K * GAP, "min": 1.01 * K},
              "t": {"kind": "travel", "load": K * GAP, "max": GAP * 1.001}})
    # the smaller of (K − min)/min and (max − K)/max
    assert r["k"].status == "pass" and r["k"].margin == pytest.approx(0.01 / 0.99, abs=TOL)
    assert r["k"].value == pytest.approx(K, rel=TOL)
    assert r["k_high"].status == "fail"
    assert r["k_high"].margin == pytest.approx(1 / 1.01 - 1, abs=TOL)
    assert r["t"].value == pytest.approx(GAP, rel=TOL)


def test_stopper_rigid_and_compliant() -> None:
    f = 3.0 * K * GAP
    req = {"s": {"kind": "stopper", "load": f, "safety_factor": 1.0}}
    rigid = rows({"stopper_gap": GAP, **req}, material={"E": E, "nu": 0.35,
                                                       "yield_strength": 65.0})
    s = rigid["s"]
    assert s.extras["travel_mm"] == GAP
    assert s.extras["stopper_force_N"] == pytest.approx(f - K * GAP, rel=TOL)
    assert s.status == "pass" and s.limit == 65.0
    assert rigid["s/engage"].value == pytest.approx(s.value, rel=1e-12)  # springs at the gap
    # a linear stopper of stiffness K: K δ + K (δ − g) = 3 K g → δ = 2 g, stopper K g
    soft = rows({"stopper_gap": GAP, "stopper_stiffness": K, **req},
                material={"E": E, "nu": 0.35, "yield_strength": 65.0})["s"]
    assert soft.extras["travel_mm"] == pytest.approx(2 * GAP, rel=1e-6)
    assert soft.extras["stopper_force_N"] == pytest.approx(K * GAP, rel=1e-5)
    assert soft.value == pytest.approx(2 * s.value, rel=1e-5)  # linear stress, twice the travel
    # not reached: the springs carry it all
    under = rows({"stopper_gap": GAP, "s": {"kind": "stopper", "load": 0.5 * K * GAP}},
                 material={"E": E, "nu": 0.35, "yield_strength": 65.0})["s"]
    assert under.extras["stopper_force_N"] == 0.0
    assert under.extras["travel_mm"] == pytest.approx(0.5 * GAP, rel=TOL)
    # the stress is linear in the travel: the springs reach a yield of 1 MPa at
    # gap · 1 / σ(gap), below the gap (the engage row fails) or above it
    y_at = GAP / rigid["s/engage"].value  # travel per MPa
    low = rows({"stopper_gap": GAP, **req}, material={"E": E, "nu": 0.35,
                                                      "yield_strength": 1.0})["s/engage"]
    assert low.extras["yield_travel_mm"] == pytest.approx(y_at, rel=TOL)
    assert (low.status == "pass") == (y_at > GAP)
    small = rows({"stopper_gap": GAP, **req}, material={"E": E, "nu": 0.35,
                                                        "yield_strength": 0.1})["s/engage"]
    assert small.extras["yield_travel_mm"] == pytest.approx(0.1 * y_at, rel=TOL)
    assert small.status == "fail"
    # no yield strength: not computed, never a pass
    none = rows({"stopper_gap": GAP, **req})["s"]
    assert none.status == "not computed" and "material.yield_strength" in none.note


@pytest.mark.parametrize("direction", [0.0, 45.0])
def test_impact_energy_half_k_delta_squared(direction: float) -> None:
    need = 0.5 * K * GAP**2 / 1000.0  # J
    r = rows({"stopper_gap": GAP,
              "i": {"kind": "impact", "energy": 2 * need, "direction": direction}})["i"]
    assert r.value == pytest.approx(need, rel=TOL)  # isotropic wheel: the same at 45°
    assert r.status == "fail" and r.margin == pytest.approx(-0.5, abs=TOL)
    assert r.extras["stopper_energy_J"] == pytest.approx(need, rel=TOL)


def test_contact_hub_body_reaches_rim_body() -> None:
    # rim body just outside the hub body: the springs run inside the rim body (part of it, not
    # counted) and the first contact is the hub body meeting the rim body at the free gap
    r = rows({"c": {"kind": "contact", "travel": 0.5 * GAP}}, rim_body_radius=22.0 + GAP)["c"]
    assert r.extras["contact"] == "hub body–rim body"
    assert r.value == pytest.approx(GAP, rel=1e-9)
    assert r.extras["contact_force_N"] == pytest.approx(K * GAP, rel=TOL)
    assert r.status == "pass" and r.margin == pytest.approx(1.0, rel=1e-9)


def test_cyclic_goodman_from_the_closed_form_stress() -> None:
    # 0 → F: spring k at θ_k from the load takes σ_k = (Eδ/L)(|cos θ_k| + 3H|sin θ_k|/(L(1+Φ)))
    # at its clamps, compressive where it points along the load (cos θ_k > 0: the hub moves
    # toward its rim end); amplitude = mean = σ/2 and Goodman takes no credit for compression
    f = K * GAP
    r = rows({"c": {"kind": "cyclic", "load": f, "cycles": 1e4}},
             material={"name": "delrin-100", "E": E})["c"]
    L, H = 68.0, 2.8
    A, I = 40.0 * H, 40.0 * H**3 / 12.0  # noqa: E741
    phi = 12.0 * E * I / (5.0 / 6.0 * E / 2.7 * A * L**2)
    best = 0.0
    for off in (0.0, 18.0, 36.0):  # the design's three load angles over half a pitch
        theta = 2 * np.pi * np.arange(5) / 5 - np.radians(-90.0 + off)
        sig = E * GAP / L * (np.abs(np.cos(theta)) + 3 * H * np.abs(np.sin(theta))
                             / (L * (1 + phi)))
        signed = -np.sign(np.cos(theta)) * sig
        eq = np.where(signed > 0, 0.5 * sig / (1 - 0.5 * signed / 73.0), 0.5 * sig)
        best = max(best, float(eq.max()))
    assert r.value == pytest.approx(best, rel=TOL)
    assert r.limit == pytest.approx(73.0 * 1e4 ** (np.log(32.1 / 73.0) / np.log(1e7)),
                                    rel=1e-12)
    assert r.status == "pass" and r.extras["life_cycles"] is None  # below the endurance limit


def test_temperature_scales_stiffness_with_E() -> None:
    raw = {"k": {"kind": "stiffness", "load": K * GAP, "min": 0.5 * K},
           "warm": {"kind": "temperature", "temperatures": [40.0, 60.0, 90.0]}}
    r = rows(raw, material={"name": "delrin-100"})
    k40 = r["warm/40C/k"].value
    k60 = r["warm/60C/k"].value
    assert k40 is not None and k60 is not None
    assert k40 / r["k"].value == pytest.approx(0.9, rel=TOL)  # the library's E(40 °C)/E
    assert k60 / r["k"].value == pytest.approx(0.75, rel=TOL)
    assert r["warm/90C"].status == "not computed"  # outside the data: never extrapolated
    custom = rows(raw)  # a material without E(T)
    assert all(v.status == "not computed" for n, v in custom.items() if n.startswith("warm"))


def test_not_computed_kinds_never_pass() -> None:
    r = rows({"cor": {"kind": "restitution"}})  # side_load: tests/calculix/test_ccx_side_load
    assert r["cor"].status == "not computed" and r["cor"].value is None


def test_rolling_fatigue_on_the_linear_wheel() -> None:
    # rolling under F = K δ: a clamp fibre of each spring sees N/A ± M/W = −a cos φ ± b sin φ
    # over a revolution (φ: the load's angle to the spring), a = Eδ/L, b = 3EHδ/(L²(1+Φ)):
    # one fully reversed cycle of amplitude √(a² + b²) per revolution, sampled at 12 points
    # per pitch (60 per turn: the sampled extremes are within cos(3°) of it), so the damage
    # per revolution lies between 1/N(A) and 1/N(A cos 3°) on the S-N line
    import dataclasses
    import math

    from inwheel.requirements.fatigue import SNCurve

    d = radial_design(material={"name": "delrin-100"})
    weak = dataclasses.replace(d.material, ultimate_strength=2.0, fatigue_strength=0.1,
                               fatigue_cycles=1e6)  # small stresses count on this S-N line
    d = dataclasses.replace(d, material=weak)
    ev = Evaluator(d, requirements_from_dict(
        {"wheel_diameter": 200.0,
         "r": {"kind": "rolling_fatigue", "load": K * GAP, "revolutions": 1000.0}}))
    r = ev.rows()[0]
    L, H = 68.0, 2.8
    A_, I_ = 40.0 * H, 40.0 * H**3 / 12.0
    phi = 12.0 * E * I_ / (5.0 / 6.0 * E / 2.7 * A_ * L**2)
    a, b = E * GAP / L, 3 * E * H * GAP / (L**2 * (1 + phi))
    amp = math.hypot(a, b)
    sn = SNCurve(2.0, 0.1, 1e6)
    lo, hi = 1.0 / sn.life_cycles(amp * math.cos(math.radians(3.0))), 1.0 / sn.life_cycles(amp)
    dmg = r.extras["damage_per_revolution"]
    assert lo * (1 - TOL) <= dmg <= hi * (1 + TOL)
    assert r.value == pytest.approx(1000.0 * dmg, rel=1e-12)
    assert r.extras["life_km"] == pytest.approx(math.pi * 200.0 / 1e6 / dmg, rel=1e-12)


def test_cyclic_travel_beyond_the_free_gap_fails() -> None:
    r = rows({"c": {"kind": "cyclic", "travel": 1.0, "cycles": 10.0}},
             material={"name": "delrin-100"}, rim_body_radius=22.5)["c"]
    assert r.status == "fail" and "hub reaches the rim body first" in r.note
