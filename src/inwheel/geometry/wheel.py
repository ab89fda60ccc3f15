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
    return np.array([[c, -s], [s, c]], dtype=np.float64)


@dataclass(frozen=True)
class WheelGeometry:
    """The wheel: ``spoke`` (spring 0, rim keypoint on +x), ``n_spokes`` copies at
    ``pitch = 2π/N`` (rad); the design's radii (mm, under their design-field names).
    Measured: ``clearance_mm``, the smallest gap between adjacent springs' outlines in the
    free annulus (inf for one spring); ``min_radius_mm``/``max_radius_mm``: the centerline's
    radial extent."""

    spoke: Spoke
    n_spokes: int
    hub_radius: float
    rim_radius: float
    hub_body_radius: float
    rim_body_radius: float
    clearance_mm: float
    min_radius_mm: float
    max_radius_mm: float

    @property
    def pitch(self) -> float:
        return 2.0 * math.pi / self.n_spokes

    def spoke_angles(self) -> FloatArray:
        """Angle of spring k's frame (rad), shape (N,)."""
        return np.arange(self.n_spokes, dtype=np.float64) * self.pitch

    def outlines(self, n: int = 200) -> list[FloatArray]:
        """Every spring's outline polygon in the wheel frame."""
        base = self.spoke.outline(n)
        return [base @ rotation(a).T for a in self.spoke_angles()]

    def centerlines(self, n: int = 200) -> list[FloatArray]:
        base = self.spoke.centerline(n)
        return [base @ rotation(a).T for a in self.spoke_angles()]


def _outline_overlap(spoke: Spoke) -> float | None:
    """Arc length where two distant parts of the spring's outline overlap (the section
    footprints of centerline points far apart along the arc intersect), else None."""
    n = max(200, int(spoke.length / 0.25))
    t = np.linspace(0.0, float(spoke.spline.knots[-1]), n)
    s = spoke.spline.arclength(t)
    c = spoke.spline(t)
    h = spoke.height_at(s)
    hmax = float(h.max())
    pairs = cKDTree(c).query_pairs(hmax, output_type="ndarray")
    if len(pairs) == 0:
        return None
    i, j = pairs[:, 0], pairs[:, 1]
    far = np.abs(s[i] - s[j]) > 2.0 * hmax
    dist = np.linalg.norm(c[i] - c[j], axis=1)
    hit = far & (dist < 0.5 * (h[i] + h[j]))
    return float(s[i[hit][0]]) if np.any(hit) else None


def _polyline_distance(points: FloatArray, poly: FloatArray, bound: float = math.inf
                       ) -> tuple[FloatArray, NDArray[np.intp], NDArray[np.bool_]]:
    """Distance from each point to the closed polygon ``poly`` (exact point-to-segment on the
    two edges beside the nearest vertex), that nearest vertex, and whether it was found: only
    points with a vertex within ``bound`` are resolved (the others get ``inf`` and vertex 0)."""
    dk, k = cKDTree(poly).query(points, distance_upper_bound=bound)
    n = len(poly)
    found = np.isfinite(dk)
    k = np.where(found, k, 0)
    best = np.full(len(points), np.inf)
    for a_idx, b_idx in ((k, (k + 1) % n), ((k - 1) % n, k)):
        a, b = poly[a_idx], poly[b_idx]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", points - a, ab)
                    / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * ab), axis=1))
    return np.where(found, best, np.inf), k, found


def _clearance(points: FloatArray, poly: FloatArray, counts: NDArray[np.bool_]) -> float:
    """The smallest :func:`_polyline_distance` of ``points`` whose nearest vertex of ``poly``
    ``counts`` (inf when none does). The nearest-vertex search is bounded (a k-d tree search
    for points far from a long, thin outline visits most of it: 40 s for an 8 m spring): a
    bound from a coarse sample, widened until the points left out cannot be nearer — a point
    whose nearest vertex is beyond the bound is at least bound − (longest edge)/2 away."""
    half = 0.5 * float(np.max(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1)))
    sub_p = points[:: max(1, len(points) // 400)]
    sub_v = poly[:: max(1, len(poly) // 400)]
    bound = float(cKDTree(sub_v).query(sub_p)[0].min()) + 4.0 * half
    while True:
        dist, k, found = _polyline_distance(points, poly, bound)
        d = dist[found & counts[k]]
        m = float(d.min()) if len(d) else math.inf
        if m <= bound - half or np.all(found):
            return m
        bound = 4.0 * bound + half if bound < 1e12 else math.inf


def build_wheel(design: Design, check: bool = True) -> WheelGeometry:
    """The wheel geometry of ``design``; with ``check`` raise :class:`GeometryError` for a
    spring outside the annulus, a self-crossing outline or springs too close."""
    spoke = build_spoke(design)
    w = design.wheel
    n_s = 401
    tq = np.linspace(0.0, float(spoke.spline.knots[-1]), n_s)
    s = spoke.spline.arclength(tq)
    c = spoke.spline(tq)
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
        d1, d2 = spoke.spline(tq, 1), spoke.spline(tq, 2)
        kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
        half = 0.5 * spoke.height_at(s)
        bad = np.abs(kappa) * half
        i_k = int(np.argmax(bad))
        if bad[i_k] >= 1.0:
            raise GeometryError(
                f"the spring's outline crosses itself at {s[i_k]:.2f} mm along it: the "
                f"centerline's bend radius {1 / abs(kappa[i_k]):.3f} mm is smaller than half "
                f"the section height {half[i_k]:.3f} mm; thin the section or smooth the shape")
        where = _outline_overlap(spoke)
        if where is not None:
            raise GeometryError(
                f"the spring's outline crosses itself near {where:.2f} mm along it (two parts "
                "of the spring overlap); thin the section or open the spring's bend")
    clearance = math.inf
    if w.n_spokes > 1:
        t_end = float(spoke.spline.knots[-1])
        poly, _ = spoke.outline_at_params(
            np.linspace(0.0, t_end, max(200, int(spoke.length / 0.5))))
        rr = np.hypot(poly[:, 0], poly[:, 1])
        in_free = (rr > w.hub_body + 1e-9) & (rr < w.rim_body - 1e-9)
        # the neighbour's outline, finely sampled (0.1 mm), against this one's edges
        fine, _ = spoke.outline_at_params(
            np.linspace(0.0, t_end, max(400, int(spoke.length / 0.1))))
        other = fine @ rotation(2.0 * math.pi / w.n_spokes).T
        ro = np.hypot(other[:, 0], other[:, 1])
        o_free = other[(ro > w.hub_body + 1e-9) & (ro < w.rim_body - 1e-9)]
        if len(o_free) and np.any(in_free):
            # only distances to the part of this spring in the free annulus count
            clearance = _clearance(o_free, poly, in_free)
            # crossing outlines put a 0.1 mm-spaced sample within 0.05 mm of the other
            # outline; only a gap that small needs the inside test
            if check and clearance < 0.1:
                from matplotlib.path import Path as MplPath

                # only points near this outline can be inside it (within a section height
                # and an edge of a vertex): the inside test of all of them took minutes for
                # long springs (O(points x vertices))
                reach = float(np.max(spoke.height_at(s))) + float(np.max(np.linalg.norm(
                    np.diff(poly, axis=0, append=poly[:1]), axis=1)))
                near = _polyline_distance(o_free, poly, reach)[2]
                if np.any(MplPath(poly).contains_points(o_free[near])):
                    clearance = 0.0
        if check and clearance < w.min_clearance:
            raise GeometryError(
                f"adjacent springs come {clearance:.3f} mm apart (their outlines "
                f"{'touch' if clearance < 1e-6 else 'are too close'}); the minimum clearance is "
                f"{w.min_clearance} mm (wheel.min_clearance). Use fewer springs, thinner "
                "sections, or a smaller offset")
    return WheelGeometry(spoke=spoke, n_spokes=w.n_spokes, hub_radius=w.hub_radius,
                         rim_radius=w.rim_radius, hub_body_radius=w.hub_body,
                         rim_body_radius=w.rim_body, clearance_mm=clearance,
                         min_radius_mm=float(r.min()), max_radius_mm=float(r.max()))
