"""The GUI's web server: a Starlette app whose JSON endpoints call the library.

State lives in the page: every request carries the whole design as its TOML-shaped mapping
(what :func:`inwheel.design.design_to_dict` writes), so two tabs never share a design and a
request is answered from the request alone. The server's only state is the optimization
runs it started (child processes of ``inwheel optimize``, one per run store) and a small
cache of the runs' best wheels.

Files: the server reads and writes only inside its folder (``root``), by bare file names
(``design.toml``, ``run.db``: no folder part, no ``..``; a name that resolves outside the
folder is refused); temporary files go in ``root/.inwheel-gui/``. The bundled examples are
read from a fixed list found at start (the page names them, never a path).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from collections.abc import AsyncIterator, Awaitable, Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import ClientDisconnect, Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Route

import inwheel
from inwheel.errors import ConvergenceError, InputError, InwheelError

log = logging.getLogger(__name__)

STATIC = Path(__file__).with_name("static")
MAX_UPLOAD_BYTES = 256 * 1024   # a design or spring file (the bundled ones are ~2 KiB)
MAX_BODY_BYTES = 1024 * 1024    # any JSON request
LIVE_ELEMENTS = 50              # elements per spring while a slider is dragged
WORK_DIR = ".inwheel-gui"       # temporary files, inside the folder
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,120}$")


# ------------------------------------------------------------------------------------------
# files
def examples_dir() -> Path | None:
    """The bundled examples: ``examples/`` of the source checkout the package runs from."""
    p = Path(inwheel.__file__).resolve().parents[2] / "examples"
    return p if p.is_dir() else None


def safe_path(root: Path, name: Any, suffixes: tuple[str, ...], field: str = "name") -> Path:
    """``root / name`` for a bare file name with one of ``suffixes``; anything else (a
    folder part, ``..``, an absolute path, a link leading out of ``root``) is refused."""
    if not isinstance(name, str) or not _NAME.match(name) or ".." in name:
        raise InputError(f"not a plain file name in the working folder: {name!r} (letters, "
                         "digits, '.', '_', '-'; no folders)", field)
    if not name.lower().endswith(suffixes):
        raise InputError(f"the file name should end in {' or '.join(suffixes)}, got {name!r}",
                         field)
    p = (root / name).resolve()
    if p.parent != root:
        raise InputError(f"{name!r} leads outside the working folder; refused", field)
    return p


# ------------------------------------------------------------------------------------------
# the design form, from the schema
#: what the page writes after a field whose schema entry has no unit (a count, a ratio, a
#: name): every field shows what its number is. Keys: dotted design fields and optimize keys.
PLAIN_UNITS = {
    "wheel.n_spokes": "springs", "spoke.length_fraction": "of the hub→rim chord",
    "spoke.extra_fraction": "of the chord", "spoke.tangent_scale": "× chord length",
    "load.angles": "angles", "mesh.elements": "per spring", "mesh.shear": "on/off",
    "mesh.width": "choice", "mesh.curved_stress": "on/off", "solver.steps": "load steps",
    "solver.max_iterations": "per step", "solver.tolerance": "relative residual",
    "solver.max_cuts": "step halvings", "material.name": "library", "material.nu": "ratio",
    "tread.shape": "choice", "tread.material": "library", "tread.count": "rings",
    "optimize.algorithm": "choice", "optimize.seed": "integer",
    "optimize.target_cost": "cost units", "optimize.stop_when_reached": "on/off",
    "optimize.objective": "choice", "optimize.C": "(N/mm)²", "optimize.angles": "angles",
    "optimize.elements": "per spring", "optimize.stiffness_tolerance": "of K_D",
    "optimize.penalty": "cost units", "optimize.penalty_weight": "ρ", "optimize.strict_bounds":
    "on/off", "name": "text", "description": "text",
}


def _entry_json(e: Any, prefix: str) -> dict[str, Any]:
    from inwheel.design import ALIASES

    spec = e.spec
    key = f"{prefix}.{e.key}" if prefix else e.key
    aliases = [a for a, f in ALIASES.items() if f == key]
    kind = e.kind
    if kind == "other":
        t = str(e.typ)
        kind = "bool" if e.typ is bool else "str" if e.typ is str or t == "str | None" \
            else "list"
    unit = spec.unit or PLAIN_UNITS.get(key) or ("choice" if kind == "choice" else "")
    return {"key": key, "name": e.key, "kind": kind, "unit": unit,
            "range": spec.range_text(), "lower": spec.lower, "upper": spec.upper,
            "lower_open": spec.gt is not None, "upper_open": spec.lt is not None,
            "aliases": aliases, "choices": list(e.allowed), "optional": e.optional,
            "required": e.required}


#: the tables of the form, in the order of a design file (``[tread]`` is optional: the page
#: adds or removes it)
FORM_TABLES = ("", "wheel", "spoke", "spoke.heights", "joints", "material", "load", "mesh",
               "solver", "tread")


def design_form() -> list[dict[str, Any]]:
    """The design file's tables in file order, each with its fields (key, kind, unit,
    range, thesis names, choices): the page builds the form from this. ``spoke.via`` is a
    list of points (kind ``points``); ``[tread]`` names the fields each shape needs."""
    from inwheel import design as dm
    from inwheel import tread as tr
    from inwheel.materials import library

    groups = []
    for prefix in FORM_TABLES:
        t = dm._TABLES[prefix]
        fields = [_entry_json(e, prefix) for e in t.entries]
        group: dict[str, Any] = {"table": prefix, "title": prefix or "design", "fields": fields}
        if prefix == "spoke.heights":
            for f in fields:  # a number, a tie to another station, or empty (linear middle)
                f["kind"] = "height"
        if prefix == "spoke":
            for f in fields:
                if f["name"] == "via":  # interior keypoints (x, y) mm, rim → hub
                    f["kind"] = "points"
        if prefix == "material":
            fields[0]["kind"] = "choice"
            fields[0]["choices"] = sorted(library())
            for f in fields[1:]:
                f["optional"] = True
        if prefix == "tread":
            by = {f["name"]: f for f in fields}
            by["material"]["kind"] = "choice"
            by["material"]["choices"] = sorted(tr.elastomers())
            by["material"]["optional"] = True
            group["optional"] = True
            group["needs"] = {k: list(v) for k, v in tr.NEEDS.items()}
            group["optional_fields"] = list(tr.OPTIONAL)
        groups.append(group)
    return groups


# ------------------------------------------------------------------------------------------
# designs
def parse_design_text(text: str, default_name: str = "design") -> Any:
    """A :class:`~inwheel.design.Design` from TOML text (bad TOML: InputError)."""
    from inwheel import schema
    from inwheel.design import design_from_dict

    try:
        raw = schema.loads_toml(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML ({exc})", "file") from None
    if not any(k in raw for k in ("wheel", "spoke")):
        raise InputError("not a design file: it has no [wheel] or [spoke] table", "file")
    raw.setdefault("name", default_name)
    return design_from_dict(raw)


def design_payload(d: Any) -> dict[str, Any]:
    """What the page keeps of a design: its TOML-shaped mapping (without ``[optimize]``,
    which the optimize view edits) and that table apart."""
    from inwheel.design import design_to_dict
    from inwheel.optimize_spec import optimize_to_dict

    data = design_to_dict(d)
    data.pop("optimize", None)
    return {"design": data,
            "optimize": None if d.optimize is None else optimize_to_dict(d.optimize)}


def design_of(body: Mapping[str, Any], key: str = "design") -> Any:
    """The design a request carries (its TOML-shaped mapping)."""
    from inwheel.design import design_from_dict

    raw = body.get(key)
    if not isinstance(raw, Mapping):
        raise InputError("the request carries no design", "design")
    return design_from_dict(raw)


def _floats(a: Any) -> list[float]:
    return [float(v) for v in np.asarray(a, dtype=float).ravel()]


def _pts(a: Any, decimals: int = 4) -> list[list[float]]:
    """(n, 2) points to 1e-4 mm (what a picture needs; keeps the JSON small)."""
    out: list[list[float]] = np.round(np.asarray(a, dtype=float), decimals).tolist()
    return out


def _key(*arrays: Any) -> str:
    """A short digest of arrays' bytes: the page keeps what it has drawn by this key."""
    h = hashlib.blake2b(digest_size=8)
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()


def wheel_picture(resp: Any, geom: Any, have_outlines: str | None = None) -> dict[str, Any]:
    """The numbers the page draws: the undeformed outlines and bodies, the deformed
    centrelines with the stress at each station (first load angle), the displaced hub and
    the peak's place (all from the response and the geometry; mm, MPa). Points to 1e-3 mm
    and stresses to 1e-3 MPa (a pixel of the picture is ~0.2 mm). The outlines are left
    out (``outlines`` None) when ``have_outlines`` is their key: the page has them."""
    a = math.radians(resp.load_direction_deg + float(resp.angles_deg[0]))
    t, c = float(resp.travel_mm[0]), float(resp.cross_travel_mm[0])
    ux, uy = t * math.cos(a) - c * math.sin(a), t * math.sin(a) + c * math.cos(a)
    sig = np.asarray(resp.stress.stress_MPa)
    s = np.asarray(resp.stress.s_mm)
    k_peak = int(np.unravel_index(int(np.argmax(sig)), sig.shape)[0])
    j_peak = int(np.argmax(sig[k_peak]))
    deformed = np.asarray(resp.deformed_mm)
    peak_xy = deformed[k_peak, min(j_peak, deformed.shape[1] - 1)]
    outlines = [np.round(np.asarray(p, dtype=float), 3) for p in geom.outlines(60)]
    key = _key(*outlines)
    return {
        "outlines": None if key == have_outlines else [p.tolist() for p in outlines],
        "outlines_key": key,
        "hub_radius": geom.hub_radius, "rim_radius": geom.rim_radius,
        "hub_body_radius": geom.hub_body_radius, "rim_body_radius": geom.rim_body_radius,
        "deformed": [_pts(p, 3) for p in deformed],
        "stress_MPa": np.round(sig, 3).tolist(),
        "s_mm": np.round(s, 4).tolist(),
        "hub_center_mm": [ux, uy],
        "load_angle_deg": resp.load_direction_deg + float(resp.angles_deg[0]),
        "peak_first_angle": {"spoke": k_peak, "s_mm": float(s[j_peak]),
                             "xy_mm": _floats(peak_xy), "stress_MPa": float(sig[k_peak, j_peak])},
    }


#: what a quick analysis (a slider being dragged) does not compute: the force–travel curve
#: to the maximum load (and what follows from it) and the torsion solves. The page shows
#: these as pending and fills them from the full analysis that follows.
QUICK_PENDING = ("force_travel", "max_load_stress_MPa", "torsional_stiffness_N_mm_per_rad",
                 "warnings", "tread.curve_plate_travel_mm")


def analysis_payload(d: Any, elements: int | None = None, *, quick: bool = False,
                     have_outlines: str | None = None) -> dict[str, Any]:
    """Analyse ``d`` with the beam solver (at ``elements`` per spring if given, else the
    design's mesh) and return the response's JSON record plus the picture's numbers.
    ``quick``: the load angles only (``solve(curve=False, torsion=False)``, the library's
    own switches); the keys of :data:`QUICK_PENDING` are then None and listed under
    ``pending``. ``have_outlines``: the key of the outlines the page has (not sent again)."""
    from inwheel.response import max_load
    from inwheel.solvers import get_solver

    if elements is not None:
        d = d.with_mesh(elements=elements)
    t0 = time.perf_counter()
    max_load(d)  # the load against its maximum, as analyze checks it
    solver = get_solver("beam")
    prepared = solver.prepare(d)
    resp = solver.solve(prepared, curve=not quick, torsion=not quick)
    rec: dict[str, Any] = resp.to_json()
    rec["pending"] = []
    if quick:
        for k in QUICK_PENDING:
            top, _, sub = k.partition(".")
            table = rec.get(top)
            if not sub:
                rec[top] = None
            elif isinstance(table, dict):
                table[sub] = None
        rec["pending"] = list(QUICK_PENDING)
    rec["picture"] = wheel_picture(resp, prepared.geometry, have_outlines)
    rec["spring_mass_g"] = _mass_g(d, prepared.geometry)
    rec["server_ms"] = 1e3 * (time.perf_counter() - t0)
    return rec


def _mass_g(d: Any, geom: Any) -> float | None:
    """The springs' mass (g): their volume (the optimizer's measure) times the density."""
    from inwheel.optimize.problem import springs_volume

    if d.material.density is None:
        return None
    return float(springs_volume(geom.spoke, d.wheel.n_spokes) * d.material.density * 1e-6)


# ------------------------------------------------------------------------------------------
# optimization runs: `inwheel optimize` child processes, one per run store
@dataclass
class RunProcess:
    path: Path
    proc: subprocess.Popen[bytes]
    log_path: Path
    started: float = field(default_factory=time.time)
    stopped: bool = False
    count_at_start: int = 0


class Runs:
    """The runs this server started. A run is the CLI's own ``inwheel optimize`` in a child
    process writing its SQLite store; the store's lock (:class:`RunLock`) keeps a second
    writer (another tab, a CLI resume) out, and its message reaches the page."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.live: dict[Path, RunProcess] = {}
        self.lock = threading.Lock()
        self._best_cache: dict[tuple[Path, int, int], dict[str, Any]] = {}

    def _spawn(self, path: Path, args: list[str]) -> RunProcess:
        work = self.root / WORK_DIR
        work.mkdir(exist_ok=True)
        log_path = work / f"{path.name}.log"
        with self.lock:
            old = self.live.get(path)
            if old is not None and old.proc.poll() is None:
                raise InputError(f"{path.name} is running already (started from this page); "
                                 "stop it first", "run")
            # the child runs this very inwheel, wherever the page's server imported it from
            env = dict(os.environ)
            pkg_parent = str(Path(inwheel.__file__).resolve().parents[1])
            env["PYTHONPATH"] = os.pathsep.join(
                [pkg_parent, *(p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p)])
            with open(log_path, "wb") as logf:
                proc = subprocess.Popen([sys.executable, "-m", "inwheel.cli", *args],
                                        cwd=self.root, stdout=logf, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, env=env)
            rp = RunProcess(path, proc, log_path, count_at_start=_count(path))
            self.live[path] = rp
        return rp

    def start(self, design: Any, run_name: Any, workers: int) -> dict[str, Any]:
        from inwheel.design import save_design

        path = safe_path(self.root, run_name, (".db",), "run")
        if path.exists():
            raise InputError(f"{path.name} exists; resume it, or choose another run name "
                             "(nothing was overwritten)", "run")
        # every check the CLI makes, here, so that a mistake is a message beside the form
        check_optimize(design, workers)
        toml_path = path.with_suffix(".toml")
        save_design(design, toml_path)
        self._spawn(path, ["optimize", toml_path.name, "--out", path.name, "--workers",
                           str(workers), "--no-plot", "--quiet"])
        return {"run": path.name, "design_file": toml_path.name}

    def resume(self, run_name: Any, budget: int | None, workers: int) -> dict[str, Any]:
        path = safe_path(self.root, run_name, (".db",), "run")
        if not path.is_file():
            raise InputError(f"no run store {path.name} in the working folder", "run")
        args = ["optimize", "--resume", path.name, "--workers", str(workers), "--no-plot",
                "--quiet"]
        if budget is not None:
            args += ["--budget", str(int(budget))]
        self._spawn(path, args)
        return {"run": path.name}

    def stop(self, run_name: Any) -> dict[str, Any]:
        """Ctrl-C for the run (SIGINT): the CLI records the session as interrupted and
        leaves a store that resumes."""
        path = safe_path(self.root, run_name, (".db",), "run")
        rp = self.live.get(path)
        if rp is None or rp.proc.poll() is not None:
            raise InputError(f"{path.name} is not running from this page", "run")
        rp.stopped = True
        rp.proc.send_signal(signal.SIGINT)
        return {"run": path.name, "stopping": True}

    def close(self) -> None:
        """Interrupt the runs still going (the server stops) and wait for them briefly."""
        for rp in list(self.live.values()):
            if rp.proc.poll() is None:
                rp.proc.send_signal(signal.SIGINT)
        for rp in list(self.live.values()):
            try:
                rp.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                rp.proc.kill()

    def listing(self) -> list[dict[str, Any]]:
        out = []
        for p in sorted(self.root.glob("*.db")):
            rp = self.live.get(p.resolve())
            out.append({"run": p.name, "running": rp is not None and rp.proc.poll() is None,
                        "size_bytes": p.stat().st_size, "modified": p.stat().st_mtime})
        return out

    def status(self, run_name: Any) -> dict[str, Any]:
        """The run's history and best design read from its store (read-only; works while
        the run writes), the progress the CLI shows (evaluations, ETA) and its process."""
        from inwheel.optimize.history import RunStore
        from inwheel.optimize.runners import problem_from_store, summarize

        path = safe_path(self.root, run_name, (".db",), "run")
        rp = self.live.get(path)
        running = rp is not None and rp.proc.poll() is None
        out: dict[str, Any] = {"run": path.name, "running": running}
        if rp is not None and not running:
            out["exit_code"] = rp.proc.returncode
            out["message"] = _last_error(rp.log_path) if rp.proc.returncode not in (0,) \
                else ""
        if not path.is_file():
            out["evaluations"] = 0
            return out
        with RunStore.open(path, readonly=True) as store:
            prob = problem_from_store(store)
            evals = sorted(store.evaluations(), key=lambda e: e.index)
            sessions = store.sessions()
            wall = store.elapsed_before()
        out.update({
            "algorithm": prob.algorithm, "seed": prob.seed, "objective": prob.cost.objective,
            "budget": prob.budget.evaluations, "evaluations": len(evals),
            "variables": [{"name": v.name, "lower": v.lower, "upper": v.upper}
                          for v in prob.variables],
            "target_stiffness_N_per_mm": prob.cost.target_stiffness_N_per_mm,
            "design_stress_MPa": prob.cost.design_stress_MPa,
            "sessions": [{"id": s.id, "reason": s.reason, "wall_s": s.wall_s}
                         for s in sessions],
            "history": {
                "index": [e.index for e in evals],
                "cost": [_fin(e.cost) for e in evals],
                "status": [e.status for e in evals],
                "mean_stiffness_N_per_mm": [_fin(e.mean_stiffness_N_per_mm) for e in evals],
                "max_stress_MPa": [_fin(e.max_stress_MPa) for e in evals],
            },
        })
        if running and rp is not None:
            elapsed = time.time() - rp.started
            done_now = len(evals) - rp.count_at_start
            out["elapsed_s"] = elapsed
            left = None if prob.budget.evaluations is None else \
                max(0, prob.budget.evaluations - len(evals))
            out["eta_s"] = None if left is None or done_now <= 0 else \
                elapsed / done_now * left
        else:
            out["wall_s"] = wall
        if evals:
            reason = sessions[-1].reason if sessions and sessions[-1].reason else \
                ("running" if running else "unfinished (killed or still running)")
            res = summarize(prob, evals, path, wall, reason)
            c = res.chosen
            out["stopped"] = reason
            out["first_reached"] = res.first_reached
            out["counts"] = res.counts
            out["chosen"] = {"evaluation": c.index, "cost": _fin(c.cost), "reached": c.reached,
                             "x": {v.name: float(x) for v, x in
                                   zip(prob.variables, c.x, strict=True)},
                             "mean_stiffness_N_per_mm": _fin(c.mean_stiffness_N_per_mm),
                             "max_stress_MPa": _fin(c.max_stress_MPa)}
            if c.status == "ok":
                out["best"] = self._best(path, prob, c)
        return out

    def _best(self, path: Path, prob: Any, c: Any) -> dict[str, Any]:
        """The chosen design's wheel (search mesh), cached per run and evaluation."""
        key = (path, c.index, len(prob.variables))
        hit = self._best_cache.get(key)
        if hit is None:
            d = prob.design_at(c.u)
            hit = {"analysis": analysis_payload(d), **design_payload(d)}
            if len(self._best_cache) > 32:
                self._best_cache.clear()
            self._best_cache[key] = hit
        return hit


def _count(path: Path) -> int:
    """Evaluations in a store (0 for none yet)."""
    from inwheel.optimize.history import RunStore

    if not path.is_file():
        return 0
    try:
        with RunStore.open(path, readonly=True) as store:
            return store.count()
    except InputError:
        return 0


def _fin(v: float) -> float | None:
    return float(v) if v is not None and math.isfinite(v) else None


def _last_error(log_path: Path) -> str:
    try:
        lines = log_path.read_text("utf-8", errors="replace").strip().splitlines()
    except OSError:
        return ""
    errs = [ln for ln in lines if ln.startswith("inwheel:")]
    return errs[-1] if errs else (lines[-1] if lines else "")


# ------------------------------------------------------------------------------------------
# exports and the report
EXPORTS = {"toml": "application/toml", "dxf": "application/dxf", "svg": "image/svg+xml",
           "step": "application/step", "stl": "model/stl", "html": "text/html"}


def export_bytes(d: Any, fmt: str, work: Path) -> tuple[bytes, str]:
    """The design written as ``fmt`` (the library's writers): (content, file name)."""
    from inwheel.design import dumps_design

    name = re.sub(r"[^A-Za-z0-9._-]+", "_", d.name) or "design"
    if fmt == "toml":
        return dumps_design(d).encode(), f"{name}.toml"
    if fmt == "html":
        from inwheel.report import render_html, report_data

        return render_html(report_data(d)).encode(), f"{name}-report.html"
    from inwheel.export.profile import build_profile

    prof = build_profile(d)
    if fmt == "svg":
        from inwheel.export.svg import profile_svg

        return profile_svg(prof).encode(), f"{name}.svg"
    work.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory(dir=work) as tmp:
        out = Path(tmp) / f"{name}.{fmt}"
        if fmt == "dxf":
            from inwheel.export.dxf import write_dxf

            write_dxf(prof, out)
        elif fmt in ("step", "stl"):
            from inwheel.export.cad import write_cad

            write_cad(prof, out, fmt)  # type: ignore[arg-type]
        else:
            raise InputError(f"unknown format {fmt!r}; one of {', '.join(EXPORTS)}", "format")
        return out.read_bytes(), out.name


# ------------------------------------------------------------------------------------------
# the Castigliano spring
def spring_payload(raw: Mapping[str, Any], shape: str | None = None) -> dict[str, Any]:
    """Analyse the spring file ``raw`` (TOML-shaped) with the energy method; ``shape``
    ("width"/"thickness"): shape that dimension for a uniform peak stress first."""
    from dataclasses import replace

    from inwheel.castigliano import summary
    from inwheel.castigliano.design_file import parse_design
    from inwheel.castigliano.shaping import (
        ShapedDimension,
        UniformStressSettings,
        shape_for_uniform_stress,
    )
    from inwheel.castigliano.solve import analyze_spring
    from inwheel.commands.spring import check_finite_summary

    f = parse_design(dict(raw), default_name=str(raw.get("name", "spring")))
    if f.spring is None:
        raise InputError("the spring view takes a single [spring] (not an assembly)", "spring")
    shaped = None
    if shape in ("width", "thickness"):
        st = replace(f.optimize.uniform_stress or UniformStressSettings(),
                     dimension=ShapedDimension(shape))
        shaped = shape_for_uniform_stress(f.spring, st, f.terms)
        res = shaped.result
    elif shape:
        raise InputError(f"unknown shaping {shape!r}; width or thickness", "shape")
    else:
        res = analyze_spring(f.spring, f.terms)
    out = summary.spring_summary(res)
    check_finite_summary(out, f.name)
    g = res.geometry
    s = np.linspace(0.0, g.length, 201)
    xy, tan = g.frame_at(s)
    nrm = np.stack([-tan[:, 1], tan[:, 0]], axis=1)
    half = 0.5 * g.thickness_at(s)[:, None]
    out["drawing"] = {"s_mm": _floats(s), "center_mm": _pts(xy),
                      "left_mm": _pts(xy + half * nrm), "right_mm": _pts(xy - half * nrm),
                      "thickness_mm": _floats(g.thickness_at(s)),
                      "width_mm": _floats(g.width_at(s)),
                      "points_mm": _pts(np.asarray(f.spring.points, dtype=float)),
                      "loads_xy_mm": _pts(g.load_xy) if len(g.load_xy) else [],
                      "loads_f": [_floats(v) for v in g.load_f]}
    out["stress"]["sigma_max_MPa"] = _floats(res.stress.sigma_max_MPa)
    if shaped is not None:
        out["shaped"] = summary.uniform_stress_summary(shaped)
    return out


# ------------------------------------------------------------------------------------------
# the app
Handler = Callable[[Request], Awaitable[Response]]


def error_json(exc: Exception) -> JSONResponse:
    """A user's mistake or a solve that failed: a message (and the field) for the page."""
    if isinstance(exc, ClientDisconnect):  # the page abandoned the request (a newer one)
        return JSONResponse({"error": "abandoned by the page", "field": None}, status_code=499)
    if isinstance(exc, InputError):
        return JSONResponse({"error": str(exc), "field": exc.field}, status_code=422)
    if isinstance(exc, ConvergenceError | InwheelError):
        return JSONResponse({"error": str(exc), "field": None}, status_code=422)
    log.exception("internal error")
    text = " ".join(str(exc).split())[:300] or type(exc).__name__
    return JSONResponse({"error": f"internal error: {type(exc).__name__}: {text} (a bug)",
                         "field": None}, status_code=500)


async def read_json(request: Request) -> dict[str, Any]:
    body = await read_body(request, MAX_BODY_BYTES)
    try:
        data = json.loads(body or b"{}")
    except (ValueError, UnicodeDecodeError):
        raise InputError("the request is not JSON", "request") from None
    if not isinstance(data, dict):
        raise InputError("the request is not a JSON object", "request")
    return data


async def read_body(request: Request, limit: int) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise InputError(f"too large: {int(declared)} bytes (the limit is {limit // 1024} KiB)",
                         "file")
    chunks = []
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise InputError(f"too large (the limit is {limit // 1024} KiB)", "file")
        chunks.append(chunk)
    return b"".join(chunks)


def make_app(root: str | Path, initial: str | None = None) -> Starlette:
    """The GUI app serving the folder ``root`` (``initial``: a design file in it to open)."""
    root = Path(root).resolve()
    runs = Runs(root)
    work = root / WORK_DIR
    ex_dir = examples_dir()

    def examples() -> dict[str, Path]:
        if ex_dir is None:
            return {}
        return {p.name: p for p in sorted(ex_dir.glob("*.toml"))}

    def api(fn: Callable[[Request], Awaitable[Any]]) -> Handler:
        async def handler(request: Request) -> Response:
            try:
                out = await fn(request)
            except Exception as exc:  # noqa: BLE001 - every fault is a message on the page
                return error_json(exc)
            return out if isinstance(out, Response) else json_response(out)
        return handler

    async def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name == "plotly.min.js":
            import plotly

            return FileResponse(Path(plotly.__file__).parent / "package_data" / "plotly.min.js")
        files = {p.name: p for p in STATIC.iterdir() if p.is_file()}
        if name not in files:
            return Response("not found", status_code=404)
        return FileResponse(files[name], headers={"Cache-Control": "no-store"})

    async def info(request: Request) -> Any:
        return {"version": inwheel.__version__, "folder": root.name,
                "initial": initial, "live_elements": LIVE_ELEMENTS,
                "max_upload_bytes": MAX_UPLOAD_BYTES, "workers_max": os.cpu_count() or 1}

    async def form(request: Request) -> Any:
        return {"groups": design_form(),
                "optimize": _optimize_form(),
                "algorithm_options": algorithm_options(),
                "variables": _variable_names()}

    async def files(request: Request) -> Any:
        return {"examples": sorted(examples()),
                "designs": sorted(p.name for p in root.glob("*.toml")),
                "runs": runs.listing()}

    async def open_design(request: Request) -> Any:
        body = await read_json(request)
        source, name = body.get("source"), body.get("name")
        if source == "example":
            ex = examples()
            if name not in ex:
                raise InputError(f"no bundled example {name!r}", "name")
            path = ex[str(name)]
        elif source == "folder":
            path = safe_path(root, name, (".toml",))
            if not path.is_file():
                raise InputError(f"no design file {name} in the working folder", "name")
        else:
            raise InputError("source must be example or folder", "source")
        text = await run_in_threadpool(path.read_text, "utf-8")
        d = await run_in_threadpool(parse_design_text, text, path.stem)
        return {**design_payload(d), "file": path.name}

    async def upload(request: Request) -> Any:
        body = await read_body(request, MAX_UPLOAD_BYTES)
        try:
            text = body.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError("not a text file (UTF-8)", "file") from None
        name = Path(request.query_params.get("name", "upload.toml")).stem or "upload"
        d = await run_in_threadpool(parse_design_text, text, name)
        return {**design_payload(d), "file": None}

    async def analyze(request: Request) -> Any:
        t0 = time.perf_counter()
        body = await read_json(request)
        d = design_of(body)
        live = bool(body.get("live"))
        have = body.get("have_outlines")
        quick = live and bool(body.get("quick"))

        def run() -> dict[str, Any]:
            return analysis_payload(d, LIVE_ELEMENTS if live else None, quick=quick,
                                    have_outlines=have if isinstance(have, str) else None)

        rec = await run_in_threadpool(run)
        resp = json_response(rec)
        # the server's share of the round trip, for the page's latency split
        resp.headers["Server-Timing"] = (f"solve;dur={rec['server_ms']:.2f}, "
                                         f"total;dur={1e3 * (time.perf_counter() - t0):.2f}")
        return resp

    async def export(request: Request) -> Response:
        fmt = request.path_params["fmt"]
        if fmt not in EXPORTS:
            raise InputError(f"unknown format {fmt!r}; one of {', '.join(EXPORTS)}", "format")
        body = await read_json(request)
        d = design_of(body)
        data, name = await run_in_threadpool(export_bytes, d, fmt, work)
        return Response(data, media_type=EXPORTS[fmt],
                        headers={"Content-Disposition": f'attachment; filename="{name}"'})

    async def save(request: Request) -> Any:
        from inwheel.design import save_design

        body = await read_json(request)
        d = design_of(body)
        if body.get("optimize"):
            d = d.with_changes(optimize=body["optimize"])
        path = safe_path(root, body.get("name"), (".toml",))
        if path.exists() and not body.get("overwrite"):
            raise InputError(f"{path.name} exists; tick overwrite to replace it", "name")
        await run_in_threadpool(save_design, d, path)
        return {"saved": path.name}

    def design_with_optimize(body: Mapping[str, Any]) -> Any:
        """The request's design with the request's [optimize] table."""
        opt = body.get("optimize")
        d = design_of(body)
        if not isinstance(opt, Mapping):
            raise InputError("give the [optimize] table", "optimize")
        return d.with_changes(optimize=dict(opt))

    async def opt_start(request: Request) -> Any:
        body = await read_json(request)
        return await run_in_threadpool(runs.start, design_with_optimize(body), body.get("run"),
                                       _whole(body.get("workers", 1), "workers"))

    async def opt_check(request: Request) -> Any:
        body = await read_json(request)
        return await run_in_threadpool(check_optimize, design_with_optimize(body),
                                       _whole(body.get("workers", 1), "workers"))

    async def opt_resume(request: Request) -> Any:
        body = await read_json(request)
        budget = body.get("budget")
        return await run_in_threadpool(runs.resume, body.get("run"),
                                       None if budget in (None, "") else
                                       _whole(budget, "budget"),
                                       _whole(body.get("workers", 1), "workers"))

    async def opt_stop(request: Request) -> Any:
        body = await read_json(request)
        return runs.stop(body.get("run"))

    async def run_status(request: Request) -> Any:
        return await run_in_threadpool(runs.status, request.path_params["name"])

    async def spring(request: Request) -> Any:
        body = await read_json(request)
        raw = body.get("spring")
        if not isinstance(raw, Mapping):
            raise InputError("the request carries no spring file", "spring")
        return await run_in_threadpool(spring_payload, raw, body.get("shape"))

    async def spring_open(request: Request) -> Any:
        body = await read_json(request)
        name = body.get("name")
        if body.get("source") == "upload":
            text = str(body.get("text", ""))
            if len(text.encode()) > MAX_UPLOAD_BYTES:
                raise InputError(f"too large (the limit is {MAX_UPLOAD_BYTES // 1024} KiB)",
                                 "file")
        else:
            ex = examples()
            if name not in ex:
                raise InputError(f"no bundled example {name!r}", "name")
            text = ex[str(name)].read_text("utf-8")
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"not valid TOML ({exc})", "file") from None
        if "spring" not in raw:
            raise InputError("not a spring file: it has no [spring] table", "file")
        return {"spring": raw}

    async def compare(request: Request) -> Any:
        body = await read_json(request)
        items = body.get("items")
        if not isinstance(items, list) or not 1 <= len(items) <= 6:
            raise InputError("choose between 1 and 6 designs to compare", "items")
        out = []
        for it in items:
            kind, name = (it or {}).get("source"), (it or {}).get("name")
            if kind == "run":
                st = await run_in_threadpool(runs.status, name)
                if "best" not in st:
                    raise InputError(f"{name} has no valid design yet", "items")
                rec = {**st["best"], "label": f"{name} (best, evaluation "
                                             f"{st['chosen']['evaluation']})"}
            else:
                if kind == "example":
                    ex = examples()
                    if name not in ex:
                        raise InputError(f"no bundled example {name!r}", "items")
                    path = ex[str(name)]
                else:
                    path = safe_path(root, name, (".toml",), "items")
                text = await run_in_threadpool(path.read_text, "utf-8")
                d = await run_in_threadpool(parse_design_text, text, path.stem)
                rec = {"analysis": await run_in_threadpool(analysis_payload, d),
                       **design_payload(d), "label": name}
            out.append(rec)
        return {"items": out}

    routes = [
        Route("/", index),
        Route("/static/{name}", static),
        Route("/favicon.ico", lambda request: Response(status_code=204)),
        Route("/api/info", api(info)),
        Route("/api/form", api(form)),
        Route("/api/files", api(files)),
        Route("/api/open", api(open_design), methods=["POST"]),
        Route("/api/upload", api(upload), methods=["POST"]),
        Route("/api/analyze", api(analyze), methods=["POST"]),
        Route("/api/export/{fmt}", api(export), methods=["POST"]),
        Route("/api/save", api(save), methods=["POST"]),
        Route("/api/optimize/start", api(opt_start), methods=["POST"]),
        Route("/api/optimize/check", api(opt_check), methods=["POST"]),
        Route("/api/optimize/resume", api(opt_resume), methods=["POST"]),
        Route("/api/optimize/stop", api(opt_stop), methods=["POST"]),
        Route("/api/runs/{name}", api(run_status)),
        Route("/api/spring", api(spring), methods=["POST"]),
        Route("/api/spring/open", api(spring_open), methods=["POST"]),
        Route("/api/compare", api(compare), methods=["POST"]),
    ]
    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        await run_in_threadpool(runs.close)

    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.runs = runs
    return app


def _whole(v: Any, field: str) -> int:
    """A whole number from the page (a count), else a message naming ``field``."""
    try:
        f = float(v)
    except (TypeError, ValueError):
        f = math.nan
    if not math.isfinite(f) or f != int(f) or f < 1:
        raise InputError(f"must be a whole number of at least 1, got {v!r}", field)
    return int(f)


#: what an ``[optimize]`` key left out takes (docs/optimize.md), where that is not a value
OPTIMIZE_FROM = {"wall_s": "none", "target_cost": "none", "C": "n_angles·K_D²",
                 "target_stiffness": "load.target_stiffness",
                 "design_stress": "load.design_stress", "angles": "load.angles",
                 "elements": "mesh.elements", "penalty": "by the objective"}


def _optimize_form() -> list[dict[str, Any]]:
    """The ``[optimize]`` keys (not the variables, ties and options, which the page edits
    apart), with what each takes when left out."""
    from inwheel.optimize_spec import OPTIMIZE, OptimizeSpec

    out = []
    for e in OPTIMIZE.entries:
        if e.attr in ("variables", "ties", "options"):
            continue
        f = _entry_json(e, "optimize")
        if f["kind"] in ("float", "int"):
            d = OptimizeSpec.__dataclass_fields__[e.attr].default
            f["default"] = OPTIMIZE_FROM.get(e.key, "" if d is None else f"{d:g}")
        out.append(f)
    return out


def algorithm_options() -> dict[str, list[dict[str, Any]]]:
    """The options of each algorithm (``[optimize.options]``) for the page: name, kind,
    the default the algorithm takes when the option is left out (as docs/optimize.md gives
    it), the choices of a choice and a one-line help. The values are checked by the
    algorithm itself (:func:`~inwheel.optimize.runners.check_algorithm`) when the page asks;
    a test keeps these names equal to the names each algorithm accepts."""
    from inwheel.optimize.de import INITS, STRATEGIES
    from inwheel.optimize.gradient import KS_PARAMETER, METHODS

    def o(name: str, kind: str, default: str, help_: str, unit: str = "",
          choices: tuple[str, ...] = ()) -> dict[str, Any]:
        return {"name": name, "kind": kind, "default": default, "help": help_, "unit": unit,
                "choices": list(choices), "key": f"optimize.options.{name}"}

    return {
        "cmaes": [
            o("sigma0", "float", "0.25", "initial step size", "of the unit box"),
            o("popsize", "int", "4 + 3 ln n", "population per generation", "points"),
            o("restarts", "int", "9", "IPOP restarts (population doubled each)", "restarts"),
            o("tolfun", "float", "1e-9", "stop: cost change below", "cost units"),
            o("tolx", "float", "1e-7", "stop: step below", "of the unit box")],
        "de": [
            o("popsize", "int", "15", "points per generation, times n", "× n points"),
            o("strategy", "choice", "best1bin", "scipy's mutation strategy", "choice",
              STRATEGIES),
            o("mutation", "list", "[0.5, 1.0]", "F in [0, 2), or [min, max] (dither)",
              "factor"),
            o("recombination", "float", "0.7", "crossover probability", "probability"),
            o("tol", "float", "0.01", "relative convergence tolerance", "relative"),
            o("atol", "float", "0", "absolute convergence tolerance", "cost units"),
            o("init", "choice", "latinhypercube", "initial population", "choice", INITS)],
        "anneal": [
            o("ratio_scale", "float", "1e-5", "ASA Temperature_Ratio_Scale", "ratio"),
            o("anneal_scale", "float", "100", "ASA Temperature_Anneal_Scale", "ratio"),
            o("cost_scale_ratio", "float", "1", "ASA Cost_Parameter_Scale_Ratio", "ratio"),
            o("samples", "int", "5", "cost samples for the acceptance temperature", "points"),
            o("reanneal_every", "int", "100", "reanneal after this many accepted states",
              "states"),
            o("delta_x", "float", "1e-3", "finite-difference step of the reannealing",
              "of the unit box"),
            o("reanneal", "bool", "true", "reanneal by the cost's sensitivities", "on/off"),
            o("t_min", "float", "1e-18", "restart when every temperature is below", "ratio")],
        "gradient": [
            o("method", "choice", "auto", "auto: gauss_newton for the thesis cost, SLSQP "
              "for the constrained forms", "choice", METHODS),
            o("starts", "int", "4", "the start design, then Sobol points", "starts"),
            o("max_evaluations", "int", "60", "per start", "evaluations"),
            o("tolerance", "float", "1e-10", "stop: step or relative decrease below (scipy's "
              "ftol/xtol/gtol; 1e-6 for SLSQP, trust-constr)", "relative"),
            o("rank_tolerance", "float", "1e-4", "gauss_newton: singular values below this "
              "× the largest are dropped", "relative"),
            o("stress", "choice", "ks", "the peak-stress model: KS aggregate or the maximum",
              "choice", ("ks", "max")),
            o("ks_parameter", "float", f"{KS_PARAMETER:g}", "r of the KS aggregate", "1/MPa·MPa"),
            o("least_squares_method", "choice", "trf", "scipy's least_squares method",
              "choice", ("trf", "dogbox")),
            o("x_scale", "str", "1", "scipy's x_scale: a number or jac", "number or jac")],
    }


def check_optimize(design: Any, workers: int) -> dict[str, Any]:
    """Every check ``inwheel optimize`` makes before it starts, without starting: the
    ``[optimize]`` table (read with the design), the variables and their bounds against the
    geometry, the algorithm's options (it is built once and discarded), the workers."""
    with _CHECK_LOCK:  # one at a time: the first check imports the algorithm's modules
        return _check_optimize(design, workers)


_CHECK_LOCK = threading.Lock()


def _check_optimize(design: Any, workers: int) -> dict[str, Any]:
    from inwheel.optimize.problem import check_problem_bounds, problem_from_design
    from inwheel.optimize.runners import check_algorithm

    most = max(1, os.cpu_count() or 1)
    if not 1 <= workers <= most:
        raise InputError(f"must be between 1 and {most}, got {workers}", "workers")
    prob = problem_from_design(design, check_bounds=False)
    warnings = check_problem_bounds(prob, strict=design.optimize.strict_bounds)
    check_algorithm(prob)
    return {"ok": True, "algorithm": prob.algorithm,
            "variables": [v.name for v in prob.variables], "warnings": warnings}


def _variable_names() -> list[dict[str, str]]:
    """The design fields an optimization may free (their thesis names first)."""
    from inwheel.design import ALIASES

    wanted = ("H_RIM", "H_R_M", "H_MID", "H_H_M", "H_HUB", "M_V", "L_R", "PHI", "SLP_R",
              "SLP_H", "R_H", "B")
    return [{"name": a, "field": ALIASES[a]} for a in wanted if a in ALIASES]


def json_response(obj: Any) -> Response:
    """JSON of plain values, fast; a non-finite number or a numpy value anywhere: the
    careful conversion (null for NaN/inf)."""
    try:
        text = json.dumps(obj, allow_nan=False, separators=(",", ":"))
    except (ValueError, TypeError):
        text = json.dumps(_clean(obj), allow_nan=False, separators=(",", ":"), default=str)
    return Response(text, media_type="application/json")


def _clean(obj: Any) -> Any:
    """JSON without NaN/inf (null instead), numpy values as plain numbers."""
    from inwheel.fileio import jsonable

    return jsonable(obj)


def warm_up() -> None:
    """Load the beam solver's compiled kernels (numba's cache) before the first request."""
    from inwheel.design import load_design

    ex = examples_dir()
    try:
        if ex is not None and (ex / "handtruck_fixed.toml").is_file():
            analysis_payload(load_design(ex / "handtruck_fixed.toml"), LIVE_ELEMENTS)
    except Exception:  # noqa: BLE001 - a warm-up only
        log.debug("warm-up failed", exc_info=True)


__all__ = ["make_app", "safe_path", "design_form", "analysis_payload", "spring_payload",
           "export_bytes"]
