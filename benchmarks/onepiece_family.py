"""The validation family of fixed-joint (one-piece) wheels for the beam readings of the fused
joint and of the width (docs/analysis.md, *The fused clamp*): every design is the thesis's
fixed wheel (``examples/handtruck_fixed.toml``) with a few fields changed, plus the main
job's optimizer result. ``FIT`` names the part a constant of a reading is fitted on; the
rest is the validation part.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from inwheel.design import Design, load_design

ROOT = Path(__file__).resolve().parents[1]

# name: (changes to the thesis's fixed wheel, what the design probes)
CHANGES: dict[str, tuple[dict[str, Any], str]] = {
    "thesis": ({}, "tangential ends (90/90), bodies flush, N 7, H 2.8/1.8"),
    "s45": ({"spoke.slope_rim": 45.0, "spoke.slope_hub": 45.0}, "ends at 45°"),
    "s0": ({"spoke.slope_rim": 0.0, "spoke.slope_hub": 0.0, "spoke.offset": 30.0},
           "radial ends"),
    "relaxed": ({"spoke.slope_rim": 360.0, "spoke.slope_hub": 360.0}, "relaxed ends"),
    "r90h0": ({"spoke.slope_rim": 90.0, "spoke.slope_hub": 0.0, "spoke.phi": 15.0,
               "spoke.offset": 40.0}, "tangential rim, radial hub, PHI 15"),
    "r0h90": ({"spoke.slope_rim": 0.0, "spoke.slope_hub": 90.0, "spoke.phi": -10.0,
               "spoke.offset": 40.0}, "radial rim, tangential hub, PHI −10"),
    "r45h360": ({"spoke.slope_rim": 45.0, "spoke.slope_hub": 360.0, "spoke.phi": 20.0},
                "45° rim, relaxed hub, PHI 20"),
    "bodies": ({"wheel.hub_body_radius": 27.0, "wheel.rim_body_radius": 85.0},
               "tangential, hub body 27 > R_H, rim body 85 < R_R"),
    "n5": ({"wheel.n_spokes": 5, "spoke.heights.rim": 4.0, "spoke.heights.mid": 2.5},
           "N 5, H 4/2.5"),
    "n9": ({"wheel.n_spokes": 9, "spoke.heights.rim": 1.8, "spoke.heights.mid": 1.5,
            "spoke.offset": 40.0}, "N 9, H 1.8/1.5"),
    "radial8": ({"wheel.n_spokes": 8, "spoke.slope_rim": 0.0, "spoke.slope_hub": 0.0,
                 "spoke.offset": 25.0, "spoke.heights.rim": 5.0, "spoke.heights.mid": 3.5},
                "stiff: N 8, radial ends, H 5/3.5"),
    "s45b": ({"spoke.slope_rim": 45.0, "spoke.slope_hub": 45.0, "spoke.phi": 10.0,
              "wheel.hub_body_radius": 26.0, "wheel.rim_body_radius": 86.0,
              "spoke.heights.rim": 3.5, "spoke.heights.mid": 2.2}, "45°, PHI 10, bodies in"),
    "relaxed6": ({"wheel.n_spokes": 6, "spoke.slope_rim": 360.0, "spoke.slope_hub": 360.0,
                  "spoke.heights.rim": 2.0, "spoke.heights.hub": 3.0,
                  "spoke.heights.mid": 1.6}, "relaxed, N 6, H 2/1.6/3"),
    "optimized": ({}, "the optimizer's result (examples/optimize_handtruck_fixed.toml)"),
}

# the part a reading's constant is fitted on (the others validate it)
FIT = ("thesis", "s0", "r90h0", "bodies", "n9", "relaxed6")


def family(load_N: float = 2.0) -> dict[str, Design]:
    """Every design of the family at ``load_N`` (default 2 N: the linear comparison of
    benchmarks/bench_onepiece_reading.py), one load angle (the first), 240 elements per
    spring."""
    base = load_design(ROOT / "examples/handtruck_fixed.toml")
    out: dict[str, Design] = {}
    for name, (ch, _) in CHANGES.items():
        if name == "optimized":
            d = load_design(ROOT / "benchmarks/onepiece/optimized_fixed.toml")
        else:
            d = base.with_changes(**ch)
        out[name] = d.with_changes(**{"load.angles": 1, "mesh.elements": 240,
                                      "load.value": load_N, "load.max_load": None})
    return out
