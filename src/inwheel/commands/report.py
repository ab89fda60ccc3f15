"""``inwheel report``: a self-contained HTML design report from a design or a run store."""

from __future__ import annotations

import argparse
from typing import Any

from inwheel.errors import InputError


def register(sub: Any) -> None:
    p = sub.add_parser(
        "report", help="write a self-contained HTML design report (design file or RUN.db)",
        description="Write one self-contained HTML file (figures inline, no network): the "
                    "requirement check (stiffness, stress vs design stress, stress at maximum "
                    "load vs the material's limit, travel), the design, the wheel drawing, "
                    "the deformed wheel coloured by stress at nominal and maximum load, the "
                    "force–travel curve, K vs wheel angle, the material ranking, and for an "
                    "optimizer run store (RUN.db) the optimization history of the chosen "
                    "design.")
    p.add_argument("source", metavar="DESIGN|RUN.db", help="design file (TOML) or run store")
    p.add_argument("--out", required=True, help="report file (.html)")
    p.add_argument("--pdf", action="store_true",
                   help="also print it to PDF beside the HTML (needs headless chromium)")
    p.add_argument("--travel", type=float, metavar="MM",
                   help="required wheel travel at the maximum load (mm) for the check")
    p.add_argument("--requirements", metavar="REQS.toml",
                   help="also check this test list (as inwheel requirements; default: the "
                        "design file's own [requirements] table, if any)")
    p.add_argument("--no-rank", action="store_true", help="skip the material ranking")
    p.add_argument("--force", action="store_true", help="overwrite an existing report")
    # write_report names its file "out"
    p.set_defaults(func=cmd_report, field_flags={"out": "--out"})


def cmd_report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from inwheel.export._io import check_target
    from inwheel.report import write_report

    if args.travel is not None and not args.travel > 0:
        raise InputError(f"must be > 0 mm, got {args.travel}", "--travel")
    out = check_target(Path(args.out), "--out")
    if out.exists() and not args.force:
        raise InputError(f"{out} exists; pass --force to overwrite", "--out")
    for path in write_report(args.source, out, pdf=args.pdf, rank=not args.no_rank,
                             travel_required=args.travel, requirements=args.requirements):
        print(f"wrote {path}")
    return 0
