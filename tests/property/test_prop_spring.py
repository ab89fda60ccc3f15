"""Property tests of the Castigliano spring file (``inwheel spring``): spring and assembly
files whose schema tables ([analysis], [optimize.*], material) are drawn from the declared
fields of :mod:`inwheel.castigliano.design_file`, with generated centerlines, sections,
supports and loads; and the same files broken field by field.

Allowed: a result whose every number is finite (compliance diagonal >= 0, stresses >= 0,
energies >= 0), or one InputError line (exit 2), or one ConvergenceError line (exit 1).
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from prop_support import (
    MUST_REJECT,
    all_finite,
    bad_text,
    cli,
    deep,
    del_path,
    dumps,
    exit_code,
    field_value,
    fields_of,
    get_path,
    leaves,
    number,
    outcome,
    scaled,
    set_path,
    with_fields,
    write,
)

from inwheel.castigliano import design_file as df
from inwheel.castigliano import summary
from inwheel.castigliano.assembly import BodyEnd, analyze_assembly
from inwheel.castigliano.model import Support
from inwheel.castigliano.solve import analyze_spring
from inwheel.errors import InputError
from inwheel.materials import library

ROOT = Path(__file__).resolve().parents[2]
TABLES = {"analysis": df._TERMS, "optimize.uniform_stress": df._UNIFORM,
          "optimize.stiffness": df._TARGETS, "material": df._MATERIAL}
FIELDS = fields_of(TABLES)
TEXT = {"material.name": st.sampled_from(sorted(library()))}
MATERIALS = sorted(library())
LENGTH = number(df.Field("mm", ge=-300, le=300), "points")
SECTION = number(df.Field("mm", gt=0, le=50), "section")
VARIABLES = ("thickness", "width", "thickness.0", "width.0", "points.1.x", "points.1.y",
             "start_slope_deg", "end_slope_deg")


def _load(name: str) -> dict[str, Any]:
    return tomllib.loads((ROOT / "examples" / name).read_text("utf-8"))


BASES = [_load("spring_cantilever.toml"), _load("poc_nonrotating.toml")]


def _short(**spring: Any) -> dict[str, Any]:
    """The cantilever file with a 1 mm clamped-clamped spring (minimal failing examples)."""
    return with_fields(BASES[0], spring={"points": [[0.0, 0.0], [0.0, 1.0]], "thickness": 1.0,
                                         "width": 1.0, "start": "clamped", "end": "clamped",
                                         **spring})


@st.composite
def section(draw: st.DrawFn, n_points: int) -> Any:
    kind = draw(st.sampled_from(["const", "per_point", "stations"]))
    if kind == "const":
        return draw(SECTION)
    if kind == "per_point":
        return draw(st.lists(SECTION, min_size=n_points, max_size=n_points))
    k = draw(st.integers(2, 4))
    inner = sorted(draw(st.lists(st.floats(0.01, 0.99), min_size=k - 2, max_size=k - 2,
                                 unique=True)))
    return {"at": [0.0, *inner, 1.0], "value": draw(st.lists(SECTION, min_size=k, max_size=k))}


@st.composite
def spring_table(draw: st.DrawFn, assembly: bool) -> dict[str, Any]:
    n = draw(st.integers(2, 5))
    pts = draw(st.lists(st.tuples(LENGTH, LENGTH).map(list), min_size=n, max_size=n))
    sp: dict[str, Any] = {"points": pts, "thickness": draw(section(n)),
                          "width": draw(section(n))}
    supports = [s.value for s in Support]
    sp["start"] = draw(st.sampled_from(supports))
    sp["end"] = draw(st.sampled_from(supports))
    for key in ("start_slope_deg", "end_slope_deg"):
        if draw(st.booleans()):
            sp[key] = draw(number(df._SLOPE, key))
    if draw(st.booleans()):
        sp["material"] = draw(st.sampled_from(MATERIALS))
    if assembly:
        sp["body_end"] = draw(st.sampled_from([b.value for b in BodyEnd]))
        sp["copies"] = draw(st.integers(1, 4))
    else:
        loads = []
        for _ in range(draw(st.integers(0, 3))):
            ld: dict[str, Any] = {"force": [draw(number(df.Field(ge=-1e3, le=1e3), "f")),
                                            draw(number(df.Field(ge=-1e3, le=1e3), "f"))]}
            if draw(st.booleans()):
                ld["at"] = draw(st.one_of(st.sampled_from(["start", "end"]),
                                          st.floats(0.0, 1.0)))
            else:
                ld["point"] = draw(st.integers(0, n - 1))
            if draw(st.booleans()):
                ld["moment"] = draw(number(df.Field(ge=-1e4, le=1e4), "m"))
            loads.append(ld)
        if loads:
            sp["loads"] = loads
    return sp


@st.composite
def valid_doc(draw: st.DrawFn, max_changes: int = 4) -> dict[str, Any]:
    """A bundled spring or assembly file, its centerline(s) possibly replaced by a generated
    one, and up to ``max_changes`` schema fields set inside their declared ranges."""
    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    if "spring" in doc and draw(st.booleans()):
        doc["spring"] = draw(spring_table(False))
    elif "assembly" in doc and draw(st.booleans()):
        doc["assembly"]["springs"] = draw(st.lists(spring_table(True), min_size=1, max_size=3))
    for f in draw(st.lists(st.sampled_from(FIELDS), max_size=max_changes,
                           unique_by=lambda f: f.name)):
        if f.prefix == "material" and f.key != "name":
            doc["material"] = {"E": 3100.0} if f.key != "E" else {}
        set_path(doc, f.name, draw(field_value(f, near=get_path(doc, f.name), text=TEXT)))
    if "optimize" in doc and "stiffness" in doc["optimize"] and draw(st.booleans()):
        lo = draw(st.floats(-100, 100))
        doc["optimize"]["stiffness"]["variables"] = [
            {"name": draw(st.sampled_from(VARIABLES)), "lower": lo,
             "upper": lo + draw(st.floats(0.01, 50))}]
    return doc


@st.composite
def broken_doc(draw: st.DrawFn) -> tuple[str | bytes, str, bool]:
    """One leaf of a valid file broken (any leaf: the hand-read [spring] keys too), a key
    added, or the text broken."""
    doc = draw(valid_doc(max_changes=1))
    kind = draw(st.sampled_from([*MUST_REJECT, "text"]))
    if kind == "text":
        return draw(bad_text(dumps(doc))), kind, False
    path = draw(st.sampled_from(leaves(doc)))
    cur = get_path(doc, path)
    reject = MUST_REJECT[kind] and kind not in ("past_bound",)
    if kind == "type":
        bad = {str: 12, bool: "yes", list: "a list"}.get(type(cur), "12 mm")
        if path in ("name", "description", "assembly.name"):
            bad = [1]
        set_path(doc, path, bad)
    elif kind == "nan":
        set_path(doc, path, math.nan)
        reject = isinstance(cur, int | float | list) and not isinstance(cur, bool)
    elif kind == "inf":
        set_path(doc, path, draw(st.sampled_from([math.inf, -math.inf])))
        reject = isinstance(cur, int | float | list) and not isinstance(cur, bool)
    elif kind in ("sign", "past_bound"):
        if isinstance(cur, int | float) and not isinstance(cur, bool):
            set_path(doc, path, -cur if cur else -1.0)
    elif kind in ("huge", "tiny"):
        m = 1e300 if kind == "huge" else 1e-300
        set_path(doc, path, draw(st.sampled_from([m, -m])))
    elif kind == "unknown":
        parent = path.rpartition(".")[0]
        set_path(doc, (parent + "." if parent else "") + "zz_extra", 1.0)
    elif kind == "missing":
        del_path(doc, path)
        reject = False
    return dumps(doc), f"{kind}:{path}", reject


# ------------------------------------------------------------------------------------------
def check_summary(out: dict[str, Any]) -> None:
    all_finite(out, "summary")
    s = out["max_stress_MPa"]
    assert (s is None and out["kind"] == "assembly") or s >= 0, s  # None: an unloaded assembly
    if out["compliance_3x3"] is None:  # an assembly that is a mechanism: no compliance
        assert out["kind"] == "assembly", out
    else:
        C = np.asarray(out["compliance_3x3"], dtype=float)
        assert np.all(np.diag(C) >= -1e-12 * max(1.0, float(np.max(np.abs(C))))), C
    if out["kind"] == "spring":
        assert all(v >= 0 for v in out["energy_Nmm"].values()), out["energy_Nmm"]
        for k in ("sigma_left_MPa", "sigma_right_MPa"):
            assert np.all(np.isfinite(out["stress"][k]))


def analyze_file(path: Path) -> dict[str, Any]:
    f = df.load_spring_file(path)
    if f.assembly is not None:
        out = summary.assembly_summary(analyze_assembly(f.assembly, f.terms))
    else:
        assert f.spring is not None
        out = summary.spring_summary(analyze_spring(f.spring, f.terms))
    check_summary(out)
    return out


def check_file(path: Path, fmt: str, must_reject: bool = False) -> str:
    cat, exc = outcome(fmt, lambda: analyze_file(path), must_reject)
    r = cli(["spring", str(path)])
    assert r.code == exit_code(cat), (r.code, cat, r.err, exc)
    return cat




@settings(max_examples=scaled(1.0))
@given(doc=valid_doc())
# found: a NaN peak stress reported as a result and an SVD LinAlgError traceback for a
# section of 5e-324 mm (fixed: sections > 1e-3 mm)
@example(doc=_short(thickness=[1.0, 5e-324]))
@example(doc=_short(width=5e-324))
# nightly: an end on top of the start (a cusp: NaN flexibility, an SVD LinAlgError traceback),
# a shear coefficient of 5e-324 (a NaN compliance; now >= 0.01), a mechanism assembly (no
# compliance: None)
@example(doc=_short(points=[[0.0, 0.0], [0.0, 1.0], [2.350319503220212e-123, 0.0]]))
@example(doc=with_fields(BASES[0], analysis__shear=True, analysis__shear_coefficient=5e-324))
@example(doc=with_fields(BASES[1], assembly__springs=[
    {"points": [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]], "thickness": 1.0, "width": 1.0,
     "start": "clamped", "end": "pinned", "body_end": "start", "copies": 1}]))
def test_valid_spring_files_give_a_result_or_one_error(doc: dict[str, Any],
                                                       work: Path) -> None:
    check_file(write(work / "valid.toml", dumps(doc)), "spring valid")


@settings(max_examples=scaled(1.5))
@given(case=broken_doc())
# found: a RecursionError traceback of the TOML parser for nesting 600 deep
@example(case=(deep(dumps(BASES[0]), 600)[0], "deep array", False))
@example(case=(deep(dumps(BASES[0]), 600)[1], "deep inline table", False))
def test_broken_spring_files_give_one_error(case: tuple[str | bytes, str, bool],
                                            work: Path) -> None:
    content, kind, reject = case
    if isinstance(content, bytes):  # non-UTF-8 bytes: test_non_utf8_file_is_one_error
        content = content.decode("utf-8", errors="replace")
    check_file(write(work / "broken.toml", content), "spring broken", must_reject=reject)


def test_non_utf8_file_is_one_error(work: Path) -> None:
    """A file that is not UTF-8 text (found: a UnicodeDecodeError traceback): one InputError
    line naming the file, from the library and the CLI."""
    path = write(work / "binary.toml", b"\x80")
    with pytest.raises(InputError, match="UTF-8") as ei:
        df.load_spring_file(path)
    assert "\n" not in str(ei.value)
    r = cli(["spring", str(path)])
    assert r.code == 2 and "binary.toml" in r.err, r.err
