"""Unit tests of contact.kalker: transcription of Kalker's table, interpolation rules, errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from contact import kalker

NUS = (0.0, 0.25, 0.5)


def _read_table(path):
    """Rows of data/kalker_creep_coefficients.txt: {(case, g): 12 values (C11,C22,C23,C33 x nu)}."""
    rows = {}
    for line in path.read_text().splitlines():
        line = line.strip()
        if line.startswith("a/b=") or line.startswith("b/a="):
            key, rest = line.split("=", 1)
            vals = [float(v) for v in rest.split()]
            rows[("a/b" if key == "a/b" else "b/a", round(vals[0], 6))] = vals[1:]
    return rows


def test_embedded_table_equals_the_reference_file(shared_data):
    # The module carries a copy of Kalker (1990) Table E.3 (+ C33); every node must equal the project's
    # reference file exactly (a transcription check; the file gives 3 significant figures).
    rows = _read_table(shared_data / "kalker_creep_coefficients.txt")
    assert len(rows) == 20
    for (kind, g), vals in rows.items():
        a_over_b = g if kind == "a/b" else 1.0 / g
        for k, nu in enumerate(NUS):
            got = kalker.coefficients(a_over_b, nu)
            want = (vals[k], vals[3 + k], vals[6 + k], vals[9 + k])
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12), (kind, g, nu)


@pytest.mark.parametrize("nu", [0.0, 0.1, 0.28, 0.5])
def test_both_table_halves_join_at_the_circle(nu):
    # a/b = 1 is the shared circle row of both halves (g = a/b and g = b/a): continuity to rounding.
    below = np.array(kalker.coefficients(1.0 - 1e-12, nu))
    above = np.array(kalker.coefficients(1.0 + 1e-12, nu))
    np.testing.assert_allclose(below, above, rtol=1e-9)


@pytest.mark.parametrize("nu", [0.0, 0.28, 0.5])
@pytest.mark.parametrize("a_over_b", [0.1, 10.0])
def test_asymptotic_extension_is_continuous_at_g_0_1(nu, a_over_b):
    # The corrected asymptote (module docstring) meets the table at g = 0.1; a 1e-9 step in g may change
    # the coefficients only by O(1e-8) relative (their slopes are O(10)).
    eps = 1e-9
    towards_circle = 1 + eps if a_over_b < 1 else 1 - eps
    away = 1 - eps if a_over_b < 1 else 1 + eps
    inside = np.array(kalker.coefficients(a_over_b * towards_circle, nu))
    outside = np.array(kalker.coefficients(a_over_b * away, nu))
    np.testing.assert_allclose(inside, outside, rtol=1e-7)


@pytest.mark.parametrize("nu", [0.0, 0.28, 0.5])
def test_extension_equals_kalker_asymptotes_at_g_0_05(nu):
    # At g = 0.05 the correction has decayed and C11, C22, C23 are Kalker's g -> 0 asymptotes
    # (Kalker 1990 App. E, as coded in CONTACT m_hertz.f90 linrol), written out here independently.
    g = 0.05
    c11, c22, c23, _ = kalker.coefficients(g, nu)  # a << b
    assert c11 == pytest.approx(math.pi**2 / 4 / (1 - nu), rel=1e-12)
    assert c22 == pytest.approx(math.pi**2 / 4, rel=1e-12)
    c23_asym = math.pi * math.sqrt(g) / 3 / (1 - nu) * (1 + nu * (math.log(16 / g) - 5))
    assert c23 == pytest.approx(c23_asym, rel=1e-12)
    c11, c22, c23, _ = kalker.coefficients(1 / g, nu)  # a >> b
    al = math.log(16 / g**2)
    c11_asym = 2 * math.pi / (al - 2 * nu) / g * (1 + (3 - math.log(4)) / (al - 2 * nu))
    assert c11 == pytest.approx(c11_asym, rel=1e-12)
    den = (1 - nu) * al + 2 * nu
    assert c22 == pytest.approx(2 * math.pi / g * (1 + (1 - nu) * (3 - math.log(4)) / den) / den, rel=1e-12)
    assert c23 == pytest.approx(2 * math.pi / 3 / g**1.5 / ((1 - nu) * al - 2 + 4 * nu), rel=1e-12)


def test_geometry_interpolation_is_linear_between_rows():
    # CONTACT linrol rule: linear in g between tabulated rows (here at a tabulated nu, where the
    # nu-interpolation is the identity): half-way between g = 0.3 and 0.4 at nu = 0.25.
    c = kalker.coefficients(0.35, 0.25)
    expected = (0.5 * (3.44 + 3.53), 0.5 * (2.75 + 2.88), 0.5 * (0.715 + 0.823), 0.5 * (2.96 + 2.32))
    assert c == pytest.approx(expected, rel=1e-12)


def test_poisson_interpolation_is_quadratic_in_the_inverse():
    # CONTACT linrol rule: 1/C is the parabola through nu = 0, 0.25, 0.5 (row a/b = 1, C11).
    nu = 0.3
    inv = [1 / 3.40, 1 / 4.12, 1 / 5.20]
    lagrange = (
        inv[0] * (nu - 0.25) * (nu - 0.5) / ((0 - 0.25) * (0 - 0.5))
        + inv[1] * (nu - 0) * (nu - 0.5) / ((0.25 - 0) * (0.25 - 0.5))
        + inv[2] * (nu - 0) * (nu - 0.25) / ((0.5 - 0) * (0.5 - 0.25))
    )
    assert kalker.coefficients(1.0, nu)[0] == pytest.approx(1 / lagrange, rel=1e-12)


def test_vectorised_matches_scalar():
    # Array evaluation must equal element-wise scalar calls (same code path per element).
    r = np.array([0.06, 0.3, 1.0, 4.0, 18.0])
    nu = np.array([0.0, 0.28, 0.3, 0.5, 0.25])
    arr = kalker.coefficients(r, nu)
    for k in range(r.size):
        one = kalker.coefficients(r[k], nu[k])
        for j in range(4):
            assert arr[j][k] == pytest.approx(one[j], rel=1e-14)


@pytest.mark.parametrize(
    "a_over_b,nu,match",
    [
        (0.04, 0.28, r"a_over_b must be in \[0\.05, 20\.0\].*0\.04"),
        (21.0, 0.28, r"a_over_b must be in \[0\.05, 20\.0\].*21\.0"),
        (-1.0, 0.28, r"a_over_b must be in"),
        (float("nan"), 0.28, r"a_over_b must be finite, got nan"),
        (1.0, -0.01, r"nu must be in \[0\.0, 0\.5\].*-0\.01"),
        (1.0, 0.51, r"nu must be in \[0\.0, 0\.5\].*0\.51"),
        (1.0, float("nan"), r"nu must be finite, got nan"),
        ("abc", 0.28, r"a_over_b must be a real number or array of real numbers"),
    ],
)
def test_rejects_out_of_range_or_nan(a_over_b, nu, match):
    with pytest.raises(ValueError, match=match):
        kalker.coefficients(a_over_b, nu)
