"""The typed, validated :class:`Design` and its TOML file format.

A design file has the tables ``[wheel]``, ``[spoke]`` (with ``[spoke.heights]``), ``[joints]``,
``[material]``, ``[load]``, ``[mesh]`` and ``[solver]``, and an optional ``[tread]``; every
field has a readable name and the thesis's capital name is accepted as an alias (``R_H`` for
``wheel.hub_radius``, ``M_V`` for ``spoke.offset``, ...), anywhere in the file. ``[optimize]``
is kept as given for the optimizer (a typed :class:`~inwheel.optimize_spec.OptimizeSpec`);
``[requirements]`` (a test list, :mod:`inwheel.requirements.spec`) is kept as
``Design.requirements`` (a typed :class:`~inwheel.requirements.spec.Requirements`, written
back by :func:`design_to_dict`), for ``inwheel requirements``, the report and the optimizer's
``requirements = "design"``. See
``docs/design-files.md`` for every field; the fields, their units, ranges and aliases are
declared once below (:mod:`inwheel.schema` tables) and read by :func:`design_from_dict`.

Units: mm, N, MPa; angles in degrees in the file, radians inside (``*_rad`` properties).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal, cast

import tomli_w

from inwheel import schema
from inwheel import tread as tread_fields
from inwheel.errors import InputError
from inwheel.fileio import atomic_write_text
from inwheel.materials import Material, get_material
from inwheel.optimize_spec import OptimizeSpec, optimize_to_dict, read_optimize
from inwheel.requirements.spec import Requirements, requirements_from_dict, requirements_to_dict
from inwheel.schema import Field

JointType = Literal["fixed", "revolute"]
ClampMode = Literal["keypoint", "embedded", "fused"]
WidthMode = Literal["plane", "plate"]
HubRotation = Literal["locked", "free"]
LoadType = Literal["force", "displacement"]
TreadShape = Literal["layer", "o-rings", "linear"]

RELAXED = 360.0  # an end slope of 360 degrees means a relaxed (natural, zero-curvature) end

HEIGHT_STATIONS = ("rim", "rim_mid", "mid", "hub_mid", "hub")

#: The fields of the two readings of a design (docs/analysis.md), for ``with_changes``: the
#: thesis's model (rigid clamps at the body radii, plane stress, straight-bar stress) and the
#: wheel as built (fused joints, the plate width, curved-bar stress: the defaults).
THESIS_READING: Mapping[str, Any] = MappingProxyType(
    {"joints.clamp": "embedded", "mesh.width": "plane", "mesh.curved_stress": False})
AS_BUILT_READING: Mapping[str, Any] = MappingProxyType(
    {"joints.clamp": "fused", "mesh.width": "plate", "mesh.curved_stress": True})


@dataclass(frozen=True)
class WheelSpec:
    """Hub and rim. ``hub_radius``/``rim_radius`` (R_H/R_R): where the springs meet hub and rim.
    ``hub_body_radius``/``rim_body_radius``: the outer radius of the hub body and the inner
    radius of the rim body (default: the keypoint radii). ``min_clearance``: the smallest gap
    allowed between adjacent springs' outlines (mm)."""

    hub_radius: float
    rim_radius: float
    width: float
    n_spokes: int
    hub_body_radius: float | None = None
    rim_body_radius: float | None = None
    min_clearance: float = 0.5

    @property
    def hub_body(self) -> float:
        return self.hub_radius if self.hub_body_radius is None else self.hub_body_radius

    @property
    def rim_body(self) -> float:
        return self.rim_radius if self.rim_body_radius is None else self.rim_body_radius


@dataclass(frozen=True)
class Heights:
    """Section heights (in-plane thickness, mm) at the five stations of docs/thesis.md §2. A middle
    station given as ``None`` is linear between its neighbours. ``ties`` records stations
    tied to another (e.g. ``{"hub": "rim"}`` for H_HUB = H_RIM); a tied station's value
    always equals its source."""

    rim: float
    mid: float
    hub: float
    rim_mid: float | None = None
    hub_mid: float | None = None
    ties: tuple[tuple[str, str], ...] = ()

    def resolved(self) -> tuple[float, float, float, float, float]:
        """(H_RIM, H_R_M, H_MID, H_H_M, H_HUB) with ties and linear middles applied."""
        rm = 0.5 * (self.rim + self.mid) if self.rim_mid is None else self.rim_mid
        hm = 0.5 * (self.hub + self.mid) if self.hub_mid is None else self.hub_mid
        return (self.rim, rm, self.mid, hm, self.hub)

    def with_value(self, station: str, value: float) -> Heights:
        """A copy with ``station`` set, propagated to stations tied to it."""
        new = replace(self, **cast(dict[str, Any], {station: value}))
        for dst, src in self.ties:
            if src == station:
                new = replace(new, **cast(dict[str, Any], {dst: value}))
        return new


@dataclass(frozen=True)
class SpokeSpec:
    """The spring shape (docs/thesis.md §2). Angles in degrees; slope 360 = relaxed end.
    ``via``: optional interior keypoints (rim → hub) in the spring's frame that replace the
    single dominating point K2 (extensible topologies); the middle one is the dominating
    point for the height law."""

    phi: float
    length_fraction: float
    offset: float
    slope_rim: float
    slope_hub: float
    heights: Heights
    extra_fraction: float = 0.1
    tangent_scale: float = 1.0
    via: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True)
class JointSpec:
    """Hub and rim joints. ``pin_radius`` (RJ): for revolute joints, the spring within RJ of the
    pin point is rigid and turns with the pin. ``clamp``: for fixed joints, clamp the spring at
    its keypoint (``keypoint``), where its centerline leaves the body's material
    (``embedded``), or the beam reading of a wheel cut from one piece (``fused``): the clamp
    sits where the gap between the section's near fibre and the body surface is
    ``wedge_gap`` section heights (the wedge of material between spring and ring is stiff),
    and the spring's root in the body adds the compliance of a beam built into an elastic
    half-plane (docs/analysis.md, *The fused clamp*). ``fused`` is the default (the wheel as
    built); ``embedded`` is the thesis's reading."""

    hub: JointType = "fixed"
    rim: JointType = "fixed"
    pin_radius: float = 5.0
    clamp: ClampMode = "fused"
    wedge_gap: float = -0.05


@dataclass(frozen=True)
class LoadSpec:
    """The hub load. ``type``: ``force`` (value N) or ``displacement`` (value mm) along
    ``direction`` (degrees from +x; -90 = downward). ``angles``: number of wheel angles across
    half a spring pitch (0 … 180/N_SPK degrees). ``hub_rotation``: ``locked`` (the thesis's
    ANSYS model) or ``free`` (a non-powered wheel on a bearing). ``design_stress`` (S_D, MPa)
    and ``target_stiffness`` (K_D, N/mm) are the design criteria; ``max_load`` (N) the
    overload used for the force–travel curve (default 2 × value for force loads);
    ``travel`` (mm) the wheel travel the design must allow at the maximum load (a design
    criterion, e.g. 15 mm for docs/thesis.md §8.1; checked by the report)."""

    type: LoadType = "force"
    value: float = 200.0
    direction: float = -90.0
    angles: int = 5
    hub_rotation: HubRotation = "locked"
    design_stress: float | None = None
    target_stiffness: float | None = None
    max_load: float | None = None
    travel: float | None = None


@dataclass(frozen=True)
class MeshSpec:
    """Beam mesh: ``elements`` (N_EL) along the flexible part of each spring; ``shear``
    includes Timoshenko shear deformation (shear coefficient 5/6, rectangular section).
    ``width``: the section's bending stiffness: ``plane`` (plane stress, EI = E B H³/12, the
    thesis's reading) or ``plate`` (the real width B: a curved strip resists its anticlastic
    curvature, EI_eff between EI and EI/(1 − ν²) from the shallow-shell boundary layer, per
    element from the local curvature, plus the clamps' restraint; docs/analysis.md,
    *The real width*). ``curved_stress``: the fibre stress with the curved bar's (Winkler)
    inner-fibre factor from the node's initial curvature (≈ 1 + H/(3R); matters where
    H/R > 0.1; docs/analysis.md, *The fused clamp*). The defaults (``plate``, curved-bar
    stress) read the wheel as built; ``plane`` and ``curved_stress = false`` are the thesis's."""

    elements: int = 50
    shear: bool = True
    width: WidthMode = "plate"
    curved_stress: bool = True


@dataclass(frozen=True)
class SolverSpec:
    """Newton–Raphson controls: ``steps`` initial load increments, ``max_iterations`` per
    increment, ``tolerance`` on the relative residual, ``max_cuts`` step halvings allowed."""

    steps: int = 1
    max_iterations: int = 30
    tolerance: float = 1e-9
    max_cuts: int = 12


@dataclass(frozen=True)
class TreadSpec:
    """The optional tread on the rim, for the stiffness against a flat plate (the springs and
    the tread in series; :mod:`inwheel.tread` has the laws). ``shape``: ``layer`` (an elastomer
    layer of ``thickness`` and ``width``, mm), ``o-rings`` (``count`` rings of
    ``cord_diameter``, mm) or ``linear`` (a given ``radial_stiffness``, N/mm, e.g. measured).
    ``material``: a tread elastomer of the library (``inwheel.tread.elastomers``);
    ``outer_radius`` (mm): the tread's outer, rolling radius (the wheel's overall radius)."""

    shape: TreadShape = "layer"
    material: str | None = None
    outer_radius: float | None = None
    thickness: float | None = None
    width: float | None = None
    count: int | None = None
    cord_diameter: float | None = None
    radial_stiffness: float | None = None


@dataclass(frozen=True)
class Design:
    """One wheel design, validated (and hashable). Construct from a file with
    :func:`load_design`; change it with :meth:`with_changes` or the ``with_<table>`` helpers."""

    wheel: WheelSpec
    spoke: SpokeSpec
    material: Material
    joints: JointSpec = field(default_factory=JointSpec)
    load: LoadSpec = field(default_factory=LoadSpec)
    mesh: MeshSpec = field(default_factory=MeshSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    name: str = "design"
    description: str = ""
    optimize: OptimizeSpec | None = None
    tread: TreadSpec | None = None
    requirements: Requirements | None = None

    def __post_init__(self) -> None:
        validate(self)

    def with_changes(self, **changes: Any) -> Design:
        """A copy with dotted-field changes, e.g. ``with_changes(**{"spoke.offset": 50,
        "H_RIM": 3})`` (thesis names accepted). Height stations are ``spoke.heights.<station>``
        and carry their ties along; the result is validated."""
        return apply_changes(self, changes)

    def with_wheel(self, **fields: Any) -> Design:
        """A copy with ``[wheel]`` fields changed, e.g. ``with_wheel(n_spokes=6)``."""
        return _with_table(self, "wheel", fields)

    def with_spoke(self, **fields: Any) -> Design:
        """A copy with ``[spoke]`` fields changed (``heights`` a :class:`Heights` or a mapping of
        station changes, e.g. ``with_spoke(offset=50, heights={"rim": 3.0})``)."""
        return _with_table(self, "spoke", fields)

    def with_joints(self, **fields: Any) -> Design:
        """A copy with ``[joints]`` fields changed, e.g. ``with_joints(hub="revolute")``."""
        return _with_table(self, "joints", fields)

    def with_load(self, **fields: Any) -> Design:
        """A copy with ``[load]`` fields changed, e.g. ``with_load(hub_rotation="free",
        value=300)``."""
        return _with_table(self, "load", fields)

    def with_mesh(self, **fields: Any) -> Design:
        """A copy with ``[mesh]`` fields changed, e.g. ``with_mesh(elements=40)``."""
        return _with_table(self, "mesh", fields)

    def with_solver(self, **fields: Any) -> Design:
        """A copy with ``[solver]`` fields changed, e.g. ``with_solver(max_cuts=3)``."""
        return _with_table(self, "solver", fields)

    def with_tread(self, **fields: Any) -> Design:
        """A copy with ``[tread]`` fields changed (a design without a tread gets one), e.g.
        ``with_tread(shape="linear", radial_stiffness=300)``; ``with_changes(tread=None)``
        removes it."""
        return _with_table(self, "tread", fields)


# ------------------------------------------------------------------------------------------
# the schema: units, physical ranges and thesis aliases of every field
MM = 10_000.0  # mm, the largest length accepted anywhere (a 20 m wheel)
# The smallest section dimension (mm) and modulus (MPa) accepted: 1 µm and 1 kPa are far below
# any spring, and keep E·B·H³ representable (1e-300 underflows to a NaN stiffness).
MIN_SECTION = 1e-3
MIN_MODULUS = 1e-3
MIN_CRITERION = 1e-3  # the smallest design stress (MPa) and target stiffness (N/mm)
MIN_LOAD = 1e-6  # N or mm: a load of 5e-324 moved the hub by 0 and gave K = 0/0 = NaN
_HEIGHT = dict(unit="mm", gt=MIN_SECTION, le=1000.0, what="a section height")
_SLOPE = dict(unit="degrees", gt=-360.0, le=360.0, note="360 = relaxed end")
_STRESS = dict(unit="MPa", gt=0.0, le=1e6)
_TABLES: dict[str, schema.Table] = {
    "wheel": schema.Table(WheelSpec, {
        "hub_radius": Field("mm", gt=0, le=MM, aliases=("R_H",)),
        "rim_radius": Field("mm", gt=0, le=MM, aliases=("R_R",)),
        "width": Field("mm", gt=MIN_SECTION, le=MM, aliases=("B",)),
        "n_spokes": Field(ge=1, le=1000, aliases=("N_SPK",)),
        "hub_body_radius": Field("mm", gt=0, le=MM),
        "rim_body_radius": Field("mm", gt=0, le=MM),
        "min_clearance": Field("mm", ge=0, le=1000),
    }),
    "spoke": schema.Table(SpokeSpec, {
        "phi": Field("degrees", ge=-360, le=360, aliases=("PHI",)),
        "length_fraction": Field(ge=-1e3, le=1e3, aliases=("L_R",)),  # (0, 1): validate()
        "offset": Field("mm", ge=-MM, le=MM, aliases=("M_V",)),
        "slope_rim": Field(**_SLOPE, aliases=("SLP_R",)),  # type: ignore[arg-type]
        "slope_hub": Field(**_SLOPE, aliases=("SLP_H",)),  # type: ignore[arg-type]
        "extra_fraction": Field(gt=0, lt=0.5, aliases=("S_R",)),
        "tangent_scale": Field(gt=1e-3, le=100),  # 5e-324: non-finite spline tangents
        "via": Field("mm", ge=-MM, le=MM),
    }, skip=("heights",)),
    "spoke.heights": schema.Table(Heights, {
        "rim": Field(**_HEIGHT, aliases=("H_RIM",)),  # type: ignore[arg-type]
        "rim_mid": Field(**_HEIGHT, aliases=("H_R_M",)),  # type: ignore[arg-type]
        "mid": Field(**_HEIGHT, aliases=("H_MID",)),  # type: ignore[arg-type]
        "hub_mid": Field(**_HEIGHT, aliases=("H_H_M",)),  # type: ignore[arg-type]
        "hub": Field(**_HEIGHT, aliases=("H_HUB",)),  # type: ignore[arg-type]
    }, skip=("ties",)),
    "joints": schema.Table(JointSpec, {
        "hub": Field(aliases=("HUB_J",), codes=((0, "fixed"), (1, "revolute"))),
        "rim": Field(aliases=("RIM_J",), codes=((0, "fixed"), (1, "revolute"))),
        "pin_radius": Field("mm", ge=0, le=MM, aliases=("RJ",)),
        "wedge_gap": Field("section heights", ge=-1, le=10),
    }),
    "load": schema.Table(LoadSpec, {
        "type": Field(aliases=("OB_V",), codes=((1, "force"), (0, "displacement"))),
        "value": Field("N or mm", ge=-1e9, le=1e9, aliases=("FRC",)),
        "direction": Field("degrees", ge=-360, le=360),
        "angles": Field(ge=1, le=1000),
        # the criteria divide the results (S/S_D, K/K_D): 5e-324 made the optimizer's cost inf
        "design_stress": Field("MPa", gt=MIN_CRITERION, le=1e6, aliases=("S_D",)),
        "target_stiffness": Field("N/mm", gt=MIN_CRITERION, le=1e9, aliases=("K_D",)),
        "max_load": Field("N or mm", ge=-1e9, le=1e9),
        "travel": Field("mm", gt=0, le=MM),
    }),
    "mesh": schema.Table(MeshSpec, {
        "elements": Field(ge=2, le=100_000, aliases=("N_EL",)),
    }),
    "solver": schema.Table(SolverSpec, {
        "steps": Field(ge=1, le=100_000),
        "max_iterations": Field(ge=1, le=100_000),
        "tolerance": Field(gt=0, lt=1e-2),
        "max_cuts": Field(ge=0, le=60),
    }),
    "material": schema.Table(Material, {
        "name": Field(),
        "E": Field("MPa", gt=MIN_MODULUS, le=2e6, aliases=("E", "EX", "MAT_E")),
        "nu": Field(gt=-1, lt=0.5, aliases=("NU", "PRXY", "MAT_V")),
        "density": Field("kg/m³", gt=0, le=1e5),
        "yield_strength": Field(**_STRESS),  # type: ignore[arg-type]
        "fatigue_strength": Field(**_STRESS),  # type: ignore[arg-type]
        "ultimate_strength": Field(**_STRESS),  # type: ignore[arg-type]
    }, only=True),
    "tread": schema.Table(TreadSpec, {
        "material": Field(),
        "outer_radius": Field("mm", gt=0, le=MM),
        "thickness": Field("mm", gt=0, le=MM),
        "width": Field("mm", gt=0, le=MM),
        "count": Field(ge=1, le=1000),
        "cord_diameter": Field("mm", gt=0, le=MM),
        "radial_stiffness": Field("N/mm", gt=0, le=1e9),
    }),
    "": schema.Table(Design, {"name": Field(), "description": Field()}, only=True),
}
_SPEC_TABLES = ("wheel", "spoke", "joints", "load", "mesh", "solver")
_HEIGHTS = _TABLES["spoke.heights"]
_MATERIAL = _TABLES["material"]
_TREAD = _TABLES["tread"]
STYLE = schema.Style(noun="field", hint="See docs/design-files.md for the fields.")

# thesis names → canonical dotted fields (from the tables above)
ALIASES: dict[str, str] = {a: f for prefix, t in _TABLES.items() for a, f in
                           t.aliases(prefix).items()}
_FIELDS = frozenset(f"{p}.{k}" if p else k for p, t in _TABLES.items() for k in t.keys)
_KNOWN: tuple[str, ...] = (*sorted(_FIELDS), *ALIASES)


@lru_cache(maxsize=512)
def _canonical(key: str) -> str:
    """The canonical dotted name of a key: a thesis name (any case, as the last part of the
    key, anywhere in the file) becomes its field."""
    return ALIASES.get(key.rsplit(".", 1)[-1].upper(), key)


def _split(canon: str) -> tuple[str, str]:
    """(table prefix, key) of a canonical dotted name; unknown names are errors."""
    prefix, _, key = canon.rpartition(".")
    t = _TABLES.get(prefix)
    if t is None or key not in t.by_key:
        raise schema.unknown(canon, _KNOWN, STYLE, key=canon)
    return prefix, key


def design_from_dict(raw: Mapping[str, Any], base: str | Path | None = None) -> Design:
    """Build a :class:`Design` from a (TOML-shaped) mapping; aliases accepted anywhere.
    ``base``: the folder a requirements file named in ``[optimize] requirements`` is read
    from (the design file's folder; None: the working folder)."""
    raw = dict(raw)
    opt_raw = raw.pop("optimize", None)
    req_raw = raw.pop("requirements", None)
    reqs = None if req_raw is None else requirements_from_dict(req_raw,
                                                             source="the design's [requirements]")
    groups: dict[str, dict[str, Any]] = {p: {} for p in _TABLES}
    seen: dict[str, str] = {}
    for key, value in schema.flatten(raw).items():
        canon = _canonical(key)
        if key.startswith("tread.") and not canon.startswith("tread."):  # E, NU: the springs'
            raise schema.unknown(key, [f"tread.{k}" for k in _TREAD.keys], STYLE)
        if canon in seen:
            raise InputError(f"given twice (as {seen[canon]} and {key})", canon)
        seen[canon] = key
        prefix, k = _split(canon)
        groups[prefix][k] = value

    def read(prefix: str) -> dict[str, Any]:
        return _TABLES[prefix].read(schema.Reader(groups[prefix], prefix, STYLE))

    if groups["spoke"].get("via"):  # interior keypoints replace the dominating point
        groups["spoke"].setdefault("offset", 0.0)
        groups["spoke"].setdefault("length_fraction", 0.5)
    specs = {p: _TABLES[p].cls(**read(p)) for p in _SPEC_TABLES if p != "spoke"}
    spoke = SpokeSpec(heights=_heights(groups["spoke.heights"]), **read("spoke"))
    tread = _tread(groups["tread"]) if groups["tread"] or isinstance(raw.get("tread"), Mapping) \
        else None
    return Design(spoke=spoke, material=_material(groups["material"]), **specs,
                  **read(""), optimize=None if opt_raw is None else read_optimize(opt_raw, base),
                  tread=tread, requirements=reqs)


def _material(values: Mapping[str, Any], base: Material | None = None) -> Material:
    """The material: by library name (its values overridden by the others given), by E and
    nu, or ``base`` with the values given changed."""
    kw = _MATERIAL.read(schema.Reader(values, "material", STYLE), partial=True)
    name = kw.pop("name", None)
    if name is not None:
        base = get_material(name)
    elif base is None:
        if "E" not in kw:
            raise InputError("give a material name (e.g. name = \"delrin-100\") or E and nu",
                             "material")
        return Material(name="custom", **kw)
    return replace(base, **kw) if kw else base


def _tread(values: Mapping[str, Any], base: TreadSpec | None = None) -> TreadSpec:
    """The ``[tread]`` from its values (``radial_stiffness`` without a ``shape`` means
    ``linear``), or ``base`` with the values given changed (a new ``shape`` keeps only the
    fields of ``base`` that it uses)."""
    kw = _TREAD.read(schema.Reader(values, "tread", STYLE), partial=True)
    if "shape" not in kw and "radial_stiffness" in kw and (base is None or
                                                             base.shape == "linear"):
        kw["shape"] = "linear"
    if base is not None and kw.get("shape", base.shape) != base.shape:
        keep = (*tread_fields.NEEDS[kw["shape"]], *tread_fields.OPTIONAL)
        base = TreadSpec(**{f: getattr(base, f) for f in keep})
    return replace(base, **kw) if base is not None else TreadSpec(**kw)


def _validate_tread(d: Design) -> None:
    """The ``[tread]``'s ranges, the fields its shape needs, its material, and the tread
    outside the rim body (:func:`inwheel.tread.check_spec`)."""
    if d.tread is not None:
        _TREAD.check(d.tread, "tread")
        tread_fields.check_spec(d.tread, d.wheel.rim_body)


_HEIGHT_ALIAS = {a: f.rsplit(".", 1)[1] for a, f in ALIASES.items()
                 if f.startswith("spoke.heights.")}


def _heights(values: Mapping[str, Any]) -> Heights:
    """Heights from station values: numbers (mm), None (a middle station: linear) or the name
    of another station to tie to ("rim", "H_RIM", ...)."""
    vals: dict[str, float | None] = {}
    ties: dict[str, str] = {}
    for st in HEIGHT_STATIONS:
        v = values.get(st)
        key = f"spoke.heights.{st}"
        if isinstance(v, str):
            src = _HEIGHT_ALIAS.get(v.upper(), v.lower())
            if src not in HEIGHT_STATIONS or src == st:
                raise InputError(f"a tie must name another station "
                                 f"({', '.join(HEIGHT_STATIONS)}), got {v!r}", key)
            ties[st] = src
            vals[st] = None
        else:
            vals[st] = None if v is None else _HEIGHTS.by_key[st].convert(v, key)
    for st, src in ties.items():
        if src in ties:
            raise InputError(f"tie chains are not allowed ({st} → {src} → {ties[src]}); tie to "
                             "the final station", f"spoke.heights.{st}")
        if vals[src] is None:
            raise InputError(f"tied to {src}, which has no value", f"spoke.heights.{st}")
        vals[st] = vals[src]
    for st in ("rim", "mid", "hub"):
        if vals[st] is None:
            raise InputError("required (a height in mm, or the name of a station to tie to)",
                             f"spoke.heights.{st}")
    return Heights(rim=cast(float, vals["rim"]), mid=cast(float, vals["mid"]),
                   hub=cast(float, vals["hub"]), rim_mid=vals["rim_mid"],
                   hub_mid=vals["hub_mid"], ties=tuple(sorted(ties.items())))


def validate(d: Design) -> None:
    """The ranges and choices of every field (the schema tables above), then the checks
    across fields; geometry is checked by :func:`inwheel.geometry.build_wheel`."""
    w, s, j, ld = d.wheel, d.spoke, d.joints, d.load
    for prefix in _SPEC_TABLES:
        _TABLES[prefix].check(getattr(d, prefix), prefix)
    _HEIGHTS.check(s.heights, "spoke.heights")
    _MATERIAL.check(d.material, "material")
    if w.rim_radius <= w.hub_radius:
        raise InputError(f"rim radius {w.rim_radius} must exceed hub radius {w.hub_radius}",
                         "wheel.rim_radius")
    if w.rim_body_radius is not None and w.rim_body_radius <= w.hub_body:
        raise InputError(f"must exceed the hub body radius {w.hub_body} mm, got "
                         f"{w.rim_body_radius}", "wheel.rim_body_radius")
    if not (0.0 < s.length_fraction < 1.0) and not s.via:
        raise InputError(f"must be between 0 and 1 (exclusive), got {s.length_fraction}",
                         "spoke.length_fraction")
    if not (j.pin_radius > 0) and "revolute" in (j.hub, j.rim):
        raise InputError(f"must be > 0 mm for revolute joints, got {j.pin_radius}",
                         "joints.pin_radius")
    if ld.type == "force" and not abs(ld.value) >= MIN_LOAD:
        raise InputError(f"a zero load gives no stiffness; give a non-zero value (at least "
                         f"{MIN_LOAD:g} N in size), got {ld.value}", "load.value")
    if ld.type == "displacement" and not (MIN_LOAD <= abs(ld.value) < w.rim_radius):
        raise InputError(f"a displacement load must be non-zero (at least {MIN_LOAD:g} mm in "
                         f"size) and smaller than the rim radius {w.rim_radius} mm, got "
                         f"{ld.value}", "load.value")
    _validate_tread(d)


def load_design(path: str | Path) -> Design:
    """Read a design TOML file. Missing file, bad TOML, bad field → :class:`InputError`.

    >>> d = load_design("examples/handtruck_fixed.toml")
    >>> d.name, d.wheel.n_spokes, d.spoke.heights.resolved()
    ('handtruck_fixed', 7, (2.8, 2.3, 1.8, 2.3, 2.8))
    >>> d.with_changes(M_V=50, H_RIM=3.0).spoke.heights.hub   # thesis names; H_HUB tied to H_RIM
    3.0
    """
    p = Path(path)
    raw = schema.read_toml_file(p, "design file")
    d = design_from_dict(raw, p.parent)
    if "name" not in raw:
        d = replace(d, name=p.stem)
    return d


def _table_dict(obj: Any, prefix: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for e in _TABLES[prefix].entries:
        v = getattr(obj, e.attr)
        if v is None or v == ():
            continue
        out[e.key] = [list(p) for p in v] if e.attr == "via" else v
    return out


def design_to_dict(d: Design) -> dict[str, Any]:
    """The canonical TOML-shaped mapping of a design (round-trips through
    :func:`design_from_dict`)."""
    out: dict[str, Any] = {"name": d.name}
    if d.description:
        out["description"] = d.description
    for prefix in _SPEC_TABLES:
        out[prefix] = _table_dict(getattr(d, prefix), prefix)
    h = d.spoke.heights
    ties = dict(h.ties)
    out["spoke"]["heights"] = {st: ties.get(st, getattr(h, st)) for st in HEIGHT_STATIONS
                               if getattr(h, st) is not None}
    keys = [e.attr for e in _MATERIAL.entries if e.attr != "name"]
    lib_mat = None
    try:
        lib_mat = get_material(d.material.name)
    except InputError:
        pass
    if lib_mat is not None:
        mat: dict[str, Any] = {"name": d.material.name}
        mat.update({k: getattr(d.material, k) for k in sorted(keys)
                    if getattr(d.material, k) != getattr(lib_mat, k)})
    else:
        mat = {k: getattr(d.material, k) for k in sorted(keys)
               if getattr(d.material, k) is not None}
    out["material"] = mat
    if d.tread is not None:
        out["tread"] = _table_dict(d.tread, "tread")
    if d.optimize is not None:
        out["optimize"] = optimize_to_dict(d.optimize)
    if d.requirements is not None:
        out["requirements"] = requirements_to_dict(d.requirements)
    return out


def dumps_design(d: Design) -> str:
    """The design as TOML text."""
    return tomli_w.dumps(design_to_dict(d))


def save_design(d: Design, path: str | Path) -> None:
    """Write a design file (canonical field names), atomically (never a half-written file;
    a bad path is an :class:`InputError` naming ``path``)."""
    atomic_write_text(path, dumps_design(d), "path")


# ------------------------------------------------------------------------------------------
# changes on typed values (the optimizer's hot path: no round trip through the file form)
def apply_changes(d: Design, changes: Mapping[str, Any]) -> Design:
    """A copy of ``d`` with dotted-field changes (thesis names accepted), each converted and
    range-checked like a file value; heights keep their ties; the result is validated."""
    groups: dict[str, dict[str, Any]] = {}
    for key, value in changes.items():
        canon = _canonical(key)
        if canon == "spoke.heights":
            if isinstance(value, Heights):
                groups.setdefault("spoke", {})["heights"] = value
                continue
            if isinstance(value, Mapping):
                for k, v in value.items():
                    prefix, st = _split(_canonical(f"spoke.heights.{k}"))
                    if prefix != "spoke.heights":
                        raise schema.unknown(f"spoke.heights.{k}", HEIGHT_STATIONS, STYLE)
                    groups.setdefault(prefix, {})[st] = v
                continue
            raise InputError(f"must be a Heights or a mapping of station changes, got "
                             f"{value!r}", canon)
        if canon == "optimize":
            groups.setdefault("", {})[canon] = value if value is None or \
                isinstance(value, OptimizeSpec) else read_optimize(value)
            continue
        if canon == "requirements":
            groups.setdefault("", {})[canon] = value if value is None or \
                isinstance(value, Requirements) else requirements_from_dict(value)
            continue
        if canon == "material" and isinstance(value, Material):
            groups.setdefault("", {})[canon] = value
            continue
        if canon == "tread" and (value is None or isinstance(value, TreadSpec | Mapping)):
            groups.setdefault("", {})[canon] = value if not isinstance(value, Mapping) \
                else _tread(value)
            continue
        prefix, k = _split(canon)
        groups.setdefault(prefix, {})[k] = value
    new: dict[str, Any] = {}
    for prefix, ch in groups.items():
        if prefix in _SPEC_TABLES:
            t = _TABLES[prefix]
            kw = {"heights": ch.pop("heights")} if "heights" in ch else {}
            for k, v in ch.items():
                e = t.by_key[k]
                kw[e.attr] = e.convert(v, f"{prefix}.{k}")
            new[prefix] = replace(getattr(d, prefix), **kw)
        elif prefix == "":
            for k, v in ch.items():
                new[k] = v if k in ("optimize", "material", "tread", "requirements") else \
                    _TABLES[""].by_key[k].convert(v, k)
    if "spoke.heights" in groups:
        spoke = new.get("spoke", d.spoke)
        h = spoke.heights
        tied = dict(h.ties)
        stations = {st: tied.get(st, getattr(h, st)) for st in HEIGHT_STATIONS}
        stations.update(groups["spoke.heights"])
        new["spoke"] = replace(spoke, heights=_heights(stations))
    if "material" in groups:
        new["material"] = _material(groups["material"], base=d.material)
    if "tread" in groups:
        new["tread"] = _tread(groups["tread"], base=new.get("tread", d.tread))
    return replace(d, **new)


def _with_table(d: Design, prefix: str, fields: Mapping[str, Any]) -> Design:
    """``apply_changes`` for the fields of one table (keyword = field name or thesis name)."""
    changes: dict[str, Any] = {}
    for k, v in fields.items():
        canon = _canonical(f"{prefix}.{k}")
        if not (canon.startswith(prefix + ".") and canon in _FIELDS) and \
                not (prefix == "spoke" and canon == "spoke.heights"):
            known = [*_TABLES[prefix].keys, *(["heights"] if prefix == "spoke" else []),
                     *(a for a, f in ALIASES.items() if f.startswith(prefix + "."))]
            raise schema.unknown(f"{prefix}.{k}", known, STYLE, key=k)
        changes[canon] = v
    return apply_changes(d, changes)
