"""ISO 2631-1 weighting filters against the standard's tabulated factors; ISO 8608 profiles
against their class PSD."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from inwheel.ride import iso2631
from inwheel.ride.roads import ISO8608_GD0, iso8608_heights, iso8608_psd


def _half_ulp(v: float) -> float:
    """Half a unit in the last digit the table prints (three significant digits, two for
    the smallest Wd entries, 0.64 and 0.31)."""
    digits = 2 if v < 1.0 else 3
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(v))) - digits + 1)


@pytest.mark.parametrize("name,table", [("Wk", iso2631.TABLE_WK), ("Wd", iso2631.TABLE_WD)])
def test_weighting_matches_the_standards_table(name: str, table: tuple[float, ...]) -> None:
    # the standard's Table 3 is the filter definition evaluated and rounded: the filter
    # reproduces every entry to its rounding, or to 0.12 % (two Wk entries, 484 at 1.25 Hz
    # and 768 at 16 Hz, sit 0.11 % and 0.09 % from the filter: more than their rounding;
    # docs/ride.md)
    h = np.abs(iso2631.response(name, np.array(iso2631.BANDS_HZ))) * 1000.0
    worst = 0.0
    for f, hv, tv in zip(iso2631.BANDS_HZ, h, table, strict=True):
        assert abs(hv - tv) <= max(_half_ulp(tv) * 1.001, 1.2e-3 * tv), (name, f, hv, tv)
        worst = max(worst, abs(hv / tv - 1.0))
    assert worst < 0.007  # the largest relative difference: 0.61 % at Wd 400 Hz (0.31)


def test_time_domain_weighting_of_a_sine() -> None:
    # a steady sine at f is weighted by |H(f)|: r.m.s. of the weighted record (after the
    # high-pass's transient) = |H| A/√2 to 0.1 %
    fs = 1000.0
    t = np.arange(0.0, 40.0, 1.0 / fs)
    for f in (1.0, 5.0, 16.0):
        a = 2.0 * np.sin(2 * math.pi * f * t)
        aw = iso2631.weight(a, fs, "Wk")
        tail = aw[t > 20.0]
        expect = abs(complex(iso2631.response("Wk", f))) * 2.0 / math.sqrt(2.0)
        assert iso2631.rms(tail) == pytest.approx(expect, rel=1e-3)


def test_vdv_of_a_sine() -> None:
    # VDV of A sin(ωt) over T: (3 A⁴ T / 8)^{1/4}
    fs, T, A = 2000.0, 10.0, 1.5
    t = np.arange(0.0, T, 1.0 / fs)
    v = iso2631.vdv(A * np.sin(2 * math.pi * 4.0 * t), fs)
    assert v == pytest.approx((3 * A**4 * T / 8) ** 0.25, rel=1e-4)


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
def test_iso8608_profile_reproduces_its_class_psd(road_class: str) -> None:
    # Welch PSD of a 400 m profile, fitted log G = log G0 − w log(n/n0) over 0.1–5 cycle/m:
    # slope w = 2 within 0.05, level G_d(n0) within 10 % of the class value (the scatter of
    # an averaged periodogram with 25 segments)
    dx = 0.02
    x, h = iso8608_heights(road_class, 400.0, dx, seed=3)
    n, p = welch(h, fs=1.0 / dx, nperseg=int(32.0 / dx))
    band = (n >= 0.1) & (n <= 5.0)
    slope, icpt = np.polyfit(np.log(n[band] / 0.1), np.log(p[band]), 1)
    assert -slope == pytest.approx(2.0, abs=0.05)
    assert math.exp(icpt) == pytest.approx(ISO8608_GD0[road_class], rel=0.10)
    # and the model PSD is the standard's formula
    assert iso8608_psd(road_class, np.array([0.1]))[0] == ISO8608_GD0[road_class]
