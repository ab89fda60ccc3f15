"""Read the thesis program's own parameter files (``NAME=value`` lines, e.g.
``L_R=3.292384e-001``) into a :class:`~inwheel.design.Design`.

Names are the thesis's (R_H, R_R, B, N_SPK, PHI, L_R, M_V, SLP_R, SLP_H, S_R, H_RIM, H_R_M, H_MID,
H_H_M, H_HUB, RJ, N_EL, HUB_J, RIM_J, OB_V, FRC, S_D, K_D; the modulus as E, EX or MAT_E and
Poisson's ratio as NU, PRXY or MAT_V, as the program's PARAMS.DAT writes them); ``HUB_J``/``RIM_J``
0 = fixed, 1 = revolute; ``OB_V`` 1 = force, 0 = displacement. Unknown names are errors;
missing names take the values of :data:`DEFAULTS` (the thesis's fixed-joint hand-truck design,
thesis §8.1). The thesis's ANSYS macro ties the band r ≥ 0.99·R_R to the rim and r ≤ 1.05·R_H to
the hub, so imported designs use those body radii with the ``embedded`` clamp (docs/thesis.md §3),
read as the thesis's ANSYS beams were: plane stress, the straight-beam fibre stress (inwheel's
default is the one-piece wheel at its real width; set ``joints.clamp = "fused"``,
``mesh.width = "plate"``, ``mesh.curved_stress = true`` for the wheel as built).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from inwheel import schema
from inwheel.design import ALIASES, THESIS_READING, Design, design_from_dict
from inwheel.errors import InputError
from inwheel.fileio import read_text_file

DEFAULTS: dict[str, float] = {
    "R_H": 22.0, "R_R": 90.0, "B": 40.0, "N_SPK": 7, "PHI": 0.0, "L_R": 0.3, "M_V": 53.0,
    "SLP_R": 90.0, "SLP_H": 90.0, "S_R": 0.1, "H_RIM": 2.8, "H_MID": 1.8, "H_HUB": 2.8,
    "RJ": 5.0, "N_EL": 240, "HUB_J": 0, "RIM_J": 0, "OB_V": 1, "FRC": 200.0, "S_D": 30.0,
    "K_D": 30.0, "E": 3100.0, "NU": 0.35,
}
_OPTIONAL = ("H_R_M", "H_H_M")  # linear between neighbours when missing
# every thesis name of a field (EX, MAT_E → E; PRXY, MAT_V → NU) → the name used here
_NAME_OF_FIELD = {ALIASES[n]: n for n in (*DEFAULTS, *_OPTIONAL)}
_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(\S+?)\s*[,;]?\s*$")


def read_params(paths: list[str | Path]) -> dict[str, float]:
    """The NAME=value pairs of the files (later files override earlier ones)."""
    out: dict[str, float] = {}
    for path in paths:
        p = Path(path)
        text = read_text_file(p, "parameter file", errors="replace")
        if "\x00" in text:
            raise InputError(f"{p} is not a text parameter file (it holds NUL bytes)")
        for no, raw in enumerate(text.splitlines(), 1):
            line = raw.split("!", 1)[0].strip()
            if not line:
                continue
            m = _LINE.match(line)
            if not m:
                raise InputError(f"{p.name} line {no}: expected NAME=value, got {raw.strip()!r}")
            upper = m.group(1).upper()
            if upper not in ALIASES:
                close = schema.suggest(upper, ALIASES)
                hint = f" Did you mean {' or '.join(close)}?" if close else ""
                raise InputError(f"{p.name} line {no}: unknown parameter {m.group(1)!r}.{hint} "
                                 f"Known: {', '.join(sorted(ALIASES))}")
            name = _NAME_OF_FIELD[ALIASES[upper]]
            try:
                out[name] = float(m.group(2).replace("D", "E").replace("d", "e"))
            except ValueError:
                raise InputError(f"{p.name} line {no}: {m.group(1)} is not a number: "
                                 f"{m.group(2)!r}") from None
    return out


def design_from_params(params: dict[str, float], name: str = "imported") -> Design:
    """Build the design, with the thesis macro's band reading of the joints at plane stress.
    A bad value is an :class:`InputError` naming the field and the thesis name it came from."""
    vals: dict[str, Any] = dict(DEFAULTS)
    vals.update(params)
    raw: dict[str, Any] = {"name": name,
                           "description": "imported from the thesis program's parameter files"}
    for key, value in vals.items():
        section, *rest = ALIASES[key].split(".")
        node = raw.setdefault(section, {})
        for part in rest[:-1]:
            node = node.setdefault(part, {})
        node[rest[-1]] = value
    raw["wheel"]["hub_body_radius"] = 1.05 * float(vals["R_H"])
    raw["wheel"]["rim_body_radius"] = 0.99 * float(vals["R_R"])
    for dotted, value in THESIS_READING.items():
        section, key = dotted.split(".")
        raw.setdefault(section, {})[key] = value
    try:
        return design_from_dict(raw)
    except InputError as exc:
        thesis = _NAME_OF_FIELD.get(exc.field or "")
        if thesis is None or thesis not in vals:
            raise
        msg = str(exc).removeprefix(f"{exc.field}: ")
        raise InputError(f"{thesis} = {vals[thesis]:g}: {msg}", exc.field) from None
