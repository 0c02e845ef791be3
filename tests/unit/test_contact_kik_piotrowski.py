"""Unit tests of contact.kik_piotrowski: non-elliptic patches, pressure field, separation from profiles,
the (dy, penetration) table and every bad-input error path."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from contact import geometry, profiles
from contact import kik_piotrowski as kp

E = 2.1e11
NU = 0.28
A_WHEEL = 1.0 / (2.0 * 0.42)   # tread contact A = 1/(2 r) [1/m] (Johnson 1985, Sec. 4.1)
B_RAIL = 1.0 / (2.0 * 0.3)     # R300 crown against a flat tread [1/m]
DELTA = 1e-4
EPS = kp.DEFAULT_EPSILON


def _quadratic(n=2001, span=0.012):
    y = np.linspace(-span, span, n)
    return y, B_RAIL * y * y


# ------------------------------------------------------------------------------ non-elliptic patches
def test_two_radius_gap_gives_an_asymmetric_non_elliptic_patch():
    # Gap with different lateral curvatures either side of the contact point (e.g. a worn rail shoulder):
    # h = B1 y^2 (y < 0), B2 y^2 (y > 0), B2 = 4 B1.  KP (PK08 Eq. 7): x_l(y) = sqrt((eps delta - h)/A),
    # so the patch is two half-ellipses of common length a = sqrt(eps delta/A) and half-widths
    # sqrt(eps delta/B1) = 2 sqrt(eps delta/B2): no ellipse.  The contact point is located by a parabola
    # through the 3 lowest samples, which at this curvature jump shifts it by 0.3 sample spacings
    # (0.3 um at 1 um sampling): edges to 1e-4 relative, strip lengths to 1e-3 a.
    B1, B2 = 0.5, 2.0
    y = np.linspace(-0.02, 0.02, 40001)
    h = np.where(y < 0.0, B1, B2) * y * y
    c = kp.kp_contact(y, h, DELTA, curvature_x=A_WHEEL, E=E, nu=NU)
    g0 = EPS * DELTA
    a = math.sqrt(g0 / A_WHEEL)
    lo, hi = -math.sqrt(g0 / B1), math.sqrt(g0 / B2)
    assert c.patch_edges[0] == pytest.approx(lo, rel=1e-4)
    assert c.patch_edges[1] == pytest.approx(hi, rel=1e-4)
    expected = np.sqrt(np.maximum(g0 - np.where(c.patch_y < 0.0, B1, B2) * c.patch_y**2, 0.0) / A_WHEEL)
    np.testing.assert_allclose(c.half_length, expected, atol=1e-3 * a)
    # Area of two half-ellipses: (pi/2) a (|lo| + hi); strip midpoint error ~0.06 %, tolerance 0.2 %.
    assert c.area == pytest.approx(0.5 * math.pi * a * (hi - lo), rel=2e-3)
    # Centroid of two half-ellipses: (4/(3 pi)) (hi^2 - lo^2)/(|lo| + hi); tolerance 0.5 % of the width.
    centroid = 4.0 / (3.0 * math.pi) * (hi**2 - lo**2) / (hi - lo)
    assert c.centroid_y == pytest.approx(centroid, abs=5e-3 * (hi - lo))
    # The equivalent ellipse (same area, aspect from the second moments), centred on the centroid, does
    # not describe the strips: the KP strips are longest at y = 0, off the centroid, and end abruptly on
    # the narrow side.  Assert a difference > 10 % of a somewhere (measured 23 %); a Hertz patch has 0.
    ellipse = c.a_eq * np.sqrt(np.maximum(1.0 - ((c.patch_y - c.centroid_y) / c.b_eq) ** 2, 0.0))
    assert np.max(np.abs(c.half_length - ellipse)) > 0.10 * a


def test_conformal_quartic_gap_gives_a_fuller_patch_than_an_ellipse():
    # Nearly conformal profiles: h = C y^4.  KP strips x_l = a sqrt(1 - (y/b)^4) with b = (eps delta/C)^(1/4):
    # fuller than an ellipse; its area is 2 a b int_0^1 sqrt(1 - t^4) dt (quadrature) = 0.874 * 2 a b,
    # against pi/4 * 2 a b = 0.785 * 2 a b for the ellipse of the same extents (+11 %).  Strip lengths to
    # 1e-4 a, area to 0.2 % (sqrt edge, midpoint strips).
    C = 3e4
    y = np.linspace(-0.012, 0.012, 6001)
    c = kp.kp_contact(y, C * y**4, DELTA, curvature_x=A_WHEEL, E=E, nu=NU)
    g0 = EPS * DELTA
    a, b = math.sqrt(g0 / A_WHEEL), (g0 / C) ** 0.25
    np.testing.assert_allclose(c.half_length, a * np.sqrt(np.maximum(1.0 - (c.patch_y / b) ** 4, 0.0)),
                               atol=1e-4 * a)
    fullness = quad(lambda t: math.sqrt(1.0 - t**4), 0.0, 1.0)[0]
    assert c.area == pytest.approx(2.0 * a * b * 2.0 * fullness, rel=2e-3)
    assert c.area / (math.pi * a * b) > 1.10   # an elliptic patch would give exactly 1
    # at 0.8 b the strip is 38 % longer than the ellipse's: sqrt(1 - 0.8^4) / sqrt(1 - 0.8^2) = 1.38
    j = int(np.argmin(np.abs(c.patch_y - 0.8 * b)))
    assert c.half_length[j] / (a * math.sqrt(1.0 - (c.patch_y[j] / b) ** 2)) == pytest.approx(
        math.sqrt(1.0 - (c.patch_y[j] / b) ** 4) / math.sqrt(1.0 - (c.patch_y[j] / b) ** 2), rel=1e-3)


# ------------------------------------------------------------------------------ solution properties
def test_pressure_field_integrates_to_the_normal_force():
    # N = int p dA with p semi-elliptic along every strip: sum_j (pi/2) x_l,j p_j w (exact for the strip
    # representation) must equal the reported load to rounding; p(0, 0) = p0; zero outside the patch.
    y = np.linspace(-0.02, 0.02, 8001)
    h = np.where(y < 0.0, 0.5, 2.0) * y * y
    c = kp.kp_contact(y, h, DELTA, curvature_x=A_WHEEL, E=E, nu=NU)
    total = 0.5 * math.pi * np.sum(c.half_length * c.strip_pressure) * c.strip_width
    assert total == pytest.approx(c.normal_force, rel=1e-12)
    # integrate the field on a fine x grid in each strip (midpoint, 4000 cells: error < 1e-4)
    x = np.linspace(-1.0, 1.0, 4001)
    xm = 0.5 * (x[1:] + x[:-1])
    field = c.pressure(xm[None, :] * c.half_length.max(), c.patch_y[:, None])
    assert np.sum(field) * (x[1] - x[0]) * c.half_length.max() * c.strip_width == pytest.approx(
        c.normal_force, rel=1e-4)
    j0 = int(np.argmin(np.abs(c.patch_y)))
    assert c.pressure(0.0, c.patch_y[j0]) == pytest.approx(c.strip_pressure[j0], rel=1e-12)
    assert c.pressure(0.0, c.patch_edges[1] + 1e-4) == 0.0
    assert c.pressure(1.01 * c.half_length[j0], c.patch_y[j0]) == 0.0
    # constant A: the largest strip peak is at the contact point, p0 = max pressure (to the strip offset)
    assert c.max_pressure == pytest.approx(c.p0, rel=1e-12)


def test_separation_offset_and_rolling_radius_input_are_equivalent():
    # The separation is measured from its minimum, so a constant offset must not change anything; and
    # rolling_radius r with contact angle gamma is A = cos(gamma)/(2 r) (contact.geometry.hertz_curvatures).
    y, h = _quadratic()
    ref = kp.kp_contact(y, h, DELTA, curvature_x=math.cos(0.1) / (2 * 0.42), E=E, nu=NU)
    shifted = kp.kp_contact(y, h + 3e-3, DELTA, rolling_radius=0.42, contact_angle=0.1, E=E, nu=NU)
    assert shifted.normal_force == pytest.approx(ref.normal_force, rel=1e-12)
    np.testing.assert_allclose(shifted.half_length, ref.half_length, rtol=1e-10)


def test_odd_strip_count_with_a_strip_on_the_singular_point():
    # With an odd number of strips of a symmetric patch one strip centre sits exactly on the contact point,
    # where the Boussinesq kernel is singular; the product integration handles it (limit of the regular
    # part). 65 and 64 strips must agree to the discretisation error (~0.02 %); tolerance 0.05 %.
    y, h = _quadratic()
    odd = kp.kp_contact(y, h, DELTA, curvature_x=A_WHEEL, n_strips=65)
    even = kp.kp_contact(y, h, DELTA, curvature_x=A_WHEEL, n_strips=64)
    assert np.min(np.abs(odd.patch_y)) < 1e-12
    assert odd.normal_force == pytest.approx(even.normal_force, rel=5e-4)


@pytest.mark.parametrize("delta", [0.0, -1e-5])
def test_no_penetration_gives_an_unloaded_contact(delta):
    # delta <= 0: the bodies do not overlap, zero force (a wheel lifting off in the time loop, not an error).
    y, h = _quadratic()
    c = kp.kp_contact(y, h, delta, curvature_x=A_WHEEL)
    assert c.normal_force == 0.0 and c.area == 0.0 and c.p0 == 0.0
    assert c.a_eq == 0.0 and c.b_eq == 0.0 and c.n_strips == 0
    assert np.all(c.pressure([0.0, 1e-3], [0.0, 0.0]) == 0.0)
    assert math.isnan(c.a_over_b)
    q = kp.quadratic_gap(A_WHEEL, B_RAIL, [delta, DELTA])
    assert q.normal_force[0] == 0.0 and q.a[0] == 0.0 and q.normal_force[1] > 0.0


def test_load_scales_as_penetration_to_the_power_three_halves_for_a_quadratic_gap():
    # For h = A x^2 + B y^2 the KP patch scales as sqrt(delta) and N = (2 pi/3) E* delta a/K: N ~ delta^1.5
    # (module docstring).  Tolerance 0.05 %: strip discretisation at different penetrations.
    y = np.linspace(-0.03, 0.03, 12001)
    n1 = kp.kp_contact(y, B_RAIL * y * y, 1e-5, curvature_x=A_WHEEL).normal_force
    n2 = kp.kp_contact(y, B_RAIL * y * y, 1e-4, curvature_x=A_WHEEL).normal_force
    assert n2 / n1 == pytest.approx(10**1.5, rel=5e-4)


# ------------------------------------------------------------------------------ profiles and table
@pytest.fixture(scope="module")
def s1002_chn60():
    return profiles.s1002(), profiles.chn60()


@pytest.fixture(scope="module")
def table(s1002_chn60):
    wheel, rail = s1002_chn60
    # penetration nodes a factor 1.78 apart, the spacing of the default table (12 nodes 0.5 um - 0.3 mm)
    return kp.kp_table(wheel, rail, dy=(-0.010, 0.006, 1e-3), penetrations=np.geomspace(1e-6, 1e-4, 9))


def test_separation_from_profiles_touches_at_the_lookup_point(s1002_chn60):
    # At the lookup's touching height the normal separation is >= 0 with its zero at the contact point
    # (to the 5 um profile sampling: < 0.01 um), and A(0) = cos(gamma)/(2 r) equals the lookup's
    # curvature_A (same formula, Johnson 1985 Sec. 4.1) to 1e-4.
    wheel, rail = s1002_chn60
    sep = kp.contact_separation(wheel, rail, -0.002)
    lookup = geometry.wheel_rail_lookup(wheel, rail, 1 / 40, 0.42, np.array([-0.002, -0.002 + 1e-6]))
    assert np.min(sep.gap) > -1e-8
    assert abs(sep.eta[int(np.argmin(sep.gap))]) < 2e-5
    i0 = int(np.argmin(np.abs(sep.eta)))
    assert sep.curvature_x[i0] == pytest.approx(lookup.curvature_A[0, 0], rel=1e-4)
    assert sep.contact_angle == lookup.contact_angle[0, 0]


def test_real_profiles_give_a_non_elliptic_patch_at_load(s1002_chn60):
    # S1002 on CHN60 1:40 at dy = -2 mm: Hertzian at small load (reference tests), but at delta = 50 um
    # the virtual-penetration region spreads over the nearly conformal tread; measured (this code) area
    # 1.62x the quadratic-gap ellipse and strips far from the equivalent ellipse.  Assert the qualitative
    # KP effect: area > 1.3x and the largest strip/ellipse difference > 15 % of a_eq.
    wheel, rail = s1002_chn60
    sep = kp.contact_separation(wheel, rail, -0.002)
    c = kp.kp_contact(sep.eta, sep.gap, 5e-5, curvature_x=sep.curvature_x)
    lookup = geometry.wheel_rail_lookup(wheel, rail, 1 / 40, 0.42, np.array([-0.002, -0.002 + 1e-6]))
    q = kp.quadratic_gap(lookup.curvature_A[0, 0], lookup.curvature_B[0, 0], 5e-5)
    assert c.area > 1.3 * q.area
    centre = 0.5 * (c.patch_edges[0] + c.patch_edges[1])
    half_width = 0.5 * (c.patch_edges[1] - c.patch_edges[0])
    ellipse = c.a_eq * np.sqrt(np.maximum(1.0 - ((c.patch_y - centre) / half_width) ** 2, 0.0))
    assert np.max(np.abs(c.half_length - ellipse)) > 0.15 * c.a_eq


def test_table_matches_direct_solutions_and_interpolates(s1002_chn60, table):
    # Table nodes are direct kp_contact solutions on contact_separation (same code path, same numbers to
    # rounding); interpolation at nodes returns them.  Between penetration nodes, at a non-conformal tread
    # offset (dy = -8 mm, B/A ~ 1.2), the d^1.5-normalised log interpolation must stay within 0.5 % of a
    # direct solution (the coefficients vary by < 1 % over the whole range there).  Near the conformal
    # centre (dy -3 .. -2.5 mm) a second basin of the gap floods steeply and the error reaches ~4 % in N
    # (reported, not asserted).
    wheel, rail = s1002_chn60
    assert table.normal_force.shape == (2, table.dy.size, 9)
    np.testing.assert_array_equal(table.exists, table.lookup.exists)
    i = int(np.argmin(np.abs(table.dy + 0.008)))
    sep = kp.contact_separation(wheel, rail, float(table.dy[i]))
    direct = kp.kp_contact(sep.eta, sep.gap, table.penetration[2], curvature_x=sep.curvature_x, E=table.E,
                           nu=table.nu)
    assert table.normal_force[0, i, 2] == pytest.approx(direct.normal_force, rel=1e-9)
    assert table.semi_axis_a[0, i, 2] == pytest.approx(direct.a_eq, rel=1e-9)
    dy = np.array([table.dy[i]])
    node = table.interpolate(dy, np.array([[table.penetration[2]], [-1.0]]))
    assert node["normal_force"][0, 0] == pytest.approx(direct.normal_force, rel=1e-9)
    assert node["normal_force"][1, 0] == 0.0 and node["semi_axis_a"][1, 0] == 0.0
    for k in range(table.penetration.size - 1):
        mid = math.sqrt(table.penetration[k] * table.penetration[k + 1])
        between = table.interpolate(dy, np.array([[mid], [mid]]))
        exact = kp.kp_contact(sep.eta, sep.gap, mid, curvature_x=sep.curvature_x)
        assert between["normal_force"][0, 0] == pytest.approx(exact.normal_force, rel=5e-3)
        assert between["semi_axis_a"][0, 0] == pytest.approx(exact.a_eq, rel=5e-3)
        assert between["semi_axis_b"][0, 0] == pytest.approx(exact.b_eq, rel=5e-3)
    # the flange-side point exists only beyond the flange-root onset (lookup): its other rows are zero
    assert np.all(table.normal_force[1][~table.exists[1]] == 0.0)
    assert np.any(table.exists[1])


def test_power_law_coefficients_reproduce_the_table_at_the_reference_penetration(table):
    # k = N / d^1.5, alpha = a / d^0.5, beta = b / d^0.5 at a tabulated penetration: exact to rounding
    # (index arithmetic on the dy grid weights a neighbour by ~1e-15, hence the absolute floor).
    d = table.penetration[4]
    k, alpha, beta = table.power_law(d)
    for value, node in ((k * d**1.5, table.normal_force), (alpha * math.sqrt(d), table.semi_axis_a),
                        (beta * math.sqrt(d), table.semi_axis_b)):
        np.testing.assert_allclose(value, node[:, :, 4], rtol=1e-12, atol=1e-12 * node.max())
    with pytest.raises(ValueError, match="reference_penetration must be > 0"):
        table.power_law(0.0)


def test_table_below_smallest_penetration_uses_the_quadratic_limit(table):
    # Below the smallest tabulated penetration the d^1.5-normalised coefficient of the smallest is used:
    # N(d) = N(d_min) (d/d_min)^1.5 exactly.
    i = int(np.argmin(np.abs(table.dy + 0.008)))
    d = table.penetration[0] / 4.0
    out = table.interpolate(np.array([table.dy[i]]), np.array([[d], [d]]))
    assert out["normal_force"][0, 0] == pytest.approx(table.normal_force[0, i, 0] / 8.0, rel=1e-12)


# ------------------------------------------------------------------------------ bad input
def _good():
    y, h = _quadratic()
    return dict(y=y, separation=h, penetration=DELTA, curvature_x=A_WHEEL)


@pytest.mark.parametrize("change,match", [
    (dict(separation="nan"), "separation must be finite"),
    (dict(penetration=float("nan")), "penetration must be finite"),
    (dict(penetration=float("inf")), "penetration must be finite"),
    (dict(separation="short"), "separation must have the shape of y"),
    (dict(y="reversed"), "y must be strictly increasing"),
    (dict(y="2d"), r"y must be a 1-D array \[m\], got shape \(1, "),
    (dict(curvature_x=np.ones(7)), "curvature_x must be a scalar or have the shape of y"),
    (dict(curvature_x=-1.0), "curvature_x must be > 0"),
    (dict(curvature_x=None), "exactly one of curvature_x"),
    (dict(rolling_radius=0.42), "exactly one of curvature_x"),
    (dict(curvature_x=None, rolling_radius=0.0), "rolling_radius must be > 0"),
    (dict(curvature_x=None, rolling_radius=0.42, contact_angle=2.0), "contact_angle must satisfy"),
    (dict(epsilon=0.0), r"epsilon must be > 0, got 0\.0"),
    (dict(epsilon=1.5), r"epsilon must be <= 1, got 1\.5"),
    (dict(n_strips=3), "n_strips must be an integer >= 4"),
    (dict(n_strips=10.5), "n_strips must be an integer, got 10.5"),
    (dict(n_strips=True), "n_strips must be an integer, got True"),
    (dict(E=-2.1e11), "E must be > 0"),
    (dict(nu=0.5), r"nu must be < 0\.5, got 0\.5"),
])
def test_kp_contact_bad_input(change, match):
    kwargs = _good()
    for key, value in change.items():
        if key == "separation" and value == "nan":
            value = kwargs["separation"].copy()
            value[10] = np.nan
        elif key == "separation" and value == "short":
            value = kwargs["separation"][:-1]
        elif key == "y" and value == "reversed":
            value = kwargs["y"][::-1]
        elif key == "y" and value == "2d":
            value = kwargs["y"][None, :]
        kwargs[key] = value
    with pytest.raises(ValueError, match=match):
        kp.kp_contact(**kwargs)


def test_minimum_at_the_sample_end_is_an_error():
    y = np.linspace(0.0, 0.01, 101)
    with pytest.raises(ValueError, match="lies at the end of the samples"):
        kp.kp_contact(y, B_RAIL * y * y, DELTA, curvature_x=A_WHEEL)


def test_patch_beyond_the_samples_is_an_error():
    # eps*delta = 5.5e-5 m on B = 1.67 1/m needs |y| up to 5.7 mm; samples cover 3 mm only.
    y = np.linspace(-0.003, 0.003, 601)
    with pytest.raises(kp.PatchOutsideSamplesError, match="reaches the end of the sampled separation"):
        kp.kp_contact(y, B_RAIL * y * y, DELTA, curvature_x=A_WHEEL)


def test_too_coarse_sampling_is_an_error():
    y = np.linspace(-0.012, 0.012, 7)   # 4 mm spacing, patch +-5.7 mm: 3 samples inside (need 5)
    with pytest.raises(ValueError, match="sampled too coarsely"):
        kp.kp_contact(y, B_RAIL * y * y, DELTA, curvature_x=A_WHEEL)


@pytest.mark.parametrize("kwargs,match", [
    (dict(A=0.0, B=1.0, penetration=1e-4), "A must be > 0"),
    (dict(A=1.0, B=np.nan, penetration=1e-4), "B must be finite"),
    (dict(A=1.0, B=1.0, penetration=1e-4, epsilon=-0.5), r"epsilon must be > 0, got -0\.5"),
])
def test_quadratic_gap_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        kp.quadratic_gap(**kwargs)


@pytest.mark.parametrize("penetrations,match", [
    (np.array([1e-5]), "at least 2 values"),
    (np.array([1e-5, 1e-6]), "strictly increasing"),
    (np.array([-1e-6, 1e-5]), "> 0 m and strictly increasing"),
    (np.array([1e-6, np.nan]), "penetrations must be finite"),
])
def test_kp_table_bad_penetrations(s1002_chn60, penetrations, match):
    wheel, rail = s1002_chn60
    with pytest.raises(ValueError, match=match):
        kp.kp_table(wheel, rail, dy=(-0.002, 0.0, 1e-3), penetrations=penetrations)


def test_kp_table_interpolation_out_of_range(table):
    with pytest.raises(ValueError, match="outside the KP table"):
        table.interpolate(np.array([0.05]), np.array([[1e-5], [1e-5]]))
    with pytest.raises(ValueError, match="above the largest tabulated"):
        table.interpolate(np.array([0.0]), np.array([[1e-3], [0.0]]))
    with pytest.raises(ValueError, match="dy must be finite"):
        table.interpolate(np.array([np.nan]), np.array([[1e-5], [1e-5]]))
    with pytest.raises(ValueError, match="penetration must be finite"):
        table.interpolate(np.array([0.0]), np.array([[np.nan], [1e-5]]))


def test_contact_separation_bad_point(s1002_chn60):
    wheel, rail = s1002_chn60
    with pytest.raises(ValueError, match="point must be 0"):
        kp.contact_separation(wheel, rail, -0.002, point=2)
    # at dy = -2 mm the S1002 flange root does not touch (lookup: no flange-side minimum)
    with pytest.raises(ValueError, match="no contact point 1"):
        kp.contact_separation(wheel, rail, -0.002, point=1)
