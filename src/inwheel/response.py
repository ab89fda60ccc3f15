"""The result of analysing a wheel, whatever the solver: :class:`WheelResponse`, and the one
factory every solver builds it with, :func:`make_response`.

Definitions (the same for every solver; see ``docs/analysis.md``):

- load angles: the load direction turned by 0 … 180/N_SPK degrees (half a spring pitch) from
  the design's direction, ``load.angles`` points (:func:`fluctuation_angles`); ``angles_deg``
  are these offsets.
- K_i = (reaction along the load direction) / (hub displacement along it), N/mm.
- fluctuation = (max K − min K) / mean K (dimensionless).
- stored energy: the springs' strain energy at the nominal load (N·mm = mJ).
- torsional stiffness: the hub turned ±1° with its translation free, moment / angle,
  counter-clockwise (+) and clockwise (−) separately; ``None`` where a solver does not
  compute it.
- the force–travel curve at the first angle, from zero to the maximum load
  (:func:`max_load`: ``load.max_load``, or twice the nominal load).
- on a flat plate (a design with a ``[tread]``, force loads): the springs and the tread in
  series, plate travel = hub travel(F) + tread deflection(F) and plate stiffness = F / plate
  travel per angle (:class:`TreadResponse`, computed here from the solver's travel, so every
  solver reports it).

Names carry their unit (``max_stress_MPa``, ``travel_mm``); values in the *load's* unit (N for
a force load, mm for a prescribed displacement) are the only exception, and go with
:attr:`WheelResponse.load_unit`.

What :func:`make_response` refuses to return (the same for every solver):

- a number that is not finite (NaN, ±inf) anywhere in the result (the tread's too): a
  :class:`~inwheel.errors.ConvergenceError` "the result is not finite: …";
- a stiffness K ≤ 0 at some load angle (:func:`check_stiffness`): the hub stands still or
  moves against its load, an equilibrium past a buckling or snap-through of the springs; a
  :class:`~inwheel.errors.ConvergenceError` "the stiffness at load angle … is … N/mm" (exit 1),
  not a result. (The beam solver first rejects a force-loaded Newton step that lands on such
  a state and cuts the step, so this is reached only when no step finds the loading path.)
- a hub travel at the nominal load larger than the free gap between hub body and rim body
  (``wheel.rim_body_radius − wheel.hub_body_radius``): the models have no contact, so the
  stiffness and stresses of a hub that went through the rim mean nothing. A
  :class:`~inwheel.errors.GeometryError` naming ``load.value``, with the load at which the hub
  reaches the rim (interpolated on the force–travel curve).

Where only the force–travel curve to the *maximum* load goes beyond the gap, the nominal result
stands and :attr:`WheelResponse.warnings` says at which load the hub reaches the rim (the curve
beyond it and the stress at the maximum load ignore the contact).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import ConvergenceError, GeometryError, InputError

if TYPE_CHECKING:
    from inwheel.design import ClampMode, Design, HubRotation
    from inwheel.geometry import WheelGeometry

FloatArray = NDArray[np.float64]


class SolverDetails(Protocol):
    """What only one kind of solver computes (e.g. the CalculiX continuum's corner-free
    peaks): a JSON block under ``json_key`` in :meth:`WheelResponse.to_json`."""

    json_key: str

    def to_json(self) -> dict[str, object]: ...


@dataclass(frozen=True)
class SpringStress:
    """Stress along every spring at one load case: ``s_mm`` (n,) arc length of the stations
    from the rim keypoint (mm), ``stress_MPa`` (N_SPK, n) in MPa (beam: fibre stress
    |N|/A + |M|/W; continuum: von Mises)."""

    s_mm: FloatArray
    stress_MPa: FloatArray


@dataclass(frozen=True)
class TreadResponse:
    """The wheel on a flat rigid plate at the nominal load: the hub–rim springs and the tread
    in series (``docs/analysis.md``, "The tread"). The plate lies where the load pushes the
    hub. ``shape``, ``material``: the tread's (``material`` None for a linear tread).
    ``load_N``: the nominal force's magnitude. ``deflection_mm``: the tread's own deflection
    δ_t(F). ``plate_travel_mm`` (n_angles,): hub travel + δ_t, the hub's approach to the
    plate (positive toward it); ``plate_stiffness_N_per_mm`` (n_angles,): F / plate travel.
    ``secant_stiffness_N_per_mm`` F/δ_t and ``tangent_stiffness_N_per_mm`` dF/dδ at δ_t: the
    tread alone. ``contact_half_length_mm``: half the contact length along the plate (None
    for a linear tread). ``curve_plate_travel_mm`` (k,): the force–travel curve's travel plus
    δ_t at each of its forces (the approach to the plate against ``curve_force_N``). For a
    displacement load these are None (the tread's deflection needs the wheel's load, which
    the solve does not prescribe). ``notes``: where the tread's law is outside its validity,
    or why a value is not defined."""

    shape: str
    material: str | None
    load_N: float | None
    deflection_mm: float | None
    plate_travel_mm: FloatArray | None
    plate_stiffness_N_per_mm: FloatArray | None
    secant_stiffness_N_per_mm: float | None
    tangent_stiffness_N_per_mm: float | None
    contact_half_length_mm: float | None
    curve_plate_travel_mm: FloatArray | None
    notes: tuple[str, ...] = ()

    @property
    def mean_plate_stiffness_N_per_mm(self) -> float | None:
        k = self.plate_stiffness_N_per_mm
        return None if k is None else float(np.mean(k))

    def to_json(self) -> dict[str, object]:
        def arr(a: FloatArray | None) -> list[float] | None:
            return None if a is None else _floats(a)

        return {"shape": self.shape, "material": self.material, "load_N": self.load_N,
                "deflection_mm": self.deflection_mm,
                "plate_travel_mm": arr(self.plate_travel_mm),
                "plate_stiffness_N_per_mm": arr(self.plate_stiffness_N_per_mm),
                "mean_plate_stiffness_N_per_mm": self.mean_plate_stiffness_N_per_mm,
                "secant_stiffness_N_per_mm": self.secant_stiffness_N_per_mm,
                "tangent_stiffness_N_per_mm": self.tangent_stiffness_N_per_mm,
                "contact_half_length_mm": self.contact_half_length_mm,
                "curve_plate_travel_mm": arr(self.curve_plate_travel_mm),
                "notes": list(self.notes)}


@dataclass(frozen=True)
class WheelResponse:
    """What one analysis of a wheel found. Lengths mm, forces N, stresses MPa, angles deg.

    Per load angle (arrays of shape (n_angles,)): ``angles_deg``, ``stiffness_N_per_mm``,
    ``travel_mm`` (hub displacement along the load), ``cross_travel_mm`` (across it),
    ``hub_rotation_deg`` (the free hub's turn; 0 when locked), ``max_stress_by_angle_MPa``.
    Peak: ``max_stress_MPa`` at spring ``max_stress_spoke`` (index), ``max_stress_s_mm`` along
    it (from the rim keypoint), at load angle ``max_stress_angle_deg``.
    ``stress``: the distribution along every spring at the first angle. The force–travel
    curve at the first angle: ``curve_travel_mm`` (k,) and ``curve_force_N`` (k,), up to
    ``max_load_value`` (load unit). ``hub_rotation``: ``locked``/``free`` (always stated).
    ``clamp``: fixed-joint clamping used (``fused`` for a model without a clamp, the
    one-piece CalculiX wheel whose springs merge into the rings). ``solver``: the registry
    name of the solver.
    ``deformed_mm``: per spring (N_SPK, n, 2) centreline points at the first angle, wheel
    frame; ``undeformed_mm`` the same unloaded. ``details``: the solver's own extras, or None.
    ``warnings``: sentences about results to read with care (e.g. the hub reaching the rim on
    the way to the maximum load); empty when there is nothing to say.
    ``tread``: the wheel on a flat plate with its tread in series (None without ``[tread]``).
    ``model``: what was modelled, as :func:`model_block` states it (JSON ``model``).
    """

    design: str
    solver: str
    hub_rotation: HubRotation
    clamp: ClampMode | Literal["fused"]
    joints: tuple[str, str]
    load_type: str
    load_value: float
    load_direction_deg: float
    angles_deg: FloatArray
    stiffness_N_per_mm: FloatArray
    travel_mm: FloatArray
    cross_travel_mm: FloatArray
    hub_rotation_deg: FloatArray
    max_stress_by_angle_MPa: FloatArray
    max_stress_MPa: float
    max_stress_spoke: int
    max_stress_s_mm: float
    max_stress_angle_deg: float
    stress: SpringStress
    curve_travel_mm: FloatArray
    curve_force_N: FloatArray
    max_load_value: float
    max_load_stress_MPa: float | None
    stored_energy_mJ: float
    torsional_stiffness_ccw_N_mm_per_rad: float | None
    torsional_stiffness_cw_N_mm_per_rad: float | None
    design_stress_MPa: float | None
    target_stiffness_N_per_mm: float | None
    elements_per_spring: int
    newton_iterations: int
    step_cuts: int
    wall_s: float
    deformed_mm: FloatArray
    undeformed_mm: FloatArray
    spring_length_mm: float
    flexible_length_mm: float
    details: SolverDetails | None = None
    warnings: tuple[str, ...] = ()
    tread: TreadResponse | None = None
    model: dict[str, object] = field(default_factory=dict)

    @property
    def load_unit(self) -> str:
        """The unit of ``load_value`` and ``max_load_value``: N (force) or mm (displacement)."""
        return "N" if self.load_type == "force" else "mm"

    @property
    def mean_stiffness_N_per_mm(self) -> float:
        return float(np.mean(self.stiffness_N_per_mm))

    @property
    def fluctuation(self) -> float:
        """(max K − min K) / mean K."""
        k = self.stiffness_N_per_mm
        return float((k.max() - k.min()) / k.mean())

    @property
    def stress_ratio(self) -> float | None:
        """Peak stress / design stress (None without a design stress)."""
        if self.design_stress_MPa is None:
            return None
        return self.max_stress_MPa / self.design_stress_MPa

    def to_json(self) -> dict[str, object]:
        """The JSON record written by ``inwheel analyze --json`` (stable keys; ``converged``
        is always true: a solve that does not converge raises instead of returning)."""
        def opt(v: float | None) -> float | None:
            return None if v is None else float(v)

        out: dict[str, object] = {
            "design": self.design,
            "solver": self.solver,
            "converged": True,
            "hub_rotation": self.hub_rotation,
            "clamp": self.clamp,
            "joints": {"rim": self.joints[0], "hub": self.joints[1]},
            "load": {"type": self.load_type, "value": self.load_value,
                     "direction_deg": self.load_direction_deg},
            "angles_deg": _floats(self.angles_deg),
            "stiffness_N_per_mm": _floats(self.stiffness_N_per_mm),
            "mean_stiffness_N_per_mm": self.mean_stiffness_N_per_mm,
            "fluctuation": self.fluctuation,
            "travel_mm": _floats(self.travel_mm),
            "cross_travel_mm": _floats(self.cross_travel_mm),
            "hub_rotation_deg": _floats(self.hub_rotation_deg),
            "max_stress_MPa": self.max_stress_MPa,
            "max_stress_by_angle_MPa": _floats(self.max_stress_by_angle_MPa),
            "max_stress_location": {"spoke": self.max_stress_spoke,
                                    "s_mm": self.max_stress_s_mm,
                                    "angle_deg": self.max_stress_angle_deg},
            "design_stress_MPa": opt(self.design_stress_MPa),
            "target_stiffness_N_per_mm": opt(self.target_stiffness_N_per_mm),
            "stored_energy_mJ": self.stored_energy_mJ,
            "torsional_stiffness_N_mm_per_rad": {
                "ccw": opt(self.torsional_stiffness_ccw_N_mm_per_rad),
                "cw": opt(self.torsional_stiffness_cw_N_mm_per_rad)},
            "force_travel": {"travel_mm": _floats(self.curve_travel_mm),
                             "force_N": _floats(self.curve_force_N)},
            "max_load_stress_MPa": opt(self.max_load_stress_MPa),
            "elements_per_spring": self.elements_per_spring,
            "newton_iterations": self.newton_iterations,
            "step_cuts": self.step_cuts,
            "wall_s": self.wall_s,
            "warnings": list(self.warnings),
            "tread": None if self.tread is None else self.tread.to_json(),
            "model": dict(self.model),
        }
        if self.details is not None:
            out[self.details.json_key] = self.details.to_json()
        return out


def _floats(a: FloatArray) -> list[float]:
    return [float(v) for v in np.asarray(a).ravel()]


def fluctuation_angles(n_spokes: int, n: int) -> FloatArray:
    """n load-angle offsets (deg) across half a spring pitch, 0 … 180/N_SPK."""
    if n == 1:
        return np.zeros(1)
    return np.linspace(0.0, 180.0 / n_spokes, n)


def free_gap(design: Design) -> float:
    """The radial gap between the hub body and the rim body (mm): how far the hub can move
    before it touches the rim."""
    return float(design.wheel.rim_body - design.wheel.hub_body)


def max_load(design: Design) -> float:
    """The maximum load of the force–travel curve (load unit): ``load.max_load``, or twice the
    nominal load. It must be at least the nominal load and of the same sign; a prescribed
    displacement (nominal and maximum) must stay inside the free gap between hub body and
    rim body (:func:`free_gap`)."""
    ld = design.load
    limit = ld.max_load if ld.max_load is not None else 2.0 * ld.value
    if limit * ld.value < 0 or abs(limit) < abs(ld.value):
        raise InputError(f"the maximum load must be at least the nominal load {ld.value:g} and "
                         f"of the same sign, got {limit:g}", "load.max_load")
    if ld.type == "displacement":
        gap = free_gap(design)
        if abs(ld.value) >= gap:
            raise InputError(f"a prescribed displacement must be smaller than the free gap "
                             f"{gap:g} mm between hub body and rim body, got {ld.value:g} mm",
                             "load.value")
        if abs(limit) >= gap:
            given = "" if ld.max_load is not None else " (default: twice the nominal load)"
            raise InputError(f"the maximum displacement{given} must be smaller than the free "
                             f"gap {gap:g} mm between hub body and rim body, got {limit:g} mm",
                             "load.max_load")
    return float(limit)


def check_finite(where: str, **values: Any) -> None:
    """Raise :class:`ConvergenceError` "the result is not finite" when a value (a number or an
    array) holds NaN or ±inf; ``where`` says what was solved ("beam solver, design x")."""
    bad = []
    for name, v in values.items():
        if v is None:
            continue
        if isinstance(v, SpringStress):
            v = v.stress_MPa
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            continue
        if not np.all(np.isfinite(a)):
            bad.append(name)
    if bad:
        raise ConvergenceError(
            f"the result is not finite: {', '.join(bad)} ({where}); the design is outside what "
            "the model can compute (e.g. a modulus or section so small, or a load so large, "
            "that the numbers overflow)")


def check_stiffness(design: Design, stiffness_N_per_mm: Any, travel_mm: Any) -> None:
    """Raise :class:`ConvergenceError` when the stiffness at the nominal load is not positive
    at some load angle: the equilibrium found has the hub standing still or moving against its
    load, a state past a buckling or snap-through of the springs (or, under a force load,
    another branch the solver jumped to), not a stiffness of the wheel."""
    k = np.asarray(stiffness_N_per_mm, dtype=float)
    bad = np.flatnonzero(~(k > 0))
    if len(bad) == 0:
        return
    i = int(bad[0])
    ld = design.load
    unit = "N" if ld.type == "force" else "mm"
    angle = float(fluctuation_angles(design.wheel.n_spokes, ld.angles)[i]) \
        if len(k) == ld.angles else 0.0
    travel = float(np.asarray(travel_mm, dtype=float)[i])
    raise ConvergenceError(
        f"the stiffness at load angle +{angle:.4g}° is {float(k[i]):.4g} N/mm (hub travel "
        f"{travel:.4g} mm under the load {ld.value:g} {unit}): the equilibrium found is past a "
        "buckling or snap-through of the springs, not a stiffness (stiffer springs or a "
        "smaller load)")


def contact_load(travel_mm: FloatArray, force: FloatArray, gap: float) -> float | None:
    """The load at which the hub travel along the force–travel curve first reaches ``gap``
    (linear interpolation between the curve's points); None when it never does."""
    t = np.abs(np.asarray(travel_mm, dtype=float))
    f = np.asarray(force, dtype=float)
    hit = np.flatnonzero(t >= gap)
    if len(hit) == 0:
        return None
    i = int(hit[0])
    if i == 0:
        return float(f[0])
    w = (gap - t[i - 1]) / (t[i] - t[i - 1])
    return float(f[i - 1] + w * (f[i] - f[i - 1]))


def check_travel(design: Design, travel_mm: Any, cross_travel_mm: Any,
                 curve_travel_mm: Any, curve_force_N: Any) -> list[str]:
    """Raise :class:`GeometryError` when the hub's travel at the nominal load (any angle)
    reaches the free gap between hub body and rim body; return the warnings of a force–travel
    curve that reaches it only on the way to the maximum load (see the module docstring)."""
    unit = "N" if design.load.type == "force" else "mm"
    gap = free_gap(design)
    move = np.hypot(np.asarray(travel_mm, dtype=float), np.asarray(cross_travel_mm, dtype=float))
    ct = np.asarray(curve_travel_mm, dtype=float)
    cf = np.asarray(curve_force_N, dtype=float)
    at = contact_load(ct, cf, gap)
    at_text = "" if at is None else f"; it reaches the rim at about {at:.4g} N"
    if move.size and float(np.max(move)) >= gap:
        raise GeometryError(
            f"the hub travels {float(np.max(move)):.4g} mm at the nominal load "
            f"{design.load.value:g} {unit}, more than the free gap {gap:.4g} mm between hub body "
            f"and rim body{at_text}: the hub would hit the rim, and the model has no contact "
            "(stiffer springs or a smaller load)", "load.value")
    if at is not None:
        return [f"the hub reaches the rim (travel {gap:.4g} mm, the free gap between hub body "
                f"and rim body) at about {at:.4g} N, below the maximum load of the "
                "force–travel curve: the curve beyond it and the stress at the maximum load "
                "ignore the contact"]
    return []


def make_response(design: Design, geometry: WheelGeometry, solver: str,
                  **solved: Any) -> WheelResponse:
    """The one way to build a :class:`WheelResponse`: what comes from the design and its
    geometry (name, load, joints, hub rotation, clamp, criteria, load angles, spring lengths)
    is filled here; ``solved`` holds what the solver computed (the remaining fields).
    Non-finite numbers and a hub travel through the rim are refused (see the module
    docstring); a curve that reaches the rim only towards the maximum load adds a warning."""
    d = design
    check_finite(f"{solver} solver, design {d.name}",
                 **{k: v for k, v in solved.items() if k != "details"})
    check_stiffness(d, solved["stiffness_N_per_mm"], solved["travel_mm"])
    warnings = check_travel(d, solved["travel_mm"], solved["cross_travel_mm"],
                            solved["curve_travel_mm"], solved["curve_force_N"])
    solved.setdefault("warnings", tuple(warnings))
    tread = tread_response(d, solved["travel_mm"], solved["curve_travel_mm"],
                           solved["curve_force_N"])
    if tread is not None:
        check_finite(f"{solver} solver, design {d.name}, the tread",
                     **{f"tread.{k}": v for k, v in vars(tread).items()})
    return WheelResponse(
        design=d.name, solver=solver, hub_rotation=d.load.hub_rotation, clamp=d.joints.clamp,
        model=model_block(d, solver),
        joints=(d.joints.rim, d.joints.hub), load_type=d.load.type, load_value=d.load.value,
        load_direction_deg=d.load.direction,
        angles_deg=fluctuation_angles(d.wheel.n_spokes, d.load.angles),
        design_stress_MPa=d.load.design_stress,
        target_stiffness_N_per_mm=d.load.target_stiffness,
        spring_length_mm=geometry.spoke.length,
        flexible_length_mm=geometry.spoke.flexible_length,
        tread=tread, **solved)


def tread_response(design: Design, travel_mm: FloatArray, curve_travel_mm: FloatArray,
                   curve_force_N: FloatArray) -> TreadResponse | None:
    """The wheel on a flat plate: the springs' hub travel (per angle, at the nominal load, along
    it) and the tread's deflection in series (None without ``[tread]``)."""
    spec = design.tread
    if spec is None:
        return None
    from inwheel.tread import tread_law

    law = tread_law(spec)
    if design.load.type != "force":
        return TreadResponse(spec.shape, spec.material, None, None, None, None, None, None,
                             None, None, notes=(
                                 "the plate stiffness is not defined for a displacement load: "
                                 "the tread's deflection needs the wheel's load; give a force "
                                 "load (load.type = \"force\")",))
    value = float(design.load.value)
    force = abs(value)
    sign = 1.0 if value > 0 else -1.0
    dt = law.deflection_mm(force)
    plate = sign * np.asarray(travel_mm, dtype=float) + dt  # the hub's approach to the plate
    cf = np.asarray(curve_force_N, dtype=float)
    curve_plate = sign * np.asarray(curve_travel_mm, dtype=float) + np.array(
        [law.deflection_mm(abs(float(f))) for f in cf])
    return TreadResponse(
        shape=spec.shape, material=spec.material, load_N=force, deflection_mm=dt,
        plate_travel_mm=plate, plate_stiffness_N_per_mm=force / plate,
        secant_stiffness_N_per_mm=force / dt, tangent_stiffness_N_per_mm=
        law.tangent_stiffness_N_per_mm(dt), contact_half_length_mm=
        law.contact_half_length_mm(dt), curve_plate_travel_mm=curve_plate,
        notes=law.notes(dt))


# the CalculiX models: (what the wheel is, how the width enters)
_CCX_MODELS: dict[str, tuple[str, str]] = {
    "calculix": ("springs between rigid hub and rim bodies", "plane stress"),
    "calculix-beam": ("B32R beams between rigid hub and rim bodies", "plane stress"),
    "calculix-onepiece": ("one piece: hub ring, springs and rim ring", "plane stress"),
    "calculix-3d": ("springs between rigid hub and rim bodies", "3D bricks, real width"),
    "calculix-onepiece-3d": ("one piece: hub ring, springs and rim ring",
                             "3D bricks, real width"),
}


def model_block(design: Design, solver: str) -> dict[str, object]:
    """What a solver modelled for ``design`` (the JSON ``model`` block, one line in
    ``inwheel analyze``): ``wheel`` (the reading of the joints and bodies), ``width`` (plane
    stress, or the real width), ``clamp`` (the fixed joints' clamp where the model has one,
    else None), ``wedge_gap`` (section heights, ``fused`` only), ``curved_stress`` (the beam
    model's curved-bar fibre stress), ``summary`` (one sentence). The beam model's defaults
    read a fixed-joint wheel as the one-piece wheel at its real width (docs/analysis.md)."""
    fixed = "fixed" in (design.joints.hub, design.joints.rim)
    clamp = design.joints.clamp if fixed else None
    if solver in _CCX_MODELS:
        wheel, width = _CCX_MODELS[solver]
        if "onepiece" in solver:
            clamp = None
        summary = f"CalculiX {solver}: {wheel}, {width}"
        return {"wheel": wheel, "width": width, "clamp": clamp, "wedge_gap": None,
                "curved_stress": None, "summary": summary}
    width = ("real width (plate-strip bending stiffness)" if design.mesh.width == "plate"
             else "plane stress")
    if not fixed:
        wheel = "pinned springs between rigid hub and rim bodies"
    elif design.joints.clamp == "fused":
        wheel = "one piece (fused clamp with root compliance)"
    else:
        wheel = f"springs clamped to rigid bodies ({design.joints.clamp} clamp)"
    summary = f"{solver} model: {wheel}, {width}"
    if design.mesh.curved_stress:
        summary += ", curved-bar stress"
    return {"wheel": wheel, "width": width, "clamp": clamp,
            "wedge_gap": design.joints.wedge_gap if clamp == "fused" else None,
            "curved_stress": design.mesh.curved_stress, "summary": summary}
