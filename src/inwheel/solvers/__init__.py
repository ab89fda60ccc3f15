"""Solvers: one :class:`Solver` protocol, one registry, one :func:`analyze`.

Every solver — the built-in beam solver and each CalculiX model — turns a
:class:`~inwheel.design.Design` into the same :class:`~inwheel.response.WheelResponse` in two
steps: :meth:`Solver.prepare` (geometry, checks, the solver's model; cheap, and where an
unsupported combination of options stops with an :class:`~inwheel.errors.InputError` before
any meshing or solving) and :meth:`Solver.solve` (the analysis). The CLI, the optimizer, the
report and the GUI reach solvers only through this module::

    >>> from inwheel import analyze, load_design
    >>> d = load_design("examples/handtruck_fixed.toml")   # the thesis's optimum, 240 elements
    >>> r = analyze(d, solver="beam", curve=False, torsion=False)   # as built (the defaults)
    >>> r.solver, r.hub_rotation, f"{r.stiffness_N_per_mm[0]:.2f} N/mm", f"{r.max_stress_MPa:.1f}"
    ('beam', 'locked', '30.42 N/mm', '31.1')
    >>> from inwheel.design import THESIS_READING   # embedded clamp, plane, straight bar
    >>> thesis = d.with_changes(**THESIS_READING)
    >>> r = analyze(thesis, curve=False, torsion=False)
    >>> f"{r.stiffness_N_per_mm[0]:.2f} N/mm", f"{r.max_stress_MPa:.1f}"
    ('22.72 N/mm', '33.8')

Adding a solver is one module with a class that implements :class:`Solver` and one line in
:data:`REGISTRY` (see ``docs/architecture.md``).
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from inwheel.errors import InputError

if TYPE_CHECKING:
    from inwheel.design import Design
    from inwheel.geometry import WheelGeometry
    from inwheel.response import WheelResponse

# name -> ("module:Class", one-line description). Imported only when the solver is used, so
# listing the solvers (``inwheel analyze --help``) loads no numerics.
REGISTRY: dict[str, tuple[str, str]] = {
    "beam": ("inwheel.solvers.beam:BeamSolver",
             "built-in large-deflection corotational beam solver (about 1 ms)"),
    "calculix": ("inwheel.solvers.calculix:PlaneStressSolver",
                 "CalculiX plane-stress (CPS8R) springs between rigid hub and rim"),
    "calculix-onepiece": ("inwheel.solvers.calculix:OnePieceSolver",
                          "CalculiX plane-stress one-piece wheel (hub, springs, rim fused; "
                          "fixed joints)"),
    "calculix-beam": ("inwheel.solvers.calculix:BeamElementSolver",
                      "CalculiX B32R beam springs between rigid hub and rim"),
    "calculix-3d": ("inwheel.solvers.calculix:SolidSolver",
                    "CalculiX 3D: the plane-stress springs extruded through the real width "
                    "in C3D20R bricks"),
    "calculix-onepiece-3d": ("inwheel.solvers.calculix:OnePieceSolidSolver",
                             "CalculiX 3D one-piece wheel at its real width (fixed joints)"),
}


@dataclass(frozen=True)
class Prepared:
    """A design made ready for one solver: its geometry (checked) and the solver's own model
    (beam: :class:`~inwheel.beam.BeamModel`; CalculiX: None until meshed). Reusable across
    solves of the same design."""

    design: Design
    geometry: WheelGeometry
    solver: str
    model: Any = None


@runtime_checkable
class Solver(Protocol):
    """A wheel solver. ``name`` is its registry name."""

    name: str

    def prepare(self, design: Design) -> Prepared:
        """Geometry, checks and the solver's model. Raises :class:`InputError` (naming the
        field) for an invalid design or a combination this solver does not support."""
        ...

    def solve(self, prepared: Prepared, *, curve: bool = True,
              torsion: bool = True) -> WheelResponse:
        """Analyse at every load angle (``curve``: also the force–travel curve to the
        maximum load; ``torsion``: also the torsional stiffness where the solver has it).
        Raises :class:`~inwheel.errors.ConvergenceError` rather than return an unconverged
        result."""
        ...


def solver_names() -> tuple[str, ...]:
    """The registered solver names, the built-in beam solver first."""
    return tuple(REGISTRY)


def get_solver(name: str, **options: Any) -> Solver:
    """The solver registered as ``name``, constructed with ``options`` (e.g.
    ``get_solver("calculix", options=CalculixOptions(jobs=2))``)."""
    if name not in REGISTRY:
        close = difflib.get_close_matches(name, REGISTRY, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise InputError(f"unknown solver {name!r}; available: {', '.join(REGISTRY)}.{hint}",
                         "solver")
    module, cls = REGISTRY[name][0].split(":")
    solver: Solver = getattr(importlib.import_module(module), cls)(**options)
    return solver


def analyze(design: Design, solver: str = "beam", *, curve: bool = True,
            torsion: bool = True, **options: Any) -> WheelResponse:
    """Analyse ``design`` with the solver registered as ``solver`` (see :data:`REGISTRY`)."""
    s = get_solver(solver, **options)
    return s.solve(s.prepare(design), curve=curve, torsion=torsion)


__all__ = ["REGISTRY", "Prepared", "Solver", "analyze", "get_solver", "solver_names"]
