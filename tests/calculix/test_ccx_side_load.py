"""The side load (``inwheel.calculix.side``): out-of-plane loads on the extruded 3D models.

- a straight strip (cantilever, L along x, section H in the plane × B through the width)
  with a lateral tip force F_z: Timoshenko bending about the in-plane axis, I = H B³/12,
  plus shear P L/(κ G A);
- the same strip with a tip torque about its axis: Saint-Venant θ = T L/(G J), J = β B H³
  with the exact series of the rectangle, corrected for the warping both ends hold (the
  clamp and the rigid end; Vlasov): θ = T/(G J) (L − (2/λ) tanh(λL/2)), λ² = G J/(E Γ),
  Γ = B³H³/144 (thin rectangle); the correction is 5 % here (λ⁻¹ ≈ 0.24 B);
- the half width with the antisymmetric mid-plane (u_x = u_y = 0 at z = 0) = the full width;
- both converging in the mesh (two levels);
- the bundled revolute and fixed wheels under the thesis's 300 lb (1334 N) side load
  (coarse in the default suite, the convergence table slow).

Loads go through a rigid end (``*RIGID BODY``) to a reference node, as in the wheel models.
``pytest -s`` prints the tables; the measured numbers are in docs/calculix.md."""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from inwheel.calculix.deck import (
    CcxModel,
    ElementBlock,
    Fix,
    RigidBody,
    SolidSection,
    Step,
    node_set,
    write_deck,
)
from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.results import parse_dat
from inwheel.calculix.run import run_ccx
from inwheel.calculix.side import (
    SideLoadOptions,
    antisymmetric,
    free_body,
    side_load,
)
from inwheel.calculix.solid import SolidOptions, extrude_ccx
from inwheel.design import load_design
from inwheel.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
E, NU = 3100.0, 0.35
G = E / (2 * (1 + NU))
KAPPA = 5 / 6
L, H, B = 100.0, 2.0, 10.0  # B/H = 5, L/B = 10 (a bundled spring: B/H 9-22, L/B ≈ 2-4)


def _strip_grid(nx: int, ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """8-node quads on [0, L] × [0, H], counter-clockwise; the x = 0 and x = L edges."""
    ids: dict[tuple[int, int], int] = {}
    xy = []
    for j in range(2 * ny + 1):
        for i in range(2 * nx + 1):
            if i % 2 and j % 2:
                continue
            ids[(i, j)] = len(xy)
            xy.append((L * i / (2 * nx), H * j / (2 * ny)))
    q = [[ids[(a, b)], ids[(a + 2, b)], ids[(a + 2, b + 2)], ids[(a, b + 2)], ids[(a + 1, b)],
          ids[(a + 2, b + 1)], ids[(a + 1, b + 2)], ids[(a, b + 1)]]
         for b in range(0, 2 * ny, 2) for a in range(0, 2 * nx, 2)]
    first = np.array([v for (i, _), v in ids.items() if i == 0])
    last = np.array([v for (i, _), v in ids.items() if i == 2 * nx])
    return np.array(xy), np.array(q, dtype=np.int64), first, last


def _strip(nx: int, ny: int, layers: int, symmetric: bool = True
           ) -> tuple[CcxModel, int, int, float]:
    """The strip clamped at x = 0 (a held face), its x = L face a rigid end free out of the
    plane (translation z, rotations about x and y); antisymmetric mid-plane at half width.
    Returns the model, the end's reference and rotation nodes and the load scale."""
    nodes, quads, first, last = _strip_grid(nx, ny)
    n = len(nodes)
    ref, rot = n + 1, n + 2
    plane = CcxModel(
        title="strip", node_ids=np.arange(1, n + 3),
        nodes=np.vstack([np.column_stack([nodes, np.zeros(n)]), [[L, H / 2, 0.0]] * 2]),
        blocks=(ElementBlock("CPS8R", "EQ", quads + 1, 1),), material=("M", E, NU),
        solid_sections=(SolidSection("EQ", 1.0),),
        nsets=(node_set("CLAMP", first + 1), node_set("END", last + 1),
               node_set("TIP", [ref, rot])),
        rigid_bodies=(RigidBody("END", ref, rot),), fixes=(Fix("CLAMP", 1, 2),))
    opts = SolidOptions(layers=layers, symmetric=symmetric, grading=2.0)
    m, _, remap = extrude_ccx(plane, nodes, quads, np.zeros((0, 6), dtype=np.int64), B, opts,
                              hold_z=("CLAMP",))
    if symmetric:
        m = antisymmetric(m)
    m = free_body(m, remap[ref], remap[rot], tilt=True)
    return m, remap[ref], remap[rot], 0.5 if symmetric else 1.0


def _tip(m: CcxModel, loads: list[tuple[int, int, float]]) -> tuple[np.ndarray, float, int]:
    st = Step(nlgeom=False, cloads=tuple(loads), print_nsets=("TIP",), frd=False)
    t0 = time.perf_counter()
    out = run_ccx(write_deck(replace(m, steps=(st,))))
    wall = time.perf_counter() - t0
    tab = parse_dat(out.dat).series("displacements", "TIP")[-1]
    return tab.values, wall, int(m.nodes.shape[0])


def _bending() -> float:
    inertia = H * B**3 / 12
    return L**3 / (3 * E * inertia) + L / (KAPPA * G * B * H)


def _vlasov(b: float, h: float) -> float:
    """Tip rotation per unit torque of the strip with the warping held at both ends."""
    j = _torsion_J(b, h)
    lam = math.sqrt(G * j / (E * b**3 * h**3 / 144))
    return (L - 2 / lam * math.tanh(lam * L / 2)) / (G * j)


def _torsion_J(b: float, h: float) -> float:
    """Saint-Venant torsion constant of a b × h rectangle (b ≥ h), the exact series."""
    s = sum(math.tanh(k * math.pi * b / (2 * h)) / k**5 for k in range(1, 200, 2))
    return b * h**3 / 3 * (1 - 192 / math.pi**5 * h / b * s)


MESHES = ((20, 2, 2), (40, 4, 4))  # (nx along L, ny through H, layers per half width)


@pytest.mark.ccx
def test_strip_lateral_bending_and_torsion_against_closed_forms():
    P, T = 10.0, 100.0
    rows = []
    for nx, ny, layers in MESHES:
        m, ref, rot, scale = _strip(nx, ny, layers)
        u, wall, nn = _tip(m, [(ref, 3, P * scale)])
        bend = float(u[0, 2]) / (P * _bending())
        u, wall2, _ = _tip(m, [(rot, 1, T * scale)])
        theta = float(u[1, 0])
        tors = theta / (T * _vlasov(B, H))
        sv = theta / (T * L / (G * _torsion_J(B, H)))
        rows.append((nx, ny, layers, bend, tors, nn, wall + wall2, sv))
    print("\nstrip L=100 H=2 B=10: nx ny layers | δ/Timoshenko | θ/Vlasov | θ/(TL/GJ) | "
          "nodes | wall")
    for r in rows:
        print(f"{r[0]:3d} {r[1]:2d} {r[2]:2d} | {r[3]:.5f} | {r[4]:.5f} | {r[7]:.5f} | {r[5]} "
              f"| {r[6]:.2f} s")
    for r in rows:
        assert r[3] == pytest.approx(1.0, abs=0.01)  # root clamp: O(H/L) stiffer
        assert r[4] == pytest.approx(1.0, abs=0.01)  # thin-rectangle Γ, B/H = 5
    assert abs(rows[1][3] / rows[0][3] - 1) < 2e-3
    assert abs(rows[1][4] / rows[0][4] - 1) < 5e-3


@pytest.mark.ccx
def test_half_width_antisymmetric_equals_full_width():
    P = 10.0
    m, ref, rot, s = _strip(20, 2, 2, symmetric=True)
    u_half, _, _ = _tip(m, [(ref, 3, P * s), (rot, 1, 50.0 * s)])
    m, ref, rot, s = _strip(20, 2, 4, symmetric=False)
    u_full, _, _ = _tip(m, [(ref, 3, P * s), (rot, 1, 50.0 * s)])
    print(f"\nhalf {u_half[0, 2]:.8g} {u_half[1, 0]:.8g}; full {u_full[0, 2]:.8g} "
          f"{u_full[1, 0]:.8g}")
    assert u_half[0, 2] == pytest.approx(u_full[0, 2], rel=1e-6)
    assert u_half[1, 0] == pytest.approx(u_full[1, 0], rel=1e-6)
    assert u_half[1, 1] == pytest.approx(u_full[1, 1], rel=1e-6, abs=1e-12)


def test_side_load_rejects_bad_input():
    d = load_design(EXAMPLES / "handtruck_revolute.toml")
    with pytest.raises(InputError, match="side_load.model"):
        side_load(d, 100.0, model="calculix")
    with pytest.raises(InputError, match="side_load.load"):
        side_load(d, -1.0)
    with pytest.raises(InputError, match="side_load.rim"):
        SideLoadOptions(rim="tilted")  # type: ignore[arg-type]


COARSE = SideLoadOptions(mesh=MeshOptions(aspect=6.0), solid=SolidOptions(layers=1))
THESIS_SIDE_N = 1334.0  # 300 lb


@pytest.mark.ccx
def test_revolute_wheel_side_load_coarse():
    d = load_design(EXAMPLES / "handtruck_revolute.toml")
    free = side_load(d, THESIS_SIDE_N, options=COARSE)
    guided = side_load(d, THESIS_SIDE_N, options=replace(COARSE, rim="guided"))
    print(f"\nrevolute: free {free}\nguided {guided}")
    # guided: no tilt, the force at the centre; free: the contact point moves more
    assert guided.tilt_deg == 0.0
    assert free.tilt_deg > 0.0
    assert free.lateral_deflection_mm > guided.lateral_deflection_mm > 0.0
    # linear: the centre's translation is the guided one, since for N ≥ 3 springs the tilt
    # and the lateral translation do not couple (the pattern's rotational symmetry)
    # (measured equal to the 7 digits ccx prints)
    assert free.centre_deflection_mm == pytest.approx(guided.centre_deflection_mm, rel=1e-5)
    assert free.max_stress_MPa > 0.0


def test_requirement_without_ccx_is_not_computed(monkeypatch: pytest.MonkeyPatch) -> None:
    from inwheel.requirements import evaluate, requirements_from_dict

    monkeypatch.setenv("INWHEEL_CCX", "no-such-ccx-program")
    d = load_design(EXAMPLES / "handtruck_revolute.toml").with_mesh(elements=20)
    rows = evaluate(d, requirements_from_dict(
        {"side": {"kind": "side_load", "load": THESIS_SIDE_N, "max_deflection": 5.0}}), COARSE)
    assert len(rows) == 1 and rows[0].status == "not computed"
    assert rows[0].note == "not computed: needs CalculiX (apt-get install calculix-ccx)"


@pytest.mark.ccx
def test_requirement_rows_from_the_3d_run() -> None:
    from inwheel.requirements import evaluate, requirements_from_dict

    d = load_design(EXAMPLES / "handtruck_revolute.toml").with_mesh(elements=20)
    direct = side_load(d, THESIS_SIDE_N, options=COARSE)
    lim = 2 * direct.lateral_deflection_mm
    rows = {r.name: r for r in evaluate(d, requirements_from_dict(
        {"side": {"kind": "side_load", "load": THESIS_SIDE_N, "max_deflection": lim,
                  "safety_factor": 2.0}}), COARSE)}
    side, stress = rows["side"], rows["side/stress"]
    assert side.value == pytest.approx(direct.lateral_deflection_mm, rel=1e-12)
    assert side.status == "pass" and side.margin == pytest.approx(0.5, rel=1e-12)
    assert side.model.startswith("calculix-3d linear") and "rim free" in side.model
    assert side.extras["lateral_stiffness_N_per_mm"] == pytest.approx(
        direct.lateral_stiffness_N_per_mm, rel=1e-12)
    y = d.material.yield_strength
    assert y is not None
    assert stress.value == pytest.approx(direct.max_stress_MPa, rel=1e-12)
    assert stress.limit == pytest.approx(y / 2.0)
    assert stress.status == ("pass" if direct.max_stress_MPa <= y / 2 else "fail")


@pytest.mark.ccx
@pytest.mark.slow
def test_revolute_wheel_side_load_mesh_convergence():
    """Three meshes (two refinements) of the revolute wheel, rim free (about 2 minutes):
    the deflection converges to 0.5 %, the peak stress (where the stiff pin arm ends) to 5 %
    (measured 0.11 % and 3.4 %, docs/calculix.md)."""
    d = load_design(EXAMPLES / "handtruck_revolute.toml")
    levels = (COARSE, SideLoadOptions(),
              SideLoadOptions(mesh=MeshOptions(through=6, aspect=2.0),
                              solid=SolidOptions(layers=4)))
    runs = [side_load(d, THESIS_SIDE_N, options=o) for o in levels]
    for r in runs:
        print(f"\n{r.nodes} nodes: δ {r.lateral_deflection_mm:.5f} mm, σ {r.max_stress_MPa:.4g} "
              f"MPa, {r.wall_s:.1f} s")
    d1 = runs[1].lateral_deflection_mm / runs[0].lateral_deflection_mm - 1
    d2 = runs[2].lateral_deflection_mm / runs[1].lateral_deflection_mm - 1
    assert abs(d2) < abs(d1) and abs(d2) < 5e-3
    s2 = runs[2].max_stress_MPa / runs[1].max_stress_MPa - 1
    assert abs(s2) < 0.05
