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
  contact's lateral position y_k on the profile (the contact tables' ``rail_y``, side-local, + field
  side);
* e_k = sigma (y_k - H c): sigma = +1 on the left rail, -1 on the right (side-local + field side is
  track +y on the left), and H c the lateral position of the shear centre below the crown of a rail
  laid with the cant c towards the track centre (the section's axis tilts by c: the shear centre sits
  H c towards the field side).

One point per wheel (`wheel_lever`): the wheel's force acts at the normal-force weighted mean of its
points' levers, and both points move with the head at that point.  With each point moving with its own
lever the two points' lookup offsets dy differ by (h_0 - h_1) phi, and at the tread-to-flange transition of
the tables (S1002 / CHN60: dy 2.76-2.83 mm) both fell between existing table nodes: the wheel lost all
contact for one evaluation (field site, t = 2.86 s, 2026-12-18); the tables' two points are complementary
only at a common dy.

The levers are tabulated per side and point over the tables' lookup offset dy (`lever_tables`), with the
contact position of the tables, so a point's lever follows the wheel's lateral position continuously;
where a point does not exist at some dy (the flange point away from flange contact) its nearest existing
position is used, so that a point coming into contact has its own lever and not the crown's (with the
crown's lever for absent points, a flange point at 10 N switched in and out of contact every iteration
through the head's twist, and the solve cycled at a 13 N residual: measured at the field site,
2026-12-18).  The rail motion of a solve iteration takes the levers at the dy of the previous
evaluation; the residual is evaluated with the current ones, so at convergence they are consistent.

Regularisation of the levers (`LEVER_SMOOTHING`): the rigid-profile tables put a contact point where the
profiles touch, and that point jumps where the contact changes branch (the flange point's rail position
moves 7 mm over 0.05 mm of dy on S1002 / CHN60 1:40).  A lever that follows such a jump makes the
wheel load's torque -e F_z a steep function of the head's lateral position: de/dy ~ 140 at a 54 kN
flange contact is a negative lateral stiffness F_z (de/dy) / h ~ 6e7 N/m at the head, three times the
rail's torsional stiffness seen there (1 / (h^2 C_phi) ~ 2e7 N/m), and the run stopped at the field
site's first two-point contact (t = 2.57 s, Exudyn's step reduction failing, 2026-12-18).  The real
load is spread over a contact patch (lateral semi-axis b ~ 4-6 mm at 60 kN) whose pressure centre moves
continuously, so the levers are smoothed over dy by a Gaussian of 1 mm standard deviation: a jump then
spreads over ~4 mm of dy (de/dy <= ~2, the geometric stiffness a few per cent of the torsional one).
The width is a modelling choice (of the order of the patch, not fitted to any result).
Not modelled: the tilt of the rail profile by phi in the contact geometry.  The contact tables are one-
dimensional in dy (``contact.kernels``: the wheelset's roll is left out the same way, O(1e-3) rad), but the
rail's twist is larger: 5.8 mrad under 1.56 kN m at the outer leading wheel's gauge-corner contact at the
field site (2026-12-18), where a tilt moves the contact point by about phi over the profiles' curvature
difference, i.e. by a fraction of a millimetre near the gauge corner: a 2-D table (dy, relative roll)
would be needed.  The translation of the contact point by the twist (h phi, -e phi) is in.

Solve (as ``contact.kernels.flexible_contact_kernel``): the residual per wheel R = F + sum_k L_k^T T_k,
F = (F_y, F_z, T) on the rail, T_k the contact force on the wheel (track y, z), L_k = [[1, 0, h_k],
[0, 1, -e_k]]; Jacobian J = I + K G + C H with the 3 x 3 generalised contact stiffness K = sum_k
L_k^T K_k L_k (K_k the point's normal Hertz tangent, C likewise with Hunt-Crossley and the creep
term of ``_rail_force_update``) and the wheel's own 3 x 3 step compliance G (displacement) and H
(velocity); the creep term only where FASTSIM runs in the solve.  The torque residual is compared
with the tolerance as a force at the crown (|R_T| / H).  The update of each wheel is relaxed by Aitken's
factor (``_head_force_update``): at a two-point (tread and flange) contact of the outer wheel the head's
twist makes FASTSIM's creep forces respond to the update more than the linear creep estimate of the
Jacobian says, and the plain update cycled with a ratio of about -0.8 per iteration (measured at the
field site, 2026-12-18).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.ndimage import gaussian_filter1d

from contact import transient as _transient
from contact.kernels import (
    C_A,
    C_ANGLE,
    C_B,
    C_DY,
    C_N,
    C_PEN,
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
from contact.tables import EXISTS_THRESHOLD, G_C22, G_HEIGHT, G_K, G_RAIL_Y

#: Standard deviation of the levers' smoothing over the lookup offset dy [m] (module docstring).
LEVER_SMOOTHING = 1.0e-3
#: Bounds of Aitken's relaxation factor [-].
RELAX_MIN, RELAX_MAX = 0.05, 1.5

__all__ = ["lever_tables", "head_levers", "wheel_lever", "head_rail_forces", "head_contact_kernel"]


def lever_tables(geometry: np.ndarray, ddy: float, profile, head_height: float, cant: float,
                 smoothing: float = LEVER_SMOOTHING) -> np.ndarray:
    """Levers (e, h) [m] per side, point and lookup offset dy: (2, 2, 2, n_dy) (module docstring).

    geometry : ndarray  ``ContactTables.data`` (2 sides, 2 points, fields, n_dy); ddy its dy spacing [m].
    profile : contact.profiles.Profile  The rail profile as laid (inclined) that the tables were built on.
    head_height : float  H, the crown's height above the shear centre [m]. cant : float  Rail cant [-].
    smoothing : float  Standard deviation of the Gaussian smoothing of the levers over dy [m] (0: none).
    """
    out = np.zeros((2, 2, 2, geometry.shape[-1]))
    grid = np.arange(geometry.shape[-1])
    for side in range(2):
        sigma = 1.0 if side == 0 else -1.0
        for k in range(2):
            y = np.array(geometry[side, k, G_RAIL_Y], dtype=float)
            exists = np.flatnonzero(geometry[side, k, G_HEIGHT] > EXISTS_THRESHOLD)
            if 0 < len(exists) < len(y):  # absent points: the nearest existing position
                right = np.clip(np.searchsorted(exists, grid), 0, len(exists) - 1)
                left = np.clip(right - 1, 0, len(exists) - 1)
                pick = np.where(np.abs(exists[left] - grid) < np.abs(exists[right] - grid), exists[left],
                                exists[right])
                y = y[pick]
            y = np.clip(y, profile.y_min, profile.y_max)
            out[side, k, 0] = sigma * (y - head_height * cant)
            out[side, k, 1] = head_height + np.asarray(profile.height(y), dtype=float)
    if smoothing > 0.0:
        out = gaussian_filter1d(out, smoothing / ddy, axis=-1, mode="nearest")
    return np.ascontiguousarray(out)


@njit(cache=True)
def head_levers(row, side, k, levers, fpar):
    """(e, h) [m] of point k of a wheel on rail `side` at the dy of its kernel output row."""
    dy = row[C_DY]
    e = _interp_uniform(levers[side, k, 0], fpar[F_DY0], fpar[F_DDY], dy)
    h = _interp_uniform(levers[side, k, 1], fpar[F_DY0], fpar[F_DDY], dy)
    return e, h


@njit(cache=True)
def wheel_lever(contacts, i, side, levers, fpar):
    """(e, h) [m] of wheel i on rail `side`: its points' levers weighted by their normal forces (point
    0's where neither carries load) -- the one point of the head the wheel's force acts at."""
    weight = 0.0
    e_sum = 0.0
    h_sum = 0.0
    for k in range(2):
        normal = contacts[i, side, k, C_N]
        if normal > 0.0:
            e, h = head_levers(contacts[i, side, k], side, k, levers, fpar)
            weight += normal
            e_sum += normal * e
            h_sum += normal * h
    if weight > 0.0:
        return e_sum / weight, h_sum / weight
    return head_levers(contacts[i, side, 0], side, 0, levers, fpar)


@njit(cache=True)
def head_rail_forces(contacts, levers, fpar, forces):
    """forces (n_ws, 2, 3) = (F_y, F_z, T) ON THE RAIL of the latest evaluation: minus the contact forces
    on the wheel and minus their torque about the shear centre, both points summed."""
    for i in range(contacts.shape[0]):
        for side in range(2):
            fy = -(contacts[i, side, 0, C_TY] + contacts[i, side, 1, C_TY])
            fz = -(contacts[i, side, 0, C_TZ] + contacts[i, side, 1, C_TZ])
            e, h = wheel_lever(contacts, i, side, levers, fpar)
            forces[i, side, 0] = fy
            forces[i, side, 1] = fz
            forces[i, side, 2] = h * fy - e * fz


@njit(cache=True)
def _set_head_motion(free, compliance, force, out_contact, levers, fpar, rail_motion):
    """rail_motion[i, side, k] = (0, u_y + h phi, u_z - e phi, 0, v_y + h w, v_z - e w) from the
    shear-centre response u = u_free + G F (``track_models.head_kernels`` layout), w = dphi/dt, (e, h)
    the wheel's lever (`wheel_lever`) at its previous evaluation."""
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
            e, h = wheel_lever(out_contact, i, side, levers, fpar)
            for k in range(2):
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
def _head_force_update(out_contact, geo, fpar, compliance, force, lag, levers, head_height, work,
                       creep_active, relax):
    """The residual of every wheel and one quasi-Newton update of its (F_y, F_z, T) (module docstring);
    work (6, 3, 3) workspace; creep_active: whether FASTSIM runs in this solve (else the creep forces
    are held, do not depend on the rail's velocity, and the creep term is left out of the Jacobian: with
    it the held-creep solve converged linearly at ~0.9 per iteration on the head's compliance, measured
    at the field site, 2026-12-18); relax (n_ws, 2, 5) the per-wheel relaxation state (previous
    update d (3), omega, has-previous flag), zeroed with omega = 1 at the start of a solve.  Returns the
    largest |R| [N] (torque residual / H) before the update."""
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
            e, h = wheel_lever(out_contact, i, side, levers, fpar)
            for k in range(2):
                row = out_contact[i, side, k]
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
                weight = weight if creep_active else 0.0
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
            worst = max(worst, abs(res0), abs(res1), abs(res2) / head_height)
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
            # Aitken's dynamic relaxation of the update (Irons & Tuck 1969; Kuettler & Wall, Comput.
            # Mech. 43 (2008) 61-72, Eqs. 42-44): omega_k = -omega_{k-1} d_{k-1}.(d_k - d_{k-1}) /
            # |d_k - d_{k-1}|^2, the secant estimate of the step the update's error calls for
            st = relax[i, side]
            if st[4] > 0.0:
                num = 0.0
                den = 0.0
                for a in range(3):
                    diff = vec[0, a] - st[a]
                    num += st[a] * diff
                    den += diff * diff
                if den > 0.0:
                    st[3] = min(max(-st[3] * num / den, RELAX_MIN), RELAX_MAX)
            for a in range(3):
                st[a] = vec[0, a]
                force[i, side, a] -= st[3] * vec[0, a]
            st[4] = 1.0
    return worst


@njit(cache=True)
def head_contact_kernel(q, qd, qref, ws_index, ws_kind, axle_local, wheel_radius, geo, track, rail_z,
                        rail_motion, s_guess, creep_hold, lag, fpar, ipar, work, fout, axes, arm, scratch,
                        out_gen, out_contact, out_ws, free, compliance, force, spar, sout, wheel_elastic,
                        out_rim, levers, head_height, head_work, relax):
    """``contact.kernels.flexible_contact_kernel`` on a rail loaded at the head: force (n_ws, 2, 3)
    (F_y, F_z, T) on the rail in/out, free / compliance in ``track_models.head_kernels``' layout, levers
    from `lever_tables`, head_height H [m], head_work (6, 3, 3) and relax (n_ws, 2, 5) workspaces.
    Returns the number of points in contact; sout as the axis kernel."""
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
    for i in range(relax.shape[0]):
        for side in range(2):
            for a in range(5):
                relax[i, side, a] = 0.0
            relax[i, side, 3] = 1.0
    for _ in range(max_iterations):
        _set_head_motion(free, compliance, force, out_contact, levers, fpar, rail_motion)
        active = contact_kernel(q, qd, qref, ws_index, ws_kind, axle_local, wheel_radius, geo, track,
                                rail_z, rail_motion, s_guess, creep_hold, lag, fpar, ipar, work, fout,
                                axes, arm, scratch, out_gen, out_contact, out_ws, wheel_elastic, out_rim)
        iterations += 1
        residual = _head_force_update(out_contact, geo, fpar, compliance, force, lag, levers, head_height,
                                      head_work, fastsim_due, relax)
        if residual < tolerance:
            converged = True
            break
    ipar[I_CREEP_MODE] = creep_mode
    ipar[I_UPDATE_CREEP] = update_creep
    sout[O_ITERATIONS] = iterations
    sout[O_RESIDUAL] = residual
    sout[O_CONVERGED] = 1.0 if converged else 0.0
    return active
