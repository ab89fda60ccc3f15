"""Every CalculiX path runs (docs/calculix.md, "The matrix"): one fast test per root cause
found, the combinations a model does not define stopping in ``Solver.prepare``, and (slow) the
matrix of solvers × hub rotation × clamp × designs on three-spring wheels."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from inwheel.calculix import CalculixOptions, MeshOptions, analyze_calculix
from inwheel.calculix.mesh import mesh_springs, one_piece_outline
from inwheel.design import THESIS_READING, Design, load_design
from inwheel.errors import InputError
from inwheel.geometry import build_wheel
from inwheel.solvers import analyze, get_solver
from inwheel.thesis_import import design_from_params

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: the thesis's reading (rigid clamps, plane stress, straight-beam stress): the plane CalculiX
#: models are springs between rigid bodies at plane stress, and the beam solver reads the
#: same only so (its default, the one-piece wheel at its real width, is checked against the
#: one-piece 3D models in test_ccx_fused.py)
THESIS = THESIS_READING
needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None, reason="ccx not installed")
# plane stress vs beam theory on these springs (see test_ccx_wheel.py): 2 % in K, and the
# free hub's rotation ψ = −M(0)/k_ψ, both from the spring stiffnesses: 2 × 2 %
PLANE_TOL = 0.02
PSI_TOL = 2 * PLANE_TOL


def _imported_fixed() -> Design:
    """What `inwheel import` makes of a PARAMS.DAT with R_H, R_R, N_SPK only: the fixed
    hand-truck values, hub body 1.05·R_H = 23.1 mm, rim body 0.99·R_R = 89.1 mm."""
    return design_from_params({"R_H": 22.0, "R_R": 90.0, "N_SPK": 7}, name="imported_fixed")


def _optimized() -> Design:
    """The optimizer's 8.1 optimum (docs/optimize.md): H_RIM = H_HUB 2.967 mm, whose outer
    fibre at the hub keypoint (22 + 1.48 mm) sticks out of the 23.5 mm hub body."""
    return load_design(EXAMPLES / "optimize_handtruck_fixed.toml").with_changes(
        **{**THESIS, "spoke.heights.rim": 2.967, "spoke.heights.mid": 1.342, "spoke.offset": 43.15,
           "spoke.length_fraction": 0.368})


# --------------------------------------------------------------------------- no ccx needed

def test_undefined_combinations_stop_in_prepare(monkeypatch):
    """One line naming the field and what to use instead, before any meshing (gmsh is not
    even imported)."""
    import inwheel.calculix.mesh as mesh

    def no_gmsh() -> None:
        raise AssertionError("prepare() must not mesh")

    monkeypatch.setattr(mesh, "import_gmsh", no_gmsh)
    rev = load_design(EXAMPLES / "handtruck_revolute.toml").with_changes(**THESIS)
    with pytest.raises(InputError, match="use solver 'calculix'") as info:
        get_solver("calculix-onepiece").prepare(rev)
    assert info.value.field in ("joints.hub", "joints.rim")
    half = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS).with_changes(
        **{"joints.rim": "revolute"})
    with pytest.raises(InputError) as info:
        get_solver("calculix-onepiece").prepare(half)
    assert info.value.field == "joints.rim"
    free_pins = rev.with_changes(**{"load.hub_rotation": "free"})
    with pytest.raises(InputError, match="use solver 'calculix'") as info:
        get_solver("calculix-beam").prepare(free_pins)
    assert info.value.field == "load.hub_rotation"
    # the defined neighbours pass
    get_solver("calculix-beam").prepare(rev)
    get_solver("calculix").prepare(free_pins)
    get_solver("calculix-onepiece").prepare(_optimized())


def test_keypoint_clamp_end_sections_are_disjoint():
    """Root cause of "the DOF ... is detected on the dependent side of a MPC and a SPC":
    with the keypoint clamp and PHI = 0 both end sections lie on the same radial line, and
    the hub end's node set (every node on that line) took the rim end's nodes too — held
    and tied to the hub at once. Each end set is its own section now."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS).with_changes(
        **{"joints.clamp": "keypoint", "wheel.n_spokes": 1})
    g = build_wheel(d)
    opts = MeshOptions()
    m = mesh_springs(g, opts, d.joints.pin_radius)
    rim, hub = m.groups["rim_end/0"], m.groups["hub_end/0"]
    assert len(np.intersect1d(rim, hub)) == 0
    assert len(rim) == len(hub) == 2 * opts.through + 1
    for ids, r_end in ((rim, d.wheel.rim_radius), (hub, d.wheel.hub_radius)):
        r = np.hypot(m.nodes[ids, 0], m.nodes[ids, 1])
        h = float(g.spoke.height_at(0.0 if r_end == d.wheel.rim_radius else g.spoke.length))
        assert np.all(np.abs(r - r_end) <= 0.5 * h + 1e-9)


@pytest.mark.parametrize("make", [_imported_fixed, _optimized])
def test_one_piece_springs_merge_whatever_the_body_radii(make):
    """Root cause of "the spring's hub end does not reach inside the hub body": a tangential
    end whose outer fibre sticks out of the body (imported: hub body 1.05·R_H; optimized:
    H/2 > hub body − R_H) can never get inside along its end tangent, which runs away from
    the hub. The extension now turns into the body (arc 2H, tangent-continuous)."""
    g = build_wheel(make())
    poly, bore, r_out = one_piece_outline(g, MeshOptions())
    r = np.hypot(poly[:, 0], poly[:, 1])
    assert bore < r.min() < g.hub_body_radius
    assert g.rim_body_radius < r.max() < r_out


def test_one_piece_elements_per_spring_are_the_free_part():
    """``elements_per_spring`` of the one-piece wheel counts the elements between the rings,
    per spring — not the whole mesh (the header used to print the whole mesh)."""
    from inwheel.calculix.model import plane_model

    d = _optimized().with_changes(**{"wheel.n_spokes": 2})
    g = build_wheel(d)
    opts = MeshOptions(ring_size=8.0)
    model = plane_model(d, g, opts, one_piece=True)
    assert model.mesh is not None
    c = model.mesh.nodes[model.mesh.quads[:, :4]].mean(axis=1)
    r = np.hypot(c[:, 0], c[:, 1])
    free = int(np.sum((r > g.hub_body_radius) & (r < g.rim_body_radius)))
    assert model.elements_per_spring * 2 <= free + model.mesh.trias.shape[0]
    assert model.elements_per_spring < model.mesh.n_elements / 2


# --------------------------------------------------------------------------- ccx, fast

@needs_ccx
@pytest.mark.ccx
def test_verify_command_shows_calculix_progress(tmp_path, capsys):
    """``inwheel verify`` prints the CalculiX model's progress on stderr (meshing, then the
    converged increments up to load factor 1), as ``analyze --solver calculix`` does, and the
    comparison row of both solvers on stdout."""
    from inwheel.cli import main
    from inwheel.design import save_design

    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS).with_changes(
        **{"wheel.n_spokes": 1, "load.value": 10.0, "load.angles": 1})
    f = tmp_path / "one.toml"
    save_design(d, f)
    assert main(["verify", str(f), "--solvers", "beam,calculix"]) == 0
    out, err = capsys.readouterr()
    assert "calculix: meshing" in err and "load factor 1.000" in err
    assert "beam" in out and "calculix" in out


@needs_ccx
@pytest.mark.ccx
def test_keypoint_clamp_runs_and_reports_progress(tmp_path):
    """The keypoint clamp through ccx (one spring, 10 N) against the beam solver, and the
    progress events: meshing, the mesh size, every converged increment up to load factor 1."""
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS).with_changes(
        **{"joints.clamp": "keypoint", "wheel.n_spokes": 1, "load.value": 10.0,
           "load.angles": 1})
    events: list[object] = []
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path,
                                                          progress=events.append),
                           curve=False)
    assert float(res.response.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    stages = [e.stage for e in events]  # type: ignore[attr-defined]
    assert stages[:2] == ["meshing", "meshed"] and stages[2:] and set(stages[2:]) == {
        "increment"}
    last = events[-1]
    assert last.load_factor == pytest.approx(1.0) and last.run == 1  # type: ignore[attr-defined]
    assert "load factor 1.000" in last.line()  # type: ignore[attr-defined]
    assert events[1].nodes > 0  # type: ignore[attr-defined]
    assert not list(tmp_path.iterdir())


@needs_ccx
@pytest.mark.ccx
def test_free_hub_on_fixed_joints_converges(tmp_path):
    """Root cause of the free hub's non-convergence: ccx's *RIGID BODY with a free rotation
    node stalls (this wheel: the Newton residual stuck at ≈ 0.4 N, last converged load
    factor 0.54). The hub is tied by linear equations with a free rotation linearised about
    ψ₀, and ψ₀ is updated outside ccx until the correction vanishes. Three springs of the
    imported design, 86 N (3/7 of 200 N); K and ψ against the beam solver's free hub
    (measured K +0.26 %, ψ −0.3746° vs −0.3752°, 2 ccx runs)."""
    d = _imported_fixed().with_changes(
        **{"wheel.n_spokes": 3, "load.value": 86.0, "load.angles": 1,
           "load.hub_rotation": "free"})
    beam = analyze(d, curve=False, torsion=False)
    res = analyze_calculix(d, "calculix", CalculixOptions(workdir=tmp_path, initial=0.5,
                                                          maximum=0.5), curve=False)
    r = res.response
    assert r.hub_rotation == "free"
    assert float(r.stiffness_N_per_mm[0]) == pytest.approx(
        float(beam.stiffness_N_per_mm[0]), rel=PLANE_TOL)
    assert float(r.hub_rotation_deg[0]) == pytest.approx(float(beam.hub_rotation_deg[0]),
                                                         rel=PSI_TOL)
    search = res.hub_search[0]
    assert search is not None and search.runs >= 2
    # the accepted run: ψ settled (the last correction within 1e-3 |ψ|), its hub moment
    # (about the displaced centre, deformed arms) within the free-hub tolerance 1e-6 F R_R
    assert abs(search.psi_rad[-1] - search.psi_rad[-2]) <= 1e-3 * abs(search.psi_rad[-1])
    assert abs(search.residual_Nmm[0]) <= search.tolerance_Nmm[0]
    assert float(np.radians(r.hub_rotation_deg[0])) == pytest.approx(search.psi_rad[-1])
    assert not list(tmp_path.iterdir())


# --------------------------------------------------------------------------- the matrix (slow)

def _matrix_designs() -> dict[str, Design]:
    fixed = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(**THESIS)
    rev = load_design(EXAMPLES / "handtruck_revolute.toml").with_changes(**THESIS)
    imported_rev = design_from_params(
        {"R_H": 26.0, "R_R": 115.0, "B": 50.0, "N_SPK": 7, "L_R": 0.5, "M_V": 30.0,
         "SLP_R": 360.0, "SLP_H": 0.0, "H_RIM": 4.0, "H_R_M": 4.7, "H_MID": 5.4,
         "H_H_M": 4.7, "H_HUB": 4.0, "HUB_J": 1, "RIM_J": 1, "FRC": 1113.0, "N_EL": 150},
        name="imported_revolute")
    return {"bundled_fixed": fixed, "bundled_revolute": rev, "imported_fixed": _imported_fixed(),
            "imported_revolute": imported_rev, "optimized": _optimized(),
            "phi30_radial": fixed.with_changes(**{"spoke.phi": 30.0, "spoke.slope_rim": 0.0,
                                                  "spoke.slope_hub": 0.0,
                                                  "spoke.offset": 20.0})}


@needs_ccx
@pytest.mark.slow
@pytest.mark.ccx
@pytest.mark.parametrize("clamp", ["keypoint", "embedded"])
@pytest.mark.parametrize("hub", ["locked", "free"])
@pytest.mark.parametrize("solver", ["calculix", "calculix-beam", "calculix-onepiece"])
@pytest.mark.parametrize("name", ["bundled_fixed", "bundled_revolute", "imported_fixed",
                                  "imported_revolute", "optimized", "phi30_radial"])
def test_matrix(name, solver, hub, clamp, tmp_path):
    """Three springs, 3/7 of the nominal load, first angle: every defined cell converges;
    the plane-stress and B32R springs agree with the beam solver (2 % / 1 %, as the full
    wheels of test_ccx_wheel.py; B32R at 40 elements in both); the one-piece wheel reports
    no clamp ("fused") and its elements per spring; undefined cells stop in prepare. The
    seven-spring table: benchmarks/ccx_matrix.py."""
    d0 = _matrix_designs()[name]
    d = d0.with_changes(**{"wheel.n_spokes": 3, "load.value": d0.load.value * 3 / 7,
                           "load.angles": 1, "load.hub_rotation": hub,
                           "joints.clamp": clamp, "mesh.elements": 40})
    opts = CalculixOptions(workdir=tmp_path, beam_elements=40,
                           mesh=MeshOptions(ring_size=4.0))
    s = get_solver(solver, options=opts)
    undefined = ((solver == "calculix-onepiece" and "revolute" in (d.joints.hub, d.joints.rim))
                 or (solver == "calculix-beam" and hub == "free"
                     and "revolute" in (d.joints.hub, d.joints.rim)))
    if undefined:
        with pytest.raises(InputError):
            s.prepare(d)
        return
    if clamp == "keypoint" and (solver == "calculix-onepiece"
                                or "fixed" not in (d.joints.hub, d.joints.rim)):
        pytest.skip("the clamp does not enter this model: the same run as the embedded cell")
    r = s.solve(s.prepare(d), curve=False, torsion=False)
    beam = analyze(d, curve=False, torsion=False)
    k, kb = float(r.stiffness_N_per_mm[0]), float(beam.stiffness_N_per_mm[0])
    print(name, solver, hub, clamp, "K", k, "beam", kb, "psi", r.hub_rotation_deg[0],
          float(beam.hub_rotation_deg[0]))
    if solver == "calculix":
        assert k == pytest.approx(kb, rel=PLANE_TOL)
    elif solver == "calculix-beam":
        assert k == pytest.approx(kb, rel=0.01)
    else:
        assert r.clamp == "fused" and r.to_json()["clamp"] == "fused"
        det = r.details
        assert r.elements_per_spring < det.n_elements / 3  # type: ignore[union-attr]
        # not compared with the beam solver: the merge into the rings changes K by −6 …
        # +22 % against the clamp (docs/calculix.md, "The matrix")
        assert np.isfinite(k) and k > 0
    assert not list(tmp_path.iterdir())
