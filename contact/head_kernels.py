"""The contact solved together with a rail whose HEAD takes the forces (``track_models.head_window``):
levers of the contact points about the shear centre, head motion, torque, and the quasi-Newton update of
the generalised rail forces (F_y, F_z, T) per wheel (issue 12, "the rail head").

Physics (virtual work; ``track_models.rail_head`` for the convention): the rail section moves rigidly
with (u_y, u_z, phi) at its shear centre, phi > 0 moving the head towards +y, so the point of the
section at (e, h) from the shear centre (track frame: e lateral, +y to the left; h up) moves by
(u_y + h phi, u_z - e phi).  A force (F_y, F_z) ON THE RAIL at that point is, at the shear centre,
(F_y, F_z) and the torque T = h F_y - e F_z.  Per contact point k of a wheel (tread, flange):

* h_k = H + z_r(y_k): H the crown's height above the shear centre (``HeadRailWindow.head_height``), z_r
  the rail profile's height (<= 0 below the crown, the inclined profile the contact tables use) at the
  contact's lateral position y_k on the profile (``contact.kernels`` ``rail_y``, side-local, + field
  side);
* e_k = sigma (y_k - H c): sigma = +1 on the left rail, -1 on the right (side-local + field side is
  track +y on the left), and H c the lateral position of the shear centre below the crown of a rail
  laid with the cant c towards the track centre (the section's axis tilts by c: the shear centre sits
  H c towards the field side).

The levers of a point come from its latest evaluation (the contact position moves with the solve; the
residual is evaluated with the current ones, so at convergence they are consistent to the tolerance).
Not modelled: the tilt of the rail profile by phi in the contact geometry (phi ~ 1e-4 rad).

Solve (as ``contact.kernels.flexible_contact_kernel``): the residual per wheel R = F + sum_k L_k^T T_k,
F = (F_y, F_z, T) on the rail, T_k the contact force on the wheel (track y, z), L_k = [[1, 0, h_k],
[0, 1, -e_k]]; Jacobian J = I + K G + C H with the 3 x 3 generalised contact stiffness K = sum_k
L_k^T K_k L_k (K_k the point's normal Hertz tangent, C likewise with Hunt-Crossley and the creep
term of ``_rail_force_update``) and the wheel's own 3 x 3 step compliance G (displacement) and H
(velocity).  The torque residual is compared with the tolerance as a force at the crown (|R_T| / H).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contact import transient as _transient
from contact.kernels import (
    C_A,
    C_ANGLE,
    C_B,
    C_DY,
    C_N,
    C_PEN,
    C_RAIL_Y,
    C_SLIP,
    C_SPEED,
    C_TY,
    C_TZ,
    F_CHI,
    F_DDY,
    F_DY0,
    F_G,
    F_RELAX,
    I_CREEP_MODE,
    I_UPDATE_CREEP,
    O_CONVERGED,
    O_ITERATIONS,
    O_RESIDUAL,
    S_MAX_ITERATIONS,
    S_TOLERANCE,
    _interp_uniform,
    contact_kernel,
)
from contact.tables import G_C22, G_K

__all__ = ["HEAD_FIELDS", "N_HEAD", "head_parameters", "head_levers", "head_rail_forces",
           "head_contact_kernel"]

#: ``head`` parameter array: crown height above the shear centre H [m], rail cant c [-], first y and
#: spacing of the rail profile height table z_r(y) [m].
HEAD_FIELDS = ("head_height", "cant", "profile_y0", "profile_dy")
H_HEIGHT, H_CANT, H_Y0, H_DY = range(4)
N_HEAD = len(HEAD_FIELDS)


def head_parameters(head_height: float, cant: float, profile) -> tuple[np.ndarray, np.ndarray]:
    """(head, head_z) arrays of the kernels: the parameters and the rail profile's height z_r(y) [m]
    sampled every 0.25 mm over the profile (``contact.profiles.Profile`` as laid, i.e. inclined)."""
    y = np.arange(profile.y_min, profile.y_max, 2.5e-4)
    z = np.asarray(profile.height(y), dtype=float)
    head = np.array([float(head_height), float(cant), float(y[0]), 2.5e-4])
    return head, np.ascontiguousarray(z)


@njit(cache=True)
def head_levers(row, side, head, head_z):
    """(e, h) [m] of a contact point (its kernel output row) on rail `side` (module docstring)."""
    y = row[C_RAIL_Y]
    sigma = 1.0 if side == 0 else -1.0
    e = sigma * (y - head[H_HEIGHT] * head[H_CANT])
    h = head[H_HEIGHT] + _interp_uniform(head_z, head[H_Y0], head[H_DY], y)
    return e, h


@njit(cache=True)
def head_rail_forces(contacts, head, head_z, forces):
    """forces (n_ws, 2, 3) = (F_y, F_z, T) ON THE RAIL of the latest evaluation: minus the contact forces
    on the wheel and minus their torque about the shear centre, both points summed."""
    for i in range(contacts.shape[0]):
        for side in range(2):
            fy = 0.0
            fz = 0.0
            torque = 0.0
            for k in range(2):
                row = contacts[i, side, k]
                e, h = head_levers(row, side, head, head_z)
                fy -= row[C_TY]
                fz -= row[C_TZ]
                torque -= h * row[C_TY] - e * row[C_TZ]
            forces[i, side, 0] = fy
            forces[i, side, 1] = fz
            forces[i, side, 2] = torque


@njit(cache=True)
def _set_head_motion(free, compliance, force, out_contact, head, head_z, rail_motion):
    """rail_motion[i, side, k] = (0, u_y + h_k phi, u_z - e_k phi, 0, v_y + h_k w, v_z - e_k w) from the
    shear-centre response u = u_free + G F (``track_models.head_kernels`` layout), w = dphi/dt."""
    n = force.shape[0]
    for side in range(2):
        for i in range(n):
            uy = free[side, 0, i]
            vy = free[side, 2, i]
            uz = free[side, 1, i]
            vz = free[side, 3, i]
            ph = free[side, 1, n + i]
            vp = free[side, 3, n + i]
            for j in range(n):
                fy = force[j, side, 0]
                fz = force[j, side, 1]
                tq = force[j, side, 2]
                uy += compliance[side, 0, i, j] * fy
                vy += compliance[side, 2, i, j] * fy
                uz += compliance[side, 1, i, j] * fz + compliance[side, 1, i, n + j] * tq
                vz += compliance[side, 3, i, j] * fz + compliance[side, 3, i, n + j] * tq
                ph += compliance[side, 1, n + i, j] * fz + compliance[side, 1, n + i, n + j] * tq
                vp += compliance[side, 3, n + i, j] * fz + compliance[side, 3, n + i, n + j] * tq
            for k in range(2):
                e, h = head_levers(out_contact[i, side, k], side, head, head_z)
                rm = rail_motion[i, side, k]
                rm[0] = 0.0
                rm[1] = uy + h * ph
                rm[2] = uz - e * ph
                rm[3] = 0.0
                rm[4] = vy + h * vp
                rm[5] = vz - e * vp


@njit(cache=True)
def _solve3(a, r, out):
    """out = a^-1 r for a 3 x 3 matrix a (Cramer's rule; a is I + a positive correction, well posed)."""
    det = (a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
           - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
           + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]))
    for c in range(3):
        m00 = r[0] if c == 0 else a[0, 0]
        m10 = r[1] if c == 0 else a[1, 0]
        m20 = r[2] if c == 0 else a[2, 0]
        m01 = r[0] if c == 1 else a[0, 1]
        m11 = r[1] if c == 1 else a[1, 1]
        m21 = r[2] if c == 1 else a[2, 1]
        m02 = r[0] if c == 2 else a[0, 2]
        m12 = r[1] if c == 2 else a[1, 2]
        m22 = r[2] if c == 2 else a[2, 2]
        out[c] = (m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20)
                  + m02 * (m10 * m21 - m11 * m20)) / det


@njit(cache=True)
def _head_force_update(out_contact, geo, fpar, compliance, force, lag, head, head_z, work):
    """The residual of every wheel and one quasi-Newton update of its (F_y, F_z, T) (module docstring);
    work (6, 3, 3) workspace.  Returns the largest |R| [N] (torque residual / H) before the update."""
    dy0 = fpar[F_DY0]
    ddy = fpar[F_DDY]
    chi = fpar[F_CHI]
    shear_modulus = fpar[F_G]
    n = force.shape[0]
    worst = 0.0
    kg = work[0]
    cg = work[1]
    gm = work[2]
    hm = work[3]
    vec = work[4]
    tmp = work[5]
    for i in range(n):
        for side in range(2):
            sigma = 1.0 if side == 0 else -1.0
            res0 = force[i, side, 0]
            res1 = force[i, side, 1]
            res2 = force[i, side, 2]
            for a in range(3):
                for b in range(3):
                    kg[a, b] = 0.0
                    cg[a, b] = 0.0
            for k in range(2):
                row = out_contact[i, side, k]
                e, h = head_levers(row, side, head, head_z)
                res0 += row[C_TY]
                res1 += row[C_TZ]
                res2 += h * row[C_TY] - e * row[C_TZ]
                normal = row[C_N]
                delta = row[C_PEN]
                if normal <= 0.0 or delta <= 0.0:
                    continue
                sg = math.sin(row[C_ANGLE])
                cgm = math.cos(row[C_ANGLE])
                stiffness = 1.5 * normal / delta
                k_hertz = _interp_uniform(geo[side, k, G_K], dy0, ddy, row[C_DY])
                damping = chi * k_hertz * delta * math.sqrt(delta)
                weight = lag[(i * 2 + side) * 2 + k, _transient.LAG_WEIGHT] if fpar[F_RELAX] > 0.0 else 1.0
                creep = (shear_modulus * row[C_A] * row[C_B]
                         * _interp_uniform(geo[side, k, G_C22], dy0, ddy, row[C_DY])
                         * (1.0 - row[C_SLIP]) / row[C_SPEED] * weight)
                # generalised directions L^T n and L^T l of the normal and the lateral creep direction
                ny = -sigma * sg
                nz = cgm
                ly = cgm
                lz = sigma * sg
                gn0, gn1, gn2 = ny, nz, h * ny - e * nz
                gl0, gl1, gl2 = ly, lz, h * ly - e * lz
                vec[0, 0] = gn0
                vec[0, 1] = gn1
                vec[0, 2] = gn2
                vec[1, 0] = gl0
                vec[1, 1] = gl1
                vec[1, 2] = gl2
                for a in range(3):
                    for b in range(3):
                        kg[a, b] += stiffness * vec[0, a] * vec[0, b]
                        cg[a, b] += damping * vec[0, a] * vec[0, b] + creep * vec[1, a] * vec[1, b]
            worst = max(worst, abs(res0), abs(res1), abs(res2) / head[H_HEIGHT])
            # own-wheel compliances: lateral (0), vertical-torsional (1, 2)
            gyy = compliance[side, 0, i, i]
            hyy = compliance[side, 2, i, i]
            for a in range(3):
                for b in range(3):
                    gab = 0.0
                    hab = 0.0
                    if a == 0 and b == 0:
                        gab = gyy
                        hab = hyy
                    elif a > 0 and b > 0:
                        ra = i if a == 1 else n + i
                        rb = i if b == 1 else n + i
                        gab = compliance[side, 1, ra, rb]
                        hab = compliance[side, 3, ra, rb]
                    gm[a, b] = gab
                    hm[a, b] = hab
            # J = I + K G + C H, row by row into kg (row a of J needs only row a of K and C)
            for a in range(3):
                for b in range(3):
                    s = 1.0 if a == b else 0.0
                    for c in range(3):
                        s += kg[a, c] * gm[c, b] + cg[a, c] * hm[c, b]
                    tmp[0, b] = s
                for b in range(3):
                    kg[a, b] = tmp[0, b]
            tmp[1, 0] = res0
            tmp[1, 1] = res1
            tmp[1, 2] = res2
            _solve3(kg, tmp[1], vec[0])
            force[i, side, 0] -= vec[0, 0]
            force[i, side, 1] -= vec[0, 1]
            force[i, side, 2] -= vec[0, 2]
    return worst


@njit(cache=True)
def head_contact_kernel(q, qd, qref, ws_index, ws_kind, axle_local, wheel_radius, geo, track, rail_z,
                        rail_motion, s_guess, creep_hold, lag, fpar, ipar, work, fout, axes, arm, scratch,
                        out_gen, out_contact, out_ws, free, compliance, force, spar, sout, wheel_elastic,
                        out_rim, head, head_z, head_work):
    """``contact.kernels.flexible_contact_kernel`` on a rail loaded at the head: force (n_ws, 2, 3)
    (F_y, F_z, T) on the rail in/out, free / compliance in ``track_models.head_kernels``' layout, head /
    head_z from `head_parameters`, head_work (6, 3, 3) workspace.  Returns the number of points in
    contact; sout as the axis kernel."""
    tolerance = spar[S_TOLERANCE]
    max_iterations = int(spar[S_MAX_ITERATIONS])
    creep_mode = ipar[I_CREEP_MODE]
    update_creep = ipar[I_UPDATE_CREEP]
    fastsim_due = creep_mode == 0 or update_creep != 0
    ipar[I_CREEP_MODE] = 1
    ipar[I_UPDATE_CREEP] = 1 if fastsim_due else 0
    iterations = 0
    residual = 0.0
    converged = False
    active = 0
    for _ in range(max_iterations):
        _set_head_motion(free, compliance, force, out_contact, head, head_z, rail_motion)
        active = contact_kernel(q, qd, qref, ws_index, ws_kind, axle_local, wheel_radius, geo, track,
                                rail_z, rail_motion, s_guess, creep_hold, lag, fpar, ipar, work, fout,
                                axes, arm, scratch, out_gen, out_contact, out_ws, wheel_elastic, out_rim)
        iterations += 1
        residual = _head_force_update(out_contact, geo, fpar, compliance, force, lag, head, head_z,
                                      head_work)
        if residual < tolerance:
            converged = True
            break
    ipar[I_CREEP_MODE] = creep_mode
    ipar[I_UPDATE_CREEP] = update_creep
    sout[O_ITERATIONS] = iterations
    sout[O_RESIDUAL] = residual
    sout[O_CONVERGED] = 1.0 if converged else 0.0
    return active
