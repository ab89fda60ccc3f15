"""The side load: a lateral force on the rim, out of the wheel plane, on the 3D CalculiX models
(``calculix-3d``: the springs between rigid hub and rim bodies; ``calculix-onepiece-3d``: the
one-piece wheel), linear (small deflection). ``docs/calculix.md`` ("The side load") has the
choices, the verification and the measured tables.

The model is the plane model extruded through the width (:mod:`inwheel.calculix.solid`), with
these changes for an out-of-plane load:

- **the rim is a rigid body** (the set ``RIMFIX`` the plane model holds: the springs' rim end
  faces, the rim pin lines of a revolute wheel, the one-piece rim ring's outer face) with its
  own reference and rotation nodes at the wheel centre; the **hub is held** (its reference
  and rotation nodes in all six DOFs: the axle);
- **half width with the antisymmetric condition**: a lateral load is antisymmetric about the
  mid-plane z = 0 (mirroring z → −z turns F_z into −F_z), so the in-plane displacements
  vanish there: u_x = u_y = 0 on z = 0 (u_z free), the half model carries F_z/2. The
  bodies' in-plane translation and their rotation about z are zero by the same argument and
  are held; verified against the full width (``tests/calculix/test_ccx_side_load.py``);
- **the rim's tilt**: ``rim="free"`` (default; our reading of the hand-truck maker's test,
  whose set-up the thesis does not describe: the wheel on its axle pushed sideways at the
  tread): the rim body may tilt about x and y and
  the force acts at the ground contact point (the design's load direction, at the tread's
  outer radius, else the rim body's), i.e. F_z at the centre plus the moment r × F;
  ``rim="guided"``: the rim translates laterally without tilting (force at the centre), the
  pure lateral stiffness of the spring pattern. (For N ≥ 3 springs a central z force does not
  tilt the rim by the pattern's symmetry, so "free with the force at the centre" is
  "guided".)

Reported: the lateral deflection of the rim at the load point (``free``: centre translation
plus the tilt times the contact radius; ``guided``: the translation), lateral stiffness
F / deflection, the rim's tilt, and the peak von Mises stress over the spring nodes with and
without the singular corners (the same exclusion as the in-plane models).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from inwheel.calculix.deck import CcxModel, Fix, RigidBody, Step, node_set, write_deck
from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.model import WheelModel, plane_model
from inwheel.calculix.post import _corner_mask, _field, _peaks
from inwheel.calculix.results import parse_dat, parse_frd
from inwheel.calculix.run import run_ccx
from inwheel.calculix.solid import SYMMETRY_SET, SolidOptions, extrude_ccx, project
from inwheel.design import Design
from inwheel.errors import InputError
from inwheel.geometry import WheelGeometry, build_wheel

RimTilt = Literal["free", "guided"]
SideModelName = Literal["calculix-3d", "calculix-onepiece-3d"]
SIDE_MODELS: tuple[str, ...] = ("calculix-3d", "calculix-onepiece-3d")
RIM_SET = "RIMFIX"
RIM_NODES = "RIMNODES"


@dataclass(frozen=True)
class SideLoadOptions:
    """Controls of a side-load run. ``mesh``: the plane mesh; ``solid``: layers through the
    (half) width (``symmetric`` = half width with the antisymmetric mid-plane);
    ``rim``: ``free`` (tilts; force at the contact point) or ``guided`` (no tilt; force at
    the centre); ``contact_radius_mm``: where the force acts (``free``; default the tread's
    outer radius, else the rim body radius); ``corner_radius``: the singular-corner exclusion
    radius in section heights; ``timeout`` (s), ``threads``, ``executable``, ``keep`` as
    :class:`~inwheel.calculix.solve.CalculixOptions`."""

    mesh: MeshOptions = field(default_factory=MeshOptions)
    solid: SolidOptions = field(default_factory=lambda: SolidOptions(layers=2))
    rim: RimTilt = "free"
    contact_radius_mm: float | None = None
    corner_radius: float = 1.0
    timeout: float = 1800.0
    threads: int = 1
    executable: str | None = None
    keep: Path | None = None

    def __post_init__(self) -> None:
        if self.rim not in ("free", "guided"):
            raise InputError(f"must be 'free' or 'guided', got {self.rim!r}", "side_load.rim")
        if self.contact_radius_mm is not None and not self.contact_radius_mm > 0:
            raise InputError(f"must be > 0 mm, got {self.contact_radius_mm}",
                             "side_load.contact_radius_mm")


@dataclass(frozen=True)
class SideLoadResult:
    """A side-load run: ``force_N`` lateral on the rim; ``lateral_deflection_mm`` of the rim
    at the load point (along the force), ``centre_deflection_mm`` of the rim centre,
    ``lateral_stiffness_N_per_mm`` = force / deflection at the load point; ``tilt_deg`` the
    rim's tilt (0 when guided); ``max_stress_MPa`` the peak von Mises without the singular
    corners (``max_stress_with_corners_MPa`` with them) and where (``peak_xyz_mm``,
    ``peak_spring``); ``model``, ``rim``, ``contact_radius_mm``; mesh size, ``layers`` per half
    width, ``wall_s`` of the ccx run."""

    force_N: float
    lateral_deflection_mm: float
    centre_deflection_mm: float
    lateral_stiffness_N_per_mm: float
    tilt_deg: float
    max_stress_MPa: float
    max_stress_with_corners_MPa: float
    peak_xy_mm: tuple[float, float]
    peak_spring: int
    model: str
    rim: str
    contact_radius_mm: float
    nodes: int
    elements: int
    layers: int
    wall_s: float

    def to_json(self) -> dict[str, object]:
        return {
            "force_N": self.force_N, "lateral_deflection_mm": self.lateral_deflection_mm,
            "centre_deflection_mm": self.centre_deflection_mm,
            "lateral_stiffness_N_per_mm": self.lateral_stiffness_N_per_mm,
            "tilt_deg": self.tilt_deg, "max_stress_MPa": self.max_stress_MPa,
            "max_stress_with_corners_MPa": self.max_stress_with_corners_MPa,
            "peak_xy_mm": list(self.peak_xy_mm), "peak_spring": self.peak_spring,
            "model": self.model, "rim": self.rim, "contact_radius_mm": self.contact_radius_mm,
            "nodes": self.nodes, "elements": self.elements, "layers": self.layers,
            "wall_s": self.wall_s}


def antisymmetric(ccx: CcxModel) -> CcxModel:
    """An extruded half-width model with its symmetry plane (u_z = 0 on ``ZSYM``) turned into
    the antisymmetric one for an out-of-plane load: u_x = u_y = 0 on z = 0, u_z free."""
    fixes = [Fix(SYMMETRY_SET, 1, 2) if (f.target == SYMMETRY_SET and f.first == 3) else f
             for f in ccx.fixes]
    return replace(ccx, fixes=tuple(fixes))


def free_body(ccx: CcxModel, ref: int, rot: int, tilt: bool) -> CcxModel:
    """The rigid body with reference node ``ref`` and rotation node ``rot`` free to move out
    of the plane: translation in z, and (``tilt``) rotation about x and y. Its in-plane
    translation and its rotation about z stay held (zero for an antisymmetric load)."""
    fixes = [f for f in ccx.fixes if f.target not in (ref, rot)]
    fixes += [Fix(ref, 1, 2), Fix(rot, 3, 3) if tilt else Fix(rot, 1, 3)]
    return replace(ccx, fixes=tuple(fixes))


def held_body(ccx: CcxModel, ref: int, rot: int) -> CcxModel:
    """The rigid body held in all six DOFs."""
    fixes = [f for f in ccx.fixes if f.target not in (ref, rot)]
    fixes += [Fix(ref, 1, 3), Fix(rot, 1, 3)]
    return replace(ccx, fixes=tuple(fixes))


@dataclass(frozen=True)
class SideModel:
    """The side-load model: ``model`` (a solid :class:`WheelModel`: hub held, its
    ``ccx`` without steps), the rim body's reference and rotation nodes."""

    model: WheelModel
    rim_ref: int
    rim_rot: int


def side_model(design: Design, geom: WheelGeometry | None = None,
               opts: SideLoadOptions | None = None, *, one_piece: bool = False) -> SideModel:
    """The 3D side-load model of ``design`` (see the module text)."""
    g = build_wheel(design) if geom is None else geom
    o = SideLoadOptions() if opts is None else opts
    plane = plane_model(design, g, o.mesh, "plane", one_piece=one_piece)
    c = plane.ccx
    if RIM_SET not in dict(c.nsets):  # pragma: no cover - every plane model holds RIMFIX
        raise InputError("the plane model has no held rim set", "solver")
    n0 = int(np.max(c.node_ids))
    ref, rot = n0 + 1, n0 + 2
    c = replace(c, node_ids=np.concatenate([c.node_ids, [ref, rot]]),
                nodes=np.vstack([c.nodes, np.zeros((2, 3))]),
                rigid_bodies=c.rigid_bodies + (RigidBody(RIM_SET, ref, rot),),
                fixes=tuple(f for f in c.fixes if f.target != RIM_SET),
                nsets=c.nsets + (node_set(RIM_NODES, [ref, rot]),))
    m = plane.mesh
    assert m is not None
    solid_ccx, solid, remap = extrude_ccx(c, m.nodes, m.quads, m.trias, design.wheel.width,
                                          o.solid)
    hub, hub_rot, rref, rrot = (remap[plane.hub], remap[plane.hub_rot], remap[ref],
                                remap[rot])
    if o.solid.symmetric:
        solid_ccx = antisymmetric(solid_ccx)
    solid_ccx = held_body(solid_ccx, hub, hub_rot)
    solid_ccx = free_body(solid_ccx, rref, rrot, tilt=o.rim == "free")
    solid_ccx = replace(solid_ccx, title=solid_ccx.title.replace("solid", "side load")[:80])
    n_sp = max(1, int(np.max(m.node_spring)) + 1) if plane.kind == "springs" else 1
    wm = replace(plane, ccx=solid_ccx, hub=hub, hub_rot=hub_rot,
                 scale=(0.5 if o.solid.symmetric else 1.0), width_mode="solid",
                 mesh=project(m, solid), solid=solid,
                 elements_per_spring=solid.n_elements // n_sp)
    return SideModel(wm, rref, rrot)


def contact_radius(design: Design, geom: WheelGeometry) -> float:
    """Where a side force on the wheel acts: the tread's outer radius, else the rim body's."""
    if design.tread is not None and design.tread.outer_radius is not None:
        return float(design.tread.outer_radius)
    return float(design.wheel.rim_body)


def side_load(design: Design, force_N: float, model: str = "calculix-3d",
              options: SideLoadOptions | None = None) -> SideLoadResult:
    """The lateral deflection, stiffness and peak stress of ``design`` under the lateral
    force ``force_N`` on the rim (linear, small deflection), on the 3D model ``model``
    (``calculix-3d`` or ``calculix-onepiece-3d``). Raises
    :class:`~inwheel.errors.MissingDependencyError` without ccx."""
    if model not in SIDE_MODELS:
        raise InputError(f"unknown side-load model {model!r}; available: "
                         f"{', '.join(SIDE_MODELS)}", "side_load.model")
    if not (math.isfinite(force_N) and force_N > 0):
        raise InputError(f"must be a force > 0 N, got {force_N}", "side_load.load")
    o = SideLoadOptions() if options is None else options
    g = build_wheel(design)
    sm = side_model(design, g, o, one_piece=model == "calculix-onepiece-3d")
    wm = sm.model
    rc = o.contact_radius_mm if o.contact_radius_mm is not None else contact_radius(design, g)
    f = force_N * wm.scale
    loads: list[tuple[int, int, float]] = [(sm.rim_ref, 3, f)]
    a = math.radians(design.load.direction)
    px, py = rc * math.cos(a), rc * math.sin(a)
    if o.rim == "free":  # the force at the contact point: plus its moment r × F about 0
        loads += [(sm.rim_rot, 1, py * f), (sm.rim_rot, 2, -px * f)]
    step = Step(nlgeom=False, cloads=tuple(loads), print_nsets=(RIM_NODES,), frd=True)
    ccx = replace(wm.ccx, steps=(step,))
    t0 = time.perf_counter()
    out = run_ccx(write_deck(ccx), executable=o.executable, timeout=o.timeout,
                  threads=o.threads, keep=o.keep)
    wall = time.perf_counter() - t0
    dat = parse_dat(out.dat)
    tab = dat.series("displacements", RIM_NODES)[-1]
    uref = tab.values[np.nonzero(tab.ids == sm.rim_ref)[0][0]]
    th = tab.values[np.nonzero(tab.ids == sm.rim_rot)[0][0]]
    uc = float(uref[2])
    # z-displacement of the contact point: u_z + (θ × r)_z = u_z + θx·y − θy·x
    up = uc + float(th[0]) * py - float(th[1]) * px if o.rim == "free" else uc
    tilt = math.degrees(math.hypot(float(th[0]), float(th[1])))
    frd = parse_frd(out.frd)
    xy, _, vm, _ = _field(wm, frd, 1)
    keep, _, _ = _corner_mask(wm, xy, g, o.corner_radius)
    all_pk, free_pk = _peaks(vm, xy, keep, g, g.n_spokes)
    n_el = sum(int(b.conn.shape[0]) for b in wm.ccx.blocks)
    return SideLoadResult(
        force_N=force_N, lateral_deflection_mm=up, centre_deflection_mm=uc,
        lateral_stiffness_N_per_mm=force_N / up, tilt_deg=tilt,
        max_stress_MPa=free_pk.value, max_stress_with_corners_MPa=all_pk.value,
        peak_xy_mm=(free_pk.x, free_pk.y), peak_spring=free_pk.spring, model=model,
        rim=o.rim, contact_radius_mm=rc if o.rim == "free" else 0.0,
        nodes=int(wm.ccx.nodes.shape[0]), elements=n_el, layers=o.solid.layers, wall_s=wall)
