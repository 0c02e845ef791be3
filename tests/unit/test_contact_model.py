"""Unit tests of the wheel-rail contact kinematics and forces (contact.model) and the run-time checks.

The closed-form checks use a CONICAL stand-in lookup (defined here, test-only): a cone of conicity
lam on a rail crown, for which the lookup is exact: height_offset = lam dy (touching the crown at a
larger radius when the wheel moves towards the field side), rolling radius r0 + lam dy, contact angle
atan(lam), no flange point.  Kalker's classical kinematics of a conical wheelset (Wickens 2003,
Fundamentals of Rail Vehicle Dynamics, Sec. 2.2; Kalker 1990 Eq. 1.61) then give every creepage in
closed form.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from contact import hertz
from contact.kernels import (
    C_A,
    C_ANGLE,
    C_B,
    C_DELTA_V,
    C_DY,
    C_ETA,
    C_FX,
    C_FY,
    C_GX,
    C_GY,
    C_GZ,
    C_MZ,
    C_N,
    C_PHI,
    C_PX,
    C_PZ,
    C_TX,
    C_TY,
    C_TZ,
    C_XI,
    NODE_ROTATION_VECTOR,
    NODE_RXYZ,
    W_LATERAL,
    W_ROLL,
    W_S,
    W_YAW,
    track_point,
)
from contact.model import ContactModel, CouplingOptions, WheelsetLayout
from contact.tables import G_ANGLE, G_HEIGHT, G_SLOPE, build_contact_tables, contact_tables, track_table
from cosim.assembly import SpeedControllerParams
from cosim.curving import design_cant
from cosim.errors import ContactLossError, CosimError, DerailmentError
from cosim.safety import SafetyLimits, airborne_steps, check_contacts, nadal_limit
from tests.helpers import ConeLookup as _ConeLookup
from track_models.alignment import Alignment

R0 = 0.42        # [m] nominal rolling radius
TAPING = 0.75    # [m] taping line from the wheelset centre
LAMBDA = 0.05    # [-] cone conicity
A_CURV = 1.19    # [1/m] Hertz A ~ 1/(2 r0) (Johnson 1985 Sec. 4.1)
B_CURV = 1.67    # [1/m] Hertz B ~ 1/(2 * 0.3 m rail crown)
SPEED = 13.9     # [m/s] 50 km/h
E, NU, G = 2.06e11, 0.28, 8.0e10


def ConeLookup(lam=LAMBDA, r0=R0):  # noqa: N802 - stands in for the lookup class
    """The conical-wheel lookup of tests/helpers.py with this module's constants."""
    return _ConeLookup(lam, r0, A_CURV, B_CURV)


@pytest.fixture(scope="module")
def cone_tables():
    lookup = ConeLookup()
    return contact_tables(lookup, lookup, taping_half=TAPING, wheel_radius=R0, rail_offset=TAPING,
                          young_modulus=E, poisson_ratio=NU)


def _straight_track():
    return track_table(Alignment(200.0, 0.0, 0.0, math.inf), -10.0, 50.0)


def _model(tables, track=None, kind=NODE_RXYZ, options=None, friction=0.35, profile=None,
           damping=0.0):
    axle = (0.0, 0.0, 1.0) if kind == NODE_RXYZ else (0.0, 1.0, 0.0)
    layout = WheelsetLayout(index=np.arange(6)[None, :], kind=[kind], axle_local=[axle], wheel_radius=[R0])
    model = ContactModel(layout, tables, track or _straight_track(), friction=friction, shear_modulus=G,
                         options=options, rail_vertical_profile=profile, normal_damping=damping)
    model.initialise_arc_lengths([0.0])
    return model


def _rxyz_state(x=0.0, y=0.0, z=R0, yaw=0.0, vx=SPEED, vy=0.0, vz=0.0, spin_rate=SPEED / R0):
    """qref + q and qd of an Rxyz wheelset (axle = local z, A0 = Rx(-pi/2); vehicle_models.wheelset)."""
    qref = np.array([x, y, z, -0.5 * math.pi, -yaw, 0.0])
    q = np.zeros(6)
    # omega = G(angles) d(angles)/dt; pure spin about the yawed axle e = (-sin yaw, cos yaw, 0)
    angles = qref[3:]
    c0, s0, c1, s1 = math.cos(angles[0]), math.sin(angles[0]), math.cos(angles[1]), math.sin(angles[1])
    gmat = np.array([[1.0, 0.0, s1], [0.0, c0, -c1 * s0], [0.0, s0, c0 * c1]])
    omega = spin_rate * np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    qd = np.concatenate([[vx, vy, vz], np.linalg.solve(gmat, omega)])
    return q, qd, qref


def _static_height(tables, load):
    """Axle height above the rail top for a centred cone wheelset carrying ``load`` per wheel [m]."""
    return R0 - tables.static_penetration(load)


# ------------------------------------------------------------------------------------------------
# track table
# ------------------------------------------------------------------------------------------------
def test_track_point_matches_alignment_on_clothoid_and_curve():
    alignment = Alignment(10.0, 40.0, 60.0, 300.0, cant=0.1)
    track = track_table(alignment, -5.0, 120.0)
    s = np.linspace(-4.0, 119.0, 997)
    out = np.empty(5)
    got = np.array([(track_point(track.data, track.s0, track.ds, v, out), out.copy())[1] for v in s])
    xy = alignment.position(s)
    # Cubic Hermite on a 5 mm grid: position error ~ ds^4 |p''''| / 384, far below 1 um; 1e-7 m leaves
    # room for the clothoid's curvature kink at the transition ends.
    assert np.max(np.hypot(got[:, 0] - xy[:, 0], got[:, 1] - xy[:, 1])) < 1e-7
    # heading: Hermite with the curvature as derivative is exact for psi quadratic in s (clothoid)
    assert np.max(np.abs(got[:, 2] - alignment.heading(s))) < 1e-9
    # cant angle is piecewise linear in s: linear interpolation is exact up to the kink cells
    assert np.max(np.abs(got[:, 4] - alignment.cant_angle(s))) < 1e-5


def test_wheelset_offset_measured_in_the_canted_track_frame(cone_tables):
    alignment = Alignment(0.0, 0.0, 100.0, 300.0, cant=0.1)
    track = track_table(alignment, -10.0, 110.0)
    model = _model(cone_tables, track=track, kind=NODE_ROTATION_VECTOR)
    s_star, offset = 40.0, 0.004
    origin, frame = alignment.frame(np.array(s_star))
    centre = origin + offset * frame[:, 1] + (R0 + 2e-4) * frame[:, 2]
    rotation_vector = _rotation_vector(frame)
    qref = np.concatenate([centre, rotation_vector])
    model.initialise_arc_lengths([s_star - 0.3])
    model.evaluate(np.zeros(6), np.zeros(6), qref)
    # the wheelset frame is the track frame: zero yaw and roll, lateral = the imposed offset
    assert model.wheelsets[0, W_S] == pytest.approx(s_star, abs=1e-9)
    assert model.wheelsets[0, W_LATERAL] == pytest.approx(offset, abs=1e-9)
    assert model.wheelsets[0, W_YAW] == pytest.approx(0.0, abs=1e-9)
    assert model.wheelsets[0, W_ROLL] == pytest.approx(0.0, abs=1e-9)


def _rotation_vector(matrix):
    angle = math.acos(max(-1.0, min(1.0, (np.trace(matrix) - 1.0) / 2.0)))
    if angle < 1e-12:
        return np.zeros(3)
    axis = np.array([matrix[2, 1] - matrix[1, 2], matrix[0, 2] - matrix[2, 0], matrix[1, 0] - matrix[0, 1]])
    return axis / (2.0 * math.sin(angle)) * angle


# ------------------------------------------------------------------------------------------------
# normal contact
# ------------------------------------------------------------------------------------------------
def test_centred_wheelset_normal_force_is_hertz(cone_tables):
    model = _model(cone_tables)
    delta_v = 1.0e-4
    q, qd, qref = _rxyz_state(z=R0 - delta_v)
    model.evaluate(q, qd, qref)
    gamma = math.atan(LAMBDA)
    # interface: normal approach = vertical approach x cos(contact angle); Hertz from contact.hertz
    expected = hertz.from_penetration(A_CURV, B_CURV, delta_v * math.cos(gamma), E, NU)
    for side in range(2):
        assert model.contacts[0, side, 0, C_N] == pytest.approx(expected.normal_force, rel=1e-9)
        assert model.contacts[0, side, 0, C_A] == pytest.approx(expected.a, rel=1e-9)
        assert model.contacts[0, side, 0, C_B] == pytest.approx(expected.b, rel=1e-9)
    # no flange point in the cone lookup
    assert np.all(model.contacts[0, :, 1, C_N] == 0.0)
    # lateral components cancel by symmetry; vertical = N cos(gamma) + sigma sin(gamma) F_y per wheel
    # (the spin creepage -+ sin(gamma)/r0 gives lateral creep forces whose l_c axis tilts by gamma)
    assert model.generalized[0, 1] == pytest.approx(0.0, abs=1e-6 * expected.normal_force)
    fy = model.contacts[0, :, 0, C_FY]
    vertical = 2 * expected.normal_force * math.cos(gamma) + math.sin(gamma) * (fy[0] - fy[1])
    assert model.generalized[0, 2] == pytest.approx(vertical, rel=1e-9)


def test_static_penetration_carries_the_load(cone_tables):
    load = 60e3
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(z=_static_height(cone_tables, load))
    model.evaluate(q, qd, qref)
    # vertical component of the normal force per wheel = the load it was solved for
    # (ContactTables.static_penetration: N cos(gamma) = Q)
    gamma = math.atan(LAMBDA)
    assert model.contacts[0, 0, 0, C_N] * math.cos(gamma) == pytest.approx(load, rel=1e-9)
    assert model.contacts[0, 1, 0, C_N] * math.cos(gamma) == pytest.approx(load, rel=1e-9)


def test_separated_wheel_has_no_force(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(z=R0 + 1e-4)
    model.evaluate(q, qd, qref)
    assert np.all(model.contacts[..., C_N] == 0.0)
    assert np.all(model.generalized == 0.0)
    assert model.contacts[0, 0, 0, C_DELTA_V] == pytest.approx(-1e-4, rel=1e-9)


def test_rail_vertical_profile_raises_the_contact(cone_tables):
    s = np.linspace(-5.0, 5.0, 11)
    bump = 1.0e-5
    flat = _model(cone_tables)
    raised = _model(cone_tables, profile=(s, np.full_like(s, bump), np.zeros_like(s)))
    q, qd, qref = _rxyz_state(z=R0 - 8e-5)
    flat.evaluate(q, qd, qref)
    raised.evaluate(q, qd, qref)
    # z_r positive up: the left rail 10 um higher means 10 um more vertical approach there only
    dv = C_DELTA_V
    assert raised.contacts[0, 0, 0, dv] - flat.contacts[0, 0, 0, dv] == pytest.approx(bump, abs=1e-12)
    assert raised.contacts[0, 1, 0, dv] == pytest.approx(flat.contacts[0, 1, 0, dv], abs=1e-15)


def test_hunt_crossley_damping_scales_with_approach_rate(cone_tables):
    chi = 1.5
    plain = _model(cone_tables, damping=0.0)
    damped = _model(cone_tables, damping=chi)
    approach = 0.01  # [m/s] wheelset moving down onto the rails
    q, qd, qref = _rxyz_state(z=R0 - 8e-5, vz=-approach)
    plain.evaluate(q, qd, qref)
    damped.evaluate(q, qd, qref)
    rate = approach * math.cos(math.atan(LAMBDA))  # normal component of the approach
    # Hunt & Crossley (1975): N = k delta^1.5 (1 + chi d(delta)/dt)
    expected = plain.contacts[0, 0, 0, C_N] * (1 + chi * rate)
    assert damped.contacts[0, 0, 0, C_N] == pytest.approx(expected, rel=1e-9)


# ------------------------------------------------------------------------------------------------
# creepages (Kalker 1990 Eq. 1.61; conical wheelset kinematics, Wickens 2003 Sec. 2.2)
# ------------------------------------------------------------------------------------------------
def test_pure_rolling_has_no_creepage_and_cone_spin(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(z=R0 - 8e-5)
    model.evaluate(q, qd, qref)
    gamma = math.atan(LAMBDA)
    # the contact point is the instantaneous centre at radius r0 of the centred cone: no creepage
    for side in range(2):
        assert model.contacts[0, side, 0, C_XI] == pytest.approx(0.0, abs=1e-12)
        assert model.contacts[0, side, 0, C_ETA] == pytest.approx(0.0, abs=1e-12)
    # spin = omega . n / V with omega = V/r0 along the axle: -sin(gamma)/r0 left, +sin(gamma)/r0 right
    assert model.contacts[0, 0, 0, C_PHI] == pytest.approx(-math.sin(gamma) / R0, rel=1e-9)
    assert model.contacts[0, 1, 0, C_PHI] == pytest.approx(math.sin(gamma) / R0, rel=1e-9)


def test_yaw_angle_gives_lateral_creepage(cone_tables):
    model = _model(cone_tables)
    yaw = 2e-3
    q, qd, qref = _rxyz_state(z=R0 - 8e-5, yaw=yaw)
    model.evaluate(q, qd, qref)
    gamma = math.atan(LAMBDA)
    # contact velocity V (1 - (r/r0) cos yaw, -(r/r0) sin yaw, 0): xi_y = -sin(yaw) cos(gamma) to first
    # order; xi_x = 1 - (r/r0) cos(yaw) with r = r0 - lam b (1 - cos yaw), the taping lines moving
    # inwards by b (1 - cos yaw) when the axle turns
    radius = R0 - LAMBDA * TAPING * (1 - math.cos(yaw))
    for side in range(2):
        assert model.contacts[0, side, 0, C_ETA] == pytest.approx(-math.sin(yaw) * math.cos(gamma), rel=1e-5)
        assert model.contacts[0, side, 0, C_XI] == pytest.approx(1 - radius / R0 * math.cos(yaw), abs=1e-12)


def test_lateral_velocity_gives_lateral_creepage(cone_tables):
    model = _model(cone_tables)
    vy = 0.02
    q, qd, qref = _rxyz_state(z=R0 - 8e-5, vy=vy)
    model.evaluate(q, qd, qref)
    gamma = math.atan(LAMBDA)
    # xi_y = (dy/dt . l_c)/V: l_c = (0, cos gamma, +-sin gamma) for both wheels
    assert model.contacts[0, 0, 0, C_ETA] == pytest.approx(vy * math.cos(gamma) / SPEED, rel=1e-9)
    assert model.contacts[0, 1, 0, C_ETA] == pytest.approx(vy * math.cos(gamma) / SPEED, rel=1e-9)


def test_lateral_shift_gives_longitudinal_creepage(cone_tables):
    model = _model(cone_tables)
    y = 2e-3
    q, qd, qref = _rxyz_state(y=y, z=R0 - 2e-4)  # low enough for both wheels to touch
    model.evaluate(q, qd, qref)
    # left wheel rolls on r0 + lam y, right on r0 - lam y at omega = V/r0: xi_x = -+ lam y / r0
    assert model.contacts[0, 0, 0, C_XI] == pytest.approx(-LAMBDA * y / R0, rel=1e-6)
    assert model.contacts[0, 1, 0, C_XI] == pytest.approx(LAMBDA * y / R0, rel=1e-6)
    # linear Kalker: the longitudinal creep force opposes the creepage (force on the wheel)
    assert model.contacts[0, 0, 0, C_FX] > 0.0 > model.contacts[0, 1, 0, C_FX]


def test_curving_wheelset_spin_contains_the_yaw_rate(cone_tables):
    radius = 300.0
    alignment = Alignment(0.0, 0.0, 100.0, radius)
    track = track_table(alignment, -10.0, 110.0)
    model = _model(cone_tables, track=track, kind=NODE_ROTATION_VECTOR)
    s_star = 30.0
    origin, frame = alignment.frame(np.array(s_star))
    centre = origin + (R0 - 8e-5) * frame[:, 2]
    qref = np.concatenate([centre, _rotation_vector(frame)])
    # body-frame angular velocity: spin V/r0 about the axle (body y), yaw rate V/R about body z
    qd = np.array([*(SPEED * frame[:, 0]), 0.0, SPEED / R0, SPEED / radius])
    model.initialise_arc_lengths([s_star])
    model.evaluate(np.zeros(6), qd, qref)
    gamma = math.atan(LAMBDA)
    # phi = (omega . n_c)/V: -+ sin(gamma)/r0 from the spin plus cos(gamma)/R from the yaw rate
    yaw_term = math.cos(gamma) / radius
    assert model.contacts[0, 0, 0, C_PHI] == pytest.approx(-math.sin(gamma) / R0 + yaw_term, rel=1e-6)
    assert model.contacts[0, 1, 0, C_PHI] == pytest.approx(math.sin(gamma) / R0 + yaw_term, rel=1e-6)


# ------------------------------------------------------------------------------------------------
# force reduction and node kinds
# ------------------------------------------------------------------------------------------------
def test_torque_is_sum_of_contact_moments(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(y=1.5e-3, z=R0 - 9e-5, yaw=1e-3, vy=0.01)
    model.evaluate(q, qd, qref)
    centre = qref[:3]
    torque = np.zeros(3)
    force = np.zeros(3)
    for side in range(2):
        row = model.contacts[0, side, 0]
        f = row[C_GX:C_GZ + 1]
        arm = row[C_PX:C_PZ + 1] - centre
        # spin moment about the contact normal: n_c = (0, -+ sin g, cos g) on a straight track
        gamma = row[C_ANGLE]
        sigma = 1.0 if side == 0 else -1.0
        normal = np.array([0.0, -sigma * math.sin(gamma), math.cos(gamma)])
        torque += np.cross(arm, f) + row[C_MZ] * normal
        force += f
    np.testing.assert_allclose(model.generalized[0, :3], force, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(model.generalized[0, 3:], torque, rtol=1e-10, atol=1e-6)


def test_track_frame_components_of_the_force(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(y=1.5e-3, z=R0 - 9e-5, yaw=1e-3)
    model.evaluate(q, qd, qref)
    for side in range(2):
        row = model.contacts[0, side, 0]
        # straight track: track frame = global frame
        assert row[C_TY] == pytest.approx(row[C_GY], rel=1e-12, abs=1e-9)
        assert row[C_TZ] == pytest.approx(row[C_GZ], rel=1e-12, abs=1e-9)
        assert row[C_TX] == pytest.approx(row[C_GX], rel=1e-12, abs=1e-9)


def test_rotation_vector_node_matches_rxyz_node(cone_tables):
    rxyz = _model(cone_tables, kind=NODE_RXYZ)
    rotvec = _model(cone_tables, kind=NODE_ROTATION_VECTOR)
    yaw, y, z, vy = 1.2e-3, 1.0e-3, R0 - 9e-5, 0.01
    q, qd, qref = _rxyz_state(y=y, z=z, yaw=yaw, vy=vy)
    rxyz.evaluate(q, qd, qref)
    # the same wheelset as a rotation-vector node: body x forward, y = axle, z up, yawed by yaw
    qref2 = np.array([0.0, y, z, 0.0, 0.0, yaw])
    qd2 = np.array([SPEED, vy, 0.0, 0.0, SPEED / R0, 0.0])  # body-frame angular velocity: spin about y
    rotvec.evaluate(np.zeros(6), qd2, qref2)
    np.testing.assert_allclose(rotvec.generalized, rxyz.generalized, rtol=1e-9, atol=1e-6)


def test_per_step_creep_update_holds_creep_forces_within_a_step(cone_tables):
    model = _model(cone_tables, options=CouplingOptions(creep_update="per_step"))
    q, qd, qref = _rxyz_state(z=R0 - 8e-5, yaw=1e-3)
    model.new_step()
    model.evaluate(q, qd, qref)
    first = model.contacts[0, :, 0, :].copy()
    q2, qd2, qref2 = _rxyz_state(z=R0 - 8.5e-5, yaw=1e-3, vy=0.02)
    model.evaluate(q2, qd2, qref2)  # same step: FASTSIM not re-run, normal contact is
    np.testing.assert_array_equal(model.contacts[0, :, 0, C_FY], first[:, C_FY])
    assert np.all(model.contacts[0, :, 0, C_N] > first[:, C_N])
    model.new_step()
    model.evaluate(q2, qd2, qref2)
    assert np.all(model.contacts[0, :, 0, C_FY] != first[:, C_FY])


def test_evaluate_if_changed_caches_on_the_state(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(z=R0 - 8e-5)
    assert model.evaluate_if_changed(q, qd, qref)
    assert not model.evaluate_if_changed(q, qd, qref)
    qd[1] += 1e-6
    assert model.evaluate_if_changed(q, qd, qref)
    assert model.evaluations == 2


def test_real_lookup_centred_offset_is_inside_the_table():
    from contact import profiles

    tables = build_contact_tables(profiles.s1002(), profiles.chn60())
    # contact.geometry: dy = taping_half + y - rail_offset; the centred wheelset sits a few mm gauge-side
    assert tables.dy_centred == pytest.approx(tables.taping_half - tables.rail_offset)
    assert tables.dy0 < tables.dy_centred < tables.dy_end
    j = int(round((tables.dy_centred - tables.dy0) / tables.ddy))
    # tread contact exists at the centre, and its slope-derived contact angle is the rail's 1:40-ish
    assert tables.data[0, 0, G_HEIGHT, j] > -0.5
    assert math.atan(tables.data[0, 0, G_SLOPE, j]) == pytest.approx(
        tables.data[0, 0, G_ANGLE, j], abs=0.01)


# ------------------------------------------------------------------------------------------------
# bad input
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    ({"time_step": 0.0}, "time_step"),
    ({"time_step": 0.01}, "time_step"),
    ({"creep_update": "sometimes"}, "creep_update"),
    ({"integrator": "euler"}, "integrator"),
    ({"spectral_radius": 1.5}, "spectral_radius"),
    ({"newton_absolute_tolerance": -1.0}, "newton_absolute_tolerance"),
    ({"newton_max_iterations": 0}, "newton_max_iterations"),
])
def test_coupling_options_reject_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CouplingOptions(**kwargs)


def test_contact_model_rejects_bad_values(cone_tables):
    with pytest.raises(ValueError, match="friction"):
        _model(cone_tables, friction=0.0)
    with pytest.raises(ValueError, match="normal_damping"):
        _model(cone_tables, damping=-1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        _model(cone_tables, profile=(np.array([0.0, 2.0, 1.0]), np.zeros(3), np.zeros(3)))
    with pytest.raises(ValueError, match="NaN"):
        _model(cone_tables, profile=(np.array([0.0, 1.0]), np.array([0.0, np.nan]), np.zeros(2)))
    model = _model(cone_tables)
    with pytest.raises(ValueError, match="unknown contact field 'normalforce'"):
        model.field("normalforce")
    with pytest.raises(ValueError, match="need 1 arc lengths"):
        model.initialise_arc_lengths([0.0, 1.0])


def test_tables_reject_bad_input():
    lookup = ConeLookup()
    with pytest.raises(ValueError, match="rail_offset"):
        contact_tables(lookup, lookup, taping_half=TAPING, wheel_radius=R0, rail_offset=0.0)
    bad = ConeLookup()
    bad.rail_y = np.zeros((3, bad.dy.size))
    with pytest.raises(ValueError, match="rail_y must have shape"):
        contact_tables(bad, bad, taping_half=TAPING, wheel_radius=R0, rail_offset=TAPING)
    with pytest.raises(ValueError, match="s_end must exceed s_start"):
        track_table(Alignment(10.0, 0.0, 0.0, math.inf), 5.0, 1.0)


def test_wheelset_layout_rejects_bad_shapes():
    with pytest.raises(ValueError, match="shape"):
        WheelsetLayout(index=np.arange(5)[None, :], kind=[0], axle_local=[(0, 0, 1)], wheel_radius=[R0])
    with pytest.raises(ValueError, match="unit vectors"):
        WheelsetLayout(index=np.arange(6)[None, :], kind=[0], axle_local=[(0, 0, 2)], wheel_radius=[R0])
    with pytest.raises(ValueError, match="NODE_RXYZ"):
        WheelsetLayout(index=np.arange(6)[None, :], kind=[7], axle_local=[(0, 0, 1)], wheel_radius=[R0])


# ------------------------------------------------------------------------------------------------
# run-time checks (cosim.safety)
# ------------------------------------------------------------------------------------------------
def test_nadal_limit_closed_form():
    # Nadal (1908): (tan g - mu)/(1 + mu tan g); g = 70 deg, mu = 0.35 -> 1.2224
    t = math.tan(math.radians(70.0))
    assert nadal_limit(math.radians(70.0), 0.35) == pytest.approx((t - 0.35) / (1 + 0.35 * t), rel=1e-12)
    with pytest.raises(ValueError, match="flange_angle"):
        nadal_limit(2.0, 0.35)
    with pytest.raises(ValueError, match="friction"):
        nadal_limit(1.0, -0.1)


def _limits():
    return SafetyLimits(nadal=1.2, flange_climb_offset=0.008, window_steps=3)


def _loaded_model(cone_tables):
    model = _model(cone_tables)
    q, qd, qref = _rxyz_state(z=R0 - 8e-5)
    model.evaluate(q, qd, qref)
    return model


def test_check_passes_a_loaded_wheelset(cone_tables):
    model = _loaded_model(cone_tables)
    state = check_contacts(model, _limits(), 0.1)
    assert state["index"][0] == 1


def test_check_reports_contact_loss(cone_tables):
    model = _loaded_model(cone_tables)
    model.contacts[0, 0, :, C_N] = 0.0
    model.contacts[0, 0, 0, C_DELTA_V] = -3.1e-4
    with pytest.raises(ContactLossError, match=r"wheelset 1 left lost contact at t=1\.832 s .*-0\.31 mm"):
        check_contacts(model, _limits(), 1.832)


def test_check_tolerates_a_short_hop_and_counts_it(cone_tables):
    # a wheel may run unloaded for airborne_steps steps (a hop over a kink); one step more is a loss
    limits = SafetyLimits(nadal=1.2, flange_climb_offset=0.008, window_steps=3, airborne_steps=3,
                          max_lift=5e-3, time_step=1e-3)
    model = _loaded_model(cone_tables)
    loaded = model.contacts[0, 0, :, C_N].copy()
    state = None
    for k in range(3):
        model.contacts[0, 0, :, C_N] = 0.0
        model.contacts[0, 0, 0, C_DELTA_V] = -0.2e-3
        state = check_contacts(model, limits, 0.001 * k, state)
    model.contacts[0, 0, :, C_N] = loaded  # lands again: the run of unloaded steps restarts
    state = check_contacts(model, limits, 0.003, state)
    assert state["airborne"][0, 0] == 0
    assert state["unloaded"][0, 0].tolist() == [3, 3]
    for k in range(3):
        model.contacts[0, 0, :, C_N] = 0.0
        state = check_contacts(model, limits, 0.004 + 0.001 * k, state)
    with pytest.raises(ContactLossError, match=r"wheelset 1 left lost contact at t=0\.007 s .*"
                                               r"unloaded for 4\.00 ms > 3 ms"):
        check_contacts(model, limits, 0.007, state)
    assert state["unloaded"][0, 0].tolist() == [7, 4]


def test_check_reports_a_lifted_wheel_at_once(cone_tables):
    limits = SafetyLimits(nadal=1.2, flange_climb_offset=0.008, window_steps=3, airborne_steps=100,
                          max_lift=5e-3, time_step=1e-3)
    model = _loaded_model(cone_tables)
    model.contacts[0, 1, :, C_N] = 0.0
    model.contacts[0, 1, :, C_DELTA_V] = -5.5e-3
    with pytest.raises(ContactLossError, match=r"wheelset 1 right .*-5\.50 mm; wheel lift 5\.50 mm > 5 mm"):
        check_contacts(model, limits, 0.2)


def test_airborne_time_in_steps():
    assert airborne_steps(0.01, 7e-5) == 142  # floor(0.01 / 7e-5 = 142.86)
    assert airborne_steps(7e-4, 7e-5) == 10  # exact multiples are not lost to rounding
    assert airborne_steps(0.0, 7e-5) == 0
    with pytest.raises(ValueError, match=r"airborne_time must be >= 0 \[s\], got -1.0"):
        airborne_steps(-1.0, 7e-5)
    with pytest.raises(ValueError, match="max_lift"):
        SafetyLimits(nadal=1.0, flange_climb_offset=0.0, window_steps=1, max_lift=0.0)


def test_check_reports_flange_climb(cone_tables):
    model = _loaded_model(cone_tables)
    model.contacts[0, 1, 0, C_DY] = 0.0095
    with pytest.raises(DerailmentError, match=r"wheelset 1 right exceeded the derailment limit at t=2\.100 s"
                                              r".*flange climb 1\.5 mm"):
        check_contacts(model, _limits(), 2.1)


def test_check_reports_sustained_nadal_quotient(cone_tables):
    model = _loaded_model(cone_tables)
    # outer (right) wheel pushing its rail outwards with Y/Q = 1.5 for a whole window
    model.contacts[0, 1, 0, C_TZ] = 50e3
    model.contacts[0, 1, 0, C_TY] = 75e3  # force on the right wheel towards +y (inwards): Y on rail = 75 kN
    state = None
    with pytest.raises(DerailmentError, match=r"wheelset 1 right .*Y/Q \(2 m mean\) 1\.5 > 1\.2"):
        for k in range(5):
            state = check_contacts(model, _limits(), 0.001 * k, state)


def test_check_reports_non_finite_state(cone_tables):
    model = _loaded_model(cone_tables)
    q = np.zeros(6)
    q[2] = np.nan
    with pytest.raises(CosimError, match=r"non-finite value in the state at t=0\.500 s"):
        check_contacts(model, _limits(), 0.5, None, q, np.zeros(6))


def test_safety_limits_and_controller_reject_bad_values():
    with pytest.raises(ValueError, match="nadal"):
        SafetyLimits(nadal=0.0, flange_climb_offset=0.0, window_steps=1)
    with pytest.raises(ValueError, match="window_steps"):
        SafetyLimits(nadal=1.0, flange_climb_offset=0.0, window_steps=0)
    with pytest.raises(ValueError, match="time_constant"):
        SpeedControllerParams(time_constant=0.0)


def test_design_cant_values():
    # h = 11.8 v^2/R [mm] rounded to 5 mm, capped 120 mm (the values of scenarios/radius_R*.toml)
    assert design_cant(200.0, 50.0) == pytest.approx(0.120)
    assert design_cant(300.0, 50.0) == pytest.approx(0.100)
    assert design_cant(400.0, 50.0) == pytest.approx(0.075)
    assert design_cant(1000.0, 50.0) == pytest.approx(0.030)
    with pytest.raises(ValueError, match="radius"):
        design_cant(0.0, 50.0)
