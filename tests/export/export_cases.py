"""Closed-form designs and formulas shared by the export, materials and report tests."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def annulus_raw(joint: str = "fixed") -> dict[str, Any]:
    """Straight radial springs of constant height: the profile has a closed-form area.
    Fixed joints: bodies overlap the spring ends (hub body 22 > R_H 20, rim body 78 < R_R 80).
    """
    wheel: dict[str, Any] = {"hub_radius": 20.0, "rim_radius": 80.0, "width": 10.0,
                             "n_spokes": 6}
    if joint == "fixed":
        wheel |= {"hub_body_radius": 22.0, "rim_body_radius": 78.0}
    return {
        "name": f"annulus_{joint}",
        "wheel": wheel,
        "spoke": {"phi": 0.0, "length_fraction": 0.5, "offset": 0.0, "slope_rim": 360.0,
                  "slope_hub": 360.0, "heights": {"rim": 3.0, "mid": 3.0, "hub": 3.0}},
        "joints": {"hub": joint, "rim": joint, "pin_radius": 5.0},
        "material": {"name": "delrin-100"},
        "load": {"type": "force", "value": 50.0, "direction": -90.0, "angles": 2,
                 "design_stress": 30.0, "target_stiffness": 100.0},
        "mesh": {"elements": 20},
    }


def chord_integral(R: float, a: float) -> float:
    """∫_{-a}^{a} sqrt(R² − y²) dy (the area under a circle's chord band)."""
    return a * math.sqrt(R * R - a * a) + R * R * math.asin(a / R)
