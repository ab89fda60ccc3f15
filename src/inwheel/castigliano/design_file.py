"""Reading a spring (or spring assembly) design file (TOML) into typed objects.

Every mistake raises :class:`~inwheel.errors.InputError` naming the dotted key, the value and
what would be valid; unknown keys are errors (with a suggestion), not silently ignored.
The format is documented in docs/castigliano.md; examples/spring_cantilever.toml and
examples/poc_nonrotating.toml are complete files.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from inwheel import schema
from inwheel.castigliano.assembly import Assembly, BodyEnd, Member
from inwheel.castigliano.model import (
    MIN_SHEAR_COEFFICIENT,
    EnergyTerms,
    PointLoad,
    SectionLaw,
    SpringDef,
    Support,
)
from inwheel.castigliano.shaping import (
    DesignVariable,
    StiffnessTargets,
    UniformStressSettings,
)
from inwheel.design import MIN_MODULUS, MIN_SECTION
from inwheel.errors import InputError
from inwheel.materials import Material, get_material
from inwheel.schema import Field


@dataclass(frozen=True)
class OptimizeSettings:
    """The file's [optimize] tables (each None when absent)."""

    uniform_stress: UniformStressSettings | None = None
    stiffness: StiffnessTargets | None = None
    variables: tuple[DesignVariable, ...] = ()


@dataclass(frozen=True)
class SpringFile:
    """A parsed design file: exactly one of ``spring`` / ``assembly`` is set."""

    name: str
    terms: EnergyTerms
    spring: SpringDef | None
    assembly: Assembly | None
    optimize: OptimizeSettings


STYLE = schema.Style(noun="key", quote=True)


def _reader(data: Any, prefix: str) -> schema.Reader:
    return schema.Reader(data, prefix, STYLE)


def _numbers(v: Any, field: str, n: int | None = None) -> tuple[float, ...]:
    if n is not None and not (isinstance(v, list) and len(v) == n):
        raise InputError(f"must be a list of {n} numbers, got {v!r}", field)
    out: tuple[float, ...] = schema.coerce(v, tuple[float, ...], field)
    return out


_TERMS = schema.Table(EnergyTerms, {
    # >= 0.01: 5e-324 gave a NaN compliance (κ of real sections: about 0.1-1)
    "shear_coefficient": Field(ge=MIN_SHEAR_COEFFICIENT, le=1),
    "rel_tol": Field(ge=1e-14, le=1e-2, key="tolerance"),
})
_UNIFORM = schema.Table(UniformStressSettings, {
    "stations": Field(ge=3, le=2001),
    "minimum": Field("mm", gt=MIN_SECTION, le=1e4),
    "maximum": Field("mm", gt=0, le=1e4),
    "target_stress_MPa": Field("MPa", gt=0, le=1e6),
}, skip=("max_iterations", "tolerance"))
_TARGETS = schema.Table(StiffnessTargets, {
    "kx": Field("N/mm", gt=0), "ky": Field("N/mm", gt=0), "krot": Field("N·mm/rad", gt=0),
    "max_stress_MPa": Field("MPa", gt=0, le=1e6),
})
_VARIABLE = schema.Table(DesignVariable)
_MATERIAL = schema.Table(Material, {
    "name": Field(), "E": Field("MPa", gt=MIN_MODULUS, le=2e6), "nu": Field(gt=-1, lt=0.5),
    "density": Field("kg/m³", gt=0, le=1e5), "yield_strength": Field("MPa", gt=0, le=1e6),
}, only=True)


def _reprefix(exc: InputError, prefix: str) -> InputError:
    """The same error with the dotted file prefix in front of its field."""
    msg = str(exc)
    if exc.field and msg.startswith(f"{exc.field}: "):
        msg = msg[len(exc.field) + 2:]
    field = f"{prefix}.{exc.field}" if exc.field else prefix
    return type(exc)(msg, field)


#: a section dimension (thickness or width) is at least 1 µm and at most 10 m: below that
#: the energy integrals (1/(E·b·t³)) overflow long before the value means anything (values
#: <= 0 are the section law's own error)
SECTION_MIN_MM, SECTION_MAX_MM = 1e-3, 1e4


def _section_values(v: Any, field: str) -> tuple[float, ...]:
    out = _numbers(v, field) if isinstance(v, list) else (schema.coerce(v, float, field),)
    for i, x in enumerate(out):
        where = "" if len(out) == 1 else f" (station {i})"
        if 0 < x < SECTION_MIN_MM or x > SECTION_MAX_MM:
            raise InputError(f"a section size must be at least {SECTION_MIN_MM:g} mm (1 µm) and "
                             f"at most {SECTION_MAX_MM:g} mm, got {x!r}{where}", field)
    return out


def _section(v: Any, field: str) -> SectionLaw:
    if isinstance(v, int | float) and not isinstance(v, bool):
        return SectionLaw(_section_values(v, field))
    if isinstance(v, list):
        return SectionLaw(_section_values(v, field))
    if isinstance(v, dict):
        t = _reader(v, field)
        at = _numbers(t.raw("at"), t.name("at")) if t.has("at") else None
        if not t.has("value"):
            raise InputError("needs 'value' (a list, mm) with 'at'", field)
        vals = _section_values(t.raw("value"), t.name("value"))
        t.finish()
        if at is None:
            raise InputError("needs 'at' (arc-length fractions 0..1) with 'value'", field)
        return SectionLaw(vals, at)
    raise InputError(f"must be a number (constant), a list (one per point) or a table "
                     f"{{at = [...], value = [...]}}, got {v!r}", field)


def _material(v: Any, field: str, default: Material | None) -> Material:
    if v is None:
        if default is None:
            raise InputError("is required: name = \"delrin-100\" or E (MPa) and nu", field)
        return default
    if isinstance(v, str):
        return get_material(v)
    t = _reader(v, field)
    kw = _MATERIAL.read(t, partial=True)
    if "E" not in kw:
        if "name" not in kw:
            raise InputError("give a name or E (MPa)", field)
        if len(kw) > 1:
            raise InputError("give a library name alone, or E (MPa) with nu, density, "
                             "yield_strength", field)
        return get_material(kw["name"])
    kw.setdefault("name", "custom")
    try:
        return Material(**kw)
    except InputError as exc:
        sub = (exc.field or "material.E").rsplit(".", 1)[-1]
        raise InputError(str(exc).split(": ", 1)[-1], f"{field}.{sub}") from exc


def _loads(v: Any, field: str) -> tuple[PointLoad, ...]:
    if v is None:
        return ()
    if not isinstance(v, list):
        raise InputError("must be an array of tables ([[...loads]])", field)
    out = []
    for i, item in enumerate(v):
        t = _reader(item, f"{field}[{i}]")
        at_raw = t.raw("at")
        at: float | None
        if at_raw is None:
            at = None
        elif at_raw == "start":
            at = 0.0
        elif at_raw == "end":
            at = 1.0
        elif isinstance(at_raw, str):
            raise InputError(f"must be \"start\", \"end\" or an arc-length fraction, got "
                             f"{at_raw!r}", t.name("at"))
        else:
            at = t.get("at", float, spec=Field(ge=0, le=1))
        point = t.get("point", int, None, Field(ge=0, le=100_000, what="a point index"))
        f = _numbers(t.raw("force", [0.0, 0.0]), t.name("force"), 2)
        m = t.number("moment", 0.0) or 0.0
        t.finish()
        if at is None and point is None:
            raise InputError("give 'at' (\"end\", \"start\" or a fraction) or 'point'",
                             f"{field}[{i}]")
        out.append(PointLoad(force=(f[0], f[1]), moment=m, at=at, point=point))
    return tuple(out)


_SLOPE = Field("degrees", ge=-720, le=720)
SPRING_KEYS = {"name", "points", "start", "end", "start_slope_deg", "end_slope_deg",
               "thickness", "width", "material", "loads"}


def _spring(t: schema.Reader, default_material: Material | None, name: str,
            extra_keys: frozenset[str] = frozenset()) -> SpringDef:
    t.expect(SPRING_KEYS | extra_keys)
    pts_raw = t.raw("points")
    if pts_raw is None:
        raise InputError("is required: [[x, y], ...] start, key points, end (mm)",
                         t.name("points"))
    if not isinstance(pts_raw, list):
        raise InputError(f"must be a list of [x, y], got {pts_raw!r}", t.name("points"))
    pts = tuple(_numbers(p, f"{t.name('points')}[{i}]", 2) for i, p in enumerate(pts_raw))
    start = t.get("start", Support, Support("clamped"))
    end = t.get("end", Support, Support("free"))
    if not t.has("thickness"):
        raise InputError("is required (mm): a number, a list or {at, value}",
                         t.name("thickness"))
    if not t.has("width"):
        raise InputError("is required (mm): a number, a list or {at, value}", t.name("width"))
    thickness = _section(t.raw("thickness"), t.name("thickness"))
    width = _section(t.raw("width"), t.name("width"))
    material = _material(t.raw("material"), t.name("material"), default_material)
    loads = _loads(t.raw("loads"), t.name("loads"))
    try:
        return SpringDef(points=tuple((p[0], p[1]) for p in pts), thickness=thickness,
                         width=width, material=material, start=start, end=end,
                         start_slope_deg=t.number("start_slope_deg", spec=_SLOPE),
                         end_slope_deg=t.number("end_slope_deg", spec=_SLOPE), loads=loads,
                         name=t.get("name", str, name))
    except InputError as exc:
        raise _reprefix(exc, t.prefix) from exc


def _optimize(t: schema.Reader | None) -> OptimizeSettings:
    if t is None:
        return OptimizeSettings()
    us = t.table("uniform_stress")
    uniform = None if us is None else UniformStressSettings(**_UNIFORM.read(us))
    st = t.table("stiffness")
    targets = None
    variables: list[DesignVariable] = []
    if st is not None:
        st.expect((*_TARGETS.keys, "variables"))
        targets = StiffnessTargets(**_TARGETS.read(st, finish=False))
        raw = st.raw("variables", [])
        if not isinstance(raw, list) or not raw:
            raise InputError("must be a non-empty list of {name, lower, upper}",
                             st.name("variables"))
        variables = [DesignVariable(**_VARIABLE.read(_reader(item, f"{st.name('variables')}"
                                                             f"[{i}]")))
                     for i, item in enumerate(raw)]
    t.finish()
    return OptimizeSettings(uniform_stress=uniform, stiffness=targets,
                            variables=tuple(variables))


def _terms(t: schema.Reader | None) -> EnergyTerms:
    return EnergyTerms() if t is None else EnergyTerms(**_TERMS.read(t))


def parse_design(data: dict[str, Any], default_name: str = "spring") -> SpringFile:
    """A design from TOML data already parsed into a dict."""
    top = _reader(data, "")
    name = top.get("name", str, default_name)
    top.get("description", str, "")
    mat_raw = top.raw("material")
    material = None if mat_raw is None else _material(mat_raw, "material", None)
    terms = _terms(top.table("analysis"))
    optimize = _optimize(top.table("optimize"))
    spring = assembly = None
    has_spring, has_asm = top.has("spring"), top.has("assembly")
    if has_spring == has_asm:
        raise InputError("a design file has either a [spring] table or an [assembly] table "
                         "(with [[assembly.springs]])", "spring")
    if has_spring:
        st = top.table("spring")
        assert st is not None
        spring = _spring(st, material, name)
        st.finish()
    else:
        at = top.table("assembly")
        assert at is not None
        raw = at.raw("springs")
        if not isinstance(raw, list) or not raw:
            raise InputError("needs at least one [[assembly.springs]] table",
                             at.name("springs"))
        members = []
        for i, item in enumerate(raw):
            mt = _reader(item, f"{at.name('springs')}[{i}]")
            sp = _spring(mt, material, f"spring {i + 1}", frozenset({"body_end", "copies"}))
            body_end = mt.get("body_end", BodyEnd, BodyEnd("end"))
            copies = mt.get("copies", int, 1, Field(ge=1, le=10_000))
            mt.finish()
            try:
                members.append(Member(sp, body_end, copies))
            except InputError as exc:
                raise InputError(str(exc).split(": ", 1)[-1], mt.name(
                    (exc.field or "").rsplit(".", 1)[-1])) from exc
        ref = _numbers(at.raw("reference", [0.0, 0.0]), at.name("reference"), 2)
        load_raw = at.raw("load")
        load = None if load_raw is None else _numbers(load_raw, at.name("load"), 3)
        asm_name = at.get("name", str, name)
        at.finish()
        assembly = Assembly(members=tuple(members), reference=(ref[0], ref[1]),
                            load=None if load is None else (load[0], load[1], load[2]),
                            name=asm_name)
    top.finish()
    return SpringFile(name=name, terms=terms, spring=spring, assembly=assembly,
                      optimize=optimize)


def load_spring_file(path: str | Path) -> SpringFile:
    """Read a design file (TOML)."""
    p = Path(path)
    data = schema.read_toml_file(p, "file", "file")
    return parse_design(data, default_name=p.stem)
