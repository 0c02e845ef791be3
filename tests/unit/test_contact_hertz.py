"""Unit tests of contact.hertz: invariants of the exact Hertz solution and bad-input errors."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from contact import hertz

E = 2.1e11
NU = 0.28
E_STAR = E / (2.0 * (1.0 - NU**2))  # identical materials (Johnson 1985, Sec. 4.2)


def _ratio_textbook(g):
    """B_major/A_minor from K, E with parameter m = e^2 = 1 - g^2 (Johnson 1985 Sec. 4.2 relations)."""
    m = 1.0 - g * g
    k, e = ellipk(m), ellipe(m)
    return (e / (g * g) - k) / (k - e)


@pytest.mark.parametrize("g", [0.02, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9])
def test_cancellation_free_ratio_equals_textbook_elliptic_integral_form(g):
    # The module evaluates B/A with Carlson's R_D (DLMF 19.25.1); the textbook K/E form is well
    # conditioned for g <= 0.9, so both must agree to rounding (1e-10 leaves room for the K - E
    # difference losing ~4 digits at g = 0.9).
    carlson = hertz._curvature_ratio_of_axis_ratio(np.array([g]))[0]
    assert carlson == pytest.approx(_ratio_textbook(g), rel=1e-10)


@pytest.mark.parametrize("ratio", [1.0 + 1e-12, 1.0 + 1e-6, 1.01, 2.0, 10.0, 100.0])
def test_solved_axis_ratio_satisfies_the_hertz_equation(ratio):
    # semi_axis_ratio inverts the ratio relation; the residual must be at rounding level (1e-13).
    g = hertz.semi_axis_ratio(ratio)[0]
    back = hertz._curvature_ratio_of_axis_ratio(np.array([g]))[0]
    assert back == pytest.approx(ratio, rel=1e-13)


def test_near_sphere_is_continuous_with_the_sphere():
    # A = B (1 + 1e-9): semi-axes must differ from the sphere's by O(1e-9) only (no cancellation blow-up).
    R = 0.46
    sphere = hertz.ellipse(1 / (2 * R), 1 / (2 * R), 8e4, E, NU)
    near = hertz.ellipse(1 / (2 * R), (1 + 1e-9) / (2 * R), 8e4, E, NU)
    assert near.a == pytest.approx(sphere.a, rel=1e-8)
    assert near.b == pytest.approx(sphere.b, rel=1e-8)
    assert near.penetration == pytest.approx(sphere.penetration, rel=1e-8)


@pytest.mark.parametrize(
    "A,B", [(0.5, 5.0), (0.05, 5.0), (5.0, 0.05), (2.0, 2.0), (1.0, 100.0), (100.0, 1.0)]
)
def test_load_equals_integral_of_hertz_pressure(A, B):
    # N = (2/3) pi a b p0 is the integral of p0 sqrt(1 - x^2/a^2 - y^2/b^2) over the ellipse (exact).
    c = hertz.ellipse(A, B, 6e4, E, NU)
    assert 2.0 / 3.0 * math.pi * c.a * c.b * c.p0 == pytest.approx(6e4, rel=1e-12)


@pytest.mark.parametrize("A,B", [(0.5, 5.0), (1.0, 100.0), (0.3, 0.31)])
def test_patch_is_longer_along_the_direction_of_smaller_curvature(A, B):
    # Johnson 1985 Sec. 4.2: the gap opens more slowly along x when A < B, so a > b; swapping A and B
    # swaps the semi-axes exactly (the problem is symmetric).
    c = hertz.ellipse(A, B, 5e4, E, NU)
    s = hertz.ellipse(B, A, 5e4, E, NU)
    assert c.a > c.b
    assert s.a == pytest.approx(c.b, rel=1e-14)
    assert s.b == pytest.approx(c.a, rel=1e-14)
    assert s.penetration == pytest.approx(c.penetration, rel=1e-14)


@pytest.mark.parametrize("A,B", [(0.5, 5.0), (1.0, 100.0), (100.0, 1.0), (0.7, 0.7)])
def test_from_penetration_inverts_ellipse(A, B):
    # Same Hertz solution parametrised by the approach instead of the load: round trip to rounding.
    c = hertz.ellipse(A, B, 7.5e4, E, NU)
    d = hertz.from_penetration(A, B, c.penetration, E, NU)
    assert d.normal_force == pytest.approx(7.5e4, rel=1e-12)
    assert d.a == pytest.approx(c.a, rel=1e-12)
    assert d.b == pytest.approx(c.b, rel=1e-12)


def test_penetration_law_coefficients_reproduce_the_solution():
    # N = k d^1.5, a = alpha sqrt(d), b = beta sqrt(d) must equal from_penetration at any d (exact law).
    A = np.array([0.6, 1.2, 40.0])
    B = np.array([4.0, 1.2, 2.0])
    k, alpha, beta = hertz.penetration_coefficients(A, B, E, NU)
    d = np.array([2e-5, 5e-5, 1e-4])
    c = hertz.from_penetration(A, B, d, E, NU)
    np.testing.assert_allclose(k * d**1.5, c.normal_force, rtol=1e-13)
    np.testing.assert_allclose(alpha * np.sqrt(d), c.a, rtol=1e-13)
    np.testing.assert_allclose(beta * np.sqrt(d), c.b, rtol=1e-13)


def test_vectorised_over_arrays_matches_scalar_calls():
    # The array path must give the same numbers as element-wise scalar calls (same equations).
    A = np.array([0.5, 2.0, 30.0])
    B = np.array([5.0, 2.0, 1.0])
    N = np.array([1e4, 5e4, 9e4])
    arr = hertz.ellipse(A, B, N, E, NU)
    for k in range(3):
        one = hertz.ellipse(A[k], B[k], N[k], E, NU)
        assert arr.a[k] == pytest.approx(one.a, rel=1e-14)
        assert arr.b[k] == pytest.approx(one.b, rel=1e-14)
        assert arr.p0[k] == pytest.approx(one.p0, rel=1e-14)


def test_zero_load_gives_an_empty_contact_without_error():
    # N = 0 is a legal state (wheel just touching): a = b = p0 = penetration = 0.
    c = hertz.ellipse(0.5, 4.0, 0.0, E, NU)
    assert (c.a, c.b, c.p0, c.penetration) == (0.0, 0.0, 0.0, 0.0)


def test_hertz_coefficients_sphere_limit():
    # theta = 90 deg is the sphere: m = n = r = 1 by the definitions (Timoshenko & Goodier Sec. 140).
    m, n, r = hertz.hertz_coefficients(math.pi / 2)
    for coefficient in (m, n, r):
        assert coefficient == pytest.approx(1.0, abs=1e-14)


def test_hertz_coefficients_consistent_with_ellipse():
    # a = m s, b = n s, penetration = r s^2 (A + B), s = (3N/(4 E* (A+B)))^(1/3), cos(theta) = (B-A)/(A+B).
    A, B, N = 0.4, 3.0, 6e4
    m, n, r = hertz.hertz_coefficients(math.acos((B - A) / (A + B)))
    s = (3 * N / (4 * E_STAR * (A + B))) ** (1 / 3)
    c = hertz.ellipse(A, B, N, E, NU)
    assert c.a == pytest.approx(m * s, rel=1e-12)
    assert c.b == pytest.approx(n * s, rel=1e-12)
    assert c.penetration == pytest.approx(r * s * s * (A + B), rel=1e-12)


# ---------------------------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"A": 0.0, "B": 1.0, "normal_force": 1e4}, r"A must be > 0 \[1/m\], got 0\.0"),
        ({"A": -1.0, "B": 1.0, "normal_force": 1e4}, r"A must be > 0 \[1/m\], got -1\.0"),
        ({"A": 1.0, "B": 0.0, "normal_force": 1e4}, r"B must be > 0 \[1/m\], got 0\.0"),
        ({"A": 1.0, "B": -2.0, "normal_force": 1e4}, r"B must be > 0 \[1/m\]"),
        ({"A": 1.0, "B": 2.0, "normal_force": -5.0}, r"normal_force must be >= 0 \[N\], got -5\.0"),
        ({"A": float("nan"), "B": 2.0, "normal_force": 1e4}, r"A must be finite \[1/m\], got nan"),
        ({"A": 1.0, "B": float("nan"), "normal_force": 1e4}, r"B must be finite \[1/m\], got nan"),
        ({"A": 1.0, "B": 2.0, "normal_force": float("nan")}, r"normal_force must be finite \[N\], got nan"),
        ({"A": np.array([1.0, -1.0]), "B": 2.0, "normal_force": 1e4}, r"A must be > 0 \[1/m\], got -1\.0"),
        ({"A": 1.0, "B": 2.0, "normal_force": 1e4, "E": 0.0}, r"E must be > 0 \[Pa\]"),
        ({"A": 1.0, "B": 2.0, "normal_force": 1e4, "nu": 0.5}, r"nu must be < 0\.5, got 0\.5"),
        ({"A": 1.0, "B": 2.0, "normal_force": 1e4, "nu": -0.1}, r"nu must be >= 0, got -0\.1"),
        ({"A": 1.0, "B": 2.0, "normal_force": 1e4, "nu": float("nan")}, r"nu must be finite, got nan"),
        ({"A": float("inf"), "B": 2.0, "normal_force": 1e4}, r"A must be finite \[1/m\], got inf"),
    ],
)
def test_ellipse_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        hertz.ellipse(**kwargs)


@pytest.mark.parametrize(
    "args,match",
    [
        ((1.0, 2.0, -1e-6), r"penetration must be >= 0 \[m\], got -1e-06"),
        ((1.0, 2.0, float("nan")), r"penetration must be finite \[m\], got nan"),
        ((0.0, 2.0, 1e-5), r"A must be > 0 \[1/m\]"),
    ],
)
def test_from_penetration_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        hertz.from_penetration(*args, E=E, nu=NU)


@pytest.mark.parametrize("theta", [0.0, -0.1, 2.0, float("nan")])
def test_hertz_coefficients_rejects_bad_angle(theta):
    with pytest.raises(ValueError, match="theta"):
        hertz.hertz_coefficients(theta)


@pytest.mark.parametrize("ratio", [0.5, float("nan"), float("inf")])
def test_semi_axis_ratio_rejects_bad_ratio(ratio):
    with pytest.raises(ValueError, match="curvature_ratio"):
        hertz.semi_axis_ratio(ratio)


def test_effective_modulus_identical_materials():
    # Johnson 1985 Sec. 4.2, 1/E* = sum (1 - nu_i^2)/E_i with equal materials: 1/E* = 2 (1 - nu^2)/E.
    assert hertz.effective_modulus(E, NU) == pytest.approx(E_STAR, rel=1e-15)


def test_derived_properties_of_loaded_and_unloaded_contacts():
    # c = sqrt(a b), area = pi a b, dN/d(penetration) = 1.5 N/penetration (N ~ penetration^1.5);
    # an unloaded contact has zero stiffness and an undefined (NaN) shape, without warnings.
    c = hertz.ellipse(np.array([0.5, 0.5]), 4.0, np.array([5e4, 0.0]), E, NU)
    assert c.c[0] == pytest.approx(math.sqrt(c.a[0] * c.b[0]), rel=1e-15)
    assert c.area[0] == pytest.approx(math.pi * c.a[0] * c.b[0], rel=1e-15)
    k, _, _ = hertz.penetration_coefficients(0.5, 4.0, E, NU)
    assert c.normal_stiffness[0] == pytest.approx(1.5 * k * math.sqrt(c.penetration[0]), rel=1e-12)
    assert c.normal_stiffness[1] == 0.0
    assert c.a_over_b[0] > 1.0 and np.isnan(c.a_over_b[1])
