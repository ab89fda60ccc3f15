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
from numpy.typing import NDArray

from inwheel.requirements.probe import Probe, State

FloatArray = NDArray[np.float64]


def polyline_clearance(P: FloatArray, hp: FloatArray, Q: FloatArray, hq: FloatArray
                       ) -> FloatArray:
    """For every point of P (m, 2) with section height hp (m,), the clearance to the
    polyline Q (k, 2) with heights hq (k,): min over Q's segments of distance − (hp + h)/2,
    h interpolated at the closest point (mm, negative = overlap)."""
    from scipy.spatial import cKDTree

    A, B = Q[:-1], Q[1:]
    AB = B - A
    # only points near Q can touch it: a point within (hp + h)/2 <= hmax of a segment has a
    # node of Q within hmax + (longest segment)/2; the others get that distance as a bound
    reach = float(np.max(hp) + np.max(hq)) * 0.5 + 0.5 * float(np.sqrt(np.max(
        np.einsum("ij,ij->i", AB, AB))))
    nn, _ = cKDTree(Q).query(P)
    near = nn < reach
    out = nn - reach + 1e-9
    if not np.any(near):
        return out
    P, hp = P[near], hp[near]
    L2 = np.maximum(np.einsum("ij,ij->i", AB, AB), 1e-300)
    AP = P[:, None, :] - A[None, :, :]
    t = np.clip(np.einsum("mkj,kj->mk", AP, AB) / L2, 0.0, 1.0)
    close = A[None] + t[..., None] * AB[None]
    dist = np.linalg.norm(P[:, None, :] - close, axis=-1)
    h = hq[:-1][None] + t * (hq[1:] - hq[:-1])[None]
    out[near] = np.min(dist - 0.5 * (hp[:, None] + h), axis=1)
    return out


def clearances(probe: Probe, state: State | None, free_gap: float
               ) -> dict[str, FloatArray]:
    """Clearances (mm) at ``state`` (None: unloaded) by kind: ``neighbour`` (N_SPK, n+1) spring
    k to spring k+1 (both ways, the smaller), ``hub body`` and ``rim body`` (N_SPK, n+1), and
    ``hub body–rim body`` (1,)."""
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


def counted(c0: dict[str, FloatArray], h: FloatArray) -> dict[str, NDArray[np.bool_]]:
    """The sections a contact check counts, from the unloaded clearances ``c0``: those clear
    in the unloaded wheel, less the joint zones: from the rim end (body: rim) or the hub end
    (hub) every section up to the first that is clear of the body by half its height."""
    out = {k: v > 0.0 for k, v in c0.items()}
    for body, order in (("rim body", slice(None)), ("hub body", slice(None, None, -1))):
        m = out[body]
        for k in range(m.shape[0]):
            clear = c0[body][k][order] >= 0.5 * h[order]
            first = int(np.argmax(clear)) if np.any(clear) else clear.size
            idx = np.arange(m.shape[1])[order][:first]
            m[k, idx] = False
    return out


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
    c0 = counted(clearances(probe, None, free_gap), probe.heights_mm)
    ramp = probe.ramp(free_gap, offset_deg, steps)
    prev: State | None = None
    for s in ramp:
        gap, what = _touching(clearances(probe, s, free_gap), c0)
        if gap <= 0.0:
            lo_t = 0.0 if prev is None else prev.travel_mm
            hi_t, hi_s, hi_what = s.travel_mm, s, what
            lo_s = prev
            for _ in range(bisections):
                mid = 0.5 * (lo_t + hi_t)
                ms = probe.at_travel(mid, offset_deg, start=lo_s)
                g, w = _touching(clearances(probe, ms, free_gap), c0)
                if g <= 0.0:
                    hi_t, hi_s, hi_what = mid, ms, w
                else:
                    lo_t, lo_s = mid, ms
            return Contact(offset_deg, hi_t, hi_s.force_N, hi_what, s.travel_mm, s.force_N)
        prev = s
    last = ramp[-1] if ramp else None
    return Contact(offset_deg, None, None, "", 0.0 if last is None else last.travel_mm,
                   0.0 if last is None else last.force_N)
