"""The contact's side of the rail loaded at its head (`contact.head_kernels`): levers of the contact points
about the shear centre, the torque on the rail, the 3 x 3 solve, and the head motion from the shear
centre's response."""

from __future__ import annotations

import numpy as np
import pytest

from contact import profiles
from contact.head_kernels import (
    _set_head_motion,
    _solve3,
    head_levers,
    head_rail_forces,
    lever_tables,
    wheel_lever,
)
from contact.kernels import C_DY, C_N, C_TY, C_TZ, F_DDY, F_DY0, N_CONTACT_FIELDS, N_FPAR
from contact.tables import EXISTS_THRESHOLD, G_HEIGHT, G_RAIL_Y, build_contact_tables

H = 0.1193
CANT = 1.0 / 40.0


@pytest.fixture(scope="module")
def laid():
    upright = profiles.chn60()
    rail = profiles.incline(upright, CANT)
    tables = build_contact_tables(profiles.s1002(), upright, rail_inclination=CANT)
    levers = lever_tables(tables.data, tables.ddy, rail, H, CANT, smoothing=0.0)
    fpar = np.zeros(N_FPAR)
    fpar[F_DY0], fpar[F_DDY] = tables.dy0, tables.ddy
    return rail, tables, levers, fpar


def test_levers_are_the_contact_point_about_the_shear_centre(laid):
    rail, tables, levers, fpar = laid
    data = tables.data
    row = np.zeros(N_CONTACT_FIELDS)
    n = data.shape[-1]
    for side, sigma in ((0, 1.0), (1, -1.0)):
        for k in range(2):
            exists = np.flatnonzero(data[side, k, G_HEIGHT] > EXISTS_THRESHOLD)
            for j in exists[:: max(1, len(exists) // 7)]:
                row[C_DY] = tables.dy0 + j * tables.ddy
                y = data[side, k, G_RAIL_Y, j]
                e, h = head_levers(row, side, k, levers, fpar)
                # field side + on the profile is +y (left rail) / -y (right rail) in the track frame; the
                # shear centre sits H * cant towards the field side below the crown of the inclined rail
                assert e == pytest.approx(sigma * (y - H * CANT), abs=1e-12)
                assert h == pytest.approx(H + float(rail.height(y)), abs=1e-12)
            # an absent point keeps its nearest existing position, not the crown's
            for j, nearest in ((exists[0] - 3, exists[0]), (exists[-1] + 3, exists[-1])):
                if 0 <= j < n:
                    assert levers[side, k, :, j] == pytest.approx(levers[side, k, :, nearest], abs=1e-15)
    gauge_corner = np.argmin(np.where(data[0, 1, G_HEIGHT] > EXISTS_THRESHOLD, data[0, 1, G_RAIL_Y], 1.0))
    assert levers[0, 1, 1, gauge_corner] < H - 0.005  # a flange contact sits lower: a shorter lever


def test_rail_torque_is_the_virtual_work_of_the_point_forces(laid):
    _, tables, levers, fpar = laid
    rng = np.random.default_rng(3)
    contacts = np.zeros((4, 2, 2, N_CONTACT_FIELDS))
    contacts[..., C_DY] = tables.dy0 + rng.uniform(0.2, 0.8, (4, 2, 2)) * tables.ddy * tables.data.shape[-1]
    contacts[..., C_TY] = rng.normal(0.0, 1e4, (4, 2, 2))
    contacts[..., C_TZ] = rng.uniform(1e4, 8e4, (4, 2, 2))
    contacts[..., C_N] = rng.uniform(0.0, 8e4, (4, 2, 2))
    contacts[0, 0, 1, C_N] = 0.0  # one point unloaded: the loaded point's lever alone
    contacts[1, 1, :, C_N] = 0.0  # no load: point 0's lever
    forces = np.zeros((4, 2, 3))
    head_rail_forces(contacts, levers, fpar, forces)
    for i in range(4):
        for side in range(2):
            pe = [head_levers(contacts[i, side, k], side, k, levers, fpar) for k in range(2)]
            weights = contacts[i, side, :, C_N]
            if weights.sum() > 0.0:  # the normal-force weighted point of the wheel
                e = float(np.dot(weights, [p[0] for p in pe]) / weights.sum())
                h = float(np.dot(weights, [p[1] for p in pe]) / weights.sum())
            else:
                e, h = pe[0]
            assert wheel_lever(contacts, i, side, levers, fpar) == pytest.approx((e, h), abs=1e-15)
            if (i, side) == (0, 0):
                assert (e, h) == pytest.approx(pe[0], abs=1e-15)
            # on the rail: minus the wheel's force, at (e, h): T = h F_y - e F_z
            torque = h * -contacts[i, side, :, C_TY].sum() - e * -contacts[i, side, :, C_TZ].sum()
            assert forces[i, side, 0] == pytest.approx(-contacts[i, side, :, C_TY].sum(), rel=1e-14)
            assert forces[i, side, 1] == pytest.approx(-contacts[i, side, :, C_TZ].sum(), rel=1e-14)
            assert forces[i, side, 2] == pytest.approx(torque, rel=1e-12)


def test_solve3_matches_numpy():
    rng = np.random.default_rng(7)
    for _ in range(5):
        a = np.eye(3) + 0.3 * rng.normal(size=(3, 3))
        r = rng.normal(size=3)
        out = np.zeros(3)
        _solve3(a, r, out)
        assert np.allclose(out, np.linalg.solve(a, r), rtol=1e-12, atol=1e-14)


def test_head_motion_is_the_rigid_section_motion(laid):
    """u_head = u_y + h phi, u_z - e phi with (u_y, u_z, phi) = free + G F in the head layout, (e, h) the
    wheel's point."""
    _, tables, levers, fpar = laid
    n = 4
    rng = np.random.default_rng(11)
    free = rng.normal(0.0, 1e-4, (2, 4, 2 * n))
    compliance = rng.normal(0.0, 1e-9, (2, 4, 2 * n, 2 * n))
    force = rng.normal(0.0, 1e4, (n, 2, 3))
    contacts = np.zeros((n, 2, 2, N_CONTACT_FIELDS))
    contacts[..., C_DY] = tables.dy0 + rng.uniform(0.2, 0.8, (n, 2, 2)) * tables.ddy * tables.data.shape[-1]
    contacts[..., C_N] = rng.uniform(0.0, 8e4, (n, 2, 2))
    motion = np.zeros((n, 2, 2, 6))
    _set_head_motion(free, compliance, force, contacts, levers, fpar, motion)
    for side in range(2):
        u_lat = free[side, 0, :n] + compliance[side, 0, :n, :n] @ force[:, side, 0]
        v_lat = free[side, 2, :n] + compliance[side, 2, :n, :n] @ force[:, side, 0]
        load = np.concatenate([force[:, side, 1], force[:, side, 2]])
        u_vt = free[side, 1] + compliance[side, 1] @ load
        v_vt = free[side, 3] + compliance[side, 3] @ load
        for i in range(n):
            e, h = wheel_lever(contacts, i, side, levers, fpar)  # both points move with the wheel's point
            for k in range(2):
                expected = (0.0, u_lat[i] + h * u_vt[n + i], u_vt[i] - e * u_vt[n + i],
                            0.0, v_lat[i] + h * v_vt[n + i], v_vt[i] - e * v_vt[n + i])
                assert np.allclose(motion[i, side, k], expected, rtol=1e-12, atol=1e-18)
