"""The beam-model solves the requirements need beyond :func:`inwheel.analyze`: the wheel at a
given force or hub travel and load angle, its signed fibre stresses, its deformed springs with
their section heights, a displacement-controlled ramp, and the load with a stopper.

Conventions (those of :mod:`inwheel.solvers.beam`): mm, N, MPa; the rim is fixed, the hub
moves; a load angle ``offset_deg`` turns the load direction from the design's
``load.direction`` (the same offsets as ``WheelResponse.angles_deg``). Travel and force are
along the load direction; the hub is free across it (and free or locked in rotation as the
design's ``load.hub_rotation``).

Signed fibre stress at each element end: σ = N/A ± m/W with A = B·H and W = B·H²/6 at the
end's node, and m the internal bending moment (M1 at the first end, −M2 at the second, with
the local end moments of :mod:`inwheel.beam.kernels`); max |σ| over both fibres is the beam
solver's reported stress |N|/A + |m|/W.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import InitVar, dataclass, field

import numpy as np
from numpy.typing import NDArray

from inwheel.beam import BeamModel, HubLoad, HubSolution, solve_wheel
from inwheel.design import Design
from inwheel.errors import ConvergenceError
from inwheel.geometry import rotation
from inwheel.solvers import Prepared
from inwheel.solvers import beam as beam_solver

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class State:
    """One converged wheel state. ``travel_mm``/``force_N``: along the load direction (the
    springs' resultant balancing the load); ``hub_mm`` (ux, uy) in the wheel frame;
    ``fibre_MPa`` (N_SPK, n_elements, 2 ends, 2 fibres) signed fibre stress."""

    offset_deg: float
    travel_mm: float
    force_N: float
    hub_mm: FloatArray
    fibre_MPa: FloatArray
    solution: HubSolution

    @property
    def peak_MPa(self) -> float:
        return float(np.max(np.abs(self.fibre_MPa)))

    @property
    def hub_move_mm(self) -> float:
        """The hub centre's total displacement (mm)."""
        return float(math.hypot(self.hub_mm[0], self.hub_mm[1]))


@dataclass
class Probe:
    """The beam model of ``design``, solved on demand (solves at a force or a travel are
    cached by value and load angle). ``given``: the design already prepared for the beam
    solver (the optimizer's evaluation), else it is prepared here."""

    design: Design
    given: InitVar[Prepared | None] = None
    prepared: Prepared = field(init=False)
    _cache: dict[tuple[float, float], State] = field(init=False, default_factory=dict)
    _tcache: dict[tuple[float, float], State] = field(init=False, default_factory=dict)

    def __post_init__(self, given: Prepared | None) -> None:
        self.prepared = given if given is not None and given.design == self.design else \
            beam_solver.prepare(self.design)

    @property
    def model(self) -> BeamModel:
        model: BeamModel = self.prepared.model
        return model

    @property
    def n_spokes(self) -> int:
        return self.design.wheel.n_spokes

    @property
    def elements(self) -> int:
        return int(self.model.n_elements)

    @property
    def label(self) -> str:
        """The model that computed a row."""
        return f"beam ({self.elements} elements/spring)"

    def _solve(self, load: HubLoad, unit: str, scale: float, steps: int | None = None,
               start: State | None = None) -> HubSolution:
        d = self.design
        return solve_wheel(self.model, d.wheel.n_spokes, load,
                           steps=steps or d.solver.steps,
                           max_iterations=d.solver.max_iterations,
                           tolerance=d.solver.tolerance, max_cuts=d.solver.max_cuts,
                           length_scale=d.wheel.rim_radius, load_unit=unit,
                           load_scale=scale, start=None if start is None else start.solution)

    def _state(self, sol: HubSolution, offset: float) -> State:
        m = self.model
        f = sol.element_forces  # (N_SPK, n, 3): N, M1, M2
        h1, h2 = m.H_nodes[:-1], m.H_nodes[1:]
        b = m.B
        ax1, ax2 = f[..., 0] / (b * h1), f[..., 0] / (b * h2)
        be1, be2 = f[..., 1] * 6.0 / (b * h1**2), -f[..., 2] * 6.0 / (b * h2**2)
        fibre = np.stack([np.stack([ax1 + be1, ax1 - be1], axis=-1),
                          np.stack([ax2 + be2, ax2 - be2], axis=-1)], axis=-2)
        return State(offset, float(sol.z[0]), float(sol.z_force[0]), sol.hub[:2].copy(),
                     fibre, sol)

    def _direction(self, offset_deg: float) -> float:
        return math.radians(self.design.load.direction + offset_deg)

    def at_force(self, force_N: float, offset_deg: float = 0.0,
                 start: State | None = None) -> State:
        """The wheel under ``force_N`` along the load direction turned by ``offset_deg``."""
        key = (float(force_N), float(offset_deg))
        if key not in self._cache:
            free = self.design.load.hub_rotation == "free"
            load = HubLoad.force(self._direction(offset_deg), force_N, free)
            self._cache[key] = self._state(
                self._solve(load, "N", abs(force_N), start=start), offset_deg)
        return self._cache[key]

    def at_travel(self, travel_mm: float, offset_deg: float = 0.0,
                  start: State | None = None) -> State:
        """The wheel with the hub moved ``travel_mm`` along the load direction (free across)."""
        key = (float(travel_mm), float(offset_deg))
        if key not in self._tcache:
            free = self.design.load.hub_rotation == "free"
            load = HubLoad.displacement(self._direction(offset_deg), travel_mm, free)
            self._tcache[key] = self._state(
                self._solve(load, "mm", abs(travel_mm), start=start), offset_deg)
        return self._tcache[key]

    def iter_ramp(self, travel_mm: float, offset_deg: float = 0.0, steps: int = 20
                  ) -> Iterator[State]:
        """The states of :meth:`ramp`, one at a time (a caller that stops early saves the
        remaining solves)."""
        prev: State | None = None
        for i in range(1, steps + 1):
            try:
                prev = self.at_travel(travel_mm * i / steps, offset_deg, start=prev)
            except ConvergenceError:
                return
            yield prev

    def ramp(self, travel_mm: float, offset_deg: float = 0.0, steps: int = 20
             ) -> list[State]:
        """States at ``travel_mm`` × i/steps, i = 1 … steps (each started from the previous
        one). A solve that does not converge ends the ramp early (the states so far)."""
        return list(self.iter_ramp(travel_mm, offset_deg, steps))

    def centerlines(self, state: State | None) -> FloatArray:
        """Every spring's centreline (N_SPK, n+1, 2) in the wheel frame, deformed at ``state``
        (None: unloaded)."""
        m = self.model
        betas = self.prepared.geometry.spoke_angles()
        if state is None:
            return np.stack([m.X0 @ rotation(b).T for b in betas])
        d = state.solution.d
        return np.stack([(m.X0 + d[k, :, :2]) @ rotation(b).T for k, b in enumerate(betas)])

    @property
    def heights_mm(self) -> FloatArray:
        """Section height at every node (n+1,)."""
        return np.asarray(self.model.H_nodes, dtype=float)


def energy_J(states: list[State]) -> float:
    """∫ F dδ from the unloaded wheel along ``states`` (a ramp), trapezoids, in J."""
    t = np.concatenate([[0.0], [s.travel_mm for s in states]])
    f = np.concatenate([[0.0], [s.force_N for s in states]])
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t))) / 1000.0


@dataclass(frozen=True)
class Loaded:
    """The springs under a force with a stopper: ``state`` (the springs' state), ``travel_mm``,
    ``spring_force_N`` (what the springs carry), ``stopper_force_N`` (the rest), ``engaged``."""

    state: State
    travel_mm: float
    spring_force_N: float
    stopper_force_N: float
    engaged: bool


def with_stopper(probe: Probe, force_N: float, offset_deg: float, gap_mm: float | None,
                 stopper_stiffness: float) -> Loaded:
    """The wheel under ``force_N`` with a stopper that engages at ``gap_mm`` of hub travel:
    rigid (``stopper_stiffness`` 0: the springs stay at the gap) or linear (F = F_springs(δ) +
    k (δ − gap), δ found by bisection on the springs' displacement-controlled solves)."""
    if gap_mm is None:
        s = probe.at_force(force_N, offset_deg)
        return Loaded(s, s.travel_mm, s.force_N, 0.0, False)
    at_gap = probe.at_travel(gap_mm, offset_deg)
    if force_N <= at_gap.force_N:
        s = probe.at_force(force_N, offset_deg)
        return Loaded(s, s.travel_mm, s.force_N, 0.0, False)
    if stopper_stiffness <= 0.0:
        return Loaded(at_gap, gap_mm, at_gap.force_N, force_N - at_gap.force_N, True)
    k = stopper_stiffness
    lo, hi = gap_mm, gap_mm + (force_N - at_gap.force_N) / k  # springs add: δ < hi
    s_lo = at_gap
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        s = probe.at_travel(mid, offset_deg, start=s_lo)
        if s.force_N + k * (mid - gap_mm) > force_N:
            hi = mid
        else:
            lo, s_lo = mid, s
        if hi - lo < 1e-7 * max(1.0, gap_mm):
            break
    s = probe.at_travel(lo, offset_deg, start=s_lo)
    return Loaded(s, lo, s.force_N, force_N - s.force_N, True)
