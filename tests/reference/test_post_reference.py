"""Post-processing against the paper's published numbers and closed forms (cosim.post).

What is checked, with its source:
* Eq. (36) and Secs. 5-6: lambda = v / f for the paper's frequency/wavelength pairs;
* Eq. (15)'s published coefficients against Eq. (14) computed from contact parameters, with the
  wear-coefficient reading k = 2.103e-13 m^3/J and K0 = k/4 (cosim.post.gc_equations, reading 7): which
  coefficients are reproducible, and for which parameters;
* the general form (Eqs. 4-13) against Eq. (15) at the magnitudes the paper states;
* Eq. (10)'s claim that (3/2) G^{-3/2} d^{1/2} U_z ~ 1e4 (it is ~1-12 for CHN60 on 40 MN/m pads);
* the wear depth per vehicle of Eq. (34) as read against the paper's Sec. 5 magnitudes.
Numbers that the paper does not reproduce are asserted as what they are (see each comment).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contact import kalker
from cosim.post.gc_equations import (
    DEFAULT_FREQUENCIES,
    PAPER_EQ15,
    ContactParams,
    growth_general,
    growth_numerical,
    k_factors,
)
from cosim.post.spectra import frequency_to_wavelength
from cosim.post.wear_depth import RAIL_DENSITY, WEAR_COEFFICIENT, wear
from cosim.scenario import Scenario
from tests.helpers import synthetic_run
from track_models import periodic

KMH = 1 / 3.6

# Eq. (15)'s four G-independent numbers (G cancels from Eq. 14: G_c = (1/U_z)(Q_N N + Q_A ab)
# (K0QZQY a U_y^2 + K0QZQrz / (a b^2)))
PRINTED_Q_N = PAPER_EQ15["Q_N"]
PRINTED_Q_A = PAPER_EQ15["Q_A"]
PRINTED_K0QZQY = PAPER_EQ15["K0QZ"] * PAPER_EQ15["Q_Y"]  # -1.692e-3
PRINTED_K0QZQRZ = PAPER_EQ15["K0QZ"] * PAPER_EQ15["Q_rz"]  # 4.626e-26

# (mu, T) = (0.5, 0.8): Q_N = 3 mu T^2 (3 - 2T) = 1.344 exactly (Eq. 14)
MU, T = 0.5, 0.8
MS_C22 = -PRINTED_Q_A / (1 - T) ** 2  # Q_A = -M_s (1 - T)^2 C22 -> M_s C22 = 8.73e11 Pa


@pytest.mark.parametrize(
    "speed_kmh, frequency, wavelength_mm",
    [
        (50, 202, 69),
        (50, 184, 75),
        (50, 168, 83),
        (50, 78, 178),  # Eq. (36)
        (50, 196, 71),
        (50, 67, 207),
        (50, 100, 138),  # Sec. 5 (Fig. 8b)
        (60, 80, 208),
        (60, 160, 104),  # Sec. 6 (field, 60 km/h)
    ],
)
def test_paper_wavelengths_are_speed_over_frequency(speed_kmh, frequency, wavelength_mm):
    # the paper rounds (69 = 68.8) or truncates (138 = 138.9) to whole mm: within 1 mm
    assert frequency_to_wavelength(frequency, speed_kmh * KMH) * 1e3 == pytest.approx(wavelength_mm, abs=1.0)


def test_eq15_q_n_is_mu_half_t_point_eight():
    # Eq. (14): Q_N = 3 mu T^2 (3 - 2T); (0.5, 0.8) gives the printed 1.344 to all four digits
    assert 3 * MU * T**2 * (3 - 2 * T) == pytest.approx(PRINTED_Q_N, abs=5e-4)


def test_eq15_q_rz_product_supports_k_over_four():
    # Reading 7: K0 = k_vol / 4 with k = 2.103e-13 m^3/J.  Then K0 Q_Z Q_rz = (k/4) 2 mu T / (M_s C22)
    # with (mu, T) from Q_N and M_s C22 from Q_A: 4.82e-26 against the printed 1.882 * 0.2458e-25 =
    # 4.63e-26, within 5 % (the printed coefficients carry 4 digits; mu, T are the round values that give
    # Q_N).  K0 = k / (4 rho) (Eq. 6 taken literally with k in m^3/J) is 7800 times off.
    predicted = WEAR_COEFFICIENT / 4 * 2 * MU * T / MS_C22
    assert predicted == pytest.approx(PRINTED_K0QZQRZ, rel=0.05)
    literal = WEAR_COEFFICIENT / (4 * RAIL_DENSITY) * 2 * MU * T / MS_C22
    assert PRINTED_K0QZQRZ / literal > 1000


def test_eq15_is_not_reproducible_with_chn60_s1002_contact_parameters():
    # M_s C22 = 8.73e11 Pa would need C22 = 10.9 at M_s = 8e10 Pa; Kalker's C22 (nu = 0.28) for tread
    # ellipses a/b = 0.5..2 of S1002 on a 300 mm crown is 3.0..5.0 (contact.kalker, Kalker 1990 Table E.3)
    c22 = np.asarray(kalker.coefficients(np.array([0.5, 1.0, 2.0]), 0.28)[1])
    assert np.all(c22 < 5.5) and MS_C22 / 8.0e10 > 10.0
    # and Q_Y (through K0 Q_Z Q_Y = -(k/4)(2/3) mu M_s C22 (1 - T)^2 / r_i^2) implies a rolling radius
    # of 0.60 m, not the B-type car's 0.42 m (840 mm wheels, shared/data/metro_Btype_vehicle_params.txt)
    r_implied = math.sqrt(WEAR_COEFFICIENT / 4 * (2 / 3) * MU * MS_C22 * (1 - T) ** 2 / -PRINTED_K0QZQY)
    assert r_implied == pytest.approx(0.60, abs=0.01)


@pytest.fixture(scope="module")
def track_receptances():
    """CHN60 on 40/15 MN/m fasteners at 0.6 m, R = 300 m, mid-span (track_models.periodic, Eqs. 24-32)."""
    f = DEFAULT_FREQUENCIES
    return (
        periodic.receptance(f, 0.3, "vertical", radius=300.0),
        periodic.receptance(f, 0.3, "lateral", radius=300.0),
    )


def implied_contact(**overrides) -> ContactParams:
    """The contact of Eq. (15): (mu, T) from Q_N, C22 from Q_A at M_s = 8e10 Pa, r_i from Q_Y; a 70 kN
    wheel load on a 6 x 4 mm ellipse with d = 85 um (Hertz, tests.helpers.synthetic_run's closed form)."""
    r = math.sqrt(WEAR_COEFFICIENT / 4 * (2 / 3) * MU * MS_C22 * (1 - T) ** 2 / -PRINTED_K0QZQY)
    values = dict(
        normal_force=70e3,
        semi_axis_a=6e-3,
        semi_axis_b=4e-3,
        penetration=85e-6,
        creepage_ratio=T,
        friction=MU,
        c22=MS_C22 / 8.0e10,
        shear_modulus=8.0e10,
        rolling_radius=r,
    )
    values.update(overrides)
    return ContactParams(**values)


def test_general_form_against_eq15_at_the_papers_magnitudes(track_receptances):
    u_z, u_y = track_receptances
    contact = implied_contact()
    g15 = growth_numerical(70e3, 6e-3, 4e-3, u_z, u_y)
    simplified = growth_general(contact, u_z, u_y, simplified=True)
    full = growth_general(contact, u_z, u_y)
    scale = np.max(np.abs(g15))
    # The simplified general form (Eqs. 10, 12, 13) with the implied contact is Eq. (15) up to the 4 %
    # mismatch of K0 Q_Z Q_rz above: 5 % of the curve's largest magnitude.
    assert np.max(np.abs(simplified - g15)) / scale < 0.05
    # Keeping the "1 +" of Eq. (9) and the denominator of K3 (Eq. 6) changes G_c by up to half its
    # largest magnitude: the simplification of Eq. (10) is not small (next test).
    assert np.max(np.abs(full - g15)) / scale > 0.3


def test_eq10_term_is_order_one_not_1e4(track_receptances):
    u_z, u_y = track_receptances
    k = k_factors(implied_contact(), u_z, u_y)
    # Eq. (10) claims (3/2) G^{-3/2} d^{1/2} U_z ~ 1e4; with the Hertz stiffness 3N/(2d) = 1.2e9 N/m and
    # |U_z| = 0.6e-9..9.6e-9 m/N of CHN60 (mid-span) it is 0.76..12 over 10-1000 Hz
    assert 0.5 < np.min(k["vertical_term"]) and np.max(k["vertical_term"]) < 20.0


def test_wear_per_vehicle_magnitude_matches_the_paper(tmp_path):
    # Sec. 5 (Fig. 8a): 0.117 mm after 10,000 vehicles at R = 200 m and 0.00632 mm at R = 1000 m, i.e.
    # 11.7 and 0.63 nm per vehicle.  A 70 kN tread contact at 2e-3 lateral / -1e-3 longitudinal creepage
    # (tests.helpers.synthetic_run: P = 0.5 kW per wheel) wears 3.9 nm per vehicle with k = 2.103e-13 m^3/J:
    # inside the paper's range.  (k = 2.103e+13 as printed would give 1e26 times more.)
    path = synthetic_run(tmp_path / "run.h5", n_steps=20000, scenario=Scenario(name="magnitude"))
    depth = float(np.mean(wear(path, rail="inner").depth))
    assert 0.117e-3 / 10_000 > depth > 0.00632e-3 / 10_000
