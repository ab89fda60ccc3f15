"""The run store: one SQLite file per run.

Tables:
- ``meta`` (key, value): ``format = inwheel-run``, ``schema`` version, creation time.
- ``problem`` (one row): the design file's text (TOML, with its ``[optimize]`` table) and the
  resolved settings (algorithm, seed, budget, variables, bounds, cost) as JSON.
- ``evaluations``: one row per evaluated point, committed as it finishes: index, unit-box
  point (float64 bytes, exact, for replay) and design values (JSON, readable), cost, status,
  reason, K per angle, max stress, fluctuation, volume, wall time, when.
- ``sessions``: each start/resume of the run, its end and why it ended.
- ``requirements`` (only in a run with ``optimize.requirements``; created on first use): per
  evaluation its requirement rows (name, margin, status) as JSON, the violation v_R and the
  binding row (``worst``, ``worst_margin``).
- ``verification`` (only once ``inwheel optimize --verify`` has run; created with
  ``IF NOT EXISTS``, so a store written before it existed opens and gains it on first use):
  one row per reference (CalculiX) evaluation of :mod:`inwheel.optimize.verify`, committed as
  it finishes: round, model, the point (u bytes, x JSON) and its design text, the beam's and
  the reference's K per angle and peak stress, the correction ratios, status, the corrected
  search that led to it (evaluations, wall time) and the reference's wall time. The request
  (model, budget) is kept in ``meta`` under ``verify``.

The file is opened in WAL mode with ``synchronous = NORMAL``: a committed evaluation survives
the process being killed (SIGKILL, Ctrl-C); a power cut may lose the last few. A file that is
not SQLite, a SQLite file of another program, or a damaged file (down to a single row that
cannot be read) is refused with a clear message, and never written to.

Concurrency: a store is created exclusively (``O_CREAT | O_EXCL``: of two processes creating
the same file, one gets it and the other is told it exists; a failed creation removes only
the file this process made). A process writing to a store holds :class:`RunLock`, an
``fcntl.flock`` on the sidecar ``RUN.db.lock`` holding its PID; a second writer is refused
with that PID. The kernel drops the lock when its holder dies, however it dies, so the lock
left by a killed run is taken over (with a log line). Readers take no lock: WAL lets them
read while the run writes, and a finished store (no ``-wal`` file) is opened ``immutable``,
so that reading needs no write access and leaves no ``-wal``/``-shm`` files behind.
"""

from __future__ import annotations

import json
import logging
import math
import os
import sqlite3
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from inwheel.errors import InputError
from inwheel.optimize.cost import Evaluation, Status

log = logging.getLogger(__name__)

FORMAT = "inwheel-run"
SCHEMA = 1
_SQLITE_MAGIC = b"SQLite format 3\x00"

_DDL = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE problem (id INTEGER PRIMARY KEY CHECK (id = 1), design_toml TEXT NOT NULL,
                      settings TEXT NOT NULL);
CREATE TABLE evaluations (
    idx INTEGER PRIMARY KEY, u BLOB NOT NULL, x TEXT NOT NULL, cost REAL NOT NULL,
    status TEXT NOT NULL, reason TEXT NOT NULL, stiffness TEXT NOT NULL, max_stress REAL,
    fluctuation REAL, volume REAL, wall_s REAL NOT NULL, reached INTEGER NOT NULL,
    finished_at REAL NOT NULL, session INTEGER NOT NULL);
CREATE TABLE sessions (id INTEGER PRIMARY KEY, started_at REAL NOT NULL, ended_at REAL,
                       wall_s REAL, reason TEXT, runner TEXT NOT NULL);
"""
# a gradient algorithm's evaluations: their derivatives (JSON, optimize.gradient.Derivatives),
# gradient norm and the step from the previous evaluation (unit box); created on first use,
# so stores without gradients are unchanged
_GRADIENTS_DDL = """CREATE TABLE IF NOT EXISTS gradients (
    idx INTEGER PRIMARY KEY, derivatives TEXT NOT NULL, gradient_norm REAL NOT NULL,
    step REAL NOT NULL)"""

# the requirement rows of each evaluation of a run with optimize.requirements (JSON list of
# [name, margin or null, status]), the violation v_R and the binding row; created on first
# use, so stores without requirements are unchanged
_REQUIREMENTS_DDL = """CREATE TABLE IF NOT EXISTS requirements (
    idx INTEGER PRIMARY KEY, margins TEXT NOT NULL, violation REAL NOT NULL,
    worst TEXT NOT NULL, worst_margin REAL)"""

# the verification rounds (inwheel.optimize.verify); created on first use, also in a store
# written before the table existed (the schema number is unchanged: older readers ignore it)
_VERIFY_DDL = """
CREATE TABLE IF NOT EXISTS verification (
    round INTEGER PRIMARY KEY, model TEXT NOT NULL, u BLOB NOT NULL, x TEXT NOT NULL,
    design_toml TEXT NOT NULL, beam_stiffness TEXT NOT NULL, beam_max_stress REAL,
    ref_stiffness TEXT NOT NULL, ref_max_stress REAL, stiffness_ratio TEXT NOT NULL,
    stress_ratio REAL, status TEXT NOT NULL, reason TEXT NOT NULL, confirmed INTEGER NOT NULL,
    search_evaluations INTEGER NOT NULL, search_wall_s REAL NOT NULL, wall_s REAL NOT NULL,
    finished_at REAL NOT NULL)
"""


@dataclass(frozen=True)
class Session:
    id: int
    started_at: float
    ended_at: float | None
    wall_s: float | None
    reason: str | None
    runner: str


@dataclass(frozen=True)
class VerificationRound:
    """One reference evaluation of a verified optimization (:mod:`inwheel.optimize.verify`).
    ``u``/``x``: the point (unit box / design values); ``design_toml``: the design evaluated;
    ``beam_*``: the search's beam model at that point (search mesh); ``reference_*``: the
    named model (``model``); ``stiffness_ratio`` (per angle) and ``stress_ratio``:
    reference / beam, the correction the next search uses; ``status`` ok or failed (then
    ``reason``); ``confirmed``: the reference meets the targets; ``search_evaluations`` and
    ``search_wall_s``: the corrected beam search that proposed this point (0 for round 1,
    the main run's result); ``wall_s``: the reference solve's wall time."""

    round: int
    model: str
    u: np.ndarray
    x: np.ndarray
    design_toml: str
    beam_stiffness_N_per_mm: np.ndarray
    beam_max_stress_MPa: float
    reference_stiffness_N_per_mm: np.ndarray
    reference_max_stress_MPa: float
    stiffness_ratio: np.ndarray
    stress_ratio: float
    status: str
    reason: str
    confirmed: bool
    search_evaluations: int
    search_wall_s: float
    wall_s: float


def _nan(v: float | None) -> float:
    return math.nan if v is None else float(v)


def _none(v: float) -> float | None:
    return None if not math.isfinite(v) else float(v)


def _damaged(p: Path, what: str) -> InputError:
    return InputError(f"{p} is damaged: {what}; it was not modified", "RUN.db")


def _ro_uri(p: Path) -> str:
    """The read-only URI of store ``p``. With a ``-wal`` file beside it (a live run, or one
    that was killed) SQLite must read that WAL: plain ``mode=ro``, which uses the writer's
    ``-shm``. Without one, everything is in the main file: ``immutable=1`` reads it without
    creating ``-wal``/``-shm`` files, also from a read-only file or folder."""
    uri = p.absolute().as_uri() + "?mode=ro"
    return uri if Path(f"{p}-wal").exists() else uri + "&immutable=1"


# ------------------------------------------------------------------------------------------
# the writer's lock
try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]

_HELD_LOCK_FDS: set[int] = set()


def close_inherited_locks() -> None:
    """Close the lock files a forked child inherited from this process (the worker
    initializer calls this, so that a worker never keeps its parent's run locked)."""
    for fd in list(_HELD_LOCK_FDS):
        try:
            os.close(fd)
        except OSError:
            pass
    _HELD_LOCK_FDS.clear()


def lock_path(store: str | Path) -> Path:
    """The lock file of a store: ``RUN.db.lock``."""
    return Path(f"{store}.lock")


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
        return int(text) if text else None
    except (OSError, ValueError):
        return None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


class RunLock:
    """Exclusive right to write to one store while a run is live.

    ``fcntl.flock`` on ``RUN.db.lock`` (the store's PID file). Why a sidecar ``flock`` and not
    SQLite's own locking: an SQLite transaction held for the whole run would keep every
    evaluation uncommitted until the end (a kill would lose them all), and
    ``locking_mode = EXCLUSIVE`` shuts readers out (``runs show`` during a run). A flock is
    released by the kernel when its holder dies, even by SIGKILL, so a stale lock cannot block
    a resume, and the file names the holder's PID for the message. On release the file is
    removed (before the lock is dropped; a process that then locks the removed file sees that
    the path no longer leads to it and tries again)."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self._fd: int | None = fd

    @classmethod
    def acquire(cls, store: str | Path) -> RunLock:
        """Take the lock of ``store``, or raise :class:`InputError` naming its holder."""
        lp = lock_path(store)
        for _ in range(50):
            try:
                fd = os.open(lp, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise InputError(f"{store}: cannot create its lock file {lp.name} "
                                 f"({exc.strerror}); a run needs write access to the folder",
                                 "RUN.db") from None
            try:
                if fcntl is not None:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _read_pid(fd)
                t0 = time.monotonic()     # a holder that has just locked writes its PID next
                while holder is None and time.monotonic() - t0 < 2.0:
                    time.sleep(0.01)
                    holder = _read_pid(fd)
                os.close(fd)
                who = f"PID {holder}" if holder is not None else "another process"
                raise InputError(f"{store} is in use: {who} is running this optimization "
                                 f"(lock file {lp.name}); wait for it to end or stop it; "
                                 "nothing was changed", "RUN.db") from None
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(lp))
            except OSError:
                same = False
            if not same:                  # its holder removed it while releasing: retry
                os.close(fd)
                continue
            prev = _read_pid(fd)
            if prev is not None and prev != os.getpid():
                state = "no longer running" if not _pid_alive(prev) else "not holding it"
                log.warning("%s: taking over the lock of PID %d (%s; its run did not end "
                            "cleanly)", store, prev, state)
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
            _HELD_LOCK_FDS.add(fd)
            return cls(lp, fd)
        raise InputError(f"{store}: could not take its lock file {lp.name}", "RUN.db")

    def release(self) -> None:
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            if os.path.samestat(os.fstat(fd), os.stat(self.path)):
                os.unlink(self.path)
        except OSError:
            pass
        _HELD_LOCK_FDS.discard(fd)
        os.close(fd)                      # drops the flock


def check_store(path: str | Path) -> None:
    """Raise :class:`InputError` unless ``path`` is an inwheel run store in good order
    (read-only check: the file is not modified)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"no such run store: {p}", "RUN.db")
    with p.open("rb") as fh:
        head = fh.read(16)
    if head != _SQLITE_MAGIC:
        raise InputError(f"{p} is not an inwheel run store (not an SQLite file)", "RUN.db")
    try:
        con = sqlite3.connect(_ro_uri(p), uri=True)
    except sqlite3.Error as exc:
        raise InputError(f"{p}: cannot open ({exc})", "RUN.db") from None
    try:
        ok = con.execute("PRAGMA quick_check").fetchone()
        if not ok or ok[0] != "ok":
            raise InputError(f"{p} is damaged (SQLite quick_check: {ok[0] if ok else '?'}); "
                             "it was not modified", "RUN.db")
        tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if "meta" not in tables:
            raise InputError(f"{p} is an SQLite file of another program (no inwheel run "
                             "metadata); it was not modified", "RUN.db")
        meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
        if meta.get("format") != FORMAT:
            raise InputError(f"{p} is an SQLite file of another program (format "
                             f"{meta.get('format')!r}); it was not modified", "RUN.db")
        if str(meta.get("schema")) != str(SCHEMA):
            raise InputError(f"{p}: run-store schema {meta.get('schema')} is not supported "
                             f"(this inwheel reads schema {SCHEMA})", "RUN.db")
        missing = {"problem", "evaluations", "sessions"} - tables
        if missing:
            raise InputError(f"{p} is damaged: table {sorted(missing)[0]} is missing", "RUN.db")
        if con.execute("SELECT COUNT(*) FROM problem").fetchone()[0] != 1:
            raise InputError(f"{p} is damaged: it holds no problem definition", "RUN.db")
    except sqlite3.DatabaseError as exc:
        raise InputError(f"{p} is damaged or not a run store ({exc}); it was not modified",
                         "RUN.db") from None
    finally:
        con.close()


class RunStore:
    """An open run store. Create with :meth:`create`, open with :meth:`open`. A writable
    store holds the run's :class:`RunLock` until :meth:`close`."""

    def __init__(self, path: Path, con: sqlite3.Connection, readonly: bool,
                 lock: RunLock | None = None) -> None:
        self.path = path
        self._con = con
        self.readonly = readonly
        self._lock = lock
        self.session: int | None = None
        self._t_session = 0.0

    # -- opening ------------------------------------------------------------------------
    @classmethod
    def create(cls, path: str | Path, design_toml: str, settings: Mapping[str, Any]) -> RunStore:
        """A new store at ``path``; an existing file is an error (nothing is overwritten).
        The file is created exclusively, so of two processes creating it at once exactly one
        succeeds; on failure only the file this call created is removed."""
        p = Path(path)
        if not p.absolute().parent.is_dir():
            raise InputError(f"folder {p.absolute().parent} does not exist", "--out")
        try:
            fd = os.open(p, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            raise InputError(f"{p} exists; resume it with --resume {p}, or choose another "
                             "--out (nothing was overwritten)", "--out") from None
        except OSError as exc:
            raise InputError(f"cannot create {p} ({exc.strerror})", "--out") from None
        made = os.fstat(fd)
        os.close(fd)
        lock: RunLock | None = None
        con: sqlite3.Connection | None = None
        try:
            lock = RunLock.acquire(p)
            con = sqlite3.connect(p, isolation_level=None, timeout=30.0)
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("PRAGMA synchronous=NORMAL")
            con.execute("BEGIN")
            for stmt in _DDL.strip().split(";"):
                if stmt.strip():
                    con.execute(stmt)
            con.executemany("INSERT INTO meta VALUES (?, ?)",
                            [("format", FORMAT), ("schema", str(SCHEMA)),
                             ("created_at", repr(time.time()))])
            con.execute("INSERT INTO problem VALUES (1, ?, ?)",
                        (design_toml, json.dumps(dict(settings), sort_keys=True)))
            con.execute("COMMIT")
        except BaseException:
            if con is not None:
                con.close()
            _unlink_own(p, made)
            if lock is not None:
                lock.release()
            raise
        return cls(p, con, readonly=False, lock=lock)

    @classmethod
    def open(cls, path: str | Path, readonly: bool = False) -> RunStore:
        """Open an existing store after :func:`check_store`. Writable: takes the run's lock
        (a store another process is running is refused, naming its PID). Read-only: no lock,
        no write access needed, no files created."""
        p = Path(path)
        if readonly:
            check_store(p)
            try:
                con = sqlite3.connect(_ro_uri(p), uri=True, isolation_level=None)
            except sqlite3.Error as exc:
                raise InputError(f"{p}: cannot open ({exc})", "RUN.db") from None
            return cls(p, con, True)
        check_store(p)
        lock = RunLock.acquire(p)
        try:
            check_store(p)          # again under the lock: what we write to is in order
            con = sqlite3.connect(p, isolation_level=None, timeout=30.0)
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("PRAGMA synchronous=NORMAL")
        except BaseException:
            lock.release()
            raise
        return cls(p, con, False, lock)

    def close(self) -> None:
        self._con.close()
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _damaged(self, what: str) -> InputError:
        return _damaged(self.path, what)

    # -- problem ------------------------------------------------------------------------
    def _problem_row(self) -> tuple[Any, Any]:
        try:
            r = self._con.execute("SELECT design_toml, settings FROM problem").fetchone()
        except sqlite3.DatabaseError as exc:
            raise self._damaged(f"the problem row cannot be read ({exc})") from None
        if r is None:
            raise self._damaged("it holds no problem definition")
        return r[0], r[1]

    @property
    def design_toml(self) -> str:
        text = self._problem_row()[0]
        if not isinstance(text, str):
            raise self._damaged(f"the problem row's design is not text ({_short(text)})")
        return text

    @property
    def settings(self) -> dict[str, Any]:
        raw = self._problem_row()[1]
        try:
            st = json.loads(raw)
        except (TypeError, ValueError):
            raise self._damaged(f"the problem row's settings are not JSON ({_short(raw)})"
                                ) from None
        if not isinstance(st, dict):
            raise self._damaged(f"the problem row's settings are not a JSON object "
                                f"({_short(raw)})")
        return st

    # -- sessions -----------------------------------------------------------------------
    def begin_session(self, runner: str) -> int:
        self._t_session = time.perf_counter()
        cur = self._con.execute("INSERT INTO sessions (started_at, runner) VALUES (?, ?)",
                                (time.time(), runner))
        self.session = int(cast(int, cur.lastrowid))
        return self.session

    def end_session(self, reason: str) -> None:
        if self.session is None:
            return
        self._con.execute("UPDATE sessions SET ended_at = ?, wall_s = ?, reason = ? WHERE id = ?",
                          (time.time(), time.perf_counter() - self._t_session, reason,
                           self.session))

    def sessions(self) -> list[Session]:
        out = []
        for r in self._query("sessions", "SELECT id, started_at, ended_at, wall_s, reason, "
                                         "runner FROM sessions ORDER BY id"):
            sid, started, ended, wall, reason, runner = r
            what = f"session {_short(sid)}"
            if not _is_int(sid):
                raise self._damaged(f"{what}: its id is not a whole number")
            out.append(Session(sid, _real(self, what, "started_at", started),
                               _real(self, what, "ended_at", ended, none=True),
                               _real(self, what, "wall_s", wall, none=True),
                               _text(self, what, "reason", reason, none=True),
                               cast(str, _text(self, what, "runner", runner))))
        return out

    def elapsed_before(self) -> float:
        """Wall time of earlier sessions (s): ended ones by their record, killed ones from
        their first to last committed evaluation."""
        total = 0.0
        last: dict[int, float] = {}
        for _, t, sid in self.finished_at():
            last[sid] = max(t, last.get(sid, t))
        for s in self.sessions():
            if s.id == self.session:
                continue
            if s.wall_s is not None:
                total += s.wall_s
            elif s.id in last:
                total += max(0.0, last[s.id] - s.started_at)
        return total

    # -- evaluations ----------------------------------------------------------------------
    def add(self, ev: Evaluation) -> None:
        """Commit one evaluation (its own transaction)."""
        if self.readonly:
            raise RuntimeError("read-only store")
        u = np.ascontiguousarray(ev.u, dtype="<f8")
        self._con.execute(
            "INSERT INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (ev.index, u.tobytes(), json.dumps([float(v) for v in ev.x]), float(ev.cost),
             ev.status, ev.reason, json.dumps([float(k) for k in ev.stiffness_N_per_mm]),
             _none(ev.max_stress_MPa), _none(ev.fluctuation), _none(ev.volume_mm3),
             float(ev.wall_s), int(ev.reached), time.time(), self.session or 0))
        if ev.requirements:
            from inwheel.optimize.cost import worst_margin

            w = worst_margin(ev.requirements)
            assert w is not None
            self._con.execute(_REQUIREMENTS_DDL)
            self._con.execute("INSERT INTO requirements VALUES (?, ?, ?, ?, ?)", (
                ev.index, json.dumps([[m.name, _none(_nan(m.margin)), m.status]
                                      for m in ev.requirements]),
                ev.requirements_violation, w.name, _none(_nan(w.margin))))
        if ev.derivatives is not None:
            self._con.execute(_GRADIENTS_DDL)
            prev = self._con.execute("SELECT u FROM evaluations WHERE idx = ?",
                                     (ev.index - 1,)).fetchone()
            step = float(np.linalg.norm(u - np.frombuffer(prev[0], dtype="<f8"))) \
                if prev is not None and len(prev[0]) == u.nbytes else 0.0
            self._con.execute("INSERT INTO gradients VALUES (?, ?, ?, ?)",
                              (ev.index, json.dumps(ev.derivatives.to_json()),
                               ev.derivatives.gradient_norm, step))

    def count(self) -> int:
        return int(self._con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def _query(self, table: str, sql: str) -> Iterator[tuple[Any, ...]]:
        try:
            yield from self._con.execute(sql)
        except sqlite3.DatabaseError as exc:
            raise self._damaged(f"table {table} cannot be read ({exc})") from None

    def _row(self, r: tuple[Any, ...]) -> Evaluation:
        """One stored evaluation, every column checked (a damaged row is named)."""
        (idx, ub, xj, cost, status, reason, kj, s, fl, vol, wall, reached) = r[:12]
        if not _is_int(idx):
            raise self._damaged(f"an evaluation has the index {_short(idx)}")
        what = f"evaluation {idx}"
        if not isinstance(ub, bytes) or not ub or len(ub) % 8:
            raise self._damaged(f"{what}: its point u is not float64 bytes ({_short(ub)})")
        u = np.frombuffer(ub, dtype="<f8").astype(float)
        x = _json_floats(self, what, "x", xj)
        if x.size != u.size:
            raise self._damaged(f"{what}: x holds {x.size} values, u {u.size}")
        if status not in ("ok", "invalid", "failed"):
            raise self._damaged(f"{what}: its status {_short(status)} is not ok, invalid or "
                                "failed")
        if not _is_int(reached) or reached not in (0, 1):
            raise self._damaged(f"{what}: reached is {_short(reached)}, not 0 or 1")
        return Evaluation(int(idx), u, x, _real(self, what, "cost", cost),
                          cast(Status, status), cast(str, _text(self, what, "reason", reason)),
                          _json_floats(self, what, "stiffness", kj),
                          _nan(_real(self, what, "max_stress", s, none=True)),
                          _nan(_real(self, what, "fluctuation", fl, none=True)),
                          _nan(_real(self, what, "volume", vol, none=True)),
                          _real(self, what, "wall_s", wall), bool(reached))

    def evaluations(self) -> Iterator[Evaluation]:
        """Every stored evaluation in index order (with its derivatives where stored)."""
        grads = self.gradients()
        reqs = self.requirement_margins()
        for r in self._query("evaluations",
                             "SELECT idx, u, x, cost, status, reason, stiffness, max_stress, "
                             "fluctuation, volume, wall_s, reached FROM evaluations "
                             "ORDER BY idx"):
            ev = self._row(r)
            if ev.index in reqs:
                from dataclasses import replace

                ev = replace(ev, requirements=reqs[ev.index])
            if ev.index in grads:
                from dataclasses import replace

                from inwheel.optimize.gradient import Derivatives

                try:
                    der = Derivatives.from_json(json.loads(grads[ev.index][0]), ev.u.size)
                except (ValueError, KeyError, TypeError) as exc:
                    raise self._damaged(f"evaluation {ev.index}: its derivatives cannot be "
                                        f"read ({exc})") from None
                ev = replace(ev, derivatives=der)
            yield ev

    def requirement_margins(self) -> dict[int, tuple[Any, ...]]:
        """{index: the requirement rows (:class:`~inwheel.optimize.cost.Margin`)} of the
        evaluations that have them (a run with ``optimize.requirements``); empty otherwise."""
        from inwheel.optimize.cost import Margin

        tables = {r[0] for r in self._con.execute(
            "SELECT name FROM sqlite_master WHERE type='table'")}
        if "requirements" not in tables:
            return {}
        out: dict[int, tuple[Any, ...]] = {}
        for idx, mj in self._query("requirements", "SELECT idx, margins FROM requirements"):
            try:
                rows = json.loads(mj)
                out[int(idx)] = tuple(Margin(str(n), None if m is None else float(m), str(st))
                                      for n, m, st in rows)
            except (TypeError, ValueError) as exc:
                raise self._damaged(f"evaluation {_short(idx)}: its requirement margins "
                                    f"cannot be read ({exc})") from None
        return out

    def gradients(self) -> dict[int, tuple[str, float, float]]:
        """{index: (derivatives JSON, gradient norm, step)} of the evaluations that have
        derivatives (a gradient algorithm's run); empty otherwise."""
        tables = {r[0] for r in self._con.execute(
            "SELECT name FROM sqlite_master WHERE type='table'")}
        if "gradients" not in tables:
            return {}
        return {int(a): (str(b), float(c), float(d)) for a, b, c, d in self._query(
            "gradients", "SELECT idx, derivatives, gradient_norm, step FROM gradients")}

    def finished_at(self) -> list[tuple[int, float, int]]:
        """(index, finished_at unix time, session) of every evaluation."""
        out = []
        for a, b, c in self._query("evaluations", "SELECT idx, finished_at, session FROM "
                                                  "evaluations ORDER BY idx"):
            what = f"evaluation {_short(a)}"
            if not _is_int(a) or not _is_int(c):
                raise self._damaged(f"{what}: its index or session is not a whole number")
            out.append((int(a), _real(self, what, "finished_at", b), int(c)))
        return out

    # -- verification rounds ------------------------------------------------------------
    def _has_verification(self) -> bool:
        return self._con.execute("SELECT 1 FROM sqlite_master WHERE type='table' AND "
                                 "name='verification'").fetchone() is not None

    def add_round(self, r: VerificationRound) -> None:
        """Commit one verification round (its own transaction; the table is created if the
        store has none yet)."""
        if self.readonly:
            raise RuntimeError("read-only store")
        self._con.execute(_VERIFY_DDL)
        self._con.execute(
            "INSERT INTO verification VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
            "?, ?)",
            (r.round, r.model, np.ascontiguousarray(r.u, dtype="<f8").tobytes(),
             json.dumps([float(v) for v in r.x]), r.design_toml,
             json.dumps([float(k) for k in r.beam_stiffness_N_per_mm]),
             _none(r.beam_max_stress_MPa),
             json.dumps([float(k) for k in r.reference_stiffness_N_per_mm]),
             _none(r.reference_max_stress_MPa),
             json.dumps([float(k) for k in r.stiffness_ratio]), _none(r.stress_ratio),
             r.status, r.reason, int(r.confirmed), int(r.search_evaluations),
             float(r.search_wall_s), float(r.wall_s), time.time()))

    def rounds(self) -> list[VerificationRound]:
        """The stored verification rounds in order (none in a store that never verified)."""
        if not self._has_verification():
            return []
        out = []
        for row in self._query("verification",
                               "SELECT round, model, u, x, design_toml, beam_stiffness, "
                               "beam_max_stress, ref_stiffness, ref_max_stress, "
                               "stiffness_ratio, stress_ratio, status, reason, confirmed, "
                               "search_evaluations, search_wall_s, wall_s FROM verification "
                               "ORDER BY round"):
            (rnd, model, ub, xj, toml, bk, bs, rk, rs, kr, sr, status, reason, conf, n_s,
             w_s, wall) = row
            what = f"verification round {_short(rnd)}"
            if not _is_int(rnd) or not _is_int(n_s) or conf not in (0, 1):
                raise self._damaged(f"{what}: round, search_evaluations or confirmed is not "
                                    "a whole number")
            if not isinstance(ub, bytes) or not ub or len(ub) % 8:
                raise self._damaged(f"{what}: its point u is not float64 bytes")
            if status not in ("ok", "failed"):
                raise self._damaged(f"{what}: its status {_short(status)} is not ok or failed")
            out.append(VerificationRound(
                int(rnd), cast(str, _text(self, what, "model", model)),
                np.frombuffer(ub, dtype="<f8").astype(float),
                _json_floats(self, what, "x", xj),
                cast(str, _text(self, what, "design_toml", toml)),
                _json_floats(self, what, "beam_stiffness", bk),
                _nan(_real(self, what, "beam_max_stress", bs, none=True)),
                _json_floats(self, what, "ref_stiffness", rk),
                _nan(_real(self, what, "ref_max_stress", rs, none=True)),
                _json_floats(self, what, "stiffness_ratio", kr),
                _nan(_real(self, what, "stress_ratio", sr, none=True)),
                status, cast(str, _text(self, what, "reason", reason)), bool(conf), int(n_s),
                _real(self, what, "search_wall_s", w_s), _real(self, what, "wall_s", wall)))
        return out

    def verify_request(self) -> dict[str, Any] | None:
        """The verification asked for this run (``{"model": ..., "budget": ...}``, with
        ``"stopped"``: why it ended, once it has), or None."""
        r = self._con.execute("SELECT value FROM meta WHERE key = 'verify'").fetchone()
        if r is None:
            return None
        try:
            req = json.loads(r[0])
        except (TypeError, ValueError):
            raise self._damaged("its verification request is not JSON") from None
        if not (isinstance(req, dict) and isinstance(req.get("model"), str)
                and _is_int(req.get("budget"))):
            raise self._damaged(f"its verification request {_short(r[0])} is not "
                                "{model, budget}")
        return req

    def set_verify_request(self, model: str, budget: int, stopped: str | None = None) -> None:
        """Record the verification asked for (and, once it ends, why it stopped)."""
        if self.readonly:
            raise RuntimeError("read-only store")
        req: dict[str, Any] = {"model": model, "budget": int(budget)}
        if stopped is not None:
            req["stopped"] = stopped
        self._con.execute("INSERT OR REPLACE INTO meta VALUES ('verify', ?)",
                          (json.dumps(req),))


# ------------------------------------------------------------------------------------------
# checked column values
def _short(v: Any) -> str:
    t = repr(v)
    return t if len(t) <= 40 else t[:37] + "..."


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _real(store: RunStore, what: str, col: str, v: Any, none: bool = False) -> Any:
    if v is None and none:
        return None
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise store._damaged(f"{what}: {col} is {_short(v)}, not a number")
    return float(v)


def _text(store: RunStore, what: str, col: str, v: Any, none: bool = False) -> str | None:
    if v is None and none:
        return None
    if not isinstance(v, str):
        raise store._damaged(f"{what}: {col} is {_short(v)}, not text")
    return v


def _json_floats(store: RunStore, what: str, col: str, v: Any) -> np.ndarray:
    try:
        vals = json.loads(v)
        if not isinstance(vals, list):
            raise TypeError
        arr = np.array([float(a) for a in vals if not isinstance(a, bool | str)], dtype=float)
        if arr.size != len(vals):
            raise TypeError
    except (TypeError, ValueError):
        raise store._damaged(f"{what}: {col} is not a JSON list of numbers ({_short(v)})"
                             ) from None
    return arr


def _unlink_own(p: Path, made: os.stat_result) -> None:
    """Remove ``p`` (and its -wal/-shm) only if it is still the file this process created."""
    try:
        if not os.path.samestat(os.stat(p), made):
            return
        os.unlink(p)
    except OSError:
        return
    for suffix in ("-wal", "-shm", "-journal"):
        Path(f"{p}{suffix}").unlink(missing_ok=True)
