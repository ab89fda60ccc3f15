"""Property tests of the design file (``inwheel check`` and ``inwheel analyze``): files
generated from the schema tables of :mod:`inwheel.design`, valid and broken field by field.

The only outcomes allowed: a result whose every number is finite and physical (K > 0,
stresses >= 0, travel finite), a one-line InputError (CLI: exit 2, one stderr line) or a
ConvergenceError (CLI: exit 1, one line).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from prop_support import (
    MUST_REJECT,
    FieldRef,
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
    outcome,
    past_bound,
    scaled,
    set_path,
    with_fields,
    write,
    wrong_type,
)

from inwheel import design as design_mod
from inwheel.design import HEIGHT_STATIONS, design_to_dict, load_design
from inwheel.errors import InputError
from inwheel.geometry import build_wheel
from inwheel.materials import library
from inwheel.response import WheelResponse, max_load
from inwheel.solvers import get_solver

ROOT = Path(__file__).resolve().parents[2]
FIELDS: list[FieldRef] = fields_of(design_mod._TABLES)
NUMERIC = [f for f in FIELDS if f.entry.kind in ("float", "int")]
BOUNDED = [f for f in NUMERIC if f.entry.spec.lower is not None or f.entry.spec.upper is not None]
TEXT = {"material.name": st.one_of(st.sampled_from(sorted(library())), st.text(max_size=12))}


def _base(name: str) -> dict[str, Any]:
    d = load_design(ROOT / "examples" / name).with_mesh(elements=20).with_load(angles=2)
    return design_to_dict(d)


BASES = [_base("handtruck_fixed.toml"), _base("handtruck_revolute.toml")]


def _with(base: int, **changes: Any) -> dict[str, Any]:
    return with_fields(BASES[base], **changes)


@st.composite
def valid_doc(draw: st.DrawFn, max_changes: int = 6) -> dict[str, Any]:
    """A working design with up to ``max_changes`` declared fields set to values inside their
    declared ranges (or, when optional, left out); heights may be tied."""
    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    for f in draw(st.lists(st.sampled_from(FIELDS), max_size=max_changes,
                           unique_by=lambda f: f.name)):
        cur = get_path(doc, f.name)
        if not f.entry.required and draw(st.integers(0, 5)) == 0:
            del_path(doc, f.name)
        else:
            set_path(doc, f.name, draw(field_value(f, near=cur, text=TEXT)))
    if draw(st.integers(0, 4)) == 0:  # a tie between height stations
        dst, src = draw(st.permutations(HEIGHT_STATIONS))[:2]
        heights = doc["spoke"]["heights"]
        if not isinstance(heights.get(src), str) and src in heights:
            heights[dst] = draw(st.sampled_from([src, src.upper()]))
    return doc


@st.composite
def broken_doc(draw: st.DrawFn) -> tuple[str | bytes, str, bool]:
    """(file content, corruption, must the reader reject it): one field broken, or the text."""
    doc = draw(valid_doc(max_changes=2))
    kind = draw(st.sampled_from([*MUST_REJECT, "text"]))
    if kind == "text":
        return draw(bad_text(dumps(doc))), kind, False
    pool = {"sign": NUMERIC, "past_bound": BOUNDED}.get(kind, FIELDS)
    f = draw(st.sampled_from(pool))
    cur = get_path(doc, f.name)
    reject = MUST_REJECT[kind]
    if kind == "type":
        set_path(doc, f.name, draw(wrong_type(f, cur)))
    elif kind == "nan":
        set_path(doc, f.name, math.nan)
    elif kind == "inf":
        set_path(doc, f.name, draw(st.sampled_from([math.inf, -math.inf])))
    elif kind == "sign":
        v = cur if isinstance(cur, int | float) and not isinstance(cur, bool) else \
            draw(field_value(f))
        set_path(doc, f.name, -v if v != 0 else -1)
    elif kind in ("huge", "tiny"):
        m = 1e300 if kind == "huge" else 1e-300
        set_path(doc, f.name, draw(st.sampled_from([m, -m])))
    elif kind == "past_bound":
        set_path(doc, f.name, draw(st.sampled_from(past_bound(f.entry.spec, f.entry.kind))))
    elif kind == "unknown":
        where = draw(st.sampled_from([f.name + "_zz", (f.prefix + "." if f.prefix else "")
                                      + "zz_extra", "zz_table.value"]))
        set_path(doc, where, 1.0)
    elif kind == "missing":
        del_path(doc, f.name)
        reject = f.entry.required and not f.prefix.startswith("material")
    return dumps(doc), f"{kind}:{f.name}", reject


# ------------------------------------------------------------------------------------------
def check_response(r: WheelResponse) -> None:
    """Every number finite; K > 0, stresses >= 0, travel finite."""
    all_finite({k: v for k, v in r.to_json().items() if k != "wall_s"}, "to_json()")
    for name in ("stiffness_N_per_mm", "travel_mm", "max_stress_by_angle_MPa",
                 "deformed_mm", "undeformed_mm"):
        a = np.asarray(getattr(r, name))
        assert a.size and np.all(np.isfinite(a)), f"{name} = {a}"
    assert np.all(r.stiffness_N_per_mm > 0), f"K = {r.stiffness_N_per_mm}"
    assert np.all(r.stress.stress_MPa >= 0) and np.all(np.isfinite(r.stress.stress_MPa))
    assert math.isfinite(r.max_stress_MPa) and r.max_stress_MPa >= 0, r.max_stress_MPa
    assert np.all(r.max_stress_by_angle_MPa >= 0)
    assert r.stored_energy_mJ >= 0, r.stored_energy_mJ
    for k in (r.torsional_stiffness_ccw_N_mm_per_rad, r.torsional_stiffness_cw_N_mm_per_rad):
        assert k is None or (math.isfinite(k) and k >= 0), k  # 0: revolute pins at the centre


def check_file(path: Path, fmt: str, must_reject: bool = False) -> str:
    """Run the library and the CLI on one design file; returns the outcome category."""
    stage = ["load"]

    def run() -> None:
        d = load_design(path)
        stage[0] = "geometry"
        build_wheel(d)
        max_load(d)  # the load against its maximum: checked by check and analyze, curve or not
        stage[0] = "solve"
        solver = get_solver("beam")
        check_response(solver.solve(solver.prepare(d), curve=False))

    cat, exc = outcome(fmt, run)
    if must_reject:
        assert stage[0] == "load" and isinstance(exc, InputError), \
            f"accepted a broken file ({fmt}): got {cat} at {stage[0]}"
    c = cli(["check", str(path)])
    assert c.code == (2 if stage[0] in ("load", "geometry") else 0), (c.code, stage, c.err)
    a = cli(["analyze", str(path), "--no-curve"])
    assert a.code == exit_code(cat), (a.code, cat, a.err, exc)
    return cat


@settings(max_examples=scaled(2.0))
@given(doc=valid_doc())
# found: a NaN stiffness or an infinite stress reported as a result (fixed: ranges of the
# section and modulus), a spline ValueError, a Brent's-method ValueError at a tiny pin radius
@example(doc=_with(0, spoke__heights__rim=5e-324))
@example(doc=_with(0, wheel__width=1e-300))
@example(doc=_with(1, material__E=1e-300))
@example(doc=_with(0, spoke__tangent_scale=5e-324))
@example(doc=_with(1, joints__pin_radius=1e-30))
# nightly: load.max_load = 0 (inside its declared range) is refused by check and analyze,
# with or without the curve: an InputError of the design, not a result
@example(doc=_with(0, load__max_load=0.0))
def test_valid_fields_give_a_result_or_one_error(doc: dict[str, Any], work: Path) -> None:
    check_file(write(work / "valid.toml", dumps(doc)), "design valid")


@settings(max_examples=scaled(1.5))
@given(case=broken_doc())
# found: RecursionError tracebacks for nesting 600 deep (the TOML parser) and a table header
# 1500 deep (schema.flatten)
@example(case=(deep(dumps(BASES[0]), 600)[0], "deep array", False))
@example(case=(deep(dumps(BASES[0]), 600)[1], "deep inline table", False))
@example(case=(deep(dumps(BASES[0]), 1500)[2], "deep header", False))
def test_broken_fields_give_one_error(case: tuple[str | bytes, str, bool], work: Path) -> None:
    content, kind, reject = case
    check_file(write(work / "broken.toml", content), "design broken", must_reject=reject)
