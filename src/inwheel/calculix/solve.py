"""Analyse a design with CalculiX and return the same :class:`~inwheel.analysis.WheelResponse`
as the built-in beam solver, plus a :class:`CalculixResult` with what only a continuum run
gives (max principal stress, the peak with and without the singular corners, mesh size).

One ccx run per load angle (ccx cannot restart a nonlinear solve from the unloaded state
within one deck without unloading steps); the runs of several angles may go in parallel
(``jobs``). The first angle carries a second step to the maximum load for the force–travel
curve. Fields a CalculiX run does not compute are documented in ``docs/calculix.md``: the
torsional stiffness is ``None`` (not computed); ``deformed`` holds the centerline points
moved with the nearest mesh node.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from inwheel.analysis import SpringStress, WheelResponse, fluctuation_angles
from inwheel.calculix.deck import write_deck
from inwheel.calculix.mesh import MeshOptions
from inwheel.calculix.model import (
    WheelModel,
    WidthMode,
    beam_model,
    load_steps,
    plane_model,
    prescribed_hub,
)
from inwheel.calculix.results import parse_dat, parse_frd, principal, von_mises
from inwheel.calculix.run import RunOutput, run_ccx, sigterm_raises
from inwheel.design import Design
from inwheel.errors import ConvergenceError, InputError
from inwheel.geometry import WheelGeometry, build_wheel, rotation

FloatArray = NDArray[np.float64]
log = logging.getLogger(__name__)

SolverKind = Literal["calculix", "calculix-onepiece", "calculix-beam"]
SOLVERS: tuple[str, ...] = ("calculix", "calculix-onepiece", "calculix-beam")
FREE_REVOLUTE_HINT = (
    "a free hub on revolute joints is (nearly) a mechanism in rotation (zero torsional "
    "stiffness to first order), which ccx's Newton solver does not get past; the plane "
    "models ('calculix', 'calculix-onepiece') find the free hub's rotation by a zero-moment "
    "search, the B32R model cannot; use the built-in beam solver or load.hub_rotation = "
    "'locked' (see docs/calculix.md)")
# Free hub on revolute joints (plane models): ccx runs with the hub rotation prescribed and
# the zero of the hub moment M(ψ) is found outside ccx (see _zero_moment, docs/calculix.md).
HUB_MOMENT_TOL = 1e-6   # |M| / (|F| R_R) at which the hub is taken as free
HUB_PSI_REL = 1e-3      # the last secant correction (or the bracket width) / |ψ| at most,
HUB_PSI_TOL = 1e-8      # rad: or at most this (ψ near 0)
HUB_PROBE = 1e-4        # rad: the second trial angle (from ψ = 0) for the first secant
HUB_MAX_RUNS = 12       # ccx runs per load step at most
STATIONS = 121  # stations along a spring for the stress distribution and the deformed shape


@dataclass(frozen=True)
class CalculixOptions:
    """Controls of a CalculiX analysis. ``mesh``: plane mesh controls. ``width``: ``plane``
    (exact plane stress / beam theory, default) or ``expanded`` (ccx's one-layer 3D expansion
    of the real width B). ``beam_elements``: B32R elements per spring (default: the design's
    ``mesh.elements``). Increments: ``initial``/``maximum``/``minimum`` fractions of a step,
    at most ``max_increments``. ``timeout`` per ccx run (s); ``jobs`` ccx runs at once;
    ``threads`` per run. ``executable``: the ccx program (default ``ccx`` / ``INWHEEL_CCX``).
    ``corner_radius``: the singular-corner exclusion radius in section heights. ``keep``: a
    folder to copy the run files to (debugging); ``workdir``: where temporary folders go."""

    mesh: MeshOptions = field(default_factory=MeshOptions)
    width: WidthMode = "plane"
    beam_elements: int | None = None
    initial: float = 0.1
    maximum: float = 0.25
    minimum: float = 1e-5
    max_increments: int = 300
    timeout: float = 1800.0
    jobs: int = 1
    threads: int = 1
    executable: str | None = None
    corner_radius: float = 1.0
    keep: Path | None = None
    workdir: Path | None = None


@dataclass(frozen=True)
class PeakStress:
    """A stress peak: value (MPa), where (x, y in the wheel frame, mm), the nearest spring and
    the arc length along it (mm from the rim keypoint; −1 spring = in the hub/rim ring)."""

    value: float
    x: float
    y: float
    spring: int
    s_mm: float


@dataclass(frozen=True)
class HubSearch:
    """The zero-moment search of a free hub on revolute joints, one load angle: per ccx run
    the prescribed hub rotation ``psi_rad`` and the moment ``moment_Nmm`` (N·mm, full width)
    the springs put on the hub at the end of the searched step (``step``, 1-based); the
    tolerance on |M| and the accepted run's residual moment, per step."""

    step: tuple[int, ...]
    psi_rad: tuple[float, ...]
    moment_Nmm: tuple[float, ...]
    tolerance_Nmm: tuple[float, ...]
    residual_Nmm: tuple[float, ...]

    @property
    def runs(self) -> int:
        return len(self.psi_rad)

    def to_json(self) -> dict[str, object]:
        return {"ccx_runs": self.runs, "step": list(self.step), "psi_rad": list(self.psi_rad),
                "moment_Nmm": list(self.moment_Nmm), "tolerance_Nmm": list(self.tolerance_Nmm),
                "residual_Nmm": list(self.residual_Nmm)}


@dataclass(frozen=True)
class CalculixResult:
    """A CalculiX analysis: ``response`` (the common :class:`WheelResponse`; its stresses are
    von Mises for the plane models, max |σ| fibre stress ≈ von Mises for the beam model, and
    its peak is the peak WITHOUT the singular corners) and the continuum extras at the first
    load angle: von Mises and max-principal peaks with the corners (``*_all``) and without
    (``*_no_corners``), the corners found, mesh size, width mode, per-angle wall times (all
    ccx runs of the angle). ``hub_search``: per angle, the free hub's zero-moment search
    (revolute joints, plane models; None where the hub was solved directly)."""

    response: WheelResponse
    solver: str
    width_mode: WidthMode
    von_mises_all: PeakStress
    von_mises_no_corners: PeakStress
    principal_all: PeakStress
    principal_no_corners: PeakStress
    corners: int
    corner_radius_mm: float
    n_nodes: int
    n_elements: int
    run_wall_s: tuple[float, ...]
    hub_search: tuple[HubSearch | None, ...] = ()

    def to_json(self) -> dict[str, object]:
        def pk(p: PeakStress) -> dict[str, float | int]:
            return {"MPa": p.value, "x_mm": p.x, "y_mm": p.y, "spoke": p.spring, "s_mm": p.s_mm}

        out = self.response.to_json()
        out["calculix"] = {
            "width_mode": self.width_mode,
            "von_mises_with_corners": pk(self.von_mises_all),
            "von_mises_without_corners": pk(self.von_mises_no_corners),
            "max_principal_with_corners": pk(self.principal_all),
            "max_principal_without_corners": pk(self.principal_no_corners),
            "singular_corners": self.corners,
            "corner_exclusion_radius_mm": self.corner_radius_mm,
            "nodes": self.n_nodes,
            "elements": self.n_elements,
            "run_wall_s": list(self.run_wall_s),
            "free_hub_search": [None if h is None else h.to_json() for h in self.hub_search],
        }
        return out


@dataclass(frozen=True)
class _Case:
    """One load angle's parsed run."""

    u_a: float
    u_p: float
    psi: float
    force_a: float
    path: FloatArray
    energy: float
    node_xy: FloatArray      # (n, 2) undeformed positions of the stress nodes
    node_u: FloatArray       # (n, 2) their displacements
    vm: FloatArray           # (n,) von Mises at the end of step 1
    pmax: FloatArray         # (n,) max principal at the end of step 1
    vm_max_load: float | None
    iterations: int
    cuts: int
    wall: float
    search: HubSearch | None = None


def build_model(design: Design, solver: str, opts: CalculixOptions,
                geom: WheelGeometry | None = None) -> WheelModel:
    """The CalculiX model of ``design`` for ``solver`` (see :data:`SOLVERS`)."""
    g = build_wheel(design) if geom is None else geom
    if solver == "calculix":
        return plane_model(design, g, opts.mesh, opts.width)
    if solver == "calculix-onepiece":
        return plane_model(design, g, opts.mesh, opts.width, one_piece=True)
    if solver == "calculix-beam":
        return beam_model(design, g, opts.beam_elements, opts.width)
    raise InputError(f"unknown CalculiX solver {solver!r}; available: {', '.join(SOLVERS)}",
                     "--solver")


def analyze_calculix(design: Design, solver: str = "calculix",
                     options: CalculixOptions | None = None, *, curve: bool = True,
                     angles: int | None = None) -> CalculixResult:
    """Analyse ``design`` with CalculiX (``solver`` one of :data:`SOLVERS`) at the design's
    load angles (or ``angles`` of them)."""
    t0 = time.perf_counter()
    opts = options or CalculixOptions()
    d = design
    if angles is not None:
        d = replace(d, load=replace(d.load, angles=angles))
    geom = build_wheel(d)
    model = build_model(d, solver, opts, geom)
    offsets = fluctuation_angles(d.wheel.n_spokes, d.load.angles)
    limit = d.load.value
    if curve:
        limit = d.load.max_load if d.load.max_load is not None else 2.0 * d.load.value
        if limit * d.load.value < 0 or abs(limit) < abs(d.load.value):
            raise InputError("the maximum load must be at least the nominal load and of the "
                             "same sign", "load.max_load")

    cancel = threading.Event()

    def one(i: int) -> _Case:
        values = [d.load.value] + ([limit] if (curve and i == 0 and limit != d.load.value)
                                   else [])
        return _run_case(d, model, geom, opts, d.load.direction + float(offsets[i]), values,
                         cancel)

    # the runs go in worker threads; an interrupt or SIGTERM in this thread cancels them
    # (they kill their ccx and remove their folders) before it propagates
    with sigterm_raises():
        pool = ThreadPoolExecutor(max_workers=max(1, opts.jobs))
        try:
            cases = list(pool.map(one, range(len(offsets))))
        except ConvergenceError as exc:
            cancel.set()
            if model.kind == "beam" and d.load.hub_rotation == "free" and (
                    "revolute" in (d.joints.rim, d.joints.hub)):
                raise ConvergenceError(f"{exc} — {FREE_REVOLUTE_HINT}", exc.last_converged,
                                       exc.last_converged_load) from exc
            raise
        except BaseException:
            cancel.set()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    return _response(d, solver, model, geom, opts, offsets, cases, limit,
                     time.perf_counter() - t0)


def _search_hub(d: Design, model: WheelModel) -> bool:
    """Whether the hub rotation is found by the zero-moment search: a free hub on revolute
    joints (always: the direct run stalls, see docs/calculix.md), plane models only."""
    return (d.load.hub_rotation == "free" and "revolute" in (d.joints.rim, d.joints.hub)
            and model.kind != "beam")


def _run_case(d: Design, model: WheelModel, geom: WheelGeometry, opts: CalculixOptions,
              direction: float, values: list[float],
              cancel: threading.Event | None = None) -> _Case:
    if _search_hub(d, model):
        return _free_hub_case(d, model, geom, opts, direction, values, cancel)
    out = _run(d, model, opts, direction, values, None, cancel)
    return _parse_case(d, model, out, direction, values)


def _run(d: Design, model: WheelModel, opts: CalculixOptions, direction: float,
         values: list[float], hub_psi: list[float] | None,
         cancel: threading.Event | None) -> RunOutput:
    base = model.ccx
    pres = None
    if hub_psi is not None:
        base, fixes = prescribed_hub(model, direction)
        pres = [fixes(p) for p in hub_psi]
    tr, steps = load_steps(d, model, direction, values, initial=opts.initial,
                           maximum=opts.maximum, minimum=opts.minimum,
                           max_increments=opts.max_increments, hub_psi=pres)
    ccx = replace(base, transforms=(tr,), steps=tuple(steps))
    unit = "N" if d.load.type == "force" else "mm"
    return run_ccx(write_deck(ccx), executable=opts.executable, timeout=opts.timeout,
                   threads=opts.threads, keep=opts.keep, workdir=opts.workdir,
                   load_scale=d.load.value, load_unit=unit, cancel=cancel)


def _hub_moment(model: WheelModel, out: RunOutput, step: int) -> tuple[float, float]:
    """The moment (N·mm, full width) the springs put on the hub about its displaced centre
    at the end of ``step`` (1-based), Σ (x + u − x_hub − u_hub) × RF over the hub's tied
    nodes (deformed positions, global axes), and the magnitude of their force sum (N)."""
    dat = parse_dat(out.dat)
    hubu = dat.series("displacements", "HUBNODES")
    k = [i for i, t in enumerate(hubu) if t.time <= step + 1e-9][-1]
    su = dat.series("displacements", model.hub_side)[k]
    sf = dat.series("forces", model.hub_side)[k]
    hu = hubu[k]
    row = np.nonzero(hu.ids == model.hub)[0][0]
    pos = {int(i): j for j, i in enumerate(model.ccx.node_ids)}
    x = model.ccx.nodes[[pos[int(i)] for i in su.ids], :2] + su.values[:, :2]
    c = model.ccx.nodes[pos[model.hub], :2] + hu.values[row, :2]
    f = sf.values[np.searchsorted(sf.ids, su.ids), :2] if not np.array_equal(
        sf.ids, su.ids) else sf.values[:, :2]
    r = x - c[None, :]
    m = float(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0])) / model.scale
    return m, float(np.linalg.norm(f.sum(axis=0))) / model.scale


def _zero_moment(moment: Callable[[float], float], psi0: float, probe: float, tol: float,
                 psi_tol: float, max_runs: int) -> float:
    """The ψ of zero ``moment``: secant steps from ``psi0`` and ``psi0 + probe`` (each at
    most 100× the last step); once two trial angles have moments of opposite sign, a step
    that leaves their bracket is replaced by bisection (so the search cannot diverge).
    Accepted: the last trial with |M| ≤ ``tol`` whose secant correction |M / slope| is at
    most ``psi_tol`` or :data:`HUB_PSI_REL` × |ψ| (both criteria; the moment tolerance
    alone accepted ψ = 0 on the seven-spring wheel, whose imbalance moment is below it), or
    the better end of a bracket narrower than that. Each call is a ccx run
    (``max_runs`` at most)."""
    seen: dict[float, float] = {}

    def f(psi: float) -> float:
        if len(seen) >= max_runs:
            raise ConvergenceError(
                f"the free hub's zero-moment search did not converge in {max_runs} ccx runs "
                f"(ψ rad, M N·mm): {sorted(seen.items())}")
        seen[psi] = moment(psi)
        return seen[psi]

    a, fa = psi0, f(psi0)
    b, fb = psi0 + probe, f(psi0 + probe)
    while True:
        if fb == fa:
            raise ConvergenceError(f"the hub moment does not change with the hub rotation "
                                   f"(ψ rad, M N·mm): {sorted(seen.items())}")
        step = -fb * (b - a) / (fb - fa)
        if abs(fb) <= tol and abs(step) <= max(psi_tol, HUB_PSI_REL * abs(b)):
            return b
        c = b + float(np.clip(step, -100.0 * abs(b - a), 100.0 * abs(b - a)))
        pts = sorted(seen.items())
        brackets = [(p, q) for (p, mp), (q, mq) in zip(pts, pts[1:], strict=False)
                    if mp * mq <= 0.0]
        if brackets:
            lo, hi = min(brackets, key=lambda pq: pq[1] - pq[0])
            if hi - lo <= max(psi_tol, HUB_PSI_REL * max(abs(lo), abs(hi))):
                return lo if abs(seen[lo]) <= abs(seen[hi]) else hi
            if not lo < c < hi:
                c = 0.5 * (lo + hi)
        a, fa, b, fb = b, fb, c, f(c)


def _free_hub_case(d: Design, model: WheelModel, geom: WheelGeometry, opts: CalculixOptions,
                   direction: float, values: list[float],
                   cancel: threading.Event | None) -> _Case:
    """A free hub on revolute joints: per load step, the hub rotation at the end of the
    step is prescribed (ramped with the load) and searched for zero hub moment; the steps
    before keep their found rotations. The accepted run is parsed as a free-hub run."""
    psis: list[float] = []
    hist: list[tuple[int, float, float]] = []
    outs: dict[tuple[float, ...], RunOutput] = {}
    resid: list[float] = []
    wall = 0.0
    iters = 0
    cuts = 0
    tols: list[float] = []
    for j in range(len(values)):
        vals = values[: j + 1]
        scale = 1.0 if j == 0 else vals[j] / vals[j - 1]
        start = psis[-1] * scale if psis else 0.0
        norm: list[float] = []

        def moment(psi: float, j: int = j, vals: list[float] = vals,
                   norm: list[float] = norm) -> float:
            nonlocal wall, iters, cuts
            out = _run(d, model, opts, direction, vals, psis + [psi], cancel)
            wall += out.wall_s
            iters += sum(i.iterations for i in out.increments)
            cuts += sum(1 for i in out.increments if i.attempts.endswith("U"))
            m, f = _hub_moment(model, out, j + 1)
            if not norm:
                norm.append(f)
            outs[tuple(psis + [psi])] = out
            hist.append((j + 1, psi, m))
            log.info("free hub search, step %d: psi = %.6g rad, M = %.6g N*mm", j + 1, psi, m)
            return m

        # the tolerance scale |F| R_R takes the hub force of the first run (force or travel)
        m0 = moment(start)
        tol = HUB_MOMENT_TOL * norm[0] * geom.rim_radius
        tols.append(tol)
        cache = {start: m0}

        def cached(psi: float, cache: dict[float, float] = cache,
                   moment: Callable[[float], float] = moment) -> float:
            return cache[psi] if psi in cache else moment(psi)

        # at least two runs: ψ = 0 alone cannot be accepted without the slope dM/dψ
        psi = _zero_moment(cached, start, HUB_PROBE, tol, HUB_PSI_TOL, HUB_MAX_RUNS)
        psis.append(psi)
        resid.append(next(m for s, p, m in reversed(hist) if s == j + 1 and p == psi))
    out = outs[tuple(psis)]
    case = _parse_case(d, model, out, direction, values)
    search = HubSearch(step=tuple(h[0] for h in hist), psi_rad=tuple(h[1] for h in hist),
                       moment_Nmm=tuple(h[2] for h in hist), tolerance_Nmm=tuple(tols),
                       residual_Nmm=tuple(resid))
    return replace(case, psi=psis[0], iterations=iters, cuts=cuts, wall=wall,
                   search=search)


def _parse_case(d: Design, model: WheelModel, out: RunOutput, direction: float,
                values: list[float]) -> _Case:
    a = math.radians(direction)
    ea = np.array([math.cos(a), math.sin(a)])
    ep = np.array([-math.sin(a), math.cos(a)])
    dat = parse_dat(out.dat)
    hubu = dat.series("displacements", "HUBNODES")
    side = dat.series("forces", model.hub_side)
    path = [(0.0, 0.0)]
    for tu, tf in zip(hubu, side, strict=True):
        row = np.nonzero(tu.ids == model.hub)[0][0]
        ua = float(tu.values[row, :2] @ ea)
        if d.load.type == "force":
            step = min(len(values), max(1, math.ceil(tu.time - 1e-9)))
            lam = tu.time - (step - 1)
            prev = 0.0 if step == 1 else values[step - 2]
            f = prev + lam * (values[step - 1] - prev)
        else:
            f = model.reaction_sign * float(tf.values[:, :2].sum(axis=0) @ ea) / model.scale
        path.append((ua, f))
    # the state at the end of step 1 (the nominal load)
    end1 = [k for k, tu in enumerate(hubu) if tu.time <= 1.0 + 1e-9][-1]
    tu = hubu[end1]
    row = np.nonzero(tu.ids == model.hub)[0][0]
    rrow = np.nonzero(tu.ids == model.hub_rot)[0][0]
    if model.kind != "beam":
        psi = float(tu.values[rrow, 2])
    else:  # ccx prints no rotations of beam knots: 0 when locked, unknown when free
        psi = 0.0 if d.load.hub_rotation == "locked" else float("nan")
    u = tu.values[row, :2]
    if d.load.type == "force":
        fa = values[0]
    else:
        fa = (model.reaction_sign * float(side[end1].values[:, :2].sum(axis=0) @ ea)
              / model.scale)
    p1 = np.array(path[: end1 + 2])
    # stored energy = the work of the hub load along its path (elastic, conservative)
    energy = float(np.sum(0.5 * (p1[1:, 1] + p1[:-1, 1]) * np.diff(p1[:, 0])))
    frd = parse_frd(out.frd)
    xy, uu, vm, pm = _field(model, frd, 1)
    vm2 = None
    if len(values) > 1:
        vm2 = float(np.max(_field(model, frd, 2)[2]))
    iters = sum(i.iterations for i in out.increments)
    cuts = sum(1 for i in out.increments if i.attempts.endswith("U"))
    return _Case(u_a=float(u @ ea), u_p=float(u @ ep), psi=psi,
                 force_a=fa, path=np.array(path[: end1 + 2] if len(values) == 1 else path),
                 energy=energy,
                 node_xy=xy, node_u=uu, vm=vm, pmax=pm, vm_max_load=vm2, iterations=iters,
                 cuts=cuts, wall=out.wall_s)


def _field(model: WheelModel, frd: object, step: int
           ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Node positions, displacements, von Mises and max principal at the end of ``step``:
    the plane mesh's nodes, or the beam's expanded section nodes."""
    from inwheel.calculix.results import FrdResult

    assert isinstance(frd, FrdResult)
    st = frd.last("STRESS", step)
    dp = frd.last("DISP", step)
    pos = {int(i): k for k, i in enumerate(frd.node_ids)}
    if model.kind == "beam":
        ids = st.ids
    else:  # the mesh nodes, without those of the stiff pin arms only (not spring material)
        assert model.mesh is not None
        ids = np.arange(1, model.mesh.n_nodes + 1)
        if model.mesh.arm_nodes.shape[0] == model.mesh.n_nodes:
            ids = ids[~model.mesh.arm_nodes]
    srow = {int(i): k for k, i in enumerate(st.ids)}
    drow = {int(i): k for k, i in enumerate(dp.ids)}
    sel = [i for i in ids.tolist() if i in srow and i in drow]
    s6 = st.values[[srow[i] for i in sel]]
    xy = frd.coords[[pos[i] for i in sel], :2]
    uu = dp.values[[drow[i] for i in sel], :2]
    return xy, uu, von_mises(s6), principal(s6)[:, -1]


def _peaks(values: FloatArray, xy: FloatArray, keep: NDArray[np.bool_], geom: WheelGeometry,
           n_sp: int) -> tuple[PeakStress, PeakStress]:
    def at(mask: NDArray[np.bool_]) -> PeakStress:
        idx = np.nonzero(mask)[0]
        if len(idx) == 0:
            return PeakStress(float("nan"), float("nan"), float("nan"), -1, float("nan"))
        i = int(idx[np.argmax(values[idx])])
        k, s = _locate(xy[i:i + 1], geom, n_sp)
        return PeakStress(float(values[i]), float(xy[i, 0]), float(xy[i, 1]), int(k[0]),
                          float(s[0]))

    return at(np.ones(len(values), dtype=bool)), at(keep)


def _locate(xy: FloatArray, geom: WheelGeometry, n_sp: int) -> tuple[NDArray[np.int64],
                                                                     FloatArray]:
    """Nearest spring and arc length (from the rim keypoint) of points; spring −1 for points
    in the hub or rim ring (outside the free annulus)."""
    sp = geom.spoke
    s = np.linspace(0.0, sp.length, 2000)
    cl = sp.spline.point_at(s)
    best = np.full(len(xy), np.inf)
    kk = np.zeros(len(xy), dtype=np.int64)
    ss = np.zeros(len(xy))
    for k, beta in enumerate(geom.spoke_angles()[:n_sp]):
        d, j = cKDTree(cl @ rotation(float(beta)).T).query(xy)
        take = d < best
        best = np.where(take, d, best)
        kk[take] = k
        ss[take] = s[j[take]]
    r = np.hypot(xy[:, 0], xy[:, 1])
    ring = (r < geom.hub_body_radius - 1e-6) | (r > geom.rim_body_radius + 1e-6)
    far = best > float(np.max(sp.height_at(s)))
    kk[ring & far] = -1
    return kk, ss


def _corner_mask(model: WheelModel, xy: FloatArray, geom: WheelGeometry,
                 factor: float) -> tuple[NDArray[np.bool_], int, float]:
    """True for nodes farther than ``factor`` × the local section height from every singular
    corner (fixed joints: the end-section corners; one-piece: where a spring meets a ring)."""
    if model.kind == "beam" or model.mesh is None or len(model.mesh.corners) == 0:
        if model.kind == "beam" and model.beam_nodes is not None:
            return _beam_corner_mask(model, xy, geom, factor)
        return np.ones(len(xy), dtype=bool), 0, 0.0
    c = model.mesh.corners
    rad = factor * model.mesh.corner_radius
    d = np.linalg.norm(xy[:, None, :] - c[None, :, :], axis=2)
    near = np.any(d <= rad[None, :], axis=1)
    return ~near, len(c), float(np.max(rad))


def _beam_corner_mask(model: WheelModel, xy: FloatArray, geom: WheelGeometry,
                      factor: float) -> tuple[NDArray[np.bool_], int, float]:
    """Beams have no singular corners; the expanded nodes at a clamped or tied end carry the
    local restraint of the section (the knot), so the ``without corners`` peak leaves out the
    nodes within one section height of a clamped end."""
    assert model.beam_nodes is not None
    sp = geom.spoke
    ends = []
    rad = []
    if sp.rim_joint == "fixed":
        ends.append(model.beam_nodes[:, 0])
        rad.append(float(sp.height_at(sp.s_rim)))
    if sp.hub_joint == "fixed":
        ends.append(model.beam_nodes[:, -1])
        rad.append(float(sp.height_at(sp.s_hub)))
    if not ends:
        return np.ones(len(xy), dtype=bool), 0, 0.0
    pts = np.vstack(ends)
    r = np.repeat(np.array(rad) * factor, model.beam_nodes.shape[0])
    d = np.linalg.norm(xy[:, None, :] - pts[None, :, :], axis=2)
    return ~np.any(d <= r[None, :], axis=1), len(pts), float(np.max(r))


def _response(d: Design, solver: str, model: WheelModel, geom: WheelGeometry,
              opts: CalculixOptions, offsets: FloatArray, cases: list[_Case], limit: float,
              wall: float) -> CalculixResult:
    n_sp = geom.n_spokes
    sp = geom.spoke
    K = np.array([c.force_a / c.u_a for c in cases])
    c0 = cases[0]
    keep_masks = []
    peaks_vm = []
    for c in cases:
        keep, _, _ = _corner_mask(model, c.node_xy, geom, opts.corner_radius)
        keep_masks.append(keep)
        peaks_vm.append(float(np.max(c.vm[keep])) if np.any(keep) else float("nan"))
    peaks = np.array(peaks_vm)
    ia = int(np.nanargmax(peaks))
    keep0, n_corners, crad = _corner_mask(model, c0.node_xy, geom, opts.corner_radius)
    vm_all, vm_nc = _peaks(c0.vm, c0.node_xy, keep0, geom, n_sp)
    pr_all, pr_nc = _peaks(c0.pmax, c0.node_xy, keep0, geom, n_sp)
    ca = cases[ia]
    ka, sa = _locate(ca.node_xy, geom, n_sp)
    keep_a = keep_masks[ia]
    i_pk = int(np.nonzero(keep_a)[0][np.argmax(ca.vm[keep_a])])
    # stress distribution and centerline shape at the first angle
    st = np.linspace(0.0, sp.length, STATIONS)
    k0, s0 = _locate(c0.node_xy, geom, n_sp)
    dist = np.zeros((n_sp, STATIONS))
    bins = np.clip(np.rint(s0 / sp.length * (STATIONS - 1)).astype(int), 0, STATIONS - 1)
    for k in range(n_sp):
        m = k0 == k
        np.maximum.at(dist[k], bins[m], c0.vm[m])
    cl = sp.spline.point_at(st)
    undeformed = np.stack([cl @ rotation(float(b)).T for b in geom.spoke_angles()])
    tree = cKDTree(c0.node_xy)
    _, near = tree.query(undeformed.reshape(-1, 2))
    deformed = undeformed + c0.node_u[near].reshape(undeformed.shape)
    resp = WheelResponse(
        design=d.name, solver=solver, hub_rotation=d.load.hub_rotation, clamp=d.joints.clamp,
        joints=(d.joints.rim, d.joints.hub), load_type=d.load.type, load_value=d.load.value,
        load_direction_deg=d.load.direction, angles_deg=offsets, stiffness_N_per_mm=K,
        travel_mm=np.array([c.u_a for c in cases]),
        cross_travel_mm=np.array([c.u_p for c in cases]),
        hub_rotation_deg=np.degrees([c.psi for c in cases]),
        max_stress_by_angle_MPa=peaks, max_stress_MPa=float(peaks[ia]),
        max_stress_spoke=int(ka[i_pk]), max_stress_s_mm=float(sa[i_pk]),
        max_stress_angle_deg=float(offsets[ia]), stress=SpringStress(st, dist),
        curve=c0.path, curve_limit=float(limit), max_load_stress_MPa=c0.vm_max_load,
        stored_energy_mJ=c0.energy, torsional_stiffness_ccw=None, torsional_stiffness_cw=None,
        design_stress=d.load.design_stress, target_stiffness=d.load.target_stiffness,
        elements_per_spring=model.elements_per_spring,
        newton_iterations=sum(c.iterations for c in cases),
        step_cuts=sum(c.cuts for c in cases), converged=True, wall_s=wall,
        deformed=deformed, undeformed=undeformed, spring_length_mm=sp.length,
        flexible_length_mm=sp.flexible_length)
    mesh = model.mesh
    return CalculixResult(
        response=resp, solver=solver, width_mode=model.width_mode, von_mises_all=vm_all,
        von_mises_no_corners=vm_nc, principal_all=pr_all, principal_no_corners=pr_nc,
        corners=n_corners, corner_radius_mm=crad,
        n_nodes=int(mesh.n_nodes if mesh is not None else model.ccx.nodes.shape[0]),
        n_elements=int(mesh.n_elements if mesh is not None
                       else sum(b.conn.shape[0] for b in model.ccx.blocks)),
        run_wall_s=tuple(c.wall for c in cases),
        hub_search=tuple(c.search for c in cases))
