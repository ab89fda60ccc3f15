"""Benchmark: wall time and evaluations each algorithm needs to reach the docs/thesis.md §8 targets.

Problems (the bundled examples, the design's own beam mesh):
- fixed:     docs/thesis.md §8.1, K within 2 % of 30 N/mm at every load angle, max stress ≤ 30 MPa;
- revolute:  docs/thesis.md §8.3, K within 2 % of 135 N/mm, max stress ≤ 30 MPa.

Each run stops at the first batch holding an evaluation that meets the targets
(``stop_when_reached``) or at ``--budget`` evaluations; the wall time includes the problem's
bound checks and the process pool start. The best design is re-analysed independently with
``inwheel.solvers.analyze`` (the numbers in the table are from that check).

    python benchmarks/bench_optimize.py                      # all problems and algorithms
    python benchmarks/bench_optimize.py --problems fixed --algorithms cmaes --workers 2
    python benchmarks/bench_optimize.py --seeds 1,2,3,4,5 --json bench.json
    python benchmarks/bench_optimize.py --reading thesis     # the thesis's model (see below)

``--reading`` chooses the wheel model the problems are solved in: ``as-built`` (the default of
a design file: fused joints, plate width, curved-bar stress; docs/analysis.md) or ``thesis``
(embedded clamp, plane stress, straight-bar stress: the model the thesis posed its §8
problems in). As built, the §8.3 revolute targets are out of reach within the example's
bounds (docs/optimize.md), so its rows there measure a run that cannot succeed.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from inwheel.design import THESIS_READING, Design, load_design  # noqa: E402
from inwheel.optimize.problem import problem_from_design, with_budget  # noqa: E402
from inwheel.optimize.runners import make_executor, run  # noqa: E402
from inwheel.solvers import analyze  # noqa: E402

PROBLEMS = {
    "fixed": ROOT / "examples" / "optimize_handtruck_fixed.toml",
    "revolute": ROOT / "examples" / "optimize_handtruck_revolute.toml",
}


def load_problem_design(problem: str, reading: str) -> Design:
    """The bundled problem's design in the chosen reading (``as-built`` keeps the file's)."""
    design = load_design(PROBLEMS[problem])
    return design.with_changes(**THESIS_READING) if reading == "thesis" else design


def bench_one(problem: str, algorithm: str, budget: int, workers: int, seed: int,
              reading: str = "as-built") -> dict[str, Any]:
    t0 = time.perf_counter()
    design = load_problem_design(problem, reading)
    prob = problem_from_design(design, algorithm=algorithm, seed=seed)
    prob = with_budget(prob, budget)
    prob = replace(prob, budget=replace(prob.budget, stop_when_reached=True, wall_s=None))
    ex = make_executor(workers)
    try:
        res = run(prob, None, ex)
    finally:
        ex.close()
    wall = time.perf_counter() - t0
    chosen = res.chosen
    check = analyze(res.chosen_design(), curve=False, torsion=False)
    k = check.stiffness_N_per_mm
    kd, sd, tol = prob.cost.target_stiffness_N_per_mm, prob.cost.design_stress_MPa, \
        prob.cost.stiffness_tolerance
    ok = bool(abs(k - kd).max() <= tol * kd and check.max_stress_MPa <= sd)
    return {
        "problem": problem, "reading": reading, "algorithm": algorithm, "workers": workers,
        "seed": seed, "reached": ok, "evaluations": res.evaluations,
        "first_reached_evaluation": res.first_reached, "wall_s": wall,
        "ms_per_evaluation": 1000 * wall / max(res.evaluations, 1),
        "K_N_per_mm": [float(v) for v in k], "max_stress_MPa": float(check.max_stress_MPa),
        "cost": chosen.cost, "stopped": res.reason, "counts": res.counts,
        "design": {v.name: float(x) for v, x in zip(prob.variables, chosen.x, strict=True)},
    }


def bench_warm(problem: str, seed: int, target: str, factor: float, start_design: Any
               ) -> dict[str, Any]:
    """Re-optimization after a target (``load.target_stiffness`` or ``load.design_stress``)
    changes by ``factor``, warm-started from a previous optimum (``start_design``): one
    gradient start, no bound checks (the box was checked by the first run)."""
    t0 = time.perf_counter()
    old = getattr(start_design.load, target.split(".")[1])
    d = start_design.with_changes(**{target: old * factor})
    prob = problem_from_design(d, algorithm="gradient", seed=seed, check_bounds=False)
    prob = replace(prob, options={**prob.options, "starts": 1},
                   budget=replace(prob.budget, stop_when_reached=True, wall_s=None,
                                  evaluations=200))
    res = run(prob, None)
    return {"problem": problem, "seed": seed, "target": target, "factor": factor,
            "reached": res.first_reached is not None, "evaluations": res.evaluations,
            "wall_s": time.perf_counter() - t0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problems", default="fixed,revolute")
    ap.add_argument("--algorithms", default="anneal,cmaes,de")
    ap.add_argument("--workers", default="1", help="comma list, e.g. 1,2")
    ap.add_argument("--budget", type=int, default=3000, help="evaluation cap per run")
    ap.add_argument("--seeds", default="1", help="comma list of seeds, e.g. 1,2,3,4,5")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--warm", action="store_true",
                    help="gradient: also re-optimize after K_d ±10 %% and S_d ±10 %% from "
                    "each optimum")
    ap.add_argument("--reading", choices=("as-built", "thesis"), default="as-built",
                    help="the wheel model: the design file's as-built default, or the "
                    "thesis's (embedded clamp, plane stress, straight-bar stress)")
    args = ap.parse_args(argv)
    rows = []
    warm: list[dict[str, Any]] = []
    # warm the numba caches so the first run does not pay for compilation
    analyze(load_problem_design("fixed", args.reading), curve=False, torsion=False)
    grid = itertools.product(args.problems.split(","), args.algorithms.split(","),
                             (int(v) for v in args.workers.split(",")),
                             (int(v) for v in args.seeds.split(",")))
    for p, a, w, seed in grid:
        if a == "anneal" and w > 1:
            continue          # annealing is sequential: one point per step
        r = bench_one(p, a, args.budget, w, seed, args.reading)
        rows.append(r)
        if args.warm and a == "gradient" and r["reached"]:
            best = load_problem_design(p, args.reading).with_changes(**r["design"])
            for target, f in itertools.product(("load.target_stiffness",
                                                "load.design_stress"), (0.9, 1.1)):
                warm.append(bench_warm(p, seed, target, f, best))
                print(f"  warm {target} x{f}: {warm[-1]['evaluations']} evals "
                      f"{warm[-1]['wall_s']:.2f} s reached={warm[-1]['reached']}",
                      file=sys.stderr, flush=True)
        print(f"{p:9s} {a:7s} w={w} seed {seed} "
              f"{'reached' if r['reached'] else 'NOT reached':11s}"
              f" {r['evaluations']:6d} evals {r['wall_s']:8.1f} s  "
              f"K {min(r['K_N_per_mm']):.2f}-{max(r['K_N_per_mm']):.2f}  "
              f"S {r['max_stress_MPa']:.2f}", file=sys.stderr, flush=True)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}; load average {os.getloadavg()[0]:.2f}; "
          f"reading: {args.reading}")
    print()
    print("| problem | algorithm | workers | seed | targets met | evaluations | wall (s) "
          "| ms/eval | K (N/mm) | max stress (MPa) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        k = r["K_N_per_mm"]
        print(f"| {r['problem']} | {r['algorithm']} | {r['workers']} | {r['seed']} | "
              f"{'yes' if r['reached'] else 'no'} | {r['evaluations']} | {r['wall_s']:.1f} | "
              f"{r['ms_per_evaluation']:.0f} | {min(k):.2f}–{max(k):.2f} | "
              f"{r['max_stress_MPa']:.2f} |")
    groups: dict[tuple[str, str, int], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["problem"], r["algorithm"], r["workers"]), []).append(r)
    if any(len(g) > 1 for g in groups.values()):
        print()
        print("| problem | algorithm | workers | seeds met | median evaluations (min–max) "
              "| median wall (s) (min–max) |")
        print("|---|---|---|---|---|---|")
        for (p, a, w), g in groups.items():
            ev = [r["evaluations"] for r in g]
            wa = [r["wall_s"] for r in g]
            print(f"| {p} | {a} | {w} | {sum(r['reached'] for r in g)}/{len(g)} | "
                  f"{statistics.median(ev):.0f} ({min(ev)}–{max(ev)}) | "
                  f"{statistics.median(wa):.2f} ({min(wa):.2f}–{max(wa):.2f}) |")
    if warm:
        print()
        print("| problem | warm re-optimization (1 gradient start) | runs met | median "
              "evaluations (max) | median wall (s) (max) |")
        print("|---|---|---|---|---|")
        names = {"load.target_stiffness": "K_d", "load.design_stress": "S_d"}
        for p, t in dict.fromkeys((r["problem"], r["target"]) for r in warm):
            g = [r for r in warm if r["problem"] == p and r["target"] == t]
            ev = [r["evaluations"] for r in g]
            wa = [r["wall_s"] for r in g]
            print(f"| {p} | {names[t]} ±10 % | {sum(r['reached'] for r in g)}/{len(g)} | "
                  f"{statistics.median(ev):.0f} ({max(ev)}) | "
                  f"{statistics.median(wa):.2f} ({max(wa):.2f}) |")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "warm": warm}, indent=2) + "\n",
                                   "utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
