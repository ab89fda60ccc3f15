"""Property tests of the mechanism file (``inwheel mechanism static``): files whose tables
([mechanism], [knee], [hub], [rim], [link1], [link2], [simulation]) are drawn from the
declared fields of :mod:`inwheel.dynamics.mechanism`, valid and broken field by field.

Allowed: a static equilibrium whose every number is finite, or one InputError line (exit 2),
or one ConvergenceError line (exit 1).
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
    LIMITS,
    MUST_REJECT,
    FieldRef,
    bad_text,
    cli,
    deep,
    del_path,
    dumps,
    exit_code,
    field_value,
    fields_of,
    get_path,
    number,
    outcome,
    past_bound,
    scaled,
    set_path,
    with_fields,
    write,
    wrong_type,
)

from inwheel.dynamics import mechanism as mm
from inwheel.dynamics.statics import hand_stiffness, static_equilibrium
from inwheel.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
TABLES = {"mechanism": mm._MECH, "knee": mm._KNEE, "hub": mm._BODY, "rim": mm._BODY,
          "link1": mm._BODY, "link2": mm._BODY}
FIELDS: list[FieldRef] = fields_of(TABLES)
SIMULATION = sorted(mm._SIMULATION.items())
NUMERIC = [f for f in FIELDS if f.entry.kind in ("float", "int")]
LIMITS.setdefault("mechanism.chains", (1, 8))  # speed only (the schema allows 12)
BASE = tomllib.loads((ROOT / "examples" / "wheelchair_rps.toml").read_text("utf-8"))
LOADS = number(mm.Field("N", ge=-2e3, le=2e3), "load")


@st.composite
def valid_doc(draw: st.DrawFn, max_changes: int = 5) -> dict[str, Any]:
    """The thesis wheel with up to ``max_changes`` declared fields set inside their ranges
    (or removed: every key is optional)."""
    doc = copy.deepcopy(BASE)
    for f in draw(st.lists(st.sampled_from(FIELDS), max_size=max_changes,
                           unique_by=lambda f: f.name)):
        if draw(st.integers(0, 5)) == 0:
            del_path(doc, f.name)
        else:
            set_path(doc, f.name, draw(field_value(f, near=get_path(doc, f.name))))
    for key, spec in SIMULATION:
        if draw(st.integers(0, 3)) == 0:
            doc["simulation"][key] = draw(number(spec, f"simulation.{key}"))
    return doc


@st.composite
def broken_doc(draw: st.DrawFn) -> tuple[str | bytes, str, bool]:
    doc = draw(valid_doc(max_changes=2))
    kind = draw(st.sampled_from([*MUST_REJECT, "text"]))
    if kind == "text":
        return draw(bad_text(dumps(doc))), kind, False
    f = draw(st.sampled_from(NUMERIC if kind in ("sign", "past_bound") else FIELDS))
    cur = get_path(doc, f.name)
    reject = MUST_REJECT[kind]
    if kind == "type":
        set_path(doc, f.name, draw(wrong_type(f, cur)))
    elif kind in ("nan", "inf"):
        set_path(doc, f.name, math.nan if kind == "nan" else
                 draw(st.sampled_from([math.inf, -math.inf])))
    elif kind == "sign":
        v = cur if isinstance(cur, int | float) else draw(field_value(f))
        set_path(doc, f.name, -v if v else -1)
    elif kind in ("huge", "tiny"):
        m = 1e300 if kind == "huge" else 1e-300
        set_path(doc, f.name, draw(st.sampled_from([m, -m])))
    elif kind == "past_bound":
        bounds = past_bound(f.entry.spec, f.entry.kind)
        if not bounds:
            return dumps(doc), "none", False
        set_path(doc, f.name, draw(st.sampled_from(bounds)))
    elif kind == "unknown":
        set_path(doc, draw(st.sampled_from([f.name + "_zz", "zz_table.value"])), 1.0)
    elif kind == "missing":
        del_path(doc, f.name)
        reject = False
    return dumps(doc), f"{kind}:{f.name}", reject


# ------------------------------------------------------------------------------------------
def solve(path: Path, load_N: float) -> None:
    mech = mm.load_mechanism(path)
    try:  # read by the sweeps only: its own outcome, not counted
        defaults = mm.simulation_defaults(path)
        assert all(math.isfinite(v) for v in defaults.values()), defaults
    except InputError as exc:
        assert "\n" not in str(exc).strip(), str(exc)
    s = static_equilibrium(mech, (0.0, -load_N))
    for name in ("q", "lam_N", "knee_angles_rad", "stiffness_N_per_m", "stiffness_hub3"):
        a = np.asarray(getattr(s, name))
        assert np.all(np.isfinite(a)), f"{name} = {a}"
    assert all(math.isfinite(v) for v in (s.x_m, s.y_m, s.psi_rad)), (s.x_m, s.y_m, s.psi_rad)
    h = hand_stiffness(mech)
    assert np.all(np.isfinite(h.stiffness_N_per_m)), h.stiffness_N_per_m


def check_file(path: Path, load_N: float, fmt: str, must_reject: bool = False) -> str:
    cat, exc = outcome(fmt, lambda: solve(path, load_N), must_reject)
    r = cli(["mechanism", "static", str(path), f"--load={load_N!r}"])
    assert r.code == exit_code(cat), (r.code, cat, r.err, exc)
    return cat




def _mech(**changes: Any) -> dict[str, Any]:
    return with_fields(BASE, **changes)


@settings(max_examples=scaled(0.5))
@given(doc=valid_doc(), load=LOADS)
# found: LinAlgError for a hub radius of 5e-324 m (fixed: lengths > 0.1 mm), a static solve
# running for more than five minutes with 1000 chains (fixed: at most 12)
@example(doc=_mech(mechanism__hub_radius_m=5e-324), load=0.0)
@example(doc=_mech(mechanism__chains=1000), load=0.0)
def test_valid_mechanism_files_give_a_result_or_one_error(doc: dict[str, Any], load: float,
                                                          work: Path) -> None:
    check_file(write(work / "valid.toml", dumps(doc)), load, "mechanism valid")


@settings(max_examples=scaled(1.5))
@given(case=broken_doc())
# found: a RecursionError traceback of the TOML parser for nesting 600 deep
@example(case=(deep(dumps(BASE), 600)[0], "deep array", False))
@example(case=(deep(dumps(BASE), 600)[1], "deep inline table", False))
def test_broken_mechanism_files_give_one_error(case: tuple[str | bytes, str, bool],
                                               work: Path) -> None:
    content, kind, reject = case
    if isinstance(content, bytes):  # non-UTF-8 bytes: test_non_utf8_file_is_one_error
        content = content.decode("utf-8", errors="replace")
    check_file(write(work / "broken.toml", content), 0.0, "mechanism broken",
               must_reject=reject)


def test_non_utf8_file_is_one_error(work: Path) -> None:
    """A file that is not UTF-8 text (found: a UnicodeDecodeError traceback): one InputError
    line naming the file, from the library and the CLI."""
    path = write(work / "binary.toml", b"\x80")
    with pytest.raises(InputError, match="UTF-8") as ei:
        mm.load_mechanism(path)
    assert "\n" not in str(ei.value)
    r = cli(["mechanism", "static", str(path)])
    assert r.code == 2 and "binary.toml" in r.err, r.err
