"""The optimization problem: which design fields are free (with bounds), which follow others
(ties), what the cost is, which algorithm runs with what budget and seed.

It is read from the design file's ``[optimize]`` table (see ``docs/optimize.md``)::

    [optimize]
    algorithm = "cmaes"          # anneal | cmaes | de | gradient
    seed = 1
    budget = 1500                # evaluations (or a table: evaluations, wall_s, target_cost)
    elements = 50                # beam elements per spring during the search
    C = ...                      # stress weight (default n_angles * K_d**2)

    [optimize.variables]         # thesis names or dotted fields = [lower, upper]
    H_RIM = [2.0, 4.0]
    [optimize.ties]              # dependent = "source"
    H_HUB = "H_RIM"

Every mistake is an :class:`~inwheel.errors.InputError` naming the ``optimize.…`` field.
Algorithms work in the unit box ``u ∈ [0, 1]^n``; :meth:`Problem.design_at` maps a point to a
:class:`~inwheel.design.Design`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from inwheel import schema
from inwheel.design import ALIASES, HEIGHT_STATIONS, Design
from inwheel.errors import GeometryError, InputError
from inwheel.optimize_spec import OPTIMIZE, AlgorithmName, Objective
from inwheel.requirements.spec import LOOP_KINDS, NEEDS, RESULT_KINDS, Requirements

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

ALGORITHMS: tuple[str, ...] = schema.choices(AlgorithmName)
OBJECTIVES: tuple[str, ...] = schema.choices(Objective)

# continuous design fields a variable may name (canonical dotted names)
FREE_FIELDS: tuple[str, ...] = (
    "wheel.hub_radius", "wheel.rim_radius", "wheel.width", "wheel.hub_body_radius",
    "wheel.rim_body_radius",
    "spoke.phi", "spoke.length_fraction", "spoke.offset", "spoke.slope_rim", "spoke.slope_hub",
    "spoke.extra_fraction", "spoke.tangent_scale",
    *(f"spoke.heights.{s}" for s in HEIGHT_STATIONS),
    "joints.pin_radius",
)
_INT_FIELDS = ("wheel.n_spokes", "mesh.elements", "load.angles")


def canonical_field(name: str) -> str | None:
    """The canonical dotted field for a thesis name (any case) or a dotted field; None if the
    name is not a continuous design field."""
    if name.upper() in ALIASES:
        f = ALIASES[name.upper()]
    else:
        f = name
    return f if f in FREE_FIELDS else None


def _field_value(design: Design, f: str) -> float:
    parts = f.split(".")
    if parts[:2] == ["spoke", "heights"]:
        return float(design.spoke.heights.resolved()[HEIGHT_STATIONS.index(parts[2])])
    obj: Any = design
    for p in parts:
        obj = getattr(obj, p)
    if obj is None:  # body radii default to the keypoint radii
        return float(getattr(design.wheel, "hub_body" if "hub" in parts[-1] else "rim_body"))
    return float(obj)


@dataclass(frozen=True)
class Variable:
    """A free design field: ``name`` as written, ``field`` canonical, bounds and the start
    value (the design's own value, clipped into the bounds)."""

    name: str
    field: str
    lower: float
    upper: float
    start: float


@dataclass(frozen=True)
class Tie:
    """``field`` always equals variable ``source`` (or, for two height stations, is tied to it
    in the design, so a written-out design keeps the tie)."""

    name: str
    field: str
    source: str  # a Variable.name


@dataclass(frozen=True)
class Budget:
    """When a run stops: ``evaluations`` (count), ``wall_s`` (seconds, summed over sessions),
    ``target_cost`` (stop once an evaluation costs ≤ this), ``stop_when_reached`` (stop after
    the batch holding the first evaluation that meets the targets)."""

    evaluations: int | None = 1500
    wall_s: float | None = None
    target_cost: float | None = None
    stop_when_reached: bool = False


@dataclass(frozen=True)
class CostSpec:
    """The cost (see :mod:`inwheel.optimize.cost`): the targets K_D
    (``target_stiffness_N_per_mm``) and S_D (``design_stress_MPa``). ``C`` weighs stress
    against stiffness (thesis eq. 3.13; (N/mm)², as the squared stiffness error it is added
    to); ``penalty`` is the cost of an invalid or failed evaluation before the distance factor
    (in the objective's unit); ``penalty_weight`` (ρ) scales constraint violations in the
    constrained forms; ``stiffness_tolerance`` is relative; ``reference_volume_mm3``
    normalizes the "mass" objective.

    The run store keeps these under the field names they had before units were part of the
    names (:data:`COST_SETTINGS_KEYS`, :meth:`settings`), so older stores still resume."""

    objective: Objective
    target_stiffness_N_per_mm: float
    design_stress_MPa: float
    C: float
    stiffness_tolerance: float
    penalty: float
    penalty_weight: float
    reference_volume_mm3: float = 1.0

    def settings(self) -> dict[str, Any]:
        """The cost as stored with a run (keys of :data:`COST_SETTINGS_KEYS`)."""
        return {key: getattr(self, attr) for attr, key in COST_SETTINGS_KEYS.items()}


#: CostSpec field -> key in a run store's settings (the stored keys never change)
COST_SETTINGS_KEYS: dict[str, str] = {
    "objective": "objective",
    "target_stiffness_N_per_mm": "target_stiffness",
    "design_stress_MPa": "design_stress",
    "C": "C",
    "stiffness_tolerance": "stiffness_tolerance",
    "penalty": "penalty",
    "penalty_weight": "penalty_weight",
    "reference_volume_mm3": "reference_volume",
}


@dataclass(frozen=True)
class Problem:
    """A complete optimization problem. ``design``: the base design as evaluated during the
    search (``elements``/``angles`` overrides applied); ``final_design``: the base design at
    its own mesh, used to verify the best point. ``start``: the start point in the unit box.
    ``requirements``: the test list of ``optimize.requirements`` (None: none); its kinds of
    :data:`~inwheel.requirements.spec.LOOP_KINDS` are constraints of every evaluation
    (:func:`inwheel.optimize.cost.requirement_margins`), the others are checked on the result."""

    design: Design
    final_design: Design
    variables: tuple[Variable, ...]
    ties: tuple[Tie, ...]
    cost: CostSpec
    algorithm: str
    options: Mapping[str, Any]
    budget: Budget
    seed: int
    start: tuple[float, ...] = field(default=())
    requirements: Requirements | None = None

    @property
    def constraints(self) -> Requirements | None:
        """The requirements held in the loop (the list's beam-model kinds), or None."""
        if self.requirements is None:
            return None
        items = self.requirements.constraint_items()
        return replace(self.requirements, items=items) if items else None

    @property
    def n(self) -> int:
        return len(self.variables)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def lower(self) -> FloatArray:
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self) -> FloatArray:
        return np.array([v.upper for v in self.variables])

    def to_real(self, u: FloatArray) -> FloatArray:
        """Unit-box point(s) → design values."""
        lo, hi = self.lower, self.upper
        return lo + np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * (hi - lo)

    def to_unit(self, x: FloatArray) -> FloatArray:
        lo, hi = self.lower, self.upper
        return (np.asarray(x, dtype=float) - lo) / (hi - lo)

    def changes(self, x: FloatArray) -> dict[str, Any]:
        """The dotted-field changes for design values ``x`` (ties included)."""
        ch: dict[str, Any] = {v.field: float(xi) for v, xi in zip(self.variables, x,
                                                                    strict=True)}
        by_name = {v.name: v for v in self.variables}
        for t in self.ties:
            src = by_name[t.source]
            if t.field.startswith("spoke.heights.") and src.field.startswith("spoke.heights."):
                ch[t.field] = src.field.rsplit(".", 1)[1]   # a design tie: hub = "rim"
            else:
                ch[t.field] = ch[src.field]
        return ch

    def design_at(self, u: FloatArray, final: bool = False) -> Design:
        """The design at unit-box point ``u`` (search mesh, or the design's own if ``final``)."""
        base = self.final_design if final else self.design
        return base.with_changes(**self.changes(self.to_real(u)))

    def describe(self, u: FloatArray) -> dict[str, float]:
        """{variable name: design value} at ``u``."""
        return {v.name: float(x) for v, x in zip(self.variables, self.to_real(u), strict=True)}


# ------------------------------------------------------------------------------------------
def _unknown_variable(name: str, key: str) -> InputError:
    if ALIASES.get(name.upper(), name) in _INT_FIELDS or name in _INT_FIELDS:
        return InputError(f"{name} is a whole number and cannot be a continuous variable "
                          "(a spring-count study varies it: inwheel.optimize.study.run_study, "
                          "on the command line --n-spokes)", key)
    known = list(FREE_FIELDS) + [a for a, f in ALIASES.items() if f in FREE_FIELDS]
    close = schema.suggest(name, known)
    hint = f" Did you mean {' or '.join(close)}?" if close else ""
    return InputError(f"unknown design variable {name!r}.{hint} Free fields are the thesis "
                      f"names ({', '.join(a for a, f in ALIASES.items() if f in FREE_FIELDS)}) "
                      "or their dotted names", key)


def with_budget(problem: Problem, evaluations: int | None = None,
                wall_s: float | None = None) -> Problem:
    """A copy with a new budget (``evaluations``, ``wall_s``: None keeps the problem's); the
    values are checked like the file's ``optimize.budget`` and ``optimize.wall_s``."""
    b = problem.budget
    if evaluations is not None:
        b = replace(b, evaluations=OPTIMIZE.by_attr["budget"].convert(evaluations,
                                                                      "optimize.budget"))
    if wall_s is not None:
        b = replace(b, wall_s=OPTIMIZE.by_attr["wall_s"].convert(wall_s, "optimize.wall_s"))
    return replace(problem, budget=b)


def spring_volume(design: Design) -> float:
    """Volume of all springs (mm³): N · B · ∫ H ds along the whole centerline (the geometry
    must be valid)."""
    from inwheel.geometry import build_wheel

    return springs_volume(build_wheel(design, check=False).spoke, design.wheel.n_spokes)


def springs_volume(spoke: Any, n_spokes: int) -> float:
    """N · B · ∫ H ds (mm³), trapezoid rule on 401 points along the whole centerline."""
    s = np.linspace(0.0, spoke.length, 401)
    return float(n_spokes * spoke.width * np.trapezoid(spoke.height_at(s), s))


def problem_from_design(design: Design, *, algorithm: str | None = None,
                        seed: int | None = None, check_bounds: bool = True) -> Problem:
    """The problem of ``design.optimize`` (an :class:`~inwheel.optimize_spec.OptimizeSpec`,
    already typed and range-checked): resolves the variables and ties against the design and
    fills the defaults that depend on it. ``algorithm``/``seed`` override the file.
    ``check_bounds`` also checks the bounds against the geometry (see :func:`check_bounds`)."""
    spec = design.optimize
    if spec is None:
        raise InputError("the design file has no [optimize] table; see docs/optimize.md",
                         "optimize")
    algo: str = spec.algorithm if algorithm is None else \
        OPTIMIZE.by_attr["algorithm"].convert(algorithm, "optimize.algorithm")
    seed_i: int = spec.seed if seed is None else \
        OPTIMIZE.by_attr["seed"].convert(seed, "optimize.seed")
    budget = Budget(spec.budget, spec.wall_s, spec.target_cost, spec.stop_when_reached)

    # search overrides
    search = design
    if spec.angles is not None:
        search = search.with_load(angles=spec.angles)
    if spec.elements is not None:
        search = search.with_mesh(elements=spec.elements)
    final = design if spec.angles is None else design.with_load(angles=spec.angles)

    # cost
    obj = spec.objective
    kd = spec.target_stiffness if spec.target_stiffness is not None else \
        design.load.target_stiffness
    if kd is None:
        raise InputError("required: the target stiffness K_D (here or in [load])",
                         "optimize.target_stiffness")
    sd_f = spec.design_stress if spec.design_stress is not None else design.load.design_stress
    if sd_f is None:
        raise InputError("required: the design stress S_D (here or in [load])",
                         "optimize.design_stress")
    n_ang = search.load.angles
    C = n_ang * kd**2 if spec.C is None else spec.C
    pen_default = 100.0 * n_ang * kd**2 if obj == "thesis" else 1.0e4
    penalty = pen_default if spec.penalty is None else spec.penalty

    # variables
    variables: list[Variable] = []
    seen: dict[str, str] = {}
    ties_in_design = dict(design.spoke.heights.ties)
    for name, lo, hi in spec.variables:
        key = f"optimize.variables.{name}"
        f = canonical_field(name)
        if f is None:
            raise _unknown_variable(name, key)
        if f in seen:
            raise InputError(f"names the same field ({f}) as {seen[f]}", key)
        seen[f] = str(name)
        if f.startswith("spoke.heights.") and f.rsplit(".", 1)[1] in ties_in_design:
            st = f.rsplit(".", 1)[1]
            raise InputError(
                f"{f} is tied to {ties_in_design[st]} in the design ([spoke.heights] "
                f"{st} = \"{ties_in_design[st]}\"); free {ties_in_design[st]} instead "
                f"(it carries {st} along) or remove the tie", key)
        cur = _field_value(design, f)
        start = min(max(cur, lo), hi)
        if start != cur:
            log.info("%s: the design's value %g is outside [%g, %g]; starting at %g",
                     name, cur, lo, hi, start)
        variables.append(Variable(name, f, lo, hi, start))

    # ties
    ties: list[Tie] = []
    by_name = {v.name.upper(): v for v in variables}
    by_field = {v.field: v for v in variables}
    for name, src in spec.ties:
        key = f"optimize.ties.{name}"
        f = canonical_field(name)
        if f is None:
            raise _unknown_variable(name, key)
        if f in by_field:
            raise InputError(f"{name} is a free variable and cannot also be tied", key)
        sv = by_name.get(src.upper())
        if sv is None:
            sf = canonical_field(src)
            sv = by_field.get(sf) if sf is not None else None
        if sv is None:
            raise InputError(f"{src!r} is not one of the free variables "
                             f"({', '.join(v.name for v in variables)})", key)
        if any(t.field == f for t in ties) or f in seen:
            raise InputError(f"{name} is given twice", key)
        ties.append(Tie(name, f, sv.name))

    reqs = _requirements(design, algo)

    if obj == "mass":
        ref = spring_volume(design)
    else:
        ref = 1.0
    cost = CostSpec(obj, kd, sd_f, C, spec.stiffness_tolerance, penalty, spec.penalty_weight,
                    ref)
    prob = Problem(search, final, tuple(variables), tuple(ties), cost, algo, dict(spec.options),
                   budget, seed_i, requirements=reqs)
    prob = replace(prob, start=tuple(float(u) for u in prob.to_unit(
        np.array([v.start for v in variables]))))
    if check_bounds:
        check_problem_bounds(prob, strict=spec.strict_bounds)
    return prob


def _requirements(design: Design, algorithm: str) -> Requirements | None:
    """The test list of ``optimize.requirements`` resolved against the design, with the data
    each constraint needs checked once here (the material and the load are not variables):
    a constraint that could never be computed is an error, never a silent pass."""
    from inwheel.requirements.fatigue import missing_fatigue_data

    assert design.optimize is not None
    key = "optimize.requirements"
    raw = design.optimize.requirements
    if raw is None:
        if design.requirements is not None:
            log.info("the design's [requirements] table is not held by the optimizer; "
                     "add requirements = \"design\" to [optimize] to hold it")
        return None
    if raw == "design":
        if design.requirements is None:
            raise InputError("\"design\" names the design's [requirements] table, and the "
                             "design has none: add one or name a requirements file", key)
        reqs = design.requirements
    else:
        assert isinstance(raw, Requirements)
        reqs = raw
    if algorithm == "gradient":
        raise InputError("the gradient algorithm does not hold requirements as constraints "
                         "(no derivatives of their margins); use algorithm = \"cmaes\" "
                         "(or anneal, de), or remove optimize.requirements",
                         "optimize.algorithm")
    mat = design.material
    nominal_force = design.load.type == "force"
    has_stiffness = any(r.kind == "stiffness" for r in reqs.items)
    for r in reqs.items:
        where = f"{key} ({r.name})"
        why = ""
        if r.kind in ("cyclic", "rolling_fatigue") and missing_fatigue_data(mat):
            why = f"needs {', '.join(missing_fatigue_data(mat))} of {mat.name}"
        elif r.kind == "stopper" or (r.kind == "impact" and r.stopper_takes_rest):
            if mat.yield_strength is None:
                why = f"needs material.yield_strength of {mat.name}"
        elif r.kind in ("stiffness", "travel", "rolling_fatigue") and r.load is None and \
                not nominal_force:
            why = "needs its load (N): the design's load is a displacement"
        elif r.kind == "temperature":
            if not has_stiffness:
                why = "needs a stiffness requirement to hold over the temperatures"
            elif not any(p.stiffness_factor is not None for p in mat.derating):
                why = f"needs E(T) of {mat.name} (no derating data in the material library)"
            else:
                for t in r.temperatures or ():
                    try:
                        mat.at_temperature(t)
                    except InputError:
                        why = f"needs E(T) of {mat.name} at {t:g} °C (outside its data)"
                        break
        if why:
            raise InputError(f"the {r.kind} requirement cannot be a constraint: it {why}; "
                             "give the data or remove it from the list", where)
    held = [r.name for r in reqs.items if r.kind in LOOP_KINDS]
    later = [r.name for r in reqs.items if r.kind in RESULT_KINDS]
    never = [r.name for r in reqs.items if r.kind in NEEDS]
    log.info("requirements held as constraints: %s; checked on the result only: %s; not "
             "computed: %s", ", ".join(held) or "none", ", ".join(later) or "none",
             ", ".join(never) or "none")
    return reqs


def _reason(exc: Exception) -> str:
    return str(exc).split("; ")[0]


def check_problem_bounds(problem: Problem, *, strict: bool = True) -> list[str]:
    """Check the box against what the design and the geometry allow.

    Each bound is tried with the other variables at the start point (2n + 1 geometry builds):
    a value the design's fields reject (a height ≤ 0, L_R ≥ 1, ...) is always an error; a
    bound whose geometry is invalid (the spring leaves the annulus, outlines touch, ...) is an
    error naming the largest (smallest) valid value found by bisection when ``strict``, else a
    warning (the search then treats such points with the penalty). The start point itself must
    be valid. Returns the warnings."""
    from inwheel.solvers import get_solver

    solver = get_solver("beam")

    def build(u: FloatArray) -> None:
        solver.prepare(problem.design_at(u))

    u0 = np.array(problem.start)
    try:
        build(u0)
    except GeometryError as exc:
        raise InputError(f"the start design (the design file's values clipped into the "
                         f"bounds) is invalid: {exc}", "optimize.variables") from None
    warnings: list[str] = []
    for i, v in enumerate(problem.variables):
        key = f"optimize.variables.{v.name}"
        for side, ub in (("lower", 0.0), ("upper", 1.0)):
            u = u0.copy()
            u[i] = ub
            bound = v.lower if side == "lower" else v.upper
            try:
                build(u)
            except GeometryError as exc:
                # bisection between the start (valid) and the bound (invalid)
                good, bad = float(u0[i]), ub
                for _ in range(12):
                    mid = 0.5 * (good + bad)
                    u[i] = mid
                    try:
                        build(u)
                        good = mid
                    except InputError:
                        bad = mid
                lim = v.lower + good * (v.upper - v.lower)
                msg = (f"{side} bound {bound:g} gives an invalid wheel with the other "
                       f"variables at the start design ({_reason(exc)}); the geometry allows "
                       f"about {lim:.4g}")
                if strict:
                    raise InputError(msg + " (or set strict_bounds = false to let the "
                                     "search penalize invalid designs)", key) from None
                log.warning("%s: %s", key, msg)
                warnings.append(f"{key}: {msg}")
            except InputError as exc:
                raise InputError(f"{side} bound {bound:g} is not a valid value: {exc}",
                                 key) from None
    return warnings
