"""Contact in the deformed state: springs against their neighbours, the hub body and the rim
body, and the hub body against the rim body, along a displacement-controlled ramp of the hub.

Each spring is its deformed centreline with the section height at every node: a section is
clear of a neighbour when the distance between the centrelines exceeds the half heights'
sum (point to segment, both ways, the height interpolated along the segment); clear of the
hub body (a circle of ``wheel.hub_body_radius`` about the moved hub centre) when its
distance from the circle exceeds half its height; the rim body likewise (inside the circle of
``wheel.rim_body_radius``). Where a section already overlaps a body in the unloaded wheel it
is part of the joint there (the spring leaving the hub or rim material) and is not counted.
The first contact is bracketed on the ramp and refined by bisection on the hub travel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from inwheel.requirements.probe import Probe, State

FloatArray = NDArray[np.float64]


def polyline_clearance(P: FloatArray, hp: FloatArray, Q: FloatArray, hq: FloatArray
                       ) -> FloatArray:
    """For every point of P (m, 2) with section height hp (m,), the clearance to the
    polyline Q (k, 2) with heights hq (k,): min over Q's segments of distance − (hp + h)/2,
    h interpolated at the closest point (mm, negative = overlap). Exact for every point (a
    compiled loop over the m × (k − 1) point–segment pairs)."""
    P = np.ascontiguousarray(P, dtype=np.float64)
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    return _clearance(P, np.ascontiguousarray(hp, dtype=np.float64), Q,
                      np.ascontiguousarray(hq, dtype=np.float64))


_CHUNK = 8  # segments per bounding circle of the pruned search


@njit(cache=True, error_model="numpy", boundscheck=False)
def _clearance(P: FloatArray, hp: FloatArray, Q: FloatArray, hq: FloatArray
               ) -> FloatArray:  # pragma: no cover - compiled
    """Exact point-to-polyline clearances, pruned: Q's segments in chunks of ``_CHUNK``, each
    with a bounding circle; a chunk whose lower bound (distance to the circle − the largest
    half-height sum) cannot beat the best so far is skipped. The previous point's best chunk
    is tried first (neighbouring points have neighbouring closest segments)."""
    m, k = P.shape[0], Q.shape[0]
    ns = k - 1
    nc = (ns + _CHUNK - 1) // _CHUNK
    cx = np.empty(nc)
    cy = np.empty(nc)
    cr = np.empty(nc)
    ch = np.empty(nc)
    for c in range(nc):
        j0, j1 = c * _CHUNK, min((c + 1) * _CHUNK, ns)
        sx, sy, hmax = 0.0, 0.0, -np.inf
        for j in range(j0, j1 + 1):
            sx += Q[j, 0]
            sy += Q[j, 1]
            hmax = max(hmax, hq[j])
        n = j1 - j0 + 1
        sx /= n
        sy /= n
        r = 0.0
        for j in range(j0, j1 + 1):
            r = max(r, np.sqrt((Q[j, 0] - sx) ** 2 + (Q[j, 1] - sy) ** 2))
        cx[c], cy[c], cr[c], ch[c] = sx, sy, r, hmax
    out = np.empty(m)
    first = 0
    for i in range(m):
        px, py = P[i, 0], P[i, 1]
        best = np.inf
        best_c = first
        for step in range(nc):
            c = (first + step) % nc
            lb = np.sqrt((px - cx[c]) ** 2 + (py - cy[c]) ** 2) - cr[c] - 0.5 * (hp[i] + ch[c])
            if lb >= best:
                continue
            for j in range(c * _CHUNK, min((c + 1) * _CHUNK, ns)):
                ax, ay = Q[j, 0], Q[j, 1]
                bx, by = Q[j + 1, 0] - ax, Q[j + 1, 1] - ay
                L2 = max(bx * bx + by * by, 1e-300)
                t = ((px - ax) * bx + (py - ay) * by) / L2
                t = min(max(t, 0.0), 1.0)
                dx, dy = px - (ax + t * bx), py - (ay + t * by)
                h = hq[j] + t * (hq[j + 1] - hq[j])
                v = np.sqrt(dx * dx + dy * dy) - 0.5 * (hp[i] + h)
                if v < best:
                    best, best_c = v, c
        out[i] = best
        first = best_c
    return out


Edges = dict[str, tuple[NDArray[np.int_], FloatArray]]


def clearances(probe: Probe, state: State | None, free_gap: float, edges: Edges | None = None
               ) -> dict[str, FloatArray]:
    """Clearances (mm) at ``state`` (None: unloaded) by kind: ``neighbour`` (N_SPK, n+1) spring
    k to spring k+1 (both ways, the smaller), ``hub body`` and ``rim body`` (N_SPK, n+1), and
    ``hub body–rim body`` (1,). ``edges``: per body, the joint zone's end on each spring as
    (node i, weight w) between nodes i and i+1 (:func:`joint_zones`); its section, placed by
    interpolating the deformed centreline, is ``<body> (joint-zone edge)`` (N_SPK,)."""
    d = probe.design
    C = probe.centerlines(state)
    h = probe.heights_mm
    n = C.shape[0]
    hub = np.zeros(2) if state is None else state.hub_mm
    out: dict[str, FloatArray] = {}
    if n >= 2:
        nb = np.full(C.shape[:2], np.inf)
        pairs = [(0, 1)] if n == 2 else [(k, (k + 1) % n) for k in range(n)]
        for a, b in pairs:
            nb[a] = np.minimum(nb[a], polyline_clearance(C[a], h, C[b], h))
            nb[b] = np.minimum(nb[b], polyline_clearance(C[b], h, C[a], h))
        out["neighbour"] = nb
    r_hub = np.linalg.norm(C - hub[None, None, :], axis=-1)
    out["hub body"] = r_hub - d.wheel.hub_body - 0.5 * h[None, :]
    out["rim body"] = d.wheel.rim_body - np.linalg.norm(C, axis=-1) - 0.5 * h[None, :]
    out["hub body–rim body"] = np.array([free_gap - float(np.hypot(*hub))])
    for body, (i, w) in (edges or {}).items():
        k = np.arange(n)
        w = np.nan_to_num(w)
        j = np.minimum(i + 1, C.shape[1] - 1)
        p = (1.0 - w)[:, None] * C[k, i] + w[:, None] * C[k, j]
        hp = (1.0 - w) * h[i] + w * h[j]
        if body == "hub body":
            c = np.linalg.norm(p - hub[None, :], axis=-1) - d.wheel.hub_body - 0.5 * hp
        else:
            c = d.wheel.rim_body - np.linalg.norm(p, axis=-1) - 0.5 * hp
        out[f"{body} (joint-zone edge)"] = c
    return out


@dataclass(frozen=True)
class Contact:
    """The first contact on a ramp at one load angle: ``travel_mm``/``force_N`` (None when
    none was found), ``what`` touched; ``reached_*``: how far the ramp got."""

    offset_deg: float
    travel_mm: float | None
    force_N: float | None
    what: str
    reached_travel_mm: float
    reached_force_N: float


def joint_zones(c0: dict[str, FloatArray], h: FloatArray
                ) -> tuple[dict[str, NDArray[np.bool_]], Edges]:
    """The sections a contact check counts, from the unloaded clearances ``c0``: those clear
    in the unloaded wheel, less the joint zones. A joint zone runs from the rim end (rim
    body) or the hub end (hub body) to where the section first stands clear of the body by
    half its height (c0 = h/2, interpolated between nodes: its end does not move with the
    mesh); the nodes inside are not counted and the section at its end is (the edges)."""
    out = {k: v > 0.0 for k, v in c0.items()}
    edges: Edges = {}
    for body, rev in (("rim body", False), ("hub body", True)):
        m = out[body]
        n_sp, n_nodes = m.shape
        idx = np.zeros(n_sp, dtype=np.int_)
        wts = np.zeros(n_sp)
        for k in range(n_sp):
            order = np.arange(n_nodes)[::-1] if rev else np.arange(n_nodes)
            g = c0[body][k][order] - 0.5 * h[order]  # ≥ 0: clear by half a height
            clear = g >= 0.0
            first = int(np.argmax(clear)) if np.any(clear) else n_nodes
            m[k, order[:first]] = False
            if first == 0 or first == n_nodes:  # no zone, or the whole spring
                idx[k], wts[k] = (order[0], 0.0) if first == 0 else (0, np.nan)
                continue
            a, b = order[first - 1], order[first]  # g(a) < 0 ≤ g(b)
            t = g[first - 1] / (g[first - 1] - g[first])
            lo, w = (b, 1.0 - t) if rev else (a, t)  # node lo and weight toward lo + 1
            idx[k], wts[k] = lo, w
        edges[body] = (idx, wts)
    return out, edges


def _touching(c: dict[str, FloatArray], masks: dict[str, NDArray[np.bool_]]
              ) -> tuple[float, str]:
    """The smallest clearance among the sections counted, and its kind."""
    best, what = np.inf, ""
    for k, v in c.items():
        mask = masks[k]
        if np.any(mask):
            vm = np.where(mask, v, np.inf)
            i = int(np.argmin(vm))
            m = float(vm.flat[i])
            if m < best:
                best, what = m, k
                if v.ndim == 2:
                    spring, node = np.unravel_index(i, v.shape)
                    what = f"{k} (spring {spring}, node {node})"
    return best, what


def first_contact(probe: Probe, offset_deg: float, free_gap: float, steps: int = 24,
                  bisections: int = 10) -> Contact:
    """Ramp the hub along the load direction (turned by ``offset_deg``) to the free gap
    between hub body and rim body in ``steps`` and find the first contact."""
    masks, edges = joint_zones(clearances(probe, None, free_gap), probe.heights_mm)
    for key, (_, w) in edges.items():  # NaN: the whole spring lies in the joint zone
        masks[f"{key} (joint-zone edge)"] = np.isfinite(w)
    c0 = masks
    prev: State | None = None
    for s in probe.iter_ramp(free_gap, offset_deg, steps):  # up to the first contact only
        gap, what = _touching(clearances(probe, s, free_gap, edges), c0)
        if gap <= 0.0:
            lo_t = 0.0 if prev is None else prev.travel_mm
            hi_t, hi_s, hi_what = s.travel_mm, s, what
            lo_s = prev
            for _ in range(bisections):
                mid = 0.5 * (lo_t + hi_t)
                ms = probe.at_travel(mid, offset_deg, start=lo_s)
                g, hit = _touching(clearances(probe, ms, free_gap, edges), c0)
                if g <= 0.0:
                    hi_t, hi_s, hi_what = mid, ms, hit
                else:
                    lo_t, lo_s = mid, ms
            return Contact(offset_deg, hi_t, hi_s.force_N, hi_what, s.travel_mm, s.force_N)
        prev = s
    return Contact(offset_deg, None, None, "", 0.0 if prev is None else prev.travel_mm,
                   0.0 if prev is None else prev.force_N)
