"""Optimization verified by a reference model (``inwheel.optimize.verify``, ``optimize
--verify``): the output-space-mapping correction, the loop, the run store and its resume, the
JSON record and the CLI's errors.

The loop is tested without CalculiX against a real reference that differs from the search's
beam model: the beam solver on the same design with a stiffer material (E × 1.15) and a
thinner mid-spring (H_MID × 0.97). Its K/beam and S/beam ratios depend on the design (the
height change acts on bending, not uniformly), so the mapping needs more than one correction
in general. The CalculiX test (``ccx``) runs the plane-stress model on a three-spring wheel."""

from __future__ import annotations

import json
import sqlite3
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from opt_helpers import small_design, small_raw, write_design

from inwheel.cli import main
from inwheel.design import THESIS_READING, Design, design_from_dict, dumps_design
from inwheel.optimize.cost import evaluate, meets_targets
from inwheel.optimize.history import RunStore
from inwheel.optimize.runners import RunResult, settings_of, start_run
from inwheel.optimize.verify import (
    VerifyResult,
    calculix_models,
    check_model,
    corrected,
    load_verification,
    verify_run,
)
from inwheel.response import WheelResponse
from inwheel.solvers import Prepared
from inwheel.solvers.beam import BeamSolver

E_FACTOR = 1.15
MID_FACTOR = 0.97


def loads_design(text: str) -> Design:
    return design_from_dict(tomllib.loads(text))


@dataclass
class PerturbedBeam:
    """The beam solver on a perturbed copy of the design (a real solver standing in for
    CalculiX). ``calls`` counts solves; ``stop_at``: raise KeyboardInterrupt on that solve (a
    killed verification)."""

    name: str = "beam-perturbed"
    calls: int = 0
    stop_at: int | None = None
    designs: list[Design] = field(default_factory=list)

    def prepare(self, design: Design) -> Prepared:
        d = replace(design, material=replace(design.material, E=design.material.E * E_FACTOR))
        d = d.with_changes(**{"spoke.heights.mid":
                              float(design.spoke.heights.resolved()[2]) * MID_FACTOR})
        return BeamSolver().prepare(d)

    def solve(self, prepared: Prepared, *, curve: bool = True,
              torsion: bool = True) -> WheelResponse:
        self.calls += 1
        if self.stop_at is not None and self.calls >= self.stop_at:
            raise KeyboardInterrupt
        self.designs.append(prepared.design)
        return BeamSolver().solve(prepared, curve=curve, torsion=torsion)


@pytest.fixture(scope="module")
def design() -> Design:
    # the thesis's reading: on the as-built default the corrected search of round 1 (K_D
    # over the reference's ~1.16 ratio) meets no design in its 60 evaluations, so the loop
    # stops after one round and the multi-round mechanics go untested
    return small_design(budget=60).with_changes(**THESIS_READING)


@pytest.fixture(scope="module")
def result(design: Design) -> RunResult:
    res = start_run(design, None)
    assert res.chosen.reached               # the beam search meets the targets
    return res


def test_correction_matches_the_reference_at_the_point(result: RunResult) -> None:
    """Zeroth-order output space mapping: with the ratios measured at x_k, the corrected beam
    model equals the reference at x_k (K per angle and S, to rounding), and its cost and
    'reached' are those of the corrected values against the design's own targets."""
    prob = result.problem
    u = result.chosen.u
    ref = PerturbedBeam()
    d = prob.design_at(u)
    r = ref.solve(ref.prepare(d), curve=False, torsion=False)
    beam = evaluate(prob, u)
    Kr = np.asarray(r.stiffness_N_per_mm)
    ratio = Kr / beam.stiffness_N_per_mm
    q = r.max_stress_MPa / beam.max_stress_MPa
    assert np.all(ratio > 1.0)               # E × 1.15, H_MID × 0.97: stiffer overall
    c = corrected(beam, prob, ratio, q)
    np.testing.assert_allclose(c.stiffness_N_per_mm, Kr, rtol=1e-14)
    assert c.max_stress_MPa == pytest.approx(r.max_stress_MPa, rel=1e-14)
    assert c.reached == meets_targets(Kr, r.max_stress_MPa, prob.cost)
    kd, sd = prob.cost.target_stiffness_N_per_mm, prob.cost.design_stress_MPa
    expected = float(np.sum((Kr - kd) ** 2)) + prob.cost.C * (
        (r.max_stress_MPa / sd - 1.0) * np.log(r.max_stress_MPa / sd + 2.0)) ** 2
    assert c.cost == pytest.approx(expected, rel=1e-12)
    # a ratio of one changes nothing
    same = corrected(beam, prob, np.ones_like(ratio), 1.0)
    assert same.cost == pytest.approx(beam.cost, rel=1e-14) and same.reached == beam.reached


@pytest.fixture(scope="module")
def verified(result: RunResult) -> tuple[VerifyResult, int]:
    """The uninterrupted verification of ``result`` and its reference solve count."""
    ref = PerturbedBeam()
    return verify_run(result, ref, budget=4), ref.calls


def test_loop_converges_and_the_reference_confirms(result: RunResult,
                                                   verified: tuple[VerifyResult, int]) -> None:
    v, calls = verified
    assert v.model == "beam-perturbed" and v.confirmed, v.reason
    assert 2 <= len(v.rounds) <= 4 and calls == len(v.rounds)
    prob = result.problem
    assert np.array_equal(v.rounds[0].u, result.chosen.u)        # round 1: the search's best
    for prev, r in zip(v.rounds, v.rounds[1:], strict=False):
        assert not prev.confirmed and not np.array_equal(prev.u, r.u)
        assert r.search_evaluations == prob.budget.evaluations
        # the corrected search met the corrected targets at the point it proposed
        c = corrected(evaluate(prob, r.u), prob, prev.stiffness_ratio, prev.stress_ratio)
        assert c.reached
    for r in v.rounds:
        np.testing.assert_allclose(r.stiffness_ratio,
                                   r.reference_stiffness_N_per_mm / r.beam_stiffness_N_per_mm,
                                   rtol=1e-15)
        assert r.confirmed == meets_targets(r.reference_stiffness_N_per_mm,
                                            r.reference_max_stress_MPa, prob.cost)
    # the verified design, analysed again by the reference, meets the targets
    last = v.design()
    assert last is not None and loads_design(v.rounds[-1].design_toml) == last
    again = PerturbedBeam()
    resp = again.solve(again.prepare(last), curve=False, torsion=False)
    assert meets_targets(np.asarray(resp.stiffness_N_per_mm), resp.max_stress_MPa, prob.cost)
    # and the raw beam model alone does not: it is the correction that got there
    b = BeamSolver()
    raw = b.solve(b.prepare(last), curve=False, torsion=False)
    assert not meets_targets(np.asarray(raw.stiffness_N_per_mm), raw.max_stress_MPa,
                             prob.cost)


def test_json_entries_carry_units(result: RunResult,
                                  verified: tuple[VerifyResult, int]) -> None:
    v = verified[0]
    entries = v.to_json()
    assert len(entries) == len(v.rounds)
    e0, e1 = entries[0], entries[1]
    assert set(e0) == {
        "round", "model", "status", "reason", "confirmed", "variables",
        "beam_stiffness_N_per_mm", "beam_max_stress_MPa", "calculix_stiffness_N_per_mm",
        "calculix_max_stress_MPa", "stiffness_ratio", "stress_ratio",
        "search_target_stiffness_N_per_mm", "search_design_stress_MPa", "search_evaluations",
        "search_wall_s", "calculix_wall_s"}
    kd = result.problem.cost.target_stiffness_N_per_mm
    assert e0["search_target_stiffness_N_per_mm"] == [kd] and e0["search_evaluations"] == 0
    # round 2 searched towards K_d / ratio and S_d / ratio of round 1
    assert e1["search_target_stiffness_N_per_mm"] == pytest.approx(
        [kd / k for k in e0["stiffness_ratio"]], rel=1e-15)
    assert e1["search_design_stress_MPa"] == pytest.approx(
        result.problem.cost.design_stress_MPa / e0["stress_ratio"], rel=1e-15)
    json.dumps(entries, allow_nan=False)


def test_budget_spent_and_not_run(design: Design, result: RunResult) -> None:
    v = verify_run(result, PerturbedBeam(), budget=1)
    assert len(v.rounds) == 1 and not v.confirmed and "budget spent" in v.reason
    missed = start_run(design, None, evaluations=2)
    assert not missed.chosen.reached
    ref = PerturbedBeam()
    v = verify_run(missed, ref)
    assert v.rounds == () and ref.calls == 0 and "did not meet the targets" in v.reason
    assert v.design() is None and v.to_json() == []


def test_killed_verification_resumes_without_rerunning(
        tmp_path: Path, design: Design, result: RunResult,
        verified: tuple[VerifyResult, int]) -> None:
    """Killed in the reference solve of round 2: round 1 is in the store; the resumed
    verification does not run it again and ends where an uninterrupted one ends."""
    full = verified[0]
    assert len(full.rounds) >= 2
    db = tmp_path / "run.db"
    res = result            # the same run, in a store of its own (its search is not redone)
    RunStore.create(db, dumps_design(design), settings_of(res.problem)).close()
    with RunStore.open(db) as store, pytest.raises(KeyboardInterrupt):
        verify_run(res, PerturbedBeam(stop_at=2), budget=4, store=store)
    with RunStore.open(db, readonly=True) as store:
        assert [r.round for r in store.rounds()] == [1]
        assert store.verify_request() == {"model": "beam-perturbed", "budget": 4}
    again = PerturbedBeam()
    with RunStore.open(db) as store:
        v = verify_run(res, again, budget=4, store=store)
    assert again.calls == len(full.rounds) - 1                  # round 1 not re-run
    assert [r.u.tobytes() for r in v.rounds] == [r.u.tobytes() for r in full.rounds]
    assert v.confirmed and v.reason == full.reason
    stored = load_verification(db, res.problem)
    assert stored is not None and stored.confirmed and stored.reason == full.reason
    assert [r.round for r in stored.rounds] == list(range(1, len(full.rounds) + 1))
    # finished: a further resume runs nothing; another model is refused
    third = PerturbedBeam()
    with RunStore.open(db) as store:
        assert verify_run(res, third, budget=4, store=store).confirmed
        assert third.calls == 0
        with pytest.raises(ValueError, match="verification ran with 'beam-perturbed'"):
            verify_run(res, PerturbedBeam(name="other"), store=store)


def test_store_without_verification_table_opens(tmp_path: Path, design: Design) -> None:
    """A store written before the verification table existed: no rounds, and it gains the
    table on the first round."""
    db = tmp_path / "run.db"
    res = start_run(design, db, evaluations=60)
    con = sqlite3.connect(db)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    con.close()
    assert "verification" not in tables
    assert load_verification(db, res.problem) is None
    with RunStore.open(db) as store:
        assert store.rounds() == []
        verify_run(res, PerturbedBeam(), budget=1, store=store)
    with RunStore.open(db, readonly=True) as store:
        assert len(store.rounds()) == 1 and store.rounds()[0].model == "beam-perturbed"


def test_model_names() -> None:
    assert "calculix" in calculix_models() and "calculix-onepiece-3d" in calculix_models()
    assert "beam" not in calculix_models()
    assert check_model("calculix-onepiece") == "calculix-onepiece"
    with pytest.raises(ValueError, match="not a CalculiX model"):
        check_model("beam")
    with pytest.raises(ValueError, match="Did you mean 'calculix-3d'"):
        check_model("calculix-3e")


@pytest.fixture()
def design_file(tmp_path: Path) -> Path:
    return write_design(tmp_path / "d.toml", small_raw(budget=6))


@pytest.mark.parametrize("tail, words", [
    (["--verify", "beam"], "--verify: 'beam' is not a CalculiX model"),
    (["--verify", "calculx"], "Did you mean 'calculix'?"),
    (["--verify", "calculix", "--verify-budget", "0"], "--verify-budget: must be at least 1"),
    (["--verify-budget", "3"], "--verify-budget: --verify-budget needs --verify MODEL"),
    (["--verify", "calculix", "--n-spokes", "6,7"], "--verify: --verify verifies one run"),
])
def test_cli_errors_before_any_work(tmp_path: Path, design_file: Path, tail: list[str],
                                    words: str, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["optimize", str(design_file), "--out", str(tmp_path / "r.db"), *tail])
    err = capsys.readouterr().err
    assert rc == 2 and words in err and err.count("\n") == 1, err
    assert not (tmp_path / "r.db").exists()


def test_cli_one_piece_needs_fixed_joints(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    raw = small_raw(budget=6)
    raw["joints"]["hub"] = "revolute"
    raw["joints"]["pin_radius"] = 2.0
    d = write_design(tmp_path / "d.toml", raw)
    rc = main(["optimize", str(d), "--out", str(tmp_path / "r.db"), "--verify",
               "calculix-onepiece"])
    err = capsys.readouterr().err
    assert rc == 2 and "joints.hub" in err and "fixed joints" in err and err.count("\n") == 1
    assert not (tmp_path / "r.db").exists()


def test_cli_json_without_verify(tmp_path: Path, design_file: Path) -> None:
    out = tmp_path / "r.json"
    assert main(["optimize", str(design_file), "--out", str(tmp_path / "r.db"), "--quiet",
                 "--no-plot", "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["verified_by"] is None and rec["verification"] == []
    assert rec["verification_confirmed"] is None and rec["verification_wall_s"] is None
    assert "optimization" in rec and rec["evaluations"] == 6     # the existing keys stay


# ------------------------------------------------------------------------------------------
def _three_springs(tmp_path: Path) -> Path:
    """A three-spring fixed wheel on a coarse search mesh (beam 12 elements, one angle): the
    plane-stress CalculiX model solves it in about 20 s."""
    raw: dict[str, Any] = small_raw(budget=120)
    raw["wheel"]["n_spokes"] = 3
    raw["load"].update({"value": 60.0, "max_load": 120.0, "target_stiffness": 12.0,
                        "design_stress": 25.0, "angles": 1})
    raw["mesh"]["elements"] = 40
    # `calculix` is plane-stress springs clamped to rigid bodies: the thesis's beam reading
    raw["mesh"].update({"width": "plane", "curved_stress": False})
    raw.setdefault("joints", {})["clamp"] = "embedded"
    return write_design(tmp_path / "three.toml", raw)


@pytest.mark.ccx
@pytest.mark.slow
def test_cli_verify_with_calculix(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``calculix`` (plane-stress springs between rigid bodies) agrees with the beam model
    within 2 % in K (docs/calculix.md, the plane-vs-beam tolerance; here also the search
    mesh's 12 elements), so it confirms the beam search's result in round 1; the round is in
    the store, in ``runs show``, in the JSON; a resume does not run CalculiX again."""
    d = _three_springs(tmp_path)
    db, js, best = tmp_path / "r.db", tmp_path / "r.json", tmp_path / "best.toml"
    assert main(["optimize", str(d), "--out", str(db), "--verify", "calculix", "--no-plot",
                 "--json", str(js), "--design-out", str(best)]) == 0
    cap = capsys.readouterr()
    assert "verify round 1/4: calculix: mesh" in cap.err            # ccx progress
    assert "verification: CONFIRMED" in cap.out and "confirmed by calculix" in cap.out
    rec = json.loads(js.read_text())
    assert rec["verified_by"] == "calculix" and rec["verification_confirmed"] is True
    (r1,) = rec["verification"]
    assert r1["confirmed"] and r1["calculix_wall_s"] > 0
    kb, kc = r1["beam_stiffness_N_per_mm"][0], r1["calculix_stiffness_N_per_mm"][0]
    assert kc == pytest.approx(kb, rel=0.02)
    assert abs(kc - 12.0) <= 0.02 * 12.0 and r1["calculix_max_stress_MPa"] <= 25.0
    with RunStore.open(db, readonly=True) as store:
        (stored,) = store.rounds()
    assert stored.model == "calculix" and stored.wall_s == r1["calculix_wall_s"]
    assert loads_design(best.read_text()) == loads_design(stored.design_toml)
    assert main(["runs", "show", str(db)]) == 0
    shown = capsys.readouterr().out
    assert "verification by calculix" in shown and "round 1: beam K" in shown
    # resume: the stored round is taken, CalculiX does not run (no progress events)
    assert main(["optimize", "--resume", str(db), "--no-plot", "--json", str(js)]) == 0
    cap = capsys.readouterr()
    assert "calculix: mesh" not in cap.err and "verification: CONFIRMED" in cap.out
    assert json.loads(js.read_text())["verification"] == rec["verification"]


@pytest.mark.slow
def test_module_docstring_example(monkeypatch: pytest.MonkeyPatch) -> None:
    import doctest

    import inwheel.optimize.verify as mod

    monkeypatch.chdir(Path(__file__).resolve().parents[2])
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0
