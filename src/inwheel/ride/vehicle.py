"""Vehicle files (TOML) for the ride model: the body (its parts), the wheels, the hand on the
handle, the comparison wheels and the simulation settings. SI units (m, kg, s, N) except
where a key says mm. See ``docs/ride.md`` for the layout; ``examples/vehicle_*.toml`` are
worked examples. Read through :mod:`inwheel.schema` (dotted names in every error).

The vehicle frame: x forward, y up, origin at the first wheel's axle in the rest attitude.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from inwheel import schema
from inwheel.errors import InputError
from inwheel.schema import Field

log = logging.getLogger(__name__)

BodyMode = Literal["planar", "vertical"]
HubRotationMode = Literal["free", "locked"]


@dataclass(frozen=True)
class Part:
    """A rigid part of the body: ``mass_kg``, ``position_m`` (x, y) of its centre of mass in
    the vehicle frame, ``inertia_kg_m2`` about its own centre of mass."""

    name: str
    mass_kg: float
    position_m: tuple[float, float]
    inertia_kg_m2: float = 0.0


@dataclass(frozen=True)
class WheelMount:
    """A wheel position (an axle): ``position_m`` (x, y) in the vehicle frame; ``count``
    wheels side by side on it (the planar model carries them as one). ``outer_radius_mm``:
    the rolling radius (default: the design's tread outer radius, else the rim body radius
    plus ``rim_thickness_mm``); ``rim_thickness_mm``: the rim ring's radial thickness (mass);
    ``contact_stiffness_N_per_mm``: a rim without a tread on the road (hard contact);
    ``rim_mass_kg``: overrides the rim's mass from the geometry."""

    name: str = "wheel"
    position_m: tuple[float, float] = (0.0, 0.0)
    count: int = 1
    outer_radius_mm: float | None = None
    rim_thickness_mm: float = 6.0
    contact_stiffness_N_per_mm: float = 2000.0
    rim_mass_kg: float | None = None


@dataclass(frozen=True)
class Handle:
    """The hand on the handle at ``position_m``: it pushes so that the handle follows a point
    moving forward at the vehicle's speed (spring ``stiffness_x_N_per_m`` and damper
    ``damping_x_N_s_per_m``), and holds the handle at its rest height (``stiffness_y_N_per_m``,
    ``damping_y_N_s_per_m``; 0: the hand carries no weight, as on a stroller)."""

    position_m: tuple[float, float]
    stiffness_x_N_per_m: float = 3000.0
    damping_x_N_s_per_m: float = 300.0
    stiffness_y_N_per_m: float = 3000.0
    damping_y_N_s_per_m: float = 150.0


@dataclass(frozen=True)
class Pneumatic:
    """The pneumatic-tyre comparison: a rigid wheel on a tyre of radial
    ``stiffness_N_per_mm`` and ``loss_factor``, rolling radius ``outer_radius_mm`` (default:
    the compliant wheel's), ``mass_kg`` per wheel (default: the compliant wheel's rim + hub)."""

    stiffness_N_per_mm: float = 100.0
    loss_factor: float = 0.1
    outer_radius_mm: float | None = None
    mass_kg: float | None = None


@dataclass(frozen=True)
class Settings:
    """``speed_m_s``: the walking speed; ``lead_m``: flat road before the first feature
    (ahead of the front wheel); ``settle_s``: time simulated after the last wheel leaves the
    last feature; ``sample_hz``: output sampling; ``max_step_s``: the integrator's largest
    step; ``hub_rotation``: ``free`` (a wheel on its bearing: no moment between hub and rim)
    or ``locked``; ``table_radii``, ``table_angles``: the wheel table's grid."""

    speed_m_s: float = 1.4
    lead_m: float = 0.3
    settle_s: float = 1.0
    sample_hz: float = 2000.0
    max_step_s: float = 2e-3
    hub_rotation: HubRotationMode = "free"
    table_radii: int = 24
    table_angles: int = 6


@dataclass(frozen=True)
class Vehicle:
    """A vehicle for the ride model (see the module docstring)."""

    name: str
    description: str
    mode: BodyMode
    parts: tuple[Part, ...]
    measure: str
    wheels: tuple[WheelMount, ...]
    handle: Handle | None
    pneumatic: Pneumatic
    settings: Settings


_STYLE = schema.Style(noun="key", quote=True)
_PART = schema.Table(Part, {"mass_kg": Field("kg", gt=0, le=1e5),
                            "position_m": Field("m", ge=-100, le=100),
                            "inertia_kg_m2": Field("kg·m²", ge=0, le=1e6)})
_WHEEL = schema.Table(WheelMount, {"position_m": Field("m", ge=-100, le=100),
                                   "count": Field("", ge=1, le=16),
                                   "outer_radius_mm": Field("mm", gt=0, le=5000),
                                   "rim_thickness_mm": Field("mm", gt=0, le=500),
                                   "contact_stiffness_N_per_mm": Field("N/mm", gt=0, le=1e7),
                                   "rim_mass_kg": Field("kg", gt=0, le=1e4)})
_HANDLE = schema.Table(Handle, {"position_m": Field("m", ge=-100, le=100),
                                "stiffness_x_N_per_m": Field("N/m", ge=0, le=1e8),
                                "damping_x_N_s_per_m": Field("N·s/m", ge=0, le=1e7),
                                "stiffness_y_N_per_m": Field("N/m", ge=0, le=1e8),
                                "damping_y_N_s_per_m": Field("N·s/m", ge=0, le=1e7)})
_PNEU = schema.Table(Pneumatic, {"stiffness_N_per_mm": Field("N/mm", gt=0, le=1e6),
                                 "loss_factor": Field("", ge=0, le=2),
                                 "outer_radius_mm": Field("mm", gt=0, le=5000),
                                 "mass_kg": Field("kg", gt=0, le=1e4)})
_SETTINGS = schema.Table(Settings, {"speed_m_s": Field("m/s", ge=0, le=50),
                                    "lead_m": Field("m", gt=0, le=100),
                                    "settle_s": Field("s", ge=0, le=100),
                                    "sample_hz": Field("Hz", ge=200, le=1e5),
                                    "max_step_s": Field("s", gt=0, le=0.1),
                                    "table_radii": Field("", ge=4, le=60),
                                    "table_angles": Field("", ge=4, le=60)})
_TOP = ("name", "description", "body", "wheel", "handle", "compare", "simulation")


def _array_of_tables(r: schema.Reader, key: str) -> list[schema.Reader]:
    v = r.raw(key)
    if v is None:
        return []
    if not isinstance(v, list):
        raise InputError(f"must be an array of tables ([[{r.name(key)}]])", r.name(key))
    return [schema.Reader(item, f"{r.name(key)}[{i}]", _STYLE) for i, item in enumerate(v)]


def vehicle_from_dict(data: dict[str, Any], default_name: str = "vehicle") -> Vehicle:
    """A :class:`Vehicle` from parsed TOML; every mistake an :class:`InputError` naming the
    key."""
    top = schema.Reader(data, "", _STYLE)
    top.expect(_TOP)
    name = str(top.get("name", str, default_name))
    desc = str(top.get("description", str, ""))
    body = top.table("body")
    if body is None:
        raise InputError("a vehicle file needs a [body] with at least one [[body.part]] "
                         "(see examples/vehicle_handtruck.toml)", "body")
    body.expect(("mode", "part", "measure"))
    mode = body.get("mode", BodyMode, "planar")
    parts = tuple(Part(**_PART.read(p)) for p in _array_of_tables(body, "part"))
    if not parts:
        raise InputError("needs at least one [[body.part]] (mass_kg, position_m)", "body.part")
    names = [p.name for p in parts]
    measure = str(body.get("measure", str, names[-1]))
    if measure not in names:
        raise InputError(f"must name a part ({', '.join(names)}), got {measure!r}",
                         "body.measure")
    wheels = tuple(WheelMount(**_WHEEL.read(w)) for w in _array_of_tables(top, "wheel"))
    if not wheels:
        raise InputError("needs at least one [[wheel]] (position_m, count)", "wheel")
    h = top.table("handle")
    handle = Handle(**_HANDLE.read(h)) if h is not None else None
    if mode == "planar" and handle is None:
        raise InputError("a planar vehicle needs a [handle] (the hand that pushes it), or "
                         "body.mode = 'vertical' for a quarter vehicle", "handle")
    if mode == "vertical" and len(wheels) != 1:
        raise InputError("a vertical (quarter-vehicle) body takes exactly one [[wheel]]",
                         "wheel")
    if mode == "planar" and handle is not None and len(wheels) == 1 and \
            handle.stiffness_y_N_per_m == 0.0:
        raise InputError("one axle and a hand that carries no weight cannot stand: give "
                         "handle.stiffness_y_N_per_m > 0", "handle.stiffness_y_N_per_m")
    cmp = top.table("compare")
    pneu = Pneumatic()
    if cmp is not None:
        cmp.expect(("pneumatic",))
        pr = cmp.table("pneumatic")
        if pr is not None:
            pneu = Pneumatic(**_PNEU.read(pr))
    sim = top.table("simulation")
    settings = Settings(**_SETTINGS.read(sim)) if sim is not None else Settings()
    return Vehicle(name, desc, mode, parts, measure, wheels, handle, pneu, settings)


def load_vehicle(path: str | Path) -> Vehicle:
    """Read a vehicle TOML file."""
    p = Path(path)
    data = schema.read_toml_file(p, "vehicle file", "VEHICLE")
    return vehicle_from_dict(data, p.stem)
