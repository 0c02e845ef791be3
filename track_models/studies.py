"""Comparison studies of the track models: three receptance methods, the effect of curvature, and the
paper's Table 2 (track natural frequency vs sleeper spacing) with one fitted fastener stiffness.

Each study is a function returning a frozen result object (numbers, no printing) and, given
``plot_path``, writing a figure.  The numbers quoted in docstrings were produced by these functions on
CHN60 (``track_models.sections``) and are what the tests in tests/reference and tests/regression hold.

* ``compare_receptance_methods``: periodic closed form (``track_models.periodic``) at mid-span and above a
  sleeper, the finite-element rail (``track_models.discrete.DiscreteTrack``) at the same points, and the
  continuous-foundation closed form (``track_models.analytic``, s = k_z/d_f, c = c_z/d_f).  Between 50
  and 400 Hz they must agree: the bending wavelength there (>= 2.7 m at 400 Hz) is long against d_f, so
  the rail averages the discrete supports.  Above ~1 kHz they must not: at the pinned-pinned frequency
  (pi/d_f)**2 sqrt(EI/m)/(2 pi) = 1442 Hz for CHN60 at 0.6 m the bending half-wavelength equals d_f, the
  fasteners sit at the nodes and the mid-span receptance peaks, which no continuous model can show.
  Measured (CHN60, k_z = 40 MN/m, c_z = 5 kN s/m, FE 200 bays): all peaks at 166 Hz; |U| within 1.1 %
  of the continuous model from 50 to 400 Hz; FE vs periodic 0.05 % (mid-span), 0.8 % (above a sleeper,
  end reflections); mid-span peak at 1442 Hz in both discrete models, none in the continuous one.
* ``curvature_study``: the 1/R terms of Eqs. (16), (21), (29) for R = 200 ... 1000 m and straight.
  Measured: |dU/U| at 200 Hz <= 5.3e-7 (lateral, R = 200 m), band edges move < 1e-9.
* ``table2_check``: fit k_z once so that the 0.6 m track's rail-on-pad natural frequency is 190 Hz
  (Table 2), then predict the 0.5, 0.7 and 0.8 m rows.  Measured: k_z = 52.0 MN/m; 208.2, 175.8,
  164.3 Hz against 200, 172, 168 Hz.
* ``plot_radius_receptance``: the analogue of the paper's Fig. 5 (|U| and phase for the radii).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import quantities as q
from track_models import analytic, periodic, superharmonic
from track_models.discrete import DiscreteTrack
from track_models.params import DEFAULT_TRACK, TrackParams
from track_models.plots import save_figure
from track_models.sections import CHN60

__all__ = [
    "MethodComparison",
    "compare_receptance_methods",
    "CurvatureRow",
    "CurvatureStudy",
    "curvature_study",
    "Table2Prediction",
    "Table2Check",
    "fit_kz_to_natural_frequency",
    "table2_check",
    "plot_radius_receptance",
    "LIGHT_DAMPING_CZ",
    "LIGHT_DAMPING_TRACK",
    "PAPER_RADII",
    "PAPER_TABLE2_RADIUS",
]

logger = logging.getLogger(__name__)

#: Light fastener damping for the method comparison [N s/m]: damping ratio ~0.066 of the rail-on-pad
#: resonance (c/d_f / (2 sqrt(k/d_f m)) for CHN60, k = 40 MN/m, d_f = 0.6 m), so that the peak is sharp
#: enough to compare frequencies; 50 kN s/m (the metro value in shared/data) gives ~0.66, no clear peak.
LIGHT_DAMPING_CZ = 5e3
#: The default support with that light damping (the method comparison's default track).
LIGHT_DAMPING_TRACK = dataclasses.replace(DEFAULT_TRACK, cz=LIGHT_DAMPING_CZ)

#: The radii of the paper's Fig. 5 / Sec. 4.2 and straight track [m].
PAPER_RADII = (200.0, 300.0, 400.0, 1000.0, math.inf)

#: Radius assumed for the paper's Table 2 [m]: its 0.6 m row (190 Hz) is the R = 300 m track of Sec. 4.2
#: ("the 4th-order bending torsional vibration of 190 Hz in the curved track with a radius of 300 m").
PAPER_TABLE2_RADIUS = 300.0


def _section(section):
    return CHN60 if section is None else section


def _band_peak(freqs: np.ndarray, values: np.ndarray, band: tuple[float, float]) -> tuple[float, bool]:
    """Frequency of max |values| in the band and whether it is an interior maximum (a real peak)."""
    sel = (freqs >= band[0]) & (freqs <= band[1])
    f, v = freqs[sel], np.abs(values[sel])
    i = int(np.argmax(v))
    return float(f[i]), 0 < i < f.size - 1


# --------------------------------------------------------------------------------------------------
# a. three receptance methods
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MethodComparison:
    """Receptances of the three methods and their agreement.

    freqs_low, freqs_high : arrays  Frequencies of the comparison band and the pinned-pinned band [Hz].
    curves_low, curves_high : dict  Name -> complex receptance [m/N] on those grids.
    peak_frequency : dict  Name -> frequency of max |U| in the comparison band [Hz].
    max_magnitude_difference : dict  Name -> max over the band of | |U| / |U_continuous| - 1 | [-].
    max_difference_to_periodic : dict  FE curve name -> max | |U_FE| / |U_periodic| - 1 | at the same point.
    pinned_pinned_peak : dict  Name -> (frequency of max |U| in the high band [Hz], is interior peak).
    pinned_pinned_frequency : float  Euler closed form (pi/d_f)**2 sqrt(EI/m)/(2 pi) [Hz].
    pinned_pinned_band_edge : float  kappa = pi band edge of the periodic model [Hz].
    """

    freqs_low: np.ndarray
    freqs_high: np.ndarray
    curves_low: dict
    curves_high: dict
    peak_frequency: dict
    max_magnitude_difference: dict
    max_difference_to_periodic: dict
    pinned_pinned_peak: dict
    pinned_pinned_frequency: float
    pinned_pinned_band_edge: float


def compare_receptance_methods(
    section=None, track: TrackParams = LIGHT_DAMPING_TRACK, n_bays=200, band=(50.0, 400.0), band_step=0.5,
    high_band=(1000.0, 1800.0), high_step=2.0, include_fe=True, plot_path=None,
) -> MethodComparison:
    """Vertical point receptance by the periodic, finite-element and continuous methods.

    Parameters
    ----------
    section : RailSection or None  Rail (None: CHN60).
    track : TrackParams  Support: d_f [m], k_z [N/m], c_z [N s/m] (default ``LIGHT_DAMPING_TRACK``, the
        default support with light damping, see ``LIGHT_DAMPING_CZ``).
    n_bays : int  Bays of the finite-element rail; 200 (120 m) keeps end reflections below ~1 % at
        400 Hz with light damping (100 bays: up to 10 % above a sleeper).
    band, band_step : (float, float), float  Comparison band and grid step [Hz].
    high_band, high_step : (float, float), float  Band around the pinned-pinned resonance and step [Hz].
    include_fe : bool  Also compute the finite-element receptances (about 3 s).
    plot_path : str or Path or None  Write |U| and phase of all curves there.
    """
    section = _section(section)
    d, kz, cz = float(track.sleeper_spacing), track.kz, track.cz
    EI = section.E * section.I_vertical
    m = section.mass_per_length
    f_low = np.arange(band[0], band[1] + band_step / 2, band_step)
    f_high = np.arange(high_band[0], high_band[1] + high_step / 2, high_step)
    positions = {"mid-span": d / 2.0, "above sleeper": 0.0}
    low, high = {}, {}
    for label, x in positions.items():
        low[f"periodic {label}"] = periodic.receptance(f_low, x, "vertical", section, d, kz, cz)
        high[f"periodic {label}"] = periodic.receptance(f_high, x, "vertical", section, d, kz, cz)
    # Eq. check: the continuous equivalent of the discrete pads is s = k/d_f, c = c/d_f.
    low["continuous"] = analytic.continuous_receptance(f_low, EI, m, kz / d, c=cz / d)
    high["continuous"] = analytic.continuous_receptance(f_high, EI, m, kz / d, c=cz / d)
    if include_fe:
        rail = DiscreteTrack.from_track(
            track, section=section, n_bays=n_bays, max_frequency=float(high_band[1])
        )
        fe_positions = {"mid-span": rail.midspan_position(), "above sleeper": rail.sleeper_position()}
        for label, x in fe_positions.items():
            low[f"FE {label}"] = rail.receptance(f_low, x, "vertical")
            high[f"FE {label}"] = rail.receptance(f_high, x, "vertical")
    ref = np.abs(low["continuous"])
    peaks = {name: _band_peak(f_low, u, band)[0] for name, u in low.items()}
    max_diff = {name: float(np.max(np.abs(np.abs(u) / ref - 1.0))) for name, u in low.items()}
    to_periodic = {}
    for label in positions:
        if f"FE {label}" in low:
            to_periodic[f"FE {label}"] = float(
                np.max(np.abs(np.abs(low[f"FE {label}"]) / np.abs(low[f"periodic {label}"]) - 1.0))
            )
    pp_peaks = {name: _band_peak(f_high, u, high_band) for name, u in high.items()}
    pp_closed = (math.pi / d) ** 2 * math.sqrt(EI / m) / (2.0 * math.pi)
    pp_edge = periodic.pinned_pinned_frequency("vertical", section, d, kz)
    result = MethodComparison(
        f_low, f_high, low, high, peaks, max_diff, to_periodic, pp_peaks, pp_closed, pp_edge
    )
    if plot_path is not None:
        _plot_curves(
            {**{k: (f_low, v) for k, v in low.items()}},
            {**{k: (f_high, v) for k, v in high.items()}},
            plot_path,
            title=f"{section.name}, d_f = {d} m, k_z = {kz / 1e6:g} MN/m, c_z = {cz / 1e3:g} kN s/m",
        )
    return result


# --------------------------------------------------------------------------------------------------
# b. curvature
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CurvatureRow:
    """Effect of one radius in one direction, relative to straight track.

    radius : float  R [m] (inf: straight).
    direction : str  "vertical" or "lateral".
    rail_on_pad_frequency : float  kappa = 0 band edge of the periodic rail [Hz].
    rail_on_pad_change : float  Relative change of it against straight [-].
    pinned_pinned_frequency : float  kappa = pi band edge [Hz].
    receptance_at_probe : complex  Mid-span receptance at the probe frequency [m/N].
    magnitude_change : float  |U_R| / |U_straight| - 1 at the probe frequency [-].
    complex_change : float  |U_R - U_straight| / |U_straight| at the probe frequency [-].
    complex_change_eq17 : float  The same with the alternative 1/R**2 reading of the odd term [-].
    fe_magnitude_change : float  |U_R| / |U_straight| - 1 of the FE rail (Vlasov curved beam) [-], NaN if
        not computed.
    fe_lowest_frequency : float  Lowest FE natural frequency of this direction's block [Hz], NaN if not
        computed.
    """

    radius: float
    direction: str
    rail_on_pad_frequency: float
    rail_on_pad_change: float
    pinned_pinned_frequency: float
    receptance_at_probe: complex
    magnitude_change: float
    complex_change: float
    complex_change_eq17: float
    fe_magnitude_change: float = math.nan
    fe_lowest_frequency: float = math.nan


@dataclass(frozen=True)
class CurvatureStudy:
    """Rows per (radius, direction), the probe frequency [Hz] and notes on skipped parts."""

    rows: tuple
    probe_frequency: float
    notes: tuple = field(default_factory=tuple)

    def row(self, radius: float, direction: str) -> CurvatureRow:
        """The row of one radius [m] and direction."""
        for r in self.rows:
            if r.radius == radius and r.direction == direction:
                return r
        raise ValueError(f"no row for radius={radius!r}, direction={direction!r}")


def curvature_study(
    radii=PAPER_RADII, section=None, track: TrackParams = DEFAULT_TRACK, probe_frequency=200.0,
    include_fe=False, fe_n_bays=100, plot_path=None,
) -> CurvatureStudy:
    """How much do the paper's 1/R terms change the rail's resonances and receptance?

    Periodic model with Eq. (29) as printed (and the 1/R**2 alternative of the odd term), and
    optionally the FE rail (``DiscreteTrack``, whose curved-beam energy couples u_z and torsion by 1/R,
    Vlasov): its receptance at the probe frequency and its lowest natural frequency per block.
    Result on CHN60, d_f = 0.6 m: every change is below 1e-6 (the rail-on-pad band edge moves by
    < 1e-9), far below the paper's Fig. 5 / Sec. 4.2 differences (196, 190, 148, 82 Hz for R = 200,
    300, 400, 1000 m), which therefore cannot come from these terms.

    Parameters: ``radii`` [m]; ``section`` (None: CHN60); ``track`` the support (its radius is replaced by
    each of ``radii``); ``probe_frequency`` [Hz] where |U| is compared; ``include_fe`` adds the FE rail
    (n_bays = ``fe_n_bays``); ``plot_path`` writes the Fig. 5 analogue.
    """
    section = _section(section)
    d = float(track.sleeper_spacing)
    kz, cz, ky, cy = track.kz, track.cz, track.ky, track.cy
    x_mid = d / 2.0
    notes = []
    fe_tracks = {}
    if include_fe:
        for R in {*radii, math.inf}:
            fe_tracks[R] = DiscreteTrack.from_track(
                dataclasses.replace(track, radius=R), section=section, n_bays=fe_n_bays,
                max_frequency=max(2.0 * probe_frequency, 500.0),
            )
    rows = []
    damping = dict(cz=cz, cy=cy, loss_factor=track.loss_factor)
    for direction in periodic.DIRECTIONS:
        common = dict(direction=direction, section=section, sleeper_spacing=d, kz=kz, ky=ky)
        straight_f0 = periodic.rail_on_pad_frequency(**common)
        straight_u = periodic.receptance(probe_frequency, x_mid, **damping, **common)
        fe_straight = None
        if include_fe:
            straight_track = fe_tracks[math.inf]
            fe_straight = straight_track.receptance(
                [probe_frequency], straight_track.midspan_position(), direction
            )[0]
        for R in radii:
            f0 = periodic.rail_on_pad_frequency(radius=R, **common)
            f_pp = periodic.pinned_pinned_frequency(radius=R, **common)
            u = periodic.receptance(probe_frequency, x_mid, radius=R, **damping, **common)
            u17 = periodic.receptance(probe_frequency, x_mid, radius=R, odd_term="eq17", **damping, **common)
            fe_change, fe_lowest = math.nan, math.nan
            if include_fe:
                track = fe_tracks[R]
                u_fe = track.receptance([probe_frequency], track.midspan_position(), direction)[0]
                fe_change = float(abs(u_fe) / abs(fe_straight) - 1.0)
                try:
                    modes = track.modes(1.5 * straight_f0)
                    wanted = "lateral" if direction == "lateral" else "vertical"
                    freqs = [f for f, k in zip(modes.frequencies, modes.kinds, strict=True) if k == wanted]
                    fe_lowest = float(freqs[0]) if freqs else math.nan
                except (RuntimeError, ValueError) as exc:
                    notes.append(f"FE modes for R={R} m {direction} failed: {exc}")
            rows.append(
                CurvatureRow(
                    radius=float(R),
                    direction=direction,
                    rail_on_pad_frequency=f0,
                    rail_on_pad_change=f0 / straight_f0 - 1.0,
                    pinned_pinned_frequency=f_pp,
                    receptance_at_probe=complex(u),
                    magnitude_change=float(abs(u) / abs(straight_u) - 1.0),
                    complex_change=float(abs(u - straight_u) / abs(straight_u)),
                    complex_change_eq17=float(abs(u17 - straight_u) / abs(straight_u)),
                    fe_magnitude_change=fe_change,
                    fe_lowest_frequency=fe_lowest,
                )
            )
    study = CurvatureStudy(tuple(rows), float(probe_frequency), tuple(notes))
    if plot_path is not None:
        plot_radius_receptance(plot_path, radii=radii, section=section, track=track)
    return study


# --------------------------------------------------------------------------------------------------
# c. Table 2
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Table2Prediction:
    """Predicted vs paper natural frequency for one sleeper spacing.

    support_spacing : float  d_f [m].
    predicted_frequency : float  Rail-on-pad band edge of the periodic rail with the fitted k_z [Hz].
    continuous_frequency : float  sqrt(k_z/(m d_f))/(2 pi) with the same k_z [Hz] (for comparison).
    paper_frequency : float  Table 2 'track natural frequency' [Hz].
    relative_error : float  predicted / paper - 1 [-].
    superharmonic : superharmonic.Table2Row  Nearest harmonic of v/d_f to the predicted frequency.
    damped_peak_frequency : float  The rejected alternative reading: frequency of max |U_z| at mid-span
        between 20 and 400 Hz with the fitted k_z and the damping ``cz`` of ``table2_check`` [Hz].
    """

    support_spacing: float
    predicted_frequency: float
    continuous_frequency: float
    paper_frequency: float
    relative_error: float
    superharmonic: superharmonic.Table2Row
    damped_peak_frequency: float


@dataclass(frozen=True)
class Table2Check:
    """Fitted stiffness and the Table 2 predictions.

    fitted_kz : float  Vertical fastener stiffness fitted to the 0.6 m row [N/m].
    fit_spacing, fit_frequency : float  The row used for the fit [m], [Hz].
    radius : float  Curve radius used [m].
    rows : tuple of Table2Prediction  All four rows (the fitted one reproduces its target).
    """

    fitted_kz: float
    fit_spacing: float
    fit_frequency: float
    radius: float
    rows: tuple

    def row(self, spacing: float) -> Table2Prediction:
        """The prediction for one sleeper spacing [m]."""
        for r in self.rows:
            if abs(r.support_spacing - spacing) < 1e-12:
                return r
        raise ValueError(f"no Table 2 row for support_spacing={spacing!r}")


def fit_kz_to_natural_frequency(
    target_frequency=190.0, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing, section=None,
    radius=PAPER_TABLE2_RADIUS, bracket=(1e6, 1e9),
) -> float:
    """Vertical fastener stiffness [N/m] whose rail-on-pad band edge equals ``target_frequency`` [Hz].

    The band edge (``periodic.rail_on_pad_frequency``) rises monotonically with k_z, so Brent's method
    on ``bracket`` [N/m] finds the unique root.
    """
    section = _section(section)
    target = q.positive("target_frequency", target_frequency, "Hz")

    def residual(kz: float) -> float:
        return (
            periodic.rail_on_pad_frequency("vertical", section, sleeper_spacing, kz=kz, radius=radius)
            - target
        )

    lo, hi = bracket
    if residual(lo) * residual(hi) > 0:
        raise ValueError(f"target_frequency {target} Hz is not reachable with k_z in [{lo:g}, {hi:g}] N/m")
    return float(brentq(residual, lo, hi, xtol=1.0, rtol=1e-10))


def table2_check(
    section=None, radius=PAPER_TABLE2_RADIUS, speed=superharmonic.PAPER_TABLE2_SPEED, fit_spacing=0.6,
    cz=DEFAULT_TRACK.cz,
) -> Table2Check:
    """Fit k_z on one row of the paper's Table 2, predict the other rows' track natural frequency.

    Reading: the 'track natural frequency' is the vertical rail-on-pad resonance of the discretely
    supported rail, i.e. the lowest kappa = 0 band edge of the undamped periodic rail.  Why: the paper's
    FE track is "long enough to ignore tail effects" (Sec. 3.3) and Sec. 4.2 calls the 190 Hz mode of
    the R = 300 m track its "4th-order bending torsional vibration"; the low-order modes of a long
    finite track cluster just above that band edge (the FE rail of 60 m with the fitted k_z has its
    4th-order vertical mode at 190.014 Hz against the edge at 190.000 Hz), and a natural frequency is an
    undamped property.  The alternative, the maximum of the damped receptance (c_z = 50 kN s/m, the
    metro value in shared/data), is reported in ``damped_peak_frequency`` but rejected: that damping is
    ~0.7 of critical, the maximum sits at 95-118 Hz and *rises* with d_f, against Table 2's trend.
    Result on CHN60, R = 300 m: k_z = 52.0 MN/m; 0.5 / 0.7 / 0.8 m -> 208.2 / 175.8 / 164.3 Hz against
    the paper's 200 / 172 / 168 Hz (+4.1 %, +2.2 %, -2.2 %).

    Parameters
    ----------
    section : RailSection or None  Rail (None: CHN60).
    radius : float  Curve radius [m] (Table 2 is read as the R = 300 m track).
    speed : float  Vehicle speed for the superharmonic columns [m/s] (Table 2: 50 km/h).
    fit_spacing : float  Table 2 row used for the fit [m].
    cz : float  Fastener damping for the rejected damped-peak reading [N s/m].
    """
    section = _section(section)
    paper = {row.support_spacing: row for row in superharmonic.PAPER_TABLE2}
    if fit_spacing not in paper:
        raise ValueError(f"fit_spacing must be one of {sorted(paper)} m, got {fit_spacing!r}")
    target = paper[fit_spacing].natural_frequency
    kz = fit_kz_to_natural_frequency(target, fit_spacing, section, radius)
    peak_grid = np.arange(20.0, 400.0 + 0.25, 0.5)
    rows = []
    for d_f, row in sorted(paper.items()):
        f_pred = periodic.rail_on_pad_frequency("vertical", section, d_f, kz=kz, radius=radius)
        f_cont = math.sqrt(kz / (section.mass_per_length * d_f)) / (2.0 * math.pi)
        harmonic = superharmonic.table(speed, [d_f], [f_pred], [row.corrugation_frequency])[0]
        damped = periodic.receptance(peak_grid, d_f / 2.0, "vertical", section, d_f, kz, cz, radius=radius)
        rows.append(
            Table2Prediction(
                d_f,
                f_pred,
                f_cont,
                row.natural_frequency,
                f_pred / row.natural_frequency - 1.0,
                harmonic,
                float(peak_grid[np.argmax(np.abs(damped))]),
            )
        )
    return Table2Check(kz, fit_spacing, target, float(radius), tuple(rows))


# --------------------------------------------------------------------------------------------------
# plots
# --------------------------------------------------------------------------------------------------
def _plot_curves(low: dict, high: dict, path, title: str = "") -> Path:
    """|U| and phase of named curves {name: (freqs, U)} in two frequency ranges, saved to path
    (`track_models.plots.save_figure`: object-oriented Figure, written atomically)."""
    from matplotlib.figure import Figure

    groups = [g for g in (low, high) if g]
    fig = Figure(figsize=(6 * len(groups), 6))
    axes = fig.subplots(2, len(groups), sharex="col", squeeze=False)
    for col, group in enumerate(groups):
        for name, (f, u) in group.items():
            axes[0, col].semilogy(f, np.abs(u), label=name)
            axes[1, col].plot(f, np.degrees(np.angle(u)), label=name)
        axes[0, col].set_ylabel("|U| [m/N]")
        axes[1, col].set_ylabel("phase [deg]")
        axes[1, col].set_xlabel("frequency [Hz]")
        axes[0, col].grid(True, which="both", alpha=0.3)
        axes[1, col].grid(True, alpha=0.3)
        axes[0, col].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_radius_receptance(
    path, radii=PAPER_RADII, section=None, track: TrackParams = DEFAULT_TRACK, freqs=None
) -> Path:
    """Analogue of the paper's Fig. 5: |U| and phase of the mid-span receptance for the radii, vertical
    and lateral, by the periodic method.  The curves coincide to plotting accuracy (see
    ``curvature_study``); the paper's Fig. 5 differences are not reproduced by its own Eqs. (16)-(29).

    path : str or Path  Output image (PNG) [-].  freqs : array or None  Frequencies [Hz] (default
    10-2000 Hz).  track : TrackParams  Support (its radius is replaced by each of ``radii`` [m]).
    """
    section = _section(section)
    d = track.sleeper_spacing
    f = np.linspace(10.0, 2000.0, 1200) if freqs is None else np.asarray(freqs, dtype=float)
    panels = {}
    for direction in periodic.DIRECTIONS:
        curves = {}
        for R in radii:
            label = "straight" if math.isinf(R) else f"R = {R:g} m"
            curves[f"{direction} {label}"] = (
                f,
                periodic.receptance(
                    f, d / 2.0, direction, section, d, track.kz, track.cz, track.ky, track.cy, radius=R,
                    loss_factor=track.loss_factor,
                ),
            )
        panels[direction] = curves
    return _plot_curves(
        panels["vertical"],
        panels["lateral"],
        path,
        title=f"Mid-span receptance of the {section.name} rail for the radii (periodic method, "
        f"d_f = {d} m); the curves coincide",
    )
