"""The cost of a design (docs/thesis.md §4, thesis eq. 3.11–3.13) and its constrained forms, and the
evaluation of one point of a :class:`~inwheel.optimize.problem.Problem`.

Thesis form (``objective = "thesis"``)::

    stiffness_cost = Σ_i (K_i − K_d)²                        over the load angles i
    stress_cost    = [ (S/S_d − 1) · ln(S/S_d + 2) ]²
    cost           = stiffness_cost + C · stress_cost

Constrained forms (``stress``, ``mass``, ``fluctuation``): minimize f subject to
|K_i − K_d| ≤ tol·K_d at every angle and S ≤ S_d, as an exact penalty::

    cost = f + ρ · (v_K + v_S),   v_K = max(0, max_i |K_i − K_d|/K_d − tol),
                                  v_S = max(0, S/S_d − 1)

with f = S/S_d (stress), spring volume / the start design's (mass), or the fluctuation in
percent (fluctuation). ρ (``penalty_weight``, default 100) is large enough that a 1 %
violation outweighs any gain in f the box offers in practice.

Requirements as constraints (``optimize.requirements``, ``docs/optimize.md``): every valid
evaluation also computes the rows of the test list's beam-model kinds
(:func:`inwheel.requirements.checks.loop_rows`) and their violation
v_R = Σ_rows max(0, −margin), a row that fails without a margin or is not computed counting 1
(a 100 % shortfall). It enters as one more penalty, exact near the constraint and saturating
far from it::

    constrained forms:  cost = f + ρ · (v_K + v_S + φ(v_R))
    thesis form:        cost = thesis cost + ρ · n_angles · K_d² · φ(v_R),   φ(v) = v/(1 + v)

(n_angles · K_d² is the thesis cost's own scale: the default C). φ'(0) = 1, so a small
violation costs what the exact penalty ρ·v_R would; φ < 1, so a design failing its
requirements by a lot (a Miner's sum of 180 against 1) never costs more than an invalid design
(ρ · n_angles · K_d² and 1e4 are the default penalties), which would steer the search into the
invalid part of the box. An evaluation meets the targets only when v_R = 0 as well.

Invalid or failed evaluations (geometry rejected, Newton not converged, non-finite result,
a cost that is not finite, e.g. overflowing its squares) are recorded with their reason and
cost ``penalty · (1 + d²)``, d the unit-box distance from the start design: worse than any
sensible design, and still pointing back towards the valid region so that CMA-ES and
annealing are not left on a flat plateau.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import ConvergenceError, InputError
from inwheel.optimize.problem import CostSpec, Problem, springs_volume

if TYPE_CHECKING:
    from inwheel.response import WheelResponse
    from inwheel.solvers import Prepared

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
Status = Literal["ok", "invalid", "failed"]


def stiffness_cost(K: FloatArray, K_d: float) -> float:
    """Σ_i (K_i − K_d)² (N²/mm²)."""
    k = np.asarray(K, dtype=float)
    return float(np.sum((k - K_d) ** 2))


def stress_cost(S: float, S_d: float) -> float:
    """[(S/S_d − 1) · ln(S/S_d + 2)]² (dimensionless)."""
    r = S / S_d
    return ((r - 1.0) * math.log(r + 2.0)) ** 2


def thesis_cost(K: FloatArray, S: float, K_d: float, S_d: float, C: float) -> float:
    """Thesis eq. 3.13: stiffness_cost + C · stress_cost."""
    return stiffness_cost(K, K_d) + C * stress_cost(S, S_d)


def violations(K: FloatArray, S: float, spec: CostSpec) -> tuple[float, float]:
    """(v_K, v_S): how far the stiffness and stress constraints are exceeded (relative)."""
    kd = spec.target_stiffness_N_per_mm
    dk = float(np.max(np.abs(np.asarray(K) - kd))) / kd
    return max(0.0, dk - spec.stiffness_tolerance), max(0.0, S / spec.design_stress_MPa - 1.0)


def meets_targets(K: FloatArray, S: float, spec: CostSpec) -> bool:
    """|K_i − K_d| ≤ tol·K_d at every angle and S ≤ S_d."""
    vk, vs = violations(K, S, spec)
    return vk == 0.0 and vs == 0.0


def objective_cost(K: FloatArray, S: float, fluctuation: float, volume: float,
                   spec: CostSpec) -> float:
    """The cost of a valid design for ``spec.objective``."""
    if spec.objective == "thesis":
        return thesis_cost(K, S, spec.target_stiffness_N_per_mm, spec.design_stress_MPa, spec.C)
    if spec.objective == "stress":
        f = S / spec.design_stress_MPa
    elif spec.objective == "mass":
        f = volume / spec.reference_volume_mm3
    else:
        f = 100.0 * fluctuation
    vk, vs = violations(K, S, spec)
    return f + spec.penalty_weight * (vk + vs)


class Margin(NamedTuple):
    """One requirement row of an evaluation: its ``name`` (``NAME`` or ``NAME/part``),
    relative ``margin`` (None when it has none) and ``status`` (pass, fail, not computed)."""

    name: str
    margin: float | None
    status: str

    @property
    def shortfall(self) -> float:
        """max(0, −margin); 1 for a fail without a margin or a row not computed;
        :data:`HUGE_SHORTFALL` for a margin that is not finite (an infinite fatigue damage)."""
        if self.status == "pass":
            return 0.0
        if self.margin is None:
            return 1.0
        if not math.isfinite(self.margin):
            return HUGE_SHORTFALL
        return max(0.0, -self.margin)


#: the shortfall of a row whose margin is not finite (finite, so that every cost stays finite)
HUGE_SHORTFALL = 1e9


def requirements_violation(margins: tuple[Margin, ...]) -> float:
    """v_R = Σ shortfalls (0 when every row passes)."""
    return float(sum(m.shortfall for m in margins))


def requirement_penalty(violation: float, spec: CostSpec, n_angles: int) -> float:
    """The cost added for a requirements violation v_R: ρ · scale · v_R / (1 + v_R) (see the
    module docstring; scale n_angles · K_d² for the thesis form, 1 for the others)."""
    if violation <= 0.0:
        return 0.0
    scale = n_angles * spec.target_stiffness_N_per_mm ** 2 if spec.objective == "thesis" \
        else 1.0
    return spec.penalty_weight * scale * violation / (1.0 + violation)


def worst_margin(margins: tuple[Margin, ...]) -> Margin | None:
    """The row that binds: the largest shortfall, else the smallest margin."""
    if not margins:
        return None
    return min(margins, key=lambda m: (-m.shortfall, math.inf if m.margin is None
                                       else m.margin))


def requirement_margins(problem: Problem, design: Any, prepared: Prepared | None
                        ) -> tuple[Margin, ...]:
    """The margins of the problem's constraints at ``design`` (empty without any)."""
    reqs = problem.constraints
    if reqs is None:
        return ()
    from inwheel.requirements.checks import loop_rows

    return tuple(Margin(r.name, r.margin, r.status) for r in loop_rows(design, reqs, prepared))


def penalty_cost(u: FloatArray, start: FloatArray, spec: CostSpec) -> float:
    """penalty · (1 + d²), d = |u − u_start| in the unit box."""
    d2 = float(np.sum((np.asarray(u) - np.asarray(start)) ** 2))
    return spec.penalty * (1.0 + d2)


@dataclass(frozen=True)
class Evaluation:
    """One evaluated point. ``u`` unit-box point (n,), ``x`` design values (n,);
    ``stiffness_N_per_mm`` K per load angle (empty unless ok), ``max_stress_MPa``,
    ``fluctuation`` ((max−min)/mean K), ``volume_mm3`` (all springs); ``cost``; ``status``
    ok / invalid (geometry or field rejected) / failed (solve); ``reason`` for the latter two;
    ``wall_s`` evaluation time; ``reached``: meets the stiffness and stress targets (and
    every requirement row of ``requirements``, the margins of ``optimize.requirements``)."""

    index: int
    u: FloatArray
    x: FloatArray
    cost: float
    status: Status
    reason: str = ""
    stiffness_N_per_mm: FloatArray = field(default_factory=lambda: np.zeros(0))
    max_stress_MPa: float = math.nan
    fluctuation: float = math.nan
    volume_mm3: float = math.nan
    wall_s: float = 0.0
    reached: bool = False
    derivatives: Any = None  # gradient algorithms: optimize.gradient.Derivatives
    requirements: tuple[Margin, ...] = ()  # optimize.requirements: one per row (ok only)

    @property
    def requirements_violation(self) -> float:
        """v_R of the evaluation's requirement rows (0 without requirements)."""
        return requirements_violation(self.requirements)

    @property
    def mean_stiffness_N_per_mm(self) -> float:
        k = self.stiffness_N_per_mm
        return float(np.mean(k)) if k.size else math.nan


def evaluate(problem: Problem, u: FloatArray, index: int = -1) -> Evaluation:
    """Evaluate the design at unit-box point ``u``: beam solve at every load angle (no curve,
    no torsion), then the cost. Never raises for a bad design: returns a penalized record.
    A gradient algorithm's problem also gets the derivatives
    (:func:`inwheel.optimize.gradient.evaluate_with_gradient`)."""
    from inwheel.optimize.algorithm import wants_gradient
    from inwheel.solvers import get_solver

    if wants_gradient(problem.algorithm):
        from inwheel.optimize.gradient import evaluate_with_gradient

        return evaluate_with_gradient(problem, u, index)

    t0 = time.perf_counter()
    u = np.asarray(u, dtype=float)
    x = problem.to_real(u)
    spec = problem.cost
    start = np.asarray(problem.start)

    def bad(status: Status, reason: str) -> Evaluation:
        log.debug("evaluation %d %s: %s", index, status, reason)
        return Evaluation(index, u, x, penalty_cost(u, start, spec), status, reason,
                          wall_s=time.perf_counter() - t0)

    try:
        design = problem.design_at(u)
        solver = get_solver("beam")  # the search solver
        prepared = solver.prepare(design)
    except InputError as exc:
        return bad("invalid", str(exc))
    try:
        resp = solver.solve(prepared, curve=False, torsion=False)
    except ConvergenceError as exc:
        return bad("failed", f"solve did not converge: {exc}")
    except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        return bad("failed", f"{type(exc).__name__}: {exc}")
    sc, why = score(resp, prepared, spec)
    if sc is None:
        return bad("failed", why)
    margins: tuple[Margin, ...] = ()
    cost = sc.cost
    if problem.constraints is not None:
        try:
            margins = requirement_margins(problem, design, prepared)
        except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
            return bad("failed", f"requirements: {type(exc).__name__}: {exc}")
        cost += requirement_penalty(requirements_violation(margins), spec,
                                    design.load.angles)
    met = meets_targets(sc.K, sc.S, spec) and requirements_violation(margins) == 0.0
    return Evaluation(index, u, x, cost, "ok", "", sc.K, sc.S, sc.fluctuation, sc.volume,
                      time.perf_counter() - t0, met, requirements=margins)


class Scored(NamedTuple):
    """A solved wheel's figures and cost (:func:`score`)."""

    K: FloatArray
    S: float
    fluctuation: float
    volume: float
    cost: float


def score(resp: WheelResponse, prepared: Prepared,
          spec: CostSpec) -> tuple[Scored | None, str]:
    """The cost of a solved wheel, or (None, why) when the result is not physical (K or S
    not finite, K <= 0) or its cost is not finite: never a NaN or inf cost in the store."""
    K = np.asarray(resp.stiffness_N_per_mm, dtype=float)
    S = float(resp.max_stress_MPa)
    if not (np.all(np.isfinite(K)) and math.isfinite(S)) or np.any(K <= 0):
        return None, f"non-physical result (K = {K.tolist()}, S = {S})"
    volume = springs_volume(prepared.geometry.spoke, prepared.design.wheel.n_spokes)
    fl = float(resp.fluctuation)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        try:
            c = float(objective_cost(K, S, fl, volume, spec))
        except (ArithmeticError, ValueError) as exc:  # math.log of a non-finite ratio
            c, why = math.nan, f" ({type(exc).__name__}: {exc})"
        else:
            why = ""
    if not math.isfinite(c):
        return None, (f"the cost is not finite ({c}{why}; K = {K.tolist()} N/mm, "
                      f"S = {S:g} MPa, volume = {volume:g} mm3, fluctuation = {fl:g})")
    return Scored(K, S, fl, volume, c), ""
