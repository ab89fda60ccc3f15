"""Spline, section law, spring shape and the geometry checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inwheel.design import Design
from inwheel.errors import GeometryError, InputError
from inwheel.geometry import Spline, build_wheel


def test_spline_end_tangents_and_chord_parameter() -> None:
    pts = np.array([[0.0, 0.0], [3.0, 4.0], [10.0, 0.0]])
    sp = Spline(pts, start_tangent=np.array([0.0, 2.0]), end_tangent=np.array([1.0, -1.0]))
    assert np.allclose(sp.knots, [0.0, 5.0, 5.0 + math.hypot(7.0, 4.0)])
    assert np.allclose(sp(0.0, 1), [0.0, 1.0])  # unit tangent per unit chord length
    assert np.allclose(sp(sp.knots[-1], 1), np.array([1.0, -1.0]) / math.sqrt(2))
    assert np.allclose(sp(sp.knots), pts)
    scaled = Spline(pts, np.array([0.0, 1.0]), np.array([1.0, -1.0]), tangent_scale=2.0)
    assert np.allclose(scaled(0.0, 1), [0.0, 2.0])


def test_natural_end_has_zero_curvature_and_line_length_is_exact() -> None:
    sp = Spline(np.array([[0.0, 0.0], [1.0, 2.0], [4.0, 1.0]]))
    assert np.allclose(sp(sp.knots[[0, -1]], 2), 0.0, atol=1e-12)
    line = Spline(np.array([[0.0, 0.0], [3.0, 4.0]]))
    assert line.length == pytest.approx(5.0, rel=1e-14)
    s = np.linspace(0, 5, 7)
    assert np.allclose(line.arclength(line.param_at(s)), s, atol=1e-12)


def test_quarter_circle_like_arc_length_converges() -> None:
    # points on a circle of radius 10 with exact end tangents: length ≈ 5π
    th = np.linspace(0, math.pi / 2, 9)
    pts = 10 * np.stack([np.cos(th), np.sin(th)], axis=1)
    sp = Spline(pts, np.array([0.0, 1.0]), np.array([-1.0, 0.0]))
    assert sp.length == pytest.approx(5 * math.pi, rel=1e-4)


@pytest.mark.parametrize("name", ["fixed_design", "revolute_design"])
def test_reference_designs_are_c_shaped_inside_the_annulus(name: str,
                                                           request: pytest.FixtureRequest
                                                           ) -> None:
    d: Design = request.getfixturevalue(name)
    g = build_wheel(d)
    sp = g.spoke
    s = np.linspace(0, sp.length, 400)
    c = sp.spline.point_at(s)
    r = np.hypot(c[:, 0], c[:, 1])
    assert r.min() >= d.wheel.hub_radius - 1e-6 and r.max() <= d.wheel.rim_radius + 1e-6
    # C: the whole spring bulges to one side of its hub–rim chord (here +y)
    assert np.all(c[1:-1, 1] > 0)
    kappa = sp.spline.curvature_at(s)
    if name == "fixed_design":
        assert np.all(kappa > 0)  # tangential ends: a pure C, no inflection
    else:
        # a radial arrival at the hub pin (SLP_H = 0) forces a reverse-curved tail
        assert np.sum(kappa > 0) > 0.6 * len(s)


def test_height_law_stations(fixed_design: Design) -> None:
    sp = build_wheel(fixed_design).spoke
    h = fixed_design.spoke.heights.resolved()
    st = sp.height.stations
    assert np.allclose(sp.height(st), h)
    assert sp.height_at(0.0) == pytest.approx(2.8)
    assert sp.height_at(sp.height.fr_dp * sp.length) == pytest.approx(1.8)


def test_embedded_clamp_matches_the_body_radius(fixed_design: Design) -> None:
    d = fixed_design.with_changes(**{"joints.clamp": "embedded",
                                     "wheel.hub_body_radius": 1.05 * 22,
                                     "wheel.rim_body_radius": 0.99 * 90})
    sp = build_wheel(d).spoke
    p_r = sp.spline.point_at(sp.s_rim)
    p_h = sp.spline.point_at(sp.s_hub)
    assert math.hypot(*p_r) == pytest.approx(0.99 * 90, abs=1e-8)
    assert math.hypot(*p_h) == pytest.approx(1.05 * 22, abs=1e-8)
    kp = build_wheel(d.with_changes(**{"joints.clamp": "keypoint"})).spoke
    assert kp.s_rim == 0.0 and kp.s_hub == pytest.approx(kp.length)


def test_revolute_pin_ring(revolute_design: Design) -> None:
    sp = build_wheel(revolute_design).spoke
    rj = revolute_design.joints.pin_radius
    assert np.linalg.norm(sp.spline.point_at(sp.s_rim) - sp.rim_pin) == pytest.approx(rj)
    assert np.linalg.norm(sp.spline.point_at(sp.s_hub) - sp.hub_pin) == pytest.approx(rj)


@pytest.mark.parametrize("changes, words", [
    ({"spoke.offset": 95.0}, "leaves the annulus"),
    ({"spoke.phi": 180.0, "spoke.offset": 0.0, "spoke.slope_rim": 360.0,
      "spoke.slope_hub": 360.0, "wheel.n_spokes": 1}, "inside the hub radius"),
    ({"spoke.heights.mid": 30.0, "wheel.n_spokes": 1}, "crosses itself"),
    ({"wheel.n_spokes": 24}, "adjacent springs"),
    ({"wheel.hub_body_radius": 20.0}, "does not reach the hub"),
])
def test_geometry_errors(fixed_design: Design, changes: dict[str, object], words: str) -> None:
    with pytest.raises(GeometryError, match=words):
        build_wheel(fixed_design.with_changes(**changes))


def test_degenerate_keypoints(fixed_design: Design) -> None:
    with pytest.raises(InputError, match="coincide"):
        build_wheel(fixed_design.with_changes(**{"spoke.via": [[90.0, 0.0]]}))
