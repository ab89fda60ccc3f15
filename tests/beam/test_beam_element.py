"""Property tests of the corotational element kernel."""

from __future__ import annotations

import math

import numpy as np

from inwheel.beam import kernels
from inwheel.beam.model import local_coefficients


def element(n: int = 3, seed: int = 0):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    X0 = np.cumsum(rng.uniform(0.5, 1.5, size=(n + 1, 2)), axis=0)
    seg = np.diff(X0, axis=0)
    L0 = np.linalg.norm(seg, axis=1)
    EA = np.full(n, 5e4)
    EI = np.full(n, 2e3)
    GAs = np.full(n, 1e4)
    ka, kb11, kb12 = local_coefficients(L0, EA, EI, GAs)
    return X0, L0, seg[:, 0] / L0, seg[:, 1] / L0, ka, kb11, kb12


def response(X0, L0, c0, s0, ka, kb11, kb12, d):  # type: ignore[no-untyped-def]
    n = len(L0)
    fe, Ke, fl = np.zeros((n, 6)), np.zeros((n, 6, 6)), np.zeros((n, 3))
    kernels.element_response(X0, L0, c0, s0, ka, kb11, kb12, d, fe, Ke, fl)
    return fe, Ke, fl


def test_tangent_equals_finite_difference_of_internal_force() -> None:
    geo = element()
    rng = np.random.default_rng(1)
    d = rng.normal(scale=0.3, size=(4, 3))
    d[:, 2] += 2.5  # large rotations
    fe, Ke, _ = response(*geo, d)
    h = 1e-6
    for e in range(3):
        fd = np.zeros((6, 6))
        for j in range(6):
            node, q = e + j // 3, j % 3
            dp, dm = d.copy(), d.copy()
            dp[node, q] += h
            dm[node, q] -= h
            fp = response(*geo, dp)[0][e]
            fm = response(*geo, dm)[0][e]
            fd[:, j] = (fp - fm) / (2 * h)
        assert np.allclose(Ke[e], fd, rtol=1e-6, atol=1e-6 * np.abs(Ke[e]).max())
        assert np.allclose(Ke[e], Ke[e].T, atol=1e-9 * np.abs(Ke[e]).max())


def test_rigid_body_motion_gives_zero_force() -> None:
    X0, *rest = element()
    rot = 1.3 + 2 * math.pi  # beyond a full turn
    c, s = math.cos(rot), math.sin(rot)
    R = np.array([[c, -s], [s, c]])
    shift = np.array([4.0, -2.0])
    d = np.zeros((4, 3))
    d[:, :2] = X0 @ R.T + shift - X0
    d[:, 2] = rot
    fe, _, fl = response(X0, *rest, d)
    assert np.abs(fe).max() < 1e-9 * 5e4
    assert np.abs(fl).max() < 1e-9 * 5e4


def test_three_zero_modes_when_unsupported() -> None:
    X0, *rest = element(n=1)
    _, Ke, _ = response(X0, *rest, np.zeros((2, 3)))
    ev = np.linalg.eigvalsh(Ke[0])
    assert np.sum(np.abs(ev) < 1e-9 * ev.max()) == 3
    assert np.all(ev > -1e-9 * ev.max())
