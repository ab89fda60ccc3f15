"""CMA-ES (Hansen's ``cma`` package) behind ask/tell, with IPOP restarts.

The search runs in the unit box with ``cma``'s bound transform (a smooth map onto [0, 1], so
every point asked is inside the box). Sampling draws its normals from our seeded
``numpy.random.Generator`` (``cma``'s ``randn`` option), so a run never touches numpy's
global random state and the same seed gives the same run. When ``cma`` reports convergence
(tolfun, tolx, stagnation, ...) the strategy restarts from a random point with twice the
population (IPOP-CMA-ES, Auger & Hansen 2005) until the budget ends; ``restarts = 0`` stops
instead.

Options (``[optimize.options]``): ``sigma0`` (initial step in the unit box, default 0.25),
``popsize`` (default cma's 4 + 3 ln n), ``restarts`` (default 9), ``tolfun`` (default 1e-9),
``tolx`` (default 1e-7).

One free variable: ``cma`` needs at least two dimensions (in one it fails inside its bound
handling, "not yet initialized (dimension needed)"), so a one-variable problem runs with a
second, idle coordinate that the cost never sees (the points asked are the first column).
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from inwheel.errors import InputError, MissingDependencyError
from inwheel.optimize.algorithm import Algorithm, FloatArray

log = logging.getLogger(__name__)


class CMAES(Algorithm):
    name = "cmaes"

    def __init__(self, n: int, start: FloatArray, seed: int,
                 options: Mapping[str, Any] | None = None) -> None:
        super().__init__(n, start, seed, options)
        self._check_options({"sigma0", "popsize", "restarts", "tolfun", "tolx"})
        try:
            import cma  # noqa: F401
        except ImportError:  # pragma: no cover - depends on the environment
            raise MissingDependencyError(
                "the cmaes algorithm needs the cma package: pip install 'inwheel[optimize]'"
            ) from None
        self.rng = np.random.default_rng(seed)
        self.sigma0 = self._option("sigma0", 0.25, lo=0.0, lo_open=True)
        self.popsize0 = self._option("popsize", 4 + int(3 * np.log(max(n, 1))), int, lo=2)
        r = self.options.get("restarts", 9)
        if isinstance(r, bool) or not isinstance(r, int) or r < 0:
            raise InputError(f"must be a whole number >= 0, got {r!r}",
                             "optimize.options.restarts")
        self.max_restarts = r
        self.tolfun = self._option("tolfun", 1e-9, lo=0.0)
        self.tolx = self._option("tolx", 1e-7, lo=0.0)
        self.restarts = 0
        self._dim = max(self.n, 2)  # cma needs >= 2 dimensions: one idle coordinate for n = 1
        self._stopped: str | None = None
        try:
            self._es = self._new(self.start, self.popsize0)
        except (ValueError, TypeError) as exc:     # cma's own checks of the options
            raise InputError(f"cma rejects the options: {exc}", "optimize.options") from None
        self._asked: list[FloatArray] | None = None

    def _randn(self, *shape: int) -> FloatArray:
        return self.rng.standard_normal(shape)

    def _new(self, x0: FloatArray, popsize: int) -> Any:
        import cma

        opts = {"bounds": [0.0, 1.0], "popsize": popsize, "seed": np.nan,
                "randn": self._randn, "verbose": -9, "verb_disp": 0, "verb_log": 0,
                "tolfun": self.tolfun, "tolx": self.tolx, "CMA_diagonal": False}
        # x0 strictly inside: the bound transform is flat at the bounds
        x0 = np.clip(np.concatenate([x0, np.full(self._dim - len(x0), 0.5)]), 0.02, 0.98)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return cma.CMAEvolutionStrategy(list(x0), self.sigma0, opts)

    def ask(self) -> FloatArray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            xs = self._es.ask()
        self._asked = xs
        return np.clip(np.array(xs, dtype=float)[:, : self.n], 0.0, 1.0)

    def tell(self, points: FloatArray, costs: FloatArray) -> None:
        if self._asked is None:
            raise RuntimeError("tell() without ask()")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._es.tell(self._asked, [float(c) for c in costs])
            stop = self._es.stop()
        self._asked = None
        if stop:
            reason = ", ".join(f"{k}={v}" for k, v in stop.items())
            if self.restarts >= self.max_restarts:
                self._stopped = f"converged ({reason})"
                return
            self.restarts += 1
            pop = self.popsize0 * 2**self.restarts
            log.info("cma-es restart %d (%s), popsize %d", self.restarts, reason, pop)
            self._es = self._new(self.rng.uniform(0.0, 1.0, self.n), pop)

    @property
    def stopped(self) -> str | None:
        return self._stopped
