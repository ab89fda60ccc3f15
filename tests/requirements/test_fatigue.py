"""Fatigue against known answers: the S-N line's end points, Goodman, and rainflow + Miner on
constant-amplitude histories (k periods of a sine are k cycles of range 2A about the mean)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inwheel.materials import get_material
from inwheel.requirements import fatigue

SN = fatigue.SNCurve(ultimate_MPa=73.0, endurance_MPa=32.1, endurance_cycles=1e7)


def test_sn_line_end_points_and_inverse() -> None:
    assert SN.strength_MPa(1.0) == pytest.approx(73.0, rel=1e-12)
    assert SN.strength_MPa(1e7) == pytest.approx(32.1, rel=1e-12)
    assert SN.strength_MPa(1e9) == 32.1  # flat beyond the endurance cycles
    for n in (10.0, 5e4, 2.5e6):
        assert SN.life_cycles(SN.strength_MPa(n)) == pytest.approx(n, rel=1e-9)
    assert SN.life_cycles(32.0) == math.inf and SN.life_cycles(80.0) == 1.0
    # log-log straight: the strength at the geometric mean of two counts is their geometric mean
    a, b = 1e2, 1e6
    assert SN.strength_MPa(math.sqrt(a * b)) == pytest.approx(
        math.sqrt(SN.strength_MPa(a) * SN.strength_MPa(b)), rel=1e-12)


def test_goodman() -> None:
    su = 73.0
    assert float(fatigue.goodman_MPa(10.0, 0.0, su)) == 10.0
    assert float(fatigue.goodman_MPa(10.0, 36.5, su)) == pytest.approx(20.0, rel=1e-12)
    assert float(fatigue.goodman_MPa(10.0, -30.0, su)) == 10.0  # no credit for compression
    assert math.isinf(float(fatigue.goodman_MPa(10.0, 73.0, su)))


@pytest.mark.parametrize("amp, mean, periods", [(20.0, 0.0, 1), (15.0, 15.0, 3),
                                                (40.0, -5.0, 5)])
def test_rainflow_constant_amplitude(amp: float, mean: float, periods: int) -> None:
    t = np.linspace(0.0, 2 * math.pi * periods, 24 * periods, endpoint=False)
    h = mean + amp * np.sin(t + 0.3)  # a period that does not start at a peak
    cyc = fatigue.rainflow_cycles(h)
    full = sum(c for _, _, c in cyc)
    assert full == pytest.approx(periods, abs=1e-12)
    peak = amp * max(abs(np.sin(t + 0.3)))  # the sampled extremes
    for rng, m, _ in cyc:
        assert rng == pytest.approx(2 * peak, rel=1e-12)
        assert m == pytest.approx(mean, abs=1e-9 * amp)
    # Miner: periods × 1/N(Goodman amplitude)
    expect = periods / SN.life_cycles(float(fatigue.goodman_MPa(peak, mean, SN.ultimate_MPa)))
    assert fatigue.miner_damage(h, SN) == pytest.approx(expect, rel=1e-12)


def test_below_endurance_no_damage_and_worst_column() -> None:
    t = np.linspace(0, 2 * math.pi, 36, endpoint=False)
    low = 10.0 * np.sin(t)
    high = 50.0 * np.sin(t)
    dmg, j = fatigue.worst_damage(np.stack([low, high], axis=1), SN)
    assert j == 1
    assert dmg == pytest.approx(1.0 / SN.life_cycles(50.0 * max(abs(np.sin(t)))), rel=1e-12)
    assert fatigue.miner_damage(low, SN) == 0.0


def test_delrin_has_fatigue_data_with_sources() -> None:
    m = get_material("delrin-100")
    assert fatigue.missing_fatigue_data(m) == []
    for f in ("fatigue_strength", "fatigue_cycles", "ultimate_strength"):
        assert m.source_of(f)
    assert "UNVERIFIED" in m.source_of("fatigue_cycles")  # flagged, not a citation
    assert fatigue.missing_fatigue_data(get_material("peek-450g"))  # no fatigue_cycles
