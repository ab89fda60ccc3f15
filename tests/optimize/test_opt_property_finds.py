"""Regression tests of what the nightly property run found in the optimizer: CMA-ES failing
inside ``cma`` for one free variable, and a non-finite cost (never stored)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from opt_helpers import small_design

from inwheel.optimize.algorithm import make_algorithm, minimize
from inwheel.optimize.cost import evaluate, penalty_cost
from inwheel.optimize.problem import problem_from_design


# ------------------------------------------------------------------------------------------
# c. CMA-ES with one free variable failed inside cma ("not yet initialized")
@pytest.mark.parametrize("sigma0", [1.0, 0.25])
def test_cmaes_minimizes_one_variable(sigma0: float) -> None:
    def run() -> tuple[np.ndarray, float, int]:
        a = make_algorithm("cmaes", 1, np.array([0.9]), 7, {"sigma0": sigma0})
        assert a.ask().shape[1] == 1
        a = make_algorithm("cmaes", 1, np.array([0.9]), 7, {"sigma0": sigma0})
        return minimize(lambda u: (u[0] - 0.3) ** 2, a, 150)

    u, c, n = run()
    assert n == 150 and abs(u[0] - 0.3) < 1e-3 and c < 1e-6
    u2, c2, _ = run()
    assert u2[0] == u[0] and c2 == c  # the same seed, the same run (resume replays it)


# ------------------------------------------------------------------------------------------
# f. a cost that is not finite is a failed evaluation, never a stored NaN/inf
def test_nonfinite_cost_is_a_failed_evaluation() -> None:
    prob = problem_from_design(small_design(objective="mass"))
    ok = evaluate(prob, np.array(prob.start), 0)
    assert ok.status == "ok" and math.isfinite(ok.cost)
    # a degenerate reference volume: volume / 5e-324 overflows to inf
    degenerate = replace(prob, cost=replace(prob.cost, reference_volume_mm3=5e-324))
    e = evaluate(degenerate, np.array(prob.start), 1)
    assert e.status == "failed" and "cost is not finite" in e.reason, e.reason
    assert e.cost == penalty_cost(np.array(prob.start), np.array(prob.start), degenerate.cost)
    assert math.isfinite(e.cost)


# ------------------------------------------------------------------------------------------
# a far target with a small penalty: an invalid point cost less than every valid design, was
# chosen as the best, and `inwheel optimize` then refused the design it had to write (exit 2)
def test_best_is_the_lowest_cost_valid_design() -> None:
    from inwheel.optimize.runners import summarize

    prob = problem_from_design(small_design(objective="mass"))
    ok = evaluate(prob, np.array(prob.start), 0)
    assert ok.status == "ok"
    invalid = replace(ok, index=1, status="invalid", reason="springs touch",
                      cost=ok.cost / 2)
    res = summarize(prob, [ok, invalid], None, 0.0, "budget")
    assert res.best.index == 0 and res.best.status == "ok"
    assert res.counts == {"ok": 1, "invalid": 1, "failed": 0}
    # with no valid point at all the lowest cost is still reported (nothing better exists)
    only = summarize(prob, [invalid], None, 0.0, "budget")
    assert only.best.index == 1
