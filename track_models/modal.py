"""Reduced modal model of a discretely supported rail for the time-domain vehicle-track coupling.

`ModalRail` holds the undamped modes of a `DiscreteTrack` up to f_max (mass-normalised, so modal
masses are 1), the modal damping, optionally the residual (static) flexibility of the truncated
modes, and an integrator state. It gives

- `shapes(x, direction)`: mode shapes at any positions (Hermite cubic inside an element for
  deflections, quadratic for twist), and the modal matrices `modal_mass` (ones), `modal_stiffness`
  (w_n^2), `modal_damping` (diagonal) and `modal_damping_matrix` (full), so a coupling can build
  q'' + C_m q' + diag(w^2) q = S(x)^T F itself and integrate it implicitly with the wheelsets
  (DESIGN Sec. 7);
- `step(dt, positions, forces)`: one step with the forces at the END of the step, returning rail
  displacement and velocity at the (moving) force positions; `predict(dt, positions)` returns the
  same end-of-step response as an affine function of the unknown end-of-step forces,
  u = u_free + G F, so the normal contact can be solved implicitly each step and then committed
  with `step`;
- `receptance(freqs, x, direction)`: the modal receptance, to check the truncation against the FE;
- for the time loop, `predict_into` / `step_into` ("both" directions, written into the caller's
  arrays, no per-call checks) and `prepare_time_loop(dt)`, which precomputes the nodal step
  compliances D = Re(T_out diag(b) T_in^T) over the table rows, so the wheels' 4 x 4 compliance is a
  Hermite contraction of D (16 x 16 products per pair) instead of a sum over the modes; meant for short
  rails (memory 2 n_rows (n_rows + 2 r) floats per block, 44 MB for a 36 m ring at R = 300 m),
  i.e. the ring under the car (``track_models.rail_window``).  The compiled kernels are in
  ``track_models.modal_kernels``.

Integrator: the trapezoidal rule, i.e. the average-acceleration Newmark method (unconditionally
stable, second order, no numerical damping), applied to the first-order modal equations
x' = A x + B f, x = (q, q'), A = [[0, I], [-diag(w^2), -C_m]]. A is diagonalised once per
independent block (lateral | vertical-torsional), A = V diag(mu) V^-1, and the trapezoidal rule is
applied to each complex coordinate z_r = (V^-1 x)_r: z_new = a_r z + b_r (g_old + g_new) with
a_r = (1 + mu_r dt/2)/(1 - mu_r dt/2), b_r = (dt/2)/(1 - mu_r dt/2). The trapezoidal rule commutes with
the similarity transform, so this is exactly Newmark on the coupled equations, at O(n_modes) cost per
step for any damping matrix. Of each complex-conjugate pair only one member is carried (the real
response is twice its real part). Mode shapes at the nodes are premultiplied by V (and the input
map by V^-1), so a step costs O(n_points * n_modes); the step kernel is compiled with numba. Measured
(bench/track.py): 4 loads on the 60 m CHN60 rail, modes to 2.5 kHz, about 40 us a step at R = 300 m
(526 vertical-torsional coordinates) and less on straight track, where the 395 torsional modes
decouple exactly and are left out of the step (131 coordinates).

Damping: C_m = Phi^T C Phi + diag(eta * phi_n^T K_rail phi_n / w_n): the fastener dampers projected on
the modes, plus the rail loss factor (E* = E (1 + i eta), Eqs. 22-23) converted to the viscous
damping with the same loss at resonance. Two options:

- damping="full" (default): C_m as it is (exact in the reduced basis).
- damping="diagonal": only diag(C_m) (`modal_damping`), the form of DESIGN Sec. 7's measured Exudyn
  pattern. Fastener dampers are far from proportional: they couple modes whose wavenumbers alias
  across the sleeper period (k and 2 pi / d_f - k), and with the paper's c = 50 kN s/m the on-pad mode
  has a damping ratio of about 0.65, so dropping the coupling is NOT a small error: against the FE
  harmonic response it reaches tens of per cent (lateral 500-1000 Hz nearly 100 %) at c = 50 kN s/m
  and a few per cent at 5 kN s/m (tests/reference/test_track_fe_reference.py checks the numbers).

Static correction: the modes above f_max still respond quasi-statically below f_max. Their point
flexibility r(x) = G_static(x, x) - sum_n shape_n(x)^2 / w_n^2 is added as a frequency-independent
term u = sum_n shape_n(x) q_n + r(x) F (residual flexibility / static correction, e.g. Craig &
Kurdila, Fundamentals of Structural Dynamics, 2006, Sec. 14.2). Against the FE receptance of the 60 m
track (paper damping, modes to 2.5 kHz, full damping) it cuts the worst error below 1 kHz from 10 %
to 4.5 % (vertical, mid-span) and up to 2 kHz from 29-36 % to 12 %. Only the point (diagonal) residual is
kept: the truncated modes' static response is local (it decays within about a bay), and two wheels
are more than 1.8 m apart. The residual has no state; its velocity is the backward difference
(r F)_new - (r F)_old over dt for the same points as the previous step (zero on a step whose number of
points changed). Its limits, measured against a direct Newmark integration of the FE rail
(CHN60, 18 m, 70 kN moving at 50 km/h, modes to 2.5 kHz, full damping): the mean deflection is exact,
the 23 Hz sleeper-passing fluctuation of the deflection (2.0 um rms) is reproduced within 0.17 um rms
(8 %; 0.10 um with modes to 5 kHz): the static correction is undamped, while the fastener dampers
(w c = 7 MN/m at 23 Hz against k = 40 MN/m) also act on the truncated part of the response.
"""

from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

import quantities as q
from track_models.discrete import DiscreteTrack
from track_models.modal_kernels import (
    add_residual,
    advance,
    advance_state,
    commit_predicted,
    hermite_locate,
    predict_nodal,
    predict_nodal_residual,
    predict_point_tables,
    quadratic_forms,
    weighted_rows,
)
from track_models.rail_mesh import TrackMesh
from track_models.rail_modes import ModeSet

__all__ = ["ModalRail", "RailPointResponse", "StepPrediction"]

logger = logging.getLogger(__name__)

_CONTACT_DIRECTIONS = ("vertical", "lateral", "both")
# Eigenvector conditioning above which the diagonalised integrator would lose digits (near-critically
# damped coupled modes); then ModalRail refuses rather than return inaccurate responses.
_MAX_CONDITION = 1e9


@dataclass(frozen=True)
class RailPointResponse:
    """Rail response at force positions at the end of a step.

    displacement : ndarray  [m]; shape (n_points,) for "vertical"/"lateral", (n_points, 2) with columns
        (lateral u_y, vertical u_z) for "both". Track frame: y to the left, z up.
    velocity : ndarray  [m/s], same shape.
    """

    displacement: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class StepPrediction:
    """End-of-step rail response as an affine function of the end-of-step forces F (flattened).

    u = displacement_free + displacement_compliance @ F  [m], v = velocity_free + velocity_compliance @ F
    [m/s]. For "both", F and u are ordered (y_0, z_0, y_1, z_1, ...).
    """

    displacement_free: np.ndarray
    velocity_free: np.ndarray
    displacement_compliance: np.ndarray
    velocity_compliance: np.ndarray


def _diagonalise_full(stiffness: np.ndarray, damping: np.ndarray):
    """Eigen-decomposition of A = [[0, I], [-diag(k), -C]]; one member of each conjugate pair.

    Returns (mu, out_q, out_v, inp, condition, weight): q = Re(out_q z), q' = Re(out_v z),
    z' = mu z + inp f; weight (2 for a kept conjugate-pair member, 1 for a real root) is already
    applied to out_q and out_v.
    """
    n = len(stiffness)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -np.diag(stiffness)
    a[n:, n:] = -damping
    mu, vec = np.linalg.eig(a)
    inv = np.linalg.inv(vec)
    # 1-norm condition number from the inverse we need anyway (an SVD would cost more than eig).
    condition = float(np.linalg.norm(vec, 1) * np.linalg.norm(inv, 1)) if n else 1.0
    if not math.isfinite(condition) or condition > _MAX_CONDITION:
        raise ValueError(
            f"modal state matrix is nearly defective (eigenvector condition {condition:.3g}); "
            f"use damping='diagonal' or change the fastener damping"
        )
    keep = mu.imag >= 0.0  # LAPACK returns real eigenvalues with imag exactly 0
    weight = np.where(mu.imag[keep] > 0.0, 2.0, 1.0)
    return mu[keep], vec[:n, keep] * weight, vec[n:, keep] * weight, inv[keep, n:], condition, weight


def _diagonalise_diagonal(stiffness: np.ndarray, damping: np.ndarray):
    """Closed-form version of `_diagonalise_full` for a diagonal damping (2 x 2 per mode).

    Mode n: mu = -c/2 +- sqrt(c^2/4 - k), eigenvectors (1, mu); an underdamped pair keeps mu+ with
    weight 2, an overdamped mode keeps both real roots.
    """
    n = len(stiffness)
    disc = np.sqrt((0.25 * damping**2 - stiffness).astype(complex))
    mu_plus, mu_minus = -0.5 * damping + disc, -0.5 * damping - disc
    if np.any(np.abs(mu_plus - mu_minus) <= 1e-9 * np.abs(mu_plus)):
        raise ValueError("a mode is critically damped (defective modal state matrix); change the damping")
    under = np.abs(disc.imag) > 0.0
    # Underdamped: mu+ has positive imaginary part; overdamped: both real roots.
    mode_of = np.concatenate([np.arange(n), np.flatnonzero(~under)])
    mu = np.concatenate([np.where(under, -0.5 * damping + 1j * np.abs(disc.imag), mu_plus), mu_minus[~under]])
    other = np.concatenate(
        [np.where(under, -0.5 * damping - 1j * np.abs(disc.imag), mu_minus), mu_plus[~under]]
    )
    weight = np.concatenate([np.where(under, 2.0, 1.0), np.ones(int((~under).sum()))])
    r = len(mu)
    out_q = np.zeros((n, r), dtype=complex)
    out_q[mode_of, np.arange(r)] = weight
    out_v = out_q * mu[None, :]
    inp = np.zeros((r, n), dtype=complex)
    inp[np.arange(r), mode_of] = 1.0 / (mu - other)
    return mu, out_q, out_v, inp, 1.0, weight


class _Block:
    """Diagonalised first-order modal equations of one independent block, with its state."""

    def __init__(
        self,
        modes: np.ndarray,
        stiffness: np.ndarray,
        damping: np.ndarray,
        field_shapes: np.ndarray,
        diagonal: bool,
    ):
        self.modes = modes
        if diagonal:
            mu, out_q, out_v, inp, condition, weight = _diagonalise_diagonal(stiffness, np.diag(damping))
        else:
            mu, out_q, out_v, inp, condition, weight = _diagonalise_full(stiffness, damping)
        table_in = field_shapes @ inp.T
        table_q = field_shapes @ out_q
        # Coordinates that the contact field neither drives nor sees (e.g. pure torsion on straight
        # track, where the vertical and torsional modes decouple exactly) are left out of the step.
        gain = (
            np.abs(table_in).max(axis=0, initial=0.0) * np.abs(table_q).max(axis=0, initial=0.0) / np.abs(mu)
        )
        active = gain > 1e-12 * gain.max(initial=0.0)
        self.mu = mu[active]
        self.weight = weight[active]  # 2 for a conjugate pair represented by one member, else 1
        self.condition = condition
        self.out_q = out_q[:, active]
        self.out_v = out_v[:, active]
        # Per field dof, side by side: the input of a unit nodal load to each complex coordinate, and
        # each coordinate's contribution to displacement and to velocity (one gather per step).
        r = len(self.mu)
        self.n_coordinates = r
        table = np.empty((field_shapes.shape[0], 3 * r), dtype=complex)
        table[:, :r] = table_in[:, active]
        table[:, r : 2 * r] = table_q[:, active]
        table[:, 2 * r :] = field_shapes @ self.out_v
        self.table = np.ascontiguousarray(table)
        self._coefficients: tuple[float, np.ndarray, np.ndarray] | None = None
        self.reset()

    def reset(self) -> None:
        self.z = np.zeros(len(self.mu), dtype=complex)
        self.g = np.zeros(len(self.mu), dtype=complex)

    def coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        if self._coefficients is None or self._coefficients[0] != dt:
            denominator = 1.0 - 0.5 * dt * self.mu
            self._coefficients = (dt, (1.0 + 0.5 * dt * self.mu) / denominator, 0.5 * dt / denominator)
        return self._coefficients[1], self._coefficients[2]


class ModalRail:
    """Modal rail with an integrator state (module docstring); build with `ModalRail.from_track`.

    Parameters
    ----------
    mode_set : ModeSet  Mass-normalised modes.
    modal_damping_matrix : ndarray (n_modes, n_modes)  Modal damping matrix C_m [1/s] (modal mass 1).
    residual : dict[str, ndarray] or None  Per direction, (n_elements, 4, 4) element blocks of the
        residual flexibility [m/N]; None = no static correction.
    damping : str  "full" (use C_m) or "diagonal" (use diag(C_m) only).
    """

    def __init__(
        self,
        mode_set: ModeSet,
        modal_damping_matrix: np.ndarray,
        residual: dict[str, np.ndarray] | None = None,
        damping: str = "full",
        torsion_field: bool = False,
    ):
        c_m = np.asarray(modal_damping_matrix, dtype=float)
        n = len(mode_set)
        if c_m.shape != (n, n):
            raise ValueError(f"modal_damping_matrix must be ({n}, {n}) for {n} modes, got shape {c_m.shape}")
        if not np.all(np.isfinite(c_m)) or np.any(np.diag(c_m) < 0):
            raise ValueError("modal_damping_matrix must be finite with a diagonal >= 0 1/s")
        q.choice("damping", damping, ("full", "diagonal"))
        self.mode_set = mode_set
        self.mesh: TrackMesh = mode_set.mesh
        self.damping = damping
        self.modal_damping_matrix = 0.5 * (c_m + c_m.T)
        self.modal_damping = np.diag(self.modal_damping_matrix).copy()
        self.modal_stiffness = mode_set.angular_frequencies**2
        self.modal_mass = np.ones(n)
        self._residual = residual
        self._fast: dict | None = None  # prepare_time_loop
        mesh = self.mesh
        self._blocks: dict[str, _Block] = {}
        self._row_of: dict[str, np.ndarray] = {}
        self.torsion_field = bool(torsion_field)
        for direction in ("lateral", "vertical"):
            modes = self._block_modes(direction)
            field = mesh.node_dofs[:, [0, 1] if direction == "lateral" else [2, 3]].ravel()
            if direction == "vertical" and self.torsion_field:  # the twist rows too (rail head loaded)
                field = np.concatenate([field, mesh.node_dofs[:, 4], mesh.mid_dofs])
            field = np.sort(field)
            row_of = np.full(mesh.n_dofs, -1)
            row_of[field] = np.arange(len(field))
            self._row_of[direction] = row_of
            c_b = self.modal_damping_matrix[np.ix_(modes, modes)]
            self._blocks[direction] = _Block(
                modes,
                self.modal_stiffness[modes],
                c_b,
                mode_set.shapes[np.ix_(field, modes)],
                diagonal=damping == "diagonal",
            )
        self._element_dofs = {
            "lateral": mesh.element_dofs[:, [0, 1, 6, 7]],
            "vertical": mesh.element_dofs[:, [2, 3, 8, 9]],
        }
        # table rows of each element's 4 Hermite dofs, per block (one gather per step in the time loop)
        self._element_rows = {
            name: np.ascontiguousarray(self._row_of[name][dofs]) for name, dofs in self._element_dofs.items()
        }
        if self.torsion_field:
            # table rows of each element's 3 quadratic twist dofs (phi_i, phi_mid, phi_j) in the vertical-
            # torsional block, padded to 4 columns (the 4th repeats phi_i and gets weight 0)
            twist = self._row_of["vertical"][mesh.element_dofs[:, [4, 5, 10]]]
            self._element_rows["torsional"] = np.ascontiguousarray(np.column_stack([twist, twist[:, 0]]))
        self.reset()

    # -- construction -----------------------------------------------------------------------------------
    @classmethod
    def from_track(
        cls, track: DiscreteTrack, f_max: float, static_correction: bool = True, damping: str = "full"
    ) -> ModalRail:
        """Modes of `track` up to f_max [Hz], modal damping and (optionally) residual flexibility.

        Parameters
        ----------
        track : DiscreteTrack  The FE rail.
        f_max : float  Highest mode frequency kept [Hz].
        static_correction : bool  Include the residual flexibility of the truncated modes.
        damping : str  "full" or "diagonal" modal damping (module docstring).
        """
        mode_set = track.modes(f_max)
        phi = mode_set.shapes
        mats = track.matrices
        omega = mode_set.angular_frequencies
        c_m = phi.T @ (mats["C"] @ phi)
        if track.loss_factor > 0:
            c_m[np.diag_indices_from(c_m)] += (
                track.loss_factor * np.einsum("im,im->m", phi, mats["K_rail"] @ phi) / omega
            )
        residual = _residual_flexibility(track, mode_set) if static_correction else None
        model = cls(mode_set, c_m, residual, damping=damping)
        logger.info(
            "ModalRail: %d modes below %.0f Hz, damping=%s, static_correction=%s, step coordinates %s",
            model.n_modes,
            f_max,
            damping,
            static_correction,
            {name: block.n_coordinates for name, block in model._blocks.items()},
        )
        return model

    # -- properties ---------------------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return len(self.mode_set)

    @property
    def frequencies(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return self.mode_set.frequencies

    @property
    def length(self) -> float:
        """Rail length [m]."""
        return self.mesh.length

    @property
    def static_correction(self) -> bool:
        """Whether the residual flexibility of the truncated modes is included."""
        return self._residual is not None

    @property
    def damping_matrix(self) -> np.ndarray:
        """The modal damping matrix the integrator uses [1/s]: C_m ("full") or diag(C_m) ("diagonal")."""
        if self.damping == "full":
            return self.modal_damping_matrix
        return np.diag(self.modal_damping)

    def modal_damping_ratio(self) -> np.ndarray:
        """Diagonal modal damping ratios zeta_n = c_nn / (2 w_n) [-]."""
        return self.modal_damping / (2.0 * self.mode_set.angular_frequencies)

    def _block_modes(self, direction: str) -> np.ndarray:
        """Indices of the modes of the independent block of a direction (lateral | vertical-torsional)."""
        lateral = self.mode_set.energy_fractions[:, 0] > 0.5
        return np.flatnonzero(lateral if direction == "lateral" else ~lateral)

    # -- shapes --------------------------------------------------------------------------------------------
    def shapes(self, positions, direction: str = "vertical") -> np.ndarray:
        """Mode shapes at positions: (n_positions, n_modes) [m] ("vertical" u_z, "lateral" u_y) or [rad]
        ("torsional" phi) per unit modal coordinate."""
        return self.mode_set.shapes_at(positions, direction)

    def residual_flexibility(self, positions, direction: str = "vertical") -> np.ndarray:
        """Point residual flexibility r(x) of the truncated modes [m/N] (zeros without static correction)."""
        x = self.mesh.check_positions(positions)
        if direction not in ("lateral", "vertical"):
            raise ValueError(
                f"residual flexibility is defined for 'lateral' and 'vertical', got {direction!r}"
            )
        return self._residual_at(direction, *self._locate(x))

    def _residual_at(self, direction: str, element: np.ndarray, weights: np.ndarray) -> np.ndarray:
        if self._residual is None:
            return np.zeros(len(element))
        out = np.empty(len(element))
        quadratic_forms(self._residual[direction], element, weights, out)
        return out

    def _locate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element index and Hermite weights at positions (already checked)."""
        element = np.empty(len(x), dtype=np.int64)
        weights = np.empty((len(x), 4))
        hermite_locate(x, self.mesh.element_length, self.mesh.n_elements, element, weights)
        return element, weights

    # -- frequency domain -------------------------------------------------------------------------------
    def receptance(self, freqs, x: float, direction: str = "vertical") -> np.ndarray:
        """Point receptance of the modal model [m/N], S(x) (diag(w_n^2) - w^2 I + i w C)^-1 S(x)^T + r(x).

        C is the damping this model integrates with (full or diagonal). Evaluated from the same
        diagonalised state matrix as the time step: H = sum_r o_r i_r / (i w - mu_r) over all 2 n
        eigenvalues (the dropped conjugate partners contribute the conjugate numerators).

        Parameters
        ----------
        freqs : array_like  Frequencies [Hz], >= 0.
        x : float  Position [m].
        direction : str  "vertical" or "lateral".
        """
        f = np.atleast_1d(q.array("freqs", freqs, "Hz", minimum=0.0))
        if f.ndim != 1:
            raise ValueError(f"freqs must be a scalar or a 1-D array [Hz], got shape {f.shape}")
        q.choice("direction", direction, ("vertical", "lateral"))
        position = self.mesh.check_positions([x], "x")
        located = self._locate(position)
        block = self._blocks[direction]
        t_in, t_q, _ = self._point_tables(direction, *located)
        numerator = (t_q[0] / block.weight) * t_in[0]
        iw = 2j * math.pi * f[:, None]
        response = (numerator / (iw - block.mu)).sum(axis=1)
        pairs = block.weight > 1.5
        response += (np.conj(numerator[pairs]) / (iw - np.conj(block.mu[pairs]))).sum(axis=1)
        return response + self._residual_at(direction, *located)[0]

    # -- time domain ------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Rail at rest in the unloaded position, no force applied."""
        for block in self._blocks.values():
            block.reset()
        self._residual_previous: dict[str, np.ndarray | None] = {"lateral": None, "vertical": None}

    def modal_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Current modal displacements q and velocities q' (n_modes,), in `mode_set` order."""
        q = np.zeros(self.n_modes)
        v = np.zeros(self.n_modes)
        for block in self._blocks.values():
            q[block.modes] = (block.out_q @ block.z).real
            v[block.modes] = (block.out_v @ block.z).real
        return q, v

    def _point_tables(self, direction: str, element: np.ndarray, weights: np.ndarray):
        """(input, displacement, velocity) complex rows (n_points, n_coordinates) of a block."""
        block = self._blocks[direction]
        rows = self._row_of[direction][self._element_dofs[direction][element]]  # (n_p, 4)
        stacked = np.empty((len(element), block.table.shape[1]), dtype=complex)
        weighted_rows(block.table, rows, weights, stacked)
        r = block.n_coordinates
        return stacked[:, :r], stacked[:, r : 2 * r], stacked[:, 2 * r :]

    def _positions(self, positions) -> np.ndarray:
        """Positions as a float array on the rail (fast check for the time loop)."""
        x = np.asarray(positions, dtype=float)
        if x.ndim != 1 or x.size == 0:
            x = self.mesh.check_positions(positions, "positions")
        lo, hi = x.min(), x.max()
        if not (lo >= 0.0 and hi <= self.mesh.length):  # also catches NaN
            x = self.mesh.check_positions(positions, "positions")
        return x

    def _split_forces(self, positions, forces, direction: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        q.choice("direction", direction, _CONTACT_DIRECTIONS)
        x = self._positions(positions)
        f = np.asarray(forces, dtype=float)
        expected = (len(x), 2) if direction == "both" else (len(x),)
        if f.shape != expected:
            raise ValueError(f"forces must have shape {expected} for direction {direction!r}, got {f.shape}")
        if not math.isfinite(f.sum()):
            raise ValueError(f"forces must be finite [N], got {f}")
        if direction == "both":
            # contiguous copies: one compiled signature of the step kernel for every direction
            return x, {"lateral": np.ascontiguousarray(f[:, 0]), "vertical": np.ascontiguousarray(f[:, 1])}
        return x, {direction: f}

    def set_static(self, positions, forces, direction: str = "vertical") -> None:
        """Set the state to static equilibrium under constant forces at positions (a "steady" start)."""
        x, loads = self._split_forces(positions, forces, direction)
        located = self._locate(x)
        self.reset()
        for name, block in self._blocks.items():
            if name in loads:
                t_in, _, _ = self._point_tables(name, *located)
                block.g = t_in.T @ loads[name]
                block.z = -block.g / block.mu  # z' = mu z + g = 0
                self._residual_previous[name] = self._residual_at(name, *located) * loads[name]

    def predict(self, dt: float, positions, direction: str = "vertical") -> StepPrediction:
        """End-of-step response at positions as an affine function of the end-of-step forces.

        Does not change the state. Solve the contact forces with it, then commit them with `step`.

        Parameters
        ----------
        dt : float  Time step [s].
        positions : array_like  Force positions at the end of the step [m].
        direction : str  "vertical", "lateral" or "both".
        """
        dt = q.positive("dt", dt, "s")
        q.choice("direction", direction, _CONTACT_DIRECTIONS)
        x = self._positions(positions)
        located = self._locate(x)
        names = ("lateral", "vertical") if direction == "both" else (direction,)
        parts = []
        n = len(x)
        for name in names:
            block = self._blocks[name]
            a, b = block.coefficients(dt)
            rows = self._row_of[name][self._element_dofs[name][located[0]]]
            u_free, v_free = np.empty(n), np.empty(n)
            g_u, g_v = np.empty((n, n)), np.empty((n, n))
            predict_point_tables(block.table, rows, located[1], block.z, block.g, a, b, u_free, v_free, g_u,
                                 g_v)
            residual = self._residual_at(name, *located)
            g_u[np.diag_indices(n)] += residual
            previous = self._residual_previous[name]
            if previous is not None and previous.shape == residual.shape:
                g_v[np.diag_indices(n)] += residual / dt
                v_free -= previous / dt
            parts.append((u_free, v_free, g_u, g_v))
        if len(parts) == 1:
            return StepPrediction(*parts[0])
        u_free = np.empty(2 * n)
        v_free = np.empty(2 * n)
        g_u = np.zeros((2 * n, 2 * n))
        g_v = np.zeros((2 * n, 2 * n))
        for k, part in enumerate(parts):  # interleave (y_0, z_0, y_1, z_1, ...); blocks do not couple
            u_free[k::2], v_free[k::2] = part[0], part[1]
            g_u[k::2, k::2], g_v[k::2, k::2] = part[2], part[3]
        return StepPrediction(u_free, v_free, g_u, g_v)

    def prepare_time_loop(self, dt: float) -> None:
        """Precompute for `predict_into` / `step_into` at the time step dt [s]: per block the nodal step
        compliances D_u = Re(T_q diag(b) T_in^T), D_v = Re(T_v diag(b) T_in^T) over the table rows
        (n_rows x n_rows each, so the wheels' compliance is a 4 x 4 Hermite contraction of D instead of
        a sum over the modes) and the real and imaginary parts of the output tables.  Memory: 2 n_rows^2
        + 4 n_rows r floats per block, so meant for short rails (a ``track_models.rail_window`` ring:
        44 MB per 36 m rail at R = 300 m); without it the same numbers come from the point tables."""
        dt = q.positive("dt", dt, "s")
        self._fast = {"dt": dt}
        for name, block in self._blocks.items():
            _, b = block.coefficients(dt)
            r = block.n_coordinates
            t_in = block.table[:, :r] * b[None, :]
            t_q, t_v = block.table[:, r : 2 * r], block.table[:, 2 * r :]
            self._fast[name] = (
                np.ascontiguousarray((t_q @ t_in.T).real),
                np.ascontiguousarray((t_v @ t_in.T).real),
                np.ascontiguousarray(t_q.real),
                np.ascontiguousarray(t_q.imag),
                np.ascontiguousarray(t_v.real),
                np.ascontiguousarray(t_v.imag),
            )

    def twin(self) -> ModalRail:
        """A second rail of the same model with its own integrator state at rest, sharing the read-only
        modes, tables and `prepare_time_loop` arrays (the two rails of tangent track)."""
        other = copy.copy(self)
        other._blocks = {name: copy.copy(block) for name, block in self._blocks.items()}
        other.reset()
        return other

    def predict_into(self, dt: float, positions: np.ndarray, free: np.ndarray,
                     compliance: np.ndarray) -> None:
        """`predict` (direction "both") written into arrays, for the time loop: the same numbers (to
        rounding) without the per-call checks and allocations (dt > 0 and positions on the rail are the
        caller's job); with `prepare_time_loop(dt)` done, through the precomputed nodal compliances.

        free : ndarray (4, n)  Rows u_y, u_z [m], v_y, v_z [m/s] (``track_models.flexible_rail`` layout).
        compliance : ndarray (4, n, n)  du_y/dF_y, du_z/dF_z [m/N], dv_y/dF_y, dv_z/dF_z [m/(s N)].
        """
        fast = self._fast if self._fast is not None and self._fast["dt"] == dt else None
        if fast is not None and self._residual is not None:  # the time loop's path: one call per block
            element, weights = self._locate(positions)
            for d, name in enumerate(("lateral", "vertical")):
                block = self._blocks[name]
                a, b = block.coefficients(dt)
                previous = self._residual_previous[name]
                has_previous = previous is not None and previous.shape == positions.shape
                predict_nodal_residual(*fast[name], self._element_rows[name], element, weights, block.z,
                                       block.g, a, b, self._residual[name],
                                       previous if has_previous else positions, has_previous, dt,
                                       free[d], free[2 + d], compliance[d], compliance[2 + d])
            return
        x = self._positions(positions)
        element, weights = self._locate(x)
        for d, name in enumerate(("lateral", "vertical")):
            block = self._blocks[name]
            a, b = block.coefficients(dt)
            rows = self._element_rows[name][element]
            if fast is None:
                predict_point_tables(block.table, rows, weights, block.z, block.g, a, b,
                         free[d], free[2 + d], compliance[d], compliance[2 + d])
            else:
                predict_nodal(*fast[name], rows, weights, block.z, block.g, a, b,
                               free[d], free[2 + d], compliance[d], compliance[2 + d])
            if self._residual is not None:
                previous = self._residual_previous[name]
                has_previous = previous is not None and previous.shape == x.shape
                add_residual(self._residual[name], element, weights, previous if has_previous else x,
                              has_previous, dt, free[2 + d], compliance[d], compliance[2 + d])

    def step_into(self, dt: float, positions: np.ndarray, forces: np.ndarray, displacement: np.ndarray,
                  velocity: np.ndarray, prediction=None) -> None:
        """`step` (direction "both") written into arrays, for the time loop (checks as `predict_into`).

        forces : ndarray (n, 2)  (F_y, F_z) on the rail [N], finite. displacement, velocity : ndarray
        (n, 2)  End-of-step (u_y, u_z) [m] and (v_y, v_z) [m/s] at the positions (may be views).
        prediction : (free, compliance) or None  This step's `predict_into` arrays at the same positions
            and dt: the end-of-step response is then u = u_free + G F (the prediction is exact), not
            re-evaluated from the modes.
        """
        if prediction is not None and self._residual is not None:  # the time loop's path
            element, weights = self._locate(positions)
            free, compliance = prediction
            for d, name in enumerate(("lateral", "vertical")):
                block = self._blocks[name]
                a, b = block.coefficients(dt)
                residual_u = np.empty(len(positions))
                commit_predicted(block.table, block.n_coordinates, self._element_rows[name], element, weights,
                                 forces, d, block.z, block.g, a, b, free[d], free[2 + d], compliance[d],
                                 compliance[2 + d], self._residual[name], residual_u, displacement, velocity)
                self._residual_previous[name] = residual_u
            return
        x = self._positions(positions)
        element, weights = self._locate(x)
        n = len(x)
        for d, name in enumerate(("lateral", "vertical")):
            block = self._blocks[name]
            a, b = block.coefficients(dt)
            load = np.ascontiguousarray(forces[:, d])
            rows = self._element_rows[name][element]
            if prediction is None:
                u_modal = np.empty(n)
                v_modal = np.empty(n)
                advance(block.table, rows, weights, load, block.z, block.g, a, b, u_modal, v_modal)
            else:
                advance_state(block.table, block.n_coordinates, rows, weights, load, block.z, block.g, a, b)
                free, compliance = prediction
                displacement[:, d] = free[d] + compliance[d] @ load
                velocity[:, d] = free[2 + d] + compliance[2 + d] @ load
            if self._residual is not None:
                residual_u = self._residual_at(name, element, weights) * load
                if prediction is None:
                    u_modal += residual_u
                    previous = self._residual_previous[name]
                    if previous is not None and previous.shape == residual_u.shape:
                        v_modal += (residual_u - previous) / dt
                self._residual_previous[name] = residual_u
            if prediction is None:
                displacement[:, d] = u_modal
                velocity[:, d] = v_modal

    def step(self, dt: float, positions, forces, direction: str = "vertical") -> RailPointResponse:
        """Advance all modes by one step with forces (on the rail, track frame) at positions.

        Parameters
        ----------
        dt : float  Time step [s].
        positions : array_like (n_points,)  Force positions along the rail at the end of the step [m].
        forces : array_like  Forces on the rail at the end of the step [N], shape (n_points,) for
            "vertical" (F_z, up positive; a wheel load is negative) or "lateral" (F_y, to the left),
            (n_points, 2) columns (F_y, F_z) for "both". A direction not given gets no force this step
            (its modes still move freely).
        direction : str  "vertical", "lateral" or "both".

        Returns
        -------
        RailPointResponse  Displacement [m] and velocity [m/s] at the positions, same shape as forces.
        """
        dt = q.positive("dt", dt, "s")
        x, loads = self._split_forces(positions, forces, direction)
        located = self._locate(x)
        out_u, out_v = {}, {}
        for name, block in self._blocks.items():
            a, b = block.coefficients(dt)
            if name in loads:
                rows = self._row_of[name][self._element_dofs[name][located[0]]]
                u_modal = np.empty(len(x))
                v_modal = np.empty(len(x))
                advance(block.table, rows, located[1], loads[name], block.z, block.g, a, b, u_modal, v_modal)
                residual_u = self._residual_at(name, *located) * loads[name]
                out_u[name] = u_modal + residual_u
                out_v[name] = v_modal
                previous = self._residual_previous[name]
                if previous is not None and previous.shape == residual_u.shape:
                    out_v[name] += (residual_u - previous) / dt
                self._residual_previous[name] = residual_u
            else:
                if block.g.any() or block.z.any():
                    block.z = a * block.z + b * block.g
                    block.g = np.zeros_like(block.g)
                self._residual_previous[name] = None
        if direction == "both":
            return RailPointResponse(
                np.column_stack([out_u["lateral"], out_u["vertical"]]),
                np.column_stack([out_v["lateral"], out_v["vertical"]]),
            )
        return RailPointResponse(out_u[direction], out_v[direction])


def _residual_flexibility(track: DiscreteTrack, mode_set: ModeSet) -> dict[str, np.ndarray]:
    """Element blocks (n_elements, k, k) of G_static - Phi Lambda^-1 Phi^T for lateral and vertical."""
    mesh = track.mesh
    lam = mode_set.angular_frequencies**2
    out = {}
    for direction, columns in (("lateral", [0, 1, 6, 7]), ("vertical", [2, 3, 8, 9])):
        block = track.block_matrices(direction)
        elem = mesh.element_dofs[:, columns]  # global dofs (n_el, 4)
        field = np.unique(elem)
        local = np.searchsorted(block.dofs, field)
        present = (local < len(block.dofs)) & (block.dofs[np.minimum(local, len(block.dofs) - 1)] == field)
        bw = block.bandwidth
        stiffness = block.banded["K_rail"] + block.banded["K_support"]
        rhs = np.zeros((len(block.dofs), int(present.sum())))
        rhs[local[present], np.arange(int(present.sum()))] = 1.0
        sol = scipy.linalg.solve_banded((bw, bw), stiffness, rhs, check_finite=False)
        static = np.zeros((len(field), len(field)))
        static[np.ix_(present, present)] = sol[local[present]]  # K^-1 on the field dofs (0 where fixed)
        index = np.searchsorted(field, elem)
        g_static = static[index[:, :, None], index[:, None, :]]  # (n_el, 4, 4)
        phi_e = mode_set.shapes[elem]  # (n_el, 4, n_modes)
        g_modal = np.einsum("ekm,m,elm->ekl", phi_e, 1.0 / lam, phi_e)
        out[direction] = g_static - g_modal
    return out
