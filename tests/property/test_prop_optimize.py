"""Property tests of the ``[optimize]`` table (``inwheel optimize`` with a budget of three
evaluations into a temporary run store): tables whose keys are drawn from the declared fields
of :data:`inwheel.optimize_spec.OPTIMIZE`, variables named from
:data:`inwheel.optimize.problem.FREE_FIELDS` and their thesis names, ties and algorithm
options; and the same tables broken field by field.

Allowed: a run whose every stored cost is finite, or one InputError line (exit 2), or one
ConvergenceError line (exit 1).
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
    cli,
    dumps,
    exit_code,
    field_value,
    fields_of,
    outcome,
    past_bound,
    scaled,
    with_fields,
    write,
    wrong_type,
)
from test_prop_design import BASES

from inwheel.design import ALIASES, design_from_dict, load_design
from inwheel.optimize.problem import FREE_FIELDS, _field_value
from inwheel.optimize.runners import start_run
from inwheel.optimize_spec import OPTIMIZE

FIELDS = fields_of({"optimize": OPTIMIZE})
NAMES = [*FREE_FIELDS, *(a for a, f in ALIASES.items() if f in FREE_FIELDS)]
OPTIONS = {"cmaes": {"sigma0": st.floats(0.01, 1.0), "popsize": st.integers(2, 6)},
           "de": {"popsize": st.integers(1, 3), "recombination": st.floats(0.0, 1.0),
                  "tol": st.floats(0.0, 0.1)},
           "anneal": {"samples": st.integers(1, 4), "delta_x": st.floats(1e-4, 1e-2)},
           "gradient": {"method": st.sampled_from(["auto", "gauss_newton", "least_squares",
                                                   "SLSQP"]),
                        "rank_tolerance": st.floats(1e-8, 0.5), "starts": st.integers(1, 3)}}
BASE = design_from_dict(BASES[0])


@st.composite
def optimize_table(draw: st.DrawFn) -> dict[str, Any]:
    t: dict[str, Any] = {}
    for f in draw(st.lists(st.sampled_from(FIELDS), max_size=5, unique_by=lambda f: f.name)):
        t[f.key] = draw(field_value(f))
    variables: dict[str, list[float]] = {}
    for name in draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=3,
                              unique_by=lambda n: ALIASES.get(n, n))):
        cur = _field_value(BASE, ALIASES.get(name, name))
        lo = cur - draw(st.sampled_from([0.0, 0.01, 0.1])) * max(abs(cur), 1.0)
        hi = cur + draw(st.sampled_from([0.01, 0.1, 0.5])) * max(abs(cur), 1.0)
        variables[name] = [lo, hi]
    t["variables"] = variables
    if len(variables) > 1 and draw(st.booleans()):
        dep, src = list(variables)[:2]
        del variables[dep]
        t["ties"] = {dep: src}
    algo = t.get("algorithm", "cmaes").lower()
    opts = OPTIONS.get(algo, {})
    if opts and draw(st.booleans()):
        key = draw(st.sampled_from(sorted(opts)))
        t["options"] = {key: draw(opts[key])}
    return t


@st.composite
def valid_doc(draw: st.DrawFn) -> dict[str, Any]:
    doc = copy.deepcopy(BASES[0])
    doc["optimize"] = draw(optimize_table())
    return doc


@st.composite
def broken_doc(draw: st.DrawFn) -> tuple[str, str, bool]:
    doc = draw(valid_doc())
    t = doc["optimize"]
    kind = draw(st.sampled_from([k for k in MUST_REJECT if k != "missing"]))
    f = draw(st.sampled_from(FIELDS))
    reject = MUST_REJECT[kind]
    if kind == "type":
        t[f.key] = draw(wrong_type(f, t.get(f.key)))
    elif kind in ("nan", "inf"):
        target = draw(st.sampled_from(["field", "bound"]))
        v = math.nan if kind == "nan" else draw(st.sampled_from([math.inf, -math.inf]))
        if target == "bound":
            name = next(iter(t["variables"]))
            t["variables"][name][draw(st.integers(0, 1))] = v
        else:
            t[f.key] = v
            reject = f.entry.kind != "other" or f.entry.typ is not str
    elif kind in ("sign", "huge", "tiny"):
        name = next(iter(t["variables"]))
        lo, hi = t["variables"][name]
        m = {"sign": -1.0, "huge": 1e300, "tiny": 1e-300}[kind]
        t["variables"][name] = [lo * m, hi * m] if kind == "sign" else [-m, m]
    elif kind == "past_bound":
        bounds = past_bound(f.entry.spec, f.entry.kind) if f.entry.kind in ("float", "int") \
            else []
        if not bounds:
            return dumps(doc), "none", False
        t[f.key] = draw(st.sampled_from(bounds))
    elif kind == "unknown":
        where = draw(st.sampled_from(["top", "variables", "options", "budget"]))
        if where == "top":
            t["zz_extra"] = 1
        elif where == "variables":
            t["variables"]["ZZ_FIELD"] = [0.0, 1.0]
        elif where == "options":
            t["options"] = {"zz_option": 1.0}
        else:
            t["budget"] = {"evaluations": 3, "zz": 1}
    return dumps(doc), f"{kind}:{f.key}", reject


# ------------------------------------------------------------------------------------------
def check_file(path: Path, work: Path, fmt: str, must_reject: bool = False) -> str:
    store = work / "run.db"
    store.unlink(missing_ok=True)

    valid = [True]

    def run() -> None:
        res = start_run(load_design(path), store, evaluations=3)
        valid[0] = res.chosen.status == "ok"
        assert res.evaluations >= 1
        assert math.isfinite(res.best.cost), res.best
        assert np.all(np.isfinite(res.best.x)), res.best.x
        if res.best.status == "ok":
            b = res.best
            assert np.all(b.stiffness_N_per_mm > 0) and b.max_stress_MPa >= 0, b

    cat, exc = outcome(fmt, run, must_reject)
    out = work / "cli.db"
    out.unlink(missing_ok=True)
    r = cli(["optimize", str(path), "--out", str(out), "--budget", "3", "--quiet",
             "--no-plot"])
    if cat == "result" and not valid[0]:
        # a run without one valid design: the CLI has nothing to analyze or write (exit 1)
        assert r.code == 1 and "none of the 3 evaluations is a valid design" in r.err, r.err
        assert len(r.err.strip().splitlines()) == 1, r.err
        return cat
    assert r.code == exit_code(cat), (r.code, cat, r.err, exc)
    return cat




def _opt(**table: Any) -> dict[str, Any]:
    return with_fields(BASES[0], optimize={"variables": {"wheel.hub_radius": [22.0, 22.22]},
                                           **table})


@settings(max_examples=scaled(0.5))
@given(doc=valid_doc())
# found: an infinite cost stored as the best evaluation for a design stress or target
# stiffness of 5e-324 (fixed: both > 1e-3)
@example(doc=_opt(algorithm="anneal", design_stress=5e-324))
@example(doc=_opt(target_stiffness=5e-324))
# the gradient algorithm's own method on the thesis cost, and on a constrained form (refused)
@example(doc=_opt(algorithm="gradient", options={"method": "gauss_newton",
                                                 "rank_tolerance": 0.5}))
@example(doc=_opt(algorithm="gradient", objective="stress",
                  options={"method": "gauss_newton"}))
# found by the nightly run: every evaluation invalid (the rim body's radius above the rim's
# for the whole box, strict_bounds off); `inwheel optimize` then failed on writing the design
# with the geometry's error (exit 2) where there was none to write (now: one line, exit 1)
@example(doc=with_fields(BASES[0], joints__clamp="fused", mesh__elements=20,
                         load__angles=2,
                         optimize={"strict_bounds": False,
                                   "variables": {"wheel.rim_body_radius": [90.0, 90.9]}}))
def test_optimize_tables_give_a_run_or_one_error(doc: dict[str, Any], work: Path) -> None:
    check_file(write(work / "opt.toml", dumps(doc)), work, "optimize valid")


@settings(max_examples=scaled(0.75))
@given(case=broken_doc())
def test_broken_optimize_tables_give_one_error(case: tuple[str, str, bool],
                                               work: Path) -> None:
    content, kind, reject = case
    check_file(write(work / "opt.toml", content), work, "optimize broken", must_reject=reject)
