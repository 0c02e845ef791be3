"""Contact tables: the wheel-rail lookup and the track alignment resampled on uniform grids for the kernels.

Owns what the compiled contact kernels (``contact.kernels``) read instead of geometry: ``ContactTables``
(per side, per contact point and per lateral offset dy: the lookup's contact geometry with the Hertz and
Kalker constants, ``GEOMETRY_FIELDS``), ``TrackTable`` (the alignment on a uniform arc-length grid) and
the resampled rail vertical profile (``rail_profile_table``).

* The wheel-rail lookup (``contact.geometry.wheel_rail_lookup``) gives, per dy, the contact height
  ``height_offset`` whose difference to the wheel's height is the vertical approach.  The kernels
  interpolate it by C1 cubic Hermite from the node heights and the node slopes ``height_slope``
  (``_height_slope``: centred differences), and take the contact angle as its slope, ``gamma =
  atan(d height_offset / d dy)`` (envelope theorem: the derivative of the contact height with the
  wheel's shift is the slope of the common tangent), so that the normal force is the gradient of a
  potential of the approach.  Where the flange-side point jumps from the flange root to the flank, the
  two regions are carried as two points (``_split_flange_jumps``).
* Hertz and Kalker constants are tabulated over dy once: ``contact.hertz.penetration_coefficients``
  (k_H, alpha, beta with N = k_H delta^1.5, a = alpha delta^0.5, b = beta delta^0.5; Johnson 1985,
  Sec. 4.2) and ``contact.kalker.coefficients`` of a/b = alpha/beta (independent of the approach for
  fixed curvatures).
* The track frame at a wheel comes from a table of the alignment at 5 mm spacing (cubic Hermite in the
  position and heading, linear in curvature and cant angle, ``contact.kernels.track_point``; error far
  below 1 um except within one 5 mm cell at a cant-ramp kink, where the linear cant interpolation is
  exact anyway because the cant is piecewise linear in s).

Units SI (m, rad, N, Pa).  Side 0 is the left rail, 1 the right; point 0 the tread, 1 the flange side.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contact import geometry, hertz, kalker, profiles
from contact.geometry import NO_CONTACT_HEIGHT
from quantities import finite, positive

__all__ = [
    "GEOMETRY_FIELDS",
    "N_GEOMETRY",
    "EXISTS_THRESHOLD",
    "FLANGE_JUMP",
    "FLANGE_JUMP_WINDOW",
    "TrackTable",
    "ContactTables",
    "track_table",
    "contact_tables",
    "build_contact_tables",
    "rail_profile_table",
]

#: height_offset values below this mark a contact point that does not exist at that offset [m]
#: (``NO_CONTACT_HEIGHT`` = -1 m, from ``contact.geometry``, is what the tables store there).
EXISTS_THRESHOLD = -0.5

#: Per dy, per side and point, the tabulated geometry and contact constants (``ContactTables.data``).
GEOMETRY_FIELDS = ("height_offset", "rail_y", "wheel_y", "rolling_radius", "contact_angle",
                   "hertz_k", "hertz_alpha", "hertz_beta", "c11", "c22", "c23", "height_slope")
(G_HEIGHT, G_RAIL_Y, G_WHEEL_Y, G_RADIUS, G_ANGLE, G_K, G_ALPHA, G_BETA, G_C11, G_C22, G_C23,
 G_SLOPE) = range(12)
N_GEOMETRY = len(GEOMETRY_FIELDS)

#: Columns of ``TrackTable.data``.
T_X, T_Y, T_HEADING, T_CURVATURE, T_CANT = range(5)


@dataclass(frozen=True)
class TrackTable:
    """The alignment sampled on a uniform arc-length grid for the compiled kernel.

    s0 : float  First arc length [m]. ds : float  Spacing [m].
    data : ndarray (n, 5)  Columns x, y [m], heading [rad], curvature [1/m], cant angle [rad].
    """

    s0: float
    ds: float
    data: np.ndarray

    @property
    def s_end(self) -> float:
        """Last tabulated arc length [m]."""
        return self.s0 + self.ds * (self.data.shape[0] - 1)


def track_table(alignment, s_start: float, s_end: float, ds: float = 0.005) -> TrackTable:
    """Sample an ``Alignment`` for the kernel between s_start and s_end (inclusive) [m].

    alignment : track_models.alignment.Alignment  The track.
    s_start, s_end : float  Range [m], s_end > s_start (extrapolation beyond the alignment's own
        ends follows the alignment's rules).
    ds : float  Spacing [m] (default 5 mm; module docstring for the accuracy).
    """
    for name, value in (("s_start", s_start), ("s_end", s_end), ("ds", ds)):
        finite(name, value, "m")
    if not s_end > s_start:
        raise ValueError(f"s_end must exceed s_start, got s_start={s_start!r} m, s_end={s_end!r} m")
    positive("ds", ds, "m")
    n = int(math.ceil((s_end - s_start) / ds)) + 1
    s = s_start + ds * np.arange(n)
    xy = alignment.position(s)
    data = np.empty((n, 5))
    data[:, T_X] = xy[:, 0]
    data[:, T_Y] = xy[:, 1]
    data[:, T_HEADING] = alignment.heading(s)
    data[:, T_CURVATURE] = alignment.curvature(s)
    data[:, T_CANT] = alignment.cant_angle(s)
    return TrackTable(float(s_start), float(ds), np.ascontiguousarray(data))


@dataclass(frozen=True)
class ContactTables:
    """Per-side wheel-rail lookups resampled on one uniform dy grid with the Hertz and Kalker constants.

    dy0 : float  First lateral offset [m]. ddy : float  Spacing [m].
    data : ndarray (2 sides, 2 points, N_GEOMETRY, n)  Fields ``GEOMETRY_FIELDS``; side 0 left, 1 right;
        point 0 tread, 1 flange; a missing point has height_offset = NO_CONTACT_HEIGHT.
    taping_half : float  Lateral distance of each taping line from the wheelset centre [m].
    wheel_radius : float  Nominal rolling radius at the taping line [m].
    rail_offset : float  Distance from the track centre line to each rail profile's origin [m]
        (``contact.geometry.rail_lateral_offset``); the lookup's dy is the taping-line position in the
        rail's side-local frame, ``dy = taping_half + y - rail_offset`` (left) for a wheelset shift y.
    """

    dy0: float
    ddy: float
    data: np.ndarray
    taping_half: float
    wheel_radius: float
    rail_offset: float

    @property
    def dy_centred(self) -> float:
        """Lookup offset of a centred wheelset, taping_half - rail_offset [m]."""
        return self.taping_half - self.rail_offset

    @property
    def dy_end(self) -> float:
        """Largest tabulated offset [m]."""
        return self.dy0 + self.ddy * (self.data.shape[-1] - 1)

    @property
    def dy_grid(self) -> np.ndarray:
        """The tabulated offsets dy0 + ddy k, k = 0 .. n - 1 [m]."""
        return self.dy0 + self.ddy * np.arange(self.data.shape[-1])

    def height_centred(self) -> float:
        """height_offset of the left tread point at the centred offset ``dy_centred`` [m] (linear
        interpolation on ``dy_grid``): where a centred wheelset's taping circle touches the rail."""
        return float(np.interp(self.dy_centred, self.dy_grid, self.data[0, 0, G_HEIGHT]))

    def flange_angle_grid(self) -> np.ndarray:
        """Contact angle of the left wheel's flange-side point on ``dy_grid`` [rad]: atan of the
        height_offset slope (the kernels' contact angle), -inf where that point does not exist."""
        exists = self.data[0, 1, G_HEIGHT] > EXISTS_THRESHOLD
        return np.where(exists, np.arctan(self.data[0, 1, G_SLOPE]), -np.inf)

    def static_penetration(self, wheel_load: float) -> float:
        """Vertical approach of a centred wheel (dy = 0, tread) carrying ``wheel_load`` vertically [m].

        wheel_load : float  Vertical load per wheel [N], > 0.  Solves N cos(gamma) = Q with
        N = k_H (delta_v cos gamma)^1.5 at the centred offset (left side, tread).
        """
        positive("wheel_load", wheel_load, "N")
        u = (self.dy_centred - self.dy0) / self.ddy
        j = int(math.floor(u))
        f = u - j
        row = self.data[0, 0]
        k = (1 - f) * row[G_K, j] + f * row[G_K, j + 1]
        gamma = (1 - f) * row[G_ANGLE, j] + f * row[G_ANGLE, j + 1]
        normal = wheel_load / math.cos(gamma)
        delta_n = (normal / k) ** (2.0 / 3.0)
        return delta_n / math.cos(gamma)


def _lookup_grid(lookup) -> np.ndarray:
    for name in ("dy", "y", "offset"):
        if hasattr(lookup, name):
            return np.asarray(getattr(lookup, name), dtype=float)
    raise ValueError(f"wheel-rail lookup {type(lookup).__name__} has no dy grid attribute ('dy')")


#: A contact point that jumps this far across the wheel profile between two lookup offsets is a jump
#: between two separate contact regions (S1002: flange root at -34 mm -> flange flank at -38.5 mm) [m].
FLANGE_JUMP = 1.5e-3
#: Offsets before such a jump over which the flank point is continued backwards [m], and after it over
#: which the root point is continued (function _split_flange_jumps).
FLANGE_JUMP_WINDOW = (0.25e-3, 3.0e-3)


def _split_flange_jumps(slots, step: float, jump: float = FLANGE_JUMP, window=FLANGE_JUMP_WINDOW) -> None:
    """Turn a jump of the flange-side point between two contact regions into a two-point contact.

    The lookup keeps one point per side of the wheel profile (tread / flange side) and, of two minima on
    the same side, the lower: where the flange-side contact jumps from the flange root (~38 deg) to the
    flank (70 deg) its height_offset has a sharp concave kink, the contact normal flips by ~30 deg within
    25 um of lateral offset and a wheel pressed into that corner chatters (measured: wheel loads of
    7-580 kN within 10 steps and wheel lift, R = 60-150 m).  In reality both regions touch there, each
    with its own Hertz patch (two-point contact).  Where the tread point does not exist near such a jump,
    the tread slot is free, so the root continues in slot 0 for ``window[1]`` after the jump (linearly
    extrapolated with its own slope, its other fields frozen) and the flank in slot 1 for ``window[0]``
    before it (extrapolated backwards likewise); both then carry load where both penetrate and the total
    force turns smoothly.  0.25 mm before the jump the flank is ~0.5 mm clear of the rail ((tan 70 -
    tan 38) x 0.25 mm), far out of contact.  The root must be continued much further: a wheel pressed
    hard into the flank (R = 60 m at 60 km/h: 0.5 mm vertical approach of the 70 deg flank) keeps
    carrying most of its vertical load on the root 0.3 mm past the jump; 3 mm covers the way to the
    flange-climb limit.  The frozen, linearly continued root is an approximation of a contact region
    whose true extent the one-slot-per-side lookup does not report.
    Modifies ``slots`` = [(values dict, exists bool array) for points 0, 1] in place and returns the
    hand-over nodes (where the root passes from slot 1 to slot 0), whose slopes must agree in both
    slots (a slope jump there is a force jump that modified Newton cannot converge across).
    """
    (tread, tread_exists), (flange, flange_exists) = slots
    n = flange_exists.size
    handovers = []
    m_before = max(1, int(round(window[0] / step)))
    m_after = max(1, int(round(window[1] / step)))
    wy = flange["wheel_y"]
    jumps = np.flatnonzero(flange_exists[:-1] & flange_exists[1:] & (np.abs(np.diff(wy)) > jump))
    for j in jumps:
        lo = j - m_before + 1  # [lo, j] before the jump
        hi = min(j + m_after, n - 3)  # [j + 1, hi] after it
        if lo < 4 or hi < j + 3 or np.any(tread_exists[lo - 4:hi + 3]):
            continue
        if not (np.all(flange_exists[lo - 3:j + 1]) and np.all(flange_exists[j + 1:j + 3])):
            continue
        h = flange["height_offset"]
        slope_before = (h[j] - h[j - 1]) / step
        slope_after = (h[j + 2] - h[j + 1]) / step
        # slot 0: the root over [lo - 2, hi] (itself up to j, extrapolated after it)
        nodes = np.arange(lo - 2, hi + 1)
        after = nodes > j
        for name in tread:
            tread[name][nodes] = np.where(after, flange[name][j], flange[name][nodes])
        tread["height_offset"][nodes] = np.where(after, h[j] + slope_before * (nodes - j) * step, h[nodes])
        tread_exists[nodes] = True
        # slot 1: the flank over [lo, j] extrapolated backwards; node lo - 1 left empty, so that no cell
        # interpolates between the root (before) and the flank (from lo on) in the same slot
        nodes = np.arange(lo, j + 1)
        for name in flange:
            if name != "height_offset":
                flange[name][nodes] = flange[name][j + 1]
        flange["height_offset"][nodes] = h[j + 1] + slope_after * (nodes - (j + 1)) * step
        flange["height_offset"][lo - 1] = NO_CONTACT_HEIGHT
        flange_exists[lo - 1] = False
        handovers.append(lo - 2)
    return handovers


def _height_slope(height: np.ndarray, exists: np.ndarray, ddy: float, fallback: np.ndarray) -> np.ndarray:
    """d(height_offset)/d(dy) [-] at the grid offsets: centred differences where both neighbours
    exist, one-sided at the ends of a point's range, ``fallback`` (tan of the contact angle) alone."""
    slope = np.array(fallback, dtype=float)
    left = np.zeros_like(exists)
    right = np.zeros_like(exists)
    left[1:] = exists[:-1]
    right[:-1] = exists[1:]
    h_left = np.roll(height, 1)
    h_right = np.roll(height, -1)
    both = exists & left & right
    slope[both] = (h_right[both] - h_left[both]) / (2.0 * ddy)
    only_right = exists & right & ~left
    slope[only_right] = (h_right[only_right] - height[only_right]) / ddy
    only_left = exists & left & ~right
    slope[only_left] = (height[only_left] - h_left[only_left]) / ddy
    return slope


def contact_tables(left, right, taping_half: float, wheel_radius: float, rail_offset: float,
                   young_modulus: float = 2.06e11, poisson_ratio: float = 0.28,
                   ddy: float | None = None) -> ContactTables:
    """Resample the left and right ``WheelRailLookup`` and add the Hertz and Kalker constants.

    left, right : contact.geometry.WheelRailLookup  Per-side lookups over dy (interface note): fields
        height_offset, rail_y, wheel_y, rolling_radius, contact_angle, curvature_A, curvature_B, each
        (2 points, n) over the lookup's dy grid.
    taping_half : float  Taping-line distance from the wheelset centre [m] (flange_back/2 + 0.070).
    wheel_radius : float  Nominal rolling radius r0 [m].
    rail_offset : float  Track centre line to rail profile origin [m] (``ContactTables.rail_offset``).
    young_modulus : float  E of wheel and rail steel [Pa]. poisson_ratio : float  nu [-].
    ddy : float or None  Spacing of the common uniform grid [m]; default the finest lookup spacing.

    Hertz: ``contact.hertz.penetration_coefficients(A, B)`` -> (k_H, alpha, beta) (Johnson 1985,
    Sec. 4.2); Kalker: ``contact.kalker.coefficients(alpha/beta, nu)`` (a/b is independent of the
    approach for fixed curvatures).
    """
    for name, value in (("taping_half", taping_half), ("wheel_radius", wheel_radius),
                        ("rail_offset", rail_offset)):
        positive(name, value, "m")
    grids = [_lookup_grid(lk) for lk in (left, right)]
    for g in grids:
        if g.ndim != 1 or g.size < 2 or np.any(np.diff(g) <= 0):
            raise ValueError("wheel-rail lookup dy grid must be 1-D and strictly increasing")
    lo = max(g[0] for g in grids)
    hi = min(g[-1] for g in grids)
    if ddy is None:
        ddy = float(min(np.min(np.diff(g)) for g in grids))
    n = int(math.floor((hi - lo) / ddy + 1e-9)) + 1
    dy = lo + ddy * np.arange(n)
    data = np.empty((2, 2, N_GEOMETRY, n))
    for side, (lk, grid) in enumerate(zip((left, right), grids, strict=True)):
        fields = {}
        for name in ("height_offset", "rail_y", "wheel_y", "rolling_radius", "contact_angle",
                     "curvature_A", "curvature_B"):
            value = np.asarray(getattr(lk, name), dtype=float)
            if value.shape != (2, grid.size):
                raise ValueError(f"lookup field {name} must have shape (2, {grid.size}), got {value.shape}")
            fields[name] = value
        slots = []
        for point in range(2):
            height = fields["height_offset"][point]
            exists = np.isfinite(height) & (height > EXISTS_THRESHOLD)
            # Where a point appears or disappears between two grid offsets (e.g. the contact jumping from
            # the tread to the flange root), the lookup has it at one end of the cell only; dropping it
            # over the whole cell would leave a 25 um band of offsets with NO contact at all. The point
            # is therefore extended by one grid cell with the values of its last existing offset.
            values = {name: np.array(v[point]) for name, v in fields.items()}
            grown = exists.copy()
            for shift in (1, -1):
                source = np.roll(exists, shift)
                if shift == 1:
                    source[0] = False
                else:
                    source[-1] = False
                add = source & ~grown
                j = np.flatnonzero(add)
                for name in values:
                    values[name][j] = values[name][j - shift]
                grown |= add
            slots.append((values, grown))
        handovers = _split_flange_jumps(slots, float(grid[1] - grid[0]))
        for point in range(2):
            values, exists = slots[point]
            ok = np.interp(dy, grid, exists.astype(float)) > 1.0 - 1e-9

            def resample(v, fill=0.0, exists=exists, grid=grid):
                v = np.where(exists, v, fill)
                return np.interp(dy, grid, v)

            height = values["height_offset"]
            h = np.where(ok, resample(height), NO_CONTACT_HEIGHT)
            gamma = resample(values["contact_angle"])
            radius = resample(values["rolling_radius"], wheel_radius)
            A = np.maximum(resample(values["curvature_A"], 1.0), 0.05)
            B = np.maximum(resample(values["curvature_B"], 1.0), 0.05)
            k_h, alpha, beta = hertz.penetration_coefficients(A, B, young_modulus, poisson_ratio)
            ratio = np.clip(alpha / beta, 0.05, 20.0)
            c11, c22, c23, _ = kalker.coefficients(ratio, poisson_ratio)
            row = data[side, point]
            row[G_SLOPE] = _height_slope(h, ok, ddy, np.tan(gamma))
            row[G_HEIGHT] = h
            row[G_RAIL_Y] = resample(values["rail_y"])
            row[G_WHEEL_Y] = resample(values["wheel_y"])
            row[G_RADIUS] = radius
            row[G_ANGLE] = gamma
            row[G_K] = np.where(ok, k_h, 0.0)
            row[G_ALPHA] = alpha
            row[G_BETA] = beta
            row[G_C11] = c11
            row[G_C22] = c22
            row[G_C23] = c23
        for j in handovers:
            # one slope for the root at its hand-over node, the centred difference across both slots
            u = (grid[j] - lo) / ddy
            jj = int(round(u))
            if abs(u - jj) < 1e-6 and 1 <= jj < n - 1:
                centred = (data[side, 0, G_HEIGHT, jj + 1] - data[side, 1, G_HEIGHT, jj - 1]) / (2.0 * ddy)
                data[side, 0, G_SLOPE, jj] = centred
                data[side, 1, G_SLOPE, jj] = centred
    tables = ContactTables(float(lo), float(ddy), np.ascontiguousarray(data), float(taping_half),
                           float(wheel_radius), float(rail_offset))
    if not lo <= tables.dy_centred <= hi:
        raise ValueError(f"the centred wheelset's offset {tables.dy_centred:.4f} m lies outside the lookup "
                         f"range [{lo:.4f}, {hi:.4f}] m")
    return tables


def rail_profile_table(profile):
    """(s0 [m], ds [m], z (n, 2) [m]) of a rail vertical profile on a uniform 1 mm grid, or an empty table.

    profile : (s_grid, z_left, z_right) [m], a ``track_models.irregularity.RailVerticalProfile`` (anything
        with ``as_tuple()``) or None (no profile: an empty table, z_r = 0 everywhere).
    """
    if profile is None:
        return 0.0, 1.0, np.zeros((0, 2))
    if hasattr(profile, "as_tuple"):  # track_models.irregularity.RailVerticalProfile
        profile = profile.as_tuple()
    try:
        s_grid, z_left, z_right = (np.asarray(a, dtype=float) for a in profile)
    except (TypeError, ValueError) as error:
        raise ValueError("rail_vertical_profile must be (s_grid [m], z_left [m], z_right [m])") from error
    if s_grid.ndim != 1 or s_grid.size < 2 or z_left.shape != s_grid.shape or z_right.shape != s_grid.shape:
        raise ValueError(f"rail_vertical_profile arrays must be 1-D of equal length >= 2, got shapes "
                         f"{s_grid.shape}, {z_left.shape}, {z_right.shape}")
    if not (np.all(np.isfinite(s_grid)) and np.all(np.isfinite(z_left)) and np.all(np.isfinite(z_right))):
        raise ValueError("rail_vertical_profile must not contain NaN or inf")
    if np.any(np.diff(s_grid) <= 0):
        raise ValueError("rail_vertical_profile s_grid must be strictly increasing")
    ds = 1e-3
    n = int(math.floor((s_grid[-1] - s_grid[0]) / ds + 1e-9)) + 1
    s = s_grid[0] + ds * np.arange(n)
    z = np.column_stack([np.interp(s, s_grid, z_left), np.interp(s, s_grid, z_right)])
    return float(s_grid[0]), ds, np.ascontiguousarray(z)


def build_contact_tables(wheel, rail, rail_inclination: float = 1.0 / 40.0, gauge: float = 1.435,
                         wheel_radius: float = 0.42, flange_back: float = 1.360,
                         flange_back_to_taping: float = 0.070, young_modulus: float = 2.06e11,
                         poisson_ratio: float = 0.28, dy=(-0.030, 0.030, 2.5e-5)) -> ContactTables:
    """``ContactTables`` of a wheel profile on an (upright) rail profile laid with ``rail_inclination``.

    wheel, rail : contact.profiles.Profile  Profiles (the same for both sides).
    rail_inclination : float  Rail cant towards the track centre [-] (1/40).
    gauge : float  Track gauge [m]. wheel_radius : float  r0 [m]. flange_back : float  [m].
    flange_back_to_taping : float  Flange back to taping line [m].
    young_modulus : float  [Pa]. poisson_ratio : float  [-].
    dy : (start, stop, step)  Lookup grid of the taping line in the rail frame [m].
    """
    lookup = geometry.wheel_rail_lookup(wheel, rail, rail_cant=rail_inclination, wheel_radius=wheel_radius,
                                        dy=dy)
    offset = geometry.rail_lateral_offset(profiles.incline(rail, rail_inclination), gauge)
    taping_half = 0.5 * flange_back + flange_back_to_taping
    return contact_tables(lookup, lookup, taping_half=taping_half, wheel_radius=wheel_radius,
                          rail_offset=offset, young_modulus=young_modulus, poisson_ratio=poisson_ratio)
