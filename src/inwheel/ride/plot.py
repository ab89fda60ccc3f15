"""Figures of a ride: time histories (load accelerations, hub travel, spring stress, contact
force) beside the comparison wheels, the W_k-weighted spectra, and an animation of the run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from inwheel.ride import iso2631

if TYPE_CHECKING:
    from inwheel.ride.run import RideResult

COLORS = {"compliant": "C0", "rigid": "C3", "pneumatic": "C2"}
LABELS = {"compliant": "compliant wheel", "rigid": "rigid wheel", "pneumatic": "pneumatic tyre"}


def _mpl() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_ride(res: RideResult, path: str | Path) -> Path:
    """Six panels against time: load vertical and horizontal acceleration, hub travel,
    spring stress, contact force; and the weighted vertical spectra."""
    plt = _mpl()
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), constrained_layout=True)
    fs = res.sample_hz
    for kind, run in res.runs.items():
        h = run.history
        col, lab = COLORS[kind], LABELS[kind]
        ax[0, 0].plot(h.t_s, h.ay_m_s2, color=col, lw=0.8, label=lab)
        ax[0, 1].plot(h.t_s, h.ax_m_s2, color=col, lw=0.8, label=lab)
        ax[2, 0].plot(h.t_s, h.contact_force_N[:, 0], color=col, lw=0.8, label=lab)
        if kind == "compliant":
            for i in range(h.travel_mm.shape[1]):
                ax[1, 0].plot(h.t_s, h.travel_mm[:, i], color=f"C{i}", lw=0.9,
                              label=run.assembly.model.wheels[i].name)
                ax[1, 1].plot(h.t_s, h.stress_MPa[:, i], color=f"C{i}", lw=0.9,
                              label=run.assembly.model.wheels[i].name)
        aw = iso2631.weight(h.ay_m_s2, fs, "Wk")
        f = np.fft.rfftfreq(aw.size, 1 / fs)
        spec = np.abs(np.fft.rfft(aw)) * 2 / aw.size
        ax[2, 1].loglog(f[1:], spec[1:], color=col, lw=0.8, label=lab)
    ax[0, 0].set(title="load: vertical acceleration", ylabel="m/s²")
    ax[0, 1].set(title="load: horizontal acceleration", ylabel="m/s²")
    ax[1, 0].set(title="hub travel relative to the rim", ylabel="mm")
    ax[1, 1].set(title="peak spring stress (wheel model)", ylabel="MPa")
    ax[2, 0].set(title="road contact force, first wheel", ylabel="N", xlabel="t (s)")
    ax[2, 1].set(title="W_k-weighted vertical acceleration spectrum", ylabel="m/s²",
                 xlabel="f (Hz)", xlim=(0.3, 200))
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    ax[1, 0].set_xlabel("t (s)")
    ax[1, 1].set_xlabel("t (s)")
    fig.suptitle(f"{res.vehicle} on {res.design}: {res.road} at {res.speed_m_s:g} m/s")
    p = Path(path)
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return p


def animate_ride(res: RideResult, path: str | Path, fps: int = 25, exaggerate: float = 1.0
                 ) -> Path:
    """A GIF of the compliant run: road, wheel outlines, hub points, the body's points."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    plt = _mpl()
    run = res.runs["compliant"]
    h = run.history
    m = run.assembly.model
    stride = max(int(res.sample_hz / fps), 1)
    idx = np.arange(0, h.t_s.size, stride)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    xr = m.road.x_m
    lo, hi = float(h.x_m.min()) - 1.2, float(h.x_m.max()) + 1.2
    sel = (xr > lo) & (xr < hi)
    # the road in the window: its vertices there and its heights at the window's edges
    rx = np.concatenate([[lo], xr[sel], [hi]])
    ry = np.concatenate([m.road.height_m(lo).ravel(), m.road.y_m[sel],
                         m.road.height_m(hi).ravel()])
    ax.plot(rx, ry, "k-", lw=1.5)
    ax.set_aspect("equal")
    ax.set_xlim(lo, hi)
    ax.set_ylim(float(ry.min()) - 0.1, float(h.y_m.max()) + 1.0)
    circles = []
    for w in m.wheels:
        c = plt.Circle((0, 0), w.radius_m, fill=False, color="C0", lw=1.5)
        ax.add_patch(c)
        circles.append(c)
    (body_line,) = ax.plot([], [], "o-", color="C1", lw=2)
    (hubs,) = ax.plot([], [], "k+", ms=8)
    text = ax.text(0.02, 0.95, "", transform=ax.transAxes, va="top")
    pts = [w.axle_m for w in m.wheels] + [m.body.measure_m]
    if m.hand is not None:
        pts.append(m.hand.point_m)

    def frame(j: int) -> list[Any]:
        k = int(idx[j])
        th = h.pitch_rad[k]
        c, s = math.cos(th), math.sin(th)
        xs, ys = [], []
        for p in pts:
            px, py = m.rel(p)
            xs.append(h.x_m[k] + c * px - s * py)
            ys.append(h.y_m[k] + s * px + c * py)
        nw = len(m.wheels)
        body_line.set_data(xs, ys)
        hx = [xs[i] for i in range(nw)]
        hy = [ys[i] for i in range(nw)]
        hubs.set_data(hx, hy)
        for i, circ in enumerate(circles):
            rx, ry = h.rim_x_m[k, i], h.rim_y_m[k, i]
            circ.center = (hx[i] + exaggerate * (rx - hx[i]), hy[i] + exaggerate * (ry - hy[i]))
        text.set_text(f"t = {h.t_s[k]:.2f} s   travel {h.travel_mm[k].max():.1f} mm   "
                      f"a_z {h.ay_m_s2[k]:+.1f} m/s²")
        return [body_line, hubs, text, *circles]

    anim = FuncAnimation(fig, frame, frames=idx.size, blit=False)
    p = Path(path)
    anim.save(p, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return p
