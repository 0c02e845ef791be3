"""Compiled step kernels of the window rail with the loaded head (``track_models.head_window``): the packed
prediction and commit of ``track_models.modal_kernels`` with the rail's twist as a second set of load
points in each rail's vertical-torsional block.

Layout (per side, n wheels on the rail): the lateral unit k = 2 side has the n lateral points (Hermite
u_y, as the axis window); the vertical-torsional unit k = 2 side + 1 has 2 n points, the n vertical
points (Hermite u_z) followed by the n twist points (quadratic Lagrange phi, ``track_models.rail_mesh``,
on the twist rows of ``ModalRail(torsion_field=True)``, the 4th weight 0).  The twist weights carry
``sign``, so that the twist the kernels report and load is the head convention's phi (phi > 0 moves the
head towards +y, ``track_models.rail_head``), not the curved beam's own (``track_models.head_window``
says which sign).  ``free`` (2, 4, 2 n) and ``compliance`` (2, 4, 2 n, 2 n) keep the axis window's rows
(u_y, u_z, v_y, v_z): the lateral rows use their first n entries, the vertical rows all 2 n (u_z then
phi, v_z then phi').  The residual flexibility of the twist points is the twist residual block of the
element (stored after the vertical blocks, element index + n_elements); the u_z-phi cross residual is
not kept (zero on tangent track, where the blocks' static parts decouple).
"""

from __future__ import annotations

import numba
import numpy as np

from track_models.modal_kernels import (
    _advance_unit,
    _predict_unit,
    add_residual,
    committed_bookkeeping,
    hermite_locate,
    quadratic_forms,
    window_coordinates,
)

__all__ = ["twist_locate", "predict_packed_head", "commit_packed_head", "commit_predict_packed_head"]


@numba.njit(cache=True)
def twist_locate(x, h, n_elements, sign, element, weights):  # pragma: no cover - compiled
    """Element index and quadratic Lagrange weights (phi_i, phi_mid, phi_j, 0) times sign at x."""
    for i in range(x.shape[0]):
        e = min(int(x[i] / h), n_elements - 1)
        xi = x[i] / h - e
        element[i] = e
        weights[i, 0] = sign * (1.0 - xi) * (1.0 - 2.0 * xi)
        weights[i, 1] = sign * 4.0 * xi * (1.0 - xi)
        weights[i, 2] = sign * xi * (2.0 * xi - 1.0)
        weights[i, 3] = 0.0


@numba.njit(cache=True)
def predict_packed_head(d_u, d_v, q_re, q_im, v_re, v_im, element_rows, twist_rows, residual, a, b, z, g, r,
                        previous, has_previous, x, h, n_elements, dt, sign, element, weights, rows,
                        element2, weights2, rows2, z_re, z_im, free, compliance):  # pragma: no cover
    """The step prediction of both rails (module docstring): per side the lateral unit with n points and
    the vertical-torsional unit with 2 n points (u_z, phi) into free / compliance.

    element (2, n), weights (2, n, 4), rows (2, n, 4): the lateral points; element2 (2, 2 n),
    weights2 (2, 2 n, 4), rows2 (2, 2 n, 4): the vertical-torsional points (workspaces, filled here);
    twist_rows (2, n_el, 4): the twist table rows per side; residual (4, 2 n_el, 4, 4); previous (4, 2 n).
    """
    n = x.shape[1]
    for side in range(2):
        hermite_locate(x[side], h, n_elements, element[side], weights[side])
        twist_locate(x[side], h, n_elements, sign, element2[side, n:], weights2[side, n:])
        k = 2 * side
        rw = rows[side]
        for i in range(n):
            for c in range(4):
                rw[i, c] = element_rows[k, element[side, i], c]
        _predict_unit(d_u[k], d_v[k], q_re[k], q_im[k], v_re[k], v_im[k], rw, weights[side], z[k], g[k],
                      a[k], b[k], r[k], z_re, z_im, free[side, 0, :n], free[side, 2, :n],
                      compliance[side, 0, :n, :n], compliance[side, 2, :n, :n])
        add_residual(residual[k], element[side], weights[side], previous[k, :n], has_previous[k] != 0, dt,
                     free[side, 2, :n], compliance[side, 0, :n, :n], compliance[side, 2, :n, :n])
        k = 2 * side + 1
        r2 = rows2[side]
        for i in range(n):
            e = element[side, i]
            element2[side, i] = e
            for c in range(4):
                weights2[side, i, c] = weights[side, i, c]
                r2[i, c] = element_rows[k, e, c]
                r2[n + i, c] = twist_rows[side, e, c]
            element2[side, n + i] = e + n_elements  # the twist residual blocks follow the vertical ones
        _predict_unit(d_u[k], d_v[k], q_re[k], q_im[k], v_re[k], v_im[k], r2, weights2[side], z[k], g[k],
                      a[k], b[k], r[k], z_re, z_im, free[side, 1], free[side, 3], compliance[side, 1],
                      compliance[side, 3])
        add_residual(residual[k], element2[side], weights2[side], previous[k], has_previous[k] != 0, dt,
                     free[side, 3], compliance[side, 1], compliance[side, 3])


@numba.njit(cache=True)
def commit_packed_head(table_f, r, residual, a, b, z, g, previous, element, weights, rows, element2,
                       weights2, rows2, forces, free, compliance, displacement, velocity, loads, g_new,
                       g_new_f):  # pragma: no cover - compiled
    """The commit of both rails with the step's `predict_packed_head` arrays: forces (n, 2 sides, 3)
    (F_y, F_z [N], T [N m] in the head convention) on the rail; displacement, velocity (n, 2, 3) out
    (u_y, u_z [m], phi [rad] and rates); previous[k] out (the static-correction response r F).  loads
    (2 n,) workspace.  Returns False (nothing done) if a force is not finite."""
    n = forces.shape[0]
    for i in range(n):
        for side in range(2):
            for d in range(3):
                if not np.isfinite(forces[i, side, d]):
                    return False
    for side in range(2):
        for unit in range(2):
            k = 2 * side + unit
            m_points = n * (1 + unit)
            if unit == 0:
                for i in range(n):
                    loads[i] = forces[i, side, 0]
                _advance_unit(table_f[k], r[k], rows[side], weights[side], loads[:n], z[k], g[k], a[k], b[k],
                              g_new, g_new_f)
            else:
                for i in range(n):
                    loads[i] = forces[i, side, 1]
                    loads[n + i] = forces[i, side, 2]
                _advance_unit(table_f[k], r[k], rows2[side], weights2[side], loads, z[k], g[k], a[k], b[k],
                              g_new, g_new_f)
            gu = compliance[side, unit]
            gv = compliance[side, 2 + unit]
            uf = free[side, unit]
            vf = free[side, 2 + unit]
            for i in range(m_points):
                su = uf[i]
                sv = vf[i]
                for m in range(m_points):
                    su += gu[i, m] * loads[m]
                    sv += gv[i, m] * loads[m]
                column = unit if i < n else 2
                displacement[i % n, side, column] = su
                velocity[i % n, side, column] = sv
            if unit == 0:
                quadratic_forms(residual[k], element[side], weights[side], previous[k, :n])
            else:
                quadratic_forms(residual[k], element2[side], weights2[side], previous[k])
            for i in range(m_points):
                previous[k, i] *= loads[i]
    return True


@numba.njit(cache=True)
def commit_predict_packed_head(table_f, d_u, d_v, q_re, q_im, v_re, v_im, element_rows, twist_rows, residual,
                               a, b, z, g, r, previous, has_previous, element, weights, rows, element2,
                               weights2, rows2, forces, free, compliance, displacement, velocity, loads,
                               g_new, g_new_f, z_re, z_im, last_forces, committed_positions, positions,
                               next_positions, origin, length, x, h, n_elements, dt,
                               sign):  # pragma: no cover - compiled
    """`commit_packed_head`, the bookkeeping of ``HeadRailWindow.commit`` and `predict_packed_head` of
    the next step at next_positions in one call (``modal_kernels.commit_predict_packed``'s contract):
    returns 0, 1 (a force not finite: nothing done) or 2 (a next position not finite: committed only)."""
    if not commit_packed_head(table_f, r, residual, a, b, z, g, previous, element, weights, rows, element2,
                              weights2, rows2, forces, free, compliance, displacement, velocity, loads, g_new,
                              g_new_f):
        return 1
    committed_bookkeeping(has_previous, committed_positions, positions, last_forces, forces)
    if not window_coordinates(next_positions, origin, length, x):
        return 2
    predict_packed_head(d_u, d_v, q_re, q_im, v_re, v_im, element_rows, twist_rows, residual, a, b, z, g, r,
                        previous, has_previous, x, h, n_elements, dt, sign, element, weights, rows, element2,
                        weights2, rows2, z_re, z_im, free, compliance)
    positions[:, :] = next_positions
    return 0
