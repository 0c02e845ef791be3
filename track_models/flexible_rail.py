"""The flexible, discretely supported rails under the car: two modal rails coupled implicitly to the contact.

Why (paper Sec. 4.2, Remark 4): a wheel rolling over a rail on discrete fasteners meets a support
stiffness that varies with the sleeper period d_f, so the wheel-rail force is excited at the
sleeper-passing frequency v/d_f (23.1 Hz at 50 km/h and 0.6 m) and its harmonics, which excite the
track resonances that the paper holds responsible for corrugation.  That needs the flexible,
discretely supported rail inside the time loop, which this module provides.

Model
-----
* One ``track_models.DiscreteTrack`` per rail (the paper's short-sleeper slab track: the fasteners act
  on a rigid base, so the two rails are uncoupled, Sec. 3.3 and ``track_models.discrete``), with the
  scenario's section, spacing and fastener stiffness/damping, hinged ends, and the radius of that rail's
  axis in the circular curve, R - b0 for the inner and R + b0 for the outer rail (b0 = 0.75 m, half the
  rail-centre distance 1.5 m of ``track_models.alignment``).  A DiscreteTrack has one radius, so the
  tangent and transition parts of the alignment get the circular curve's radius too; the curvature
  terms change the rail receptance by a median 1e-5 and at most 1.6 % at metro radii
  (``track_models.discrete`` docstring), far below the other approximations here.
* Each rail is reduced to ``ModalRail.from_track(track, f_max)`` (modes up to f_max, static correction of
  the truncated modes, and the FULL modal damping matrix: the modal model's author measured diagonal
  modal damping to be wrong by up to ~100 % with the fasteners' dampers, ``track_models.modal``).
* Rail coordinate of a contact: ``x = s - origin`` with s the wheel's contact arc length ON THE TRACK
  CENTRE LINE (``contact.kernels`` C_S, the projection of the wheel's taping-line point).  The reading
  chosen: the sleepers are radial and spaced d_f along the centre line, so both rails see exactly the
  paper's sleeper-passing frequency v/d_f (Sec. 4.2).  The rail's own arc length is (1 -/+ b0/R) times
  the centre-line one, so mapping s one to one onto the beam coordinate stretches the inner rail's
  beam by 1/(1 - b0/R) and compresses the outer one: 0.25 % at R = 300 m, which shifts bending
  frequencies by about twice that (0.5 %), and 0 on tangent track.  (The exact alternative, each rail
  with its own arc length, would give the two rails passing frequencies 0.5 % apart and sleepers that
  are not radial; both differences are below the resolution of a 1 s spectrum, 1 Hz.)
* Length: the rail covers the wheels' whole path, from the rear wheelset's placement to the leading
  wheelset's last position, plus ``margin`` at each end (default 10 m), so the hinged ends stay far
  outside the wheels' path: the static deflection line of a wheel load decays as exp(-x/L0) with
  L0 = (4 EI / (k_z/d_f))^(1/4) = 0.8 m for CHN60 at 40 MN/m, i.e. to 4e-6 at 10 m.  Cost: the
  modal model of one 60 m rail (modes to 2.5 kHz) takes ~6 s to build and ~0.1 GB, both growing with
  the square of the length (modes and mesh grow with it).  ``track_models.rail_window.RailWindow``
  (the default, ``track.rail_model = "window"``) replaces the whole path by a ring of whole bays under
  the car, whose cost and memory do not depend on the alignment; this full-length rail stays as the
  reference (``track.rail_model = "full"``).

Coupling (DESIGN Sec. 7: a staggered rail coupling is unstable)
--------------------------------------------------------------
Per time step, ``begin_step(positions)`` (pre-step) asks each ``ModalRail.predict`` (through its
array-writing form ``ModalRail.predict_into``, the same numbers without the per-call checks) for the
end-of-step response at the wheels' end-of-step positions as an affine function of the end-of-step
forces ON THE RAIL, u = u_free + G_u F, v = v_free + G_v F, per direction (lateral y | vertical z, which
are independent blocks of the curved-beam model) with the full 4 x 4 cross-compliance between the four
wheels on a rail.  Inside every residual evaluation of the vehicle's implicit integrator the contact
(``contact.model.ContactModel.evaluate``) solves the contact forces together with this relation
(``contact.kernels.flexible_contact_kernel``), and ``commit(forces)`` (post-step, once per converged
step) advances each rail with ``ModalRail.step`` -- the trapezoidal rule, consistent with the
prediction.

Conventions: track frame of the contact, y to the left, z up (DESIGN Sec. 4); forces ON THE RAIL (a
wheel load is a negative F_z); arrays indexed [wheelset, side (0 left, 1 right), direction (0 lateral y,
1 vertical z)].  The rail's torsion is not loaded here: the contact forces act on the beam axis (the
height offsets between shear centre, fastener and contact point are not modelled, as in the paper's
beam model, ``track_models.discrete``); ``track_models.head_window.HeadRailWindow``
(``track.rail_contact_point = "head"``) puts them at the head and loads the torsion.  There is no
longitudinal rail motion.

The support (spacing, fastener stiffness and damping, radius) is a ``track_models.params.TrackParams``
(``FlexibleRailParams.support``; ``FlexibleRailParams.from_track`` builds the params from one). This
module imports nothing above ``track_models``: the contact model sees it only through the rail
interface; its run-time failures are ``FlexibleRailError``.
"""
from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass

import numpy as np

import quantities as q
from track_models.discrete import DiscreteTrack
from track_models.modal import ModalRail
from track_models.params import TrackParams
from track_models.sections import RailSection

logger = logging.getLogger(__name__)

__all__ = ["FlexibleRailParams", "FlexibleRail", "FlexibleRailError", "HALF_RAIL_DISTANCE",
           "DEFAULT_MARGIN", "DEFAULT_MAX_FREQUENCY"]

#: Half the distance between the two rails' centres b0 [m] (track_models.alignment: rail-centre
#: distance = gauge + 0.065 m = 1.500 m for standard gauge).
HALF_RAIL_DISTANCE = 0.75
#: Rail beyond the wheels' path at each end [m] (module docstring: decay length 0.8 m).
DEFAULT_MARGIN = 10.0
#: Highest rail mode kept [Hz] (DESIGN Sec. 7's measured pattern: modes below 2.5 kHz).
DEFAULT_MAX_FREQUENCY = 2500.0
#: Rail length above which the build logs a warning [m] (modal model ~0.1 GB per 60 m rail, growing with
#: the square of the length: modes and mesh dofs both grow with it).
LONG_RAIL = 150.0
_DIRECTIONS = ("lateral", "vertical")
#: Longest time step of the rail integration [s] (as the scenario's solver.time_step).
MAX_TIME_STEP = 1e-3


class FlexibleRailError(RuntimeError):
    """The flexible rails cannot go on: a wheel contact outside the rails, a non-finite contact force on
    them, or a step committed that was not begun."""


@dataclass(frozen=True)
class FlexibleRailParams:
    """What the two flexible rails are: section, support, curve and the stretch of track they cover.

    section : track_models.sections.RailSection  Rail cross-section.
    sleeper_spacing : float  Fastener spacing d_f along the track centre line [m] (module docstring).
    kz, cz : float  Vertical fastener stiffness [N/m] and damping [N s/m] per rail support.
    ky, cy : float  Lateral fastener stiffness [N/m] and damping [N s/m] per rail support.
    radius : float  Radius of the track centre line in the circular curve [m]; math.inf for tangent.
    direction : str  "left" (the left rail is the inner one) or "right".
    s_start, s_end : float  Range of centre-line arc lengths the wheels' contacts use [m].
    margin : float  Rail beyond that range at each end [m].
    max_frequency : float  Highest rail mode kept [Hz].
    time_step : float  Integration time step [s].
    half_rail_distance : float  b0, half the distance between the rail centres [m].

    The support fields are checked as a ``TrackParams`` (``support``); ValueError (ParameterError) names
    the value.
    """

    section: object
    sleeper_spacing: float
    kz: float
    cz: float
    ky: float
    cy: float
    radius: float
    direction: str
    s_start: float
    s_end: float
    margin: float = DEFAULT_MARGIN
    max_frequency: float = DEFAULT_MAX_FREQUENCY
    time_step: float = 7e-5
    half_rail_distance: float = HALF_RAIL_DISTANCE

    def __post_init__(self) -> None:
        if not isinstance(self.section, RailSection):
            raise ValueError(f"section must be a track_models.sections.RailSection, got {self.section!r}")
        support = self.support  # checks spacing, fasteners and radius (TrackParams.__post_init__)
        q.choice("direction", self.direction, ("left", "right"))
        q.finite("s_start", self.s_start, "m")
        q.finite("s_end", self.s_end, "m")
        if not self.s_end > self.s_start:
            raise ValueError(f"s_end must exceed s_start, got s_start={self.s_start!r} m, "
                             f"s_end={self.s_end!r} m")
        q.positive("margin", self.margin, "m")
        q.positive("max_frequency", self.max_frequency, "Hz")
        q.number("time_step", self.time_step, "s", minimum=0.0, strict_minimum=True, maximum=MAX_TIME_STEP)
        b0 = q.positive("half_rail_distance", self.half_rail_distance, "m")
        if not support.radius > b0:
            raise ValueError(f"radius must exceed half_rail_distance {b0:g} m, got {self.radius!r} m")

    @classmethod
    def from_track(cls, section: RailSection, track: TrackParams, direction: str, s_start: float,
                   s_end: float, **options) -> FlexibleRailParams:
        """The rails on the support `track` (spacing, fasteners, centre-line radius of a TrackParams).

        options : margin, max_frequency, time_step, half_rail_distance (defaults as the fields).
        """
        return cls(section=section, sleeper_spacing=track.sleeper_spacing, kz=track.kz, cz=track.cz,
                   ky=track.ky, cy=track.cy, radius=track.radius, direction=direction, s_start=s_start,
                   s_end=s_end, **options)

    @property
    def support(self) -> TrackParams:
        """The support as a ``TrackParams`` (radius: the track centre line's) [-]."""
        return TrackParams(sleeper_spacing=self.sleeper_spacing, kz=self.kz, cz=self.cz, ky=self.ky,
                           cy=self.cy, radius=self.radius)

    @property
    def rail_radii(self) -> tuple[float, float]:
        """Radius of the left and the right rail's axis [m]: R - b0 inner, R + b0 outer (inf on tangent)."""
        if math.isinf(self.radius):
            return math.inf, math.inf
        inner, outer = self.radius - self.half_rail_distance, self.radius + self.half_rail_distance
        return (inner, outer) if self.direction == "left" else (outer, inner)

    @property
    def origin(self) -> float:
        """Centre-line arc length of the rail coordinate x = 0 (the first hinged end) [m]."""
        return self.s_start - self.margin

    @property
    def n_bays(self) -> int:
        """Bays of each rail: enough to cover s_start - margin .. s_end + margin [-]."""
        length = self.s_end - self.s_start + 2.0 * self.margin
        return max(2, int(math.ceil(length / self.sleeper_spacing - 1e-9)))

    def discrete_tracks(self, n_bays: int | None = None) -> tuple[DiscreteTrack, DiscreteTrack]:
        """The two ``track_models.DiscreteTrack`` (left, right) of `n_bays` bays (default ``n_bays``) [-]."""
        bays = self.n_bays if n_bays is None else q.integer("n_bays", n_bays, minimum=2)
        return tuple(DiscreteTrack(section=self.section, sleeper_spacing=float(self.sleeper_spacing),
                                   n_bays=bays, kz=float(self.kz), cz=float(self.cz),
                                   ky=float(self.ky), cy=float(self.cy), radius=radius,
                                   max_frequency=float(self.max_frequency))
                     for radius in self.rail_radii)


class FlexibleRail:
    """Both rails of the track as flexible, discretely supported modal rails (module docstring).

    Implements ``contact.model.RailInterface`` and the step-compliance interface the contact model uses
    for the implicit coupling (``step_compliant = True``): ``begin_step``, the arrays ``free`` and
    ``compliance``, and ``commit``.

    Parameters
    ----------
    params : FlexibleRailParams  The rails.
    n_wheelsets : int  Wheelsets running on the rails [-] (4 for the car).
    n_bays : int or None  Bays of each rail (default ``params.n_bays``, the whole path; a window of the
        rail that follows the car, ``track_models.rail_window.RailWindow``, gives its own).

    Attributes after ``begin_step``
    -------------------------------
    free : ndarray (2 sides, 4, n_ws)  End-of-step rail response at each wheel without contact force:
        rows u_y [m], u_z [m], v_y [m/s], v_z [m/s] (track frame).
    compliance : ndarray (2 sides, 4, n_ws, n_ws)  Its change per unit end-of-step force on the rail in
        the matching direction at each wheel: rows du_y/dF_y, du_z/dF_z [m/N], dv_y/dF_y, dv_z/dF_z
        [m/(s N)].
    """

    is_rigid = False
    step_compliant = True

    def __init__(self, params: FlexibleRailParams, n_wheelsets: int = 4, n_bays: int | None = None):
        if not isinstance(params, FlexibleRailParams):
            raise ValueError(f"params must be FlexibleRailParams, got {type(params).__name__}")
        q.integer("n_wheelsets", n_wheelsets, minimum=1)
        self.params = params
        self.n_wheelsets = int(n_wheelsets)
        self.time_step = float(params.time_step)
        self.tracks = params.discrete_tracks(n_bays)
        self.length = float(self.tracks[0].length)
        if self.length > LONG_RAIL:
            logger.warning("FlexibleRail: %.0f m rails; memory and mode computation grow with the square of "
                           "the length (~0.1 GB and ~6 s per 60 m rail, ~1 GB per 200 m rail)", self.length)
        self.modal = self._modal_rails(float(params.max_frequency))
        self.origin = float(params.origin)
        n = self.n_wheelsets
        self.free = np.zeros((2, 4, n))
        self.compliance = np.zeros((2, 4, n, n))
        self.positions = np.full((n, 2), np.nan)  # centre-line s of the wheels for the open step [m]
        self.last_forces = np.zeros((n, 2, 2))
        self.last_displacement = np.zeros((n, 2, 2))
        self.last_velocity = np.zeros((n, 2, 2))
        self._committed_positions = np.full((n, 2), np.nan)
        self._x_predicted = None  # the wheels' rail coordinates of the open prediction (begin_step)
        logger.info("FlexibleRail: %d bays of %.3f m from s=%.2f m (L=%.1f m), radii %s, %s modes",
                    self.tracks[0].n_bays, params.sleeper_spacing, self.origin, self.length,
                    params.rail_radii,
                    [m.n_modes for m in self.modal])

    def _modal_rails(self, f_max: float) -> tuple[ModalRail, ModalRail]:
        """The (left, right) modal rails of ``tracks``: modes to f_max [Hz], static correction, full
        modal damping."""
        first = ModalRail.from_track(self.tracks[0], f_max, static_correction=True, damping="full")
        if self.tracks[1] == self.tracks[0]:  # tangent track: the same rail twice, own integrator state
            return first, copy.deepcopy(first)
        return first, ModalRail.from_track(self.tracks[1], f_max, static_correction=True, damping="full")

    # -- geometry ---------------------------------------------------------------------------------
    @property
    def s_range(self) -> tuple[float, float]:
        """Centre-line arc lengths of the two hinged ends [m]."""
        return self.origin, self.origin + self.length

    def rail_coordinate(self, s) -> np.ndarray:
        """Beam coordinate x = s - origin of centre-line arc lengths s [m] (module docstring)."""
        return np.asarray(s, dtype=float) - self.origin

    def _coordinates(self, positions: np.ndarray) -> np.ndarray:
        x = self.rail_coordinate(positions)
        if not (np.all(np.isfinite(x)) and x.min() >= 0.0 and x.max() <= self.length):
            lo, hi = self.s_range
            bad = positions.reshape(-1)[np.argmax(~((x >= 0.0) & (x <= self.length)).reshape(-1))]
            raise FlexibleRailError(f"a wheel contact at s={bad:.3f} m is outside the flexible rail "
                                    f"[{lo:.2f}, {hi:.2f}] m (track.rail_length_margin too small?)")
        return x

    # -- step-compliance interface (contact.model.ContactModel) -------------------------------------
    def begin_step(self, positions) -> None:
        """Predict the end-of-step response at the wheels (fills ``free`` and ``compliance``).

        positions : array_like (n_ws, 2)  Centre-line arc lengths of each wheelset's left and right wheel
            contact at the END of the step [m].
        """
        s = np.asarray(positions, dtype=float).reshape(self.n_wheelsets, 2)
        x = self._coordinates(s)
        dt = self.time_step
        self._x_predicted = None
        sides = (np.ascontiguousarray(x[:, 0]), np.ascontiguousarray(x[:, 1]))
        for side, rail in enumerate(self.modal):  # ModalRail.predict, "both", into the arrays
            rail.predict_into(dt, sides[side], self.free[side], self.compliance[side])
        self.positions[:] = s
        self._x_predicted = sides  # commit reuses them with this prediction

    def commit(self, forces) -> tuple[np.ndarray, np.ndarray]:
        """Advance both rails over the open step with the converged end-of-step forces on the rail.

        forces : array_like (n_ws, 2 sides, 2)  (F_y, F_z) on the rail at each wheel [N].
        Returns the end-of-step displacement [m] and velocity [m/s] at the wheels, (n_ws, 2, 2) each.
        """
        f = np.asarray(forces, dtype=float).reshape(self.n_wheelsets, 2, 2)
        if not np.all(np.isfinite(f)):
            raise FlexibleRailError(f"non-finite rail force at the contacts: {f.reshape(-1)}")
        if not np.all(np.isfinite(self.positions)):
            raise FlexibleRailError("FlexibleRail.commit without begin_step")
        sides = self._x_predicted
        if sides is None:  # no prediction for this step (e.g. right after set_static): the modes' response
            x = self._coordinates(self.positions)
            sides = (np.ascontiguousarray(x[:, 0]), np.ascontiguousarray(x[:, 1]))
        for side, rail in enumerate(self.modal):  # ModalRail.step, "both", into the arrays; the response
            # at the wheels is begin_step's exact prediction u = u_free + G F at the same positions
            prediction = None if self._x_predicted is None else (self.free[side], self.compliance[side])
            rail.step_into(self.time_step, sides[side], f[:, side, :], self.last_displacement[:, side, :],
                           self.last_velocity[:, side, :], prediction=prediction)
        self._x_predicted = None
        self.last_forces[:] = f
        self._committed_positions[:] = self.positions
        return self.last_displacement.copy(), self.last_velocity.copy()

    def set_static(self, positions, forces) -> np.ndarray:
        """Put both rails into static equilibrium under constant forces (a "steady" start).

        positions : array_like (n_ws, 2)  Centre-line arc lengths of the wheel contacts [m].
        forces : array_like (n_ws, 2, 2)  (F_y, F_z) on the rail [N] (a wheel load is a negative F_z).
        Returns the static displacement at the wheels (n_ws, 2, 2) [m] (u_y, u_z).
        """
        s = np.asarray(positions, dtype=float).reshape(self.n_wheelsets, 2)
        f = np.asarray(forces, dtype=float).reshape(self.n_wheelsets, 2, 2)
        x = self._coordinates(s)
        out = np.empty((self.n_wheelsets, 2, 2))
        for side, rail in enumerate(self.modal):
            rail.set_static(x[:, side], np.ascontiguousarray(f[:, side, :]), "both")
            # a step under the same constant forces stays in equilibrium: its end state is the static one
            p = rail.predict(self.time_step, x[:, side], "both")
            u = p.displacement_free + p.displacement_compliance @ f[:, side, :].reshape(-1)
            out[:, side, :] = u.reshape(-1, 2)
        self._x_predicted = None
        self.last_forces[:] = f
        self.last_displacement[:] = out
        self.last_velocity[:] = 0.0
        self._committed_positions[:] = s
        self.positions[:] = s
        return out

    # -- RailInterface -------------------------------------------------------------------------------
    def displacement_velocity(self, positions) -> tuple[np.ndarray, np.ndarray]:
        """Committed rail displacement [m] and velocity [m/s] at contact points, track frame, (n, 3) each.

        positions : array_like (n, 2)  (centre-line arc length s [m], side 0 left / 1 right).
        At the last committed load points the full response (modes + static correction); elsewhere the
        modal part (the truncated modes' static response is local to the loads, track_models.modal).
        """
        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        side = p[:, 1].astype(int)
        if np.any((side != 0) & (side != 1)) or np.any(p[:, 1] != side):
            raise ValueError(f"positions[:, 1] must be the side 0 (left) or 1 (right), got {p[:, 1]}")
        x = self._coordinates(p[:, 0])
        u = np.zeros((p.shape[0], 3))
        v = np.zeros((p.shape[0], 3))
        for k, rail in enumerate(self.modal):
            rows = np.flatnonzero(side == k)
            if rows.size == 0:
                continue
            q, qd = rail.modal_coordinates()
            for d, name in enumerate(_DIRECTIONS):
                shapes = rail.shapes(x[rows], name)
                u[rows, 1 + d] = shapes @ q
                v[rows, 1 + d] = shapes @ qd
            for r in rows:
                match = np.flatnonzero(np.abs(self._committed_positions[:, k] - p[r, 0]) < 1e-9)
                if match.size:
                    u[r, 1:] = self.last_displacement[match[0], k]
                    v[r, 1:] = self.last_velocity[match[0], k]
        return u, v

    def apply_forces(self, positions, forces) -> None:
        """Advance both rails by one time step with forces ON THE RAIL at contact points (RailInterface).

        positions : array_like (n, 2)  (s [m], side). forces : array_like (n, 3)  (F_x, F_y, F_z) [N],
        track frame, at the end of the step; F_x is not carried (no longitudinal rail motion).  Points
        of one side at the same s (a wheel's tread and flange contact) are summed.
        """
        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        f = np.asarray(forces, dtype=float).reshape(-1, 3)
        if f.shape[0] != p.shape[0]:
            raise ValueError(f"need one force per position, got {f.shape[0]} forces for {p.shape[0]} "
                             f"positions")
        if not np.all(np.isfinite(f)):
            raise ValueError(f"forces must be finite [N], got {f}")
        for k, rail in enumerate(self.modal):
            rows = np.flatnonzero(p[:, 1] == k)
            if rows.size == 0:
                rail.step(self.time_step, np.array([0.5 * self.length]), np.zeros((1, 2)), "both")
                continue
            s_unique, index = np.unique(p[rows, 0], return_inverse=True)
            load = np.zeros((s_unique.size, 2))
            np.add.at(load, index, f[rows, 1:])
            rail.step(self.time_step, self._coordinates(s_unique), load, "both")

    # -- reporting ----------------------------------------------------------------------------------
    def static_compliance(self, x: float, response_x=None, side: int = 0,
                          direction: str = "vertical") -> np.ndarray:
        """FE static compliance [m/N] of one rail (``DiscreteTrack.receptance`` at 0 Hz).

        x : float  Force position, beam coordinate [m]. response_x : array_like or None  Response
        positions [m] (default x). side : int  0 left, 1 right rail. direction : str  "vertical" or
        "lateral".
        """
        if side not in (0, 1):
            raise ValueError(f"side must be 0 (left) or 1 (right), got {side!r}")
        return np.real(self.tracks[side].receptance([0.0], x, direction,
                                                    response_x=[x] if response_x is None else response_x))[0]
