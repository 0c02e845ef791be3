"""Receptance of an infinite, periodically (discretely) supported, curved Euler-Bernoulli rail: the
paper's generalised-wavenumber method (Sec. 3.1.1, Eqs. 24-32) with the point-support coupling restored.

Model
-----
One rail, one direction at a time (the paper's Eqs. 16 and 21 are uncoupled), time factor exp(+i omega t),
rail displacement u positive in the direction of the unit load F applied at x0, fasteners (spring k and
viscous dashpot c, k* = k + i omega c, Eq. 23 text) at x_j = j d_f:

    a4 u'''' + a3 u''' + a2 u'' - m omega**2 u = F delta(x - x0) - sum_j k* u(x_j) delta(x - x_j)

    vertical (Eq. 21): a4 = E* I_v,  a3 = -(E* I_v + G* J)/R**3,  a2 = -G* J / R**2
    lateral  (Eq. 16): a4 = E* I_l,  a3 = 0,                     a2 = +E* I_l / R**2

with E* = E (1 + i eta), G* = G (1 + i eta) (Eqs. 22-23).  For a space harmonic exp(i s x) the beam's
dynamic stiffness is D(s) = a4 s**4 - i a3 s**3 - a2 s**2 - m omega**2, which is the paper's alpha_m of
Eq. (29) with s = xi_m - kappa, *without* the support term.

Which reading of the paper and why
----------------------------------
Eqs. (28)-(29) as printed put the fastener term d_f k* on the diagonal of M, alpha_m = d_f (D(s_m) + k*).
That is the Galerkin projection of a *continuous* foundation of stiffness k* per unit length: the space
harmonics are then uncoupled, the period d_f drops out of the physics, and the receptance (31)-(32)
(one harmonic, with kappa = (omega - omega_f)/v undefined for the stationary load v = 0 that the paper
then assumes) cannot show the pinned-pinned resonance that a discretely supported rail has.  The
units also do not close (k_z is in N/m, a foundation needs N/m^2; Eq. (33) indeed adds k_z* directly).
A point support at x_j acts on *all* space harmonics: its force k* u(x_j) = k* sum_n B_n exp(i s_n x_j)
projects onto every harmonic with weight 1/d_f, i.e. M = diag(d_f D(s_n)) + k* 1 1^T (a rank-one
coupling), the standard result for periodic point supports (Mead 1970, J. Sound Vib. 11(2) 181-197;
Mead 1996, J. Sound Vib. 190(3) 495-524; Sheng, Jones & Thompson 2005, J. Sound Vib. 282 125-149,
stationary-load case).  We implement that corrected formulation.  Solving the rank-one system by the
Sherman-Morrison formula and integrating the Floquet components over the Brillouin zone gives, with
S_y(kappa) = sum_n exp(i s_n y)/D(s_n) and s_n = kappa + 2 pi n / d_f:

    alpha(x, x0) = (1/2pi) int_{-pi/d}^{pi/d} [ S_{x-x0} - (k*/d) S_x S_{-x0} / (1 + (k*/d) S_0) ] dkappa

(the 1/(2 pi) of Eqs. 31-32 is this Brillouin-zone integral; the unit load's harmonic content
(d_f/v) e^{i kappa x0} of Eq. 30 becomes d_f e^{-i s_n x0} for the stationary load).  Keeping only
the diagonal of the rank-one coupling would give a continuous foundation of s = k*/d_f (the printed
Eq. 29 has k* itself there), i.e. ``track_models.analytic.continuous_receptance``.

Two evaluations of the same receptance are provided:

* ``n_harmonics=N`` (space harmonics): the formula above with harmonics n = -N..N and an
  ``n_kappa``-point midpoint rule over the Brillouin zone (spectrally accurate for a periodic analytic
  integrand).  This is the paper's Eq. (24) structure; truncation error ~ N**-3.
* ``n_harmonics=None`` (default, transfer matrix): the N -> infinity limit in closed form.
  The Floquet (Bloch) waves of one bay are the eigenvectors of the bay transfer matrix of the state
  (u, u', u'', u''') (Mead 1970, 1996): free-beam propagation exp(A l) between supports and the shear
  jump -k* u / a4 at a support.  The load's shear jump F / a4 at x0 is then matched to the two waves
  decaying towards +x and the two decaying towards -x (4 x 4 solve).  Exact, and vectorised over
  frequency (2000 frequencies in ~0.1 s).  Tests show both evaluations agree to < 1e-3.

Undamped systems (c = 0 and eta = 0) are evaluated in the limit of vanishing damping (limiting
absorption): the inertia term uses omega (1 - 1e-8 i), which selects outgoing waves and changes the
response by ~1e-8 relative.

Curvature terms: implemented exactly as printed in Eq. (29) (1/R**3 on the odd term).  Substituting
Eq. (20) into Eq. (17) would give 1/R**2 on that term, and an odd-derivative term is in any case
unusual for a beam whose curve is symmetric under x -> -x; ``beam_coefficients(..., odd_term="eq17")``
gives that alternative.  Either way the 1/R terms are tiny for rails (EI_v/R**3 ~ 0.25 N at R = 300 m
against EI_v s**4 ~ 1e9 N/m^2 at the on-pad wavenumbers): see ``track_models.studies``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

import quantities as q
from track_models.params import DEFAULT_TRACK
from track_models.sections import CHN60

__all__ = [
    "BeamCoefficients",
    "beam_coefficients",
    "receptance",
    "propagation_constants",
    "band_edge_frequencies",
    "rail_on_pad_frequency",
    "pinned_pinned_frequency",
    "DIRECTIONS",
]

logger = logging.getLogger(__name__)

DIRECTIONS = ("vertical", "lateral")
_LIMITING_ABSORPTION = 1e-8  # relative imaginary part of omega for undamped systems (see docstring)
_SECTION_ATTRIBUTES = ("E", "G", "I_vertical", "I_lateral", "torsion_constant", "mass_per_length")


# --------------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------------
def _frequencies(freqs) -> np.ndarray:
    f = q.array("freqs", freqs, "Hz", minimum=0.0)
    if f.ndim > 1:
        raise ValueError(f"freqs must be a scalar or 1-D array [Hz], got shape {f.shape}")
    return f


def _stiffness(direction, kz, ky) -> float:
    """The fastener stiffness acting in `direction` [N/m], checked (> 0)."""
    return q.positive("kz", kz, "N/m") if direction == "vertical" else q.positive("ky", ky, "N/m")


def _support(direction, sleeper_spacing, kz, cz, ky, cy) -> tuple[float, float, float]:
    """(d_f [m], k [N/m], c [N s/m]) of the fasteners acting in `direction`, checked."""
    d = q.positive("sleeper_spacing", sleeper_spacing, "m")
    k = _stiffness(direction, kz, ky)
    c = q.nonnegative("cz", cz, "N s/m") if direction == "vertical" else q.nonnegative("cy", cy, "N s/m")
    return d, k, c


def _resolve_section(section):
    """The rail section: a RailSection-like object (E, G, I_vertical, I_lateral, torsion_constant,
    mass_per_length in SI units); None means ``track_models.sections.CHN60``."""
    if section is None:
        section = CHN60
    missing = [a for a in _SECTION_ATTRIBUTES if not hasattr(section, a)]
    if missing:
        raise ValueError(
            f"section must provide {', '.join(_SECTION_ATTRIBUTES)} (SI units); {section!r} lacks "
            f"{', '.join(missing)}"
        )
    for name, unit in zip(_SECTION_ATTRIBUTES, ("Pa", "Pa", "m^4", "m^4", "m^4", "kg/m"), strict=True):
        q.positive(f"section.{name}", getattr(section, name), unit)
    return section


# --------------------------------------------------------------------------------------------------
# the beam operator
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BeamCoefficients:
    """Coefficients of the rail operator a4 u'''' + a3 u''' + a2 u'' - m omega**2 u (Eqs. 16, 21).

    a4 : complex  Bending stiffness E* I [N m^2].
    a3 : complex  Odd curvature term [N m] (vertical only, Eq. 21).
    a2 : complex  Curvature term [N] (GJ/R**2 vertical, Eq. 21; EI/R**2 lateral, Eq. 16).
    mass_per_length : float  Rail mass per unit length m [kg/m].
    """

    a4: complex
    a3: complex
    a2: complex
    mass_per_length: float

    def __post_init__(self):
        if not (np.real(self.a4) > 0 and np.isfinite(self.a4)):
            raise ValueError(
                f"a4 (bending stiffness) must have a positive real part [N m^2], got {self.a4!r}"
            )
        if not np.isfinite(self.a3) or not np.isfinite(self.a2):
            raise ValueError(f"a3 and a2 must be finite, got a3={self.a3!r}, a2={self.a2!r}")
        q.positive("mass_per_length", self.mass_per_length, "kg/m")

    def dynamic_stiffness(self, wavenumber, omega) -> np.ndarray:
        """D(s) = a4 s**4 - i a3 s**3 - a2 s**2 - m omega**2 for exp(i s x) [N/m^2] (Eq. 29 less k*).

        wavenumber : array  s [rad/m].   omega : array  Angular frequency [rad/s] (broadcast with s).
        """
        s = np.asarray(wavenumber)
        return self.a4 * s**4 - 1j * self.a3 * s**3 - self.a2 * s**2 - self.mass_per_length * omega**2


def beam_coefficients(
    section=None, direction="vertical", radius=DEFAULT_TRACK.radius, loss_factor=DEFAULT_TRACK.loss_factor,
    odd_term="paper",
) -> BeamCoefficients:
    """Rail operator coefficients for one direction (Eq. 21 vertical, Eq. 16 lateral).

    Parameters
    ----------
    section : RailSection-like  E [Pa], G [Pa], I_vertical [m^4], I_lateral [m^4], torsion_constant J
        [m^4], mass_per_length [kg/m]; None: ``track_models.sections.CHN60``.
    direction : str  "vertical" or "lateral".
    radius : float  Curve radius R [m], > 0 (math.inf: straight track).
    loss_factor : float  Rail material loss factor eta [-]: E* = E(1 + i eta), G* = G(1 + i eta) (Eq. 22).
    odd_term : str  "paper": (E I_v + G J)/R**3 on u''' as printed in Eqs. (21), (29), (33);
        "eq17": (E I_v + G J)/R**2, what substituting Eq. (20) into Eq. (17) gives.
    """
    section = _resolve_section(section)
    direction = q.choice("direction", direction, DIRECTIONS)
    R = q.positive("radius", radius, "m", allow_inf=True)
    eta = q.nonnegative("loss_factor", loss_factor)
    q.choice("odd_term", odd_term, ("paper", "eq17"))
    damp = 1.0 + 1j * eta
    EI_v = section.E * section.I_vertical * damp
    EI_l = section.E * section.I_lateral * damp
    GJ = section.G * section.torsion_constant * damp
    curvature = 0.0 if math.isinf(R) else 1.0 / R
    m = float(section.mass_per_length)
    if direction == "vertical":
        power = 3 if odd_term == "paper" else 2
        a3 = -(EI_v + GJ) * curvature**power  # Eq. (21): -(E I_y + M_s I_d)/R^3 d3u/dx3
        a2 = -GJ * curvature**2  # Eq. (21): -(M_s I_d)/R^2 d2u/dx2
        return BeamCoefficients(a4=EI_v, a3=a3, a2=a2, mass_per_length=m)
    a2 = EI_l * curvature**2  # Eq. (16): E I_z (u'''' + u''/R^2)
    return BeamCoefficients(a4=EI_l, a3=0.0 + 0.0j, a2=a2, mass_per_length=m)


def _inertia_omega(omega: np.ndarray, damped: bool) -> np.ndarray:
    """Angular frequency used in the inertia term (limiting absorption when nothing is damped)."""
    if damped:
        return omega.astype(complex)
    return omega * (1.0 - 1j * _LIMITING_ABSORPTION)


# --------------------------------------------------------------------------------------------------
# closed form: bay transfer matrix and Floquet waves (Mead 1970, 1996)
# --------------------------------------------------------------------------------------------------
def _companion(coeffs: BeamCoefficients, omega_inertia: np.ndarray) -> np.ndarray:
    """State matrix A of y = (u, u', u'', u''') with y' = A y between supports, shape (nf, 4, 4)."""
    nf = omega_inertia.size
    A = np.zeros((nf, 4, 4), dtype=complex)
    A[:, 0, 1] = A[:, 1, 2] = A[:, 2, 3] = 1.0
    # a4 u'''' = -a3 u''' - a2 u'' + m omega^2 u   (Eq. 21 / Eq. 16 between supports)
    A[:, 3, 0] = coeffs.mass_per_length * omega_inertia**2 / coeffs.a4
    A[:, 3, 2] = -coeffs.a2 / coeffs.a4
    A[:, 3, 3] = -coeffs.a3 / coeffs.a4
    return A


def _expm(X: np.ndarray) -> np.ndarray:
    """Matrix exponential of a stack of small matrices, shape (n, 4, 4), by scaling and squaring with a
    degree-18 Taylor polynomial (Moler & Van Loan 2003, SIAM Rev. 45(1) 3-49, "method 3").

    After scaling, ||X / 2^s||_inf <= 1/2 and the truncation error is <= 0.5**19/19! ~ 1e-23; the s
    squarings amplify round-off by ~2^s (s <= 12 below 5 kHz for rails).  Matrices are grouped by s,
    so the stack is vectorised (scipy.linalg.expm loops over a stack and was 30x slower here).
    """
    norms = np.abs(X).sum(axis=-1).max(axis=-1)
    squarings = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / 0.5))).astype(int)
    out = np.empty_like(X)
    eye = np.eye(X.shape[-1], dtype=X.dtype)
    for s in np.unique(squarings):
        idx = np.nonzero(squarings == s)[0]
        Y = X[idx] / 2.0**s
        term = np.broadcast_to(eye, Y.shape).copy()
        total = term.copy()
        for k in range(1, 19):
            term = term @ Y / k
            total += term
        for _ in range(s):
            total = total @ total
        out[idx] = total
    return out


def _bay_transfer(coeffs, omega, k_support, d, x0, damped) -> np.ndarray:
    """Transfer matrix from x0 to x0 + d across one support (at d), shape (nf, 4, 4)."""
    A = _companion(coeffs, _inertia_omega(omega, damped))
    nf = omega.size
    jump = np.broadcast_to(np.eye(4, dtype=complex), (nf, 4, 4)).copy()
    jump[:, 3, 0] -= k_support / coeffs.a4  # shear jump a4 [u'''] = -k* u at the support
    after = _expm(A * (d - x0))
    before = _expm(A * x0) if x0 > 0 else np.broadcast_to(np.eye(4, dtype=complex), (nf, 4, 4))
    return before @ jump @ after


def _floquet(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and eigenvectors of T sorted by |lambda|: columns 0, 1 decay towards +x."""
    lam, vec = np.linalg.eig(T)
    order = np.argsort(np.abs(lam), axis=1)
    lam = np.take_along_axis(lam, order, axis=1)
    vec = np.take_along_axis(vec, order[:, None, :], axis=2)
    return lam, vec


def _receptance_transfer_matrix(coeffs, omega, k_support, d, x0, damped) -> np.ndarray:
    T = _bay_transfer(coeffs, omega, k_support, d, x0, damped)
    _, vec = _floquet(T)
    # y(x0+) = V_R a (decays to +x), y(x0-) = V_L b (decays to -x); y(x0+) - y(x0-) = (0,0,0,F/a4)
    system = np.concatenate([vec[:, :, :2], -vec[:, :, 2:]], axis=2)
    rhs = np.zeros((omega.size, 4, 1), dtype=complex)
    rhs[:, 3, 0] = 1.0 / coeffs.a4
    amplitudes = np.linalg.solve(system, rhs)[:, :, 0]
    return np.einsum("fj,fj->f", vec[:, 0, :2], amplitudes[:, :2])


# --------------------------------------------------------------------------------------------------
# the paper's structure: space harmonics + Brillouin-zone integral, with the support coupling
# --------------------------------------------------------------------------------------------------
def _receptance_space_harmonics(
    coeffs, omega, k_support, d, x0, damped, n_harmonics, n_kappa, chunk=128
) -> np.ndarray:
    n = np.arange(-n_harmonics, n_harmonics + 1)
    kappa = (np.arange(n_kappa) + 0.5) / n_kappa * (2.0 * math.pi / d) - math.pi / d  # midpoint rule
    s = kappa[:, None] + 2.0 * math.pi * n[None, :] / d  # s_n = kappa + xi_n, Eq. (25)
    stiffness_without_inertia = coeffs.dynamic_stiffness(s, 0.0)  # Eq. (29) less k* and m omega^2
    phase_n = np.exp(1j * 2.0 * math.pi * n * x0 / d)
    phase_kappa = np.exp(1j * kappa * x0)
    omega_i = _inertia_omega(omega, damped)
    out = np.empty(omega.size, dtype=complex)
    for start in range(0, omega.size, chunk):
        sl = slice(start, start + chunk)
        inverse = 1.0 / (
            stiffness_without_inertia[None] - coeffs.mass_per_length * omega_i[sl, None, None] ** 2
        )
        s0 = inverse.sum(axis=-1)
        s_plus = (inverse @ phase_n) * phase_kappa  # S_{x0}
        s_minus = (inverse @ np.conj(phase_n)) * np.conj(phase_kappa)  # S_{-x0}
        r = (k_support[sl] / d)[:, None]
        # Sherman-Morrison on M = diag(d D_n) + k* 1 1^T; point response x = x0 (S_{x-x0} = S_0)
        integrand = s0 - r * s_plus * s_minus / (1.0 + r * s0)
        out[sl] = integrand.mean(axis=-1) / d  # (1/2pi) * (2pi/d) * mean over the zone
    return out


# --------------------------------------------------------------------------------------------------
# public functions
# --------------------------------------------------------------------------------------------------
def receptance(
    freqs, x=0.0, direction="vertical", section=None, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing,
    kz=DEFAULT_TRACK.kz, cz=DEFAULT_TRACK.cz, ky=DEFAULT_TRACK.ky, cy=DEFAULT_TRACK.cy,
    radius=DEFAULT_TRACK.radius, loss_factor=DEFAULT_TRACK.loss_factor, n_harmonics=None, n_kappa=128,
    odd_term="paper",
) -> np.ndarray:
    """Point receptance of the infinite, discretely supported, curved rail [m/N] (Eqs. 24-32, corrected).

    Parameters
    ----------
    freqs : float or 1-D array  Frequencies [Hz], >= 0.
    x : float  Load and response position along the rail [m], measured from a fastener (x = 0 above a
        sleeper, x = d_f/2 mid-span); the result is periodic in x with period d_f.
    direction : str  "vertical" (Eq. 21, uses kz, cz) or "lateral" (Eq. 16, uses ky, cy).
    section : RailSection-like  Rail section (see ``beam_coefficients``); None: CHN60.
    sleeper_spacing : float  Fastener spacing d_f [m], > 0.
    kz, cz : float  Vertical fastener stiffness [N/m] (> 0) and viscous damping [N s/m] (>= 0).
    ky, cy : float  Lateral fastener stiffness [N/m] (> 0) and viscous damping [N s/m] (>= 0).
    radius : float  Curve radius R [m], > 0; math.inf for straight track.
    loss_factor : float  Rail material loss factor eta [-] (E* and G*, Eq. 22).
        The support defaults are `track_models.params.DEFAULT_TRACK`.
    n_harmonics : int or None  None: exact closed form (transfer matrix, all harmonics); N >= 1: sum of
        the space harmonics n = -N..N of Eq. (24) with the support coupling and an ``n_kappa``-point
        Brillouin-zone quadrature.
    n_kappa : int  Quadrature points over the Brillouin zone (only with ``n_harmonics``), >= 8.  The
        integrand peaks at the Floquet wavenumbers of weakly attenuated waves: near a lightly damped
        pinned-pinned resonance (no rail loss factor) 128 points give ~1 % error, 512 ~1e-5.
    odd_term : str  Reading of the odd curvature term, "paper" (1/R**3, Eq. 29) or "eq17" (1/R**2).

    Returns
    -------
    complex array shaped like ``freqs``: u(x)/F [m/N], exp(+i omega t); a positive real part is a
    displacement in the load direction.
    """
    f, d, coeffs, omega, k_support, damped = _operator(
        freqs, direction, section, sleeper_spacing, kz, cz, ky, cy, radius, loss_factor, odd_term
    )
    x0 = q.finite("x", x, "m") % d
    if n_harmonics is None:
        result = _receptance_transfer_matrix(coeffs, omega, k_support, d, x0, damped)
    else:
        q.integer("n_harmonics", n_harmonics, minimum=1)
        q.integer("n_kappa", n_kappa, minimum=8)
        result = _receptance_space_harmonics(
            coeffs, omega, k_support, d, x0, damped, int(n_harmonics), int(n_kappa)
        )
    return result.reshape(f.shape)


def _operator(freqs, direction, section, sleeper_spacing, kz, cz, ky, cy, radius, loss_factor, odd_term):
    """Checked inputs of `receptance` and `propagation_constants`: (freqs [Hz], d_f [m], the beam
    coefficients, omega [rad/s], k* = k + i c omega [N/m] (text after Eq. 23), whether anything damps)."""
    f = _frequencies(freqs)
    direction = q.choice("direction", direction, DIRECTIONS)
    d, k, c = _support(direction, sleeper_spacing, kz, cz, ky, cy)
    coeffs = beam_coefficients(section, direction, radius, loss_factor, odd_term)
    omega = 2.0 * math.pi * np.atleast_1d(f)
    return f, d, coeffs, omega, k + 1j * omega * c, c > 0 or loss_factor > 0


def propagation_constants(
    freqs, direction="vertical", section=None, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing,
    kz=DEFAULT_TRACK.kz, cz=DEFAULT_TRACK.cz, ky=DEFAULT_TRACK.ky, cy=DEFAULT_TRACK.cy,
    radius=DEFAULT_TRACK.radius, loss_factor=DEFAULT_TRACK.loss_factor, odd_term="paper",
) -> np.ndarray:
    """Floquet propagation constants mu = ln(lambda) of the two waves decaying towards +x (Mead 1970).

    A Floquet wave satisfies u(x + d_f) = exp(mu) u(x); Re(mu) < 0 is the attenuation per bay [Np],
    Im(mu) the phase change per bay [rad] (-kappa d_f).  Returned shape (nf, 2), least attenuated
    wave first; the decay rate along the rail is -20 log10(e) Re(mu)/d_f [dB/m].
    Parameters as for ``receptance``.
    """
    _, d, coeffs, omega, k_support, damped = _operator(
        freqs, direction, section, sleeper_spacing, kz, cz, ky, cy, radius, loss_factor, odd_term
    )
    T = _bay_transfer(coeffs, omega, k_support, d, 0.0, damped)
    lam, _ = _floquet(T)
    mu = np.log(lam[:, :2])
    order = np.argsort(-mu.real, axis=1)
    return np.take_along_axis(mu, order, axis=1)


def _undamped_characteristic(coeffs, k_support, d, sign, frequencies) -> np.ndarray:
    """det(T(f) - sign I) of the undamped bay at an array of frequencies [Hz] (real for a real operator);
    its roots are the band edges."""
    omega = 2.0 * math.pi * np.atleast_1d(np.asarray(frequencies, dtype=float))
    A = _companion(coeffs, omega.astype(complex)).real
    jump = np.eye(4)
    jump[3, 0] -= k_support / coeffs.a4.real  # shear jump at the support
    T = jump @ _expm(A * d)
    return np.linalg.det(T - sign * np.eye(4))


def band_edge_frequencies(
    f_max, direction="vertical", section=None, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing,
    kz=DEFAULT_TRACK.kz, ky=DEFAULT_TRACK.ky, radius=DEFAULT_TRACK.radius, odd_term="paper", resolution=1.0,
) -> dict[str, np.ndarray]:
    """Band edges of the undamped periodic rail up to f_max [Hz] (damping and loss factor ignored).

    At a band edge a Floquet wave has kappa = 0 (``"kappa_zero"``: every bay moves alike) or
    kappa = pi/d_f (``"kappa_pi"``: neighbouring bays in anti-phase, e.g. the pinned-pinned mode).  They
    are the roots of det(T - I) and det(T + I) of the bay transfer matrix T, found on a grid of
    ``resolution`` [Hz] and refined by Brent's method.  The lowest kappa = 0 edge is the rail-on-pad
    resonance of the discretely supported rail; a long finite track's low-order modes cluster just
    above it.  Returns {"kappa_zero": array [Hz], "kappa_pi": array [Hz]}.
    """
    f_max = q.positive("f_max", f_max, "Hz")
    resolution = q.positive("resolution", resolution, "Hz")
    direction = q.choice("direction", direction, DIRECTIONS)
    d = q.positive("sleeper_spacing", sleeper_spacing, "m")
    k = _stiffness(direction, kz, ky)
    coeffs = beam_coefficients(section, direction, radius, 0.0, odd_term)
    grid = np.arange(resolution / 2.0, f_max + resolution, resolution)
    edges = {}
    for label, sign in (("kappa_zero", 1.0), ("kappa_pi", -1.0)):
        values = _undamped_characteristic(coeffs, k, d, sign, grid)
        roots = []
        for i in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
            root = brentq(
                lambda fr, sg=sign: float(_undamped_characteristic(coeffs, k, d, sg, fr)[0]),
                grid[i],
                grid[i + 1],
                xtol=1e-9,
                rtol=1e-12,
            )
            if root <= f_max:
                roots.append(root)
        edges[label] = np.array(roots)
    return edges


def rail_on_pad_frequency(
    direction="vertical", section=None, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing, kz=DEFAULT_TRACK.kz,
    ky=DEFAULT_TRACK.ky, radius=DEFAULT_TRACK.radius, odd_term="paper",
) -> float:
    """Lowest band edge (kappa = 0) of the undamped periodic rail: the rail-on-pad resonance [Hz].

    Below it every wave is evanescent; it replaces the continuous-foundation value sqrt(k/(m d_f))/(2 pi)
    (slightly lower, because the rail bends between fasteners).  Parameters as for ``receptance``.
    """
    section = _resolve_section(section)
    d = q.positive("sleeper_spacing", sleeper_spacing, "m")
    k = _stiffness(direction, kz, ky)
    guess = math.sqrt(k / (section.mass_per_length * d)) / (2.0 * math.pi)
    edges = band_edge_frequencies(
        2.0 * guess, direction, section, d, kz, ky, radius, odd_term, resolution=guess / 200.0
    )["kappa_zero"]
    if edges.size == 0:
        raise ValueError(f"no rail-on-pad band edge found below {2 * guess:.1f} Hz (check the inputs)")
    return float(edges[0])


def pinned_pinned_frequency(
    direction="vertical", section=None, sleeper_spacing=DEFAULT_TRACK.sleeper_spacing, kz=DEFAULT_TRACK.kz,
    ky=DEFAULT_TRACK.ky, radius=DEFAULT_TRACK.radius, odd_term="paper",
) -> float:
    """Pinned-pinned band edge (kappa = pi/d_f, fasteners at the nodes) of the undamped rail [Hz].

    For a straight Euler beam it is exactly the simply supported span frequency
    (pi/d_f)**2 sqrt(EI/m)/(2 pi), independent of the fastener stiffness (Thompson 2009, Ch. 3; Mead
    1970); this function finds the kappa = pi band edge nearest to that value.
    """
    section = _resolve_section(section)
    d = q.positive("sleeper_spacing", sleeper_spacing, "m")
    direction = q.choice("direction", direction, DIRECTIONS)
    EI = section.E * (section.I_vertical if direction == "vertical" else section.I_lateral)
    guess = (math.pi / d) ** 2 * math.sqrt(EI / section.mass_per_length) / (2.0 * math.pi)
    edges = band_edge_frequencies(
        1.5 * guess, direction, section, d, kz, ky, radius, odd_term, resolution=guess / 500.0
    )["kappa_pi"]
    if edges.size == 0:
        raise ValueError(f"no pinned-pinned band edge found below {1.5 * guess:.1f} Hz")
    return float(edges[np.argmin(np.abs(edges - guess))])
