"""The beam model of one spring: nodes along the flexible part, section properties per element,
and the joint data (pins, rigid offsets) the kernels need.

Mesh: ``elements`` straight two-node elements, equally spaced in arc length between the clamp
points ``s_rim`` and ``s_hub`` of the :class:`~inwheel.geometry.Spoke` (the rigid ends are not
meshed: they are kinematic offsets). Each element takes the section height at its mid-arc
(midpoint rule: O(h²) like the chord approximation of the curve). Rectangular section B × H:
A = B·H, I = B·H³/12, shear area κA with κ = 5/6.

Two optional readings change EI per element (computed here, once, never in the Newton loop):
``width = "plate"`` multiplies it by the curved strip's plate factor
(:func:`inwheel.beam.width.plate_factor`, from the element's initial curvature and the arc
distance to the nearest joint end), and a ``fused`` clamp's root compliance
(``Spoke.root_rim``/``root_hub``, an extra bending length) is added to the end element:
EI₀ → EI₀ L₀ / (L₀ + ΔL), the same end rotation under the end moment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from inwheel.beam.kernels import Spring, make_spring
from inwheel.beam.width import plate_factor
from inwheel.geometry.spoke import Spoke
from inwheel.materials import Material

FloatArray = NDArray[np.float64]

SHEAR_COEFFICIENT = 5.0 / 6.0


@dataclass(frozen=True)
class BeamModel:
    """One spring, meshed. Arrays: X0 (n+1, 2) node positions (mm, wheel frame of spring 0);
    s (n+1,) their arc length from the rim keypoint; per element (n,): L0 chord length,
    c0/s0 its direction cosines, EA (N), EI (N·mm²), GAs (N; inf without shear), height H and
    width B (mm), ka/kb11/kb12 the local stiffness coefficients; H_nodes (n+1,) the section
    height at the nodes (where stresses are evaluated).
    Joints: ``rim_revolute``/``hub_revolute``; ``a_r`` = X0[0] − rim pin, ``a_h`` = X0[n] −
    hub pin, ``P_h`` the hub pin, ``Xc`` = X0[n] (the hub centre is the origin).
    ``bend_factor`` (n+1,) or None: the bending stress's factor at the nodes (the curved
    bar's inner-fibre factor, :func:`winkler_factor`, with ``curved_stress``; None = 1).
    ``frame``: the :class:`MeshFrame` the nodes came from (None for :func:`from_nodes`).
    ``spring``: the same arrays packed for the compiled kernels (:class:`kernels.Spring`)."""

    X0: FloatArray
    s: FloatArray
    L0: FloatArray
    c0: FloatArray
    s0: FloatArray
    EA: FloatArray
    EI: FloatArray
    GAs: FloatArray
    H: FloatArray
    B: float
    H_nodes: FloatArray
    ka: FloatArray
    kb11: FloatArray
    kb12: FloatArray
    rim_revolute: bool
    hub_revolute: bool
    a_r: FloatArray
    a_h: FloatArray
    P_h: FloatArray
    Xc: FloatArray
    bend_factor: FloatArray | None = None
    frame: MeshFrame | None = None

    @cached_property
    def spring(self) -> Spring:
        """The arrays the compiled kernels take, packed once per model (the model is
        immutable)."""
        return make_spring(self.X0, self.L0, self.c0, self.s0, self.ka, self.kb11, self.kb12,
                           self.rim_revolute, self.hub_revolute, self.a_r, self.a_h, self.P_h,
                           self.Xc)

    @property
    def n_elements(self) -> int:
        return int(self.L0.shape[0])

    @property
    def n_dofs(self) -> int:
        """Size of the spring's reduced system (interior + pins + 3 hub DOFs)."""
        n = self.n_elements
        return (1 if self.rim_revolute else 0) + 3 * (n - 1) + (1 if self.hub_revolute else 0) + 3


def local_coefficients(L0: FloatArray, EA: FloatArray, EI: FloatArray,
                       GAs: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """ka = EA/L0 and the Timoshenko bending coefficients kb11, kb12 (N·mm)."""
    phi = np.where(np.isfinite(GAs), 12.0 * EI / (GAs * L0**2), 0.0)
    ka = EA / L0
    kb11 = EI * (4.0 + phi) / (L0 * (1.0 + phi))
    kb12 = EI * (2.0 - phi) / (L0 * (1.0 + phi))
    return ka, kb11, kb12


def from_nodes(X0: FloatArray, EA: FloatArray, EI: FloatArray, GAs: FloatArray | None,
               H: FloatArray | None = None, B: float = 1.0, s: FloatArray | None = None,
               H_nodes: FloatArray | None = None,
               rim_revolute: bool = False, hub_revolute: bool = False,
               rim_pin: FloatArray | None = None, hub_pin: FloatArray | None = None
               ) -> BeamModel:
    """A model from explicit nodes and per-element properties (hub centre at the origin)."""
    X0 = np.ascontiguousarray(X0, dtype=float)
    seg = np.diff(X0, axis=0)
    L0 = np.linalg.norm(seg, axis=1)
    if np.any(L0 <= 0):
        raise ValueError("coincident beam nodes")
    gas = np.full_like(L0, np.inf) if GAs is None else np.asarray(GAs, dtype=float)
    EA = np.asarray(EA, dtype=float) * np.ones_like(L0)
    EI = np.asarray(EI, dtype=float) * np.ones_like(L0)
    gas = gas * np.ones_like(L0)
    ka, kb11, kb12 = local_coefficients(L0, EA, EI, gas)
    rp = X0[0] if rim_pin is None else np.asarray(rim_pin, dtype=float)
    hp = X0[-1] if hub_pin is None else np.asarray(hub_pin, dtype=float)
    if s is None:
        s = np.concatenate([[0.0], np.cumsum(L0)])
    Hel = np.ones_like(L0) if H is None else np.asarray(H, float)
    if H_nodes is None:
        H_nodes = np.concatenate([Hel[:1], 0.5 * (Hel[:-1] + Hel[1:]), Hel[-1:]])
    return BeamModel(
        X0=X0, s=np.asarray(s, dtype=float), L0=L0, c0=seg[:, 0] / L0, s0=seg[:, 1] / L0,
        EA=EA, EI=EI, GAs=gas, H=Hel, B=B, H_nodes=np.asarray(H_nodes, dtype=float),
        ka=ka, kb11=kb11, kb12=kb12, rim_revolute=rim_revolute, hub_revolute=hub_revolute,
        a_r=X0[0] - rp, a_h=X0[-1] - hp, P_h=hp.copy(), Xc=X0[-1].copy())


def winkler_factor(curvature: FloatArray, height: FloatArray) -> FloatArray:
    """Inner-fibre bending stress of a curved bar of rectangular section over the straight
    bar's 6M/(B H²) (Winkler): with the centroid radius R = 1/|κ|, r_i = R − H/2,
    r_o = R + H/2, the neutral radius r_n = H / ln(r_o/r_i) and e = R − r_n,
    σ_i = M (r_n − r_i) / (B H e r_i); ≈ 1 + H/(3R) for H ≪ R, 1 for a straight bar."""
    h = np.abs(np.asarray(curvature, dtype=float)) * np.asarray(height, dtype=float)  # H/R
    x = np.minimum(h, 1.999)  # H < 2R: the outline check rejects a crossing
    y = 0.5 * x
    # ln(r_o/r_i) = 2 atanh(y) (R = 1); e = 1 − r_n = (2 atanh y − 2y)/(2 atanh y), and the
    # difference 2 atanh y − 2y = 2 Σ_{k≥1} y^{2k+1}/(2k+1) without cancellation for y < ½
    diff = np.zeros_like(y)
    yk = y.copy()
    series = y < 0.5
    # term k over the sum is below y^(2k−2): the terms after y^(2k−2) < 1e-17 no longer
    # change it (a dozen terms for H/R < 0.4 instead of 39)
    ymax = float(np.max(y, where=series, initial=0.0))
    terms = 39 if ymax >= 0.5 else min(39, 2 + int(17.0 / max(-2.0 * math.log10(ymax), 1e-3))
                                       if ymax > 0.0 else 1)
    for k in range(1, terms + 1):
        yk = yk * y * y
        diff += 2.0 * yk / (2 * k + 1)
    at2 = 2.0 * np.arctanh(y)
    diff = np.where(series, diff, at2 - x)
    with np.errstate(invalid="ignore", divide="ignore"):
        e = diff / at2
        rn = 1.0 - e
        ri = 1.0 - y
        k = (rn - ri) * x / (6.0 * e * ri)
    return np.where(h > 1e-6, k, 1.0 + h / 3.0)


@dataclass(frozen=True)
class MeshFrame:
    """Where the nodes of a mesh of the flexible part sit: arc length ``s`` (n+1,), positions
    ``X0`` (n+1, 2) and the centerline's signed curvature at the nodes ``kappa_nodes``
    (n+1,) and at the element mid-arcs ``kappa_mid`` (n,), 1/mm. A model whose section alone
    changes (heights, width, modulus) shares its frame (:func:`build_beam_model`).
    ``t`` (2n+1,): the centerline parameters of the nodes, then of the mid-arcs (None when
    the frame was not found on a spline)."""

    s: FloatArray
    X0: FloatArray
    kappa_nodes: FloatArray
    kappa_mid: FloatArray
    t: FloatArray | None = None


def mesh_frame(spoke: Spoke, elements: int) -> MeshFrame:
    """The :class:`MeshFrame` of ``elements`` equal arcs between the clamp points of
    ``spoke``, from one arc-length inversion of its centerline."""
    s = np.linspace(spoke.s_rim, spoke.s_hub, elements + 1)
    s_mid = 0.5 * (s[:-1] + s[1:])
    t = spoke.spline.param_at(np.concatenate([s, s_mid]))
    kappa = spoke.spline.curvature_of_param(t)
    return MeshFrame(s, spoke.spline(t[:elements + 1]), kappa[:elements + 1],
                     kappa[elements + 1:], t)


def build_beam_model(spoke: Spoke, material: Material, elements: int,
                     shear: bool = True, width: str = "plane",
                     curved_stress: bool = False, frame: MeshFrame | None = None) -> BeamModel:
    """Mesh the flexible part of ``spoke`` with ``elements`` beam elements. ``width``:
    ``plane`` (plane stress) or ``plate`` (the curved strip's width effect, module doc).
    ``curved_stress``: the fibre stress with the curved bar's inner-fibre factor.
    ``frame``: the nodes' :class:`MeshFrame` when it is known (same centerline, clamp points
    and element count); computed otherwise."""
    if frame is None:
        frame = mesh_frame(spoke, elements)
    s, X0 = frame.s, frame.X0
    s_mid = 0.5 * (s[:-1] + s[1:])
    H = spoke.height_at(s_mid)
    B = spoke.width
    A = B * H
    EA = material.E * A
    EI = material.E * B * H**3 / 12.0
    if width == "plate":
        d_end = np.minimum(s_mid - spoke.s_rim, spoke.s_hub - s_mid)
        EI = EI * plate_factor(frame.kappa_mid, B, H, material.nu, d_end)
    elif width != "plane":
        raise ValueError(f"unknown width reading {width!r}")
    if spoke.root_rim > 0.0 or spoke.root_hub > 0.0:
        Lel = (spoke.s_hub - spoke.s_rim) / elements
        EI = EI.copy()
        EI[0] *= Lel / (Lel + spoke.root_rim)
        EI[-1] *= Lel / (Lel + spoke.root_hub)
    GAs = material.G * SHEAR_COEFFICIENT * A if shear else None
    h_nodes = spoke.height_at(s)
    m = from_nodes(X0, EA, EI, GAs, H=H, B=B, s=s, H_nodes=h_nodes,
                   rim_revolute=spoke.rim_joint == "revolute",
                   hub_revolute=spoke.hub_joint == "revolute",
                   rim_pin=spoke.rim_pin, hub_pin=spoke.hub_pin)
    bend = winkler_factor(frame.kappa_nodes, h_nodes) if curved_stress else None
    return replace(m, bend_factor=bend, frame=frame)
