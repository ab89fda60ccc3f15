"""What the requirements cost an optimization: ms per evaluation with and without
``optimize.requirements`` (the bundled hand-truck list), per requirement kind, on the bundled
optimization problems at their search meshes (docs/optimize.md, "Requirements as
constraints").

    python benchmarks/bench_requirements_loop.py [--points 8] [--seed 1]

Each point of a seeded set in the unit box is evaluated twice (warm, then timed) with and
without the list; the kinds are timed one by one on the start design.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

from inwheel.design import load_design
from inwheel.optimize.cost import evaluate
from inwheel.optimize.problem import problem_from_design
from inwheel.requirements import load_requirements
from inwheel.requirements.checks import Evaluator
from inwheel.requirements.spec import LOOP_KINDS

ROOT = Path(__file__).resolve().parents[1]
LIST = ROOT / "examples" / "requirements_handtruck.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    reqs = load_requirements(LIST)
    for name in ("optimize_handtruck_revolute", "optimize_handtruck_fixed"):
        d = load_design(ROOT / "examples" / f"{name}.toml")
        assert d.optimize is not None
        with_reqs = dataclasses.replace(d, optimize=dataclasses.replace(d.optimize,
                                                                        requirements=reqs))
        plain = problem_from_design(d, check_bounds=False)
        held = problem_from_design(with_reqs, check_bounds=False)
        rng = np.random.default_rng(args.seed)
        pts = [np.array(plain.start)] + [0.5 + 0.3 * (rng.random(plain.n) - 0.5)
                                         for _ in range(args.points - 1)]
        t_plain, t_held, status = [], [], []
        for u in pts:
            evaluate(plain, u)                     # warm (compiled kernels, caches)
            t0 = time.perf_counter()
            e0 = evaluate(plain, u)
            t_plain.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            e1 = evaluate(held, u)
            t_held.append(time.perf_counter() - t0)
            status.append(f"{e0.status}/{e1.status}")
        mp, mh = statistics.median(t_plain), statistics.median(t_held)
        print(f"{name}: {plain.design.mesh.elements} elements, {plain.design.load.angles} "
              f"angles, {len(pts)} points ({', '.join(status)})")
        print(f"  plain evaluation   median {1e3 * mp:8.1f} ms  (min {1e3 * min(t_plain):.1f},"
              f" max {1e3 * max(t_plain):.1f})")
        print(f"  with the list      median {1e3 * mh:8.1f} ms  (min {1e3 * min(t_held):.1f},"
              f" max {1e3 * max(t_held):.1f})")
        print(f"  added              median {1e3 * (mh - mp):8.1f} ms per evaluation "
              f"({mh / mp:.1f} x)")
        start = plain.design_at(np.array(plain.start))
        ev = Evaluator(start, reqs, loop=True)
        handlers = {"stiffness": ev.stiffness, "travel": ev.travel, "stopper": ev.stopper,
                    "contact": ev.contact, "cyclic": ev.cyclic,
                    "rolling_fatigue": ev.rolling_fatigue, "impact": ev.impact,
                    "temperature": ev.temperature}
        for r in reqs.items:
            if r.kind not in LOOP_KINDS:
                continue
            t0 = time.perf_counter()
            handlers[r.kind](r)
            print(f"    {r.name:22s} {1e3 * (time.perf_counter() - t0):8.1f} ms "
                  "(start design, in list order: later kinds reuse earlier solves)")


if __name__ == "__main__":
    main()
