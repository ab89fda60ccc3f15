"""The spring definition of the Castigliano designer (docs/thesis.md §6) and its resolved geometry.

A spring is a planar curve through a start point, key points and an end point (the project's
chord-length cubic :class:`~inwheel.geometry.spline.Spline`), optional end slopes, a section
thickness t (in-plane height) and width b (out of plane), each constant, one value per point,
or given at arc-length stations, linearly interpolated in arc length; a support at each end
(``clamped``, ``pinned`` or ``free``) and point loads (force and/or moment).

Sign conventions: x, y in the drawing plane (mm), moments and rotations counter-clockwise
positive (N·mm, rad). Arc length s runs from the start point (s = 0) to the end point (s = L).
End slopes are the direction the curve *travels* at that end, in degrees from +x (this is not
the ANSYS "outward" convention of the wheel's spoke parametrization).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from inwheel.design import MIN_SECTION
from inwheel.errors import GeometryError, InputError
from inwheel.geometry.spline import Spline
from inwheel.materials import Material

#: the smallest shear coefficient κ accepted (shear area κ·A; 5e-324 gave a NaN compliance)
MIN_SHEAR_COEFFICIENT = 0.01

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

THIN_BEAM_LIMIT = 0.2  # t·|κ| above which the thin-beam energy (no curved-beam term) is rough


class Support(StrEnum):
    """Boundary condition at one end of a spring."""

    CLAMPED = "clamped"  # ux = uy = rotation = 0
    PINNED = "pinned"  # ux = uy = 0, rotation free (a pivot joint)
    FREE = "free"  # nothing held

    @property
    def constrained(self) -> tuple[int, ...]:
        """Indices into (ux, uy, rotation) held by this support."""
        return {Support.CLAMPED: (0, 1, 2), Support.PINNED: (0, 1), Support.FREE: ()}[self]


@dataclass(frozen=True)
class SectionLaw:
    """A section dimension along the spring (mm), piecewise linear in arc length.

    ``values`` with ``at=None``: one value = constant; one value per point of the spring
    (start, key points, end) = stations at those points. With ``at``: stations at those
    arc-length fractions (0 = start, 1 = end), increasing, same length as ``values``.
    """

    values: tuple[float, ...]
    at: tuple[float, ...] | None = None

    @staticmethod
    def constant(value: float) -> SectionLaw:
        return SectionLaw((float(value),))

    def validate(self, name: str, n_points: int) -> None:
        if len(self.values) == 0:
            raise InputError("needs at least one value (mm)", name)
        vals = np.asarray(self.values, dtype=float)
        bad = np.flatnonzero(~(np.isfinite(vals) & (vals > MIN_SECTION)))
        if bad.size:
            i = int(bad[0])
            where = "" if len(vals) == 1 else f" (station {i})"
            raise InputError(f"must be > {MIN_SECTION:g} mm, got {self.values[i]}{where}", name)
        if self.at is None:
            if len(vals) not in (1, n_points):
                raise InputError(
                    f"give one value or one per point ({n_points}), got {len(vals)}; or give "
                    "stations with 'at' (arc-length fractions)", name)
            return
        at = np.asarray(self.at, dtype=float)
        if at.shape != vals.shape:
            raise InputError(f"'at' has {at.size} stations but 'value' has {vals.size}", name)
        if at.size < 2 or at[0] != 0.0 or at[-1] != 1.0 or np.any(np.diff(at) <= 0):
            raise InputError(
                f"'at' must increase strictly from 0 to 1 (arc-length fractions), got "
                f"{list(self.at)}", name)

    def stations(self, knot_fractions: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(fractions, values) of the stations, arrays of the same length ≥ 1."""
        vals = np.asarray(self.values, dtype=float)
        if self.at is not None:
            return np.asarray(self.at, dtype=float), vals
        if vals.size == 1:
            return np.array([0.0, 1.0]), np.array([vals[0], vals[0]])
        return np.asarray(knot_fractions, dtype=float), vals


@dataclass(frozen=True)
class PointLoad:
    """A force (N) and/or moment (N·mm) at one point of the spring.

    The point is ``at`` (arc-length fraction, 0 = start, 1 = end) or ``point`` (index into the
    spring's points: 0 = start, -1 = end); exactly one of them.
    """

    force: tuple[float, float] = (0.0, 0.0)
    moment: float = 0.0
    at: float | None = None
    point: int | None = None

    @property
    def vector(self) -> FloatArray:
        """(Fx, Fy, M), shape (3,)."""
        return np.array([self.force[0], self.force[1], self.moment], dtype=float)


@dataclass(frozen=True)
class EnergyTerms:
    """Which strain-energy terms enter U (bending always; the thesis used bending only).

    ``shear_coefficient`` κ: shear area κ·A (5/6 for a rectangle). ``rel_tol``: target
    relative accuracy of the Gauss-Legendre integrals (each compliance term).
    """

    axial: bool = False
    shear: bool = False
    shear_coefficient: float = 5.0 / 6.0
    rel_tol: float = 1e-9

    def __post_init__(self) -> None:
        if not (MIN_SHEAR_COEFFICIENT <= self.shear_coefficient <= 1.0):
            raise InputError(f"must be in [{MIN_SHEAR_COEFFICIENT:g}, 1], got "
                             f"{self.shear_coefficient}", "analysis.shear_coefficient")
        if not (1e-14 <= self.rel_tol <= 1e-2):
            raise InputError(f"must be in [1e-14, 1e-2], got {self.rel_tol}",
                             "analysis.tolerance")

    @property
    def label(self) -> str:
        terms = ["bending"] + (["axial"] if self.axial else []) + (["shear"] if self.shear else [])
        return "+".join(terms)


@dataclass(frozen=True)
class SpringDef:
    """A planar spring: centerline, sections, material, supports and loads (mm, N, MPa)."""

    points: tuple[tuple[float, float], ...]  # start, key points..., end; (n, 2) mm
    thickness: SectionLaw  # in-plane section height t (mm)
    width: SectionLaw  # out-of-plane width b (mm)
    material: Material
    start: Support = Support.CLAMPED
    end: Support = Support.FREE
    start_slope_deg: float | None = None  # direction of travel at the start; None = natural
    end_slope_deg: float | None = None  # direction of travel at the end; None = natural
    loads: tuple[PointLoad, ...] = ()
    name: str = "spring"

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
            raise InputError(
                f"needs at least two [x, y] points (start and end), got {list(self.points)}",
                "points")
        if not np.all(np.isfinite(pts)):
            raise InputError("every coordinate must be a finite number (mm)", "points")
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        tol = 1e-9 * max(1.0, float(np.max(np.abs(pts))))
        if np.any(chords <= tol):
            i = int(np.argmin(chords))
            raise GeometryError(
                f"points {i} and {i + 1} coincide at {pts[i].tolist()}; consecutive points "
                "must be distinct", "points")
        self.thickness.validate("thickness", len(pts))
        self.width.validate("width", len(pts))
        for name in ("start_slope_deg", "end_slope_deg"):
            v = getattr(self, name)
            if v is not None and not math.isfinite(v):
                raise InputError(f"must be a finite angle in degrees, got {v}", name)
        for i, ld in enumerate(self.loads):
            where = f"loads[{i}]"
            if (ld.at is None) == (ld.point is None):
                raise InputError("give exactly one of 'at' (arc-length fraction) or 'point' "
                                 "(point index)", where)
            if ld.at is not None and not (0.0 <= ld.at <= 1.0):
                raise InputError(f"'at' must be an arc-length fraction in [0, 1], got {ld.at}",
                                 where)
            if ld.point is not None and not (-len(pts) <= ld.point < len(pts)):
                raise InputError(f"'point' must index the {len(pts)} points, got {ld.point}",
                                 where)
            if not np.all(np.isfinite(ld.vector)):
                raise InputError("force and moment must be finite numbers", where)
        check_constrained(self.start, self.end, pts[0], pts[-1])

    def replace(self, **changes: object) -> SpringDef:
        """A copy with some fields changed (validated again)."""
        from dataclasses import replace

        return replace(self, **changes)  # type: ignore[arg-type]


def check_constrained(start: Support, end: Support, a: FloatArray, b: FloatArray) -> None:
    """Raise unless the two supports hold all three planar rigid-body motions."""
    rows: list[FloatArray] = []
    for sup, p in ((start, a), (end, b)):
        # rigid motion (ux0, uy0, theta about the origin) moves point p by
        # (ux0 - theta*py, uy0 + theta*px, theta)
        rig = np.array([[1.0, 0.0, -p[1]], [0.0, 1.0, p[0]], [0.0, 0.0, 1.0]])
        rows.extend(rig[i] for i in sup.constrained)
    rank = np.linalg.matrix_rank(np.array(rows)) if rows else 0
    if rank < 3:
        raise InputError(
            f"the spring is unconstrained (start {start.value}, end {end.value}: "
            f"{3 - rank} rigid-body motion(s) free); clamp one end, or pin both ends",
            "start/end")


@dataclass(frozen=True)
class SpringGeometry:
    """A :class:`SpringDef` resolved: its spline, length, stations and load positions."""

    spring: SpringDef
    spline: Spline
    length: float  # mm
    knot_s: FloatArray  # (n_points,) arc length of the points (mm)
    thickness_s: FloatArray  # (m_t,) station arc lengths (mm)
    thickness_v: FloatArray  # (m_t,) values (mm)
    width_s: FloatArray  # (m_b,)
    width_v: FloatArray  # (m_b,)
    load_s: FloatArray  # (n_loads,) arc length of each load (mm)
    load_xy: FloatArray  # (n_loads, 2)
    load_f: FloatArray  # (n_loads, 3) (Fx, Fy, M)
    thickness_curvature: float  # max t·|κ| (thin-beam theory wants it small)
    breaks: FloatArray = field(repr=False)  # arc lengths where the integrand is not smooth

    def thickness_at(self, s: FloatArray) -> FloatArray:
        return np.interp(s, self.thickness_s, self.thickness_v)

    def width_at(self, s: FloatArray) -> FloatArray:
        return np.interp(s, self.width_s, self.width_v)

    def frame_at(self, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Points (n, 2) and unit tangents (n, 2) at arc lengths s (n,)."""
        t = self.spline.param_at(s)
        d = self.spline(t, 1)
        return self.spline(t), d / np.linalg.norm(d, axis=-1, keepdims=True)


def _unit(deg: float | None) -> FloatArray | None:
    if deg is None:
        return None
    a = math.radians(deg)
    return np.array([math.cos(a), math.sin(a)])


def build_geometry(spring: SpringDef) -> SpringGeometry:
    """Fit the spline and resolve stations and loads to arc lengths."""
    pts = np.asarray(spring.points, dtype=float)
    try:
        spline = Spline(pts, _unit(spring.start_slope_deg), _unit(spring.end_slope_deg))
    except GeometryError as exc:
        raise GeometryError(str(exc), "points") from exc
    L = spline.length
    knot_s = spline.arclength(spline.knots)
    knot_s[0], knot_s[-1] = 0.0, L
    frac = knot_s / L
    ts, tv = spring.thickness.stations(frac)
    ws, wv = spring.width.stations(frac)
    n = len(spring.loads)
    load_s = np.empty(n)
    for i, ld in enumerate(spring.loads):
        load_s[i] = knot_s[ld.point] if ld.point is not None else float(ld.at or 0.0) * L
    load_xy = spline.point_at(load_s) if n else np.zeros((0, 2))
    load_f = np.array([ld.vector for ld in spring.loads]).reshape(n, 3)
    breaks = np.unique(np.concatenate([knot_s, ts * L, ws * L, load_s, [0.0, L]]))
    # the thin-beam assumption: thickness small against the radius of curvature
    s_chk = np.linspace(0.0, L, 401)
    kappa = np.abs(spline.curvature_at(s_chk))
    ratio = float(np.max(kappa * np.interp(s_chk, ts * L, tv)))
    if ratio > THIN_BEAM_LIMIT:
        log.debug("%s: thickness/radius of curvature reaches %.2f", spring.name, ratio)
    return SpringGeometry(spring=spring, spline=spline, length=L, knot_s=knot_s,
                          thickness_s=ts * L, thickness_v=tv, width_s=ws * L, width_v=wv,
                          load_s=load_s, load_xy=load_xy, load_f=load_f,
                          thickness_curvature=ratio, breaks=breaks)
