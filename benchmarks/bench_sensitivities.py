"""Benchmark: the cost of one full gradient (every free variable, every load angle) against
one evaluation, on the two bundled optimization problems at their start designs.

    python benchmarks/bench_sensitivities.py            # median of 7 repeats each

"evaluation" is :func:`inwheel.optimize.cost.evaluate` (prepare + the beam solve at every
load angle + the cost); "evaluation + gradient" is
:func:`inwheel.optimize.gradient.evaluate_with_gradient` (the same, then the derivatives);
"gradient only" is their difference. The target of issue 14: gradient only ≤ 2 × evaluation.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from inwheel.design import load_design  # noqa: E402
from inwheel.optimize.cost import evaluate  # noqa: E402
from inwheel.optimize.gradient import evaluate_with_gradient  # noqa: E402
from inwheel.optimize.problem import problem_from_design  # noqa: E402

PROBLEMS = {
    "fixed": ROOT / "examples" / "optimize_handtruck_fixed.toml",
    "revolute": ROOT / "examples" / "optimize_handtruck_revolute.toml",
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}; load average {os.getloadavg()[0]:.2f}")
    print()
    print("| problem | variables | elements | angles | evaluation (ms) | evaluation + gradient "
          "(ms) | gradient only / evaluation |")
    print("|---|---|---|---|---|---|---|")
    for name, path in PROBLEMS.items():
        prob = problem_from_design(load_design(path), algorithm="gradient")
        plain = replace(prob, algorithm="cmaes")
        u = np.array(prob.start)
        evaluate(plain, u)
        evaluate_with_gradient(prob, u)        # compile / warm the caches
        te, tg = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            evaluate(plain, u)
            t1 = time.perf_counter()
            evaluate_with_gradient(prob, u)
            t2 = time.perf_counter()
            te.append(t1 - t0)
            tg.append(t2 - t1)
        e, g = statistics.median(te), statistics.median(tg)
        print(f"| {name} | {prob.n} | {prob.design.mesh.elements} | "
              f"{prob.design.load.angles} | {1e3 * e:.1f} | {1e3 * g:.1f} | "
              f"{(g - e) / e:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
