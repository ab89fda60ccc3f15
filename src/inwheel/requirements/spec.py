"""The requirements file: a test list as typed, checked requirements (``docs/requirements.md``).

The same content is read from a requirements file or from a design file's ``[requirements]``
table::

    [requirements]
    wheel_diameter = 254.0        # mm, the rolling diameter (rolling distances)
    stopper_gap = 12.0            # mm of hub travel where the stopper engages (omit: none)
    stopper_stiffness = 0.0       # N/mm; 0 = a rigid stopper

    [requirements.static_1200lb]
    kind = "stopper"
    load = 5338.0                 # N (1200 lb)
    safety_factor = 1.0

Every requirement is a sub-table with a ``kind`` and the fields that kind uses
(:data:`KIND_FIELDS`); a field a kind does not use is an error naming it, so a typo never
passes silently. Units are the schema's (:data:`REQUIREMENT`): forces N, travels and lengths
mm, energies J, temperatures °C, distances km. This module reads only (layer 1: it imports
the schema, never a solver).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Literal

from inwheel import schema
from inwheel.errors import InputError
from inwheel.schema import Field

Kind = Literal["stiffness", "travel", "stopper", "contact", "cyclic", "rolling_fatigue",
               "impact", "temperature", "side_load", "restitution", "friction", "abrasion",
               "peel", "rolling_resistance"]

#: what a kind that the library cannot compute needs (reported as "not computed: needs …")
NEEDS: dict[str, str] = {
    "restitution": "a coefficient of restitution of the tread and springs (no data in the "
                   "library)",
    "friction": "the tread's friction coefficient on the floor (no data in the library)",
    "abrasion": "the tread's abrasion resistance (no data in the library)",
    "peel": "the tread's bond (peel) strength to the rim (no data in the library)",
    "rolling_resistance": "the tread's hysteresis and the bearing friction (no data in the "
                          "library)",
}


@dataclass(frozen=True)
class Requirement:
    """One requirement of the test list. ``name``: its key in the file. The other fields are
    used by some kinds only (:data:`KIND_FIELDS`); units: N, mm, N/mm, J, °C, km, degrees.

    - ``load``: the force (N) the requirement is checked at (stiffness, travel: default the
      design's nominal force; stopper: the static overload; contact: up to this load; cyclic:
      the peak of a 0 → load cycle; rolling_fatigue: the wheel's load, default nominal;
      side_load: the lateral force).
    - ``min`` / ``max``: the band (stiffness N/mm, travel mm; either or both).
    - ``travel``: contact up to this hub travel (mm) instead of a load; cyclic 0 → travel
      (mm) instead of 0 → load.
    - ``safety_factor``: on the yield strength (stopper, impact, side_load).
    - ``cycles``: cyclic; ``distance`` (km) or ``revolutions``: rolling_fatigue.
    - ``energy`` (J) and ``direction`` (degrees from the design's load direction; 45 for an
      oblique impact): impact; ``stopper_takes_rest``: the stopper absorbs what the springs do
      not (pass on the springs' stress at the stopper) instead of the springs storing all of
      it.
    - ``temperatures`` (°C): temperature: every stiffness requirement held at each.
    - ``max_deflection`` (mm): side_load.
    """

    name: str
    kind: Kind
    load: float | None = None
    min: float | None = None
    max: float | None = None
    travel: float | None = None
    safety_factor: float | None = None
    cycles: float | None = None
    distance: float | None = None
    revolutions: float | None = None
    energy: float | None = None
    direction: float | None = None
    stopper_takes_rest: bool = False
    temperatures: tuple[float, ...] | None = None
    max_deflection: float | None = None
    description: str = ""


@dataclass(frozen=True)
class Requirements:
    """The test list: the wheel's stopper and rolling diameter, and the requirements in file
    order. ``stopper_gap`` (mm): hub travel at which the stopper engages (None: no stopper);
    ``stopper_stiffness`` (N/mm): 0 for a rigid stopper; ``wheel_diameter`` (mm): the rolling
    diameter (None: twice the design's tread outer radius, else its rim body radius)."""

    items: tuple[Requirement, ...]
    stopper_gap: float | None = None
    stopper_stiffness: float = 0.0
    wheel_diameter: float | None = None
    source: str = field(default="", compare=False)  # where it was read (not part of its value)

    def constraint_items(self) -> tuple[Requirement, ...]:
        """The requirements an optimizer can hold as constraints (:data:`LOOP_KINDS`)."""
        return tuple(r for r in self.items if r.kind in LOOP_KINDS)


#: the kinds computed on the beam model: cheap enough to be optimization constraints
LOOP_KINDS: tuple[str, ...] = ("stiffness", "travel", "stopper", "contact", "cyclic",
                               "rolling_fatigue", "impact", "temperature")
#: the kinds an optimization checks on its result only (a 3D CalculiX run per design)
RESULT_KINDS: tuple[str, ...] = ("side_load",)


_N = 1e9  # the largest force (N) or cycle count accepted
REQUIREMENT = schema.Table(Requirement, {
    "load": Field("N", gt=0, le=_N),
    "min": Field("N/mm or mm", gt=0, le=_N),
    "max": Field("N/mm or mm", gt=0, le=_N),
    "travel": Field("mm", gt=0, le=10_000),
    "safety_factor": Field(ge=1, le=100),
    "cycles": Field("cycles", ge=1, le=1e15),
    "distance": Field("km", gt=0, le=1e9),
    "revolutions": Field("revolutions", ge=1, le=1e15),
    "energy": Field("J", gt=0, le=1e6),
    "direction": Field("degrees", ge=-360, le=360),
    "temperatures": Field("°C", ge=-100, le=300),
    "max_deflection": Field("mm", gt=0, le=10_000),
}, skip=("name",))

SETTINGS = {
    "stopper_gap": Field("mm", gt=0, le=10_000),
    "stopper_stiffness": Field("N/mm", ge=0, le=_N),
    "wheel_diameter": Field("mm", gt=0, le=100_000),
}

#: the fields each kind uses, beyond ``kind`` and ``description``; the first group of each
#: tuple is required (one of them where several are listed as a set)
KIND_FIELDS: dict[str, tuple[str, ...]] = {
    "stiffness": ("load", "min", "max"),
    "travel": ("load", "min", "max"),
    "stopper": ("load", "safety_factor"),
    "contact": ("load", "travel"),
    "cyclic": ("load", "travel", "cycles"),
    "rolling_fatigue": ("load", "distance", "revolutions"),
    "impact": ("energy", "direction", "safety_factor", "stopper_takes_rest"),
    "temperature": ("temperatures",),
    "side_load": ("load", "max_deflection", "safety_factor"),
}
#: at least one of each group must be given
KIND_REQUIRED: dict[str, tuple[tuple[str, ...], ...]] = {
    "stiffness": (("min", "max"),),
    "travel": (("min", "max"),),
    "stopper": (("load",),),
    "contact": (("load", "travel"),),
    "cyclic": (("load", "travel"), ("cycles",)),
    "rolling_fatigue": (("distance", "revolutions"),),
    "impact": (("energy",),),
    "temperature": (("temperatures",),),
    "side_load": (("load",),),
}
#: pairs of which only one may be given
EXCLUSIVE: tuple[tuple[str, str], ...] = (("load", "travel"), ("distance", "revolutions"))

STYLE = schema.Style(noun="field", hint="See docs/requirements.md for the fields.")


def _read_one(name: str, raw: Any, prefix: str) -> Requirement:
    where = f"{prefix}.{name}"
    if not isinstance(raw, dict):
        raise InputError("must be a table with a kind (e.g. kind = \"stiffness\"), got "
                         f"{raw!r}", where)
    r = schema.Reader(raw, where, STYLE)
    kw = REQUIREMENT.read(r)
    kind = kw["kind"]
    used = KIND_FIELDS.get(kind, ())
    allowed = {"kind", "description", *used}
    for key in raw:
        if key not in allowed:
            valid = ", ".join(used) if used else "none besides kind and description"
            raise InputError(f"is not used by a {kind} requirement (its fields: {valid})",
                             f"{where}.{key}")
    for group in KIND_REQUIRED.get(kind, ()):
        if not any(kw.get(g) is not None for g in group):
            raise InputError(f"a {kind} requirement needs {' or '.join(group)}",
                             f"{where}.{group[0]}")
    for a, b in EXCLUSIVE:
        if kw.get(a) is not None and kw.get(b) is not None:
            raise InputError(f"give {a} or {b}, not both", f"{where}.{b}")
    if kind in ("stiffness", "travel") and kw.get("min") is not None and \
            kw.get("max") is not None and kw["min"] > kw["max"]:
        raise InputError(f"min {kw['min']:g} is above max {kw['max']:g}", f"{where}.min")
    if kind == "temperature" and not kw["temperatures"]:
        raise InputError("give at least one temperature (°C)", f"{where}.temperatures")
    return Requirement(name=name, **kw)


def requirements_from_dict(raw: Any, prefix: str = "requirements", source: str = ""
                           ) -> Requirements:
    """The test list from the content of a ``[requirements]`` table (settings and one
    sub-table per requirement); errors name the dotted field."""
    if not isinstance(raw, dict):
        raise InputError(f"must be a table, got {raw!r}", prefix)
    settings: dict[str, Any] = {}
    items: list[Requirement] = []
    for key, value in raw.items():
        if key in SETTINGS:
            settings[key] = schema.coerce(value, float, f"{prefix}.{key}", SETTINGS[key])
        elif isinstance(value, dict):
            items.append(_read_one(key, value, prefix))
        elif schema.suggest(key, SETTINGS):
            raise schema.unknown(f"{prefix}.{key}", list(SETTINGS), STYLE, key=key)
        else:
            raise InputError(f"is neither a setting ({', '.join(SETTINGS)}) nor a requirement "
                             f"table ([{prefix}.{key}] with a kind, e.g. kind = "
                             f"\"stiffness\"), got {value!r}", f"{prefix}.{key}")
    if not items:
        raise InputError("no requirement given: add a table such as [requirements.static] "
                         "with kind = \"stopper\"", prefix)
    if any(i.kind == "stopper" for i in items) and "stopper_gap" not in settings:
        raise InputError("a stopper requirement needs the stopper: give stopper_gap (mm of hub "
                         "travel where it engages)", f"{prefix}.stopper_gap")
    return Requirements(tuple(items), source=source, **settings)


def load_requirements(path: str | Path) -> Requirements:
    """A requirements file (its ``[requirements]`` table; a design file's works too)."""
    p = Path(path)
    raw = schema.read_toml_file(p, "requirements file")
    if "requirements" not in raw:
        raise InputError(f"{p}: no [requirements] table (see docs/requirements.md)",
                         "requirements")
    return requirements_from_dict(raw["requirements"], source=p.name)


def requirements_to_dict(reqs: Requirements) -> dict[str, Any]:
    """The TOML-shaped ``[requirements]`` table of ``reqs`` (round-trips through
    :func:`requirements_from_dict`): the settings given, then one sub-table per requirement
    with its kind and the fields it sets."""
    out: dict[str, Any] = {}
    for key in SETTINGS:
        v = getattr(reqs, key)
        if v is not None and not (key == "stopper_stiffness" and v == 0.0):
            out[key] = v
    for r in reqs.items:
        t: dict[str, Any] = {"kind": r.kind}
        if r.description:
            t["description"] = r.description
        for f in KIND_FIELDS.get(r.kind, ()):
            v = getattr(r, f)
            if f == "stopper_takes_rest":
                if v:
                    t[f] = True
            elif v is not None:
                t[f] = list(v) if isinstance(v, tuple) else v
        out[r.name] = t
    return out


def requirement_fields() -> tuple[str, ...]:
    """The keys of a requirement table."""
    return tuple(f.name for f in fields(Requirement) if f.name != "name")
