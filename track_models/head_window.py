"""The window rail with the contact forces at the rail HEAD: the rail's torsion loaded (issue 12).

Why: ``track_models.flexible_rail`` applies the wheel-rail forces on the beam axis (the shear centre),
so the rail's torsion carries no load and a wheel sees the beam-axis lateral compliance.  A lateral
force acts on the head, a height h above the shear centre, and a vertical force at a lateral offset e
from the section's symmetry plane: they twist the rail, and the head moves more than the axis
(``track_models.rail_head``: the head's lateral point receptance is 3.9 times the axis one statically,
4.0-4.4 at 200-1000 Hz, with the lateral fastener at the foot).  Corrugation on the low rail of tight
curves is held to be fixed by such structural modes (rail rocking, Grassie & Kalousek 1993).

Model (``HeadRailWindow``)
--------------------------
The axis window (``track_models.rail_window.RailWindow``: rings of whole bays, ring modes to f_max,
static correction, full modal damping, trapezoidal rule) with three changes:

* Each rail's generalised force at a wheel is (F_y, F_z, T): the forces at the shear centre plus the
  torque T = sum over the wheel's contact points of (h_k F_y,k - e_k F_z,k) (virtual work of the
  forces at the points (e_k, h_k); the levers are the contact's, ``contact.head_kernels``), and the
  response is (u_y, u_z, phi) at the shear centre, phi the head convention's twist of
  ``track_models.rail_head`` (phi > 0 moves the head towards +y; a point (e, h) moves by
  (h phi, -e phi)).
* The twist is tabulated in each rail's vertical-torsional block (``ModalRail(torsion_field=True)``,
  quadratic Lagrange interpolation as the FE's), so the step prediction holds the 2 n x 2 n compliance
  between the wheels' vertical forces and torques (``track_models.head_kernels``).  The curved beam's
  vertical-torsional coupling (``track_models.discrete``, Eq. (17) plus torsion) is kept: u_z and phi
  are one block.  Lateral bending stays its own block, as in the Vlasov curved beam, where the in-plane
  and out-of-plane motions are uncoupled.
* Sign of the twist: the curved beam's strain kappa_v = u_z'' - phi_DT / R is zero for the rigid
  rotation of the curved rail about a horizontal axis only if phi_DT > 0 moves the head AWAY from the
  centre of curvature (u_z = a R sin(x/R), phi_DT = -a sin(x/R) for a rotation a about the axis
  through the centre; tested on the FE's stiffness matrix).  For a curve to the left (centre at +y,
  ``FlexibleRailParams.direction = "left"``) the head convention's phi is -phi_DT, for a curve to the
  right +phi_DT; on tangent track (no coupling) either.  The kernels carry the sign in the twist
  weights (``twist_sign``).

Not modelled (the limits): the lateral fastener's foot offset, which couples lateral bending and
torsion also on tangent track (``track_models.rail_head`` models it in the frequency domain: with it the
static head compliance is larger: 1.5x static, 1.3-1.8x at 50-100 Hz, 0.84-1.04x at 160-1000 Hz on the
field-site track, docs/wheelset_fe.md), because it would merge the lateral and the vertical-torsional
blocks into one; the head-web (cross-section) flexibility (a
series spring, ``head_web_stiffness``, optional: a static compliance 1 / k_hw added to the lateral
point residual of every wheel, so it has the residual's backward-difference velocity); the
u_z-phi cross term of the residual flexibility (``track_models.head_kernels``); the tilt of the rail
profile by phi in the contact geometry (``contact.head_kernels``: the twist reached 5.8 mrad under the
outer leading wheel's gauge-corner contact at the field site); and warping torsion (as ``track_models.
discrete``).  Only the window rail (``track.rail_model = "window"``) has a loaded head.
"""

from __future__ import annotations

import logging
import math

import numpy as np

import quantities as q
from track_models.flexible_rail import FlexibleRailError, FlexibleRailParams
from track_models.head_kernels import commit_packed_head, commit_predict_packed_head, predict_packed_head
from track_models.modal import ModalRail
from track_models.modal_kernels import hermite_locate, weighted_rows, window_coordinates
from track_models.rail_window import RailWindow, RingTrack, _FusedPlan

logger = logging.getLogger(__name__)

__all__ = ["HeadRailWindow", "twist_sign"]


def twist_sign(params: FlexibleRailParams) -> float:
    """phi_head / phi_DT for the rails of `params` (module docstring): -1 for a curve to the left or
    tangent track, +1 for a curve to the right [-]."""
    return 1.0 if (params.direction == "right" and math.isfinite(params.radius)) else -1.0


class _HeadPlan(_FusedPlan):
    """The axis window's packed plan (``track_models.rail_window._FusedPlan``) with the twist points:
    the vertical-torsional units' residual blocks followed by their twist blocks, the static-correction
    responses of 2 n points, and the workspaces of the 2 n-point units."""

    def __init__(self, modal, dt: float, n_wheelsets: int):
        super().__init__(modal, dt, n_wheelsets)
        n = n_wheelsets
        residual = []
        for rail, name in self.units:
            first = rail._residual[name]
            second = rail._residual["torsional"] if name == "vertical" else np.zeros_like(first)
            residual.append(np.concatenate([first, second]))
        self.residual = np.ascontiguousarray(np.stack(residual))
        self.twist_rows = np.stack([rail._element_rows["torsional"] for rail in modal]).astype(np.int64)
        self.previous = np.zeros((len(self.units), 2 * n))
        self._previous_views = [self.previous[k, :n] if name == "lateral" else self.previous[k]
                                for k, (_, name) in enumerate(self.units)]
        self.has_previous[:] = 0
        self.element2 = np.zeros((2, 2 * n), dtype=np.int64)
        self.weights2 = np.zeros((2, 2 * n, 4))
        self.rows2 = np.zeros((2, 2 * n, 4), dtype=np.int64)
        self.loads = np.zeros(2 * n)
        self.sync_state()


class HeadRailWindow(RailWindow):
    """Both rails as rings under the car with the contact forces at the head (module docstring).

    The step-compliance interface of ``RailWindow`` with the head's layout (``contact.model`` uses it
    when ``head_loaded``): ``free`` (2, 4, 2 n) and ``compliance`` (2, 4, 2 n, 2 n) in the layout of
    ``track_models.head_kernels``; forces (n, 2 sides, 3) (F_y, F_z [N], T [N m]) on the rail;
    ``last_displacement`` / ``last_velocity`` (n, 2, 3) (u_y, u_z [m], phi [rad] and rates).

    Parameters
    ----------
    params : FlexibleRailParams  The rails.
    wheel_span : float  Distance between the first and the last wheelset [m].
    n_wheelsets : int  Wheelsets on the rails [-].
    head_height : float  Height of the rail's crown above its shear centre [m] (``track_models.
        rail_head.HeadGeometry.contact_height``; the contact model's lever of a contact at the crown).
    head_web_stiffness : float  Series spring of the head-web flexibility [N/m]; math.inf (default) for
        none (module docstring).
    """

    head_loaded = True

    def __init__(self, params: FlexibleRailParams, wheel_span: float, n_wheelsets: int = 4,
                 head_height: float = 0.1193, head_web_stiffness: float = math.inf):
        self.head_height = q.positive("head_height", head_height, "m")
        k_hw = float(head_web_stiffness)
        self.head_web_stiffness = k_hw if k_hw == math.inf else q.positive("head_web_stiffness", k_hw, "N/m")
        self.twist_sign = twist_sign(params)
        super().__init__(params, wheel_span, n_wheelsets)
        n = self.n_wheelsets
        self.free = np.zeros((2, 4, 2 * n))
        self.compliance = np.zeros((2, 4, 2 * n, 2 * n))
        self.last_forces = np.zeros((n, 2, 3))
        self.last_displacement = np.zeros((n, 2, 3))
        self.last_velocity = np.zeros((n, 2, 3))
        logger.info("HeadRailWindow: head %.1f mm above the shear centre, twist sign %+.0f, head-web "
                    "spring %s", 1e3 * self.head_height, self.twist_sign,
                    "none" if math.isinf(self.head_web_stiffness) else f"{self.head_web_stiffness:.3g} N/m")

    def _make_plan(self):
        return _HeadPlan(self.modal, self.time_step, self.n_wheelsets)

    def _modal_rails(self, f_max: float) -> tuple[ModalRail, ModalRail]:
        rails = []
        for track in self.tracks[: 1 if self.tracks[1] == self.tracks[0] else 2]:
            rail = RingTrack(track).modal_rail(f_max, torsion_field=True)
            if math.isfinite(self.head_web_stiffness):
                # a constant compliance c at every point: c on the (u_i, u_j) block of the lateral
                # residual, as the Hermite weights of u sum to 1 (w_0 + w_2 = 1)
                block = rail._residual["lateral"]
                for a in (0, 2):
                    for b in (0, 2):
                        block[:, a, b] += 1.0 / self.head_web_stiffness
            rail.prepare_time_loop(self.time_step)
            rails.append(rail)
        return (rails[0], rails[0].twin()) if len(rails) == 1 else tuple(rails)

    # -- the time loop's step -------------------------------------------------------------------------
    def begin_step(self, positions) -> None:
        s = np.asarray(positions, dtype=float).reshape(self.n_wheelsets, 2)
        if not window_coordinates(s, self.origin, self.length, self._x):
            raise FlexibleRailError(f"non-finite wheel contact position on the flexible rail: {positions}")
        p = self._plan
        p.sync_state()
        predict_packed_head(p.d_u, p.d_v, p.q_re, p.q_im, p.v_re, p.v_im, p.element_rows, p.twist_rows,
                            p.residual, p.a, p.b, p.z, p.g, p.r, p.previous, p.has_previous, self._x,
                            p.element_length, p.n_elements, self.time_step, self.twist_sign, p.element,
                            p.weights, p.rows, p.element2, p.weights2, p.rows2, p.z_re, p.z_im, self.free,
                            self.compliance)
        self.positions[:] = s
        self._x_predicted = None
        self._fused_open = True
        self._synced = True

    def commit(self, forces) -> tuple[np.ndarray, np.ndarray]:
        """Advance both rails over the step begun by `begin_step` with forces (n, 2, 3) on the rail."""
        if not (self._fused_open and self._synced):
            raise FlexibleRailError("HeadRailWindow.commit without begin_step")
        f = np.ascontiguousarray(forces, dtype=float).reshape(self.n_wheelsets, 2, 3)
        p = self._plan
        if not commit_packed_head(p.table_f, p.r, p.residual, p.a, p.b, p.z, p.g, p.previous, p.element,
                                  p.weights, p.rows, p.element2, p.weights2, p.rows2, f, self.free,
                                  self.compliance, self.last_displacement, self.last_velocity, p.loads,
                                  p.g_new, p.g_new_f):
            raise FlexibleRailError(f"non-finite rail force at the contacts: {f.reshape(-1)}")
        return self._committed(f)

    def commit_and_begin(self, forces: np.ndarray, next_positions: np.ndarray) -> None:
        """`commit` and `begin_step` of the next step in one compiled call (``RailWindow``'s contract)."""
        if not (self._fused_open and self._synced):
            self.commit(forces)
            self.begin_step(next_positions)
            return
        p = self._plan
        code = commit_predict_packed_head(
            p.table_f, p.d_u, p.d_v, p.q_re, p.q_im, p.v_re, p.v_im, p.element_rows, p.twist_rows, p.residual,
            p.a, p.b, p.z, p.g, p.r, p.previous, p.has_previous, p.element, p.weights, p.rows, p.element2,
            p.weights2, p.rows2, forces, self.free, self.compliance, self.last_displacement,
            self.last_velocity, p.loads, p.g_new, p.g_new_f, p.z_re, p.z_im, self.last_forces,
            self._committed_positions, self.positions, next_positions, self.origin, self.length, self._x,
            p.element_length, p.n_elements, self.time_step, self.twist_sign)
        self._fused_outcome(code, forces, next_positions)

    def set_static(self, positions, forces) -> np.ndarray:
        """Both rails in static equilibrium under constant forces (n, 2, 3) (F_y, F_z, T) [N, N m] (or
        (n, 2, 2) without torques) at the contact positions (n, 2) [m]; returns the static (u_y, u_z, phi)
        (n, 2, 3) at them."""
        s = np.asarray(positions, dtype=float).reshape(self.n_wheelsets, 2)
        f = np.asarray(forces, dtype=float)
        if f.shape == (self.n_wheelsets, 2, 2):
            f = np.concatenate([f, np.zeros((self.n_wheelsets, 2, 1))], axis=2)
        if f.shape != (self.n_wheelsets, 2, 3) or not np.all(np.isfinite(f)):
            raise ValueError(f"forces must be finite with shape ({self.n_wheelsets}, 2, 3) [N, N, N m], "
                             f"got {f.shape}")
        x = self._coordinates_ring(s)
        self._fused_open = False
        self._synced = False
        self._adopted = False
        p = self._plan
        n = self.n_wheelsets
        out = np.zeros((n, 2, 3))
        for side, rail in enumerate(self.modal):
            rail.reset()
            element = np.empty(n, dtype=np.int64)
            weights = np.empty((n, 4))
            hermite_locate(x[side], p.element_length, p.n_elements, element, weights)
            twist = self._twist_weights(x[side], element)
            for unit, name in enumerate(("lateral", "vertical")):
                block = rail._blocks[name]
                rows = [rail._element_rows[name][element]]
                point_weights = [weights]
                loads = [f[:, side, unit]]
                blocks = [rail._residual[name]]
                elements = [element]
                if name == "vertical":
                    rows.append(rail._element_rows["torsional"][element])
                    point_weights.append(twist)
                    loads.append(f[:, side, 2])
                    blocks.append(rail._residual["torsional"])
                    elements.append(element)
                stacked = np.empty((len(rows) * n, block.table.shape[1]), dtype=complex)
                weighted_rows(block.table, np.concatenate(rows), np.concatenate(point_weights), stacked)
                r = block.n_coordinates
                load = np.concatenate(loads)
                block.g = stacked[:, :r].T @ load
                block.z = -block.g / block.mu  # z' = mu z + g = 0
                residual = np.concatenate([np.einsum("pk,pkl,pl->p", w, b[e], w)
                                           for w, b, e in zip(point_weights, blocks, elements, strict=True)])
                response = (stacked[:, r: 2 * r] @ block.z).real + residual * load
                rail._residual_previous[name] = residual * load
                out[:, side, unit] = response[:n]
                if name == "vertical":
                    out[:, side, 2] = response[n:]
        self.last_forces[:] = f
        return out

    def _twist_weights(self, x: np.ndarray, element: np.ndarray) -> np.ndarray:
        h = self._plan.element_length
        xi = x / h - element
        w = np.zeros((len(x), 4))
        w[:, 0] = (1.0 - xi) * (1.0 - 2.0 * xi)
        w[:, 1] = 4.0 * xi * (1.0 - xi)
        w[:, 2] = xi * (2.0 * xi - 1.0)
        return self.twist_sign * w

    def _coordinates_ring(self, s: np.ndarray) -> np.ndarray:
        x = np.zeros((2, self.n_wheelsets))
        if not window_coordinates(s, self.origin, self.length, x):
            raise FlexibleRailError(f"non-finite wheel contact position on the flexible rail: {s}")
        return x

    def displacement_velocity(self, positions):
        raise NotImplementedError("HeadRailWindow is step-compliant only (contact.model's implicit solve)")

    def apply_forces(self, positions, forces) -> None:
        raise NotImplementedError("HeadRailWindow is step-compliant only (contact.model's implicit solve)")
