"""ISO 2631-1:1997 frequency weighting (Annex A), weighted r.m.s. and the vibration dose
value.

The weighting H(s) = H_h H_l H_t H_s (s = j2πf) is the standard's filter definition:

- band limiting, high pass: H_h = s² / (s² + ω1 s/Q1 + ω1²), f1 = 0.4 Hz, Q1 = 1/√2;
- band limiting, low pass: H_l = ω2² / (s² + ω2 s/Q2 + ω2²), f2 = 100 Hz, Q2 = 1/√2;
- acceleration–velocity transition: H_t = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²);
- upward step: H_s = (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²) · (ω5/ω6)².

with, for W_k (vertical, seated/standing) f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz,
Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91; for W_d (horizontal) f3 = f4 = 2.0 Hz, Q4 = 0.63 and no
upward step. :data:`TABLE_WK` and :data:`TABLE_WD` are the standard's tabulated weighting
factors (its Table 3, one-third-octave bands 0.1–400 Hz), which ``tests/ride`` compares the
filter with.

The weighting is applied in the frequency domain (the exact |H| and phase at every FFT bin,
no bilinear warping) to the signal padded with zeros to four times its length, then cut
back to the record: a causal filter's output over the record. r.m.s. = √(mean a_w²) over
the record; VDV = (∫ a_w⁴ dt)^{1/4} (m/s^1.75).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "Wk": {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91,
           "f6": 3.35, "Q6": 0.91},
    "Wd": {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63, "f5": None, "Q5": None,
           "f6": None, "Q6": None},
}

# ISO 2631-1:1997 Table 3: weighting factors (× 1000) at the one-third-octave band centres
BANDS_HZ = (0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5,
            3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0,
            80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0)
TABLE_WK = (31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0,
            494.0, 531.0, 631.0, 804.0, 967.0, 1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0,
            636.0, 513.0, 405.0, 314.0, 246.0, 186.0, 132.0, 88.7, 54.0, 28.5, 15.2, 7.9,
            3.98, 1.95)
TABLE_WD = (62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0,
            1008.0, 968.0, 890.0, 776.0, 642.0, 512.0, 409.0, 323.0, 253.0, 202.0, 161.0,
            125.0, 100.0, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1, 14.1, 8.63, 4.55, 2.43, 1.26,
            0.64, 0.31)


def response(weighting: str, f_hz: FloatArray | float) -> NDArray[np.complex128]:
    """H(j2πf) of a weighting (``Wk`` or ``Wd``), complex."""
    p = WEIGHTINGS[weighting]
    s = 2j * math.pi * np.asarray(f_hz, dtype=float)
    w1 = 2 * math.pi * float(p["f1"])  # type: ignore[arg-type]
    w2 = 2 * math.pi * float(p["f2"])  # type: ignore[arg-type]
    w3 = 2 * math.pi * float(p["f3"])  # type: ignore[arg-type]
    w4 = 2 * math.pi * float(p["f4"])  # type: ignore[arg-type]
    q1 = q2 = 1.0 / math.sqrt(2.0)
    q4 = float(p["Q4"])  # type: ignore[arg-type]
    h = s**2 / (s**2 + w1 * s / q1 + w1**2)
    h = h * w2**2 / (s**2 + w2 * s / q2 + w2**2)
    h = h * (1 + s / w3) / (1 + s / (q4 * w4) + s**2 / w4**2)
    if p["f5"] is not None:
        w5 = 2 * math.pi * float(p["f5"])
        w6 = 2 * math.pi * float(p["f6"])  # type: ignore[arg-type]
        q5, q6 = float(p["Q5"]), float(p["Q6"])  # type: ignore[arg-type]
        h = h * (1 + s / (q5 * w5) + s**2 / w5**2) / (1 + s / (q6 * w6) + s**2 / w6**2) \
            * (w5 / w6) ** 2
    return np.asarray(h, dtype=complex)


def weight(a: FloatArray, fs: float, weighting: str) -> FloatArray:
    """The frequency-weighted acceleration (same units as ``a``, sampled at ``fs`` Hz)."""
    a = np.asarray(a, dtype=float)
    n = a.size
    m = 4 * n
    spec: NDArray[np.complex128] = np.fft.rfft(a, m)
    f = np.asarray(np.fft.rfftfreq(m, 1.0 / fs), dtype=float)
    return np.asarray(np.fft.irfft(spec * response(weighting, f), m)[:n], dtype=float)


def rms(a: FloatArray) -> float:
    return float(np.sqrt(np.mean(np.asarray(a) ** 2)))


def vdv(a: FloatArray, fs: float) -> float:
    """(∫ a⁴ dt)^{1/4}, m/s^1.75 for a in m/s²."""
    return float((np.sum(np.asarray(a) ** 4) / fs) ** 0.25)
