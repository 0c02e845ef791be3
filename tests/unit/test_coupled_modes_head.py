"""Coupled wheelset-track modes with the contact at the rail head: the twist sign of the curved rail
(zero-strain rigid rotation), the head receptance closed form (substructuring), the axis limit, labels."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize

from quantities import ParameterError
from track_models.params import TrackParams
from track_models.rail_head import CHN60_HEAD, HeadGeometry, head_receptance
from vehicle_models.coupled_modes import (
    build_system,
    contact_levers,
    rows_of,
    twist_sign,
    type_group,
    wheelset_track_modes,
)

STRAIGHT_UNDAMPED = TrackParams(sleeper_spacing=0.625, cz=0.0, cy=0.0, radius=math.inf)
#: contact at the shear centre: h = 0 (contact_depth = head top - shear centre), e = 0
AT_SHEAR_CENTRE = HeadGeometry(shear_centre_height=0.05, head_top_height=0.10, contact_depth=0.05,
                               head_depth=0.06)


def _rigid_rotation(track, theta, x0):
    """Nodal field of the FE rail (all dofs) for u_z = theta R sin((x - x0)/R) (values, slopes), u_y = 0,
    and the twist that minimises the rail's strain energy for it (phi dofs free): (field, phi dofs)."""
    mesh, radius = track.mesh, track.radius
    u = np.zeros(mesh.n_dofs)
    psi = (mesh.node_x - x0) / radius
    u[mesh.node_dofs[:, 2]] = theta * radius * np.sin(psi)
    u[mesh.node_dofs[:, 3]] = theta * np.cos(psi)
    k = track.matrices["K_rail"].toarray()
    phi = mesh.field_dofs("torsional")
    rest = np.setdiff1d(np.arange(mesh.n_dofs), phi)
    u[phi] = -np.linalg.solve(k[np.ix_(phi, phi)], k[np.ix_(phi, rest)] @ u[rest])
    return u, phi, k


@pytest.mark.parametrize("direction", ["left", "right"])
def test_rigid_rotation_of_the_curved_rail_fixes_the_twist_sign(direction):
    """A rigid rotation theta of the curved rail about a horizontal axis through its centre of curvature
    is strain free. Prescribing its vertical motion u_z = theta R sin(psi) and letting the twist follow
    (energy minimum of DiscreteTrack's K_rail), the FE must (1) find a zero-strain state (energy
    < 1e-8 of the same field with the twist reversed) with (2) phi_DT = -theta sin(psi) (= R u_z'',
    kappa_v = 0). The head point, h above the axis, then moves as the rigid body says
    (cross product theta e_X x (R r_hat + h e_z), radial part), and the coupled model's lateral contact
    row (tread minus rail head) must read minus that head motion along +y: the centre of curvature is
    at +y in a left curve, at -y in a right curve (twist_sign, contact_levers)."""
    radius = 6.0  # small radius: psi spans +-0.5 rad over the 6-bay rail, a sharp test of the 1/R terms
    system = build_system(TrackParams(sleeper_spacing=0.625, radius=radius), wheelset="rigid",
                          f_max=200.0, n_bays=6, direction=direction, lateral_contact="stuck")
    theta, h = 1e-3, CHN60_HEAD.contact_height
    side = system.inner  # the inner rail (radius 5.25 m)
    track = system.tracks[side]
    x0 = track.length / 2.0
    u, phi_dofs, k = _rigid_rotation(track, theta, x0)
    energy = 0.5 * u @ k @ u
    flipped = u.copy()
    flipped[phi_dofs] *= -1.0
    assert energy < 1e-8 * (0.5 * flipped @ k @ flipped)
    node_phi = u[track.mesh.node_dofs[:, 4]]
    psi = (track.mesh.node_x - x0) / track.radius
    np.testing.assert_allclose(node_phi, -theta * np.sin(psi), atol=1e-6 * theta)

    # the head point's motion of the rigid body, at the wheel
    psi_w = (system.x_wheel - x0) / track.radius
    r_hat = np.array([math.cos(psi_w), math.sin(psi_w), 0.0])
    d_head = theta * np.cross([1.0, 0.0, 0.0], track.radius * r_hat + h * np.array([0.0, 0.0, 1.0]))
    outward = float(d_head @ r_hat)
    assert outward == pytest.approx(h * np.interp(system.x_wheel, track.mesh.node_x, node_phi), rel=1e-4)
    y_head = -outward if direction == "left" else outward  # the centre is on the inner (+y if left) side
    lateral_rows = [g for g, stiff in system.springs["contact"] if stiff == system.lateral_stiffness]
    glob = np.zeros(system.stiffness.shape[0])
    glob[system.rail_dofs[side]] = u[system.rail_free[side]]
    readings = [float(g @ glob) for g in lateral_rows]
    # one row per side; the other rail does not move in `glob`
    assert min(readings, key=abs) == pytest.approx(0.0, abs=1e-15)
    assert max(readings, key=abs) == pytest.approx(-y_head, rel=1e-4)
    assert twist_sign(direction, curved=True) == (-1.0 if direction == "left" else 1.0)


def test_contact_at_the_shear_centre_equals_the_axis_model():
    """h = e = 0: the head model is the axis model (same K and M to 1e-12, same modes to 1e-10)."""
    kw = dict(wheelset="rigid", f_max=150.0, n_bays=8, lateral_contact="stuck")
    track = TrackParams(sleeper_spacing=0.625, radius=300.0)
    head = build_system(track, contact_point="head", head=AT_SHEAR_CENTRE, **kw)
    axis = build_system(track, contact_point="axis", **kw)
    scale = np.abs(axis.stiffness).max()
    np.testing.assert_allclose(head.stiffness, axis.stiffness, rtol=0.0, atol=1e-12 * scale)
    np.testing.assert_array_equal(head.mass, axis.mass)
    f_head = [r.frequency for r in rows_of(head, 150.0)]
    f_axis = [r.frequency for r in rows_of(axis, 150.0)]
    np.testing.assert_allclose(f_head, f_axis, rtol=1e-10)
    assert contact_levers(None, "left", True)["left"] == {"lateral": 0.0, "vertical": 0.0}
    levers = contact_levers(HeadGeometry(0.05, 0.17, lateral_offset=0.01), "right", True)
    assert levers["left"]["lateral"] == pytest.approx(0.12, rel=1e-12)
    # e towards the gauge side: the left rail's contact is at -y, the right rail's at +y (s = +1)
    assert levers["left"]["vertical"] == pytest.approx(0.01, rel=1e-12)
    assert levers["right"]["vertical"] == pytest.approx(-0.01, rel=1e-12)


@pytest.mark.parametrize("foot_coupling", [False, True])
def test_stuck_wheelset_on_the_rail_head_matches_head_receptance(foot_coupling):
    """Dynamic substructuring with the head receptance: a rigid wheelset (primary off) on two vertical
    Hertz springs in series with the rails' vertical point receptance and two lateral (stuck) springs in
    series with the rails' lateral receptance AT THE HEAD, `track_models.rail_head.head_receptance`
    (its own sparse assembly of u_y + h phi, with or without the fastener at the foot). On straight
    undamped track with e = 0 these receptances are uncoupled, so the coupled modes solve
    det(sum_c k_eff,c(w) g_c g_c^T - w^2 M_r) = 0, k_eff = 1/(1/k_c + alpha_c(w)). The wheelset's
    lateral and roll modes on the track must be its roots (rtol 1e-6), and must differ from the axis
    model's (the head is 2.6-3.9 x more compliant laterally than the axis)."""
    f_max = 200.0
    kw = dict(wheelset="rigid", f_max=f_max, n_bays=24, primary_scale=0.0, lateral_contact="stuck")
    system = build_system(STRAIGHT_UNDAMPED, foot_coupling=foot_coupling, **kw)
    rows = rows_of(system, f_max)
    targets = [r.frequency for r in rows if r.kinetic["wheelset"] > 0.5 and
               r.type.split()[1] in ("lateral", "roll")]
    assert len(targets) == 2
    axis = [r.frequency for r in rows_of(build_system(STRAIGHT_UNDAMPED, contact_point="axis", **kw), f_max)
            if r.kinetic["wheelset"] > 0.5 and r.type.split()[1] in ("lateral", "roll")]
    assert len(axis) == 2 and min(axis) > 1.2 * min(targets)  # the head makes the lateral mode softer

    m_r = system.mass[:6, :6]
    eye = np.eye(system.fe.mass.shape[0])
    t = system.rigid_vectors
    rail = system.tracks["left"]  # straight track: both rails identical
    contacts = []
    for side in ("left", "right"):
        tread = system.fe.tread_displacement(eye, side) @ t
        contacts.append((tread[0], system.contact_stiffness, "vertical"))
        contacts.append((tread[1], system.lateral_stiffness, "lateral"))

    def det(f):
        alpha = {"vertical": rail.receptance([f], system.x_wheel, "vertical")[0].real,
                 "lateral": head_receptance(rail, [f], system.x_wheel, CHN60_HEAD, "lateral",
                                            foot_coupling=foot_coupling)[0].real}
        w2 = (2 * math.pi * f) ** 2
        d = -w2 * m_r
        for g, k, kind in contacts:
            d = d + np.outer(g, g) / (1.0 / k + alpha[kind])
        return np.linalg.det(d / (w2 * np.diag(m_r).max()))

    for f0 in targets:
        root = scipy.optimize.brentq(det, 0.97 * f0, 1.03 * f0, xtol=1e-10)
        assert root == pytest.approx(f0, rel=1e-6)


def test_rail_rocking_modes_are_labelled_and_couple_when_stuck():
    """The torsion-dominated rail modes are called "rocking" (issue 12's list); the first one of the
    coupled system (free contact, centred: the wheel does not see the twist of a tangent rail) equals
    DiscreteTrack's first torsional mode (1e-7); with the stuck contact at the head the wheelset takes
    part in rail rocking modes (a rocking or lateral-rocking mode with wheelset share >= 1e-3), which
    the axis contact does not give (its rocking modes keep the wheelset share < 1e-6)."""
    kw = dict(wheelset="rigid", f_max=200.0, n_bays=8)
    free = wheelset_track_modes(STRAIGHT_UNDAMPED, lateral_contact="free", **kw)
    rocking = [r for r in free if "rocking" in r.type.split(" + ")[0].split()[-1]]
    groups = {type_group(r) for r in rocking}
    assert rocking and groups <= {"rail rocking", "rail lateral-rocking", "rail coupled"}
    system = build_system(STRAIGHT_UNDAMPED, **kw)
    first_torsion = system.tracks["left"].modes(200.0)
    f_t = min(f for f, kind in zip(first_torsion.frequencies, first_torsion.kinds, strict=True)
              if kind == "torsional")
    assert min(r.frequency for r in rocking) == pytest.approx(f_t, rel=1e-7)

    def rocking_share(rows):
        return max((r.kinetic["wheelset"] for r in rows if "rocking" in r.type), default=0.0)

    head = wheelset_track_modes(STRAIGHT_UNDAMPED, lateral_contact="stuck", **kw)
    axis = wheelset_track_modes(STRAIGHT_UNDAMPED, lateral_contact="stuck", contact_point="axis", **kw)
    assert rocking_share(head) >= 1e-3
    assert rocking_share(axis) < 1e-6


def test_bad_contact_point_and_head():
    with pytest.raises(ParameterError, match="contact_point"):
        build_system(STRAIGHT_UNDAMPED, contact_point="crown", n_bays=4, f_max=100.0)
    with pytest.raises(ValueError, match="head"):
        build_system(STRAIGHT_UNDAMPED, head=0.12, n_bays=4, f_max=100.0)
    with pytest.raises(ParameterError, match="direction"):
        twist_sign("up", curved=True)


def test_left_and_right_curves_are_mirror_images_on_the_rail_side():
    """A left and a right curve of the same radius are mirror images (y -> -y). The wheelset is not
    (gear and motor on one side), but each curve's inner rail with its contact rows must be: with
    T = -1 on the lateral dofs (u_y, u_y'), +1 on u_z, u_z' and phi_DT (the twist away from the centre
    maps to itself), T K_left T = K_right for the inner rail's block (incl. the fastener at the foot)
    and the contact rows' rail parts obey r_lat,left = -T r_lat,right, r_vert,left = T r_vert,right
    (1e-12). This fails if the head lever, the eccentricity (e = 10 mm) or the foot lever took phi_DT
    with inconsistent signs (R = 6 m)."""
    track = TrackParams(sleeper_spacing=0.625, radius=6.0)
    head = HeadGeometry(shear_centre_height=CHN60_HEAD.shear_centre_height,
                        head_top_height=CHN60_HEAD.head_top_height, lateral_offset=0.01,
                        web_height=CHN60_HEAD.web_height, head_depth=CHN60_HEAD.head_depth)
    kw = dict(wheelset="rigid", f_max=250.0, n_bays=6, lateral_contact="stuck", head=head,
              foot_coupling=True)
    systems = {d: build_system(track, direction=d, **kw) for d in ("left", "right")}
    blocks, rows = {}, {}
    for d, system in systems.items():
        idx = system.rail_dofs[system.inner]
        blocks[d] = system.stiffness[np.ix_(idx, idx)]
        inner_rows = [(g[idx], k) for g, k in system.springs["contact"] if np.any(g[idx])]
        rows[d] = {("vertical" if k == system.contact_stiffness else "lateral"): g for g, k in inner_rows}
    mesh, free = systems["left"].tracks["left"].mesh, systems["left"].rail_free["left"]
    t = np.where(np.isin(free, mesh.field_dofs("lateral")), -1.0, 1.0)
    assert np.array_equal(systems["right"].rail_free["right"], free)
    scale = np.abs(blocks["left"]).max()
    np.testing.assert_allclose(t[:, None] * blocks["left"] * t[None, :], blocks["right"], rtol=0.0,
                               atol=1e-12 * scale)
    assert np.abs(blocks["left"] - blocks["right"]).max() > 1e-6 * scale  # the foot term does flip
    np.testing.assert_allclose(rows["left"]["lateral"], -t * rows["right"]["lateral"], atol=1e-12)
    np.testing.assert_allclose(rows["left"]["vertical"], t * rows["right"]["vertical"], atol=1e-12)
