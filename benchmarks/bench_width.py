"""The beam model's ``plate`` width law against CalculiX 3D on single springs clamped at
both ends (rim end held, hub end on the locked rigid hub; ``embedded`` clamp), for several
widths B, heights H and curvatures.

    python benchmarks/bench_width.py --ccx     # run the missing cases (one ccx at a time)
    python benchmarks/bench_width.py           # the markdown table from the cache
    python benchmarks/bench_width.py --ccx --wheels thesis,s0,...   # whole family wheels

``--wheels``: designs of the one-piece family (benchmarks/onepiece_family.py), linear (2 N,
one increment), hub locked, ``calculix`` against ``calculix-3d`` (2 layers graded 2 : 1):
the width law on whole wheels with the ``embedded`` clamp (the one-piece 3D wheel is beyond
the machine's budget, docs/calculix.md).

Per case: K of the plane-stress model (``calculix``, thin slice) and of the solid model
(half width, C3D20R, 2 layers graded 2 : 1: converged to 1e-4, docs/calculix.md), the ratio
K_3D / K_plane against the beam model's K_plate / K_plane (``mesh.width``), and the beam
plate K against the 3D K. Cached in ``benchmarks/onepiece/width_cache.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.model import plane_model
from inwheel.calculix.solid import SolidOptions, run_stiffness, solid_model
from inwheel.design import Design, load_design
from inwheel.geometry import build_wheel
from inwheel.solvers import analyze

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "benchmarks" / "onepiece" / "width_cache.json"

FIXED: dict[str, Any] = {}
# name: (example, changes, what it probes); one spring, the design's load per spring
CASES: dict[str, tuple[str, dict[str, Any], str]] = {
    "fixed B40": ("handtruck_fixed", {}, "the thesis spring, B 40, H 2.8/1.8"),
    "fixed B10": ("handtruck_fixed", {"wheel.width": 10.0}, "B 10"),
    "fixed B20": ("handtruck_fixed", {"wheel.width": 20.0}, "B 20"),
    "fixed B80": ("handtruck_fixed", {"wheel.width": 80.0}, "B 80"),
    "fixed H×1.6": ("handtruck_fixed", {"spoke.heights.rim": 4.5, "spoke.heights.mid": 2.9},
                    "H 4.5/2.9"),
    "s45": ("handtruck_fixed", {"spoke.slope_rim": 45.0, "spoke.slope_hub": 45.0},
            "ends at 45°, less curved"),
    "relaxed": ("handtruck_fixed", {"spoke.slope_rim": 360.0, "spoke.slope_hub": 360.0},
                "relaxed ends"),
    "straight": ("handtruck_fixed", {"spoke.slope_rim": 0.0, "spoke.slope_hub": 0.0,
                                     "spoke.offset": 0.0},
                 "straight radial spring: only the clamps' restraint"),
    "revolute clamped": ("handtruck_revolute", {"joints.rim": "fixed", "joints.hub": "fixed"},
                         "the revolute C spring clamped, B 50, H 5.4/4.0"),
}


def case_design(name: str) -> Design:
    ex, ch, _ = CASES[name]
    d = load_design(ROOT / "examples" / f"{ex}.toml")
    return d.with_changes(**{"wheel.n_spokes": 1, "load.angles": 1,
                             "load.value": d.load.value / d.wheel.n_spokes, **ch})


def run(d: Design) -> dict[str, Any]:
    g = build_wheel(d)
    t0 = time.perf_counter()
    kp = run_stiffness(d, plane_model(d, g, MeshOptions(), "plane")).stiffness_N_per_mm
    t1 = time.perf_counter()
    k3 = run_stiffness(d, solid_model(d, g, MeshOptions(),
                                      SolidOptions(layers=2, grading=2.0))).stiffness_N_per_mm
    return {"plane_K_N_per_mm": kp, "solid_K_N_per_mm": k3, "plane_wall_s": t1 - t0,
            "solid_wall_s": time.perf_counter() - t1}


def run_wheel(d: Design) -> dict[str, Any]:
    from inwheel.calculix.solve import CalculixOptions, analyze_calculix

    out: dict[str, Any] = {}
    for solver in ("calculix", "calculix-3d"):
        t0 = time.perf_counter()
        r = analyze_calculix(d, solver, CalculixOptions(
            solid=SolidOptions(layers=2, grading=2.0), initial=1.0, maximum=1.0),
            curve=False).response
        out[solver] = {"K_N_per_mm": float(r.stiffness_N_per_mm[0]),
                       "wall_s": time.perf_counter() - t0}
    return out


def beam_k(d: Design, width: str) -> float:
    r = analyze(d.with_changes(**{"mesh.width": width}), curve=False, torsion=False)
    return float(r.stiffness_N_per_mm[0])


def _fill(cache: dict[str, Any], key: str, compute: Callable[[], Any]) -> None:
    """Compute ``cache[key]`` unless it is there (a failure is recorded, the others go on)
    and write the cache at once (a long study survives an interruption)."""
    if key in cache:
        return
    try:
        cache[key] = compute()
    except Exception as exc:  # noqa: BLE001 - recorded, the others go on
        cache[key] = {"error": str(exc)}
    CACHE.parent.mkdir(exist_ok=True)
    CACHE.write_text(json.dumps(cache, indent=1, sort_keys=True))
    print(key, cache[key], flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ccx", action="store_true")
    ap.add_argument("--wheels", default="", help="family designs (comma-separated)")
    a = ap.parse_args()
    cache: dict[str, Any] = json.loads(CACHE.read_text()) if CACHE.exists() else {}
    if a.wheels:
        import sys

        sys.path.insert(0, str(ROOT / "benchmarks"))
        from onepiece_family import family

        fam = family()
        names = [n for n in a.wheels.split(",") if n in fam]
        if a.ccx:
            for n in names:
                _fill(cache, f"wheel {n}", lambda n=n: run_wheel(fam[n]))
            return 0
        print("| wheel (2 N, hub locked, embedded) | calculix K (N/mm) | calculix-3d K | "
              "3D / plane | beam plate / plane | beam plate K | vs calculix-3d |")
        print("|---|---|---|---|---|---|---|")
        we = []
        for n in names:
            c = cache.get(f"wheel {n}")
            bp, bw = beam_k(fam[n], "plane"), beam_k(fam[n], "plate")
            if not c or "error" in c:
                print(f"| {n} | not run | | | {bw / bp:.4f} | {bw:.3f} | |")
                continue
            kp, k3 = c["calculix"]["K_N_per_mm"], c["calculix-3d"]["K_N_per_mm"]
            we.append(bw / k3 - 1.0)
            print(f"| {n} | {kp:.3f} | {k3:.3f} | {k3 / kp:.4f} | {bw / bp:.4f} | {bw:.3f} | "
                  f"**{bw / k3 - 1:+.2%}** |")
        if we:
            print(f"\nbeam plate vs calculix-3d: max |{np.max(np.abs(we)):.2%}|, mean "
                  f"|{np.mean(np.abs(we)):.2%}| over {len(we)} wheels")
        return 0
    if a.ccx:
        for n in CASES:
            _fill(cache, n, lambda n=n: run(case_design(n)))
        return 0
    print("| spring | probes | plane K (N/mm) | 3D K | 3D / plane | beam plate / plane | "
          "beam plate vs 3D |")
    print("|---|---|---|---|---|---|---|")
    errs = []
    for n, (_, _, what) in CASES.items():
        c = cache.get(n)
        d = case_design(n)
        bp, bw = beam_k(d, "plane"), beam_k(d, "plate")
        if not c or "error" in c:
            print(f"| {n} | {what} | not run | | | {bw / bp:.4f} | |")
            continue
        kp, k3 = c["plane_K_N_per_mm"], c["solid_K_N_per_mm"]
        e = bw / bp * kp / k3 - 1.0  # the beam's ratio applied to the plane-stress K
        errs.append(e)
        print(f"| {n} | {what} | {kp:.4f} | {k3:.4f} | {k3 / kp:.4f} | {bw / bp:.4f} | "
              f"**{e:+.2%}** |")
    if errs:
        print(f"\nbeam plate vs 3D (the width factor alone): max |{np.max(np.abs(errs)):.2%}|, "
              f"mean |{np.mean(np.abs(errs)):.2%}| over {len(errs)} springs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
