"""Superharmonic table (paper Sec. 4.2, Table 2) as CSV and Markdown, from the track helper's matching.

The paper's claim (Remark 4) is that wheels passing discrete supports excite the track at the
sleeper-passing frequency f_p = v / d_f and its harmonics, and that corrugation grows at the track
natural frequency nearest to one of them.  The harmonic matching (n = nearest integer to f_n / f_p,
n >= 1) is `track_models.superharmonic` (reused here, not duplicated); this module adds the
corrugation main frequency column (from G_c or the wear spectrum) and the output formats.

Table 2's columns: support spacing d_f [m], vehicle passing excitation f_p [Hz], "certain double
frequency" n f_p [Hz], track natural frequency [Hz], main frequency of corrugation [Hz].

From the coupled modes (issue 12, "the superharmonic table uses these modes"):
`superharmonic_from_modes` matches the modes of one wheelset on the two rails
(`vehicle_models.coupled_modes`, rigid or flexible wheelset) to the harmonics of v / d_f with the same
rule. Which modes, the reading chosen: (1) every mode in which the wheelset holds at least
`min_wheelset_share` (default 0.1) of the kinetic energy -- the wheelset's own resonances on the track
and its elastic modes, the modes a wheel rolling over the fasteners can excite through the contact;
(2) the lowest mode of each rail family (dominant rail field of the kinetic energy: lateral, vertical,
rocking = torsion), i.e. the rail-on-fastener cut-on frequency where that family's band starts. The
other rail modes are the 22.5 m model rail's stand-ins for a continuous band (their spacing shrinks as
1/L, `vehicle_models.coupled_modes`), so matching each of them to a harmonic would be matching the
rail length, not the track; ``all_modes=True`` lists them anyway (role "rail").
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import quantities as q
from track_models import superharmonic as _track_superharmonic

__all__ = [
    "SuperharmonicTable",
    "superharmonic",
    "ModeHarmonicRow",
    "ModeSuperharmonicTable",
    "select_modes",
    "superharmonic_from_modes",
    "PAPER_TABLE2",
    "check_paper_table2",
]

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


# ----------------------------------------------------------------------------------------------------
# From the coupled wheelset-track modes
# ----------------------------------------------------------------------------------------------------
_RAIL_FIELDS = ("lateral", "vertical", "torsional")  # the kinetic-share fields of CoupledModeRow
_FAMILY = {"lateral": "lateral", "vertical": "vertical", "torsional": "rocking"}
_MODE_COLUMNS = (
    "wheelset_model",
    "frequency_hz",
    "type",
    "role",
    "kinetic_wheelset",
    "passing_frequency_hz",
    "harmonic_order",
    "harmonic_frequency_hz",
    "mismatch_hz",
    "mismatch_percent",
)


@dataclass(frozen=True)
class ModeHarmonicRow:
    """One coupled mode and the harmonic of v / d_f nearest to it.

    model : str  Wheelset model ("rigid", "flexible", or the caller's label). frequency : float  The
    mode's undamped frequency f_n [Hz]. type : str  Its class (`vehicle_models.coupled_modes`).
    role : str  Why it is listed: "wheelset" (kinetic share >= the threshold), "rail <family> cut-on"
    (lowest mode of a rail family), or "rail" (all_modes). kinetic_wheelset : float  Wheelset kinetic
    share [-]. passing_frequency : float  f_p = v / d_f [Hz]. order : int  n = nearest integer to
    f_n / f_p, >= 1. harmonic_frequency : float  n f_p [Hz]. mismatch : float  n f_p - f_n [Hz].
    mismatch_percent : float  100 (n f_p - f_n) / f_n [%].
    """

    model: str
    frequency: float
    type: str
    role: str
    kinetic_wheelset: float
    passing_frequency: float
    order: int
    harmonic_frequency: float
    mismatch: float
    mismatch_percent: float

    def values(self) -> tuple:
        """Field values in the order of the CSV columns."""
        return (self.model, self.frequency, self.type, self.role, self.kinetic_wheelset,
                self.passing_frequency, self.order, self.harmonic_frequency, self.mismatch,
                self.mismatch_percent)


def _family(row) -> str:
    """Dominant rail field of a coupled mode's kinetic energy, as family name (lateral/vertical/rocking)."""
    share = {f: sum(v for k, v in row.kinetic.items() if k.endswith(" " + f)) for f in _RAIL_FIELDS}
    return _FAMILY[max(share, key=share.get)]


def select_modes(rows, *, min_wheelset_share: float = 0.1, rail_cut_on: bool = True,
                 all_modes: bool = False) -> list[tuple]:
    """The (row, role) pairs of the table, ascending in frequency (module docstring for the choice).

    rows : sequence of `vehicle_models.coupled_modes.CoupledModeRow` (frequency [Hz], type, kinetic).
    min_wheelset_share : float  Wheelset kinetic share [-] in [0, 1] from which a mode is listed as
        "wheelset". rail_cut_on : bool  Add the lowest mode of each rail family below it.
    all_modes : bool  List every mode (rail modes as role "rail").
    """
    share = q.number("min_wheelset_share", min_wheelset_share, minimum=0.0, maximum=1.0)
    ordered = sorted(rows, key=lambda r: r.frequency)
    picked, seen = [], set()
    for row in ordered:
        if row.kinetic["wheelset"] >= share:
            picked.append((row, "wheelset"))
            continue
        family = _family(row)
        if rail_cut_on and family not in seen:
            seen.add(family)
            picked.append((row, f"rail {family} cut-on"))
        elif all_modes:
            picked.append((row, "rail"))
    return picked


@dataclass(frozen=True)
class ModeSuperharmonicTable:
    """The coupled modes matched to the harmonics of v / d_f (speed [m/s], sleeper_spacing [m])."""

    speed: float
    sleeper_spacing: float
    rows: tuple

    @property
    def passing_frequency(self) -> float:
        """f_p = v / d_f [Hz]."""
        return _track_superharmonic.sleeper_passing_frequency(self.speed, self.sleeper_spacing)

    def to_csv(self, path: str | Path | None = None) -> str:
        """CSV text (`_MODE_COLUMNS`, units in the names); also written to `path` if given."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(_MODE_COLUMNS)
        for r in self.rows:
            writer.writerow([v if isinstance(v, (int, str)) else f"{v:.6g}" for v in r.values()])
        text = buffer.getvalue()
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_markdown(self, measured=(), tolerance: float = 10.0) -> str:
        """Markdown table (frequencies to 0.01 Hz); a mode within `tolerance` [Hz] of a `measured`
        frequency [Hz] is flagged in the last column."""
        tol = q.nonnegative("tolerance", tolerance, "Hz")
        head = ("Wheelset", "f_n [Hz]", "Type", "Listed as", "T_ws", "n", "n v/d_f [Hz]",
                "n v/d_f - f_n [Hz]", "[%]", "near measured")
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in self.rows:
            near = ", ".join(f"{m:g} Hz" for m in measured if abs(r.frequency - m) <= tol)
            lines.append(
                f"| {r.model} | {r.frequency:.2f} | {r.type} | {r.role} | {r.kinetic_wheelset:.2f} | "
                f"{r.order} | {r.harmonic_frequency:.2f} | {r.mismatch:+.2f} | {r.mismatch_percent:+.1f} | "
                f"{near or '-'} |"
            )
        lines.append("")
        lines.append(
            f"Speed {self.speed * 3.6:.1f} km/h, d_f = {self.sleeper_spacing:g} m: f_p = v / d_f = "
            f"{self.passing_frequency:.2f} Hz; n = harmonic of f_p nearest to the mode (n >= 1). "
            "Listed: modes with a wheelset kinetic share T_ws >= the threshold and the lowest mode of "
            "each rail family (cut-on); cosim.post.superharmonic_table."
        )
        return "\n".join(lines)


def superharmonic_from_modes(models, speed: float, sleeper_spacing: float, *,
                             min_wheelset_share: float = 0.1, rail_cut_on: bool = True,
                             all_modes: bool = False) -> ModeSuperharmonicTable:
    """The coupled modes of `vehicle_models.coupled_modes` against the harmonics n v / d_f.

    Parameters
    ----------
    models : dict name -> rows, or a sequence of rows  `CoupledModeRow`s (per wheelset model).
    speed : float  Running speed v [m/s], > 0.   sleeper_spacing : float  d_f [m], > 0.
    min_wheelset_share, rail_cut_on, all_modes : the selection (`select_modes`, module docstring).

    Returns
    -------
    ModeSuperharmonicTable  Rows per model in the given order, ascending in frequency within a model.
    """
    f_p = _track_superharmonic.sleeper_passing_frequency(speed, sleeper_spacing)
    named = models if isinstance(models, dict) else {"": models}
    out = []
    for name, rows in named.items():
        for row, role in select_modes(rows, min_wheelset_share=min_wheelset_share,
                                      rail_cut_on=rail_cut_on, all_modes=all_modes):
            m = _track_superharmonic.nearest_harmonic(row.frequency, speed, sleeper_spacing)
            out.append(ModeHarmonicRow(str(name), float(row.frequency), row.type, role,
                                       float(row.kinetic["wheelset"]), f_p, m.order,
                                       m.harmonic_frequency, m.mismatch, m.mismatch_percent))
    return ModeSuperharmonicTable(float(speed), float(sleeper_spacing), tuple(out))
