"""Materials: the :class:`Material` record and the bundled library (``data/materials.toml``).

Spring-material figures of merit (docs/thesis.md §7): energy per volume S = σ²/(2E) (MPa = mJ/mm³),
per mass S_s = σ²/(2ρE), and the spring factor SF = σ_max / E^(2/3) (σ, E in MPa).

Every library value names its source (:attr:`Material.sources`, one line per field); values
derived from the thesis's SF table rather than read from a datasheet say so there. Temperature
derating points (:class:`DeratingPoint`) are kept where a source gives them, and
:meth:`Material.at_temperature` interpolates them.
"""

from __future__ import annotations

import dataclasses
import difflib
import logging
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

from inwheel.errors import InputError

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class DeratingPoint:
    """Properties at ``temperature`` (°C) relative to the reference (23 °C) values:
    ``strength_factor`` multiplies every strength, ``stiffness_factor`` multiplies E (None:
    the source says nothing about it at this temperature). ``source``: where it comes from."""

    temperature: float
    strength_factor: float | None = None
    stiffness_factor: float | None = None
    source: str = ""


@dataclass(frozen=True)
class Material:
    """A linear-elastic spring material.

    E, yield_strength, fatigue_strength, ultimate_strength, proportional_limit: MPa.
    density: kg/m³. ``yield_strength`` is the static limit used for SF_y,
    ``fatigue_strength`` the endurance limit used for SF_ssy (read as a fully reversed
    amplitude by the fatigue requirements) and ``fatigue_cycles`` the cycle count it holds
    at (the S-N line of :mod:`inwheel.requirements.fatigue`); ``proportional_limit`` a
    measured elastic limit where one exists. ``sources``: (field, source) pairs, one per
    value. ``derating``: temperature points, ascending.
    """

    name: str
    E: float
    nu: float = 0.35
    density: float | None = None
    yield_strength: float | None = None
    fatigue_strength: float | None = None
    ultimate_strength: float | None = None
    label: str = ""
    source: str = ""
    notes: str = ""
    proportional_limit: float | None = None
    sources: tuple[tuple[str, str], ...] = ()
    derating: tuple[DeratingPoint, ...] = ()
    fatigue_cycles: float | None = None

    def __post_init__(self) -> None:
        if not (self.E > 0):
            raise InputError(f"Young's modulus must be > 0 MPa, got {self.E}", "material.E")
        if not (-1.0 < self.nu < 0.5):
            raise InputError(f"Poisson's ratio must be in (-1, 0.5), got {self.nu}",
                             "material.nu")
        if self.density is not None and not (self.density > 0):
            raise InputError(f"density must be > 0 kg/m³, got {self.density}",
                             "material.density")

    @property
    def G(self) -> float:
        """Shear modulus (MPa), isotropic."""
        return self.E / (2.0 * (1.0 + self.nu))

    def energy_density_mJ_per_mm3(self, stress: float) -> float:
        """S = σ²/(2E): elastic energy per volume at ``stress`` (MPa = mJ/mm³)."""
        return stress**2 / (2.0 * self.E)

    def specific_energy_J_per_kg(self, stress: float) -> float:
        """S_s = σ²/(2ρE): elastic energy per mass at ``stress`` (J/kg)."""
        if self.density is None:
            raise InputError(f"material {self.name!r} has no density", "material.density")
        # σ²/2E in MPa = 1e6 J/m³, over ρ in kg/m³ → J/kg
        return stress**2 / (2.0 * self.E) * 1e6 / self.density

    def spring_factor(self, stress: float) -> float:
        """SF = σ / E^(2/3) (σ and E in MPa)."""
        return stress / self.E ** (2.0 / 3.0)

    @property
    def sf_yield(self) -> float | None:
        """SF_y = σ_y / E^(2/3) (None without a yield strength)."""
        return None if self.yield_strength is None else self.spring_factor(self.yield_strength)

    @property
    def sf_fatigue(self) -> float | None:
        """SF_ssy = σ_fatigue / E^(2/3) (None without a fatigue strength)."""
        return (None if self.fatigue_strength is None
                else self.spring_factor(self.fatigue_strength))

    def source_of(self, field: str) -> str:
        """Where the value of ``field`` comes from ('' if not recorded)."""
        return dict(self.sources).get(field, "")

    def at_temperature(self, temperature: float) -> Material:
        """A copy with E and the strengths scaled to ``temperature`` (°C), each factor
        interpolated linearly between the derating points that give it. Outside the points'
        range, or without derating data: :class:`InputError` (no extrapolation)."""
        if not self.derating:
            raise InputError(f"material {self.name!r} has no temperature derating data",
                             "material.temperature")

        def factor(attr: str) -> float | None:
            pts = [(p.temperature, getattr(p, attr)) for p in self.derating
                   if getattr(p, attr) is not None]
            if not pts:
                return None
            ts = [t for t, _ in pts]
            if not (ts[0] <= temperature <= ts[-1]):
                raise InputError(
                    f"{temperature:g} °C is outside the {attr.replace('_', ' ')} data of "
                    f"{self.name!r} ({ts[0]:g} … {ts[-1]:g} °C)", "material.temperature")
            for (t0, f0), (t1, f1) in zip(pts, pts[1:], strict=False):
                if t0 <= temperature <= t1:
                    return f0 + (f1 - f0) * (temperature - t0) / (t1 - t0) if t1 > t0 else f0
            return float(pts[0][1])

        fs, fe = factor("strength_factor"), factor("stiffness_factor")
        changes: dict[str, Any] = {}
        if fe is not None:
            changes["E"] = self.E * fe
        if fs is not None:
            for f in ("yield_strength", "fatigue_strength", "ultimate_strength",
                      "proportional_limit"):
                v = getattr(self, f)
                if v is not None:
                    changes[f] = v * fs
        return dataclasses.replace(self, label=f"{self.label or self.name} at {temperature:g} °C",
                                   **changes)


def _from_toml(key: str, vals: Mapping[str, Any]) -> Material:
    vals = dict(vals)
    sources = vals.pop("sources", {})
    derating = vals.pop("derating", [])
    known = {f.name for f in dataclasses.fields(Material)} - {"name", "sources", "derating"}
    unknown = set(vals) - known
    if unknown:
        raise InputError(f"unknown material field(s) {sorted(unknown)} in the library",
                         f"materials.{key}")
    for f in ("E", "yield_strength", "fatigue_strength", "ultimate_strength",
              "proportional_limit", "density", "nu", "fatigue_cycles"):
        if f in vals and f not in sources:
            logger.warning("library material %s: %s has no source", key, f)
    pts = tuple(sorted((DeratingPoint(**p) for p in derating), key=lambda p: p.temperature))
    return Material(name=key, sources=tuple(sorted(sources.items())), derating=pts, **vals)


@cache
def library() -> dict[str, Material]:
    """The bundled materials, by key."""
    text = resources.files("inwheel").joinpath("data/materials.toml").read_text("utf-8")
    raw = tomllib.loads(text)
    return {key: _from_toml(key, vals) for key, vals in raw.items()}


def get_material(name: str) -> Material:
    """Look a material up by key (case-insensitive; spaces and underscores read as '-')."""
    key = name.strip().lower().replace(" ", "-").replace("_", "-")
    lib = library()
    if key in lib:
        return lib[key]
    close = difflib.get_close_matches(key, list(lib), n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise InputError(
        f"unknown material {name!r}{hint} Known: {', '.join(sorted(lib))}; "
        "or give E (MPa) and nu instead of a name",
        "material.name",
    )
