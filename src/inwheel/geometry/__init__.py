"""Geometry: the spring centerline spline, the section-height law, the spring outline and the
patterned wheel with its clearance checks."""

from __future__ import annotations

from inwheel.geometry.spline import Spline

__all__ = ["Spline"]
