"""The design report: one self-contained HTML file (figures inline as SVG data URIs, styles
inline, no scripts, no network) from a design file or an optimizer run store (RUN.db).

Sections: the requirement check (target vs achieved stiffness, stress vs design stress at
nominal load, stress at maximum load vs the material's limits, travel), the design tables,
the wheel drawing (the export profile), the deformed wheel coloured by stress at nominal and
maximum load, the force–travel curve, K against the wheel angle, the material ranking and,
for a run, the optimization history.
"""

from __future__ import annotations

import base64
import html
import io
import logging
import math
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING, Any

import numpy as np

from inwheel.design import Design, design_to_dict
from inwheel.errors import InputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from inwheel.export.profile import WheelProfile
    from inwheel.geometry import WheelGeometry
    from inwheel.material_ranking import MaterialRanking
    from inwheel.requirements import Requirements
    from inwheel.requirements.checks import Row
    from inwheel.response import WheelResponse

logger = logging.getLogger(__name__)

#: the stiffness criterion of the requirement check: |K − K_d| / K_d within this
STIFFNESS_TOLERANCE = 0.10
_SQLITE_MAGIC = b"SQLite format 3\x00"


@dataclass(frozen=True)
class RunSummary:
    """What the report shows of an optimizer run: the store path, evaluations, best and
    chosen index and cost, why it stopped, its wall time, and the history figure."""

    path: str
    evaluations: int
    best_index: int
    best_cost: float
    chosen_index: int
    chosen_cost: float
    reached: bool
    reason: str
    wall_s: float
    counts: tuple[tuple[str, int], ...]
    history: Figure


@dataclass(frozen=True)
class ReportData:
    """Everything the report draws. ``nominal``/``maximum``: analyses at the nominal and the
    maximum load; ``ranking`` None when skipped; ``travel_required`` (mm) optional."""

    design: Design
    geometry: WheelGeometry
    profile: WheelProfile
    nominal: WheelResponse
    maximum: WheelResponse
    ranking: MaterialRanking | None
    travel_required: float | None = None
    run: RunSummary | None = None
    test_list: tuple[Row, ...] | None = None  # `inwheel requirements` rows, when a list given
    test_list_source: str = ""


@dataclass(frozen=True)
class Check:
    """One row of the requirement check."""

    item: str
    target: str
    achieved: str
    passed: bool | None  # None: nothing to check against


# --- data ----------------------------------------------------------------------------------
def is_run_store(path: str | Path) -> bool:
    p = Path(path)
    try:
        with p.open("rb") as f:
            return f.read(16) == _SQLITE_MAGIC
    except OSError:
        return False


def report_data(design: Design, *, rank: bool = True, travel_required: float | None = None,
                run: RunSummary | None = None, requirements: Requirements | None = None
                ) -> ReportData:
    """Analyse ``design`` at nominal and maximum load and rank the materials; with
    ``requirements`` also check its test list (:mod:`inwheel.requirements`)."""
    from inwheel.export.profile import build_profile
    from inwheel.geometry import build_wheel
    from inwheel.material_ranking import rank_materials
    from inwheel.response import max_load
    from inwheel.solvers import analyze

    geom = build_wheel(design)
    prof = build_profile(design, geometry=geom)
    nominal = analyze(design)
    ld = design.load
    max_value = max_load(design)
    maximum = analyze(replace(design, load=replace(ld, value=max_value, max_load=None)),
                      curve=False, torsion=False)
    ranking = rank_materials(design) if rank else None
    if travel_required is None:
        travel_required = ld.travel  # the design's own criterion, unless overridden
    rows = None
    if requirements is not None:
        from inwheel.requirements import evaluate

        rows = tuple(evaluate(design, requirements))
    return ReportData(design, geom, prof, nominal, maximum, ranking, travel_required, run,
                      rows, "" if requirements is None else requirements.source)


def run_report_data(path: str | Path, *, rank: bool = True,
                    travel_required: float | None = None) -> ReportData:
    """Report data for the chosen design of an optimizer run store (RUN.db)."""
    from inwheel.optimize.history import RunStore
    from inwheel.optimize.plot import history_figure
    from inwheel.optimize.runners import load_result, problem_from_store

    res = load_result(path)
    with RunStore.open(path, readonly=True) as store:
        prob = problem_from_store(store)
        evals = list(store.evaluations())
    if not evals:
        raise InputError(f"{path}: the run has no evaluations yet", "RUN.db")
    fig = history_figure(prob, evals, title=f"{Path(path).name}: optimization history")
    summary = RunSummary(
        path=Path(path).name, evaluations=res.evaluations, best_index=res.best.index,
        best_cost=res.best.cost, chosen_index=res.chosen.index, chosen_cost=res.chosen.cost,
        reached=res.chosen.reached, reason=res.reason, wall_s=res.wall_s,
        counts=tuple(sorted(res.counts.items())), history=fig)
    design = res.chosen_design()
    return report_data(design, rank=rank, travel_required=travel_required, run=summary)


def requirement_checks(data: ReportData) -> list[Check]:
    """The thesis-style requirement check (see the module docstring)."""
    d, r, rmax, m = data.design, data.nominal, data.maximum, data.design.material
    out: list[Check] = []
    kd = d.load.target_stiffness
    k = r.mean_stiffness_N_per_mm
    kr = f"{k:.2f} N/mm (mean; {r.stiffness_N_per_mm.min():.2f} … " \
         f"{r.stiffness_N_per_mm.max():.2f} over the wheel angle)"
    if kd is not None:
        dev = (k - kd) / kd
        out.append(Check("stiffness", f"{kd:g} N/mm ± {100 * STIFFNESS_TOLERANCE:g} %",
                         f"{kr}, {100 * dev:+.1f} %", abs(dev) <= STIFFNESS_TOLERANCE))
    else:
        out.append(Check("stiffness", "— (no load.target_stiffness)", kr, None))
    out.append(Check("stiffness fluctuation", "—", f"{100 * r.fluctuation:.2f} %", None))
    sd = d.load.design_stress
    s = r.max_stress_MPa
    if sd is not None:
        out.append(Check(f"stress at nominal load ({r.load_value:g} {_unit(r)})",
                         f"≤ design stress {sd:g} MPa", f"{s:.2f} MPa ({s / sd:.2f} × S_D)",
                         s <= sd))
    else:
        out.append(Check("stress at nominal load", "— (no load.design_stress)",
                         f"{s:.2f} MPa", None))
    smax = rmax.max_stress_MPa
    lim = m.proportional_limit if m.proportional_limit is not None else m.yield_strength
    lim_name = "proportional limit" if m.proportional_limit is not None else "yield strength"
    if lim is not None:
        out.append(Check(f"stress at maximum load ({rmax.load_value:g} {_unit(rmax)})",
                         f"≤ {lim_name} {lim:g} MPa", f"{smax:.2f} MPa", smax <= lim))
    else:
        out.append(Check("stress at maximum load", "— (material has no yield strength)",
                         f"{smax:.2f} MPa", None))
    if m.fatigue_strength is not None:
        out.append(Check("stress at nominal load, fatigue",
                         f"≤ fatigue strength {m.fatigue_strength:g} MPa", f"{s:.2f} MPa",
                         s <= m.fatigue_strength))
    t_nom = float(abs(r.travel_mm[0]))
    t_max = float(abs(rmax.travel_mm[0]))
    travel = f"{t_nom:.2f} mm at nominal, {t_max:.2f} mm at maximum load"
    if data.travel_required is not None:
        out.append(Check("wheel travel", f"≥ {data.travel_required:g} mm at maximum load",
                         travel, t_max >= data.travel_required))
    else:
        out.append(Check("wheel travel", "— (give load.travel or --travel)", travel, None))
    gap = data.geometry.clearance_mm
    out.append(Check("clearance between springs", f"≥ {d.wheel.min_clearance:g} mm",
                     "n/a (one spring)" if math.isinf(gap) else f"{gap:.2f} mm",
                     None if math.isinf(gap) else gap >= d.wheel.min_clearance))
    return out


def _unit(r: WheelResponse) -> str:
    return "N" if r.load_type == "force" else "mm"


# --- figures -------------------------------------------------------------------------------
def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def wheel_figure(profile: WheelProfile, geom: WheelGeometry) -> Figure:
    """The export profile filled by part, with the springs' centerlines."""
    plt = _plt()
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    fig, ax = plt.subplots(figsize=(6.4, 6.4), layout="constrained")
    colours = {"WHEEL": "#4a78a8", "RIM": "#b04a4a", "HUB": "#3d6fb4", "SPRINGS": "#3f9a54",
               "RIM_SPRINGS": "#b04a4a", "HUB_SPRINGS": "#3d6fb4"}
    for part in profile.parts:
        verts: list[Any] = []
        codes: list[int] = []
        for lp in part.loops:
            poly = lp.polygon(0.02)
            verts += [*poly, poly[0]]
            codes += [int(MplPath.MOVETO)] + [int(MplPath.LINETO)] * (len(poly) - 1) \
                + [int(MplPath.CLOSEPOLY)]
        c = colours.get(part.layer, "0.5")
        ax.add_patch(PathPatch(MplPath(np.array(verts), codes), fc=c, alpha=0.45, ec=c, lw=0.6))
    for cl in geom.centerlines():
        ax.plot(cl[:, 0], cl[:, 1], color="0.2", lw=0.6, ls="--")
    R = profile.rim_outer_radius * 1.05
    ax.set_xlim(-R, R)
    ax.set_ylim(-R, R)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"profile: {len(profile.parts)} part(s), rim Ø {2 * profile.rim_outer_radius:.1f}"
                 f" mm, bore Ø {2 * profile.bore_radius:.1f} mm, B = {profile.width:g} mm",
                 fontsize=9)
    return fig


def deformed_figure(resp: WheelResponse, geom: WheelGeometry, vmax: float,
                    label: str) -> Figure:
    """The deformed springs (true scale) coloured by fibre stress, over the undeformed wheel."""
    plt = _plt()
    from matplotlib.collections import LineCollection

    from inwheel.plot import draw_geometry

    fig, ax = plt.subplots(figsize=(6.4, 5.6), layout="constrained")
    draw_geometry(ax, geom, outlines=True)
    for line in ax.lines:
        line.set_alpha(0.35)
    norm = plt.Normalize(0.0, vmax)
    lc = None
    sig = resp.stress.stress_MPa
    for k in range(resp.deformed_mm.shape[0]):
        pts = resp.deformed_mm[k]
        lc = LineCollection(list(np.stack([pts[:-1], pts[1:]], axis=1)), cmap="turbo",
                            norm=norm, lw=2.6)
        lc.set_array(0.5 * (sig[k, :-1] + sig[k, 1:]))
        ax.add_collection(lc)
    if lc is not None:
        fig.colorbar(lc, ax=ax, shrink=0.85, label="fibre stress (MPa)")
    a = math.radians(resp.load_direction_deg)
    r = geom.hub_radius
    ax.annotate("", xy=(1.6 * r * math.cos(a), 1.6 * r * math.sin(a)), xytext=(0, 0),
                arrowprops={"arrowstyle": "->", "color": "crimson", "lw": 2})
    ax.set_title(f"{label}: {resp.load_value:g} {_unit(resp)}, peak {resp.max_stress_MPa:.1f} MPa,"
                 f" travel {abs(resp.travel_mm[0]):.2f} mm", fontsize=9)
    return fig


def force_travel_figure(resp: WheelResponse) -> Figure:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.6, 4.0), layout="constrained")
    ax.plot(np.abs(resp.curve_travel_mm), np.abs(resp.curve_force_N), "o-", ms=3,
            label="large deflection")
    if resp.curve_travel_mm.shape[0] > 1:
        k0 = resp.mean_stiffness_N_per_mm
        t = np.abs(resp.curve_travel_mm)
        ax.plot(t, k0 * t, ":", color="0.5", label=f"linear, K = {k0:.1f} N/mm")
    ax.axvline(abs(resp.travel_mm[0]), color="0.6", ls="--", lw=1, label="nominal load")
    ax.set_xlabel("hub travel along the load (mm)")
    ax.set_ylabel("force (N)")
    ax.set_title("force–travel", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def stiffness_angle_figure(resp: WheelResponse) -> Figure:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.6, 4.0), layout="constrained")
    ax.plot(resp.angles_deg, resp.stiffness_N_per_mm, "s-", label="K")
    if resp.target_stiffness_N_per_mm is not None:
        ax.axhline(resp.target_stiffness_N_per_mm, color="crimson", ls="--", lw=1,
                   label="target K_D")
    kmin, kmax = resp.stiffness_N_per_mm.min(), resp.stiffness_N_per_mm.max()
    lo = min(kmin, resp.target_stiffness_N_per_mm or kmin)
    hi = max(kmax, resp.target_stiffness_N_per_mm or kmax)
    pad = max(0.03 * hi, 0.1 * (hi - lo))
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlabel("load angle across half a spring pitch (deg)")
    ax.set_ylabel("K (N/mm)")
    ax.set_title(f"stiffness vs wheel angle (fluctuation {100 * resp.fluctuation:.2f} %)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def ranking_figure(ranking: MaterialRanking) -> Figure:
    plt = _plt()
    ents = [e for e in ranking.entries if e.yield_ratio is not None]
    ents.sort(key=lambda e: float(e.yield_ratio or 0.0))
    fig, ax = plt.subplots(figsize=(7.0, 0.35 * len(ents) + 1.4), layout="constrained")
    y = np.arange(len(ents))
    ax.barh(y - 0.2, [e.yield_ratio or 0.0 for e in ents], 0.4, label="σ / yield")
    ax.barh(y + 0.2, [e.fatigue_ratio if e.fatigue_ratio is not None else 0.0 for e in ents],
            0.4, label="σ / fatigue")
    ax.set_yticks(y, [e.material.name for e in ents], fontsize=8)
    ax.invert_yaxis()
    ax.axvline(1.0, color="crimson", lw=1)
    ax.set_xlabel("stress ratio at nominal load (same stiffness)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="x")
    return fig


def figure_uri(fig: Figure) -> str:
    """The figure as an SVG data URI (the figure is closed)."""
    plt = _plt()
    buf = io.BytesIO()
    try:
        with plt.rc_context({"svg.fonttype": "none"}):
            fig.savefig(buf, format="svg")
    finally:
        plt.close(fig)
    return "data:image/svg+xml;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


# --- HTML ----------------------------------------------------------------------------------
def _e(v: object) -> str:
    return html.escape(str(v))


def _figure(fig: Figure, name: str, caption: str) -> str:
    return (f'<figure class="report-figure" data-figure="{_e(name)}">'
            f'<img alt="{_e(caption)}" src="{figure_uri(fig)}">'
            f"<figcaption>{_e(caption)}</figcaption></figure>")


def _table(headers: list[str], rows: list[list[str]], classes: list[str] | None = None,
           num: set[int] | None = None) -> str:
    num = num or set()
    head = "".join(f"<th>{_e(h)}</th>" for h in headers)
    body = []
    for i, r in enumerate(rows):
        cls = f' class="{classes[i]}"' if classes and classes[i] else ""
        cells = "".join(f'<td class="num">{_e(c)}</td>' if j in num else f"<td>{_e(c)}</td>"
                        for j, c in enumerate(r))
        body.append(f"<tr{cls}>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _checks_html(checks: list[Check]) -> str:
    rows, cls = [], []
    for c in checks:
        verdict = "—" if c.passed is None else ("pass" if c.passed else "FAIL")
        rows.append([c.item, c.target, c.achieved, verdict])
        cls.append("" if c.passed is None else ("pass" if c.passed else "fail"))
    t = _table(["requirement", "target", "achieved", "verdict"], rows, cls)
    return t.replace("<td>pass</td>", '<td class="verdict">pass</td>').replace(
        "<td>FAIL</td>", '<td class="verdict">FAIL</td>')


def _test_list_html(data: ReportData) -> str:
    """The rows of ``inwheel requirements`` (the same table), when a test list was given."""
    if data.test_list is None:
        return ""

    def num(v: float | None) -> str:
        return "—" if v is None else f"{v:.4g}"

    rows, cls = [], []
    for r in data.test_list:
        rows.append([r.name, r.kind, num(r.value), num(r.limit), r.unit or "-",
                     "—" if r.margin is None else f"{100 * r.margin:+.1f} %", r.status,
                     r.model, r.note])
        cls.append({"pass": "pass", "fail": "fail"}.get(r.status, ""))
    return (f"<h3>Test list: {_e(data.test_list_source)}</h3>"
            + _table(["requirement", "kind", "value", "limit", "unit", "margin", "status",
                      "model", "note"], rows, cls, num={2, 3, 5}))


def _design_tables(d: Design) -> str:
    raw = design_to_dict(d)
    out = []
    for section in ("wheel", "spoke", "joints", "material", "load", "mesh"):
        vals = raw.get(section, {})
        rows = []
        for k, v in vals.items():
            if isinstance(v, dict):
                for k2, v2 in v.items():
                    rows.append([f"{k}.{k2}", str(v2)])
            else:
                rows.append([k, str(v)])
        if section == "spoke":
            rows.append(["heights (resolved)", ", ".join(f"{h:.3f}"
                                                         for h in d.spoke.heights.resolved())])
        if section == "material":
            m = d.material
            rows += [["E (MPa)", f"{m.E:g}"], ["nu", f"{m.nu:g}"],
                     ["yield (MPa)", "—" if m.yield_strength is None else f"{m.yield_strength:g}"],
                     ["fatigue (MPa)",
                      "—" if m.fatigue_strength is None else f"{m.fatigue_strength:g}"]]
        out.append(f"<div><h3>{_e(section)}</h3>{_table(['field', 'value'], rows)}</div>")
    return "\n".join(out)


def _ranking_html(r: MaterialRanking | None) -> str:
    if r is None:
        return "<p class='note'>skipped (--no-rank)</p>"
    rows = []
    for i, e in enumerate(r.ranked("yield"), 1):
        rows.append([str(i), e.material.name, f"{e.height_scale:.4f}",
                     f"{e.mean_stiffness_N_per_mm:.2f}", f"{e.max_stress_MPa:.2f}",
                     f"{e.yield_ratio:.3f}",
                     "—" if e.fatigue_ratio is None else f"{e.fatigue_ratio:.3f}",
                     "—" if e.material.sf_yield is None else f"{e.material.sf_yield:.4f}",
                     "—" if e.material.sf_fatigue is None else f"{e.material.sf_fatigue:.4f}"])
    table = _table(["#", "material", "H scale", "K (N/mm)", "σ (MPa)", "σ/yield", "σ/fatigue",
                    "SF_y", "SF_ssy"], rows, num={0, 2, 3, 4, 5, 6, 7, 8})
    bad = "".join(f"<p class='note'>{_e(e.material.name)}: not evaluated ({_e(e.error)})</p>"
                  for e in r.entries if e.error)
    intro = (f"<p class='note'>The springs re-analysed in each material with every section "
             f"height scaled by (E<sub>ref</sub>/E)<sup>1/3</sup> (same bending stiffness; "
             f"reference {_e(r.reference.name)}, K = {r.reference_stiffness_N_per_mm:.2f} N/mm, "
             f"peak {r.reference_stress_MPa:.2f} MPa), ranked by stress ratio against the yield "
             f"limit (lowest first). Material values and their sources: docs/materials.md.</p>")
    return intro + table + bad + _figure(ranking_figure(r), "ranking",
                                         "stress ratios by material")


def _history_html(run: RunSummary | None) -> str:
    if run is None:
        return ""
    rows = [["run store", run.path], ["evaluations", str(run.evaluations)],
            ["by status", ", ".join(f"{k} {v}" for k, v in run.counts)],
            ["best", f"#{run.best_index}, cost {run.best_cost:.6g}"],
            ["chosen (reported here)", f"#{run.chosen_index}, cost {run.chosen_cost:.6g}, "
                                       f"targets {'met' if run.reached else 'NOT met'}"],
            ["stopped because", run.reason], ["wall time", f"{run.wall_s:.1f} s"]]
    return ("<h2>Optimization</h2>" + _table(["", ""], rows)
            + _figure(run.history, "history", "optimization history"))


def render_html(data: ReportData) -> str:
    """The report as HTML text."""
    from inwheel import __version__

    d, r, rmax = data.design, data.nominal, data.maximum
    vmax = max(float(rmax.stress.stress_MPa.max()), float(r.stress.stress_MPa.max()),
               d.load.design_stress or 0.0)
    wheel = _figure(wheel_figure(data.profile, data.geometry), "wheel",
                    "the wheel profile (what inwheel export writes) and the springs' centerlines")
    resp = "".join([
        '<div class="grid">',
        _figure(deformed_figure(r, data.geometry, vmax, "nominal load"), "deformed-nominal",
                "deformed at the nominal load, coloured by stress"),
        _figure(deformed_figure(rmax, data.geometry, vmax, "maximum load"), "deformed-maximum",
                "deformed at the maximum load, coloured by stress (same colour scale)"),
        _figure(force_travel_figure(r), "force-travel", "force–travel curve"),
        _figure(stiffness_angle_figure(r), "stiffness-angle", "stiffness vs wheel angle"),
        "</div>"])
    notes = (f"<p class='note'>Beam solver ({r.elements_per_spring} elements per spring), hub "
             f"rotation {_e(r.hub_rotation)}, clamp {_e(r.clamp)}, joints rim={_e(r.joints[0])} "
             f"hub={_e(r.joints[1])}; load {_e(r.load_type)} along {r.load_direction_deg:g}°. "
             + "".join(_e(n) + ". " for n in data.profile.notes) + "</p>")
    subtitle = _e(d.description or "") + (" — " if d.description else "") + \
        f"{d.wheel.n_spokes} springs, {_e(d.material.label or d.material.name)}"
    if data.run is not None:
        subtitle += f" — chosen design of run {_e(data.run.path)}"
    tpl = Template(resources.files("inwheel").joinpath("templates/report.html")
                   .read_text("utf-8"))
    return tpl.substitute(
        title=_e(f"inwheel design report: {d.name}"), subtitle=subtitle,
        requirements=_checks_html(requirement_checks(data)) + _test_list_html(data),
        design_tables=_design_tables(d), wheel_figures=wheel, response_figures=resp,
        response_notes=notes, ranking=_ranking_html(data.ranking),
        history=_history_html(data.run), version=_e(__version__))


def _evaluate(design: Design, reqs: Requirements) -> list[Row]:
    from inwheel.requirements import evaluate

    return evaluate(design, reqs)


def write_report(source: str | Path, out: str | Path, *, pdf: bool = False, rank: bool = True,
                 travel_required: float | None = None,
                 requirements: str | Path | None = None) -> list[Path]:
    """Write the report for a design file or a run store to ``out`` (atomic), and with
    ``pdf`` a PDF beside it (same name, .pdf). ``requirements``: a test list to check
    (default: a design file's own ``[requirements]`` table, if it has one). Returns the files
    written."""
    from inwheel.design import load_design
    from inwheel.export._io import atomic_path, atomic_write_text, check_target

    outp = check_target(out, "out")
    if outp.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"the report file should end in .html, got {outp.name!r}", "out")
    if pdf:
        from inwheel.browser import find_chromium

        find_chromium()
    src = Path(source)
    if not src.is_file():
        raise InputError(f"no such design file or run store: {src}")
    from inwheel.requirements import load_requirements

    reqs = None if requirements is None else load_requirements(requirements)
    if is_run_store(src):
        data = run_report_data(src, rank=rank, travel_required=travel_required)
        if reqs is not None:
            data = replace(data, test_list=tuple(_evaluate(data.design, reqs)),
                           test_list_source=reqs.source)
    else:
        design = load_design(src)
        if reqs is None:
            reqs = design.requirements  # the design file's own [requirements] table
        data = report_data(design, rank=rank, travel_required=travel_required,
                           requirements=reqs)
    text = render_html(data)
    atomic_write_text(outp, text, "out")
    written = [outp]
    if pdf:
        from inwheel.browser import print_pdf

        pdf_path = outp.with_suffix(".pdf")
        with atomic_path(pdf_path, "out") as tmp:
            print_pdf(outp, tmp)
        written.append(pdf_path)
    return written
