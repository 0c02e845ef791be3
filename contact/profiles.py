"""Wheel and rail cross-section profiles: S1002 wheel, UIC60 / CHN60 rail heads, inclination, file loading.

Conventions (side-local frame, shared by every profile, see ``helper_interfaces.md``):

* ``y`` [m] lateral, positive towards the FIELD side (away from the track centre line);
* ``z`` [m] vertical, positive UP;
* rail: origin at the rail-head centre line, ``z = 0`` at the top of the (upright) rail, head at ``z <= 0``;
* wheel: origin at the taping line (nominal rolling circle, 70 mm from the flange back for S1002), ``z = 0``
  there; the flange is at negative ``y`` and reaches down (negative ``z``). The wheel surface point at
  lateral ``y`` lies at ``z(y)`` relative to the lowest point of the nominal rolling circle, so the rolling
  radius there is ``r(y) = r0 - z(y)``.

A left and a right wheel (rail) use the same :class:`Profile`; :mod:`contact.geometry` mirrors them into
the track frame.

Smoothness: a profile is represented by a parametric cubic spline ``(y(s), z(s))`` in the chord-length
parameter ``s``. Cubic splines are C2, so slope and curvature are continuous (curvature jumps of the real
section drawings, e.g. arc-to-line joints, are bridged over about one point spacing), which is what the
Hertz semi-axis computation needs. The parametric form copes with the steep (near-vertical) gauge flanks
that a spline ``z(y)`` could not represent. Measured profiles can be smoothed with a least-squares spline
(``smoothing_length``).
"""
from __future__ import annotations

import difflib
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline, make_lsq_spline

from quantities import choice, nonnegative, number, positive

logger = logging.getLogger(__name__)

__all__ = [
    "Profile",
    "RailHeadParams",
    "UIC60_HEAD",
    "CHN60_HEAD",
    "s1002",
    "rail_head",
    "uic60",
    "chn60",
    "incline",
    "load",
    "by_name",
    "named_or_file",
    "KNOWN_PROFILES",
]

_KINDS = ("wheel", "rail")
# Spacing of generated profile points along the curve: fine enough that the cubic spline reproduces
# arcs of radius >= 12 mm to well below 1 um, coarse enough to keep profiles at ~2000 points.
_POINT_SPACING_MM = 0.1


def _as_float_array(values, name: str) -> np.ndarray:
    arr = np.array(values, dtype=float)  # a private copy: it is made read-only below
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    return arr


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail cross-section profile z(y) in the side-local frame.

    Parameters
    ----------
    name : str  Human-readable name (e.g. ``"S1002"``).
    y : array  Lateral coordinates [m], strictly increasing, positive towards the field side.
    z : array  Heights [m], positive up (see the module docstring for the datum of wheels and rails).
    kind : str  ``"wheel"`` or ``"rail"``.
    smoothing_length : float  Knot spacing [m] (along the curve) of a least-squares cubic spline fitted
        to the points; 0 (default) interpolates them exactly. Measured profiles need it: 1 um of noise on
        points 0.1 mm apart makes the interpolated curvature wrong by ~100 times the R300 crown value;
        with 3 mm knots the error is ~5 %, with 5 mm ~2 % (features shorter than the knot spacing, such
        as an R13 corner, are smoothed accordingly).

    Methods ``height``, ``slope`` and ``curvature`` accept scalars or arrays of lateral positions [m] and
    return NaN outside ``[y_min, y_max]``.
    """

    name: str
    y: np.ndarray
    z: np.ndarray
    kind: str
    smoothing_length: float = 0.0
    _spline_y: BSpline = field(init=False, repr=False)
    _spline_z: BSpline = field(init=False, repr=False)
    _table_y: np.ndarray = field(init=False, repr=False)
    _table_s: np.ndarray = field(init=False, repr=False)
    _spline_dy: BSpline = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        choice("kind", self.kind, _KINDS)
        y = _as_float_array(self.y, "y")
        z = _as_float_array(self.z, "z")
        if y.shape != z.shape:
            raise ValueError(f"y and z must have the same length, got {y.size} and {z.size}")
        if y.size < 5:
            raise ValueError(f"a profile needs at least 5 points, got {y.size}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            bad = int(np.flatnonzero(~(np.isfinite(y) & np.isfinite(z)))[0])
            raise ValueError(f"profile {self.name!r}: non-finite coordinate at point {bad}: "
                             f"y={y[bad]}, z={z[bad]}")
        dy = np.diff(y)
        if np.any(dy <= 0.0):
            bad = int(np.flatnonzero(dy <= 0.0)[0])
            raise ValueError(f"profile {self.name!r}: y must be strictly increasing, got y[{bad}]={y[bad]} "
                             f"and y[{bad + 1}]={y[bad + 1]}")
        nonnegative("smoothing_length", self.smoothing_length, "m")
        y.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)

        s = np.concatenate(([0.0], np.cumsum(np.hypot(dy, np.diff(z)))))
        if self.smoothing_length > 0.0:
            n_intervals = max(1, int(round(s[-1] / self.smoothing_length)))
            if n_intervals * 4 > y.size:
                raise ValueError(f"smoothing_length {self.smoothing_length} m is too short for "
                                 f"{y.size} points over {s[-1]:.4f} m of profile")
            interior = np.linspace(0.0, s[-1], n_intervals + 1)[1:-1]
            knots = np.concatenate(([s[0]] * 4, interior, [s[-1]] * 4))
            spline_y = make_lsq_spline(s, y, knots, k=3)
            spline_z = make_lsq_spline(s, z, knots, k=3)
        else:
            spline_y = make_interp_spline(s, y, k=3)
            spline_z = make_interp_spline(s, z, k=3)
        # Inversion table s(y): dense enough that one Newton step from linear interpolation is exact to
        # round-off; monotone by construction (the spline y(s) may overshoot by ~1e-12 m near vertical ends).
        table_s = np.linspace(0.0, s[-1], max(8 * y.size, 4000))
        table_y = np.maximum.accumulate(spline_y(table_s))
        object.__setattr__(self, "_spline_y", spline_y)
        object.__setattr__(self, "_spline_z", spline_z)
        object.__setattr__(self, "_table_y", table_y)
        object.__setattr__(self, "_table_s", table_s)
        object.__setattr__(self, "_spline_dy", spline_y.derivative(1))

    # -- geometry -----------------------------------------------------------------------------------
    @property
    def y_min(self) -> float:
        """Smallest lateral coordinate covered by the profile [m]."""
        return float(self._table_y[0])

    @property
    def y_max(self) -> float:
        """Largest lateral coordinate covered by the profile [m]."""
        return float(self._table_y[-1])

    def _parameter(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        inside = (y >= self._table_y[0]) & (y <= self._table_y[-1])
        yq = np.where(inside, y, self._table_y[0])
        s = np.interp(yq, self._table_y, self._table_s)
        for _ in range(2):  # Newton on y(s) = yq
            slope = self._spline_dy(s)
            step = np.divide(self._spline_y(s) - yq, slope, out=np.zeros_like(s), where=slope > 1e-9)
            s = np.clip(s - step, self._table_s[0], self._table_s[-1])
        return s, inside

    def height(self, y) -> np.ndarray | float:
        """Profile height z [m] at lateral positions ``y`` [m] (NaN outside the profile)."""
        yy = np.asarray(y, dtype=float)
        s, inside = self._parameter(np.atleast_1d(yy))
        out = np.where(inside, self._spline_z(s), np.nan)
        return out.reshape(yy.shape) if yy.ndim else float(out[0])

    def slope(self, y) -> np.ndarray | float:
        """Slope dz/dy [-] at lateral positions ``y`` [m] (NaN outside, +-inf at vertical tangents)."""
        yy = np.asarray(y, dtype=float)
        s, inside = self._parameter(np.atleast_1d(yy))
        dy = self._spline_y(s, 1)
        dz = self._spline_z(s, 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(inside, np.where(dy > 0.0, dz / np.where(dy > 0.0, dy, 1.0),
                                            np.copysign(np.inf, dz)), np.nan)
        return out.reshape(yy.shape) if yy.ndim else float(out[0])

    def curvature(self, y) -> np.ndarray | float:
        """Signed curvature [1/m] of the curve z(y) at lateral positions ``y`` [m].

        ``kappa = z'' / (1 + z'^2)^(3/2)`` evaluated in parametric form; positive where the curve bends
        upwards (centre of curvature above it). So a rail crown of radius R has ``-1/R``; a wheel tread
        that is convex towards the rail has ``> 0``; the concave S1002 flange root has ``< 0``.
        """
        yy = np.asarray(y, dtype=float)
        s, inside = self._parameter(np.atleast_1d(yy))
        y1, z1 = self._spline_y(s, 1), self._spline_z(s, 1)
        y2, z2 = self._spline_y(s, 2), self._spline_z(s, 2)
        kappa = (y1 * z2 - z1 * y2) / np.hypot(y1, z1) ** 3
        out = np.where(inside, kappa, np.nan)
        return out.reshape(yy.shape) if yy.ndim else float(out[0])

    def sample(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Points of the (smoothed) curve every ``spacing`` [m] of lateral distance: ``(y, z)`` [m]."""
        positive("spacing", spacing, "m")
        n = int(math.floor((self.y_max - self.y_min) / spacing)) + 1
        yy = self.y_min + spacing * np.arange(n)
        return yy, self.height(yy)

    def __repr__(self) -> str:
        return (f"Profile(name={self.name!r}, kind={self.kind!r}, {self.y.size} points, "
                f"y=[{self.y_min * 1e3:.2f}, {self.y_max * 1e3:.2f}] mm)")


# --------------------------------------------------------------------------------------------------
# S1002 wheel (EN 13715 / UIC 510-2)
# --------------------------------------------------------------------------------------------------
# Section bounds S [mm] and coefficients of the S1002 section formulas, EN 13715 (Annex: S1002
# profile equations) as reproduced in the railway-dynamics literature (e.g. Shabana, Zaazaa & Sugiyama,
# "Railroad Vehicle Dynamics", 2008, Table 3.1; Polach/Shackleton & Iwnicki Manchester benchmark). S is the
# lateral coordinate from the taping line, positive towards the outer face (field side); F(S) [mm].
_S1002_BOUNDS = (60.0, 32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381,
                 -62.764705882, -70.0)
_S1002 = dict(
    AA=1.364323640, BA=0.066666667,
    AB=0.0, BB=3.358537058e-02, CB=1.565681624e-03, DB=2.810427944e-05, EB=5.844240864e-08,
    FB=1.562379023e-08, GB=5.309217349e-15, HB=5.957839843e-12, IB=2.646656573e-13,
    AC=4.320221063e+03, BC=1.038384026e+03, CC=1.065501873e+02, DC=6.051367875, EC=2.054332446e-01,
    FC=4.169739389e-03, GC=4.687195829e-05, HC=2.252755540e-07,
    AD=16.446, BD=13.0, CD=26.210665,
    AE=93.576667419, BE=2.747477419,
    AF=8.834924130, BF=20.0, CF=58.558326413,
    AG=16.0, BG=12.0, CG=55.0,
    AH=9.519259302, BH=20.5, CH=49.5,
)


def _s1002_polynomial_sections(S: np.ndarray, section: str) -> np.ndarray:
    c = _S1002
    if section == "A":
        return c["AA"] - c["BA"] * S
    if section == "B":
        return (c["AB"] - c["BB"] * S + c["CB"] * S**2 - c["DB"] * S**3 + c["EB"] * S**4 - c["FB"] * S**5
                + c["GB"] * S**6 - c["HB"] * S**7 + c["IB"] * S**8)
    if section == "C":
        return (-c["AC"] - c["BC"] * S - c["CC"] * S**2 - c["DC"] * S**3 - c["EC"] * S**4 - c["FC"] * S**5
                - c["GC"] * S**6 - c["HC"] * S**7)
    if section == "E":
        return -c["AE"] - c["BE"] * S
    raise KeyError(section)


def _s1002_arc(S_from: float, S_to: float, centre_S: float, centre_F: float, radius: float,
               upper: bool) -> tuple[np.ndarray, np.ndarray]:
    """Points of an S1002 arc section F = AF +- sqrt(R^2 - (S + C)^2), sampled uniformly in angle."""
    sign = 1.0 if upper else -1.0
    phi0 = math.atan2(sign * math.sqrt(max(radius**2 - (S_from - centre_S) ** 2, 0.0)), S_from - centre_S)
    phi1 = math.atan2(sign * math.sqrt(max(radius**2 - (S_to - centre_S) ** 2, 0.0)), S_to - centre_S)
    n = max(8, int(math.ceil(abs(phi1 - phi0) * radius / _POINT_SPACING_MM)) + 1)
    phi = np.linspace(phi0, phi1, n)
    return centre_S + radius * np.cos(phi), centre_F + radius * np.sin(phi)


def _s1002_points_mm() -> tuple[np.ndarray, np.ndarray]:
    """(S, F) [mm] of the complete S1002 profile from S = -70 (flange back) to +60 (outer face)."""
    c = _S1002
    b = _S1002_BOUNDS
    pieces: list[tuple[np.ndarray, np.ndarray]] = []

    def poly(S_from: float, S_to: float, section: str) -> None:
        n = max(8, int(math.ceil(abs(S_to - S_from) / _POINT_SPACING_MM)) + 1)
        S = np.linspace(S_from, S_to, n)
        pieces.append((S, _s1002_polynomial_sections(S, section)))

    # Sections run from the outer face (S = +60) towards the flange back (S = -70).
    poly(b[0], b[1], "A")                                               # A: straight chamfer
    poly(b[1], b[2], "B")                                               # B: tread polynomial
    poly(b[2], b[3], "C")                                               # C: flange-root polynomial
    pieces.append(_s1002_arc(b[3], b[4], -c["CD"], c["AD"], c["BD"], upper=False))  # D: F = AD - sqrt
    poly(b[4], b[5], "E")                                               # E: straight flange flank
    pieces.append(_s1002_arc(b[5], b[6], -c["CF"], c["AF"], c["BF"], upper=True))   # F: F = AF + sqrt
    pieces.append(_s1002_arc(b[6], b[7], -c["CG"], c["AG"], c["BG"], upper=True))   # G: flange tip
    pieces.append(_s1002_arc(b[7], b[8], -c["CH"], c["AH"], c["BH"], upper=True))   # H: flange back
    S = np.concatenate([p[0] if i == 0 else p[0][1:] for i, p in enumerate(pieces)])
    F = np.concatenate([p[1] if i == 0 else p[1][1:] for i, p in enumerate(pieces)])
    return S[::-1].copy(), F[::-1].copy()


def s1002(flange_back_to_taping: float = 0.070) -> Profile:
    """The S1002 wheel profile (EN 13715) generated from its section formulas.

    Parameters
    ----------
    flange_back_to_taping : float  Distance from the flange back to the taping line [m] (the profile's
        lateral origin); 0.070 m in the standard. Other values only move the datum along the same curve,
        keeping ``z = 0`` at the new origin (allowed while the origin stays on the tread, 0.044-0.102 m).

    Sign reading of the standard's F(S) (chosen after checking the tabulated Manchester-benchmark S1002 of
    CONTACT): the note "F positive downward (radius decreases with increasing F)" is self-contradictory.
    F(S) *increases* towards the flange (F = 28 mm at the flange tip S = -55 mm, F(+60) = -2.64 mm at the
    outer face) and the tabulated profile has exactly these values as its downward coordinate. So F is
    positive downward, i.e. towards the rail, and the rolling radius *increases* with F:
    ``r(S) = r0 + F(S)``. In this project's frame (z up, y = S towards the field): ``y = S``, ``z = -F``.

    The sections are sampled every ~0.1 mm of arc (arcs by angle, so the vertical tangent of the flange
    back at S = -70 mm is represented exactly) and joined; adjacent sections of the published formulas
    meet to within 0.12 um in height and 4e-5 in slope.
    """
    # the taping line must lie on the tread
    number("flange_back_to_taping", flange_back_to_taping, "m", minimum=0.044, maximum=0.10215)
    S, F = _s1002_points_mm()
    S0 = -70.0 + flange_back_to_taping * 1e3
    F0 = float(_s1002_polynomial_sections(np.array([S0]), "B" if S0 <= _S1002_BOUNDS[1] else "A")[0])
    y = (S - S0) * 1e-3
    z = -(F - F0) * 1e-3
    return Profile(name="S1002", y=y, z=z, kind="wheel")


# --------------------------------------------------------------------------------------------------
# Rail heads from tangent arcs
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RailHeadParams:
    """Geometry of a symmetric rail head built from three tangent arcs and a straight side flank.

    Parameters
    ----------
    name : str  Rail name.
    crown_radius : float  Radius of the central crown arc [m] (R300).
    middle_radius : float  Radius of the intermediate arc [m] (R80).
    corner_radius : float  Radius of the gauge-corner arc [m] (R13).
    head_width : float  Head width [m], measured between the tangent points of the corner arcs and the
        side flanks (the widest point of the arcs).
    crown_half_width : float  Lateral extent of the crown arc either side of the centre line [m].
    flank_inclination : float  Inclination of the head sides from the vertical [-] (1/20: 1 mm
        outwards per 20 mm downwards); > 0, since a vertical side is not a graph z(y).
    head_depth : float  Depth below the top to which the flank is generated [m]; deeper than any wheel
        reaches.
    rail_height : float  Total rail height [m] (not used by the head geometry; kept for reference).
    source : str  Provenance of the numbers.
    """

    name: str
    crown_radius: float
    middle_radius: float
    corner_radius: float
    head_width: float
    crown_half_width: float
    flank_inclination: float
    head_depth: float
    rail_height: float
    source: str

    def __post_init__(self) -> None:
        for attr in ("crown_radius", "middle_radius", "corner_radius", "head_width", "crown_half_width",
                     "head_depth", "rail_height"):
            positive(attr, getattr(self, attr), "m")
        if not (self.crown_radius > self.middle_radius > self.corner_radius):
            raise ValueError("radii must decrease from crown to corner, got "
                             f"{self.crown_radius}, {self.middle_radius}, {self.corner_radius} m")
        # A vertical flank (0) has no z(y) graph; the upright profile needs a finite slope.
        number("flank_inclination", self.flank_inclination, minimum=0.0, strict_minimum=True, maximum=0.5,
               strict_maximum=True)
        # Solving the arcs validates the combination (tangent points in order).
        _rail_head_arcs(self)


def _rail_head_arcs(p: RailHeadParams) -> dict[str, float]:
    """Arc centres and tangent angles of the field-side half of a rail head (z up, origin at the top).

    Angles are measured from the upward vertical towards +y. Tangent continuity puts each smaller arc's
    centre on the common normal, at the difference of the radii from the larger arc's centre.
    """
    r1, r2, r3 = p.crown_radius, p.middle_radius, p.corner_radius
    alpha1 = math.asin(p.crown_half_width / r1)                     # crown / middle tangent angle
    c2y = (r1 - r2) * math.sin(alpha1)
    c2z = -r1 + (r1 - r2) * math.cos(alpha1)
    beta = math.pi / 2.0 - math.atan(p.flank_inclination)          # corner / flank tangent angle
    c3y = p.head_width / 2.0 - r3 * math.sin(beta)                  # head width at the flank tangent point
    sin_alpha2 = (c3y - c2y) / (r2 - r3)
    if not (-1.0 < sin_alpha2 < 1.0):
        raise ValueError(f"{p.name}: head width {p.head_width} m is incompatible with the arc radii")
    alpha2 = math.asin(sin_alpha2)                                  # middle / corner tangent angle
    if not (alpha1 < alpha2 < beta):
        raise ValueError(f"{p.name}: arcs out of order (tangent angles {alpha1:.4f}, {alpha2:.4f}, "
                         f"{beta:.4f} rad); check crown_half_width and head_width")
    c3z = c2z + (r2 - r3) * math.cos(alpha2)
    return dict(alpha1=alpha1, alpha2=alpha2, beta=beta, c2y=c2y, c2z=c2z, c3y=c3y, c3z=c3z)


# UIC60 = 60E1 (EN 13674-1): R300-R80-R13, head width 72 mm, sides inclined 1:20, height 172 mm.
# Circle and line fits of the tabulated Manchester-benchmark UIC60 (CONTACT, MBench_UIC60_v3, un-inclined)
# confirm the radii to 0.01 mm, the 1:20 sides and a width of 72.000 mm between the corner/flank tangent
# points (so that is where the width is measured). The crown arc's half-width is not fixed by the radii
# and the width alone (one free parameter remains); the same fits put the crown and middle arc centres
# 7.700 mm apart laterally, i.e. the crown/middle tangent point at 300 * 7.700 / 220 = 10.500 mm.
UIC60_HEAD = RailHeadParams(
    name="UIC60", crown_radius=0.300, middle_radius=0.080, corner_radius=0.013, head_width=0.072,
    crown_half_width=0.0105, flank_inclination=1.0 / 20.0, head_depth=0.040, rail_height=0.172,
    source="EN 13674-1 60E1 radii, width and 1:20 sides; crown half-width 10.5 mm from a circle fit of "
           "the Manchester benchmark UIC60 (CONTACT MBench_UIC60_v3)")

# CHN60 (GB 2585, 60 kg/m): head width 73 mm and height 176 mm (also given by rail suppliers, e.g.
# railroad-fastener.com "Detailed explanation of 60kg/m rail parameters"); the radii R300-R80-R13, the 1:20
# sides and the 10.5 mm crown half-width are assumed equal to UIC60 (from memory, NOT confirmed against
# the GB 2585 drawing).
CHN60_HEAD = RailHeadParams(
    name="CHN60", crown_radius=0.300, middle_radius=0.080, corner_radius=0.013, head_width=0.073,
    crown_half_width=0.0105, flank_inclination=1.0 / 20.0, head_depth=0.040, rail_height=0.176,
    source="GB 2585 60 kg/m head width 73 mm, height 176 mm; radii R300/R80/R13, 1:20 sides and crown "
           "half-width 10.5 mm assumed as for UIC60 (unconfirmed)")


def rail_head(params: RailHeadParams) -> Profile:
    """Rail-head profile (upright, not inclined) from tangent arcs crown / middle / corner plus 1:n flanks.

    The head side below the corner arc is a straight flank of inclination ``params.flank_inclination``
    down to ``params.head_depth``; the head-web fillet below is not modelled (no wheel reaches it).
    """
    g = _rail_head_arcs(params)
    r1, r2, r3 = params.crown_radius, params.middle_radius, params.corner_radius
    h = _POINT_SPACING_MM * 1e-3

    def arc(cy: float, cz: float, radius: float, a0: float, a1: float) -> tuple[np.ndarray, np.ndarray]:
        n = max(8, int(math.ceil((a1 - a0) * radius / h)) + 1)
        a = np.linspace(a0, a1, n)
        return cy + radius * np.sin(a), cz + radius * np.cos(a)

    parts = [arc(0.0, -r1, r1, 0.0, g["alpha1"]),
             arc(g["c2y"], g["c2z"], r2, g["alpha1"], g["alpha2"]),
             arc(g["c3y"], g["c3z"], r3, g["alpha2"], g["beta"])]
    ty, tz = parts[-1][0][-1], parts[-1][1][-1]
    depth = params.head_depth + tz                                   # remaining depth below the tangent point
    n = max(8, int(math.ceil(depth * math.hypot(1.0, params.flank_inclination) / h)) + 1)
    t = np.linspace(0.0, depth, n)
    parts.append((ty + params.flank_inclination * t, tz - t))
    y_half = np.concatenate([p[0] if i == 0 else p[0][1:] for i, p in enumerate(parts)])
    z_half = np.concatenate([p[1] if i == 0 else p[1][1:] for i, p in enumerate(parts)])
    y = np.concatenate((-y_half[:0:-1], y_half))
    z = np.concatenate((z_half[:0:-1], z_half))
    return Profile(name=params.name, y=y, z=z, kind="rail")


def uic60() -> Profile:
    """UIC60 (60E1, EN 13674-1) rail head, upright: R300 crown, R80, R13 gauge corner, 1:20 sides, 72 mm wide.

    See :data:`UIC60_HEAD` for the numbers and their provenance. Use :func:`incline` for a 1:40 rail.
    """
    return rail_head(UIC60_HEAD)


def chn60() -> Profile:
    """CHN60 (GB 2585, 60 kg/m) rail head, upright, 73 mm wide, built like UIC60.

    The radii (R300 crown, R80, R13 corner), the 1:20 sides and the 10.5 mm crown half-width are taken
    from memory / from UIC60 and are NOT confirmed against the GB 2585 drawing; only the 73 mm head width
    (and the 176 mm height, unused here) are from the CHN60 specification. See :data:`CHN60_HEAD`.
    """
    return rail_head(CHN60_HEAD)


def incline(profile: Profile, cant: float = 1.0 / 40.0) -> Profile:
    """Rail profile inclined (canted) by ``atan(cant)`` towards the track centre.

    Parameters
    ----------
    profile : Profile  An upright rail profile (``kind == "rail"``).
    cant : float  Rail inclination [-] as a slope (1/40 = 0.025, 1/20 = 0.05); 0 returns the profile
        unchanged. Positive tilts the head towards the track centre (negative local y).

    The rotation is about the profile origin (top of the head centre line), so the origin stays on the
    surface but is no longer the highest point (the top moves ~7.5 mm towards the field for R300 and 1:40).
    :func:`contact.geometry.contact_table` places the rails by the gauge measured on the inclined profile,
    so the pivot does not affect the track geometry. Points hidden under an overhanging side (vertical
    head sides, or cant larger than the flank inclination) are dropped, keeping the profile's upper
    envelope as seen from above.
    """
    if not isinstance(profile, Profile):
        raise TypeError(f"profile must be a Profile, got {type(profile).__name__}")
    if profile.kind != "rail":
        raise ValueError(f"incline applies to rail profiles, got kind={profile.kind!r} ({profile.name})")
    number("cant", cant, minimum=-0.2, maximum=0.2)
    if cant == 0.0:
        return profile
    theta = math.atan(cant)
    c, s = math.cos(theta), math.sin(theta)
    # Counter-clockwise rotation in the (y, z) plane turns the crown normal (0, 1) to (-sin, cos):
    # towards negative y, the track centre.
    y = c * profile.y - s * profile.z
    z = s * profile.y + c * profile.z
    top = int(np.argmax(z))
    # Upper envelope seen from above: walking outwards from the top, a point is visible only if it lies
    # further out than every point before it.
    keep = np.zeros(y.size, dtype=bool)
    right = y[top:]
    keep[top] = True
    keep[top + 1:] = right[1:] > np.maximum.accumulate(right)[:-1]
    left = y[: top + 1][::-1]
    keep[:top] = (left[1:] < np.minimum.accumulate(left)[:-1])[::-1]
    dropped = int(y.size - keep.sum())
    if dropped:
        logger.info("incline(%s, %g): dropped %d points hidden under the overhanging head side",
                    profile.name, cant, dropped)
    label = f"1:{1.0 / cant:g}" if cant > 0 else f"{cant:g}"
    return Profile(name=f"{profile.name} inclined {label}", y=y[keep], z=z[keep], kind="rail",
                   smoothing_length=profile.smoothing_length)


# --------------------------------------------------------------------------------------------------
# Files and names
# --------------------------------------------------------------------------------------------------
_UNITS = {"mm": 1e-3, "m": 1.0}


def load(path, unit: str = "mm", y_positive: str = "field", z_positive: str = "up", mirror: bool = False,
         kind: str = "rail", name: str | None = None, smoothing_length: float = 0.0) -> Profile:
    """Read a two-column profile file (lateral y, vertical z) into a :class:`Profile`.

    Parameters
    ----------
    path : str or Path  Text file; ``#`` or ``%`` start a comment, blank lines are skipped, columns are
        separated by white space, commas or semicolons.
    unit : str  Length unit of the file, ``"mm"`` or ``"m"``.
    y_positive : str  Direction of positive y in the file: ``"field"`` (as this project) or ``"gauge"``
        (towards the track centre; y is negated).
    z_positive : str  ``"up"`` (as this project) or ``"down"`` (e.g. CONTACT/SIMPACK; z is negated).
    mirror : bool  Negate y once more after ``y_positive`` (for a profile measured on the other side).
    kind : str  ``"wheel"`` or ``"rail"``.
    name : str  Profile name; default the file stem.
    smoothing_length : float  See :class:`Profile` [m]; 0 interpolates the points.

    The y column must be strictly monotonic (either direction; vertical segments with repeated y are
    rejected, trim them first) with at least 5 finite points. The datum is taken as given: put the origin
    at the rail-head centre / top of rail, or at the wheel taping line, before loading.
    """
    path = Path(path)
    choice("unit", unit, sorted(_UNITS))
    choice("y_positive", y_positive, ("field", "gauge"))
    choice("z_positive", z_positive, ("up", "down"))
    choice("kind", kind, _KINDS)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"cannot read profile file {path}: {exc}") from exc
    rows: list[tuple[float, float]] = []
    line_numbers: list[int] = []
    for line_number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].split("%", 1)[0].strip()
        if not line:
            continue
        fields = line.replace(",", " ").replace(";", " ").split()
        if len(fields) != 2:
            raise ValueError(f"{path}, line {line_number}: expected 2 columns (y z), got {len(fields)}: "
                             f"{raw.strip()!r}")
        try:
            values = (float(fields[0]), float(fields[1]))
        except ValueError:
            raise ValueError(f"{path}, line {line_number}: non-numeric value in {raw.strip()!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{path}, line {line_number}: non-finite value (NaN or inf) in {raw.strip()!r}")
        rows.append(values)
        line_numbers.append(line_number)
    if len(rows) < 5:
        raise ValueError(f"{path}: a profile needs at least 5 points, found {len(rows)}")
    data = np.asarray(rows)
    d = np.diff(data[:, 0])
    direction = 1.0 if d[0] > 0 else -1.0
    bad = np.flatnonzero(d * direction <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{path}, line {line_numbers[i + 1]}: y is not strictly monotonic "
                         f"(y = {data[i + 1, 0]} after {data[i, 0]} on line {line_numbers[i]})")
    scale = _UNITS[unit]
    y = data[:, 0] * scale
    z = data[:, 1] * scale
    if y_positive == "gauge":
        y = -y
    if mirror:
        y = -y
    if z_positive == "down":
        z = -z
    order = np.argsort(y)
    return Profile(name=name if name is not None else path.stem, y=y[order], z=z[order], kind=kind,
                   smoothing_length=smoothing_length)


KNOWN_PROFILES = {"s1002": s1002, "uic60": uic60, "chn60": chn60}


def by_name(name: str) -> Profile:
    """Standard profile by name (case-insensitive): ``"s1002"``, ``"uic60"``, ``"chn60"`` (upright rails)."""
    if not isinstance(name, str):
        raise ValueError(f"profile name must be a string, got {name!r}")
    key = name.strip().lower()
    if key not in KNOWN_PROFILES:
        hint = difflib.get_close_matches(key, list(KNOWN_PROFILES), n=1)
        suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ValueError(f"unknown profile name {name!r}; known names: {', '.join(sorted(KNOWN_PROFILES))}"
                         f"{suggestion}")
    return KNOWN_PROFILES[key]()


def named_or_file(name_or_path: str, kind: str) -> Profile:
    """A standard profile by name (`by_name`) or, for any other string, the profile file it names (`load`
    with this project's conventions: mm, y positive to the field side, z up). kind : "wheel" or "rail"."""
    if isinstance(name_or_path, str) and name_or_path.strip().lower() in KNOWN_PROFILES:
        return by_name(name_or_path)
    return load(name_or_path, kind=kind)
