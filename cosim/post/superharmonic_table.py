"""Superharmonic table (paper Sec. 4.2, Table 2) as CSV and Markdown, from the track helper's matching.

The paper's claim (Remark 4) is that wheels passing discrete supports excite the track at the
sleeper-passing frequency f_p = v / d_f and its harmonics, and that corrugation grows at the track
natural frequency nearest to one of them.  The harmonic matching (n = nearest integer to f_n / f_p,
n >= 1) is `track_models.superharmonic` (reused here, not duplicated); this module adds the
corrugation main frequency column (from G_c or the wear spectrum) and the output formats.

Table 2's columns: support spacing d_f [m], vehicle passing excitation f_p [Hz], "certain double
frequency" n f_p [Hz], track natural frequency [Hz], main frequency of corrugation [Hz].
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from track_models import superharmonic as _track_superharmonic

__all__ = ["SuperharmonicTable", "superharmonic", "PAPER_TABLE2", "check_paper_table2"]

#: The paper's Table 2 as printed, and its consistency check (track_models.superharmonic).
PAPER_TABLE2 = _track_superharmonic.PAPER_TABLE2
check_paper_table2 = _track_superharmonic.check_paper_table2

_COLUMNS = (
    "support_spacing_m",
    "passing_frequency_hz",
    "harmonic_order",
    "harmonic_frequency_hz",
    "natural_frequency_hz",
    "corrugation_frequency_hz",
    "mismatch_hz",
    "mismatch_percent",
)
_HEADERS = (
    "Support spacing [m]",
    "Vehicle passing excitation [Hz]",
    "Harmonic n",
    "n-th harmonic [Hz]",
    "Track natural frequency [Hz]",
    "Main frequency of corrugation [Hz]",
)


def _values(row) -> tuple:
    return (
        row.support_spacing,
        row.sleeper_passing_frequency,
        row.harmonic_order,
        row.harmonic_frequency,
        row.track_natural_frequency,
        row.corrugation_frequency,
        row.mismatch,
        row.mismatch_percent,
    )


@dataclass(frozen=True)
class SuperharmonicTable:
    """Table 2 rows (`track_models.superharmonic.Table2Row`) at one speed [m/s]."""

    speed: float
    rows: tuple

    def as_dicts(self) -> list[dict]:
        """Rows as dicts with unit-suffixed keys."""
        return [dict(zip(_COLUMNS, _values(r), strict=True)) for r in self.rows]

    def to_csv(self, path: str | Path | None = None) -> str:
        """CSV text (column names carry units); also written to `path` if given."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(_COLUMNS)
        for r in self.rows:
            writer.writerow([v if isinstance(v, int) else f"{v:.6g}" for v in _values(r)])
        text = buffer.getvalue()
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_markdown(self) -> str:
        """Markdown table with the paper's column headings (frequencies to 0.1 Hz)."""
        lines = ["| " + " | ".join(_HEADERS) + " |", "|" + "---|" * len(_HEADERS)]
        for r in self.rows:
            corr = "-" if math.isnan(r.corrugation_frequency) else f"{r.corrugation_frequency:.1f}"
            lines.append(
                f"| {r.support_spacing:.3g} | {r.sleeper_passing_frequency:.1f} | {r.harmonic_order} | "
                f"{r.harmonic_frequency:.1f} | {r.track_natural_frequency:.1f} | {corr} |"
            )
        lines.append("")
        lines.append(
            f"Speed {self.speed * 3.6:.1f} km/h; f_p = v / d_f; n = harmonic of f_p nearest to the "
            f"natural frequency (track_models.superharmonic)."
        )
        return "\n".join(lines)


def superharmonic(
    speed: float, sleeper_spacings, natural_frequencies, corrugation_frequencies=None
) -> SuperharmonicTable:
    """Table 2: passing frequency, nearest harmonic and its frequency per sleeper spacing.

    Parameters
    ----------
    speed : float  Running speed v [m/s], > 0.
    sleeper_spacings : sequence of float  Support spacings d_f [m], > 0.
    natural_frequencies : sequence of float  Track natural frequency per spacing [Hz], > 0.
    corrugation_frequencies : sequence of float, optional  Corrugation main frequency per spacing [Hz].

    Returns
    -------
    SuperharmonicTable

    Raises
    ------
    ValueError  Non-positive or non-finite input, or lengths that differ.
    """
    rows = _track_superharmonic.table(speed, sleeper_spacings, natural_frequencies, corrugation_frequencies)
    return SuperharmonicTable(speed=float(speed), rows=tuple(rows))
