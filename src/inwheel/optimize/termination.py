"""When a run stops, and how far along it is (progress in [0, 1], for a progress bar).

A run stops at the first of: the evaluation budget spent; the wall-time budget spent (summed
over all sessions of a resumed run); an evaluation with cost ≤ ``target_cost``; the batch
holding the first evaluation that meets the targets (``stop_when_reached``); the algorithm
ending by itself. Evaluation counts and cost/target tests are deterministic, so a resumed run
stops where an uninterrupted one would; a wall-time stop is, by nature, not.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from inwheel.optimize.problem import Budget


@dataclass
class Termination:
    """Budget bookkeeping of one session. ``elapsed_before``: wall time of earlier sessions."""

    budget: Budget
    elapsed_before: float = 0.0
    t0: float = field(default_factory=time.perf_counter)

    @property
    def elapsed(self) -> float:
        return self.elapsed_before + time.perf_counter() - self.t0

    def remaining(self, done: int) -> int | None:
        """Evaluations still allowed (None: no count limit)."""
        if self.budget.evaluations is None:
            return None
        return max(0, self.budget.evaluations - done)

    def progress(self, done: int) -> float:
        p = 0.0
        if self.budget.evaluations:
            p = max(p, done / self.budget.evaluations)
        if self.budget.wall_s:
            p = max(p, self.elapsed / self.budget.wall_s)
        return min(1.0, p)

    def reason(self, done: int, best_cost: float, reached: bool) -> str | None:
        """Why to stop now, or None to go on."""
        b = self.budget
        if b.target_cost is not None and best_cost <= b.target_cost:
            return f"target cost {b.target_cost:g} reached"
        if b.stop_when_reached and reached:
            return "targets met (stop_when_reached)"
        if b.evaluations is not None and done >= b.evaluations:
            return f"evaluation budget ({b.evaluations}) spent"
        if b.wall_s is not None and self.elapsed >= b.wall_s:
            return f"wall-time budget ({b.wall_s:g} s) spent"
        return None

    def eta(self, done: int, done_this_session: int) -> float | None:
        """Estimated seconds to the end of the budget (None when unknown)."""
        el = time.perf_counter() - self.t0
        rates = []
        if self.budget.evaluations and done_this_session > 0:
            rates.append((self.budget.evaluations - done) * el / done_this_session)
        if self.budget.wall_s:
            rates.append(self.budget.wall_s - self.elapsed)
        return max(0.0, min(rates)) if rates else None
