"""Requirements as constraints of an ``[optimize]`` problem (``optimize.requirements``,
docs/optimize.md "Requirements as constraints"): a travel limit that the unconstrained
optimum violates binds, and the constrained result meets it and the K / S targets; an
infeasible requirement is "not reached" with the failing row named; the margins are stored
per evaluation and survive resume; the gradient algorithm refuses the combination in one
line; what cannot be a constraint is refused before a run."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from opt_helpers import small_raw, subprocess_env, write_design

from inwheel.design import design_from_dict, dumps_design, load_design
from inwheel.errors import InputError
from inwheel.optimize import load_result, resume_run, start_run
from inwheel.optimize.cost import (
    HUGE_SHORTFALL,
    Margin,
    requirement_penalty,
    requirements_violation,
)
from inwheel.optimize.history import RunStore
from inwheel.optimize.problem import problem_from_design
from inwheel.requirements import evaluate as check
from inwheel.requirements.probe import Probe

# The small §8.1 problem (12 elements, one angle) without constraints ends (seed 1, 120
# evaluations) at a design with 13.02 mm of travel at 400 N; the designs meeting the targets
# on the way range from 12.73 to 13.33 mm. A limit of 12.85 mm is violated by the
# unconstrained optimum and met by some designs on the zero-cost set.
LIMIT_MM = 12.85
TRAVEL = {"kind": "travel", "load": 400.0, "max": LIMIT_MM}


def _raw(reqs: dict[str, Any] | None, key: Any = "design", **optimize: Any) -> dict[str, Any]:
    raw = small_raw(**optimize)
    if key is not None:
        raw["optimize"]["requirements"] = key
    if reqs is not None:
        raw["requirements"] = reqs
    return raw


def _travel_400(problem: Any, u: np.ndarray) -> float:
    return Probe(problem.design_at(u)).at_force(400.0).travel_mm


def test_unconstrained_optimum_violates_the_limit() -> None:
    res = start_run(design_from_dict(_raw(None, key=None, budget=120)), None)
    assert res.chosen.reached
    assert _travel_400(res.problem, res.chosen.u) > LIMIT_MM


def test_travel_limit_binds_and_is_met(tmp_path: Path) -> None:
    d = design_from_dict(_raw({"t400": TRAVEL}, budget=240))
    res = start_run(d, tmp_path / "r.db")
    c = res.chosen
    assert c.reached, "the constrained run finds a design meeting K, S and the travel"
    spec = res.problem.cost
    K = np.asarray(c.stiffness_N_per_mm)
    assert np.all(np.abs(K - spec.target_stiffness_N_per_mm)
                  <= spec.stiffness_tolerance * spec.target_stiffness_N_per_mm)
    assert c.max_stress_MPa <= spec.design_stress_MPa
    # independently: the requirements checker on the chosen design (search mesh)
    travel = _travel_400(res.problem, c.u)
    assert travel <= LIMIT_MM
    rows = check(res.problem.design_at(c.u), d.requirements)  # type: ignore[arg-type]
    assert [r.status for r in rows] == ["pass"]
    assert rows[0].margin == pytest.approx(c.requirements[0].margin, rel=1e-9, abs=1e-12)
    # it binds: the chosen design sits within 2 % of the limit
    assert 0.0 <= c.requirements[0].margin < 0.02
    # every stored evaluation that met the targets has a passing travel row, and a failing
    # row's evaluation did not count as meeting them
    with RunStore.open(tmp_path / "r.db", readonly=True) as store:
        evs = list(store.evaluations())
    ok = [e for e in evs if e.status == "ok"]
    assert all(len(e.requirements) == 1 for e in ok)
    assert any(e.requirements[0].status == "fail" for e in ok)
    for e in ok:
        if e.requirements[0].status == "fail":
            assert not e.reached
            assert e.requirements[0].margin is not None and e.requirements[0].margin < 0


def test_infeasible_requirement_is_not_reached_with_the_reason(tmp_path: Path) -> None:
    # 8 mm at 400 N needs K ≈ 50 N/mm: incompatible with the 30 N/mm ± 2 % target
    raw = _raw({"t400": {**TRAVEL, "max": 8.0}}, budget=60)
    p = write_design(tmp_path / "d.toml", raw)
    out = subprocess.run([sys.executable, "-m", "inwheel.cli", "optimize", str(p), "--out",
                          str(tmp_path / "r.db"), "--json", str(tmp_path / "r.json"),
                          "--no-plot", "--quiet"], capture_output=True, text=True,
                         env=subprocess_env(), cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "NOT met by any evaluation" in out.stdout
    rec = json.loads((tmp_path / "r.json").read_text())
    opt = rec["optimization"]
    assert opt["targets_met"] is False
    assert opt["requirements_binding"] == "t400"
    # the exact penalty holds the requirement and gives up the stiffness target: the reason
    # printed and in the JSON is the stiffness, with the travel row at its limit
    held = opt["requirements_held"][0]
    assert held["name"] == "t400" and abs(held["margin"]) < 0.05
    assert any(m.startswith("stiffness (") for m in opt["targets_missed"])
    assert "misses: stiffness (" in out.stdout
    K = np.asarray(opt["search_stiffness_N_per_mm"])
    assert np.all(np.abs(K - 30.0) > 0.02 * 30.0)
    assert rec["requirements"][0]["name"] == "t400"
    # runs show says which requirement bound and what was missed
    show = subprocess.run([sys.executable, "-m", "inwheel.cli", "runs", "show",
                           str(tmp_path / "r.db")], capture_output=True, text=True,
                          env=subprocess_env(), cwd=tmp_path, timeout=120)
    assert show.returncode == 0, show.stderr
    assert "t400" in show.stdout and "misses: stiffness (" in show.stdout


def test_margins_survive_resume(tmp_path: Path) -> None:
    d = design_from_dict(_raw({"t400": TRAVEL}, budget=30))
    full = start_run(d, tmp_path / "full.db", evaluations=60)
    start_run(d, tmp_path / "part.db", evaluations=30)
    res = resume_run(tmp_path / "part.db", evaluations=60)
    assert res.chosen.index == full.chosen.index and res.chosen.cost == full.chosen.cost
    with RunStore.open(tmp_path / "full.db", readonly=True) as a, \
            RunStore.open(tmp_path / "part.db", readonly=True) as b:
        ea, eb = list(a.evaluations()), list(b.evaluations())
    assert [e.requirements for e in ea] == [e.requirements for e in eb]
    assert [e.cost for e in ea] == [e.cost for e in eb]
    loaded = load_result(tmp_path / "part.db")
    assert loaded.chosen.requirements == full.chosen.requirements
    con = sqlite3.connect(tmp_path / "part.db")
    n, worst = con.execute("SELECT COUNT(*), MIN(worst) FROM requirements").fetchone()
    con.close()
    assert n == sum(e.status == "ok" for e in eb) and worst == "t400"


def test_store_without_requirements_has_no_table(tmp_path: Path) -> None:
    start_run(design_from_dict(_raw(None, key=None, budget=5)), tmp_path / "r.db")
    con = sqlite3.connect(tmp_path / "r.db")
    names = {r[0] for r in con.execute("SELECT name FROM sqlite_master")}
    con.close()
    assert "requirements" not in names


def test_gradient_refuses_in_one_line() -> None:
    d = design_from_dict(_raw({"t400": TRAVEL}))
    with pytest.raises(InputError) as ei:
        problem_from_design(d, algorithm="gradient", check_bounds=False)
    assert ei.value.field == "optimize.algorithm"
    assert "use algorithm = \"cmaes\"" in str(ei.value) and "\n" not in str(ei.value)


def test_gradient_refusal_on_the_command_line(tmp_path: Path) -> None:
    p = write_design(tmp_path / "d.toml", _raw({"t400": TRAVEL}))
    out = subprocess.run([sys.executable, "-m", "inwheel.cli", "optimize", str(p),
                          "--algorithm", "gradient", "--out", str(tmp_path / "r.db")],
                         capture_output=True, text=True, env=subprocess_env(), cwd=tmp_path,
                         timeout=120)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1
    assert "gradient algorithm does not hold requirements" in out.stderr
    assert not (tmp_path / "r.db").exists()


def test_requirements_file_relative_to_the_design(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "reqs.toml").write_text(
        '[requirements.t400]\nkind = "travel"\nload = 400.0\nmax = 12.85\n', "utf-8")
    p = write_design(tmp_path / "sub" / "d.toml", _raw(None, key="reqs.toml"))
    d = load_design(p)
    prob = problem_from_design(d, check_bounds=False)
    assert prob.constraints is not None and [r.name for r in prob.constraints.items] == ["t400"]
    # written back (the run store's text, --design-out) the list is inline: it stands alone
    again = design_from_dict(tomllib.loads(dumps_design(d)))
    assert again.optimize == d.optimize
    assert again.optimize is not None and again.optimize.requirements == d.optimize.requirements
    with pytest.raises(InputError, match="no requirements file"):
        design_from_dict(_raw(None, key="missing.toml"), tmp_path)


CUSTOM = {"E": 3100.0, "nu": 0.35}  # a material without strengths or fatigue data


@pytest.mark.parametrize(("reqs", "key", "material", "field", "text"), [
    (None, "design", None, "optimize.requirements", "the design has none"),
    ({"r": {"kind": "rolling_fatigue", "revolutions": 1e6}}, "design", CUSTOM,
     "optimize.requirements (r)", "needs material.fatigue_strength"),
    ({"r": {"kind": "stopper", "load": 500.0}, "stopper_gap": 10.0}, "design", CUSTOM,
     "optimize.requirements (r)", "needs material.yield_strength"),
    ({"r": {"kind": "temperature", "temperatures": [40.0]}}, "design", None,
     "optimize.requirements (r)", "needs a stiffness requirement"),
    (None, 3, None, "optimize.requirements", "give \"design\""),
])
def test_refused_before_a_run(reqs: Any, key: Any, material: Any, field: str,
                              text: str) -> None:
    raw = _raw(reqs, key=key)
    if material is not None:
        raw["material"] = material
    with pytest.raises(InputError) as ei:
        problem_from_design(design_from_dict(raw), check_bounds=False)
    assert ei.value.field == field
    assert text in str(ei.value) and "\n" not in str(ei.value)


def test_side_load_and_unknown_data_are_not_constraints() -> None:
    reqs = {"t400": TRAVEL, "side": {"kind": "side_load", "load": 100.0},
            "cor": {"kind": "restitution"}}
    prob = problem_from_design(design_from_dict(_raw(reqs)), check_bounds=False)
    assert prob.constraints is not None
    assert [r.name for r in prob.constraints.items] == ["t400"]
    assert prob.requirements is not None and len(prob.requirements.items) == 3


def test_violation_and_penalty() -> None:
    m = (Margin("a", 0.1, "pass"), Margin("b", -0.05, "fail"), Margin("c", None, "fail"),
         Margin("d", None, "not computed"), Margin("e", None, "pass"))
    assert requirements_violation(m) == pytest.approx(0.05 + 1.0 + 1.0)
    assert Margin("f", -np.inf, "fail").shortfall == HUGE_SHORTFALL
    d = design_from_dict(_raw({"t400": TRAVEL}))
    prob = problem_from_design(d, check_bounds=False)
    spec = prob.cost
    # thesis form: ρ · n_angles · K_d² · v/(1 + v)
    assert requirement_penalty(0.01, spec, 1) == pytest.approx(100.0 * 30.0**2 * 0.01 / 1.01)
    assert requirement_penalty(0.0, spec, 1) == 0.0
    # saturating: a huge violation costs less than an invalid design at the start point
    assert requirement_penalty(HUGE_SHORTFALL, spec, 1) < spec.penalty
    assert spec.penalty == pytest.approx(100.0 * 1 * 30.0**2)


@pytest.mark.slow
def test_bundled_example_meets_its_requirements() -> None:
    # examples/optimize_handtruck_requirements.toml: the §8.1 problem with a stopper, its
    # overload, a dynamic test and a travel limit held (about 20 s for 120 evaluations)
    root = Path(__file__).resolve().parents[2]
    d = load_design(root / "examples" / "optimize_handtruck_requirements.toml")
    res = start_run(d, None, evaluations=120)
    c = res.chosen
    assert c.reached and res.first_reached is not None
    assert {m.name for m in c.requirements} == {"overload", "overload/engage", "dynamic_400N",
                                                "travel_max_load"}
    # the whole list re-checked on the chosen design at the design's own mesh
    assert d.requirements is not None
    rows = check(res.chosen_design(), d.requirements)
    assert all(r.status == "pass" for r in rows)
    # the unconstrained optimum of the same problem fails the dynamic test
    plain = start_run(load_design(root / "examples" / "optimize_handtruck_fixed.toml"), None,
                      evaluations=120)
    dyn = [r for r in check(plain.chosen_design(), d.requirements) if r.name == "dynamic_400N"]
    assert dyn[0].status == "fail"
