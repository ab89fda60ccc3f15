"""``inwheel optimize`` and ``inwheel runs show``."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any, get_args

from inwheel.errors import InputError
from inwheel.optimize_spec import AlgorithmName


def register(sub: Any) -> None:
    p = sub.add_parser(
        "optimize", help="shape the springs for a target stiffness and design stress",
        description="Optimize a design's springs (the [optimize] table of the design file, "
                    "see docs/optimize.md): thesis cost Σ(K_i−K_d)² + C·stress term, or a "
                    "constrained form. Every evaluation is committed to the run store "
                    "(SQLite) as it finishes; --resume carries a killed or stopped run on. "
                    "Ends with the best design's analysis table and picture.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("design", nargs="?", help="design file with an [optimize] table (TOML)")
    p.add_argument("--algorithm", choices=list(get_args(AlgorithmName)),
                   help="override optimize.algorithm")
    p.add_argument("--budget", type=int, metavar="N",
                   help="evaluation budget (overrides optimize.budget; with --resume: the "
                        "new total)")
    p.add_argument("--wall", type=float, metavar="S", help="wall-time budget in seconds")
    p.add_argument("--seed", type=int, help="override optimize.seed")
    p.add_argument("--out", metavar="RUN.db",
                   help="run store to create (default: <design>.run.db, numbered if taken)")
    p.add_argument("--resume", metavar="RUN.db", help="carry on this run (no DESIGN)")
    p.add_argument("--workers", type=int, default=1,
                   help="local worker processes for population batches (default 1)")
    p.add_argument("--scheduler", metavar="ADDR",
                   help="Dask scheduler address (tcp://host:8786): evaluate on that cluster")
    p.add_argument("--n-spokes", metavar="LIST",
                   help="spring-count study, e.g. 5,6,7,8,9: one run per count")
    p.add_argument("--pick", choices=["mass", "fluctuation", "cost"], default="mass",
                   help="study: how to pick among counts meeting the targets (default mass)")
    p.add_argument("--json", metavar="FILE",
                   help="write the best design's analysis (analyze --json keys) plus "
                        "evaluations, wall_s, run")
    p.add_argument("--plot", metavar="FILE",
                   help="the best design's picture (default: RUN.png beside the run store)")
    p.add_argument("--no-plot", action="store_true", help="do not draw the best design")
    p.add_argument("--design-out", metavar="FILE", help="write the best design (TOML)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--verify", metavar="MODEL",
                   help="verify the result with this CalculiX model (calculix, "
                        "calculix-onepiece, calculix-3d, calculix-onepiece-3d, ...) and "
                        "correct the beam search by what it measures until it confirms the "
                        "targets (see docs/optimize.md); with --resume: default the stored one")
    p.add_argument("--verify-budget", type=int, metavar="N",
                   help="at most N CalculiX runs for --verify, the first included "
                        "(default 4)")
    p.set_defaults(func=cmd_optimize, field_flags={"path": "--design-out"})  # save_design

    r = sub.add_parser("runs", help="inspect optimization run stores",
                       description="Inspect optimization run stores (RUN.db).")
    rs = r.add_subparsers(title="commands", metavar="COMMAND")
    s = rs.add_parser("show", help="summarize a run, plot its history, write its best design",
                      description="Summarize a run store: problem, sessions, evaluations, the "
                                  "best design; optionally plot the history and write the "
                                  "best design as a design file.")
    s.add_argument("run", metavar="RUN.db")
    s.add_argument("--plot", metavar="FILE", help="history plot (.png, .svg, .pdf)")
    s.add_argument("--design-out", metavar="FILE", help="write the best design (TOML)")
    s.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    s.set_defaults(func=cmd_runs_show, field_flags={"path": "--design-out"})
    r.set_defaults(func=lambda a: (r.print_help(), 2)[1])


# ------------------------------------------------------------------------------------------
class ProgressBar:
    """One live line on stderr: evaluations, best cost, its K and S, ETA."""

    def __init__(self, enabled: bool, label: str = "") -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.label = label
        self._last = 0.0
        self._last_frac = -1.0

    def __call__(self, p: Any) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        frac = p.fraction
        if self.tty:
            if now - self._last < 0.1 and frac < 1.0:
                return
        elif frac - self._last_frac < 0.1 and frac < 1.0:
            return
        self._last, self._last_frac = now, frac
        width = 24
        fill = int(round(width * frac))
        bar = "#" * fill + "-" * (width - fill)
        tot = f"/{p.budget}" if p.budget else ""
        b = p.best
        if b is not None and b.status == "ok":
            best = (f"best {b.cost:.4g}  K {b.mean_stiffness_N_per_mm:.2f} N/mm  "
                    f"S {b.max_stress_MPa:.2f} MPa")
        elif b is not None:
            best = f"best {b.cost:.4g} (no valid design yet)"
        else:
            best = ""
        eta = "" if p.eta_s is None else f"  ETA {_dur(p.eta_s)}"
        rep = f" ({p.replayed} replayed)" if p.replayed else ""
        line = f"{self.label}[{bar}] {p.done}{tot}{rep}  {best}  {_dur(p.elapsed_s)}{eta}"
        if self.tty:
            sys.stderr.write("\r" + line[:160].ljust(100))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def end(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _dur(s: float) -> str:
    if s < 60:
        return f"{s:.1f} s"
    return f"{int(s // 60)} min {int(s % 60):02d} s"


def _check_out(path: str | None, flag: str, suffixes: tuple[str, ...] = (),
               what: str = "the file name") -> None:
    """An output path checked before any work (:func:`inwheel.fileio.check_target`)."""
    if path is None:
        return
    from inwheel.fileio import check_target

    check_target(path, flag, suffixes, what)


def _executor(workers: int, scheduler: str | None) -> Any:
    """The executor; an address Dask cannot parse is an error naming --scheduler."""
    from inwheel.optimize.runners import make_executor

    try:
        return make_executor(workers, scheduler)
    except (ValueError, TypeError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"not a Dask scheduler address: {exc} (give e.g. tcp://host:8786)",
                         "--scheduler") from None


def _default_out(design_path: str) -> Path:
    stem = Path(design_path).stem
    p = Path(f"{stem}.run.db")
    k = 2
    while p.exists():
        p = Path(f"{stem}.run{k}.db")
        k += 1
    return p


def _print_result(res: Any) -> None:
    prob = res.problem
    c = res.chosen
    print(f"run: {res.path or '(not stored)'}  {prob.algorithm}, seed {prob.seed}: "
          f"{res.evaluations} evaluations ({res.counts.get('ok', 0)} ok, "
          f"{res.counts.get('invalid', 0)} invalid, {res.counts.get('failed', 0)} failed) "
          f"in {_dur(res.wall_s)}; stopped: {res.reason}")
    spec = prob.cost
    held = "" if prob.constraints is None else \
        f", {len(prob.constraints.items)} requirement(s) held"
    if res.first_reached is not None:
        print(f"targets (|K - {spec.target_stiffness_N_per_mm:g}| <= "
              f"{100 * spec.stiffness_tolerance:g} %, S <= {spec.design_stress_MPa:g} MPa"
              f"{held}) first met at evaluation {res.first_reached}")
    else:
        print(f"targets (|K - {spec.target_stiffness_N_per_mm:g}| <= "
              f"{100 * spec.stiffness_tolerance:g} %, S <= {spec.design_stress_MPa:g} MPa"
              f"{held}) NOT met by any evaluation; best trade-off:")
    label = "best design meeting the targets" if c.reached else "lowest-cost design"
    print(f"{label} (evaluation {c.index}, cost {c.cost:.6g}, search mesh "
          f"{prob.design.mesh.elements} elements: K {c.mean_stiffness_N_per_mm:.3f} N/mm, "
          f"S {c.max_stress_MPa:.3f} MPa):")
    for v, x in zip(prob.variables, c.x, strict=True):
        print(f"  {v.name:8s} = {x:10.5g}   [{v.lower:g}, {v.upper:g}]")
    for t in prob.ties:
        print(f"  {t.name:8s} = {t.source} (tie)")
    _print_margins(prob, c)
    if not c.reached:
        print("  misses: " + "; ".join(missed(prob, c)))
    print()


def missed(prob: Any, c: Any) -> list[str]:
    """What keeps evaluation ``c`` from meeting the targets, one phrase per target."""
    from inwheel.optimize.cost import violations

    if c.status != "ok":
        return [f"the design is {c.status} ({c.reason})"]
    spec = prob.cost
    vk, vs = violations(c.stiffness_N_per_mm, c.max_stress_MPa, spec)
    out = []
    if vk > 0:
        out.append(f"stiffness ({100 * (vk + spec.stiffness_tolerance):.3g} % off "
                   f"{spec.target_stiffness_N_per_mm:g} N/mm, tolerance "
                   f"{100 * spec.stiffness_tolerance:g} %)")
    if vs > 0:
        out.append(f"stress ({c.max_stress_MPa:.4g} > {spec.design_stress_MPa:g} MPa)")
    out += [f"requirement {m.name} ({m.status}"
            + ("" if m.margin is None else f", margin {100 * m.margin:+.2f} %") + ")"
            for m in c.requirements if m.shortfall > 0]
    return out


def _print_margins(prob: Any, c: Any) -> None:
    """The requirement rows held as constraints at the chosen evaluation, and which binds."""
    from inwheel.optimize.cost import worst_margin
    from inwheel.requirements.spec import NEEDS, RESULT_KINDS

    if prob.requirements is None:
        return
    if prob.constraints is not None:
        print(f"requirements held as constraints (search mesh), violation "
              f"{c.requirements_violation:.4g}:")
        for m in c.requirements:
            mg = "—" if m.margin is None else f"{100 * m.margin:+.2f} %"
            print(f"  {m.name:28s} {m.status:12s} margin {mg}")
        w = worst_margin(c.requirements)
        if w is not None:
            what = "fails" if w.shortfall > 0 else "binds (smallest margin)"
            mg = "no margin" if w.margin is None else f"margin {100 * w.margin:+.2f} %"
            print(f"  {w.name} {what}: {mg}")
        elif c.status != "ok":
            print(f"  not evaluated: the design is {c.status} ({c.reason})")
    later = [r.name for r in prob.requirements.items if r.kind in RESULT_KINDS]
    never = [r.name for r in prob.requirements.items if r.kind in NEEDS]
    if later:
        print(f"  checked on the result only (3D): {', '.join(later)}")
    if never:
        print(f"  not computed (no data): {', '.join(never)}")


def _print_verification(ver: Any) -> None:
    """The rounds of a verification, one block per round, and how it ended."""
    from inwheel.optimize.verify import round_line

    print(f"verification by {ver.model} (budget {ver.budget} runs): {len(ver.rounds)} "
          f"round(s), {ver.search_evaluations} corrected beam evaluations, "
          f"{_dur(ver.wall_s)} ({_dur(ver.reference_wall_s)} in {ver.model})")
    for r in ver.rounds:
        corr = ""
        if r.status == "ok":
            corr = (f"; correction K x[{', '.join(f'{v:.4f}' for v in r.stiffness_ratio)}], "
                    f"S x{r.stress_ratio:.4f}")
        print(f"  round {r.round}: {round_line(r)}{corr}")
    print(f"verification: {'CONFIRMED' if ver.confirmed else 'NOT confirmed'}: {ver.reason}")
    print()


def _verify_json(ver: Any) -> dict[str, Any]:
    """The verification keys of the --json record (``verified_by`` null when not asked)."""
    if ver is None:
        return {"verified_by": None, "verification": [], "verification_confirmed": None,
                "verification_stopped": None, "verification_wall_s": None}
    return {"verified_by": ver.model, "verification": ver.to_json(),
            "verification_confirmed": ver.confirmed, "verification_stopped": ver.reason,
            "verification_wall_s": ver.wall_s}


def _finish(res: Any, args: argparse.Namespace, design_path: str | None,
            ver: Any = None) -> int:
    from inwheel.commands._present import print_response
    from inwheel.design import save_design
    from inwheel.fileio import write_json
    from inwheel.solvers import analyze, get_solver

    _print_result(res)
    if res.chosen.status != "ok":
        return _no_valid_design(res)
    best = res.chosen_design()
    if ver is not None:
        _print_verification(ver)
        best = ver.design() or best
        if ver.rounds and ver.rounds[-1].status == "ok":
            last = ver.rounds[-1]
            print(f"the verified design (round {last.round}) in the beam model; "
                  f"{ver.model} measured K "
                  f"[{', '.join(f'{k:.3f}' for k in last.reference_stiffness_N_per_mm)}] N/mm, "
                  f"S {last.reference_max_stress_MPa:.3f} MPa:")
    resp = analyze(best)
    print_response(resp)
    rows = _result_requirements(res.problem, best)
    if args.design_out:
        save_design(best, args.design_out)
        if ver is None:
            print(f"wrote {args.design_out}")
        elif ver.rounds:
            state = "confirmed" if ver.confirmed else "NOT confirmed"
            print(f"wrote {args.design_out} (the design of verification round "
                  f"{ver.rounds[-1].round}, {state} by {ver.model})")
        else:
            print(f"wrote {args.design_out} (the beam search's design; {ver.model} did not "
                  "run: the beam search did not meet the targets)")
    if args.json:
        rec = resp.to_json()
        rec.update(_run_json(res))
        rec.update(_verify_json(ver))
        if rows is not None:
            rec["requirements"] = [r.to_json() for r in rows]
        write_json(args.json, rec, "--json")
        print(f"wrote {args.json}")
    plot = args.plot
    if plot is None and not args.no_plot and res.path is not None:
        plot = str(Path(res.path).with_suffix(".png"))
    if plot:
        from inwheel.plot import analysis_figure, save_figure

        save_figure(analysis_figure(resp, get_solver("beam").prepare(best).geometry), plot)
        print(f"wrote {plot}")
    return 0


def _no_valid_design(res: Any) -> int:
    """A run without one valid evaluation: there is no design to analyze or write. One line
    on stderr, exit 1 (the run store keeps the evaluations: resume it or move the bounds)."""
    where = f"; the run is in {res.path} (--resume it with more evaluations)" \
        if res.path is not None else ""
    print(f"inwheel: error: none of the {res.evaluations} evaluations is a valid design "
          f"(the lowest-cost one: {res.chosen.reason}), so nothing is analyzed or written{where}; "
          "or move the bounds toward the start design (strict_bounds = true checks each "
          "bound's geometry before a run)", file=sys.stderr)
    return 1


def _result_requirements(prob: Any, best: Any) -> list[Any] | None:
    """The whole test list checked on the result at the design's mesh (the 3D kinds
    included: the side load runs CalculiX here, once), printed; None without a list."""
    if prob.requirements is None:
        return None
    from inwheel.commands.requirements import format_table, summary
    from inwheel.requirements import evaluate

    rows = evaluate(best, prob.requirements)
    print(f"requirements on the result ({best.mesh.elements} elements/spring; "
          f"{prob.requirements.source or 'the list'}):")
    print(format_table(rows))
    print(summary(rows))
    print()
    return rows


def _run_json(res: Any) -> dict[str, Any]:
    prob = res.problem
    c = res.chosen

    def fin(v: float) -> float | None:
        return float(v) if math.isfinite(v) else None

    out: dict[str, Any] = {
        "evaluations": res.evaluations,
        "wall_s": res.wall_s,
        "run": None if res.path is None else str(res.path),
        "optimization": {
            "algorithm": prob.algorithm, "seed": prob.seed, "objective": prob.cost.objective,
            "C": prob.cost.C, "stopped": res.reason, "counts": res.counts,
            "first_reached_evaluation": res.first_reached, "targets_met": c.reached,
            "evaluation": c.index, "cost": c.cost,
            "variables": {v.name: float(x) for v, x in zip(prob.variables, c.x, strict=True)},
            "search_elements": prob.design.mesh.elements,
            "search_stiffness_N_per_mm": [float(k) for k in c.stiffness_N_per_mm],
            "search_max_stress_MPa": fin(c.max_stress_MPa),
        },
    }
    if prob.requirements is not None:
        from inwheel.optimize.cost import worst_margin

        w = worst_margin(c.requirements)
        out["optimization"].update({
            "requirements_held": [{"name": m.name, "margin": fin(m.margin)
                                   if m.margin is not None else None, "status": m.status}
                                  for m in c.requirements],
            "requirements_violation": c.requirements_violation,
            "requirements_binding": None if w is None else w.name,
        })
    if not c.reached:
        out["optimization"]["targets_missed"] = missed(prob, c)
    return out


def cmd_optimize(args: argparse.Namespace) -> int:
    from inwheel.design import load_design
    from inwheel.optimize.runners import resume_run, start_run

    if args.resume and args.design:
        raise InputError("give DESIGN to start a run or --resume RUN.db, not both", "--resume")
    if not args.resume and not args.design:
        raise InputError("give a DESIGN file (with an [optimize] table) or --resume RUN.db",
                         "DESIGN")
    if args.resume and (args.n_spokes is not None or args.algorithm or args.seed is not None):
        raise InputError("--resume carries on the stored problem; --algorithm, --seed and "
                         "--n-spokes cannot change it", "--resume")
    if args.budget is not None and args.budget < 1:
        raise InputError(f"the evaluation budget must be at least 1, got {args.budget}",
                         "--budget")
    if args.wall is not None and not args.wall > 0:
        raise InputError(f"a wall-time budget must be > 0 s, got {args.wall}", "--wall")
    if args.workers < 1:
        raise InputError(f"must be at least 1, got {args.workers}", "--workers")
    _check_verify_flags(args)
    _check_out(args.json, "--json")
    _check_out(args.plot, "--plot", (".png", ".svg", ".pdf"), "plot file")
    _check_out(args.design_out, "--design-out", (".toml",), "a design file")
    if args.out is not None:
        _check_out(args.out, "--out")
    elif args.design and args.n_spokes is None:
        _check_out(str(_default_out(args.design)), "--out")
    bar = ProgressBar(not args.quiet)

    if args.resume:
        model, vbudget = _stored_verify(args)
        if model is not None:
            _check_reference_at_start(args.resume, model)
        ex = _executor(args.workers, args.scheduler)
        try:
            res = resume_run(args.resume, evaluations=args.budget, wall_s=args.wall,
                             executor=ex, progress=bar)
        finally:
            bar.end()
            ex.close()
        ver = None if model is None else _verify(res, Path(args.resume), model, vbudget, args)
        return _finish(res, args, None, ver)

    design = load_design(args.design)
    # validate everything (algorithm options included) before creating a store, reaching a
    # Dask scheduler or starting workers
    _validate(design, args)
    if args.verify is not None:
        from inwheel.optimize.problem import problem_from_design
        from inwheel.optimize.verify import check_reference

        prob = problem_from_design(design, algorithm=args.algorithm, seed=args.seed,
                                   check_bounds=False)
        check_reference(prob, prob.start, args.verify)
    if args.n_spokes is not None:
        return _study(design, args, bar)
    out = Path(args.out) if args.out else _default_out(args.design)
    if out.exists():
        raise InputError(f"{out} exists; resume it with --resume {out}, or choose another "
                         "--out (nothing was overwritten)", "--out")
    ex = _executor(args.workers, args.scheduler)
    try:
        res = start_run(design, out, algorithm=args.algorithm, seed=args.seed,
                        evaluations=args.budget, wall_s=args.wall, executor=ex, progress=bar)
    finally:
        bar.end()
        ex.close()
    ver = None
    if args.verify is not None:
        ver = _verify(res, out, args.verify, args.verify_budget, args)
    return _finish(res, args, args.design, ver)


def _check_verify_flags(args: argparse.Namespace) -> None:
    """--verify and --verify-budget checked before any work."""
    from inwheel.optimize.verify import check_model

    if args.verify is not None:
        check_model(args.verify)
        if args.n_spokes is not None:
            raise InputError("--verify verifies one run; run the spring-count study first, "
                             "then optimize the chosen count with --verify", "--verify")
    if args.verify_budget is not None:
        if args.verify_budget < 1:
            raise InputError(f"must be at least 1 CalculiX run, got {args.verify_budget}",
                             "--verify-budget")
        if args.verify is None and not args.resume:
            raise InputError("--verify-budget needs --verify MODEL", "--verify-budget")


def _stored_verify(args: argparse.Namespace) -> tuple[str | None, int | None]:
    """(model, budget) of a resumed run: the flags, else the verification stored in it."""
    from inwheel.optimize.history import RunStore
    from inwheel.optimize.verify import check_model

    with RunStore.open(args.resume, readonly=True) as store:
        req = store.verify_request()
        rounds = store.rounds()
    stored = rounds[0].model if rounds else (req["model"] if req else None)
    model = args.verify if args.verify is not None else stored
    if model is None:
        if args.verify_budget is not None:
            raise InputError("--verify-budget needs --verify MODEL (this run has no "
                             "verification)", "--verify-budget")
        return None, None
    if stored is not None and model != stored:
        raise InputError(f"{args.resume}: its verification ran with {stored!r}; give "
                         f"--verify {stored} to carry it on, or start a new run", "--verify")
    check_model(model)
    budget = args.verify_budget
    if budget is None:
        budget = int(req["budget"]) if req else None
    return model, budget


def _check_reference_at_start(path: str, model: str) -> None:
    from inwheel.optimize.history import RunStore
    from inwheel.optimize.runners import problem_from_store
    from inwheel.optimize.verify import check_reference

    with RunStore.open(path, readonly=True) as store:
        prob = problem_from_store(store)
    check_reference(prob, prob.start, model)


def _verify(res: Any, path: Path, model: str, budget: int | None,
            args: argparse.Namespace) -> Any:
    """Run (or resume) the verification of ``res`` in its store, progress on stderr."""
    from inwheel.commands.wheel import ProgressLine
    from inwheel.optimize.history import RunStore
    from inwheel.optimize.verify import DEFAULT_BUDGET, verify_run

    line = ProgressLine() if not args.quiet else None
    bars: dict[int, ProgressBar] = {}     # one bar per corrected search (round)

    def end_bars() -> None:
        for b in bars.values():
            b.end()
        bars.clear()

    def search(k: int, p: Any) -> None:
        if k not in bars:
            bars[k] = ProgressBar(not args.quiet, f"verify round {k} search ")
        bars[k](p)

    def event(e: Any) -> None:
        end_bars()
        if line is None:
            return
        line(e)
        if e.stage != "reference":          # a finished line stays; ccx events overwrite
            line.end()
            line.live = False

    try:
        with RunStore.open(path) as store:
            return verify_run(res, model, budget=budget or DEFAULT_BUDGET, store=store,
                              progress=event, search_progress=search)
    finally:
        end_bars()
        if line is not None:
            line.end()


def _validate(design: Any, args: argparse.Namespace) -> None:
    from inwheel.optimize.problem import problem_from_design, with_budget
    from inwheel.optimize.runners import check_algorithm

    check_algorithm(with_budget(problem_from_design(design, algorithm=args.algorithm,
                                                    seed=args.seed, check_bounds=False),
                                args.budget, args.wall))


def _study(design: Any, args: argparse.Namespace, bar: ProgressBar) -> int:
    from inwheel.optimize.study import parse_counts, run_study, study_path

    counts = parse_counts(args.n_spokes)
    out = Path(args.out) if args.out else Path(f"{Path(args.design).stem}.study.db")
    for n in counts:
        if study_path(out, n).exists():
            raise InputError(f"{study_path(out, n)} exists; choose another --out (nothing "
                             "was overwritten)", "--out")
        _check_out(str(study_path(out, n)), "--out")
    ex = _executor(args.workers, args.scheduler)

    def prog(n: int, p: Any) -> None:
        bar.label = f"N_SPK {n} "
        bar(p)

    try:
        st = run_study(design, counts, out, algorithm=args.algorithm, seed=args.seed,
                       evaluations=args.budget, wall_s=args.wall, executor=ex, pick=args.pick,
                       progress=prog)
    finally:
        bar.end()
        ex.close()
    print("spring-count study (search mesh; the chosen design of each run):")
    print("  N_SPK   K mean (N/mm)   fluctuation (%)   max stress (MPa)   spring mass (g)"
          "   cost        targets   run")
    for r in st.rows:
        if r.result is None:
            print(f"  {r.n_spokes:5d}   no valid start design: {r.error}")
            continue
        mass = "n/a" if r.mass_g is None else f"{r.mass_g:.1f}"
        print(f"  {r.n_spokes:5d}   {r.mean_stiffness_N_per_mm:13.3f}   "
              f"{100 * r.fluctuation:15.4f}   "
              f"{r.max_stress_MPa:16.3f}   {mass:>15s}   {r.cost:<10.4g}  "
              f"{'met' if r.reached else 'not met':8s}  {r.result.path}")
    print(f"best: N_SPK = {st.best.n_spokes} (pick: {st.pick} among counts meeting the "
          "targets; lowest cost if none)")
    print()
    assert st.best.result is not None
    return _finish(st.best.result, args, args.design)


def cmd_runs_show(args: argparse.Namespace) -> int:
    from inwheel.design import save_design
    from inwheel.fileio import write_json
    from inwheel.optimize.history import RunStore
    from inwheel.optimize.runners import load_result

    _check_out(args.plot, "--plot", (".png", ".svg", ".pdf"), "plot file")
    _check_out(args.design_out, "--design-out", (".toml",), "a design file")
    _check_out(args.json, "--json")
    res = load_result(args.run)
    with RunStore.open(args.run, readonly=True) as store:
        sessions = store.sessions()
        evals = list(store.evaluations())
    prob = res.problem
    spec = prob.cost
    print(f"{args.run}: {prob.design.name}, {prob.algorithm} (seed {prob.seed}), objective "
          f"{spec.objective}, K_d {spec.target_stiffness_N_per_mm:g} N/mm, "
          f"S_d {spec.design_stress_MPa:g} MPa, C {spec.C:g}")
    b = prob.budget
    print(f"budget: {b.evaluations or '-'} evaluations, wall {b.wall_s or '-'} s; search mesh "
          f"{prob.design.mesh.elements} elements, {prob.design.load.angles} load angles")
    print("variables: " + ", ".join(f"{v.name} [{v.lower:g}, {v.upper:g}]"
                                    for v in prob.variables)
          + ("; ties: " + ", ".join(f"{t.name} = {t.source}" for t in prob.ties)
             if prob.ties else ""))
    for s in sessions:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(s.started_at))
        dur = "-" if s.wall_s is None else _dur(s.wall_s)
        print(f"  session {s.id}: {when}, {s.runner}, {dur}, "
              f"{s.reason or 'did not end cleanly (killed?)'}")
    print()
    _print_result(res)
    from inwheel.optimize.verify import load_verification

    ver = load_verification(args.run, prob)
    if ver is not None:
        _print_verification(ver)
    if args.design_out and res.chosen.status != "ok":
        return _no_valid_design(res)
    if args.design_out:
        vd = ver.design() if ver is not None else None
        if ver is not None and vd is not None:
            save_design(vd, args.design_out)
            print(f"wrote {args.design_out} (the design of verification round "
                  f"{ver.rounds[-1].round}, {'confirmed' if ver.confirmed else 'NOT confirmed'}"
                  f" by {ver.model})")
        else:
            save_design(res.chosen_design(), args.design_out)
            print(f"wrote {args.design_out}")
    if args.json:
        write_json(args.json, {**_run_json(res), **_verify_json(ver)}, "--json")
        print(f"wrote {args.json}")
    if args.plot:
        from inwheel.optimize.plot import history_figure
        from inwheel.plot import save_figure

        save_figure(history_figure(prob, evals), args.plot)
        print(f"wrote {args.plot}")
    return 0
