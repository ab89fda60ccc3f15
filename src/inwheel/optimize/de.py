"""Differential evolution: scipy's ``differential_evolution`` itself, driven through ask/tell.

scipy runs its own loop and calls a map-like ``workers`` callable once per generation with
the whole population (``updating = "deferred"``). We hand it a map that passes the batch out
through :meth:`ask` and waits for :meth:`tell` (the thread bridge
:class:`inwheel.optimize.algorithm.ScipyLoop`, shared with the gradient algorithm), so the
sequence of points is exactly scipy's for the seed (no re-implementation to keep faithful).
Stopping early (budget) raises inside the map, which ends scipy's loop and the thread.

Options: ``popsize`` (scipy's multiplier: population = popsize·n, default 15), ``strategy``
(default "best1bin"), ``mutation`` (default [0.5, 1.0], dithering), ``recombination``
(default 0.7), ``tol``/``atol`` (scipy's convergence test, defaults 0.01 / 0), ``init``
(default "latinhypercube"). No final L-BFGS-B polish: it would spend finite-difference
gradients on a cost whose stress term is not smooth.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from inwheel.errors import InputError
from inwheel.optimize.algorithm import FloatArray, ScipyLoop

log = logging.getLogger(__name__)

STRATEGIES = ("best1bin", "best1exp", "rand1bin", "rand1exp", "rand2bin", "rand2exp",
              "randtobest1bin", "randtobest1exp", "currenttobest1bin", "currenttobest1exp",
              "best2bin", "best2exp")
INITS = ("latinhypercube", "sobol", "halton", "random")


class DifferentialEvolution(ScipyLoop):
    name = "de"
    thread_name = "inwheel-de"

    def __init__(self, n: int, start: FloatArray, seed: int,
                 options: Mapping[str, Any] | None = None) -> None:
        super().__init__(n, start, seed, options)
        self._check_options({"popsize", "strategy", "mutation", "recombination", "tol",
                             "atol", "init"})
        self.popsize = self._option("popsize", 15, int)
        self.strategy = self._choice("strategy", "best1bin", STRATEGIES)
        self.mutation = self._mutation()
        self.recombination = self._option("recombination", 0.7, lo=0.0, hi=1.0)
        self.tol = self._option("tol", 0.01, lo=0.0)
        self.atol = self._option("atol", 0.0, lo=0.0)
        self.init = self._choice("init", "latinhypercube", INITS)

    def _choice(self, key: str, default: str, allowed: tuple[str, ...]) -> str:
        v = self.options.get(key, default)
        if v not in allowed:
            raise InputError(f"must be one of {', '.join(allowed)}, got {v!r}",
                             f"optimize.options.{key}")
        return str(v)

    def _mutation(self) -> float | tuple[float, float]:
        """scipy's mutation: F in [0, 2), or (min, max) with 0 <= min <= max < 2 (dither)."""
        v = self.options.get("mutation", (0.5, 1.0))
        vals = list(v) if isinstance(v, list | tuple) else [v]
        ok = len(vals) in (1, 2) and all(
            isinstance(a, int | float) and not isinstance(a, bool) and 0.0 <= a < 2.0
            for a in vals) and (len(vals) == 1 or vals[0] <= vals[1])
        if not ok:
            raise InputError(f"must be a number in [0, 2) or [min, max] with 0 <= min <= max "
                             f"< 2, got {v!r}", "optimize.options.mutation")
        if isinstance(v, list | tuple):
            return (float(vals[0]), float(vals[-1]))
        return float(vals[0])

    # the scipy side -----------------------------------------------------------------------
    def _map(self, func: Any, iterable: Iterable[Any]) -> list[float]:
        X = np.array([np.asarray(x, dtype=float) for x in iterable])
        return [float(c) for c in self._exchange(X)]

    def _search(self) -> str:
        from scipy.optimize import differential_evolution

        res = differential_evolution(
            lambda x: 0.0, [(0.0, 1.0)] * self.n, strategy=self.strategy,
            maxiter=10**9, popsize=self.popsize, tol=self.tol, atol=self.atol,
            mutation=self.mutation, recombination=self.recombination,
            rng=np.random.default_rng(self.seed), polish=False, init=self.init,
            updating="deferred", workers=self._map, x0=self.start)
        return f"converged ({res.message})"

    def tell(self, points: FloatArray, costs: FloatArray) -> None:
        self._answer(np.asarray(costs, dtype=float))
