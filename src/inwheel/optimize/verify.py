"""An optimization verified by a reference model (CalculiX): output space mapping.

The beam search is fast but is not the wheel a user cuts (the one-piece wheel is stiffer, the
real width stiffens it again, ``docs/calculix.md``). :func:`verify_run` takes the search's
result and evaluates it with the reference model. If the reference misses the targets, the
beam model is corrected by what the reference measured and searched again::

    round k:  K_ref,i(x_k), S_ref(x_k)             the reference at the current point
              r_i = K_ref,i / K_beam,i(x_k)         per load angle i
              q   = S_ref / S_beam(x_k)
    search:   the beam search from x_k with the corrected model
              K_i(x) = r_i · K_beam,i(x),  S(x) = q · S_beam(x)
              against the design's own targets (equivalently: the raw beam model towards
              K_d / r_i at each angle and S_d / q), same algorithm, seed and budget
    → x_{k+1}, the next round

until the reference confirms the targets (|K_ref,i − K_d| ≤ tol · K_d at every angle and
S_ref ≤ S_d), a reference solve fails, the corrected search finds no point meeting the
corrected targets, or ``budget`` reference runs are spent. The correction is the latest
round's ratio (zeroth-order output space mapping: the corrected model equals the reference
at the current point), not a product over rounds: each ratio is measured against the raw
beam model.

Every reference evaluation is committed to the run store (``verification`` table of
:mod:`inwheel.optimize.history`) as it finishes; a killed verification resumes from the
stored rounds without re-running them (the corrected searches are deterministic in the
seed and replayed; they cost beam evaluations only). Guide: ``docs/optimize.md``.

    >>> from inwheel import load_design
    >>> from inwheel.optimize import start_run
    >>> from inwheel.optimize.verify import verify_run
    >>> d = load_design("examples/optimize_handtruck_fixed.toml")
    >>> res = start_run(d, None, evaluations=60)
    >>> v = verify_run(res, "beam")          # a CalculiX model in practice ("calculix", ...)
    >>> v.confirmed, len(v.rounds)           # the beam model confirms itself in one round
    (True, 1)
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from inwheel.design import Design, dumps_design
from inwheel.errors import (
    ConvergenceError,
    InputError,
    InwheelError,
    MissingDependencyError,
)
from inwheel.optimize.cost import (
    Evaluation,
    evaluate,
    meets_targets,
    objective_cost,
    requirement_penalty,
)
from inwheel.optimize.history import RunStore, VerificationRound
from inwheel.optimize.problem import Budget, FloatArray, Problem
from inwheel.optimize.runners import Progress, RunResult, run

log = logging.getLogger(__name__)

DEFAULT_BUDGET = 4
"""Reference (CalculiX) runs at most, the first included."""


def calculix_models() -> tuple[str, ...]:
    """The registered solver names that are CalculiX models (what ``--verify`` accepts)."""
    from inwheel.solvers import REGISTRY

    return tuple(n for n in REGISTRY if n.startswith("calculix"))


def check_model(name: str, flag: str = "--verify") -> str:
    """``name`` if it is a registered CalculiX model, else an :class:`InputError` naming
    ``flag`` and the models to choose from."""
    import difflib

    from inwheel.solvers import REGISTRY

    models = calculix_models()
    if name in models:
        return name
    if name in REGISTRY:
        raise InputError(f"{name!r} is not a CalculiX model; verification needs one of "
                         f"{', '.join(models)}", flag)
    close = difflib.get_close_matches(name, models, n=1)
    hint = f" Did you mean {close[0]!r}?" if close else ""
    raise InputError(f"unknown model {name!r}; choose one of {', '.join(models)}.{hint}", flag)


# ------------------------------------------------------------------------------------------
# the corrected beam model
def corrected(e: Evaluation, problem: Problem, stiffness_ratio: FloatArray,
              stress_ratio: float) -> Evaluation:
    """Evaluation ``e`` of the raw beam model as the corrected model sees it: K_i · r_i and
    S · q, the fluctuation of the corrected K, and the cost and ``reached`` recomputed for the
    problem's own targets. Invalid and failed evaluations are returned as they are."""
    if e.status != "ok":
        return e
    K = np.asarray(e.stiffness_N_per_mm, dtype=float) * np.asarray(stiffness_ratio)
    S = float(e.max_stress_MPa) * stress_ratio
    fl = float((K.max() - K.min()) / K.mean())
    v_r = e.requirements_violation  # requirements: the beam model's margins, uncorrected
    cost = objective_cost(K, S, fl, e.volume_mm3, problem.cost) + \
        requirement_penalty(v_r, problem.cost, problem.design.load.angles)
    return replace(e, stiffness_N_per_mm=K, max_stress_MPa=S, fluctuation=fl, cost=cost,
                   reached=meets_targets(K, S, problem.cost) and v_r == 0.0)


@dataclass
class CorrectedExecutor:
    """Evaluate in this process with the corrected beam model (see :func:`corrected`)."""

    stiffness_ratio: FloatArray
    stress_ratio: float
    name: str = "serial (corrected beam)"

    def run(self, problem: Problem, items: Sequence[tuple[int, FloatArray]]
            ) -> Iterator[Evaluation]:
        for i, u in items:
            yield corrected(evaluate(problem, u, i), problem, self.stiffness_ratio,
                            self.stress_ratio)

    def close(self) -> None:
        pass


def search_problem(problem: Problem, start: FloatArray,
                   evaluations: int | None = None) -> Problem:
    """The problem of a corrected search: the same problem started from ``start`` with a
    budget of ``evaluations`` (default: the problem's own evaluation budget, else 1500) and no
    wall-time or target-cost limit, so that the search is a deterministic function of the
    seed and replays exactly on resume."""
    n = evaluations or problem.budget.evaluations or 1500
    return replace(problem, start=tuple(float(v) for v in start),
                   budget=Budget(evaluations=n, wall_s=None, target_cost=None,
                                 stop_when_reached=problem.budget.stop_when_reached))


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class VerifyProgress:
    """A progress event of :func:`verify_run`: ``stage`` ``search`` (the corrected beam
    search of round ``round`` starts), ``reference`` (an event of the reference solve,
    ``detail`` its text), ``round`` (a round finished, ``detail`` its summary) or ``done``.
    :meth:`line` is one line for a terminal."""

    stage: str
    round: int
    budget: int
    detail: str = ""

    def line(self) -> str:
        if self.stage == "done":
            return f"verification: {self.detail}"
        return f"verify round {self.round}/{self.budget}: {self.detail}"


@dataclass(frozen=True)
class VerifyResult:
    """The outcome of a verification. ``model``: the reference's name; ``rounds``: every
    reference evaluation in order; ``confirmed``: the last round's reference meets the
    targets; ``reason``: why it stopped; ``search_evaluations``: beam evaluations of the
    corrected searches in all."""

    problem: Problem
    model: str
    budget: int
    rounds: tuple[VerificationRound, ...]
    confirmed: bool
    reason: str

    @property
    def wall_s(self) -> float:
        """Reference solves and corrected searches, summed over the rounds (s)."""
        return float(sum(r.wall_s + r.search_wall_s for r in self.rounds))

    @property
    def reference_wall_s(self) -> float:
        return float(sum(r.wall_s for r in self.rounds))

    @property
    def search_evaluations(self) -> int:
        return int(sum(r.search_evaluations for r in self.rounds))

    def design(self) -> Design | None:
        """The last round's design (the verified design, confirmed or not), at the design's
        own mesh; None when no round ran."""
        if not self.rounds:
            return None
        return self.problem.design_at(self.rounds[-1].u, final=True)

    def to_json(self) -> list[dict[str, Any]]:
        """One entry per round (the ``verification`` list of ``optimize --json``)."""
        prev: tuple[VerificationRound | None, ...] = (None, *self.rounds[:-1])
        return [round_json(r, self.problem, p)
                for r, p in zip(self.rounds, prev[:len(self.rounds)], strict=True)]


def _fin(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def round_json(r: VerificationRound, problem: Problem,
               previous: VerificationRound | None = None) -> dict[str, Any]:
    """A round as JSON: the beam and the reference K per angle and S, the correction ratios
    it measured, the targets of the corrected search that proposed it (the design's own
    targets in round 1), wall times."""
    spec = problem.cost
    kd, sd = spec.target_stiffness_N_per_mm, spec.design_stress_MPa
    if previous is None:
        tk = [kd] * problem.design.load.angles
        ts = sd
    else:
        tk = [kd / float(v) for v in previous.stiffness_ratio]
        ts = sd / previous.stress_ratio
    return {
        "round": r.round, "model": r.model, "status": r.status, "reason": r.reason,
        "confirmed": r.confirmed,
        "variables": {v.name: float(x) for v, x in zip(problem.variables, r.x, strict=True)},
        "beam_stiffness_N_per_mm": [float(k) for k in r.beam_stiffness_N_per_mm],
        "beam_max_stress_MPa": _fin(r.beam_max_stress_MPa),
        "calculix_stiffness_N_per_mm": [float(k) for k in r.reference_stiffness_N_per_mm],
        "calculix_max_stress_MPa": _fin(r.reference_max_stress_MPa),
        "stiffness_ratio": [float(k) for k in r.stiffness_ratio],
        "stress_ratio": _fin(r.stress_ratio),
        "search_target_stiffness_N_per_mm": [float(k) for k in tk],
        "search_design_stress_MPa": float(ts),
        "search_evaluations": r.search_evaluations,
        "search_wall_s": r.search_wall_s,
        "calculix_wall_s": r.wall_s,
    }


def round_line(r: VerificationRound) -> str:
    """One line of text for a finished round."""
    if r.status != "ok":
        return f"{r.model} failed: {r.reason}"
    kb = ", ".join(f"{k:.2f}" for k in r.beam_stiffness_N_per_mm)
    kr = ", ".join(f"{k:.2f}" for k in r.reference_stiffness_N_per_mm)
    return (f"beam K [{kb}] N/mm, S {r.beam_max_stress_MPa:.2f} MPa; {r.model} K [{kr}] "
            f"N/mm, S {r.reference_max_stress_MPa:.2f} MPa "
            f"({'confirmed' if r.confirmed else 'missed'}; {r.wall_s:.1f} s)")


def _resolve(reference: str | Any, reference_options: dict[str, Any] | None) -> Any:
    from inwheel.solvers import get_solver

    if isinstance(reference, str):
        return get_solver(reference, **(reference_options or {}))
    return reference


def check_reference(problem: Problem, u: FloatArray | Sequence[float], reference: str | Any,
                    reference_options: dict[str, Any] | None = None) -> Any:
    """The reference solver, its support for the design checked at point ``u`` (``prepare``:
    geometry and model checks, no meshing or solving; for CalculiX also that ccx is
    installed). An :class:`InputError` or :class:`MissingDependencyError` before any work."""
    solver = _resolve(reference, reference_options)
    solver.prepare(problem.design_at(np.asarray(u, dtype=float), final=True))
    if solver.name.startswith("calculix"):
        from inwheel.calculix.run import find_ccx

        find_ccx(getattr(getattr(solver, "options", None), "executable", None))
    return solver


def _reference_eval(solver: Any, design: Design
                    ) -> tuple[FloatArray, float, str, str, float]:
    """(K per angle, S, status, reason, wall s) of the reference at ``design``."""
    t0 = time.perf_counter()
    try:
        resp = solver.solve(solver.prepare(design), curve=False, torsion=False)
    except MissingDependencyError:
        raise
    except (ConvergenceError, InputError, InwheelError, ArithmeticError,
            np.linalg.LinAlgError) as exc:
        return np.zeros(0), math.nan, "failed", f"{type(exc).__name__}: {exc}", \
            time.perf_counter() - t0
    K = np.asarray(resp.stiffness_N_per_mm, dtype=float)
    S = float(resp.max_stress_MPa)
    wall = time.perf_counter() - t0
    if not (K.size and np.all(np.isfinite(K)) and np.all(K > 0) and math.isfinite(S)):
        return K, S, "failed", f"non-physical result (K = {K.tolist()}, S = {S})", wall
    return K, S, "ok", "", wall


def verify_run(result: RunResult, reference: str | Any, *, budget: int = DEFAULT_BUDGET,
               store: RunStore | None = None, search_evaluations: int | None = None,
               reference_options: dict[str, Any] | None = None,
               progress: Callable[[VerifyProgress], None] | None = None,
               search_progress: Callable[[int, Progress], None] | None = None
               ) -> VerifyResult:
    """Verify the run ``result`` with the ``reference`` model (a registry name, e.g.
    ``"calculix-onepiece"``, or a solver object; ``reference_options`` are passed to
    :func:`~inwheel.solvers.get_solver`) and correct the beam search by output space mapping
    until the reference confirms the targets or ``budget`` reference runs are spent (module
    docstring).

    The first round evaluates ``result.chosen``, and only if it meets the targets in the beam
    model (else nothing runs: ``reason`` says so). ``store``: a writable run store of that run;
    every round is committed to it, and rounds already stored are taken from it, not re-run
    (their model must be ``reference``'s). ``search_evaluations``: budget of each corrected
    search (default: the problem's). ``progress`` gets :class:`VerifyProgress` events,
    ``search_progress`` (round, :class:`~inwheel.optimize.runners.Progress`) the corrected
    searches' evaluations."""
    if not (isinstance(budget, int) and not isinstance(budget, bool) and budget >= 1):
        raise InputError(f"the verification budget must be a whole number ≥ 1 (reference "
                         f"runs, the first included), got {budget!r}", "--verify-budget")
    problem = result.problem
    solver = _resolve(reference, reference_options)
    model = str(solver.name)
    stored = store.rounds() if store is not None else []
    for r in stored:
        if r.model != model:
            raise InputError(f"{store.path if store else 'store'}: its verification ran with "
                             f"{r.model!r}, not {model!r}; give --verify {r.model} to carry "
                             "it on, or start a new run", "--verify")
    rounds: list[VerificationRound] = []

    def done(confirmed: bool, reason: str) -> VerifyResult:
        if store is not None and not store.readonly and rounds:
            store.set_verify_request(model, budget, reason)
        if progress is not None:
            progress(VerifyProgress("done", len(rounds), budget, reason))
        log.info("verification with %s: %s after %d rounds", model, reason, len(rounds))
        return VerifyResult(problem, model, budget, tuple(rounds), confirmed, reason)

    if not result.chosen.reached:
        return done(False, "not run: the beam search did not meet the targets")
    if store is not None and not store.readonly:
        store.set_verify_request(model, budget)

    u = np.asarray(result.chosen.u, dtype=float)
    n_search, t_search = 0, 0.0
    k = 0
    while True:
        k += 1
        if k <= len(stored):
            r = stored[k - 1]
            if not np.array_equal(r.u, u):
                raise InputError(f"{store.path if store else 'store'}: stored verification "
                                 f"round {k} is not the point this run proposes (another "
                                 "inwheel version or settings); it cannot be resumed "
                                 "faithfully", "--resume")
            log.info("verification round %d taken from the store", k)
        else:
            design = problem.design_at(u, final=True)
            if progress is not None:
                progress(VerifyProgress("reference", k, budget, f"{model} on the design of "
                                        f"round {k}"))
            if progress is not None and hasattr(solver, "progress"):
                def relay(ev: Any, k: int = k) -> None:
                    progress(VerifyProgress("reference", k, budget, ev.line()))

                solver.progress = relay
            Kr, Sr, status, reason, wall = _reference_eval(solver, design)
            beam = evaluate(problem, u, -1)
            Kb = np.asarray(beam.stiffness_N_per_mm, dtype=float)
            Sb = float(beam.max_stress_MPa)
            if status == "ok" and (beam.status != "ok" or Kb.size != Kr.size):
                status, reason = "failed", (f"the beam model gives {beam.status} "
                                            f"({beam.reason}) with {Kb.size} angles against "
                                            f"the reference's {Kr.size}")
            ok = status == "ok"
            r = VerificationRound(
                k, model, u.copy(), problem.to_real(u), dumps_design(design), Kb, Sb, Kr, Sr,
                Kr / Kb if ok else np.zeros(0), Sr / Sb if ok else math.nan, status, reason,
                ok and meets_targets(Kr, Sr, problem.cost), n_search, t_search, wall)
            if store is not None:
                store.add_round(r)
        rounds.append(r)
        if progress is not None:
            progress(VerifyProgress("round", k, budget, round_line(r)))
        if r.status != "ok":
            return done(False, f"{model} failed in round {k}: {r.reason}")
        if r.confirmed:
            return done(True, f"{model} confirms the targets (round {k})")
        if k >= budget:
            return done(False, f"verification budget spent ({budget} {model} runs)")

        # the corrected search from the current point
        if progress is not None:
            tk = ", ".join(f"{problem.cost.target_stiffness_N_per_mm / v:.2f}"
                           for v in r.stiffness_ratio)
            progress(VerifyProgress(
                "search", k + 1, budget, f"beam search towards K [{tk}] N/mm, S <= "
                f"{problem.cost.design_stress_MPa / r.stress_ratio:.2f} MPa (corrected by "
                f"{model}'s round {k})"))
        sp = search_problem(problem, u, search_evaluations)
        cb = None if search_progress is None else (lambda p, k=k: search_progress(k + 1, p))
        t0 = time.perf_counter()
        sres = run(sp, None, CorrectedExecutor(r.stiffness_ratio, r.stress_ratio), cb)
        t_search = time.perf_counter() - t0
        n_search = sres.evaluations
        if not sres.chosen.reached:
            return done(False, f"the corrected beam search after round {k} found no design "
                               "meeting the corrected targets (the box may not allow them)")
        u = np.asarray(sres.chosen.u, dtype=float)


def load_verification(path: Any, problem: Problem) -> VerifyResult | None:
    """The verification stored in a run store (read-only), or None if it has none."""
    with RunStore.open(path, readonly=True) as store:
        req = store.verify_request()
        rounds = store.rounds()
    if req is None and not rounds:
        return None
    model = rounds[0].model if rounds else str(req["model"] if req else "?")
    budget = int(req["budget"]) if req else len(rounds)
    confirmed = bool(rounds) and rounds[-1].confirmed
    if req is not None and isinstance(req.get("stopped"), str):
        reason = str(req["stopped"])
    elif confirmed:
        reason = f"{model} confirms the targets (round {len(rounds)})"
    elif rounds and rounds[-1].status != "ok":
        reason = f"{model} failed in round {len(rounds)}: {rounds[-1].reason}"
    elif len(rounds) >= budget:
        reason = f"verification budget spent ({budget} {model} runs)"
    else:
        reason = ("unfinished (still running, or killed: carry it on with inwheel optimize "
                  "--resume RUN.db)")
    return VerifyResult(problem, model, budget, tuple(rounds), confirmed, reason)


__all__ = ["DEFAULT_BUDGET", "CorrectedExecutor", "VerifyProgress", "VerifyResult",
           "calculix_models", "check_model", "check_reference", "corrected",
           "load_verification", "round_json", "round_line", "search_problem", "verify_run"]
