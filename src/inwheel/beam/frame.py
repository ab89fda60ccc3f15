"""A single spring clamped at its first node and loaded at its last: the building block for
the closed-form tests (cantilever, elastica, end moment, buckling) and for the Castigliano
designer's comparison. It reuses the wheel solver: the last node is the "hub" (a rigid body
whose centre sits on that node), one spring, rotation free."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from inwheel.beam.model import from_nodes
from inwheel.beam.solve import HubLoad, HubSolution, solve_wheel

FloatArray = NDArray[np.float64]


class SpringSolution:
    """Result of :func:`solve_spring`: ``displacements`` (n+1, 3) = (ux, uy, rotation) per
    node, ``element_forces`` (n, 3) = (N, M1, M2), ``tip_stiffness`` (3, 3) the tangent at
    the tip, and ``solution`` the underlying :class:`HubSolution`."""

    def __init__(self, sol: HubSolution) -> None:
        self.solution = sol
        self.displacements: FloatArray = sol.d[0]
        self.element_forces: FloatArray = sol.element_forces[0]
        self.tip_stiffness: FloatArray = sol.tangent


def solve_spring(points: ArrayLike, EA: ArrayLike, EI: ArrayLike, GAs: ArrayLike | None = None,
                 end_load: tuple[float, float, float] = (0.0, 0.0, 0.0), n_steps: int = 1,
                 tolerance: float = 1e-10, max_iterations: int = 40) -> SpringSolution:
    """Large-deflection solve of a beam through ``points`` (n+1, 2) mm, clamped at the first
    node, with a dead load (Fx N, Fy N, M N·mm) on the last node. EA, EI, GAs per element (n,)
    or scalars; GAs None → Euler–Bernoulli."""
    X = np.asarray(points, dtype=float)
    tip = X[-1].copy()
    Xs = X - tip  # the "hub" centre sits on the tip node
    model = from_nodes(Xs, np.asarray(EA, float), np.asarray(EI, float),
                       None if GAs is None else np.asarray(GAs, float))
    load = HubLoad(0.0, (False, False, False), (float(end_load[0]), float(end_load[1]),
                                                 float(end_load[2])))
    L = float(np.sum(model.L0))
    sol = solve_wheel(model, 1, load, steps=n_steps, tolerance=tolerance,
                      max_iterations=max_iterations, length_scale=L, max_cuts=20)
    return SpringSolution(sol)
