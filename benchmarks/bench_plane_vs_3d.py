"""Plane stress against the 3D models at the real width, on whole wheels: K and peak stress at
the first load angle, hub locked and free, for the two bundled designs and the main job's
optimized design, with the wall time of every run.

    python benchmarks/bench_plane_vs_3d.py [--only fixed,revolute,optimized] [--hub locked,free]
                                           [--models calculix-3d,...] [--layers 4]
                                           [--timeout 1800] [--out table.md]

Rows are printed (and appended to ``--out``) as each run finishes; a run that fails prints
its one-line reason. The optimized design is what ``scripts/demo`` writes
(``examples/optimize_handtruck_fixed.toml`` optimized with its own seed and budget), made
here in-process. Each 3D run of a seven-spring wheel takes minutes to tens of minutes on two
cores; run it in the background.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

from inwheel.calculix.solid import SolidOptions
from inwheel.calculix.solve import CalculixOptions
from inwheel.design import Design, load_design
from inwheel.errors import InwheelError
from inwheel.solvers import analyze

ROOT = Path(__file__).resolve().parents[1]


def designs(only: list[str]) -> dict[str, Design]:
    out: dict[str, Design] = {}
    if "fixed" in only:
        out["fixed"] = load_design(ROOT / "examples/handtruck_fixed.toml")
    if "revolute" in only:
        out["revolute"] = load_design(ROOT / "examples/handtruck_revolute.toml")
    if "optimized" in only:
        from inwheel.optimize import start_run

        res = start_run(load_design(ROOT / "examples/optimize_handtruck_fixed.toml"), None)
        out["optimized"] = res.chosen_design()
    return out


def pairs(d: Design) -> list[tuple[str, str]]:
    """(plane model, its 3D counterpart) for the design's joints."""
    p = [("calculix", "calculix-3d")]
    if d.joints.hub == "fixed" and d.joints.rim == "fixed":
        p.append(("calculix-onepiece", "calculix-onepiece-3d"))
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", default="fixed,revolute,optimized")
    ap.add_argument("--hub", default="locked,free")
    ap.add_argument("--models", default="",
                    help="only these models (comma separated; default: all pairs)")
    ap.add_argument("--layers", type=int, default=4, help="half-width layers of the 3D models")
    ap.add_argument("--timeout", type=float, default=1800.0, help="per ccx run (s)")
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    wanted = set(filter(None, a.models.split(",")))
    opts = replace(CalculixOptions(), solid=SolidOptions(layers=a.layers), timeout=a.timeout)
    head = ("| design | hub | model | K (N/mm) | 3D / plane | peak (MPa) | 3D / plane | "
            "wall (s) |\n|---|---|---|---|---|---|---|---|")

    def emit(line: str) -> None:
        print(line, flush=True)
        if a.out is not None:
            with a.out.open("a", encoding="utf-8") as f:
                f.write(line + "\n")

    emit(head)
    for name, d0 in designs(a.only.split(",")).items():
        for hub in a.hub.split(","):
            d = d0.with_changes(**{"load.angles": 1, "load.hub_rotation": hub})
            for plane, solid in pairs(d):
                ref: tuple[float, float] | None = None
                for model in (plane, solid):
                    if wanted and model not in wanted:
                        continue
                    t0 = time.perf_counter()
                    try:
                        r = analyze(d, model, options=opts, curve=False, torsion=False)
                    except InwheelError as exc:
                        emit(f"| {name} | {hub} | {model} | failed: {exc} | | | | "
                             f"{time.perf_counter() - t0:.0f} |")
                        continue
                    k, s = float(r.stiffness_N_per_mm[0]), r.max_stress_MPa
                    rk = rs = ""
                    if model == plane:
                        ref = (k, s)
                    elif ref is not None:
                        rk, rs = f"{k / ref[0]:.4f}", f"{s / ref[1]:.4f}"
                    label = f"{model} ({a.layers} layers)" if model.endswith("-3d") else model
                    emit(f"| {name} | {hub} | {label} | {k:.3f} | {rk} | {s:.2f} | {rs} | "
                         f"{time.perf_counter() - t0:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
