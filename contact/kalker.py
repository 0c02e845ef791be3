"""Kalker's linear-theory creepage coefficients C11, C22, C23, C33 of a Hertzian elliptic contact.

Definitions (Kalker 1967 thesis; Kalker 1990, *Three-dimensional elastic bodies in rolling contact*,
Sec. 1.4 and App. E), forces acting ON THE WHEEL, creepages (wheel - rail material velocity)/speed,
c = sqrt(a b), G the combined shear modulus, a semi-axis along the rolling direction x, b lateral:

    Fx = -G c^2 C11 xi_x
    Fy = -G c^2 C22 xi_y - G c^3 C23 phi
    Mz =  G c^3 C23 xi_y - G c^4 C33 phi          (C32 = -C23)

Table and citation chain (copied into this module on purpose: the package must not read the
project's reference-data folder at run time):

* C11, C22, C23: Kalker (1990), Table E.3, as coded in CONTACT (GitHub eve70a/CONTACT, Apache-2.0,
  ``src/m_hertz.f90`` subroutine ``linrol``, data ``cij(2,10,3,3)``), via the project's reference file
  ``data/kalker_creep_coefficients.txt``.  CONTACT's ``src/usetab_table.f90`` has a typo in row
  a/b = 0.8, C23 at nu = 0.25 ('1.15'); ``m_hertz.f90`` has 1.25, which is correct and monotonic, and
  is used here.
* C33: from the Kalker (1967) thesis table as reproduced e.g. in Johnson (1985) *Contact Mechanics*
  Table 8.2, transcribed FROM MEMORY by the author of the reference file (not found in any source
  available to this project); independently confirmed within ~2 % by a boundary-element computation
  recorded in the same file.  Treat C33 as +-2 %.

Interpolation rules (documented choices):

* Geometry: g = a/b for a/b <= 1 (first table half), g = b/a for a/b > 1 (second half); both halves
  hold the identical circle row at g = 1, so the two branches join continuously at a/b = 1.  For
  0.1 <= g <= 1 the coefficients are interpolated *linearly in g* between the tabulated rows
  g = 0.1, 0.2, ..., 1.0, separately for each tabulated nu (this is CONTACT's ``linrol`` rule).
* Poisson ratio: 1/C is interpolated by the quadratic through nu = 0, 0.25, 0.5 (``linrol``).
* Extension 0.05 <= g < 0.1 (a/b in [0.05, 0.1) or (10, 20]):
  - C11, C22, C23: Kalker's asymptotic expressions for g -> 0 (Kalker 1990 App. E, as coded in
    ``linrol``).  ``linrol`` switches to them abruptly below g = 0.101, where they differ from the
    table row g = 0.1 by up to 6 % (C23, a < b, nu = 0.5).  A jump in a creep coefficient would put a
    jump into the creep force of the time loop, so here the asymptote is multiplied by a correction
    that equals (table/asymptote) at g = 0.1 and decays linearly to 1 at g = 0.05:
        C(g) = C_asym(g) * (1 + (rho - 1) * (g - 0.05)/0.05),  rho = C_table(0.1)/C_asym(0.1).
    So C is continuous at g = 0.1 and purely Kalker's asymptote at g = 0.05.
  - C33: no asymptote is available to this project; C33 is extrapolated as a power law in g
    through the table rows g = 0.1 and 0.2 (log-log linear), separately for each tabulated nu,
    then interpolated in nu as above.  Documented extrapolation, accuracy unknown (C33 enters only
    the spin moment, not FASTSIM's forces).
"""
from __future__ import annotations

import math

import numpy as np

from quantities import array

__all__ = ["coefficients", "A_OVER_B_RANGE", "NU_RANGE", "TABLE_G", "TABLE_NU"]

A_OVER_B_RANGE = (0.05, 20.0)
NU_RANGE = (0.0, 0.5)
TABLE_G = np.round(np.arange(1, 11) * 0.1, 10)
TABLE_NU = np.array([0.0, 0.25, 0.5])

# Kalker (1990) Table E.3 (C11, C22, C23; CONTACT m_hertz.f90 linrol) + C33 (Kalker 1967, from
# memory, see module docstring).  Rows g = 0.1 ... 1.0; columns per coefficient nu = 0, 0.25, 0.5.
# fmt: off
_TABLE_A_LE_B = np.array([  # g = a/b
    # C11 (nu=0, .25, .5)   C22                   C23                     C33
    [2.51, 3.31, 4.85,     2.51, 2.52, 2.53,     0.334, 0.473, 0.731,    6.42, 8.28, 11.7],
    [2.59, 3.37, 4.81,     2.59, 2.63, 2.66,     0.483, 0.603, 0.809,    3.46, 4.27, 5.66],
    [2.68, 3.44, 4.80,     2.68, 2.75, 2.81,     0.607, 0.715, 0.889,    2.49, 2.96, 3.72],
    [2.78, 3.53, 4.82,     2.78, 2.88, 2.98,     0.720, 0.823, 0.977,    2.02, 2.32, 2.77],
    [2.88, 3.62, 4.83,     2.88, 3.01, 3.14,     0.827, 0.929, 1.07,     1.74, 1.93, 2.22],
    [2.98, 3.72, 4.91,     2.98, 3.14, 3.31,     0.930, 1.03, 1.18,      1.56, 1.68, 1.86],
    [3.09, 3.81, 4.97,     3.09, 3.28, 3.48,     1.03, 1.14, 1.29,       1.43, 1.50, 1.60],
    [3.19, 3.91, 5.05,     3.19, 3.41, 3.65,     1.13, 1.25, 1.40,       1.34, 1.37, 1.42],
    [3.29, 4.01, 5.12,     3.29, 3.54, 3.82,     1.23, 1.36, 1.51,       1.27, 1.27, 1.27],
    [3.40, 4.12, 5.20,     3.40, 3.67, 3.98,     1.33, 1.47, 1.63,       1.21, 1.19, 1.16],
])
_TABLE_A_GT_B = np.array([  # g = b/a
    [10.7, 11.7, 12.9,     10.7, 12.8, 16.0,     12.2, 14.6, 18.0,       0.795, 0.526, 0.228],
    [6.96, 7.78, 8.82,     6.96, 8.14, 9.79,     5.72, 6.63, 7.89,       0.828, 0.601, 0.341],
    [5.57, 6.34, 7.34,     5.57, 6.40, 7.51,     3.79, 4.32, 5.01,       0.868, 0.674, 0.446],
    [4.84, 5.57, 6.57,     4.84, 5.48, 6.31,     2.88, 3.24, 3.70,       0.912, 0.747, 0.549],
    [4.37, 5.10, 6.11,     4.37, 4.90, 5.56,     2.35, 2.62, 2.96,       0.958, 0.819, 0.650],
    [4.06, 4.78, 5.80,     4.06, 4.50, 5.04,     2.01, 2.23, 2.50,       1.01, 0.892, 0.751],
    [3.82, 4.54, 5.58,     3.82, 4.21, 4.67,     1.76, 1.95, 2.18,       1.05, 0.965, 0.852],
    [3.65, 4.36, 5.42,     3.65, 3.99, 4.39,     1.58, 1.75, 1.94,       1.10, 1.04, 0.954],
    [3.51, 4.22, 5.30,     3.51, 3.81, 4.16,     1.44, 1.59, 1.77,       1.16, 1.11, 1.06],
    [3.40, 4.12, 5.20,     3.40, 3.67, 3.98,     1.33, 1.47, 1.63,       1.21, 1.19, 1.16],
])
# fmt: on
# shape (case, row, coefficient, nu)
_TABLE = np.stack([_TABLE_A_LE_B, _TABLE_A_GT_B]).reshape(2, 10, 4, 3)

_G_ASYMPTOTE_START = 0.1  # below this the table is left (linrol uses 0.101)
_G_MIN = 0.05


def _interp_nu(c_at_nu: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """1/C quadratic through nu = 0, 0.25, 0.5 (CONTACT linrol); c_at_nu[..., 3]."""
    inv = (
        (nu - 0.25) * (nu - 0.5) * 8.0 / c_at_nu[..., 0]
        - (nu - 0.5) * nu * 16.0 / c_at_nu[..., 1]
        + nu * (nu - 0.25) * 8.0 / c_at_nu[..., 2]
    )
    return 1.0 / inv


def _table_at_g(case: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Linear-in-g interpolation of the table rows, for g in [0.1, 1]; returns (..., 4 coef, 3 nu)."""
    pos = np.clip(g * 10.0 - 1.0, 0.0, 9.0)  # row index 0 <-> g = 0.1
    low = np.minimum(np.floor(pos).astype(int), 8)
    frac = (pos - low)[..., None, None]
    return (1.0 - frac) * _TABLE[case, low] + frac * _TABLE[case, low + 1]


def _asymptotes(case: np.ndarray, g: np.ndarray, nu: np.ndarray):
    """Kalker's g -> 0 asymptotes of C11, C22, C23 (Kalker 1990 App. E, coded in CONTACT linrol)."""
    pi = math.pi
    # case 0: a << b (g = a/b)
    c11_0 = pi**2 / 4.0 / (1.0 - nu)
    c22_0 = np.full_like(g, pi**2 / 4.0)
    c23_0 = pi * np.sqrt(g) / 3.0 / (1.0 - nu) * (1.0 + nu * (np.log(16.0 / g) - 5.0))
    # case 1: a >> b (g = b/a)
    al = np.log(16.0 / g**2)
    c11_1 = 2.0 * pi / (al - 2.0 * nu) / g * (1.0 + (3.0 - math.log(4.0)) / (al - 2.0 * nu))
    den = (1.0 - nu) * al + 2.0 * nu
    c22_1 = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / den) / den
    c23_1 = 2.0 * pi / 3.0 / g**1.5 / ((1.0 - nu) * al - 2.0 + 4.0 * nu)
    first = case == 0
    return (
        np.where(first, c11_0, c11_1),
        np.where(first, c22_0, c22_1),
        np.where(first, c23_0, c23_1),
    )


def _inputs(a_over_b, nu) -> tuple[np.ndarray, np.ndarray]:
    """a/b and nu as broadcast float arrays, within ``A_OVER_B_RANGE`` and ``NU_RANGE``."""
    r = array("a_over_b", a_over_b, allow_inf=True)
    v = array("nu", nu, allow_inf=True)
    lo, hi = A_OVER_B_RANGE
    bad = (r < lo) | (r > hi)
    if np.any(bad):
        raise ValueError(f"a_over_b must be in [{lo}, {hi}] (table + asymptotes), got {r[bad].flat[0]!r}")
    bad = (v < NU_RANGE[0]) | (v > NU_RANGE[1])
    if np.any(bad):
        raise ValueError(f"nu must be in [{NU_RANGE[0]}, {NU_RANGE[1]}], got {v[bad].flat[0]!r}")
    return np.broadcast_arrays(r, v)


def coefficients(a_over_b, nu):
    """Kalker's creepage coefficients of an elliptic contact, interpolated as in the module docstring.

    Parameters
    ----------
    a_over_b : float or array  Semi-axis ratio a/b, a along the rolling direction, in [0.05, 20] [-].
    nu : float or array  Combined Poisson ratio of wheel and rail (same material), in [0, 0.5] [-].

    Returns
    -------
    (C11, C22, C23, C33) : floats or arrays broadcast from the inputs [-].

    Raises
    ------
    ValueError  a_over_b or nu outside the ranges above, or NaN.
    """
    r, v = _inputs(a_over_b, nu)
    scalar = r.ndim == 0
    r = np.atleast_1d(r).astype(float)
    v = np.atleast_1d(v).astype(float)
    case = (r > 1.0).astype(int)
    g = np.where(case == 0, r, 1.0 / r)

    in_table = g >= _G_ASYMPTOTE_START
    g_tab = np.maximum(g, _G_ASYMPTOTE_START)
    c_rows = _table_at_g(case, g_tab)  # (..., 4, 3): coefficient x nu
    out = _interp_nu(c_rows, v[..., None])  # (..., 4)

    if not np.all(in_table):
        # C11, C22, C23: Kalker asymptote, corrected to meet the table continuously at g = 0.1
        asym = np.stack(_asymptotes(case, g, v), axis=-1)
        asym_at_start = np.stack(_asymptotes(case, np.full_like(g, _G_ASYMPTOTE_START), v), axis=-1)
        rho = out[..., :3] / asym_at_start
        weight = ((g - _G_MIN) / (_G_ASYMPTOTE_START - _G_MIN))[..., None]
        blended = asym * (1.0 + (rho - 1.0) * weight)
        # C33: power law in g through rows 0.1 and 0.2, per tabulated nu, then nu-interpolation
        c33_01 = _TABLE[case, 0, 3]  # (..., 3 nu)
        c33_02 = _TABLE[case, 1, 3]
        slope = np.log(c33_02 / c33_01) / math.log(2.0)
        c33_nu = c33_01 * (g[..., None] / 0.1) ** slope
        c33 = 1.0 / (
            (v - 0.25) * (v - 0.5) * 8.0 / c33_nu[..., 0]
            - (v - 0.5) * v * 16.0 / c33_nu[..., 1]
            + v * (v - 0.25) * 8.0 / c33_nu[..., 2]
        )
        extended = np.concatenate([blended, c33[..., None]], axis=-1)
        out = np.where(in_table[..., None], out, extended)

    c11, c22, c23, c33 = (out[..., k] for k in range(4))
    if scalar:
        return float(c11[0]), float(c22[0]), float(c23[0]), float(c33[0])
    return c11, c22, c23, c33
