"""Optimization of a wheel design: the thesis's cost (docs/thesis.md §4) and its constrained forms,
adaptive simulated annealing, CMA-ES and differential evolution behind one ask/tell
interface, a SQLite run store that survives interruption, serial / process-pool / Dask
evaluation, and the spring-count study. Guide: ``docs/optimize.md``.

    >>> from inwheel import load_design
    >>> from inwheel.optimize import start_run
    >>> d = load_design("examples/optimize_handtruck_fixed.toml")   # K_D 30 N/mm, S_D 30 MPa
    >>> res = start_run(d, None, algorithm="cmaes", seed=1, evaluations=60)  # None: no store
    >>> e = res.chosen                     # the lowest-cost evaluation meeting the targets
    >>> e.reached, f"{e.mean_stiffness_N_per_mm:.1f} N/mm", f"{e.max_stress_MPa:.1f} MPa"
    (True, '29.5 N/mm', '27.7 MPa')
    >>> best = res.chosen_design()         # a Design, ready for analyze() or save_design()

Give a path instead of ``None`` to commit every evaluation to a SQLite run store that
``resume_run`` continues after an interruption.
"""

from __future__ import annotations

from inwheel.optimize.algorithm import Algorithm, make_algorithm, minimize
from inwheel.optimize.cost import (
    Evaluation,
    evaluate,
    meets_targets,
    stiffness_cost,
    stress_cost,
    thesis_cost,
)
from inwheel.optimize.history import RunStore, check_store
from inwheel.optimize.problem import Budget, CostSpec, Problem, Tie, Variable, problem_from_design
from inwheel.optimize.runners import (
    DaskExecutor,
    PoolExecutor,
    Progress,
    RunResult,
    SerialExecutor,
    load_result,
    make_executor,
    resume_run,
    run,
    start_run,
)

__all__ = [
    "Algorithm", "Budget", "CostSpec", "DaskExecutor", "Evaluation", "PoolExecutor", "Problem",
    "Progress", "RunResult", "RunStore", "SerialExecutor", "Tie", "Variable", "check_store",
    "evaluate", "load_result", "make_algorithm", "make_executor", "meets_targets", "minimize",
    "problem_from_design", "resume_run", "run", "start_run", "stiffness_cost", "stress_cost",
    "thesis_cost",
]
