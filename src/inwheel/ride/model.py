"""The planar ride model: a rigid body on wheels rolling over a road polyline.

Coordinates (SI): the body's centre of mass (X, Y) and pitch θ (counter-clockwise); for each
compliant wheel its rim centre (x_r, y_r). A rigid wheel (the comparisons) has no
coordinates of its own: its rim moves with the axle and its mass is part of the body.

Forces:

- gravity on the body (all parts, the hubs, rigid wheels) and on each rim;
- the wheel: the hub (on the axle, a body point A) displaced u = A − r from its rim centre;
  in the rim's frame (turned by the rolling angle φ = −(x_r − x_r0)/R) the table gives the
  force P(u) applied to the hub; the springs push the hub with −P − c u̇ and the rim with
  +P + c u̇ (c: the spring material's loss factor as an equivalent viscous damper,
  :func:`inwheel.ride.damping.viscous`, at the wheel's own mode on its static load);
- the road on each rim (a circle of the rolling radius R, :class:`inwheel.ride.roads.Contact`):
  per contact F_n = max(0, F(δ) + c_c δ̇) along the contact normal, F(δ) the tread's law
  (:func:`inwheel.tread.tread_law`, δ in mm), frictionless. The rim rolls kinematically (φ
  above) and its rotational inertia is left out: a free-rolling wheel's contact friction is
  its rolling inertia's reaction, small beside the normal forces;
- the hand at the handle point H: F_x = F_x0 + k_x (x_H0 + v t − x_H) + c_x (v − ẋ_H),
  F_y = F_y0 + k_y (y_H0 − y_H) − c_y ẏ_H, the preloads F_x0, F_y0 from the static
  equilibrium at the start (the hand carries its share of the weight).

``body.mode = "vertical"`` (the quarter vehicle): X = v t and θ = 0 are prescribed, the body
moves only vertically (no hand).

The equations are Newton–Euler, M Ẍ = ΣF_x, M Ÿ = ΣF_y − M g, J θ̈ = Σ (r × F), m_r r̈ = …,
integrated by scipy's ``solve_ivp`` (``LSODA``, rtol 1e-7) from the static equilibrium on a
flat road (:func:`static_state`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from inwheel.errors import ConvergenceError
from inwheel.ride.roads import Contact, Road, point_contacts

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
G = 9.80665


class ForceElement(Protocol):
    def force_N(self, ux_mm: float, uy_mm: float) -> tuple[float, float]: ...

    def stress_MPa(self, ux_mm: float, uy_mm: float) -> float: ...

    def potential_J(self, ux_mm: float, uy_mm: float, n: int = ...) -> float: ...


@dataclass
class Wheel:
    """One axle of the model (``count`` identical wheels side by side, carried as one).

    ``axle_m``: the axle in the vehicle frame; ``radius_m`` the rolling radius; ``contact``:
    F(δ_mm) → N, the tread's law; ``contact_damping_N_s_per_m`` per wheel; ``element``: the
    hub–rim force (None: a rigid wheel); ``damping_N_s_per_m`` of the springs (per wheel);
    ``rim_kg`` per wheel (a compliant wheel's rim coordinates carry it); ``hub_kg`` per wheel
    (on the axle, part of the body); ``contact_energy``: ∫F dδ (J) for energy balances;
    ``contact_loss_factor``: the tread's η (its damper is set from it on the static load)."""

    name: str
    axle_m: tuple[float, float]
    count: int
    radius_m: float
    contact: Callable[[float], float]
    contact_damping_N_s_per_m: float
    element: ForceElement | None
    damping_N_s_per_m: float
    rim_kg: float
    hub_kg: float
    contact_energy: Callable[[float], float] | None = None
    contact_loss_factor: float = 0.0


@dataclass
class Body:
    """The rigid body: mass, inertia about its centre of mass, the centre in the vehicle
    frame, the measured point (the load's centre of mass) in the vehicle frame."""

    mass_kg: float
    inertia_kg_m2: float
    cg_m: tuple[float, float]
    measure_m: tuple[float, float]


@dataclass
class Hand:
    point_m: tuple[float, float]
    kx: float
    cx: float
    ky: float
    cy: float


@dataclass
class Model:
    """The assembled planar model (see the module docstring). ``pointwise``: the road as a
    point follower under the lowest point of each circle (verification only)."""

    body: Body
    wheels: list[Wheel]
    hand: Hand | None
    road: Road
    speed_m_s: float
    vertical: bool = False
    gravity: float = G
    pointwise: bool = False
    preload: tuple[float, float] = (0.0, 0.0)
    x_h0: float = 0.0
    y_h0: float = 0.0
    rim0_x: list[float] = field(default_factory=list)
    _contact: Contact = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._contact = Contact(self.road)
        self.compliant = [i for i, w in enumerate(self.wheels) if w.element is not None]
        self.n = 3 + 2 * len(self.compliant)
        if not self.rim0_x:
            self.rim0_x = [0.0] * len(self.wheels)

    # --- kinematics -----------------------------------------------------------------------
    def rel(self, p: tuple[float, float]) -> tuple[float, float]:
        """A vehicle-frame point relative to the centre of mass (body frame)."""
        return p[0] - self.body.cg_m[0], p[1] - self.body.cg_m[1]

    def contacts(self, xc: float, yc: float, r: float, vx: float = 0.0
                 ) -> list[tuple[float, float, float, float]]:
        """[(δ, nx, ny, road speed along n)]: the road is fixed, except that a point
        follower's road point moves up its slope as the wheel rolls on."""
        if self.pointwise:
            return point_contacts(self.road, xc, yc, r, vx)
        return [(d, nx, ny, 0.0) for d, nx, ny in self._contact.contacts(xc, yc, r)]

    def evaluate(self, t: float, y: FloatArray, out: dict[str, Any] | None = None
                 ) -> FloatArray:
        """dy/dt of the state y = (q, q̇); ``out`` (if given) receives the forces."""
        n = self.n
        q, qd = y[:n], y[n:]
        X, Y, th = q[0], q[1], q[2]
        Xd, Yd, thd = qd[0], qd[1], qd[2]
        c, s = math.cos(th), math.sin(th)
        b = self.body
        Fx = 0.0
        Fy = -b.mass_kg * self.gravity
        Mz = 0.0
        acc = np.zeros(n)
        wheel_out = []
        for i, w in enumerate(self.wheels):
            px, py = self.rel(w.axle_m)
            rx, ry = c * px - s * py, s * px + c * py
            ax, ay = X + rx, Y + ry
            avx, avy = Xd - thd * ry, Yd + thd * rx
            fbx = fby = 0.0  # force of this axle's wheels on the body
            if w.element is None:
                cx, cy, cvx, cvy = ax, ay, avx, avy
            else:
                k = self.compliant.index(i)
                cx, cy = q[3 + 2 * k], q[4 + 2 * k]
                cvx, cvy = qd[3 + 2 * k], qd[4 + 2 * k]
            # road on one rim
            fcx = fcy = 0.0
            for d, nx, ny, vr in self.contacts(cx, cy, w.radius_m, cvx):
                dd = vr - (nx * cvx + ny * cvy)
                fn = w.contact(d * 1e3) + w.contact_damping_N_s_per_m * dd
                if fn > 0.0:
                    fcx += fn * nx
                    fcy += fn * ny
            ux, uy = ax - cx, ay - cy
            stress = 0.0
            if w.element is None:
                fbx += w.count * fcx
                fby += w.count * fcy
            else:
                phi = -(cx - self.rim0_x[i]) / w.radius_m
                cp, sp = math.cos(phi), math.sin(phi)
                uwx, uwy = (cp * ux + sp * uy) * 1e3, (-sp * ux + cp * uy) * 1e3
                pwx, pwy = w.element.force_N(uwx, uwy)
                pxw, pyw = cp * pwx - sp * pwy, sp * pwx + cp * pwy
                cd = w.damping_N_s_per_m
                hx = pxw + cd * (avx - cvx)
                hy = pyw + cd * (avy - cvy)
                fbx -= w.count * hx
                fby -= w.count * hy
                acc[3 + 2 * k] = (hx + fcx) / w.rim_kg
                acc[4 + 2 * k] = (hy + fcy) / w.rim_kg - self.gravity
                if out is not None:
                    stress = w.element.stress_MPa(uwx, uwy)
            Fx += fbx
            Fy += fby
            Mz += rx * fby - ry * fbx
            if out is not None:
                wheel_out.append((math.hypot(ux, uy) * 1e3, stress, math.hypot(fcx, fcy),
                                  fcx, fcy))
        hfx = hfy = 0.0
        if self.hand is not None and not self.vertical:
            h = self.hand
            px, py = self.rel(h.point_m)
            rx, ry = c * px - s * py, s * px + c * py
            hx, hy = X + rx, Y + ry
            hvx, hvy = Xd - thd * ry, Yd + thd * rx
            hfx = (self.preload[0] + h.kx * (self.x_h0 + self.speed_m_s * t - hx)
                   + h.cx * (self.speed_m_s - hvx))
            hfy = self.preload[1] + h.ky * (self.y_h0 - hy) - h.cy * hvy
            Fx += hfx
            Fy += hfy
            Mz += rx * hfy - ry * hfx
        if self.vertical:
            acc[0] = 0.0
            acc[2] = 0.0
        else:
            acc[0] = Fx / b.mass_kg
            acc[2] = Mz / b.inertia_kg_m2
        acc[1] = Fy / b.mass_kg
        if out is not None:
            out["wheels"] = wheel_out
            out["body_force"] = (Fx, Fy, Mz)
            out["hand"] = (hfx, hfy)
        return np.concatenate([qd, acc])

    def energy_J(self, t: float, y: FloatArray) -> float:
        """T + V (gravity, springs, contacts, the hand's springs): conserved without damping
        and without the moving hand target (speed 0 for the hand)."""
        n = self.n
        q, qd = y[:n], y[n:]
        b = self.body
        e = 0.5 * b.mass_kg * (qd[0] ** 2 + qd[1] ** 2) + 0.5 * b.inertia_kg_m2 * qd[2] ** 2
        e += b.mass_kg * self.gravity * q[1]
        c, s = math.cos(q[2]), math.sin(q[2])
        for i, w in enumerate(self.wheels):
            px, py = self.rel(w.axle_m)
            ax, ay = q[0] + c * px - s * py, q[1] + s * px + c * py
            if w.element is None:
                cx, cy = ax, ay
            else:
                k = self.compliant.index(i)
                cx, cy = q[3 + 2 * k], q[4 + 2 * k]
                e += w.count * (0.5 * w.rim_kg * (qd[3 + 2 * k] ** 2 + qd[4 + 2 * k] ** 2)
                                + w.rim_kg * self.gravity * cy)
                phi = -(cx - self.rim0_x[i]) / w.radius_m
                cp, sp = math.cos(phi), math.sin(phi)
                ux, uy = ax - cx, ay - cy
                e += w.count * w.element.potential_J((cp * ux + sp * uy) * 1e3,
                                                     (-sp * ux + cp * uy) * 1e3)
            assert w.contact_energy is not None
            for d, _, _, _ in self.contacts(cx, cy, w.radius_m):
                e += w.count * w.contact_energy(d * 1e3)
        if self.hand is not None and not self.vertical:
            h = self.hand
            px, py = self.rel(h.point_m)
            hx, hy = q[0] + c * px - s * py, q[1] + s * px + c * py
            dx, dy = hx - self.x_h0 - self.speed_m_s * t, hy - self.y_h0
            e += 0.5 * h.kx * dx**2 - self.preload[0] * dx
            e += 0.5 * h.ky * dy**2 - self.preload[1] * dy
        return float(e)


def steady_velocity(m: Model) -> FloatArray:
    """q̇ of the steady run on a flat road: everything moving forward at the speed."""
    v = np.zeros(m.n)
    v[0] = m.speed_m_s
    for k in range(len(m.compliant)):
        v[3 + 2 * k] = m.speed_m_s
    return v


def static_state(m: Model) -> FloatArray:
    """The static equilibrium on the road at x = 0 (the road must be flat there): the body's
    height and pitch, the rims, and the hand's preloads (set on ``m``); returns q."""
    from scipy.optimize import least_squares

    # vehicle frame → world: the first axle at (0, R0) above the road at x = 0
    lift = m.wheels[0].radius_m + float(m.road.height_m(0.0))
    q0 = np.zeros(m.n)
    q0[0], q0[1] = m.body.cg_m[0], m.body.cg_m[1] + lift
    for k, i in enumerate(m.compliant):
        w = m.wheels[i]
        q0[3 + 2 * k], q0[4 + 2 * k] = w.axle_m[0], w.axle_m[1] + lift
    hand = m.hand is not None and not m.vertical
    if hand:
        assert m.hand is not None
        m.x_h0, m.y_h0 = m.hand.point_m[0], m.hand.point_m[1] + lift
    free = [1] if m.vertical else [1, 2]
    free += list(range(3, m.n))
    n_pre = 0
    if hand:
        assert m.hand is not None
        n_pre = 2 if m.hand.ky > 0 else 1
    scale_f = m.body.mass_kg * m.gravity

    def unpack(z: FloatArray) -> FloatArray:
        q = q0.copy()
        q[free] = z[:len(free)]
        if n_pre:
            pre = list(z[len(free):] * scale_f)
            m.preload = (pre[0], pre[1] if n_pre == 2 else 0.0)
        return q

    def resid(z: FloatArray) -> FloatArray:
        q = unpack(z)
        y = np.concatenate([q, steady_velocity(m)])
        a = m.evaluate(0.0, y)[m.n:]
        r = [a[0]] if hand else []
        r += [a[i] for i in free]
        if n_pre == 2:
            assert m.hand is not None
            c, s = math.cos(q[2]), math.sin(q[2])
            px, py = m.rel(m.hand.point_m)
            r.append((q[1] + s * px + c * py - m.y_h0) * 100.0)
        return np.array(r)

    # a first guess with every wheel pressed into the road (the rims 1 mm, the body 5 mm):
    # a guess with the wheels just touching can end on a hand that carries everything
    q0[1] -= 0.005
    for k in range(len(m.compliant)):
        q0[4 + 2 * k] -= 0.001
    z0 = np.concatenate([q0[free], np.zeros(n_pre)])
    sol = least_squares(resid, z0, xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
    if not sol.success or float(np.max(np.abs(sol.fun))) > 1e-6:
        raise ConvergenceError(f"no static equilibrium of the vehicle on the road (residual "
                               f"{float(np.max(np.abs(sol.fun))):.3g} m/s²): check the masses "
                               "and the wheel positions")
    q = unpack(sol.x)
    out: dict[str, Any] = {}
    m.evaluate(0.0, np.concatenate([q, steady_velocity(m)]), out)
    for w, wo in zip(m.wheels, out["wheels"], strict=True):
        if not wo[2] > 0.0:
            raise ConvergenceError(f"the static equilibrium found has wheel {w.name!r} off the "
                                   "road: check the wheel positions and the handle")
    if hand:
        # the handle height the hand holds: where it sits at the equilibrium
        assert m.hand is not None
        c, s = math.cos(q[2]), math.sin(q[2])
        px, py = m.rel(m.hand.point_m)
        xh, yh = q[0] + c * px - s * py, q[1] + s * px + c * py
        # the hand's rest point moves to where the handle sits; its springs' share of the
        # force goes into the preloads (the same force at the start)
        m.preload = (m.preload[0] + m.hand.kx * (m.x_h0 - xh),
                     m.preload[1] + m.hand.ky * (m.y_h0 - yh))
        m.x_h0, m.y_h0 = xh, yh
    return q


@dataclass(frozen=True)
class History:
    """Time histories sampled at ``t_s`` (n,). Load accelerations (the measured point,
    dynamic part: gravity not included) ``ax_m_s2``, ``ay_m_s2``; per wheel (n, n_wheels):
    ``travel_mm`` |u|, ``stress_MPa``, ``contact_force_N`` (per wheel, the road's force
    magnitude), ``in_contact``; the body ``x_m``, ``y_m``, ``pitch_rad``; per wheel the rim
    centre ``rim_x_m``, ``rim_y_m``; ``hand_force_N`` (n, 2)."""

    t_s: FloatArray
    ax_m_s2: FloatArray
    ay_m_s2: FloatArray
    travel_mm: FloatArray
    stress_MPa: FloatArray
    contact_force_N: FloatArray
    in_contact: NDArray[np.bool_]
    x_m: FloatArray
    y_m: FloatArray
    pitch_rad: FloatArray
    rim_x_m: FloatArray
    rim_y_m: FloatArray
    hand_force_N: FloatArray
    energy_J: FloatArray | None = None
    nfev: int = 0


def simulate(m: Model, t_end: float, sample_hz: float = 2000.0, max_step: float = 2e-3,
             rtol: float = 1e-6, atol: float = 1e-9, energy: bool = False,
             y0: FloatArray | None = None, method: str = "LSODA") -> History:
    """Integrate from the static equilibrium (or ``y0``) to ``t_end`` (s)."""
    from scipy.integrate import solve_ivp

    if y0 is None:
        y0 = np.concatenate([static_state(m), steady_velocity(m)])
    for k, i in enumerate(m.compliant):
        m.rim0_x[i] = float(y0[3 + 2 * k])
    t_out = np.arange(0.0, t_end + 0.5 / sample_hz, 1.0 / sample_hz)
    sol = solve_ivp(m.evaluate, (0.0, float(t_out[-1])), y0, method=method, t_eval=t_out,
                    rtol=rtol, atol=atol, max_step=max_step)
    if not sol.success:
        raise ConvergenceError(f"the ride integration failed at t = {sol.t[-1]:.4g} s: "
                               f"{sol.message}")
    nt = sol.t.size
    nw = len(m.wheels)
    ax = np.zeros(nt)
    ay = np.zeros(nt)
    trav = np.zeros((nt, nw))
    sig = np.zeros((nt, nw))
    fc = np.zeros((nt, nw))
    rx = np.zeros((nt, nw))
    ry = np.zeros((nt, nw))
    hand = np.zeros((nt, 2))
    en = np.zeros(nt) if energy else None
    mx, my = m.rel(m.body.measure_m)
    n = m.n
    for j in range(nt):
        y = sol.y[:, j]
        out: dict[str, Any] = {}
        d = m.evaluate(float(sol.t[j]), y, out)
        a = d[n:]
        th, thd = y[2], y[n + 2]
        c, s = math.cos(th), math.sin(th)
        px, py = c * mx - s * my, s * mx + c * my
        ax[j] = a[0] - a[2] * py - thd**2 * px
        ay[j] = a[1] + a[2] * px - thd**2 * py
        for i, wo in enumerate(out["wheels"]):
            trav[j, i], sig[j, i], fc[j, i] = wo[0], wo[1], wo[2]
        hand[j] = out["hand"]
        for i, w in enumerate(m.wheels):
            if w.element is None:
                ppx, ppy = m.rel(w.axle_m)
                rx[j, i] = y[0] + c * ppx - s * ppy
                ry[j, i] = y[1] + s * ppx + c * ppy
            else:
                k = m.compliant.index(i)
                rx[j, i], ry[j, i] = y[3 + 2 * k], y[4 + 2 * k]
        if en is not None:
            en[j] = m.energy_J(float(sol.t[j]), y)
    return History(sol.t, ax, ay, trav, sig, fc, fc > 0.0, sol.y[0].copy(), sol.y[1].copy(),
                   sol.y[2].copy(), rx, ry, hand, en, int(sol.nfev))
