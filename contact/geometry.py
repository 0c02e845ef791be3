"""Wheel/rail contact geometry: rigid-wheelset contact tables, equivalent conicity, elastic-contact lookup.

Frames and signs
----------------
* Track frame: x along the track, y lateral to the LEFT, z up (DESIGN Sec. 4). Wheelset lateral
  displacement ``y`` is positive to the left; the roll angle is a right-hand rotation about x, so positive
  roll raises the left wheel.
* Side-local frames (as :mod:`contact.profiles`): y positive towards the field side, z up. Left side:
  ``y_local = y_track - offset``; right side: ``y_local = -y_track - offset`` (mirror image), so both
  sides are computed by the same code with ``(y, roll) -> (-y, -roll)`` for the right side.
* Rails: the upright rail profile is inclined by ``rail_cant`` towards the track centre
  (:func:`contact.profiles.incline`), then each rail is placed laterally so that the track gauge,
  measured between the gauge faces 14 mm below the top of rail (EN 13848-1, track gauge definition,
  Z_p = 14 mm), equals ``gauge``. Both rails have their profile datum at z = 0 (no track cant here).
* Wheels: the wheel profile's origin (taping line) is ``flange_back / 2 + flange_back_to_taping`` from
  the wheelset centre (750 mm for 1360 mm and 70 mm), at the nominal rolling radius ``wheel_radius``.
* Contact angle [rad]: slope angle of the common tangent in the side-local frame, positive when the
  surface rises towards the field side, i.e. when the contact normal force on the wheel points towards
  the track centre (flange contact ~ +70 deg for S1002).
* Transverse curvatures [1/m] reported in the tables are CONVEXITIES: positive where the body's surface
  is convex at the contact (rail crown R300: +3.33 1/m; concave S1002 flange root or tread: negative).

Method
------
Rigid contact with zero yaw angle lies in the vertical plane through the axle, so the problem is 2-D: for
a trial roll angle the wheel profile is rotated and the vertical gap ``wheel height - rail height`` is
minimised over a fine grid (0.02 mm on the wheel, rail heights from a 5 um table) with parabolic
refinement; the minimum vertical gap is the point of common tangent, i.e. the contact point. The roll
angle is found by safeguarded Newton iteration (analytic derivative of the minimum gap by the envelope
theorem, bisection fallback) until both wheels' minimum gaps are equal; the axle height then makes them
zero. Two-point contact: a second local minimum of the gap, more than 2 mm (lateral, on the wheel) from
the first and lower than ``second_point_tolerance`` (default 0.1 mm: the order of the Hertz approach of
a wheel at 50-70 kN static load, so such a point carries load in reality), is reported in the ``*_2``
arrays; a separate minimum must be a real one (the gap rises by > 0.1 um between the two).

Findings for S1002 on 1:40 UIC60 / CHN60 (1435 / 1360 mm): near the centre the S1002 tread (concave,
~R320) on the R300 crown is nearly conformal, so the contact jumps across the tread at y ~ 0.2-0.3 mm;
at ~4.9-5.3 mm it jumps to the flange root, then sweeps quickly (not a jump) across the R13 root fillet,
which lies on the equal R13 gauge corner (conformal, Hertz B ~ 0), onto the 70 deg flank at ~6.3 mm.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from quantities import array, nonnegative, number, positive

from .profiles import Profile, incline

logger = logging.getLogger(__name__)

__all__ = [
    "GAUGE_MEASURING_DEPTH",
    "MIN_CURVATURE_COEFFICIENT",
    "NO_CONTACT_HEIGHT",
    "ContactPoints",
    "ContactTable",
    "WheelRailLookup",
    "gauge_point",
    "rail_lateral_offset",
    "contact_table",
    "hertz_curvatures",
    "wheel_rail_lookup",
    "plot_contact_table",
]

GAUGE_MEASURING_DEPTH = 0.014  # [m] below the top of rail, EN 13848-1 track gauge definition
MIN_CURVATURE_COEFFICIENT = 0.05  # [1/m] floor for Hertz A, B (relative radius 10 m), see hertz_curvatures
NO_CONTACT_HEIGHT = -1.0  # [m] height_offset of a lookup point that does not exist at that offset

_WHEEL_STEP = 2e-5       # [m] wheel grid spacing of the gap search
_RAIL_STEP = 5e-6        # [m] rail height table spacing (linear interpolation error < 0.01 um below 70 deg)
_SEPARATION = 2e-3       # [m] minimum lateral distance on the wheel between two distinct contact points
_ROLL_BRACKET = 0.04     # [rad] search bracket of the wheelset roll angle
_CHUNK = 64              # wheelset positions per vectorised gap evaluation (memory ~ 64 x 6500 doubles)


# --------------------------------------------------------------------------------------------------
# Hertz curvature coefficients
# --------------------------------------------------------------------------------------------------
def hertz_curvatures(rolling_radius, contact_angle, wheel_curvature, rail_curvature):
    """Hertz gap coefficients (A, B) [1/m] of a wheel/rail contact, ``h = A x^2 + B y^2``.

    Johnson, Contact Mechanics (1985), Sec. 4.1 (geometry of smooth non-conforming surfaces): with the
    principal axes of both bodies aligned, the gap is ``h = A x^2 + B y^2`` with
    ``A = (1/R1' + 1/R2') / 2`` and ``B = (1/R1'' + 1/R2'') / 2``, convex curvatures positive.

    * Rolling direction x: the rail is straight (1/R2' = 0); the wheel is a body of revolution whose
      normal curvature along the rolling circle is ``cos(contact_angle) / rolling_radius`` (its principal
      radius is the distance along the normal to the axle, ``r / cos(delta)``), so
      ``A = cos(delta) / (2 r)``; for tread contact cos(delta) ~ 1 and ``A ~ 1 / (2 r)``.
    * Transverse direction: the profile curvatures in the cross-section plane (which contains the normal
      at zero yaw), ``B = (wheel_curvature + rail_curvature) / 2``.

    Parameters
    ----------
    rolling_radius : float or array  Wheel rolling radius at the contact [m], > 0.
    contact_angle : float or array  Contact angle [rad], |delta| < pi/2.
    wheel_curvature : float or array  Wheel transverse convexity [1/m] (positive convex, negative concave).
    rail_curvature : float or array  Rail transverse convexity [1/m] (positive convex).

    Returns
    -------
    (A, B) : arrays  [1/m]. Not clamped: ``A <= 0`` or ``B <= 0`` means a conformal (or non-Hertzian)
    contact; :func:`wheel_rail_lookup` clamps to :data:`MIN_CURVATURE_COEFFICIENT` and flags it.
    """
    r = array("rolling_radius", rolling_radius, "m", minimum=0.0, strict_minimum=True)
    delta = array("contact_angle", contact_angle, "rad")
    if np.any(np.abs(delta) >= math.pi / 2):
        raise ValueError("contact_angle must satisfy |contact_angle| < pi/2 rad")
    kw = array("wheel_curvature", wheel_curvature, "1/m")
    kr = array("rail_curvature", rail_curvature, "1/m")
    a = np.cos(delta) / (2.0 * r)  # Johnson (1985) Sec. 4.1, A: wheel normal curvature along the circle
    b = 0.5 * (kw + kr)            # Johnson (1985) Sec. 4.1, B: transverse profile curvatures
    return a, b


# --------------------------------------------------------------------------------------------------
# Rail placement
# --------------------------------------------------------------------------------------------------
def _top_of_rail(rail: Profile) -> tuple[float, float]:
    yy = np.linspace(rail.y_min, rail.y_max, 20001)
    zz = rail.height(yy)
    i = int(np.nanargmax(zz))
    return float(yy[i]), float(zz[i])


def gauge_point(rail: Profile, depth: float = GAUGE_MEASURING_DEPTH) -> tuple[float, float]:
    """Gauge-face point (y, z) [m] of a rail profile (as laid, i.e. inclined), ``depth`` below its top.

    The point of the gauge side (negative local y) at ``depth`` [m] below the highest point of the
    profile (EN 13848-1: gauge measured ``Z_p = 14 mm`` below the running surface).
    """
    if rail.kind != "rail":
        raise ValueError(f"gauge_point needs a rail profile, got kind={rail.kind!r} ({rail.name})")
    positive("depth", depth, "m")
    y_top, z_top = _top_of_rail(rail)
    target = z_top - depth
    lowest = z_top - rail.height(rail.y_min)
    if not lowest > depth:
        raise ValueError(f"rail profile {rail.name!r} does not reach {depth * 1e3:.1f} mm below its top on "
                         f"the gauge side (its gauge-side end is {lowest * 1e3:.2f} mm below)")
    yy = np.linspace(rail.y_min, y_top, 4001)
    zz = rail.height(yy)
    # The outermost crossing of the gauge side: the last sample below the target, walking from the top.
    below = np.flatnonzero(zz < target)
    i = int(below[-1])
    y_g = brentq(lambda v: rail.height(v) - target, yy[i], yy[i + 1], xtol=1e-12)
    return float(y_g), float(target)


def rail_lateral_offset(rail: Profile, gauge: float = 1.435) -> float:
    """Distance [m] from the track centre line to the origin of an (inclined) rail profile.

    The rails are placed so that their gauge points (:func:`gauge_point`) are ``gauge`` apart.
    """
    positive("gauge", gauge, "m")
    y_g, _ = gauge_point(rail)
    return 0.5 * gauge - y_g


# --------------------------------------------------------------------------------------------------
# Gap evaluation shared by the contact table and the lookup
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Sampled:
    wheel: Profile
    rail: Profile
    wheel_y: np.ndarray       # wheel grid [m]
    wheel_z: np.ndarray
    rail_table_y: np.ndarray  # rail height table [m]
    rail_table_z: np.ndarray

    @classmethod
    def build(cls, wheel: Profile, rail: Profile) -> _Sampled:
        n_w = int(math.floor((wheel.y_max - wheel.y_min) / _WHEEL_STEP)) + 1
        wy = wheel.y_min + _WHEEL_STEP * np.arange(n_w)
        n_r = int(math.floor((rail.y_max - rail.y_min) / _RAIL_STEP)) + 1
        ry = rail.y_min + _RAIL_STEP * np.arange(n_r)
        return cls(wheel, rail, wy, wheel.height(wy), ry, rail.height(ry))

    def rail_height_grid(self, y_local: np.ndarray) -> np.ndarray:
        return np.interp(y_local, self.rail_table_y, self.rail_table_z, left=-np.inf, right=-np.inf)


def _local_minima(g: np.ndarray) -> np.ndarray:
    """Boolean mask of interior grid minima of each row of ``g`` (finite values only)."""
    m = np.zeros(g.shape, dtype=bool)
    m[:, 1:-1] = (g[:, 1:-1] < g[:, :-2]) & (g[:, 1:-1] <= g[:, 2:]) & np.isfinite(g[:, 1:-1])
    return m


def _parabolic_offset(g: np.ndarray, i: np.ndarray) -> np.ndarray:
    """Sub-grid offset (in grid units, |.| <= 0.5) of the minimum of the parabola through i-1, i, i+1."""
    rows = np.arange(g.shape[0])
    n = g.shape[1]
    ok = (i > 0) & (i < n - 1)
    il = np.clip(i - 1, 0, n - 1)
    ir = np.clip(i + 1, 0, n - 1)
    gl, g0, gr = g[rows, il], g[rows, i], g[rows, ir]
    ok &= np.isfinite(gl) & np.isfinite(gr) & np.isfinite(g0)
    gl, g0, gr = np.where(ok, gl, 0.0), np.where(ok, g0, 0.0), np.where(ok, gr, 0.0)
    den = gl - 2.0 * g0 + gr
    ok &= den > 0.0
    off = np.where(ok, 0.5 * (gl - gr) / np.where(ok, den, 1.0), 0.0)
    return np.clip(off, -0.5, 0.5)


class _Wheelset:
    """Left-side gap of a rigid wheelset (the right side is the mirror image, see module docstring)."""

    def __init__(self, sampled: _Sampled, rail_offset: float, taping_half: float, wheel_radius: float):
        self.s = sampled
        self.c = rail_offset
        self.t = taping_half
        self.r0 = wheel_radius
        self.u = taping_half + sampled.wheel_y                 # lateral arm of wheel points [m]
        self.v = -(wheel_radius - sampled.wheel_z)             # height of wheel points below the axle [m]

    def gap_grid(self, y_ws: np.ndarray, roll: np.ndarray) -> np.ndarray:
        """Vertical gap on the wheel grid for axle height 0, shape (n, n_wheel) [m]."""
        cphi = np.cos(roll)[:, None]
        sphi = np.sin(roll)[:, None]
        y_track = y_ws[:, None] + self.u * cphi - self.v * sphi
        z_rel = self.u * sphi + self.v * cphi
        return z_rel - self.s.rail_height_grid(y_track - self.c)

    def point(self, y_ws, roll, wheel_y):
        """Exact (spline) gap and its roll derivative at wheel points ``wheel_y`` [m], axle height 0."""
        zw = self.s.wheel.height(wheel_y)
        u = self.t + wheel_y
        v = -(self.r0 - zw)
        cphi, sphi = np.cos(roll), np.sin(roll)
        y_track = y_ws + u * cphi - v * sphi
        z_rel = u * sphi + v * cphi
        y_rail = y_track - self.c
        gap = z_rel - self.s.rail.height(y_rail)
        # Envelope theorem: d(min gap)/d(roll) = dZ/droll - z_r' dY/droll at the contact point.
        dgap = (y_track - y_ws) + self.s.rail.slope(y_rail) * z_rel
        return gap, dgap, y_rail

    def minimum(self, y_ws: np.ndarray, roll: np.ndarray):
        """Minimum gap per wheelset position: (gap, d gap/d roll, wheel_y, rail_y) [m, m/rad, m, m]."""
        out = [np.empty(y_ws.size) for _ in range(4)]
        for a in range(0, y_ws.size, _CHUNK):
            sl = slice(a, a + _CHUNK)
            g = self.gap_grid(y_ws[sl], roll[sl])
            i = np.argmin(g, axis=1)
            if not np.all(np.isfinite(g[np.arange(g.shape[0]), i])):
                bad = y_ws[sl][~np.isfinite(g[np.arange(g.shape[0]), i])][0]
                raise ValueError(f"wheel does not overlap the rail at wheelset displacement y={bad:.4f} m")
            wy = self.s.wheel_y[i] + _parabolic_offset(g, i) * _WHEEL_STEP
            gap, dgap, y_rail = self.point(y_ws[sl], roll[sl], wy)
            out[0][sl], out[1][sl], out[2][sl], out[3][sl] = gap, dgap, wy, y_rail
        return out


def _roll_residual(ws: _Wheelset, y: np.ndarray, roll: np.ndarray):
    """Left minus right minimum gap [m] and its roll derivative [m/rad] (right side mirrored)."""
    gl, dl, _, _ = ws.minimum(y, roll)
    gr, dr, _, _ = ws.minimum(-y, -roll)
    return gl - gr, dl + dr


def _solve_roll(ws: _Wheelset, y: np.ndarray, tol: float = 1e-11, max_iter: int = 80) -> np.ndarray:
    """Roll angle [rad] for each displacement y making both wheels' minimum gaps equal."""
    lo = np.full(y.size, -_ROLL_BRACKET)
    hi = np.full(y.size, _ROLL_BRACKET)
    f_lo, _ = _roll_residual(ws, y, lo)
    f_hi, _ = _roll_residual(ws, y, hi)
    bad = ~((f_lo < 0.0) & (f_hi > 0.0))
    if np.any(bad):
        raise ValueError(f"no rigid contact solution with |roll| < {_ROLL_BRACKET} rad at wheelset "
                         f"displacement y={y[bad][0]:.4f} m (wheel off the rail?)")
    roll = np.zeros(y.size)
    active = np.ones(y.size, dtype=bool)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        fv, dfv = _roll_residual(ws, y[idx], roll[idx])
        done = np.abs(fv) < tol
        neg = fv < 0.0
        lo[idx[neg]] = roll[idx[neg]]
        hi[idx[~neg]] = roll[idx[~neg]]
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = roll[idx] - fv / dfv
        inside = (dfv > 0.0) & (newton > lo[idx]) & (newton < hi[idx])
        step = np.where(inside, newton, 0.5 * (lo[idx] + hi[idx]))
        done |= (hi[idx] - lo[idx]) < 1e-13
        roll[idx[~done]] = step[~done]
        active[idx[done]] = False
    if np.any(active):
        raise RuntimeError(f"roll iteration did not converge for {int(active.sum())} displacements, "
                           f"first at y={y[active][0]:.5f} m")
    return roll


# --------------------------------------------------------------------------------------------------
# Contact table
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ContactPoints:
    """Contact points of one wheel over the table's displacements (arrays of the table's length).

    Profile coordinates are side-local [m]; ``rolling_radius`` [m]; ``contact_angle`` [rad];
    ``rail_curvature`` and ``wheel_curvature`` are transverse convexities [1/m] (see module docstring).
    The ``*_2`` arrays hold a second (two-point) contact where ``has_second``, NaN elsewhere;
    ``gap_2`` [m] is the second point's gap (0 <= gap_2 <= tolerance).
    """

    rail_y: np.ndarray
    wheel_y: np.ndarray
    rolling_radius: np.ndarray
    contact_angle: np.ndarray
    rail_curvature: np.ndarray
    wheel_curvature: np.ndarray
    has_second: np.ndarray
    gap_2: np.ndarray
    rail_y_2: np.ndarray
    wheel_y_2: np.ndarray
    rolling_radius_2: np.ndarray
    contact_angle_2: np.ndarray
    rail_curvature_2: np.ndarray
    wheel_curvature_2: np.ndarray


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Rigid-wheelset contact geometry versus wheelset lateral displacement (see :func:`contact_table`).

    Attributes
    ----------
    y : array  Wheelset lateral displacement [m], positive to the left.
    left, right : ContactPoints  Per-wheel contact data.
    roll : array  Wheelset roll angle [rad], positive raising the left wheel.
    axle_height : array  Height of the axle centre above the rail profile datum z = 0 [m].
    wheel_name, rail_name : str  Profiles used (rail as inclined).
    gauge, flange_back, rail_cant, wheel_radius, rail_offset, second_point_tolerance,
    flange_back_to_taping : float  Inputs [m or -] and the derived lateral offset of the rail profile
        origins from the track centre line [m].
    wheel_profile, rail_profile : Profile  The wheel and the rail as laid (inclined) profiles used.
    """

    y: np.ndarray
    left: ContactPoints
    right: ContactPoints
    roll: np.ndarray
    axle_height: np.ndarray
    wheel_name: str
    rail_name: str
    gauge: float
    flange_back: float
    rail_cant: float
    wheel_radius: float
    rail_offset: float
    second_point_tolerance: float
    flange_back_to_taping: float
    wheel_profile: Profile
    rail_profile: Profile

    @property
    def rolling_radius_difference(self) -> np.ndarray:
        """Delta r(y) = r_left - r_right [m] (positive for a displacement to the left)."""
        return self.left.rolling_radius - self.right.rolling_radius

    def equivalent_conicity(self, amplitude: float = 0.003) -> float:
        """Equivalent conicity [-] at a lateral oscillation amplitude [m], by harmonic linearisation.

        For a wheelset oscillation y = A sin(theta) the rolling-radius difference is replaced by the
        linear function with the same first Fourier (sine) coefficient (harmonic linearisation, i.e. the
        describing function of Delta r):

            lambda_e(A) = 1 / (2 pi A) * integral_0^{2 pi} Delta r(A sin theta) sin theta d theta

        so that a conical wheelset (Delta r = 2 lambda y) gives exactly lambda. This is the reading chosen
        for issue #2's "EN 15302-style" conicity; EN 15302 (UIC 519) itself describes the integration of
        the nonlinear wheelset equation with Klingel's formula (Annex B) and a linear regression of
        Delta r (Annex C), which can differ from this for strongly nonlinear Delta r (e.g. the contact
        jump of S1002 / UIC60 1:40 near y = 0.2 mm); they are not implemented here. Delta r(y) is
        linearly interpolated in the table; the integral uses 4096 equally spaced angles.
        """
        positive("amplitude", amplitude, "m")
        if amplitude > min(-self.y[0], self.y[-1]) + 1e-12:
            raise ValueError(f"amplitude {amplitude} m exceeds the table range [{self.y[0]}, {self.y[-1]}] m")
        theta = np.linspace(0.0, 2.0 * math.pi, 4096, endpoint=False)
        dr = np.interp(amplitude * np.sin(theta), self.y, self.rolling_radius_difference)
        return float(np.mean(dr * np.sin(theta)) / amplitude)  # = (1/(2 pi A)) int dr sin, mean = int/(2 pi)

    def flange_contact_onset(self, side: str = "left", threshold_angle: float = math.radians(30.0)) -> float:
        """Smallest displacement towards ``side`` [m, > 0] at which that wheel has a flange contact.

        A flange contact is a contact point (first or second) with contact angle above
        ``threshold_angle`` [rad]. Default 30 deg: for S1002 on 1:40 rails the tread contacts stay below
        ~8 deg and the flange-root contacts at 15-29 deg lead, within ~1 mm of displacement, to the
        70 deg flank, so 30 deg marks contact on the flank or the fillet next to it. NaN if none occurs.
        """
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        pts = self.left if side == "left" else self.right
        towards = self.y > 0.0 if side == "left" else self.y < 0.0
        flange = (pts.contact_angle > threshold_angle) | (pts.has_second & (np.nan_to_num(pts.contact_angle_2)
                                                                            > threshold_angle))
        hits = np.abs(self.y[towards & flange])
        return float(hits.min()) if hits.size else float("nan")


def _y_grid(y_range) -> np.ndarray:
    try:
        start, stop, step = (float(v) for v in y_range)
    except (TypeError, ValueError):
        raise ValueError(f"y_range must be (start, stop, step) in m, got {y_range!r}") from None
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise ValueError(f"y_range must be finite, got {y_range!r}")
    if step <= 0.0:
        raise ValueError(f"y_range step must be > 0 m, got {step}")
    if stop < start:
        raise ValueError(f"y_range is empty: stop {stop} m < start {start} m")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n < 2:
        raise ValueError(f"y_range {y_range!r} gives fewer than 2 displacements")
    y = start + step * np.arange(n)
    y[np.abs(y) < 1e-3 * step] = 0.0  # keep an exact zero in symmetric ranges
    return y


def _check_profiles(wheel: Profile, rail: Profile) -> None:
    if not isinstance(wheel, Profile) or wheel.kind != "wheel":
        raise ValueError(f"wheel must be a wheel Profile, got {wheel!r}")
    if not isinstance(rail, Profile) or rail.kind != "rail":
        raise ValueError(f"rail must be a rail Profile, got {rail!r}")


def _rail_cant(rail_cant: float) -> float:
    """The rail inclination as a float, a slope within +-0.2 [-]."""
    return number("rail_cant", rail_cant, minimum=-0.2, maximum=0.2)


def _second_points(g: np.ndarray, i0: np.ndarray, wheel_y: np.ndarray, tolerance: float):
    """Second local minimum per row: (has, index) with gap <= tolerance, >= _SEPARATION from i0."""
    minima = _local_minima(g)
    far = np.abs(wheel_y[None, :] - wheel_y[i0][:, None]) > _SEPARATION
    cand = np.where(minima & far, g, np.inf)
    j = np.argmin(cand, axis=1)
    best = cand[np.arange(g.shape[0]), j]
    # A distinct contact needs the gap to rise between the two minima (not a flat, conformal plateau).
    has = np.zeros(g.shape[0], dtype=bool)
    for row in np.flatnonzero(best <= tolerance):
        a, b = sorted((int(i0[row]), int(j[row])))
        has[row] = g[row, a:b + 1].max() > best[row] + 1e-7
    return has, j


def contact_table(wheel: Profile, rail: Profile, gauge: float = 1.435, flange_back: float = 1.360,
                  rail_cant: float = 1.0 / 40.0, wheel_radius: float = 0.42,
                  y_range=(-0.015, 0.015, 5e-5), *, flange_back_to_taping: float = 0.070,
                  second_point_tolerance: float = 1e-4) -> ContactTable:
    """Rigid-wheelset contact table of a wheel profile on two inclined rails.

    Parameters
    ----------
    wheel : Profile  Wheel profile (both wheels; the right one mirrored).
    rail : Profile  Upright rail profile (both rails); inclined here by ``rail_cant``. Pass an already
        inclined profile with ``rail_cant=0``.
    gauge : float  Track gauge [m], measured 14 mm below the top of rail (EN 13848-1).
    flange_back : float  Distance between the wheels' flange backs [m].
    rail_cant : float  Rail inclination [-] towards the track centre (1/40).
    wheel_radius : float  Nominal rolling radius at the taping line [m].
    y_range : (start, stop, step)  Wheelset lateral displacements [m], stop included.
    flange_back_to_taping : float  Flange back to taping line (the wheel profile's origin) [m].
    second_point_tolerance : float  Largest gap [m] of a second local gap minimum reported as a
        two-point contact (default 0.1 mm, see the module docstring).

    Returns
    -------
    ContactTable
    """
    _check_profiles(wheel, rail)
    gauge = positive("gauge", gauge, "m")
    flange_back = positive("flange_back", flange_back, "m")
    wheel_radius = positive("wheel_radius", wheel_radius, "m")
    flange_back_to_taping = positive("flange_back_to_taping", flange_back_to_taping, "m")
    tol = nonnegative("second_point_tolerance", second_point_tolerance, "m")
    cant = _rail_cant(rail_cant)
    if flange_back >= gauge:
        raise ValueError(f"flange_back ({flange_back} m) must be smaller than gauge ({gauge} m)")
    y = _y_grid(y_range)

    laid = incline(rail, cant)
    offset = rail_lateral_offset(laid, gauge)
    taping_half = 0.5 * flange_back + flange_back_to_taping
    ws = _Wheelset(_Sampled.build(wheel, laid), offset, taping_half, wheel_radius)

    roll = _solve_roll(ws, y)
    gap_left, _, wy_l, ry_l = ws.minimum(y, roll)
    gap_right, _, wy_r, ry_r = ws.minimum(-y, -roll)
    axle_height = -0.5 * (gap_left + gap_right)

    sides = []
    for sign, wy, ry in ((1.0, wy_l, ry_l), (-1.0, wy_r, ry_r)):
        ys, rolls = sign * y, sign * roll
        n = y.size
        has = np.zeros(n, dtype=bool)
        gap2 = np.full(n, np.nan)
        wy2 = np.full(n, np.nan)
        for a in range(0, n, _CHUNK):
            sl = slice(a, a + _CHUNK)
            g = ws.gap_grid(ys[sl], rolls[sl]) + axle_height[sl, None]
            i0 = np.argmin(g, axis=1)
            h, j = _second_points(g, i0, ws.s.wheel_y, tol)
            has[sl] = h
            w2 = ws.s.wheel_y[j] + _parabolic_offset(g, j) * _WHEEL_STEP
            wy2[sl] = np.where(h, w2, np.nan)
        ry2 = np.full(n, np.nan)
        if has.any():
            g2, _, r2 = ws.point(ys[has], rolls[has], wy2[has])
            gap2[has] = np.maximum(g2 + axle_height[has], 0.0)
            ry2[has] = r2
        sides.append(_points(wheel, laid, wheel_radius, wy, ry, has, gap2, wy2, ry2))

    logger.debug("contact_table %s on %s: %d displacements", wheel.name, laid.name, y.size)
    return ContactTable(y=y, left=sides[0], right=sides[1], roll=roll, axle_height=axle_height,
                        wheel_name=wheel.name, rail_name=laid.name, gauge=gauge, flange_back=flange_back,
                        rail_cant=cant, wheel_radius=wheel_radius, rail_offset=offset,
                        second_point_tolerance=tol, flange_back_to_taping=flange_back_to_taping,
                        wheel_profile=wheel, rail_profile=laid)


def _points(wheel, rail, r0, wy, ry, has, gap2, wy2, ry2) -> ContactPoints:
    def props(wyv, ryv):
        return (r0 - wheel.height(wyv), np.arctan(rail.slope(ryv)), -rail.curvature(ryv),
                wheel.curvature(wyv))

    r1, a1, kr1, kw1 = props(wy, ry)
    r2 = np.full(wy.size, np.nan)
    a2, kr2, kw2 = r2.copy(), r2.copy(), r2.copy()
    if has.any():
        r2[has], a2[has], kr2[has], kw2[has] = props(wy2[has], ry2[has])
    return ContactPoints(rail_y=ry, wheel_y=wy, rolling_radius=r1, contact_angle=a1, rail_curvature=kr1,
                         wheel_curvature=kw1, has_second=has, gap_2=gap2, rail_y_2=ry2, wheel_y_2=wy2,
                         rolling_radius_2=r2, contact_angle_2=a2, rail_curvature_2=kr2,
                         wheel_curvature_2=kw2)


# --------------------------------------------------------------------------------------------------
# Per-wheel lookup for penetration-based (elastic) contact
# --------------------------------------------------------------------------------------------------
_LOOKUP_FIELDS = ("height_offset", "rail_y", "wheel_y", "rolling_radius", "contact_angle", "curvature_A",
                  "curvature_B")


@dataclass(frozen=True, eq=False)
class WheelRailLookup:
    """Contact geometry of one wheel over one rail, tabulated on a uniform grid of lateral offsets.

    ``dy`` [m] is the lateral position of the wheel profile origin (taping line) in the rail profile's
    side-local frame (positive towards the field side): for a wheelset with lateral displacement ``y``
    (track frame, + left), ``dy = taping_half + y - rail_offset`` on the left and
    ``dy = taping_half - y - rail_offset`` on the right (``rail_offset`` from :func:`rail_lateral_offset`,
    ``taping_half`` = flange_back / 2 + 0.070 m). The wheel is not rolled relative to the rail (an
    approximation: wheelset roll of a few mrad tilts the contact by that angle).

    For point k (0 = tread side, 1 = flange side; shape ``(2, n)`` arrays):

    * ``height_offset[k]`` [m]: height of the wheel reference point (profile origin, i.e. the lowest point
      of the nominal rolling circle) in the rail frame at which point k just touches. With the wheel
      reference at height ``h`` the vertical penetration is ``delta_v = height_offset[k] - h`` and the
      normal penetration ``delta = delta_v * cos(contact_angle[k])`` (first order in delta: the vertical
      approach projected on the contact normal, contact point shift with load neglected).
    * ``rail_y``, ``wheel_y`` [m]: contact point in the profiles' frames; ``rolling_radius`` [m];
      ``contact_angle`` [rad] (module docstring); ``wheel_curvature``, ``rail_curvature`` [1/m]
      (convexities); ``curvature_A``, ``curvature_B`` [1/m]: Hertz coefficients from
      :func:`hertz_curvatures`, clamped to at least :data:`MIN_CURVATURE_COEFFICIENT` where ``conformal``.
    * ``exists[k]``: the gap has a local minimum for slot k at that offset. Where it has not,
      ``height_offset`` is :data:`NO_CONTACT_HEIGHT` (-1 m, never in contact) and the other fields copy
      the other slot (finite values keep interpolation NaN-free).

    Slot assignment: the wheel profile is divided at ``flange_split``; point 0 is the lowest local
    minimum of the gap on the tread side, point 1 the lowest on the flange side (only true local
    minima count, so a region whose lowest gap is at its boundary has no point). Two minima on the same
    side (the nearly conformal S1002 tread on an R300 crown has two, microns apart in gap) are reduced
    to the lower one, so ``height_offset[k]`` stays continuous in ``dy`` while the contact position may
    jump, as it does in the rigid table.
    """

    dy: np.ndarray
    height_offset: np.ndarray
    rail_y: np.ndarray
    wheel_y: np.ndarray
    rolling_radius: np.ndarray
    contact_angle: np.ndarray
    wheel_curvature: np.ndarray
    rail_curvature: np.ndarray
    curvature_A: np.ndarray
    curvature_B: np.ndarray
    exists: np.ndarray
    conformal: np.ndarray
    wheel_name: str
    rail_name: str
    rail_cant: float
    wheel_radius: float
    _packed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        packed = np.stack([getattr(self, name) for name in _LOOKUP_FIELDS])  # (n_fields, 2, n)
        # One contiguous row of all fields per grid node, so interpolation gathers 2 rows per query.
        rows = np.ascontiguousarray(packed.reshape(-1, self.dy.size).T)      # (n, n_fields * 2)
        object.__setattr__(self, "_packed", rows)

    @property
    def step(self) -> float:
        """Grid spacing of ``dy`` [m]."""
        return float(self.dy[1] - self.dy[0])

    def interpolate(self, dy) -> dict[str, np.ndarray]:
        """Linear interpolation at offsets ``dy`` [m] (array), by index arithmetic on the uniform grid.

        Returns a dict ``field -> array of shape (2, len(dy))`` for the fields ``height_offset, rail_y,
        wheel_y, rolling_radius, contact_angle, curvature_A, curvature_B``. Offsets outside the table
        raise ``ValueError`` (a wheel that far off its rail is a derailment or a too-short table, not
        something to extrapolate).
        """
        x = np.asarray(dy, dtype=float).reshape(-1)
        n = self.dy.size
        u = (x - self.dy[0]) * (1.0 / (self.dy[1] - self.dy[0]))
        if x.size and not (u.min() >= -1e-9 and u.max() <= n - 1 + 1e-9):
            bad = x[~((u >= -1e-9) & (u <= n - 1 + 1e-9))][0]
            raise ValueError(f"lateral offset dy={bad} m outside the lookup table "
                             f"[{self.dy[0]}, {self.dy[-1]}] m")
        i = np.minimum(u.astype(np.intp), n - 2)  # u >= -1e-9 truncates to 0; np.clip is ~5x slower
        w = (u - i)[:, None]
        rows = self._packed
        values = (rows[i] * (1.0 - w) + rows[i + 1] * w).T.reshape(len(_LOOKUP_FIELDS), 2, x.size)
        return dict(zip(_LOOKUP_FIELDS, values, strict=True))


def _lookup_grid(dy) -> np.ndarray:
    if isinstance(dy, tuple) and len(dy) == 3:
        return _y_grid(dy)
    grid = np.asarray(dy, dtype=float)
    if grid.ndim != 1 or grid.size < 2:
        raise ValueError("dy must be (start, stop, step) or a 1-D array of at least 2 offsets [m]")
    if not np.all(np.isfinite(grid)):
        raise ValueError("dy must be finite")
    steps = np.diff(grid)
    if np.any(steps <= 0.0) or np.ptp(steps) > 1e-9 * max(abs(steps[0]), 1e-12) + 1e-15:
        raise ValueError("dy must be uniformly spaced and increasing (interpolate uses index arithmetic)")
    return grid


def wheel_rail_lookup(wheel: Profile, rail: Profile, rail_cant: float = 1.0 / 40.0,
                      wheel_radius: float = 0.42, dy=(-0.030, 0.030, 2.5e-5), *,
                      flange_split: float = -0.026) -> WheelRailLookup:
    """Per-wheel contact lookup table for penetration-based elastic contact (see :class:`WheelRailLookup`).

    Parameters
    ----------
    wheel : Profile  Wheel profile.
    rail : Profile  Upright rail profile, inclined here by ``rail_cant`` (pass ``rail_cant=0`` for an
        already inclined profile).
    rail_cant : float  Rail inclination [-] towards the track centre.
    wheel_radius : float  Nominal rolling radius at the wheel profile origin [m].
    dy : (start, stop, step) or array  Uniform grid of lateral offsets [m]; the default covers a centred
        wheelset on 1435 / 1360 mm (dy ~ -3.0 mm) to beyond flange contact either way.
    flange_split : float  Wheel profile lateral coordinate [m] dividing the tread (y >= split) from the
        flange side; default -26 mm, the S1002 boundary between the tread (section B) and the flange root
        (section C) of EN 13715. Give the equivalent point for other wheels.
    """
    _check_profiles(wheel, rail)
    wheel_radius = positive("wheel_radius", wheel_radius, "m")
    cant = _rail_cant(rail_cant)
    grid = _lookup_grid(dy)
    laid = incline(rail, cant)
    s = _Sampled.build(wheel, laid)
    n = grid.size

    slot_wy = np.full((2, n), np.nan)     # wheel_y of the tread (0) and flange (1) points
    flange_side = s.wheel_y < flange_split
    for a in range(0, n, _CHUNK):
        sl = slice(a, a + _CHUNK)
        g = s.wheel_z[None, :] - s.rail_height_grid(s.wheel_y[None, :] + grid[sl, None])
        if not np.all(np.any(np.isfinite(g), axis=1)):
            bad = grid[sl][~np.any(np.isfinite(g), axis=1)][0]
            raise ValueError(f"wheel does not overlap the rail at lateral offset dy={bad:.4f} m")
        minima = _local_minima(g)
        for k, region in enumerate((~flange_side, flange_side)):
            cand = np.where(minima & region[None, :], g, np.inf)
            j = np.argmin(cand, axis=1)
            found = np.isfinite(cand[np.arange(g.shape[0]), j])
            wy = s.wheel_y[j] + _parabolic_offset(g, j) * _WHEEL_STEP
            slot_wy[k, sl] = np.where(found, wy, np.nan)

    def evaluate(wy: np.ndarray, offsets: np.ndarray):
        ry = wy + offsets
        zw = wheel.height(wy)
        return (laid.height(ry) - zw, ry, wheel_radius - zw, np.arctan(laid.slope(ry)),
                wheel.curvature(wy), -laid.curvature(ry))

    exists = np.isfinite(slot_wy)
    filled = np.where(exists, slot_wy, slot_wy[::-1])  # a missing slot copies the other one
    fields = [np.empty((2, n)) for _ in range(6)]
    for k in range(2):
        values = evaluate(filled[k], grid)
        for f_arr, v in zip(fields, values, strict=True):
            f_arr[k] = v
    height, ry, radius, angle, kw, kr = fields
    height = np.where(exists, height, NO_CONTACT_HEIGHT)
    a_coef, b_coef = hertz_curvatures(radius, angle, kw, kr)
    conformal = (a_coef < MIN_CURVATURE_COEFFICIENT) | (b_coef < MIN_CURVATURE_COEFFICIENT)
    if np.any(conformal & exists):
        logger.info("wheel_rail_lookup %s on %s: %d of %d existing points conformal (A or B < %g 1/m), "
                    "clamped", wheel.name, laid.name, int(np.sum(conformal & exists)), int(exists.sum()),
                    MIN_CURVATURE_COEFFICIENT)
    a_coef = np.maximum(a_coef, MIN_CURVATURE_COEFFICIENT)
    b_coef = np.maximum(b_coef, MIN_CURVATURE_COEFFICIENT)
    return WheelRailLookup(dy=grid, height_offset=height, rail_y=ry, wheel_y=filled, rolling_radius=radius,
                           contact_angle=angle, wheel_curvature=kw, rail_curvature=kr, curvature_A=a_coef,
                           curvature_B=b_coef, exists=exists, conformal=conformal, wheel_name=wheel.name,
                           rail_name=laid.name, rail_cant=cant, wheel_radius=wheel_radius)


# --------------------------------------------------------------------------------------------------
# Plot
# --------------------------------------------------------------------------------------------------
def plot_contact_table(table: ContactTable, path) -> None:
    """Figure of a contact table: Delta r(y), contact angles, and contact positions on the profiles.

    Parameters
    ----------
    table : ContactTable  Result of :func:`contact_table`.
    path : str or Path  Output image file (format from the suffix, e.g. ``.png``).
    """
    # Agg canvas on a bare Figure: no pyplot state and no global backend switch in the caller's session.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    y_mm = table.y * 1e3
    fig = Figure(figsize=(11, 8))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 2)
    ax = axes[0, 0]
    ax.plot(y_mm, table.rolling_radius_difference * 1e3, "k-", lw=1.2)
    ax.set_xlabel("wheelset lateral displacement y [mm]")
    ax.set_ylabel("rolling radius difference r_L - r_R [mm]")
    try:
        lam = table.equivalent_conicity(0.003)
        ax.set_title(f"{table.wheel_name} / {table.rail_name}: lambda_e(3 mm) = {lam:.3f}")
    except ValueError:
        ax.set_title(f"{table.wheel_name} / {table.rail_name}")
    ax.grid(True, alpha=0.3)

    ax = axes[0, 1]
    ax.plot(y_mm, np.degrees(table.left.contact_angle), "b-", lw=1, label="left")
    ax.plot(y_mm, np.degrees(table.right.contact_angle), "r-", lw=1, label="right")
    for pts, c in ((table.left, "b"), (table.right, "r")):
        ax.plot(y_mm[pts.has_second], np.degrees(pts.contact_angle_2[pts.has_second]), c + ".", ms=3)
    ax.set_xlabel("y [mm]")
    ax.set_ylabel("contact angle [deg] (dots: second point)")
    ax.legend()
    ax.grid(True, alpha=0.3)

    ax = axes[1, 0]
    sc = ax.scatter(table.left.wheel_y * 1e3, table.left.rail_y * 1e3, c=y_mm, s=4, cmap="viridis")
    ax.scatter(table.left.wheel_y_2 * 1e3, table.left.rail_y_2 * 1e3, c=y_mm, s=4, cmap="viridis",
               marker="x")
    fig.colorbar(sc, ax=ax, label="y [mm]")
    ax.set_xlabel("left wheel contact position (profile y) [mm]")
    ax.set_ylabel("left rail contact position (profile y) [mm]")
    ax.grid(True, alpha=0.3)

    ax = axes[1, 1]
    wheel, laid = table.wheel_profile, table.rail_profile
    i0 = int(np.argmin(np.abs(table.y)))
    wheel_base = table.axle_height[i0] - table.wheel_radius   # wheel reference height, centred wheelset
    # Rail profile coordinates in the frame of the centred left wheel: y_wheel = y_rail + offset.
    offset = table.rail_offset - (0.5 * table.flange_back + table.flange_back_to_taping)
    yw, zw = wheel.sample(1e-4)
    yr, zr = laid.sample(1e-4)
    ax.plot((yr + offset) * 1e3, zr * 1e3, "k-", lw=1, label=f"{laid.name} (left, centred wheelset)")
    ax.plot(yw * 1e3, (zw + wheel_base) * 1e3, "g-", lw=1, label=wheel.name)
    ax.plot(table.left.wheel_y * 1e3, (wheel.height(table.left.wheel_y) + wheel_base) * 1e3, "m.", ms=2,
            label="wheel contact points")
    ax.plot((table.left.rail_y + offset) * 1e3, laid.height(table.left.rail_y) * 1e3, "c.", ms=2,
            label="rail contact points")
    ax.set_xlabel("lateral position in the left wheel frame [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
