"""Reading ccx's results: the ``.dat`` tables (per-increment displacements and forces of node
sets, energy totals) and the ``.frd`` result file (nodes, DISP and STRESS blocks), plus the
stress invariants (von Mises, max principal) from the six Cauchy stress components.

``.frd`` is CalculiX's fixed-format ASCII: a ``-1`` record is 3 characters of key, a 10-digit
node number and 12-character values (E12.5), so values can touch (``-2.0E+00-1.0E+00``) and a
whitespace split would fail; records are cut by column here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from inwheel.calculix.run import CalculixError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_DAT_HEAD = re.compile(r"^\s*(displacements|forces) \([^)]*\) for set (\S+) and time\s+(\S+)")
_DAT_ENERGY = re.compile(r"^\s*(?:total )?internal energy.* for set (\S+) and time\s+(\S+)")


@dataclass(frozen=True)
class NodeTable:
    """One ``.dat`` table: ``time`` (total time), node ``ids`` (n,), ``values`` (n, 3)."""

    time: float
    ids: IntArray
    values: FloatArray


@dataclass(frozen=True)
class DatResult:
    """Tables keyed by (``"displacements"``/``"forces"``, set name), in time order, and the
    internal-energy totals keyed by element set: lists of (time, energy N·mm)."""

    tables: dict[tuple[str, str], list[NodeTable]] = field(default_factory=dict)
    energy: dict[str, list[tuple[float, float]]] = field(default_factory=dict)

    def series(self, kind: str, nset: str) -> list[NodeTable]:
        try:
            return self.tables[(kind, nset.upper())]
        except KeyError:
            raise CalculixError(f"the ccx .dat file has no {kind} of node set {nset}") from None


def parse_dat(text: str) -> DatResult:
    """Parse the ``*NODE PRINT`` and ``*EL PRINT, TOTALS=ONLY`` (ELSE) tables of a .dat."""
    tables: dict[tuple[str, str], list[NodeTable]] = {}
    energy: dict[str, list[tuple[float, float]]] = {}
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _DAT_HEAD.match(line)
        e = None if m else _DAT_ENERGY.match(line)
        if m:
            kind, nset, t = m.group(1), m.group(2).upper(), float(m.group(3))
            ids, vals = [], []
            i += 1
            while i < len(lines) and not lines[i].strip():
                i += 1
            while i < len(lines) and lines[i].strip():
                p = lines[i].split()
                try:
                    ids.append(int(p[0]))
                    vals.append([float(v) for v in p[1:4]])
                except (ValueError, IndexError):
                    break
                i += 1
            tables.setdefault((kind, nset), []).append(
                NodeTable(t, np.array(ids, dtype=np.int64), np.array(vals).reshape(-1, 3)))
            continue
        if e:
            es, t = e.group(1).upper(), float(e.group(2))
            i += 1
            while i < len(lines) and not lines[i].strip():
                i += 1
            if i < len(lines):
                p = lines[i].split()
                try:
                    energy.setdefault(es, []).append((t, float(p[-1])))
                except (ValueError, IndexError):
                    pass
        i += 1
    return DatResult(tables, energy)


@dataclass(frozen=True)
class FrdBlock:
    """One nodal result block: ``name`` (DISP, STRESS, ...), total ``time``, ``step`` (from
    the time: every step here has period 1),
    node ``ids`` (n,), ``values`` (n, k)."""

    name: str
    time: float
    step: int
    ids: IntArray
    values: FloatArray


@dataclass(frozen=True)
class FrdResult:
    """Node coordinates (``node_ids`` (n,), ``coords`` (n, 3)) and the result blocks."""

    node_ids: IntArray
    coords: FloatArray
    blocks: tuple[FrdBlock, ...]

    def last(self, name: str, step: int | None = None) -> FrdBlock:
        """The last block called ``name`` (of ``step`` if given)."""
        for b in reversed(self.blocks):
            if b.name == name and (step is None or b.step == step):
                return b
        raise CalculixError(f"the ccx .frd file has no {name} results"
                            + ("" if step is None else f" for step {step}"))


def _vals(line: str, n: int) -> list[float]:
    return [float(line[13 + 12 * k: 25 + 12 * k]) for k in range(n)]


def parse_frd(text: str) -> FrdResult:
    """Parse the node block and the nodal result blocks of an ASCII ``.frd``."""
    lines = text.splitlines()
    node_ids: list[int] = []
    coords: list[list[float]] = []
    blocks: list[FrdBlock] = []
    i = 0
    n_lines = len(lines)
    while i < n_lines:
        line = lines[i]
        if line.startswith("    2C"):
            i += 1
            while i < n_lines and lines[i].startswith(" -1"):
                node_ids.append(int(lines[i][3:13]))
                coords.append(_vals(lines[i], 3))
                i += 1
            continue
        if line.startswith("  100C"):
            head = line
            try:
                t = float(head[12:24])
            except ValueError:
                t = 0.0
            # every step has period 1, so step k ends at total time k
            step = max(1, math.ceil(t - 1e-9))
            i += 1
            name = lines[i][5:13].strip() if i < n_lines else ""
            ncomp = 0
            i += 1
            while i < n_lines and lines[i].startswith(" -5"):
                if "ALL" not in lines[i][5:13]:
                    ncomp += 1
                i += 1
            ids, vals = [], []
            while i < n_lines and lines[i].startswith(" -1"):
                ids.append(int(lines[i][3:13]))
                vals.append(_vals(lines[i], ncomp))
                i += 1
            blocks.append(FrdBlock(name, t, step, np.array(ids, dtype=np.int64),
                                   np.array(vals).reshape(-1, ncomp)))
            continue
        i += 1
    if not node_ids:
        raise CalculixError("the ccx .frd result file holds no nodes (no results written)")
    return FrdResult(np.array(node_ids, dtype=np.int64), np.array(coords), tuple(blocks))


def von_mises(s: FloatArray) -> FloatArray:
    """Von Mises stress from (…, 6) components (SXX, SYY, SZZ, SXY, SYZ, SZX)."""
    sx, sy, sz, txy, tyz, tzx = (s[..., k] for k in range(6))
    return np.sqrt(0.5 * ((sx - sy) ** 2 + (sy - sz) ** 2 + (sz - sx) ** 2)
                   + 3.0 * (txy**2 + tyz**2 + tzx**2))


def principal(s: FloatArray) -> FloatArray:
    """Principal stresses (…, 3), ascending, from (…, 6) components."""
    t = np.empty(s.shape[:-1] + (3, 3))
    t[..., 0, 0], t[..., 1, 1], t[..., 2, 2] = s[..., 0], s[..., 1], s[..., 2]
    t[..., 0, 1] = t[..., 1, 0] = s[..., 3]
    t[..., 1, 2] = t[..., 2, 1] = s[..., 4]
    t[..., 2, 0] = t[..., 0, 2] = s[..., 5]
    return np.asarray(np.linalg.eigvalsh(t), dtype=np.float64)
