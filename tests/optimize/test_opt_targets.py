"""thesis §8.1 and §8.3 targets reached by the optimizer (slow: full beam meshes), each result
checked independently with ``inwheel.solvers.analyze``."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from opt_helpers import EXAMPLES

from inwheel.design import THESIS_READING, load_design
from inwheel.optimize.problem import problem_from_design, with_budget
from inwheel.optimize.runners import run
from inwheel.solvers import analyze

pytestmark = pytest.mark.slow


#: the thesis's reading (embedded clamp, plane stress, straight-bar stress)
THESIS = THESIS_READING


def _solve(example: str, algorithm: str, budget: int, stop: bool,
           reading: dict[str, object] | None = None) -> tuple[object, object]:
    d = load_design(EXAMPLES / example).with_changes(**(reading or {}))
    prob = with_budget(problem_from_design(d, algorithm=algorithm), budget)
    prob = replace(prob, budget=replace(prob.budget, stop_when_reached=stop))
    res = run(prob)
    return res, analyze(res.chosen_design(), curve=False, torsion=False)


@pytest.mark.parametrize("algorithm", ["anneal", "cmaes", "de"])
def test_spec_8_1_fixed_joint_targets(algorithm: str) -> None:
    res, resp = _solve("optimize_handtruck_fixed.toml", algorithm, 1500, stop=True)
    K = resp.stiffness_N_per_mm
    assert np.all(np.abs(K - 30.0) <= 0.02 * 30.0), K
    assert resp.max_stress_MPa <= 30.0
    assert res.chosen.reached


def test_spec_8_3_revolute_targets() -> None:
    # the thesis's §8.3 problem in the thesis's reading; at the as-built default (real width,
    # curved-bar stress) CMA-ES ended at K = 149.1 N/mm in 1500 evaluations (open, see
    # docs/optimize.md)
    res, resp = _solve("optimize_handtruck_revolute.toml", "cmaes", 1500, stop=True,
                       reading=THESIS)
    K = resp.stiffness_N_per_mm
    assert np.all(np.abs(K - 135.0) <= 0.02 * 135.0), K
    assert resp.max_stress_MPa <= 30.0


def test_spec_8_1_thesis_cost_converges_to_both_targets() -> None:
    # run the whole budget: CMA-ES drives the thesis cost to ~0, i.e. K = K_d and S = S_d
    res, resp = _solve("optimize_handtruck_fixed.toml", "cmaes", 600, stop=False)
    assert res.best.cost < 1e-3
    assert np.all(np.abs(resp.stiffness_N_per_mm - 30.0) <= 0.002 * 30.0)
    assert abs(resp.max_stress_MPa - 30.0) <= 0.01 * 30.0
