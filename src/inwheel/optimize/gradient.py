"""Gradient-based optimization behind the ask/tell interface: the evaluation with derivatives,
and the ``gradient`` algorithm (a truncated Gauss–Newton method, or scipy's least_squares,
SLSQP or trust-constr, in a helper thread, multi-start from a Sobol set).

Evaluation. :func:`evaluate_with_gradient` is :func:`inwheel.optimize.cost.evaluate` plus the
design sensitivities of every free variable (:mod:`inwheel.sensitivity`, one factorization per
load angle, ties carried along): the cost's gradient in the unit box, and the pieces each
method needs (:class:`Derivatives`): the thesis cost's residual vector
r = (K_i − K_d, √C·q) with q = (S/S_d − 1) ln(S/S_d + 2) (cost = Σ r²) and its Jacobian; the
constrained forms' objective f and constraints g ≥ 0 (K_i within tol·K_d on both sides,
S ≤ S_d), scaled by K_d and S_d, with their Jacobians. The peak stress enters as the smooth
KS aggregate (option ``stress = "ks"``, the default, with ``ks_parameter``) or as the true
maximum with its subgradient at the active node (``stress = "max"``); the cost that is stored
and "targets met" always use the true maximum. An invalid or failed point keeps the penalty
cost penalty·(1 + d²) and gets that function's gradient (pointing back to the start design).

Algorithm (``algorithm = "gradient"``), options in ``[optimize.options]``:

- ``method``: ``"auto"`` (default), ``"gauss_newton"``, ``"least_squares"``, ``"SLSQP"``,
  ``"trust-constr"``. auto is gauss_newton for the thesis objective and SLSQP (real
  constraints with their gradients, the cheapest constrained method here) for the
  constrained forms. The thesis cost is a sum of squares, so Gauss–Newton curvature comes
  free. ``gauss_newton`` (:func:`gauss_newton_step`, written here because no scipy method
  takes this step) steps by the *truncated* pseudo-inverse of the Jacobian: singular values
  below ``rank_tolerance`` (default 1e-4) × the largest are dropped. The stiffness rows at
  the load angles are nearly equal (K hardly depends on the load angle on these wheels), so
  the Jacobian has two large singular values and a tail of 1e-5…1e-14 × the largest whose
  directions would fit the angle-to-angle spread of K (hundredths of a N/mm) with steps
  across the box. scipy's least_squares (trust-region reflective; dogbox and lsmr tried too)
  keeps those directions, and its trust radius stays a few hundredths of the box: 25
  evaluations on docs/thesis.md §8.3 where the truncated step takes 6. Bounds by an active
  set (a variable at a bound the step would leave is held there), then a backtracking line
  search on the cost (quadratic interpolation, within a tenth to a half of the fraction
  tried; each search starts at twice the last accepted fraction, at most the full step).
  A start ends when the step or the relative decrease falls below ``tolerance``; where the
  line search finds no decrease (a kink of the peak stress, the edge of the valid geometry,
  a corner of the box) the start goes on with least_squares from that point for the rest
  of its evaluations;
- ``starts``: starts (default 4): the start design, then a scrambled Sobol set (seeded);
- ``max_evaluations``: per start (default 60); ``tolerance``: gauss_newton's step and
  relative-decrease tolerance, scipy's ftol/xtol for the others (default 1e-10 for
  gauss_newton and least_squares, 1e-6 for SLSQP and trust-constr); ``rank_tolerance``
  (gauss_newton, default 1e-4, in (0, 1)).

Each start ends when its method converges; the next start begins unless the runner stopped the
run (budget, targets met). The algorithm is deterministic in its seed and the told values, so
a run resumes by replay like the others: the run store keeps every evaluation's derivatives
(:mod:`inwheel.optimize.history`, with the gradient norm and the step from the previous
point).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from inwheel.design import Design
from inwheel.errors import ConvergenceError, InputError
from inwheel.optimize.algorithm import FloatArray, ScipyLoop
from inwheel.optimize.cost import (
    Evaluation,
    Status,
    meets_targets,
    objective_cost,
    penalty_cost,
    score,
)
from inwheel.optimize.problem import Problem
from inwheel.sensitivity import KS_PARAMETER

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Derivatives:
    """The derivatives of one evaluation, all with respect to the unit-box point u (n,).
    ``cost_gradient`` (n,); ``residuals`` (m,) and ``residual_jacobian`` (m, n): the thesis
    cost as Σ r² (empty for the constrained forms); ``objective`` and
    ``objective_gradient`` (n,): f of a constrained form (the cost for thesis);
    ``constraints`` (c,) g ≥ 0 and ``constraint_jacobian`` (c, n)."""

    cost_gradient: FloatArray
    residuals: FloatArray
    residual_jacobian: FloatArray
    objective: float
    objective_gradient: FloatArray
    constraints: FloatArray
    constraint_jacobian: FloatArray

    @property
    def gradient_norm(self) -> float:
        return float(np.linalg.norm(self.cost_gradient))

    def to_json(self) -> dict[str, Any]:
        def a(v: FloatArray) -> Any:
            return np.asarray(v, dtype=float).tolist()

        return {"cost_gradient": a(self.cost_gradient), "residuals": a(self.residuals),
                "residual_jacobian": a(self.residual_jacobian), "objective": self.objective,
                "objective_gradient": a(self.objective_gradient),
                "constraints": a(self.constraints),
                "constraint_jacobian": a(self.constraint_jacobian)}

    @staticmethod
    def from_json(d: Mapping[str, Any], n: int) -> Derivatives:
        def a(k: str, shape: tuple[int, ...]) -> FloatArray:
            v = np.asarray(d[k], dtype=float)
            return v.reshape(shape) if v.size else np.zeros(shape)

        m, c = len(d["residuals"]), len(d["constraints"])
        return Derivatives(a("cost_gradient", (n,)), a("residuals", (m,)),
                           a("residual_jacobian", (m, n)), float(d["objective"]),
                           a("objective_gradient", (n,)), a("constraints", (c,)),
                           a("constraint_jacobian", (c, n)))


def _penalty_derivatives(problem: Problem, u: FloatArray, cost: float) -> Derivatives:
    start = np.asarray(problem.start)
    g = 2.0 * problem.cost.penalty * (u - start)
    n = problem.n
    r0 = math.sqrt(cost)
    if problem.cost.objective == "thesis":
        return Derivatives(g, np.array([r0]), (g / (2.0 * r0))[None, :], cost, g,
                           np.zeros(0), np.zeros((0, n)))
    # a constrained form: the penalty as the objective, the constraints violated by one
    return Derivatives(g, np.zeros(0), np.zeros((0, n)), cost, g, np.array([-1.0]),
                       np.zeros((1, n)))


def stress_measure(options: Mapping[str, Any]) -> str:
    """The peak-stress model the gradient method works on: ``"ks"`` (default) or ``"max"``
    (``[optimize.options] stress``)."""
    v = options.get("stress", "ks")
    if v not in ("ks", "max"):
        raise InputError(f"must be ks or max, got {v!r}", "optimize.options.stress")
    return str(v)


def ks_parameter(options: Mapping[str, Any]) -> float:
    """r of the KS aggregate (``[optimize.options] ks_parameter``, default 50)."""
    v = options.get("ks_parameter", KS_PARAMETER)
    if isinstance(v, bool) or not isinstance(v, int | float) or not (0 < v < 1e6):
        raise InputError(f"must be a number in (0, 1e6), got {v!r}",
                         "optimize.options.ks_parameter")
    return float(v)


def _variable_design(problem: Problem, x: FloatArray, j: int, value: float) -> Design:
    xx = np.array(x, dtype=float)
    xx[j] = value
    return problem.design.with_changes(**problem.changes(xx))


def evaluate_with_gradient(problem: Problem, u: FloatArray, index: int = -1) -> Evaluation:
    """:func:`inwheel.optimize.cost.evaluate` with the derivatives (``derivatives``) of the
    cost, residuals, objective and constraints with respect to u. Never raises for a bad
    design: a penalized record with the penalty's gradient."""
    from dataclasses import replace

    from inwheel.sensitivity import (
        FIELD_UNITS,
        RELATIVE_STEP,
        Perturbation,
        gradient,
        side_of,
        solve_angles,
        step_for,
    )
    from inwheel.solvers import get_solver

    t0 = time.perf_counter()
    u = np.asarray(u, dtype=float)
    x = problem.to_real(u)
    spec = problem.cost

    def bad(status: Status, reason: str) -> Evaluation:
        c = penalty_cost(u, np.asarray(problem.start), spec)
        der = Derivatives.from_json(_penalty_derivatives(problem, u, c).to_json(), len(u))
        return Evaluation(index, u, x, c, status, reason, wall_s=time.perf_counter() - t0,
                          derivatives=der)

    try:
        design = problem.design_at(u)
        prepared = get_solver("beam").prepare(design)
    except InputError as exc:
        return bad("invalid", str(exc))
    try:
        resp, sols = solve_angles(prepared)
    except ConvergenceError as exc:
        return bad("failed", f"solve did not converge: {exc}")
    except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        return bad("failed", f"{type(exc).__name__}: {exc}")
    sc, why = score(resp, prepared, spec)  # as cost.evaluate: K, S, the cost, or a failure
    if sc is None:
        return bad("failed", why)
    K, S, fl, volume, c = sc
    # derivatives along every variable (ties follow through Problem.changes)
    perts = []
    span = problem.upper - problem.lower
    try:
        for j, v in enumerate(problem.variables):
            h = step_for(float(x[j]), RELATIVE_STEP, FIELD_UNITS.get(v.field, "mm"))
            perts.append(Perturbation(v.name, FIELD_UNITS.get(v.field, ""),
                                      partial(_variable_design, problem, x, j), float(x[j]),
                                      h, side_of(v.field, float(x[j]))))
        rows, info = gradient(prepared, sols, perts, ks_parameter(problem.options))
    except (InputError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        return bad("failed", f"derivatives: {exc}")
    dK = np.array([r.dK_N_per_mm_per_unit for r in rows]).T * span      # (angles, n)
    if stress_measure(problem.options) == "ks":
        S_model = float(info["ks"])
        dS = np.array([r.dS_ks_MPa_per_unit for r in rows]) * span     # (n,)
    else:
        S_model = S
        dS = np.array([r.dS_MPa_per_unit for r in rows]) * span
    dV = np.array(info["dvolume"]) * span
    c_model = objective_cost(K, S_model, fl, volume, spec)
    # the arrays as the run store gives them back (C order, from JSON): a replayed run then
    # feeds scipy bit-identical input (a Fortran-ordered Jacobian takes other BLAS paths)
    der = _compose(spec, K, S_model, volume, dK, dS, dV, c_model)
    der = Derivatives.from_json(der.to_json(), len(u))
    return replace(Evaluation(index, u, x, c, "ok", "", K, S, fl, volume,
                              time.perf_counter() - t0, meets_targets(K, S, spec)),
                   derivatives=der)


def _compose(spec: Any, K: FloatArray, S: float, volume: float, dK: FloatArray,
             dS: FloatArray, dV: FloatArray, cost: float) -> Derivatives:
    kd, sd = spec.target_stiffness_N_per_mm, spec.design_stress_MPa
    n = dK.shape[1]
    r = S / sd
    q = (r - 1.0) * math.log(r + 2.0)
    dq = (math.log(r + 2.0) + (r - 1.0) / (r + 2.0)) * dS / sd
    if spec.objective == "thesis":
        res = np.concatenate([K - kd, [math.sqrt(spec.C) * q]])
        J = np.vstack([dK, math.sqrt(spec.C) * dq[None, :]])
        g = 2.0 * J.T @ res
        return Derivatives(g, res, J, cost, g, np.zeros(0), np.zeros((0, n)))
    tol = spec.stiffness_tolerance
    cons = np.concatenate([tol - (K - kd) / kd, tol + (K - kd) / kd, [1.0 - S / sd]])
    cj = np.vstack([-dK / kd, dK / kd, -dS[None, :] / sd])
    if spec.objective == "stress":
        f, df = S / sd, dS / sd
    elif spec.objective == "mass":
        f, df = volume / spec.reference_volume_mm3, dV / spec.reference_volume_mm3
    else:
        i, k = int(np.argmax(K)), int(np.argmin(K))
        mean = float(np.mean(K))
        f = 100.0 * (K[i] - K[k]) / mean
        df = 100.0 * ((dK[i] - dK[k]) / mean - (K[i] - K[k]) * dK.mean(axis=0) / mean**2)
    # the cost's gradient: f + ρ (v_K + v_S), the active violation's subgradient
    g = df.copy()
    dev = np.abs(K - kd) / kd
    ia = int(np.argmax(dev))
    if dev[ia] - tol > 0:
        g += spec.penalty_weight * np.sign(K[ia] - kd) * dK[ia] / kd
    if S / sd - 1.0 > 0:
        g += spec.penalty_weight * dS / sd
    return Derivatives(g, np.zeros(0), np.zeros((0, n)), f, df, cons, cj)


# ------------------------------------------------------------------------------------------
METHODS = ("auto", "gauss_newton", "least_squares", "SLSQP", "trust-constr")
RANK_TOLERANCE = 1e-4
MIN_STEP_FRACTION = 1e-3    # gauss_newton's line search gives up below this fraction
NO_DECREASE = "the line search found no decrease"


def _backtrack(a: float, f0: float, fa: float, slope: float) -> float:
    """The next step fraction after fraction ``a`` gave no decrease (cost ``fa`` against
    ``f0``, initial slope ``slope``): the minimum of the quadratic through f0, slope and fa,
    kept within [a/10, a/2] (Nocedal & Wright, §3.5); a/2 where that quadratic has none."""
    curv = fa - f0 - slope * a
    if not (slope < 0.0 and curv > 0.0 and math.isfinite(fa)):
        return 0.5 * a
    return min(0.5 * a, max(0.1 * a, -slope * a * a / (2.0 * curv)))


def gauss_newton_step(J: FloatArray, r: FloatArray, u: FloatArray,
                      rank_tolerance: float = RANK_TOLERANCE) -> FloatArray:
    """The Gauss–Newton step δ = −J⁺r in the unit box from u: J⁺ the pseudo-inverse with the
    singular values below ``rank_tolerance`` × the largest dropped, over the free variables.
    A variable at a bound (0 or 1) that the step would leave is held there and the step taken
    again over the others. δ is zero or a descent direction of Σr²: δ·Jᵀr = −‖Pr‖², P the
    projector on the kept left singular vectors."""
    n = u.shape[0]
    free = np.ones(n, dtype=bool)
    while True:  # at most n + 1 passes: each one holds at least one more variable
        step = np.zeros(n)
        if free.any():
            step[free] = -np.linalg.lstsq(J[:, free], r, rcond=rank_tolerance)[0]
        out = free & (((u <= 0.0) & (step < 0.0)) | ((u >= 1.0) & (step > 0.0)))
        if not out.any():
            return step
        free &= ~out


class GradientAlgorithm(ScipyLoop):
    """Gradient-based local search from several starts (see the module docstring)."""

    name = "gradient"
    thread_name = "inwheel-gradient"
    wants_gradient = True

    def __init__(self, n: int, start: FloatArray, seed: int,
                 options: Mapping[str, Any] | None = None) -> None:
        super().__init__(n, start, seed, options)
        self._check_options({"method", "starts", "max_evaluations", "tolerance", "stress",
                             "ks_parameter", "x_scale", "least_squares_method",
                             "rank_tolerance"})
        stress_measure(self.options)    # checked here, read by each evaluation
        ks_parameter(self.options)
        m = self.options.get("method", "auto")
        if m not in METHODS:
            raise InputError(f"must be one of {', '.join(METHODS)}, got {m!r}",
                             "optimize.options.method")
        self.method = str(m)
        self.starts = self._option("starts", 4, int)
        self.max_evaluations = self._option("max_evaluations", 60, int)
        self.rank_tolerance = self._option("rank_tolerance", RANK_TOLERANCE, lo=0.0,
                                           lo_open=True, hi=1.0, hi_open=True)
        # None: by method (gauss_newton and least_squares 1e-10; SLSQP and trust-constr
        # 1e-6, see _search)
        self.tolerance: float | None = (self._option("tolerance", 1e-10, lo=0.0, lo_open=True)
                                        if "tolerance" in self.options else None)
        lm = self.options.get("least_squares_method", "trf")
        if lm not in ("trf", "dogbox"):
            raise InputError(f"must be trf or dogbox, got {lm!r}",
                             "optimize.options.least_squares_method")
        self.ls_method = str(lm)
        xs = self.options.get("x_scale", 1.0)
        self.x_scale: Any = xs if xs == "jac" else self._option("x_scale", 1.0, lo=0.0,
                                                                 lo_open=True)
        # the evaluations of this search, by point: scipy asks for the residuals and the
        # Jacobian of one point in two calls, and least_squares after gauss_newton asks
        # again for the point it starts from
        self._cache: dict[bytes, Evaluation] = {}

    def start_points(self) -> FloatArray:
        """The start design, then a scrambled Sobol set of ``starts − 1`` points."""
        pts = [self.start]
        if self.starts > 1:
            from scipy.stats import qmc

            m = max(0, math.ceil(math.log2(self.starts - 1)))
            sob = qmc.Sobol(self.n, scramble=True, rng=np.random.default_rng(self.seed))
            pts.extend(sob.random_base2(m)[: self.starts - 1])
        return np.array(pts)

    # the scipy side -----------------------------------------------------------------------
    def _request(self, x: FloatArray) -> Evaluation:
        u = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key in self._cache:
            return self._cache[key]
        reply = self._exchange(u[None, :])
        self._cache[key] = reply
        return reply

    def _der(self, e: Evaluation) -> Derivatives:
        d = e.derivatives
        assert isinstance(d, Derivatives)
        return d

    def _search(self) -> str:
        from scipy.optimize import least_squares, minimize

        self._cache = {}
        for k, x0 in enumerate(self.start_points()):
            e0 = self._request(x0)
            d0 = self._der(e0)
            method = self.method
            if method == "auto":
                method = "gauss_newton" if d0.residuals.size and \
                    not d0.constraints.size else "SLSQP"
            if method in ("gauss_newton", "least_squares") and not d0.residuals.size:
                raise InputError(f"{method} needs the thesis objective (a sum of "
                                 "squares); use SLSQP or trust-constr",
                                 "optimize.options.method")
            # least_squares stops on its ftol/xtol/gtol; SLSQP's ftol of 1e-10 on S/S_d
            # made it dither over the active node's last 1e-4 (36 evaluations against
            # 17 at 1e-6, with S equal to 1e-3 MPa)
            tol = self.tolerance if self.tolerance is not None else \
                (1e-10 if method in ("gauss_newton", "least_squares") else 1e-6)
            if method in ("gauss_newton", "least_squares"):
                budget, x = self.max_evaluations, x0
                if method == "gauss_newton":
                    x, used, message = self._gauss_newton(x0, e0, tol)
                    log.info("gradient start %d (gauss_newton): %s", k, message)
                    budget -= used
                    if message != NO_DECREASE or budget < 2:
                        continue

                def fun(x: FloatArray) -> FloatArray:
                    return self._der(self._request(x)).residuals

                def jac(x: FloatArray) -> FloatArray:
                    return self._der(self._request(x)).residual_jacobian

                res = least_squares(fun, x, jac=jac, bounds=(0.0, 1.0), method=self.ls_method,
                                    x_scale=self.x_scale,
                                    ftol=tol, xtol=tol, gtol=tol, max_nfev=budget)
            else:
                def f(x: FloatArray) -> float:
                    return self._der(self._request(x)).objective

                def df(x: FloatArray) -> FloatArray:
                    return self._der(self._request(x)).objective_gradient

                cons: Sequence[dict[str, Any]] = []
                if d0.constraints.size:
                    cons = [{"type": "ineq",
                             "fun": lambda x: self._der(self._request(x)).constraints,
                             "jac": lambda x: self._der(self._request(x))
                             .constraint_jacobian}]
                opts: dict[str, Any] = {"maxiter": self.max_evaluations}
                if method == "SLSQP":
                    opts["ftol"] = tol
                else:
                    opts["xtol"] = tol
                    opts["gtol"] = tol
                res = minimize(f, x0, jac=df, bounds=[(0.0, 1.0)] * self.n,
                               constraints=cons, method=method, options=opts)
            log.info("gradient start %d (%s): %s", k, method, res.message)
        return f"{self.starts} start(s) converged or ended"

    def _gauss_newton(self, x0: FloatArray, e0: Evaluation, tol: float
                      ) -> tuple[FloatArray, int, str]:
        """One start of the truncated Gauss–Newton method (module docstring): the last
        accepted point, the evaluations it took (e0's included) and why it ended."""
        def cost(e: Evaluation) -> float:
            r = self._der(e).residuals
            return float(r @ r)

        u, e, used = np.clip(np.asarray(x0, dtype=float), 0.0, 1.0), e0, 1
        f, last = cost(e), 1.0
        while used < self.max_evaluations:
            d = self._der(e)
            step = gauss_newton_step(d.residual_jacobian, d.residuals, u, self.rank_tolerance)
            if float(np.linalg.norm(step)) <= tol:
                return u, used, "converged: the step is below the tolerance"
            a = min(1.0, 2.0 * last)
            slope = float(2.0 * d.residuals @ (d.residual_jacobian @ step))  # d(Σr²)/da ≤ 0
            while True:
                un = np.clip(u + a * step, 0.0, 1.0)
                en = self._request(un)
                used += 1
                fn = cost(en)
                if fn < f:
                    break
                a = _backtrack(a, f, fn, slope)
                if a < MIN_STEP_FRACTION:
                    return u, used, NO_DECREASE
                if used >= self.max_evaluations:
                    return u, used, "max_evaluations spent"
            decrease = (f - fn) / f if f > 0 else 0.0
            moved = float(np.linalg.norm(un - u))
            u, e, f, last = un, en, fn, a
            if decrease <= tol or moved <= tol:
                return u, used, "converged: the decrease or the step is below the tolerance"
        return u, used, "max_evaluations spent"

    # ask / tell ---------------------------------------------------------------------------
    def tell(self, points: FloatArray, costs: FloatArray) -> None:
        raise InputError("the gradient algorithm needs the evaluations with their "
                         "derivatives: tell_evaluations", "optimize.algorithm")

    def tell_evaluations(self, points: FloatArray, evaluations: Sequence[Evaluation]) -> None:
        if self._pending is None:
            raise RuntimeError("tell() without ask()")
        e = evaluations[0]
        if e.derivatives is None:
            raise InputError(f"evaluation {e.index} has no derivatives (a store written by "
                             "another algorithm?)", "--resume")
        self._answer(e)
