"""Power laws and sign conventions at the kernels the time loop calls (issue 15).

The time loop does not call ``contact.hertz`` or ``contact.fastsim.creep_forces``: it calls the compiled
``contact.kernels`` through ``contact.model.ContactModel.evaluate``.  These tests therefore drive the
ContactModel itself and compare it with closed forms that do not come from the code under test:

* Hertz (Johnson 1985, *Contact Mechanics*, Sec. 4.2): N = k delta^1.5, semi-axes a, b ~ delta^0.5,
  and for a circular contact (A = B) the closed form N = (4/3) E* R^0.5 delta^1.5, a = (R delta)^0.5
  with 1/R = 2A and 1/E* = 2 (1 - nu^2)/E for two steel bodies (Johnson 1985 Eqs. 4.22-4.23);
* Kalker's linear theory (Kalker 1990, *Three-dimensional elastic bodies in rolling contact*, Sec. 1.4;
  forces ON THE WHEEL, creepages = (wheel - rail material velocity)/V):
      Fx = -G c^2 C11 xi_x,  Fy = -G c^2 (C22 xi_y + c C23 phi),  Mz = G c^3 C23 xi_y - G c^4 C33 phi,
  with c^2 = a b and the coefficients of Kalker's Table E.3 (``contact.kalker``, a table, not a model).
  At small creepage FASTSIM with Kalker's three 'original' flexibilities reproduces Fx and Fy of the
  linear theory (Kalker 1982, VSD 11:1-13); its spin moment is not Kalker's C33 value (the simplified
  theory's known spin-moment error), so Mz is checked for sign and for the linear theory's order of
  magnitude only.

The wheel-rail lookup is a test-only cone on a rail crown (as in tests/unit/test_contact_model.py): it
makes the contact geometry exact, so every expected value below is a closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contact import hertz, kalker
from contact.fastsim import creep_forces
from contact.kernels import C_A, C_B, C_FX, C_FY, C_MZ, C_N, C_PHI, NODE_RXYZ
from contact.model import ContactModel, WheelsetLayout
from contact.tables import contact_tables, track_table
from tests.helpers import ConeLookup as _ConeLookup
from track_models.alignment import Alignment

R0 = 0.42      # [m] nominal rolling radius (B-type car wheel)
TAPING = 0.75  # [m] taping line from the wheelset centre
LAMBDA = 0.05  # [-] cone conicity
E, NU, G = 2.06e11, 0.28, 8.0e10  # steel (the scenario defaults)
SPEED = 13.9   # [m/s] 50 km/h


def _Cone(curvature_a: float, curvature_b: float):  # noqa: N802 - stands in for the lookup class
    """The conical-wheel lookup of tests/helpers.py (conicity LAMBDA, radius R0) with these curvatures."""
    return _ConeLookup(LAMBDA, R0, curvature_a, curvature_b)


def _model(curvature_a: float, curvature_b: float, flexibility: str = "original") -> ContactModel:
    lookup = _Cone(curvature_a, curvature_b)
    tables = contact_tables(lookup, lookup, taping_half=TAPING, wheel_radius=R0, rail_offset=TAPING,
                            young_modulus=E, poisson_ratio=NU)
    track = track_table(Alignment(200.0, 0.0, 0.0, math.inf), -10.0, 50.0)
    layout = WheelsetLayout(index=np.arange(6)[None, :], kind=[NODE_RXYZ], axle_local=[(0.0, 0.0, 1.0)],
                            wheel_radius=[R0])
    model = ContactModel(layout, tables, track, friction=0.35, shear_modulus=G, flexibility=flexibility,
                         normal_damping=0.0)
    model.initialise_arc_lengths([0.0])
    return model


def _rolling_state(drop: float):
    """q, qd, qref of a centred Rxyz wheelset (axle = local z) rolling at SPEED, lowered by ``drop`` [m]."""
    qref = np.array([0.0, 0.0, R0 - drop, -0.5 * math.pi, 0.0, 0.0])
    # Rxyz angles (-pi/2, 0, 0): omega = G(angles) d(angles)/dt, whose third column is the global y axis
    qd = np.array([SPEED, 0.0, 0.0, 0.0, 0.0, SPEED / R0])
    return np.zeros(6), qd, qref


def _tread(model: ContactModel, drop: float) -> np.ndarray:
    model.evaluate(*_rolling_state(drop))
    return model.contacts[0, :, 0].copy()  # (side, field) of the tread points


# -- Hertz through the time-loop kernel -----------------------------------------------------------------


def test_time_loop_normal_force_grows_as_the_approach_to_the_power_1_5():
    model = _model(1.19, 1.67)
    one, two = _tread(model, 1.0e-4), _tread(model, 2.0e-4)
    # Hertz (Johnson 1985 Eq. 4.23): N ~ delta^1.5 and a, b ~ delta^0.5; the cone's contact angle is
    # constant, so doubling the vertical approach doubles the normal one.  Exact power laws: 1e-9 is
    # float rounding only (an exponent of 1.4 would give 2^1.4 = 2.64 instead of 2.83)
    assert two[:, C_N] / one[:, C_N] == pytest.approx(np.full(2, 2.0**1.5), rel=1e-9)
    assert two[:, C_A] / one[:, C_A] == pytest.approx(np.full(2, 2.0**0.5), rel=1e-9)
    assert two[:, C_B] / one[:, C_B] == pytest.approx(np.full(2, 2.0**0.5), rel=1e-9)


@pytest.mark.parametrize("drop", [5e-5, 2e-4])
def test_time_loop_circular_contact_equals_the_hertz_closed_form(drop):
    curvature = 1.19  # A = B [1/m]: circular contact
    rows = _tread(_model(curvature, curvature), drop)
    delta = drop * math.cos(math.atan(LAMBDA))  # normal approach of the cone's tread
    radius = 1.0 / (2.0 * curvature)             # relative radius, 1/R = A + B = 2A
    e_star = E / (2.0 * (1.0 - NU**2))           # two steel bodies
    # Johnson (1985) Eqs. 4.22-4.23: N = 4/3 E* R^0.5 delta^1.5, a = b = (R delta)^0.5; the kernel's
    # tabulated constants come from contact.hertz's elliptic-integral solution, whose circle limit is
    # this closed form: 1e-6 covers its series/quadrature
    assert rows[:, C_N] == pytest.approx(np.full(2, 4.0 / 3.0 * e_star * math.sqrt(radius) * delta**1.5),
                                         rel=1e-6)
    assert rows[:, C_A] == pytest.approx(np.full(2, math.sqrt(radius * delta)), rel=1e-6)
    assert rows[:, C_B] == pytest.approx(np.full(2, math.sqrt(radius * delta)), rel=1e-6)


@pytest.mark.parametrize("curvatures", [(1.19, 1.67), (1.19, 8.0), (3.0, 0.9)])
def test_time_loop_contact_equals_contact_hertz_at_the_same_approach(curvatures):
    a_curv, b_curv = curvatures
    drop = 1.2e-4
    rows = _tread(_model(a_curv, b_curv), drop)
    expected = hertz.from_penetration(a_curv, b_curv, drop * math.cos(math.atan(LAMBDA)), E, NU)
    # the kernel interpolates contact.hertz's constants over dy; with constant curvatures the interpolation
    # is exact, so 1e-9 is float rounding (semi-axes along x = a and y = b as in contact.hertz)
    assert rows[:, C_N] == pytest.approx(np.full(2, expected.normal_force), rel=1e-9)
    assert rows[:, C_A] == pytest.approx(np.full(2, expected.a), rel=1e-9)
    assert rows[:, C_B] == pytest.approx(np.full(2, expected.b), rel=1e-9)


# -- creep force and spin moment signs (Kalker 1990 Sec. 1.4) --------------------------------------------

A_SEMI, B_SEMI, LOAD = 6.0e-3, 4.0e-3, 70e3  # [m], [m], [N] a typical tread contact


def _linear(xi_x, xi_y, phi):
    c11, c22, c23, c33 = kalker.coefficients(A_SEMI / B_SEMI, NU)
    c = math.sqrt(A_SEMI * B_SEMI)
    fx = -G * c**2 * c11 * xi_x
    fy = -G * c**2 * (c22 * xi_y + c * c23 * phi)
    mz = G * c**3 * c23 * xi_y - G * c**4 * c33 * phi
    return fx, fy, mz


def _fastsim(xi_x, xi_y, phi):
    return creep_forces(A_SEMI, B_SEMI, LOAD, 0.3, G, NU, xi_x, xi_y, phi, flexibility="original")


@pytest.mark.parametrize("signs", [(1, 1, 1), (1, -1, 1), (-1, 1, -1), (-1, -1, -1), (1, 1, -1)])
def test_fastsim_creep_forces_follow_kalker_linear_theory_under_combined_creepage(signs):
    # creepages 1e-5 and spin 2e-3 1/m (c phi = 1e-5): 1/400 of saturation (3 mu N / (G c^2 C22) ~ 4e-3),
    # inside the linear range
    xi_x, xi_y, phi = signs[0] * 1e-5, signs[1] * 1e-5, signs[2] * 2e-3
    result = _fastsim(xi_x, xi_y, phi)
    fx, fy, mz = _linear(xi_x, xi_y, phi)
    # Fx, Fy: FASTSIM with grid-consistent 'original' flexibilities reproduces the linear theory at small
    # creepage (contact.fastsim docstring); 0.5 % covers the slip that already starts at the trailing edge
    assert result.fx == pytest.approx(fx, rel=5e-3)
    assert result.fy == pytest.approx(fy, rel=5e-3)
    # Mz: sign of the linear theory (the simplified theory's spin moment differs from C33's by tens of %)
    assert np.sign(result.mz) == np.sign(mz)


def test_fastsim_spin_pushes_the_wheel_laterally_like_negative_lateral_creepage():
    # Kalker 1990: Fy = -G c^2 (C22 xi_y + c C23 phi) with C23 > 0: a positive spin adds to a positive
    # lateral creepage (both give Fy < 0 on the wheel); pure spin gives Fy = -G c^3 C23 phi
    phi = 2e-3
    pure = _fastsim(0.0, 0.0, phi)
    _, fy, mz = _linear(0.0, 0.0, phi)
    assert pure.fy < 0.0 and pure.fy == pytest.approx(fy, rel=5e-3)  # 0.5 %: as above
    # the spin moment opposes the spin (Mz = -G c^4 C33 phi, C33 > 0); FASTSIM's magnitude is within a
    # factor 2 of Kalker's exact C33 (the simplified theory's known spin-moment error)
    assert pure.mz < 0.0 and 0.5 < pure.mz / mz < 2.0
    mirrored = _fastsim(0.0, 0.0, -phi)
    assert mirrored.fy == pytest.approx(-pure.fy, rel=1e-12) and mirrored.mz == pytest.approx(-pure.mz,
                                                                                              rel=1e-12)
    combined = _fastsim(0.0, 1e-5, phi)
    lateral_only = _fastsim(0.0, 1e-5, 0.0)
    assert combined.fy < lateral_only.fy < 0.0  # the spin adds to the lateral creepage's force


def test_time_loop_spin_creep_force_and_moment_of_a_rolling_cone():
    # a centred cone rolls without longitudinal and lateral creepage; its spin is phi = -sigma sin(gamma)/r0
    # (left -, right +; tests/unit/test_contact_model.py), so the kernel's FASTSIM call must give
    # Fy = -G c^3 C23 phi and a spin moment of the sign of -phi
    rows = _tread(_model(1.19, 1.67, flexibility="original"), 1.0e-4)
    for side in range(2):
        a, b, phi = rows[side, C_A], rows[side, C_B], rows[side, C_PHI]
        assert phi == pytest.approx((-1.0 if side == 0 else 1.0) * math.sin(math.atan(LAMBDA)) / R0, rel=1e-9)
        _, _, c23, _ = kalker.coefficients(a / b, NU)
        c = math.sqrt(a * b)
        # |c phi| = 7e-4: small spin, linear range; 1 % covers the onset of slip at the trailing edge
        assert rows[side, C_FY] == pytest.approx(-G * c**3 * c23 * phi, rel=1e-2)
        assert np.sign(rows[side, C_MZ]) == -np.sign(phi)
        assert rows[side, C_FX] == pytest.approx(0.0, abs=1e-6 * rows[side, C_N])  # no longitudinal creepage
