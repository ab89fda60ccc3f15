"""The side load on the bundled wheels (``inwheel.calculix.side``): the thesis's 300 lb
(1334 N) lateral force on the rim, 3D CalculiX models, three meshes (two refinements), rim
free to tilt (force at the contact point) and guided. One ccx run at a time; prints one JSON
line per run (the tables of docs/calculix.md, "The side load").

    PYTHONPATH=src python benchmarks/bench_side_load.py [--quick] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.side import SideLoadOptions, side_load
from inwheel.calculix.solid import SolidOptions
from inwheel.design import load_design

ROOT = Path(__file__).resolve().parents[1]
FORCE_N = 1334.0  # 300 lb
LEVELS = (  # (name, plane mesh, layers per half width)
    ("coarse", MeshOptions(aspect=6.0), 1),
    ("medium", MeshOptions(), 2),
    ("fine", MeshOptions(through=6, aspect=2.0), 4),
)
CASES = (  # (design, model, levels, rims)
    ("handtruck_revolute", "calculix-3d", 3, ("free", "guided")),
    ("handtruck_fixed", "calculix-3d", 3, ("free", "guided")),
    ("handtruck_fixed", "calculix-onepiece-3d", 1, ("free",)),
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the coarse mesh only")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    out = open(a.out, "a") if a.out else sys.stdout  # noqa: SIM115
    for name, model, n_levels, rims in CASES:
        d = load_design(ROOT / "examples" / f"{name}.toml")
        for level, mesh, layers in LEVELS[: 1 if a.quick else n_levels]:
            for rim in rims:
                if level == "fine" and rim == "guided":
                    continue
                o = SideLoadOptions(mesh=mesh, solid=SolidOptions(layers=layers), rim=rim,
                                    timeout=3600.0)
                try:
                    r = side_load(d, FORCE_N, model, replace(o))
                    row = {"design": name, "level": level, **r.to_json()}
                except Exception as exc:  # report and go on with the next run
                    row = {"design": name, "model": model, "level": level, "rim": rim,
                           "error": str(exc)}
                print(json.dumps(row), file=out, flush=True)


if __name__ == "__main__":
    main()
