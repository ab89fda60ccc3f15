"""A linear spring wheel for the requirements tests: N straight radial springs (the closed
form of tests/wheel/test_wheel_closed_form.py), K = (N/2)(EA/L + 12EI/(L³(1+Φ)))."""

from __future__ import annotations

from typing import Any

from inwheel.design import Design, design_from_dict

E, NU, B = 3100.0, 0.35, 40.0
KAPPA = 5.0 / 6.0


def radial_design(n: int = 5, hub_radius: float = 22.0, rim_radius: float = 90.0,
                  height: float = 2.8, material: dict[str, Any] | None = None,
                  elements: int = 4, **wheel: Any) -> Design:
    return design_from_dict({
        "name": f"radial{n}",
        "wheel": {"hub_radius": hub_radius, "rim_radius": rim_radius, "width": B,
                  "n_spokes": n, **wheel},
        "spoke": {"phi": 0.0, "length_fraction": 0.5, "offset": 0.0, "slope_rim": 0.0,
                  "slope_hub": 0.0, "heights": {"rim": height, "mid": height, "hub": height}},
        "joints": {"hub": "fixed", "rim": "fixed", "clamp": "keypoint"},
        "material": material or {"E": E, "nu": NU},
        "load": {"type": "force", "value": 1.0, "direction": -90.0, "angles": 3},
        # the closed forms are plane-stress straight beams clamped at the keypoints
        "mesh": {"elements": elements, "shear": True, "width": "plane", "curved_stress": False},
    })


def radial_K(n: int = 5, hub_radius: float = 22.0, rim_radius: float = 90.0,
             height: float = 2.8, e: float = E, nu: float = NU) -> float:
    """The closed-form wheel stiffness (N/mm) of :func:`radial_design`."""
    L = rim_radius - hub_radius
    A, I = B * height, B * height**3 / 12.0  # noqa: E741
    phi = 12.0 * e * I / (KAPPA * e / (2.0 * (1.0 + nu)) * A * L**2)
    return n / 2 * (e * A / L + 12 * e * I / (L**3 * (1 + phi)))
