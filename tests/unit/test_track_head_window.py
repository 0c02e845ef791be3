"""The window rail loaded at the head (`track_models.head_window`, issue 12): the sign of the twist, the
axis blocks unchanged, the static head compliance against the frequency-domain FE of
`track_models.rail_head`, the head-web spring, and the step against the prediction."""

from __future__ import annotations

import numpy as np
import pytest

from track_models.discrete import DiscreteTrack
from track_models.flexible_rail import FlexibleRailParams
from track_models.head_window import HeadRailWindow, twist_sign
from track_models.rail_head import CHN60_HEAD, head_receptance
from track_models.rail_window import RailWindow
from track_models.sections import CHN60

H = CHN60_HEAD.contact_height
POSITIONS = np.array([[9.0, 9.0], [6.5, 6.5], [2.2, 2.2], [0.3, 0.3]])  # 4 wheels, 2.5 m wheelbase


def _params(radius: float, direction: str = "left") -> FlexibleRailParams:
    return FlexibleRailParams(section=CHN60, sleeper_spacing=0.625, kz=40e6, cz=5e4, ky=15e6, cy=5e4,
                              radius=radius, direction=direction, s_start=0.0, s_end=12.0, margin=4.0,
                              max_frequency=1500.0, time_step=1e-4)


@pytest.fixture(scope="module")
def curved():
    p = _params(300.0)
    return p, RailWindow(p, wheel_span=8.8), HeadRailWindow(p, wheel_span=8.8, head_height=H)


def test_curved_beam_twist_sign_from_a_rigid_rotation():
    """phi_DT > 0 moves the head away from the centre of curvature: the rigid rotation a of a curve
    (centre to the left) about a horizontal axis, u_z = a R sin(x/R), strains nothing only with
    phi_DT = -a sin(x/R) (the rotation's component along the travel direction, right-handed)."""
    radius = 50.0
    track = DiscreteTrack(section=CHN60, sleeper_spacing=0.625, n_bays=16, kz=40e6, cz=0.0, ky=15e6, cy=0.0,
                          radius=radius, max_frequency=2500.0)
    mesh, k = track.mesh, track.matrices["K_rail"]

    def energy(sign: float) -> float:
        v = np.zeros(mesh.n_dofs)
        x, a = mesh.node_x, 1e-3
        v[mesh.node_dofs[:, 2]] = a * radius * np.sin(x / radius)
        v[mesh.node_dofs[:, 3]] = a * np.cos(x / radius)
        v[mesh.node_dofs[:, 4]] = sign * a * np.sin(x / radius)
        v[mesh.mid_dofs] = sign * a * np.sin(0.5 * (x[:-1] + x[1:]) / radius)
        return float(v @ (k @ v))

    assert abs(energy(-1.0)) < 1e-5 * energy(+1.0)  # FE interpolation of the sines; the other sign: 1
    assert twist_sign(_params(300.0, "left")) == -1.0  # centre at +y: phi_head = -phi_DT
    assert twist_sign(_params(300.0, "right")) == 1.0


def test_axis_blocks_equal_the_axis_window(curved):
    _, axis, head = curved
    axis.begin_step(POSITIONS)
    head.begin_step(POSITIONS)
    n = 4
    for row in range(4):
        a = axis.compliance[:, row]
        b = head.compliance[:, row, :n, :n]
        assert np.abs(b - a).max() <= 1e-10 * np.abs(a).max()
    assert np.abs(head.free[:, :, :n] - axis.free).max() == 0.0  # both at rest


def test_static_head_compliance_equals_the_fe_head_receptance(curved):
    """Lateral force at the crown of one wheel: the window's static u_y + h phi per newton against
    `rail_head.head_receptance` (sparse FE, no foot offset) of a long hinged rail at 0 Hz, and the
    twist the torque alone gives against the FE's torsion compliance."""
    params, _, head = curved
    forces = np.zeros((4, 2, 3))
    forces[1, 0, 0] = 1000.0
    forces[1, 0, 2] = H * 1000.0  # T = h F_y (head convention)
    static = head.set_static(POSITIONS, forces)
    time_domain = (static[1, 0, 0] + H * static[1, 0, 2]) / 1000.0
    long = DiscreteTrack(section=CHN60, sleeper_spacing=0.625, n_bays=40, kz=40e6, cz=5e4, ky=15e6, cy=5e4,
                         radius=params.rail_radii[0], max_frequency=params.max_frequency)  # the same mesh
    x = 20.0 * 0.625 + (POSITIONS[1, 0] - params.origin) % 0.625  # the same place in its bay
    fe = head_receptance(long, [0.0], x, CHN60_HEAD,
                         foot_coupling=False)[0].real
    assert time_domain == pytest.approx(fe, rel=1e-5)
    axis_only = static[1, 0, 0] / 1000.0
    assert time_domain / axis_only > 2.0  # the torsion more than doubles the head's compliance


def test_head_web_spring_adds_its_compliance_on_the_lateral_diagonal(curved):
    p, _, stiff = curved
    soft = HeadRailWindow(p, wheel_span=8.8, head_web_stiffness=2.0e7)
    stiff.begin_step(POSITIONS)
    soft.begin_step(POSITIONS)
    n = 4
    diff = soft.compliance[:, 0, :n, :n] - stiff.compliance[:, 0, :n, :n]
    assert np.allclose(np.diagonal(diff, axis1=1, axis2=2), 1.0 / 2.0e7, rtol=1e-9, atol=0.0)
    off = diff.copy()
    off[:, np.arange(n), np.arange(n)] = 0.0
    assert np.abs(off).max() == 0.0
    vt = stiff.compliance[:, 1]
    assert np.abs(soft.compliance[:, 1] - vt).max() <= 1e-12 * np.abs(vt).max()  # vertical-torsional: same
    with pytest.raises(ValueError, match="head_web_stiffness"):
        HeadRailWindow(p, wheel_span=8.8, head_web_stiffness=-1.0)


def test_step_reproduces_the_prediction_and_static_stays_static(curved):
    _, _, head = curved
    forces = np.zeros((4, 2, 3))
    forces[:, :, 1] = -60e3
    forces[:, :, 0] = 8e3
    forces[:, :, 2] = 900.0
    static = head.set_static(POSITIONS, forces)
    head.begin_step(POSITIONS)
    predicted = head.free.copy(), head.compliance.copy()
    u, v = head.commit(forces)
    n = 4
    for side in range(2):
        f_lat = forces[:, side, 0]
        f_vt = np.concatenate([forces[:, side, 1], forces[:, side, 2]])
        u_lat = predicted[0][side, 0, :n] + predicted[1][side, 0, :n, :n] @ f_lat
        u_vt = predicted[0][side, 1] + predicted[1][side, 1] @ f_vt
        assert np.allclose(u[:, side, 0], u_lat, rtol=1e-12, atol=0.0)
        assert np.allclose(u[:, side, 1], u_vt[:n], rtol=1e-12, atol=0.0)
        assert np.allclose(u[:, side, 2], u_vt[n:], rtol=1e-12, atol=0.0)
    assert np.abs(u - static).max() < 1e-9 * np.abs(static).max()
    assert np.abs(v).max() < 1e-6  # m/s, rad/s: at rest
    head.begin_step(POSITIONS)
    head.commit_and_begin(forces, POSITIONS)  # the fused path: the same static response
    assert np.abs(head.last_displacement - static).max() < 1e-9 * np.abs(static).max()
    with pytest.raises(ValueError, match="forces"):
        head.set_static(POSITIONS, np.full((4, 2, 3), np.nan))
