"""Reference values for the contact package: Hertz closed forms and tables, Kalker's linear theory."""
from __future__ import annotations

import math

import numpy as np
import pytest

from contact import fastsim as fs
from contact import hertz, kalker

E = 2.1e11
NU = 0.28
E_STAR = E / (2.0 * (1.0 - NU**2))
G = 8.0e10
MU = 0.35
N = 5.0e4
C = 6.0e-3


# ------------------------------------------------------------------------------------------- Hertz
@pytest.mark.parametrize("R", [0.05, 0.3, 0.46])
@pytest.mark.parametrize("load", [1.0, 1e4, 1.2e5])
def test_hertz_sphere_on_plane_closed_form(R, load):
    # Sphere of radius R on a plane: h = (x^2 + y^2)/(2R), so A = B = 1/(2R), and Hertz's closed form
    # (Johnson 1985, Sec. 4.2): a = (3 N R / (4 E*))^(1/3), penetration = a^2/R,
    # p0 = 3N/(2 pi a^2).  Required to 1e-6 (brief); the exact solution gives rounding level.
    c = hertz.ellipse(1 / (2 * R), 1 / (2 * R), load, E, NU)
    a = (3 * load * R / (4 * E_STAR)) ** (1 / 3)
    assert c.a == pytest.approx(a, rel=1e-6)
    assert c.b == pytest.approx(a, rel=1e-6)
    assert c.penetration == pytest.approx(a * a / R, rel=1e-6)
    assert c.p0 == pytest.approx(3 * load / (2 * math.pi * a * a), rel=1e-6)


# Hertz coefficients xi* = m, eta* = n, psi*/xi* = r versus cos(tau) = cos(theta) = |B - A|/(A + B), from the
# Schaeffler *Technisches Taschenbuch* pp. 255-256, as transcribed in the public repository
# janwenzel/Dynamic-Contact-Simulation-for-Locating-Bearing-Track-Rollers, file Hertz.py ("Werte entnommen aus
# Schaeffler Technisches Taschenbuch, S.255-256").  Same normalisation as here:
# a = xi* (3 E' F/sum k)^(1/3) with E' = (1/2) sum (1 - nu^2)/E and sum k = 2 (A + B), i.e.
# a = m (3 N/(4 E* (A + B)))^(1/3).
_SCHAEFFLER = [  # cos(tau), m, n, r
    (0.1, 1.07, 0.938, 0.997),
    (0.2, 1.15, 0.879, 1.01),
    (0.3, 1.24, 0.824, 1.02),
    (0.4, 1.35, 0.771, 0.962),
    (0.5, 1.48, 0.718, 0.938),
    (0.6, 1.66, 0.664, 0.904),
    (0.7, 1.91, 0.607, 0.859),
    (0.8, 2.30, 0.544, 0.792),
    (0.9, 3.09, 0.461, 0.680),
    (0.95, 4.12, 0.396, 0.577),
    # rows 0.99 (B/A = 199), 0.995 and 0.9995 (B/A = 3999) lie beyond the 1:100 curvature range this
    # project needs; there the exact m differs from the printed one by 1.4-3 units of the last digit.
]


def _unit(value: float) -> float:
    """One unit in the last printed digit of a 3-significant-figure table entry."""
    return 10.0 ** (math.floor(math.log10(abs(value))) - 2)


@pytest.mark.parametrize("cos_tau,m_tab,n_tab,r_tab", _SCHAEFFLER)
def test_hertz_coefficients_reproduce_published_table(cos_tau, m_tab, n_tab, r_tab):
    # The exact values (elliptic integrals) must match the printed table to 2 units in its last printed
    # digit: rounding accounts for 0.5 unit, and the table's own computation deviates systematically by
    # up to ~1.7 units in n at small cos(tau) (n = 0.938 printed vs 0.9364 exact at 0.1, where the
    # exact value is confirmed by the independent K/E solve in the unit tests).  A wrong normalisation
    # or swapped axes would be off by > 10 %, so this still checks the definitions.
    m, n, r = hertz.hertz_coefficients(math.acos(cos_tau))
    assert abs(m - m_tab) <= 2 * _unit(m_tab)
    assert abs(n - n_tab) <= 2 * _unit(n_tab)
    if cos_tau in (0.2, 0.3):
        # printed r = 1.01 and 1.02 exceed the sphere's r = 1, impossible since r decreases monotonically
        # from 1 as the ellipse elongates (neighbours 0.997 and 0.962): transcription/print errors.
        assert r < 1.0
    else:
        assert abs(r - r_tab) <= 2 * _unit(r_tab)


def test_hertz_approach_coefficient_decreases_from_one():
    # r = 1 for the sphere and decreases monotonically as theta decreases (the ellipse elongates).
    theta = np.radians(np.linspace(90.0, 5.0, 60))
    _, _, r = hertz.hertz_coefficients(theta)
    assert r[0] == pytest.approx(1.0, abs=1e-14)
    assert np.all(np.diff(r) < 0)


# ------------------------------------------------------------------------------------------- Kalker
def _rows_after(path, marker):
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if marker in line)
    rows = []
    for line in lines[start + 1:]:
        s = line.strip()
        if not s or s.startswith("#"):
            if rows:
                break
            continue
        rows.append(s)
    return rows


def test_kalker_interpolated_rows_nu_028_030(shared_data):
    # data/kalker_creep_coefficients.txt: C11, C22, C23 at nu = 0.28 and 0.30 interpolated with CONTACT's
    # linrol rule.  Printed to 4 decimals (+-5e-5) with a/b printed to 4 decimals (3.3333 for 10/3,
    # a further <= 3e-5): tolerance 1e-4 absolute.
    path = shared_data / "kalker_creep_coefficients.txt"
    rows = [r for r in _rows_after(path, "interpolated with CONTACT's linrol rule") if not r.startswith("#")]
    assert len(rows) == 9
    for row in rows:
        v = [float(x) for x in row.split()]
        assert kalker.coefficients(v[0], 0.28)[:3] == pytest.approx(v[1:4], abs=1e-4), row
        assert kalker.coefficients(v[0], 0.30)[:3] == pytest.approx(v[4:7], abs=1e-4), row


def test_kalker_coefficients_against_independent_bem(shared_data):
    # Same file, independent boundary-element computation (two grids + Richardson): the file states
    # agreement with the table within 1.3 % for C11, C22, C23 and ~2 % for C33 (C33 from memory);
    # tolerances 1.5 % and 2 %.
    path = shared_data / "kalker_creep_coefficients.txt"
    rows = []
    for line in path.read_text().splitlines():
        s = line.lstrip("#").strip()
        parts = s.split("|")
        if len(parts) == 2 and parts[0].split() and parts[0].split()[0].replace(".", "").isdigit():
            vals = [float(x) for x in parts[0].split()]
            if len(vals) == 6:
                rows.append(vals)
    assert len(rows) == 11
    for nu, aob, c11, c22, c23, c33 in rows:
        got = kalker.coefficients(aob, nu)
        assert got[:3] == pytest.approx((c11, c22, c23), rel=1.5e-2), (nu, aob)
        assert got[3] == pytest.approx(c33, rel=2e-2), (nu, aob)


# ------------------------------------------------------------------- FASTSIM vs Kalker linear theory
def _case(a_over_b):
    a, b = C * math.sqrt(a_over_b), C / math.sqrt(a_over_b)
    c11, c22, c23, c33 = kalker.coefficients(a_over_b, NU)
    sat = 3 * MU * N / (G * C * C * c11)  # saturation creepage scale
    return a, b, c11, c22, c23, c33, sat


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
@pytest.mark.parametrize("flexibility", ["original", "blended", "weighted"])
def test_fastsim_small_creepage_equals_kalker_linear_theory(a_over_b, flexibility):
    # Kalker's linear theory (forces on the wheel): Fx = -G c^2 C11 xi, Fy = -G c^2 C22 eta,
    # Fy(phi) = -G c^3 C23 phi.  Each creepage alone at 1e-4 x saturation on the default 10x10 grid.
    # FASTSIM's flexibilities are derived from exactly these relations and made grid-consistent
    # (module docstring), so the brief's 2 % is met by far; 1e-6 relative still exposes any slip
    # (which would enter at O(creepage/saturation) = 1e-4) or a sign or factor error.
    a, b, c11, c22, c23, _, sat = _case(a_over_b)
    s = 1e-4 * sat
    c = math.sqrt(a * b)
    rx = fs.creep_forces(a, b, N, MU, G, NU, s, 0.0, 0.0, flexibility=flexibility)
    ry = fs.creep_forces(a, b, N, MU, G, NU, 0.0, s, 0.0, flexibility=flexibility)
    rp = fs.creep_forces(a, b, N, MU, G, NU, 0.0, 0.0, s / c, flexibility=flexibility)
    assert rx.fx == pytest.approx(-G * c**2 * c11 * s, rel=1e-6)
    assert ry.fy == pytest.approx(-G * c**2 * c22 * s, rel=1e-6)
    assert rp.fy == pytest.approx(-G * c**3 * c23 * s / c, rel=1e-6)
    assert abs(rx.fy) < 1e-9 * abs(rx.fx)


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
def test_fastsim_weighted_flexibility_follows_kalkers_weighting(a_over_b):
    # One flexibility L = (|xi| L1 + |eta| L2)/sqrt(xi^2 + eta^2) (Kalker 1982) for combined creepage
    # xi = eta: at small creepage Fx = -G c^2 C11 xi (L1/L) and Fy = -G c^2 C22 eta (L2/L) exactly,
    # i.e. 0.6-0.8 of the linear theory for these shapes (a property of the method, reported).
    a, b, c11, c22, _, _, sat = _case(a_over_b)
    s = 1e-4 * sat
    c = math.sqrt(a * b)
    l1 = 1.0 / c11
    l2 = 1.0 / c22  # common factors cancel in the ratios
    lw = (l1 + l2) / math.sqrt(2.0)
    r = fs.creep_forces(a, b, N, MU, G, NU, s, s, 0.0, flexibility="weighted")
    assert r.fx == pytest.approx(-G * c**2 * c11 * s * l1 / lw, rel=1e-6)
    assert r.fy == pytest.approx(-G * c**2 * c22 * s * l2 / lw, rel=1e-6)


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
def test_fastsim_spin_moment_equals_simplified_theory_closed_form(a_over_b):
    # FASTSIM's own continuum limit (integrals of its adhesion tractions over the ellipse, x leading
    # edge at +a):  Mz(eta) = (eta/L2) pi a^3 b/4  and  Mz(phi) = -(phi/L3) 8 a^2 b^3/15.  The grid
    # factors are chosen to make the forces exact, so Mz keeps an O(1/n^2) quadrature error:
    # measured 0.35 % (eta) and 0.47 % (phi) at 20x20; tolerance 1 %.  (Against Kalker's exact
    # G c^3 C23 eta and -G c^4 C33 phi these are 0.60-0.78 and 0.80-1.02: a known FASTSIM limitation.)
    a, b, _, c22, c23, _, sat = _case(a_over_b)
    s = 1e-4 * sat
    l2 = 8 * a / (3 * c22 * G)
    l3 = math.pi * a * math.sqrt(a / b) / (4 * c23 * G)
    r_eta = fs.creep_forces(a, b, N, MU, G, NU, 0.0, s, 0.0, flexibility="original", nx=20, ny=20)
    r_phi = fs.creep_forces(a, b, N, MU, G, NU, 0.0, 0.0, s / C, flexibility="original", nx=20, ny=20)
    assert r_eta.mz == pytest.approx(s / l2 * math.pi * a**3 * b / 4, rel=1e-2)
    assert r_phi.mz == pytest.approx(-(s / C) / l3 * 8 * a**2 * b**3 / 15, rel=1e-2)
