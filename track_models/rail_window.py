"""The flexible rails as a window of whole sleeper bays that moves with the car (`RailWindow`).

Why: the full-length rails of ``track_models.flexible_rail`` carry the modes of the wheels' whole path,
so a step costs O(modes x contacts) with the modes growing with the alignment, and the model's memory
and build time grow with its square (~0.1 GB and ~6 s per 60 m rail).  The discretely supported rail
is periodic with the sleeper bay d_f, so a window of N whole bays has the same matrices wherever it
sits on the sleeper grid.  Cost and memory then depend on the car and the margin, not the alignment.

Scheme chosen: the window closed on itself (a RING of N bays, `RingTrack`).  The window's last node is
its first node, and a fastener sits there as at every other bay boundary, so the ring is exactly
invariant under a shift by one bay: the wheels simply run round it, at ring coordinate
x = (s - origin) mod N d_f, and the window "follows" the car with no shift, no re-meshing and no
projection of the state.  Inside a step everything is the full-length rail's model unchanged: the
same ``ModalRail`` (modes to f_max, static correction of the truncated modes, full modal damping,
trapezoidal rule) built from the ring's matrices, the same ``FlexibleRail`` step interface
(``begin_step`` / ``free`` / ``compliance`` / ``commit``), so the contact-rail solve stays implicit
inside every residual (DESIGN Sec. 7).  What changes is the far field: the rail ahead of the car is
the rail behind it, N d_f further on, instead of a hinged end.  Two alternatives were tried or
weighed: (1) a hinged window whose modal state is projected on its own modes at each one-bay shift
(q = Phi^T M T u) -- it works (wheel loads within 0.3 % RMS of the dynamic part on the 80 m case) but
every shift leaves a ~10-20 nm jump of the rail under the wheels (what the modes up to f_max cannot
carry of the shifted field), a 23 Hz impulse train that raised the short-wavelength wear bands
(31.5-63 mm) by up to 17 dB; (2) a nodal FE window with a factorised banded effective matrix and a
one-bay dof shift (not built) -- an exact shift, but it would step every element mode up to the mesh
limit with the trapezoidal rule (no numerical damping of the stiff modes) and would not be the modal
model the results so far come from.  The ring has neither problem.

Window length (the criterion)
-----------------------------
N = ceil((wheel_span + 2 margin) / d_f) bays: a wave leaving the leading wheel forwards meets the
rear wheel after L - span >= 2 margin, the path of a reflection from an end `margin` away.  The
criterion for `margin`: the point receptance at a wheel on the ring of a single wheel (N = 2 m bays)
against the same point of a long hinged rail (120 bays), 20 Hz to 2.5 kHz, CHN60 on 40 / 15 MN/m and
50 kN s/m fasteners, R = 300 m, wheel over a fastener and at mid-span: the one-third-octave band
levels of |H| must agree within 0.1 dB (the resolution of the corrugation spectra,
``cosim.post.spectra``) and the static compliance within 1e-6 (``tests/unit/test_track_rail_window.py``
checks the default 10 m, 17 bays per side; measured 0.065 dB vertical, 0.009 dB lateral, static 2e-11,
while a ring of 8 bays misses the band criterion by 1.3-5 dB).  Excluded: +-10 % around the
pinned-pinned frequencies (vertical ~1.44 kHz, lateral ~0.58 kHz), where a rail on discrete
supports without material loss (loss factor 0 here) has an undamped standing wave with its nodes at
the fasteners whose peak height at mid-span is set by the rail's length -- in the window as in any
finite rail, the full-length one included (measured with hinged windows: band levels at mid-span
differ there by up to ~8 dB for every margin tried, 6-15 m).  The static decay length of a point load
is L0 = (4 EI / (k_z / d_f))^(1/4) = 0.8 m vertical, so exp(-10 m / L0) < 1e-5.

Eigen solution: the ring's two blocks (lateral | vertical-torsional) are solved densely
(``scipy.linalg.eigh``): the spectrum of a ring has degenerate pairs (waves running either way), which
the spectrum slicing of ``track_models.rail_modes`` does not separate, and the car's 36 m ring has
only ~960 / ~1900 dofs per block (a few seconds).  ``RingTrack`` refuses rings of more than
`MAX_RING_DOFS` dofs per block.

The run log's ``track/rail_origin`` and ``track/rail_length`` are the ring's origin on the sleeper
grid (x = (s - rail_origin) mod rail_length) and its length.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import quantities as q
from track_models.discrete import DiscreteTrack
from track_models.flexible_rail import FlexibleRail, FlexibleRailError, FlexibleRailParams
from track_models.modal import ModalRail
from track_models.modal_kernels import (
    commit_packed,
    commit_predict_packed,
    predict_packed,
    window_coordinates,
)
from track_models.rail_modes import mode_set_from_eigenpairs

logger = logging.getLogger(__name__)

__all__ = ["RailWindow", "RingTrack", "window_bays", "MAX_RING_DOFS"]

#: Largest block of a ring solved densely [dofs] (~60 m of CHN60 meshed for 2.5 kHz).
MAX_RING_DOFS = 4000
_BLOCK_FIELDS = {"lateral": ([0, 1], False), "vertical": ([2, 3, 4], True)}  # node dofs, mid-element phi


def window_bays(params: FlexibleRailParams, wheel_span: float) -> int:
    """Bays of the ring for wheelsets spanning `wheel_span` [m] (module docstring).

    params : FlexibleRailParams  The rails (sleeper_spacing, margin). wheel_span : float  Distance from
    the first to the last wheelset's contact [m], >= 0.
    """
    span = q.nonnegative("wheel_span", wheel_span, "m")
    return max(2, int(math.ceil((span + 2.0 * params.margin) / params.sleeper_spacing - 1e-9)))


@dataclass(frozen=True)
class RingTrack:
    """A `DiscreteTrack`'s rail closed on itself: its last node is its first, with a fastener there.

    track : DiscreteTrack  The rail of N bays (single layer); its hinged ends are replaced by the
    closure.  The ring's dofs are the track's without the last node's; `expand` maps ring vectors to
    the track's numbering (the last node carrying the first node's values), so a ``ModalRail`` on the
    track's mesh evaluates ring modes at 0 <= x <= N d_f.
    """

    track: DiscreteTrack

    def __post_init__(self) -> None:
        if not isinstance(self.track, DiscreteTrack):
            raise ValueError(f"track must be a DiscreteTrack, got {type(self.track).__name__}")
        if self.track.second_layer is not None:
            raise ValueError("RingTrack is implemented for the single-layer rail only")

    @cached_property
    def _numbering(self) -> tuple[np.ndarray, sp.csr_matrix]:
        mesh = self.track.mesh
        n = mesh.n_dofs
        last, first = mesh.node_dofs[-1], mesh.node_dofs[0]
        keep = np.setdiff1d(np.arange(n), last)
        ring_of = np.full(n, -1)
        ring_of[keep] = np.arange(len(keep))
        ring_of[last] = ring_of[first]
        expand = sp.csr_matrix((np.ones(n), (np.arange(n), ring_of)), shape=(n, len(keep)))
        return ring_of, expand

    @property
    def expand(self) -> sp.csr_matrix:
        """(n_track_dofs, n_ring_dofs) map from ring vectors to the track's numbering."""
        return self._numbering[1]

    @cached_property
    def matrices(self) -> dict[str, sp.csc_matrix]:
        """"K_rail", "K_support", "C", "M" of the ring (ring numbering), the closing fastener included."""
        track = self.track
        ring_of, t = self._numbering
        out = {name: (t.T @ mat @ t).tocsc() for name, mat in track.matrices.items()}
        node0 = ring_of[track.mesh.node_dofs[0]]
        extra_k, extra_c = np.zeros(t.shape[1]), np.zeros(t.shape[1])
        extra_k[node0[[0, 2, 4]]] = (track.ky, track.kz, track.roll_stiffness)
        extra_c[node0[[0, 2, 4]]] = (track.cy, track.cz, track.roll_damping)
        out["K_support"] = (out["K_support"] + sp.diags(extra_k)).tocsc()
        out["C"] = (out["C"] + sp.diags(extra_c)).tocsc()
        return out

    def block_dofs(self, direction: str) -> np.ndarray:
        """Ring dofs of the independent block of a direction ("lateral" | "vertical"), ascending."""
        q.choice("direction", direction, ("lateral", "vertical"))
        mesh = self.track.mesh
        columns, mid = _BLOCK_FIELDS[direction]
        dofs = mesh.node_dofs[:, columns].ravel()
        if mid:
            dofs = np.concatenate([dofs, mesh.mid_dofs])
        return np.unique(self._numbering[0][dofs])

    def _block(self, direction: str):
        dofs = self.block_dofs(direction)
        if len(dofs) > MAX_RING_DOFS:
            raise ValueError(f"a ring of {self.track.n_bays} bays has {len(dofs)} {direction} dofs, more "
                             f"than MAX_RING_DOFS = {MAX_RING_DOFS}; use a shorter margin or the full rail")
        m = self.matrices
        return dofs, {name: mat[dofs][:, dofs] for name, mat in m.items()}

    def receptance(self, freqs, x: float, direction: str = "vertical") -> np.ndarray:
        """FE point receptance of the ring [m/N] at x [m], as ``DiscreteTrack.receptance`` (viscous
        dampers, rail loss factor on K_rail), one sparse solve per frequency."""
        f = np.atleast_1d(q.array("freqs", freqs, "Hz", minimum=0.0))
        dofs, b = self._block(direction)
        local = {d: i for i, d in enumerate(dofs)}
        node_dofs, weights = self.track.mesh.interpolation([x], direction)
        ring_of = self._numbering[0]
        load = np.zeros(len(dofs), dtype=complex)
        for d, w in zip(node_dofs[0], weights[0], strict=True):
            load[local[ring_of[d]]] += w
        stiffness = b["K_rail"] * (1.0 + 1j * float(self.track.loss_factor)) + b["K_support"]
        out = np.empty(len(f), dtype=complex)
        for i, fi in enumerate(f):
            w = 2.0 * math.pi * fi
            u = spla.spsolve((stiffness + (1j * w) * b["C"] - (w * w) * b["M"]).tocsc(), load)
            out[i] = load @ u  # the load vector is also the read-out (virtual work)
        return out

    def modal_rail(self, f_max: float, damping: str = "full", torsion_field: bool = False) -> ModalRail:
        """The ring's ``ModalRail``: modes to f_max [Hz], static correction, modal damping (as
        ``ModalRail.from_track``: C_m = Phi^T C Phi plus the loss factor's modal term).  torsion_field:
        also tabulate the twist (``ModalRail(torsion_field=True)``, the loaded rail head of
        ``track_models.head_window``), with its residual flexibility blocks ("torsional")."""
        f_max = q.positive("f_max", f_max, "Hz")
        track = self.track
        if f_max > track.resolved_frequency * (1 + 1e-9):
            raise ValueError(f"f_max={f_max:g} Hz exceeds the {track.resolved_frequency:.0f} Hz the mesh "
                             f"resolves")
        lam_max = (2.0 * math.pi * f_max) ** 2
        t = self.expand
        values, vectors, statics = [], [], {}
        for direction in ("lateral", "vertical"):
            dofs, b = self._block(direction)
            stiffness = (b["K_rail"] + b["K_support"]).toarray()
            vals, vecs = scipy.linalg.eigh(stiffness, b["M"].toarray(), subset_by_value=(-np.inf, lam_max))
            ring = np.zeros((t.shape[1], len(vals)))
            ring[dofs] = vecs
            values.append(vals)
            vectors.append(t @ ring)
            statics[direction] = (dofs, stiffness)
        mode_set = mode_set_from_eigenpairs(np.concatenate(values), np.concatenate(vectors, axis=1),
                                            track.matrices["M"], track.mesh)
        phi_ring = mode_set.shapes[self._keep]
        m = self.matrices
        c_m = phi_ring.T @ (m["C"] @ phi_ring)
        if track.loss_factor > 0:
            c_m[np.diag_indices_from(c_m)] += (track.loss_factor * np.einsum("im,im->m", phi_ring,
                                                                              m["K_rail"] @ phi_ring)
                                               / mode_set.angular_frequencies)
        residual = self._residual_flexibility(mode_set, statics, torsion_field)
        rail = ModalRail(mode_set, c_m, residual, damping=damping, torsion_field=torsion_field)
        logger.info("RingTrack: %d bays, %d modes below %.0f Hz", track.n_bays, len(mode_set), f_max)
        return rail

    @cached_property
    def _keep(self) -> np.ndarray:
        """Track dofs that are ring dofs (all but the last node's), in ring order."""
        ring_of = self._numbering[0]
        keep = np.setdiff1d(np.arange(len(ring_of)), self.track.mesh.node_dofs[-1])
        return keep[np.argsort(ring_of[keep])]

    def _residual_flexibility(self, mode_set, statics, torsion_field: bool = False) -> dict[str, np.ndarray]:
        """Element blocks (n_el, 4, 4) of G_static - Phi Lambda^-1 Phi^T (``track_models.modal``), ring;
        with torsion_field also "torsional": the twist dofs (phi_i, phi_mid, phi_j) of the vertical-
        torsional block, padded with a zero 4th row and column (the pad of ``ModalRail``'s twist rows)."""
        mesh = self.track.mesh
        ring_of = self._numbering[0]
        lam = mode_set.angular_frequencies ** 2
        out = {}
        parts = [("lateral", [0, 1, 6, 7]), ("vertical", [2, 3, 8, 9])]
        if torsion_field:
            parts.append(("torsional", [4, 5, 10]))
        for direction, columns in parts:
            dofs, stiffness = statics["vertical" if direction == "torsional" else direction]
            elem = mesh.element_dofs[:, columns]  # track dofs (n_el, 4)
            field = np.unique(ring_of[elem])
            local = np.searchsorted(dofs, field)
            rhs = np.zeros((len(dofs), len(field)))
            rhs[local, np.arange(len(field))] = 1.0
            sol = scipy.linalg.cho_solve(scipy.linalg.cho_factor(stiffness), rhs)
            static = sol[local]  # (field, field)
            index = np.searchsorted(field, ring_of[elem])
            g_static = static[index[:, :, None], index[:, None, :]]
            phi_e = mode_set.shapes[elem]
            block = g_static - np.einsum("ekm,m,elm->ekl", phi_e, 1.0 / lam, phi_e)
            if len(columns) == 3:
                block = np.pad(block, ((0, 0), (0, 1), (0, 1)))
            out[direction] = np.ascontiguousarray(block)
        return out


class RailWindow(FlexibleRail):
    """Both rails as rings of whole bays under the car (module docstring).

    The ``FlexibleRail`` interface (``contact.model.StepCompliantRail``) unchanged; the rail coordinate
    of a contact is x = (s - origin) mod length.  ``origin`` is ``params.origin`` (the sleeper grid of
    the full-length rail of the same params); ``params.s_start`` / ``s_end`` are not a limit.

    Parameters
    ----------
    params : FlexibleRailParams  The rails (margin: the rail beyond the outermost wheels each way).
    wheel_span : float  Distance between the first and the last wheelset [m].
    n_wheelsets : int  Wheelsets on the rails [-].
    """

    def __init__(self, params: FlexibleRailParams, wheel_span: float, n_wheelsets: int = 4):
        if not isinstance(params, FlexibleRailParams):
            raise ValueError(f"params must be FlexibleRailParams, got {type(params).__name__}")
        self.wheel_span = float(wheel_span)
        super().__init__(params, n_wheelsets=n_wheelsets, n_bays=window_bays(params, wheel_span))
        self._plan = self._make_plan()
        self._x = np.zeros((2, self.n_wheelsets))
        self._fused_open = False
        self._synced = False   # the plan's views are what the blocks hold (checked by begin_step)
        self._adopted = False  # the rails' static-correction responses are the plan's rows
        logger.info("RailWindow: rings of %d bays (%.1f m) under %.2f m of wheelsets",
                    self.tracks[0].n_bays, self.length, self.wheel_span)

    def _make_plan(self) -> _FusedPlan:
        return _FusedPlan(self.modal, self.time_step, self.n_wheelsets)

    def _modal_rails(self, f_max: float) -> tuple[ModalRail, ModalRail]:
        first = RingTrack(self.tracks[0]).modal_rail(f_max)
        first.prepare_time_loop(self.time_step)  # short rails: precomputed nodal step compliances
        if self.tracks[1] == self.tracks[0]:  # tangent track: the same rail twice, own integrator state
            return first, first.twin()
        second = RingTrack(self.tracks[1]).modal_rail(f_max)
        second.prepare_time_loop(self.time_step)
        return first, second

    # -- the time loop's step: both rails, both blocks in one compiled call (bench/vehicle.py) -------------
    def begin_step(self, positions) -> None:
        """``FlexibleRail.begin_step`` (same numbers) through one `predict_packed` call."""
        s = np.asarray(positions, dtype=float).reshape(self.n_wheelsets, 2)
        if not window_coordinates(s, self.origin, self.length, self._x):
            raise FlexibleRailError(f"non-finite wheel contact position on the flexible rail: {positions}")
        plan = self._plan
        plan.sync_state()
        predict_packed(plan.d_u, plan.d_v, plan.q_re, plan.q_im, plan.v_re, plan.v_im, plan.element_rows,
                       plan.residual, plan.a, plan.b, plan.z, plan.g, plan.r, plan.previous,
                       plan.has_previous, self._x, plan.element_length, plan.n_elements, self.time_step,
                       plan.element, plan.weights, plan.rows, plan.z_re, plan.z_im, self.free,
                       self.compliance)
        self.positions[:] = s
        self._x_predicted = None
        self._fused_open = True
        self._synced = True

    def commit(self, forces) -> tuple[np.ndarray, np.ndarray]:
        """``FlexibleRail.commit`` (same numbers) through one `commit_packed` call after `begin_step`."""
        if not (self._fused_open and self._synced):
            self._synced = False
            self._fused_open = False
            return super().commit(forces)
        f = np.ascontiguousarray(forces, dtype=float).reshape(self.n_wheelsets, 2, 2)
        plan = self._plan
        if not commit_packed(plan.table_f, plan.r, plan.residual, plan.a, plan.b, plan.z, plan.g,
                             plan.previous, plan.element, plan.weights, plan.rows, f, self.free,
                             self.compliance, self.last_displacement, self.last_velocity, plan.loads,
                             plan.g_new, plan.g_new_f):
            raise FlexibleRailError(f"non-finite rail force at the contacts: {f.reshape(-1)}")
        return self._committed(f)

    def _committed(self, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """After a packed commit with ``forces``: the plan's static-correction rows adopted, the step
        closed, the forces and positions kept; returns copies of the end-of-step response."""
        self._plan.adopt_previous()
        self._fused_open = False
        self.last_forces[:] = forces
        self._committed_positions[:] = self.positions
        return self.last_displacement.copy(), self.last_velocity.copy()

    def commit_and_begin(self, forces: np.ndarray, next_positions: np.ndarray) -> None:
        """`commit` of the open step and `begin_step` of the next at ``next_positions`` (n_ws, 2) [m] in
        one compiled call (`commit_predict_packed`), for the time loop (``contact.model.ContactModel.
        commit_step``): forces (n_ws, 2, 2) float64 C-contiguous; nothing returned (the response is in
        ``last_displacement`` / ``last_velocity``).  Falls back to the two calls when no packed step is
        open."""
        if not (self._fused_open and self._synced):
            self.commit(forces)
            self.begin_step(next_positions)
            return
        plan = self._plan
        code = commit_predict_packed(
            plan.table_f, plan.d_u, plan.d_v, plan.q_re, plan.q_im, plan.v_re, plan.v_im, plan.element_rows,
            plan.residual, plan.a, plan.b, plan.z, plan.g, plan.r, plan.previous, plan.has_previous,
            plan.element, plan.weights, plan.rows, forces, self.free, self.compliance,
            self.last_displacement, self.last_velocity, plan.loads, plan.g_new, plan.g_new_f, plan.z_re,
            plan.z_im, self.last_forces, self._committed_positions, self.positions, next_positions,
            self.origin, self.length, self._x, plan.element_length, plan.n_elements, self.time_step)
        self._fused_outcome(code, forces, next_positions)

    def _fused_outcome(self, code: int, forces: np.ndarray, next_positions: np.ndarray) -> None:
        """After a fused step boundary (``commit_predict_packed``'s return code): the plan's static-
        correction rows adopted once; a non-finite force (1, nothing done) or next position (2, committed
        but not predicted) raised as a FlexibleRailError."""
        if code == 1:
            raise FlexibleRailError(f"non-finite rail force at the contacts: {forces.reshape(-1)}")
        if not self._adopted:
            self._plan.adopt_previous()
            self._adopted = True
        if code == 2:
            self._fused_open = False
            raise FlexibleRailError(f"non-finite wheel contact position on the flexible rail: "
                                    f"{next_positions.reshape(-1)}")

    def set_static(self, positions, forces) -> np.ndarray:
        """``FlexibleRail.set_static``; closes an open fused step."""
        self._fused_open = False
        self._synced = False
        self._adopted = False
        return super().set_static(positions, forces)

    def rail_coordinate(self, s) -> np.ndarray:
        """Ring coordinate x = (s - origin) mod length of centre-line arc lengths s [m]."""
        return np.mod(np.asarray(s, dtype=float) - self.origin, self.length)

    def _coordinates(self, positions: np.ndarray) -> np.ndarray:
        x = self.rail_coordinate(positions)
        if not np.all(np.isfinite(x)):
            raise FlexibleRailError(f"non-finite wheel contact position on the flexible rail: {positions}")
        return x


class _FusedPlan:
    """The four units (k = 2 side + d, d = 0 lateral, 1 vertical block) of the two rails packed for the
    compiled window kernels (``track_models.modal_kernels``, "packed window kernels"): each per-unit
    array stacked along a first axis k, zero-padded to the largest number of modal coordinates R
    (the kernels loop to r[k]).  The rails' ``prepare_time_loop`` arrays are rebound to views of the
    packed ones (no second copy); the modal states z, g of the blocks are views of the plan's (U, R)
    arrays (`sync_state` re-binds them after ``ModalRail.set_static`` / ``reset`` / a generic ``step``
    replaced them), and the static-correction response of the last step (``ModalRail.
    _residual_previous``) is a row of ``previous``."""

    _NAMES = ("lateral", "vertical")

    def __init__(self, modal: tuple[ModalRail, ModalRail], dt: float, n_wheelsets: int):
        self.modal = modal
        for rail in modal:
            if rail._fast is None or rail._fast["dt"] != dt or rail._residual is None:
                raise ValueError("RailWindow: the ring rails must be prepared for the time step with a "
                                 "static correction (ModalRail.prepare_time_loop)")
        units = [(rail, name) for rail in modal for name in self._NAMES]
        self.units = units
        self.blocks = [rail._blocks[name] for rail, name in units]
        n_units = len(units)
        r = np.array([block.n_coordinates for block in self.blocks], dtype=np.int64)
        width = int(r.max())
        fast = [rail._fast[name] for rail, name in units]
        rows_of = [arrays[0].shape[0] for arrays in fast]  # equal, but for the loaded head's twist rows
        n_rows = max(rows_of)
        self.r = r
        self.d_u = np.zeros((n_units, n_rows, n_rows))
        self.d_v = np.zeros((n_units, n_rows, n_rows))
        tables = [np.zeros((n_units, n_rows, width)) for _ in range(4)]  # q_re, q_im, v_re, v_im
        table_in = np.zeros((n_units, n_rows, width), dtype=complex)
        self.a = np.zeros((n_units, width), dtype=complex)
        self.b = np.zeros((n_units, width), dtype=complex)
        for k, (block, arrays) in enumerate(zip(self.blocks, fast, strict=True)):
            rk, nk = int(r[k]), rows_of[k]
            self.d_u[k, :nk, :nk] = arrays[0]
            self.d_v[k, :nk, :nk] = arrays[1]
            for table, source in zip(tables, arrays[2:], strict=True):
                table[k, :nk, :rk] = source
            table_in[k, :nk, :rk] = block.table[:, :rk]
            a, b = block.coefficients(dt)
            self.a[k, :rk] = a
            self.b[k, :rk] = b
        self.q_re, self.q_im, self.v_re, self.v_im = tables
        self.table_f = table_in.view(np.float64)  # (U, n_rows, 2 R): re, im interleaved
        self._table_in = table_in
        for k, (rail, name) in enumerate(units):  # the rails' own arrays become views of the packed ones
            rk, nk = int(r[k]), rows_of[k]
            rail._fast[name] = (self.d_u[k, :nk, :nk], self.d_v[k, :nk, :nk], self.q_re[k, :nk, :rk],
                                self.q_im[k, :nk, :rk], self.v_re[k, :nk, :rk], self.v_im[k, :nk, :rk])
        self.element_rows = np.stack([rail._element_rows[name] for rail, name in units]).astype(np.int64)
        self.residual = np.stack([rail._residual[name] for rail, name in units])
        self.z = np.zeros((n_units, width), dtype=complex)
        self.g = np.zeros((n_units, width), dtype=complex)
        self._z_views = [self.z[k, : int(r[k])] for k in range(n_units)]
        self._g_views = [self.g[k, : int(r[k])] for k in range(n_units)]
        self.previous = np.zeros((n_units, n_wheelsets))
        self._previous_views = [self.previous[k] for k in range(n_units)]
        self.has_previous = np.zeros(n_units, dtype=np.int64)
        self.element = np.zeros((2, n_wheelsets), dtype=np.int64)
        self.weights = np.zeros((2, n_wheelsets, 4))
        self.rows = np.zeros((2, n_wheelsets, 4), dtype=np.int64)
        # workspaces of the kernels
        self.loads = np.zeros(n_wheelsets)
        self.g_new = np.zeros(width, dtype=complex)
        self.g_new_f = self.g_new.view(np.float64)
        self.z_re = np.zeros(width)
        self.z_im = np.zeros(width)
        self.element_length = float(modal[0].mesh.element_length)
        self.n_elements = int(modal[0].mesh.n_elements)
        self.sync_state()

    def sync_state(self) -> None:
        """Make the blocks' modal states (z, g) and the rails' static-correction responses views of the
        plan's arrays, copying in whatever ``ModalRail.set_static`` / ``reset`` / ``step`` bound there."""
        for k, block in enumerate(self.blocks):
            if block.z is not self._z_views[k]:
                self._z_views[k][:] = block.z
                block.z = self._z_views[k]
            if block.g is not self._g_views[k]:
                self._g_views[k][:] = block.g
                block.g = self._g_views[k]
        for k, (rail, name) in enumerate(self.units):
            held = rail._residual_previous[name]
            if held is self._previous_views[k]:
                continue
            if held is None or held.shape != self._previous_views[k].shape:
                self.has_previous[k] = 0  # left as it is: None means "no previous step" to the rail too
            else:
                self._previous_views[k][:] = held
                self.has_previous[k] = 1
                rail._residual_previous[name] = self._previous_views[k]

    def adopt_previous(self) -> None:
        """After a packed commit: the rails' static-correction response is the plan's rows."""
        for k, (rail, name) in enumerate(self.units):
            rail._residual_previous[name] = self._previous_views[k]
            self.has_previous[k] = 1

    def in_sync(self) -> bool:
        """Whether the blocks and rails still hold the plan's views (nothing rebound them)."""
        for k, block in enumerate(self.blocks):
            if block.z is not self._z_views[k] or block.g is not self._g_views[k]:
                return False
        return all(rail._residual_previous[name] is self._previous_views[k]
                   for k, (rail, name) in enumerate(self.units))
