"""Property tests of the thesis parameter files (``inwheel import``, PARAMS.DAT ``NAME=value``
lines): every thesis name the design schema declares (:data:`inwheel.design.ALIASES`), with
values drawn from the range of the field it names, written the ways the thesis program
writes numbers; and files broken line by line.

Allowed: a design (its geometry valid, its analysis finite, the written file reading back to
the same design), or one InputError line (exit 2).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hypothesis import example, given, settings
from hypothesis import strategies as st
from prop_support import cli, exit_code, outcome, scaled, value_of_type, write
from test_prop_design import check_response

from inwheel import design as design_mod
from inwheel.design import ALIASES, load_design
from inwheel.geometry import build_wheel
from inwheel.solvers import get_solver
from inwheel.thesis_import import DEFAULTS, design_from_params, read_params

NAMES = sorted(ALIASES)


def _entry(name: str) -> design_mod.schema.Entry:
    prefix, _, key = ALIASES[name].rpartition(".")
    return design_mod._TABLES[prefix].by_key[key]


def _fmt(v: float | int | str, style: int) -> str:
    if isinstance(v, str) or style == 0:
        return str(v)
    x = float(v)
    if style == 1:  # the thesis program: 3.292384e-001
        m, e = f"{x:.6e}".split("e")
        return f"{m}e{int(e):+04d}"
    if style == 2:  # Fortran double
        return f"{x:.8E}".replace("E", "D")
    return repr(x)


@st.composite
def value(draw: st.DrawFn, name: str) -> str:
    e = _entry(name)
    near = DEFAULTS.get(name)
    if e.spec.codes:
        v: float | int | str = draw(st.sampled_from([c for c, _ in e.spec.codes]))
    else:
        v = draw(value_of_type(e.typ, e.spec, ALIASES[name], near))
    return _fmt(v, draw(st.integers(0, 3)))


@st.composite
def params_text(draw: st.DrawFn) -> str:
    names = draw(st.lists(st.sampled_from(NAMES), max_size=6, unique_by=lambda n: ALIASES[n]))
    lines = []
    for n in names:
        written = draw(st.sampled_from([n, n.lower()]))
        tail = draw(st.sampled_from(["", ",", ";", "  ! comment"]))
        lines.append(f"{written}={draw(value(n))}{tail}")
    if draw(st.booleans()):
        lines.insert(0, "! thesis parameter file")
    return "\n".join(lines) + "\n"


BAD_VALUES = ["abc", "1.0.0", "nan", "inf", "-inf", "1e999", "-", "0x10", "1,5", "++1"]


@st.composite
def broken_text(draw: st.DrawFn) -> tuple[str | bytes, str]:
    text = draw(params_text())
    kind = draw(st.sampled_from(["unknown", "value", "no_equals", "past_bound", "binary",
                                 "long"]))
    if kind == "unknown":
        return text + "R_HX=22.0\n", kind
    if kind == "value":
        return text + f"{draw(st.sampled_from(NAMES))}={draw(st.sampled_from(BAD_VALUES))}\n", kind
    if kind == "no_equals":
        return text + "R_H 22.0\n", kind
    if kind == "past_bound":
        from prop_support import past_bound

        n = draw(st.sampled_from([n for n in NAMES if _entry(n).kind in ("float", "int")]))
        bounds = past_bound(_entry(n).spec, _entry(n).kind)
        if not bounds:
            return text, "none"
        return text + f"{n}={draw(st.sampled_from(bounds))!r}\n", kind
    if kind == "binary":
        return text.encode() + draw(st.binary(min_size=1, max_size=32)), kind
    return text + "R_H=" + "1" * draw(st.integers(400, 5000)) + "\n", kind


def check_params(path: Path, out: Path, fmt: str, must_reject: bool) -> str:
    """The library (read, design, geometry, a small solve) and ``inwheel import`` on one
    file. ``import`` builds the geometry but solves nothing: an error of the solve stage
    (a ConvergenceError, or the GeometryError of a hub travelling through the rim) leaves the
    import a success."""
    made: list[Any] = []

    def run() -> None:
        d = design_from_params(read_params([path]), name=out.stem)
        build_wheel(d)
        made.append(d)
        small = d.with_mesh(elements=min(d.mesh.elements, 20)).with_load(angles=1)
        solver = get_solver("beam")
        check_response(solver.solve(solver.prepare(small), curve=False, torsion=False))

    cat, exc = outcome(fmt, run, must_reject)
    out.unlink(missing_ok=True)
    r = cli(["import", str(path), "--out", str(out)])
    want = 0 if made else exit_code(cat)
    assert r.code == want, (r.code, cat, r.err, exc)
    if r.code == 0:
        assert made and load_design(out) == made[0]  # the written file reads back
    return cat




@settings(max_examples=scaled(1.0))
@given(text=params_text())
# found: K = NaN reported as a result for FRC = 5e-324 (fixed: loads at least 1e-6 N)
@example(text="N_SPK=3\nS_R=5e-324\nfrc=5e-324,\n")
def test_thesis_files_give_a_design_or_one_error(text: str, work: Path) -> None:
    check_params(write(work / "PARAMS.DAT", text), work / "imported.toml", "thesis valid",
                 False)


@settings(max_examples=scaled(1.0))
@given(case=broken_text())
def test_broken_thesis_files_give_one_error(case: tuple[str | bytes, str], work: Path) -> None:
    content, kind = case
    check_params(write(work / "PARAMS.DAT", content), work / "imported.toml",
                 "thesis broken", kind in ("unknown", "value", "no_equals", "past_bound"))
