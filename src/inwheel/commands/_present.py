"""What the commands share: the printed table of a :class:`~inwheel.response.WheelResponse`
(with a solver's details). (A module whose name starts with ``_`` is not a command group;
the translation of a library field error into the flag that set it is ``cli.field_as_flag``,
fed by a command's ``set_defaults(field_flags=...)``.)"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from inwheel.calculix.post import CalculixDetails
    from inwheel.response import WheelResponse


def print_response(r: WheelResponse) -> None:
    unit = r.load_unit
    print(f"{r.design}: {r.solver} solver, {r.elements_per_spring} elements per spring, "
          f"hub rotation {r.hub_rotation}, clamp {r.clamp}, joints rim={r.joints[0]} "
          f"hub={r.joints[1]}")
    if r.model.get("summary"):
        print(f"model: {r.model['summary']}")
    print(f"load: {r.load_type} {r.load_value:g} {unit} at {r.load_direction_deg:g} deg")
    print()
    print("  angle (deg)   K (N/mm)   travel (mm)   peak stress (MPa)")
    for a, k, t, s in zip(r.angles_deg, r.stiffness_N_per_mm, r.travel_mm,
                          r.max_stress_by_angle_MPa, strict=True):
        print(f"  {a:11.3f}  {k:9.3f}  {t:12.4f}  {s:18.2f}")
    print()
    tgt = ("" if r.target_stiffness_N_per_mm is None
           else f"   (target {r.target_stiffness_N_per_mm:g})")
    print(f"  mean stiffness        {r.mean_stiffness_N_per_mm:10.3f} N/mm{tgt}")
    print(f"  fluctuation           {100 * r.fluctuation:10.4f} %   ((max-min)/mean)")
    ds = ""
    if r.design_stress_MPa is not None:
        ds = f"   vs design stress {r.design_stress_MPa:g} MPa (ratio {r.stress_ratio:.3f})"
    print(f"  peak stress           {r.max_stress_MPa:10.2f} MPa{ds}")
    print(f"    at spring {r.max_stress_spoke}, {r.max_stress_s_mm:.2f} mm from the rim "
          f"keypoint (of {r.spring_length_mm:.2f}), load angle {r.max_stress_angle_deg:.3f} deg")
    if r.max_load_stress_MPa is not None:
        print(f"  at max load {r.max_load_value:g} {unit}:   {r.max_load_stress_MPa:10.2f} MPa, "
              f"travel {r.curve_travel_mm[-1]:.3f} mm")
    print(f"  stored energy         {r.stored_energy_mJ:10.2f} mJ")
    if (r.torsional_stiffness_ccw_N_mm_per_rad is not None
            and r.torsional_stiffness_cw_N_mm_per_rad is not None):
        print(f"  torsional stiffness   {r.torsional_stiffness_ccw_N_mm_per_rad / 1000:10.3f} "
              f"N·m/rad ccw, {r.torsional_stiffness_cw_N_mm_per_rad / 1000:.3f} N·m/rad cw")
    if r.tread is not None:
        print_tread(r)
    print(f"  converged ({r.newton_iterations} Newton iterations, {r.step_cuts} step cuts, "
          f"{1000 * r.wall_s:.1f} ms)")
    if r.details is not None and r.details.json_key == "calculix":
        print_calculix_details(r.details)  # type: ignore[arg-type]
    for w in r.warnings:
        print(f"  WARNING: {w}")


def print_tread(r: WheelResponse) -> None:
    """The wheel on a flat plate (the springs and the tread in series), apart from the hub–rim
    stiffness above."""
    t = r.tread
    assert t is not None
    what = t.shape + ("" if t.material is None else f", {t.material}")
    k = t.plate_stiffness_N_per_mm
    if k is None or t.deflection_mm is None or t.secant_stiffness_N_per_mm is None:
        print(f"  on a flat plate (tread in series, {what}): not defined for a "
              f"{r.load_type} load")
    else:
        lo, hi = f"{k.min():.3f}", f"{k.max():.3f}"
        spread = "" if lo == hi else f" ({lo} … {hi})"
        print(f"  on a flat plate (tread in series): K {float(k.mean()):.3f} N/mm{spread}, "
              f"tread deflection {t.deflection_mm:.3f} mm")
        print(f"    tread {what}: {t.secant_stiffness_N_per_mm:.1f} N/mm secant, "
              f"{t.tangent_stiffness_N_per_mm:.1f} N/mm tangent at {t.load_N:g} N"
              + ("" if t.contact_half_length_mm is None
                 else f", contact half-length {t.contact_half_length_mm:.2f} mm"))
    for note in t.notes:
        print(f"    note: {note}")


def print_calculix_details(det: CalculixDetails) -> None:
    print(f"  CalculiX: {det.n_nodes} nodes, {det.n_elements} elements, width mode "
          f"{det.width_mode}; {det.corners} singular corners, exclusion radius "
          f"{det.corner_radius_mm:.2f} mm")
    for label, p in (("von Mises, with corners   ", det.von_mises_all),
                     ("von Mises, without corners", det.von_mises_no_corners),
                     ("max principal, with corners", det.principal_all),
                     ("max principal, w/o corners", det.principal_no_corners)):
        where = "ring" if p.spring < 0 else f"spring {p.spring}, s = {p.s_mm:.2f} mm"
        print(f"  {label}  {p.value:9.2f} MPa at ({p.x:.2f}, {p.y:.2f}) mm, {where}")
    print("  (the peak stress above is the one without corners; torsional stiffness is not "
          "computed by the CalculiX path)")
