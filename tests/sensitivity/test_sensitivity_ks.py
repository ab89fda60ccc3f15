"""The derivative of the smooth peak-stress aggregate S_KS against central finite differences
of S_KS itself (1e-6 relative to the largest |dS_KS|).

S_KS = S + (S/r) ln Σ exp(r (σ_i/S − 1)) depends on the node stresses σ_i and on its
normalizer S = max σ_i; the derivative must carry both. Without the normalizer's term it was
3–7 % off on the bundled designs, and SLSQP stalled on it (docs/sensitivities.md).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from inwheel.design import load_design
from inwheel.sensitivity import field_value, sensitivities

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = {"fixed": ROOT / "examples" / "handtruck_fixed.toml",
           "revolute": ROOT / "examples" / "handtruck_revolute.toml"}
FIELDS = ["H_MID", "H_RIM", "M_V", "L_R"]


def _design(which: str):
    d = load_design(DESIGNS[which]).with_mesh(elements=40).with_load(angles=3)
    return replace(d, solver=replace(d.solver, tolerance=1e-13))


@pytest.mark.parametrize("which", ["fixed", "revolute"])
@pytest.mark.parametrize("r", [20.0, 50.0])
def test_ks_derivative_matches_finite_differences(which, r):
    d = _design(which)
    t = sensitivities(d, FIELDS, ks_parameter=r)
    got = np.array([row.dS_ks_MPa_per_unit for row in t.rows])
    ref = []
    for row in t.rows:
        v = field_value(d, row.field)
        h = 1e-5 * max(abs(v), 1.0)

        def ks(step, field=row.field, v=v):
            return sensitivities(d.with_changes(**{field: v + step}), [FIELDS[0]],
                                 ks_parameter=r).ks_stress_MPa

        ref.append((ks(h) - ks(-h)) / (2 * h))
    ref = np.array(ref)
    assert np.abs(got - ref).max() <= 1e-6 * np.abs(ref).max(), (got, ref)
    # the aggregate is not the peak's subgradient: the test would not see a missing term
    # if both agreed
    assert np.abs(got - np.array([row.dS_MPa_per_unit for row in t.rows])).max() > \
        1e-3 * np.abs(ref).max()
