"""The ask/tell interface every algorithm implements, and the registry.

Algorithms work in the unit box ``[0, 1]^n`` and minimize. An outside loop (the run driver,
a GUI, a cluster) asks for a batch of points, evaluates them in any order and tells the costs
back in the order asked. An algorithm is a deterministic function of its seed and the costs it
was told: replaying stored costs through ask/tell rebuilds its state exactly, which is how a
run resumes (:mod:`inwheel.optimize.runners`).
"""

from __future__ import annotations

import importlib
import queue
import threading
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import InputError

FloatArray = NDArray[np.float64]


class Algorithm(ABC):
    """Minimizer over the unit box with ask/tell."""

    name: str = ""
    #: True: every point asked is evaluated with its derivatives (``Evaluation.derivatives``)
    #: and told through :meth:`tell_evaluations`
    wants_gradient: bool = False

    def __init__(self, n: int, start: FloatArray, seed: int,
                 options: Mapping[str, Any] | None = None) -> None:
        self.n = int(n)
        self.start = np.clip(np.asarray(start, dtype=float), 0.0, 1.0)
        self.seed = int(seed)
        self.options = dict(options or {})

    @abstractmethod
    def ask(self) -> FloatArray:
        """The next batch of points, shape (k, n), k ≥ 1, inside [0, 1]^n."""

    @abstractmethod
    def tell(self, points: FloatArray, costs: FloatArray) -> None:
        """The costs (k,) of the batch last asked (same order)."""

    def tell_evaluations(self, points: FloatArray, evaluations: Any) -> None:
        """The evaluation records of the batch last asked (same order); the default tells
        their costs."""
        self.tell(points, np.array([e.cost for e in evaluations], dtype=float))

    @property
    def stopped(self) -> str | None:
        """Why the algorithm ended by itself (converged, ...), else None."""
        return None

    def close(self) -> None:
        """Release resources (threads); the algorithm cannot be used afterwards."""
        return None

    def _option(self, key: str, default: Any, kind: type = float, *,
                lo: float | None = None, hi: float | None = None, lo_open: bool = False,
                hi_open: bool = False) -> Any:
        """Option ``key`` (``default`` when absent): ``int`` a whole number >= max(1, lo),
        ``float`` a finite number within [lo, hi] (``lo_open``/``hi_open``: excluded)."""
        if key not in self.options:
            return default
        v = self.options[key]
        field = f"optimize.options.{key}"
        if kind is int:
            least = 1 if lo is None else int(lo)
            if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) \
                    or int(v) != v or v < least:
                raise InputError(f"must be a whole number >= {least}, got {v!r}", field)
            return int(v)
        if kind is float:
            if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
                raise InputError(f"must be a number, got {v!r}", field)
            below = lo is not None and (v <= lo if lo_open else v < lo)
            above = hi is not None and (v >= hi if hi_open else v > hi)
            if below or above:
                raise InputError(f"must be a number in {_interval(lo, hi, lo_open, hi_open)}, "
                                 f"got {v!r}", field)
            return float(v)
        return v

    def _check_options(self, allowed: set[str]) -> None:
        for k in self.options:
            if k not in allowed:
                raise InputError(f"unknown option for {self.name}; known: "
                                 f"{', '.join(sorted(allowed))}", f"optimize.options.{k}")



class Stop(Exception):
    """Raised inside a scipy loop (:class:`ScipyLoop`) to end it."""


class ScipyLoop(Algorithm):
    """An algorithm whose search is a scipy routine with its own loop, driven through
    ask/tell: the routine runs in a helper thread that hands each batch out through
    :meth:`ask` (:meth:`_exchange`) and waits for the answer (:meth:`_answer`), so the
    thread is always blocked while the caller works and the sequence of points is exactly
    scipy's. :meth:`close` (or a budget stop) makes :meth:`_exchange` raise :class:`Stop`,
    which ends scipy's loop and the thread. Subclasses implement :meth:`_search`."""

    thread_name = "inwheel-scipy"

    def __init__(self, n: int, start: FloatArray, seed: int,
                 options: Mapping[str, Any] | None = None) -> None:
        super().__init__(n, start, seed, options)
        self._to_caller: queue.Queue[tuple[str, Any]] = queue.Queue(maxsize=1)
        self._to_scipy: queue.Queue[Any] = queue.Queue(maxsize=1)
        self._thread: threading.Thread | None = None
        self._pending: tuple[str, Any] | None = None
        self._stopped: str | None = None

    @abstractmethod
    def _search(self) -> str:
        """Run the scipy routine (in the helper thread); returns why it ended."""

    # the scipy side -----------------------------------------------------------------------
    def _exchange(self, points: FloatArray) -> Any:
        """Hand ``points`` (k, n) to the caller and return its answer."""
        self._to_caller.put(("ask", points))
        reply = self._to_scipy.get()
        if reply is None:
            raise Stop
        return reply

    def _main(self) -> None:
        try:
            self._to_caller.put(("done", self._search()))
        except Stop:
            pass
        except BaseException as exc:  # report scipy's errors to the caller
            self._to_caller.put(("error", exc))

    def _next(self) -> None:
        kind, payload = self._to_caller.get()
        if kind == "error":
            self._stopped = f"error: {payload}"
            raise payload
        if kind == "done":
            self._stopped = str(payload)
            self._pending = None
        else:
            self._pending = (kind, payload)

    # ask / tell ---------------------------------------------------------------------------
    def ask(self) -> FloatArray:
        if self._thread is None:
            self._thread = threading.Thread(target=self._main, name=self.thread_name,
                                            daemon=True)
            self._thread.start()
            self._next()
        if self._pending is None:
            raise RuntimeError(f"the {self.name} algorithm has ended")
        return np.clip(np.asarray(self._pending[1], dtype=float), 0.0, 1.0)

    def _answer(self, reply: Any) -> None:
        """Give scipy the answer to the batch last asked and wait for the next one."""
        if self._pending is None:
            raise RuntimeError("tell() without ask()")
        self._pending = None
        self._to_scipy.put(reply)
        self._next()

    @property
    def stopped(self) -> str | None:
        return self._stopped

    def close(self) -> None:
        if self._thread is not None and self._thread.is_alive():
            if self._pending is not None:
                self._pending = None
                self._to_scipy.put(None)
            self._thread.join(timeout=10)
        self._thread = None

def _interval(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    a = "(-inf" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
    b = "inf)" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
    return f"{a}, {b}"


#: name -> "module:Class". Adding an algorithm is one module and one line here (and its name
#: in the ``AlgorithmName`` Literal of :mod:`inwheel.optimize_spec`, which a test keeps equal).
REGISTRY: dict[str, str] = {
    "anneal": "inwheel.optimize.anneal:AdaptiveAnnealing",
    "cmaes": "inwheel.optimize.cmaes:CMAES",
    "de": "inwheel.optimize.de:DifferentialEvolution",
    "gradient": "inwheel.optimize.gradient:GradientAlgorithm",
}
#: the algorithms whose evaluations carry derivatives (``Algorithm.wants_gradient``)
GRADIENT_ALGORITHMS = frozenset({"gradient"})


def wants_gradient(name: str) -> bool:
    """Whether algorithm ``name`` needs the derivatives with every evaluation."""
    return name in GRADIENT_ALGORITHMS


def make_algorithm(name: str, n: int, start: FloatArray, seed: int,
                   options: Mapping[str, Any] | None = None) -> Algorithm:
    """The algorithm registered as ``name`` (:data:`REGISTRY`) for an n-dimensional unit
    box."""
    if name not in REGISTRY:
        raise InputError(f"unknown algorithm {name!r}; available: {', '.join(REGISTRY)}",
                         "optimize.algorithm")
    module, cls = REGISTRY[name].split(":")
    algorithm: Algorithm = getattr(importlib.import_module(module), cls)(n, start, seed,
                                                                         options)
    return algorithm


def minimize(fn: Any, algorithm: Algorithm, max_evaluations: int) -> tuple[FloatArray, float, int]:
    """Drive ``algorithm`` on a plain function of a unit-box point (tests, quick use):
    returns (best point, best cost, evaluations)."""
    best_u, best_c, count = algorithm.start.copy(), np.inf, 0
    while count < max_evaluations and algorithm.stopped is None:
        batch = algorithm.ask()
        U = batch[: max_evaluations - count]
        c = np.array([float(fn(u)) for u in U])
        count += len(U)
        i = int(np.argmin(c))
        if c[i] < best_c:
            best_u, best_c = U[i].copy(), float(c[i])
        if len(U) < len(batch):
            break
        algorithm.tell(U, c)
    algorithm.close()
    return best_u, best_c, count
