"""inwheel: design, analyse and optimize compliant in-wheel suspensions."""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
