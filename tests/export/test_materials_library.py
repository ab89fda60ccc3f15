"""The material library: docs/thesis.md §7's SF table reproduced, every value sourced, derating,
energy densities, and the ranking by re-analysis."""

from __future__ import annotations

import dataclasses
import itertools

import pytest
from export_cases import EXAMPLES

from inwheel.cli import main
from inwheel.design import THESIS_READING
from inwheel.errors import InputError
from inwheel.material_ranking import THESIS_SF_TABLE, rank_materials, rescaled
from inwheel.materials import Material, get_material, library

NUMERIC = ("E", "nu", "density", "yield_strength", "fatigue_strength", "ultimate_strength",
           "proportional_limit")


@pytest.mark.parametrize("key, sf_y, sf_ssy", THESIS_SF_TABLE)
def test_spec_sf_table_is_reproduced(key, sf_y, sf_ssy):
    m = get_material(key)
    # SF = σ / E^(2/3), to the table's printed digits
    assert round(m.yield_strength / m.E ** (2 / 3), 4) == sf_y
    assert round(m.fatigue_strength / m.E ** (2 / 3), 3) == sf_ssy
    assert m.sf_yield == pytest.approx(m.yield_strength / m.E ** (2 / 3))


def test_every_value_names_its_source():
    for m in library().values():
        for f in NUMERIC:
            if getattr(m, f) is not None:
                assert m.source_of(f), f"{m.name}.{f} has no source"
        assert m.label and m.source


def test_derived_values_say_so():
    for key, _, _ in THESIS_SF_TABLE:
        m = get_material(key)
        assert "DERIVED" in m.source_of("yield_strength")
        assert "DERIVED" in m.source_of("fatigue_strength")


def test_delrin_keeps_the_measured_values():
    m = get_material("delrin-100")
    assert (m.E, m.nu, m.proportional_limit, m.ultimate_strength) == (3100.0, 0.35, 55.0, 73.0)


def test_delrin_derating_interpolates_and_refuses_extrapolation():
    m = get_material("delrin-100")
    hot = m.at_temperature(50.0)
    # stiffness: 0.9 at 40 °C → 0.75 at 60 °C; strength: 1.0 at 23 °C → 0.70 at 66 °C
    assert hot.E == pytest.approx(3100.0 * (0.9 + (0.75 - 0.9) * (50 - 40) / (60 - 40)))
    f_s = 1.0 + (0.70 - 1.0) * (50 - 23) / (66 - 23)
    assert hot.yield_strength == pytest.approx(65.0 * f_s)
    assert hot.proportional_limit == pytest.approx(55.0 * f_s)
    with pytest.raises(InputError, match="outside"):
        m.at_temperature(80.0)
    with pytest.raises(InputError, match="no temperature derating"):
        get_material("spring-steel").at_temperature(50.0)


def test_energy_densities_in_their_units():
    m = get_material("spring-steel")
    s = m.yield_strength
    assert m.energy_density_mJ_per_mm3(s) == pytest.approx(s**2 / (2 * m.E))  # MPa = mJ/mm³
    # J/kg: σ²/2E in J/m³ (×1e6) over ρ in kg/m³
    assert m.specific_energy_J_per_kg(s) == pytest.approx(s**2 / (2 * m.E) * 1e6 / m.density)


def test_rescaled_heights_keep_ei(fixed_design):
    d = fixed_design
    steel = get_material("spring-steel")
    d2, scale = rescaled(d, steel)
    for h1, h2 in zip(d.spoke.heights.resolved(), d2.spoke.heights.resolved(), strict=True):
        assert steel.E * h2**3 == pytest.approx(d.material.E * h1**3, rel=1e-12)
    assert scale == pytest.approx((3100.0 / 206000.0) ** (1 / 3))


def _in_spec_order(ranked: list[str], table: dict[str, float]) -> bool:
    """True when ``ranked`` (best first) never puts a material with a lower printed SF before
    one with a higher SF (equal printed values are ties: either order)."""
    return all(table[a] >= table[b] for a, b in itertools.pairwise(ranked))


def test_ranking_reproduces_the_spec_order(fixed_design):
    """The SF argument (K ∝ E·H³ at fixed clamps) is the thesis's plane-stress beam with rigid
    clamps, so the design reads that way here. As built (the defaults) the fused clamp moves
    with H and the plate factor depends on H and ν: the rescaled springs lose up to 11 % of K
    (spring steel, H × 0.25) and steel and Ultramid A3WG7 (SF 1 % apart) swap."""
    thesis = fixed_design.with_changes(**THESIS_READING)
    mats = [get_material(k) for k, _, _ in THESIS_SF_TABLE]
    r = rank_materials(thesis, mats)
    sf_y = {k: v for k, v, _ in THESIS_SF_TABLE}
    sf_ssy = {k: v for k, _, v in THESIS_SF_TABLE}
    by_yield = [e.material.name for e in r.ranked("yield")]
    by_fatigue = [e.material.name for e in r.ranked("fatigue")]
    assert by_yield == [k for k, _, _ in THESIS_SF_TABLE]  # all SF_y distinct: exact order
    assert _in_spec_order(by_fatigue, sf_ssy), by_fatigue
    assert _in_spec_order(by_yield, sf_y)
    # the rescaled springs keep the stiffness (exact for pure bending; axial and shear terms
    # and the large-deflection solve move it by well under 1 %)
    for e in r.entries:
        assert e.mean_stiffness_N_per_mm == pytest.approx(r.reference_stiffness_N_per_mm, rel=0.01)
        assert e.yield_ratio == pytest.approx(e.predicted_yield_ratio, rel=0.01)


def test_unevaluable_material_is_reported_not_raised(fixed_design):
    # heights × (3100/1)^(1/3) ≈ 14.6: 41 mm thick springs cannot fit the wheel
    soft = Material(name="soft", E=1.0, nu=0.4, yield_strength=5.0, source="test")
    r = rank_materials(fixed_design, [dataclasses.replace(soft)])
    (e,) = r.entries
    assert e.error is not None and e.yield_ratio is None


def test_cli_lists_and_ranks(capsys):
    assert main(["materials", "--sources"]) == 0
    out = capsys.readouterr().out
    assert "delrin-100" in out and "0.3057" in out and "DERIVED" in out
    assert main(["materials", "--rank", str(EXAMPLES / "handtruck_revolute.toml")]) == 0
    out = capsys.readouterr().out
    assert "by stress ratio against the yield limit" in out
    assert "spring-steel" in out
