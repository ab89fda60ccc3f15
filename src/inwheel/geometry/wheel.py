"""The patterned wheel: N_SPK copies of the spring about the centre, and the geometry checks
(each with its own message): a spring leaving the annulus, an outline crossing itself,
adjacent outlines touching or closer than the minimum clearance."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from inwheel.design import Design
from inwheel.errors import GeometryError
from inwheel.geometry.spoke import Spoke, build_spoke

FloatArray = NDArray[np.float64]


def rotation(angle: float) -> FloatArray:
    """2×2 rotation matrix."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class WheelGeometry:
    """The wheel: ``spoke`` (spring 0, rim keypoint on +x), ``n_spokes`` copies at
    ``pitch = 2π/N`` (rad); body radii (mm); ``clearance``: the measured smallest gap between
    adjacent springs' outlines in the free annulus (mm, inf for one spring);
    ``min_radius``/``max_radius``: the centerline's radial extent (mm)."""

    spoke: Spoke
    n_spokes: int
    hub_radius: float
    rim_radius: float
    hub_body_radius: float
    rim_body_radius: float
    clearance: float
    min_radius: float
    max_radius: float

    @property
    def pitch(self) -> float:
        return 2.0 * math.pi / self.n_spokes

    def spoke_angles(self) -> FloatArray:
        """Angle of spring k's frame (rad), shape (N,)."""
        return np.arange(self.n_spokes) * self.pitch

    def outlines(self, n: int = 200) -> list[FloatArray]:
        """Every spring's outline polygon in the wheel frame."""
        base = self.spoke.outline(n)
        return [base @ rotation(a).T for a in self.spoke_angles()]

    def centerlines(self, n: int = 200) -> list[FloatArray]:
        base = self.spoke.centerline(n)
        return [base @ rotation(a).T for a in self.spoke_angles()]


def _segments_cross(poly: FloatArray) -> tuple[int, int] | None:
    """First pair of non-adjacent crossing edges of a closed polygon, else None."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    n = len(a)

    def orient(p: FloatArray, q: FloatArray, r: FloatArray) -> FloatArray:
        return np.asarray((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1])
                          - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))

    A, B = a[:, None, :], b[:, None, :]
    C, D = a[None, :, :], b[None, :, :]
    o1, o2 = orient(A, B, C), orient(A, B, D)
    o3, o4 = orient(C, D, A), orient(C, D, B)
    cross = (o1 * o2 < 0) & (o3 * o4 < 0)
    idx = np.arange(n)
    gap = np.abs(idx[:, None] - idx[None, :])
    cross &= (gap > 1) & (gap < n - 1)
    hits = np.argwhere(np.triu(cross))
    return (int(hits[0, 0]), int(hits[0, 1])) if len(hits) else None


def build_wheel(design: Design, check: bool = True) -> WheelGeometry:
    """The wheel geometry of ``design``; with ``check`` raise :class:`GeometryError` for a
    spring outside the annulus, a self-crossing outline or springs too close."""
    spoke = build_spoke(design)
    w = design.wheel
    n_s = 801
    s = np.linspace(0.0, spoke.length, n_s)
    c = spoke.spline.point_at(s)
    r = np.hypot(c[:, 0], c[:, 1])
    tol = 1e-6 * w.rim_radius
    if check:
        i_out = int(np.argmax(r))
        if r[i_out] > w.rim_radius + tol:
            raise GeometryError(
                f"the spring leaves the annulus: its centerline reaches radius {r[i_out]:.3f} "
                f"mm at {s[i_out]:.2f} mm along it, outside the rim radius {w.rim_radius}; "
                "reduce the offset (M_V) or change the end slopes")
        i_in = int(np.argmin(r))
        if r[i_in] < w.hub_radius - tol:
            raise GeometryError(
                f"the spring leaves the annulus: its centerline dips to radius {r[i_in]:.3f} "
                f"mm at {s[i_in]:.2f} mm along it, inside the hub radius {w.hub_radius}; "
                "change the offset (M_V), the length fraction (L_R) or the end slopes")
        kappa = spoke.spline.curvature_at(s)
        half = 0.5 * spoke.height_at(s)
        bad = np.abs(kappa) * half
        i_k = int(np.argmax(bad))
        if bad[i_k] >= 1.0:
            raise GeometryError(
                f"the spring's outline crosses itself at {s[i_k]:.2f} mm along it: the "
                f"centerline's bend radius {1 / abs(kappa[i_k]):.3f} mm is smaller than half "
                f"the section height {half[i_k]:.3f} mm; thin the section or smooth the shape")
        hit = _segments_cross(spoke.outline(300))
        if hit is not None:
            raise GeometryError(
                "the spring's outline crosses itself (its two sides meet); thin the section or "
                "open the spring's bend")
    clearance = math.inf
    if w.n_spokes > 1:
        poly = spoke.outline(600)
        # densify the outline's edges so the point-set distance resolves the gap to ~0.05 mm
        seg = np.roll(poly, -1, axis=0) - poly
        steps = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / 0.05).astype(int))
        dense = np.concatenate([poly[i] + np.outer(np.arange(k) / k, seg[i])
                                for i, k in enumerate(steps)])
        rr = np.hypot(dense[:, 0], dense[:, 1])
        free = dense[(rr > w.hub_body + 1e-9) & (rr < w.rim_body - 1e-9)]
        if len(free):
            other = free @ rotation(2.0 * math.pi / w.n_spokes).T
            dist, _ = cKDTree(free).query(other)
            clearance = float(np.min(dist))
            # crossing outlines: a point of one inside the other polygon
            if check and clearance >= w.min_clearance:
                from matplotlib.path import Path as MplPath

                inside = MplPath(poly).contains_points(other)
                if np.any(inside):
                    clearance = 0.0
        if check and clearance < w.min_clearance:
            raise GeometryError(
                f"adjacent springs come {clearance:.3f} mm apart (their outlines "
                f"{'touch' if clearance < 1e-6 else 'are too close'}); the minimum clearance is "
                f"{w.min_clearance} mm (wheel.min_clearance). Use fewer springs, thinner "
                "sections, or a smaller offset")
    return WheelGeometry(spoke=spoke, n_spokes=w.n_spokes, hub_radius=w.hub_radius,
                         rim_radius=w.rim_radius, hub_body_radius=w.hub_body,
                         rim_body_radius=w.rim_body, clearance=clearance,
                         min_radius=float(r.min()), max_radius=float(r.max()))
