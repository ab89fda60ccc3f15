"""The gradient algorithm: the evaluation's derivatives against finite differences of the
cost, the constrained form's constraints, a run that meets the targets, and resume by
replay (the run store keeps the derivatives)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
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
