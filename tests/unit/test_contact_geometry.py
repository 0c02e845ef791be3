"""Unit tests of contact.geometry: rigid contact table (closed-form cone case, constraint, symmetry),
Hertz curvature coefficients, the per-wheel elastic lookup, the plot, and every bad-input error path."""
from __future__ import annotations

import math

import numpy as np
import pytest

from contact import geometry, profiles
from contact.geometry import hertz_curvatures
from contact.profiles import Profile

CONE_SLOPE = 0.05       # 1:20 cone
CROWN_RADIUS = 0.02     # small rail crown radius, so the contact moves little on the rail
WHEEL_RADIUS = 0.42


@pytest.fixture(scope="module")
def cone_table():
    yw = np.linspace(-0.06, 0.06, 1201)
    wheel = Profile(name="cone 1:20", y=yw, z=CONE_SLOPE * yw, kind="wheel")
    yr = np.linspace(-0.0199, 0.0199, 2001)
    rail = Profile(name="R20 crown", y=yr, z=np.sqrt(CROWN_RADIUS**2 - yr**2) - CROWN_RADIUS, kind="rail")
    return geometry.contact_table(wheel, rail, rail_cant=0.0, wheel_radius=WHEEL_RADIUS,
                                  y_range=(-0.004, 0.004, 1e-4))


@pytest.fixture(scope="module")
def s1002_uic60():
    return profiles.s1002(), profiles.uic60()


@pytest.fixture(scope="module")
def uic60_table(s1002_uic60):
    wheel, rail = s1002_uic60
    return geometry.contact_table(wheel, rail, y_range=(-0.008, 0.008, 1e-4))


# --- closed form: conical wheels on circular rail heads -------------------------------------------
def test_cone_on_round_rail_matches_the_closed_form_rigid_solution(cone_table):
    # First-order rigid kinematics of conical wheels (slope g, nominal radius r0) on crowns of radius R,
    # contact points t_c from the track centre: the contact slope is g +- roll, so the rail contact
    # shifts by -R*roll and the rolled wheel's lowest points by r0*roll, giving
    #   Delta r = 2 g (y + (r0 + R) roll),   roll = Delta r / (2 t_c)
    #   => lambda = g t_c / (t_c - g (r0 + R))      (Delta r exactly linear, so lambda_e is this at any A)
    # (Wickens, Fundamentals of Rail Vehicle Dynamics, 2003, Sec. 2.2, with the wheelset roll kept).
    # Neglected terms are O(g R / t_c) = 1e-3 of the roll correction, i.e. ~4e-5 relative in lambda;
    # tolerance 2e-4 relative.
    t_c = cone_table.rail_offset - CROWN_RADIUS * math.sin(math.atan(CONE_SLOPE))
    expected = CONE_SLOPE * t_c / (t_c - CONE_SLOPE * (WHEEL_RADIUS + CROWN_RADIUS))
    assert cone_table.equivalent_conicity(0.003) == pytest.approx(expected, rel=2e-4)
    assert cone_table.equivalent_conicity(0.001) == pytest.approx(expected, rel=2e-4)
    # Roll angle roll = g y / (t_c - g (r0 + R)); the neglected rail-height term is g R / t_c = 0.14 %,
    # tolerance 0.5 %.
    roll_3mm = np.interp(0.003, cone_table.y, cone_table.roll)
    assert roll_3mm == pytest.approx(CONE_SLOPE * 0.003 / (t_c - CONE_SLOPE * (WHEEL_RADIUS + CROWN_RADIUS)),
                                     rel=5e-3)


def test_cone_contact_angle_is_cone_angle_plus_roll(cone_table):
    # Common tangent in the side-local frame: cone slope rotated by the roll (+ on the left, - on the
    # right, the right side being mirrored). Tolerance 1e-5 rad: contact location on a 20 um grid with
    # parabolic refinement on a 20 mm crown.
    angle = math.atan(CONE_SLOPE)
    np.testing.assert_allclose(cone_table.left.contact_angle, angle + cone_table.roll, atol=1e-5)
    np.testing.assert_allclose(cone_table.right.contact_angle, angle - cone_table.roll, atol=1e-5)


# --- S1002 on UIC60 1:40: solver properties ---------------------------------------------------------
def test_rigid_contact_constraint_holds(s1002_uic60, uic60_table):
    # Re-derive the gap from the published table outputs (roll, axle height, rail placement) with an
    # independent transformation: the wheel must touch both rails (minimum gap 0) and penetrate nowhere.
    # Tolerance 0.05 um: linear interpolation of a 5 um rail grid and the 1e-11 m solver tolerance.
    wheel, rail = s1002_uic60
    laid = profiles.incline(rail, 1.0 / 40.0)
    t = uic60_table
    taping_half = 0.5 * t.flange_back + 0.070
    yw = np.linspace(wheel.y_min, wheel.y_max, 13001)
    zw = wheel.height(yw)
    yr = np.linspace(laid.y_min, laid.y_max, 30001)
    zr = laid.height(yr)
    for k in range(0, t.y.size, 10):
        for sign in (1.0, -1.0):           # left, then the mirrored right side
            y, roll = sign * t.y[k], sign * t.roll[k]
            u, v = taping_half + yw, -(t.wheel_radius - zw)
            Y = y + u * math.cos(roll) - v * math.sin(roll)
            Z = t.axle_height[k] + u * math.sin(roll) + v * math.cos(roll)
            gap = Z - np.interp(Y - t.rail_offset, yr, zr, left=-np.inf, right=-np.inf)
            assert gap.min() == pytest.approx(0.0, abs=5e-8)


def test_table_is_symmetric(uic60_table):
    # Mirror symmetry of identical wheels on identical rails: at y = 0 equal rolling radii and zero roll;
    # Delta r(-y) = -Delta r(y) and roll(-y) = -roll(y) everywhere (exact up to round-off, 1e-12).
    t = uic60_table
    i0 = int(np.argmin(np.abs(t.y)))
    assert t.y[i0] == 0.0
    assert t.left.rolling_radius[i0] == pytest.approx(t.right.rolling_radius[i0], abs=1e-12)
    assert t.roll[i0] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(t.rolling_radius_difference, -t.rolling_radius_difference[::-1], atol=1e-12)
    np.testing.assert_allclose(t.roll, -t.roll[::-1], atol=1e-12)


def test_contact_is_a_common_tangent(s1002_uic60, uic60_table):
    # At a contact point the rolled wheel's slope equals the rail's: atan(z_w') + roll = contact angle
    # (left side). Tolerance 2e-4 rad: 20 um contact-location grid on curvatures up to 1/13 mm.
    wheel, _ = s1002_uic60
    t = uic60_table
    np.testing.assert_allclose(np.arctan(wheel.slope(t.left.wheel_y)) + t.roll, t.left.contact_angle,
                               atol=2e-4)


def test_second_points_are_tangent_points_within_tolerance(s1002_uic60, uic60_table):
    # Reported second points: gap within [0, tolerance], more than 2 mm from the first point on the
    # wheel, and a common tangent like the first (tolerance 2e-4 rad as above).
    wheel, _ = s1002_uic60
    t = uic60_table
    for pts, sign in ((t.left, 1.0), (t.right, -1.0)):
        two = pts.has_second
        assert two.any()
        assert np.all((pts.gap_2[two] >= 0.0) & (pts.gap_2[two] <= t.second_point_tolerance))
        assert np.all(np.abs(pts.wheel_y_2[two] - pts.wheel_y[two]) > 2e-3)
        np.testing.assert_allclose(np.arctan(wheel.slope(pts.wheel_y_2[two])) + sign * t.roll[two],
                                   pts.contact_angle_2[two], atol=2e-4)
        assert np.all(np.isnan(pts.wheel_y_2[~two]))


def test_tread_contact_jumps_pass_through_two_point_contact(uic60_table):
    # A rigid contact point can only jump across the wheel where a second tangent point reaches zero
    # gap; with 0.1 mm steps the approaching point's gap changes by ~20 um per step, well inside the
    # 0.1 mm tolerance, so each tread jump (> 2 mm between steps, contact angles < 20 deg) must be
    # flagged next to it. Not checked: the move from the flange root onto the flank near 6.3 mm, which
    # is a fast continuous sweep across the S1002 R13 root fillet lying on the equal R13 gauge corner
    # (a conformal contact), not a jump.
    t = uic60_table
    for pts in (t.left, t.right):
        jumps = np.flatnonzero((np.abs(np.diff(pts.wheel_y)) > 2e-3)
                               & (np.maximum(pts.contact_angle[:-1], pts.contact_angle[1:]) < np.radians(20)))
        assert jumps.size == 2  # centre (y ~ 0.2 mm) and tread -> flange root (y ~ 4.85 mm)
        for k in jumps:
            assert pts.has_second[k] and pts.has_second[k + 1]


def test_flange_contact_onset_bad_side(uic60_table):
    with pytest.raises(ValueError, match="side must be 'left' or 'right'"):
        uic60_table.flange_contact_onset("middle")


# --- Hertz coefficients ------------------------------------------------------------------------------
def test_hertz_curvatures_closed_form():
    # Johnson (1985) Sec. 4.1 relative curvatures: A = cos(delta) / (2 r), B = (k_wheel + k_rail) / 2.
    a, b = hertz_curvatures(0.42, 0.0, 1.0 / 0.5, 1.0 / 0.3)
    assert a == pytest.approx(1.0 / 0.84, rel=1e-12)
    assert b == pytest.approx(0.5 * (2.0 + 1.0 / 0.3), rel=1e-12)
    a60, b60 = hertz_curvatures(np.array([0.42]), np.array([math.radians(60.0)]), -1.0 / 0.015, 1.0 / 0.013)
    assert a60[0] == pytest.approx(0.5 / 0.84, rel=1e-12)
    assert b60 == pytest.approx(0.5 * (1.0 / 0.013 - 1.0 / 0.015), rel=1e-12)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 0.0, 0.0, 3.3), r"rolling_radius must be > 0 \[m\], got 0\.0"),
        ((-0.42, 0.0, 0.0, 3.3), r"rolling_radius must be > 0 \[m\], got -0\.42"),
        ((float("nan"), 0.0, 0.0, 3.3), r"rolling_radius must be finite \[m\], got nan"),
        ((0.42, math.pi / 2, 0.0, 3.3), "contact_angle"),
        ((0.42, float("nan"), 0.0, 3.3), "contact_angle"),
        ((0.42, 0.0, float("nan"), 3.3), r"wheel_curvature must be finite \[1/m\], got nan"),
    ],
)
def test_hertz_curvatures_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        hertz_curvatures(*args)


# --- elastic lookup ------------------------------------------------------------------------------
def _nominal_offset(rail: Profile) -> float:
    """dy of a centred wheelset on 1435 mm gauge, 1360 mm flange back, 70 mm to the taping line [m]."""
    return 0.5 * 1.360 + 0.070 - geometry.rail_lateral_offset(profiles.incline(rail, 1.0 / 40.0), 1.435)


@pytest.fixture(scope="module")
def uic60_lookup(s1002_uic60):
    wheel, rail = s1002_uic60
    grid = _nominal_offset(rail) + 5e-5 * np.arange(-340, 461)   # the nominal offset is a node
    return geometry.wheel_rail_lookup(wheel, rail, 1.0 / 40.0, 0.42, dy=grid)


def test_lookup_matches_the_contact_table_at_the_centred_position(s1002_uic60, uic60_table, uic60_lookup):
    # A centred wheelset has zero roll, so the per-wheel lookup (its own gap search, no roll iteration)
    # at the nominal offset must reproduce the table's contact: position, rolling radius and the height
    # of the wheel reference = axle height - r0. Both evaluate the same splines at the same grid
    # point, so agreement is to round-off of the two frame transformations (tolerance 1e-10 m).
    t = uic60_table
    i0 = int(np.argmin(np.abs(t.y)))
    v = uic60_lookup.interpolate([_nominal_offset(s1002_uic60[1])])
    assert v["wheel_y"][0, 0] == pytest.approx(t.left.wheel_y[i0], abs=1e-10)
    assert v["rolling_radius"][0, 0] == pytest.approx(t.left.rolling_radius[i0], abs=1e-10)
    assert v["height_offset"][0, 0] == pytest.approx(t.axle_height[i0] - t.wheel_radius, abs=1e-10)


def test_lookup_flange_point_and_hertz_coefficients(s1002_uic60, uic60_lookup):
    # 8 mm towards the flange from nominal (dy ~ -3 mm) the flange touches the gauge corner: the flange
    # point is the highest-touching one, at a flange contact angle (S1002 flank 70 deg max) and with
    # A = cos(delta)/(2 r) (Johnson 1985, Sec. 4.1).
    v = uic60_lookup.interpolate(np.array([_nominal_offset(s1002_uic60[1]) + 0.008]))
    assert v["height_offset"][1, 0] > v["height_offset"][0, 0]
    assert math.radians(40.0) < v["contact_angle"][1, 0] < math.radians(71.0)
    expected_a = math.cos(v["contact_angle"][1, 0]) / (2.0 * v["rolling_radius"][1, 0])
    assert v["curvature_A"][1, 0] == pytest.approx(expected_a, rel=1e-3)  # linear interp. between nodes
    assert np.all(uic60_lookup.curvature_B >= geometry.MIN_CURVATURE_COEFFICIENT)


def test_lookup_interpolation_is_exact_at_nodes_and_linear_between(uic60_lookup):
    lk = uic60_lookup
    nodes = lk.dy[[10, 400, 700]]
    v = lk.interpolate(nodes)
    # At nodes the interpolation weight is 0 up to the round-off of (dy - dy0) / step: rtol 1e-12.
    np.testing.assert_allclose(v["height_offset"], lk.height_offset[:, [10, 400, 700]], rtol=1e-12)
    mid = 0.5 * (lk.dy[400] + lk.dy[401])
    np.testing.assert_allclose(lk.interpolate([mid])["rolling_radius"][:, 0],
                               0.5 * (lk.rolling_radius[:, 400] + lk.rolling_radius[:, 401]), rtol=1e-14)


def test_lookup_bad_input(s1002_uic60, uic60_lookup):
    wheel, rail = s1002_uic60
    with pytest.raises(ValueError, match="outside the lookup table"):
        uic60_lookup.interpolate([0.05])
    with pytest.raises(ValueError, match="uniformly spaced"):
        geometry.wheel_rail_lookup(wheel, rail, dy=np.array([0.0, 1e-4, 3e-4, 4e-4]))
    with pytest.raises(ValueError, match="wheel_radius must be > 0"):
        geometry.wheel_rail_lookup(wheel, rail, wheel_radius=0.0)
    with pytest.raises(ValueError, match="rail must be a rail Profile"):
        geometry.wheel_rail_lookup(wheel, wheel)


# --- contact table bad input -----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(gauge=0.0), r"gauge must be > 0 \[m\], got 0\.0"),
        (dict(gauge=-1.435), r"gauge must be > 0 \[m\], got -1\.435"),
        (dict(gauge=float("nan")), r"gauge must be finite \[m\], got nan"),
        (dict(wheel_radius=0.0), r"wheel_radius must be > 0 \[m\]"),
        (dict(wheel_radius=-0.42), r"wheel_radius must be > 0 \[m\]"),
        (dict(flange_back=1.5), r"flange_back \(1.5 m\) must be smaller than gauge"),
        (dict(y_range=(0.01, -0.01, 5e-5)), "y_range is empty"),
        (dict(y_range=(-0.01, 0.01, 0.0)), "step must be > 0"),
        (dict(y_range=(0.0, 0.0, 1e-4)), "fewer than 2 displacements"),
        (dict(y_range=(-0.01, 0.01)), r"y_range must be \(start, stop, step\)"),
        (dict(rail_cant=float("nan")), "rail_cant must be finite, got nan"),
        (dict(second_point_tolerance=-1e-4), "second_point_tolerance"),
    ],
)
def test_contact_table_bad_input(s1002_uic60, kwargs, match):
    wheel, rail = s1002_uic60
    with pytest.raises(ValueError, match=match):
        geometry.contact_table(wheel, rail, **kwargs)


def test_contact_table_rejects_swapped_profiles(s1002_uic60):
    wheel, rail = s1002_uic60
    with pytest.raises(ValueError, match="wheel must be a wheel Profile"):
        geometry.contact_table(rail, rail)
    with pytest.raises(ValueError, match="rail must be a rail Profile"):
        geometry.contact_table(wheel, wheel)


def test_equivalent_conicity_bad_amplitude(uic60_table):
    with pytest.raises(ValueError, match="amplitude must be > 0"):
        uic60_table.equivalent_conicity(0.0)
    with pytest.raises(ValueError, match="exceeds the table range"):
        uic60_table.equivalent_conicity(0.01)


def test_gauge_point_needs_a_deep_enough_rail():
    y = np.linspace(-0.03, 0.03, 301)
    shallow = Profile(name="shallow", y=y, z=-y**2, kind="rail")  # only 0.9 mm deep
    with pytest.raises(ValueError, match="does not reach 14.0 mm below its top"):
        geometry.gauge_point(shallow)


# --- plot ----------------------------------------------------------------------------------------
def test_plot_contact_table_writes_a_png(tmp_path, uic60_table):
    path = tmp_path / "table.png"
    geometry.plot_contact_table(uic60_table, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
