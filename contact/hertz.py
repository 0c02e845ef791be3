"""Hertz normal contact of two elastic bodies with an elliptic contact patch (wheel on rail).

The undeformed gap near the initial contact point is ``h(x, y) = A x**2 + B y**2`` with x the rolling
direction and y lateral (Johnson 1985, *Contact Mechanics*, Sec. 4.1-4.2; the same convention as the
``curvature_A`` / ``curvature_B`` fields of ``contact.geometry``).  The contact patch is an ellipse with
semi-axis ``a`` along x and ``b`` along y; ``a > b`` when ``A < B``.  The pressure is the Hertz
semi-ellipsoid ``p = p0 sqrt(1 - x**2/a**2 - y**2/b**2)``.

Exact theory, no fitted table.  With g = (minor semi-axis)/(major semi-axis) and the eccentricity
e**2 = 1 - g**2, Hertz's relations are (Johnson 1985, Sec. 4.2; Kalker 1990, App. E), written with
the *parameter* m = e**2 of ``scipy.special.ellipk(m)`` / ``ellipe(m)`` (not the modulus k = e):

    B_major / A_minor = (E(m)/g**2 - K(m)) / (K(m) - E(m))     (ratio of the two gap curvatures)
    A + B             = p0 E(m) / (E* b_minor)
    penetration       = p0 b_minor K(m) / E*
    normal_force      = (2/3) pi a b p0

For g -> 1 (A ~ B, the sphere) both K - E and E/g**2 - K vanish like e**2 and the ratio above loses
all its digits.  We therefore evaluate it with Carlson's symmetric integrals, which carry the factor
e**2 analytically (DLMF 19.25.1; Carlson 1995, Numer. Algorithms 10:13-26):

    K - E            = (m/3) R_D(0, 1 - m, 1)
    E/(1 - m) - K    = (m/3) R_D(0, 1, 1 - m)
    => B/A           = R_D(0, 1, g**2) / R_D(0, g**2, 1)

which is exact, free of cancellation, and equals 1 at g = 1.  The unit tests check it against the
textbook ellipk/ellipe form where that form is well conditioned.

Identical wheel and rail materials are assumed: E* = E / (2 (1 - nu**2)).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipe, ellipk, elliprd

from quantities import array, number, positive

__all__ = [
    "HertzContact",
    "ellipse",
    "from_penetration",
    "hertz_coefficients",
    "penetration_coefficients",
    "effective_modulus",
    "semi_axis_ratio",
]

_STEEL_E = 2.1e11
_STEEL_NU = 0.28


def _material(E, nu) -> tuple[float, float]:
    """E > 0 [Pa] and a scalar Poisson ratio in [0, 0.5) (a compressible solid) as floats."""
    E = float(array("E", E, "Pa", minimum=0.0, strict_minimum=True))
    nu_arr = array("nu", nu, allow_inf=True)
    if nu_arr.ndim != 0:
        raise ValueError(f"nu must be a scalar Poisson ratio, got array of shape {nu_arr.shape}")
    nu = number("nu", float(nu_arr), minimum=0.0, maximum=0.5, strict_maximum=True)
    return E, nu


def _scalar_or_array(x: np.ndarray):
    """Return a 0-d result as a numpy float64 scalar, arrays unchanged."""
    return x[()] if x.ndim == 0 else x


def effective_modulus(E: float = _STEEL_E, nu: float = _STEEL_NU) -> float:
    """Contact modulus E* of two bodies of the same material.

    Parameters
    ----------
    E : float  Young's modulus of wheel and rail [Pa].
    nu : float  Poisson ratio of wheel and rail [-].

    Returns
    -------
    float  E* = E / (2 (1 - nu**2)) [Pa]  (Johnson 1985, Sec. 4.2: 1/E* = sum (1 - nu_i^2)/E_i,
    here with equal materials).
    """
    E, nu = _material(E, nu)
    return E / (2.0 * (1.0 - nu * nu))


# --------------------------------------------------------------------------------------------------
# eccentricity from the curvature ratio
# --------------------------------------------------------------------------------------------------
def _curvature_ratio_of_axis_ratio(g: np.ndarray) -> np.ndarray:
    """B_major/A_minor >= 1 as a function of g = minor/major semi-axis in (0, 1] (cancellation free)."""
    g2 = g * g
    return elliprd(0.0, 1.0, g2) / elliprd(0.0, g2, 1.0)


def semi_axis_ratio(curvature_ratio) -> np.ndarray:
    """Minor/major semi-axis ratio g of the Hertz ellipse from the ratio of the gap curvatures.

    Solves ``R_D(0, 1, g**2) / R_D(0, g**2, 1) = curvature_ratio`` (module docstring) for g in (0, 1]
    by a bracketed Illinois (modified regula falsi) iteration on t = ln g, vectorised over arrays.

    Parameters
    ----------
    curvature_ratio : float or array  max(A, B) / min(A, B) >= 1 [-].

    Returns
    -------
    ndarray  g = b_minor / a_major in (0, 1] [-]; exactly 1 for curvature_ratio == 1.
    """
    ratio = array("curvature_ratio", curvature_ratio, minimum=1.0)
    ratio = np.atleast_1d(ratio)
    target = np.log(ratio)
    g_out = np.ones_like(ratio)
    todo = ratio > 1.0
    if np.any(todo):
        tgt = target[todo]

        def f(t):
            return np.log(_curvature_ratio_of_axis_ratio(np.exp(t))) - tgt

        # f(0) = -ln(ratio) < 0; f -> +inf as t -> -inf.  Start the lower end from Greenwood's
        # asymptote a/b ~ (B/A)**(2/3) (Greenwood 1985, J. Tribol. 107:501) and widen until it brackets.
        hi = np.zeros_like(tgt)
        f_hi = -tgt
        lo = -(2.0 / 3.0) * tgt - 1.0
        f_lo = f(lo)
        for _ in range(60):
            need = f_lo <= 0.0
            if not np.any(need):
                break
            lo = np.where(need, 2.0 * lo - 1.0, lo)
            f_lo = f(lo)
        else:  # pragma: no cover - only for absurd ratios beyond float range
            raise ValueError(f"curvature_ratio too large to bracket the eccentricity: {curvature_ratio!r}")
        side = np.zeros_like(tgt)
        t = hi.copy()
        for _ in range(200):
            t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            f_t = f(t)
            left = f_t > 0.0  # root lies in (t, hi]
            # Illinois: halve the function value kept on the side that did not move twice in a row
            f_hi = np.where(left & (side == 1), 0.5 * f_hi, f_hi)
            f_lo = np.where(~left & (side == -1), 0.5 * f_lo, f_lo)
            lo = np.where(left, t, lo)
            f_lo = np.where(left, f_t, f_lo)
            hi = np.where(left, hi, t)
            f_hi = np.where(left, f_hi, f_t)
            side = np.where(left, 1, -1)
            # converged when the bracket has collapsed or the log-residual is at rounding level
            if np.all((np.abs(hi - lo) <= 4e-16 * np.maximum(1.0, np.abs(t))) | (np.abs(f_t) <= 4e-16)):
                break
        g_out[todo] = np.exp(t)
    return g_out


def _ellipse_integrals(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K(m), E(m) with the parameter m = e**2 = 1 - g**2 (scipy convention)."""
    m = 1.0 - g * g
    return ellipk(m), ellipe(m)


def hertz_coefficients(theta):
    """Classic Hertz coefficients m, n, r versus the auxiliary angle theta.

    Definitions (Timoshenko & Goodier 1951, Theory of Elasticity, Sec. 140; the same normalisation as
    the xi*, eta*, psi*/xi* table of the Schaeffler *Technisches Taschenbuch*):

        cos(theta)   = |B - A| / (A + B)
        a_major      = m * s,   b_minor = n * s,   s = (3 N / (4 E* (A + B)))**(1/3)
        penetration  = r * s**2 * (A + B) = r * ((3 N / (4 E*))**2 (A + B))**(1/3)

    Exact expressions used here (derived from the module-docstring relations, g = n/m):

        n = (2 g E(m_e) / pi)**(1/3),   m = n / g,   r = 2 K(m_e) / (pi m),   m_e = 1 - g**2.

    m = n = r = 1 for the sphere (theta = 90 deg).

    Parameters
    ----------
    theta : float or array  Auxiliary angle in (0, pi/2] [rad].

    Returns
    -------
    (m, n, r) : tuple of float or arrays  Major-axis, minor-axis and approach coefficients [-].
    """
    th = array("theta", theta, "rad", allow_inf=True)
    if np.any(~(th > 0.0)) or np.any(~(th <= 0.5 * math.pi + 1e-15)):
        raise ValueError(f"theta must be in (0, pi/2] rad, got {theta!r}")
    cos_t = np.clip(np.cos(np.minimum(th, 0.5 * math.pi)), 0.0, 1.0)
    ratio = (1.0 + cos_t) / (1.0 - cos_t)  # B/A from cos(theta) = (B - A)/(A + B), B >= A
    g = semi_axis_ratio(ratio).reshape(ratio.shape)
    k_int, e_int = _ellipse_integrals(g)
    n = np.cbrt(2.0 * g * e_int / math.pi)
    m = n / g
    r = 2.0 * k_int / (math.pi * m)
    return _scalar_or_array(m), _scalar_or_array(n), _scalar_or_array(r)


# --------------------------------------------------------------------------------------------------
# contact result
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HertzContact:
    """Hertz solution of one (or an array of) elliptic contact(s).

    Attributes
    ----------
    a : float or ndarray  Semi-axis along the rolling direction x [m].
    b : float or ndarray  Semi-axis along the lateral direction y [m].
    penetration : float or ndarray  Mutual approach of distant points (rigid-body penetration) [m].
    p0 : float or ndarray  Maximum (central) contact pressure [Pa].
    normal_force : float or ndarray  Normal load [N].
    curvature_A : float or ndarray  Gap curvature coefficient A along x (h = A x^2 + B y^2) [1/m].
    curvature_B : float or ndarray  Gap curvature coefficient B along y [1/m].
    e_star : float  Contact modulus E* = E/(2(1-nu^2)) [Pa].
    """

    a: np.ndarray
    b: np.ndarray
    penetration: np.ndarray
    p0: np.ndarray
    normal_force: np.ndarray
    curvature_A: np.ndarray
    curvature_B: np.ndarray
    e_star: float

    def __post_init__(self):
        shapes = {np.shape(getattr(self, f)) for f in ("a", "b", "penetration", "p0", "normal_force")}
        if len(shapes) != 1:
            raise ValueError(f"HertzContact fields must share one shape, got shapes {sorted(shapes)}")
        positive("e_star", self.e_star, "Pa", allow_inf=True)

    @property
    def c(self):
        """Equivalent radius c = sqrt(a b) used by Kalker's creep coefficients [m]."""
        return np.sqrt(self.a * self.b)

    @property
    def area(self):
        """Contact area pi a b [m^2]."""
        return math.pi * self.a * self.b

    @property
    def a_over_b(self):
        """Semi-axis ratio a/b [-]; NaN for an unloaded contact (a = b = 0)."""
        a, b = np.asarray(self.a, dtype=float), np.asarray(self.b, dtype=float)
        return _scalar_or_array(np.divide(a, b, out=np.full(a.shape, np.nan), where=b > 0))

    @property
    def normal_stiffness(self):
        """Tangent normal stiffness dN/d(penetration) = 1.5 N / penetration [N/m]; 0 when unloaded."""
        n, d = np.asarray(self.normal_force, dtype=float), np.asarray(self.penetration, dtype=float)
        return _scalar_or_array(np.divide(1.5 * n, d, out=np.zeros(d.shape), where=d > 0))


def _geometry(A, B, E, nu):
    A = array("A", A, "1/m", minimum=0.0, strict_minimum=True)
    B = array("B", B, "1/m", minimum=0.0, strict_minimum=True)
    A, B = np.broadcast_arrays(A, B)
    E, nu = _material(E, nu)
    e_star = E / (2.0 * (1.0 - nu * nu))  # identical materials (Johnson 1985, Sec. 4.2)
    ratio = np.maximum(A, B) / np.minimum(A, B)
    g = semi_axis_ratio(ratio).reshape(ratio.shape)
    k_int, e_int = _ellipse_integrals(g)
    n = np.cbrt(2.0 * g * e_int / math.pi)  # minor-axis coefficient
    m = n / g  # major-axis coefficient
    r = 2.0 * k_int / (math.pi * m)  # approach coefficient
    x_is_major = A <= B  # the gap opens more slowly along x -> the patch is longer along x
    coef_a = np.where(x_is_major, m, n)
    coef_b = np.where(x_is_major, n, m)
    return A, B, e_star, coef_a, coef_b, m, n, r


def _pack(A, B, e_star, s, coef_a, coef_b, m, n, r, normal_force, penetration) -> HertzContact:
    apb = A + B
    a = coef_a * s
    b = coef_b * s
    # p0 = 3N/(2 pi a b) rewritten with N = (4/3) E* s^3 (A+B) so that an unloaded contact gives 0, not 0/0
    p0 = 2.0 * e_star * s * apb / (math.pi * m * n)
    return HertzContact(
        a=_scalar_or_array(a),
        b=_scalar_or_array(b),
        penetration=_scalar_or_array(np.asarray(penetration, dtype=float)),
        p0=_scalar_or_array(p0),
        normal_force=_scalar_or_array(np.asarray(normal_force, dtype=float)),
        curvature_A=_scalar_or_array(A),
        curvature_B=_scalar_or_array(B),
        e_star=e_star,
    )


def ellipse(A, B, normal_force, E: float = _STEEL_E, nu: float = _STEEL_NU) -> HertzContact:
    """Hertz contact ellipse for a prescribed normal load.

    Parameters
    ----------
    A : float or array  Gap curvature coefficient along the rolling direction x, h = A x^2 + B y^2 [1/m].
    B : float or array  Gap curvature coefficient along the lateral direction y [1/m].
    normal_force : float or array  Normal load N >= 0 [N]; N = 0 gives a = b = 0 (no error).
    E : float  Young's modulus of wheel and rail (same material) [Pa].
    nu : float  Poisson ratio of wheel and rail [-].

    Returns
    -------
    HertzContact  a along x, b along y, penetration, p0, normal_force (arrays broadcast together).
    """
    A, B, e_star, coef_a, coef_b, m, n, r = _geometry(A, B, E, nu)
    N = array("normal_force", normal_force, "N", minimum=0.0)
    A, B, coef_a, coef_b, m, n, r, N = np.broadcast_arrays(A, B, coef_a, coef_b, m, n, r, N)
    apb = A + B
    s = np.cbrt(3.0 * N / (4.0 * e_star * apb))  # Timoshenko & Goodier length scale
    penetration = r * s * s * apb
    return _pack(A, B, e_star, s, coef_a, coef_b, m, n, r, N, penetration)


def from_penetration(A, B, penetration, E: float = _STEEL_E, nu: float = _STEEL_NU) -> HertzContact:
    """Hertz contact ellipse and normal load for a prescribed penetration (mutual approach).

    Parameters
    ----------
    A : float or array  Gap curvature coefficient along x [1/m].
    B : float or array  Gap curvature coefficient along y [1/m].
    penetration : float or array  Mutual approach >= 0 [m]; 0 gives N = 0 (no error).
    E : float  Young's modulus [Pa].
    nu : float  Poisson ratio [-].

    Returns
    -------
    HertzContact  with normal_force = (4/3) E* s^3 (A + B), s = sqrt(penetration / (r (A + B))).
    """
    A, B, e_star, coef_a, coef_b, m, n, r = _geometry(A, B, E, nu)
    delta = array("penetration", penetration, "m", minimum=0.0)
    A, B, coef_a, coef_b, m, n, r, delta = np.broadcast_arrays(A, B, coef_a, coef_b, m, n, r, delta)
    apb = A + B
    s = np.sqrt(delta / (r * apb))
    N = 4.0 * e_star * s**3 * apb / 3.0
    return _pack(A, B, e_star, s, coef_a, coef_b, m, n, r, N, delta)


def penetration_coefficients(A, B, E: float = _STEEL_E, nu: float = _STEEL_NU):
    """Penetration-law coefficients for precomputing the Hertz spring in a time loop.

    For fixed curvatures the Hertz solution is a power law of the penetration d:
    ``N = k * d**1.5``, ``a = alpha * sqrt(d)``, ``b = beta * sqrt(d)``.  Tabulate these over the
    lateral shift once (e.g. on ``WheelRailLookup``) instead of solving Hertz every step.

    Parameters
    ----------
    A : float or array  Gap curvature along x [1/m].
    B : float or array  Gap curvature along y [1/m].
    E : float  Young's modulus [Pa].
    nu : float  Poisson ratio [-].

    Returns
    -------
    (k, alpha, beta) : Hertz constant [N/m^1.5], a/sqrt(d) [m^0.5], b/sqrt(d) [m^0.5].
    """
    A, B, e_star, coef_a, coef_b, m, n, r = _geometry(A, B, E, nu)
    apb = A + B
    inv = 1.0 / np.sqrt(r * apb)  # s / sqrt(d)
    k = 4.0 * e_star * apb * inv**3 / 3.0
    return _scalar_or_array(k), _scalar_or_array(coef_a * inv), _scalar_or_array(coef_b * inv)
