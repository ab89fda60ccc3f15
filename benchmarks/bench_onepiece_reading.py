"""The beam model's ``fused`` clamp against CalculiX's one-piece wheel on the validation
family (benchmarks/onepiece_family.py): K and peak stress (without the singular corners) at
the first load angle, hub locked and free.

    python benchmarks/bench_onepiece_reading.py --ccx [--hub locked,free] [--only a,b]
    python benchmarks/bench_onepiece_reading.py            # the markdown tables

The comparison is linear: every design at ``LOAD_N`` (2 N, one NLGEOM increment in ccx: six
times cheaper than the nominal 200 N, and the readings are about the small-strain
stiffness; peak stresses are reported scaled to 200 N). ``--ccx`` runs the missing
``calculix-onepiece`` cases one at a time (plane stress, the coarse one-piece mesh ``MESH``
below: checked against the finer mesh on the thesis wheel, docs/analysis.md) and caches
every result in
``benchmarks/onepiece/onepiece_cache.json``, so nothing is computed twice. Without
``--ccx`` the tables use the cache and the beam solver only (a second): the wedge constant
``joints.wedge_gap`` fitted on ``FIT`` (hub locked) and the errors of the fit and of the
validation part apart.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from onepiece_family import CHANGES, FIT, family  # noqa: E402

from inwheel.calculix.mesh import MeshOptions  # noqa: E402
from inwheel.calculix.solve import CalculixOptions, analyze_calculix  # noqa: E402
from inwheel.design import Design  # noqa: E402
from inwheel.solvers import analyze  # noqa: E402

CACHE = Path(__file__).resolve().parent / "onepiece" / "onepiece_cache.json"
# the coarse one-piece mesh of the family (rings 8 mm, aspect 6 mid-spring, 1 H joint zones)
MESH = MeshOptions(ring_size=8.0, aspect=6.0, joint_zone=1.0)
# the finer mesh it is checked against (rings 4 mm as docs/calculix.md, default aspect, zones)
FINE = MeshOptions(ring_size=4.0)
LOAD_N = 2.0  # linear comparison (module doc)


def key(name: str, hub: str, mesh: MeshOptions, half_pitch: bool = False,
        load: float = LOAD_N) -> str:
    k = f"{name}|{hub}|ring{mesh.ring_size}|aspect{mesh.aspect}|zone{mesh.joint_zone}"
    k += "|half-pitch" if half_pitch else ""
    return k if load == LOAD_N else k + f"|{load:g}N"


def at_half_pitch(d: Design) -> Design:
    """The load turned by half a spring pitch (the last of the design's load angles)."""
    return d.with_changes(**{"load.direction": d.load.direction + 180.0 / d.wheel.n_spokes})


def load_cache() -> dict[str, Any]:
    return json.loads(CACHE.read_text()) if CACHE.exists() else {}


def run_ccx(d: Design, mesh: MeshOptions) -> dict[str, Any]:
    t0 = time.perf_counter()
    lin = d.load.value == LOAD_N
    opts = CalculixOptions(mesh=mesh, initial=1.0, maximum=1.0) if lin else \
        CalculixOptions(mesh=mesh)
    r = analyze_calculix(d, "calculix-onepiece", opts, curve=False)
    scale = 200.0 / d.load.value
    det = r.details
    return {"K_N_per_mm": float(r.response.stiffness_N_per_mm[0]),
            "max_stress_MPa": scale * float(r.response.max_stress_MPa),
            "max_stress_s_mm": float(det.von_mises_no_corners.s_mm),
            "max_stress_with_corners_MPa": scale * float(det.von_mises_all.value),
            "nodes": det.n_nodes, "wall_s": time.perf_counter() - t0,
            "mesh": asdict(mesh)}


def beam(d: Design, clamp: str, wedge: float, width: str = "plane",
         curved: bool = True) -> tuple[float, float]:
    """K (N/mm) and peak stress at 200 N (MPa, linear) of the beam model at ``LOAD_N``
    (``curved``: with the curved bar's inner-fibre factor, ``mesh.curved_stress``)."""
    r = analyze(d.with_changes(**{"joints.clamp": clamp, "joints.wedge_gap": wedge,
                                  "mesh.width": width, "mesh.curved_stress": curved}),
                curve=False, torsion=False)
    return float(r.stiffness_N_per_mm[0]), 200.0 / d.load.value * float(r.max_stress_MPa)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ccx", action="store_true")
    ap.add_argument("--hub", default="locked")
    ap.add_argument("--only", default="")
    ap.add_argument("--half-pitch", default="",
                    help="with --ccx: these designs also with the load at half a pitch")
    ap.add_argument("--load", type=float, default=LOAD_N,
                    help="load (N); other than 2 N: nonlinear, NLGEOM increments as "
                         "analyze_calculix (a free hub turns only nonlinearly: the linear "
                         "stiffness of N ≥ 3 equal springs has no translation–rotation "
                         "coupling)")
    ap.add_argument("--mesh-check", action="store_true",
                    help="with --ccx: the thesis wheel on the finer mesh FINE too")
    ap.add_argument("--wedge", type=float, default=None,
                    help="use this wedge_gap instead of fitting it")
    a = ap.parse_args()
    fam = family(a.load)
    names = [n for n in fam if not a.only or n in a.only.split(",")]
    hubs = a.hub.split(",")
    if a.ccx:
        todo = [(n, hub, MESH, False) for hub in hubs for n in names]
        if a.mesh_check:
            todo.insert(1, ("thesis", "locked", FINE, False))
        todo += [(n, hub, MESH, True) for hub in hubs for n in a.half_pitch.split(",") if n]
        for n, hub, mesh, half in todo:
            if True:
                cache = load_cache()
                k = key(n, hub, mesh, half, a.load)
                if k in cache:
                    continue
                d = fam[n].with_changes(**{"load.hub_rotation": hub})
                d = at_half_pitch(d) if half else d
                try:
                    cache[k] = run_ccx(d, mesh)
                except Exception as exc:  # noqa: BLE001 - recorded, the family goes on
                    cache[k] = {"error": str(exc)}
                cache = {**load_cache(), k: cache[k]}
                CACHE.parent.mkdir(exist_ok=True)
                CACHE.write_text(json.dumps(cache, indent=1, sort_keys=True))
                print(n, hub, cache[k], flush=True)
        return 0
    cache = load_cache()

    def ref(n: str, hub: str) -> dict[str, Any] | None:
        c = cache.get(key(n, hub, MESH, False, a.load))
        return c if c and "error" not in c else None

    def errors(wedge: float, part: list[str], hub: str) -> tuple[np.ndarray, np.ndarray]:
        ek, es = [], []
        for n in part:
            c = ref(n, hub)
            if c is None:
                continue
            k, s = beam(fam[n].with_changes(**{"load.hub_rotation": hub}), "fused", wedge)
            ek.append(k / c["K_N_per_mm"] - 1.0)
            es.append(s / c["max_stress_MPa"] - 1.0)
        return np.array(ek), np.array(es)

    fit = [n for n in names if n in FIT]
    if a.wedge is None:
        grid = np.round(np.arange(-0.5, 1.001, 0.025), 3)
        scores = [float(np.max(np.abs(errors(float(c), fit, "locked")[0])))
                  for c in grid]
        wedge = float(grid[int(np.argmin(scores))])
    else:
        wedge = a.wedge
    print(f"wedge_gap = {wedge} (fitted on {', '.join(fit)}: max |K error| on the fit part)\n")
    for hub in hubs:
        print(f"hub {hub}:\n")
        print("| design | part | probes | one-piece K (N/mm) | embedded K | fused K | "
              "error | one-piece peak (MPa) | fused peak, curved bar | error | "
              "(straight-bar fibre) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        stats: dict[str, list[tuple[float, float]]] = {"fit": [], "validation": []}
        for n in names:
            c = ref(n, hub)
            d = fam[n].with_changes(**{"load.hub_rotation": hub})
            ke, _ = beam(d, "embedded", 0.0)
            kf, sf = beam(d, "fused", wedge)
            _, sf_straight = beam(d, "fused", wedge, curved=False)
            part = "fit" if n in FIT else "validation"
            if c is None:
                print(f"| {n} | {part} | {CHANGES[n][1]} | not run | {ke:.3f} | {kf:.3f} "
                      "| | | | |")
                continue
            k0, s0 = c["K_N_per_mm"], c["max_stress_MPa"]
            stats[part].append((kf / k0 - 1.0, sf / s0 - 1.0))
            print(f"| {n} | {part} | {CHANGES[n][1]} | {k0:.3f} | {ke:.3f} ({ke / k0 - 1:+.1%}) "
                  f"| {kf:.3f} | **{kf / k0 - 1:+.1%}** | {s0:.2f} | {sf:.2f} "
                  f"| {sf / s0 - 1:+.1%} | {sf_straight / s0 - 1:+.1%} |")
        for n in names:
            c = cache.get(key(n, hub, MESH, True, a.load))
            if not c or "error" in c:
                continue
            d = at_half_pitch(fam[n].with_changes(**{"load.hub_rotation": hub}))
            kf, sf = beam(d, "fused", wedge)
            k0, s0 = c["K_N_per_mm"], c["max_stress_MPa"]
            print(f"| {n}, load at half a pitch | | spot check | {k0:.3f} | | {kf:.3f} | "
                  f"**{kf / k0 - 1:+.1%}** | {s0:.2f} | {sf:.2f} | {sf / s0 - 1:+.1%} | |")
        print()
        for part, v in stats.items():
            if not v:
                continue
            e = np.array(v)
            print(f"- {part} ({len(v)} designs): K error max |{np.max(np.abs(e[:, 0])):.1%}|"
                  f", mean |{np.mean(np.abs(e[:, 0])):.1%}|; peak-stress error max "
                  f"|{np.max(np.abs(e[:, 1])):.1%}|, mean |{np.mean(np.abs(e[:, 1])):.1%}|")
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
