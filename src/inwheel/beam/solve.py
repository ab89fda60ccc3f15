"""Newton–Raphson for the wheel: N identical springs between ground and one rigid hub.

The structure is exploited (DESIGN habit 4): the springs meet only at the hub, so each Newton
iteration assembles every spring in its own frame (spring k is spring 0 turned by 2πk/N, so one
reference mesh serves all), condenses it onto the 3 hub DOFs by banded elimination, sums the
3×3 condensed tangents, solves the 3-DOF hub problem, and back-substitutes each spring. This is
exactly Newton's method on the monolithic system (same iterates), at O(N·n) cost.

Loading is given in a frame turned by the load angle: components (a, p, ψ) = (along the load,
across it, hub rotation), each either prescribed (displacement mm / rotation rad) or loaded by a
force (N) / moment (N·mm). Load stepping with automatic step cutting; non-convergence raises
:class:`~inwheel.errors.ConvergenceError` naming the last converged load.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from inwheel.beam import kernels
from inwheel.beam.model import BeamModel
from inwheel.errors import ConvergenceError

FloatArray = NDArray[np.float64]
log = logging.getLogger(__name__)


@dataclass(frozen=True)
class HubLoad:
    """Hub loading in the frame turned by ``angle`` (rad from +x): components (a, p, ψ).
    ``prescribed[i]``: component i is a prescribed displacement/rotation, else a force/moment.
    ``values``: full-load values (mm or rad where prescribed, N or N·mm where loaded)."""

    angle: float
    prescribed: tuple[bool, bool, bool]
    values: tuple[float, float, float]

    @staticmethod
    def force(direction: float, value: float, hub_free: bool) -> HubLoad:
        """A force ``value`` (N) along ``direction`` (rad); hub rotation free or locked (0)."""
        return HubLoad(direction, (False, False, not hub_free), (value, 0.0, 0.0))

    @staticmethod
    def displacement(direction: float, value: float, hub_free: bool) -> HubLoad:
        """Hub displaced ``value`` (mm) along ``direction``; free across it."""
        return HubLoad(direction, (True, False, not hub_free), (value, 0.0, 0.0))

    @staticmethod
    def rotation(value: float) -> HubLoad:
        """Hub turned by ``value`` (rad), translation free (zero force)."""
        return HubLoad(0.0, (False, False, True), (0.0, 0.0, value))


@dataclass(frozen=True)
class StepRecord:
    """One converged load increment: load factor, Newton iterations, residual history."""

    load_factor: float
    iterations: int
    residuals: tuple[float, ...]


@dataclass(frozen=True)
class HubSolution:
    """A converged wheel solve (a solve that does not converge raises instead).

    ``hub``: hub motion (ux, uy mm; ψ rad), global. ``hub_force``: the springs' resultant on the
    hub that balances the load (Fx, Fy N; Mz N·mm), global. ``z``/``z_force``: the same in the
    load frame (a, p, ψ). ``tangent``: the wheel's condensed tangent stiffness (3×3, global;
    N/mm, N/rad, N·mm/rad) at the solution. ``d``: per spring (N, n+1, 3) nodal (u, v, θ) in
    the spring's own frame; ``element_forces``: (N, n, 3) local (N, M1, M2) in N and N·mm.
    ``path``: (k, 2) (travel along a in mm, force along a in N) at each converged increment,
    starting at (0, 0). ``steps``: the convergence history; ``cuts``: step halvings."""

    hub: FloatArray
    hub_force: FloatArray
    z: FloatArray
    z_force: FloatArray
    tangent: FloatArray
    d: FloatArray
    pin_rotations: FloatArray
    element_forces: FloatArray
    path: FloatArray
    steps: tuple[StepRecord, ...]
    cuts: int
    load: HubLoad
    iterations: int


def _rot3(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _with_load(z: FloatArray, z_force: FloatArray, loaded: NDArray[np.bool_]) -> bool:
    """Whether the hub moves with its load: the work of the ``loaded`` components (nonzero
    forces and moments, load frame; N·mm both) on the hub's motion, Σ z_i f_i, is positive.
    (Component by component it need not be: under a force and a moment together the hub may
    turn against the moment.) True without loaded components."""
    if not np.any(loaded):
        return True
    return float(np.sum(np.asarray(z)[loaded] * np.asarray(z_force)[loaded])) > 0.0


def solve_wheel(model: BeamModel, n_spokes: int, load: HubLoad, *, steps: int = 1,
                max_iterations: int = 30, tolerance: float = 1e-9, max_cuts: int = 12,
                length_scale: float | None = None, load_unit: str = "",
                load_scale: float = 1.0, spoke_angles: FloatArray | None = None,
                grow: bool = True, start: HubSolution | None = None) -> HubSolution:
    """Solve the wheel for ``load`` by Newton–Raphson with load stepping.

    ``length_scale`` (mm) converts moments to forces in the residual norm (default: the
    largest node radius). ``load_unit``/``load_scale`` only word the error message
    (the last converged load = factor × ``load_scale`` ``load_unit``). ``grow``: let the
    increment grow after quickly converged steps (off for evenly spaced curve points).
    ``start``: a converged solution of the same model (e.g. the previous wheel angle under the
    same load) to start Newton from at the full load — the path of a loaded wheel that rolls
    on. If Newton does not converge from there, or converges to an equilibrium with the hub
    moving against its load (another branch: the springs snapped through), the solve restarts
    from the unloaded state with ordinary load stepping.
    """
    n = model.n_elements
    m = model.n_dofs
    betas = (np.arange(n_spokes) * 2.0 * math.pi / n_spokes if spoke_angles is None
             else np.ascontiguousarray(spoke_angles, dtype=float))
    nk = len(betas)
    L = length_scale or float(np.max(np.hypot(model.X0[:, 0], model.X0[:, 1])))
    Q = _rot3(load.angle)
    pres = np.array(load.prescribed)
    free = ~pres
    vals = np.array(load.values, dtype=float)
    loaded = free & (vals != 0.0)  # force/moment components: the hub must move with them
    spring = model.spring
    state = kernels.make_state(nk, n)
    work = kernels.make_work(nk, n, m, max_iterations)
    d, phi_r, phi_h, H = state
    hub_int, history = work.hub_int, work.history
    # round-off floor of the residual: axial stiffness × rounding of the coordinates
    noise = 64.0 * np.finfo(float).eps * float(np.max(model.ka)) * L

    def newton(lam: float) -> tuple[bool, list[float]]:
        step = kernels.make_step(Q, pres, np.where(free, lam * vals, 0.0), lam * vals, L,
                                 tolerance, noise, max_iterations)
        status, its = kernels.wheel_newton(spring, betas, state, work, step)
        hist = history[: its + 1].tolist()
        log.debug("load factor %.4g: status %d after %d iterations, residuals %s", lam,
                  status, its, hist)
        return status == 1, hist

    lam = 0.0
    dlam = 1.0 / steps
    cuts = 0
    records: list[StepRecord] = []
    path = [(0.0, 0.0)]
    total_it = 0
    if start is not None and start.d.shape == d.shape:
        d[...] = start.d
        phi_r[...] = start.pin_rotations[:, 0]
        phi_h[...] = start.pin_rotations[:, 1]
        H[...] = start.hub
        ok, hist = newton(1.0)
        total_it += len(hist) - 1
        if ok and not _with_load(Q.T @ H, Q.T @ hub_int, loaded):
            # an equilibrium with the hub moving against its load: Newton jumped from the
            # previous angle's state onto another branch (springs snapped through), not the
            # loading path of this angle
            ok = False
            log.info("warm start reached an equilibrium against the load; solving from the "
                     "unloaded state")
        if ok:
            lam = 1.0
            records.append(StepRecord(1.0, len(hist) - 1, tuple(hist)))
            path.append((float((Q.T @ H)[0]), float((Q.T @ hub_int)[0])))
        else:
            log.info("warm start did not converge; solving from the unloaded state")
            d[...] = 0.0
            phi_r[...] = 0.0
            phi_h[...] = 0.0
            H[...] = 0.0
    while lam < 1.0 - 1e-14:
        trial = min(1.0, lam + dlam)
        saved = (d.copy(), phi_r.copy(), phi_h.copy(), H.copy())
        ok, hist = newton(trial)
        total_it += len(hist) - 1
        if ok and not _with_load(Q.T @ H, Q.T @ hub_int, loaded):
            # Newton jumped to an equilibrium against the load (springs snapped through to
            # another branch), not the next point of the loading path: a smaller step
            ok = False
            log.info("load factor %.4g: an equilibrium with the hub moving against the load",
                     trial)
        if ok:
            lam = trial
            records.append(StepRecord(lam, len(hist) - 1, tuple(hist)))
            zf = Q.T @ hub_int
            path.append((float((Q.T @ H)[0]), float(zf[0])))
            if grow and len(hist) - 1 <= 4:
                dlam = min(1.0, dlam * 1.5)
        else:
            d[...], phi_r[...], phi_h[...], H[...] = saved
            cuts += 1
            dlam *= 0.5
            log.info("no convergence at load factor %.4g; cutting the step to %.3g", trial,
                     dlam)
            if cuts > max_cuts:
                raise ConvergenceError(
                    f"the beam solve did not converge beyond {lam * load_scale:.4g} {load_unit}"
                    f" (load factor {lam:.4g} of 1) after {cuts - 1} step cuts; the wheel may "
                    "buckle or snap through there, or the mesh is too coarse",
                    last_converged=lam, last_converged_load=lam * load_scale)
    # the last Newton check assembled at the converged state: Kg, hub_int, fl are current
    return HubSolution(
        hub=H.copy(), hub_force=hub_int.copy(), z=Q.T @ H, z_force=Q.T @ hub_int,
        tangent=work.Kg.copy(), d=d.copy(), pin_rotations=np.stack([phi_r, phi_h], axis=1),
        element_forces=work.fl.copy(), path=np.array(path), steps=tuple(records), cuts=cuts,
        load=load, iterations=total_it)
