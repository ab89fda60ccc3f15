"""Each requirement of a test list checked on the beam model: one or more :class:`Row` per
requirement, with value, limit, margin and status (``docs/requirements.md`` has the
definitions, the choices and the bundled designs' tables).

Margins are relative and positive when the requirement holds: (limit − value)/limit for an
upper limit, (value − limit)/limit for a lower one; status ``pass`` when margin ≥ 0, ``fail``
otherwise, ``not computed`` (with the reason in ``note``) when the library lacks the model or
the data. Nothing that is not computed passes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from inwheel.design import Design
from inwheel.errors import ConvergenceError, InputError, MissingDependencyError
from inwheel.requirements import fatigue
from inwheel.requirements.contact import first_contact
from inwheel.requirements.probe import Probe, State, energy_J, with_stopper
from inwheel.requirements.spec import NEEDS, Requirement, Requirements
from inwheel.response import fluctuation_angles

if TYPE_CHECKING:
    from inwheel.calculix.side import SideLoadOptions
    from inwheel.solvers import Prepared

#: the side load's linear (small-deflection) result is flagged beyond these
SMALL_TILT_DEG = 5.0
SMALL_DEFLECTION = 0.05  # × the rim body radius

Status = Literal["pass", "fail", "not computed"]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Row:
    """One line of the requirements table. ``value``/``limit`` in ``unit``; ``margin``
    relative (None when not computed); ``model``: what computed it; ``note``: how to read it
    (where, the reason it was not computed); ``extras``: further numbers, names with units."""

    name: str
    kind: str
    value: float | None
    limit: float | None
    unit: str
    margin: float | None
    status: Status
    model: str
    note: str = ""
    extras: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "kind": self.kind, "value": self.value,
                               "limit": self.limit, "unit": self.unit, "margin": self.margin,
                               "status": self.status, "model": self.model, "note": self.note}
        out.update(self.extras)
        return out


def upper(name: str, kind: str, value: float, limit: float, unit: str, model: str,
          note: str = "", **extras: Any) -> Row:
    """A row for value ≤ limit."""
    margin = (limit - value) / limit
    return Row(name, kind, value, limit, unit, margin, "pass" if margin >= 0 else "fail",
               model, note, extras)


def lower(name: str, kind: str, value: float, limit: float, unit: str, model: str,
          note: str = "", **extras: Any) -> Row:
    """A row for value ≥ limit."""
    margin = (value - limit) / limit
    return Row(name, kind, value, limit, unit, margin, "pass" if margin >= 0 else "fail",
               model, note, extras)


def not_computed(req: Requirement, needs: str, unit: str = "", name: str | None = None
                 ) -> Row:
    return Row(name or req.name, req.kind, None, None, unit, None, "not computed", "—",
               f"not computed: needs {needs}")


class Evaluator:
    """The test list on one design: a :class:`Probe` (beam model) shared by every
    requirement, so solves at the same load and angle are made once."""

    def __init__(self, design: Design, reqs: Requirements,
                 side_options: SideLoadOptions | None = None, *,
                 prepared: Prepared | None = None, loop: bool = False) -> None:
        self.design = design
        self.reqs = reqs
        self.side_options = side_options
        self.loop = loop  # in an optimization loop: skip what only informs (yield travel)
        self.probe = Probe(design, prepared)
        self.offsets = [float(a) for a in fluctuation_angles(design.wheel.n_spokes,
                                                             design.load.angles)]
        self.free_gap = float(design.wheel.rim_body - design.wheel.hub_body)

    # -- helpers ---------------------------------------------------------------------------
    def nominal(self, req: Requirement) -> float:
        if req.load is not None:
            return req.load
        ld = self.design.load
        if ld.type != "force":
            raise InputError(f"the design's load is a displacement: give the force (N) this "
                             f"{req.kind} requirement is checked at", f"requirements.{req.name}"
                             ".load")
        return abs(float(ld.value))

    def at_angles(self, force: float, probe: Probe | None = None) -> list[State]:
        p = probe or self.probe
        out: list[State] = []
        for off in self.offsets:
            out.append(p.at_force(force, off, start=out[-1] if out else None))
        return out

    def allowable(self, safety: float | None) -> tuple[float | None, str]:
        """yield / safety factor (None and the missing field without a yield strength)."""
        y = self.design.material.yield_strength
        if y is None:
            return None, "material.yield_strength"
        return y / (safety or 1.0), ""

    # -- kinds -----------------------------------------------------------------------------
    def stiffness(self, req: Requirement, probe: Probe | None = None, name: str | None = None,
                  note: str = "") -> Row:
        force = self.nominal(req)
        states = self.at_angles(force, probe)
        k = np.array([s.force_N / s.travel_mm for s in states])
        return _band(name or req.name, req.kind, k, req.min, req.max, "N/mm",
                     (probe or self.probe).label, self.offsets,
                     f"K = F/travel at {force:.4g} N, {len(k)} load angles; "
                     f"K {k.min():.4g} … {k.max():.4g} N/mm" + (f"; {note}" if note else ""))

    def travel(self, req: Requirement) -> Row:
        force = self.nominal(req)
        t = np.array([s.travel_mm for s in self.at_angles(force)])
        return _band(req.name, req.kind, t, req.min, req.max, "mm", self.probe.label,
                     self.offsets, f"hub travel at {force:.4g} N, {len(t)} load angles; "
                     f"{t.min():.4g} … {t.max():.4g} mm")

    def _stopper_gap(self) -> tuple[float | None, str]:
        gap = self.reqs.stopper_gap
        if gap is not None and gap >= self.free_gap:
            return None, (f"the stopper gap {gap:g} mm is not below the free gap "
                          f"{self.free_gap:.4g} mm between hub body and rim body: the hub "
                          "reaches the rim before the stopper")
        return gap, ""

    def stopper(self, req: Requirement) -> list[Row]:
        gap, why = self._stopper_gap()
        allow, missing = self.allowable(req.safety_factor)
        if allow is None:
            return [not_computed(req, missing, "MPa")]
        if gap is None:
            return [Row(req.name, req.kind, None, self.reqs.stopper_gap, "mm", None, "fail",
                        self.probe.label, why)]
        assert req.load is not None
        ks = self.reqs.stopper_stiffness
        worst = None
        for off in self.offsets:
            ld = with_stopper(self.probe, req.load, off, gap, ks)
            if worst is None or ld.state.peak_MPa > worst.state.peak_MPa:
                worst = ld
        assert worst is not None
        sf = req.safety_factor or 1.0
        kind = "rigid" if ks <= 0 else f"{ks:g} N/mm"
        share = (f"the stopper ({kind}, gap {gap:g} mm) carries {worst.stopper_force_N:.4g} N "
                 f"of {req.load:.4g} N at {worst.travel_mm:.4g} mm" if worst.engaged else
                 f"the stopper (gap {gap:g} mm) is not reached: travel "
                 f"{worst.travel_mm:.4g} mm")
        rows = [upper(req.name, req.kind, worst.state.peak_MPa, allow, "MPa", self.probe.label,
                      f"peak spring stress under {req.load:.4g} N vs yield/{sf:g}; {share}; "
                      f"load angle {worst.state.offset_deg:.3g}°",
                      travel_mm=worst.travel_mm, stopper_force_N=worst.stopper_force_N,
                      spring_force_N=worst.spring_force_N)]
        # the stopper engages before any spring yields: the stress at the gap < yield
        y = self.design.material.yield_strength
        assert y is not None
        at_gap = max((self.probe.at_travel(gap, off) for off in self.offsets),
                     key=lambda s: s.peak_MPa)
        first_yield = None if self.loop else self.yield_travel(at_gap.offset_deg, y, gap)
        where = ("the yield travel is not computed in an optimization loop" if self.loop else
                 "the springs do not reach yield before the hub reaches the rim body"
                 if first_yield is None else
                 f"the springs reach yield at {first_yield:.4g} mm of travel")
        rows.append(upper(f"{req.name}/engage", req.kind, at_gap.peak_MPa, y, "MPa",
                          self.probe.label,
                          f"peak spring stress when the stopper engages ({gap:g} mm, "
                          f"{at_gap.force_N:.4g} N) vs yield (the stopper must engage before any "
                          f"spring yields); {where} (load angle {at_gap.offset_deg:.3g}°)",
                          force_at_gap_N=at_gap.force_N, yield_travel_mm=first_yield))
        return rows

    def yield_travel(self, offset_deg: float, yield_MPa: float, gap: float,
                     iterations: int = 60) -> float | None:
        """The hub travel (mm) at which the springs' peak stress reaches ``yield_MPa`` at load
        angle ``offset_deg`` (bisection on displacement-controlled solves), searched below the
        free gap; None when they stay below yield there."""
        hi = gap if self.probe.at_travel(gap, offset_deg).peak_MPa >= yield_MPa else None
        lo = 0.0
        if hi is None:
            lo = gap
            top = 0.999 * self.free_gap
            try:
                if self.probe.at_travel(top, offset_deg).peak_MPa < yield_MPa:
                    return None
            except ConvergenceError:
                return None
            hi = top
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            if self.probe.at_travel(mid, offset_deg).peak_MPa >= yield_MPa:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-7 * hi:
                break
        return 0.5 * (lo + hi)

    def contact(self, req: Requirement) -> Row:
        worst = None
        for off in self.offsets:
            c = first_contact(self.probe, off, self.free_gap)
            if worst is None or (c.force_N is not None and (
                    worst.force_N is None or c.force_N < worst.force_N)):
                worst = c
        assert worst is not None
        if worst.force_N is None:  # the model stopped converging before any contact
            reached_f, reached_t = worst.reached_force_N, worst.reached_travel_mm
            ok = (req.load is not None and reached_f >= req.load) or (
                req.travel is not None and reached_t >= req.travel)
            note = (f"no contact up to {reached_t:.4g} mm / {reached_f:.4g} N, where the beam "
                    "solve stopped converging")
            if ok:
                return Row(req.name, req.kind, None, req.load or req.travel,
                           "N" if req.load is not None else "mm", None, "pass",
                           self.probe.label, note)
            return Row(req.name, req.kind, None, req.load or req.travel,
                       "N" if req.load is not None else "mm", None, "not computed", "—",
                       "not computed: " + note)
        assert worst.travel_mm is not None
        note = (f"first contact: {worst.what} at {worst.travel_mm:.4g} mm, {worst.force_N:.4g} N "
                f"(load angle {worst.offset_deg:.3g}°; deformed centrelines with their section "
                "heights)")
        extras = {"contact_travel_mm": worst.travel_mm, "contact_force_N": worst.force_N,
                  "contact": worst.what}
        if req.load is not None:
            return lower(req.name, req.kind, worst.force_N, req.load, "N", self.probe.label,
                         note, **extras)
        assert req.travel is not None
        return lower(req.name, req.kind, worst.travel_mm, req.travel, "mm", self.probe.label,
                     note, **extras)

    def _fatigue_material(self, req: Requirement) -> tuple[fatigue.SNCurve | None, str]:
        miss = fatigue.missing_fatigue_data(self.design.material)
        if miss:
            return None, ", ".join(miss) + f" of {self.design.material.name}"
        return fatigue.sn_curve(self.design.material), ""

    def cyclic(self, req: Requirement) -> Row:
        curve, miss = self._fatigue_material(req)
        if curve is None:
            return not_computed(req, miss, "MPa")
        assert req.cycles is not None
        if req.travel is not None and req.travel >= self.free_gap:
            return Row(req.name, req.kind, None, req.travel, "mm", None, "fail",
                       self.probe.label, f"the travel {req.travel:g} mm is not below the free "
                       f"gap {self.free_gap:.4g} mm: the hub reaches the rim body first")
        gap, _ = self._stopper_gap()
        states = []
        for off in self.offsets:
            if req.travel is not None:
                states.append(self.probe.at_travel(req.travel, off))
            else:
                assert req.load is not None
                states.append(with_stopper(self.probe, req.load, off, gap,
                                           self.reqs.stopper_stiffness).state)
        best = (-1.0, 0.0, 0.0, states[0])
        for s in states:  # 0 → σ: amplitude = mean = σ/2 at every fibre
            sig = s.fibre_MPa.ravel()
            amp = fatigue.goodman_MPa(0.5 * np.abs(sig), 0.5 * sig, curve.ultimate_MPa)
            j = int(np.argmax(amp))
            if amp[j] > best[0]:
                best = (float(amp[j]), float(0.5 * abs(sig[j])), float(0.5 * sig[j]), s)
        amp_eq, sa, sm, s = best
        life = curve.life_cycles(amp_eq)
        limit = curve.strength_MPa(req.cycles)
        what = f"0 → {req.travel:g} mm" if req.travel is not None else f"0 → {req.load:g} N"
        life_text = "no failure predicted (below the endurance limit)" if math.isinf(life) \
            else f"predicted life {life:.3g} cycles"
        return upper(req.name, req.kind, amp_eq, limit, "MPa", self.probe.label + " + Goodman",
                     f"{what} × {req.cycles:.3g}: at the critical fibre amplitude {sa:.3g} MPa, "
                     f"mean {sm:.3g} MPa → fully reversed {amp_eq:.3g} MPa vs S-N strength "
                     f"{limit:.3g} MPa at {req.cycles:.3g} cycles; {life_text}",
                     stress_amplitude_MPa=sa, stress_mean_MPa=sm,
                     life_cycles=None if math.isinf(life) else life)

    def wheel_diameter(self) -> float:
        if self.reqs.wheel_diameter is not None:
            return self.reqs.wheel_diameter
        t = self.design.tread
        if t is not None and t.outer_radius is not None:
            return 2.0 * t.outer_radius
        return 2.0 * self.design.wheel.rim_body

    def rolling_fatigue(self, req: Requirement, per_pitch: int = 12) -> Row:
        curve, miss = self._fatigue_material(req)
        if curve is None:
            return not_computed(req, miss, "")
        force = self.nominal(req)
        n = self.design.wheel.n_spokes
        pitch = 360.0 / n
        thetas = [pitch * j / per_pitch for j in range(per_pitch)]
        gap, _ = self._stopper_gap()
        states: list[State] = []
        for th in thetas:
            if gap is None:
                states.append(self.probe.at_force(force, th,
                                                  start=states[-1] if states else None))
            else:  # a load that reaches the stopper at some angle is held there
                states.append(with_stopper(self.probe, force, th, gap,
                                           self.reqs.stopper_stiffness).state)
        # spring 0 with the load at offset θ + k·pitch sees what spring (−k mod N) sees at θ
        rows: list[FloatArray] = []
        for k in range(n):
            src = (-k) % n
            rows.extend(s.fibre_MPa[src].reshape(-1) for s in states)
        hist = np.array(rows)  # (N·per_pitch, points) over one revolution
        dmg_rev, j = fatigue.worst_damage(hist, curve)
        dia = self.wheel_diameter()
        if req.revolutions is not None:
            revs = req.revolutions
        else:
            assert req.distance is not None
            revs = req.distance * 1e6 / (math.pi * dia)
        damage = dmg_rev * revs
        life_rev = math.inf if dmg_rev == 0 else 1.0 / dmg_rev
        life_km = life_rev * math.pi * dia / 1e6
        col = hist[:, j]
        return upper(req.name, req.kind, damage, 1.0, "", self.probe.label +
                     " + rainflow/Miner/Goodman",
                     f"Miner's sum over {revs:.3g} revolutions ({revs * math.pi * dia / 1e6:.4g}"
                     f" km at {dia:g} mm) under {force:.4g} N; critical fibre stress "
                     f"{col.min():.3g} … {col.max():.3g} MPa per revolution; life "
                     + ("unlimited (below the endurance limit)" if math.isinf(life_km)
                        else f"{life_km:.4g} km"),
                     life_km=None if math.isinf(life_km) else life_km,
                     damage_per_revolution=dmg_rev, wheel_diameter_mm=dia)

    def impact(self, req: Requirement, steps: int = 24) -> Row:
        gap, why = self._stopper_gap()
        direction = req.direction or 0.0
        stop = gap if gap is not None else self.free_gap
        stop_what = f"the stopper at {stop:g} mm" if gap is not None else (
            f"the rim body at {stop:.4g} mm (no stopper)")
        assert req.energy is not None
        worst: tuple[float, float, float] | None = None  # (energy J, peak MPa, offset)
        for off in self.offsets:
            ramp = self.probe.ramp(stop, off + direction, steps)
            if len(ramp) < steps:
                return Row(req.name, req.kind, None, req.energy, "J", None, "not computed",
                           "—", f"not computed: the beam solve stopped converging at "
                           f"{ramp[-1].travel_mm if ramp else 0.0:.4g} mm on the way to "
                           f"{stop:g} mm")
            e = energy_J(ramp)
            if worst is None or e < worst[0]:
                worst = (e, max(s.peak_MPa for s in ramp), off)
        assert worst is not None
        e, peak, off = worst
        rest = max(0.0, req.energy - e)
        head = (f"springs store {e:.4g} J up to {stop_what} along {direction:g}° from the load "
                f"direction (load angle {off:.3g}°); the stopper takes {rest:.4g} J; peak "
                f"spring stress there {peak:.4g} MPa")
        if why:
            head += f" ({why})"
        extras = {"spring_energy_J": e, "stopper_energy_J": rest, "peak_stress_MPa": peak}
        if req.stopper_takes_rest:
            allow, missing = self.allowable(req.safety_factor)
            if allow is None:
                return not_computed(req, missing, "MPa")
            return upper(req.name, req.kind, peak, allow, "MPa", self.probe.label,
                         head + f"; pass on the springs' stress vs yield/"
                         f"{req.safety_factor or 1.0:g}", **extras)
        return lower(req.name, req.kind, e, req.energy, "J", self.probe.label, head, **extras)

    def temperature(self, req: Requirement) -> list[Row]:
        stiff = [r for r in self.reqs.items if r.kind == "stiffness"]
        mat = self.design.material
        assert req.temperatures is not None
        if not stiff:
            return [not_computed(req, "a stiffness requirement to hold over the temperatures")]
        rows: list[Row] = []
        for t in req.temperatures:
            try:
                hot = mat.at_temperature(t)
            except InputError:
                rows.append(not_computed(req, f"E(T) of {mat.name} at {t:g} °C (no derating "
                                              "data there in the material library)",
                                         name=f"{req.name}/{t:g}C"))
                continue
            if hot.E == mat.E and not any(p.stiffness_factor is not None
                                          for p in mat.derating):
                rows.append(not_computed(req, f"E(T) of {mat.name}",
                                         name=f"{req.name}/{t:g}C"))
                continue
            probe = Probe(dataclasses.replace(self.design, material=hot))
            for s in stiff:
                k_ref = np.array([st.force_N / st.travel_mm
                                  for st in self.at_angles(self.nominal(s))])
                k_hot = np.array([st.force_N / st.travel_mm
                                  for st in self.at_angles(self.nominal(s), probe)])
                soft = 1.0 - float(np.mean(k_hot) / np.mean(k_ref))
                rows.append(self.stiffness(
                    s, probe, name=f"{req.name}/{t:g}C/{s.name}",
                    note=f"E({t:g} °C) = {hot.E:.4g} MPa ({_derating_source(mat, t)}); "
                         f"stiffness {100 * soft:.3g} % below the reference temperature"))
        return rows

    def side_load(self, req: Requirement) -> list[Row]:
        """The lateral force on the rim on the 3D CalculiX model (``calculix-3d``, linear,
        :func:`inwheel.calculix.side.side_load`): the rim's lateral deflection at the load
        point against ``max_deflection`` and the peak spring stress against yield/safety."""
        from inwheel.calculix.run import CalculixError
        from inwheel.calculix.side import side_load

        assert req.load is not None
        try:
            r = side_load(self.design, req.load, "calculix-3d", self.side_options)
        except MissingDependencyError:
            return [not_computed(req, "CalculiX (apt-get install calculix-ccx)", "mm")]
        except (ConvergenceError, CalculixError) as exc:
            return [Row(req.name, req.kind, None, None, "mm", None, "not computed", "—",
                        f"not computed: the CalculiX side-load run failed ({exc})")]
        model = (f"{r.model} linear ({r.nodes} nodes, {r.layers} layers/half width, rim "
                 f"{r.rim})")
        where = (f"at the contact point, r = {r.contact_radius_mm:.4g} mm, rim tilt "
                 f"{r.tilt_deg:.3g}°" if r.rim == "free" else "rim guided (no tilt)")
        extras = {"lateral_stiffness_N_per_mm": r.lateral_stiffness_N_per_mm,
                  "centre_deflection_mm": r.centre_deflection_mm, "tilt_deg": r.tilt_deg,
                  "max_stress_MPa": r.max_stress_MPa, "wall_s": r.wall_s}
        note = (f"lateral deflection under {req.load:.4g} N {where}; lateral stiffness "
                f"{r.lateral_stiffness_N_per_mm:.4g} N/mm")
        r_rim = float(self.design.wheel.rim_body)
        if r.tilt_deg > SMALL_TILT_DEG or abs(r.lateral_deflection_mm) > SMALL_DEFLECTION * r_rim:
            note += (f"; beyond the linear model's small-deflection range (tilt > "
                     f"{SMALL_TILT_DEG:g}° or deflection > {100 * SMALL_DEFLECTION:g} % of the "
                     "rim radius): an estimate only")
        rows: list[Row]
        if req.max_deflection is None:
            rows = [Row(req.name, req.kind, r.lateral_deflection_mm, None, "mm", None,
                        "not computed", model,
                        f"not computed: needs a deflection limit (requirements.{req.name}"
                        f".max_deflection, mm); {note}", extras)]
        else:
            rows = [upper(req.name, req.kind, r.lateral_deflection_mm, req.max_deflection,
                          "mm", model, note, **extras)]
        allow, missing = self.allowable(req.safety_factor)
        if allow is None:
            rows.append(not_computed(req, missing, "MPa", name=f"{req.name}/stress"))
        else:
            rows.append(upper(f"{req.name}/stress", req.kind, r.max_stress_MPa, allow, "MPa",
                              model, f"peak von Mises under {req.load:.4g} N lateral (singular "
                              f"corners left out; with them {r.max_stress_with_corners_MPa:.4g}"
                              f" MPa) vs yield/{req.safety_factor or 1.0:g}"))
        return rows

    # -- all -------------------------------------------------------------------------------
    def rows(self) -> list[Row]:
        out: list[Row] = []
        handlers: dict[str, Callable[[Requirement], Row | list[Row]]] = {
            "stiffness": self.stiffness, "travel": self.travel, "stopper": self.stopper,
            "contact": self.contact, "cyclic": self.cyclic,
            "rolling_fatigue": self.rolling_fatigue, "impact": self.impact,
            "temperature": self.temperature, "side_load": self.side_load}
        for req in self.reqs.items:
            if req.kind in NEEDS:
                out.append(not_computed(req, NEEDS[req.kind]))
                continue
            try:
                got = handlers[req.kind](req)
            except ConvergenceError as exc:
                got = Row(req.name, req.kind, None, None, "", None, "not computed", "—",
                          f"not computed: the beam solve failed ({exc})")
            out.extend(got if isinstance(got, list) else [got])
        return out


def _derating_source(mat: Any, t: float) -> str:
    pts = [p for p in mat.derating if p.stiffness_factor is not None]
    near = [p.source for p in pts if p.temperature == t]
    if near:
        return near[0]
    return "interpolated between: " + "; ".join(f"{p.temperature:g} °C {p.source}"
                                                for p in pts)


def _band(name: str, kind: str, values: np.ndarray, lo: float | None, hi: float | None,
          unit: str, model: str, offsets: list[float], note: str) -> Row:
    """The row of a band lo ≤ value ≤ hi at every angle: the angle and bound of the smallest
    margin."""
    best: Row | None = None
    for v, off in zip(values, offsets, strict=True):
        for bound, make in ((lo, lower), (hi, upper)):
            if bound is None:
                continue
            r = make(name, kind, float(v), bound, unit, model,
                     note + f"; worst at load angle {off:.3g}°")
            if best is None or (r.margin or 0.0) < (best.margin or 0.0):
                best = r
    assert best is not None
    return best


def loop_rows(design: Design, reqs: Requirements, prepared: Prepared | None = None
              ) -> list[Row]:
    """The rows of the beam-model kinds of ``reqs`` (:data:`~inwheel.requirements.spec.
    LOOP_KINDS`; the others are left out) as an optimization evaluates them: ``prepared``
    reused, the stopper's yield travel (informative only) not searched."""
    items = reqs.constraint_items()
    if not items:
        return []
    return Evaluator(design, dataclasses.replace(reqs, items=items), prepared=prepared,
                     loop=True).rows()


def evaluate(design: Design, reqs: Requirements,
             side_options: SideLoadOptions | None = None) -> list[Row]:
    """Every requirement of ``reqs`` on ``design`` (beam model; the side load on the 3D
    CalculiX model, with ``side_options``): the table's rows."""
    return Evaluator(design, reqs, side_options).rows()
