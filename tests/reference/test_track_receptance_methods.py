"""Reference tests: the three rail receptance methods (periodic Floquet closed form, finite-element rail,
continuous Winkler closed form) agree where physics says they must, differ where it says they must
(pinned-pinned resonance), and the paper's 1/R terms are as small as their size estimate says."""

from __future__ import annotations

import math

import numpy as np
import pytest

from track_models import periodic, studies
from track_models.sections import CHN60

EI_V = CHN60.E * CHN60.I_vertical
M = CHN60.mass_per_length
D_F = 0.6
# Pinned-pinned frequency of an Euler beam on supports at d_f (Mead 1970; Thompson 2009 Ch. 3):
# (pi/d_f)^2 sqrt(EI/m)/(2 pi) = 1442.1 Hz for CHN60 at 0.6 m.
F_PP = (math.pi / D_F) ** 2 * math.sqrt(EI_V / M) / (2 * math.pi)


@pytest.fixture(scope="module")
def comparison():
    # CHN60, d_f = 0.6 m, k_z = 40 MN/m, light damping c_z = 5 kN s/m (damping ratio ~0.066), FE rail of
    # 200 bays (120 m) with hinged ends; about 4 s.
    return studies.compare_receptance_methods(band_step=1.0, high_step=2.0)


def test_fe_rail_was_included(comparison):
    assert "FE mid-span" in comparison.curves_low


@pytest.mark.parametrize(
    "name", ["periodic mid-span", "periodic above sleeper", "FE mid-span", "FE above sleeper"]
)
def test_peak_frequency_agrees_with_continuous_model(comparison, name):
    # Acceptance criterion of issue #3: peak frequencies within 5 % between 50 and 400 Hz.  The physics
    # expects agreement to ~0.1 %: the rail-on-pad band edge of the discrete rail is 0.09 % below
    # sqrt(k/(m d_f))/(2 pi) (measured: all peaks at 166 Hz on a 1 Hz grid).
    assert comparison.peak_frequency[name] == pytest.approx(comparison.peak_frequency["continuous"], rel=0.05)


@pytest.mark.parametrize(
    "name", ["periodic mid-span", "periodic above sleeper", "FE mid-span", "FE above sleeper"]
)
def test_magnitude_agrees_with_continuous_model_50_to_400_hz(comparison, name):
    # Acceptance criterion of issue #3: |U| within 15 % of the continuous model (s = k_z/d_f) between 50
    # and 400 Hz, where the bending wavelength (>= 2.7 m) is long against d_f.  Measured: <= 1.1 %.
    assert comparison.max_magnitude_difference[name] < 0.15


@pytest.mark.parametrize("name", ["FE mid-span", "FE above sleeper"])
def test_fe_rail_matches_periodic_model_at_the_same_point(comparison, name):
    # Same physics (Euler rail on point spring-dampers), so only the FE mesh and the finite 120 m
    # length with hinged ends differ: end reflections of the lightly damped propagating wave are
    # ~1 % at 400 Hz (measured 0.05 % mid-span, 0.8 % above a sleeper); bound 2 %.
    assert comparison.max_difference_to_periodic[name] < 0.02


def test_fe_matches_periodic_to_1e_5_below_the_band_edge():
    # Below the 166.7 Hz band edge every wave is evanescent, the ends are invisible and the FE mesh
    # (6 Hermite elements per bay) is converged: the two models must coincide (measured 3e-6).
    from track_models.discrete import DiscreteTrack

    track = DiscreteTrack(n_bays=60, cz=5e3, max_frequency=500.0)
    f = np.array([20.0, 80.0, 140.0])
    for x_fe, x_p in ((track.midspan_position(), D_F / 2), (track.sleeper_position(), 0.0)):
        fe = track.receptance(f, x_fe)
        per = periodic.receptance(f, x_p, cz=5e3)
        assert np.max(np.abs(fe - per) / np.abs(per)) < 1e-5


def test_pinned_pinned_resonance_at_midspan_only_in_discrete_models(comparison):
    # The discretely supported rail has a mid-span peak at f_pp = 1442.1 Hz (2 Hz grid -> 0.2 %
    # tolerance); the continuous model has none (its |U| decreases monotonically, so the band maximum
    # is at the band start), and the peak exceeds the continuous |U| several times (measured 12x at
    # 1442 Hz for the undamped rail steel on this grid; bound 3x).
    for name in ("periodic mid-span", "FE mid-span"):
        f_peak, interior = comparison.pinned_pinned_peak[name]
        assert interior
        assert f_peak == pytest.approx(F_PP, rel=0.002)
    assert comparison.pinned_pinned_peak["continuous"][1] is False
    i = int(np.argmin(np.abs(comparison.freqs_high - F_PP)))
    ratio = abs(comparison.curves_high["periodic mid-span"][i]) / abs(comparison.curves_high["continuous"][i])
    assert ratio > 3.0
    # Above a sleeper the fastener is a node of the pinned-pinned mode: no peak there.
    assert comparison.pinned_pinned_peak["periodic above sleeper"][1] is False
    assert comparison.pinned_pinned_band_edge == pytest.approx(F_PP, rel=1e-8)


def test_curvature_terms_are_negligible():
    # Size estimate of the paper's 1/R terms (Eqs. 16, 21, 29) against the bending stiffness at the
    # wavenumber s of the response: (1/(R s))^2 with s >= 1 rad/m at 200 Hz gives <= 2.5e-5 at R = 200 m
    # for the lateral E I_l/R^2 term, and far less for the vertical (GJ/(EI R^2 s^2), 1/(R^3 s)).
    # Measured: |dU/U| = 5.3e-7 lateral, 3.9e-8 vertical at R = 200 m; rail-on-pad band edge < 1e-9.
    study = studies.curvature_study(radii=(200.0, 300.0, math.inf))
    for direction in ("vertical", "lateral"):
        row = study.row(200.0, direction)
        assert row.complex_change < 2.5e-5
        assert abs(row.rail_on_pad_change) < 1e-6
        # monotone in curvature: the effect at R = 300 m is smaller than at R = 200 m
        assert study.row(300.0, direction).complex_change < row.complex_change


@pytest.mark.slow
def test_curvature_terms_are_negligible_in_the_fe_rail_too():
    # The FE rail uses the Vlasov curved-beam energy (vertical bending coupled to torsion by 1/R) rather
    # than Eq. (21); the size estimate is the same ((1/(R s))^2 <= 2.5e-5 at R = 200 m): its receptance
    # at 200 Hz and its lowest natural frequencies change by < 2.5e-5 (measured 6.6e-7 and 7e-9).
    study = studies.curvature_study(radii=(200.0, math.inf), include_fe=True)
    assert not study.notes, study.notes
    for direction in ("vertical", "lateral"):
        row, straight = study.row(200.0, direction), study.row(math.inf, direction)
        assert abs(row.fe_magnitude_change) < 2.5e-5
        assert row.fe_lowest_frequency == pytest.approx(straight.fe_lowest_frequency, rel=2.5e-5)
        # and the FE rail's lowest mode sits on the periodic model's band edge (finite 60 m track: the
        # first mode is kappa = pi/L above it, a relative shift ~ EI (pi/L)^4 / (k/d_f) ~ 1e-5)
        assert row.fe_lowest_frequency == pytest.approx(row.rail_on_pad_frequency, rel=1e-4)
