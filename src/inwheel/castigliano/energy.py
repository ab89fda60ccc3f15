"""Complementary strain energy of a thin planar beam and its flexibility integrals.

For generalized forces f_P = (Fx, Fy, M) applied at points P of a spring held at its start,
the section at arc length s carries the resultants of the loads *outboard* of it (s_P > s):

    N(s) = F·t(s),   V(s) = F·n(s),   M(s) = M_P + (x_P − x(s)) F_y − (y_P − y(s)) F_x

(t the unit tangent, n = t turned +90°). The energy U = ∫ (M²/2EI + N²/2EA + V²/2κGA) ds is
a quadratic form in all f_P; the displacement conjugate to f_Q is, by Castigliano's theorem,
u_Q = ∂U/∂f_Q = Σ_P F_QP f_P with the flexibility blocks

    F_QP = ∫ B_Q(s)ᵀ diag(1/EA, 1/κGA, 1/EI) B_P(s) ds,

B_P(s) (3×3) the influence of a unit f_P on (N, V, M) at s (zero inboard of P). A unit
generalized force at Q is the dummy load. The integrals are Gauss-Legendre in arc length on
pieces between breakpoints (key points, section stations, load and query points), where the
integrand is smooth, with the number of sub-intervals doubled until every term changes by
less than the tolerance.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from inwheel.castigliano.model import EnergyTerms, SpringGeometry
from inwheel.errors import ConvergenceError

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

GAUSS_POINTS = 8
_GL_X, _GL_W = np.polynomial.legendre.leggauss(GAUSS_POINTS)
MAX_SUBDIVISIONS = 256


@dataclass(frozen=True)
class Quadrature:
    """Gauss-Legendre nodes along the spring with the section compliances there.

    All arrays have the node axis n first: s, w (mm), xy and tangent (n, 2),
    thickness, width (mm), EI (N·mm²), EA, GAs (N), and c = (1/EA, 1/GAs, 1/EI) per node
    (n, 3) with zeros for the terms that are off.
    """

    s: FloatArray
    w: FloatArray
    xy: FloatArray
    tangent: FloatArray
    thickness: FloatArray
    width: FloatArray
    EI: FloatArray
    EA: FloatArray
    GAs: FloatArray
    c: FloatArray
    subdivisions: int

    @property
    def n(self) -> int:
        return int(self.s.size)


def merge_breaks(breaks: FloatArray, length: float) -> FloatArray:
    b = np.unique(np.clip(np.concatenate([breaks, [0.0, length]]), 0.0, length))
    keep = np.concatenate([[True], np.diff(b) > 1e-9 * length])
    return b[keep]


def section_properties(geom: SpringGeometry, s: FloatArray, terms: EnergyTerms
                       ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """thickness, width, EI, EA, GAs at arc lengths s (rectangular section b × t)."""
    mat = geom.spring.material
    t = geom.thickness_at(s)
    b = geom.width_at(s)
    area = b * t
    EI = mat.E * b * t**3 / 12.0
    EA = mat.E * area
    GAs = terms.shear_coefficient * mat.G * area
    return t, b, EI, EA, GAs


def build_quadrature(geom: SpringGeometry, extra_breaks: FloatArray, terms: EnergyTerms,
                     subdivisions: int) -> Quadrature:
    """Nodes and weights: each piece between breakpoints cut into ``subdivisions`` equal
    sub-intervals, each with the 8-point Gauss-Legendre rule."""
    b = merge_breaks(np.concatenate([geom.breaks, extra_breaks]), geom.length)
    edges = np.concatenate(
        [np.linspace(b[i], b[i + 1], subdivisions + 1)[:-1] for i in range(b.size - 1)]
        + [b[-1:]])
    lo, hi = edges[:-1], edges[1:]
    half = 0.5 * (hi - lo)
    s = ((0.5 * (lo + hi))[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    w = (half[:, None] * _GL_W[None, :]).ravel()
    xy, tan = geom.frame_at(s)
    t, wd, EI, EA, GAs = section_properties(geom, s, terms)
    c = np.stack([1.0 / EA if terms.axial else np.zeros_like(s),
                  1.0 / GAs if terms.shear else np.zeros_like(s),
                  1.0 / EI], axis=1)
    return Quadrature(s=s, w=w, xy=xy, tangent=tan, thickness=t, width=wd, EI=EI, EA=EA,
                      GAs=GAs, c=c, subdivisions=subdivisions)


def influence(s: FloatArray, xy: FloatArray, tangent: FloatArray, point_s: FloatArray,
              point_xy: FloatArray) -> FloatArray:
    """B (k, n, 3, 3): (N, V, M) at the n sections per unit (Fx, Fy, M) at each of k points.

    A point's load acts on the sections inboard of it (s < s_P); at s = s_P itself it counts
    as inboard (the section just past the point), so a load at the start acts on nothing.
    """
    k, n = point_s.size, s.size
    B = np.zeros((k, n, 3, 3))
    tx, ty = tangent[:, 0], tangent[:, 1]
    B[:, :, 0, 0] = tx
    B[:, :, 0, 1] = ty
    B[:, :, 1, 0] = -ty
    B[:, :, 1, 1] = tx
    dx = point_xy[:, None, 0] - xy[None, :, 0]
    dy = point_xy[:, None, 1] - xy[None, :, 1]
    B[:, :, 2, 0] = -dy
    B[:, :, 2, 1] = dx
    B[:, :, 2, 2] = 1.0
    mask = s[None, :] < point_s[:, None]
    return B * mask[:, :, None, None]


def flexibility(quad: Quadrature, point_s: FloatArray, point_xy: FloatArray) -> FloatArray:
    """F (3k, 3k): u_Q = Σ_P F_QP f_P for the spring clamped at its start (see module doc)."""
    B = influence(quad.s, quad.xy, quad.tangent, point_s, point_xy)
    k = point_s.size
    WB = B * (quad.w[:, None] * quad.c)[None, :, :, None]
    F = np.einsum("pnia,qnib->paqb", B, WB, optimize=True)
    F = 0.5 * (F + F.transpose(2, 3, 0, 1))
    return F.reshape(3 * k, 3 * k)


def _relative_change(F_old: FloatArray, F_new: FloatArray) -> float:
    d = np.sqrt(np.abs(np.diag(F_new)))
    scale = np.outer(d, d)
    ok = scale > 0
    if not np.any(ok):
        return 0.0
    return float(np.max(np.abs(F_new - F_old)[ok] / scale[ok]))


def converged_flexibility(geom: SpringGeometry, point_s: FloatArray, point_xy: FloatArray,
                          terms: EnergyTerms, start_subdivisions: int = 2
                          ) -> tuple[FloatArray, Quadrature, float]:
    """Flexibility of the k points with the rule refined until converged.

    Returns (F, quadrature used, estimated relative error): the error is the largest change of
    any term F_ij, relative to sqrt(F_ii F_jj), between the last two refinements.
    """
    m = start_subdivisions
    quad = build_quadrature(geom, point_s, terms, m)
    F = flexibility(quad, point_s, point_xy)
    _check_finite(F, geom)
    while True:
        m2 = 2 * m
        quad2 = build_quadrature(geom, point_s, terms, m2)
        F2 = flexibility(quad2, point_s, point_xy)
        err = _relative_change(F, F2)
        m, quad, F = m2, quad2, F2
        if err <= terms.rel_tol or m >= MAX_SUBDIVISIONS:
            break
    if err > terms.rel_tol:
        log.warning("%s: quadrature reached %d sub-intervals per piece with estimated "
                    "relative error %.1e > tolerance %.1e", geom.spring.name, m, err,
                    terms.rel_tol)
    log.debug("%s: quadrature %d nodes, error estimate %.1e", geom.spring.name, quad.n, err)
    _check_finite(F, geom)
    return F, quad, err


def _check_finite(F: FloatArray, geom: SpringGeometry) -> None:
    """A flexibility with NaN or inf (a centerline with a cusp, where its tangent vanishes and
    the curvature is infinite, e.g. an end on top of the start; or sections so small that the
    integrals overflow) is a :class:`~inwheel.errors.ConvergenceError`, never a result (an SVD
    traceback or a NaN compliance before)."""
    if not np.all(np.isfinite(F)):
        raise ConvergenceError(
            f"spring {geom.spring.name!r}: the result is not finite (its flexibility "
            "integrals): the centerline may have a cusp (points on top of each other or "
            "doubling back) or the section is too small for the numbers; move the points apart "
            "or change the section")
