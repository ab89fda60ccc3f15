"""``inwheel doctor`` (are ccx and gmsh there, which versions) and ``inwheel verify`` (all
solvers on one design, side by side, through the solver registry)."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from inwheel.errors import InputError, InwheelError, MissingDependencyError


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
    p.set_defaults(func=cmd_verify, field_flags={"solver": "--solvers"})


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


def cmd_verify(args: argparse.Namespace) -> int:
    from inwheel.commands.wheel import ProgressLine, _check_out
    from inwheel.design import load_design
    from inwheel.fileio import write_json
    from inwheel.solvers import get_solver

    _check_out(args.json, "--json")
    names = [s.strip() for s in args.solvers.split(",") if s.strip()]
    if not names:
        raise InputError("give at least one solver", "--solvers")
    solvers = [get_solver(s) for s in names]
    d = load_design(args.design)
    d = replace(d, load=replace(d.load, angles=1))
    rows: list[dict[str, Any]] = []
    k_ref = None
    for solver in solvers:
        s = solver.name
        try:
            prepared = solver.prepare(d)
        except InputError as exc:  # a combination this solver does not define
            rows.append({"solver": s, "skipped": str(exc)})
            continue
        line = ProgressLine() if hasattr(solver, "progress") else None
        if line is not None:  # the CalculiX solvers: meshing, increments on stderr
            setattr(solver, "progress", line)  # noqa: B010 - not on the protocol
        try:
            r = solver.solve(prepared, curve=False, torsion=False)
        except InwheelError as exc:
            rows.append({"solver": s, "error": str(exc)})
            continue
        finally:
            if line is not None:
                line.end()
        peak_all = r.max_stress_MPa
        if r.details is not None and r.details.json_key == "calculix":
            peak_all = r.details.von_mises_all.value  # type: ignore[attr-defined]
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
        write_json(args.json, rows, "--json")
        print(f"wrote {args.json}")
    return 0
