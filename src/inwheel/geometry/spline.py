"""A planar interpolating cubic spline parametrized by cumulative chord length.

This is the project's reading of ANSYS ``BSPLIN`` (thesis §2): a C2 cubic through the keypoints,
parameter t = cumulative chord length (mm), with either a prescribed first derivative at an end
(``dX/dt = tangent_scale * unit_tangent``) or a natural end (zero second derivative, the
"relaxed" slope 360). With t measured in chord length, ``tangent_scale = 1`` means "a unit
tangent per unit chord length", the default; ANSYS does not document how it scales its end
vectors, so the scale is exposed.

Arc length s(t) is integrated with Gauss-Legendre quadrature (accurate to ~1e-12 relative for
these curves) and inverted with Newton's method, so points at given arc length are exact to
round-off, not to a sampling table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from inwheel.errors import GeometryError

FloatArray = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_SUBDIV = 32  # sub-intervals per knot interval for the arc-length table
SCAN = 801  # samples of Spline.scan (a clamp point's search, before a root refinement)


@dataclass(frozen=True)
class Spline:
    """Cubic through ``points`` (shape (n, 2), mm), chord-length parametrized.

    ``start_tangent`` / ``end_tangent``: direction the curve travels at its first / last point
    (shape (2,), any length; normalized internally), or ``None`` for a natural end.
    ``tangent_scale``: |dX/dt| imposed at a tangent end (1 = unit tangent per unit chord).
    """

    points: FloatArray
    start_tangent: FloatArray | None = None
    end_tangent: FloatArray | None = None
    tangent_scale: float = 1.0
    _cs: CubicSpline = field(init=False, repr=False, compare=False)
    _t_table: FloatArray = field(init=False, repr=False, compare=False)
    _s_table: FloatArray = field(init=False, repr=False, compare=False)
    _dtds: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
            raise GeometryError(f"a spline needs at least two 2-D points, got shape {pts.shape}")
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(chords <= 1e-9 * max(1.0, float(np.max(np.abs(pts))))):
            i = int(np.argmin(chords))
            raise GeometryError(
                f"keypoints {i} and {i + 1} coincide ({pts[i].round(4).tolist()}); "
                "move them apart (a degenerate keypoint layout)"
            )
        if not (np.isfinite(self.tangent_scale) and self.tangent_scale > 0):
            raise GeometryError(f"tangent_scale must be > 0, got {self.tangent_scale}")
        t = np.concatenate([[0.0], np.cumsum(chords)])
        bc: list[tuple[int, FloatArray]] = []
        for tan in (self.start_tangent, self.end_tangent):
            if tan is None:
                bc.append((2, np.zeros(2)))
            else:
                v = np.asarray(tan, dtype=float)
                n = float(np.hypot(v[0], v[1]))
                if n == 0.0:
                    raise GeometryError("an end tangent has zero length")
                bc.append((1, self.tangent_scale * v / n))
        if len(pts) == 2 and all(b[0] == 2 for b in bc):
            bc = [(2, np.zeros(2)), (2, np.zeros(2))]
        cs = CubicSpline(t, pts, axis=0, bc_type=(bc[0], bc[1]))
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "_cs", cs)
        # arc-length table at sub-interval ends, each sub-interval by 8-point Gauss-Legendre
        edges = np.concatenate(
            [np.linspace(t[i], t[i + 1], _SUBDIV + 1)[:-1] for i in range(len(t) - 1)]
            + [t[-1:]]
        )
        a, b = edges[:-1], edges[1:]
        half = 0.5 * (b - a)
        tq = (0.5 * (a + b))[:, None] + half[:, None] * _GL_X[None, :]
        speed = np.linalg.norm(cs(tq.ravel(), 1), axis=1).reshape(tq.shape)
        ds = half * (speed @ _GL_W)
        object.__setattr__(self, "_t_table", edges)
        object.__setattr__(self, "_dtds", 1.0 / np.linalg.norm(cs(edges, 1), axis=1))
        object.__setattr__(self, "_s_table", np.concatenate([[0.0], np.cumsum(ds)]))

    # -- parameter space -------------------------------------------------------------------
    @property
    def knots(self) -> FloatArray:
        """Parameter values (mm of chord) at the interpolated points, shape (n,)."""
        return np.asarray(self._cs.x)

    @property
    def length(self) -> float:
        """Arc length of the whole curve (mm)."""
        return float(self._s_table[-1])

    def __call__(self, t: ArrayLike, nu: int = 0) -> FloatArray:
        """Point (nu=0) or nu-th derivative w.r.t. t at parameter(s) t; shape (..., 2)."""
        return np.asarray(self._cs(np.asarray(t, dtype=float), nu))

    def arclength(self, t: ArrayLike) -> FloatArray:
        """Arc length from the start to parameter t (mm)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        i = np.clip(np.searchsorted(self._t_table, tt, side="right") - 1, 0,
                    len(self._t_table) - 2)
        a = self._t_table[i]
        half = 0.5 * (tt - a)
        tq = (0.5 * (a + tt))[:, None] + half[:, None] * _GL_X[None, :]
        speed = np.linalg.norm(self._cs(tq.ravel(), 1), axis=1).reshape(tq.shape)
        out = self._s_table[i] + half * (speed @ _GL_W)
        return out.reshape(np.shape(t))

    def param_at(self, s: ArrayLike) -> FloatArray:
        """Parameter t at arc length s (mm), by Newton on s(t) (converged to ~1e-12 mm)."""
        ss = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        # cubic Hermite guess from the table (dt/ds = 1/|x'(t)| at the table points),
        # then Newton: usually one step reaches round-off
        st, tt, dtds = self._s_table, self._t_table, self._dtds
        i = np.clip(np.searchsorted(st, ss, side="right") - 1, 0, len(st) - 2)
        h = st[i + 1] - st[i]
        u = (ss - st[i]) / h
        h00, h10 = (1 + 2 * u) * (1 - u) ** 2, u * (1 - u) ** 2
        h01, h11 = u * u * (3 - 2 * u), u * u * (u - 1)
        t = h00 * tt[i] + h10 * h * dtds[i] + h01 * tt[i + 1] + h11 * h * dtds[i + 1]
        for _ in range(8):
            err = self.arclength(t) - ss
            speed = np.linalg.norm(self._cs(t, 1), axis=1)
            t = np.clip(t - err / speed, self._t_table[0], self._t_table[-1])
            # Newton converges quadratically: from |err| < 1e-7 mm one step reaches
            # round-off (the guess is usually ~1e-9 mm off), so stop after that step
            if np.max(np.abs(err)) < 1e-7 * max(1.0, self.length):
                break
        return t.reshape(np.shape(s))

    @cached_property
    def scan(self) -> tuple[FloatArray, FloatArray]:
        """(t, points) at :data:`SCAN` parameters equally spaced over the curve, shapes
        (SCAN,) and (SCAN, 2): computed once per spline (a spring's clamp search reads
        them)."""
        t = np.linspace(0.0, float(self.knots[-1]), SCAN)
        return t, self(t)

    @cached_property
    def scan_frame(self) -> tuple[FloatArray, FloatArray]:
        """(arc length, unit tangent) at the :attr:`scan` parameters, shapes (SCAN,) and
        (SCAN, 2), computed once per spline."""
        t = self.scan[0]
        d1 = self(t, 1)
        return self.arclength(t), d1 / np.linalg.norm(d1, axis=1, keepdims=True)

    # -- arc-length space ------------------------------------------------------------------
    def point_at(self, s: ArrayLike) -> FloatArray:
        """Point(s) at arc length s, shape (..., 2)."""
        return self(self.param_at(s))

    def frame_at(self, s: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Point(s) and unit left normal(s) at arc length s, from one parameter inversion."""
        t = self.param_at(s)
        d = self(t, 1)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        return self(t), np.stack([-d[..., 1], d[..., 0]], axis=-1)

    def tangent_at(self, s: ArrayLike) -> FloatArray:
        """Unit tangent (direction of travel) at arc length s, shape (..., 2)."""
        d = self(self.param_at(s), 1)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def normal_at(self, s: ArrayLike) -> FloatArray:
        """Unit left normal (tangent turned +90°) at arc length s, shape (..., 2)."""
        tan = self.tangent_at(s)
        return np.stack([-tan[..., 1], tan[..., 0]], axis=-1)

    def curvature_at(self, s: ArrayLike) -> FloatArray:
        """Signed curvature (1/mm, positive turning left) at arc length s."""
        return self.curvature_of_param(self.param_at(s))

    def curvature_of_param(self, t: ArrayLike) -> FloatArray:
        """Signed curvature (1/mm, positive turning left) at parameter(s) t."""
        d1, d2 = self(t, 1), self(t, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return np.asarray(cross / np.linalg.norm(d1, axis=-1) ** 3)

    def sample(self, n: int) -> FloatArray:
        """n points equally spaced in arc length, shape (n, 2)."""
        return self.point_at(np.linspace(0.0, self.length, n))
