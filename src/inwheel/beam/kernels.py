"""Compiled kernels of the planar corotational beam (numba, cached on disk).

Element (Crisfield's planar corotational beam, Battini's notation). Node DOFs d = (u, v, θ).
Current chord: dx, dy, l, c = dx/l, s = dy/l; rigid rotation α = β − β0 from the initial chord
direction β0. Local deformation: u_l = l − L0, θ_l1 = θ1 − α, θ_l2 = θ2 − α (wrapped to
(−π, π], so total rotations may exceed 2π). Local constitution (exact for a uniform
Timoshenko element, Φ = 12EI/(κGA L0²)):

    N = EA/L0 u_l,   [M1, M2] = EI/(L0 (1+Φ)) [[4+Φ, 2−Φ], [2−Φ, 4+Φ]] [θ_l1, θ_l2]

Kinematics: r = ∂l/∂d = (−c, −s, 0, c, s, 0), z = (s, −c, 0, −s, c, 0), ∂α/∂d = z/l,
b1 = e3 − z/l, b2 = e6 − z/l. Internal force f = N r + M1 b1 + M2 b2 and the consistent tangent

    K = Bᵀ K_l B + (N/l) z zᵀ + ((M1 + M2)/l²)(r zᵀ + z rᵀ)

Derivation in docs/theory/beam.md. The spring assembly maps the end nodes to their masters
(pin rotations, hub motion) through rigid offsets, u = u_P + (R(φ) − I) a, with the second
derivative −f·R(φ)a added to the tangent, so the hub's finite rotation is exact.

Argument structure. The kernels take a few structured arguments instead of long positional
lists (docs/theory/beam.md, "Kernel arguments"):

* :class:`Spring` — the model, constant per design: spring 0's reference mesh (X0, L0, c0, s0),
  its local stiffness coefficients (ka, kb11, kb12) and its joints (rim_rev, hub_rev, a_r,
  a_h, P_h, Xc). :class:`~inwheel.beam.model.BeamModel` packs it once (``BeamModel.spring``).
  The spoke angles ``betas`` (N,) travel beside it: they belong to the wheel, not the spring.
* :class:`State` — what Newton updates: per spring the nodal state d, the pin rotations
  φ_r, φ_h, and the hub motion H.
* :class:`Work` — preallocated output and scratch arrays (the banded systems A, rhs, element
  forces fl, element fe/Ke, the 3×3 wheel system Kg/rg, the hub force, back-substitution
  vector, transformation scratch, residual history).
* :class:`Step` — one load level: load frame Q, prescribed mask and targets, free loads, and
  the Newton controls (length scale, tolerance, noise floor, iteration limit).

They are ``typing.NamedTuple`` classes of arrays (and a few scalars), not
``numba.experimental.structref``: a tuple is passed by value into compiled code, so inside the
kernels each field is a plain value and LLVM sees the same loops as with positional arrays (no
pointer to chase, no field reloaded through a meminfo; ``wheel_assemble`` measured within noise
of the positional version); the classes are module-level, so ``cache=True`` pickles them by
reference and the on-disk cache works as before; packing one from Python is a tuple
construction, where a structref needs a compiled constructor call (≈5 µs). Their one cost is
the call from Python: numba types a namedtuple argument field by field in Python, ≈7 µs more
per :func:`wheel_newton` call than the old 36 positional arguments — once per load level,
against the 0.5–10 ms of its Newton iterations. Every field must have the type the ``make_*``
constructors below give it (C-contiguous float64 arrays, Python bool/float/int scalars):
another type compiles another specialization (tests/beam/test_kernel_arguments.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

BAND = 6  # half bandwidth of a spring's reduced stiffness matrix


class Spring(NamedTuple):
    """The model of one spring (constant per design). Per node (n+1, 2): X0 reference
    positions (mm). Per element (n,): L0 chord length (mm), c0/s0 its direction cosines, ka
    (N/mm), kb11/kb12 (N·mm) the local stiffness coefficients. Joints: rim_rev/hub_rev
    revolute flags; a_r = X0[0] − rim pin, a_h = X0[n] − hub pin, P_h the hub pin, Xc = X0[n]
    (2,) mm, hub centre at the origin."""

    X0: FloatArray
    L0: FloatArray
    c0: FloatArray
    s0: FloatArray
    ka: FloatArray
    kb11: FloatArray
    kb12: FloatArray
    rim_rev: bool
    hub_rev: bool
    a_r: FloatArray
    a_h: FloatArray
    P_h: FloatArray
    Xc: FloatArray


class State(NamedTuple):
    """The unknowns of N springs: d (N, n+1, 3) nodal (u, v, θ) in each spring's own frame,
    phi_r/phi_h (N,) pin rotations (rad), H (3,) hub motion (hx, hy mm; ψ rad)."""

    d: FloatArray
    phi_r: FloatArray
    phi_h: FloatArray
    H: FloatArray


class Work(NamedTuple):
    """Outputs and scratch of N springs of n elements and m reduced DOFs. Outputs: A (N, m,
    BAND+1) upper-band tangents (condensed in place), rhs (N, m) residuals, fl (N, n, 3) local
    element forces (N, M1, M2), Kg (3, 3) / rg (3,) the condensed wheel tangent and residual,
    hub_int (3,) the springs' force on the hub, history the relative residual of each Newton
    iteration. Scratch: fe (n, 6), Ke (n, 6, 6) element force and tangent, x (m,) a spring's
    increment, T (6, 8) / idx (8,) an end element's DOF map."""

    A: FloatArray
    rhs: FloatArray
    fl: FloatArray
    fe: FloatArray
    Ke: FloatArray
    Kg: FloatArray
    rg: FloatArray
    hub_int: FloatArray
    x: FloatArray
    T: FloatArray
    idx: NDArray[np.int64]
    history: FloatArray


class Step(NamedTuple):
    """One load level for :func:`wheel_newton`. Q (3, 3): load frame (columns a, p, ψ);
    pres (3,) bool: prescribed components, with values ``target``; Fz (3,): the external load
    on the free components. L: length scale (mm) turning moments into forces in the residual
    norm; tolerance: relative residual; noise: the residual's round-off floor (N);
    max_iterations."""

    Q: FloatArray
    pres: NDArray[np.bool_]
    Fz: FloatArray
    target: FloatArray
    L: float
    tolerance: float
    noise: float
    max_iterations: int


def _f64(a: object) -> FloatArray:
    return np.ascontiguousarray(a, dtype=np.float64)


def make_spring(X0: object, L0: object, c0: object, s0: object, ka: object, kb11: object,
                kb12: object, rim_rev: bool, hub_rev: bool, a_r: object, a_h: object,
                P_h: object, Xc: object) -> Spring:
    """A :class:`Spring` with the field types the compiled kernels are specialised for."""
    return Spring(_f64(X0), _f64(L0), _f64(c0), _f64(s0), _f64(ka), _f64(kb11), _f64(kb12),
                  bool(rim_rev), bool(hub_rev), _f64(a_r), _f64(a_h), _f64(P_h), _f64(Xc))


def make_state(n_springs: int, n_elements: int) -> State:
    """The unloaded state (all zero) of ``n_springs`` springs."""
    return State(np.zeros((n_springs, n_elements + 1, 3)), np.zeros(n_springs),
                 np.zeros(n_springs), np.zeros(3))


def make_work(n_springs: int, n_elements: int, n_dofs: int, max_iterations: int = 0) -> Work:
    """Workspace for ``n_springs`` springs of ``n_elements`` elements and ``n_dofs`` reduced
    DOFs, with room for the residual history of ``max_iterations`` Newton iterations."""
    return Work(np.zeros((n_springs, n_dofs, BAND + 1)), np.zeros((n_springs, n_dofs)),
                np.zeros((n_springs, n_elements, 3)), np.zeros((n_elements, 6)),
                np.zeros((n_elements, 6, 6)), np.zeros((3, 3)), np.zeros(3), np.zeros(3),
                np.zeros(n_dofs), np.zeros((6, 8)), np.zeros(8, dtype=np.int64),
                np.zeros(max_iterations + 1))


def make_step(Q: object, prescribed: object, Fz: object, target: object, length_scale: float,
              tolerance: float, noise: float, max_iterations: int) -> Step:
    """A :class:`Step` with the field types the compiled kernels are specialised for."""
    return Step(_f64(Q), np.ascontiguousarray(prescribed, dtype=np.bool_), _f64(Fz),
                _f64(target), float(length_scale), float(tolerance), float(noise),
                int(max_iterations))


@njit(cache=True, error_model="numpy", boundscheck=False)
def _wrap(a: float) -> float:
    """a reduced to [−π, π] (no trigonometry: a multiple of 2π is subtracted)."""
    if -math.pi <= a <= math.pi:
        return a
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@njit(cache=True, error_model="numpy", boundscheck=False)
def to_spring_frame(cb, sb, V, out):
    """``out`` = the global hub vector V = (x, y, ψ) in a spring's frame turned by β
    (cb, sb = cos β, sin β): R(−β) on (x, y), ψ unchanged."""
    out[0] = cb * V[0] + sb * V[1]
    out[1] = -sb * V[0] + cb * V[1]
    out[2] = V[2]


@njit(cache=True, error_model="numpy", boundscheck=False)
def element_forces(X0, L0, c0, s0, ka, kb11, kb12, d, e):
    """(c, s, l, N, M1, M2) of element e for nodal state d (n+1, 3) and reference nodes X0
    (n+1, 2): the current chord's direction cosines and length, and the local forces (the
    kinematics of every residual: :func:`element_response` and the sensitivities' own)."""
    # chord = reference chord + relative displacement; the deformation measures are
    # formed from the (small) relative displacement so that round-off does not grow
    # with the coordinates' size or shrink with the element length
    X21 = X0[e + 1, 0] - X0[e, 0]
    Y21 = X0[e + 1, 1] - X0[e, 1]
    du = d[e + 1, 0] - d[e, 0]
    dv = d[e + 1, 1] - d[e, 1]
    dx = X21 + du
    dy = Y21 + dv
    ln = math.sqrt(dx * dx + dy * dy)
    c = dx / ln
    s = dy / ln
    # rigid rotation: l·sin α = c0·dv − s0·du (c0·Y21 − s0·X21 = 0), l·cos α = L0 + ...
    alpha = math.atan2(c0[e] * dv - s0[e] * du, L0[e] + c0[e] * du + s0[e] * dv)
    th1 = _wrap(d[e, 2] - alpha)
    th2 = _wrap(d[e + 1, 2] - alpha)
    ul = (2.0 * (X21 * du + Y21 * dv) + du * du + dv * dv) / (ln + L0[e])
    N = ka[e] * ul
    M1 = kb11[e] * th1 + kb12[e] * th2
    M2 = kb12[e] * th1 + kb11[e] * th2
    return c, s, ln, N, M1, M2


@njit(cache=True, error_model="numpy", boundscheck=False)
def element_response(X0, L0, c0, s0, ka, kb11, kb12, d, fe, Ke, fl):
    """Internal force fe (n, 6), tangent Ke (n, 6, 6) and local forces fl (n, 3) = (N, M1, M2)
    of every element, for nodal state d (n+1, 3) and reference nodes X0 (n+1, 2)."""
    n = L0.shape[0]
    for e in range(n):
        c, s, ln, N, M1, M2 = element_forces(X0, L0, c0, s0, ka, kb11, kb12, d, e)
        fl[e, 0] = N
        fl[e, 1] = M1
        fl[e, 2] = M2
        # r = (−p, 0, p, 0), z = (w, 0, −w, 0) with p = (c, s), w = (s, −c) (rotations
        # at slots 2 and 5), q = e3 + e6. Regrouping Bᵀ K_l B + K_g (b = e3/e6 − z/l):
        #   K = ka r rᵀ + czz z zᵀ + gM (r zᵀ + z rᵀ) − cq (q zᵀ + z qᵀ)
        #       + kb11 (e3e3ᵀ + e6e6ᵀ) + kb12 (e3e6ᵀ + e6e3ᵀ)
        # so the translational 4×4 block is [[Mt, −Mt], [−Mt, Mt]] with
        #   Mt = ka p pᵀ + czz w wᵀ − gM (p wᵀ + w pᵀ)   and   K[trans, rot] = ∓cq w.
        gM = (M1 + M2) / (ln * ln)
        ksum = kb11[e] + kb12[e]
        czz = 2.0 * ksum / (ln * ln) + N / ln
        cq = ksum / ln
        kae = ka[e]
        wx = s
        wy = -c
        m00 = kae * c * c + czz * wx * wx - 2.0 * gM * c * wx
        m01 = kae * c * s + czz * wx * wy - gM * (c * wy + s * wx)
        m11 = kae * s * s + czz * wy * wy - 2.0 * gM * s * wy
        vx = cq * wx
        vy = cq * wy
        # internal force f = N r + M1 b1 + M2 b2 = N r − ((M1 + M2)/l) z + M1 e3 + M2 e6
        fz = (M1 + M2) / ln
        fe[e, 0] = -N * c - fz * wx
        fe[e, 1] = -N * s - fz * wy
        fe[e, 2] = M1
        fe[e, 3] = N * c + fz * wx
        fe[e, 4] = N * s + fz * wy
        fe[e, 5] = M2
        k = Ke[e]
        k[0, 0] = m00
        k[0, 1] = m01
        k[1, 0] = m01
        k[1, 1] = m11
        k[3, 3] = m00
        k[3, 4] = m01
        k[4, 3] = m01
        k[4, 4] = m11
        k[0, 3] = -m00
        k[0, 4] = -m01
        k[1, 3] = -m01
        k[1, 4] = -m11
        k[3, 0] = -m00
        k[4, 0] = -m01
        k[3, 1] = -m01
        k[4, 1] = -m11
        k[0, 2] = -vx
        k[1, 2] = -vy
        k[0, 5] = -vx
        k[1, 5] = -vy
        k[3, 2] = vx
        k[4, 2] = vy
        k[3, 5] = vx
        k[4, 5] = vy
        k[2, 0] = -vx
        k[2, 1] = -vy
        k[5, 0] = -vx
        k[5, 1] = -vy
        k[2, 3] = vx
        k[2, 4] = vy
        k[5, 3] = vx
        k[5, 4] = vy
        k[2, 2] = kb11[e]
        k[5, 5] = kb11[e]
        k[2, 5] = kb12[e]
        k[5, 2] = kb12[e]


@njit(cache=True, error_model="numpy", boundscheck=False)
def end_nodes(spring, d, phi_r, phi_h, h):
    """Set the end nodes of one spring's d (n+1, 3) from their masters.

    Rim (ground): fixed → zero; revolute → u = (R(φ_r) − I) a_r, θ = φ_r.
    Hub (h = (hx, hy, ψ) in the spring's frame): fixed → u = h + (R(ψ) − I) Xc, θ = ψ;
    revolute → u = h + (R(ψ) − I) P_h + (R(φ_h) − I) a_h, θ = φ_h.
    """
    n = d.shape[0] - 1
    a_r, a_h, P_h, Xc = spring.a_r, spring.a_h, spring.P_h, spring.Xc
    if spring.rim_rev:
        cp, sp = math.cos(phi_r), math.sin(phi_r)
        d[0, 0] = (cp - 1.0) * a_r[0] - sp * a_r[1]
        d[0, 1] = sp * a_r[0] + (cp - 1.0) * a_r[1]
        d[0, 2] = phi_r
    else:
        d[0, 0] = 0.0
        d[0, 1] = 0.0
        d[0, 2] = 0.0
    cq, sq = math.cos(h[2]), math.sin(h[2])
    if spring.hub_rev:
        cp, sp = math.cos(phi_h), math.sin(phi_h)
        d[n, 0] = h[0] + (cq - 1.0) * P_h[0] - sq * P_h[1] + (cp - 1.0) * a_h[0] - sp * a_h[1]
        d[n, 1] = h[1] + sq * P_h[0] + (cq - 1.0) * P_h[1] + sp * a_h[0] + (cp - 1.0) * a_h[1]
        d[n, 2] = phi_h
    else:
        d[n, 0] = h[0] + (cq - 1.0) * Xc[0] - sq * Xc[1]
        d[n, 1] = h[1] + sq * Xc[0] + (cq - 1.0) * Xc[1]
        d[n, 2] = h[2]


@njit(cache=True, error_model="numpy", boundscheck=False)
def spring_system(spring, state, work, k, h):
    """Assemble spring k (model ``spring``, state ``state.d[k]``, ``state.phi_r[k]``,
    ``state.phi_h[k]``, hub h = (hx, hy, ψ) in the spring's frame): its reduced tangent
    (upper band ``work.A[k]`` (m, BAND+1), A[i, j−i]), residual ``work.rhs[k]`` (m) = −f_int
    (DOF order [φ_r?, nodes 1..n−1, φ_h?, hx, hy, ψ]) and element forces ``work.fl[k]``.
    Returns the residual norm of the spring's own DOFs (forces, N; moments divided by the
    length scale are folded in by the caller) as (max |force|, max |moment|)."""
    rim_rev, hub_rev = spring.rim_rev, spring.hub_rev
    a_r, a_h, P_h, Xc = spring.a_r, spring.a_h, spring.P_h, spring.Xc
    d = state.d[k]
    phi_r = state.phi_r[k]
    phi_h = state.phi_h[k]
    A = work.A[k]
    rhs = work.rhs[k]
    fe, Ke, T, idx = work.fe, work.Ke, work.T, work.idx
    n = spring.L0.shape[0]
    end_nodes(spring, d, phi_r, phi_h, h)
    element_response(spring.X0, spring.L0, spring.c0, spring.s0, spring.ka, spring.kb11,
                     spring.kb12, d, fe, Ke, work.fl[k])
    A[:, :] = 0.0
    rhs[:] = 0.0
    orr = 1 if rim_rev else 0
    hb = orr + 3 * (n - 1)
    for e in range(n):
        if e > 0 and e + 1 < n:
            # interior element: its 6 DOFs are consecutive reduced DOFs (identity map)
            base = orr + 3 * (e - 1)
            for a in range(6):
                rhs[base + a] -= fe[e, a]
                for b in range(a, 6):
                    A[base + a, b - a] += Ke[e, a, b]
            continue
        T[:, :] = 0.0
        k = 0
        # node e
        if e == 0:
            if rim_rev:
                cp, sp = math.cos(phi_r), math.sin(phi_r)
                T[0, k] = -sp * a_r[0] - cp * a_r[1]
                T[1, k] = cp * a_r[0] - sp * a_r[1]
                T[2, k] = 1.0
                idx[k] = 0
                k += 1
        else:
            for q in range(3):
                T[q, k] = 1.0
                idx[k] = orr + 3 * (e - 1) + q
                k += 1
        # node e+1
        if e + 1 == n:
            cq, sq = math.cos(h[2]), math.sin(h[2])
            if hub_rev:
                cp, sp = math.cos(phi_h), math.sin(phi_h)
                T[3, k] = -sp * a_h[0] - cp * a_h[1]
                T[4, k] = cp * a_h[0] - sp * a_h[1]
                T[5, k] = 1.0
                idx[k] = hb
                k += 1
                px, py = P_h[0], P_h[1]
                off = hb + 1
            else:
                px, py = Xc[0], Xc[1]
                off = hb
            T[3, k] = 1.0
            idx[k] = off
            k += 1
            T[4, k] = 1.0
            idx[k] = off + 1
            k += 1
            T[3, k] = -sq * px - cq * py
            T[4, k] = cq * px - sq * py
            T[5, k] = 0.0 if hub_rev else 1.0
            idx[k] = off + 2
            k += 1
        else:
            for q in range(3):
                T[3 + q, k] = 1.0
                idx[k] = orr + 3 * e + q
                k += 1
        # reduced element matrix and force
        for a in range(k):
            fa = 0.0
            for i in range(6):
                fa += T[i, a] * fe[e, i]
            rhs[idx[a]] -= fa
            for b in range(a, k):
                kab = 0.0
                for i in range(6):
                    if T[i, a] == 0.0:
                        continue
                    for j in range(6):
                        kab += T[i, a] * Ke[e, i, j] * T[j, b]
                A[idx[a], idx[b] - idx[a]] += kab
        # second-derivative terms of the rigid offsets (end nodes belong to one element)
        if e == 0 and rim_rev:
            cp, sp = math.cos(phi_r), math.sin(phi_r)
            gx = cp * a_r[0] - sp * a_r[1]
            gy = sp * a_r[0] + cp * a_r[1]
            A[0, 0] += -(fe[e, 0] * gx + fe[e, 1] * gy)
        if e + 1 == n:
            cq, sq = math.cos(h[2]), math.sin(h[2])
            if hub_rev:
                cp, sp = math.cos(phi_h), math.sin(phi_h)
                gx = cp * a_h[0] - sp * a_h[1]
                gy = sp * a_h[0] + cp * a_h[1]
                A[hb, 0] += -(fe[e, 3] * gx + fe[e, 4] * gy)
                px, py = P_h[0], P_h[1]
                ip = hb + 3
            else:
                px, py = Xc[0], Xc[1]
                ip = hb + 2
            gx = cq * px - sq * py
            gy = sq * px + cq * py
            A[ip, 0] += -(fe[e, 3] * gx + fe[e, 4] * gy)
    m = rhs.shape[0]
    fmax = 0.0
    mmax = 0.0
    for i in range(m - 3):
        # interior DOFs: node DOF 2 (and the pin rotations) are moments
        is_moment = False
        if rim_rev and i == 0:
            is_moment = True
        elif hub_rev and i == hb:
            is_moment = True
        elif i >= orr and i < hb and (i - orr) % 3 == 2:
            is_moment = True
        v = abs(rhs[i])
        if is_moment:
            if v > mmax:
                mmax = v
        elif v > fmax:
            fmax = v
    return fmax, mmax


@njit(cache=True, error_model="numpy", boundscheck=False)
def condense(A, rhs):
    """Symmetric banded Gaussian elimination (no pivoting) of all but the last three DOFs,
    in place, on the upper band A[i, j − i] (j ≥ i). Afterwards the trailing 3×3 of A and
    rhs hold the Schur complement onto the hub DOFs and the condensed residual; rows above
    hold the factor U for :func:`back_substitute`. Returns min |pivot| / max |diagonal|."""
    m = rhs.shape[0]
    b = BAND
    dmax = 0.0
    for i in range(m):
        if abs(A[i, 0]) > dmax:
            dmax = abs(A[i, 0])
    pmin = np.inf
    for i in range(m - 3):
        piv = A[i, 0]
        if abs(piv) < pmin:
            pmin = abs(piv)
        if piv == 0.0:
            return 0.0
        inv = 1.0 / piv
        ri = rhs[i]
        if i + b < m:
            # full band: constant trip counts, which the compiler unrolls (the same
            # operations in the same order as the general loop below)
            for rr in range(1, BAND + 1):
                uir = A[i, rr]
                if uir == 0.0:
                    continue
                f = uir * inv
                r = i + rr
                for cc in range(rr, BAND + 1):
                    A[r, cc - rr] -= f * A[i, cc]
                rhs[r] -= f * ri
            continue
        last = m - 1
        for r in range(i + 1, last + 1):
            uir = A[i, r - i]
            if uir == 0.0:
                continue
            f = uir * inv
            for c in range(r, last + 1):
                A[r, c - r] -= f * A[i, c - i]
            rhs[r] -= f * ri
    return pmin / dmax if dmax > 0 else 0.0


@njit(cache=True, error_model="numpy", boundscheck=False)
def back_substitute(A, rhs, dh, x):
    """Solve for all DOFs x (m) after :func:`condense`, given the hub increment dh (3)."""
    m = rhs.shape[0]
    b = BAND
    x[m - 3] = dh[0]
    x[m - 2] = dh[1]
    x[m - 1] = dh[2]
    for i in range(m - 4, -1, -1):
        acc = rhs[i]
        last = min(m - 1, i + b)
        for c in range(i + 1, last + 1):
            acc -= A[i, c - i] * x[c]
        x[i] = acc / A[i, 0]


@njit(cache=True, error_model="numpy", boundscheck=False)
def update_state(spring, state, k, x):
    """Add the increment x (m) of spring k's interior DOFs and pin rotations to its state
    (the end nodes follow from their masters at the next assembly)."""
    d = state.d[k]
    n = d.shape[0] - 1
    orr = 1 if spring.rim_rev else 0
    for node in range(1, n):
        for q in range(3):
            d[node, q] += x[orr + 3 * (node - 1) + q]
    if spring.rim_rev:
        state.phi_r[k] += x[0]
    if spring.hub_rev:
        state.phi_h[k] += x[orr + 3 * (n - 1)]


@njit(cache=True, error_model="numpy", boundscheck=False)
def congruence(T, S, out, accumulate):
    """out (+)= Tᵀ S T for 3×3 matrices."""
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for p in range(3):
                for q in range(3):
                    acc += T[p, i] * S[p, q] * T[q, j]
            out[i, j] = out[i, j] + acc if accumulate else acc


@njit(cache=True, error_model="numpy", boundscheck=False)
def wheel_assemble(spring, betas, state, work):
    """Assemble and condense every spring k (its frame turned by betas[k]) at the hub state
    state.H (global: hx, hy, ψ). Accumulates into work.Kg (3, 3) the condensed wheel tangent,
    into work.rg (3) the condensed residual and into work.hub_int (3) the springs' force on
    the hub (global). Returns (max interior force residual, max interior moment residual,
    min pivot ratio)."""
    nk = betas.shape[0]
    H, A, rhs = state.H, work.A, work.rhs
    Kg, rg, hub_int = work.Kg, work.rg, work.hub_int
    m = rhs.shape[1]
    Kg[:, :] = 0.0
    rg[:] = 0.0
    hub_int[:] = 0.0
    h = np.zeros(3)
    S = np.zeros((3, 3))
    T = np.zeros((3, 3))
    fmax = 0.0
    mmax = 0.0
    pmin = np.inf
    for k in range(nk):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        # T maps global hub DOFs to spring k's frame: R(−β)
        T[0, 0] = cb
        T[0, 1] = sb
        T[1, 0] = -sb
        T[1, 1] = cb
        T[2, 2] = 1.0
        to_spring_frame(cb, sb, H, h)
        fm, mm = spring_system(spring, state, work, k, h)
        if fm > fmax:
            fmax = fm
        if mm > mmax:
            mmax = mm
        # springs' force on the hub: −(−f_h) rotated to global
        for i in range(3):
            for j in range(3):
                hub_int[i] += T[j, i] * rhs[k, m - 3 + j]
        p = condense(A[k], rhs[k])
        if p < pmin:
            pmin = p
        for i in range(3):
            for j in range(3):
                S[i, j] = A[k, m - 3 + min(i, j), abs(j - i)]
        congruence(T, S, Kg, True)
        for i in range(3):
            for p1 in range(3):
                rg[i] += T[p1, i] * rhs[k, m - 3 + p1]
    for i in range(3):
        hub_int[i] = -hub_int[i]
    return fmax, mmax, pmin


@njit(cache=True, error_model="numpy", boundscheck=False)
def wheel_update(spring, betas, state, work, dH):
    """Back-substitute every spring (condensed in ``work``) for the global hub increment dH
    and update its state (not the hub's: the caller adds dH to state.H)."""
    nk = betas.shape[0]
    dh = np.zeros(3)
    x = work.x
    for k in range(nk):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        to_spring_frame(cb, sb, dH, dh)
        back_substitute(work.A[k], work.rhs[k], dh, x)
        update_state(spring, state, k, x)


@njit(cache=True, error_model="numpy", boundscheck=False)
def _solve_small(K, b, n):
    """Gaussian elimination with partial pivoting of the leading n×n of K (n ≤ 3)."""
    M = K[:n, :n].copy()
    x = b[:n].copy()
    for i in range(n):
        p = i
        for r in range(i + 1, n):
            if abs(M[r, i]) > abs(M[p, i]):
                p = r
        if p != i:
            for c in range(n):
                tmp = M[i, c]
                M[i, c] = M[p, c]
                M[p, c] = tmp
            tmp = x[i]
            x[i] = x[p]
            x[p] = tmp
        if M[i, i] == 0.0:
            return x, False
        for r in range(i + 1, n):
            f = M[r, i] / M[i, i]
            for c in range(i, n):
                M[r, c] -= f * M[i, c]
            x[r] -= f * x[i]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for c in range(i + 1, n):
            acc -= M[i, c] * x[c]
        x[i] = acc / M[i, i]
    return x, True


@njit(cache=True, error_model="numpy", boundscheck=False)
def wheel_newton(spring, betas, state, work, step):
    """Newton–Raphson at one load level ``step`` (:class:`Step`), all in compiled code: the
    wheel of springs ``spring`` turned by ``betas`` (N,). Loads in the load frame (Q's
    columns): ``pres`` marks prescribed components with values ``target``; free components
    carry the external load ``Fz``. Updates ``state`` in place; ``work`` holds the last
    assembly (tangent, hub force, element forces) afterwards. Returns (status, iterations):
    status 1 converged, 0 iteration limit, −1 diverged or singular. ``work.history``
    (≥ max_iterations+1) receives the relative residual of each iteration."""
    Q, pres, Fz, target = step.Q, step.pres, step.Fz, step.target
    L, tolerance, noise = step.L, step.tolerance, step.noise
    max_iterations = step.max_iterations
    H, Kg, rg, hub_int, history = state.H, work.Kg, work.rg, work.hub_int, work.history
    scale = np.array([1.0, 1.0, 1.0 / L])
    first = -1.0
    zf = np.zeros(3)
    z = np.zeros(3)
    dzp = np.zeros(3)
    Kz = np.zeros((3, 3))
    rz = np.zeros(3)
    kff = np.zeros((3, 3))
    bf = np.zeros(3)
    dz = np.zeros(3)
    dH = np.zeros(3)
    fidx = np.zeros(3, dtype=np.int64)
    last_step = np.inf
    nf = 0
    for i in range(3):
        if not pres[i]:
            fidx[nf] = i
            nf += 1
    for it in range(max_iterations + 1):
        fmax, mmax, pmin = wheel_assemble(spring, betas, state, work)
        for i in range(3):
            zf[i] = Q[0, i] * hub_int[0] + Q[1, i] * hub_int[1] + Q[2, i] * hub_int[2]
            z[i] = Q[0, i] * H[0] + Q[1, i] * H[1] + Q[2, i] * H[2]
        norm = max(fmax, mmax / L)
        fref = 1e-300
        dmax = 0.0
        for i in range(3):
            if not pres[i]:
                norm = max(norm, abs((Fz[i] - zf[i]) * scale[i]))
                dzp[i] = 0.0
            else:
                dzp[i] = target[i] - z[i]
                dmax = max(dmax, abs(dzp[i]))
            fref = max(fref, abs(Fz[i] * scale[i]), abs(zf[i] * scale[i]))
        rel = norm / fref
        history[it] = rel
        if not np.isfinite(rel) or pmin <= 1e-15:
            return -1, it
        # converged: relative residual below tolerance, or at the round-off floor with the
        # last hub increment already negligible
        if it > 0 and dmax <= 1e-12 * L and (rel <= tolerance or (
                norm <= noise and it >= 2 and last_step <= 1e-9 * L)):
            return 1, it
        if it == max_iterations:
            return 0, it
        if first < 0.0:
            first = rel
        elif rel > 1e8 * first and it > 3:
            return -1, it
        # load-frame tangent and residual
        congruence(Q, Kg, Kz, False)
        for i in range(3):
            rz[i] = Q[0, i] * rg[0] + Q[1, i] * rg[1] + Q[2, i] * rg[2] + Fz[i]
        for i in range(3):
            dz[i] = dzp[i]
        if nf > 0:
            dg = 0.0
            for a in range(nf):
                bf[a] = rz[fidx[a]]
                for j in range(3):
                    if pres[j]:
                        bf[a] -= Kz[fidx[a], j] * dzp[j]
                for c in range(nf):
                    kff[a, c] = Kz[fidx[a], fidx[c]]
                dg = max(dg, abs(kff[a, a]))
            for a in range(nf):  # tiny regularization: a free hub may be a mechanism
                kff[a, a] += 1e-12 * dg + 1e-300
            sol, ok = _solve_small(kff, bf, nf)
            if not ok:
                return -1, it
            for a in range(nf):
                dz[fidx[a]] = sol[a]
        for i in range(3):
            dH[i] = Q[i, 0] * dz[0] + Q[i, 1] * dz[1] + Q[i, 2] * dz[2]
        wheel_update(spring, betas, state, work, dH)
        last_step = 0.0
        for i in range(3):
            H[i] += dH[i]
            last_step = max(last_step, abs(dH[i]) * (L if i == 2 else 1.0))
    return 0, max_iterations
