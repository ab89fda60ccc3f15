"""The compliant wheel as a force element: hub–rim force against the hub's in-plane
displacement relative to the rim, tabulated once from the beam solver and interpolated.

The table (:func:`tabulate`): the hub displaced by r (mm) along the direction θ of the
*wheel* (rim) frame, fully prescribed (both translations; the hub's turn relative to the rim
free, a non-driven wheel on its bearing, or locked), solved by the beam solver
(:func:`inwheel.beam.solve_wheel`) with continuation along r. The N-fold pattern repeats every
pitch 2π/N, so θ spans one pitch, periodic. At each node the force that must be applied to
the hub, P (N), is stored as its radial and tangential parts divided by r, q_r = P·e_r/r and
q_t = P·e_t/r (N/mm): smooth at r → 0, where they tend to the small-displacement stiffness
(r = 0 row from a solve at r = 1 µm). The peak spring stress σ (MPa, the beam solver's fibre
stress) is tabulated on the same grid.

Interpolation (:class:`CompliantWheelForce`): bicubic splines (scipy ``RectBivariateSpline``)
in (r, θ), with θ padded by three nodes each side from the periodic copy. The interpolation
error against direct solves between the nodes is measured by :func:`interpolation_error`
(``tests/ride/test_wheel_force.py`` states it).

Travel limit: the table spans r up to the free gap between hub body and rim body
(``wheel.rim_body_radius − wheel.hub_body_radius``), or less where the beam solver stops
converging (the table notes it). Beyond ``r_max`` the force continues with the secant of the
last ring (q held) and, past the gap, a stop: hub body on rim body, a stiff radial spring
``STOP_STIFFNESS_N_PER_MM``. A run that goes past r_max says so.

Units: mm, N, MPa in the table; the ride model converts to SI at its boundary.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import ConvergenceError, InputError

if TYPE_CHECKING:
    from inwheel.beam import HubSolution
    from inwheel.design import Design
    from inwheel.solvers import Prepared

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
TABLE_VERSION = 2
STOP_STIFFNESS_N_PER_MM = 5000.0  # hub body on rim body (hard polymer on polymer), documented
PAD = 3  # periodic nodes added on each side in θ


@dataclass(frozen=True)
class WheelTable:
    """The tabulated hub–rim force of one design. ``r_mm`` (nr,) from 0; ``theta_rad`` (nt,)
    over one pitch [0, 2π/N); ``q_radial_N_per_mm``, ``q_tangential_N_per_mm`` and
    ``stress_MPa`` (nr, nt). ``gap_mm``: the free gap hub body – rim body; ``r_max_mm`` the
    table's last radius. ``hub_rotation``: ``free`` or ``locked`` (the hub's turn relative to
    the rim). ``wall_s``: the tabulation's time (0 when read from the cache).
    ``contact_mm``: the hub travel at the first contact in the deformed wheel (a spring on a
    neighbour, the hub body or the rim body; :func:`inwheel.requirements.contact.first_contact`,
    the smaller of the load direction and half a pitch from it), ``contact_what`` what
    touches; None where nothing touches before the gap. The beam model has no contact:
    beyond ``contact_mm`` the table's force is that of springs passing through each other
    or the rim, and a ride that goes there says so."""

    design: str
    n_spokes: int
    hub_rotation: str
    r_mm: FloatArray
    theta_rad: FloatArray
    q_radial_N_per_mm: FloatArray
    q_tangential_N_per_mm: FloatArray
    stress_MPa: FloatArray
    gap_mm: float
    notes: tuple[str, ...] = ()
    wall_s: float = 0.0
    contact_mm: float | None = None
    contact_what: str = ""

    @property
    def r_max_mm(self) -> float:
        return float(self.r_mm[-1])

    @property
    def pitch_rad(self) -> float:
        return 2.0 * math.pi / self.n_spokes

    @property
    def stiffness_N_per_mm(self) -> float:
        """The small-displacement radial stiffness (mean over θ of q_r at r = 0)."""
        return float(np.mean(self.q_radial_N_per_mm[0]))


def _solve_point(prepared: Prepared, theta: float, r: float, locked: bool,
                 start: HubSolution | None) -> HubSolution:
    from inwheel.beam import HubLoad, solve_wheel

    d = prepared.design
    load = HubLoad(theta, (True, True, locked), (r, 0.0, 0.0))
    return solve_wheel(prepared.model, d.wheel.n_spokes, load,
                       steps=d.solver.steps, max_iterations=d.solver.max_iterations,
                       tolerance=d.solver.tolerance, max_cuts=d.solver.max_cuts,
                       length_scale=d.wheel.rim_radius, load_unit="mm", load_scale=r,
                       start=start)


def solve_direct(prepared: Prepared, ux_mm: float, uy_mm: float,
                 hub_rotation: str = "free") -> tuple[float, float, float]:
    """One direct beam solve: the hub at (ux, uy) mm (wheel frame) → (Px, Py) N applied to
    the hub and the peak fibre stress (MPa)."""
    from inwheel.solvers.beam import node_stress

    r = math.hypot(ux_mm, uy_mm)
    s = _solve_point(prepared, math.atan2(uy_mm, ux_mm), r, hub_rotation == "locked", None)
    f = s.hub_force
    sig = float(node_stress(prepared.model, s.element_forces).max())
    return float(f[0]), float(f[1]), sig


def _cache_dir() -> Path:
    base = os.environ.get("INWHEEL_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "inwheel")
    return Path(base) / "ride"


def table_key(design: Design, n_r: int, n_theta: int, hub_rotation: str) -> str:
    text = f"{TABLE_VERSION}|{design!r}|{n_r}|{n_theta}|{hub_rotation}"
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def tabulate(design: Design, *, n_r: int = 24, n_theta: int = 6,
             hub_rotation: str = "free", r_max_mm: float | None = None,
             cache: bool = True) -> WheelTable:
    """Tabulate the hub–rim force of ``design`` on an (n_r × n_theta) polar grid (one pitch)
    up to the free gap (or ``r_max_mm``); cached on disk by the design's content
    (``$INWHEEL_CACHE`` or ``~/.cache/inwheel``)."""
    import time

    from inwheel.response import free_gap
    from inwheel.solvers.beam import node_stress, prepare

    if n_r < 4 or n_theta < 4:
        raise InputError("the wheel table needs at least 4 radii and 4 angles", "ride.table")
    gap = free_gap(design)
    rmax = gap if r_max_mm is None else min(float(r_max_mm), gap)
    key = table_key(design, n_r, n_theta, hub_rotation) + f"-{rmax:.6g}"
    path = _cache_dir() / f"{key}.npz"
    if cache and path.exists():
        try:
            z = np.load(path, allow_pickle=False)
            cm = float(z["contact_mm"])
            return WheelTable(str(z["design"]), int(z["n_spokes"]), str(z["hub_rotation"]),
                              z["r_mm"], z["theta_rad"], z["q_r"], z["q_t"], z["stress"],
                              float(z["gap_mm"]), tuple(str(n) for n in z["notes"]),
                              0.0, cm if math.isfinite(cm) else None, str(z["contact_what"]))
        except (OSError, KeyError, ValueError):
            log.warning("wheel table cache %s unreadable; recomputing", path)
    t0 = time.perf_counter()
    p = prepare(design, check=True)
    n = design.wheel.n_spokes
    pitch = 2.0 * math.pi / n
    theta = np.arange(n_theta) * pitch / n_theta
    # radii denser near zero (the ride mostly stays in the first third of the gap)
    frac = (np.arange(1, n_r) / (n_r - 1)) ** 1.5
    radii = np.concatenate([[1e-3], rmax * frac])
    locked = hub_rotation == "locked"
    qr = np.full((n_r, n_theta), np.nan)
    qt = np.full((n_r, n_theta), np.nan)
    sig = np.zeros((n_r, n_theta))
    last_ok = n_r - 1
    notes: list[str] = []
    for j, th in enumerate(theta):
        er = np.array([math.cos(th), math.sin(th)])
        et = np.array([-math.sin(th), math.cos(th)])
        start = None
        for i, r in enumerate(radii):
            if i > last_ok:
                break
            try:
                s = _solve_point(p, float(th), float(r), locked, start)
            except ConvergenceError as exc:
                last_ok = i - 1
                notes.append(f"the beam solver did not converge at r = {r:.4g} mm, θ = "
                             f"{math.degrees(th):.3g}°: the table stops at {radii[last_ok]:.4g}"
                             f" mm ({exc})")
                break
            f = np.asarray(s.hub_force[:2], dtype=float)
            qr[i, j] = float(f @ er) / r
            qt[i, j] = float(f @ et) / r
            sig[i, j] = float(node_stress(p.model, s.element_forces).max()) if i else 0.0
            start = s if i else None
    if last_ok < 3:
        raise ConvergenceError(f"the wheel table of {design.name} stops below 4 radii "
                               "(the beam solver does not converge): " + "; ".join(notes))
    k = last_ok + 1
    r_tab = radii[:k].copy()
    r_tab[0] = 0.0
    sig[0] = 0.0
    contact_mm, what = _first_contact(design, gap)
    table = WheelTable(design.name, n, hub_rotation, r_tab, theta, qr[:k], qt[:k], sig[:k],
                       gap, tuple(notes), time.perf_counter() - t0, contact_mm, what)
    if cache:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp.npz")
            np.savez(tmp, design=table.design, n_spokes=n, hub_rotation=hub_rotation,
                     r_mm=table.r_mm, theta_rad=theta, q_r=table.q_radial_N_per_mm,
                     q_t=table.q_tangential_N_per_mm, stress=table.stress_MPa, gap_mm=gap,
                     notes=np.array(table.notes, dtype=str),
                     contact_mm=np.nan if contact_mm is None else contact_mm,
                     contact_what=what)
            os.replace(tmp, path)
        except OSError as exc:  # a read-only home: no cache, same result
            log.warning("wheel table not cached (%s)", exc)
    return table


def _first_contact(design: Design, gap: float) -> tuple[float | None, str]:
    """The first contact in the deformed wheel (requirements work): the smaller travel of
    the load direction and half a pitch from it."""
    from inwheel.requirements.contact import first_contact
    from inwheel.requirements.probe import Probe

    probe = Probe(design)
    best: tuple[float | None, str] = (None, "")
    for off in (0.0, 180.0 / design.wheel.n_spokes):
        try:
            c = first_contact(probe, off, gap)
        except ConvergenceError as exc:
            log.warning("first contact not found at %g°: %s", off, exc)
            continue
        if c.travel_mm is not None and (best[0] is None or c.travel_mm < best[0]):
            best = (float(c.travel_mm), c.what)
    return best


@dataclass
class CompliantWheelForce:
    """The interpolated hub–rim force of a :class:`WheelTable` (wheel frame, mm → N)."""

    table: WheelTable
    _splines: tuple[Any, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import RectBivariateSpline

        t = self.table
        pitch = t.pitch_rad
        th = np.concatenate([t.theta_rad[-PAD:] - pitch, t.theta_rad, t.theta_rad[:PAD] + pitch])

        def pad(a: FloatArray) -> FloatArray:
            return np.concatenate([a[:, -PAD:], a, a[:, :PAD]], axis=1)

        self._splines = tuple(RectBivariateSpline(t.r_mm, th, pad(a), kx=3, ky=3, s=0)
                              for a in (t.q_radial_N_per_mm, t.q_tangential_N_per_mm,
                                        t.stress_MPa))

    def _polar(self, ux: float, uy: float) -> tuple[float, float, float]:
        r = math.hypot(ux, uy)
        th = math.atan2(uy, ux)
        thp = th % self.table.pitch_rad
        return r, th, thp

    def force_N(self, ux_mm: float, uy_mm: float) -> tuple[float, float]:
        """The force (N, wheel frame) applied to the hub displaced (ux, uy) mm from the rim's
        centre (the springs push the hub back with its opposite)."""
        r, th, thp = self._polar(ux_mm, uy_mm)
        rmax = self.table.r_max_mm
        rr = min(r, rmax)
        sr, st, _ = self._splines
        qr = float(sr.ev(rr, thp))
        qt = float(st.ev(rr, thp))
        pr, pt = qr * r, qt * r
        if r > self.table.gap_mm:
            pr += STOP_STIFFNESS_N_PER_MM * (r - self.table.gap_mm)
        c, s = math.cos(th), math.sin(th)
        return pr * c - pt * s, pr * s + pt * c

    def stress_MPa(self, ux_mm: float, uy_mm: float) -> float:
        """The peak spring stress at the displacement (the table's last ring scaled by r
        beyond it, a linear extrapolation)."""
        r, _, thp = self._polar(ux_mm, uy_mm)
        rmax = self.table.r_max_mm
        v = float(self._splines[2].ev(min(r, rmax), thp))
        return v * (r / rmax) if r > rmax else v

    def potential_J(self, ux_mm: float, uy_mm: float, n: int = 64) -> float:
        """∫ P·du along the straight ray from 0 (J): the stored energy where P is a gradient
        field (the elastic wheel), used for energy balances."""
        s = (np.arange(n) + 0.5) / n
        w = 0.0
        for si in s:
            px, py = self.force_N(si * ux_mm, si * uy_mm)
            w += (px * ux_mm + py * uy_mm) / n
        return w * 1e-3


@dataclass(frozen=True)
class LinearWheelForce:
    """An isotropic linear hub–rim spring P = k u (the verification wheel)."""

    stiffness_N_per_mm: float

    def force_N(self, ux_mm: float, uy_mm: float) -> tuple[float, float]:
        k = self.stiffness_N_per_mm
        return k * ux_mm, k * uy_mm

    def stress_MPa(self, ux_mm: float, uy_mm: float) -> float:
        return 0.0

    def potential_J(self, ux_mm: float, uy_mm: float, n: int = 0) -> float:
        return 0.5 * self.stiffness_N_per_mm * (ux_mm**2 + uy_mm**2) * 1e-3


def interpolation_error(design: Design, table: WheelTable, points: int = 6,
                        seed: int = 0, span: float = 0.95) -> dict[str, float]:
    """The table's interpolation error against direct beam solves at ``points`` random
    displacements (r between the table's first ring and ``span`` × r_max, any θ): the
    largest |ΔP| / |P| and |Δσ| / σ, and the largest |ΔP| in N."""
    from inwheel.solvers.beam import prepare

    p = prepare(design, check=False)
    w = CompliantWheelForce(table)
    rng = np.random.default_rng(seed)
    worst_f = worst_s = worst_abs = 0.0
    r1 = float(table.r_mm[1])
    for _ in range(points):
        r = float(rng.uniform(r1, span * table.r_max_mm))
        th = float(rng.uniform(0.0, 2.0 * math.pi))
        ux, uy = r * math.cos(th), r * math.sin(th)
        fx, fy, s = solve_direct(p, ux, uy, table.hub_rotation)
        gx, gy = w.force_N(ux, uy)
        d = math.hypot(gx - fx, gy - fy)
        worst_abs = max(worst_abs, d)
        worst_f = max(worst_f, d / math.hypot(fx, fy))
        worst_s = max(worst_s, abs(w.stress_MPa(ux, uy) - s) / s)
    return {"force_rel": worst_f, "stress_rel": worst_s, "force_abs_N": worst_abs}


@dataclass(frozen=True)
class WheelMasses:
    """Masses from the geometry and densities (kg): ``rim_kg`` (rim ring + tread + half the
    springs: what moves with the rim), ``hub_kg`` (hub body + the other half of the
    springs), ``springs_kg``; ``rim_inertia_kg_m2`` about the axle (reported, the ride model
    rolls the rim kinematically)."""

    rim_kg: float
    hub_kg: float
    springs_kg: float
    rim_inertia_kg_m2: float


def wheel_masses(design: Design, outer_radius_mm: float, rim_thickness_mm: float,
                 tread_density_kg_m3: float = 1200.0) -> WheelMasses:
    """Masses of ``design``'s wheel: rim ring from the rim body radius over
    ``rim_thickness_mm``, the tread between the rim's outer radius and ``outer_radius_mm``
    (elastomer density), the hub a solid disc of the hub body radius, the springs from the
    beam model's sections; all at the wheel width and the spring material's density."""
    from inwheel.beam import build_beam_model
    from inwheel.geometry import build_wheel

    rho = design.material.density
    if rho is None:
        raise InputError(f"material {design.material.name!r} has no density: the ride needs "
                         "the wheel's masses (give material.density in kg/m³)",
                         "material.density")
    w = design.wheel
    geom = build_wheel(design, check=False)
    model = build_beam_model(geom.spoke, design.material, design.mesh.elements,
                             design.mesh.shear)
    b = w.width * 1e-3
    area = float(np.sum(model.H * model.L0)) * 1e-6  # m² of one spring's side view
    springs = area * b * rho * w.n_spokes
    r_in = geom.rim_body_radius * 1e-3
    r_out = r_in + rim_thickness_mm * 1e-3
    ring = math.pi * (r_out**2 - r_in**2) * b * rho
    tread_out = max(outer_radius_mm * 1e-3, r_out)
    tread = math.pi * (tread_out**2 - r_out**2) * b * tread_density_kg_m3 * (
        0.5 if design.tread is not None and design.tread.shape == "o-rings" else 1.0)
    hub = math.pi * (geom.hub_body_radius * 1e-3) ** 2 * b * rho
    rim = ring + tread + 0.5 * springs
    inertia = 0.5 * ring * (r_out**2 + r_in**2) + 0.5 * tread * (tread_out**2 + r_out**2)
    return WheelMasses(rim, hub + 0.5 * springs, springs, inertia)
