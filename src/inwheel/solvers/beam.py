"""The built-in beam solver: the wheel's large-deflection response from the corotational
Timoshenko beam model of :mod:`inwheel.beam` (one spring solved for a hub motion and condensed
to the hub, all N copies by rotation; see ``docs/theory/beam.md``).

Beam-specific readings of the common definitions (:mod:`inwheel.response`):

- the first load angle is loaded from zero; each further angle starts from the previous
  equilibrium at full load (as a loaded wheel rolls on), falling back to loading from zero if
  that fails.
- stress: beam fibre stress max |N/A ± M·c/I| = |N|/A + |M|·6/(B·H²) at every element end,
  with the section height of the end's node.
- stored energy: Σ over elements of the exact local strain energy.
- torsional stiffness: hub turned ±``torsion_angle_deg`` with its translation free.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from inwheel.beam import BeamModel, HubLoad, HubSolution, build_beam_model, solve_wheel
from inwheel.design import Design
from inwheel.geometry import build_wheel, rotation
from inwheel.response import (
    SpringStress,
    WheelResponse,
    check_finite,
    check_travel,
    fluctuation_angles,
    make_response,
    max_load,
)
from inwheel.solvers import Prepared

FloatArray = NDArray[np.float64]


def element_stress(model: BeamModel, forces: FloatArray) -> FloatArray:
    """Fibre stress at both ends of every element, (…, n, 2) MPa, from local forces
    (…, n, 3) = (N, M1, M2): |N|/A + |M|/(B·H²/6) with the section of the end's node."""
    h1, h2 = model.H_nodes[:-1], model.H_nodes[1:]
    b = model.B
    w1, w2 = 6.0 / (b * h1**2), 6.0 / (b * h2**2)
    if model.bend_factor is not None:  # the curved bar's inner fibre (mesh.curved_stress)
        w1, w2 = w1 * model.bend_factor[:-1], w2 * model.bend_factor[1:]
    axial = np.abs(forces[..., 0])
    return np.stack([axial / (b * h1) + np.abs(forces[..., 1]) * w1,
                     axial / (b * h2) + np.abs(forces[..., 2]) * w2], axis=-1)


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


def prepare(design: Design, check: bool = True) -> Prepared:
    """Geometry (with every check unless ``check`` is false) and the beam model: 5–9 ms."""
    geom = build_wheel(design, check=check)
    model = build_beam_model(geom.spoke, design.material, design.mesh.elements,
                             design.mesh.shear, design.mesh.width, design.mesh.curved_stress)
    return Prepared(design, geom, "beam", model)


def _hub_load(design: Design, direction_deg: float, value: float, free: bool) -> HubLoad:
    a = math.radians(direction_deg)
    if design.load.type == "force":
        return HubLoad.force(a, value, free)
    return HubLoad.displacement(a, value, free)


def _solve(p: Prepared, load: HubLoad, steps: int | None = None,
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


@dataclass
class BeamSolver:
    """The built-in beam solver behind the :class:`~inwheel.solvers.Solver` protocol.
    ``curve_points``: load steps of the force–travel curve; ``torsion_angle_deg``: the hub
    turn of the torsional-stiffness solves."""

    curve_points: int = 12
    torsion_angle_deg: float = 1.0
    name: str = "beam"

    def prepare(self, design: Design) -> Prepared:
        return prepare(design)

    def solve(self, prepared: Prepared, *, curve: bool = True,
              torsion: bool = True) -> WheelResponse:
        return analyze_prepared(prepared, curve=curve, torsion=torsion,
                                curve_points=self.curve_points,
                                torsion_angle_deg=self.torsion_angle_deg)


def analyze_prepared(p: Prepared, *, curve: bool = True, torsion: bool = True,
                     curve_points: int = 12, torsion_angle_deg: float = 1.0,
                     t0: float | None = None,
                     solutions: list[HubSolution] | None = None) -> WheelResponse:
    """The beam analysis of a prepared design (see the module docstring); ``t0``: the
    ``perf_counter`` time the reported ``wall_s`` counts from (default: now).
    ``solutions``: a list that receives the converged solution of every load angle (the
    design sensitivities start from them, :mod:`inwheel.sensitivity`)."""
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
        if len(sols) == 1:  # refuse a non-finite or through-the-rim answer before more work
            s = sols[0]
            check_finite(f"beam solver, design {d.name}", travel_mm=s.z, force_N=s.z_force)
            check_travel(d, s.z[:1], s.z[1:2], s.path[:, 0], s.path[:, 1])
    if solutions is not None:
        solutions.extend(sols)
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
        limit = max_load(d)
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
        # a hub that turns freely (revolute pins at the centre) has no torsional stiffness:
        # what the solve returns there is round-off (1e-17 N mm/rad), of either sign; below
        # 1e-12 of the translational scale K R_R^2 it is reported as 0
        scale = 1e-12 * abs(float(np.mean(K))) * d.wheel.rim_radius**2
        tccw, tcw = (0.0 if abs(v) <= scale else v for v in vals)
    return make_response(
        d, geom, "beam", stiffness_N_per_mm=K,
        travel_mm=np.array([s.z[0] for s in sols]),
        cross_travel_mm=np.array([s.z[1] for s in sols]),
        hub_rotation_deg=np.degrees([s.z[2] for s in sols]),
        max_stress_by_angle_MPa=peaks, max_stress_MPa=float(peaks[ia]),
        max_stress_spoke=int(k_sp), max_stress_s_mm=float(model.s[i_node]),
        max_stress_angle_deg=float(offsets[ia]),
        stress=SpringStress(model.s.copy(), sig_nodes[0]),
        curve_travel_mm=np.asarray(curve_arr[:, 0], dtype=float),
        curve_force_N=np.asarray(curve_arr[:, 1], dtype=float),
        max_load_value=float(limit), max_load_stress_MPa=max_load_stress,
        stored_energy_mJ=strain_energy(model, s0.element_forces),
        torsional_stiffness_ccw_N_mm_per_rad=tccw, torsional_stiffness_cw_N_mm_per_rad=tcw,
        elements_per_spring=model.n_elements, newton_iterations=iters, step_cuts=cuts,
        wall_s=time.perf_counter() - t0, deformed_mm=deformed, undeformed_mm=undeformed)
