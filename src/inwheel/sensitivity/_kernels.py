"""Compiled kernels of the design sensitivities (numba, cached on disk): the residual of every
spring at a fixed state without condensation, the forward elimination of a new right-hand side
through a spring's condensed factor, the implicit-function solve of one parameter, and the
element forces at a state moved along a state derivative.

They reuse the beam kernels (:mod:`inwheel.beam.kernels`) and their argument structure
(``Spring``, ``State``, ``Work``); nothing here changes the solver's own kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from inwheel.beam.kernels import (
    BAND,
    State,
    back_substitute,
    element_response,
    end_nodes,
    spring_system,
    update_state,
)


@njit(cache=True, error_model="numpy", boundscheck=False)
def wheel_residual(spring, betas, state, work):
    """Every spring's residual ``work.rhs[k]`` = −f_int (reduced DOF order, spring frame) and
    element forces ``work.fl[k]`` at ``state`` (nothing is condensed)."""
    H = state.H
    h = np.zeros(3)
    for k in range(betas.shape[0]):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        h[0] = cb * H[0] + sb * H[1]
        h[1] = -sb * H[0] + cb * H[1]
        h[2] = H[2]
        spring_system(spring, state, work, k, h)


@njit(cache=True, error_model="numpy", boundscheck=False)
def forward_eliminate(A, b):
    """Apply the elimination that :func:`inwheel.beam.kernels.condense` left in ``A`` (the
    factor U in its upper band) to a new right-hand side ``b`` (m,), in place: afterwards
    b[m−3:] is the condensed hub right-hand side and b[:m−3] what ``back_substitute`` takes."""
    m = b.shape[0]
    for i in range(m - 3):
        inv = 1.0 / A[i, 0]
        bi = b[i]
        last = min(m - 1, i + BAND)
        for r in range(i + 1, last + 1):
            uir = A[i, r - i]
            if uir != 0.0:
                b[r] -= uir * inv * bi


@njit(cache=True, error_model="numpy", boundscheck=False)
def ift_solve(betas, A0, Kg, G, Q, pres, X, dH, drg):
    """One right-hand side of the implicit-function theorem.

    ``A0`` (N, m, BAND+1): every spring's condensed factor at the converged state; ``Kg``
    (3, 3): the condensed wheel tangent (global). ``G`` (N, m): ∂(−f_int)/∂p per spring at the
    fixed state (overwritten by its forward elimination). ``Q``/``pres``: the load frame and
    the prescribed hub components (their derivative is zero). Writes ``X`` (N, m): every
    spring's reduced state derivative, ``dH`` (3,): the hub's (global), ``drg`` (3,): the
    derivative of the condensed residual on the hub, Σ Tᵀ (L G)_hub (global)."""
    nk = betas.shape[0]
    m = G.shape[1]
    drg[:] = 0.0
    for k in range(nk):
        forward_eliminate(A0[k], G[k])
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        drg[0] += cb * G[k, m - 3] - sb * G[k, m - 2]
        drg[1] += sb * G[k, m - 3] + cb * G[k, m - 2]
        drg[2] += G[k, m - 1]
    # load frame: Kz dz = Qᵀ drg on the free components, dz = 0 on the prescribed ones
    Kz = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for p in range(3):
                for q in range(3):
                    acc += Q[p, i] * Kg[p, q] * Q[q, j]
            Kz[i, j] = acc
    rz = np.zeros(3)
    for i in range(3):
        rz[i] = Q[0, i] * drg[0] + Q[1, i] * drg[1] + Q[2, i] * drg[2]
    fidx = np.zeros(3, dtype=np.int64)
    nf = 0
    for i in range(3):
        if not pres[i]:
            fidx[nf] = i
            nf += 1
    dz = np.zeros(3)
    if nf > 0:
        M = np.zeros((nf, nf))
        b = np.zeros(nf)
        dg = 0.0
        for a in range(nf):
            b[a] = rz[fidx[a]]
            for c in range(nf):
                M[a, c] = Kz[fidx[a], fidx[c]]
            dg = max(dg, abs(M[a, a]))
        for a in range(nf):  # the solver's own regularization of a free hub
            M[a, a] += 1e-12 * dg + 1e-300
        sol = np.linalg.solve(M, b)
        for a in range(nf):
            dz[fidx[a]] = sol[a]
    for i in range(3):
        dH[i] = Q[i, 0] * dz[0] + Q[i, 1] * dz[1] + Q[i, 2] * dz[2]
    dh = np.zeros(3)
    x = np.zeros(m)
    for k in range(nk):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        dh[0] = cb * dH[0] + sb * dH[1]
        dh[1] = -sb * dH[0] + cb * dH[1]
        dh[2] = dH[2]
        back_substitute(A0[k], G[k], dh, x)
        X[k, :] = x


@njit(cache=True, error_model="numpy", boundscheck=False)
def moved_forces(spring, betas, state, X, dH, t, fe, Ke, fl):
    """Element forces ``fl`` (N, n, 3) of model ``spring`` at the state moved by ``t`` along
    the state derivative (``X`` (N, m) per spring, ``dH`` (3,) the hub's); ``state`` is
    copied, not changed. ``fe``/``Ke``: scratch (n, 6) and (n, 6, 6)."""
    nk = betas.shape[0]
    d = state.d.copy()
    phi_r = state.phi_r.copy()
    phi_h = state.phi_h.copy()
    H = state.H + t * dH
    moved = State(d, phi_r, phi_h, H)
    m = X.shape[1]
    x = np.zeros(m)
    h = np.zeros(3)
    for k in range(nk):
        for i in range(m):
            x[i] = t * X[k, i]
        update_state(spring, moved, k, x)
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        h[0] = cb * H[0] + sb * H[1]
        h[1] = -sb * H[0] + cb * H[1]
        h[2] = H[2]
        end_nodes(spring, d[k], phi_r[k], phi_h[k], h)
        element_response(spring.X0, spring.L0, spring.c0, spring.s0, spring.ka, spring.kb11,
                         spring.kb12, d[k], fe, Ke, fl[k])
