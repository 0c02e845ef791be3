"""Kik-Piotrowski (KP) non-elliptic normal wheel/rail contact: virtual penetration, strip pressures, tables.

The paper (Sec. 3.3) runs its vehicle model in Universal Mechanism with "the KIK-Piotrowski contact model
[65]" for the normal contact and FASTSIM for the tangential contact. This module is that normal model, an
alternative to the Hertz ellipse of :mod:`contact.hertz`.

Sources
-------
* Kik, W. & Piotrowski, J. (1996) 'A fast, approximate method to calculate normal load at contact between
  wheel and rail and creep forces during rolling', Proc. 2nd Mini-Conf. on Contact Mechanics and Wear of
  Rail/Wheel Systems, Budapest.
* Piotrowski, J. & Kik, W. (2008) 'A simplified model of wheel/rail contact mechanics for non-Hertzian
  problems and its application in rail vehicle dynamic simulations', Vehicle System Dynamics 46:27-48
  (below "PK08").

Neither paper's text was available to this project. The formulas below are those documented by the
open-source implementation of PK08 by R. Skrypnyk (GitHub ``bytebunny/piotrowski-kik_model``,
``lib/pkmodellib.py``), which names the equations it evaluates ("interpenetration function ... eq. 7",
"maximum pressure ... eq. 13"). Equation numbers cited here as "PK08 Eq. (n)" are therefore those quoted
by that implementation. The closed forms for the strip integrals and for the elliptic case were derived
here; the tests check them against numerical quadrature and Hertz.

Model
-----
Coordinates in the contact tangent plane: x rolling direction, y lateral, origin at the geometric
(rigid) contact point where the undeformed gap is smallest. The gap is
``h(x, y) = h(y) + A(y) x**2`` with ``h(y) >= 0`` the lateral separation of the profiles measured along
the contact normal, ``h(0) = 0``, and ``A(y) = cos(contact_angle) / (2 r(y))`` the wheel's contribution
along the rolling circle of radius r(y) (the rail is straight in x; the same A as
:func:`contact.geometry.hertz_curvatures`).

1. Virtual penetration (PK08 Eq. 7, Kik & Piotrowski 1996): the contact patch is the region where the
   bodies, moved together by ``eps * delta`` instead of the real penetration delta, would overlap:
   ``g(y) = eps * delta - h(y) > 0`` and ``|x| < x_l(y) = sqrt(g(y) / A(y))``. Reading chosen: the patch
   is every part of the sampled separation with g > 0, taken together as one patch whose contact
   condition (3.) is applied at the geometric point; a second basin of the gap (the nearly conformal
   S1002 tread has two, microns apart) then joins the patch continuously as delta grows. The referenced
   implementation instead solves every separate region on its own, which makes the load jump when
   two regions connect. Distinct contact points (tread and flange) are kept apart by :func:`kp_table`,
   which splits the profiles at the ridge of the gap between them.
   ``eps = 0.55`` (:data:`DEFAULT_EPSILON`) is the published value (Kik & Piotrowski 1996, the
   implementation's ``penetration_reduction_factor = 0.55``). Hertz correspondence, derived here: for a
   circular gap (A = B) eps = 1/2 reproduces Hertz exactly (patch radius sqrt(R delta)); for elongated
   gaps the eps giving Hertz's load rises to 0.52 (B/A = 10) and 0.56 (B/A = 50), so 0.55 is a
   compromise over the wheel/rail range of B/A.
2. Pressure, semi-elliptic along x in every strip (PK08; the implementation's ``maxPressure``):
   ``p(x, y) = p0 * sqrt(x_l(y)**2 - x**2) / x_l(0)``, i.e. the peak of strip y is ``p0 x_l(y)/x_l(0)``.
   For a quadratic gap this is exactly the Hertz semi-ellipsoid on the patch. Reading chosen: the
   strip peak scales with x_l(y) (which for constant A is ``sqrt(g(y)/g(0))``), not linearly with g(y).
3. Load (PK08 Eq. 13): the normal surface displacement of the two half-spaces (Boussinesq, identical
   materials, ``1/E* = 2 (1 - nu**2)/E``) at the contact point must equal the real penetration delta:
   ``delta = 1/(pi E*) * integral p / sqrt(x**2 + y**2) dA``, which gives

       p0 = pi E* delta x_l(0) / D,      N = pi E* delta * Num / D,
       Num = integral integral sqrt(x_l**2 - x**2) dx dy = (pi/2) integral x_l(y)**2 dy,
       D   = integral integral sqrt(x_l**2 - x**2) / sqrt(x**2 + y**2) dx dy.

   Inner integral of D in closed form (derived here; DLMF 19.25.1 for R_D):
   ``int_{-L}^{L} sqrt(L**2 - x**2)/sqrt(x**2 + y**2) dx = 2 s (K(m) - E(m))
   = (2 L**2 / (3 s)) R_D(0, y**2/s**2, 1)`` with ``s = sqrt(L**2 + y**2)``, ``m = L**2/s**2``; the R_D
   form has no cancellation. It has a logarithmic singularity at y = 0, which is integrated over each
   strip by product integration: ``-2 L ln|y|`` exactly, the regular remainder by the midpoint rule.
   Midpoint strips converge as n**-2 for N and p0 (0.02 % at 64 strips) and as n**-1.5 for the area
   (0.06 %) and the second moments of area (aspect of the equivalent ellipse 0.13 %).

Elliptic case (quadratic gap h = A x**2 + B y**2), exact consequence of 1-3 (see :func:`quadratic_gap`):
the patch is an ellipse with ``a = sqrt(eps delta / A)`` (along x), ``b = sqrt(eps delta / B)`` and
``N = (2 pi / 3) E* delta a_major / K(1 - (b_minor/a_major)**2)`` (Hertz's approach-pressure relation
``delta = p0 b_minor K / E*`` applied to the KP patch). Compared with Hertz at the same penetration
(``contact.hertz.from_penetration``), eps = 0.55:

    B/A                 1      2      5      10     20     50
    N_KP / N_Hertz      1.049  1.046  1.036  1.025  1.012  0.995
    area_KP / area_H    1.100  1.107  1.136  1.169  1.207  1.261
    (a/b)_KP/(a/b)_H    1.000  0.892  0.774  0.703  0.646  0.586

so KP gives the Hertz load within 5 %, overestimates the area by 10-25 % (p0 lower accordingly), and its
patch is less elongated than Hertz's (a/b = sqrt(B/A) instead of about (B/A)**(2/3)). These are
properties of the method, not of this code; they matter where the equivalent ellipse's a/b is fed to
Kalker's coefficients.

Equivalent ellipse for FASTSIM: the ellipse with the patch's area and aspect, the aspect taken from the
second moments of the patch area, ``(a_eq / b_eq)**2 = int x**2 dA / int (y - y_c)**2 dA`` (y_c the area
centroid; an ellipse has ``pi a**3 b / 4`` and ``pi a b**3 / 4``), ``pi a_eq b_eq = area``. For an elliptic
patch this is the patch itself. Reading chosen: moments rather than the patch's extreme extents, because
the extents jump when a separate basin of the gap starts to overlap, while integrals change continuously
with the penetration (a time-loop table must not jump).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.special import ellipk, elliprd

from quantities import array, integer, nonnegative, number

from . import hertz
from .geometry import NO_CONTACT_HEIGHT, WheelRailLookup, wheel_rail_lookup
from .profiles import Profile, incline

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_EPSILON",
    "DEFAULT_PENETRATIONS",
    "KPContact",
    "KPEllipse",
    "KPTable",
    "Separation",
    "PatchOutsideSamplesError",
    "kp_contact",
    "quadratic_gap",
    "contact_separation",
    "kp_table",
]

DEFAULT_EPSILON = 0.55  # Kik & Piotrowski (1996) virtual penetration ratio, see module docstring
# Normal penetrations of the default table [m]: 0.5 um (~30 N on S1002 / CHN60) to 0.3 mm (~0.4 MN,
# several times a 70 kN static wheel load), a factor 1.4 apart; geometric, since the tabulated
# coefficients are interpolated in log(penetration).
DEFAULT_PENETRATIONS = np.geomspace(5e-7, 3e-4, 20)

_STEEL_E = 2.1e11   # same defaults as contact.hertz
_STEEL_NU = 0.28
_MIN_SAMPLES = 5          # separation samples inside a patch below which it is not resolved
_PROFILE_STEP = 5e-6      # [m] profile sampling for the separation (linear-interpolation error < 0.3 nm)
_GAP_STEP = 1e-5          # [m] spacing of the separation samples along the contact tangent
_HALF_WINDOW = 0.025      # [m] lateral half-window around a contact point searched for the patch


class PatchOutsideSamplesError(ValueError):
    """The virtual-penetration region reaches the end of the sampled separation (patch not closed)."""


# --------------------------------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------------------------------
def _epsilon(epsilon) -> float:
    """The virtual penetration ratio (virtual / real penetration) as a float in (0, 1] [-]."""
    return number("epsilon", float(array("epsilon", epsilon)), minimum=0.0, strict_minimum=True, maximum=1.0)


def _strip_model(E, nu, epsilon, n_strips) -> tuple[float, float, int]:
    """(E* [Pa], epsilon [-], n_strips) of a strip solution, checked (``hertz.effective_modulus``)."""
    return hertz.effective_modulus(E, nu), _epsilon(epsilon), integer("n_strips", n_strips, minimum=4)


# --------------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class KPContact:
    """Kik-Piotrowski solution of one contact patch (see the module docstring).

    Attributes
    ----------
    normal_force : float  Normal load N [N] (PK08 Eq. 13).
    penetration : float  Real normal penetration delta [m].
    virtual_penetration : float  eps * delta [m].
    epsilon : float  Virtual penetration ratio eps [-].
    patch_y : ndarray  Strip centres [m], lateral coordinate from the geometric contact point.
    strip_width : float  Width of every strip [m].
    half_length : ndarray  Strip half-lengths x_l(y) along the rolling direction [m].
    strip_pressure : ndarray  Peak pressure p(0, y) of every strip [Pa].
    p0 : float  Pressure at the geometric contact point [Pa].
    area : float  Patch area [m^2].
    a_eq, b_eq : float  Equivalent ellipse (same area, aspect from the second moments of area; module
        docstring), a along x, b lateral [m].
    centroid_y : float  Lateral position of the patch's area centroid [m].
    patch_edges : (float, float)  Lateral extent of the patch [m].
    e_star : float  Contact modulus E* = E / (2 (1 - nu^2)) [Pa].

    An unloaded contact (penetration <= 0) has zero force, area and semi-axes and empty strip arrays.
    """

    normal_force: float
    penetration: float
    virtual_penetration: float
    epsilon: float
    patch_y: np.ndarray
    strip_width: float
    half_length: np.ndarray
    strip_pressure: np.ndarray
    p0: float
    area: float
    a_eq: float
    b_eq: float
    centroid_y: float
    patch_edges: tuple[float, float]
    e_star: float

    def __post_init__(self) -> None:
        n = np.shape(self.patch_y)
        for name in ("half_length", "strip_pressure"):
            if np.shape(getattr(self, name)) != n:
                raise ValueError(f"KPContact.{name} must have the shape of patch_y {n}, "
                                 f"got {np.shape(getattr(self, name))}")
        for name in ("normal_force", "area", "a_eq", "b_eq", "p0", "strip_width"):
            nonnegative(f"KPContact.{name}", getattr(self, name))
        for arr in (self.patch_y, self.half_length, self.strip_pressure):
            arr.setflags(write=False)

    @property
    def n_strips(self) -> int:
        """Number of strips (0 for an unloaded contact)."""
        return int(np.size(self.patch_y))

    @property
    def max_pressure(self) -> float:
        """Largest strip peak pressure [Pa] (equals p0 when A is constant across the patch)."""
        return float(max(self.p0, self.strip_pressure.max(initial=0.0)))

    @property
    def a_over_b(self) -> float:
        """Equivalent-ellipse aspect a_eq / b_eq [-]; NaN for an unloaded contact."""
        return self.a_eq / self.b_eq if self.b_eq > 0.0 else float("nan")

    def pressure(self, x, y) -> np.ndarray:
        """Contact pressure p(x, y) [Pa] at points (x [m] along rolling, y [m] lateral), 0 outside.

        Piecewise constant in y over the strips (as the solution is computed), semi-elliptic in x.
        """
        xx, yy = np.broadcast_arrays(array("x", x, "m"), array("y", y, "m"))
        out = np.zeros(xx.shape)
        if self.n_strips == 0:
            return out
        lo = self.patch_edges[0]
        j = np.floor((yy - lo) / self.strip_width).astype(np.intp)
        inside = (j >= 0) & (j < self.n_strips)
        jj = np.clip(j, 0, self.n_strips - 1)
        half = self.half_length[jj]
        ratio = np.divide(xx, half, out=np.full(xx.shape, 2.0), where=half > 0.0)
        inside &= np.abs(ratio) < 1.0
        out[inside] = self.strip_pressure[jj[inside]] * np.sqrt(1.0 - ratio[inside] ** 2)
        return out


@dataclass(frozen=True, eq=False)
class KPEllipse:
    """Closed-form Kik-Piotrowski solution for a quadratic gap (see :func:`quadratic_gap`).

    Attributes
    ----------
    a, b : float or ndarray  Patch semi-axes along x and y [m].
    normal_force : float or ndarray  Normal load [N].
    p0 : float or ndarray  Central pressure [Pa].
    area : float or ndarray  pi a b [m^2].
    """

    a: np.ndarray
    b: np.ndarray
    normal_force: np.ndarray
    p0: np.ndarray
    area: np.ndarray


@dataclass(frozen=True, eq=False)
class Separation:
    """Lateral separation of a wheel and a rail profile around one contact point, along the contact normal.

    Attributes
    ----------
    eta : ndarray  Coordinate along the contact tangent in the cross-section [m] (positive towards the
        field side, rotated by the contact angle), 0 at the lookup's contact point.
    gap : ndarray  Undeformed separation along the contact normal h(eta) [m] (>= 0 near the point).
    curvature_x : ndarray  Gap coefficient along the rolling direction, A(eta) = cos(angle) / (2 r) [1/m].
    contact_angle : float  Contact angle of the point [rad] (:mod:`contact.geometry` convention).
    rail_y, wheel_y : float  Contact point in the rail / wheel profile frames [m].
    dy : float  Lateral offset of the wheel profile origin in the rail frame [m].
    point : int  Lookup slot (0 tread side, 1 flange side).
    split_low, split_high : bool  The samples end at the ridge between this and the other contact point
        on the low (high) eta side; a patch reaching that end is cut there (see :func:`kp_table`).
    """

    eta: np.ndarray
    gap: np.ndarray
    curvature_x: np.ndarray
    contact_angle: float
    rail_y: float
    wheel_y: float
    dy: float
    point: int
    split_low: bool = False
    split_high: bool = False


# --------------------------------------------------------------------------------------------------
# the method
# --------------------------------------------------------------------------------------------------
def _log_antiderivative(y: np.ndarray) -> np.ndarray:
    """F(y) = y ln|y| - y, the antiderivative of ln|y| (F(0) = 0)."""
    ay = np.abs(y)
    safe = np.where(ay > 0.0, ay, 1.0)
    return np.where(ay > 0.0, y * np.log(safe) - y, 0.0)


def _strip_kernel(half_length: np.ndarray, centre: np.ndarray, width) -> np.ndarray:
    """Per-strip D integral: int_strip int_{-L}^{L} sqrt(L^2 - x^2) / sqrt(x^2 + y^2) dx dy [m^2].

    L is taken constant over a strip (its centre value). The y-integrand I(L, y) (module docstring) is
    split as I = R - 2 L ln|y| with R regular; -2 L ln|y| is integrated exactly, R at the strip centre.
    """
    L = half_length
    y = centre
    s2 = L * L + y * y
    loaded = L > 0.0
    at_origin = np.abs(y) <= 1e-9 * L  # R's limit at y = 0 (p underflows below this)
    regular = loaded & ~at_origin
    s2_safe = np.where(regular, s2, 1.0)
    p = np.where(regular, y * y / s2_safe, 1.0)
    inner = 2.0 * L * L / (3.0 * np.sqrt(s2_safe)) * elliprd(0.0, p, 1.0)  # I(L, y), R_D form
    log_y = np.log(np.where(regular, np.abs(y), 1.0))
    log_4l = np.log(np.where(loaded, 4.0 * L, 1.0))
    # R = I + 2 L ln|y|, with lim_{y->0} R = 2 L (ln(4L) - 1) from K(m) ~ ln(4 / sqrt(1 - m))
    remainder = np.where(regular, inner + 2.0 * L * log_y, np.where(loaded, 2.0 * L * (log_4l - 1.0), 0.0))
    singular = _log_antiderivative(y + 0.5 * width) - _log_antiderivative(y - 0.5 * width)
    return width * remainder - 2.0 * L * singular


def _refine_minimum(eta: np.ndarray, gap: np.ndarray) -> tuple[int, float, float]:
    """Index of the smallest sample and the vertex (position, value) of the parabola through it."""
    i = int(np.argmin(gap))
    if i == 0 or i == gap.size - 1:
        raise ValueError("the separation minimum (geometric contact point) lies at the end of the samples "
                         f"(y = {eta[i]!r} m); sample the separation on both sides of the contact point")
    x0, x1, x2 = eta[i - 1], eta[i], eta[i + 1]
    h0, h1, h2 = gap[i - 1], gap[i], gap[i + 1]
    d01 = (h1 - h0) / (x1 - x0)
    d12 = (h2 - h1) / (x2 - x1)
    curv = (d12 - d01) / (x2 - x0)  # Newton form h = h0 + d01 (x - x0) + curv (x - x0)(x - x1)
    if not curv > 0.0:
        return i, float(x1), float(h1)
    slope_at_x1 = d01 + curv * (x1 - x0)  # derivative of the Newton-form parabola at x1
    shift = float(np.clip(-slope_at_x1 / (2.0 * curv), x0 - x1, x2 - x1))
    return i, float(x1 + shift), float(h1 + slope_at_x1 * shift + curv * shift * shift)


def _solve(eta: np.ndarray, gap: np.ndarray, curvature_x: np.ndarray, i0: int, penetration: np.ndarray,
           epsilon: float, n_strips: int, e_star: float, open_low: bool = False,
           open_high: bool = False) -> dict[str, np.ndarray]:
    """KP for several penetrations on one separation (eta with origin at the minimum, gap >= ~0).

    ``open_low`` / ``open_high``: the samples end at a split from another contact point on that side,
    which then bounds the patch; otherwise a patch reaching the end of the samples is an error.

    Returns arrays over penetrations (and strips, last axis) for the fields of :class:`KPContact`.
    """
    g0 = epsilon * penetration  # PK08 Eq. 7: virtual penetration
    inside = gap[None, :] < g0[:, None]  # the patch: every sample where the virtual overlap is positive
    m = eta.size
    first = np.argmax(inside, axis=1)
    last = m - 1 - np.argmax(inside[:, ::-1], axis=1)
    not_closed = ((first == 0) & (not open_low)) | ((last == m - 1) & (not open_high))
    if np.any(not_closed):
        bad = float(penetration[not_closed][0])
        raise PatchOutsideSamplesError(
            f"the virtual-penetration region for penetration {bad:.4g} m reaches the end of the sampled "
            f"separation ([{eta[0]:.5g}, {eta[-1]:.5g}] m around the contact point): sample a wider "
            "range or use a smaller penetration")
    inside_samples = inside.sum(axis=1)
    if np.any(inside_samples < _MIN_SAMPLES) or not np.all(inside[:, i0]):
        k = int(np.flatnonzero((inside_samples < _MIN_SAMPLES) | ~inside[:, i0])[0])
        raise ValueError(f"the separation is sampled too coarsely for penetration {penetration[k]:.4g} m: "
                         f"only {inside_samples[k]} samples inside the patch (need >= {_MIN_SAMPLES}); "
                         "sample more finely or use a larger penetration")

    def crossing(j_out, j_in):
        j_out = np.clip(j_out, 0, m - 1)
        rise = gap[j_out] - gap[j_in]
        t = (g0 - gap[j_in]) / np.where(rise > 0.0, rise, 1.0)  # gap[j_in] < g0 <= gap[j_out]
        return eta[j_in] + t * (eta[j_out] - eta[j_in])

    # An open end (split from another contact point at the ridge between them) bounds the patch there.
    lo = np.where(first > 0, crossing(first - 1, first), eta[0])
    hi = np.where(last < m - 1, crossing(last + 1, last), eta[-1])
    width = (hi - lo) / n_strips
    yc = lo[:, None] + (np.arange(n_strips) + 0.5) * width[:, None]
    gap_c = np.interp(yc, eta, gap)
    a_c = np.interp(yc, eta, curvature_x)
    half = np.sqrt(np.maximum(g0[:, None] - gap_c, 0.0) / a_c)   # x_l(y) = sqrt(g / A)
    half_0 = np.sqrt(g0 / np.interp(0.0, eta, curvature_x))        # x_l at the contact point
    numerator = 0.5 * math.pi * np.sum(half * half, axis=1) * width  # (pi/2) int x_l^2 dy
    denominator = np.sum(_strip_kernel(half, yc, width[:, None]), axis=1)
    p0 = math.pi * e_star * penetration * half_0 / denominator         # PK08 Eq. 13
    normal_force = p0 * numerator / half_0                             # N = int p dA
    area = 2.0 * np.sum(half, axis=1) * width
    centroid = np.sum(yc * half, axis=1) / np.sum(half, axis=1)
    # Second moments of the patch area: int x^2 dA and int (y - centroid)^2 dA (strip's own width incl.).
    moment_x = 2.0 / 3.0 * np.sum(half**3, axis=1) * width
    spread = (yc - centroid[:, None]) ** 2 + width[:, None] ** 2 / 12.0
    moment_y = np.sum(2.0 * half * spread, axis=1) * width
    # Equivalent ellipse: same area and same aspect, an ellipse having moment_x / moment_y = (a / b)^2.
    aspect = np.sqrt(moment_x / moment_y)
    a_eq = np.sqrt(area * aspect / math.pi)
    b_eq = np.sqrt(area / (aspect * math.pi))
    return dict(normal_force=normal_force, p0=p0, area=area, a_eq=a_eq, b_eq=b_eq, centroid=centroid,
                lo=lo, hi=hi, width=width, strip_y=yc, half_length=half,
                strip_pressure=(p0 / half_0)[:, None] * half)


def kp_contact(y, separation, penetration, *, curvature_x=None, rolling_radius=None, contact_angle=0.0,
               E: float = _STEEL_E, nu: float = _STEEL_NU, epsilon: float = DEFAULT_EPSILON,
               n_strips: int = 64) -> KPContact:
    """Kik-Piotrowski normal contact on a sampled lateral separation (see the module docstring).

    Parameters
    ----------
    y : array  Lateral sample positions in the contact tangent plane [m], strictly increasing, covering
        the whole patch on both sides of the contact point.
    separation : array  Undeformed normal separation h(y) at ``y`` [m]. Measured from its minimum (the
        geometric contact point, located by a parabola through the three lowest samples), so any
        constant offset is removed. Linearly interpolated between samples: sample finely enough
        (>= 5 samples inside the patch, more for accuracy). Every sampled region below eps * delta
        belongs to the patch (module docstring), and none may reach the ends of the samples.
    penetration : float  Real normal penetration delta [m]; <= 0 gives an unloaded contact.
    curvature_x : float or array  Gap coefficient along the rolling direction A(y) > 0 [1/m],
        ``h(x, y) = h(y) + A x^2``; scalar or one value per sample. Give this or ``rolling_radius``.
    rolling_radius : float or array  Wheel rolling radius r(y) > 0 [m]; then ``A = cos(contact_angle)/(2 r)``.
    contact_angle : float  Contact angle [rad], only used with ``rolling_radius``.
    E : float  Young's modulus of wheel and rail [Pa].
    nu : float  Poisson ratio [-].
    epsilon : float  Virtual penetration ratio in (0, 1] [-] (published 0.55).
    n_strips : int  Number of lateral strips (>= 4).

    Returns
    -------
    KPContact
    """
    e_star, eps, n = _strip_model(E, nu, epsilon, n_strips)
    yy = array("y", y, "m", ndim=1)
    hh = array("separation", separation, "m")
    if yy.size < 3:
        raise ValueError(f"y must have at least 3 samples [m], got {yy.size}")
    if hh.shape != yy.shape:
        raise ValueError(f"separation must have the shape of y {yy.shape}, got {hh.shape}")
    if np.any(np.diff(yy) <= 0.0):
        k = int(np.flatnonzero(np.diff(yy) <= 0.0)[0])
        raise ValueError(f"y must be strictly increasing, got y[{k}]={yy[k]!r} and y[{k + 1}]={yy[k + 1]!r}")
    if (curvature_x is None) == (rolling_radius is None):
        raise ValueError("give exactly one of curvature_x [1/m] and rolling_radius [m]")
    if curvature_x is not None:
        a_coef = array("curvature_x", curvature_x, "1/m")
        name = "curvature_x"
    else:
        radius = array("rolling_radius", rolling_radius, "m", minimum=0.0, strict_minimum=True)
        angle = float(array("contact_angle", contact_angle, "rad"))
        if not abs(angle) < 0.5 * math.pi:
            raise ValueError(f"contact_angle must satisfy |contact_angle| < pi/2 rad, got {contact_angle!r}")
        a_coef = math.cos(angle) / (2.0 * radius)  # Johnson (1985) Sec. 4.1, as contact.geometry
        name = "rolling_radius"
    if a_coef.ndim == 0:
        a_coef = np.full(yy.shape, float(a_coef))
    elif a_coef.shape != yy.shape:
        raise ValueError(f"{name} must be a scalar or have the shape of y {yy.shape}, got {a_coef.shape}")
    if np.any(a_coef <= 0.0):
        raise ValueError(f"curvature_x must be > 0 1/m (from {name}), got {a_coef[a_coef <= 0.0].flat[0]!r}")
    delta = float(array("penetration", penetration, "m"))

    i0, y_min, h_min = _refine_minimum(yy, hh)
    eta = yy - y_min
    gap = hh - h_min
    if delta <= 0.0:
        return _unloaded(delta, eps, e_star)
    res = _solve(eta, gap, a_coef, i0, np.array([delta]), eps, n, e_star)
    return KPContact(
        normal_force=float(res["normal_force"][0]), penetration=delta, virtual_penetration=eps * delta,
        epsilon=eps, patch_y=res["strip_y"][0], strip_width=float(res["width"][0]),
        half_length=res["half_length"][0], strip_pressure=res["strip_pressure"][0], p0=float(res["p0"][0]),
        area=float(res["area"][0]), a_eq=float(res["a_eq"][0]), b_eq=float(res["b_eq"][0]),
        centroid_y=float(res["centroid"][0]), patch_edges=(float(res["lo"][0]), float(res["hi"][0])),
        e_star=e_star)


def _unloaded(delta: float, eps: float, e_star: float) -> KPContact:
    empty = np.zeros(0)
    return KPContact(normal_force=0.0, penetration=delta, virtual_penetration=eps * delta, epsilon=eps,
                     patch_y=empty, strip_width=0.0, half_length=empty.copy(), strip_pressure=empty.copy(),
                     p0=0.0, area=0.0, a_eq=0.0, b_eq=0.0, centroid_y=0.0, patch_edges=(0.0, 0.0),
                     e_star=e_star)


def quadratic_gap(A, B, penetration, E: float = _STEEL_E, nu: float = _STEEL_NU,
                  epsilon: float = DEFAULT_EPSILON) -> KPEllipse:
    """Closed-form Kik-Piotrowski solution for the quadratic gap ``h = A x^2 + B y^2`` (vectorised).

    The virtual-penetration patch is the ellipse ``a = sqrt(eps delta / A)``, ``b = sqrt(eps delta / B)``
    and the KP pressure on it is Hertz's semi-ellipsoid, whose approach at the centre is
    ``delta = p0 b_minor K(m) / E*`` (Johnson 1985 Sec. 4.2; m = 1 - (b_minor/a_major)^2, scipy's
    parameter). Hence (module docstring) ``p0 = E* delta / (b_minor K)``, ``N = (2/3) pi a b p0``.

    Parameters
    ----------
    A, B : float or array  Gap coefficients along x and y, > 0 [1/m].
    penetration : float or array  Normal penetration delta [m]; <= 0 gives zeros.
    E : float  Young's modulus [Pa].
    nu : float  Poisson ratio [-].
    epsilon : float  Virtual penetration ratio [-].

    Returns
    -------
    KPEllipse
    """
    e_star = hertz.effective_modulus(E, nu)
    eps = _epsilon(epsilon)
    a_coef = array("A", A, "1/m", minimum=0.0, strict_minimum=True)
    b_coef = array("B", B, "1/m", minimum=0.0, strict_minimum=True)
    delta = array("penetration", penetration, "m")
    a_coef, b_coef, delta = np.broadcast_arrays(a_coef, b_coef, delta)
    g0 = eps * np.maximum(delta, 0.0)
    a = np.sqrt(g0 / a_coef)
    b = np.sqrt(g0 / b_coef)
    ratio = np.minimum(a_coef, b_coef) / np.maximum(a_coef, b_coef)   # (b_minor / a_major)^2
    b_minor = np.sqrt(g0 / np.maximum(a_coef, b_coef))
    loaded = b_minor > 0.0
    p0 = np.where(loaded, e_star * np.maximum(delta, 0.0) / (np.where(loaded, b_minor, 1.0)
                                                              * ellipk(1.0 - ratio)), 0.0)
    normal_force = 2.0 / 3.0 * math.pi * a * b * p0

    def out(v):
        v = np.asarray(v, dtype=float)
        return v[()] if v.ndim == 0 else v

    return KPEllipse(a=out(a), b=out(b), normal_force=out(normal_force), p0=out(p0),
                     area=out(math.pi * a * b))


# --------------------------------------------------------------------------------------------------
# separation from profiles
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _ProfilePair:
    """Wheel and laid rail sampled on fine uniform grids (linear interpolation between samples)."""

    wheel: Profile
    rail: Profile
    wheel_radius: float
    wheel_y: np.ndarray = field(init=False, repr=False)
    wheel_z: np.ndarray = field(init=False, repr=False)
    rail_y: np.ndarray = field(init=False, repr=False)
    rail_z: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name, prof in (("wheel", self.wheel), ("rail", self.rail)):
            n = int(math.floor((prof.y_max - prof.y_min) / _PROFILE_STEP)) + 1
            grid = prof.y_min + _PROFILE_STEP * np.arange(n)
            object.__setattr__(self, f"{name}_y", grid)
            object.__setattr__(self, f"{name}_z", prof.height(grid))

    def separation(self, dy: float, height: float, rail_y: float, angle: float, other_rail_y: float | None,
                   point: int, wheel_y: float) -> Separation:
        """Normal separation around the contact point at rail ``rail_y`` for the wheel at ``height``."""
        ry, rz = self.rail_y, self.rail_z
        i_lo = max(int(np.searchsorted(ry, rail_y - _HALF_WINDOW)), 0)
        i_hi = min(int(np.searchsorted(ry, rail_y + _HALF_WINDOW)), ry.size)
        Y = ry[i_lo:i_hi]
        z_rail = rz[i_lo:i_hi]
        z_wheel = np.interp(Y - dy, self.wheel_y, self.wheel_z, left=np.nan, right=np.nan)
        keep = np.isfinite(z_wheel)
        ridge = None
        if other_rail_y is not None and abs(other_rail_y - rail_y) > _PROFILE_STEP:
            # Two contact points: split the profiles at the highest vertical gap between them (the
            # ridge), so that each point's patch is the interpenetration region on its own side.
            between = keep & ((Y - rail_y) * (Y - other_rail_y) < 0.0)
            if np.any(between):
                gap_v = np.where(between, z_wheel + height - z_rail, -np.inf)
                ridge = Y[int(np.argmax(gap_v))]
                keep &= (Y - ridge) * (rail_y - ridge) > 0.0
        Y, z_rail, z_wheel = Y[keep], z_rail[keep], z_wheel[keep] + height
        z_c = float(np.interp(rail_y, Y, z_rail))
        c, s = math.cos(angle), math.sin(angle)
        # Rotate both curves into the contact frame: eta along the common tangent, zeta along the normal.
        eta_r = (Y - rail_y) * c + (z_rail - z_c) * s
        zeta_r = -(Y - rail_y) * s + (z_rail - z_c) * c
        eta_w = (Y - rail_y) * c + (z_wheel - z_c) * s
        zeta_w = -(Y - rail_y) * s + (z_wheel - z_c) * c
        radius = self.wheel_radius - (z_wheel - height)  # r = r0 - z_wheel (contact.profiles convention)
        k = int(np.argmin(np.abs(Y - rail_y)))
        lo_r, hi_r = _monotone_run(eta_r, k)
        lo_w, hi_w = _monotone_run(eta_w, k)
        e_lo = max(eta_r[lo_r], eta_w[lo_w])
        e_hi = min(eta_r[hi_r], eta_w[hi_w])
        eta = np.arange(math.ceil(e_lo / _GAP_STEP), math.floor(e_hi / _GAP_STEP) + 1) * _GAP_STEP
        gap = (np.interp(eta, eta_w[lo_w:hi_w + 1], zeta_w[lo_w:hi_w + 1])
               - np.interp(eta, eta_r[lo_r:hi_r + 1], zeta_r[lo_r:hi_r + 1]))
        r_eta = np.interp(eta, eta_w[lo_w:hi_w + 1], radius[lo_w:hi_w + 1])
        split_low = ridge is not None and ridge < rail_y and lo_r == 0 and lo_w == 0
        split_high = ridge is not None and ridge > rail_y and hi_r == Y.size - 1 and hi_w == Y.size - 1
        return Separation(eta=eta, gap=gap, curvature_x=c / (2.0 * r_eta), contact_angle=angle, rail_y=rail_y,
                          wheel_y=wheel_y, dy=dy, point=point, split_low=bool(split_low),
                          split_high=bool(split_high))


def _monotone_run(values: np.ndarray, k: int) -> tuple[int, int]:
    """Largest index range around k over which ``values`` strictly increases (curve is a graph over eta)."""
    step_up = np.diff(values) > 0.0
    down_before = np.flatnonzero(~step_up[:k])
    lo = int(down_before[-1]) + 1 if down_before.size else 0
    down = np.flatnonzero(~step_up[k:])
    hi = k + int(down[0]) if down.size else values.size - 1
    return lo, hi


def _slot(lookup: WheelRailLookup, i: int, point: int):
    other = 1 - point
    other_y = float(lookup.rail_y[other, i]) if lookup.exists[other, i] else None
    return (float(lookup.dy[i]), float(lookup.height_offset[point, i]), float(lookup.rail_y[point, i]),
            float(lookup.contact_angle[point, i]), other_y, point, float(lookup.wheel_y[point, i]))


def contact_separation(wheel: Profile, rail: Profile, dy: float, *, rail_cant: float = 1.0 / 40.0,
                       wheel_radius: float = 0.42, point: int = 0,
                       flange_split: float = -0.026) -> Separation:
    """Normal separation h(eta) of a wheel over a rail around one contact point (input to :func:`kp_contact`).

    The contact point, its height and contact angle come from :func:`contact.geometry.wheel_rail_lookup`.
    Both profiles (the wheel just touching) are rotated by the contact angle about the rail contact point;
    the separation is the difference of their heights along the contact normal, sampled every 10 um along
    the tangent over the part of a +-25 mm window where both are graphs over the tangent. With two contact
    points the profiles are split at the ridge of the vertical gap between them.

    Parameters
    ----------
    wheel, rail : Profile  Wheel profile and upright rail profile (inclined here by ``rail_cant``).
    dy : float  Lateral offset of the wheel profile origin in the rail frame [m] (as in the lookup).
    rail_cant : float  Rail inclination [-].
    wheel_radius : float  Nominal rolling radius [m].
    point : int  0 (tread-side point) or 1 (flange-side point).
    flange_split : float  Wheel lateral coordinate dividing tread and flange sides [m] (see the lookup).
    """
    if point not in (0, 1):
        raise ValueError(f"point must be 0 (tread side) or 1 (flange side), got {point!r}")
    offset = float(array("dy", dy, "m"))
    lookup = wheel_rail_lookup(wheel, rail, rail_cant, wheel_radius, np.array([offset, offset + 1e-6]),
                               flange_split=flange_split)
    if not lookup.exists[point, 0]:
        raise ValueError(f"no contact point {point} at dy={offset} m (the gap has no local minimum there)")
    pair = _ProfilePair(wheel, incline(rail, rail_cant), lookup.wheel_radius)
    return pair.separation(*_slot(lookup, 0, point))


# --------------------------------------------------------------------------------------------------
# table for the time loop
# --------------------------------------------------------------------------------------------------
_TABLE_FIELDS = ("normal_force", "semi_axis_a", "semi_axis_b", "area", "p0", "centroid_offset")
# Power of the penetration removed before interpolating in log(penetration): the Hertz-like scaling
# (N ~ d^1.5, lengths ~ d^0.5, area ~ d) leaves smooth, nearly constant coefficients.
_TABLE_POWERS = (1.5, 0.5, 0.5, 1.0, 0.5, 0.5)


@dataclass(frozen=True, eq=False)
class KPTable:
    """Kik-Piotrowski contact of one wheel over one rail, tabulated over lateral offset and penetration.

    Arrays have shape ``(2, n_dy, n_penetration)`` (point 0 tread side, 1 flange side, as the lookup):

    * ``normal_force`` [N], ``p0`` [Pa] (pressure at the geometric contact point), ``area`` [m^2];
    * ``semi_axis_a``, ``semi_axis_b`` [m]: the equivalent ellipse (a along rolling) for FASTSIM;
    * ``centroid_offset`` [m]: lateral position of the patch's area centroid from the lookup's contact
      point ``lookup.rail_y[k]``, along the contact tangent (positive towards the field side).

    Where ``exists[k, i]`` is False (no contact point k at that offset) the row is zero. ``lookup`` is
    the :class:`contact.geometry.WheelRailLookup` on the same offsets: it supplies the contact points,
    the normal penetration ``(height_offset[k] - h) cos(contact_angle[k])`` and the other geometry.
    Each point's patch is computed with its own penetration only; if two points' virtual-penetration
    regions would merge, they are split at the ridge of the gap between them (an approximation).
    """

    dy: np.ndarray
    penetration: np.ndarray
    normal_force: np.ndarray
    semi_axis_a: np.ndarray
    semi_axis_b: np.ndarray
    area: np.ndarray
    p0: np.ndarray
    centroid_offset: np.ndarray
    exists: np.ndarray
    lookup: WheelRailLookup
    epsilon: float
    E: float
    nu: float
    n_strips: int
    _coefficients: np.ndarray = field(init=False, repr=False)
    _log_penetration: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        shape = (2, self.dy.size, self.penetration.size)
        for name in _TABLE_FIELDS:
            if getattr(self, name).shape != shape:
                raise ValueError(f"KPTable.{name} must have shape {shape}, got {getattr(self, name).shape}")
        coefs = np.stack([getattr(self, name) / self.penetration**power
                          for name, power in zip(_TABLE_FIELDS, _TABLE_POWERS, strict=True)], axis=-1)
        # (2, n_dy, n_pen, n_fields), contiguous: one gather per interpolation corner fetches all fields
        object.__setattr__(self, "_coefficients", np.ascontiguousarray(coefs))
        object.__setattr__(self, "_log_penetration", np.log(self.penetration))

    def interpolate(self, dy, penetration) -> dict[str, np.ndarray]:
        """Contact quantities at lateral offsets ``dy`` [m] (n,) and normal penetrations [m] (2, n).

        Bilinear interpolation in (dy, log penetration) of the coefficients field / penetration**power
        (N / d^1.5, a / d^0.5, ...). Penetrations <= 0 give zeros; below the smallest tabulated
        penetration the coefficients of the smallest are used (they tend to the quadratic-gap limit as the
        patch shrinks). Offsets outside the table or penetrations above the largest raise ValueError.

        Returns
        -------
        dict  field -> array (2, n) for ``normal_force, semi_axis_a, semi_axis_b, area, p0, centroid_offset``.
        """
        x = np.asarray(dy, dtype=float).reshape(-1)
        d = np.asarray(penetration, dtype=float)
        if d.shape != (2, x.size):
            d = np.broadcast_to(d, (2, x.size))
        n = self.dy.size
        u = (x - self.dy[0]) * (1.0 / (self.dy[1] - self.dy[0]))
        if x.size and not (u.min() >= -1e-9 and u.max() <= n - 1 + 1e-9):  # also False for NaN
            if np.isnan(x).any():
                raise ValueError("dy must be finite [m], got NaN")
            bad = x[~((u >= -1e-9) & (u <= n - 1 + 1e-9))][0]
            raise ValueError(f"lateral offset dy={bad} m outside the KP table "
                             f"[{self.dy[0]}, {self.dy[-1]}] m")
        d_max = d.max(initial=-np.inf)
        if not d_max <= self.penetration[-1] * (1.0 + 1e-12):
            if np.isnan(d).any():
                raise ValueError("penetration must be finite [m], got NaN")
            raise ValueError(f"penetration {d_max} m above the largest tabulated {self.penetration[-1]} m")
        i = np.minimum(u.astype(np.intp), n - 2)  # u >= -1e-9 truncates to 0
        w = (u - i)[:, None]
        log_p = self._log_penetration
        v = np.log(np.maximum(d, self.penetration[0]))  # <= 0 (unloaded) maps to the first node, zeroed below
        j = np.minimum(np.searchsorted(log_p, v, side="right") - 1, log_p.size - 2)
        t = ((v - log_p[j]) / (log_p[j + 1] - log_p[j]))[..., None]
        c = self._coefficients
        row = np.arange(2)[:, None] * n + i                # flattened (point, dy) index, shape (2, n)
        flat = c.reshape(2 * n, c.shape[2], c.shape[3])
        c0 = flat[row, j]
        c1 = flat[row, j + 1]
        c2 = flat[row + 1, j]
        c3 = flat[row + 1, j + 1]
        values = (c0 + (c1 - c0) * t) * (1.0 - w) + (c2 + (c3 - c2) * t) * w   # (2, n, n_fields)
        root = np.sqrt(np.maximum(d, 0.0))
        linear = root * root
        scale = (linear * root, root, root, linear, root, root)       # d**_TABLE_POWERS
        return {name: values[..., k] * scale[k] for k, name in enumerate(_TABLE_FIELDS)}

    def power_law(self, reference_penetration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """KP load and semi-axes as Hertz-type power laws fitted at one penetration, per offset.

        ``N = k d^1.5``, ``a = alpha d^0.5``, ``b = beta d^0.5`` with the coefficients of this table at
        ``reference_penetration`` (interpolated in log penetration), i.e. the same form as
        :func:`contact.hertz.penetration_coefficients`, so a Hertz time loop can use KP patches without
        a second interpolation axis. Exact at the reference penetration; elsewhere it keeps the KP
        shape of that load level (accurate where the patch is nearly elliptic, see the module docstring).

        Parameters
        ----------
        reference_penetration : float  Penetration at which to fit [m], e.g. the static wheel load's.

        Returns
        -------
        (k, alpha, beta) : arrays (2, n_dy)  [N/m^1.5], [m^0.5], [m^0.5]; zero where a point is absent.
        """
        d = float(array("reference_penetration", reference_penetration, "m", minimum=0.0,
                        strict_minimum=True))
        out = self.interpolate(self.dy, np.full((2, self.dy.size), d))
        return (out["normal_force"] / d**1.5, out["semi_axis_a"] / math.sqrt(d),
                out["semi_axis_b"] / math.sqrt(d))


def kp_table(wheel: Profile, rail: Profile, rail_cant: float = 1.0 / 40.0, wheel_radius: float = 0.42,
             dy=(-0.030, 0.030, 1e-4), penetrations=DEFAULT_PENETRATIONS, *, epsilon: float = DEFAULT_EPSILON,
             E: float = _STEEL_E, nu: float = _STEEL_NU, n_strips: int = 64,
             flange_split: float = -0.026) -> KPTable:
    """Tabulate the Kik-Piotrowski contact of a wheel over a rail versus lateral offset and penetration.

    Parameters
    ----------
    wheel, rail : Profile  Wheel profile and upright rail profile (inclined here by ``rail_cant``).
    rail_cant : float  Rail inclination [-].
    wheel_radius : float  Nominal rolling radius [m].
    dy : (start, stop, step) or array  Uniform lateral offsets of the wheel in the rail frame [m]
        (:func:`contact.geometry.wheel_rail_lookup`).
    penetrations : array  Normal penetrations [m], > 0 and strictly increasing (>= 2).
    epsilon : float  Virtual penetration ratio [-].
    E : float  Young's modulus [Pa].
    nu : float  Poisson ratio [-].
    n_strips : int  Strips per patch.
    flange_split : float  Wheel lateral coordinate dividing tread and flange points [m].

    Returns
    -------
    KPTable
    """
    e_star, eps, n = _strip_model(E, nu, epsilon, n_strips)
    pen = array("penetrations", penetrations, "m", ndim=1)
    if pen.size < 2:
        raise ValueError(f"penetrations must hold at least 2 values [m], got {pen.size}")
    if np.any(pen <= 0.0) or np.any(np.diff(pen) <= 0.0):
        raise ValueError(f"penetrations must be > 0 m and strictly increasing, got {pen!r}")
    lookup = wheel_rail_lookup(wheel, rail, rail_cant, wheel_radius, dy, flange_split=flange_split)
    pair = _ProfilePair(wheel, incline(rail, lookup.rail_cant), lookup.wheel_radius)
    shape = (2, lookup.dy.size, pen.size)
    fields = {name: np.zeros(shape) for name in _TABLE_FIELDS}
    exists = lookup.exists & (lookup.height_offset > NO_CONTACT_HEIGHT)
    for point in range(2):
        for i in np.flatnonzero(exists[point]):
            sep = pair.separation(*_slot(lookup, int(i), point))
            try:
                i0, e_min, h_min = _refine_minimum(sep.eta, sep.gap)
                res = _solve(sep.eta - e_min, sep.gap - h_min, sep.curvature_x, i0, pen, eps, n, e_star,
                             open_low=sep.split_low, open_high=sep.split_high)
            except ValueError as exc:
                raise type(exc)(f"kp_table {wheel.name} on {rail.name}, point {point} at "
                                f"dy={lookup.dy[i]:.6g} m: {exc}") from exc
            if abs(e_min) > 5e-4:
                logger.debug("kp_table: point %d at dy=%.5g m: separation minimum %.3g mm from the lookup "
                             "point", point, lookup.dy[i], e_min * 1e3)
            fields["normal_force"][point, i] = res["normal_force"]
            fields["semi_axis_a"][point, i] = res["a_eq"]
            fields["semi_axis_b"][point, i] = res["b_eq"]
            fields["area"][point, i] = res["area"]
            fields["p0"][point, i] = res["p0"]
            fields["centroid_offset"][point, i] = res["centroid"] + e_min
    logger.debug("kp_table %s on %s: %d offsets x %d penetrations", wheel.name, rail.name, lookup.dy.size,
                 pen.size)
    return KPTable(dy=lookup.dy, penetration=pen, exists=exists, lookup=lookup, epsilon=eps, E=float(E),
                   nu=float(nu), n_strips=n, **fields)
