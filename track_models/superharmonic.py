"""Superharmonic analysis of the sleeper-passing excitation: which multiple n * v/d_f meets which track
natural frequency (the paper's Sec. 4.2 and Table 2 logic).

A wheel rolling at speed v over fasteners at spacing d_f sees a periodic support stiffness, i.e. an
excitation at the sleeper-passing frequency f_p = v / d_f (paper Sec. 4.2, "f = v/d_f") and its
harmonics n f_p.  The paper argues that corrugation grows where a harmonic n f_p is close to a track
natural frequency f_n.  Here n is the harmonic order nearest to f_n / f_p (at least 1), the mismatch is
n f_p - f_n [Hz] and 100 (n f_p - f_n) / f_n [%].

``PAPER_TABLE2`` holds the paper's Table 2 (50 km/h) as printed; ``check_paper_table2()`` recomputes it
and lists what does not follow from v/d_f (the paper rounds f_p before multiplying, rounds 23.1 Hz up to
24 Hz for 0.6 m, and for 0.7 m picks 8 x 20 = 160 Hz although 9 x 20 = 180 Hz is nearer to 172 Hz).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import quantities as q

__all__ = [
    "sleeper_passing_frequency",
    "harmonics",
    "HarmonicMatch",
    "nearest_harmonic",
    "Table2Row",
    "table",
    "PaperTable2Row",
    "PAPER_TABLE2",
    "PAPER_TABLE2_SPEED",
    "check_paper_table2",
]

#: Speed of the paper's Table 2 and Sec. 4.2: 50 km/h [m/s].
PAPER_TABLE2_SPEED = 50.0 / 3.6


def sleeper_passing_frequency(speed, sleeper_spacing) -> float:
    """Sleeper-passing frequency f_p = v / d_f [Hz] (paper Sec. 4.2).

    speed : float  Vehicle speed v [m/s], > 0.
    sleeper_spacing : float  Fastener spacing d_f [m], > 0.
    """
    return q.positive("speed", speed, "m/s") / q.positive("sleeper_spacing", sleeper_spacing, "m")


def harmonics(speed, sleeper_spacing, f_max) -> np.ndarray:
    """Harmonics n f_p, n = 1, 2, ..., up to f_max [Hz].

    speed : float  [m/s].  sleeper_spacing : float  [m].  f_max : float  Highest frequency [Hz], > 0.
    """
    f_p = sleeper_passing_frequency(speed, sleeper_spacing)
    f_max = q.positive("f_max", f_max, "Hz")
    return f_p * np.arange(1, int(math.floor(f_max / f_p + 1e-12)) + 1)


@dataclass(frozen=True)
class HarmonicMatch:
    """The harmonic of the sleeper-passing frequency nearest to a natural frequency.

    Fields: the track natural frequency f_n [Hz]; the sleeper-passing frequency f_p = v/d_f [Hz]; the
    order n = round(f_n / f_p) >= 1; the harmonic frequency n f_p [Hz]; the mismatch n f_p - f_n [Hz]
    and mismatch_percent = 100 (n f_p - f_n) / f_n [%].
    """

    natural_frequency: float
    sleeper_passing_frequency: float
    order: int
    harmonic_frequency: float
    mismatch: float
    mismatch_percent: float


def nearest_harmonic(natural_frequency, speed, sleeper_spacing) -> HarmonicMatch:
    """Nearest harmonic n f_p to the natural frequency f_n (Table 2, 'certain double frequency').

    natural_frequency : float  f_n [Hz], > 0.   speed : float  v [m/s].   sleeper_spacing : float  d_f [m].
    """
    f_n = q.positive("natural_frequency", natural_frequency, "Hz")
    f_p = sleeper_passing_frequency(speed, sleeper_spacing)
    # Ties (f_n exactly half-way) go to the lower order so that the choice is deterministic.
    order = max(1, int(math.ceil(f_n / f_p - 0.5)))
    f_h = order * f_p
    return HarmonicMatch(f_n, f_p, order, f_h, f_h - f_n, 100.0 * (f_h - f_n) / f_n)


@dataclass(frozen=True)
class Table2Row:
    """One row with the columns of the paper's Table 2, computed.

    support_spacing : float  d_f [m].
    sleeper_passing_frequency : float  v/d_f [Hz] ('vehicle passing excitation').
    harmonic_order : int  n of the nearest harmonic.
    harmonic_frequency : float  n v/d_f [Hz] ('certain double frequency').
    track_natural_frequency : float  f_n [Hz].
    corrugation_frequency : float  Corrugation main frequency [Hz] (NaN if not given).
    mismatch : float  n f_p - f_n [Hz].
    mismatch_percent : float  100 (n f_p - f_n)/f_n [%].
    """

    support_spacing: float
    sleeper_passing_frequency: float
    harmonic_order: int
    harmonic_frequency: float
    track_natural_frequency: float
    corrugation_frequency: float
    mismatch: float
    mismatch_percent: float


def table(speed, sleeper_spacings, natural_frequencies, corrugation_frequencies=None) -> list[Table2Row]:
    """Rows of the paper's Table 2 for each sleeper spacing.

    Parameters
    ----------
    speed : float  Vehicle speed [m/s] (the paper's Table 2: 50 km/h = 13.89 m/s).
    sleeper_spacings : sequence of float  d_f per row [m].
    natural_frequencies : sequence of float  Track natural frequency per row [Hz].
    corrugation_frequencies : sequence of float or None  Corrugation main frequency per row [Hz].

    Returns
    -------
    list of Table2Row, one per spacing, in the given order.
    """
    spacings = list(np.atleast_1d(np.asarray(sleeper_spacings, dtype=float)))
    naturals = list(np.atleast_1d(np.asarray(natural_frequencies, dtype=float)))
    if len(spacings) != len(naturals):
        raise ValueError(
            f"sleeper_spacings ({len(spacings)}) and natural_frequencies ({len(naturals)}) "
            "must have the same length"
        )
    if corrugation_frequencies is None:
        corrugations = [math.nan] * len(spacings)
    else:
        corrugations = list(np.atleast_1d(np.asarray(corrugation_frequencies, dtype=float)))
        if len(corrugations) != len(spacings):
            raise ValueError(
                f"corrugation_frequencies ({len(corrugations)}) must have one value per sleeper "
                f"spacing ({len(spacings)})"
            )
        for value in corrugations:
            q.positive("corrugation_frequencies", value, "Hz")
    rows = []
    for d_f, f_n, f_c in zip(spacings, naturals, corrugations, strict=True):
        match = nearest_harmonic(f_n, speed, d_f)
        rows.append(
            Table2Row(
                float(d_f),
                match.sleeper_passing_frequency,
                match.order,
                match.harmonic_frequency,
                float(f_n),
                float(f_c),
                match.mismatch,
                match.mismatch_percent,
            )
        )
    return rows


@dataclass(frozen=True)
class PaperTable2Row:
    """The paper's Table 2 as printed (50 km/h).

    support_spacing [m], passing_frequency [Hz], double_frequency [Hz], natural_frequency [Hz],
    corrugation_frequency [Hz].
    """

    support_spacing: float
    passing_frequency: float
    double_frequency: float
    natural_frequency: float
    corrugation_frequency: float


#: Paper Table 2 ("Frequency domain characteristics of corrugation of different curves"), as printed.
PAPER_TABLE2 = (
    PaperTable2Row(0.5, 28.0, 196.0, 200.0, 208.0),
    PaperTable2Row(0.6, 24.0, 192.0, 190.0, 200.0),
    PaperTable2Row(0.7, 20.0, 160.0, 172.0, 172.0),
    PaperTable2Row(0.8, 17.0, 170.0, 168.0, 168.0),
)


def check_paper_table2(speed=PAPER_TABLE2_SPEED, rows=PAPER_TABLE2) -> list[str]:
    """Recompute the paper's Table 2 and describe each entry that does not follow from v/d_f.

    Checks per row: (1) the printed passing frequency is v/d_f rounded to the nearest Hz; (2) the printed
    'certain double frequency' is an integer multiple n of the printed (rounded) passing frequency;
    (3) that n is the harmonic nearest to the printed natural frequency.  Returns human-readable
    findings (empty list: consistent), with the exact values.
    """
    findings = []
    for row in rows:
        f_p = sleeper_passing_frequency(speed, row.support_spacing)
        if round(f_p) != row.passing_frequency:
            findings.append(
                f"d_f = {row.support_spacing} m: passing frequency printed {row.passing_frequency:g} Hz, "
                f"but v/d_f = {f_p:.2f} Hz rounds to {round(f_p)} Hz"
            )
        n_printed = row.double_frequency / row.passing_frequency
        if abs(n_printed - round(n_printed)) > 1e-9:
            findings.append(
                f"d_f = {row.support_spacing} m: double frequency {row.double_frequency:g} Hz is not an "
                f"integer multiple of the printed {row.passing_frequency:g} Hz"
            )
            continue
        n_printed = int(round(n_printed))
        n_near = nearest_harmonic(row.natural_frequency, speed, row.support_spacing).order
        n_near_printed = max(1, int(math.ceil(row.natural_frequency / row.passing_frequency - 0.5)))
        if n_printed not in (n_near, n_near_printed):
            findings.append(
                f"d_f = {row.support_spacing} m: printed {row.double_frequency:g} Hz = {n_printed} x "
                f"{row.passing_frequency:g} Hz, but the harmonic nearest to the natural frequency "
                f"{row.natural_frequency:g} Hz is {n_near_printed} x {row.passing_frequency:g} = "
                f"{n_near_printed * row.passing_frequency:g} Hz "
                f"({n_near} x {f_p:.2f} = {n_near * f_p:.1f} Hz with the exact v/d_f)"
            )
        if abs(n_printed * f_p - row.double_frequency) > 0.5:
            findings.append(
                f"d_f = {row.support_spacing} m: {n_printed} x v/d_f = {n_printed * f_p:.1f} Hz, "
                f"printed {row.double_frequency:g} Hz (the paper multiplies the rounded f_p)"
            )
    return findings
