"""Geometry: the spring centerline spline, the section-height law, the spring outline and the
patterned wheel with its clearance checks."""

from __future__ import annotations

from inwheel.geometry.section import HeightLaw
from inwheel.geometry.spline import Spline
from inwheel.geometry.spoke import Spoke, build_spoke
from inwheel.geometry.wheel import WheelGeometry, build_wheel, rotation

__all__ = ["HeightLaw", "Spline", "Spoke", "WheelGeometry", "build_spoke", "build_wheel",
           "rotation"]
