"""Wheel analysis: stiffness at several wheel angles, fluctuation, stresses, force–travel
curve, stored energy and torsional stiffness — the :class:`WheelResponse`.

Definitions (SPEC §3):
- load angles: the load direction turned by 0 … 180/N_SPK degrees (half a spring pitch) from
  the design's direction, ``load.angles`` points; ``angles_deg`` are these offsets. The first
  angle is loaded from zero; each further angle starts from the previous equilibrium at full
  load (as a loaded wheel rolls on), falling back to loading from zero if that fails.
- K_i = (reaction along the load direction) / (hub displacement along it), N/mm.
- fluctuation = (max K − min K) / mean K.
- stress: beam fibre stress max |N/A ± M·c/I| = |N|/A + |M|·6/(B·H²) at every element end.
- stored energy: the springs' strain energy at the nominal load (N·mm = mJ).
- torsional stiffness: hub turned ±``torsion_angle`` with its translation free (zero force),
  moment / angle, counter-clockwise (+) and clockwise (−) separately (SPEC §10).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from inwheel.beam import BeamModel, HubLoad, HubSolution, build_beam_model, solve_wheel
from inwheel.design import ClampMode, Design, HubRotation
from inwheel.errors import InputError
from inwheel.geometry import WheelGeometry, build_wheel, rotation

FloatArray = NDArray[np.float64]

@dataclass(frozen=True)
class SpringStress:
    """Fibre stress along every spring at one load case: ``s`` (n+1,) arc length of the beam
    nodes from the rim keypoint (mm), ``stress`` (N_SPK, n+1) in MPa."""

    s: FloatArray
    stress: FloatArray


@dataclass(frozen=True)
class WheelResponse:
    """What one analysis of a wheel found. Lengths mm, forces N, stresses MPa, angles deg.

    Per load angle (arrays of shape (n_angles,)): ``angles_deg``, ``stiffness_N_per_mm``,
    ``travel_mm`` (hub displacement along the load), ``cross_travel_mm`` (across it),
    ``hub_rotation_deg`` (the free hub's turn; 0 when locked), ``max_stress_by_angle_MPa``.
    Peak: ``max_stress_MPa`` at spring ``max_stress_spoke``, ``max_stress_s_mm`` along it
    (from the rim keypoint), at load angle ``max_stress_angle_deg``.
    ``stress``: the distribution along every spring at the first angle. ``curve``: (k, 2)
    hub travel (mm) vs force (N) at the first angle up to ``curve_limit``.
    ``torsional_stiffness_ccw``/``_cw``: N·mm/rad. ``hub_rotation``: ``locked``/``free``
    (always stated). ``clamp``: fixed-joint clamping used. ``solver``: which solver.
    ``deformed``: per spring (N, n+1, 2) node positions at the first angle, wheel frame;
    ``undeformed`` the same unloaded.
    """

    design: str
    solver: str
    hub_rotation: HubRotation
    clamp: ClampMode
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
    curve: FloatArray
    curve_limit: float
    max_load_stress_MPa: float | None
    stored_energy_mJ: float
    torsional_stiffness_ccw: float | None
    torsional_stiffness_cw: float | None
    design_stress: float | None
    target_stiffness: float | None
    elements_per_spring: int
    newton_iterations: int
    step_cuts: int
    converged: bool
    wall_s: float
    deformed: FloatArray
    undeformed: FloatArray
    spring_length_mm: float
    flexible_length_mm: float

    @property
    def mean_stiffness(self) -> float:
        return float(np.mean(self.stiffness_N_per_mm))

    @property
    def fluctuation(self) -> float:
        """(max K − min K) / mean K."""
        k = self.stiffness_N_per_mm
        return float((k.max() - k.min()) / k.mean())

    @property
    def stress_ratio(self) -> float | None:
        """Peak stress / design stress (None without a design stress)."""
        return None if self.design_stress is None else self.max_stress_MPa / self.design_stress

    def to_json(self) -> dict[str, object]:
        """The JSON record written by ``inwheel analyze --json`` (stable keys)."""
        def opt(v: float | None) -> float | None:
            return None if v is None else float(v)

        return {
            "design": self.design,
            "solver": self.solver,
            "converged": self.converged,
            "hub_rotation": self.hub_rotation,
            "clamp": self.clamp,
            "joints": {"rim": self.joints[0], "hub": self.joints[1]},
            "load": {"type": self.load_type, "value": self.load_value,
                     "direction_deg": self.load_direction_deg},
            "angles_deg": [float(a) for a in self.angles_deg],
            "stiffness_N_per_mm": [float(k) for k in self.stiffness_N_per_mm],
            "mean_stiffness_N_per_mm": self.mean_stiffness,
            "fluctuation": self.fluctuation,
            "travel_mm": [float(v) for v in self.travel_mm],
            "cross_travel_mm": [float(v) for v in self.cross_travel_mm],
            "hub_rotation_deg": [float(v) for v in self.hub_rotation_deg],
            "max_stress_MPa": self.max_stress_MPa,
            "max_stress_by_angle_MPa": [float(v) for v in self.max_stress_by_angle_MPa],
            "max_stress_location": {"spoke": self.max_stress_spoke,
                                    "s_mm": self.max_stress_s_mm,
                                    "angle_deg": self.max_stress_angle_deg},
            "design_stress_MPa": opt(self.design_stress),
            "target_stiffness_N_per_mm": opt(self.target_stiffness),
            "stored_energy_mJ": self.stored_energy_mJ,
            "torsional_stiffness_N_mm_per_rad": {"ccw": opt(self.torsional_stiffness_ccw),
                                                 "cw": opt(self.torsional_stiffness_cw)},
            "force_travel": {"travel_mm": [float(v) for v in self.curve[:, 0]],
                             "force_N": [float(v) for v in self.curve[:, 1]]},
            "max_load_stress_MPa": opt(self.max_load_stress_MPa),
            "elements_per_spring": self.elements_per_spring,
            "newton_iterations": self.newton_iterations,
            "step_cuts": self.step_cuts,
            "wall_s": self.wall_s,
        }


def element_stress(model: BeamModel, forces: FloatArray) -> FloatArray:
    """Fibre stress at both ends of every element, (…, n, 2) MPa, from local forces
    (…, n, 3) = (N, M1, M2): |N|/A + |M|/(B·H²/6) with the section of the end's node."""
    h1, h2 = model.H_nodes[:-1], model.H_nodes[1:]
    b = model.B
    axial = np.abs(forces[..., 0])
    return np.stack([axial / (b * h1) + np.abs(forces[..., 1]) * 6.0 / (b * h1**2),
                     axial / (b * h2) + np.abs(forces[..., 2]) * 6.0 / (b * h2**2)], axis=-1)


def node_stress(model: BeamModel, forces: FloatArray) -> FloatArray:
    """Fibre stress at the beam nodes, (…, n+1) MPa: the larger of the adjacent element ends."""
    se = element_stress(model, forces)
    out = np.zeros(se.shape[:-2] + (se.shape[-2] + 1,))
    out[..., :-1] = se[..., 0]
    out[..., 1:] = np.maximum(out[..., 1:], se[..., 1])
    return out


def strain_energy(model: BeamModel, forces: FloatArray) -> float:
    """Σ over elements of N²/(2 ka) + ½ Mᵀ kb⁻¹ M (N·mm), exact for the local law."""
    N, M1, M2 = forces[..., 0], forces[..., 1], forces[..., 2]
    det = model.kb11**2 - model.kb12**2
    ub = 0.5 * (model.kb11 * (M1**2 + M2**2) - 2.0 * model.kb12 * M1 * M2) / det
    return float(np.sum(0.5 * N**2 / model.ka + ub))


def fluctuation_angles(n_spokes: int, n: int) -> FloatArray:
    """n load-angle offsets (deg) across half a spring pitch, 0 … 180/N_SPK."""
    if n == 1:
        return np.zeros(1)
    return np.linspace(0.0, 180.0 / n_spokes, n)


@dataclass(frozen=True)
class PreparedWheel:
    """A design turned into geometry and a beam model, reusable across load cases."""

    design: Design
    geometry: WheelGeometry
    model: BeamModel


def prepare(design: Design, check: bool = True) -> PreparedWheel:
    geom = build_wheel(design, check=check)
    model = build_beam_model(geom.spoke, design.material, design.mesh.elements,
                             design.mesh.shear)
    return PreparedWheel(design, geom, model)


def _hub_load(design: Design, direction_deg: float, value: float, free: bool) -> HubLoad:
    a = math.radians(direction_deg)
    if design.load.type == "force":
        return HubLoad.force(a, value, free)
    return HubLoad.displacement(a, value, free)


def _solve(p: PreparedWheel, load: HubLoad, steps: int | None = None,
           grow: bool = True, start: HubSolution | None = None) -> HubSolution:
    d = p.design
    unit = "N" if d.load.type == "force" else "mm"
    return solve_wheel(p.model, d.wheel.n_spokes, load,
                       steps=steps or d.solver.steps, max_iterations=d.solver.max_iterations,
                       tolerance=d.solver.tolerance, max_cuts=d.solver.max_cuts,
                       length_scale=d.wheel.rim_radius, load_unit=unit,
                       load_scale=abs(load.values[0]) if not load.prescribed[2]
                       or load.values[2] == 0 else abs(load.values[2]),
                       grow=grow, start=start)


def override(design: Design, *, angles: int | None = None,
             hub_rotation: HubRotation | None = None, load: float | None = None,
             clamp: ClampMode | None = None, elements: int | None = None) -> Design:
    """A copy of ``design`` with the CLI's overrides applied (None = keep)."""
    ld = design.load
    if angles is not None:
        ld = replace(ld, angles=angles)
    if hub_rotation is not None:
        ld = replace(ld, hub_rotation=hub_rotation)
    if load is not None:
        ld = replace(ld, value=load)
    out = replace(design, load=ld)
    if clamp is not None:
        out = replace(out, joints=replace(out.joints, clamp=clamp))
    if elements is not None:
        out = replace(out, mesh=replace(out.mesh, elements=elements))
    return out


def analyze(design: Design, *, curve: bool = True, torsion: bool = True,
            curve_points: int = 12, torsion_angle_deg: float = 1.0) -> WheelResponse:
    """Analyse ``design`` with the built-in beam solver (see module docstring)."""
    t0 = time.perf_counter()
    p = prepare(design)
    return analyze_prepared(p, curve=curve, torsion=torsion, curve_points=curve_points,
                            torsion_angle_deg=torsion_angle_deg, t0=t0)


def analyze_prepared(p: PreparedWheel, *, curve: bool = True, torsion: bool = True,
                     curve_points: int = 12, torsion_angle_deg: float = 1.0,
                     t0: float | None = None) -> WheelResponse:
    t0 = time.perf_counter() if t0 is None else t0
    d, model, geom = p.design, p.model, p.geometry
    free = d.load.hub_rotation == "free"
    offsets = fluctuation_angles(d.wheel.n_spokes, d.load.angles)
    # the first angle is loaded from zero; each next angle starts from the previous one's
    # equilibrium at the full load (the wheel rolling on under its load)
    sols: list[HubSolution] = []
    for off in offsets:
        sols.append(_solve(p, _hub_load(d, d.load.direction + off, d.load.value, free),
                           start=sols[-1] if sols else None))
    K = np.array([s.z_force[0] / s.z[0] for s in sols])
    iters = sum(s.iterations for s in sols)
    cuts = sum(s.cuts for s in sols)
    sig_nodes = [node_stress(model, s.element_forces) for s in sols]
    peaks = np.array([float(sn.max()) for sn in sig_nodes])
    ia = int(np.argmax(peaks))
    k_sp, i_node = np.unravel_index(int(np.argmax(sig_nodes[ia])), sig_nodes[ia].shape)
    s0 = sols[0]
    betas = geom.spoke_angles()
    deformed = np.stack([(model.X0 + s0.d[k, :, :2]) @ rotation(b).T
                         for k, b in enumerate(betas)])
    undeformed = np.stack([model.X0 @ rotation(b).T for b in betas])

    curve_arr = s0.path
    limit = d.load.value
    max_load_stress = None
    if curve:
        limit = d.load.max_load if d.load.max_load is not None else 2.0 * d.load.value
        if limit * d.load.value < 0 or abs(limit) < abs(d.load.value):
            raise InputError("the maximum load must be at least the nominal load and of the "
                             "same sign", "load.max_load")
        cs = _solve(p, _hub_load(d, d.load.direction, limit, free), steps=curve_points,
                    grow=False)
        curve_arr = cs.path
        iters += cs.iterations
        max_load_stress = float(node_stress(model, cs.element_forces).max())
    tccw = tcw = None
    if torsion:
        vals = []
        for sgn in (1.0, -1.0):
            ang = sgn * math.radians(torsion_angle_deg)
            ts = _solve(p, HubLoad.rotation(ang))
            vals.append(float(ts.z_force[2] / ang))
            iters += ts.iterations
        tccw, tcw = vals
    return WheelResponse(
        design=d.name, solver="beam", hub_rotation=d.load.hub_rotation, clamp=d.joints.clamp,
        joints=(d.joints.rim, d.joints.hub), load_type=d.load.type, load_value=d.load.value,
        load_direction_deg=d.load.direction, angles_deg=offsets, stiffness_N_per_mm=K,
        travel_mm=np.array([s.z[0] for s in sols]),
        cross_travel_mm=np.array([s.z[1] for s in sols]),
        hub_rotation_deg=np.degrees([s.z[2] for s in sols]),
        max_stress_by_angle_MPa=peaks, max_stress_MPa=float(peaks[ia]),
        max_stress_spoke=int(k_sp), max_stress_s_mm=float(model.s[i_node]),
        max_stress_angle_deg=float(offsets[ia]),
        stress=SpringStress(model.s.copy(), sig_nodes[0]), curve=curve_arr,
        curve_limit=float(limit), max_load_stress_MPa=max_load_stress,
        stored_energy_mJ=strain_energy(model, s0.element_forces),
        torsional_stiffness_ccw=tccw, torsional_stiffness_cw=tcw,
        design_stress=d.load.design_stress, target_stiffness=d.load.target_stiffness,
        elements_per_spring=model.n_elements, newton_iterations=iters, step_cuts=cuts,
        converged=True, wall_s=time.perf_counter() - t0, deformed=deformed,
        undeformed=undeformed, spring_length_mm=geom.spoke.length,
        flexible_length_mm=geom.spoke.flexible_length)
