"""``inwheel requirements``: a test list checked on a design, one row per requirement."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from inwheel.requirements.checks import Row


def register(sub: Any) -> None:
    p = sub.add_parser(
        "requirements", help="check a design against a test list (pass / fail / not computed)",
        description="Check a design against a requirements file (or the design's own "
                    "[requirements] table): stiffness band, travel, stopper under overload, "
                    "contact in the deformed state, cyclic and rolling fatigue, impact "
                    "energy, temperature on the beam model; the side load on the 3D CalculiX "
                    "model (linear; needs ccx); what needs a model or data the "
                    "library does not have is 'not computed', never a pass. Exit 0 when all "
                    "pass, 1 when any fails (or is not computed), 2 for a user mistake. See "
                    "docs/requirements.md.")
    p.add_argument("design", help="design file (TOML)")
    p.add_argument("reqs", nargs="?", metavar="REQS.toml",
                   help="requirements file (default: the design's [requirements] table)")
    p.add_argument("--json", metavar="FILE", help="write the rows as JSON (key requirements)")
    p.set_defaults(func=cmd_requirements, field_flags={"path": "--json"})


def format_table(rows: list[Row]) -> str:
    """The printed table: name, status, value, limit, unit, margin, model; notes below."""
    def num(v: float | None) -> str:
        return "—" if v is None else f"{v:.4g}"

    head = ("requirement", "status", "value", "limit", "unit", "margin", "model")
    body = [(r.name, r.status, num(r.value), num(r.limit), r.unit or "-",
             "—" if r.margin is None else f"{100 * r.margin:+.1f} %", r.model) for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)) for b in body]
    lines.append("")
    lines += [f"{r.name}: {r.note}" for r in rows if r.note]
    return "\n".join(lines)


def summary(rows: list[Row]) -> str:
    counts = {s: sum(r.status == s for r in rows) for s in ("pass", "fail", "not computed")}
    return ", ".join(f"{v} {k}" for k, v in counts.items())


def cmd_requirements(args: argparse.Namespace) -> int:
    from inwheel.design import load_design
    from inwheel.errors import InputError
    from inwheel.fileio import check_target, write_json
    from inwheel.requirements import evaluate, load_requirements

    if args.json is not None:
        check_target(args.json, "--json")
    d = load_design(args.design)
    if args.reqs:
        reqs = load_requirements(args.reqs)
    elif d.requirements is not None:
        reqs = d.requirements
    else:
        raise InputError(f"{args.design} has no [requirements] table: give a requirements "
                         "file (REQS.toml) or add the table (docs/requirements.md)",
                         "requirements")
    rows = evaluate(d, reqs)
    print(f"{d.name}: requirements of {reqs.source}")
    print(format_table(rows))
    print(summary(rows))
    if args.json is not None:
        write_json(args.json, {"design": d.name, "requirements_file": reqs.source,
                               "requirements": [r.to_json() for r in rows]}, "--json")
        print(f"wrote {args.json}")
    return 0 if all(r.status == "pass" for r in rows) else 1
