"""One spring ("spoke"): keypoints from the thesis parametrization, centerline, height law,
outline, and where the flexible part begins and ends at the joints.

The spring is drawn in the wheel frame with its rim keypoint on +x (thesis §2). Arc length s runs
from the rim keypoint (s = 0) to the hub keypoint (s = length).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from inwheel.design import RELAXED, Design
from inwheel.errors import GeometryError
from inwheel.geometry.section import HeightLaw
from inwheel.geometry.spline import Spline

FloatArray = NDArray[np.float64]

# O'Donnell (1960): a beam of height H built into an elastic half-plane (plane stress) turns
# at its root by θ = (16.67/π) M/(E B H²): the bending compliance of 16.67/(12π) H of beam
ROOT_LENGTH = 16.67 / (12.0 * math.pi)


@dataclass(frozen=True)
class Spoke:
    """A spring's geometry.

    ``keypoints``: (k, 2) points the centerline interpolates (rim first), mm.
    ``spline``: the centerline. ``height``: the section-height law. ``width``: B (mm).
    ``rim_pin``/``hub_pin``: joint points (the keypoints), mm.
    ``s_rim``/``s_hub``: arc length where the flexible part starts/ends: the spring between the
    rim keypoint and ``s_rim`` (and between ``s_hub`` and the hub keypoint) is rigid — inside the
    body's material for an embedded fixed joint, or within RJ of the pin for a revolute joint.
    ``hub_joint``/``rim_joint``: "fixed" or "revolute".
    ``root_rim``/``root_hub``: the ``fused`` clamp's root compliance as an extra bending
    length (mm) at that clamp (0 for the other readings): the rotation of a beam built into
    an elastic half-plane, θ = (16.67/π) M/(E B H²) (O'Donnell 1960), is the rotation of
    a beam of length 16.67 H/(12π) = 0.442 H; the beam model adds it to the end element.
    """

    keypoints: FloatArray
    spline: Spline
    height: HeightLaw
    width: float
    rim_pin: FloatArray
    hub_pin: FloatArray
    s_rim: float
    s_hub: float
    rim_joint: str
    hub_joint: str
    clamp: str
    root_rim: float = 0.0
    root_hub: float = 0.0

    @property
    def length(self) -> float:
        """Centerline arc length, keypoint to keypoint (mm)."""
        return self.spline.length

    @property
    def flexible_length(self) -> float:
        """Arc length of the flexible part (mm)."""
        return self.s_hub - self.s_rim

    def height_at(self, s: ArrayLike) -> FloatArray:
        """Section height (mm) at arc length s."""
        return self.height(np.asarray(s, dtype=float) / self.length)

    def centerline(self, n: int = 200) -> FloatArray:
        """n points along the whole centerline, equally spaced in arc length, shape (n, 2)."""
        return self.spline.sample(n)

    def outline(self, n: int = 200, s0: float | None = None,
                s1: float | None = None) -> FloatArray:
        """The spring's outline (centerline ± H/2 along the normal) as a closed polygon,
        counter-clockwise, shape (2n, 2): left side rim→hub then right side hub→rim."""
        a = 0.0 if s0 is None else s0
        b = self.length if s1 is None else s1
        s = np.linspace(a, b, n)
        c, nrm = self.spline.frame_at(s)
        h = 0.5 * self.height_at(s)[:, None]
        left = c + h * nrm
        right = c - h * nrm
        poly = np.concatenate([right, left[::-1]])
        return poly if _signed_area(poly) > 0 else poly[::-1]

    def outline_at_params(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Outline polygon (CCW, (2m, 2)) from centerline parameters t (m,), with the arc
        length of every polygon vertex's centerline point (2m,). Cheaper than
        :meth:`outline` (no arc-length inversion); used by the geometry checks."""
        c = self.spline(t)
        d1 = self.spline(t, 1)
        d1 = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
        nrm = np.stack([-d1[:, 1], d1[:, 0]], axis=1)
        s = self.spline.arclength(t)
        h = 0.5 * self.height_at(s)[:, None]
        poly = np.concatenate([c - h * nrm, (c + h * nrm)[::-1]])
        ss = np.concatenate([s, s[::-1]])
        if _signed_area(poly) < 0:
            return poly[::-1], ss[::-1]
        return poly, ss

    def mirrored(self) -> Spoke:
        """Mirror image about the x axis (for symmetry tests)."""
        flip = np.array([1.0, -1.0])
        sp = self.spline
        st = None if sp.start_tangent is None else np.asarray(sp.start_tangent) * flip
        en = None if sp.end_tangent is None else np.asarray(sp.end_tangent) * flip
        return Spoke(
            keypoints=self.keypoints * flip,
            spline=Spline(sp.points * flip, st, en, sp.tangent_scale),
            height=self.height, width=self.width, rim_pin=self.rim_pin * flip,
            hub_pin=self.hub_pin * flip, s_rim=self.s_rim, s_hub=self.s_hub,
            rim_joint=self.rim_joint, hub_joint=self.hub_joint, clamp=self.clamp,
            root_rim=self.root_rim, root_hub=self.root_hub)


def _signed_area(poly: FloatArray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def keypoints(design: Design) -> tuple[FloatArray, FloatArray | None, FloatArray | None, int]:
    """Keypoints (rim → hub), start and end travel directions (None = relaxed end) and the
    index of the dominating point, from the thesis parametrization (docs/thesis.md §2)."""
    w, sp = design.wheel, design.spoke
    phi = math.radians(sp.phi)
    k1 = np.array([w.rim_radius, 0.0])
    k3 = np.array([w.hub_radius * math.cos(phi), w.hub_radius * math.sin(phi)])
    d13 = float(np.linalg.norm(k1 - k3))
    if d13 < 1e-9 * w.rim_radius:
        raise GeometryError("hub and rim keypoints coincide (a degenerate keypoint layout)",
                            "spoke.phi")
    if sp.via:
        inner = [np.array(p, dtype=float) for p in sp.via]
        dom = 1 + len(inner) // 2 if len(inner) % 2 else len(inner) // 2
    else:
        salpha = (k3[1] - k1[1]) / d13
        calpha = (k1[0] - k3[0]) / d13
        k2 = k3 + sp.length_fraction * (k1 - k3) + sp.offset * np.array([salpha, calpha])
        inner = [k2]
        dom = 1
    pts = [k1, *inner, k3]
    start = end = None
    if sp.slope_rim != RELAXED:
        a = math.radians(sp.slope_rim)
        start = -np.array([math.cos(a), -math.sin(a)])  # leaves opposite the outward vector
    if sp.slope_hub != RELAXED:
        a = math.radians(sp.phi + sp.slope_hub)
        end = np.array([-math.cos(a), -math.sin(a)])  # arrives along the outward vector
    # a negative end slope: an extra keypoint at fraction S_R of the chord from that end
    if sp.slope_rim < 0:
        pts.insert(1, k1 + sp.extra_fraction * (k3 - k1))
        dom += 1
    if sp.slope_hub < 0:
        pts.insert(len(pts) - 1, k3 + sp.extra_fraction * (k1 - k3))
    return np.array(pts), start, end, dom


def _same_curve(spline: Spline, pts: FloatArray, start: FloatArray | None,
                end: FloatArray | None, scale: float) -> bool:
    def eq(a: FloatArray | None, b: FloatArray | None) -> bool:
        return (a is None and b is None) or (a is not None and b is not None
                                             and np.array_equal(a, b))
    return (spline.points.shape == pts.shape and np.array_equal(spline.points, pts)
            and eq(spline.start_tangent, start) and eq(spline.end_tangent, end)
            and spline.tangent_scale == scale)


def build_spoke(design: Design, centerline: Spline | None = None) -> Spoke:
    """The spring of ``design`` with its clamp points; raises :class:`GeometryError`.
    ``centerline``: a spline to reuse when it interpolates the same keypoints with the same
    ends (a change of the heights only: the design sensitivities), built anew otherwise."""
    pts, start, end, dom = keypoints(design)
    scale = design.spoke.tangent_scale
    if centerline is not None and _same_curve(centerline, pts, start, end, scale):
        spline = centerline
    else:
        spline = Spline(pts, start, end, scale)
    total = spline.length
    fr_dp = float(spline.arclength(spline.knots[dom])) / total
    law = HeightLaw(design.spoke.heights.resolved(), fr_dp)
    j, w = design.joints, design.wheel
    tt, xy = spline.scan
    k1, k3 = pts[0], pts[-1]
    origin = np.zeros(2)

    def exit_s(center: FloatArray, radius: float, inside_is_outer: bool,
               from_end: bool) -> float:
        """Arc length where the centerline, walking from the rim (or, ``from_end``, the hub)
        keypoint, first leaves the region |x − center| ≥ radius (``inside_is_outer``) or
        |x − center| < radius; refined by Brent's method on the spline parameter."""
        dist = np.hypot(xy[:, 0] - center[0], xy[:, 1] - center[1])
        tol = 1e-9 * max(radius, 1.0)
        inside = dist >= radius - tol if inside_is_outer else dist <= radius + tol
        out = np.nonzero(~inside)[0]
        if len(out) == 0:
            raise GeometryError("the whole spring lies inside a joint region")
        i = int(out[-1] if from_end else out[0])
        if (i == len(tt) - 1) if from_end else (i == 0):
            return total if from_end else 0.0
        a, b = (tt[i], tt[i + 1]) if from_end else (tt[i - 1], tt[i])

        def f(ti: float) -> float:
            p = spline(ti)
            return float(math.hypot(p[0] - center[0], p[1] - center[1])) - radius

        fa, fb = f(a), f(b)
        if fa * fb > 0:  # the crossing is within the tolerance of a scan point (tiny radius)
            return float(spline.arclength(a if abs(fa) <= abs(fb) else b))
        return float(spline.arclength(brentq(f, a, b, xtol=1e-12)))

    def fused_s(radius: float, outer: bool, from_end: bool) -> float:
        """Arc length of the ``fused`` clamp: walking from the rim (or, ``from_end``, the hub)
        keypoint, where the gap between the near fibre (centerline ± H/2 along the normal,
        the one nearer the body) and the body circle first exceeds ``wedge_gap`` × H; the
        rim body is outside (``outer``), the hub body inside its circle."""
        s_all, d1 = spline.scan_frame
        c = xy
        nrm = np.stack([-d1[:, 1], d1[:, 0]], axis=1)
        h = 0.5 * law(s_all / total)[:, None]
        ra = np.linalg.norm(c + h * nrm, axis=1)
        rb = np.linalg.norm(c - h * nrm, axis=1)
        hh = 2.0 * h[:, 0]
        gap = (radius - np.maximum(ra, rb)) if outer else (np.minimum(ra, rb) - radius)
        excess = gap - j.wedge_gap * hh  # > 0: free of the body and of the stiff wedge
        out = np.nonzero(excess > 0)[0]
        if len(out) == 0:
            raise GeometryError("the whole spring lies inside a joint region")
        i = int(out[-1] if from_end else out[0])
        if (i == len(tt) - 1) if from_end else (i == 0):
            return total if from_end else 0.0
        a, b = (i, i + 1) if from_end else (i - 1, i)
        # linear interpolation of the excess between the scan points (801 of them: the
        # position error is far below the beam mesh's spacing)
        f = excess[a] / (excess[a] - excess[b])
        return float(s_all[a] + f * (s_all[b] - s_all[a]))

    root_rim = root_hub = 0.0
    # rim end
    if design.joints.rim == "revolute":
        s_rim = exit_s(k1, j.pin_radius, False, False)
    elif j.clamp in ("embedded", "fused"):
        if w.rim_body > w.rim_radius + 1e-9:
            raise GeometryError(
                f"the rim body's inner radius {w.rim_body} is larger than the rim keypoint "
                f"radius {w.rim_radius}: the spring does not reach the rim",
                "wheel.rim_body_radius")
        if j.clamp == "embedded":
            s_rim = exit_s(origin, w.rim_body, True, False)
        else:
            s_rim = fused_s(w.rim_body, True, False)
            root_rim = ROOT_LENGTH * float(law(s_rim / total))
    else:
        s_rim = 0.0
    # hub end
    if design.joints.hub == "revolute":
        s_hub = exit_s(k3, j.pin_radius, False, True)
    elif j.clamp in ("embedded", "fused"):
        if w.hub_body < w.hub_radius - 1e-9:
            raise GeometryError(
                f"the hub body's radius {w.hub_body} is smaller than the hub keypoint radius "
                f"{w.hub_radius}: the spring does not reach the hub", "wheel.hub_body_radius")
        if j.clamp == "embedded":
            s_hub = exit_s(origin, w.hub_body, False, True)
        else:
            s_hub = fused_s(w.hub_body, False, True)
            root_hub = ROOT_LENGTH * float(law(s_hub / total))
    else:
        s_hub = total
    if s_hub - s_rim < 0.1 * total:
        raise GeometryError(
            f"only {s_hub - s_rim:.2f} mm of the {total:.2f} mm spring is flexible between the "
            "joint regions; reduce the pin radius or the body radii")
    return Spoke(keypoints=pts, spline=spline, height=law, width=design.wheel.width,
                 rim_pin=k1, hub_pin=k3, s_rim=s_rim, s_hub=s_hub,
                 rim_joint=design.joints.rim, hub_joint=design.joints.hub, clamp=j.clamp,
                 root_rim=root_rim, root_hub=root_hub)
