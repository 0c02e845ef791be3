"""Compiled per-step kernels of the modal rail (`track_models.modal.ModalRail`): Hermite location,
the point tables, the trapezoidal step, the step prediction (from the point tables or from the
precomputed nodal step compliances) and the point residual flexibility.

The formulas are those of the `track_models.modal` docstring (trapezoidal rule on the diagonalised
first-order modal equations, z_new = a z + b (g_old + g_new); conjugate pairs carried by one member,
real response = real part with the pair weight already in the tables).  Plain arrays in, results
written into the arrays given; no state of their own.
"""

from __future__ import annotations

import numba
import numpy as np

#: fastmath for the dot products over the modal coordinates: lets LLVM vectorise the reductions (reassociated
#: sums; 1.7x faster predict_nodal on an AMD EPYC, results equal to ~1e-15 relative). No NaN/inf
#: assumptions (no "nnan"/"ninf" flags): a NaN still propagates.
_FAST = {"reassoc", "contract", "nsz", "arcp"}

__all__ = ["hermite_locate", "quadratic_forms", "weighted_rows", "advance", "advance_state",
           "predict_point_tables", "predict_nodal", "add_residual", "predict_nodal_residual",
           "commit_predicted", "window_coordinates", "predict_packed",
           "commit_packed", "commit_predict_packed", "committed_bookkeeping"]


@numba.njit(cache=True)
def hermite_locate(x, h, n_elements, element, weights):  # pragma: no cover - compiled
    """Element index and Hermite cubic weights (w_i, w_i', w_j, w_j') at positions x."""
    for i in range(x.shape[0]):
        e = min(int(x[i] / h), n_elements - 1)
        xi = x[i] / h - e
        xi2 = xi * xi
        xi3 = xi2 * xi
        element[i] = e
        weights[i, 0] = 1.0 - 3.0 * xi2 + 2.0 * xi3
        weights[i, 1] = h * (xi - 2.0 * xi2 + xi3)
        weights[i, 2] = 3.0 * xi2 - 2.0 * xi3
        weights[i, 3] = h * (xi3 - xi2)


@numba.njit(cache=True)
def _gather_rows(element_rows, element):  # pragma: no cover - compiled
    """The table rows (n, 4) of the elements holding the load points."""
    rows = np.empty((element.shape[0], element_rows.shape[1]), dtype=np.int64)
    for i in range(element.shape[0]):
        for k in range(element_rows.shape[1]):
            rows[i, k] = element_rows[element[i], k]
    return rows


@numba.njit(cache=True, fastmath=_FAST)
def _point_quadratic(blocks, element, weights, i):  # pragma: no cover - compiled
    """weights[i] . blocks[element[i]] . weights[i]: the residual flexibility at load point i [m/N]."""
    b = blocks[element[i]]
    total = 0.0
    for k in range(4):
        for m in range(4):
            total += weights[i, k] * b[k, m] * weights[i, m]
    return total


@numba.njit(cache=True, fastmath=_FAST)
def quadratic_forms(blocks, element, weights, out):  # pragma: no cover - compiled
    """out[p] = weights[p] . blocks[element[p]] . weights[p] (point residual flexibility)."""
    for i in range(element.shape[0]):
        out[i] = _point_quadratic(blocks, element, weights, i)


@numba.njit(cache=True)
def weighted_rows(table, rows, weights, out):  # pragma: no cover - compiled
    """out[p] = sum_k weights[p, k] table[rows[p, k]] (Hermite interpolation of the tables)."""
    n_points, width = out.shape
    for i in range(n_points):
        for j in range(width):
            out[i, j] = 0.0
        for k in range(rows.shape[1]):
            w = weights[i, k]
            row = rows[i, k]
            for j in range(width):
                out[i, j] += w * table[row, j]


@numba.njit(cache=True)
def advance(table, rows, weights, loads, z, g, a, b, out_u, out_v):  # pragma: no cover - compiled
    """One trapezoidal step of a block in place: g_new = input of the loads, z = a z + b (g + g_new),
    then the modal displacement and velocity at the load points (real parts, conjugate pairs weighted)."""
    r = z.shape[0]
    n_points = rows.shape[0]
    advance_state(table, r, rows, weights, loads, z, g, a, b)
    for i in range(n_points):
        su = 0.0
        sv = 0.0
        for k in range(rows.shape[1]):
            w = weights[i, k]
            row = rows[i, k]
            for j in range(r):
                zr = z[j].real
                zi = z[j].imag
                q = table[row, r + j]
                v = table[row, 2 * r + j]
                su += w * (q.real * zr - q.imag * zi)
                sv += w * (v.real * zr - v.imag * zi)
        out_u[i] = su
        out_v[i] = sv


@numba.njit(cache=True)
def predict_point_tables(table, rows, weights, z, g, a, b, u_free, v_free, g_u,
                         g_v):  # pragma: no cover - compiled
    """Free response (force-free step) and end-of-step compliances of one block at the load points."""
    r = z.shape[0]
    n_points = rows.shape[0]
    point = np.zeros((n_points, 3 * r), dtype=np.complex128)
    for i in range(n_points):
        for k in range(rows.shape[1]):
            w = weights[i, k]
            row = rows[i, k]
            for j in range(3 * r):
                point[i, j] += w * table[row, j]
    for i in range(n_points):
        su = 0.0
        sv = 0.0
        for j in range(r):
            z_free = a[j] * z[j] + b[j] * g[j]
            su += (point[i, r + j] * z_free).real
            sv += (point[i, 2 * r + j] * z_free).real
        u_free[i] = su
        v_free[i] = sv
        for m in range(n_points):
            cu = 0.0
            cv = 0.0
            for j in range(r):
                drive = b[j] * point[m, j]
                cu += (point[i, r + j] * drive).real
                cv += (point[i, 2 * r + j] * drive).real
            g_u[i, m] = cu
            g_v[i, m] = cv


@numba.njit(cache=True, fastmath=_FAST)
def advance_state(table, r, rows, weights, loads, z, g, a, b):  # pragma: no cover - compiled
    """The state part of `advance`: g_new = input of the loads, z = a z + b (g + g_new), g = g_new."""
    g_new = np.zeros(r, dtype=np.complex128)
    for i in range(rows.shape[0]):
        for k in range(rows.shape[1]):
            w = weights[i, k] * loads[i]
            row = rows[i, k]
            for j in range(r):
                g_new[j] += w * table[row, j]
    for j in range(r):
        z[j] = a[j] * z[j] + b[j] * (g[j] + g_new[j])
        g[j] = g_new[j]


@numba.njit(cache=True)
def predict_nodal(d_u, d_v, q_re, q_im, v_re, v_im, rows, weights, z, g, a, b, u_free, v_free, g_u,
                  g_v):  # pragma: no cover - compiled
    """`predict_point_tables` through the precomputed nodal step compliances (ModalRail.prepare_time_loop):
    `_predict_unit` with all of the block's r = len(z) modal coordinates."""
    r = z.shape[0]
    _predict_unit(d_u, d_v, q_re, q_im, v_re, v_im, rows, weights, z, g, a, b, r, np.empty(r), np.empty(r),
                  u_free, v_free, g_u, g_v)


@numba.njit(cache=True, fastmath=_FAST)
def add_residual(blocks, element, weights, previous, has_previous, dt, v_free, g_u, g_v):  # pragma: no cover
    """The point residual flexibility r of the loads on the compliance diagonal (u: r, v: r / dt) and
    the backward-difference velocity of the previous step's residual response (`predict`)."""
    for i in range(element.shape[0]):
        r = _point_quadratic(blocks, element, weights, i)
        g_u[i, i] += r
        if has_previous:
            g_v[i, i] += r / dt
            v_free[i] -= previous[i] / dt


@numba.njit(cache=True)
def predict_nodal_residual(d_u, d_v, q_re, q_im, v_re, v_im, element_rows, element, weights, z, g, a, b,
                           residual, previous, has_previous, dt, u_free, v_free, g_u,
                           g_v):  # pragma: no cover - compiled
    """`predict_nodal` and `add_residual` in one call, the table rows gathered here (the time loop's
    prediction of one block: ``ModalRail.predict_into``)."""
    rows = _gather_rows(element_rows, element)
    predict_nodal(d_u, d_v, q_re, q_im, v_re, v_im, rows, weights, z, g, a, b, u_free, v_free, g_u, g_v)
    add_residual(residual, element, weights, previous, has_previous, dt, v_free, g_u, g_v)


@numba.njit(cache=True, fastmath=_FAST)
def commit_predicted(table, r, element_rows, element, weights, forces, column, z, g, a, b, u_free, v_free,
                     g_u, g_v, residual, residual_out, displacement, velocity):  # pragma: no cover - compiled
    """Advance one block over the predicted step with the forces[:, column] at the load points
    (`advance_state`), write the end-of-step response u = u_free + G_u F, v = v_free + G_v F into
    displacement[:, column], velocity[:, column], and the static-correction response r F of the step into
    residual_out (``ModalRail.step_into`` with a prediction)."""
    n_points = element.shape[0]
    rows = _gather_rows(element_rows, element)
    loads = np.empty(n_points)
    for i in range(n_points):
        loads[i] = forces[i, column]
    advance_state(table, r, rows, weights, loads, z, g, a, b)
    for i in range(n_points):
        su = u_free[i]
        sv = v_free[i]
        for m in range(n_points):
            su += g_u[i, m] * loads[m]
            sv += g_v[i, m] * loads[m]
        displacement[i, column] = su
        velocity[i, column] = sv
    quadratic_forms(residual, element, weights, residual_out)
    for i in range(n_points):
        residual_out[i] *= loads[i]


@numba.njit(cache=True)
def window_coordinates(positions, origin, length, x):  # pragma: no cover - compiled
    """Ring coordinates x = (s - origin) mod length of the wheels' centre-line arc lengths (n, 2) [m];
    returns False if a position is not finite (``track_models.rail_window``)."""
    for i in range(positions.shape[0]):
        for side in range(2):
            s = positions[i, side]
            if not np.isfinite(s):
                return False
            u = (s - origin) % length
            x[side, i] = u if u < length else 0.0
    return True


# ---- packed window kernels (issue 10): the four units' arrays stacked, one dispatch per step -----------
# Numba's dispatcher costs ~0.12 us per plain array argument and ~0.75 us per tuple of four (measured
# 2026-12-18, AMD EPYC): the window's former per-unit kernels, with tuples of the units' arrays, cost ~8 us
# of dispatch each (removed).  The packed kernels take the units' arrays stacked along a first axis
# k = 2 side + d (zero-padded to the largest number of modal coordinates; loops run to r[k]), workspaces
# from the caller (no allocation), and `commit_predict_packed` runs a step's commit and the next step's
# prediction in one call.  `_predict_unit` is also `predict_nodal`'s body (the generic path); `_advance_unit`
# does `advance_state`'s sums in the same order on the input table's float view.


@numba.njit(cache=True, fastmath=_FAST)
def _predict_unit(d_u, d_v, q_re, q_im, v_re, v_im, rows, weights, z, g, a, b, r, z_re, z_im, u_free,
                  v_free, g_u,
                  g_v):  # pragma: no cover - compiled
    """`predict_nodal` of one unit with its first r modal coordinates, workspaces z_re, z_im."""
    n_points, n_w = rows.shape
    for j in range(r):
        zf = a[j] * z[j] + b[j] * g[j]
        z_re[j] = zf.real
        z_im[j] = zf.imag
    for i in range(n_points):
        su = 0.0
        sv = 0.0
        for k in range(n_w):
            row = rows[i, k]
            tu = 0.0
            tv = 0.0
            for j in range(r):
                tu += q_re[row, j] * z_re[j] - q_im[row, j] * z_im[j]
                tv += v_re[row, j] * z_re[j] - v_im[row, j] * z_im[j]
            su += weights[i, k] * tu
            sv += weights[i, k] * tv
        u_free[i] = su
        v_free[i] = sv
        for m in range(n_points):
            cu = 0.0
            cv = 0.0
            for k in range(n_w):
                ra = rows[i, k]
                for l in range(n_w):
                    rb = rows[m, l]
                    w = weights[i, k] * weights[m, l]
                    cu += w * d_u[ra, rb]
                    cv += w * d_v[ra, rb]
            g_u[i, m] = cu
            g_v[i, m] = cv


@numba.njit(cache=True)
def predict_packed(d_u, d_v, q_re, q_im, v_re, v_im, element_rows, residual, a, b, z, g, r, previous,
                   has_previous,
                   x, h, n_elements, dt, element, weights, rows, z_re, z_im, free,
                   compliance):  # pragma: no cover - compiled
    """The window's step prediction of both rails, both blocks, on the packed arrays (block comment
    above; ``RailWindow.begin_step``): per side the Hermite location of
    the wheels (x (2, n) -> element, weights), the rows gathered into ``rows`` (2, n, 4), then per unit
    k = 2 side + d the nodal prediction and the residual flexibility into free / compliance."""
    for side in range(2):
        hermite_locate(x[side], h, n_elements, element[side], weights[side])
        for d in range(2):
            k = 2 * side + d
            rw = rows[side]
            for i in range(element.shape[1]):
                for c in range(element_rows.shape[2]):
                    rw[i, c] = element_rows[k, element[side, i], c]
            _predict_unit(d_u[k], d_v[k], q_re[k], q_im[k], v_re[k], v_im[k], rw, weights[side], z[k],
                          g[k], a[k],
                          b[k], r[k], z_re, z_im, free[side, d], free[side, 2 + d], compliance[side, d],
                          compliance[side, 2 + d])
            add_residual(residual[k], element[side], weights[side], previous[k], has_previous[k] != 0, dt,
                         free[side, 2 + d], compliance[side, d], compliance[side, 2 + d])


@numba.njit(cache=True, fastmath=_FAST)
def _advance_unit(table_f, r, rows, weights, loads, z, g, a, b, g_new,
                  g_new_f):  # pragma: no cover - compiled
    """`advance_state` of one unit: the input table as interleaved floats (re, im) so that the load
    gather is a real axpy over 2 r floats (g_new_f is g_new's float view)."""
    for j in range(2 * r):
        g_new_f[j] = 0.0
    for i in range(rows.shape[0]):
        for k in range(rows.shape[1]):
            w = weights[i, k] * loads[i]
            row = rows[i, k]
            for j in range(2 * r):
                g_new_f[j] += w * table_f[row, j]
    for j in range(r):
        z[j] = a[j] * z[j] + b[j] * (g[j] + g_new[j])
        g[j] = g_new[j]


@numba.njit(cache=True)
def commit_packed(table_f, r, residual, a, b, z, g, previous, element, weights, rows, forces, free,
                  compliance,
                  displacement, velocity, loads, g_new, g_new_f):  # pragma: no cover - compiled
    """The window's commit of both rails, both blocks, on the packed arrays (``RailWindow.commit``), with
    the element, weights and gathered rows of the step's
    `predict_packed`: forces (n, 2 sides, 2) (F_y, F_z) on the rail; displacement, velocity (n, 2, 2)
    out; previous[k] out (the step's static-correction response r F).  Returns False (nothing done) if
    a force is not finite."""
    n = forces.shape[0]
    for i in range(n):
        for side in range(2):
            for d in range(2):
                if not np.isfinite(forces[i, side, d]):
                    return False
    for side in range(2):
        for d in range(2):
            k = 2 * side + d
            for i in range(n):
                loads[i] = forces[i, side, d]
            _advance_unit(table_f[k], r[k], rows[side], weights[side], loads, z[k], g[k], a[k], b[k], g_new,
                          g_new_f)
            gu = compliance[side, d]
            gv = compliance[side, 2 + d]
            uf = free[side, d]
            vf = free[side, 2 + d]
            for i in range(n):
                su = uf[i]
                sv = vf[i]
                for m in range(n):
                    su += gu[i, m] * loads[m]
                    sv += gv[i, m] * loads[m]
                displacement[i, side, d] = su
                velocity[i, side, d] = sv
            quadratic_forms(residual[k], element[side], weights[side], previous[k])
            for i in range(n):
                previous[k, i] *= loads[i]
    return True


@numba.njit(cache=True)
def commit_predict_packed(table_f, d_u, d_v, q_re, q_im, v_re, v_im, element_rows, residual, a, b, z, g, r,
                          previous, has_previous, element, weights, rows, forces, free, compliance,
                          displacement, velocity, loads, g_new, g_new_f, z_re, z_im, last_forces,
                          committed_positions, positions, next_positions, origin, length, x, h,
                          n_elements, dt):  # pragma: no cover - compiled
    """One step boundary of the window in one call: `commit_packed` of the open step with ``forces``,
    the bookkeeping of ``RailWindow.commit`` (last_forces = forces, committed_positions = positions),
    then `window_coordinates` and `predict_packed` of the next step at ``next_positions`` (n, 2), which
    become ``positions``.  Returns 0, or 1 (a force not finite: nothing done), 2 (a next position not
    finite: committed, not predicted)."""
    if not commit_packed(table_f, r, residual, a, b, z, g, previous, element, weights, rows, forces, free,
                         compliance, displacement, velocity, loads, g_new, g_new_f):
        return 1
    committed_bookkeeping(has_previous, committed_positions, positions, last_forces, forces)
    if not window_coordinates(next_positions, origin, length, x):
        return 2
    predict_packed(d_u, d_v, q_re, q_im, v_re, v_im, element_rows, residual, a, b, z, g, r, previous,
                   has_previous,
                   x, h, n_elements, dt, element, weights, rows, z_re, z_im, free, compliance)
    positions[:, :] = next_positions
    return 0


@numba.njit(cache=True)
def committed_bookkeeping(has_previous, committed_positions, positions, last_forces,
                          forces):  # pragma: no cover - compiled
    """``RailWindow.commit``'s bookkeeping after a packed commit: every unit has a previous step, the
    committed positions are the open step's, last_forces = forces (any number of force components)."""
    for k in range(has_previous.shape[0]):
        has_previous[k] = 1
    for i in range(forces.shape[0]):
        for side in range(2):
            committed_positions[i, side] = positions[i, side]
            for d in range(forces.shape[2]):
                last_forces[i, side, d] = forces[i, side, d]
