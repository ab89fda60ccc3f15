"""Road profiles as polylines, and the contact of a wheel's circular outline with them.

A road is a polyline y(x) in metres (x forward); vertical faces (a curb) are two vertices at
the same x. Profiles (:func:`parse_road`, the CLI's ``--road``):

- ``curb:H`` a step of height H (m) at ``x0``: up for H > 0, down (a drop off a curb) for
  H < 0; ``drop:H`` is ``curb:-H``;
- ``bump:H,L`` a half-sine bump of height H and length L (m);
- ``joints:D,W,S,N`` N slab joints: grooves D deep and W wide every S metres;
- ``iso8608:C[,L[,seed]]`` a random profile of ISO 8608 class C (A–E) over L metres
  (default 20) with a seed (default 1) (:func:`iso8608_profile`);
- ``sine:A,WL[,L]`` a sine of amplitude A and wavelength WL over L metres (studies, tests);
- ``flat[:L]``.

Contact (:func:`circle_contacts`): the wheel's outline is a circle of radius R about its
centre. Against each segment the nearest point is found; a contact is counted where the
nearest point lies inside a segment, or at a *convex* vertex (a curb's corner) where it
clamps to the vertex — a concave vertex is never a contact of its own (the adjacent segment
is nearer), so no contact is counted twice. Each contact gives a penetration δ = R − d ≥ 0
and the normal from the road to the centre: over a curb's corner the normal turns from
horizontal to vertical as the wheel climbs, which a point follower cannot do.

ISO 8608:2016 displacement PSD: G_d(n) = G_d(n0) (n/n0)^(−w), n0 = 0.1 cycle/m, w = 2, with
the class values G_d(n0) = 16, 64, 256, 1024, 4096 × 10⁻⁶ m³ (A … E, the geometric means of
the classes). The profile is a sum of cosines at n_k = k Δn (Δn = 1/length) with amplitudes
√(2 G_d(n_k) Δn) and uniform random phases (seeded), summed by one inverse FFT, over the
band ``ISO8608_BAND_CYCLES_PER_M``.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import InputError

FloatArray = NDArray[np.float64]

ISO8608_N0 = 0.1  # cycle/m
ISO8608_W = 2.0
ISO8608_GD0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6}  # m³
ISO8608_BAND_CYCLES_PER_M = (0.05, 20.0)  # generated band (the standard's 0.011 … 2.83, widened
# upward for small wheels, whose outline filters the short wavelengths itself)


@dataclass(frozen=True)
class Road:
    """A road polyline: ``x_m``, ``y_m`` (n,) with x non-decreasing; ``name`` for tables;
    ``features_end_m``: where the last feature ends (the simulation runs past it)."""

    name: str
    x_m: FloatArray
    y_m: FloatArray
    features_start_m: float
    features_end_m: float
    exact: Callable[[float], tuple[float, float]] | None = None  # (z, dz/dx), smooth roads

    def height_m(self, x: float | FloatArray) -> FloatArray:
        """y at x (the upper side at a vertical face)."""
        return np.asarray(np.interp(x, self.x_m, self.y_m), dtype=float)


def _with_flat(x: list[float] | FloatArray, y: list[float] | FloatArray, name: str,
               x0: float, x1: float, run_out: float = 50.0) -> Road:
    xa = np.concatenate([[-50.0], np.asarray(x, float), [np.asarray(x, float)[-1] + run_out]])
    ya = np.concatenate([[np.asarray(y, float)[0]], np.asarray(y, float),
                         [np.asarray(y, float)[-1]]])
    return Road(name, xa, ya, x0, x1)


def step(height: float, x0: float) -> Road:
    """A curb of ``height`` (m; negative: down) at x0."""
    return _with_flat([x0, x0], [0.0, height], f"curb {height * 1e3:+.0f} mm", x0, x0)


def bump(height: float, length: float, x0: float, n: int = 60) -> Road:
    """A half-sine bump."""
    s = np.linspace(0.0, 1.0, n + 1)
    return _with_flat(x0 + length * s, height * np.sin(math.pi * s),
                      f"bump {height * 1e3:.0f} mm × {length * 1e3:.0f} mm", x0, x0 + length)


def joints(depth: float, width: float, spacing: float, count: int, x0: float) -> Road:
    """``count`` grooves ``depth`` deep and ``width`` wide every ``spacing`` (slab joints)."""
    xs: list[float] = []
    ys: list[float] = []
    for k in range(count):
        a = x0 + k * spacing
        xs += [a, a, a + width, a + width]
        ys += [0.0, -depth, -depth, 0.0]
    return _with_flat(xs, ys, f"{count} joints {depth * 1e3:.0f} × {width * 1e3:.0f} mm / "
                      f"{spacing:g} m", x0, xs[-1])


def sine(amplitude: float, wavelength: float, length: float, x0: float,
         per_wave: int = 64) -> Road:
    n = max(int(per_wave * length / wavelength), 8)
    x = x0 + np.linspace(0.0, length, n + 1)
    road = _with_flat(x, amplitude * np.sin(2 * math.pi * (x - x0) / wavelength),
                      f"sine {amplitude * 1e3:.0f} mm / {wavelength:g} m", x0, x0 + length)
    kw = 2 * math.pi / wavelength

    def exact(xc: float) -> tuple[float, float]:
        if not x0 <= xc <= x0 + length:
            return 0.0, 0.0
        return amplitude * math.sin(kw * (xc - x0)), amplitude * kw * math.cos(kw * (xc - x0))

    return replace(road, exact=exact)


def iso8608_psd(road_class: str, n: FloatArray) -> FloatArray:
    """G_d(n), m³ (m² per cycle/m), of an ISO 8608 class."""
    return ISO8608_GD0[road_class] * (np.asarray(n) / ISO8608_N0) ** (-ISO8608_W)


def iso8608_heights(road_class: str, length: float, dx: float, seed: int
                    ) -> tuple[FloatArray, FloatArray]:
    """(x, h) of an ISO 8608 profile from x = 0 over ``length`` m at spacing ``dx``
    (harmonic superposition, see the module docstring)."""
    c = road_class.upper()
    if c not in ISO8608_GD0:
        raise InputError(f"ISO 8608 class must be one of {', '.join(ISO8608_GD0)}, got "
                         f"{road_class!r}", "road")
    lo, hi = ISO8608_BAND_CYCLES_PER_M
    n_pts = max(int(round(length / dx)), 8)
    dx = length / n_pts
    hi = min(hi, 0.5 / dx * (1.0 - 1e-9))
    dn = 1.0 / length
    k = np.arange(max(1, math.ceil(lo / dn)), int(hi / dn) + 1)
    rng = np.random.default_rng(seed)
    amp = np.sqrt(2.0 * iso8608_psd(c, np.asarray(k * dn, dtype=float)) * dn)
    ph = rng.uniform(0.0, 2.0 * math.pi, k.size)
    # Σ a_k cos(2π k x / L + φ_k) on the grid x_j = j dx, by one inverse FFT
    spec = np.zeros(n_pts // 2 + 1, dtype=complex)
    spec[k] = 0.5 * n_pts * amp * np.exp(1j * ph)
    h = np.fft.irfft(spec, n_pts)
    x = np.arange(n_pts + 1, dtype=float) * dx
    return x, np.asarray(np.append(h, h[0]), dtype=float)


def iso8608(road_class: str, length: float, x0: float, seed: int = 1,
            dx: float = 0.01) -> Road:
    x, h = iso8608_heights(road_class, length, dx, seed)
    # fade in/out over 0.5 m so the wheel meets no step at either end
    ramp = np.clip(np.minimum(x, length - x) / 0.5, 0.0, 1.0)
    return _with_flat(x0 + x, h * ramp, f"ISO 8608 class {road_class.upper()} (seed {seed})",
                      x0, x0 + length)


def parse_road(text: str, x0: float) -> Road:
    """A road from its ``--road`` text (module docstring); features start at ``x0`` (m)."""
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    parts = [p.strip() for p in rest.split(",")] if rest.strip() else []

    def nums(n_min: int, n_max: int, usage: str) -> list[float]:
        if not n_min <= len(parts) <= n_max:
            raise InputError(f"--road {text!r}: expected {usage}", "road")
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise InputError(f"--road {text!r}: expected numbers, {usage}", "road") from None
        if not all(math.isfinite(v) for v in vals):
            raise InputError(f"--road {text!r}: values must be finite", "road")
        return vals

    if kind in ("curb", "step", "drop"):
        (h,) = nums(1, 1, f"{kind}:HEIGHT_m (e.g. {kind}:0.05)")
        h = -abs(h) if kind == "drop" else h
        if h == 0 or abs(h) > 0.5:
            raise InputError(f"--road {text!r}: curb height must be non-zero and at most "
                             "0.5 m", "road")
        return step(h, x0)
    if kind == "bump":
        h, ln = nums(2, 2, "bump:HEIGHT_m,LENGTH_m (e.g. bump:0.03,0.3)")
        if ln <= 0 or abs(h) > 0.5:
            raise InputError(f"--road {text!r}: length must be > 0, height at most 0.5 m",
                             "road")
        return bump(h, ln, x0)
    if kind == "joints":
        v = nums(4, 4, "joints:DEPTH_m,WIDTH_m,SPACING_m,COUNT (e.g. joints:0.005,0.01,1.5,4)")
        if not (v[0] > 0 and v[1] > 0 and v[2] > v[1] and 1 <= v[3] <= 1000
                and v[3] == int(v[3])):
            raise InputError(f"--road {text!r}: depth, width > 0, spacing > width, count a "
                             "whole number 1–1000", "road")
        return joints(v[0], v[1], v[2], int(v[3]), x0)
    if kind == "iso8608":
        if not parts or parts[0].upper() not in ISO8608_GD0:
            raise InputError(f"--road {text!r}: expected iso8608:CLASS[,LENGTH_m[,SEED]] "
                             f"with CLASS one of {', '.join(ISO8608_GD0)}", "road")
        c = parts.pop(0).upper()
        v = nums(0, 2, "iso8608:CLASS[,LENGTH_m[,SEED]]")
        length = v[0] if v else 20.0
        seed = int(v[1]) if len(v) > 1 else 1
        if not 1.0 <= length <= 2000.0:
            raise InputError(f"--road {text!r}: length must be 1–2000 m", "road")
        return iso8608(c, length, x0, seed)
    if kind == "sine":
        v = nums(2, 3, "sine:AMPLITUDE_m,WAVELENGTH_m[,LENGTH_m]")
        if v[1] <= 0 or (len(v) > 2 and v[2] <= 0):
            raise InputError(f"--road {text!r}: wavelength and length must be > 0", "road")
        return sine(v[0], v[1], v[2] if len(v) > 2 else 10 * v[1], x0)
    if kind == "flat":
        (ln,) = nums(0, 1, "flat[:LENGTH_m]") or [2.0]
        return Road("flat", np.array([-50.0, x0 + ln + 50.0]), np.zeros(2), x0, x0 + ln)
    raise InputError(f"--road {text!r}: unknown road {kind!r}; one of curb, drop, bump, "
                     "joints, iso8608, sine, flat", "road")


class Contact:
    """The contacts of circles with one road (segment data precomputed as Python floats: the
    window under one wheel holds a few segments, where plain loops beat array calls)."""

    def __init__(self, road: Road) -> None:
        x, y = road.x_m, road.y_m
        dx, dy = np.diff(x), np.diff(y)
        # a vertex is convex (a corner sticking up) when the road turns clockwise there
        cross = dx[:-1] * dy[1:] - dy[:-1] * dx[1:]
        self.x: list[float] = [float(v) for v in x]
        self.y: list[float] = [float(v) for v in y]
        self.dx: list[float] = [float(v) for v in dx]
        self.dy: list[float] = [float(v) for v in dy]
        self.len2: list[float] = [float(v) for v in dx**2 + dy**2]
        self.convex: list[bool] = [False, *[bool(c < -1e-15) for c in cross], False]

    def contacts(self, xc: float, yc: float, radius: float
                 ) -> list[tuple[float, float, float]]:
        """[(δ, nx, ny)] of the circle (centre (xc, yc), radius m) against the road."""
        x, y, dxs, dys, l2s = self.x, self.y, self.dx, self.dy, self.len2
        nseg = len(dxs)
        i0 = max(bisect.bisect_left(x, xc - radius) - 1, 0)
        i1 = min(bisect.bisect_right(x, xc + radius) + 1, nseg)
        r2 = radius * radius
        out: list[tuple[float, float, float]] = []
        for i in range(i0, i1):
            l2 = l2s[i]
            if l2 <= 0.0:
                continue
            ax, ay, dx, dy = x[i], y[i], dxs[i], dys[i]
            t = ((xc - ax) * dx + (yc - ay) * dy) / l2
            if 0.0 < t < 1.0:
                px, py = ax + t * dx, ay + t * dy
                d2 = (xc - px) ** 2 + (yc - py) ** 2
                if 0.0 < d2 < r2:
                    d = math.sqrt(d2)
                    out.append((radius - d, (xc - px) / d, (yc - py) / d))
        for j in range(max(i0, 1), min(i1 + 1, nseg)):
            if not self.convex[j]:
                continue
            vx, vy = x[j], y[j]
            d2 = (xc - vx) ** 2 + (yc - vy) ** 2
            if not 0.0 < d2 < r2:
                continue
            # the vertex counts only where the nearest point on both adjacent segments
            # clamps to it (outside both segments' interiors)
            ta = (xc - x[j - 1]) * dxs[j - 1] + (yc - y[j - 1]) * dys[j - 1]
            tb = (xc - vx) * dxs[j] + (yc - vy) * dys[j]
            if ta >= l2s[j - 1] and tb <= 0.0:
                d = math.sqrt(d2)
                out.append((radius - d, (xc - vx) / d, (yc - vy) / d))
        return out


def point_contacts(road: Road, xc: float, yc: float, radius: float, vx: float = 0.0
                   ) -> list[tuple[float, float, float, float]]:
    """A point follower (verification only): δ = z(x) − (y − R), normal vertical, the road
    point rising at z'(x) ẋ (the road's smooth form where it has one)."""
    if road.exact is not None:
        z, slope = road.exact(xc)
        d = z - (yc - radius)
        return [(d, 0.0, 1.0, slope * vx)] if d > 0 else []
    x, y = road.x_m, road.y_m
    i = min(max(int(np.searchsorted(x, xc)) - 1, 0), x.size - 2)
    slope = (y[i + 1] - y[i]) / (x[i + 1] - x[i]) if x[i + 1] > x[i] else 0.0
    z = y[i] + slope * (xc - x[i])
    d = float(z) - (yc - radius)
    return [(d, 0.0, 1.0, float(slope) * vx)] if d > 0 else []
