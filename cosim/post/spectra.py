"""One-third-octave wavelength spectra of rail profiles (roughness, wear, corrugation) in dB re 1 um.

The band levels follow EN ISO 3095 / EN 15610 and the CNOSSOS-EU rail-roughness tables
(`shared/data/rail_roughness_spectra_cnossos.txt`):

    L_r = 10 log10(r_rms^2 / r0^2)   [dB re r0 = 1 um]

where r_rms is the root-mean-square of the profile band-passed to one one-third-octave wavelength
band. The band centres are exact base-10 third octaves, lambda_i = 10^((33 - i)/10) mm for
i = 0..34 (2000 mm down to 0.8 mm, the index rule of CNOSSOS's `getLWRoughness`), labelled with the
standard's nominal values (2000, 1600, 1250, ..., 1, 0.8 mm); the band edges are
lambda_i * 10^(+-1/20) (IEC 61260 base-10 bands), so adjacent bands share their edges.

Band-pass method (chosen so that a sinusoid of amplitude A anywhere inside a band gives exactly
20 log10(A / (sqrt(2) r0)) in that band, the check in `tests/unit/test_post_spectra.py`):
the profile is detrended (least-squares straight line removed: the mean wear and a slope of the
measuring base carry no corrugation), multiplied by a periodic Hann window, Fourier transformed, and
the one-sided power of the FFT bins whose wavenumber 1/lambda falls inside the band is summed
(Parseval), divided by the window's mean square so that the power of a stationary signal is
preserved. The Hann window is used instead of the rectangular one because a sinusoid with a
non-integer number of periods in the record leaks with sidelobes falling only as 1/k^2 in a
rectangular window (a line 3 bins from a band edge loses ~3 % of its power to the next band), but
within +-2 bins (99.9 % of its power) in a Hann window; the price is the window's main-lobe width of
4 bins, which only matters in bands narrower than a few bins (see the resolution rule below).

Resolution rule: a band can be evaluated only if its short edge is at least `RESOLUTION_FACTOR`
times the Nyquist wavelength 2 dx (i.e. >= 4 samples per wavelength) and its long edge is at most
a third of the record length (>= 3 wavelengths in the record). A band requested outside that range
raises ValueError naming the band; with no bands requested, the evaluable bands are returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import quantities as q

__all__ = [
    "REFERENCE_ROUGHNESS",
    "NOMINAL_WAVELENGTHS_MM",
    "BAND_INDICES",
    "ThirdOctaveSpectrum",
    "band_centre_wavelengths",
    "band_edges",
    "band_of_wavelength",
    "spectrum",
    "band_level",
    "corrugation_grade",
    "wavelength_to_frequency",
    "frequency_to_wavelength",
    "level_to_rms",
]

#: Reference roughness r0 of the dB scale [m] (EN ISO 3095: 1 um).
REFERENCE_ROUGHNESS = 1e-6

#: Band indices i of lambda_i = 10^((33 - i)/10) mm, as tabulated in the data file (2000 .. 0.8 mm).
BAND_INDICES = tuple(range(35))

#: Nominal (labelled) centre wavelengths [mm] of the bands i = 0..34 (ISO preferred numbers, R10).
NOMINAL_WAVELENGTHS_MM = (
    2000,
    1600,
    1250,
    1000,
    800,
    630,
    500,
    400,
    315,
    250,
    200,
    160,
    125,
    100,
    80,
    63,
    50,
    40,
    31.5,
    25,
    20,
    16,
    12.5,
    10,
    8,
    6.3,
    5,
    4,
    3.15,
    2.5,
    2,
    1.6,
    1.25,
    1,
    0.8,
)

#: Shortest band edge / Nyquist wavelength (2 dx) for a band to count as resolved: >= 4 samples a
#: wavelength, so that the Hann window's 4-bin main lobe sits well below the Nyquist bin.
RESOLUTION_FACTOR = 2.0
#: Minimum number of wavelengths of a band's long edge inside the record.
MIN_CYCLES = 3.0

_HALF_BAND = 10.0 ** (1.0 / 20.0)  # ratio of a band edge to its centre (base-10 third octave)


def band_centre_wavelengths() -> np.ndarray:
    """Exact centre wavelengths of the 35 bands, lambda_i = 10^((33 - i)/10) mm [m], longest first."""
    i = np.asarray(BAND_INDICES, dtype=float)
    return 10.0 ** ((33.0 - i) / 10.0) * 1e-3


def band_edges(centre_wavelength: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Short and long edge wavelengths [m] of bands with the given centres [m] (centre * 10^(-+1/20))."""
    c = np.asarray(centre_wavelength, dtype=float)
    return c / _HALF_BAND, c * _HALF_BAND


def band_of_wavelength(wavelength: float) -> int:
    """Index i (0..34) of the band containing `wavelength` [m].

    A wavelength exactly on an edge belongs to the band whose long edge it is (bands are half-open
    in wavenumber, [1/lambda_long, 1/lambda_short), the same rule as `spectrum`).
    """
    wavelength = q.positive("wavelength", float(wavelength), "m")
    # lambda_i = 10^((33 - i)/10) mm  ->  i = 33 - 10 log10(lambda / 1 mm); edges at half-integers.
    i = int(math.floor(33.0 - 10.0 * math.log10(wavelength / 1e-3) + 0.5))
    if not 0 <= i < len(BAND_INDICES):
        lo, hi = band_edges(band_centre_wavelengths()[[-1, 0]])
        raise ValueError(
            f"wavelength {wavelength!r} m is outside the one-third-octave bands "
            f"{lo[0] * 1e3:.3g}..{hi[1] * 1e3:.4g} mm"
        )
    return i


def _band_label(i: int) -> str:
    return f"{NOMINAL_WAVELENGTHS_MM[i]:g} mm band"


@dataclass(frozen=True)
class ThirdOctaveSpectrum:
    """One-third-octave band levels of a profile.

    Attributes
    ----------
    band_index : ndarray of int  Band index i of lambda_i = 10^((33 - i)/10) mm [-].
    nominal_wavelength_mm : ndarray  Nominal band label [mm].
    centre_wavelength : ndarray  Exact centre wavelength [m].
    level : ndarray  Band level L = 10 log10(r_rms^2 / r0^2) [dB re 1 um] (-inf for a zero band).
    rms : ndarray  Band-passed RMS r_rms [m].
    n_bins : ndarray of int  FFT bins inside each band [-] (few bins = coarse spectral resolution).
    record_length : float  Length of the analysed record [m].
    sample_spacing : float  Grid spacing dx [m].
    """

    band_index: np.ndarray
    nominal_wavelength_mm: np.ndarray
    centre_wavelength: np.ndarray
    level: np.ndarray
    rms: np.ndarray
    n_bins: np.ndarray
    record_length: float
    sample_spacing: float

    def frequencies(self, speed: float) -> np.ndarray:
        """Passing frequencies f = v / lambda of the band centres at `speed` [m/s] -> [Hz]."""
        return wavelength_to_frequency(self.centre_wavelength, speed)

    def level_at(self, wavelength: float) -> float:
        """Level [dB re 1 um] of the band containing `wavelength` [m]; ValueError if not evaluated."""
        i = band_of_wavelength(wavelength)
        hit = np.flatnonzero(self.band_index == i)
        if hit.size == 0:
            raise ValueError(
                f"the {_band_label(i)} (contains {wavelength * 1e3:.4g} mm) was not "
                f"evaluated in this spectrum"
            )
        return float(self.level[hit[0]])

    def peak(self) -> tuple[float, float]:
        """(centre wavelength [m], level [dB]) of the band with the highest level."""
        k = int(np.argmax(self.level))
        return float(self.centre_wavelength[k]), float(self.level[k])

    def as_rows(self, speed: float | None = None) -> list[dict]:
        """Rows for a CSV table; with `speed` [m/s] the passing frequency of each band centre [Hz]."""
        rows = []
        for k in range(self.band_index.size):
            row = {
                "band_index": int(self.band_index[k]),
                "nominal_wavelength_mm": float(self.nominal_wavelength_mm[k]),
                "centre_wavelength_m": float(self.centre_wavelength[k]),
                "level_db_re_1um": float(self.level[k]),
                "rms_m": float(self.rms[k]),
                "n_bins": int(self.n_bins[k]),
            }
            if speed is not None:
                row["frequency_hz"] = float(speed / self.centre_wavelength[k])
            rows.append(row)
        return rows


def _uniform_spacing(x: np.ndarray, name: str = "x") -> float:
    if x.ndim != 1 or x.size < 8:
        raise ValueError(f"{name} must be a 1-D array of at least 8 positions [m], got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(f"{name} must be finite [m]; {name}[{bad}] = {x[bad]!r}")
    steps = np.diff(x)
    dx = float(np.mean(steps))
    if dx <= 0 or np.max(np.abs(steps - dx)) > 1e-6 * abs(dx) + 1e-12:
        raise ValueError(
            f"{name} must be a uniform, increasing grid [m]; spacing varies from "
            f"{steps.min()!r} to {steps.max()!r} m"
        )
    return dx


def _resolved(lo: np.ndarray, hi: np.ndarray, dx: float, record_length: float) -> np.ndarray:
    return (lo >= RESOLUTION_FACTOR * 2.0 * dx * (1 - 1e-12)) & (
        hi <= record_length / MIN_CYCLES * (1 + 1e-12)
    )


def _select_bands(bands, dx: float, record_length: float) -> np.ndarray:
    centres = band_centre_wavelengths()
    lo, hi = band_edges(centres)
    ok = _resolved(lo, hi, dx, record_length)
    if bands is None:
        chosen = np.flatnonzero(ok)
        if chosen.size == 0:
            raise ValueError(
                f"no one-third-octave band is resolved by a record of {record_length!r} m "
                f"sampled every {dx!r} m"
            )
        return chosen
    chosen = []
    for wavelength in np.atleast_1d(np.asarray(bands, dtype=float)):
        i = band_of_wavelength(float(wavelength))
        if abs(centres[i] / wavelength - 1.0) > 0.03:
            raise ValueError(
                f"band {wavelength!r} m is not a one-third-octave centre wavelength "
                f"(nearest: {_band_label(i)}, {centres[i]!r} m)"
            )
        if not ok[i]:
            raise ValueError(
                f"the {_band_label(i)} ({lo[i] * 1e3:.4g}..{hi[i] * 1e3:.4g} mm) is outside the "
                f"resolution of the data: needs a short edge >= {RESOLUTION_FACTOR * 2 * dx * 1e3:.4g} mm "
                f"({RESOLUTION_FACTOR:g} x the Nyquist wavelength 2 dx, dx = {dx * 1e3:.4g} mm) and a "
                f"long edge <= record length / {MIN_CYCLES:g} = {record_length / MIN_CYCLES * 1e3:.4g} mm"
            )
        chosen.append(i)
    return np.asarray(chosen, dtype=int)


def spectrum(x: np.ndarray, z: np.ndarray, bands=None, window: str = "hann") -> ThirdOctaveSpectrum:
    """One-third-octave band levels of a profile z(x) on a uniform grid.

    Parameters
    ----------
    x : ndarray  Positions along the rail [m], uniform and increasing.
    z : ndarray  Profile (roughness, wear depth, rail irregularity) at `x` [m].
    bands : iterable of float, optional  Centre wavelengths of the bands to evaluate [m] (exact or
        nominal, e.g. 0.063 for the 63 mm band). Default: every band the data resolves.
    window : str  "hann" (default, see module docstring) or "rectangular".

    Returns
    -------
    ThirdOctaveSpectrum  Band levels [dB re 1 um] and RMS [m], longest wavelength first.

    Raises
    ------
    ValueError  Non-uniform grid, NaN/inf in z, unknown window, or a requested band outside the
        data's resolution (the message names the band and the limits).
    """
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    dx = _uniform_spacing(x)
    if z.shape != x.shape:
        raise ValueError(f"z must have the shape of x {x.shape}, got {z.shape}")
    if not np.all(np.isfinite(z)):
        bad = int(np.flatnonzero(~np.isfinite(z))[0])
        raise ValueError(f"z must be finite [m]; z[{bad}] = {z[bad]!r} at x = {x[bad]!r} m")
    q.choice("window", window, ("hann", "rectangular"))
    n = z.size
    record_length = n * dx
    chosen = _select_bands(bands, dx, record_length)

    # Least-squares line removed (mean wear and measuring-base slope); centred abscissa for accuracy.
    u = (np.arange(n) - 0.5 * (n - 1)) / n
    zd = z - z.mean() - u * (np.dot(u, z) / np.dot(u, u))
    if window == "hann":
        w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)  # periodic Hann
    else:
        w = np.ones(n)
    spec = np.fft.rfft(zd * w)
    # One-sided power per bin such that sum(power) = mean(zd^2) for the unwindowed record (Parseval);
    # dividing by mean(w^2) restores the power of a stationary signal under the window.
    power = 2.0 * np.abs(spec) ** 2 / n**2
    power[0] *= 0.5
    if n % 2 == 0:
        power[-1] *= 0.5
    power /= np.mean(w**2)
    wavenumber = np.arange(power.size) / record_length  # [1/m]

    centres = band_centre_wavelengths()[chosen]
    lo, hi = band_edges(centres)
    # Band in wavenumber: [1/lambda_long, 1/lambda_short) (same half-open rule as band_of_wavelength).
    start = np.searchsorted(wavenumber, 1.0 / hi, side="left")
    stop = np.searchsorted(wavenumber, 1.0 / lo, side="left")
    cumulative = np.concatenate(([0.0], np.cumsum(power)))
    mean_square = cumulative[stop] - cumulative[start]
    mean_square = np.maximum(mean_square, 0.0)  # cumulative-sum round-off cannot make power negative
    rms = np.sqrt(mean_square)
    with np.errstate(divide="ignore"):
        level = 10.0 * np.log10(mean_square / REFERENCE_ROUGHNESS**2)
    return ThirdOctaveSpectrum(
        band_index=chosen,
        nominal_wavelength_mm=np.asarray(NOMINAL_WAVELENGTHS_MM, dtype=float)[chosen],
        centre_wavelength=centres,
        level=level,
        rms=rms,
        n_bins=(stop - start).astype(int),
        record_length=record_length,
        sample_spacing=dx,
    )


def band_level(x: np.ndarray, z: np.ndarray, wavelength: float, window: str = "hann") -> float:
    """Level [dB re 1 um] of the one-third-octave band containing `wavelength` [m] of profile z(x) [m]."""
    i = band_of_wavelength(wavelength)
    result = spectrum(x, z, bands=[band_centre_wavelengths()[i]], window=window)
    return float(result.level[0])


def corrugation_grade(
    x: np.ndarray, z: np.ndarray, frequency: float, speed: float, window: str = "hann"
) -> float:
    """Corrugation grade CG [dB re 1 um]: band level at the passing frequency `frequency` [Hz].

    The paper (Sec. 5, Fig. 9) tracks the level of the one-third-octave band containing the primary
    passing frequency, lambda = v / f (Eq. 36), versus the cumulative number of vehicles.

    Parameters
    ----------
    x : ndarray  Positions [m] (uniform grid).
    z : ndarray  Profile [m].
    frequency : float  Passing frequency [Hz].
    speed : float  Running speed [m/s].
    """
    return band_level(x, z, frequency_to_wavelength(frequency, speed), window=window)


def _speed_over(values, speed: float, name: str, unit: str):
    """speed / values for positive scalar or array values: Eq. (36) in either direction."""
    speed = q.positive("speed", float(speed), "m/s")
    out = speed / q.array(name, values, unit, minimum=0.0, strict_minimum=True)
    return float(out) if out.ndim == 0 else out


def wavelength_to_frequency(wavelength, speed: float):
    """Passing frequency f = v / lambda [Hz] of wavelength(s) [m] at `speed` [m/s] (Eq. 36)."""
    return _speed_over(wavelength, speed, "wavelength", "m")


def frequency_to_wavelength(frequency, speed: float):
    """Wavelength lambda = v / f [m] of passing frequency(ies) [Hz] at `speed` [m/s] (Eq. 36)."""
    return _speed_over(frequency, speed, "frequency", "Hz")


def level_to_rms(level_db):
    """Band RMS [m] of level(s) [dB re 1 um]: r_rms = r0 10^(L/20)."""
    return REFERENCE_ROUGHNESS * 10.0 ** (np.asarray(level_db, dtype=float) / 20.0)
