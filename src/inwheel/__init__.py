"""inwheel: design, analyse and optimize compliant in-wheel suspensions.

The public API, usable from a notebook::

    from inwheel import load_design, analyze
    d = load_design("examples/handtruck_fixed.toml")
    r = analyze(d)
    r.stiffness_N_per_mm, r.max_stress_MPa, r.fluctuation

Names are imported on first use (PEP 562), so ``inwheel --help`` starts without loading the
numerics.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS = {
    "WheelResponse": "inwheel.response",
    "analyze": "inwheel.solvers",
    "get_solver": "inwheel.solvers",
    "solver_names": "inwheel.solvers",
    "prepare": "inwheel.solvers.beam",
    "sensitivities": "inwheel.sensitivity",
    "Design": "inwheel.design",
    "design_from_dict": "inwheel.design",
    "load_design": "inwheel.design",
    "save_design": "inwheel.design",
    "ConvergenceError": "inwheel.errors",
    "GeometryError": "inwheel.errors",
    "InputError": "inwheel.errors",
    "InwheelError": "inwheel.errors",
    "build_wheel": "inwheel.geometry",
    "Material": "inwheel.materials",
    "get_material": "inwheel.materials",
}

__all__ = [
    "ConvergenceError",
    "Design",
    "GeometryError",
    "InputError",
    "InwheelError",
    "Material",
    "WheelResponse",
    "__version__",
    "analyze",
    "build_wheel",
    "design_from_dict",
    "get_material",
    "get_solver",
    "load_design",
    "prepare",
    "save_design",
    "sensitivities",
    "solver_names",
]

if TYPE_CHECKING:
    from inwheel.design import Design, design_from_dict, load_design, save_design
    from inwheel.errors import ConvergenceError, GeometryError, InputError, InwheelError
    from inwheel.geometry import build_wheel
    from inwheel.materials import Material, get_material
    from inwheel.response import WheelResponse
    from inwheel.sensitivity import sensitivities
    from inwheel.solvers import analyze, get_solver, solver_names
    from inwheel.solvers.beam import prepare


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'inwheel' has no attribute {name!r}")
