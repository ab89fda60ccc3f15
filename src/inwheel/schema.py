"""One schema for every file format: typed fields with units, physical ranges and aliases,
read with dotted names in every error and a "did you mean" for every unknown key.

Every reader of a TOML file (the design file, its ``[optimize]`` table, the Castigliano
spring file, the mechanism file) goes through this module; none has its own number checks.

Declaring a table
-----------------
A table is a frozen dataclass plus a :class:`Table` that adds, per field, what the type
cannot say (:class:`Field`): the unit, the physical range (``gt``/``ge``/``lt``/``le``), thesis
aliases, the key in the file when it differs from the field name (``key="rest_angle_deg"``,
with ``scale`` from file units to the stored ones) and numeric codes of a choice::

    KneeBend = Literal["positive", "negative"]

    @dataclass(frozen=True)
    class Knee:
        stiffness: float = 20.0          # N·m/rad
        bend: KneeBend = "positive"

    KNEE = Table(Knee, {"stiffness": Field("N·m/rad", ge=0, le=1e6,
                                           key="stiffness_Nm_per_rad")})

    r = Reader(data.get("knee", {}), "knee")   # dotted prefix of every error
    knee = Knee(**KNEE.read(r))                 # unknown keys, types, ranges: InputError
    KNEE.check(knee, "knee")                    # the ranges of a typed value (__post_init__)

The types come from the dataclass annotations: ``float`` (a finite number), ``int`` (a whole
number; every whole-number field has a range, ``[0, 10**9]`` when it declares none, so NaN,
inf or 1e30 get "must be a whole number between A and B"), ``bool``, ``str``,
``Literal[...]`` (the choices are the Literal's own, matched case-insensitively; never a
second list), ``Enum`` subclasses (by value), ``X | None``, ``tuple[X, Y]`` and
``tuple[X, ...]`` (lists in the file; a Field's range applies to every number inside). A
dataclass field without an entry in the Table is read with its type alone; ``only=True``
reads just the fields listed (a file table that fills part of a bigger dataclass).

Tables whose shape is not one dataclass are read key by key with :class:`Reader`, which
records the keys it used (``finish()`` rejects the rest with a suggestion) and converts with
:func:`coerce` (``r.get("stations", int, 41, Field(ge=2, le=100_000))``).
"""

from __future__ import annotations

import difflib
import math
import numbers
import tomllib
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from dataclasses import MISSING, dataclass, fields
from enum import Enum
from typing import Any, Literal, Union, get_args, get_origin

from inwheel.errors import InputError

WHOLE_MAX = 10**9  # upper bound of a whole-number field that declares none

Converter = Callable[[Any, str], Any]


@dataclass(frozen=True)
class Field:
    """What a field's type cannot say. ``unit``: written after numbers in messages (and
    documentation). ``gt``/``ge``/``lt``/``le``: the valid range, in file units. ``aliases``:
    other names accepted for the key (thesis names; case-insensitive). ``key``: the key in the
    file when it differs from the attribute; ``scale``: file value × scale = stored value.
    ``codes``: numeric codes accepted for a choice (thesis files write 0/1). ``what``: the
    subject of a message ("a section height must be > 0 mm"); ``note``: appended to range
    messages ("360 = relaxed end")."""

    unit: str = ""
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    aliases: tuple[str, ...] = ()
    key: str | None = None
    scale: float = 1.0
    codes: tuple[tuple[int, str], ...] = ()
    what: str = ""
    note: str = ""

    @property
    def lower(self) -> float | None:
        return self.gt if self.gt is not None else self.ge

    @property
    def upper(self) -> float | None:
        return self.lt if self.lt is not None else self.le

    def _u(self) -> str:
        return f" {self.unit}" if self.unit else ""

    def range_text(self) -> str:
        """The valid range in words: "> 0 mm", "[1, 1000]", "(0, 0.5)", "(-360, 360] degrees";
        "" when unbounded."""
        lo, hi = self.lower, self.upper
        if lo is not None and hi is not None:
            s = (f"{'(' if self.gt is not None else '['}{_g(lo)}, {_g(hi)}"
                 f"{')' if self.lt is not None else ']'}")
        elif lo is not None:
            s = f"{'>' if self.gt is not None else '>='} {_g(lo)}"
        elif hi is not None:
            s = f"{'<' if self.lt is not None else '<='} {_g(hi)}"
        else:
            return ""
        return s + self._u()

    def whole_range(self) -> tuple[int, int]:
        """The range of a whole-number field (inclusive)."""
        lo = 0 if self.lower is None else (
            math.floor(self.gt) + 1 if self.gt is not None else math.ceil(self.lower))
        hi = WHOLE_MAX if self.upper is None else (
            math.ceil(self.lt) - 1 if self.lt is not None else math.floor(self.upper))
        return lo, hi

    def _subject(self) -> str:
        return f"{self.what} " if self.what else ""

    def _tail(self) -> str:
        return f" ({self.note})" if self.note else ""

    def check_number(self, v: float, name: str) -> None:
        """Raise unless ``v`` (in file units) is finite and within the range."""
        if not math.isfinite(v):
            raise InputError(f"{self._subject()}must be a finite number"
                             f"{self._in_range()}, got {v!r}", name)
        bad_lo = (self.gt is not None and not v > self.gt) or \
            (self.ge is not None and not v >= self.ge)
        bad_hi = (self.lt is not None and not v < self.lt) or \
            (self.le is not None and not v <= self.le)
        if bad_lo or bad_hi:
            lo, hi = self.lower, self.upper
            side = (f"{'>' if self.gt is not None else '>='} {_g(lo or 0.0)}" if bad_lo else
                    f"{'<' if self.lt is not None else '<='} {_g(hi or 0.0)}")
            notes = [f"valid: {self.range_text()}"] if lo is not None and hi is not None else []
            notes += [self.note] if self.note else []
            full = f" ({'; '.join(notes)})" if notes else ""
            raise InputError(f"{self._subject()}must be {side}{self._u()}{full}, got {v!r}", name)

    def _in_range(self) -> str:
        r = self.range_text()
        return "" if not r else f" in {r}" if r[0] in "([" else f" {r}"

    def fast_check(self, kind: str) -> Callable[[Any], bool]:
        """A quick test that a plain float/int (``kind`` "float"/"int") is valid; False sends
        the value to the full check for the message."""
        if kind == "int":
            lo_i, hi_i = self.whole_range()
            return lambda v: type(v) is int and lo_i <= v <= hi_i
        lo = -math.inf if self.lower is None else self.lower
        hi = math.inf if self.upper is None else self.upper
        s = self.scale
        lo_open = self.gt is not None or self.lower is None
        hi_open = self.lt is not None or self.upper is None
        if s != 1.0:
            lo, hi = lo * s, hi * s
            if s < 0:
                lo, hi, lo_open, hi_open = hi, lo, hi_open, lo_open
        plain = (float, int)
        if lo_open and hi_open:
            return lambda v: type(v) in plain and lo < v < hi
        if lo_open:
            return lambda v: type(v) in plain and lo < v <= hi
        if hi_open:
            return lambda v: type(v) in plain and lo <= v < hi
        return lambda v: type(v) in plain and lo <= v <= hi

    def check_whole(self, v: int, name: str, shown: Any = None) -> None:
        """Raise unless the whole number ``v`` is within the range (``shown``: the value as
        written, for the message)."""
        lo, hi = self.whole_range()
        if lo <= v <= hi:
            return
        side = f"at least {lo}" if v < lo else f"at most {hi}"
        note = f"; {self.note}" if self.note else ""
        raise InputError(f"{self._subject()}must be {side} (a whole number between {lo} and "
                         f"{hi}{note}), got {v if shown is None else shown!r}", name)


PLAIN = Field()


def _g(x: float) -> str:
    """A bound for a message: whole numbers below 10 million in full, else %g."""
    return str(int(x)) if x == int(x) and abs(x) < 1e7 else f"{x:g}"


# ------------------------------------------------------------------------------------------
def loads_toml(text: str) -> dict[str, Any]:
    """``tomllib.loads``; arrays or inline tables nested too deeply for the parser (a
    RecursionError from about 500 levels) are a :class:`tomllib.TOMLDecodeError` too, so every
    reader reports them as invalid TOML."""
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise tomllib.TOMLDecodeError("arrays or tables nested too deeply") from None


def read_toml_file(path: Any, what: str = "file", field: str | None = None) -> dict[str, Any]:
    """The TOML table of the file ``path`` (``what`` names it in messages, "design file"): a
    file that cannot be read (:func:`inwheel.fileio.read_text_file`) or is not valid TOML is
    an :class:`InputError` (``field``, if given) naming the path."""
    from pathlib import Path

    from inwheel.fileio import read_text_file

    p = Path(path)
    text = read_text_file(p, what, field)
    try:
        return loads_toml(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML ({exc})", field) from None


# ------------------------------------------------------------------------------------------
# conversion of one value
def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _float_converter(spec: Field) -> Converter:
    scale = spec.scale

    def conv(v: Any, name: str) -> float:
        if not _is_number(v):
            raise InputError(f"{spec._subject()}must be a number{spec._in_range()}, got {v!r}",
                             name)
        x = float(v)
        spec.check_number(x, name)
        return x * scale if scale != 1.0 else x

    return conv


def _int_converter(spec: Field) -> Converter:
    lo, hi = spec.whole_range()

    def conv(v: Any, name: str) -> int:
        if not _is_number(v) or not math.isfinite(float(v)) or float(v) != math.floor(v):
            raise InputError(f"{spec._subject()}must be a whole number between {lo} and {hi}"
                             f"{spec._tail()}, got {v!r}", name)
        spec.check_whole(int(v), name, shown=v)
        return int(v)

    return conv


def _bool_converter(v: Any, name: str) -> bool:
    if not isinstance(v, bool):
        raise InputError(f"must be true or false, got {v!r}", name)
    return v


def _str_converter(v: Any, name: str) -> str:
    if not isinstance(v, str):
        raise InputError(f"must be a string (text in quotes), got {v!r}", name)
    return v


def _choice_converter(choices: tuple[str, ...], spec: Field) -> Converter:
    by_lower = {c.lower(): c for c in choices}
    codes = dict(spec.codes)
    code_text = ("; or the thesis code " + ", ".join(f"{k} = {c}" for k, c in spec.codes)
                 if codes else "")

    def conv(v: Any, name: str) -> str:
        if codes and _is_number(v) and math.isfinite(float(v)) and float(v) == int(v) \
                and int(v) in codes:
            return codes[int(v)]
        if isinstance(v, str) and v.lower() in by_lower:
            return by_lower[v.lower()]
        raise InputError(f"must be one of {', '.join(choices)}{code_text}; got {v!r}", name)

    return conv


def _enum_converter(typ: type[Enum]) -> Converter:
    valid = [str(m.value) for m in typ]

    def conv(v: Any, name: str) -> Enum:
        if isinstance(v, typ):
            return v
        for m in typ:
            if v == m.value:
                return m
        raise InputError(f"must be one of {', '.join(valid)}, got {v!r}", name)

    return conv


def _tuple_converter(args: tuple[Any, ...], spec: Field) -> Converter:
    if len(args) == 2 and args[1] is Ellipsis:
        item = converter(args[0], spec)

        def conv_var(v: Any, name: str) -> tuple[Any, ...]:
            if not isinstance(v, list | tuple):
                raise InputError(f"must be a list, got {v!r}", name)
            return tuple(item(x, f"{name}[{i}]") for i, x in enumerate(v))

        return conv_var
    items = [converter(a, spec) for a in args]

    def conv_fixed(v: Any, name: str) -> tuple[Any, ...]:
        if not isinstance(v, list | tuple) or len(v) != len(items):
            raise InputError(f"must be a list of {len(items)} values, got {v!r}", name)
        return tuple(c(x, f"{name}[{i}]") for i, (c, x) in enumerate(zip(items, v,
                                                                           strict=True)))

    return conv_fixed


def converter(typ: Any, spec: Field = PLAIN) -> Converter:
    """The function ``(value, dotted name) -> typed value`` for a type (see the module
    docstring for the types understood); raises :class:`InputError` naming the field."""
    origin = get_origin(typ)
    if origin in (Union, types.UnionType):
        args = get_args(typ)
        rest = [a for a in args if a is not type(None)]
        optional = len(rest) < len(args)
        inner = [converter(a, spec) for a in rest]

        def conv_union(v: Any, name: str) -> Any:
            if v is None and optional:
                return None
            err: InputError | None = None
            for c in inner:
                try:
                    return c(v, name)
                except InputError as exc:
                    err = err or exc
            assert err is not None
            raise err

        return inner[0] if len(inner) == 1 and not optional else conv_union
    if origin is Literal:
        return _choice_converter(tuple(str(a) for a in get_args(typ)), spec)
    if origin is tuple:
        return _tuple_converter(get_args(typ), spec)
    if typ is bool:
        return _bool_converter
    if typ is int:
        return _int_converter(spec)
    if typ is float:
        return _float_converter(spec)
    if typ is str:
        return _str_converter
    if isinstance(typ, type) and issubclass(typ, Enum):
        return _enum_converter(typ)
    if typ is Any or typ is object:
        return lambda v, name: v
    raise TypeError(f"schema: unsupported field type {typ!r}")


def coerce(value: Any, typ: Any, name: str, spec: Field = PLAIN) -> Any:
    """``value`` converted to ``typ`` and checked against ``spec``; errors name ``name``."""
    return converter(typ, spec)(value, name)


def choices(typ: Any) -> tuple[str, ...]:
    """The allowed strings of a ``Literal`` type (or of ``Literal | None``)."""
    if get_origin(typ) in (Union, types.UnionType):
        for a in get_args(typ):
            if get_origin(a) is Literal:
                return choices(a)
    return tuple(str(a) for a in get_args(typ))


# ------------------------------------------------------------------------------------------
# unknown keys
def suggest(key: str, known: Iterable[str], n: int = 3) -> list[str]:
    """The known names closest to ``key``: first among the names of the same table (for a
    dotted key), then among all, then by the last dotted part, then case-insensitively."""
    known = list(known)
    if "." in key:
        prefix, last = key.rsplit(".", 1)
        same = {k.rsplit(".", 1)[1]: k for k in known if k.rpartition(".")[0] == prefix}
        close = [same[c] for c in difflib.get_close_matches(last, list(same), n=n, cutoff=0.6)]
        if close:
            return close
    close = difflib.get_close_matches(key, known, n=n, cutoff=0.6)
    if not close and "." in key:
        close = difflib.get_close_matches(key.rsplit(".", 1)[-1], known, n=n, cutoff=0.6)
    if not close:
        upper = {k.upper(): k for k in known}
        close = [upper[c] for c in difflib.get_close_matches(key.upper(), list(upper), n=n,
                                                             cutoff=0.6)]
    return close


@dataclass(frozen=True)
class Style:
    """How a file format words an unknown key: ``noun`` ("key", "field"), ``quote``
    (suggestions as ``'width'`` after a semicolon, else ``. Did you mean width?``), ``hint``
    (a sentence appended, e.g. where the fields are documented)."""

    noun: str = "key"
    quote: bool = False
    hint: str = ""


def unknown(name: str, known: Iterable[str], style: Style = Style(), key: str | None = None
            ) -> InputError:
    """The error for an unknown key: names the dotted ``name``, suggests the closest of
    ``known`` (compared with ``key``, default the last part of ``name``) and lists the known
    keys when there are few."""
    known = sorted(set(known))
    close = suggest(key if key is not None else name.rsplit(".", 1)[-1], known)
    if style.quote:
        msg = f"unknown {style.noun}" + (
            f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ";")
    else:
        msg = f"unknown {style.noun}." + (f" Did you mean {' or '.join(close)}?" if close else "")
    if len(known) <= 24:
        msg += f" Known here: {', '.join(known)}."
    if style.hint:
        msg += f" {style.hint}"
    return InputError(msg, name)


# ------------------------------------------------------------------------------------------
class Reader:
    """A TOML table read key by key: typed getters, the dotted prefix for error messages and
    the set of keys used, so that :meth:`finish` rejects the rest."""

    def __init__(self, data: Any, prefix: str = "", style: Style = Style()) -> None:
        if not isinstance(data, Mapping):
            raise InputError(f"must be a table, got {data!r}", prefix or None)
        self.data: Mapping[str, Any] = data
        self.prefix = prefix
        self.style = style
        self.used: set[str] = set()

    def name(self, key: str) -> str:
        """The dotted name of ``key``."""
        return f"{self.prefix}.{key}" if self.prefix else key

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def raw(self, key: str, default: Any = None) -> Any:
        self.used.add(key)
        v = self.data.get(key)
        return default if v is None else v

    def get(self, key: str, typ: Any, default: Any = MISSING, spec: Field = PLAIN) -> Any:
        """The value of ``key`` as ``typ`` (checked against ``spec``); ``default`` when absent
        (absent without a default: "is required")."""
        self.used.add(key)
        v = self.data.get(key)
        if v is None:
            if default is MISSING:
                what = spec.range_text() or spec.unit
                raise InputError(f"is required{f' ({what})' if what else ''}", self.name(key))
            return default
        return converter(typ, spec)(v, self.name(key))

    def number(self, key: str, default: float | None = None, spec: Field = PLAIN,
               required: bool = False) -> float | None:
        """A finite number (``required``: absent is an error)."""
        return self.get(key, float, MISSING if required else default, spec)

    def table(self, key: str) -> Reader | None:
        """The sub-table ``key`` (None when absent)."""
        v = self.raw(key)
        return None if v is None else Reader(v, self.name(key), self.style)

    def items(self) -> list[tuple[str, Any]]:
        """All (key, value) pairs of an open table (every key counts as used)."""
        self.used.update(self.data)
        return list(self.data.items())

    def expect(self, keys: Iterable[str]) -> None:
        """Reject unknown keys up front (before a missing-key error can hide a typo)."""
        keys = set(keys)
        for k in self.data:
            if k not in keys:
                raise unknown(self.name(k), keys, self.style, key=k)

    def finish(self, known: Iterable[str] | None = None) -> None:
        """Reject the keys not used (suggesting among ``known``, default the used ones)."""
        for k in self.data:
            if k not in self.used:
                raise unknown(self.name(k), self.used if known is None else known, self.style,
                              key=k)


# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Entry:
    """One field of a :class:`Table`: its attribute, key in the file, type, Field, whether the
    dataclass requires it, and the compiled converter."""

    attr: str
    key: str
    typ: Any
    spec: Field
    required: bool
    convert: Converter
    kind: str  # "float", "int", "choice" or "other" (what check() looks at)
    optional: bool
    allowed: tuple[str, ...] = ()
    ok: Callable[[Any], bool] = lambda v: True  # the quick test of check()


def _kind(typ: Any) -> tuple[str, bool, tuple[str, ...]]:
    origin = get_origin(typ)
    optional = False
    if origin in (Union, types.UnionType):
        args = [a for a in get_args(typ) if a is not type(None)]
        optional = len(args) < len(get_args(typ))
        if len(args) != 1:
            return "other", optional, ()
        typ = args[0]
        origin = get_origin(typ)
    if typ is float:
        return "float", optional, ()
    if typ is int:
        return "int", optional, ()
    if origin is Literal:
        return "choice", optional, tuple(str(a) for a in get_args(typ))
    return "other", optional, ()


class Table:
    """A dataclass and the :class:`Field` of each of its fields (see the module docstring).
    ``skip``: dataclass fields not read from the file; ``only``: read just the fields in
    ``specs``."""

    def __init__(self, cls: type, specs: Mapping[str, Field] | None = None, *,
                 skip: Iterable[str] = (), only: bool = False) -> None:
        specs = dict(specs or {})
        hints = typing.get_type_hints(cls)
        skip = set(skip)
        names = {f.name for f in fields(cls)}
        unknown_specs = set(specs) - names
        if unknown_specs:
            raise TypeError(f"schema: {cls.__name__} has no field {sorted(unknown_specs)}")
        self.cls = cls
        self.entries: list[Entry] = []
        for f in fields(cls):
            if f.name in skip or (only and f.name not in specs):
                continue
            spec = specs.get(f.name, PLAIN)
            typ = hints[f.name]
            kind, optional, allowed = _kind(typ)
            required = f.default is MISSING and f.default_factory is MISSING
            ok = spec.fast_check(kind) if kind in ("float", "int") else \
                frozenset(allowed).__contains__
            self.entries.append(Entry(f.name, spec.key or f.name, typ, spec, required,
                                      converter(typ, spec), kind, optional, allowed, ok))
        self.by_key = {e.key: e for e in self.entries}
        self.by_attr = {e.attr: e for e in self.entries}
        self._checked = [e for e in self.entries if e.kind != "other"]

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys in the file."""
        return tuple(self.by_key)

    def aliases(self, prefix: str) -> dict[str, str]:
        """{ALIAS (upper case): dotted name} for the aliases declared here."""
        return {a.upper(): f"{prefix}.{e.key}" if prefix else e.key
                for e in self.entries for a in e.spec.aliases}

    def read(self, r: Reader, *, finish: bool = True, partial: bool = False) -> dict[str, Any]:
        """The dataclass keyword arguments for the keys present in ``r`` (converted and
        checked); unknown keys (checked first, unless not ``finish``) and missing required
        ones (unless ``partial``) are errors."""
        if finish:
            r.expect(self.by_key)
        out: dict[str, Any] = {}
        for e in self.entries:
            if r.has(e.key):
                r.used.add(e.key)
                out[e.attr] = e.convert(r.data[e.key], r.name(e.key))
            elif e.required and not partial:
                r.get(e.key, e.typ, MISSING, e.spec)  # raises "is required"
        return out

    def check(self, obj: Any, prefix: str) -> None:
        """The ranges and choices of a typed value (for ``__post_init__``/validation)."""
        for e in self._checked:
            v = getattr(obj, e.attr)
            if (v is None and e.optional) or e.ok(v):
                continue
            name = f"{prefix}.{e.key}" if prefix else e.key
            if e.kind == "float":
                if not _is_number(v):
                    raise InputError(f"must be a number, got {v!r}", name)
                e.spec.check_number(float(v) / e.spec.scale, name)
            elif e.kind == "int":
                if not isinstance(v, numbers.Integral) or isinstance(v, bool):
                    raise InputError(f"must be a whole number, got {v!r}", name)
                e.spec.check_whole(int(v), name)
            else:
                raise InputError(f"must be one of {', '.join(e.allowed)}; got {v!r}", name)


def flatten(d: Mapping[str, Any], prefix: str = "", keep: Iterable[str] = ()) -> dict[str, Any]:
    """{dotted key: leaf value} of nested tables; the dotted keys in ``keep`` stay whole."""
    keep = set(keep)
    out: dict[str, Any] = {}
    stack = [(prefix, iter(d.items()))]
    while stack:  # depth first in file order, without recursion (a table 5000 deep is fine)
        pre, items = stack[-1]
        for k, v in items:
            key = f"{pre}{k}"
            if isinstance(v, Mapping) and key not in keep:
                stack.append((key + ".", iter(v.items())))
                break
            out[key] = v
        else:
            stack.pop()
    return out
