"""Design sensitivities of the beam solution: dK/dfield at every load angle, d(travel)/dfield,
and the derivative of the peak stress, for the continuous design fields.

Method (docs/sensitivities.md): at the converged equilibrium R(u, p) = 0 of every load angle,
the implicit function theorem gives du/dp = K_T⁻¹ ∂R/∂p with the wheel's own tangent K_T,
factored once per angle spring by spring and condensed on the hub exactly as the Newton
solve does (:mod:`inwheel.beam.solve`); the right-hand sides of every field are solved
together. ∂R/∂p is the derivative of the *residual at fixed displacements*, the solver's
unknowns (the interior nodal (u, v, θ) of every spring, the pin rotations and the hub
motion) at the same node numbers (the nodes sit at the same fractions of the flexible arc,
so the discrete model is a smooth function of p):

- a change of the section only (heights with revolute or embedded ends, width, modulus)
  keeps the nodes, and at fixed state the element forces are linear in the local stiffness
  coefficients (EA/L, the bending pair): ∂R/∂p is *one* residual evaluation with those
  coefficients replaced by their derivative (the central difference of the section arrays,
  no difference of residuals);
- any other field: the central difference of the residual between the beam models of p ± h
  (the geometry is rebuilt, the equilibrium is not). The heights with a ``fused`` clamp move
  the clamp points along the same centerline: the spring is rebuilt on the base spline and
  the mesh nodes are moved along it to first order (:class:`BaseFrame`).

From du/dp:

- K = force / travel along the load at each angle: dK = (dF·a − F·da)/a² with da the travel's
  derivative and dF the condensed hub reaction's (zero for a force load);
- the element forces' derivative is ∂fl/∂p (from the residual evaluations) + ∂fl/∂u·du/dp
  (the exact linearization of the element kinematics); the element-end stress a·|N| + w·|M|
  then has the derivative a·sgn(N)·dN + da·|N| + w·sgn(M)·dM + dw·|M| (da, dw: the section's
  own change), and a node's stress that of its larger end;
- the peak stress S = max over angles, springs and nodes: its subgradient at the active node
  (the derivative of the stress at the node that is the maximum), and the derivative of the
  smooth Kreisselmeier–Steinhauser aggregate
  S_KS = S + (S/r) ln Σ exp(r (σ_i/S − 1)) with r = ``ks_parameter`` (default 50; the
  aggregate overestimates S by at most S ln(n)/r, n the number of stress points).

No wheel checks are made on the perturbed designs (a step of 1e-6 relative does not cross
them).

    >>> from inwheel import load_design, sensitivities
    >>> d = load_design("examples/handtruck_fixed.toml").with_mesh(elements=40)
    >>> t = sensitivities(d, fields=["M_V", "H_MID"])
    >>> [r.field for r in t.rows]
    ['spoke.offset', 'spoke.heights.mid']
    >>> bool(t.rows[1].dK_N_per_mm_per_unit[0] > 0)   # a thicker middle is stiffer
    True
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from dataclasses import field as dc_field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from inwheel.beam import BeamModel, HubSolution, build_beam_model, kernels
from inwheel.beam.model import MeshFrame, mesh_frame
from inwheel.design import ALIASES, HEIGHT_STATIONS, Design
from inwheel.errors import InputError
from inwheel.geometry.section import HeightLaw
from inwheel.geometry.spoke import Spoke, build_spoke
from inwheel.response import WheelResponse
from inwheel.solvers import Prepared

FloatArray = NDArray[np.float64]

#: the continuous fields a sensitivity may be taken of, with their units
FIELD_UNITS: dict[str, str] = {
    "wheel.hub_radius": "mm", "wheel.rim_radius": "mm", "wheel.width": "mm",
    "wheel.hub_body_radius": "mm", "wheel.rim_body_radius": "mm",
    "spoke.phi": "deg", "spoke.length_fraction": "1", "spoke.offset": "mm",
    "spoke.slope_rim": "deg", "spoke.slope_hub": "deg", "spoke.extra_fraction": "1",
    "spoke.tangent_scale": "1",
    **{f"spoke.heights.{s}": "mm" for s in HEIGHT_STATIONS},
    "joints.pin_radius": "mm", "material.E": "MPa",
}
#: the fields of :func:`sensitivities` when none are named (those the design's shape uses)
DEFAULT_FIELDS: tuple[str, ...] = (
    "spoke.heights.rim", "spoke.heights.rim_mid", "spoke.heights.mid",
    "spoke.heights.hub_mid", "spoke.heights.hub", "spoke.offset", "spoke.length_fraction",
    "spoke.slope_rim", "spoke.slope_hub", "spoke.phi", "wheel.hub_radius",
    "wheel.rim_radius", "wheel.width", "material.E",
)
KS_PARAMETER = 50.0
RELATIVE_STEP = 1e-6


def canonical(name: str) -> str:
    """The canonical dotted field of a thesis name or dotted name (InputError otherwise)."""
    f = ALIASES.get(name.upper(), name)
    if f.lower() == "material.e" or name.upper() == "E":
        f = "material.E"
    if f not in FIELD_UNITS:
        raise InputError(f"{name!r} is not a continuous design field; use one of "
                         f"{', '.join(FIELD_UNITS)} (or a thesis name)", "fields")
    return f


def field_value(design: Design, f: str) -> float:
    """The design's value of field ``f`` (canonical)."""
    if f == "material.E":
        return float(design.material.E)
    if f.startswith("spoke.heights."):
        return float(design.spoke.heights.resolved()[HEIGHT_STATIONS.index(f.rsplit(".")[-1])])
    if f == "wheel.hub_body_radius":
        return float(design.wheel.hub_body)
    if f == "wheel.rim_body_radius":
        return float(design.wheel.rim_body)
    obj: Any = design
    for part in f.split("."):
        obj = getattr(obj, part)
    return float(obj)


def step_for(value: float, relative: float = RELATIVE_STEP, unit: str = "mm") -> float:
    """The finite-difference step of the residual: ``relative`` · max(|value|, scale), the
    scale 1 in the field's unit (30 for an angle in degrees: a step of 1e-6 degree moves the
    nodes by ~1e-6 mm, where the stresses' round-off shows)."""
    return relative * max(abs(value), 30.0 if unit == "deg" else 1.0)


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Perturbation:
    """One direction of differentiation: ``make(v)`` the design at value v of the direction,
    ``value`` the base value, ``h`` the step. :func:`gradient` differences the residual by a
    stencil of offsets t (designs at value + t·h) with weights w, derivative Σ w·f / h:
    central (t = ±1, w = ±1/2) where both sides are valid designs, else one-sided where the
    design is at a limit of the field (t = 0, 1, 2; w = −3/2, 2, −1/2): both second order."""

    name: str
    unit: str
    make: Callable[[float], Design]
    value: float
    h: float
    side: int = 0  # 0: central where possible; +1 / −1: one-sided forward / backward


def field_perturbation(design: Design, f: str, relative: float = RELATIVE_STEP
                       ) -> Perturbation:
    """The perturbation of field ``f`` (canonical); a height tied in the design carries its
    tie along (the derivative is that of the design's own parametrization)."""
    from inwheel.design import RELAXED

    v = field_value(design, f)
    if f in ("spoke.slope_rim", "spoke.slope_hub") and v == RELAXED:
        raise InputError(f"{f} is the relaxed end ({RELAXED:g}), not a slope: it has no "
                         "derivative", "fields")
    h = step_for(v, relative, FIELD_UNITS[f])
    return Perturbation(f, FIELD_UNITS[f], lambda x: design.with_changes(**{f: x}), v, h,
                        side_of(f, v))


def side_of(f: str, v: float) -> int:
    """+1 where the field's parametrization changes at the value from below: an end slope of
    0 (a negative slope inserts an extra keypoint, thesis §2), else 0."""
    return 1 if f in ("spoke.slope_rim", "spoke.slope_hub") and v == 0.0 else 0


def _model_stencil(pert: Perturbation, p: Prepared, frames: BaseFrame | None = None
                   ) -> tuple[list[tuple[float, BeamModel | None, Spoke | None, float]], bool]:
    """[(t, model or None for the base, spring, w)] and whether it is one-sided."""
    from inwheel.errors import GeometryError

    def at(t: float) -> tuple[BeamModel, Spoke] | None:
        try:
            return model_of(pert.make(pert.value + t * pert.h), p, frames)
        except (GeometryError, InputError):
            return None

    lo = at(-1.0) if pert.side <= 0 else None
    hi = at(1.0) if pert.side >= 0 else None
    if lo is not None and hi is not None:
        return [(-1.0, *lo, -0.5), (1.0, *hi, 0.5)], False
    for sgn, one in ((1.0, hi), (-1.0, lo)):
        if one is not None and (two := at(2.0 * sgn)) is not None:
            return [(0.0, None, None, -1.5 * sgn), (sgn, *one, 2.0 * sgn),
                    (2.0 * sgn, *two, -0.5 * sgn)], True
    raise InputError(f"the design is invalid on both sides of {pert.name} = {pert.value:g} "
                     f"(step {pert.h:g}): no derivative", "fields")


def section_only(base: Design, other: Design) -> bool:
    """True when ``other`` differs from ``base`` only in heights, width or material and the
    centerline and the clamp points stay: not a change of the heights with a ``fused`` clamp
    at a fixed end, whose position (and root compliance) follows the section heights."""
    fused = base.joints.clamp == "fused" and "fixed" in (base.joints.hub, base.joints.rim)
    return (not (fused and other.spoke.heights != base.spoke.heights)
            and replace(other.wheel, width=base.wheel.width) == base.wheel
            and replace(other.spoke, heights=base.spoke.heights) == base.spoke
            and other.joints == base.joints and other.mesh == base.mesh)


class BaseFrame:
    """The base mesh's :class:`~inwheel.beam.model.MeshFrame` and its first-order motion
    along the centerline: the unit tangent and dκ/ds at the nodes and the mid-arcs. A change
    that moves the clamp points along the same centerline (the heights with a ``fused``
    clamp) moves the nodes by δs = O(h): the frame of the moved mesh is taken to first order
    in δs, X0 + T δs and κ + κ' δs. It is exact to O(h²), and its central difference is the
    exact derivative of the nodes' motion (the O(h²) parts of δs cancel), with no arc-length
    inversion per model."""

    def __init__(self, spoke: Spoke, elements: int, frame: MeshFrame | None = None) -> None:
        f = frame if frame is not None and frame.t is not None else mesh_frame(spoke, elements)
        self.frame = f
        assert f.t is not None
        sp = spoke.spline
        d1, d2, d3 = sp(f.t, 1), sp(f.t, 2), sp(f.t, 3)
        speed = np.hypot(d1[:, 0], d1[:, 1])
        kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed**3
        dk_dt = ((d1[:, 0] * d3[:, 1] - d1[:, 1] * d3[:, 0]) / speed**3
                 - 3.0 * kappa * (d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]) / speed**2)
        n1 = elements + 1
        self.spline = sp
        self.tangent = d1[:n1] / speed[:n1, None]
        self.dk_nodes, self.dk_mid = (dk_dt / speed)[:n1], (dk_dt / speed)[n1:]

    def moved(self, spoke: Spoke) -> MeshFrame:
        """The frame of ``spoke``'s mesh (same centerline, moved clamp points)."""
        f = self.frame
        n = f.s.shape[0] - 1
        s = np.linspace(spoke.s_rim, spoke.s_hub, n + 1)
        ds = s - f.s
        ds_mid = 0.5 * (ds[:-1] + ds[1:])
        return MeshFrame(s, f.X0 + self.tangent * ds[:, None],
                         f.kappa_nodes + self.dk_nodes * ds, f.kappa_mid + self.dk_mid * ds_mid)


def model_of(design: Design, base: Prepared, frames: BaseFrame | None = None
             ) -> tuple[BeamModel, Spoke]:
    """The beam model (and spring) of ``design``, a small change of ``base.design``, read as
    :func:`inwheel.solvers.beam.prepare` reads it (width law, curved-bar stress): the
    section-only route keeps the base spring's centerline and clamp points (and, with
    ``frames``, the base mesh's frame); any other change rebuilds the spring, on the base
    centerline when its keypoints stay (the heights with a ``fused`` clamp: then the nodes
    are moved along it by :meth:`BaseFrame.moved`)."""
    b_spoke: Spoke = base.geometry.spoke
    m = design.mesh
    frame: MeshFrame | None = None
    if section_only(base.design, design):
        law = HeightLaw(design.spoke.heights.resolved(), b_spoke.height.fr_dp)
        spoke = replace(b_spoke, height=law, width=design.wheel.width)
        frame = frames.frame if frames is not None else None
    else:
        spoke = build_spoke(design, b_spoke.spline)
        if frames is not None and spoke.spline is frames.spline:
            frame = frames.moved(spoke)
    return (build_beam_model(spoke, design.material, m.elements, m.shear, m.width,
                             m.curved_stress, frame), spoke)


def stiffness_derivative(base: BeamModel,
                         stencil: Sequence[tuple[float, BeamModel, float]], h: float
                         ) -> kernels.Spring | None:
    """The base model's kernel arrays with the local stiffness coefficients (ka, kb11, kb12)
    replaced by their derivative along ``stencil`` (offset t, model at p + t·h, weight) when
    every model of the stencil shares the base's nodes (a change of the section only), else
    None. At a fixed state the element forces, and so −f_int, are linear in those
    coefficients: −f_int of this spring *is* ∂(−f_int)/∂p, with no difference of residuals."""
    if any(t != 0.0 and m.X0 is not base.X0 and not np.array_equal(m.X0, base.X0)
           for t, m, _ in stencil):
        return None
    d = [np.zeros_like(base.ka) for _ in range(3)]
    for _, m, wt in stencil:
        for out, arr in zip(d, (m.ka, m.kb11, m.kb12), strict=True):
            out += wt * arr
    return base.spring._replace(ka=d[0] / h, kb11=d[1] / h, kb12=d[2] / h)


def stress_coefficients(model: BeamModel) -> tuple[FloatArray, FloatArray]:
    """(a, w), each (n, 2): the element-end stress is a·|N| + w·|M| at each end
    (:func:`inwheel.solvers.beam.element_stress`, read off it with unit forces)."""
    from inwheel.solvers.beam import element_stress

    unit = np.zeros((2, model.n_elements, 3))
    unit[0, :, 0] = 1.0    # N = 1
    unit[1, :, 1:] = 1.0   # M1 = M2 = 1
    se = element_stress(model, unit)
    return se[0], se[1]


@dataclass(frozen=True)
class StressStencil:
    """The stress coefficients (:func:`stress_coefficients`) of the base model, ``a``/``w``,
    and their derivative along one perturbation, ``da``/``dw`` (the stencil of the models'
    coefficients: the change of the section H, B and of the curved-bar factor)."""

    a: FloatArray
    w: FloatArray
    da: FloatArray
    dw: FloatArray

    @classmethod
    def of(cls, base: BeamModel, stencil: Sequence[tuple[float, BeamModel, float]],
           h: float, coefficients: tuple[FloatArray, FloatArray] | None = None
           ) -> StressStencil:
        a, w = coefficients or stress_coefficients(base)
        da, dw = np.zeros_like(a), np.zeros_like(w)
        for t, m, wt in stencil:
            at, wt_ = (a, w) if t == 0.0 else stress_coefficients(m)
            da += wt * at
            dw += wt * wt_
        return cls(a, w, da / h, dw / h)


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StateDerivative:
    """The derivative of one angle's solution along one perturbation: reduced state ``X``
    (N, m) per spring, hub ``dH`` (3,) global, travel/force in the load frame ``dz``/``dzf``
    (3,), node stresses ``dsigma`` (N, n+1) MPa per unit."""

    X: FloatArray
    dH: FloatArray
    dz: FloatArray
    dzf: FloatArray
    dsigma: FloatArray


class AngleFactor:
    """One converged load angle, ready for right-hand sides: the base state and every
    spring's condensed factor at it."""

    def __init__(self, model: BeamModel, betas: FloatArray, sol: HubSolution,
                 coefficients: tuple[FloatArray, FloatArray] | None = None) -> None:
        self.model, self.betas, self.sol = model, betas, sol
        nk, n = sol.d.shape[0], model.n_elements
        self.state = kernels.State(np.ascontiguousarray(sol.d),
                                   np.ascontiguousarray(sol.pin_rotations[:, 0]),
                                   np.ascontiguousarray(sol.pin_rotations[:, 1]),
                                   np.ascontiguousarray(sol.hub))
        self.work = kernels.make_work(nk, n, model.n_dofs)
        # the state the residuals are taken at: the assembly, like every residual, writes
        # only its end nodes (from their masters, for each model in turn), so one copy
        # serves them all
        self.fixed = self._copy()
        kernels.wheel_assemble(model.spring, betas, self.fixed, self.work)
        c, s = math.cos(sol.load.angle), math.sin(sol.load.angle)
        self.Q = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self.pres = np.array(sol.load.prescribed, dtype=np.bool_)
        # the node stress is the larger of its two element ends: which one, per node
        fl = sol.element_forces
        a, w = coefficients or stress_coefficients(model)
        N, M = fl[..., :1], fl[..., 1:]
        se = a * np.abs(N) + w * np.abs(M)
        self.first_end = np.ascontiguousarray(np.concatenate(
            [np.ones(fl.shape[:1] + (1,), dtype=bool), se[:, 1:, 0] >= se[:, :-1, 1]], axis=1))
        self.sa = np.ascontiguousarray(a * np.sign(N))
        self.sw = np.ascontiguousarray(w * np.sign(M))
        self.absN = np.ascontiguousarray(np.abs(fl[..., 0]))
        self.absM = np.ascontiguousarray(np.abs(M))

    def _copy(self) -> kernels.State:
        st = self.state
        return kernels.State(st.d.copy(), st.phi_r.copy(), st.phi_h.copy(), st.H.copy())

    def derivative(self, stencil: Sequence[tuple[float, BeamModel, float]],
                   h: float, dspring: kernels.Spring | None = None,
                   stress: StressStencil | None = None) -> StateDerivative:
        """The derivative along one stencil (offset t, model at p + t·h, weight): see
        :meth:`derivatives`."""
        st = stress or StressStencil.of(self.model, stencil, h)
        return self.derivatives([Direction(list(stencil), h, dspring, st)])[0]

    def derivatives(self, directions: Sequence[Direction]) -> list[StateDerivative]:
        """The derivatives along every direction, their right-hand sides solved together.

        ∂(−f_int)/∂p and ∂fl/∂p are the stencil of the residual evaluations at the fixed
        state, or, with ``dspring`` (:func:`stiffness_derivative`, a change of the section
        only), its residual at the base state, exactly. The element forces' derivative is
        dfl = ∂fl/∂p + ∂fl/∂u·du/dp, the second term by the exact linearization of the base
        model's element kinematics along the state derivative
        (:func:`_kernels.forces_derivative`). The element-end stress a·|N| + w·|M| has the
        derivative a·sgn(N)·dN + da·|N| + w·sgn(M)·dM + dw·|M| (``stress``, the
        coefficients' stencil, which carries the section's own change H, B), and a node's
        that of its larger end."""
        fl0 = self.sol.element_forces
        n_dir = len(directions)
        G = np.zeros((n_dir, self.betas.shape[0], self.model.n_dofs))
        dfl = np.zeros((n_dir,) + fl0.shape)
        for i, d in enumerate(directions):
            if d.dspring is not None:
                _sk.wheel_forces(d.dspring, self.betas, self.fixed, 1.0, G[i], dfl[i])
                continue
            for t, mdl, wt in d.stencil:
                _sk.wheel_forces((self.model if t == 0.0 else mdl).spring, self.betas,
                                 self.fixed, wt / d.h, G[i], dfl[i])
        X = np.zeros_like(G)
        dH, drg = np.zeros((n_dir, 3)), np.zeros((n_dir, 3))
        Kg = self.work.Kg
        _sk.ift_solve_many(self.betas, self.work.A, Kg, G, self.Q, self.pres, X, dH, drg)
        dz = dH @ self.Q                       # Qᵀ dH per direction
        dzf = -(drg - dH @ Kg.T) @ self.Q      # −Qᵀ (drg − Kg dH)
        _sk.forces_derivative_many(self.model.spring, self.betas, self.state, X, dH, dfl)
        da = np.stack([d.stress.da for d in directions])
        dw = np.stack([d.stress.dw for d in directions])
        dsig = np.empty((n_dir, fl0.shape[0], fl0.shape[1] + 1))
        _sk.node_stress_derivative_many(self.sa, self.absN, self.sw, self.absM, da, dw,
                                        self.first_end, dfl, dsig)
        return [StateDerivative(X[i], dH[i], dz[i], dzf[i], dsig[i]) for i in range(n_dir)]


@dataclass(frozen=True)
class Direction:
    """One direction of differentiation, ready for :meth:`AngleFactor.derivatives`: the
    stencil (offset t, model at p + t·h, weight), the step ``h``, the stiffness derivative
    of a section-only change (``dspring``, else None) and the stress coefficients' stencil."""

    stencil: list[tuple[float, BeamModel, float]]
    h: float
    dspring: kernels.Spring | None
    stress: StressStencil


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FieldSensitivity:
    """The derivatives along one field (or optimizer variable) ``field`` in ``unit``:
    ``dK_N_per_mm_per_unit`` and ``dtravel_mm_per_unit`` per load angle, ``dS_MPa_per_unit``
    the peak stress's subgradient at the active node, ``dS_ks_MPa_per_unit`` the KS
    aggregate's; ``value`` the design's value and ``step`` the residual's difference step."""

    field: str
    unit: str
    value: float
    step: float
    dK_N_per_mm_per_unit: FloatArray
    dtravel_mm_per_unit: FloatArray
    dS_MPa_per_unit: float
    dS_ks_MPa_per_unit: float
    one_sided: bool = False
    dsigma_MPa_per_unit: list[FloatArray] = dc_field(repr=False, compare=False,
                                                     default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"field": self.field, "unit": self.unit, "value": self.value,
                "dK_N_per_mm_per_unit": [float(v) for v in self.dK_N_per_mm_per_unit],
                "dtravel_mm_per_unit": [float(v) for v in self.dtravel_mm_per_unit],
                "dS_MPa_per_unit": self.dS_MPa_per_unit,
                "dS_ks_MPa_per_unit": self.dS_ks_MPa_per_unit, "one_sided": self.one_sided}


@dataclass(frozen=True)
class Sensitivities:
    """The sensitivity table of one design: the response it was taken at (``response``),
    the KS aggregate ``ks_stress_MPa`` with ``ks_parameter`` (r, dimensionless), the active
    stress point, the rows, and ``wall_s`` (the gradient only, without the analysis)."""

    response: WheelResponse
    rows: tuple[FieldSensitivity, ...]
    ks_stress_MPa: float
    ks_parameter: float
    active_angle_index: int
    active_spoke: int
    active_node: int
    wall_s: float

    def row(self, name: str) -> FieldSensitivity:
        f = canonical(name) if name not in {r.field for r in self.rows} else name
        for r in self.rows:
            if r.field == f:
                return r
        raise KeyError(name)

    def to_json(self) -> dict[str, Any]:
        return {"angles_deg": [float(a) for a in self.response.angles_deg],
                "stiffness_N_per_mm": [float(k) for k in self.response.stiffness_N_per_mm],
                "max_stress_MPa": float(self.response.max_stress_MPa),
                "ks_stress_MPa": self.ks_stress_MPa, "ks_parameter": self.ks_parameter,
                "method": "implicit function theorem on the converged beam equilibrium; "
                          "residual derivative at fixed state: exact for a section-only "
                          "field, central differences of the rebuilt geometry otherwise",
                "wall_s": self.wall_s,
                "fields": [r.to_json() for r in self.rows]}

    def table(self) -> str:
        """The table a designer reads: per field dK/dfield at every angle, dS/dfield."""
        n = len(self.response.angles_deg)
        head = f"{'field':<24} {'unit':>4} " + " ".join(
            f"{'dK@' + format(a, '.3g') + '°':>11}" for a in self.response.angles_deg) + \
            f" {'dS':>11} {'dS_KS':>11}"
        lines = [f"sensitivities (dK in N/mm, dS in MPa, per unit of the field); "
                 f"K = {' '.join(f'{k:.4g}' for k in self.response.stiffness_N_per_mm)} "
                 f"N/mm, S = {self.response.max_stress_MPa:.4g} MPa", head]
        for r in self.rows:
            lines.append(f"{r.field:<24} {r.unit:>4} " + " ".join(
                f"{r.dK_N_per_mm_per_unit[i]:>11.4g}" for i in range(n)) +
                f" {r.dS_MPa_per_unit:>11.4g} {r.dS_ks_MPa_per_unit:>11.4g}"
                + ("  one-sided: the design sits at a limit of this field" if r.one_sided
                   else ""))
        return "\n".join(lines)


def solve_angles(p: Prepared) -> tuple[WheelResponse, list[HubSolution]]:
    """The search analysis of ``p`` (no curve, no torsion) and the solution of every angle."""
    from inwheel.solvers.beam import analyze_prepared

    sols: list[HubSolution] = []
    resp = analyze_prepared(p, curve=False, torsion=False, solutions=sols)
    return resp, sols


def gradient(p: Prepared, sols: Sequence[HubSolution],
             perturbations: Sequence[Perturbation], ks_parameter: float = KS_PARAMETER
             ) -> tuple[list[FieldSensitivity], dict[str, Any]]:
    """The derivative rows along ``perturbations`` of the solved angles ``sols`` of ``p``,
    and the stress data (``sigma``: node stresses per angle, ``active``: (angle, spring,
    node), ``ks``: the KS aggregate, ``dvolume``: d(springs' volume)/dp per perturbation,
    mm³ per unit)."""
    from inwheel.optimize.problem import springs_volume
    from inwheel.solvers.beam import node_stress

    model = p.model
    betas = p.geometry.spoke_angles()
    coefficients = stress_coefficients(model)
    factors = [AngleFactor(model, betas, s, coefficients) for s in sols]
    sigma = [node_stress(model, s.element_forces) for s in sols]
    peaks = [float(sg.max()) for sg in sigma]
    ia = int(np.argmax(peaks))
    S = peaks[ia]
    k_sp, i_node = (int(v) for v in np.unravel_index(int(np.argmax(sigma[ia])),
                                                      sigma[ia].shape))
    allsig = np.concatenate([sg.ravel() for sg in sigma])
    r = ks_parameter
    e = np.exp(r * (allsig / S - 1.0)) if S > 0 else np.ones_like(allsig)
    ks = S + S / r * math.log(float(e.sum())) if S > 0 else 0.0
    w = e / e.sum()
    # S_KS depends on the node stresses twice: through each σ_i (weight w_i) and through the
    # normalizer S = σ_active, ∂S_KS/∂S = 1 + ln(Σ e)/r − Σ w_i σ_i / S
    ks_of_s = (1.0 + math.log(float(e.sum())) / r - float(w @ allsig) / S) if S > 0 else 0.0
    rows: list[FieldSensitivity] = []
    volumes: list[float] = []
    base_volume = springs_volume(p.geometry.spoke, p.design.wheel.n_spokes)
    nsp = p.design.wheel.n_spokes
    frames = BaseFrame(p.geometry.spoke, model.n_elements, model.frame)
    directions: list[Direction] = []
    sides: list[bool] = []
    for pert in perturbations:
        points, one_sided = _model_stencil(pert, p, frames)
        stencil: list[tuple[float, BeamModel, float]] = []
        dvol = 0.0
        for t, mdl, spk, wt in points:
            stencil.append((t, model if mdl is None else mdl, wt))
            dvol += wt * (base_volume if spk is None else springs_volume(spk, nsp))
        volumes.append(dvol / pert.h)
        directions.append(Direction(stencil, pert.h,
                                    stiffness_derivative(model, stencil, pert.h),
                                    StressStencil.of(model, stencil, pert.h, coefficients)))
        sides.append(one_sided)
    per_angle = [f.derivatives(directions) if directions else [] for f in factors]
    for j, (pert, one_sided) in enumerate(zip(perturbations, sides, strict=True)):
        dK, dtr, dsig = [], [], []
        for ders, s in zip(per_angle, sols, strict=True):
            der = ders[j]
            a, F = float(s.z[0]), float(s.z_force[0])
            dK.append((der.dzf[0] * a - F * der.dz[0]) / a**2)
            dtr.append(der.dz[0])
            dsig.append(der.dsigma)
        dS = float(dsig[ia][k_sp, i_node])
        dks = float(w @ np.concatenate([d.ravel() for d in dsig])) + ks_of_s * dS
        rows.append(FieldSensitivity(pert.name, pert.unit, math.nan, pert.h,
                                     np.array(dK), np.array(dtr), dS, dks,
                                     one_sided, dsig))
    info = {"sigma": sigma, "active": (ia, k_sp, i_node), "ks": ks, "dvolume": volumes}
    return rows, info


def default_fields(design: Design) -> list[str]:
    """:data:`DEFAULT_FIELDS` without the heights the design ties to another station and the
    relaxed end slopes (no value to differentiate)."""
    from inwheel.design import RELAXED

    tied = {st for st, _ in design.spoke.heights.ties}
    return [f for f in DEFAULT_FIELDS
            if not (f.startswith("spoke.heights.") and f.rsplit(".")[-1] in tied)
            and not (f.startswith("spoke.slope_") and field_value(design, f) == RELAXED)]


def sensitivities(design: Design, fields: Sequence[str] | None = None, *,
                  ks_parameter: float = KS_PARAMETER, relative_step: float = RELATIVE_STEP,
                  prepared: Prepared | None = None) -> Sensitivities:
    """The sensitivity table of ``design`` (beam solver, the design's mesh and load angles):
    dK/dfield at every load angle, d(travel)/dfield, and the peak stress's derivatives, for
    ``fields`` (thesis names or dotted fields; default :data:`DEFAULT_FIELDS` without the
    heights the design ties to another station). See the module docstring for the method."""
    from inwheel.solvers.beam import prepare

    if not (ks_parameter > 0 and math.isfinite(ks_parameter)):
        raise InputError(f"must be a positive number, got {ks_parameter!r}", "ks_parameter")
    p = prepared or prepare(design)
    if fields is None:
        names = default_fields(design)
    else:
        names = list(dict.fromkeys(canonical(f) for f in fields))
    for f in names:
        if f.startswith("spoke.heights.") and f.rsplit(".")[-1] in dict(
                design.spoke.heights.ties):
            raise InputError(f"{f} is tied to another station in the design; take the "
                             "sensitivity of its source", "fields")
    resp, sols = solve_angles(p)
    t0 = time.perf_counter()
    perts = [field_perturbation(design, f, relative_step) for f in names]
    rows, info = gradient(p, sols, perts, ks_parameter)
    rows = [replace(r, value=field_value(design, r.field)) for r in rows]
    ia, k_sp, i_node = info["active"]
    return Sensitivities(resp, tuple(rows), float(info["ks"]), ks_parameter, ia, k_sp, i_node,
                         time.perf_counter() - t0)


from inwheel.sensitivity import _kernels as _sk  # noqa: E402  (numba: loaded on first use)

__all__ = ["DEFAULT_FIELDS", "FIELD_UNITS", "FieldSensitivity", "Perturbation",
           "Sensitivities", "default_fields", "field_perturbation", "gradient",
           "sensitivities", "solve_angles"]
