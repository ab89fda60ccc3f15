"""The typed, validated :class:`Design` and its TOML file format.

A design file has the tables ``[wheel]``, ``[spoke]`` (with ``[spoke.heights]``), ``[joints]``,
``[material]``, ``[load]``, ``[mesh]`` and ``[solver]``; every field has a readable name and
the thesis's capital name is accepted as an alias (``R_H`` for ``wheel.hub_radius``, ``M_V``
for ``spoke.offset``, ...), anywhere in the file. ``[optimize]`` is kept as given for the
optimizer, which validates it. See ``docs/design-files.md`` for every field.

Units: mm, N, MPa; angles in degrees in the file, radians inside (``*_rad`` properties).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Literal, cast

import tomli_w

from inwheel.errors import InputError
from inwheel.materials import Material, get_material

JointType = Literal["fixed", "revolute"]
ClampMode = Literal["keypoint", "embedded"]
HubRotation = Literal["locked", "free"]
LoadType = Literal["force", "displacement"]

RELAXED = 360.0  # an end slope of 360 degrees means a relaxed (natural, zero-curvature) end

HEIGHT_STATIONS = ("rim", "rim_mid", "mid", "hub_mid", "hub")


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
    """Section heights (in-plane thickness, mm) at the five stations of SPEC §2. A middle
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
    """The spring shape (SPEC §2). Angles in degrees; slope 360 = relaxed end.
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
    its keypoint (``keypoint``) or where it leaves the body's material (``embedded``)."""

    hub: JointType = "fixed"
    rim: JointType = "fixed"
    pin_radius: float = 5.0
    clamp: ClampMode = "embedded"


@dataclass(frozen=True)
class LoadSpec:
    """The hub load. ``type``: ``force`` (value N) or ``displacement`` (value mm) along
    ``direction`` (degrees from +x; -90 = downward). ``angles``: number of wheel angles across
    half a spring pitch (0 … 180/N_SPK degrees). ``hub_rotation``: ``locked`` (the thesis's
    ANSYS model) or ``free`` (a non-powered wheel on a bearing). ``design_stress`` (S_D, MPa)
    and ``target_stiffness`` (K_D, N/mm) are the design criteria; ``max_load`` (N) the
    overload used for the force–travel curve (default 2 × value for force loads);
    ``travel`` (mm) the wheel travel the design must allow at the maximum load (a design
    criterion, e.g. 15 mm for SPEC §8.1; checked by the report)."""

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
    includes Timoshenko shear deformation (shear coefficient 5/6, rectangular section)."""

    elements: int = 50
    shear: bool = True


@dataclass(frozen=True)
class SolverSpec:
    """Newton–Raphson controls: ``steps`` initial load increments, ``max_iterations`` per
    increment, ``tolerance`` on the relative residual, ``max_cuts`` step halvings allowed."""

    steps: int = 1
    max_iterations: int = 30
    tolerance: float = 1e-9
    max_cuts: int = 12


@dataclass(frozen=True)
class Design:
    """One wheel design, validated. Construct from a file with :func:`load_design`."""

    wheel: WheelSpec
    spoke: SpokeSpec
    material: Material
    joints: JointSpec = field(default_factory=JointSpec)
    load: LoadSpec = field(default_factory=LoadSpec)
    mesh: MeshSpec = field(default_factory=MeshSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    name: str = "design"
    description: str = ""
    optimize: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        validate(self)

    def with_changes(self, **changes: Any) -> Design:
        """A copy with dotted-field changes, e.g. ``with_changes(**{"spoke.offset": 50})``.
        Height stations are ``spoke.heights.<station>`` and follow ties."""
        return apply_changes(self, changes)


# ------------------------------------------------------------------------------------------
# thesis names → canonical dotted fields
ALIASES: dict[str, str] = {
    "R_H": "wheel.hub_radius",
    "R_R": "wheel.rim_radius",
    "B": "wheel.width",
    "N_SPK": "wheel.n_spokes",
    "PHI": "spoke.phi",
    "L_R": "spoke.length_fraction",
    "M_V": "spoke.offset",
    "SLP_R": "spoke.slope_rim",
    "SLP_H": "spoke.slope_hub",
    "S_R": "spoke.extra_fraction",
    "H_RIM": "spoke.heights.rim",
    "H_R_M": "spoke.heights.rim_mid",
    "H_MID": "spoke.heights.mid",
    "H_H_M": "spoke.heights.hub_mid",
    "H_HUB": "spoke.heights.hub",
    "RJ": "joints.pin_radius",
    "HUB_J": "joints.hub",
    "RIM_J": "joints.rim",
    "N_EL": "mesh.elements",
    "OB_V": "load.type",
    "FRC": "load.value",
    "S_D": "load.design_stress",
    "K_D": "load.target_stiffness",
    "E": "material.E",
    "EX": "material.E",
    "NU": "material.nu",
    "PRXY": "material.nu",
}
_HEIGHT_ALIAS = {"H_RIM": "rim", "H_R_M": "rim_mid", "H_MID": "mid", "H_H_M": "hub_mid",
                 "H_HUB": "hub"}

_TABLES: dict[str, type] = {
    "wheel": WheelSpec,
    "spoke": SpokeSpec,
    "joints": JointSpec,
    "load": LoadSpec,
    "mesh": MeshSpec,
    "solver": SolverSpec,
}
_MATERIAL_KEYS = {"name", "E", "nu", "density", "yield_strength", "fatigue_strength",
                  "ultimate_strength"}
_TOP_KEYS = {"name", "description"}


def _known_fields() -> list[str]:
    out = [f"{t}.{f.name}" for t, cls in _TABLES.items() for f in fields(cls)
           if f.name != "heights"]
    out += [f"spoke.heights.{s}" for s in HEIGHT_STATIONS]
    out += [f"material.{k}" for k in _MATERIAL_KEYS]
    return [k for k in out if k != "spoke.heights"] + sorted(_TOP_KEYS)


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping) and not (prefix == "" and k == "optimize"):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _canonical(key: str) -> str:
    last = key.rsplit(".", 1)[-1]
    up = last.upper()
    if up in ALIASES and not (last in ("E", "nu") and key.startswith("material.")):
        if last == "B" and key.startswith("spoke."):
            return key
        return ALIASES[up]
    return key


def _unknown(key: str) -> InputError:
    known = _known_fields() + list(ALIASES)
    close = difflib.get_close_matches(key, known, n=3, cutoff=0.6)
    if not close:
        close = difflib.get_close_matches(key.rsplit(".", 1)[-1], known, n=3, cutoff=0.6)
    hint = f" Did you mean {' or '.join(close)}?" if close else ""
    return InputError(f"unknown field.{hint} See docs/design-files.md for the fields.", key)


def design_from_dict(raw: Mapping[str, Any]) -> Design:
    """Build a :class:`Design` from a (TOML-shaped) mapping; aliases accepted."""
    raw = dict(raw)
    optimize = raw.pop("optimize", None)
    flat: dict[str, Any] = {}
    height_ties: dict[str, str] = {}
    for key, value in _flatten(raw).items():
        canon = _canonical(key)
        if canon in flat:
            raise InputError(f"given twice (as {key} and another alias)", canon)
        flat[canon] = value

    # joint codes and OB_V numeric forms (thesis files use 0/1)
    for jk in ("joints.hub", "joints.rim"):
        if jk in flat and isinstance(flat[jk], int | float) and not isinstance(flat[jk], bool):
            code = int(flat[jk])
            if code not in (0, 1):
                raise InputError(f"joint code must be 0 (fixed) or 1 (revolute), got {code}",
                                 jk)
            flat[jk] = "revolute" if code == 1 else "fixed"
    if "load.type" in flat and isinstance(flat["load.type"], int | float) and \
            not isinstance(flat["load.type"], bool):
        code = int(flat["load.type"])
        if code not in (0, 1):
            raise InputError(f"OB_V must be 1 (force) or 0 (displacement), got {code}",
                             "load.type")
        flat["load.type"] = "force" if code == 1 else "displacement"

    tables: dict[str, dict[str, Any]] = {t: {} for t in _TABLES}
    heights: dict[str, Any] = {}
    material: dict[str, Any] = {}
    top: dict[str, Any] = {}
    for key, value in flat.items():
        parts = key.split(".")
        if len(parts) == 1 and key in _TOP_KEYS:
            top[key] = value
        elif parts[0] == "spoke" and len(parts) == 3 and parts[1] == "heights":
            if parts[2] not in HEIGHT_STATIONS:
                raise _unknown(key)
            heights[parts[2]] = value
        elif parts[0] == "material" and len(parts) == 2 and parts[1] in _MATERIAL_KEYS:
            material[parts[1]] = value
        elif len(parts) == 2 and parts[0] in _TABLES and parts[1] != "heights" and \
                parts[1] in {f.name for f in fields(_TABLES[parts[0]])}:
            tables[parts[0]][parts[1]] = value
        else:
            raise _unknown(key)

    # heights: numbers, or a tie to another station ("rim", "H_RIM", ...)
    values: dict[str, float | None] = {}
    for st in HEIGHT_STATIONS:
        v = heights.get(st)
        if isinstance(v, str):
            src = _HEIGHT_ALIAS.get(v.upper(), v.lower())
            if src not in HEIGHT_STATIONS or src == st:
                raise InputError(
                    f"a tie must name another station ({', '.join(HEIGHT_STATIONS)}), got {v!r}",
                    f"spoke.heights.{st}")
            height_ties[st] = src
            values[st] = None
        else:
            values[st] = None if v is None else _num(v, f"spoke.heights.{st}")
    for st, src in height_ties.items():
        if src in height_ties:
            raise InputError(f"tie chains are not allowed ({st} → {src} → "
                             f"{height_ties[src]}); tie to the final station",
                             f"spoke.heights.{st}")
        if values[src] is None:
            raise InputError(f"tied to {src}, which has no value", f"spoke.heights.{st}")
        values[st] = values[src]
    for st in ("rim", "mid", "hub"):
        if values[st] is None:
            raise InputError("required (a height in mm, or the name of a station to tie to)",
                             f"spoke.heights.{st}")
    hts = Heights(rim=cast(float, values["rim"]), mid=cast(float, values["mid"]),
                  hub=cast(float, values["hub"]), rim_mid=values["rim_mid"],
                  hub_mid=values["hub_mid"], ties=tuple(sorted(height_ties.items())))

    # material: by name (optionally overriding values) or by E, nu
    if "name" in material:
        base = get_material(str(material["name"]))
        over: dict[str, Any] = {k: _num(v, f"material.{k}") for k, v in material.items()
                                if k != "name"}
        mat = dataclasses.replace(base, **over) if over else base
    elif "E" in material:
        vals: dict[str, Any] = {k: _num(v, f"material.{k}") for k, v in material.items()}
        mat = Material(name="custom", **vals)
    else:
        raise InputError("give a material name (e.g. name = \"delrin-100\") or E and nu",
                         "material")

    def build(table: str, **extra: Any) -> Any:
        cls = _TABLES[table]
        kwargs = dict(tables[table], **extra)
        for f in fields(cls):
            if f.name in kwargs and f.name != "heights":
                kwargs[f.name] = _coerce(kwargs[f.name], f, f"{table}.{f.name}")
        missing = [f.name for f in fields(cls) if f.name not in kwargs
                   and f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING]
        if missing:
            raise InputError("required", f"{table}.{missing[0]}")
        return cls(**kwargs)

    if "via" in tables["spoke"]:
        try:
            tables["spoke"]["via"] = tuple((float(p[0]), float(p[1]))
                                           for p in tables["spoke"]["via"])
        except (TypeError, ValueError, IndexError):
            raise InputError("a list of [x, y] points in mm", "spoke.via") from None
    for k in ("offset", "length_fraction"):
        if tables["spoke"].get("via") and k not in tables["spoke"]:
            tables["spoke"][k] = 0.0 if k == "offset" else 0.5
    return Design(
        wheel=build("wheel"),
        spoke=build("spoke", heights=hts),
        material=mat,
        joints=build("joints"),
        load=build("load"),
        mesh=build("mesh"),
        solver=build("solver"),
        name=str(top.get("name", "design")),
        description=str(top.get("description", "")),
        optimize=optimize,
    )


def _num(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"must be a number, got {value!r}", key)
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"must be finite, got {value!r}", key)
    return v


def _coerce(value: Any, f: dataclasses.Field[Any], key: str) -> Any:
    typ = str(f.type)
    if typ.startswith("Literal") or typ in ("JointType", "ClampMode", "HubRotation",
                                             "LoadType"):
        allowed = {"JointType": ("fixed", "revolute"), "ClampMode": ("keypoint", "embedded"),
                   "HubRotation": ("locked", "free"),
                   "LoadType": ("force", "displacement")}[typ]
        if not isinstance(value, str) or value.lower() not in allowed:
            raise InputError(f"must be one of {', '.join(allowed)}; got {value!r}", key)
        return value.lower()
    if typ == "int":
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                float(value) != int(value):
            raise InputError(f"must be a whole number, got {value!r}", key)
        return int(value)
    if typ == "bool":
        if not isinstance(value, bool):
            raise InputError(f"must be true or false, got {value!r}", key)
        return value
    if typ in ("float", "float | None"):
        return _num(value, key)
    if typ == "str":
        return str(value)
    return value


def validate(d: Design) -> None:
    """Field-level checks with messages naming the field; geometry is checked by
    :func:`inwheel.geometry.build_wheel`."""
    w, s, j, ld, m, sv = d.wheel, d.spoke, d.joints, d.load, d.mesh, d.solver

    def pos(v: float, key: str, unit: str = "mm") -> None:
        if not (v > 0):
            raise InputError(f"must be > 0 {unit}, got {v}", key)

    pos(w.hub_radius, "wheel.hub_radius")
    pos(w.rim_radius, "wheel.rim_radius")
    pos(w.width, "wheel.width")
    if w.rim_radius <= w.hub_radius:
        raise InputError(f"rim radius {w.rim_radius} must exceed hub radius {w.hub_radius}",
                         "wheel.rim_radius")
    if w.n_spokes < 1:
        raise InputError(f"must be at least 1, got {w.n_spokes}", "wheel.n_spokes")
    if w.hub_body_radius is not None:
        pos(w.hub_body_radius, "wheel.hub_body_radius")
    if w.rim_body_radius is not None and w.rim_body_radius <= w.hub_body:
        raise InputError("must exceed the hub body radius", "wheel.rim_body_radius")
    if w.min_clearance < 0:
        raise InputError(f"must be >= 0 mm, got {w.min_clearance}", "wheel.min_clearance")
    if not (0.0 < s.length_fraction < 1.0) and not s.via:
        raise InputError(f"must be between 0 and 1 (exclusive), got {s.length_fraction}",
                         "spoke.length_fraction")
    if not (0.0 < s.extra_fraction < 0.5):
        raise InputError(f"must be between 0 and 0.5, got {s.extra_fraction}",
                         "spoke.extra_fraction")
    if not (s.tangent_scale > 0):
        raise InputError(f"must be > 0, got {s.tangent_scale}", "spoke.tangent_scale")
    for key, slope in (("spoke.slope_rim", s.slope_rim), ("spoke.slope_hub", s.slope_hub)):
        if not (-360.0 < slope <= 360.0):
            raise InputError(f"must be in (-360, 360] degrees (360 = relaxed end), got {slope}",
                             key)
    for st, v in zip(HEIGHT_STATIONS, s.heights.resolved(), strict=True):
        if not (v > 0):
            raise InputError(f"a section height must be > 0 mm, got {v}",
                             f"spoke.heights.{st}")
    if not (j.pin_radius > 0) and "revolute" in (j.hub, j.rim):
        raise InputError(f"must be > 0 mm for revolute joints, got {j.pin_radius}",
                         "joints.pin_radius")
    if ld.type == "force" and ld.value == 0:
        raise InputError("a zero load gives no stiffness; give a non-zero value", "load.value")
    if ld.type == "displacement" and not (ld.value != 0 and abs(ld.value) < w.rim_radius):
        raise InputError("a displacement load must be non-zero and smaller than the rim radius",
                         "load.value")
    if ld.angles < 1:
        raise InputError(f"must be at least 1, got {ld.angles}", "load.angles")
    if ld.design_stress is not None:
        pos(ld.design_stress, "load.design_stress", "MPa")
    if ld.target_stiffness is not None:
        pos(ld.target_stiffness, "load.target_stiffness", "N/mm")
    if ld.travel is not None:
        pos(ld.travel, "load.travel")
    if m.elements < 2:
        raise InputError(f"must be at least 2, got {m.elements}", "mesh.elements")
    if sv.steps < 1 or sv.max_iterations < 1 or sv.max_cuts < 0:
        raise InputError("steps and max_iterations must be >= 1, max_cuts >= 0", "solver")
    if not (0 < sv.tolerance < 1e-2):
        raise InputError(f"must be in (0, 1e-2), got {sv.tolerance}", "solver.tolerance")


def load_design(path: str | Path) -> Design:
    """Read a design TOML file. Missing file, bad TOML, bad field → :class:`InputError`."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"no such design file: {p}")
    try:
        raw = tomllib.loads(p.read_text("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"{p}: not a text (UTF-8) file") from None
    d = design_from_dict(raw)
    if "name" not in raw:
        d = replace(d, name=p.stem)
    return d


def design_to_dict(d: Design) -> dict[str, Any]:
    """The canonical TOML-shaped mapping of a design (round-trips through
    :func:`design_from_dict`)."""
    out: dict[str, Any] = {"name": d.name}
    if d.description:
        out["description"] = d.description

    def table(obj: Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
        return {f.name: getattr(obj, f.name) for f in fields(obj)
                if f.name not in skip and getattr(obj, f.name) is not None
                and getattr(obj, f.name) != ()}

    out["wheel"] = table(d.wheel)
    spoke = table(d.spoke, skip=("heights", "via"))
    if d.spoke.via:
        spoke["via"] = [list(p) for p in d.spoke.via]
    h = d.spoke.heights
    ties = dict(h.ties)
    spoke["heights"] = {st: ties.get(st, getattr(h, st)) for st in HEIGHT_STATIONS
                        if getattr(h, st) is not None}
    out["spoke"] = spoke
    out["joints"] = table(d.joints)
    lib_mat = None
    try:
        lib_mat = get_material(d.material.name)
    except InputError:
        pass
    if lib_mat is not None:
        mat: dict[str, Any] = {"name": d.material.name}
        for k in sorted(_MATERIAL_KEYS - {"name"}):
            if getattr(d.material, k) != getattr(lib_mat, k):
                mat[k] = getattr(d.material, k)
    else:
        mat = {k: getattr(d.material, k) for k in sorted(_MATERIAL_KEYS - {"name"})
               if getattr(d.material, k) is not None}
    out["material"] = mat
    out["load"] = table(d.load)
    out["mesh"] = table(d.mesh)
    out["solver"] = table(d.solver)
    if d.optimize is not None:
        out["optimize"] = dict(d.optimize)
    return out


def dumps_design(d: Design) -> str:
    """The design as TOML text."""
    return tomli_w.dumps(design_to_dict(d))


def save_design(d: Design, path: str | Path) -> None:
    """Write a design file (canonical field names)."""
    Path(path).write_text(dumps_design(d), "utf-8")


def apply_changes(d: Design, changes: Mapping[str, Any]) -> Design:
    """A copy of ``d`` with dotted-field changes (aliases accepted); re-validated."""
    raw = design_to_dict(d)
    for key, value in changes.items():
        canon = _canonical(key)
        parts = canon.split(".")
        if parts[:2] == ["spoke", "heights"] and len(parts) == 3:
            hts = raw["spoke"]["heights"]
            hts[parts[2]] = value
            for dst, src in d.spoke.heights.ties:
                if src == parts[2]:
                    hts[dst] = src
            continue
        node = raw
        for p in parts[:-1]:
            if p not in node or not isinstance(node[p], dict):
                raise _unknown(canon)
            node = node[p]
        node[parts[-1]] = value
    return design_from_dict(raw)
