"""``inwheel ride``: a vehicle rolling over a road on a design's compliant wheels, beside
rigid wheels and pneumatic tyres (:mod:`inwheel.ride`). Numerics are imported on use, so
``inwheel --help`` stays fast."""

from __future__ import annotations

import argparse
import math
from typing import Any

from inwheel.errors import InputError

SWEEP_PARAMS = ("speed", "curb")
MAX_SWEEP = 50


def register(sub: Any) -> None:
    p = sub.add_parser(
        "ride", help="a loaded vehicle over a curb or a road on the compliant wheels "
                     "(accelerations, travel, stress, ISO 2631 comfort)",
        description="Roll a vehicle (a hand truck, a stroller, a quarter vehicle: "
                    "examples/vehicle_*.toml) over a road on DESIGN's wheels, tabulated "
                    "from the beam solver (cached), and on rigid wheels and pneumatic tyres "
                    "for comparison. Prints peak and ISO 2631-1 weighted accelerations of "
                    "the load, VDV, hub travel, spring stress, contact loss. Roads: curb:H "
                    "(m; negative or drop:H: down), bump:H,L, joints:D,W,S,N, "
                    "iso8608:C[,L[,SEED]], sine:A,WL[,L], flat[:L].")
    p.add_argument("design", help="design file (TOML) of the wheel")
    p.add_argument("vehicle", metavar="VEHICLE.toml", help="vehicle file")
    p.add_argument("--road", default="curb:0.05", help="road (default curb:0.05, a 50 mm "
                   "curb up)")
    p.add_argument("--speed", type=float, help="speed m/s (default: the vehicle file's)")
    p.add_argument("--compare", default="rigid,pneumatic",
                   help="comparison wheels, comma-separated: rigid, pneumatic, or none "
                        "(default rigid,pneumatic)")
    p.add_argument("--sweep", metavar="PARAM=A:B:N",
                   help="sweep speed (m/s) or curb (height, m) over N values from A to B "
                        "and print a table, e.g. speed=0.5:2.5:9")
    p.add_argument("--plot", metavar="PNG", help="time histories and weighted spectra")
    p.add_argument("--json", metavar="FILE", help="write the results as JSON")
    p.add_argument("--gif", metavar="FILE", help="animation of the compliant run (.gif)")
    p.set_defaults(func=cmd_ride, field_flags={"speed": "--speed", "road": "--road",
                                               "compare": "--compare", "sweep": "--sweep"})


def _compare(text: str) -> tuple[str, ...]:
    t = text.strip().lower()
    if t in ("", "none"):
        return ()
    out = tuple(s.strip() for s in t.split(","))
    for s in out:
        if s not in ("rigid", "pneumatic"):
            raise InputError(f"unknown comparison {s!r}; one of rigid, pneumatic, none",
                             "compare")
    return out


def parse_sweep(text: str) -> tuple[str, list[float]]:
    name, eq, rng = text.partition("=")
    name = name.strip().lower()
    parts = rng.split(":")
    if not eq or name not in SWEEP_PARAMS or len(parts) != 3:
        raise InputError(f"expected PARAM=A:B:N with PARAM one of {', '.join(SWEEP_PARAMS)}, "
                         f"got {text!r}", "sweep")
    try:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"expected numbers A:B and a whole number N, got {rng!r}",
                         "sweep") from None
    if not (math.isfinite(a) and math.isfinite(b)) or not 1 <= n <= MAX_SWEEP:
        raise InputError(f"A and B must be finite and N 1–{MAX_SWEEP}", "sweep")
    vals = [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
    return name, vals


def _row(label: str, r: Any) -> str:
    from inwheel.ride.run import RideResult

    assert isinstance(r, RideResult)
    cells = [f"{label:>10}"]
    for kind in ("compliant", "rigid", "pneumatic"):
        if kind in r.runs:
            m = r.runs[kind].metrics
            cells.append(f"{m.peak_vertical_acceleration_m_s2:8.2f} "
                         f"{m.weighted_rms_vertical_m_s2:7.3f} {m.vdv_vertical_m_s1_75:7.3f}")
    m = r.runs["compliant"].metrics
    cells.append(f"{m.max_travel_mm:7.2f} {m.max_stress_MPa or 0.0:7.1f} "
                 f"{m.lost_contact_s:6.3f}")
    return " | ".join(cells)


def _print(r: Any) -> None:
    print(f"{r.vehicle} on {r.design} wheels, {r.road}, {r.speed_m_s:g} m/s")
    t = r.table
    print(f"wheel table: {t.r_mm.size} radii to {t.r_max_mm:.4g} mm (gap {t.gap_mm:.4g} mm) × "
          f"{t.theta_rad.size} angles over a pitch, hub {t.hub_rotation}; small-displacement "
          f"stiffness {t.stiffness_N_per_mm:.4g} N/mm")
    if t.contact_mm is not None:
        print(f"first contact in the wheel at {t.contact_mm:.4g} mm of travel "
              f"({t.contact_what})")
    keys = [("peak vertical acceleration", "peak_vertical_acceleration_m_s2", "m/s²"),
            ("peak horizontal acceleration", "peak_horizontal_acceleration_m_s2", "m/s²"),
            ("W_k weighted r.m.s. (vertical)", "weighted_rms_vertical_m_s2", "m/s²"),
            ("W_d weighted r.m.s. (horizontal)", "weighted_rms_horizontal_m_s2", "m/s²"),
            ("VDV vertical", "vdv_vertical_m_s1_75", "m/s^1.75"),
            ("max hub travel", "max_travel_mm", "mm"),
            ("max spring stress", "max_stress_MPa", "MPa"),
            ("time off the road", "lost_contact_s", "s"),
            ("max contact force per wheel", "max_contact_force_N", "N")]
    kinds = list(r.runs)
    print(f"{'':34}" + "".join(f"{k:>14}" for k in kinds))
    for label, key, unit in keys:
        vals = []
        for k in kinds:
            v = getattr(r.runs[k].metrics, key)
            vals.append(f"{'—':>14}" if v is None else f"{v:14.4g}")
        print(f"{label + ' (' + unit + ')':34}" + "".join(vals))
    for n in r.notes:
        print(f"note: {n}")


def cmd_ride(args: argparse.Namespace) -> int:
    from inwheel.fileio import check_target

    for name, flag, suffixes, what in (("json", "--json", (), ""),
                                       ("plot", "--plot", (".png", ".svg", ".pdf"),
                                        "plot file"),
                                       ("gif", "--gif", (".gif",), "animation file")):
        path = getattr(args, name, None)
        if path is not None:
            check_target(path, flag, suffixes, what)
    compare = _compare(args.compare)
    sweep = parse_sweep(args.sweep) if args.sweep else None
    if args.speed is not None and not (math.isfinite(args.speed) and 0 < args.speed <= 50):
        raise InputError(f"must be between 0 and 50 m/s (exclusive of 0), got {args.speed}",
                         "speed")
    from inwheel.design import load_design
    from inwheel.ride.roads import parse_road
    from inwheel.ride.run import ride
    from inwheel.ride.vehicle import load_vehicle
    from inwheel.ride.wheel_force import tabulate

    design = load_design(args.design)
    vehicle = load_vehicle(args.vehicle)
    parse_road(args.road, 0.0)  # the road's mistakes before the tabulation
    st = vehicle.settings
    table = tabulate(design, n_r=st.table_radii, n_theta=st.table_angles,
                     hub_rotation=st.hub_rotation)
    if sweep is None:
        r = ride(design, vehicle, args.road, args.speed, compare, table)
        _print(r)
        if args.json:
            from inwheel.fileio import write_json

            write_json(args.json, r.to_json(), "--json")
        if args.plot:
            from inwheel.ride.plot import plot_ride

            plot_ride(r, args.plot)
        if args.gif:
            from inwheel.ride.plot import animate_ride

            animate_ride(r, args.gif)
        return 0
    name, vals = sweep
    if name == "curb" and not args.road.lower().startswith(("curb", "drop", "step")):
        raise InputError("a curb sweep needs a curb road (--road curb:H)", "sweep")
    results = []
    hdr = " | ".join(["peak a_z  Wk rms     VDV"] * (1 + len(compare)))
    print(f"{name:>10} | {hdr} | travel  stress   off")
    unit = "m/s" if name == "speed" else "m"
    print(f"{'(' + unit + ')':>10} | " + " | ".join(
        [f"{'compliant':^24}"] + [f"{c:^24}" for c in compare]) + " |   (mm)   (MPa)   (s)")
    for v in vals:
        if name == "speed":
            r = ride(design, vehicle, args.road, v, compare, table)
        else:
            down = args.road.lower().startswith("drop") or args.road.split(":")[-1].strip() \
                .startswith("-")
            r = ride(design, vehicle, f"curb:{-abs(v) if down else v}", args.speed, compare,
                     table)
        results.append(r)
        print(_row(f"{v:.4g}", r), flush=True)
    if args.json:
        from inwheel.fileio import write_json

        write_json(args.json, {"sweep": name, "values": vals,
                               "results": [r.to_json() for r in results]}, "--json")
    return 0
