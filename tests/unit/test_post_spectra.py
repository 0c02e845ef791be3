"""One-third-octave spectra (cosim.post.spectra): band layout, the sinusoid check, resolution errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.post.spectra import (
    NOMINAL_WAVELENGTHS_MM,
    band_centre_wavelengths,
    band_edges,
    band_level,
    band_of_wavelength,
    corrugation_grade,
    frequency_to_wavelength,
    level_to_rms,
    spectrum,
    wavelength_to_frequency,
)

DX = 1e-3  # [m] the paper's 1 mm wear grid (Sec. 3.2)
SPEED = 50.0 / 3.6  # [m/s] the paper's 50 km/h


def sinusoid_level(amplitude: float) -> float:
    """Band level of a sinusoid of amplitude A: 20 log10(A / (sqrt(2) * 1 um)) (rms = A/sqrt(2))."""
    return 20.0 * math.log10(amplitude / (math.sqrt(2.0) * 1e-6))


def test_band_centres_follow_the_data_file(shared_data):
    # shared/data/rail_roughness_spectra_cnossos.txt: nominal and exact lambda = 10^((33-i)/10) mm.
    rows = [
        line.split()
        for line in (shared_data / "rail_roughness_spectra_cnossos.txt").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    nominal = [float(r[0]) for r in rows]
    exact_mm = [float(r[1]) for r in rows]
    assert nominal == [float(v) for v in NOMINAL_WAVELENGTHS_MM]
    # the file lists 4 decimals: agreement to 5e-5 mm is the file's rounding
    np.testing.assert_allclose(band_centre_wavelengths() * 1e3, exact_mm, atol=5e-5)


def test_adjacent_bands_share_their_edges():
    centres = band_centre_wavelengths()
    short, long = band_edges(centres)
    # base-10 third octaves (IEC 61260): the short edge of band i is the long edge of band i+1
    np.testing.assert_allclose(short[:-1], long[1:], rtol=1e-12)


@pytest.mark.parametrize(
    "wavelength",
    [
        0.0315,
        0.063,
        0.100,
        0.160,  # centre wavelengths (nominal)
        0.045,
        0.071 * 1.004,
        0.138,
        0.207,  # between centres (Sec. 5's 138 and 207 mm among them)
        0.0200 * 10**0.025,
        0.250 * 10**-0.03,  # a quarter / 0.3 of a band off the centre
    ],
)
def test_sinusoid_gives_its_rms_in_the_band_containing_it(wavelength):
    # 20 m record (>= 80 periods of 250 mm) at 1 mm; amplitude 10 um, arbitrary phase, and a slope and
    # offset that the detrending must remove.
    x = np.arange(0.0, 20.0, DX)
    amplitude = 10e-6
    z = amplitude * np.sin(2 * np.pi * x / wavelength + 0.7) + 3e-5 * x - 2e-4
    level = band_level(x, z, wavelength)
    # 0.5 dB: the tolerance; the Hann window keeps the line's power within +-2 FFT bins, so a
    # line more than 2 bins inside its band is exact to far better than that
    assert level == pytest.approx(sinusoid_level(amplitude), abs=0.5)


def test_sinusoid_levels_in_other_bands_are_far_below():
    x = np.arange(0.0, 20.0, DX)
    z = 10e-6 * np.sin(2 * np.pi * x / 0.063)
    result = spectrum(x, z)
    own = result.level_at(0.063)
    others = result.level[result.band_index != band_of_wavelength(0.063)]
    # Hann sidelobes fall below -31 dB; two bands away the leakage is negligible
    assert own - np.max(others) > 20.0


def test_band_of_wavelength_edges_and_centres():
    centres = band_centre_wavelengths()
    for i, c in enumerate(centres):
        assert band_of_wavelength(c) == i
    # 69 mm (Eq. 36, R = 200 m) is in the 63 mm band (56.2..70.8 mm), 75 mm in the 80 mm band
    assert NOMINAL_WAVELENGTHS_MM[band_of_wavelength(0.069)] == 63
    assert NOMINAL_WAVELENGTHS_MM[band_of_wavelength(0.075)] == 80


def test_frequency_wavelength_conversion_eq36():
    # Eq. (36): lambda = v / f at 50 km/h: 202, 184, 168, 78 Hz -> 69, 75, 83, 178 mm (rounded to mm;
    # 13.889/202 = 68.76 mm etc.)
    wavelengths = frequency_to_wavelength(np.array([202.0, 184.0, 168.0, 78.0]), SPEED)
    assert list(np.round(wavelengths * 1e3).astype(int)) == [69, 75, 83, 178]
    assert wavelength_to_frequency(0.069, SPEED) == pytest.approx(201.3, abs=0.05)  # 13.889 / 0.069


def test_corrugation_grade_is_the_band_level_at_the_passing_frequency():
    x = np.arange(0.0, 20.0, DX)
    amplitude = 2e-6
    # Eq. (36), R = 300 m: 184 Hz <-> 75.5 mm, inside the 80 mm band (70.8..89.1 mm). (Sec. 5's 71 mm
    # would sit 0.1 % from that band's edge, where a line's power splits between two bands.)
    z = amplitude * np.sin(2 * np.pi * x / (SPEED / 184.0))
    assert corrugation_grade(x, z, 184.0, SPEED) == pytest.approx(sinusoid_level(amplitude), abs=0.5)


def test_level_to_rms_inverts_the_level():
    # L = 10 log10(r^2 / r0^2) with r0 = 1 um: -42 dB (Fig. 9, R = 200 m) is 7.94 nm
    assert level_to_rms(-42.0) == pytest.approx(1e-6 * 10 ** (-42 / 20), rel=1e-12)


# -- bad input ------------------------------------------------------------------------------------


def test_band_shorter_than_the_resolution_raises_naming_the_band():
    x = np.arange(0.0, 20.0, DX)
    z = np.sin(x)
    # 4 mm band: short edge 3.55 mm < 2 x Nyquist wavelength (4 mm at dx = 1 mm)
    with pytest.raises(ValueError, match="4 mm band.*outside the resolution"):
        spectrum(x, z, bands=[0.004])


def test_band_longer_than_a_third_of_the_record_raises_naming_the_band():
    x = np.arange(0.0, 1.0, DX)  # 1 m record: long edges must be <= 333 mm
    z = np.sin(x)
    with pytest.raises(ValueError, match="315 mm band.*outside the resolution"):
        spectrum(x, z, bands=[0.315])


def test_default_bands_are_the_resolved_ones():
    x = np.arange(0.0, 1.0, DX)
    result = spectrum(x, np.sin(2 * np.pi * x / 0.05))
    short, long = band_edges(result.centre_wavelength)
    assert np.all(short >= 4 * DX * (1 - 1e-12))  # 2 x Nyquist wavelength
    assert np.all(long <= 1.0 / 3 * (1 + 1e-12))  # record / 3
    assert result.nominal_wavelength_mm[0] == 250 and result.nominal_wavelength_mm[-1] == 5


def test_nan_in_profile_raises():
    x = np.arange(0.0, 2.0, DX)
    z = np.zeros_like(x)
    z[100] = np.nan
    with pytest.raises(ValueError, match=r"z must be finite.*z\[100\]"):
        spectrum(x, z)


def test_non_uniform_grid_raises():
    x = np.arange(0.0, 2.0, DX)
    x[50] += 3e-4
    with pytest.raises(ValueError, match="uniform"):
        spectrum(x, np.zeros_like(x))


def test_not_a_centre_wavelength_raises():
    x = np.arange(0.0, 20.0, DX)
    with pytest.raises(ValueError, match="not a one-third-octave centre"):
        spectrum(x, np.sin(x), bands=[0.045])


def test_wavelength_outside_all_bands_raises():
    with pytest.raises(ValueError, match="outside the one-third-octave bands"):
        band_of_wavelength(5.0)


def test_non_positive_speed_raises():
    with pytest.raises(ValueError, match=r"speed must be > 0 \[m/s\]"):
        frequency_to_wavelength(200.0, 0.0)
