"""Exceptions. Every error a user can cause is an :class:`InputError` naming the field,
the value and what would be valid; the CLI prints it as one line and exits 2."""

from __future__ import annotations


class InwheelError(Exception):
    """Base class of all errors raised by inwheel."""


class InputError(InwheelError, ValueError):
    """A user mistake: bad field, bad value, missing file, invalid geometry.

    ``field`` is the design-file key (dotted, e.g. ``spoke.l_r``) when there is one.
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        self.field = field
        super().__init__(f"{field}: {message}" if field else message)


class GeometryError(InputError):
    """The design's geometry is invalid (spring leaves the annulus, outlines touch, ...)."""


class ConvergenceError(InwheelError):
    """A nonlinear solve did not converge. Never a silent number: carries the last converged load.

    ``last_converged`` is the load factor (0..1) of the last converged step and
    ``last_converged_load`` that load in user units (N or mm).
    """

    def __init__(self, message: str, last_converged: float = 0.0,
                 last_converged_load: float = 0.0) -> None:
        self.last_converged = last_converged
        self.last_converged_load = last_converged_load
        super().__init__(message)


class MissingDependencyError(InwheelError):
    """An optional dependency or external program is missing; the message says how to install it."""
