"""Compiled kernels of the design sensitivities (numba, cached on disk): the residual of every
spring at a fixed state without its tangent (accumulated with a stencil weight), the
implicit-function solve of many right-hand sides through the springs' condensed factors, the
exact derivative of the element forces along a state derivative, and the node stresses'
derivative.

They reuse the beam kernels (:mod:`inwheel.beam.kernels`) and their argument structure
(``Spring``, ``State``, ``Work``); :func:`wheel_forces` takes its element forces from
:func:`inwheel.beam.kernels.element_forces`, as the solver's residual does, and
:func:`forces_derivative` is the exact linearization of those kinematics (the
finite-difference tests of the sensitivities hold it to them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from inwheel.beam.kernels import (
    BAND,
    element_forces,
    end_nodes,
    to_spring_frame,
)


@njit(cache=True, error_model="numpy", boundscheck=False)
def wheel_forces(spring, betas, state, wt, rhs, fl):
    """``rhs`` (N, m) += wt · (−f_int) and ``fl`` (N, n, 3) += wt · the local element forces
    (N, M1, M2) of every spring of model ``spring`` at ``state``: the residual of
    :func:`inwheel.beam.kernels.spring_system` (same kinematics, same reduced DOF order)
    without its tangent. The end nodes of ``state.d`` are set from their masters (for this
    model); nothing else of ``state`` changes."""
    nk = betas.shape[0]
    n = spring.L0.shape[0]
    X0, L0, c0, s0 = spring.X0, spring.L0, spring.c0, spring.s0
    ka, kb11, kb12 = spring.ka, spring.kb11, spring.kb12
    a_r, a_h, P_h, Xc = spring.a_r, spring.a_h, spring.P_h, spring.Xc
    rim_rev, hub_rev = spring.rim_rev, spring.hub_rev
    orr = 1 if rim_rev else 0
    hb = orr + 3 * (n - 1)
    H = state.H
    h = np.zeros(3)
    fe = np.zeros(6)
    for k in range(nk):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        to_spring_frame(cb, sb, H, h)
        d = state.d[k]
        phi_r, phi_h = state.phi_r[k], state.phi_h[k]
        end_nodes(spring, d, phi_r, phi_h, h)
        r = rhs[k]
        for e in range(n):
            c, s, ln, N, M1, M2 = element_forces(X0, L0, c0, s0, ka, kb11, kb12, d, e)
            fl[k, e, 0] += wt * N
            fl[k, e, 1] += wt * M1
            fl[k, e, 2] += wt * M2
            fz = (M1 + M2) / ln
            fe[0] = wt * (-N * c - fz * s)
            fe[1] = wt * (-N * s + fz * c)
            fe[2] = wt * M1
            fe[3] = -fe[0]
            fe[4] = -fe[1]
            fe[5] = wt * M2
            # node e (slots 0-2)
            if e == 0:
                if rim_rev:
                    cp, sp = math.cos(phi_r), math.sin(phi_r)
                    r[0] -= ((-sp * a_r[0] - cp * a_r[1]) * fe[0]
                             + (cp * a_r[0] - sp * a_r[1]) * fe[1] + fe[2])
            else:
                base = orr + 3 * (e - 1)
                r[base] -= fe[0]
                r[base + 1] -= fe[1]
                r[base + 2] -= fe[2]
            # node e+1 (slots 3-5)
            if e + 1 == n:
                cq, sq = math.cos(h[2]), math.sin(h[2])
                if hub_rev:
                    cp, sp = math.cos(phi_h), math.sin(phi_h)
                    r[hb] -= ((-sp * a_h[0] - cp * a_h[1]) * fe[3]
                              + (cp * a_h[0] - sp * a_h[1]) * fe[4] + fe[5])
                    px, py = P_h[0], P_h[1]
                    off = hb + 1
                    rot = 0.0
                else:
                    px, py = Xc[0], Xc[1]
                    off = hb
                    rot = 1.0
                r[off] -= fe[3]
                r[off + 1] -= fe[4]
                r[off + 2] -= ((-sq * px - cq * py) * fe[3] + (cq * px - sq * py) * fe[4]
                               + rot * fe[5])
            else:
                base = orr + 3 * e
                r[base] -= fe[3]
                r[base + 1] -= fe[4]
                r[base + 2] -= fe[5]


@njit(cache=True, error_model="numpy", boundscheck=False)
def forces_derivative(spring, betas, state, X, dH, dfl):
    """``dfl`` (N, n, 3) += ∂fl/∂u · du/dp: the derivative of every spring's local element
    forces (N, M1, M2) at ``state`` along the state derivative (``X`` (N, m) per spring in
    the reduced DOF order, ``dH`` (3,) the hub's, global), by the exact linearization of the
    kinematics of :func:`inwheel.beam.kernels.element_response` and of the end nodes'
    dependence on their masters (:func:`inwheel.beam.kernels.end_nodes`). ``state`` is
    not changed."""
    nk = betas.shape[0]
    n = spring.L0.shape[0]
    X0, L0, c0, s0 = spring.X0, spring.L0, spring.c0, spring.s0
    ka, kb11, kb12 = spring.ka, spring.kb11, spring.kb12
    a_r, a_h, P_h, Xc = spring.a_r, spring.a_h, spring.P_h, spring.Xc
    rim_rev, hub_rev = spring.rim_rev, spring.hub_rev
    orr = 1 if rim_rev else 0
    hb = orr + 3 * (n - 1)
    H = state.H
    h = np.zeros(3)
    dh = np.zeros(3)
    d = np.zeros((n + 1, 3))
    dd = np.zeros((n + 1, 3))
    for k in range(nk):
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        to_spring_frame(cb, sb, H, h)
        to_spring_frame(cb, sb, dH, dh)
        d[:, :] = state.d[k]
        phi_r, phi_h = state.phi_r[k], state.phi_h[k]
        end_nodes(spring, d, phi_r, phi_h, h)
        for node in range(1, n):
            for q in range(3):
                dd[node, q] = X[k, orr + 3 * (node - 1) + q]
        if rim_rev:
            cp, sp = math.cos(phi_r), math.sin(phi_r)
            w = X[k, 0]
            dd[0, 0] = (-sp * a_r[0] - cp * a_r[1]) * w
            dd[0, 1] = (cp * a_r[0] - sp * a_r[1]) * w
            dd[0, 2] = w
        else:
            dd[0, 0] = 0.0
            dd[0, 1] = 0.0
            dd[0, 2] = 0.0
        cq, sq = math.cos(h[2]), math.sin(h[2])
        if hub_rev:
            cp, sp = math.cos(phi_h), math.sin(phi_h)
            w = X[k, hb]
            px, py = P_h[0], P_h[1]
            dd[n, 0] = dh[0] + (-sq * px - cq * py) * dh[2] + (-sp * a_h[0] - cp * a_h[1]) * w
            dd[n, 1] = dh[1] + (cq * px - sq * py) * dh[2] + (cp * a_h[0] - sp * a_h[1]) * w
            dd[n, 2] = w
        else:
            px, py = Xc[0], Xc[1]
            dd[n, 0] = dh[0] + (-sq * px - cq * py) * dh[2]
            dd[n, 1] = dh[1] + (cq * px - sq * py) * dh[2]
            dd[n, 2] = dh[2]
        for e in range(n):
            X21 = X0[e + 1, 0] - X0[e, 0]
            Y21 = X0[e + 1, 1] - X0[e, 1]
            du = d[e + 1, 0] - d[e, 0]
            dv = d[e + 1, 1] - d[e, 1]
            ddu = dd[e + 1, 0] - dd[e, 0]
            ddv = dd[e + 1, 1] - dd[e, 1]
            dx = X21 + du
            dy = Y21 + dv
            ln = math.sqrt(dx * dx + dy * dy)
            dln = (dx * ddu + dy * ddv) / ln
            num = 2.0 * (X21 * du + Y21 * dv) + du * du + dv * dv
            den = ln + L0[e]
            dul = 2.0 * (dx * ddu + dy * ddv) / den - num * dln / (den * den)
            A = c0[e] * dv - s0[e] * du
            B = L0[e] + c0[e] * du + s0[e] * dv
            dA = c0[e] * ddv - s0[e] * ddu
            dB = c0[e] * ddu + s0[e] * ddv
            dalpha = (B * dA - A * dB) / (A * A + B * B)
            dth1 = dd[e, 2] - dalpha
            dth2 = dd[e + 1, 2] - dalpha
            dfl[k, e, 0] += ka[e] * dul
            dfl[k, e, 1] += kb11[e] * dth1 + kb12[e] * dth2
            dfl[k, e, 2] += kb12[e] * dth1 + kb11[e] * dth2


@njit(cache=True, error_model="numpy", boundscheck=False)
def node_stress_derivative(sa, absN, sw, absM, da, dw, first_end, dfl, dsig):
    """``dsig`` (N, n+1): the derivative of the node stresses along one perturbation. The
    element-end stress is a·|N| + w·|M| (end 1 with M1, end 2 with M2), so its derivative
    is a·sgn(N)·dN + da·|N| + w·sgn(M)·dM + dw·|M|; a node's is that of the end that is the
    larger at the base (``first_end``: element e's first end at node e, else element
    e−1's second end). ``sa`` = a·sgn(N), ``sw`` = w·sgn(M) (N, n, 2), ``absN`` (N, n),
    ``absM`` (N, n, 2) at the base; ``da``/``dw`` (n, 2) the coefficients' derivative;
    ``dfl`` (N, n, 3) the local forces' derivative."""
    nk, n = absN.shape[0], absN.shape[1]
    for k in range(nk):
        prev = 0.0
        for e in range(n):
            dN = dfl[k, e, 0]
            d1 = (sa[k, e, 0] * dN + da[e, 0] * absN[k, e]
                  + sw[k, e, 0] * dfl[k, e, 1] + dw[e, 0] * absM[k, e, 0])
            d2 = (sa[k, e, 1] * dN + da[e, 1] * absN[k, e]
                  + sw[k, e, 1] * dfl[k, e, 2] + dw[e, 1] * absM[k, e, 1])
            dsig[k, e] = d1 if (e == 0 or first_end[k, e]) else prev
            prev = d2
        dsig[k, n] = prev


@njit(cache=True, error_model="numpy", boundscheck=False)
def ift_solve_many(betas, A0, Kg, G, Q, pres, X, dH, drg):
    """The implicit-function theorem for P right-hand sides at once.

    ``A0`` (N, m, BAND+1): every spring's condensed factor at the converged state (the
    elimination :func:`inwheel.beam.kernels.condense` left in its upper band); ``Kg`` (3, 3):
    the condensed wheel tangent (global). ``G`` (P, N, m): ∂(−f_int)/∂p per right-hand side
    and spring at the fixed state (overwritten by its forward elimination). ``Q``/``pres``:
    the load frame and the prescribed hub components (their derivative is zero). Writes
    ``X`` (P, N, m): every spring's reduced state derivative, ``dH`` (P, 3): the hub's
    (global), ``drg`` (P, 3): the derivative of the condensed residual on the hub,
    Σ Tᵀ (L G)_hub (global). Each spring's factor is swept once for all right-hand sides
    (forward elimination, then back substitution as
    :func:`inwheel.beam.kernels.back_substitute` does it), and the hub's system on the
    free components is solved once for all."""
    n_rhs, nk, m = G.shape[0], G.shape[1], G.shape[2]
    drg[:, :] = 0.0
    for k in range(nk):
        A = A0[k]
        for i in range(m - 3):
            inv = 1.0 / A[i, 0]
            last = min(m - 1, i + BAND)
            for r in range(i + 1, last + 1):
                uir = A[i, r - i]
                if uir != 0.0:
                    for q in range(n_rhs):
                        G[q, k, r] -= uir * inv * G[q, k, i]
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        for q in range(n_rhs):
            drg[q, 0] += cb * G[q, k, m - 3] - sb * G[q, k, m - 2]
            drg[q, 1] += sb * G[q, k, m - 3] + cb * G[q, k, m - 2]
            drg[q, 2] += G[q, k, m - 1]
    # load frame: Kz dz = Qᵀ drg on the free components, dz = 0 on the prescribed ones
    Kz = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for p in range(3):
                for q in range(3):
                    acc += Q[p, i] * Kg[p, q] * Q[q, j]
            Kz[i, j] = acc
    fidx = np.zeros(3, dtype=np.int64)
    nf = 0
    for i in range(3):
        if not pres[i]:
            fidx[nf] = i
            nf += 1
    dz = np.zeros((n_rhs, 3))
    if nf > 0:
        M = np.zeros((nf, nf))
        B = np.zeros((nf, n_rhs))
        dg = 0.0
        for a in range(nf):
            for q in range(n_rhs):
                B[a, q] = (Q[0, fidx[a]] * drg[q, 0] + Q[1, fidx[a]] * drg[q, 1]
                           + Q[2, fidx[a]] * drg[q, 2])
            for c in range(nf):
                M[a, c] = Kz[fidx[a], fidx[c]]
            dg = max(dg, abs(M[a, a]))
        for a in range(nf):  # the solver's own regularization of a free hub
            M[a, a] += 1e-12 * dg + 1e-300
        sol = np.linalg.solve(M, B)
        for a in range(nf):
            for q in range(n_rhs):
                dz[q, fidx[a]] = sol[a, q]
    for q in range(n_rhs):
        for i in range(3):
            dH[q, i] = Q[i, 0] * dz[q, 0] + Q[i, 1] * dz[q, 1] + Q[i, 2] * dz[q, 2]
    for k in range(nk):
        A = A0[k]
        cb, sb = math.cos(betas[k]), math.sin(betas[k])
        for q in range(n_rhs):
            X[q, k, m - 3] = cb * dH[q, 0] + sb * dH[q, 1]
            X[q, k, m - 2] = -sb * dH[q, 0] + cb * dH[q, 1]
            X[q, k, m - 1] = dH[q, 2]
        for i in range(m - 4, -1, -1):
            last = min(m - 1, i + BAND)
            for q in range(n_rhs):
                acc = G[q, k, i]
                for c in range(i + 1, last + 1):
                    acc -= A[i, c - i] * X[q, k, c]
                X[q, k, i] = acc / A[i, 0]


@njit(cache=True, error_model="numpy", boundscheck=False)
def forces_derivative_many(spring, betas, state, X, dH, dfl):
    """:func:`forces_derivative` for P state derivatives: ``X`` (P, N, m), ``dH`` (P, 3),
    ``dfl`` (P, N, n, 3)."""
    for i in range(X.shape[0]):
        forces_derivative(spring, betas, state, X[i], dH[i], dfl[i])


@njit(cache=True, error_model="numpy", boundscheck=False)
def node_stress_derivative_many(sa, absN, sw, absM, da, dw, first_end, dfl, dsig):
    """:func:`node_stress_derivative` for P perturbations: ``da``/``dw`` (P, n, 2),
    ``dfl`` (P, N, n, 3), ``dsig`` (P, N, n+1)."""
    for i in range(dfl.shape[0]):
        node_stress_derivative(sa, absN, sw, absM, da[i], dw[i], first_end, dfl[i], dsig[i])
