"""Shared machinery of the property tests: strategies drawn from the schema tables
(:mod:`inwheel.schema`), corruptions of a file field by field, the allowed outcomes and
their counts, and the helpers every test file shares (example counts, ``@example`` documents,
the CLI in-process). The ``work`` folder fixture is in ``conftest.py``.

The strategies iterate over a format's declared :class:`~inwheel.schema.Table` entries
(type, unit, range, choices), so a field added to a table is generated, and broken, without a
change here. ``LIMITS`` narrows a few ranges only to keep the default suite fast (mesh size,
load angles, load steps); the nightly profile uses the same limits.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import types
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin

import numpy as np
import tomli_w
from hypothesis import settings
from hypothesis import strategies as st

from inwheel import schema
from inwheel.errors import ConvergenceError, GeometryError, InputError

# ------------------------------------------------------------------------------------------
# outcomes and their counts
OUTCOMES: Counter[tuple[str, str]] = Counter()
CATEGORIES = ("result", "InputError", "GeometryError", "ConvergenceError")


def category(exc: BaseException | None) -> str:
    """The outcome category of an exception (None: a result)."""
    if exc is None:
        return "result"
    if isinstance(exc, GeometryError):
        return "GeometryError"
    if isinstance(exc, InputError):
        return "InputError"
    if isinstance(exc, ConvergenceError):
        return "ConvergenceError"
    raise AssertionError(f"not an allowed outcome: {type(exc).__name__}: {exc}") from exc


def record(fmt: str, exc: BaseException | None) -> str:
    """Count one generated input of format ``fmt`` by its outcome; returns the category.
    Anything but a result, an InputError (GeometryError) or a ConvergenceError fails."""
    cat = category(exc)
    OUTCOMES[(fmt, cat)] += 1
    return cat


def outcome(fmt: str, fn: Callable[[], Any], must_reject: bool = False
            ) -> tuple[str, BaseException | None]:
    """Run ``fn`` (the library on one generated input of format ``fmt``) and count its outcome:
    (category, the exception or None). Only InputError (GeometryError) and ConvergenceError are
    caught, and must be one line; any other exception, a traceback, fails the test with it.
    ``must_reject``: the input is broken so that the reader must refuse it (an InputError)."""
    exc: BaseException | None = None
    try:
        fn()
    except (InputError, ConvergenceError) as e:
        exc = e
        _one_line(str(e))
    cat = record(fmt, exc)
    if must_reject:
        assert isinstance(exc, InputError), f"accepted a broken input ({fmt}): got {cat}"
    return cat, exc


def _one_line(msg: str) -> None:
    assert msg.strip(), "an error without a message"
    assert "\n" not in msg.strip(), f"an error message of several lines: {msg!r}"
    assert "Traceback" not in msg, msg


def scaled(factor: float, least: int = 3) -> int:
    """The example count of one test: the profile's ``max_examples`` × ``factor`` (at least
    ``least``): the default profile's budget is spread by each test's cost per example."""
    return max(least, int(settings.default.max_examples * factor))


def with_fields(base: Mapping[str, Any], **changes: Any) -> dict[str, Any]:
    """A copy of a document with dotted fields set (``spoke__heights__rim`` sets
    ``spoke.heights.rim``): how the minimal failing examples are written as ``@example``."""
    doc = copy.deepcopy(dict(base))
    for k, v in changes.items():
        set_path(doc, k.replace("__", "."), v)
    return doc


# ------------------------------------------------------------------------------------------
# the CLI in-process
@dataclass(frozen=True)
class CliRun:
    code: int
    out: str
    err: str


def cli(argv: Sequence[str]) -> CliRun:
    """``inwheel.cli.main(argv)`` with stdout/stderr captured. Exit 0: no traceback on
    stderr; exit 1 or 2: exactly one stderr line ``inwheel: error: ...``."""
    import logging

    from inwheel.cli import main

    logging.getLogger().addHandler(logging.NullHandler())  # basicConfig: no new handler
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    r = CliRun(code, out.getvalue(), err.getvalue())
    assert "Traceback" not in r.err and "Traceback" not in r.out, r.err
    if code != 0:
        assert code in (1, 2), f"exit {code}: {r.err!r}"
        lines = r.err.strip().splitlines()
        assert len(lines) == 1, f"exit {code} with {len(lines)} stderr lines: {r.err!r}"
        assert lines[0].startswith("inwheel: error: "), lines[0]
    return r


def exit_code(cat: str) -> int:
    """The exit code the CLI gives for a library outcome category."""
    return {"result": 0, "InputError": 2, "GeometryError": 2, "ConvergenceError": 1}[cat]


# ------------------------------------------------------------------------------------------
# results: every number finite
def all_finite(obj: Any, where: str = "result") -> None:
    """Every number in a nested JSON-like structure (dicts, lists, arrays) is finite."""
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            all_finite(v, f"{where}.{k}")
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            all_finite(v, f"{where}[{i}]")
    elif isinstance(obj, np.ndarray):
        assert np.all(np.isfinite(obj)), f"{where}: non-finite values {obj}"
    elif isinstance(obj, float | np.floating):
        assert math.isfinite(obj), f"{where} = {obj}"


# ------------------------------------------------------------------------------------------
# strategies from the schema
#: ranges narrowed for speed only (dotted field → (low, high), inclusive)
LIMITS: dict[str, tuple[float, float]] = {
    "mesh.elements": (2, 30), "load.angles": (1, 2), "solver.steps": (1, 8),
    "solver.max_iterations": (1, 40), "optimize.elements": (2, 30), "optimize.angles": (1, 2),
    "wheel.n_spokes": (1, 40),
}
UNBOUNDED = 1e6  # the draw range of a number field that declares no bound


def _bounds(spec: schema.Field, name: str) -> tuple[float, float, bool, bool]:
    lo = -UNBOUNDED if spec.lower is None else spec.lower
    hi = UNBOUNDED if spec.upper is None else spec.upper
    ex_lo, ex_hi = spec.gt is not None, spec.lt is not None
    if name in LIMITS:
        lo, hi = max(lo, LIMITS[name][0]), min(hi, LIMITS[name][1])
        ex_lo = ex_lo and lo == spec.lower
        ex_hi = ex_hi and hi == spec.upper
    return lo, hi, ex_lo, ex_hi


def number(spec: schema.Field, name: str, near: float | None = None) -> st.SearchStrategy[float]:
    """A finite float in the field's range (file units): anywhere, at the edges, or (with
    ``near``) within a factor of two of a working value."""
    lo, hi, ex_lo, ex_hi = _bounds(spec, name)
    anywhere = st.floats(lo, hi, exclude_min=ex_lo, exclude_max=ex_hi, allow_nan=False,
                         allow_infinity=False)
    edges = [x for x in (math.nextafter(lo, math.inf) if ex_lo else lo,
                         math.nextafter(hi, -math.inf) if ex_hi else hi)
             if lo <= x <= hi]
    options: list[st.SearchStrategy[float]] = [anywhere, st.sampled_from(edges)]
    if near is not None and near != 0 and math.isfinite(near):
        a, b = sorted((near * 0.5, near * 2.0))
        a, b = max(a, lo), min(b, hi)
        if a < b:
            options += [st.floats(a, b, exclude_min=ex_lo and a == lo,
                                  exclude_max=ex_hi and b == hi, allow_nan=False)] * 3
    return st.one_of(options)


def whole(spec: schema.Field, name: str, near: int | None = None) -> st.SearchStrategy[int]:
    lo, hi = spec.whole_range()
    if name in LIMITS:
        lo, hi = max(lo, int(LIMITS[name][0])), min(hi, int(LIMITS[name][1]))
    options = [st.integers(lo, hi), st.sampled_from([lo, hi])]
    if near is not None and lo <= near <= hi:
        options.append(st.integers(max(lo, near // 2), min(hi, 2 * near + 1)))
    return st.one_of(options)


def value_of_type(typ: Any, spec: schema.Field, name: str, near: Any = None,
                  text: st.SearchStrategy[str] | None = None) -> st.SearchStrategy[Any]:
    """A valid file value of a schema type (see :func:`inwheel.schema.converter`)."""
    origin = get_origin(typ)
    if origin in (Union, types.UnionType):
        rest = [a for a in get_args(typ) if a is not type(None)]
        return st.one_of([value_of_type(a, spec, name, near, text) for a in rest])
    if origin is Literal:
        ch = [str(a) for a in get_args(typ)]
        opts = [st.sampled_from(ch), st.sampled_from(ch).map(str.upper)]
        if spec.codes:
            opts.append(st.sampled_from([c for c, _ in spec.codes]))
        return st.one_of(opts)
    if origin is tuple:
        args = get_args(typ)
        if len(args) == 2 and args[1] is Ellipsis:
            return st.lists(value_of_type(args[0], spec, name, None, text), max_size=3)
        return st.tuples(*(value_of_type(a, spec, name, None, text) for a in args)).map(list)
    if typ is bool:
        return st.booleans()
    if typ is int:
        return whole(spec, name, near if isinstance(near, int) else None)
    if typ is float:
        return number(spec, name, near if isinstance(near, int | float) else None)
    if typ is str:
        return text if text is not None else st.text(max_size=20)
    if isinstance(typ, type) and issubclass(typ, Enum):
        return st.sampled_from([m.value for m in typ])
    raise TypeError(f"no strategy for {typ!r} ({name})")


@dataclass(frozen=True)
class FieldRef:
    """One declared field of a file format: its table (dotted prefix), key and entry."""

    prefix: str
    key: str
    entry: schema.Entry

    @property
    def name(self) -> str:
        return f"{self.prefix}.{self.key}" if self.prefix else self.key


def fields_of(tables: Mapping[str, schema.Table]) -> list[FieldRef]:
    """Every declared field of the tables, in declaration order."""
    return [FieldRef(p, e.key, e) for p, t in tables.items() for e in t.entries]


def field_value(f: FieldRef, near: Any = None,
                text: Mapping[str, st.SearchStrategy[str]] | None = None
                ) -> st.SearchStrategy[Any]:
    """A valid value of one declared field."""
    return value_of_type(f.entry.typ, f.entry.spec, f.name, near,
                         (text or {}).get(f.name))


# ------------------------------------------------------------------------------------------
# nested dicts
def get_path(d: Mapping[str, Any], path: str) -> Any:
    node: Any = d
    for part in path.split(".") if path else []:
        node = node.get(part) if isinstance(node, Mapping) else None
    return node


def set_path(d: dict[str, Any], path: str, value: Any) -> None:
    *head, last = path.split(".")
    node = d
    for part in head:
        node = node.setdefault(part, {})
    node[last] = value


def del_path(d: dict[str, Any], path: str) -> None:
    *head, last = path.split(".")
    node: Any = d
    for part in head:
        node = node.get(part, {})
    if isinstance(node, dict):
        node.pop(last, None)


def leaves(d: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Dotted paths of the leaves of nested tables (arrays of tables are leaves)."""
    return list(schema.flatten(d, prefix))


def dumps(d: Mapping[str, Any]) -> str:
    return tomli_w.dumps(d)


# ------------------------------------------------------------------------------------------
# corruptions
#: kind of corruption → must the reader reject it (an InputError)?
MUST_REJECT = {"type": True, "nan": True, "inf": True, "past_bound": True, "unknown": True,
               "sign": False, "huge": False, "tiny": False, "missing": False}


def wrong_type(f: FieldRef | None, current: Any) -> st.SearchStrategy[Any]:
    """A value of the wrong type for a field (None: any declared field kind unknown)."""
    kind = f.entry.kind if f is not None else "other"
    typ = f.entry.typ if f is not None else None
    options: list[Any] = [{"x": 1.0}, [[1.0, "a"]], "12 mm", True]
    if kind == "choice":
        codes = {c for c, _ in f.entry.spec.codes} if f is not None else set()
        options = [7, 1.5, "no-such-choice", [str(current)], {"x": 1}]
        options += [c + 100 for c in codes]
    elif typ is bool:
        options = ["true", 1, 0.0, [True]]
    elif typ is str:
        options = [1, 2.5, ["a"], {"x": "y"}, True]
    elif kind == "int":
        options += [2.5, "3"]
    return st.sampled_from(options)


def past_bound(spec: schema.Field, kind: str) -> list[float]:
    """Values just outside the declared range (none for an unbounded side)."""
    out: list[float] = []
    if kind == "int":
        lo, hi = spec.whole_range()
        return [lo - 1, hi + 1]
    if spec.lower is not None:
        out.append(spec.lower if spec.gt is not None else math.nextafter(spec.lower, -math.inf))
    if spec.upper is not None:
        out.append(spec.upper if spec.lt is not None else math.nextafter(spec.upper, math.inf))
    return out


def bad_text(text: str) -> st.SearchStrategy[bytes]:
    """A design text made malformed: cut short, a stray character, binary bytes, a BOM-less
    UTF-16 encoding, or a table header/array nested deep."""
    raw = text.encode("utf-8")
    n = len(raw)
    cut = st.integers(1, max(1, n - 1)).map(lambda i: raw[:i])
    stray = st.tuples(st.integers(0, n), st.sampled_from(
        [b"=", b"[", b"]]", b"\"", b"= =", b"{", b"\n[wheel]\n", b"\nx = 1\nx = 2\n", b"\\u",
         b"1e", b"0x", b"'''"])).map(lambda t: raw[:t[0]] + t[1] + raw[t[0]:])
    binary = st.binary(min_size=1, max_size=64)
    injected = st.tuples(st.integers(0, n), st.binary(min_size=1, max_size=8)).map(
        lambda t: raw[:t[0]] + t[1] + raw[t[0]:])
    utf16 = st.just(text.encode("utf-16-le"))
    depth = st.one_of(st.integers(2, 5000), st.sampled_from([600, 1500, 5000]))
    deep = st.one_of(
        depth.map(lambda k: raw + b"\nzz = " + b"[" * k + b"]" * k + b"\n"),
        depth.map(lambda k: raw + b"\nzz = " + b"{a = " * k + b"1" + b"}" * k + b"\n"),
        depth.map(lambda k: raw + b"\n[" + b".".join([b"t"] * k) + b"]\n"),
        depth.map(lambda k: b"[" + b".".join([b"wheel"] * k) + b"]\nx = 1\n" + raw))
    return st.one_of(cut, stray, binary, injected, utf16, deep, deep)


def deep(text: str, depth: int) -> list[bytes]:
    """The text with an array, an inline table and a table header nested ``depth`` deep
    (a RecursionError of the TOML parser or the schema before they were caught)."""
    raw = text.encode("utf-8")
    return [raw + b"\nzz = " + b"[" * depth + b"]" * depth + b"\n",
            raw + b"\nzz = " + b"{a = " * depth + b"1" + b"}" * depth + b"\n",
            raw + b"\n[" + b".".join([b"t"] * depth) + b"]\n"]


def write(path: Path, content: str | bytes) -> Path:
    if isinstance(content, str):
        path.write_text(content, "utf-8")
    else:
        path.write_bytes(content)
    return path
