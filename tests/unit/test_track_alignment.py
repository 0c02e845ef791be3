"""Track alignment: clothoid/circle geometry, cant, projection, unbalanced acceleration, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest

from track_models.alignment import Alignment


@pytest.fixture(params=["left", "right"])
def curve(request) -> Alignment:
    # paper-like metro curve: R = 300 m, 40 m transitions, 100 m arc, 100 mm cant
    return Alignment(20.0, 40.0, 100.0, 300.0, 0.1, direction=request.param)


def test_curvature_is_continuous_and_piecewise_linear(curve):
    s = np.linspace(-5.0, curve.length + 5.0, 200_001)
    kappa = curve.curvature(s)
    ds = s[1] - s[0]
    # a linear ramp from 0 to 1/R over 40 m changes by (1/R)/40 per metre: the largest step between
    # neighbouring samples may not exceed that slope times ds (plus rounding), i.e. no jump.
    assert np.max(np.abs(np.diff(kappa))) <= (1 / 300.0) / 40.0 * ds * (1 + 1e-9)
    sign = 1.0 if curve.direction == "left" else -1.0
    assert curve.curvature(110.0) == pytest.approx(sign / 300.0, rel=1e-15)
    assert curve.curvature(40.0) == pytest.approx(sign / 600.0, rel=1e-12)  # mid-transition: half


def test_heading_is_the_derivative_of_position(curve):
    # the tangent of the integrated centre line must be (cos psi, sin psi); central differences
    # with h = 1 mm are exact to O(h^2 kappa^2) ~ 1e-11
    s = np.linspace(-10.0, curve.length + 10.0, 4001)
    h = 1e-3
    tangent = (curve.position(s + h) - curve.position(s - h)) / (2 * h)
    psi = curve.heading(s)
    assert np.max(np.abs(tangent - np.stack([np.cos(psi), np.sin(psi)], axis=-1))) < 1e-8


def test_circular_part_lies_on_the_circle(curve):
    # centre from the curve start point and its heading (independent of the internal constants)
    s2 = 60.0
    sign = 1.0 if curve.direction == "left" else -1.0
    p2 = curve.position(s2)
    psi2 = curve.heading(s2)
    centre = p2 + sign * 300.0 * np.array([-math.sin(psi2), math.cos(psi2)])
    s = np.linspace(60.0, 160.0, 101)
    radius = np.linalg.norm(curve.position(s) - centre, axis=-1)
    assert np.max(np.abs(radius - 300.0)) < 1e-9  # [m] round-off of the closed form
    # arc length along the circle = R * swept angle
    assert curve.heading(160.0) - psi2 == pytest.approx(sign * 100.0 / 300.0, rel=1e-12)


def test_clothoid_end_point_matches_series_expansion():
    # Clothoid end point for length L, end radius R (A^2 = R L), standard series (e.g. Meek & Walton,
    # J. Comput. Appl. Math. 1992; surveying texts): x = L (1 - t^2/10 + t^4/216 - ...),
    # y = L (t/3 - t^3/42 + t^5/1320 - ...), with the end tangent angle t = L / (2 R).
    alignment = Alignment(0.0, 40.0, 0.0, 300.0, 0.0)
    length, radius = 40.0, 300.0
    t = length / (2 * radius)
    x = length * (1 - t**2 / 10 + t**4 / 216 - t**6 / 9360)
    y = length * (t / 3 - t**3 / 42 + t**5 / 1320)
    # truncation of the series ~ L t^7/75600 ~ 1e-12 m
    assert alignment.position(40.0) == pytest.approx([x, y], abs=1e-9)


def test_project_inverts_position(curve):
    s = np.linspace(-20.0, curve.length + 20.0, 5001)
    xy = curve.position(s)
    s_back, lateral = curve.project(xy[..., 0], xy[..., 1])
    assert np.max(np.abs(s_back - s)) < 1e-6  # brief: project(position(s)) = s to 1e-6 m
    assert np.max(np.abs(lateral)) < 1e-6
    # points offset along the left normal are found at the same s with that offset
    psi = curve.heading(s)
    for offset in (-1.2, 0.75):
        q = xy + offset * np.stack([-np.sin(psi), np.cos(psi)], axis=-1)
        s_back, lateral = curve.project(q[..., 0], q[..., 1])
        assert np.max(np.abs(s_back - s)) < 1e-6
        assert np.max(np.abs(lateral - offset)) < 1e-6


def test_right_curve_mirrors_left_curve():
    left = Alignment(20.0, 40.0, 100.0, 300.0, 0.1, direction="left")
    right = Alignment(20.0, 40.0, 100.0, 300.0, 0.1, direction="right")
    s = np.linspace(0.0, left.length, 301)
    assert right.position(s)[:, 1] == pytest.approx(-left.position(s)[:, 1], abs=1e-12)
    assert right.cant(s) == pytest.approx(-left.cant(s), abs=1e-15)


def test_exit_false_ends_in_the_curve():
    a = Alignment(20.0, 40.0, 100.0, 300.0, 0.1, exit=False)
    assert a.length == pytest.approx(160.0)
    assert a.curvature(500.0) == pytest.approx(1 / 300.0)  # the curve is extended
    b = Alignment(20.0, 40.0, 100.0, 300.0, 0.1, exit=True)
    assert b.length == pytest.approx(220.0)
    assert b.curvature(b.length + 10.0) == 0.0


def test_cant_ramp_and_angle(curve):
    sign = 1.0 if curve.direction == "left" else -1.0
    assert curve.cant(40.0) == pytest.approx(sign * 0.05)  # linear ramp: half way, half the cant
    # sin(phi) = h / 1500 mm for standard gauge (EN 13803, 2 b0 = 1500 mm)
    assert curve.cant_angle(110.0) == pytest.approx(sign * math.asin(0.1 / 1.5), rel=1e-12)
    assert curve.rail_centre_distance == pytest.approx(1.5)


def test_rounded_cant_ramp_is_c1_with_the_vertical_radius():
    # R = 200 m, h = 120 mm, 40 m ramps, L_r = 7.5 m: each rail (moving h/2) has R_v = 2 L_r L_t / h
    # = 5000 m at all four ramp ends; away from them the cant is the linear ramp's
    h, ramp, rounding = 0.12, 40.0, 7.5
    bare = Alignment(20.0, ramp, 100.0, 200.0, h)
    rounded = Alignment(20.0, ramp, 100.0, 200.0, h, cant_ramp_rounding=rounding)
    ds = 1e-3
    s = np.arange(0.0, 220.0 + ds / 2, ds)
    rail = 0.5 * rounded.cant(s)  # height change of each rail
    slope = np.diff(rail) / ds
    curvature = np.diff(slope) / ds
    assert np.max(np.abs(np.diff(slope))) < 1.01 * ds / 5000.0  # no kink anywhere (bare: 1.5e-3)
    assert np.max(np.abs(curvature)) == pytest.approx(1.0 / 5000.0, rel=1e-3)
    bare_jump = np.max(np.abs(np.diff(np.diff(0.5 * bare.cant(s)) / ds)))
    assert bare_jump == pytest.approx(0.5 * h / ramp, rel=1e-3)
    away = (np.abs(s - 20.0) > 3.76) & (np.abs(s - 60.0) > 3.76) & (np.abs(s - 160.0) > 3.76) & (
        np.abs(s - 200.0) > 3.76)
    assert rounded.cant(s[away]) == pytest.approx(bare.cant(s[away]), abs=1e-15)
    # the ramp starts L_r / 2 before the transition and reaches the full cant L_r / 2 after it
    assert rounded.cant(20.0 - rounding / 2) == 0.0 and rounded.cant(20.0 - rounding / 2 + 0.1) > 0.0
    assert rounded.cant(60.0 + rounding / 2) == pytest.approx(h, abs=1e-15)
    assert rounded.cant(60.0) == pytest.approx(h - rounding / (8 * ramp) * h, rel=1e-12)
    # the curvature keeps its clothoid ramp
    assert rounded.curvature(s) == pytest.approx(bare.curvature(s), abs=0.0)


def test_track_frame_axes(curve):
    _, rotation = curve.frame(np.array([110.0]))
    r = rotation[0]
    assert r.T @ r == pytest.approx(np.eye(3), abs=1e-14)
    # the track plane normal tilts towards the curve centre: for a left curve the right rail is
    # higher, so the track y axis (to the left) points down
    sign = 1.0 if curve.direction == "left" else -1.0
    assert r[2, 1] == pytest.approx(-sign * 0.1 / 1.5, rel=1e-12)


def test_unbalanced_acceleration_matches_en13803_cant_deficiency():
    # EN 13803: cant deficiency I = 11.8 V^2 / R - D [mm; V km/h, R m]; a_nc = g I / 1500 mm.
    # The 11.8 is rounded (exact 1500/(3.6^2 9.81) = 11.797): 0.03 % of the 83 mm term ~ 2e-4 m/s^2.
    a = Alignment(20.0, 40.0, 100.0, 300.0, 0.1)
    for v_kmh in (50.0, 80.0):
        deficiency = 11.8 * v_kmh**2 / 300.0 - 100.0
        expected = 9.81 * deficiency / 1500.0
        assert a.a_nc(110.0, v_kmh / 3.6) == pytest.approx(expected, abs=3e-4)
    assert float(a.a_nc(5.0, 20.0)) == 0.0  # on the tangent


def test_straight_track():
    a = Alignment(50.0, 0.0, 0.0, math.inf)
    s = np.linspace(-5.0, 60.0, 14)
    assert np.all(a.curvature(s) == 0.0)
    assert a.position(s)[:, 0] == pytest.approx(s)
    assert np.all(a.position(s)[:, 1] == 0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(radius=0.0), r"radius must be > 0 \[m\], got 0.0"),
        (dict(radius=-300.0), r"radius must be > 0 \[m\], got -300.0"),
        (dict(radius=math.nan), r"radius must be finite \[m\], got nan"),
        (dict(tangent_length=-1.0), r"tangent_length must be >= 0 \[m\], got -1.0"),
        (dict(transition_length=math.nan), r"transition_length must be finite \[m\], got nan"),
        (dict(curve_length=math.inf), r"curve_length must be finite \[m\], got inf"),
        (dict(cant=-0.1), r"cant must be >= 0 \[m\], got -0.1"),
        (dict(cant=2.0), r"cant must be < 1.5 \[m\], got 2.0"),
        (dict(direction="up"), r"direction must be one of 'left', 'right', got 'up'"),
        (dict(radius=math.inf, cant=0.1), "cant must be 0 m on straight track"),
        (dict(gauge=0.0), r"gauge must be > 0 \[m\], got 0.0"),
        (dict(cant_ramp_rounding=-1.0), r"cant_ramp_rounding must be >= 0 \[m\], got -1.0"),
        (dict(cant_ramp_rounding=41.0), r"cant_ramp_rounding must be <= 40 \[m\], got 41.0"),
        (dict(cant_ramp_rounding=math.nan), r"cant_ramp_rounding must be finite \[m\], got nan"),
    ],
)
def test_bad_alignment_input(kwargs, message):
    base = dict(tangent_length=20.0, transition_length=40.0, curve_length=100.0, radius=300.0, cant=0.1)
    with pytest.raises(ValueError, match=message):
        Alignment(**{**base, **kwargs})


def test_bad_query_input():
    a = Alignment(20.0, 40.0, 100.0, 300.0, 0.1)
    with pytest.raises(ValueError, match="arc length s must be finite"):
        a.position([1.0, math.nan])
    with pytest.raises(ValueError, match="project: x and y must be finite"):
        a.project([0.0], [math.nan])
    with pytest.raises(AttributeError, match="immutable"):
        a.radius = 200.0
