"""From design to part: the wheel profile (:mod:`.profile`), DXF (:mod:`.dxf`), SVG
(:mod:`.svg`), STEP/STL (:mod:`.cad`) and the HTML design report (:mod:`.report`).

Writers take a :class:`~inwheel.export.profile.WheelProfile` and write atomically (a temporary
file in the target folder renamed into place), so a failed export leaves no partial file.
"""

from __future__ import annotations

from inwheel.export.profile import (
    Arc,
    Curve,
    Line,
    Loop,
    Part,
    ProfileOptions,
    WheelProfile,
    build_profile,
)

__all__ = ["Arc", "Curve", "Line", "Loop", "Part", "ProfileOptions", "WheelProfile",
           "build_profile"]
