"""The thesis's fixed-joint hand-truck wheel (docs/thesis.md §8.1) under every modelling choice the
thesis leaves open, beside its reported 27 N/mm and 28 MPa (ANSYS beam model, 200 N). The
thesis's clamps are read at plane stress with the straight-beam fibre stress, as its ANSYS
beams; the last rows are inwheel's default reading, the one-piece wheel as built (fused clamp,
real width, curved-bar stress; docs/analysis.md).

Run:  python examples/01_thesis_fixed_comparison.py
"""

from __future__ import annotations

from pathlib import Path

from inwheel import analyze, load_design

HERE = Path(__file__).resolve().parent


def rows() -> list[tuple[str, str, float, float, float]]:
    built = load_design(HERE / "handtruck_fixed.toml")
    base = built.with_changes(**{"mesh.width": "plane", "mesh.curved_stress": False})
    cases: dict[str, dict[str, object]] = {
        "keypoint": {"joints.clamp": "keypoint"},
        "embedded, hub body 23.5 mm (the prototype)": {"joints.clamp": "embedded"},
        "embedded, macro bands 1.05 R_H / 0.99 R_R": {
            "joints.clamp": "embedded", "wheel.hub_body_radius": 1.05 * 22.0,
            "wheel.rim_body_radius": 0.99 * 90.0},
        "fused, as built (the default)": {"joints.clamp": "fused", "mesh.width": "plate",
                                          "mesh.curved_stress": True},
    }
    out = []
    for label, changes in cases.items():
        for hub in ("locked", "free"):
            d = base.with_changes(**changes, **{"load.hub_rotation": hub})
            r = analyze(d, curve=False, torsion=False)
            out.append((label, hub, r.mean_stiffness_N_per_mm, r.max_stress_MPa, r.fluctuation))
    return out


def main() -> None:
    print(f"{'clamp':46s} {'hub':7s} {'K (N/mm)':>9s} {'S max (MPa)':>12s} {'fluct.':>8s}")
    for label, hub, k, s, f in rows():
        print(f"{label:46s} {hub:7s} {k:9.2f} {s:12.2f} {100 * f:7.4f}%")
    print(f"{'thesis (ANSYS beams)':46s} {'locked':7s} {27.0:9.2f} {28.0:12.2f}")


if __name__ == "__main__":
    main()
