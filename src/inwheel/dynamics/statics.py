"""Static equilibrium of the mechanism wheel, its small-load hub stiffness, and the hand value.

Equilibrium (rim held at Ω = 0): stationary total potential V(q) = V_gravity + V_knees − F·x_hub
on the constraint manifold, i.e. the KKT system ``∇V + Φ_qᵀλ = 0, Φ = 0``, solved by Newton's
method with an analytic tangent ``K_T = ∇²V + Σ λ_j ∇²Φ_j`` and load stepping.

Small-load stiffness: the tangent stiffness reduced to the hub's (X, Y, Ψ) by the velocity
map Z (q̇ = Z ż): ``K3 = Zᵀ K_T Z``. With a torque-free hub (``free``) Ψ is condensed out; with
a ``locked`` hub (Ψ = 0, as a brake or the thesis's ANSYS hub tie) it is dropped.

Hand calculation by virtual work (docs/theory/mechanism.md): at the unloaded, gravity-free
centred state a hub displacement δx changes chain i's pin distance by δd_i = −u_i·δx and its
knee angle by δθ_i = θ'(d_i)·δd_i with θ'(d) = −d / (l1 l2 sin θ); the knee springs store
½k Σ δθ_i², so ``K_hand = k Σ θ'(d_i)² u_i u_iᵀ`` (= N/2 · k θ'² · I for N ≥ 3 chains).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from inwheel.dynamics.equations import IOMEGA, IPSI, IX, IY, Equations, equations
from inwheel.dynamics.mechanism import Mechanism, json_key
from inwheel.errors import ConvergenceError, InputError

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
HubRotation = Literal["free", "locked"]
#: the most load increments of a static solve by default (one per 10 N up to 5 kN)
MAX_STEPS = 500


@dataclass(frozen=True)
class StaticSolution:
    """A static equilibrium under hub force ``load_N`` (fx, fy), rim held at Ω = 0.

    ``q`` (n,) the configuration (mixed units: m and rad); ``lam_N`` the constraint
    multipliers; ``x_m``, ``y_m`` hub displacement; ``psi_rad`` hub rotation;
    ``knee_angles_rad`` (N,); ``stiffness_N_per_m`` (2, 2) the small-load hub stiffness about
    this state (rows/cols X, Y); ``stiffness_hub3`` (3, 3) the (X, Y, Ψ) tangent stiffness
    (mixed units: N/m, N/rad, N·m/rad, hence a plain name); ``stable``: the reduced tangent
    stiffness is positive (semi-)definite; ``min_eig`` its smallest eigenvalue (mixed units,
    m- and rad-based); ``iterations`` Newton iterations.
    """

    mechanism: Mechanism
    load_N: tuple[float, float] = field(metadata=json_key("load"))
    hub_rotation: HubRotation
    q: FloatArray
    lam_N: FloatArray = field(metadata=json_key("lam"))
    x_m: float = field(metadata=json_key("x"))
    y_m: float = field(metadata=json_key("y"))
    psi_rad: float = field(metadata=json_key("psi"))
    knee_angles_rad: FloatArray = field(metadata=json_key("knee_angles"))
    stiffness_N_per_m: FloatArray = field(metadata=json_key("stiffness"))
    stiffness_hub3: FloatArray
    stable: bool
    min_eig: float
    iterations: int


@dataclass(frozen=True)
class HandStiffness:
    """Virtual-work small-load stiffness at the centred unloaded gravity-free state.

    ``stiffness_N_per_m`` (2, 2); ``chain_stiffness_N_per_m``: k θ'(d)² of one chain along its
    pins; ``dtheta_dd_rad_per_m``: θ'(d); ``pin_distance_m``: d.
    """

    stiffness_N_per_m: FloatArray
    chain_stiffness_N_per_m: float
    dtheta_dd_rad_per_m: float
    pin_distance_m: float


def hand_stiffness(mech: Mechanism) -> HandStiffness:
    """K = k Σ θ'(d)² u uᵀ (module docstring), the knee springs' virtual work."""
    l1, l2 = mech.link1_length, mech.link2_length
    d = mech.rim_radius - mech.hub_radius
    ck = (d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    theta = math.acos(ck)
    dth = -d / (l1 * l2 * math.sin(theta))
    kc = mech.knee_stiffness * dth**2
    K = np.zeros((2, 2))
    for i in range(mech.chains):
        u = np.array([math.cos(2 * math.pi * i / mech.chains),
                      math.sin(2 * math.pi * i / mech.chains)])
        K += kc * np.outer(u, u)
    return HandStiffness(K, kc, dth, d)


class _Statics:
    def __init__(self, eq: Equations, hub_rotation: HubRotation) -> None:
        self.eq = eq
        self.locked = hub_rotation == "locked"
        n = eq.n
        extra = [IOMEGA] + ([IPSI] if self.locked else [])
        self.extra = extra
        self.m = 2 * eq.n_chains + len(extra)
        self.n = n

    def parts(self, q: FloatArray, lam: FloatArray,
              load: tuple[float, float]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        eq = self.eq
        kin = eq.kinematics(q)
        Qs = eq.forces(q, np.zeros(self.n), load, kin, damping=False)
        J = eq.closure_jacobian(kin)
        phi = eq.closure(q, kin)
        for idx in self.extra:
            row = np.zeros((1, self.n))
            row[0, idx] = 1.0
            J = np.vstack([J, row])
            phi = np.r_[phi, q[idx]]
        R = -Qs + J.T @ lam
        nc = 2 * eq.n_chains
        w = np.zeros((eq.n_points, 2))
        w[:, 1] = -eq.gravity_force  # m g
        w[eq.sl_end] += lam[:nc].reshape(-1, 2)
        KT = eq.point_hessian(q, w)
        KT[eq.knees, eq.knees] += eq.mech.knee_stiffness
        return R, phi, J, KT


def static_equilibrium(mech: Mechanism, load: tuple[float, float] = (0.0, 0.0), *,
                       hub_rotation: HubRotation = "free", steps: int | None = None,
                       tol: float = 1e-10, max_iter: int = 50) -> StaticSolution:
    """Static equilibrium under hub force ``load`` = (fx, fy) N (fy < 0 is down).

    Load stepping in ``steps`` increments (default: one per 10 N of load and weight, at least
    1 and at most :data:`MAX_STEPS`, growing while Newton converges); Newton per
    step; a failed step is halved up to 6 times before :class:`ConvergenceError`.
    """
    if hub_rotation not in ("free", "locked"):
        raise InputError(f"must be 'free' or 'locked', got {hub_rotation!r}", "hub_rotation")
    eq = equations(mech)
    st = _Statics(eq, hub_rotation)
    fx, fy = float(load[0]), float(load[1])
    fmag = math.hypot(fx, fy) + mech.gravity * mech.total_mass()
    if steps is None:  # at most MAX_STEPS: a heavy part or a large load must not take minutes
        steps = min(MAX_STEPS, max(1, int(math.ceil(fmag / 10.0))))
    q = eq.assemble()
    lam = np.zeros(st.m)
    s_done, ds = 0.0, 1.0 / steps
    total_it = 0
    scale = max(1.0, fmag) * mech.rim_radius
    while s_done < 1.0 - 1e-12:
        s_try = min(1.0, s_done + ds)
        lf = (fx * s_try, fy * s_try)
        g_scale = s_try
        ok, q_new, lam_new, it = _newton(st, q, lam, lf, g_scale, tol * scale, max_iter)
        total_it += it
        if ok:
            q, lam, s_done = q_new, lam_new, s_try
            ds = min(ds * 1.5, 1.0 / steps * 4)
        else:
            ds /= 2.0
            if ds < 1.0 / steps / 64:
                raise ConvergenceError(
                    f"static equilibrium not found beyond {s_done:.3g} of the load "
                    f"({fx * s_done:.4g}, {fy * s_done:.4g}) N: the mechanism probably "
                    "reaches a straight or folded chain (its load capacity)",
                    last_converged=s_done, last_converged_load=math.hypot(fx, fy) * s_done)
    R, phi, J, KT = st.parts(q, lam, (fx, fy))
    K3, Kxy, min_eig = _reduced_stiffness(eq, st, q, KT)
    return StaticSolution(
        mech, (fx, fy), hub_rotation, q, lam, float(q[IX]), float(q[IY]), float(q[IPSI]),
        q[eq.knees].copy(), Kxy, K3, bool(min_eig > -1e-9 * max(1.0, abs(K3).max())),
        min_eig, total_it)


def _newton(st: _Statics, q: FloatArray, lam: FloatArray, load: tuple[float, float],
            g_scale: float, tol: float, max_iter: int) -> tuple[bool, FloatArray, FloatArray,
                                                                int]:
    """Newton on the KKT system; gravity scaled by ``g_scale`` during load stepping."""
    eq = st.eq
    # gravity scaling is applied by temporarily scaling the point gravity forces
    g0 = eq.gravity_force
    eq.gravity_force = g0 * g_scale
    try:
        n, m = st.n, st.m
        for it in range(1, max_iter + 1):
            R, phi, J, KT = st.parts(q, lam, load)
            res = max(float(np.max(np.abs(R))) * eq.mech.rim_radius,
                      float(np.max(np.abs(phi))) * 1e3)
            if res < tol:
                kn = eq.mech.knee_sign * q[eq.knees]
                if np.any(kn < 1e-3) or np.any(kn > math.pi - 1e-3):
                    return False, q, lam, it  # passed a straight/folded chain: not this branch
                return True, q, lam, it
            K = np.zeros((n + m, n + m))
            K[:n, :n] = KT
            K[:n, n:] = J.T
            K[n:, :n] = J
            rhs = -np.r_[R, phi]
            # least squares: the free hub's rotation has ~zero stiffness about a symmetric
            # state (radial chains), which makes K singular there; lstsq takes the
            # minimum-norm step, leaving Ψ where it is in that null direction
            dx = np.linalg.lstsq(K, rhs, rcond=1e-13)[0]
            dq = dx[:n]
            step = float(np.max(np.abs(dq[[IX, IY]]))) if n else 0.0
            lim = 0.05 * eq.mech.rim_radius
            if step > lim:
                dx *= lim / step
            q = q + dx[:n]
            lam = lam + dx[n:]
        return False, q, lam, max_iter
    finally:
        eq.gravity_force = g0


def _hub_map(eq: Equations, q: FloatArray, locked: bool) -> FloatArray:
    """Z (n, 3): q̇ for unit Ẋ, Ẏ, Ψ̇ (Ω̇ = 0) satisfying the closure."""
    Z = np.zeros((eq.n, 3))
    for j in range(3):
        zd = np.zeros(4)
        zd[j] = 1.0
        Z[:, j] = eq.independent_velocity(q, zd)
    return Z


def _reduced_stiffness(eq: Equations, st: _Statics, q: FloatArray,
                       KT: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    Z = _hub_map(eq, q, st.locked)
    K3 = Z.T @ KT @ Z
    K3 = 0.5 * (K3 + K3.T)
    if st.locked:
        Kxy = K3[:2, :2].copy()
        min_eig = float(np.min(np.linalg.eigvalsh(Kxy)))
    else:
        kpp = K3[2, 2]
        kxp = K3[:2, 2]
        # reference scale of the hub's translational stiffness, m² to compare with N·m/rad
        ref = float(np.max(np.abs(K3[:2, :2]))) * eq.mech.hub_radius**2
        if abs(kpp) > 1e-9 * ref:
            Kxy = K3[:2, :2] - np.outer(kxp, kxp) / kpp
        else:
            if np.max(np.abs(kxp)) * eq.mech.hub_radius > 1e-6 * ref:
                log.warning("the free hub has ~zero torsional stiffness coupled to translation:"
                            " the small-load translational stiffness is not defined")
            Kxy = K3[:2, :2].copy()
        D = np.diag([1.0, 1.0, 1.0 / eq.mech.hub_radius])
        min_eig = float(np.min(np.linalg.eigvalsh(D @ K3 @ D)))
    return K3, Kxy, min_eig
