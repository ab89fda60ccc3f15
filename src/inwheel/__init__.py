"""inwheel: design, analyse and optimize compliant in-wheel suspensions.

The public API, usable from a notebook::

    from inwheel import load_design, analyze
    d = load_design("examples/handtruck_fixed.toml")
    r = analyze(d)
    r.stiffness_N_per_mm, r.max_stress_MPa, r.fluctuation
"""

from __future__ import annotations

from inwheel.analysis import WheelResponse, analyze, prepare
from inwheel.design import Design, design_from_dict, load_design, save_design
from inwheel.errors import ConvergenceError, GeometryError, InputError, InwheelError
from inwheel.geometry import build_wheel
from inwheel.materials import Material, get_material

__version__ = "0.1.0"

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
    "load_design",
    "prepare",
    "save_design",
]
