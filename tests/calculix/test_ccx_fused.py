"""The beam model's ``fused`` clamp against CalculiX's one-piece wheel (plane stress), the
targets of docs/analysis.md (*The fused clamp*): K within 3 %, the peak stress without the
singular corners within 10 %. Linear comparison (2 N, one NLGEOM increment), first load
angle, hub locked, the coarse one-piece mesh of the family benchmark (within 0.01 % of the
4 mm ring mesh on the thesis wheel)."""

from __future__ import annotations

import pytest

from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.solve import CalculixOptions, analyze_calculix
from inwheel.design import Design
from inwheel.solvers import analyze

pytestmark = [pytest.mark.ccx, pytest.mark.slow]

LOAD_N = 2.0


@pytest.mark.parametrize("changes", [
    {},  # the thesis wheel: tangential ends (the beam's embedded clamp is 18 % soft)
    {"spoke.slope_rim": 0.0, "spoke.slope_hub": 0.0, "spoke.offset": 30.0},  # radial ends
], ids=["tangential", "radial"])
def test_fused_clamp_vs_onepiece(fixed_design: Design, changes: dict[str, float]) -> None:
    d = fixed_design.with_changes(**{"load.angles": 1, "load.value": LOAD_N,
                                     "load.max_load": None, **changes})
    ccx = analyze_calculix(d, "calculix-onepiece", CalculixOptions(
        mesh=MeshOptions(ring_size=8.0, aspect=6.0, joint_zone=1.0), initial=1.0,
        maximum=1.0), curve=False).response
    # the plane one-piece wheel: the beam's fused clamp at plane stress (the default's plate
    # width law is checked against the 3D models, docs/analysis.md)
    beam = analyze(d.with_changes(**{"joints.clamp": "fused", "mesh.width": "plane"}),
                   curve=False, torsion=False)
    k_ccx, k_beam = float(ccx.stiffness_N_per_mm[0]), float(beam.stiffness_N_per_mm[0])
    print(f"K one-piece {k_ccx:.3f}, fused {k_beam:.3f} ({k_beam / k_ccx - 1:+.2%}); peak "
          f"{ccx.max_stress_MPa:.4f} vs {beam.max_stress_MPa:.4f} MPa")
    assert k_beam == pytest.approx(k_ccx, rel=0.03)
    assert beam.max_stress_MPa == pytest.approx(ccx.max_stress_MPa, rel=0.10)
