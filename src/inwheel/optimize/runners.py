"""Running an optimization: the ask → evaluate → store → tell loop, and where the evaluations
run (in this process, a local process pool, or a Dask cluster).

Resume by replay: the algorithm is rebuilt from its seed and every stored evaluation is fed
back through ask/tell in order (the point asked must equal the stored point bit for bit, else
the store came from another version or settings and the resume is refused). Points not in the
store are evaluated. Evaluations of one batch run in parallel and are committed as each
finishes, so a killed run loses at most the evaluations in flight, and a resumed run with the
same seed ends where an uninterrupted run would.
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import sys
import threading
import time
import tomllib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from inwheel.design import Design, design_from_dict, dumps_design
from inwheel.errors import InputError, InwheelError, MissingDependencyError
from inwheel.optimize.algorithm import make_algorithm
from inwheel.optimize.cost import Evaluation, evaluate
from inwheel.optimize.history import RunStore
from inwheel.optimize.problem import Budget, FloatArray, Problem, problem_from_design
from inwheel.optimize.termination import Termination

log = logging.getLogger(__name__)


# ------------------------------------------------------------------------------------------
# executors
class Executor(Protocol):
    name: str

    def run(self, problem: Problem, items: Sequence[tuple[int, FloatArray]]
            ) -> Iterator[Evaluation]:
        """Evaluate (index, u) items; yield each record as it finishes (any order)."""
        ...

    def close(self) -> None: ...


class SerialExecutor:
    """Evaluate in this process, one after another."""

    name = "serial"

    def run(self, problem: Problem, items: Sequence[tuple[int, FloatArray]]
            ) -> Iterator[Evaluation]:
        for i, u in items:
            yield evaluate(problem, u, i)

    def close(self) -> None:
        pass


def _evaluate_task(problem: Problem, u: FloatArray, index: int) -> Evaluation:
    return evaluate(problem, u, index)


_PR_SET_PDEATHSIG = 1          # linux/prctl.h


def _set_pdeathsig() -> bool:
    """Ask Linux to SIGKILL this process when its parent dies (prctl PR_SET_PDEATHSIG)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return int(libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)) == 0
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        return False


def _watch_parent(ppid: int, period_s: float) -> None:
    while True:
        time.sleep(period_s)
        if os.getppid() != ppid:
            os._exit(1)


def _worker_init(parent: int, method: str, pdeathsig: bool) -> None:
    """Initializer of every pool worker: exit when the parent process dies.

    A worker whose parent is killed (SIGKILL, OOM) would otherwise go on evaluating and hold
    its memory. On Linux, PR_SET_PDEATHSIG has the kernel kill it at once; it is tied to the
    thread that forked the worker, so it is used only when the pool was started from the main
    thread. A watchdog thread (os.getppid() polled every 0.5 s) covers the other cases and
    other systems. The worker also closes the run lock it inherited by fork: only the parent
    holds it."""
    from inwheel.optimize.history import close_inherited_locks

    close_inherited_locks()
    if pdeathsig and sys.platform.startswith("linux"):
        _set_pdeathsig()
    ppid = os.getppid()
    if method != "forkserver" and ppid != parent:
        os._exit(1)                    # the parent died before the watch began
    threading.Thread(target=_watch_parent, args=(ppid, 0.5), name="inwheel-parent-watch",
                     daemon=True).start()


class PoolExecutor:
    """A local process pool of ``workers`` processes.

    The pool starts on the first batch, after this process has evaluated that batch's first
    point itself: on Linux the workers are then forked from a process whose compiled beam
    kernels are loaded, so they start in milliseconds instead of re-importing and reloading
    the numba cache (about 1.5–5 s each). Elsewhere they are spawned. At fork time the only
    other thread is an algorithm's helper thread (differential evolution), blocked on a queue
    and holding no lock the workers use."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise InputError(f"must be at least 1, got {workers}", "--workers")
        self.name = f"pool({workers})"
        self.workers = workers
        self._pool: Any = None

    def _start(self) -> None:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        method = os.environ.get("INWHEEL_MP_START") or (
            "fork" if sys.platform.startswith("linux") else "spawn")
        main = threading.current_thread() is threading.main_thread()
        self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                         mp_context=mp.get_context(method),
                                         initializer=_worker_init,
                                         initargs=(os.getpid(), method, main))

    def run(self, problem: Problem, items: Sequence[tuple[int, FloatArray]]
            ) -> Iterator[Evaluation]:
        from concurrent.futures import as_completed

        items = list(items)
        if self._pool is None and items:
            i0, u0 = items.pop(0)
            yield evaluate(problem, u0, i0)        # warms this process before the fork
            self._start()
        if not items:
            return
        futs = [self._pool.submit(_evaluate_task, problem, u, i) for i, u in items]
        try:
            for f in as_completed(futs):
                yield f.result()
        finally:
            for f in futs:
                f.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskExecutor:
    """A Dask cluster: ``address`` of a scheduler (``tcp://host:8786``) or a ``Client``.
    The workers need inwheel installed (same version)."""

    def __init__(self, address: str | Any) -> None:
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - depends on the environment
            raise MissingDependencyError(
                "--scheduler needs dask.distributed: pip install 'inwheel[optimize]'") from None
        if isinstance(address, str):
            try:
                self.client = Client(address, timeout=20)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"cannot reach the Dask scheduler at {address}: {exc}",
                                 "--scheduler") from None
            self._own = True
            self.name = f"dask({address})"
        else:
            self.client = address
            self._own = False
            self.name = "dask"
        self._scattered: tuple[int, Any] | None = None

    def run(self, problem: Problem, items: Sequence[tuple[int, FloatArray]]
            ) -> Iterator[Evaluation]:
        from distributed import as_completed

        if self._scattered is None or self._scattered[0] != id(problem):
            self._scattered = (id(problem), self.client.scatter(problem, broadcast=True))
        pf = self._scattered[1]
        futs = [self.client.submit(_evaluate_task, pf, u, i, pure=False) for i, u in items]
        try:
            for f in as_completed(futs):
                yield f.result()
        finally:
            for f in futs:
                f.cancel()

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(workers: int = 1, scheduler: str | Any | None = None) -> Executor:
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if workers > 1:
        return PoolExecutor(workers)
    if workers < 1:
        raise InputError(f"must be at least 1, got {workers}", "--workers")
    return SerialExecutor()


# ------------------------------------------------------------------------------------------
# problem <-> store
def settings_of(problem: Problem) -> dict[str, Any]:
    """The resolved problem as JSON-able settings (stored with the run)."""
    return {
        "algorithm": problem.algorithm,
        "seed": problem.seed,
        "budget": asdict(problem.budget),
        "variables": [asdict(v) for v in problem.variables],
        "ties": [asdict(t) for t in problem.ties],
        "cost": problem.cost.settings(),
        "options": dict(problem.options),
        "start": list(problem.start),
        "search_elements": problem.design.mesh.elements,
        "angles": problem.design.load.angles,
    }


def _first_difference(stored: Any, rebuilt: Any, where: str = "") -> str | None:
    """Where the stored settings differ from the rebuilt problem's (keys the store lacks are
    ignored, so that a store written before a setting existed still opens)."""
    if isinstance(stored, dict):
        if not isinstance(rebuilt, dict):
            return where or "settings"
        for k, v in stored.items():
            if k not in rebuilt:
                return f"{where}{k}"
            d = _first_difference(v, rebuilt[k], f"{where}{k}.")
            if d is not None:
                return d
        return None
    if isinstance(stored, list):
        if not isinstance(rebuilt, list) or len(stored) != len(rebuilt):
            return where.rstrip(".")
        for i, (a, b) in enumerate(zip(stored, rebuilt, strict=True)):
            d = _first_difference(a, b, f"{where}{i}.")
            if d is not None:
                return d
        return None
    if isinstance(stored, float) and isinstance(rebuilt, float) and math.isnan(stored) \
            and math.isnan(rebuilt):
        return None
    return None if stored == rebuilt else where.rstrip(".")


def problem_from_store(store: RunStore) -> Problem:
    """Rebuild the run's problem from its store (the design text and the settings). A store
    whose problem row cannot be read, or whose design text does not give its settings, is
    refused as damaged."""
    from dataclasses import replace

    st = store.settings
    text = store.design_toml
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{store.path} is damaged: the problem row's design is not TOML "
                         f"({exc}); it was not modified", "RUN.db") from None
    try:
        design = design_from_dict(raw)
        prob = problem_from_design(design, algorithm=st["algorithm"], seed=st["seed"],
                                   check_bounds=False)
        prob = replace(prob, budget=Budget(**st["budget"]))
    except (KeyError, TypeError, ValueError) as exc:      # InputError is a ValueError
        what = f"setting {exc}" if isinstance(exc, KeyError) else str(exc)
        raise InputError(f"{store.path} is damaged: its problem cannot be rebuilt ({what}); "
                         "it was not modified", "RUN.db") from None
    rebuilt = json.loads(json.dumps(settings_of(prob)))
    diff = _first_difference({k: v for k, v in st.items() if k != "budget"}, rebuilt)
    if diff is not None:
        raise InputError(f"{store.path}: the problem row's design does not give its stored "
                         f"settings ({diff} differs); the store is damaged or comes from "
                         "another inwheel version; it was not modified", "RUN.db")
    return prob


def _checked_evaluations(store: RunStore, problem: Problem) -> list[Evaluation]:
    """The stored evaluations, each checked against the problem's dimension."""
    out = list(store.evaluations())
    for e in out:
        if e.u.size != problem.n:
            raise InputError(f"{store.path} is damaged: evaluation {e.index} holds "
                             f"{e.u.size} values, the problem has {problem.n} variables; it "
                             "was not modified", "RUN.db")
    return out


def check_algorithm(problem: Problem) -> None:
    """Build the problem's algorithm once and discard it: its options are checked (an
    InputError naming ``optimize.options.…``) before a store is created or a worker
    started."""
    make_algorithm(problem.algorithm, problem.n, np.array(problem.start), problem.seed,
                   problem.options).close()


# ------------------------------------------------------------------------------------------
# the loop
@dataclass(frozen=True)
class Progress:
    """What a progress display needs after each evaluation."""

    done: int
    budget: int | None
    fraction: float
    elapsed_s: float
    eta_s: float | None
    best: Evaluation | None
    replayed: int


@dataclass(frozen=True)
class RunResult:
    """The outcome of a run. ``best``: the lowest-cost valid evaluation (the lowest cost of
    all when none is valid); ``chosen``: the lowest-cost
    evaluation meeting the targets, or ``best`` when none does (the design written out);
    ``first_reached``: index of the first evaluation meeting the targets (or None);
    ``evaluations`` stored in all; ``wall_s`` summed over sessions; ``reason`` why it
    stopped; ``counts`` by status."""

    problem: Problem
    path: Path | None
    best: Evaluation
    chosen: Evaluation
    first_reached: int | None
    evaluations: int
    wall_s: float
    reason: str
    counts: dict[str, int]

    def chosen_design(self) -> Design:
        """The chosen point as a design at the design's own mesh (written out by the CLI)."""
        return self.problem.design_at(self.chosen.u, final=True)


def _better(a: Evaluation, b: Evaluation | None) -> bool:
    return b is None or a.cost < b.cost or (a.cost == b.cost and a.index < b.index)


def summarize(problem: Problem, evals: Sequence[Evaluation], path: Path | None,
              wall_s: float, reason: str) -> RunResult:
    if not evals:
        raise InputError("the run holds no evaluations", "RUN.db")
    best: Evaluation | None = None
    best_r: Evaluation | None = None
    first: int | None = None
    counts: dict[str, int] = {"ok": 0, "invalid": 0, "failed": 0}
    best_ok: Evaluation | None = None
    for e in sorted(evals, key=lambda e: e.index):
        counts[e.status] = counts.get(e.status, 0) + 1
        if _better(e, best):
            best = e
        if e.status == "ok" and _better(e, best_ok):
            best_ok = e
        if e.reached:
            if first is None:
                first = e.index
            if _better(e, best_r):
                best_r = e
    assert best is not None
    # the best is a design that exists: a valid design costing more than the penalty of an
    # invalid one (a far target, a small penalty) still beats every invalid point
    best = best_ok or best
    return RunResult(problem, path, best, best_r or best, first, len(evals), wall_s, reason,
                     counts)


def run(problem: Problem, store: RunStore | None = None, executor: Executor | None = None,
        progress: Callable[[Progress], None] | None = None) -> RunResult:
    """Run (or resume, if ``store`` holds evaluations) ``problem`` until its budget ends.

    ``store``: where evaluations are committed (None: keep them in memory only).
    ``executor``: where they run (default: this process). ``progress``: called after every
    evaluation (and once per replayed batch). Ctrl-C ends the run cleanly (the session is
    recorded as interrupted) and re-raises."""
    ex = executor or SerialExecutor()
    stored: dict[int, Evaluation] = {}
    before_s = 0.0
    if store is not None:             # read (and check) everything before writing anything
        stored = {e.index: e for e in _checked_evaluations(store, problem)}
        before_s = store.elapsed_before()
    algo = make_algorithm(problem.algorithm, problem.n, np.array(problem.start), problem.seed,
                          problem.options)
    if store is not None:
        store.begin_session(ex.name)
    term = Termination(problem.budget, before_s)
    done: list[Evaluation] = []
    best: Evaluation | None = None
    reached = False
    fresh = 0
    replayed = 0
    reason = "?"
    idx = 0

    def note(e: Evaluation) -> None:
        nonlocal best, reached
        done.append(e)
        if _better(e, best):
            best = e
        reached = reached or e.reached

    try:
        while True:
            r = term.reason(len(done), best.cost if best else math.inf, reached)
            if r is not None:
                reason = r
                break
            if algo.stopped is not None:
                reason = f"algorithm: {algo.stopped}"
                break
            U = np.asarray(algo.ask(), dtype=float)
            k = len(U)
            results: list[Evaluation | None] = [None] * k
            todo: list[tuple[int, FloatArray]] = []
            for j in range(k):
                e = stored.get(idx + j)
                if e is not None:
                    if e.u.shape != U[j].shape or not np.array_equal(e.u, U[j]):
                        raise InputError(
                            f"{store.path if store else 'store'}: stored evaluation {idx + j} "
                            "is not the point the algorithm proposes on replay (a different "
                            "inwheel version or settings made this run); it cannot be resumed "
                            "faithfully", "--resume")
                    results[j] = e
                else:
                    todo.append((idx + j, U[j]))
            n_replay = k - len(todo)
            rem = term.remaining(len(done) + n_replay)
            if rem is not None and rem < len(todo):
                todo = todo[:rem]
            for j in range(k):
                e = results[j]
                if e is not None:
                    note(e)
                    replayed += 1
            if n_replay and progress:
                progress(Progress(len(done), problem.budget.evaluations,
                                  term.progress(len(done)), term.elapsed, None, best, replayed))
            if todo:
                for e in ex.run(problem, todo):
                    if store is not None:
                        store.add(e)
                    results[e.index - idx] = e
                    note(e)
                    fresh += 1
                    if progress:
                        progress(Progress(len(done), problem.budget.evaluations,
                                          term.progress(len(done)), term.elapsed,
                                          term.eta(len(done), fresh), best, replayed))
            if any(e is None for e in results):
                # budget cut the batch short: stop without telling a partial batch
                reason = term.reason(len(done), best.cost if best else math.inf, reached) \
                    or "evaluation budget spent"
                break
            algo.tell_evaluations(U, [e for e in results if e is not None])
            idx += k
    except KeyboardInterrupt:
        if store is not None:
            store.end_session("interrupted")
        algo.close()
        raise
    except BaseException:
        if store is not None:
            store.end_session("error")
        algo.close()
        raise
    algo.close()
    if store is not None:
        store.end_session(reason)
    log.info("run ended after %d evaluations (%d replayed): %s", len(done), replayed, reason)
    return summarize(problem, done, store.path if store else None, term.elapsed, reason)


def start_run(design: Design, out: str | Path | None, *, algorithm: str | None = None,
              seed: int | None = None, evaluations: int | None = None,
              wall_s: float | None = None, executor: Executor | None = None,
              progress: Callable[[Progress], None] | None = None) -> RunResult:
    """Validate ``design.optimize``, create the store ``out`` (an existing file is an error)
    and run."""
    from inwheel.optimize.problem import with_budget

    prob = with_budget(problem_from_design(design, algorithm=algorithm, seed=seed),
                       evaluations, wall_s)
    check_algorithm(prob)
    if out is None:
        return run(prob, None, executor, progress)
    with RunStore.create(out, dumps_design(design), settings_of(prob)) as store:
        return run(prob, store, executor, progress)


def resume_run(path: str | Path, *, evaluations: int | None = None,
               wall_s: float | None = None, executor: Executor | None = None,
               progress: Callable[[Progress], None] | None = None) -> RunResult:
    """Carry on the run in ``path`` (a larger budget may be given)."""
    from inwheel.optimize.problem import with_budget

    with RunStore.open(path) as store:
        prob = with_budget(problem_from_store(store), evaluations, wall_s)
        return run(prob, store, executor, progress)


def load_result(path: str | Path) -> RunResult:
    """The result of a stored run (read-only)."""
    with RunStore.open(path, readonly=True) as store:
        prob = problem_from_store(store)
        evals = _checked_evaluations(store, prob)
        sessions = store.sessions()
        wall = store.elapsed_before()
        reason = sessions[-1].reason if sessions and sessions[-1].reason else \
            "unfinished (killed or still running)"
        return summarize(prob, evals, Path(path), wall, reason)


__all__ = ["DaskExecutor", "Executor", "InwheelError", "PoolExecutor", "Progress",
           "RunResult", "SerialExecutor", "check_algorithm", "load_result", "make_executor",
           "problem_from_store",
           "resume_run", "run", "settings_of", "start_run", "summarize"]
