"""Requirements: a test list (a manufacturer's, the thesis's) checked on a design with pass,
fail or "not computed" and a margin per requirement (``docs/requirements.md``).

    >>> from inwheel import load_design
    >>> from inwheel.requirements import evaluate, requirements_from_dict
    >>> reqs = requirements_from_dict({
    ...     "stopper_gap": 12.0,
    ...     "k": {"kind": "stiffness", "min": 121.5, "max": 148.5},
    ...     "static": {"kind": "stopper", "load": 5338.0},
    ...     "cor": {"kind": "restitution"}})
    >>> d = load_design("examples/handtruck_revolute.toml").with_mesh(elements=40)  # real width
    >>> for r in evaluate(d, reqs):
    ...     print(f"{r.name:13s} {r.status:12s} {r.value or 0:7.2f} {r.unit or '-'}")
    k             fail          160.60 N/mm
    static        fail           92.50 MPa
    static/engage fail           92.50 MPa
    cor           not computed    0.00 -

The whole thesis list is ``examples/requirements_handtruck.toml``
(:func:`load_requirements`); its side load runs the 3D CalculiX model
(:func:`inwheel.calculix.side.side_load`, "not computed" without ccx).

:mod:`~inwheel.requirements.spec` reads the file (schema only, no solver);
:mod:`~inwheel.requirements.checks` computes the rows on the beam model
(:mod:`~inwheel.requirements.probe`, :mod:`~inwheel.requirements.contact`,
:mod:`~inwheel.requirements.fatigue`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from inwheel.requirements.spec import (
    Requirement,
    Requirements,
    load_requirements,
    requirements_from_dict,
)

if TYPE_CHECKING:
    from inwheel.calculix.side import SideLoadOptions
    from inwheel.design import Design
    from inwheel.requirements.checks import Row


def evaluate(design: Design, reqs: Requirements,
             side_options: SideLoadOptions | None = None) -> list[Row]:
    """Every requirement of ``reqs`` on ``design``: the rows of the table (``side_options``:
    the mesh and rim condition of the 3D side-load run, :mod:`inwheel.calculix.side`)."""
    from inwheel.requirements.checks import evaluate as _evaluate

    return _evaluate(design, reqs, side_options)


def __getattr__(name: str) -> Any:
    if name == "Row":
        from inwheel.requirements.checks import Row

        return Row
    raise AttributeError(name)


__all__ = ["Requirement", "Requirements", "Row", "evaluate", "load_requirements",
           "requirements_from_dict"]
