"""Benchmark: the cost of one full gradient (every free variable, every load angle) against
one evaluation, on the two bundled optimization problems at their start designs.

    python benchmarks/bench_sensitivities.py            # median of 15 repeats each

"evaluation" is :func:`inwheel.optimize.cost.evaluate` (prepare + the beam solve at every
load angle + the cost); "evaluation + gradient" is
:func:`inwheel.optimize.gradient.evaluate_with_gradient` (the same, then the derivatives);
"gradient only" is their difference. The target of issue 14: gradient only ≤ 2 × evaluation.

Both are timed in wall time and in the process's CPU time (``time.process_time``), medians of
interleaved repeats: on a shared machine the wall time of a 20 ms job follows the other jobs'
load, the CPU time much less; the load average is printed before and after.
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
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args(argv)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}; load average {os.getloadavg()[0]:.2f}")
    print()
    print("| problem | variables | elements | angles | evaluation (ms) | evaluation + gradient "
          "(ms) | gradient only / evaluation | CPU: evaluation (ms) | CPU: evaluation + "
          "gradient (ms) | CPU: gradient only / evaluation |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, path in PROBLEMS.items():
        prob = problem_from_design(load_design(path), algorithm="gradient")
        plain = replace(prob, algorithm="cmaes")
        u = np.array(prob.start)
        evaluate(plain, u)
        evaluate_with_gradient(prob, u)        # compile / warm the caches
        te, tg, ce, cg = [], [], [], []
        for _ in range(args.repeats):
            c0, t0 = time.process_time(), time.perf_counter()
            evaluate(plain, u)
            c1, t1 = time.process_time(), time.perf_counter()
            evaluate_with_gradient(prob, u)
            c2, t2 = time.process_time(), time.perf_counter()
            te.append(t1 - t0)
            tg.append(t2 - t1)
            ce.append(c1 - c0)
            cg.append(c2 - c1)
        e, g = statistics.median(te), statistics.median(tg)
        ec, gc = statistics.median(ce), statistics.median(cg)
        print(f"| {name} | {prob.n} | {prob.design.mesh.elements} | "
              f"{prob.design.load.angles} | {1e3 * e:.1f} | {1e3 * g:.1f} | "
              f"{(g - e) / e:.2f} | {1e3 * ec:.1f} | {1e3 * gc:.1f} | {(gc - ec) / ec:.2f} |")
    print()
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
