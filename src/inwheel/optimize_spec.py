"""The design file's ``[optimize]`` table as a typed, frozen, hashable :class:`OptimizeSpec`
(held on ``Design.optimize``), its reader and its writer. The optimizer turns it into a
problem (:func:`inwheel.optimize.problem.problem_from_design`), which resolves the variable
names against the design; the table itself is documented in ``docs/optimize.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from inwheel import schema
from inwheel.errors import InputError
from inwheel.requirements.spec import (
    Requirements,
    load_requirements,
    requirements_from_dict,
    requirements_to_dict,
)
from inwheel.schema import Field

AlgorithmName = Literal["anneal", "cmaes", "de", "gradient"]
Objective = Literal["thesis", "stress", "mass", "fluctuation"]
OptionValue = bool | int | float | str | tuple[Any, ...]

BUDGET_KEYS = ("evaluations", "wall_s", "target_cost", "stop_when_reached")


@dataclass(frozen=True)
class OptimizeSpec:
    """The ``[optimize]`` table. ``variables``: (name as written, lower, upper), in file order;
    ``ties``: (dependent, source variable); ``budget``: evaluations (None: wall time only);
    ``wall_s`` (s), ``target_cost``, ``stop_when_reached``: the rest of the budget. Fields left
    None take the design's values when the problem is built (``target_stiffness``,
    ``design_stress`` from ``[load]``, ``angles``/``elements`` from the design, ``C`` =
    n_angles·K_d², ``penalty`` by objective). ``options``: (key, value) algorithm options,
    lists as tuples. ``requirements``: the test list held as constraints
    (``docs/optimize.md``, *Requirements as constraints*): ``"design"`` for the design's own
    ``[requirements]`` table, or the list itself (read from the file the key named, or given
    inline as ``[optimize.requirements]``); None: none."""

    variables: tuple[tuple[str, float, float], ...]
    ties: tuple[tuple[str, str], ...] = ()
    algorithm: AlgorithmName = "cmaes"
    seed: int = 1
    budget: int | None = 1500
    wall_s: float | None = None
    target_cost: float | None = None
    stop_when_reached: bool = False
    objective: Objective = "thesis"
    C: float | None = None
    target_stiffness: float | None = None
    design_stress: float | None = None
    angles: int | None = None
    elements: int | None = None
    stiffness_tolerance: float = 0.02
    penalty: float | None = None
    penalty_weight: float = 100.0
    strict_bounds: bool = True
    options: tuple[tuple[str, OptionValue], ...] = ()
    requirements: Requirements | Literal["design"] | None = None

    def __post_init__(self) -> None:
        OPTIMIZE.check(self, "optimize")
        if not self.variables:
            raise InputError("give at least one free variable, e.g. M_V = [30.0, 70.0]",
                             "optimize.variables")
        for name, lo, hi in self.variables:
            key = f"optimize.variables.{name}"
            VARIABLE_BOUND.check_number(lo, key)
            VARIABLE_BOUND.check_number(hi, key)
            if not lo < hi:
                raise InputError(f"lower bound {lo:g} must be below upper bound {hi:g}", key)
        if self.budget is None and self.wall_s is None:
            raise InputError("the budget is empty: give evaluations and/or wall_s",
                             "optimize.budget")


OPTIMIZE = schema.Table(OptimizeSpec, {
    "seed": Field(ge=0, le=2**63 - 1),
    "budget": Field("evaluations", ge=1, le=10**9, what="the evaluation budget"),
    "wall_s": Field("s", gt=0, le=1e9, what="a wall-time budget"),
    "target_cost": Field(),
    "C": Field(ge=0, le=1e30),  # also written stress_weight
    "target_stiffness": Field("N/mm", gt=1e-3, le=1e9),  # 5e-324: an infinite cost
    "design_stress": Field("MPa", gt=1e-3, le=1e6),
    "angles": Field(ge=1, le=1000),
    "elements": Field(ge=2, le=100_000),
    "stiffness_tolerance": Field(gt=0, le=1),
    "penalty": Field(gt=0, le=1e30),
    "penalty_weight": Field(gt=0, le=1e30),
}, skip=("variables", "ties", "options", "requirements"))
VARIABLE_BOUND = Field(ge=-1e6, le=1e6)  # a bound of a design field (mm, degrees, fractions)
STYLE = schema.Style(noun="key", hint="See docs/optimize.md.")
KEYS = (*OPTIMIZE.keys, "stress_weight", "variables", "ties", "options", "requirements")


def _option(v: Any, name: str) -> OptionValue:
    if isinstance(v, bool | int | float | str):
        return schema.coerce(v, float, name) if isinstance(v, float) else v
    if isinstance(v, list | tuple):
        return tuple(_option(x, f"{name}[{i}]") for i, x in enumerate(v))
    raise InputError(f"an algorithm option is a number, a string, true/false or a list, "
                     f"got {v!r}", name)


def read_requirements_key(v: Any, base: str | Path | None) -> Requirements | str | None:
    """``optimize.requirements``: ``"design"``, a requirements file (relative to ``base``,
    the design file's folder), or the list inline (a table)."""
    key = "optimize.requirements"
    if v is None:
        return None
    if isinstance(v, Mapping):
        return requirements_from_dict(v, prefix=key, source="[optimize.requirements]")
    if not isinstance(v, str) or not v.strip():
        raise InputError(f"give \"design\" (the design's [requirements] table) or a "
                         f"requirements file, got {v!r}", key)
    if v == "design":
        return "design"
    p = Path(v)
    if not p.is_absolute() and base is not None:
        p = Path(base) / p
    if not p.is_file():
        raise InputError(f"no requirements file {v!r} (read relative to the design file's "
                         "folder); give a file or \"design\" for the design's own "
                         "[requirements] table", key)
    try:
        return load_requirements(p)
    except InputError as exc:
        raise InputError(f"{v}: {exc}", key) from None


def read_optimize(raw: Any, base: str | Path | None = None) -> OptimizeSpec:
    """The typed ``[optimize]`` table (unknown keys, types, ranges: :class:`InputError`);
    ``base``: the folder a requirements file it names is read from."""
    r = schema.Reader(raw, "optimize", STYLE)
    r.expect(KEYS)
    data = dict(r.data)
    reqs = read_requirements_key(data.pop("requirements", None), base)
    if "C" in data and "stress_weight" in data:
        raise InputError("give C or stress_weight, not both", "optimize.C")
    if "stress_weight" in data:
        data["C"] = data.pop("stress_weight")
    b = data.pop("budget", None)
    kw: dict[str, Any] = {}
    if isinstance(b, Mapping):
        for k in b:
            if k not in BUDGET_KEYS:
                close = schema.suggest(k, BUDGET_KEYS)
                hint = f" Did you mean {' or '.join(close)}?" if close else ""
                raise InputError(f"unknown key {k!r}.{hint} Use {', '.join(BUDGET_KEYS)}.",
                                 "optimize.budget")
        kw["budget"] = OPTIMIZE.by_key["budget"].convert(b.get("evaluations"), "optimize.budget")
        for k in BUDGET_KEYS[1:]:
            if b.get(k) is not None:
                kw[k] = OPTIMIZE.by_key[k].convert(b[k], f"optimize.budget.{k}")
    elif b is not None:
        kw["budget"] = OPTIMIZE.by_key["budget"].convert(b, "optimize.budget")
    top = schema.Reader({k: v for k, v in data.items() if k not in kw}, "optimize", STYLE)
    kw = {**OPTIMIZE.read(top, finish=False), **kw}

    vraw = data.get("variables")
    if not isinstance(vraw, Mapping) or not vraw:
        raise InputError("give at least one free variable, e.g. M_V = [30.0, 70.0]",
                         "optimize.variables")
    variables = []
    for name, bounds in vraw.items():
        key = f"optimize.variables.{name}"
        if not (isinstance(bounds, list | tuple) and len(bounds) == 2):
            raise InputError(f"must be [lower, upper], got {bounds!r}", key)
        lo, hi = (schema.coerce(x, float, key, VARIABLE_BOUND) for x in bounds)
        variables.append((str(name), lo, hi))
    ties = []
    for name, src in schema.Reader(data.get("ties", {}), "optimize.ties", STYLE).items():
        if not isinstance(src, str):
            raise InputError(f"must name a free variable, got {src!r}", f"optimize.ties.{name}")
        ties.append((str(name), src))
    opts = schema.Reader(data.get("options", {}), "optimize.options", STYLE).items()
    options = tuple((str(k), _option(v, f"optimize.options.{k}")) for k, v in opts)
    return OptimizeSpec(variables=tuple(variables), ties=tuple(ties), options=options,
                        requirements=reqs, **kw)  # type: ignore[arg-type]


def _plain(v: Any) -> Any:
    return [_plain(x) for x in v] if isinstance(v, tuple) else v


def optimize_to_dict(o: OptimizeSpec) -> dict[str, Any]:
    """The TOML-shaped ``[optimize]`` table (round-trips through :func:`read_optimize`):
    the values that differ from the defaults, plus algorithm, seed and budget."""
    out: dict[str, Any] = {}
    for e in OPTIMIZE.entries:
        v = getattr(o, e.attr)
        default = OptimizeSpec.__dataclass_fields__[e.attr].default
        if v is not None and (v != default or e.attr in ("algorithm", "seed", "budget")):
            out[e.key] = v
    if o.budget is None:  # a wall-time-only budget is written as a table
        out["budget"] = {k: out.pop(k) for k in BUDGET_KEYS[1:] if k in out}
    out["variables"] = {name: [lo, hi] for name, lo, hi in o.variables}
    if o.ties:
        out["ties"] = dict(o.ties)
    if o.options:
        out["options"] = {k: _plain(v) for k, v in o.options}
    if o.requirements == "design":
        out["requirements"] = "design"
    elif isinstance(o.requirements, Requirements):  # inline: the written file stands alone
        out["requirements"] = requirements_to_dict(o.requirements)
    return out
