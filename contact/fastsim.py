"""FASTSIM tangential rolling contact (Kalker 1982) on a Hertzian ellipse, with a compiled kernel.

Kalker, J.J. (1982) 'A fast algorithm for the simplified theory of rolling contact', Vehicle System
Dynamics 11:1-13; Kalker (1990) *Three-dimensional elastic bodies in rolling contact*, Ch. 3.

Conventions (project interface, DESIGN Sec. 4):

* x rolling direction, y lateral; the ellipse has semi-axis a along x and b along y.  The leading
  edge (where material enters the patch) is x = +a(y), material leaves at x = -a(y).
* Creepages xi_x, xi_y [-] and spin phi [1/m] are (wheel - rail material velocity)/speed; the
  rigid slip is w = speed * (xi_x - phi y, xi_y + phi x) (Kalker 1990, Ch. 1).
* Tractions, forces and moment act ON THE WHEEL.  At small creepage (Kalker's linear theory,
  ``contact.kalker``): Fx = -G c^2 C11 xi_x, Fy = -G c^2 (C22 xi_y + c C23 phi), c^2 = a b,
  Mz = sum (x p_y - y p_x) dA (positive about +z), i.e. Kalker's Mz = G c^3 C23 xi_y - G c^4 C33 phi.

Algorithm.  The patch is cut into ``ny`` strips of equal width along x (strip centres
y_j = b (-1 + (j + 1/2) 2/ny)), each strip into ``nx`` cells of equal length 2 a(y_j)/nx.  Along a
strip the traction is marched from the leading edge (p = 0) to the trailing edge with the adhesion
update of the simplified theory (Kalker 1982)

    p_x <- p_x - step (xi_x / L1 - phi y / L3)
    p_y <- p_y - step (xi_y / L2 + phi x_mid / L3)

evaluated at the cell centres (first step = half a cell; x_mid is the mid-point of the step, which
makes the adhesion traction at the cell centres exact), and wherever |p| exceeds the traction bound
g = mu p_z the traction is scaled back onto it (slip).

Flexibilities (Kalker 1982):
  'original'  L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = pi a sqrt(a/b)/(4 C23 G): three parameters,
              which make FASTSIM reproduce the linear theory for Fx, Fy at small creepage.
  'weighted'  one flexibility L = (|xi_x| L1 + |xi_y| L2 + c |phi| L3)/sqrt(xi_x^2 + xi_y^2 + c^2 phi^2)
              (Kalker's weighted average as commonly quoted from Kalker 1982; the paper text was not
              available to cross-check), used for all three terms (the project default).  For
              combined creepage this L exceeds each L_i (e.g. (L1 + L2)/sqrt(2) for xi_x = xi_y), so
              the small-creepage forces are then 0.6-0.8 of the linear theory: prefer 'original' or
              'blended' where combined-creepage accuracy matters.
  'blended'   three flexibilities at small creepage shifting to one 'cross' flexibility at large
              creepage, after Vollebregt & Voltr (2023), 'Improved accuracy for FASTSIM using one or
              three flexibility parameters', Vehicle System Dynamics.  The paper itself could not be
              retrieved with this project's tools; the formulas are those of the reference
              implementation by the same author, CONTACT ``src/m_hertz.f90`` subroutine
              ``simpflex`` (GitHub eve70a/CONTACT, Apache-2.0):
                  L_crss = (xi_x^2 + xi_y^2 + (phi f4/f3)^2) /
                           (xi_x^2/L1 + xi_y^2/L2 + (phi f4/f3)^2/L3),  f3 = 8a/3, f4 = pi a^2/4
                  f_crp  = sqrt((xi_x^2 + xi_y^2 + phi^2)/(k_x^2 + k_y^2 + k_phi^2)),
                  k_x = mu N/(c^2 G C11), k_y = mu N/(c^2 G C22), k_phi = mu N/(c^3 G C23)
                  w = clip(f_crp / 3, 0, 1),  L_i <- (1 - w) L_i + w L_crss.
              (f_crp adds the dimensionless creepages to phi [1/m] exactly as simpflex does.)

Grid-consistent flexibilities.  On a finite grid the discrete sums over the cells differ from the
integrals over the ellipse by O(1/n^2) (e.g. +0.5 % in Fx at ny = 10).  Every L above is multiplied
by the ratio (discrete sum)/(integral) of its own adhesion traction shape (a pure number of nx, ny),
so that FASTSIM on ANY grid reproduces the linear theory for Fx and Fy exactly at small creepage
with 'original' flexibilities.  Likewise the traction bound is scaled so that its discrete integral
is exactly mu N; full sliding then gives |F| = mu N on any grid and |F| <= mu N always.

Traction bounds: 'parabolic' (Kalker 1982: p_z = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)) and
'elliptic' (Hertz: p_z = 3N/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2)).

Friction power.  In a slipping cell the local slip velocity of the wheel relative to the rail [m/s]
is ``s = speed * (L1 d_x, L2 d_y)/step``, where d = p_new - p_predicted is the traction increment the
bound refused (zero in adhesion); with one flexibility s equals the rigid slip in full sliding.
``friction_power`` [W] sums |p| |s| over the slip zone, with two discretisation choices that make it
satisfy the energy balance of the simplified theory (work of the creep forces = slip dissipation in
steady rolling): |p| is the step-mean traction (p_old + p_new)/2 (using the end-of-step traction
underestimates the power by up to 30 % at 10x10), and the traction left in the last cell is released
by slip over the final half cell to the trailing edge, where the bound vanishes.  A pure quadrature
factor (grid-dependent, ``_prepare_grid``) makes the step-mean sum integrate the bound like the
force sum.  With 'weighted' and no spin it then equals ``friction_power_tgamma`` within 0.25 % at
10x10 for creepage >= 0.3 x saturation (3.5 % at 0.05 x, where the power is tiny).  With
'original'/'blended', the spin part of the slip is converted with L1, L2 instead of L3 and the
power exceeds the T-gamma form by 2-30 % depending on spin (a limitation of three flexibilities,
for which no slip velocity is consistent with both adhesion and full sliding).
``friction_power_tgamma`` = speed (|Fx xi_x| + |Fy xi_y| + |Mz phi|) [W] is the T-gamma form, the
generalisation of the paper's Eq. (2) P = v T_y C_y to all creepages.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from quantities import array, choice, integer

from . import kalker

__all__ = [
    "FastsimResult",
    "FastsimFields",
    "creep_forces",
    "fastsim_batch",
    "fastsim_batch_fields",
    "creep_curves",
    "plot_creep_curves",
    "FLEXIBILITY_CODES",
    "BOUND_CODES",
    "OUT_FX",
    "OUT_FY",
    "OUT_MZ",
    "OUT_FRICTION_POWER",
    "OUT_FRICTION_POWER_TGAMMA",
    "OUT_SLIP_FRACTION",
    "N_OUT",
]

logger = logging.getLogger(__name__)

FLEXIBILITY_CODES = {"weighted": 0, "original": 1, "blended": 2}
BOUND_CODES = {"parabolic": 0, "elliptic": 1}

# columns of the kernel's output array
OUT_FX = 0
OUT_FY = 1
OUT_MZ = 2
OUT_FRICTION_POWER = 3
OUT_FRICTION_POWER_TGAMMA = 4
OUT_SLIP_FRACTION = 5
N_OUT = 6

_FLEX_WEIGHTED = 0
_FLEX_ORIGINAL = 1
_FLEX_BLENDED = 2
_BOUND_PARABOLIC = 0
_BOUND_ELLIPTIC = 1


# --------------------------------------------------------------------------------------------------
# compiled kernel
# --------------------------------------------------------------------------------------------------
# The grid is separable in normalised coordinates: strip j has half-length alpha_j = sqrt(1 - eta_j^2)
# (times a), and its cell centres sit at x = a alpha_j t_i with t_i = 1 - (2 i + 1)/nx for every
# strip.  All grid quantities are therefore products of a strip factor (length ny) and a cell factor
# (length nx), precomputed once per call and indexed directly (no array views in the hot loop).
_W_ALPHA, _W_ETA = range(2)
_N_WORK_STRIP = 2
_V_SIGMA, _V_T, _V_MID, _V_SHAPE = range(4)
_N_WORK_CELL = 4


@njit(cache=True, error_model="numpy")
def _prepare_grid(nx, ny, bound, strip_work, cell_work):
    """Fill the shared grid factors; return (q1, q3, qb, qp) (see _fastsim_one).

    q1, q3: ratios (discrete sum)/(integral over the unit ellipse) of the adhesion traction shapes
    from xi (8/3) and from phi (pi/4); L1, L2 are multiplied by q1 and L3 by q3.
    qb: integral/(discrete sum) of the bound shape (pi/2 parabolic, 2 pi/3 elliptic); the bound is
    multiplied by qb so that its discrete integral is exactly mu N.
    qp: (cell-centre sum of the bound)/(step-mean sum of the bound along a strip) - the friction
    power uses step-mean tractions and is multiplied by qp so both quadratures integrate the bound
    alike (full sliding then gives P = mu N |w| exactly).
    """
    d_eta = 2.0 / ny
    sum_a2 = 0.0
    sum_a3 = 0.0
    for j in range(ny):
        eta = -1.0 + (j + 0.5) * d_eta
        alpha = math.sqrt(1.0 - eta * eta)
        strip_work[_W_ALPHA, j] = alpha
        strip_work[_W_ETA, j] = eta
        sum_a2 += alpha * alpha
        sum_a3 += alpha * alpha * alpha
    sum_u = 0.0
    sum_v = 0.0
    trap_v = 0.0
    v_prev = 0.0
    t_prev = 1.0
    for i in range(nx):
        t = 1.0 - (2.0 * i + 1.0) / nx
        u = 1.0 - t * t  # (alpha^2 - x~^2)/alpha^2 at the cell centre
        v = math.sqrt(u) if bound == _BOUND_ELLIPTIC else u
        sigma = (1.0 if i == 0 else 2.0) / nx  # step length / (a alpha), first step is half a cell
        cell_work[_V_SIGMA, i] = sigma
        cell_work[_V_T, i] = t
        cell_work[_V_MID, i] = 0.5 * (t_prev + t)
        cell_work[_V_SHAPE, i] = v
        sum_u += u
        sum_v += v
        trap_v += 0.5 * (v_prev + v) * sigma
        v_prev = v
        t_prev = t
    trap_v += 0.5 * v_prev * (1.0 / nx)  # last half step to the trailing edge, where the bound is 0
    # s1 = sum_j sum_i (i + 1/2) dx~_j^2 deta = 2 deta sum_j alpha_j^2        (integral 8/3)
    # s3 = sum_j sum_i (alpha_j^2 u_i / 2) dx~_j deta = deta/nx sum alpha^3 sum u  (integral pi/4)
    q1 = (2.0 * d_eta * sum_a2) / (8.0 / 3.0)
    q3 = (d_eta / nx * sum_a3 * sum_u) / (0.25 * math.pi)
    if bound == _BOUND_ELLIPTIC:
        # bound shape alpha_j sqrt(u_i), cell width 2 alpha_j/nx
        qb = (2.0 * math.pi / 3.0) / (2.0 * d_eta / nx * sum_a2 * sum_v)
    else:
        qb = (0.5 * math.pi) / (2.0 * d_eta / nx * sum_a3 * sum_v)
    qp = (sum_v * 2.0 / nx) / trap_v
    return q1, q3, qb, qp


@njit(cache=True, error_model="numpy")
def _fastsim_one(a, b, fn, mu, G, c11, c22, c23, xi, eta_c, phi, speed, nx, ny, flex, bound,
                 q1, q3, qb, qp, strip_work, cell_work, out_row, store, px_f, py_f, sx_f, sy_f, slip_f):
    """FASTSIM for one contact; writes N_OUT values into out_row (and per-cell fields when store)."""
    for k in range(N_OUT):
        out_row[k] = 0.0
    if store:
        for j in range(ny):
            for i in range(nx):
                px_f[j, i] = 0.0
                py_f[j, i] = 0.0
                sx_f[j, i] = 0.0
                sy_f[j, i] = 0.0
                slip_f[j, i] = 0.0
    if not (a > 0.0 and b > 0.0 and fn > 0.0 and mu > 0.0 and G > 0.0):
        return  # no contact (e.g. wheel lift in the time loop): zero forces and power
    c = math.sqrt(a * b)
    # Kalker (1982) flexibilities, times the grid-consistency factors
    l1 = 8.0 * a / (3.0 * c11 * G) * q1
    l2 = 8.0 * a / (3.0 * c22 * G) * q1
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * G) * q3
    if flex == _FLEX_WEIGHTED:
        # Kalker's weighted single flexibility (Kalker 1982)
        den = math.sqrt(xi * xi + eta_c * eta_c + c * c * phi * phi)
        if den > 0.0:
            lw = (abs(xi) * l1 + abs(eta_c) * l2 + c * abs(phi) * l3) / den
        else:
            lw = l1
        l1 = lw
        l2 = lw
        l3 = lw
    elif flex == _FLEX_BLENDED:
        # Vollebregt & Voltr (2023) as coded in CONTACT m_hertz.f90 simpflex
        f43 = (0.25 * math.pi * a * a) / (8.0 * a / 3.0)
        sp = phi * f43
        num = xi * xi + eta_c * eta_c + sp * sp
        if num > 0.0:
            l_crss = num / (xi * xi / l1 + eta_c * eta_c / l2 + sp * sp / l3)
        else:
            l_crss = l1
        ch_x = mu * fn / (c * c * G * c11)
        ch_y = mu * fn / (c * c * G * c22)
        ch_p = mu * fn / (c * c * c * G * c23)
        f_crp = math.sqrt((xi * xi + eta_c * eta_c + phi * phi) / (ch_x * ch_x + ch_y * ch_y + ch_p * ch_p))
        w = min(1.0, max(0.0, f_crp / 3.0))
        l1 = (1.0 - w) * l1 + w * l_crss
        l2 = (1.0 - w) * l2 + w * l_crss
        l3 = (1.0 - w) * l3 + w * l_crss

    rx = xi / l1  # traction gradients from the creepages (Kalker 1982)
    ry = eta_c / l2
    rp = phi / l3
    if bound == _BOUND_ELLIPTIC:
        p_scale = mu * 1.5 * fn / (math.pi * a * b) * qb  # Hertz: 3N/(2 pi a b) sqrt(...)
    else:
        p_scale = mu * 2.0 * fn / (math.pi * a * b) * qb  # Kalker: 2N/(pi a b) (1 - ...)
    vl1 = speed * l1
    vl2 = speed * l2
    same_l = l1 == l2
    dy = 2.0 * b / ny
    sig_end = 1.0 / nx
    mid_end = 0.5 * (cell_work[_V_T, nx - 1] - 1.0)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    power = 0.0
    slip_area = 0.0
    total_area = 0.0
    for j in range(ny):
        alpha = strip_work[_W_ALPHA, j]
        y = b * strip_work[_W_ETA, j]
        h = a * alpha  # half-length of strip j
        gx = h * (rx - rp * y)  # x-gradient times a alpha, constant along the strip
        if bound == _BOUND_ELLIPTIC:
            g0 = p_scale * alpha
        else:
            g0 = p_scale * alpha * alpha
        px = 0.0
        py = 0.0
        sum_px = 0.0
        sum_py = 0.0
        sum_tpy = 0.0
        pw = 0.0
        n_slip = 0.0
        for i in range(nx):
            sigma = cell_work[_V_SIGMA, i]  # step / (a alpha)
            qx = px - sigma * gx  # adhesion update (Kalker 1982), mid-point rule for phi x
            qy = py - sigma * h * (ry + rp * h * cell_work[_V_MID, i])
            gb = g0 * cell_work[_V_SHAPE, i]  # traction bound mu p_z at the cell centre
            p2 = qx * qx + qy * qy
            if p2 > gb * gb:
                pn = math.sqrt(p2)
                scale = gb / pn
                nxv = qx * scale
                nyv = qy * scale
                # slip velocity [m/s]: the traction increment the bound refused, as displacement
                # rate, s = speed L (p_new - p_pred)/step; |s| step = speed L (|p_pred| - g) for one L
                if same_l:
                    ds = vl1 * (pn - gb)
                else:
                    ds = (1.0 - scale) * math.sqrt(vl1 * vl1 * qx * qx + vl2 * vl2 * qy * qy)
                mx = px + nxv  # twice the step-mean traction
                my = py + nyv
                pw += math.sqrt(mx * mx + my * my) * ds
                n_slip += 1.0
                if store:
                    step = sigma * h
                    sx_f[j, i] = vl1 * (nxv - qx) / step
                    sy_f[j, i] = vl2 * (nyv - qy) / step
                    slip_f[j, i] = 1.0
            else:
                nxv = qx
                nyv = qy
            px = nxv
            py = nyv
            sum_px += px
            sum_py += py
            sum_tpy += cell_work[_V_T, i] * py
            if store:
                px_f[j, i] = px
                py_f[j, i] = py
        # last half step to the trailing edge, where the bound is zero: the traction left in the last
        # cell is released by slip there.  This closes the strip's energy balance; it adds no force
        # (forces use the cell-centre tractions, a midpoint rule).
        qx = px - sig_end * gx
        qy = py - sig_end * h * (ry + rp * h * mid_end)
        pw += math.sqrt(px * px + py * py) * math.sqrt(vl1 * vl1 * qx * qx + vl2 * vl2 * qy * qy)
        da = 2.0 * h / nx * dy  # cell area of strip j
        fx += sum_px * da
        fy += sum_py * da
        mz += (h * sum_tpy - y * sum_px) * da
        power += 0.5 * pw * dy
        slip_area += n_slip * da
        total_area += nx * da
    out_row[OUT_FX] = fx
    out_row[OUT_FY] = fy
    out_row[OUT_MZ] = mz
    out_row[OUT_FRICTION_POWER] = power * qp
    out_row[OUT_FRICTION_POWER_TGAMMA] = speed * (abs(fx * xi) + abs(fy * eta_c) + abs(mz * phi))
    out_row[OUT_SLIP_FRACTION] = slip_area / total_area


@njit(cache=True, error_model="numpy")
def fastsim_batch(a, b, N, mu, G, C11, C22, C23, xi_x, xi_y, phi, speed, nx, ny, out,
                  flexibility=0, bound=0):
    """Compiled FASTSIM for a batch of contacts (time-loop kernel; no Python objects).

    Parameters
    ----------
    a, b : 1-D float64 arrays  Semi-axes along x and y [m].  a <= 0, b <= 0 or N <= 0 gives zeros.
    N : 1-D float64 array  Normal load [N].
    mu : 1-D float64 array  Friction coefficient [-].
    G : 1-D float64 array  Combined shear modulus [Pa].
    C11, C22, C23 : 1-D float64 arrays  Kalker coefficients (``contact.kalker.coefficients``) [-].
    xi_x, xi_y : 1-D float64 arrays  Longitudinal and lateral creepage [-].
    phi : 1-D float64 array  Spin creepage [1/m].
    speed : 1-D float64 array  Rolling speed [m/s] (scales the friction powers only).
    nx, ny : int  Cells per strip and number of strips (>= 2; not checked here).
    out : float64 array (n, N_OUT)  Output: columns OUT_FX [N], OUT_FY [N], OUT_MZ [N m],
          OUT_FRICTION_POWER [W], OUT_FRICTION_POWER_TGAMMA [W], OUT_SLIP_FRACTION [-].
    flexibility : int  FLEXIBILITY_CODES value (0 weighted, 1 original, 2 blended).
    bound : int  BOUND_CODES value (0 parabolic, 1 elliptic).

    The inputs are not validated here (speed); ``creep_forces()`` validates and then calls this kernel.
    Allocations: three small work arrays per call (grid factors), none per contact.
    """
    strip_work = np.empty((_N_WORK_STRIP, ny))
    cell_work = np.empty((_N_WORK_CELL, nx))
    q1, q3, qb, qp = _prepare_grid(nx, ny, bound, strip_work, cell_work)
    dummy = np.empty((1, 1))
    for k in range(a.shape[0]):
        _fastsim_one(a[k], b[k], N[k], mu[k], G[k], C11[k], C22[k], C23[k], xi_x[k], xi_y[k], phi[k],
                     speed[k], nx, ny, flexibility, bound, q1, q3, qb, qp, strip_work, cell_work, out[k],
                     False, dummy, dummy, dummy, dummy, dummy)


@njit(cache=True, error_model="numpy")
def fastsim_batch_fields(a, b, N, mu, G, C11, C22, C23, xi_x, xi_y, phi, speed, nx, ny, out,
                         flexibility, bound, px, py, sx, sy, slip):
    """As ``fastsim_batch`` (same arithmetic, identical results) and also stores per-cell fields,
    arrays of shape (n, ny, nx): tractions px, py [Pa], slip velocities sx, sy [m/s] and the slip
    indicator slip (1.0 slipping, 0.0 adhesion).
    """
    strip_work = np.empty((_N_WORK_STRIP, ny))
    cell_work = np.empty((_N_WORK_CELL, nx))
    q1, q3, qb, qp = _prepare_grid(nx, ny, bound, strip_work, cell_work)
    for k in range(a.shape[0]):
        _fastsim_one(a[k], b[k], N[k], mu[k], G[k], C11[k], C22[k], C23[k], xi_x[k], xi_y[k], phi[k],
                     speed[k], nx, ny, flexibility, bound, q1, q3, qb, qp, strip_work, cell_work, out[k],
                     True, px[k], py[k], sx[k], sy[k], slip[k])


# --------------------------------------------------------------------------------------------------
# Python interface
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FastsimFields:
    """Per-cell FASTSIM fields, each of shape (..., ny, nx) (strip j, cell i from the leading edge).

    Attributes
    ----------
    x, y : ndarray  Cell-centre coordinates in the contact frame [m].
    cell_area : ndarray  Cell area [m^2].
    normal_pressure : ndarray  Normal pressure p_z of the chosen traction bound (grid-normalised) [Pa].
    px, py : ndarray  Tangential traction on the wheel [Pa].
    slip_x, slip_y : ndarray  Local slip velocity of wheel relative to rail, 0 in adhesion [m/s].
    slipping : ndarray of bool  True where the cell slips.
    """

    x: np.ndarray
    y: np.ndarray
    cell_area: np.ndarray
    normal_pressure: np.ndarray
    px: np.ndarray
    py: np.ndarray
    slip_x: np.ndarray
    slip_y: np.ndarray
    slipping: np.ndarray


@dataclass(frozen=True)
class FastsimResult:
    """FASTSIM result for one contact or an array of contacts (arrays broadcast from the inputs).

    Attributes
    ----------
    fx : float or ndarray  Longitudinal creep force on the wheel [N].
    fy : float or ndarray  Lateral creep force on the wheel [N].
    mz : float or ndarray  Spin moment on the wheel about the contact normal [N m].
    friction_power : float or ndarray  Sum over slipping cells of |p| |slip velocity| dA [W].
    friction_power_tgamma : float or ndarray  speed (|Fx xi_x| + |Fy xi_y| + |Mz phi|) [W].
    slip_fraction : float or ndarray  Slipping fraction of the contact area [-].
    adhesion_fraction : float or ndarray  1 - slip_fraction [-].
    c11, c22, c23 : float or ndarray  Kalker coefficients used [-].
    flexibility : str  Flexibility option used.
    traction_bound : str  Traction bound used.
    nx, ny : int  Grid used.
    fields : FastsimFields or None  Per-cell fields when requested.
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    friction_power: np.ndarray
    friction_power_tgamma: np.ndarray
    slip_fraction: np.ndarray
    adhesion_fraction: np.ndarray
    c11: np.ndarray
    c22: np.ndarray
    c23: np.ndarray
    flexibility: str
    traction_bound: str
    nx: int
    ny: int
    fields: FastsimFields | None = None

    def __post_init__(self):
        choice("flexibility", self.flexibility, sorted(FLEXIBILITY_CODES))
        choice("traction_bound", self.traction_bound, sorted(BOUND_CODES))


def _scalar_or_array(x):
    return x[()] if x.ndim == 0 else x


def creep_forces(a, b, normal_force, mu, G, nu, xi_x, xi_y, phi, speed=1.0, nx=10, ny=10,
            flexibility="weighted", traction_bound="parabolic", fields=False) -> FastsimResult:
    """FASTSIM creep forces, spin moment, friction power and slip for Hertzian contact(s).

    All array inputs broadcast together; the compiled kernel ``fastsim_batch`` does the work, so the
    time loop (calling the kernel directly) and this function give identical numbers.

    Parameters
    ----------
    a : float or array  Semi-axis along the rolling direction x [m], > 0.
    b : float or array  Semi-axis along the lateral direction y [m], > 0; a/b in [0.05, 20].
    normal_force : float or array  Normal load N >= 0 [N]; N = 0 gives zero forces.
    mu : float or array  Coefficient of friction > 0 [-].
    G : float or array  Combined shear modulus > 0 [Pa].
    nu : float or array  Combined Poisson ratio in [0, 0.5] [-] (for the Kalker coefficients).
    xi_x : float or array  Longitudinal creepage (wheel - rail)/speed [-].
    xi_y : float or array  Lateral creepage [-].
    phi : float or array  Spin creepage [1/m].
    speed : float or array  Rolling speed >= 0 [m/s]; scales the friction powers only.
    nx : int  Cells per strip along x (>= 2).
    ny : int  Number of strips across y (>= 2).
    flexibility : str  'weighted' (default), 'original' or 'blended' (module docstring).
    traction_bound : str  'parabolic' (default, Kalker 1982) or 'elliptic' (Hertz).
    fields : bool  Also return per-cell tractions and slip velocities in ``result.fields``.

    Returns
    -------
    FastsimResult
    """
    flex_code = FLEXIBILITY_CODES[choice("flexibility", flexibility, sorted(FLEXIBILITY_CODES))]
    bound_code = BOUND_CODES[choice("traction_bound", traction_bound, sorted(BOUND_CODES))]
    nx = integer("nx", nx, minimum=2)
    ny = integer("ny", ny, minimum=2)
    xi_x = array("xi_x", xi_x)
    xi_y = array("xi_y", xi_y)
    phi = array("phi", phi, "1/m")
    nu = array("nu", nu)
    a = array("a", a, "m", minimum=0.0, strict_minimum=True)
    b = array("b", b, "m", minimum=0.0, strict_minimum=True)
    mu = array("mu", mu, minimum=0.0, strict_minimum=True)
    G = array("G", G, "Pa", minimum=0.0, strict_minimum=True)
    fn = array("normal_force", normal_force, "N", minimum=0.0)
    speed = array("speed", speed, "m/s", minimum=0.0)
    arrays = np.broadcast_arrays(a, b, fn, mu, G, nu, xi_x, xi_y, phi, speed)
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(x, dtype=np.float64).ravel() for x in arrays]
    a_f, b_f, fn_f, mu_f, g_f, nu_f, xi_f, eta_f, phi_f, v_f = flat
    c11, c22, c23, _ = kalker.coefficients(a_f / b_f, nu_f)
    c11 = np.ascontiguousarray(c11, dtype=np.float64)
    c22 = np.ascontiguousarray(c22, dtype=np.float64)
    c23 = np.ascontiguousarray(c23, dtype=np.float64)
    n = a_f.shape[0]
    out = np.zeros((n, N_OUT))
    field_obj = None
    if fields:
        px = np.zeros((n, ny, nx))
        py = np.zeros_like(px)
        sx = np.zeros_like(px)
        sy = np.zeros_like(px)
        slip = np.zeros_like(px)
        fastsim_batch_fields(a_f, b_f, fn_f, mu_f, g_f, c11, c22, c23, xi_f, eta_f, phi_f, v_f, nx, ny, out,
                             flex_code, bound_code, px, py, sx, sy, slip)
        field_obj = _make_fields(a_f, b_f, fn_f, nx, ny, bound_code, shape, px, py, sx, sy, slip)
    else:
        fastsim_batch(a_f, b_f, fn_f, mu_f, g_f, c11, c22, c23, xi_f, eta_f, phi_f, v_f, nx, ny, out,
                      flex_code, bound_code)

    def col(k):
        return _scalar_or_array(out[:, k].reshape(shape))

    slip_fraction = col(OUT_SLIP_FRACTION)
    return FastsimResult(
        fx=col(OUT_FX),
        fy=col(OUT_FY),
        mz=col(OUT_MZ),
        friction_power=col(OUT_FRICTION_POWER),
        friction_power_tgamma=col(OUT_FRICTION_POWER_TGAMMA),
        slip_fraction=slip_fraction,
        adhesion_fraction=1.0 - slip_fraction,
        c11=_scalar_or_array(c11.reshape(shape)),
        c22=_scalar_or_array(c22.reshape(shape)),
        c23=_scalar_or_array(c23.reshape(shape)),
        flexibility=flexibility,
        traction_bound=traction_bound,
        nx=nx,
        ny=ny,
        fields=field_obj,
    )


def _make_fields(a, b, fn, nx, ny, bound_code, shape, px, py, sx, sy, slip) -> FastsimFields:
    work = (np.empty((_N_WORK_STRIP, ny)), np.empty((_N_WORK_CELL, nx)))
    _, _, qb, _ = _prepare_grid(nx, ny, bound_code, *work)
    eta = -1.0 + (np.arange(ny) + 0.5) * (2.0 / ny)
    alpha = np.sqrt(1.0 - eta**2)
    xn = alpha[:, None] * (1.0 - (np.arange(nx)[None, :] + 0.5) * (2.0 / nx))  # x/a at cell centres
    x = a[:, None, None] * xn[None]
    y = b[:, None, None] * np.broadcast_to(eta[:, None], (ny, nx))[None]
    area = (2.0 * a[:, None, None] * alpha[None, :, None] / nx) * (2.0 * b[:, None, None] / ny)
    area = np.broadcast_to(area, x.shape)
    q = np.maximum(alpha[:, None] ** 2 - xn**2, 0.0)[None]
    ab = (a * b)[:, None, None]
    load = fn[:, None, None]
    if bound_code == _BOUND_ELLIPTIC:
        pz = 1.5 * load / (math.pi * ab) * qb * np.sqrt(q)
    else:
        pz = 2.0 * load / (math.pi * ab) * qb * q
    full = (*shape, ny, nx)
    return FastsimFields(
        x=x.reshape(full),
        y=y.reshape(full),
        cell_area=np.array(area).reshape(full),
        normal_pressure=pz.reshape(full),
        px=px.reshape(full),
        py=py.reshape(full),
        slip_x=sx.reshape(full),
        slip_y=sy.reshape(full),
        slipping=(slip > 0.5).reshape(full),
    )


# --------------------------------------------------------------------------------------------------
# creep curves for the demo
# --------------------------------------------------------------------------------------------------
def creep_curves(a_over_b=(0.3, 1.0, 3.0), c=6.0e-3, normal_force=50e3, mu=0.35, G=8.0e10, nu=0.28,
                 creepage_max=None, n_points=81, nx=20, ny=20, flexibility="weighted",
                 traction_bound="parabolic"):
    """Creep-force curves Fy(xi_y) and Fx(xi_x) for a few ellipse shapes of equal area.

    Parameters
    ----------
    a_over_b : sequence of float  Ellipse shapes a/b [-]; a = c sqrt(a/b), b = c / sqrt(a/b).
    c : float  Equivalent radius sqrt(a b) [m].
    normal_force : float  Normal load [N].
    mu : float  Friction coefficient [-].
    G : float  Shear modulus [Pa].
    nu : float  Poisson ratio [-].
    creepage_max : float or None  Largest creepage [-]; default 2 x the largest saturation creepage
        3 mu N / (G c^2 C) of the shapes (Kalker/Vermeulen-Johnson scale).
    n_points : int  Number of creepage values from -creepage_max to +creepage_max.
    nx, ny : int  FASTSIM grid.
    flexibility, traction_bound : str  As for ``creep_forces``.

    Returns
    -------
    dict  'creepage' [-] (n_points), and per shape arrays (len(a_over_b), n_points):
          'fy_over_mu_n' (pure lateral creepage), 'fx_over_mu_n' (pure longitudinal creepage),
          'fy_linear_over_mu_n', 'fx_linear_over_mu_n' (Kalker linear theory) [-]; 'a_over_b'.
    """
    shapes = np.asarray(a_over_b, dtype=float)
    a = c * np.sqrt(shapes)
    b = c / np.sqrt(shapes)
    c11, c22, _, _ = kalker.coefficients(shapes, nu)
    if creepage_max is None:
        sat = 3.0 * mu * normal_force / (G * c * c * np.minimum(c11, c22))
        creepage_max = 2.0 * float(np.max(sat))
    s = np.linspace(-creepage_max, creepage_max, n_points)
    A = a[:, None]
    B = b[:, None]
    S = s[None, :]
    zero = np.zeros_like(S)
    lat = creep_forces(A, B, normal_force, mu, G, nu, zero, S, zero, nx=nx, ny=ny, flexibility=flexibility,
                  traction_bound=traction_bound)
    lon = creep_forces(A, B, normal_force, mu, G, nu, S, zero, zero, nx=nx, ny=ny, flexibility=flexibility,
                  traction_bound=traction_bound)
    mun = mu * normal_force
    return {
        "a_over_b": shapes,
        "creepage": s,
        "fy_over_mu_n": lat.fy / mun,
        "fx_over_mu_n": lon.fx / mun,
        "fy_linear_over_mu_n": -G * c * c * c22[:, None] * S / mun,
        "fx_linear_over_mu_n": -G * c * c * c11[:, None] * S / mun,
    }


def plot_creep_curves(path, **kwargs):
    """Plot FASTSIM creep curves (Fy/(mu N) vs xi_y and Fx/(mu N) vs xi_x) to an image file.

    Parameters
    ----------
    path : str or Path  Output image file (format from the suffix, e.g. .png).
    **kwargs  Passed to ``creep_curves``.

    Returns
    -------
    Path  The written file.
    """
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = creep_curves(**kwargs)
    s = data["creepage"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for k, r in enumerate(data["a_over_b"]):
        (line,) = axes[0].plot(s * 1e3, data["fy_over_mu_n"][k], label=f"a/b = {r:g}")
        lin = np.clip(data["fy_linear_over_mu_n"][k], -1.2, 1.2)
        axes[0].plot(s * 1e3, lin, "--", color=line.get_color(), lw=0.8)
        (line,) = axes[1].plot(s * 1e3, data["fx_over_mu_n"][k], label=f"a/b = {r:g}")
        lin = np.clip(data["fx_linear_over_mu_n"][k], -1.2, 1.2)
        axes[1].plot(s * 1e3, lin, "--", color=line.get_color(), lw=0.8)
    axes[0].set_xlabel("lateral creepage xi_y [1e-3]")
    axes[0].set_ylabel("F / (mu N) [-]")
    axes[0].set_title("Fy (pure lateral creepage)")
    axes[1].set_xlabel("longitudinal creepage xi_x [1e-3]")
    axes[1].set_title("Fx (pure longitudinal creepage)")
    for ax in axes:
        ax.set_ylim(-1.15, 1.15)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("FASTSIM creep curves (dashed: Kalker linear theory), forces on the wheel")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    logger.info("wrote creep curves to %s", path)
    return path
