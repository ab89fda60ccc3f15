"""The gradient algorithm: the evaluation's derivatives against finite differences of the
cost, the constrained form's constraints, a run that meets the targets, and resume by
replay (the run store keeps the derivatives)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from opt_helpers import small_design

from inwheel.design import THESIS_READING
from inwheel.optimize.cost import evaluate
from inwheel.optimize.gradient import GradientAlgorithm, evaluate_with_gradient
from inwheel.optimize.history import RunStore
from inwheel.optimize.problem import problem_from_design
from inwheel.optimize.runners import resume_run, settings_of, start_run


def _problem(**opt):
    d = small_design(elements=40, angles=3, algorithm="gradient", **opt)
    return problem_from_design(d)


def _fd(prob, u, j, h=1e-4):
    up, um = u.copy(), u.copy()
    up[j] += h
    um[j] -= h
    return evaluate(replace(prob, algorithm="cmaes"), up), \
        evaluate(replace(prob, algorithm="cmaes"), um), h


@pytest.mark.parametrize("objective", ["thesis", "stress"])
def test_derivatives_match_finite_differences(objective):
    # the true peak stress (its subgradient), so that the cost's finite differences apply
    prob = _problem(objective=objective, options={"stress": "max"})
    u = np.array(prob.start) * 0.9 + 0.05
    e = evaluate_with_gradient(prob, u)
    assert e.status == "ok" and e.derivatives is not None
    d = e.derivatives
    ref = evaluate(replace(prob, algorithm="cmaes"), u)
    assert e.cost == pytest.approx(ref.cost, rel=1e-12)
    for j in range(prob.n):
        ep, em, h = _fd(prob, u, j)
        if objective == "thesis":
            fd = (ep.cost - em.cost) / (2 * h)
            assert d.cost_gradient[j] == pytest.approx(fd, rel=1e-4, abs=1e-6 * abs(e.cost))
            rp = np.concatenate([ep.stiffness_N_per_mm, [0.0]])
            rm = np.concatenate([em.stiffness_N_per_mm, [0.0]])
            jac = (rp - rm)[:-1] / (2 * h)
            assert np.allclose(d.residual_jacobian[:-1, j], jac, rtol=1e-4,
                               atol=1e-6 * np.abs(jac).max())
        else:
            fd = (ep.max_stress_MPa - em.max_stress_MPa) / (2 * h) / 30.0
            assert d.objective_gradient[j] == pytest.approx(fd, rel=1e-4, abs=1e-8)
            # the last constraint is 1 - S/S_d
            assert d.constraint_jacobian[-1, j] == pytest.approx(-fd, rel=1e-4, abs=1e-8)


def test_ks_model_is_the_conservative_smooth_cost():
    prob = _problem()
    u = np.array(prob.start)
    e = evaluate_with_gradient(prob, u)          # default: the KS model of the peak stress
    em = evaluate_with_gradient(replace(prob, options={"stress": "max"}), u)
    assert e.cost == em.cost                     # the recorded cost is the true one
    C, sd = prob.cost.C, prob.cost.design_stress_MPa

    def q(S):
        return (S / sd - 1) * np.log(S / sd + 2)

    # the model's stress residual is √C·q(S_KS) with S ≤ S_KS ≤ S (1 + ln n / r)
    s_ks = e.derivatives.residuals[-1]
    assert np.sqrt(C) * q(e.max_stress_MPa) <= s_ks
    n = 3 * 7 * 41
    assert s_ks <= np.sqrt(C) * q(e.max_stress_MPa * (1 + np.log(n) / 50))
    assert np.array_equal(e.derivatives.residuals[:-1], em.derivatives.residuals[:-1])


def test_gradient_run_meets_targets_and_resumes(tmp_path):
    d = small_design(elements=40, angles=3, algorithm="gradient", budget=12,
                     options={"starts": 2, "max_evaluations": 5})
    full = start_run(d, tmp_path / "full.db")
    assert full.first_reached is not None
    with RunStore.open(tmp_path / "full.db", readonly=True) as st:
        g = st.gradients()
    assert len(g) == full.evaluations and all(v[1] >= 0 for v in g.values())
    # an interrupted run (budget 4, inside the second start) resumed to 12 ends where the
    # uninterrupted one did
    part = start_run(d, tmp_path / "part.db", evaluations=7)
    assert part.evaluations == 7
    res = resume_run(tmp_path / "part.db", evaluations=12)
    assert res.evaluations == full.evaluations
    assert np.array_equal(res.best.u, full.best.u) and res.best.cost == full.best.cost


def test_start_points_are_seeded_sobol():
    a = GradientAlgorithm(3, np.full(3, 0.5), 7, {"starts": 5}).start_points()
    b = GradientAlgorithm(3, np.full(3, 0.5), 7, {"starts": 5}).start_points()
    assert a.shape == (5, 3) and np.array_equal(a, b) and np.all((a >= 0) & (a <= 1))
    assert np.array_equal(a[0], np.full(3, 0.5))


def test_bad_options_are_named():
    from inwheel.errors import InputError

    with pytest.raises(InputError, match="one of") as e:
        GradientAlgorithm(2, np.zeros(2), 1, {"method": "newton"})
    assert e.value.field == "optimize.options.method"
    assert "gradient" in settings_of(_problem())["algorithm"]


@pytest.mark.parametrize("reading", ["as-built", "thesis"])
def test_constrained_form_with_slsqp_ends_on_its_constraints(reading):
    # minimize S/S_d subject to |K - K_d| <= 2 % K_d and S <= S_d: the stress falls until the
    # stiffness constraint is active (K at K_d (1 + tol), the softer side costs stress)
    # As built (the default) and in the thesis's reading (rigid clamps, plane stress). With
    # the KS gradient missing its normalizer's term, SLSQP's line search stalled as built at
    # K + 1.986 % and 25.2 MPa for 60 evaluations; it converges in 16 now.
    d = small_design(elements=40, angles=3, algorithm="gradient", objective="stress",
                     budget=30, options={"starts": 1})
    if reading == "thesis":
        d = d.with_changes(**THESIS_READING)
    r = start_run(d, None)
    assert r.reason.startswith("algorithm")          # SLSQP converged within the budget
    best = r.chosen
    assert best.reached
    k = best.stiffness_N_per_mm
    assert np.max(np.abs(k - 30.0)) / 30.0 == pytest.approx(0.02, abs=1e-4)
    assert best.max_stress_MPa < 30.0


# ---- gauss_newton ---------------------------------------------------------------------------
def test_gauss_newton_step_drops_the_near_null_directions_and_holds_bounds():
    from inwheel.optimize.gradient import gauss_newton_step

    rng = np.random.default_rng(3)
    # three stiffness rows that differ by 1e-6 of their size (K nearly the same at every
    # load angle) and a stress row, over four variables: two large singular values
    gk = rng.normal(size=4)
    J = np.vstack([gk + 1e-6 * rng.normal(size=4) for _ in range(3)] + [rng.normal(size=4)])
    r = np.array([5.0, 5.0 + 1e-4, 5.0 - 1e-4, 2.0])
    u = np.full(4, 0.5)
    s = gauss_newton_step(J, r, u)
    full = -np.linalg.lstsq(J, r, rcond=None)[0]
    sv = np.linalg.svd(J, compute_uv=False)
    assert sv[2] / sv[0] < 1e-4                          # the near-null tail is dropped
    assert np.linalg.norm(s) < 0.05 * np.linalg.norm(full)
    # the kept part is solved exactly: the linearized mean stiffness and stress rows vanish
    U, _, _ = np.linalg.svd(J, full_matrices=False)
    P = U[:, :2] @ U[:, :2].T
    assert np.allclose(P @ (r + J @ s), 0.0, atol=1e-9 * np.abs(r).max())
    assert s @ (J.T @ r) < 0                             # a descent direction of Σr²
    # a variable at its upper bound that the step would raise is held there
    j = int(np.argmax(s))
    assert s[j] > 0
    ub = u.copy()
    ub[j] = 1.0
    sb = gauss_newton_step(J, r, ub)
    assert sb[j] == 0.0 and np.any(sb != 0.0)
    lb = u.copy()
    lb[j] = 0.0                                        # at the lower bound it may rise
    assert gauss_newton_step(J, r, lb)[j] > 0


def test_gauss_newton_meets_the_revolute_targets_in_few_evaluations():
    # docs/thesis.md §8.3 in the thesis's reading, the example's start: the truncated step
    # meets the targets at the 6th evaluation (least_squares took 25, docs/optimize.md)
    from pathlib import Path

    from inwheel.design import load_design

    ex = Path(__file__).resolve().parents[2] / "examples" / "optimize_handtruck_revolute.toml"
    from inwheel.optimize.problem import with_budget
    from inwheel.optimize.runners import run

    d = load_design(ex).with_changes(**THESIS_READING)
    prob = with_budget(problem_from_design(d, algorithm="gradient"), 12)
    prob = replace(prob, budget=replace(prob.budget, stop_when_reached=True))
    r = run(prob, None)
    assert r.first_reached is not None and r.evaluations <= 8
    best = r.chosen
    assert np.all(np.abs(best.stiffness_N_per_mm - 135.0) <= 0.02 * 135.0)
    assert best.max_stress_MPa <= 30.0


def test_gauss_newton_hands_a_failed_line_search_to_least_squares(caplog):
    # a peak whose subgradient names one of two equal variables: the step along it does
    # not lower max(u0, u1), the line search gives up, and least_squares goes on from there
    # (it cannot do better on this kink; the test is of the hand-over)
    import logging

    from inwheel.optimize.cost import Evaluation
    from inwheel.optimize.gradient import NO_DECREASE, Derivatives

    def ev(u):
        r = np.array([max(u[0], u[1]) - 0.2])
        J = np.zeros((1, 2))
        J[0, 0 if u[0] >= u[1] else 1] = 1.0
        der = Derivatives(2 * J[0] * r[0], r, J, float(r @ r), 2 * J[0] * r[0],
                          np.zeros(0), np.zeros((0, 2)))
        return Evaluation(-1, u, u, float(r @ r), "ok", derivatives=der)

    alg = GradientAlgorithm(2, np.array([0.7, 0.7]), 1,
                            {"method": "gauss_newton", "starts": 1, "max_evaluations": 40})
    points = []
    with caplog.at_level(logging.INFO, logger="inwheel.optimize.gradient"):
        while alg.stopped is None and len(points) < 60:
            u = alg.ask()[0]
            points.append(u)
            alg.tell_evaluations(u[None, :], [ev(u)])
    alg.close()
    ends = [m for m in caplog.messages if m.startswith("gradient start 0")]
    assert len(ends) == 2 and NO_DECREASE in ends[0]     # gauss_newton, then least_squares
    assert "termination condition" in ends[1]            # scipy's own message
    # the gauss_newton phase: the start, then the halvings down to 1/1000 of the step;
    # least_squares starts from the start (no second evaluation of it) and asks for more
    n_gn = 1 + 10
    assert len(points) > n_gn
    assert len({p.tobytes() for p in points}) == len(points)


def test_the_line_search_backtracks_to_the_quadratic_minimum():
    from inwheel.optimize.gradient import _backtrack

    f0, slope = 10.0, -4.0
    # f(a) = f0 + slope a + c a² with its minimum at 0.3 of a tried fraction of 1
    c = -slope / (2 * 0.3)
    assert _backtrack(1.0, f0, f0 + slope + c, slope) == pytest.approx(0.3)
    assert _backtrack(1.0, f0, 1e6, slope) == pytest.approx(0.1)     # kept within [a/10,
    assert _backtrack(1.0, f0, f0 - 3.9, slope) == 0.5               # a/2]
    assert _backtrack(0.5, f0, float("inf"), slope) == 0.25          # no quadratic: halve


@settings(max_examples=60, deadline=None, derandomize=True)
@given(m=st.integers(1, 7), n=st.integers(1, 8), seed=st.integers(0, 2**32 - 1),
       rank_tolerance=st.sampled_from([1e-8, 1e-4, 1e-2]))
def test_gauss_newton_step_is_a_descent_direction_that_keeps_the_box(m, n, seed,
                                                                      rank_tolerance):
    # any Jacobian (rank-deficient ones included), any point of the box, some on its bounds
    from inwheel.optimize.gradient import gauss_newton_step

    rng = np.random.default_rng(seed)
    J = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-3, 3, size=(m, 1))
    if m > 1 and rng.random() < 0.5:
        J[-1] = J[0] * (1 + 1e-7)                       # two nearly equal rows
    r = rng.normal(size=m)
    u = rng.choice([0.0, 0.3, 0.7, 1.0], size=n)
    s = gauss_newton_step(J, r, u, rank_tolerance)
    assert np.all(np.isfinite(s))
    g = J.T @ r
    assert s @ g <= 1e-12 * np.linalg.norm(s) * np.linalg.norm(g)   # never uphill
    # no held variable moves out of the box
    assert not np.any((u <= 0.0) & (s < 0.0)) and not np.any((u >= 1.0) & (s > 0.0))
