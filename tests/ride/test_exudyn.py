"""Cross-check of the ride model against an independent multibody engine: the hand truck
on its compliant wheels off a 50 mm curb, built in Exudyn from a 2-D rigid body (the
truck and its load), two 2-D mass points (the rims) and Cartesian spring-dampers whose
forces are the same laws (the wheel table turned by the rolling angle, the road contact,
the hand), integrated by Exudyn's own RK4 — against our Newton–Euler equations integrated
by LSODA."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from inwheel.design import load_design
from inwheel.ride.model import simulate, static_state, steady_velocity
from inwheel.ride.run import build, duration, place_road
from inwheel.ride.vehicle import load_vehicle
from inwheel.ride.wheel_force import tabulate

exu = pytest.importorskip("exudyn")
ii = pytest.importorskip("exudyn.itemInterface")

ROOT = Path(__file__).resolve().parents[2]


def exudyn_run(m, y0: np.ndarray, t_end: float, h: float):  # type: ignore[no-untyped-def]
    """The model ``m`` rebuilt body by body in Exudyn; (t, load a_y, travel mm)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ii.ObjectGround())
    g_mark = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
    n = m.n
    q, qd = y0[:n], y0[n:]
    bnode = mbs.AddNode(ii.NodeRigidBody2D(referenceCoordinates=[0, 0, 0],
                                           initialCoordinates=list(q[:3]),
                                           initialVelocities=list(qd[:3])))
    body = mbs.AddObject(ii.ObjectRigidBody2D(physicsMass=m.body.mass_kg,
                                              physicsInertia=m.body.inertia_kg_m2,
                                              nodeNumber=bnode))
    mbs.AddLoad(ii.LoadMassProportional(markerNumber=mbs.AddMarker(
        ii.MarkerBodyMass(bodyNumber=body)), loadVector=[0, -m.gravity, 0]))

    def at(p: tuple[float, float]) -> int:
        rx, ry = m.rel(p)
        return mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=body, localPosition=[rx, ry, 0]))

    rims = []
    for i, w in enumerate(m.wheels):
        k = m.compliant.index(i)
        rn = mbs.AddNode(ii.NodePoint2D(referenceCoordinates=[0, 0],
                                        initialCoordinates=[q[3 + 2 * k], q[4 + 2 * k]],
                                        initialVelocities=[qd[3 + 2 * k], qd[4 + 2 * k]]))
        # the planar model carries `count` rims as one: mass and forces per rim, the hub's
        # share × count (a connector between the body and a rim of count × the mass, with
        # count × the per-rim forces, is the same equation)
        rb = mbs.AddObject(ii.MassPoint2D(mass=w.rim_kg * w.count, nodeNumber=rn))
        rm = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=rn))
        mbs.AddLoad(ii.LoadMassProportional(markerNumber=mbs.AddMarker(
            ii.MarkerBodyMass(bodyNumber=rb)), loadVector=[0, -m.gravity, 0]))
        x0 = m.rim0_x[i]

        def wheel_force(mbs_, t, item, u, v, k_, d_, off, w=w, rn=rn, x0=x0):  # noqa: ANN001
            # displacement = hub − rim; the connector pushes the rim by +f, the hub by −f
            rx = mbs_.GetNodeOutput(rn, exu.OutputVariableType.Position)[0]
            phi = -(rx - x0) / w.radius_m
            cp, sp = math.cos(phi), math.sin(phi)
            px, py = w.element.force_N((cp * u[0] + sp * u[1]) * 1e3,
                                       (-sp * u[0] + cp * u[1]) * 1e3)
            fx = cp * px - sp * py + w.damping_N_s_per_m * v[0]
            fy = sp * px + cp * py + w.damping_N_s_per_m * v[1]
            return [w.count * fx, w.count * fy, 0.0]

        mbs.AddObject(ii.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[rm, at(w.axle_m)], stiffness=[0, 0, 0], damping=[0, 0, 0],
            springForceUserFunction=wheel_force))

        def road_force(mbs_, t, item, u, v, k_, d_, off, w=w):  # noqa: ANN001
            # displacement = rim − ground origin = the rim centre; force on the rim = −f
            fx = fy = 0.0
            for dpen, nx, ny, vr in m.contacts(u[0], u[1], w.radius_m, v[0]):
                fn = w.contact(dpen * 1e3) + w.contact_damping_N_s_per_m * (
                    vr - (nx * v[0] + ny * v[1]))
                if fn > 0:
                    fx += fn * nx
                    fy += fn * ny
            return [-w.count * fx, -w.count * fy, 0.0]

        mbs.AddObject(ii.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[g_mark, rm], stiffness=[0, 0, 0], damping=[0, 0, 0],
            springForceUserFunction=road_force))
        rims.append(rn)
    hd = m.hand

    def hand_force(mbs_, t, item, u, v, k_, d_, off):  # noqa: ANN001
        fx = m.preload[0] + hd.kx * (m.x_h0 + m.speed_m_s * t - u[0]) + hd.cx * (
            m.speed_m_s - v[0])
        fy = m.preload[1] + hd.ky * (m.y_h0 - u[1]) - hd.cy * v[1]
        return [-fx, -fy, 0.0]

    mbs.AddObject(ii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[g_mark, at(hd.point_m)], stiffness=[0, 0, 0], damping=[0, 0, 0],
        springForceUserFunction=hand_force))
    mx, my = m.rel(m.body.measure_m)
    s_acc = mbs.AddSensor(ii.SensorBody(bodyNumber=body, localPosition=[mx, my, 0],
                                        outputVariableType=exu.OutputVariableType.Acceleration,
                                        storeInternal=True))
    s_body = mbs.AddSensor(ii.SensorBody(bodyNumber=body, localPosition=list(
        m.rel(m.wheels[0].axle_m)) + [0], outputVariableType=exu.OutputVariableType.Position,
        storeInternal=True))
    s_rim = mbs.AddSensor(ii.SensorNode(nodeNumber=rims[0],
                                        outputVariableType=exu.OutputVariableType.Position,
                                        storeInternal=True))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = t_end
    ss.timeIntegration.numberOfSteps = int(round(t_end / h))
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = h
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.RK44)
    acc = mbs.GetSensorStoredData(s_acc)
    hub = mbs.GetSensorStoredData(s_body)
    rim = mbs.GetSensorStoredData(s_rim)
    travel = np.hypot(hub[:, 1] - rim[:, 1], hub[:, 2] - rim[:, 2]) * 1e3
    return acc[:, 0], acc[:, 2], travel


@pytest.mark.slow
def test_handtruck_off_a_curb_agrees_with_exudyn() -> None:
    d = load_design(ROOT / "examples/handtruck_fixed.toml")
    v = load_vehicle(ROOT / "examples/vehicle_handtruck.toml")
    road = place_road(v, d, "drop:0.05")
    st = v.settings
    table = tabulate(d, n_r=st.table_radii, n_theta=st.table_angles, hub_rotation="free")
    asm = build(v, d, "compliant", road, 1.4, table)
    m = asm.model
    t_end = min(duration(v, d, road, 1.4), 0.9)  # through the drop and the first landing
    y0 = np.concatenate([static_state(m), steady_velocity(m)])
    ours = simulate(m, t_end, sample_hz=20000.0, max_step=2e-4, rtol=1e-8, atol=1e-11,
                    y0=y0.copy())
    t, ay, travel = exudyn_run(m, y0, t_end, 2e-5)
    pa_ours = float(np.max(np.abs(ours.ay_m_s2)))
    pa_exu = float(np.max(np.abs(ay)))
    # measured: peak a_y 23.8743 m/s² both (relative difference 1e-6), max travel 33.6815 mm
    # both (4e-7): Exudyn's RK4 at h = 20 µs against LSODA at rtol 1e-8
    assert pa_exu == pytest.approx(pa_ours, rel=0.01)
    assert float(np.max(travel)) == pytest.approx(float(np.max(ours.travel_mm)), rel=0.01)
