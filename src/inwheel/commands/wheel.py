"""``inwheel check``, ``inwheel analyze`` and ``inwheel import``."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from inwheel.errors import InputError

if TYPE_CHECKING:
    from inwheel.design import Design


def register(sub: Any) -> None:
    p = sub.add_parser(
        "check", help="validate a design file and print its derived geometry",
        description="Validate a design file as analyze and optimize do (fields, geometry, "
                    "the load and its maximum, the [optimize] table and its bounds) and print "
                    "the derived geometry: keypoints, spring length, clamp points, clearance.")
    p.add_argument("design", help="design file (TOML)")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser(
        "analyze", help="large-deflection stiffness, fluctuation and stress of a wheel",
        description="Analyse a wheel: stiffness K at several load angles across half a spring "
                    "pitch, fluctuation, peak stress and where it sits, force–travel curve, "
                    "stored energy, torsional stiffness. Options override the design file; "
                    "without them the file's values are used.")
    p.add_argument("design", help="design file (TOML)")
    p.add_argument("--angles", type=int, help="number of load angles (0 … 180/N_SPK deg)")
    p.add_argument("--hub", choices=["locked", "free"],
                   help="hub rotation: locked (thesis ANSYS model) or free (bearing)")
    p.add_argument("--load", type=float, help="load value (N for force, mm for displacement)")
    p.add_argument("--clamp", choices=["keypoint", "embedded", "fused"],
                   help="fixed-joint clamping: at the keypoint, where the centerline leaves "
                        "the hub/rim material, or fused (the one-piece wheel's reading)")
    p.add_argument("--width", choices=["plane", "plate"],
                   help="the section's bending stiffness: plane stress (the thesis's reading) "
                        "or plate (the real width of a wide curved spring)")
    reading = p.add_mutually_exclusive_group()
    reading.add_argument("--as-built", action="store_true",
                         help="the wheel as it is cut (the default reading): the fused clamp "
                              "for fixed joints, the real width (plate) and the curved-bar "
                              "stress (docs/analysis.md); --clamp/--width given with it win")
    reading.add_argument("--thesis", action="store_true",
                         help="the thesis's reading: the embedded clamp, plane stress and the "
                              "straight-beam fibre stress; --clamp/--width given with it win")
    p.add_argument("--elements", type=int, help="elements per spring (overrides mesh.elements)")
    from inwheel.solvers import REGISTRY

    p.add_argument("--solver", default="beam", metavar="NAME",
                   help="solver (default: beam, the built-in one); one of: "
                        + "; ".join(f"{k}: {v[1]}" for k, v in REGISTRY.items()))
    p.add_argument("--no-curve", action="store_true", help="skip the force–travel curve")
    p.add_argument("--json", metavar="FILE", help="write the results as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the picture (.png, .svg, .pdf)")
    p.add_argument("--sensitivities", nargs="?", const="", default=None, metavar="FIELDS",
                   help="also print dK/dfield at every load angle and dS/dfield (beam "
                        "solver; comma list of fields or thesis names, default: every "
                        "continuous field of the shape) and write them to the JSON "
                        "(sensitivities)")
    p.set_defaults(func=cmd_analyze, field_flags={"solver": "--solver",
                                                   "fields": "--sensitivities"})

    p = sub.add_parser(
        "import", help="convert the thesis program's parameter files to a design file",
        description="Read the thesis program's NAME=value parameter files (PARAMS.DAT, "
                    "MAT2ANS.DAT, ...; later files override earlier ones) and write a design "
                    "file. Missing names take the fixed-joint hand-truck values; joints use "
                    "the thesis macro's bands (hub body 1.05·R_H, rim body 0.99·R_R, "
                    "embedded clamp) at plane stress, as the thesis's ANSYS beams.")
    p.add_argument("params", nargs="+", help="parameter files")
    p.add_argument("--out", required=True, help="design file to write (TOML)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_import, field_flags={"path": "--out"})


PLOT_SUFFIXES = (".png", ".svg", ".pdf")
#: the flags of analyze that override a design field
OVERRIDE_FLAGS = {"load.angles": "--angles", "load.hub_rotation": "--hub",
                  "load.value": "--load", "joints.clamp": "--clamp",
                  "mesh.elements": "--elements", "mesh.width": "--width",
                  "mesh.curved_stress": "--as-built"}


def _check_out(path: str | None, flag: str, suffixes: tuple[str, ...] = (),
               what: str = "the file name") -> None:
    """An output path checked before any work (see :func:`inwheel.fileio.check_target`)."""
    if path is None:
        return
    from inwheel.fileio import check_target

    check_target(path, flag, suffixes, what)


def validate_for_analysis(d: Design) -> None:
    """Every check analyze and optimize make on a design before solving, without solving:
    the geometry, the load against its maximum and the free gap
    (:func:`inwheel.response.max_load`), and the ``[optimize]`` table with its bounds."""
    from inwheel.geometry import build_wheel
    from inwheel.response import max_load

    build_wheel(d)
    max_load(d)
    if d.optimize is not None:
        from inwheel.optimize.problem import problem_from_design

        problem_from_design(d, check_bounds=True)


def cmd_check(args: argparse.Namespace) -> int:
    from inwheel.design import load_design
    from inwheel.geometry import build_wheel

    d = load_design(args.design)
    validate_for_analysis(d)
    g = build_wheel(d)
    sp = g.spoke
    print(f"{d.name}: valid design ({d.wheel.n_spokes} springs, joints rim={d.joints.rim} "
          f"hub={d.joints.hub}, clamp={d.joints.clamp})")
    for i, p in enumerate(sp.keypoints):
        print(f"  keypoint {i}: ({p[0]:9.3f}, {p[1]:9.3f}) mm  r = {math.hypot(*p):.3f}")
    print(f"  spring length        {sp.length:9.3f} mm (flexible {sp.flexible_length:.3f} mm, "
          f"from s = {sp.s_rim:.3f} to {sp.s_hub:.3f})")
    print(f"  dominating point at  {sp.height.fr_dp:9.4f} of the length")
    h = d.spoke.heights.resolved()
    print("  heights (mm)         " + "  ".join(f"{v:.3f}" for v in h)
          + "  (rim, rim-mid, mid, hub-mid, hub)")
    print(f"  centerline radius    {g.min_radius_mm:.3f} … {g.max_radius_mm:.3f} mm "
          f"(annulus {d.wheel.hub_radius} … {d.wheel.rim_radius})")
    gap = "n/a (one spring)" if math.isinf(g.clearance_mm) else f"{g.clearance_mm:.3f} mm"
    print(f"  clearance            {gap} (minimum {d.wheel.min_clearance} mm)")
    print(f"  material             {d.material.name}: E = {d.material.E:g} MPa, "
          f"nu = {d.material.nu:g}")
    return 0


def _override(design: Design, args: argparse.Namespace) -> Design:
    """The design with the CLI's overrides applied through the typed helpers, which convert
    and range-check each value as its field, and its load checked against its maximum; an
    error names the flag that was given."""
    from inwheel.cli import field_as_flag
    from inwheel.design import AS_BUILT_READING, THESIS_READING

    load = {k: v for k, v in (("angles", args.angles), ("hub_rotation", args.hub),
                              ("value", args.load)) if v is not None}
    given = {f"load.{k}" for k in load}
    flags = dict(OVERRIDE_FLAGS)
    try:
        out = design.with_load(**load) if load else design
        if getattr(args, "as_built", False):
            given |= set(AS_BUILT_READING)
            out = out.with_changes(**AS_BUILT_READING)
        if getattr(args, "thesis", False):
            given |= set(THESIS_READING)
            flags["mesh.curved_stress"] = "--thesis"
            out = out.with_changes(**THESIS_READING)
        if args.clamp is not None:
            given.add("joints.clamp")
            out = out.with_joints(clamp=args.clamp)
        if getattr(args, "width", None) is not None:
            given.add("mesh.width")
            out = out.with_mesh(width=args.width)
        if args.elements is not None:
            given.add("mesh.elements")
            out = out.with_mesh(elements=args.elements)
        from inwheel.response import max_load

        max_load(out)  # checked with or without --no-curve, as check does
    except InputError as exc:
        raise field_as_flag(exc, {f: flags[f] for f in given}) from None
    return out


def cmd_analyze(args: argparse.Namespace) -> int:
    from inwheel.commands._present import print_response
    from inwheel.design import load_design
    from inwheel.fileio import write_json
    from inwheel.solvers import get_solver

    solver = get_solver(args.solver)
    if hasattr(solver, "progress"):  # the CalculiX solvers: meshing, increments on stderr
        setattr(solver, "progress", ProgressLine())  # noqa: B010 - not on the protocol
    _check_out(args.json, "--json")
    _check_out(args.plot, "--plot", PLOT_SUFFIXES, "plot file")
    d = load_design(args.design)
    # the typed helpers validate the changed fields; prepare() checks the geometry and
    # the solver's support for the design before any solve
    prepared = solver.prepare(_override(d, args))
    try:
        resp = solver.solve(prepared, curve=not args.no_curve)
    finally:
        if isinstance(getattr(solver, "progress", None), ProgressLine):
            getattr(solver, "progress").end()  # noqa: B009
    print_response(resp)
    out = resp.to_json()
    if args.sensitivities is not None:
        from inwheel.errors import InputError
        from inwheel.sensitivity import sensitivities

        if args.solver != "beam":
            raise InputError("--sensitivities needs the beam solver", "--solver")
        names = [f.strip() for f in args.sensitivities.split(",") if f.strip()] or None
        table = sensitivities(prepared.design, names, prepared=prepared)
        print()
        print(table.table())
        out["sensitivities"] = table.to_json()
    if args.json:
        write_json(args.json, out, "--json")
        print(f"wrote {args.json}")
    if args.plot:
        from inwheel.plot import analysis_figure, save_figure

        save_figure(analysis_figure(resp, prepared.geometry), args.plot)
        print(f"wrote {args.plot}")
    return 0


class ProgressLine:
    """Progress events of a long solve (objects with ``line()``) on stderr: one live line on
    a terminal, one line per event otherwise."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.live = False

    def __call__(self, event: Any) -> None:
        line = event.line()
        if self.tty:
            sys.stderr.write("\r" + line[:160].ljust(100))
            self.live = True
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def end(self) -> None:
        if self.live:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.live = False


def cmd_import(args: argparse.Namespace) -> int:
    from inwheel.design import save_design
    from inwheel.geometry import build_wheel
    from inwheel.thesis_import import design_from_params, read_params

    out = Path(args.out)
    _check_out(args.out, "--out", (".toml",), "a design file")
    if out.exists() and not args.force:
        raise InputError(f"{out} exists; pass --force to overwrite", "--out")
    d = design_from_params(read_params(args.params), name=out.stem)
    build_wheel(d)
    save_design(d, out)
    print(f"wrote {out} ({d.wheel.n_spokes} springs, joints rim={d.joints.rim} "
          f"hub={d.joints.hub})")
    return 0
