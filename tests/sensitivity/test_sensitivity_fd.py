"""The design sensitivities (implicit function theorem on the converged beam equilibrium)
against central finite differences of full solves, every field, both bundled designs, hub
locked and free: 1e-5 relative (max over the load angles, relative to the largest |dK|).

The reference difference is Richardson-extrapolated from steps h and h/2 (h = 1e-3 of the
field's scale): the solves converge to ~1e-10 of K, so a smaller step is round-off bound,
and one central difference at 1e-3 has a truncation error of ~1e-4 for L_R.

On the fixed design, R_R sits on the rim body (rim_body_radius = R_R): the clamp point moves
as sqrt(ΔR_R) there, the derivative is infinite, and the sensitivity is one-sided; that field
is checked with the rim body at 89.5 mm instead.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from inwheel.design import load_design
from inwheel.sensitivity import default_fields, field_value, sensitivities
from inwheel.solvers.beam import analyze_prepared, prepare

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = {"fixed": ROOT / "examples" / "handtruck_fixed.toml",
           "revolute": ROOT / "examples" / "handtruck_revolute.toml"}
TOL = 1e-5


def _design(which: str, hub: str, field: str):
    d = load_design(DESIGNS[which]).with_mesh(elements=40).with_load(hub_rotation=hub)
    if which == "fixed" and field == "wheel.rim_radius":
        d = d.with_changes(**{"wheel.rim_body_radius": 89.5})
    return replace(d, solver=replace(d.solver, tolerance=1e-13))


def _response(d):
    r = analyze_prepared(prepare(d, check=False), curve=False, torsion=False)
    return np.asarray(r.stiffness_N_per_mm), np.asarray(r.travel_mm), r.max_stress_MPa


def _reference(d, field, one_sided=False):
    v = field_value(d, field)
    h = 1e-4 * max(abs(v), 30.0 if field.startswith(("spoke.slope", "spoke.phi")) else 1.0)

    def at(step):
        return _response(d.with_changes(**{field: v + step}))

    def central(step):
        p, m = at(step), at(-step)
        return tuple((a - b) / (2 * step) for a, b in zip(p, m, strict=True))

    def forward(step):  # second order, one-sided
        f0, f1, f2 = _response(d), at(step), at(2 * step)
        return tuple((-3 * a + 4 * b - c) / (2 * step) for a, b, c in zip(f0, f1, f2,
                                                                          strict=True))

    diff = forward if one_sided else central
    if one_sided:  # K's round-off (~1e-10 of K) over a tiny dK/dp: a longer step
        h *= 10
    a, b = diff(h), diff(h / 2)
    return tuple((4 * y - x) / 3 for x, y in zip(a, b, strict=True))




def _check(which, hub, fields):
    worst = {}
    for f in fields:
        d = _design(which, hub, f)
        row = sensitivities(d, [f]).rows[0]
        dK, dt, dS = _reference(d, f, row.one_sided)
        eK = np.max(np.abs(row.dK_N_per_mm_per_unit - dK)) / np.max(np.abs(dK))
        et = np.max(np.abs(row.dtravel_mm_per_unit - dt)) / np.max(np.abs(dt))
        eS = abs(row.dS_MPa_per_unit - dS) / abs(dS)
        worst[f] = max(eK, et, eS)
        assert eK <= TOL, (f, row.dK_N_per_mm_per_unit, dK)
        assert et <= TOL, (f, row.dtravel_mm_per_unit, dt)
        assert eS <= TOL, (f, row.dS_MPa_per_unit, dS)
    return worst


FAST = ["spoke.heights.mid", "spoke.offset", "spoke.length_fraction", "material.E"]


@pytest.mark.parametrize("which", ["fixed", "revolute"])
@pytest.mark.parametrize("hub", ["locked", "free"])
def test_sensitivities_match_finite_differences(which, hub):
    _check(which, hub, FAST)


@pytest.mark.slow
@pytest.mark.parametrize("which", ["fixed", "revolute"])
@pytest.mark.parametrize("hub", ["locked", "free"])
def test_sensitivities_every_field(which, hub):
    worst = _check(which, hub, default_fields(_design(which, hub, "")))
    print(which, hub, {k: f"{v:.1e}" for k, v in worst.items()})


def test_one_sided_at_a_limit_and_ks_bounds():
    d = load_design(DESIGNS["fixed"]).with_mesh(elements=40)
    t = sensitivities(d, ["R_R", "H_MID"])
    assert t.rows[0].one_sided and not t.rows[1].one_sided
    # KS overestimates the peak by at most S ln(n)/r
    n = len(t.response.angles_deg) * d.wheel.n_spokes * 41
    S = t.response.max_stress_MPa
    assert S <= t.ks_stress_MPa <= S * (1 + np.log(n) / t.ks_parameter)
    js = t.to_json()
    assert js["fields"][1]["field"] == "spoke.heights.mid"
    assert len(js["fields"][1]["dK_N_per_mm_per_unit"]) == len(t.response.angles_deg)


# fields outside DEFAULT_FIELDS whose change keeps the keypoints and moves the clamp points
# along the same centerline (the moved mesh frame of the sensitivities: the fused clamp's
# hub body, the revolute pin's radius), and one that changes the centerline's shape only
EXTRA = {"fixed": ["wheel.hub_body_radius", "spoke.tangent_scale"],
         "revolute": ["joints.pin_radius", "spoke.tangent_scale"]}


@pytest.mark.slow
@pytest.mark.parametrize("which", ["fixed", "revolute"])
@pytest.mark.parametrize("hub", ["locked", "free"])
def test_sensitivities_clamp_radii(which, hub):
    worst = _check(which, hub, EXTRA[which])
    print(which, hub, {k: f"{v:.1e}" for k, v in worst.items()})
