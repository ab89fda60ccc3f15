"""Material damping for the ride model: loss factors η (dimensionless) with their sources.

A loss factor η is the ratio of the energy dissipated per cycle to 2π times the peak stored
energy (η = tan δ of a dynamic mechanical analysis). The ride model turns it into an
equivalent viscous damper at the natural frequency of the mode it damps: c = η k / ω with
ω = √(k/m), i.e. c = η √(k m) (a damping ratio ζ = η/2 at resonance).

Values are typical room-temperature values near 1–10 Hz, entered from the named documents
without a copy at hand on the build machine; check them before relying on them. Where no
source exists, :data:`DEFAULT_POLYMER` or :data:`DEFAULT_METAL` is used and the result says so.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class LossFactor:
    """A loss factor ``eta`` and where it comes from (``source``); ``default``: no value for
    this material was found, a class default is used."""

    eta: float
    source: str
    default: bool = False


# Spring materials (keys of data/materials.toml)
SPRING_LOSS: dict[str, LossFactor] = {
    "delrin-100": LossFactor(0.015, "POM homopolymer tan δ ≈ 0.01–0.02 at 23 °C, 1 Hz: "
                             "DuPont Delrin design guide (module III), DMA curves"),
    "ultraform-n2200g53": LossFactor(0.015, "POM copolymer, as Delrin: tan δ ≈ 0.01–0.02 at "
                                     "23 °C (BASF Ultraform brochure, DMA)"),
    "ultramid-a3wg7": LossFactor(0.03, "glass-filled PA66 (conditioned) tan δ ≈ 0.02–0.05 at "
                                 "23 °C: BASF Ultramid brochure, DMA curves"),
    "ultramid-b3zg6": LossFactor(0.04, "impact-modified glass-filled PA6 tan δ ≈ 0.03–0.06 "
                                 "at 23 °C: BASF Ultramid brochure, DMA curves"),
    "ultramid-a3wg10": LossFactor(0.025, "50 % glass PA66 tan δ ≈ 0.02–0.03 at 23 °C: BASF "
                                  "Ultramid brochure, DMA curves"),
    "peek-450g": LossFactor(0.006, "PEEK tan δ ≈ 0.004–0.008 below Tg: Victrex 450G data, "
                            "DMA"),
    "pa12-pa2200": LossFactor(0.04, "laser-sintered PA12 tan δ ≈ 0.03–0.05 at 23 °C (EOS "
                              "PA2200 DMA in the literature)"),
    "spring-steel": LossFactor(2e-4, "steels η ≈ 1e-4–1e-3: M. F. Ashby, Materials "
                               "Selection in Mechanical Design, loss-coefficient chart"),
    "al-7075-t6": LossFactor(2e-4, "aluminium alloys η ≈ 1e-4–1e-3: Ashby, loss-coefficient "
                             "chart"),
    "ti-6al-4v": LossFactor(3e-4, "titanium alloys η ≈ 1e-4–1e-3: Ashby, loss-coefficient "
                            "chart"),
    "ss-301-full-hard": LossFactor(2e-4, "steels η ≈ 1e-4–1e-3: Ashby, loss-coefficient "
                                   "chart"),
}

# Tread elastomers (keys of data/elastomers.toml)
TREAD_LOSS: dict[str, LossFactor] = {
    "nbr-70a": LossFactor(0.15, "filled NBR 70 Shore A tan δ ≈ 0.1–0.2 at 23 °C, 1–10 Hz: "
                          "A. N. Gent (ed.), Engineering with Rubber, 2nd ed. (2001), ch. 3"),
    "natural-rubber-60a": LossFactor(0.08, "filled NR 60 Shore A tan δ ≈ 0.05–0.1 at 23 °C: "
                                     "Gent, Engineering with Rubber, ch. 3"),
}

DEFAULT_POLYMER = LossFactor(0.03, "no source for this material: default for an engineering "
                             "thermoplastic below Tg (η 0.01–0.05, Ashby chart)", True)
DEFAULT_METAL = LossFactor(2e-4, "no source for this material: default for a metal (η 1e-4–"
                           "1e-3, Ashby chart)", True)
DEFAULT_ELASTOMER = LossFactor(0.1, "no source for this elastomer: default for a filled "
                               "rubber (tan δ 0.05–0.2, Gent)", True)


def spring_loss(name: str, E_MPa: float) -> LossFactor:
    """The loss factor of a spring material (the library's, else a class default chosen by
    the modulus: above 20 GPa a metal)."""
    if name in SPRING_LOSS:
        return SPRING_LOSS[name]
    return DEFAULT_METAL if E_MPa > 20e3 else DEFAULT_POLYMER


def tread_loss(name: str | None) -> LossFactor:
    """The loss factor of a tread elastomer (default for a filled rubber)."""
    if name is not None and name in TREAD_LOSS:
        return TREAD_LOSS[name]
    return DEFAULT_ELASTOMER


def viscous(eta: float, stiffness: float, mass: float) -> float:
    """The equivalent viscous damping c = η √(k m) of a loss factor at the natural frequency
    √(k/m) (units of √(k m): N·s/m for k in N/m and m in kg)."""
    return eta * (max(stiffness, 0.0) * max(mass, 0.0)) ** 0.5
