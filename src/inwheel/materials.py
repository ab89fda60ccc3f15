"""Materials: the :class:`Material` record and the bundled library (``data/materials.toml``).

Spring-material figures of merit (SPEC §7): energy per volume S = σ²/(2E) (MPa = mJ/mm³),
per mass S_s = σ²/(2ρE), and the spring factor SF = σ_max / E^(2/3) (σ, E in MPa).
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass
from functools import cache
from importlib import resources

from inwheel.errors import InputError


@dataclass(frozen=True)
class Material:
    """A linear-elastic spring material.

    E, yield_strength, fatigue_strength, ultimate_strength: MPa. density: kg/m³.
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

    def energy_density(self, stress: float) -> float:
        """S = σ²/(2E): elastic energy per volume at ``stress`` (MPa = mJ/mm³)."""
        return stress**2 / (2.0 * self.E)

    def specific_energy(self, stress: float) -> float:
        """S_s = σ²/(2ρE): elastic energy per mass at ``stress`` (J/kg)."""
        if self.density is None:
            raise InputError(f"material {self.name!r} has no density", "material.density")
        return stress**2 / (2.0 * self.E) * 1e9 / self.density  # MPa/(kg/m³) → J/kg

    def spring_factor(self, stress: float) -> float:
        """SF = σ / E^(2/3) (σ and E in MPa)."""
        return stress / self.E ** (2.0 / 3.0)


@cache
def library() -> dict[str, Material]:
    """The bundled materials, by key."""
    text = resources.files("inwheel").joinpath("data/materials.toml").read_text("utf-8")
    raw = tomllib.loads(text)
    return {key: Material(name=key, **vals) for key, vals in raw.items()}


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
