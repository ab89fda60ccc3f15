"""A ride: a vehicle on a design's wheels over a road, and the same vehicle on rigid wheels
and on pneumatic tyres; the ISO 2631-1 numbers of each (:func:`ride`), and sweeps.

The comparison wheels: ``rigid`` — the same wheel with its springs made rigid (same rolling
radius, same tread or hard rim on the road, the wheel's whole mass on the axle); ``pneumatic``
— a rigid wheel on a tyre of the vehicle file's ``[compare.pneumatic]`` stiffness and loss
factor.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from inwheel.errors import InputError
from inwheel.ride import damping, iso2631
from inwheel.ride.model import (
    Body,
    Hand,
    History,
    Model,
    Wheel,
    simulate,
    static_state,
    steady_velocity,
)
from inwheel.ride.roads import Road, parse_road
from inwheel.ride.vehicle import Vehicle
from inwheel.ride.wheel_force import CompliantWheelForce, WheelTable, tabulate, wheel_masses

if TYPE_CHECKING:
    from inwheel.design import Design

log = logging.getLogger(__name__)

WheelKind = Literal["compliant", "rigid", "pneumatic"]
COMPARISONS = ("rigid", "pneumatic")


def _linear_energy(k_N_per_mm: float) -> Any:
    return lambda d: 0.5 * k_N_per_mm * max(d, 0.0) ** 2 * 1e-3


def _contact_law(design: Design, mount: Any) -> tuple[Any, Any, float, str]:
    """(F(δ mm) N, energy(δ mm) J, loss factor, what) of the wheel on the road."""
    from scipy.integrate import quad

    from inwheel.tread import tread_law

    if design.tread is not None:
        law = tread_law(design.tread)

        def f(d: float) -> float:
            return float(law.force_N(d)) if d > 0 else 0.0

        @lru_cache(maxsize=4096)
        def e(d: float) -> float:
            return float(quad(f, 0.0, d)[0]) * 1e-3 if d > 0 else 0.0

        eta = damping.tread_loss(design.tread.material).eta
        return f, e, eta, f"tread {design.tread.shape} ({design.tread.material or 'linear'})"
    k = float(mount.contact_stiffness_N_per_mm)
    eta = damping.spring_loss(design.material.name, design.material.E).eta
    return (lambda d: k * d if d > 0 else 0.0), _linear_energy(k), eta, \
        f"hard rim, {k:g} N/mm"


def rolling_radius_mm(design: Design, mount: Any) -> float:
    if mount.outer_radius_mm is not None:
        return float(mount.outer_radius_mm)
    if design.tread is not None and design.tread.outer_radius is not None:
        return float(design.tread.outer_radius)
    return float(design.wheel.rim_body + mount.rim_thickness_mm)


@dataclass
class Assembly:
    """A model ready to run and what it was built from (for the result's notes)."""

    model: Model
    kind: WheelKind
    notes: list[str] = field(default_factory=list)
    masses: dict[str, float] = field(default_factory=dict)


def build(vehicle: Vehicle, design: Design, kind: WheelKind, road: Road, speed: float,
          table: WheelTable | None = None) -> Assembly:
    """The model of ``vehicle`` on ``kind`` wheels (the compliant ones from ``table``)."""
    notes: list[str] = []
    wheels: list[Wheel] = []
    parts = [(p.mass_kg, p.position_m, p.inertia_kg_m2) for p in vehicle.parts]
    masses: dict[str, float] = {}
    loss_spring = damping.spring_loss(design.material.name, design.material.E)
    for mount in vehicle.wheels:
        r_mm = rolling_radius_mm(design, mount)
        wm = wheel_masses(design, r_mm, mount.rim_thickness_mm)
        rim_kg = mount.rim_mass_kg if mount.rim_mass_kg is not None else wm.rim_kg
        masses[f"{mount.name}_rim_kg"] = rim_kg
        masses[f"{mount.name}_hub_kg"] = wm.hub_kg
        law, energy, eta_c, what = _contact_law(design, mount)
        if kind == "compliant":
            assert table is not None
            elem: Any = CompliantWheelForce(table)
            parts.append((mount.count * wm.hub_kg, mount.position_m, 0.0))
            notes.append(f"{mount.name}: road contact {what}, loss factor {eta_c:g}; springs "
                         f"η = {loss_spring.eta:g} ({loss_spring.source})")
        elif kind == "rigid":
            elem = None
            parts.append((mount.count * (wm.hub_kg + rim_kg), mount.position_m, 0.0))
        else:
            elem = None
            pn = vehicle.pneumatic
            r_mm = pn.outer_radius_mm or r_mm
            k = pn.stiffness_N_per_mm
            law, energy, eta_c = (lambda d, k=k: k * d if d > 0 else 0.0), \
                _linear_energy(k), pn.loss_factor
            mw = pn.mass_kg if pn.mass_kg is not None else wm.hub_kg + rim_kg
            parts.append((mount.count * mw, mount.position_m, 0.0))
        wheels.append(Wheel(mount.name, mount.position_m, mount.count, r_mm * 1e-3, law, 0.0,
                            elem, 0.0, rim_kg, wm.hub_kg, energy, eta_c))
    mass = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1][0] for p in parts) / mass
    cy = sum(p[0] * p[1][1] for p in parts) / mass
    inertia = sum(p[2] + p[0] * ((p[1][0] - cx) ** 2 + (p[1][1] - cy) ** 2) for p in parts)
    measure = next(p for p in vehicle.parts if p.name == vehicle.measure).position_m
    body = Body(mass, max(inertia, 1e-9), (cx, cy), measure)
    hand = None
    if vehicle.handle is not None:
        h = vehicle.handle
        hand = Hand(h.position_m, h.stiffness_x_N_per_m, h.damping_x_N_s_per_m,
                    h.stiffness_y_N_per_m, h.damping_y_N_s_per_m)
    m = Model(body, wheels, hand, road, speed, vertical=vehicle.mode == "vertical")
    masses["body_kg"] = mass
    # damping: each loss factor at its mode on the static load
    q = static_state(m)
    y = np.concatenate([q, steady_velocity(m)])
    out: dict[str, Any] = {}
    m.evaluate(0.0, y, out)
    for w, wo in zip(wheels, out["wheels"], strict=True):
        f_static = wo[2]
        m_static = f_static / m.gravity
        if w.element is not None:
            k0 = table.stiffness_N_per_mm * 1e3  # type: ignore[union-attr]
            w.damping_N_s_per_m = damping.viscous(loss_spring.eta, k0, m_static)
            kc = _tangent(w.contact, f_static)
            w.contact_damping_N_s_per_m = damping.viscous(w.contact_loss_factor, kc, w.rim_kg)
        else:
            kc = _tangent(w.contact, f_static)
            w.contact_damping_N_s_per_m = damping.viscous(w.contact_loss_factor, kc, m_static)
    return Assembly(m, kind, notes, masses)


def _tangent(law: Any, force: float) -> float:
    """dF/dδ (N/m) of a contact law at the deflection that carries ``force`` N."""
    from scipy.optimize import brentq

    if force <= 0:
        return 0.0
    hi = 1e-3
    while law(hi) < force:
        hi *= 2
    d = float(brentq(lambda x: law(x) - force, 0.0, hi, xtol=1e-12))
    h = max(d * 1e-4, 1e-9)
    return (law(d + h) - law(max(d - h, 0.0))) / (d + h - max(d - h, 0.0)) * 1e3


@dataclass(frozen=True)
class RideMetrics:
    """The numbers of one run (SI, unit in every name). ``max_stress_MPa`` None for wheels
    without springs; ``lost_contact_s``: time during which at least one wheel is off the
    road."""

    peak_vertical_acceleration_m_s2: float
    peak_horizontal_acceleration_m_s2: float
    weighted_rms_vertical_m_s2: float
    weighted_rms_horizontal_m_s2: float
    vdv_vertical_m_s1_75: float
    max_travel_mm: float
    max_stress_MPa: float | None
    lost_contact_s: float
    max_contact_force_N: float

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


def metrics(h: History, fs: float, springs: bool) -> RideMetrics:
    awz = iso2631.weight(h.ay_m_s2, fs, "Wk")
    awx = iso2631.weight(h.ax_m_s2, fs, "Wd")
    off = np.any(~h.in_contact, axis=1)
    return RideMetrics(
        float(np.max(np.abs(h.ay_m_s2))), float(np.max(np.abs(h.ax_m_s2))),
        iso2631.rms(awz), iso2631.rms(awx), iso2631.vdv(awz, fs),
        float(np.max(h.travel_mm)) if springs else 0.0,
        float(np.max(h.stress_MPa)) if springs else None,
        float(np.count_nonzero(off) / fs), float(np.max(h.contact_force_N)))


@dataclass
class RideRun:
    kind: WheelKind
    history: History
    metrics: RideMetrics
    assembly: Assembly


@dataclass
class RideResult:
    """The design's run and the comparisons; ``table``: the wheel table used."""

    design: str
    vehicle: str
    road: str
    speed_m_s: float
    runs: dict[str, RideRun]
    table: WheelTable
    notes: list[str]
    sample_hz: float

    def to_json(self) -> dict[str, Any]:
        main = self.runs["compliant"]
        out: dict[str, Any] = {"design": self.design, "vehicle": self.vehicle,
                               "road": self.road, "speed_m_s": self.speed_m_s}
        out.update(main.metrics.to_json())
        out["compare"] = {k: r.metrics.to_json() for k, r in self.runs.items()
                          if k != "compliant"}
        out["wheel_table"] = {"r_max_mm": self.table.r_max_mm, "gap_mm": self.table.gap_mm,
                              "first_contact_mm": self.table.contact_mm,
                              "first_contact": self.table.contact_what,
                              "radii": int(self.table.r_mm.size),
                              "angles": int(self.table.theta_rad.size),
                              "small_displacement_stiffness_N_per_mm":
                                  self.table.stiffness_N_per_mm,
                              "hub_rotation": self.table.hub_rotation}
        out["masses_kg"] = main.assembly.masses
        out["notes"] = self.notes
        return out


def place_road(vehicle: Vehicle, design: Design, spec: str) -> Road:
    """The road of ``spec`` with its first feature ``lead_m`` ahead of the front wheel's
    outline."""
    front = max(vehicle.wheels, key=lambda w: w.position_m[0])
    x0 = front.position_m[0] + rolling_radius_mm(design, front) * 1e-3 + vehicle.settings.lead_m
    return parse_road(spec, x0)


def duration(vehicle: Vehicle, design: Design, road: Road, speed: float) -> float:
    rear = min(vehicle.wheels, key=lambda w: w.position_m[0])
    r = rolling_radius_mm(design, rear) * 1e-3
    dist = road.features_end_m + 2 * r - rear.position_m[0]
    return dist / speed + vehicle.settings.settle_s


def ride(design: Design, vehicle: Vehicle, road_spec: str, speed: float | None = None,
         compare: tuple[str, ...] = COMPARISONS, table: WheelTable | None = None) -> RideResult:
    """Run ``vehicle`` on ``design``'s wheels over the road ``road_spec`` (see
    :func:`inwheel.ride.roads.parse_road`) and on each comparison wheel."""
    for c in compare:
        if c not in COMPARISONS:
            raise InputError(f"unknown comparison {c!r}; one of {', '.join(COMPARISONS)}",
                             "compare")
    st = vehicle.settings
    v = st.speed_m_s if speed is None else float(speed)
    if not (v > 0.0 and math.isfinite(v)):
        raise InputError(f"must be > 0 m/s, got {v}", "speed")
    road = place_road(vehicle, design, road_spec)
    t_end = duration(vehicle, design, road, v)
    if t_end > 600:
        raise InputError(f"the run would last {t_end:.0f} s (more than 600 s): a shorter road "
                         "or a higher speed", "road")
    if table is None:
        table = tabulate(design, n_r=st.table_radii, n_theta=st.table_angles,
                         hub_rotation=st.hub_rotation)
    notes = list(table.notes)
    runs: dict[str, RideRun] = {}
    for kind in ("compliant", *compare):
        asm = build(vehicle, design, kind, road, v, table)  # type: ignore[arg-type]
        h = simulate(asm.model, t_end, st.sample_hz, st.max_step_s)
        met = metrics(h, st.sample_hz, kind == "compliant")
        runs[kind] = RideRun(kind, h, met, asm)  # type: ignore[arg-type]
        if kind == "compliant":
            notes += asm.notes
            if met.max_travel_mm > table.r_max_mm:
                notes.append(f"the hub travelled {met.max_travel_mm:.3g} mm, beyond the wheel "
                             f"table ({table.r_max_mm:.3g} mm): extrapolated")
            if table.contact_mm is not None and met.max_travel_mm > table.contact_mm:
                h = runs[kind].history
                beyond = float(np.count_nonzero(np.max(h.travel_mm, axis=1) > table.contact_mm)
                               / st.sample_hz)
                notes.append(f"the hub travelled {met.max_travel_mm:.3g} mm, beyond the first "
                             f"contact in the wheel at {table.contact_mm:.3g} mm "
                             f"({table.contact_what}) for {beyond:.3g} s: the beam model has "
                             "no contact, the force and stress beyond it ignore it")
            if met.max_travel_mm > table.gap_mm:
                notes.append(f"the hub hit the rim (travel {met.max_travel_mm:.3g} mm > gap "
                             f"{table.gap_mm:.3g} mm): the stop carried the load")
    return RideResult(design.name, vehicle.name, road.name, v, runs, table, notes,
                      st.sample_hz)
