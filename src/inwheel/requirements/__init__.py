"""Requirements: a test list (a manufacturer's, the thesis's) checked on a design with pass,
fail or "not computed" and a margin per requirement (``docs/requirements.md``).

    >>> from inwheel import load_design
    >>> from inwheel.requirements import evaluate, load_requirements
    >>> rows = evaluate(load_design("examples/handtruck_revolute.toml"),
    ...                 load_requirements("examples/requirements_handtruck.toml"))
    >>> sorted({r.status for r in rows})
    ['fail', 'not computed', 'pass']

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
    from inwheel.design import Design
    from inwheel.requirements.checks import Row


def evaluate(design: Design, reqs: Requirements) -> list[Row]:
    """Every requirement of ``reqs`` on ``design``: the rows of the table."""
    from inwheel.requirements.checks import evaluate as _evaluate

    return _evaluate(design, reqs)


def __getattr__(name: str) -> Any:
    if name == "Row":
        from inwheel.requirements.checks import Row

        return Row
    raise AttributeError(name)


__all__ = ["Requirement", "Requirements", "Row", "evaluate", "load_requirements",
           "requirements_from_dict"]
