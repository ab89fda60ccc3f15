"""``inwheel doctor`` (are ccx and gmsh there, which versions) and ``inwheel verify`` (all
solvers on one design, side by side); plus the presentation of ``inwheel analyze --solver
calculix*`` (the dispatch in :mod:`inwheel.commands.wheel` calls :func:`run_calculix_analyze`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from inwheel.errors import InputError, InwheelError, MissingDependencyError

SOLVER_NAMES = ("calculix", "calculix-onepiece", "calculix-beam")


def register(sub: Any) -> None:
    p = sub.add_parser(
        "doctor", help="check the external tools (CalculiX ccx, gmsh) and their versions",
        description="Report whether the CalculiX solver (ccx) and gmsh are installed, and "
                    "their versions; with the install command for whatever is missing.")
    p.set_defaults(func=cmd_doctor)

    p = sub.add_parser(
        "verify", help="run every solver on one design and print the side-by-side table",
        description="Analyse one design with the built-in beam solver and the CalculiX "
                    "models (B32R beams, plane-stress springs, and the one-piece wheel for "
                    "fixed joints) at the first load angle, and print K, travel and peak "
                    "stress side by side with the differences to the beam solver.")
    p.add_argument("design", help="design file (TOML)")
    p.add_argument("--solvers", default="beam,calculix-beam,calculix,calculix-onepiece",
                   help="comma-separated solvers to run")
    p.add_argument("--json", metavar="FILE", help="write the table as JSON")
    p.set_defaults(func=cmd_verify)


def cmd_doctor(args: argparse.Namespace) -> int:
    from inwheel.calculix.mesh import GMSH_HINT
    from inwheel.calculix.run import CCX_INSTALL, ccx_version, find_ccx

    ok = True
    try:
        exe = find_ccx()
        print(f"ccx    {ccx_version()}  ({exe})")
    except MissingDependencyError:
        ok = False
        print(f"ccx    MISSING  install: {CCX_INSTALL}")
    try:
        import gmsh

        print(f"gmsh   {gmsh.__version__}  (Python package)")
    except ImportError:
        ok = False
        print(f"gmsh   MISSING  install: {GMSH_HINT}")
    print("CalculiX solvers: " + ("available" if ok else "NOT available"))
    return 0 if ok else 1


def run_calculix_analyze(design: Any, solver: str, curve: bool = True
                         ) -> tuple[Any, dict[str, Any]]:
    """Run a CalculiX analysis for ``inwheel analyze`` and print it; returns the response
    and the JSON record (the beam solver's keys plus a ``calculix`` block)."""
    from inwheel.calculix import analyze_calculix
    from inwheel.commands.wheel import print_response

    res = analyze_calculix(design, solver, curve=curve)
    print_response(res.response)
    print_extras(res)
    return res.response, res.to_json()


def print_extras(res: Any) -> None:
    print(f"  CalculiX: {res.n_nodes} nodes, {res.n_elements} elements, width mode "
          f"{res.width_mode}; {res.corners} singular corners, exclusion radius "
          f"{res.corner_radius_mm:.2f} mm")
    for label, p in (("von Mises, with corners   ", res.von_mises_all),
                     ("von Mises, without corners", res.von_mises_no_corners),
                     ("max principal, with corners", res.principal_all),
                     ("max principal, w/o corners", res.principal_no_corners)):
        where = "ring" if p.spring < 0 else f"spring {p.spring}, s = {p.s_mm:.2f} mm"
        print(f"  {label}  {p.value:9.2f} MPa at ({p.x:.2f}, {p.y:.2f}) mm, {where}")
    print("  (the peak stress above is the one without corners; torsional stiffness is not "
          "computed by the CalculiX path)")


def cmd_verify(args: argparse.Namespace) -> int:
    from inwheel.analysis import analyze
    from inwheel.calculix import analyze_calculix
    from inwheel.design import load_design

    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()]
    for s in solvers:
        if s != "beam" and s not in SOLVER_NAMES:
            raise InputError(f"unknown solver {s!r}; available: beam, "
                             + ", ".join(SOLVER_NAMES), "--solvers")
    d = load_design(args.design)
    from dataclasses import replace

    d = replace(d, load=replace(d.load, angles=1))
    rows: list[dict[str, Any]] = []
    k_ref = None
    for s in solvers:
        if s == "calculix-onepiece" and (d.joints.hub != "fixed" or d.joints.rim != "fixed"):
            rows.append({"solver": s, "skipped": "needs fixed joints"})
            continue
        try:
            if s == "beam":
                r = analyze(d, curve=False, torsion=False)
                peak_all = r.max_stress_MPa
            else:
                res = analyze_calculix(d, s, curve=False)
                r = res.response
                peak_all = res.von_mises_all.value
        except InwheelError as exc:
            rows.append({"solver": s, "error": str(exc)})
            continue
        k = float(r.stiffness_N_per_mm[0])
        if s == "beam":
            k_ref = k
        rows.append({"solver": s, "K_N_per_mm": k, "travel_mm": float(r.travel_mm[0]),
                     "peak_MPa": r.max_stress_MPa, "peak_with_corners_MPa": peak_all,
                     "dK_percent": None if k_ref is None else 100.0 * (k / k_ref - 1.0),
                     "wall_s": r.wall_s})
    print(f"{d.name}: load {d.load.type} {d.load.value:g} at {d.load.direction:g} deg, hub "
          f"{d.load.hub_rotation}, joints rim={d.joints.rim} hub={d.joints.hub}")
    print(f"  {'solver':18s} {'K (N/mm)':>10s} {'dK vs beam':>10s} {'travel':>9s} "
          f"{'peak':>9s} {'w/ corners':>10s} {'time (s)':>9s}")
    for row in rows:
        if "K_N_per_mm" not in row:
            print(f"  {row['solver']:18s} {row.get('skipped') or row.get('error')}")
            continue
        dk = "" if row["dK_percent"] is None else f"{row['dK_percent']:+.2f} %"
        print(f"  {row['solver']:18s} {row['K_N_per_mm']:10.3f} {dk:>10s} "
              f"{row['travel_mm']:9.3f} {row['peak_MPa']:9.2f} "
              f"{row['peak_with_corners_MPa']:10.2f} {row['wall_s']:9.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n", "utf-8")
        print(f"wrote {args.json}")
    return 0
