"""Fatigue: the S-N line, the Goodman mean-stress rule, rainflow counting and Miner's sum.

- **S-N line** (:class:`SNCurve`): log-log straight from the ultimate strength S_u at one
  cycle to the endurance limit S_e (the material's ``fatigue_strength``, a fully reversed
  amplitude) at N_e cycles (its ``fatigue_cycles``); flat beyond N_e (no damage below S_e):
  S(N) = S_u N^b, b = log(S_e/S_u)/log(N_e). The line's shape is an assumption of this
  module (docs/requirements.md), the end points are the material's values with their sources.
- **Goodman**: a cycle of amplitude σ_a and mean σ_m is worth the fully reversed amplitude
  σ_ar = σ_a / (1 − σ_m/S_u) for σ_m ≥ 0 (σ_m ≥ S_u: failure at once), and σ_a for a
  compressive mean (no credit taken).
- **Rainflow**: ASTM E1049-85 through the ``rainflow`` package, on the periodic history
  started at its largest |σ| so that the largest cycle closes.
- **Miner**: damage Σ n_i / N(σ_ar,i).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import rainflow
from numpy.typing import NDArray

from inwheel.materials import Material

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SNCurve:
    """S(N) = S_u N^b down to ``endurance_MPa`` at ``endurance_cycles``, flat beyond."""

    ultimate_MPa: float
    endurance_MPa: float
    endurance_cycles: float

    @property
    def exponent(self) -> float:
        """b = log(S_e/S_u) / log(N_e) (negative)."""
        return math.log(self.endurance_MPa / self.ultimate_MPa) / math.log(self.endurance_cycles)

    def strength_MPa(self, cycles: float) -> float:
        """The fully reversed amplitude that lasts ``cycles``."""
        if cycles >= self.endurance_cycles:
            return self.endurance_MPa
        return self.ultimate_MPa * max(cycles, 1.0) ** self.exponent

    def life_cycles(self, amplitude_MPa: float) -> float:
        """Cycles to failure at a fully reversed amplitude (inf at or below S_e, 1 at S_u or
        above)."""
        if amplitude_MPa <= self.endurance_MPa:
            return math.inf
        if amplitude_MPa >= self.ultimate_MPa:
            return 1.0
        return float((amplitude_MPa / self.ultimate_MPa) ** (1.0 / self.exponent))


def missing_fatigue_data(material: Material) -> list[str]:
    """The material fields the fatigue checks need and ``material`` lacks."""
    need = ("fatigue_strength", "fatigue_cycles", "ultimate_strength")
    return [f"material.{f}" for f in need if getattr(material, f) is None]


def sn_curve(material: Material) -> SNCurve:
    """The S-N line of a material with complete fatigue data (see
    :func:`missing_fatigue_data`)."""
    assert material.ultimate_strength is not None and material.fatigue_strength is not None
    assert material.fatigue_cycles is not None
    return SNCurve(material.ultimate_strength, material.fatigue_strength,
                   material.fatigue_cycles)


def goodman_MPa(amplitude: FloatArray | float, mean: FloatArray | float,
                ultimate_MPa: float) -> FloatArray:
    """The equivalent fully reversed amplitude (inf where the mean reaches S_u)."""
    a = np.asarray(amplitude, dtype=float)
    m = np.asarray(mean, dtype=float)
    with np.errstate(divide="ignore"):
        den = 1.0 - np.maximum(m, 0.0) / ultimate_MPa
        return np.where(den > 0.0, a / np.where(den > 0.0, den, 1.0), np.inf)


def rainflow_cycles(history: FloatArray) -> list[tuple[float, float, float]]:
    """(range, mean, count) of a periodic stress history (one period, not closed)."""
    h = np.asarray(history, dtype=float)
    if h.size < 2:
        return []
    i = int(np.argmax(np.abs(h)))
    closed = np.concatenate([h[i:], h[:i], h[i:i + 1]])
    return [(float(r), float(m), float(c))
            for r, m, c, _, _ in rainflow.extract_cycles(closed)]


def miner_damage(history: FloatArray, curve: SNCurve) -> float:
    """Miner's damage of one period of ``history`` (MPa)."""
    total = 0.0
    for rng, mean, count in rainflow_cycles(history):
        amp = float(goodman_MPa(0.5 * rng, mean, curve.ultimate_MPa))
        life = curve.life_cycles(amp)
        if math.isfinite(life):
            total += count / life
        elif math.isinf(amp):
            return math.inf
    return total


def worst_damage(histories: FloatArray, curve: SNCurve) -> tuple[float, int]:
    """The largest Miner damage per period among the columns of ``histories`` (time × point)
    and its column. Columns whose bound (max − min)/2 with the largest mean stays below the
    endurance limit are skipped (no damage)."""
    h = np.asarray(histories, dtype=float)
    hi, lo = h.max(axis=0), h.min(axis=0)
    bound = goodman_MPa(0.5 * (hi - lo), hi, curve.ultimate_MPa)
    best, where = 0.0, int(np.argmax(bound))
    for j in np.flatnonzero(bound > curve.endurance_MPa):
        dmg = miner_damage(h[:, j], curve)
        if dmg > best:
            best, where = dmg, int(j)
    return best, where
