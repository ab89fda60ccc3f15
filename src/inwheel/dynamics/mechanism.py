"""The mechanism wheel of thesis chapter 3 (thesis §9): its description and TOML file format.

A rim pinned to ground (one rotation Ω), a hub with three planar DOF relative to the rim
(X, Y, Ψ), and ``chains`` two-link arm chains from hub to rim, equally spaced, with a torsional
spring and damper at each knee. Everything here is SI: m, kg, kg·m², s, N·m/rad, rad.

The thesis does not give masses or inertias; :data:`DEFAULT_MASSES` documents the set bundled
here (aluminium parts of stated size). They are inputs: change them in the TOML file.

TOML layout (all keys optional; unit suffixes are part of the key names)::

    [mechanism]
    name = "wheelchair RPS"
    chains = 3
    hub_radius_m = 0.050        # r: hub attachment radius
    rim_radius_m = 0.240        # R: rim attachment radius
    link1_length_m = 0.13435    # l1: hub-side link
    link2_length_m = 0.13435    # l2: rim-side link
    knee_bend = "positive"      # sign of the assembled knee angle ("positive" | "negative")
    gravity_m_per_s2 = 9.81

    [knee]
    stiffness_Nm_per_rad = 20.0
    damping_Nms_per_rad = 4.0
    rest_angle_deg = 90.0

    [hub]    mass_kg, inertia_kgm2
    [rim]    mass_kg, inertia_kgm2
    [link1]  mass_kg, inertia_kgm2, com_fraction   (CoM at com_fraction·l from its hub end)
    [link2]  mass_kg, inertia_kgm2, com_fraction   (CoM at com_fraction·l from the knee)
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Literal

from inwheel import schema
from inwheel.errors import InputError
from inwheel.schema import Field

log = logging.getLogger(__name__)

KneeBend = Literal["positive", "negative"]


def json_key(key: str) -> dict[str, str]:
    """Field metadata for a result field written to JSON under ``key``
    (``mean_x_m: float = field(metadata=json_key("mean_x"))``): the Python name carries the
    unit, the JSON key it had before stays (JSON keys are the public interface). The commands'
    JSON writer reads it."""
    return {"json_key": key}

# the shortest radius or link accepted (0.1 mm): 5e-324 m made the stiffness eigenvalues fail
MIN_LENGTH = 1e-4

# --- the bundled default masses (the thesis gives none) ------------------------------------
ALUMINIUM_DENSITY = 2700.0  # kg/m³, 6061-T6 (ASM Handbook vol. 2)
ARM_SECTION_W = 0.020  # m, in-plane width of an arm bar
ARM_SECTION_T = 0.010  # m, out-of-plane thickness of an arm bar
HUB_DISC_RADIUS = 0.060  # m, hub modelled as a solid aluminium disc
HUB_DISC_THICKNESS = 0.025  # m
RIM_MASS = 1.2  # kg, a 24" wheelchair rim with hand rim and tyre, as a thin ring
RIM_RING_RADIUS = 0.26  # m, radius of gyration of that ring


#: the most arm chains a mechanism may have: the thesis's wheel has 3; the time per step grows
#: steeply with the count (36 chains: about 1000 times slower per simulated second than 3)
MAX_CHAINS = 12

#: the heaviest part (hub, rim, arm link) accepted, kg: a wheel's parts weigh grams to kilograms
MAX_PART_MASS = 1000.0


def _bar(length: float) -> tuple[float, float]:
    """Mass (kg) and in-plane inertia about the CoM (kg·m²) of an aluminium arm bar."""
    m = ALUMINIUM_DENSITY * length * ARM_SECTION_W * ARM_SECTION_T
    return m, m * (length**2 + ARM_SECTION_W**2) / 12.0


def _disc() -> tuple[float, float]:
    m = ALUMINIUM_DENSITY * math.pi * HUB_DISC_RADIUS**2 * HUB_DISC_THICKNESS
    return m, 0.5 * m * HUB_DISC_RADIUS**2


DEFAULT_MASSES = (
    "hub: solid aluminium disc r = 60 mm, 25 mm thick (0.763 kg); arms: aluminium bars "
    "20 mm x 10 mm section, l = 134.35 mm (0.0725 kg each, uniform, CoM at mid-length); "
    "rim: 1.2 kg thin ring at 0.26 m (wheelchair rim, hand rim and tyre); "
    "aluminium density 2700 kg/m3. The thesis gives no masses: these are this project's."
)


@dataclass(frozen=True)
class Body:
    """Rigid-body inertia of one part: ``mass`` (kg), ``inertia`` about its CoM (kg·m²).

    ``com_fraction``: for an arm, where along the link (0 = its proximal pin, 1 = distal pin)
    its CoM sits; unused for hub and rim (CoM at their centres).
    """

    mass: float
    inertia: float
    com_fraction: float = 0.5


def _default_body(kind: str, length: float = 0.13435) -> Body:
    if kind == "hub":
        m, i = _disc()
        return Body(m, i)
    if kind == "rim":
        return Body(RIM_MASS, RIM_MASS * RIM_RING_RADIUS**2)
    m, i = _bar(length)
    return Body(m, i)


@dataclass(frozen=True)
class Mechanism:
    """The rotating mechanism wheel (docs/thesis.md §9, thesis Table 3.1 defaults). SI units.

    Coordinates ``q = [X, Y, Ψ, Ω, θ1, θ2, …]`` (length 4 + 2·chains): hub centre X, Y (m,
    ground frame), hub rotation Ψ relative to the rim, rim rotation Ω, then per chain the first
    link's angle relative to the hub frame and the knee angle of the second link relative to
    the first (rad).
    """

    chains: int = 3
    hub_radius: float = 0.050  # r, m
    rim_radius: float = 0.240  # R, m
    link1_length: float = 0.13435  # l1, m
    link2_length: float = 0.13435  # l2, m
    knee_stiffness: float = 20.0  # k, N·m/rad
    knee_damping: float = 4.0  # c, N·m·s/rad
    knee_rest_angle: float = math.pi / 2  # Φ, rad
    knee_bend: KneeBend = "positive"
    gravity: float = 9.81  # m/s², acts along −Y
    hub: Body = _default_body("hub")
    rim: Body = _default_body("rim")
    link1: Body = _default_body("link")
    link2: Body = _default_body("link")
    name: str = "mechanism"

    def __post_init__(self) -> None:
        if not isinstance(self.chains, int) or isinstance(self.chains, bool) or \
                not 1 <= self.chains <= MAX_CHAINS:
            raise InputError(f"must be a whole number between 1 and {MAX_CHAINS}, got "
                             f"{self.chains!r}", "mechanism.chains")
        for fname, key in (("hub_radius", "mechanism.hub_radius_m"),
                           ("rim_radius", "mechanism.rim_radius_m"),
                           ("link1_length", "mechanism.link1_length_m"),
                           ("link2_length", "mechanism.link2_length_m")):
            v = getattr(self, fname)
            if not (math.isfinite(v) and v > MIN_LENGTH):
                raise InputError(f"must be a length > {MIN_LENGTH:g} m, got {v!r}", key)
        if not self.rim_radius > self.hub_radius:
            raise InputError(
                f"rim radius R = {self.rim_radius} m must exceed hub radius r = "
                f"{self.hub_radius} m", "mechanism.rim_radius_m")
        gap = self.rim_radius - self.hub_radius
        l1, l2 = self.link1_length, self.link2_length
        if l1 + l2 <= gap:
            raise InputError(
                f"the chains cannot close: l1 + l2 = {l1 + l2:.6g} m must exceed R - r = "
                f"{gap:.6g} m (links too short for hub radius {self.hub_radius} m and rim "
                f"radius {self.rim_radius} m)", "mechanism.link1_length_m")
        if abs(l1 - l2) >= gap:
            raise InputError(
                f"the chains cannot close: |l1 - l2| = {abs(l1 - l2):.6g} m must be less than "
                f"R - r = {gap:.6g} m", "mechanism.link2_length_m")
        if not (math.isfinite(self.knee_stiffness) and self.knee_stiffness >= 0):
            raise InputError(f"must be >= 0 N·m/rad, got {self.knee_stiffness!r}",
                             "knee.stiffness_Nm_per_rad")
        if not (math.isfinite(self.knee_damping) and self.knee_damping >= 0):
            raise InputError(f"must be >= 0 N·m·s/rad, got {self.knee_damping!r}",
                             "knee.damping_Nms_per_rad")
        if not math.isfinite(self.knee_rest_angle):
            raise InputError(f"must be finite, got {self.knee_rest_angle!r}",
                             "knee.rest_angle_deg")
        if self.knee_bend not in ("positive", "negative"):
            raise InputError(f"must be 'positive' or 'negative', got {self.knee_bend!r}",
                             "mechanism.knee_bend")
        if not (math.isfinite(self.gravity) and self.gravity >= 0):
            raise InputError(f"must be >= 0 m/s², got {self.gravity!r}",
                             "mechanism.gravity_m_per_s2")
        for part in ("hub", "rim", "link1", "link2"):
            b: Body = getattr(self, part)
            if not (math.isfinite(b.mass) and b.mass >= 0):
                raise InputError(f"mass must be >= 0 kg, got {b.mass!r}", f"{part}.mass_kg")
            if not (math.isfinite(b.inertia) and b.inertia >= 0):
                raise InputError(f"inertia must be >= 0 kg·m², got {b.inertia!r}",
                                 f"{part}.inertia_kgm2")
            if not (0.0 <= b.com_fraction <= 1.0):
                raise InputError(f"com_fraction must be in [0, 1], got {b.com_fraction!r}",
                                 f"{part}.com_fraction")
        if self.hub.mass <= 0:
            raise InputError(f"the hub needs a mass > 0 kg, got {self.hub.mass!r}",
                             "hub.mass_kg")
        if self.rim.inertia <= 0:
            raise InputError(f"the rim needs an inertia > 0 kg·m², got {self.rim.inertia!r}",
                             "rim.inertia_kgm2")

    # -- convenience ------------------------------------------------------------------------
    @property
    def n_coords(self) -> int:
        return 4 + 2 * self.chains

    @property
    def knee_sign(self) -> float:
        return 1.0 if self.knee_bend == "positive" else -1.0

    def with_(self, **changes: Any) -> Mechanism:
        """A copy with fields replaced (validated again)."""
        return replace(self, **changes)

    def with_arm_mass_factor(self, factor: float) -> Mechanism:
        """Both arm links' masses and inertias scaled by ``factor`` (CoM unchanged)."""
        if not (math.isfinite(factor) and factor >= 0):
            raise InputError(f"must be >= 0, got {factor!r}", "arm_mass_factor")
        return replace(
            self,
            link1=replace(self.link1, mass=self.link1.mass * factor,
                          inertia=self.link1.inertia * factor),
            link2=replace(self.link2, mass=self.link2.mass * factor,
                          inertia=self.link2.inertia * factor),
        )

    def total_mass(self) -> float:
        return self.hub.mass + self.rim.mass + self.chains * (self.link1.mass + self.link2.mass)


# --- TOML ---------------------------------------------------------------------------------
_MECH = schema.Table(Mechanism, {
    "name": Field(),
    "chains": Field(ge=1, le=MAX_CHAINS),
    "hub_radius": Field("m", gt=MIN_LENGTH, le=100, key="hub_radius_m"),
    "rim_radius": Field("m", gt=MIN_LENGTH, le=100, key="rim_radius_m"),
    "link1_length": Field("m", gt=MIN_LENGTH, le=100, key="link1_length_m"),
    "link2_length": Field("m", gt=MIN_LENGTH, le=100, key="link2_length_m"),
    "knee_bend": Field(),
    "gravity": Field("m/s²", ge=0, le=1000, key="gravity_m_per_s2"),
}, only=True)
_KNEE = schema.Table(Mechanism, {
    "knee_stiffness": Field("N·m/rad", ge=0, le=1e9, key="stiffness_Nm_per_rad"),
    "knee_damping": Field("N·m·s/rad", ge=0, le=1e9, key="damping_Nms_per_rad"),
    "knee_rest_angle": Field("degrees", ge=-720, le=720, key="rest_angle_deg",
                             scale=math.pi / 180.0),
}, only=True)
_BODY = schema.Table(Body, {
    # at most a tonne per part: a wheel's hub, rim or link (1e6 kg made the static solve,
    # one load step per 10 N of weight, run for minutes)
    "mass": Field("kg", ge=0, le=MAX_PART_MASS, key="mass_kg"),
    "inertia": Field("kg·m²", ge=0, le=1e6, key="inertia_kgm2"),
    "com_fraction": Field(ge=0, le=1),
})
_SIMULATION = {"speed_rpm": Field("rpm", ge=-1e5, le=1e5), "load_N": Field("N", ge=-1e7, le=1e7),
               "t_end_s": Field("s", gt=0, le=1e6)}
_SECTIONS = ("mechanism", "knee", "hub", "rim", "link1", "link2", "simulation")
_STYLE = schema.Style(noun="key", quote=True)


def mechanism_from_dict(data: Mapping[str, Any]) -> Mechanism:
    """Build a :class:`Mechanism` from parsed TOML (see the module docstring for the layout);
    ``[simulation]``, when present, is checked too (:func:`read_simulation`)."""
    top = schema.Reader(data, "", schema.Style(noun="table", quote=True))
    top.expect(_SECTIONS)
    sections = {sec: top.table(sec) for sec in _SECTIONS}
    read_simulation(data)
    kw: dict[str, Any] = {}
    for sec, table in (("mechanism", _MECH), ("knee", _KNEE)):
        r = sections[sec]
        if r is not None:
            kw.update(table.read(schema.Reader(r.data, sec, _STYLE)))
    defaults: dict[str, Any] = {f.name: f.default for f in fields(Mechanism)}
    l1 = float(kw.get("link1_length", defaults["link1_length"]))
    l2 = float(kw.get("link2_length", defaults["link2_length"]))
    for part, length in (("hub", 0.0), ("rim", 0.0), ("link1", l1), ("link2", l2)):
        r = sections[part]
        if r is None:
            if part.startswith("link") and abs(length - 0.13435) > 1e-12:
                m, i = _bar(float(length))  # default bar of the actual length
                kw[part] = Body(m, i)
            continue
        base: Body = defaults[part] if not part.startswith("link") else Body(*_bar(float(length)))
        vals = _BODY.read(schema.Reader(r.data, part, _STYLE), partial=True)
        kw[part] = replace(base, **vals)
    return Mechanism(**kw)


def _read_toml(path: str | Path) -> dict[str, Any]:
    return schema.read_toml_file(path, "mechanism file", "MECH")


def load_mechanism(path: str | Path) -> Mechanism:
    """Read a mechanism TOML file; every mistake is an :class:`InputError` naming the key.
    The file needs a ``[mechanism]`` table (all its keys have defaults): an empty file, or
    another kind of file, is not taken for the default mechanism."""
    p = Path(path)
    data = _read_toml(p)
    mech = mechanism_from_dict(data)  # unknown keys and bad values first
    if not isinstance(data.get("mechanism"), dict):
        raise InputError(f"{p} has no [mechanism] table; a mechanism file needs one (each of "
                         "its keys has a default, e.g. chains = 3; see "
                         "examples/wheelchair_rps.toml)", "MECH")
    if "name" not in data.get("mechanism", {}):
        mech = replace(mech, name=p.stem)
    log.debug("loaded mechanism %s from %s", mech.name, p)
    return mech


def read_simulation(data: Mapping[str, Any]) -> dict[str, float]:
    """The optional ``[simulation]`` table of parsed mechanism TOML, checked (unknown keys,
    ranges): {speed_rpm, load_N, t_end_s} for the keys given."""
    r = schema.Reader(data.get("simulation", {}), "simulation", _STYLE)
    r.expect(_SIMULATION)
    return {k: float(r.get(k, float, spec=spec)) for k, spec in _SIMULATION.items() if r.has(k)}


def simulation_defaults(path: str | Path) -> dict[str, float]:
    """The optional ``[simulation]`` table of a mechanism file (speed_rpm, load_N, t_end_s)."""
    return read_simulation(_read_toml(path))


# --- the external hub load ----------------------------------------------------------------
LoadKind = Literal["constant", "step", "ramp"]


@dataclass(frozen=True)
class MechanismLoad:
    """External force on the hub centre, ground frame, N (``fy < 0`` pushes the hub down).

    ``kind``: ``constant`` (always on), ``step`` (on from ``t_on``), ``ramp`` (linear from 0 at
    ``t_on`` to full at ``t_on + t_ramp``). ``function``: any ``t -> (fx, fy)`` instead.
    """

    fx: float = 0.0
    fy: float = 0.0
    kind: LoadKind = "constant"
    t_on: float = 0.0  # s
    t_ramp: float = 0.0  # s
    function: Any = None  # Callable[[float], tuple[float, float]] | None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fx) and math.isfinite(self.fy)):
            raise InputError(f"load components must be finite, got ({self.fx}, {self.fy})",
                             "load")
        if self.kind not in ("constant", "step", "ramp"):
            raise InputError(f"must be 'constant', 'step' or 'ramp', got {self.kind!r}",
                             "load.kind")
        for name in ("t_on", "t_ramp"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise InputError(f"must be a finite time >= 0 s, got {v!r}", f"load.{name}")
        if self.kind == "ramp" and not self.t_ramp > 0:
            raise InputError(f"a ramp needs t_ramp > 0 s, got {self.t_ramp}", "load.t_ramp")
        if self.function is not None and not callable(self.function):
            raise InputError("must be callable t -> (fx, fy)", "load.function")

    @classmethod
    def downward(cls, newtons: float, kind: LoadKind = "constant", t_on: float = 0.0,
                 t_ramp: float = 0.0) -> MechanismLoad:
        """A vertical load of ``newtons`` N pushing the hub down (the carried weight)."""
        return cls(0.0, -float(newtons), kind, t_on, t_ramp)

    @property
    def constant(self) -> bool:
        """True when the load never changes in time (it then has a potential −F·x)."""
        return self.function is None and (self.kind == "constant" or (self.fx == self.fy == 0))

    def at(self, t: float) -> tuple[float, float]:
        if self.function is not None:
            fx, fy = self.function(t)
            return float(fx), float(fy)
        if self.kind == "constant":
            s = 1.0
        elif self.kind == "step":
            s = 1.0 if t >= self.t_on else 0.0
        else:
            s = min(max((t - self.t_on) / self.t_ramp, 0.0), 1.0)
        return self.fx * s, self.fy * s
