"""CalculiX backend: gmsh meshes and ccx runs of the wheel, cross-checking the built-in beam
solver (plane-stress springs between rigid bodies, the one-piece plane-stress wheel, B32R
beams). See ``docs/calculix.md``.

The public API: :func:`analyze_calculix` returns a :class:`CalculixResult` whose
``response`` is the same :class:`~inwheel.response.WheelResponse` the beam solver returns
(its ``details`` a :class:`CalculixDetails`). The solvers ``calculix``, ``calculix-onepiece``
and ``calculix-beam`` of :mod:`inwheel.solvers` run through it. :func:`side_load`: a lateral
load on the rim on the 3D models (:mod:`inwheel.calculix.side`).
"""

from __future__ import annotations

from inwheel.calculix.mesh import MeshError, MeshOptions
from inwheel.calculix.run import CalculixError, ccx_version, find_ccx
from inwheel.calculix.side import SideLoadOptions, SideLoadResult, side_load
from inwheel.calculix.solve import (
    SOLVERS,
    CalculixDetails,
    CalculixOptions,
    CalculixResult,
    PeakStress,
    analyze_calculix,
    build_model,
)

__all__ = ["SOLVERS", "CalculixDetails", "CalculixError", "CalculixOptions", "CalculixResult",
           "MeshError", "MeshOptions", "PeakStress", "SideLoadOptions", "SideLoadResult",
           "analyze_calculix", "build_model", "ccx_version", "find_ccx", "side_load"]
