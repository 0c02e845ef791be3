"""Closed-form receptance of an infinite Euler-Bernoulli rail on a continuous viscoelastic (Winkler)
foundation: the textbook check for the discretely supported track models.

Model (time dependence exp(+i omega t), displacement w positive in the load direction):

    EI w'''' + s* w - m omega**2 w = F delta(x),        s* = s (1 + i eta) + i omega c

with s the foundation stiffness per unit length [N/m^2] (for a discretely supported rail the usual
equivalent is s = k_pad / d_f), eta its loss factor and c a viscous damping per unit length [N s/m^2]
(c = c_pad / d_f).  With the complex wavenumber k defined by

    k**4 = (m omega**2 - s*) / EI

the Fourier integral w(x) = F/(2 pi) * int exp(i xi x) / (EI (xi**4 - k**4)) d xi is closed in the
upper half plane.  Its two poles there are k and i k when k is the fourth root in the first quadrant
(0 <= arg k < pi/2), which gives the classical result (Grassie, Gregory, Harrison & Johnson 1982,
J. Mech. Eng. Sci. 24(2) 77-90, continuously supported single beam; Thompson 2009, *Railway Noise and
Vibration*, Elsevier, Ch. 3, beam on an elastic foundation, which writes the free-beam limit as
alpha = -(1 + i)/(4 EI beta**3)):

    alpha(x) = w(x)/F = (i exp(i k |x|) - exp(-k |x|)) / (4 EI k**3)          point: (i - 1)/(4 EI k**3)

Root choice, which is what has to be right above the on-foundation resonance f0 = sqrt(s/m)/(2 pi):
below f0, k**4 lies near the negative real axis and k ~ |k| exp(i pi/4): the response is the static-like
decaying oscillation, alpha(0) -> 1/(8 EI lambda**3) with lambda**4 = s/(4 EI) at omega = 0 (Hetenyi
1946).  Above f0, k**4 lies just below the positive real axis when the foundation is damped and the
first-quadrant root is k ~ i |k| + (small positive real part): exp(-k |x|) is then the outgoing,
slowly decaying propagating wave exp(i (omega t - |k| |x|)) and exp(i k |x|) the near field.
arg(k**4) = theta in (-pi, pi] is mapped to
arg k = theta/4 + pi/2 for theta <= 0 and theta/4 for theta > 0 (an undamped system, theta = 0 or pi,
takes the limit of vanishing positive damping: it is continuous at theta = +-pi and picks the outgoing
wave at theta = 0).
"""

from __future__ import annotations

import math

import numpy as np

import quantities as q

__all__ = ["continuous_receptance", "first_quadrant_wavenumber"]


def first_quadrant_wavenumber(k4: np.ndarray) -> np.ndarray:
    """Fourth root of ``k4`` with 0 <= arg < pi/2 (the outgoing/decaying root, see module docstring).

    k4 : complex array  k**4 = (m omega**2 - s*)/EI [1/m^4].
    Returns complex array  k [1/m].
    """
    k4 = np.asarray(k4, dtype=complex)
    theta = np.angle(k4)  # in (-pi, pi]
    arg = np.where(theta <= 0.0, theta / 4.0 + math.pi / 2.0, theta / 4.0)
    return np.abs(k4) ** 0.25 * np.exp(1j * arg)


def continuous_receptance(freqs, EI, m, s, eta=0.0, c=0.0, distance=0.0) -> np.ndarray:
    """Receptance of an infinite Euler beam on a continuous viscoelastic foundation [m/N].

    Parameters
    ----------
    freqs : float or array  Excitation frequencies [Hz], >= 0.
    EI : float  Bending stiffness of the rail [N m^2], > 0.
    m : float  Rail mass per unit length [kg/m], > 0.
    s : float  Foundation stiffness per unit length [N/m^2], >= 0 (0: free beam); for discrete pads
        the equivalent is k_pad / d_f.
    eta : float  Loss factor of the foundation stiffness [-], >= 0 (s* = s (1 + i eta)).
    c : float  Viscous damping of the foundation per unit length [N s/m^2], >= 0 (c_pad / d_f).
    distance : float  Distance between the response point and the load point [m] (0: point receptance).

    Returns
    -------
    complex array shaped like ``freqs``: displacement / force [m/N], exp(+i omega t) convention.
    """
    f = q.array("freqs", freqs, "Hz", minimum=0.0)
    EI = q.positive("EI", EI, "N m^2")
    m = q.positive("m", m, "kg/m")
    s = q.nonnegative("s", s, "N/m^2")
    eta = q.nonnegative("eta", eta)
    c = q.nonnegative("c", c, "N s/m^2")
    x = abs(float(q.array("distance", distance, "m")))
    omega = 2.0 * math.pi * f
    s_complex = s * (1.0 + 1j * eta) + 1j * omega * c
    k4 = (m * omega**2 - s_complex) / EI
    if np.any(k4 == 0):
        raise ValueError(
            "continuous_receptance is singular where m omega**2 = s* (free beam, s = 0, at f = 0 Hz); "
            f"got s = {s} N/m^2 with a zero frequency"
        )
    k = first_quadrant_wavenumber(k4)
    # Residues at the two upper-half-plane poles k and i k (Grassie et al. 1982; Thompson 2009 Sec. 3.3)
    return (1j * np.exp(1j * k * x) - np.exp(-k * x)) / (4.0 * EI * k**3)
