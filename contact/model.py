"""Contact model: all wheel-rail contacts of a vehicle as one object, its options and the rail interfaces.

Owns ``ContactModel`` (the tables, the options and the latest evaluation's results around the compiled
kernels of ``contact.kernels``), ``WheelsetLayout`` (where the wheelsets' coordinates are in the ODE2
vector), ``CouplingOptions`` (how the contact is coupled to the integrator) and the rail interfaces
``RailInterface``/``StepCompliantRail``/``RigidRail``.  Exudyn-free: the model takes plain arrays
(``evaluate(q, qd, qref)``); ``vehicle_models.contact_adapter`` attaches it to an Exudyn system.

Rail interface: the kernel takes, per contact point, the rail displacement and velocity in the track
frame (``rail_motion``) and reports the contact forces, from which the reaction on the rail follows.
The rigid rail (``RigidRail``) is zero motion and ignores forces: the kernel is called once per
evaluation.  A flexible rail (``track_models.flexible_rail.FlexibleRail``) is *step-compliant*
(``StepCompliantRail``): over one time step its end-of-step motion at the wheels is an affine function
of the end-of-step forces on it, u = u_free + G_u F, v = v_free + G_v F (trapezoidal rule of the modal
rail, ``track_models.modal.ModalRail.predict``), and every evaluation solves the contact forces and the
rail motion together (``contact.kernels.flexible_contact_kernel``): the rail stays inside the implicit
integration (DESIGN Sec. 7: holding the rail or the force constant over a step is unstable).  How the
rail motion enters the contact is stated in ``contact.kernels``.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from contact import fastsim as _fastsim
from contact import friction as _friction
from contact import transient as _transient
from contact.head_kernels import head_contact_kernel, head_rail_forces, lever_tables
from contact.kernels import (
    C_ANGLE,
    C_FX,
    C_FY,
    C_MZ,
    C_N,
    C_PEN,
    C_RAIL_Y,
    C_S,
    C_TY,
    C_TZ,
    CONTACT_FIELDS,
    F_CHI,
    F_DDY,
    F_DT,
    F_DY0,
    F_G,
    F_MU,
    F_POLACH_A,
    F_POLACH_B,
    F_RAIL_DS,
    F_RAIL_OFFSET,
    F_RAIL_S0,
    F_RELAX,
    F_TAPING,
    F_TRACK_DS,
    F_TRACK_S0,
    I_UPDATE_CREEP,
    N_CONTACT_FIELDS,
    N_FPAR,
    N_SOUT,
    N_WHEELSET_FIELDS,
    NODE_ROTATION_VECTOR,
    NODE_RXYZ,
    O_CONVERGED,
    O_ITERATIONS,
    O_RESIDUAL,
    W_SPEED,
    contact_kernel,
    flexible_contact_kernel,
)
from contact.step_kernels import rail_step_boundary, rim_elastic_motion, state_changed
from contact.tables import ContactTables, TrackTable, rail_profile_table
from quantities import array, choice, integer, nonnegative, number, positive

logger = logging.getLogger(__name__)

__all__ = [
    "CouplingOptions",
    "CREEP_UPDATES",
    "INTEGRATORS",
    "DEFAULT_NORMAL_DAMPING",
    "RailInterface",
    "StepCompliantRail",
    "RigidRail",
    "WheelsetLayout",
    "ContactModel",
]

#: Hunt-Crossley normal contact damping chi [s/m], N = k delta^1.5 (1 + chi d(delta)/dt) (Hunt &
#: Crossley 1975, J. Appl. Mech. 42:440).  Linearised at a static wheel load Q0 ~ 62 kN (delta ~ 80 um,
#: tangent stiffness 1.5 Q0 / delta ~ 1.2e9 N/m) with half a wheelset (770 kg) on it, chi = 1.5 s/m is a
#: damping ratio of ~0.05 (c = chi Q0 ~ 9e4 N s/m), or in Hunt & Crossley's reading a restitution
#: coefficient e = 1 - 2 chi v / 3 = 0.9 at an impact speed v = 0.1 m/s.  Not from the paper (UM's KIK
#: model has its own damping, unpublished): a modelling choice, see ContactModel.
DEFAULT_NORMAL_DAMPING = 1.5


#: ``CouplingOptions.creep_update`` schemes: FASTSIM once per step, or in every residual evaluation.
CREEP_UPDATES = ("per_step", "residual")
#: ``CouplingOptions.integrator`` choices.
INTEGRATORS = ("generalized_alpha", "trapezoidal")


@dataclass(frozen=True)
class CouplingOptions:
    """How the contact is coupled to the integrator (not what is simulated).

    time_step : float  Integration time step [s] (paper Sec. 3.2: 7e-5 s, 1 mm at 50 km/h).
    creep_update : str  "per_step" (default): FASTSIM once per step at the step's first residual (the
        predicted state) and the creep forces held over its Newton iterations; "residual": FASTSIM in
        every residual evaluation (fully implicit).  The normal contact is always evaluated in every
        residual (DESIGN Sec. 7).  Measured with the B-type car (bench/vehicle.py and the report of
        issue #4): both schemes stable; steady curving R = 300 m at 60 km/h identical to 0.02 %; a
        139 Hz, 20 um rail irregularity gives wheel-load, lateral and longitudinal creep-force
        fluctuations that differ by 0.2 %, 0.6 % and 1.2 % rms; "per_step" needs ~30 % fewer Newton
        iterations in curves and ~25 % less wall time.  Measured again for the default (issue 10,
        2026-12-17, per_step against residual, all 8 wheels, tread + flange): on the default scenario
        (rigid, R = 300 m, 60 m), the paper's R = 300 m alignment on rigid track (160 m) and the default
        alignment on flexible track with and without random irregularity, creep forces 0.11-0.74 % RMS
        apart (0.2-1.2 % of their dynamic part; the worst single wheel 3.6 %, a lateral force of ~1 kN),
        friction power 0.04-0.14 %, wheel loads 0.07-0.58 %; inner-rail wear per one-third-octave band
        from 30 mm to 1 m within 0.16 dB on rigid track and 0.29 dB on rough flexible track (on smooth
        flexible track 0.3 dB from 79 mm up, 1-3 dB in the 32-63 mm bands whose level lies 65-72 dB
        below the sleeper-passing band); "per_step" 1.18 against 2.43 Newton iterations per step in the
        curve and 5-7 % / 38 % less CPU time per step (tangent / R = 300 m, bench/vehicle.py).  On a
        flexible rail the creep forces are always solved together with the rail motion in the
        evaluations that run FASTSIM (every one with "residual", the step's first with "per_step";
        ``flexible_contact_kernel``).
    integrator : str  "generalized_alpha" (Chung & Hulbert 1993, numerical damping set by
        ``spectral_radius``) or "trapezoidal" (Newmark beta = 1/4, gamma = 1/2: no numerical damping).
    spectral_radius : float  rho_inf of the generalized-alpha method, in [0, 1] [-].
    newton_absolute_tolerance : float  Newton convergence when the residual norm per coordinate
        (Exudyn ``absoluteTolerance``) falls below this force [N]; 1 N is 1.6e-5 of a wheel load
        (steady curving forces agree to 1e-5 with 0.1 N).
    newton_relative_tolerance : float  Relative residual reduction that also ends the iteration [-];
        kept tiny so that the absolute (physical) criterion decides.
    newton_max_iterations : int  Newton iterations per step before the step fails [-].
    modified_newton : bool  Reuse the Jacobian over steps (updated on slow convergence).
    newton_contact_tangent : bool  Put an estimate of the wheels' vertical normal-contact stiffness and
        damping into the Newton Jacobian (``vehicle_models.contact_adapter``, "The contact tangent"; the
        residual, hence the solution, is unchanged).  Why: without it the first Newton correction of a
        step moves the wheelset vertically against a Jacobian that has no contact in it, and on flexible
        track the vertical contact force then changes by ~0.6 N per wheelset (damping chi N gamma /
        (beta dt) dominates the stiffness), about the 1 N tolerance: 37 % of the steps needed a second
        iteration (1.37 Newton iterations per step, R = 300 m, bench/vehicle.py), 1.00 with the tangent
        (measured 2026-12-18, wheel loads equal to 0.3 N).
    rail_tolerance : float  A flexible rail's contact solve (``flexible_contact_kernel``) ends when the
        force balance at every wheel, |F_rail + F_wheel|, is below this [N]: 1e-2 N is 1.6e-7 of a
        wheel load and 1 % of the vehicle Newton's tolerance (its residual norm, 1 N), so the inner solve
        adds no noise to it.  (Was 1e-3 N until 2026-12-18: a Newton update takes the imbalance of a
        step's later evaluations, a few 1e-3 N after the wheel's Newton correction, below 1e-3 N only
        with a second update plus a confirming evaluation: 2.73 contact evaluations per solve against
        1.87 at 1e-2 N; the results agree to the solve's tolerance: docs/status.md "Speed".)
    rail_max_iterations : int  Iterations of that solve per evaluation before it is reported as not
        converged [-] (measured: 2.7 on average on tangent track, 3-5 on an R = 300 m curve with flange
        contact, at most 17 there and 25 while a car started at "rest" lands on the rails).
    """

    time_step: float = 7e-5
    creep_update: str = "per_step"
    integrator: str = "generalized_alpha"
    spectral_radius: float = 0.9
    newton_absolute_tolerance: float = 1.0
    newton_relative_tolerance: float = 1e-10
    newton_max_iterations: int = 25
    modified_newton: bool = True
    newton_contact_tangent: bool = True
    rail_tolerance: float = 1e-2
    rail_max_iterations: int = 50

    def __post_init__(self) -> None:
        number("time_step", self.time_step, "s", minimum=0.0, strict_minimum=True, maximum=1e-3)
        choice("creep_update", self.creep_update, CREEP_UPDATES)
        choice("integrator", self.integrator, INTEGRATORS)
        number("spectral_radius", self.spectral_radius, minimum=0.0, maximum=1.0)
        positive("newton_absolute_tolerance", self.newton_absolute_tolerance, "N")
        positive("newton_relative_tolerance", self.newton_relative_tolerance)
        positive("rail_tolerance", self.rail_tolerance, "N")
        integer("newton_max_iterations", self.newton_max_iterations, minimum=1)
        integer("rail_max_iterations", self.rail_max_iterations, minimum=1)


@runtime_checkable
class RailInterface(Protocol):
    """The rail as the contact sees it (rigid now; ``track_models.DiscreteTrack`` later).

    ``positions`` is an array (n, 2) of (arc length s [m], side 0 left / 1 right) per contact point.
    """

    is_rigid: bool

    def displacement_velocity(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rail displacement u [m] and velocity v [m/s] at the contact points, track frame, (n, 3) each."""
        ...

    def apply_forces(self, positions: np.ndarray, forces: np.ndarray) -> None:
        """Forces ON THE RAIL at the contact points, track frame (x, y, z), (n, 3) [N]."""
        ...


@runtime_checkable
class StepCompliantRail(RailInterface, Protocol):
    """A rail whose end-of-step motion at the wheels is affine in the end-of-step forces on it.

    Arrays per side (0 left, 1 right) over the n_ws wheels on that rail, filled by ``begin_step``:
    ``free`` (2, 4, n_ws): u_y, u_z [m], v_y, v_z [m/s] without contact force; ``compliance``
    (2, 4, n_ws, n_ws): du_y/dF_y, du_z/dF_z [m/N], dv_y/dF_y, dv_z/dF_z [m/(s N)] (cross terms between
    the wheels of one rail included).  ``time_step`` [s] is the step they are predicted over.
    """

    step_compliant: bool
    time_step: float
    free: np.ndarray
    compliance: np.ndarray

    def begin_step(self, positions: np.ndarray) -> None:
        """Predict the step's response; positions (n_ws, 2): end-of-step contact arc lengths [m]."""
        ...

    def commit(self, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the rail over the step with the converged forces ON THE RAIL (n_ws, 2, 2) [N]."""
        ...


class RigidRail:
    """A rail that neither moves nor deforms: zero displacement and velocity, forces ignored."""

    is_rigid = True

    def displacement_velocity(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = np.asarray(positions).shape[0]
        return np.zeros((n, 3)), np.zeros((n, 3))

    def apply_forces(self, positions: np.ndarray, forces: np.ndarray) -> None:
        return None



@dataclass(frozen=True)
class WheelsetLayout:
    """Where the wheelsets' coordinates are in the ODE2 vector and how to read them.

    index : ndarray (n_ws, 6) int  Global ODE2 indices of each wheelset node.
    kind : ndarray (n_ws,) int  NODE_RXYZ or NODE_ROTATION_VECTOR per wheelset.
    axle_local : ndarray (n_ws, 3)  Body-frame axle direction towards the left wheel [-].
    wheel_radius : ndarray (n_ws,)  Nominal rolling radius r0 [m].
    modal_index : ndarray (n_ws, n_max) int or None  Flexible wheelsets (``vehicle_models.wheelset_ffrf``):
        global ODE2 indices of each wheelset's modal coordinates, -1 padded (a rigid wheelset: all -1);
        None: all rigid.
    rim_basis : ndarray (n_ws, 2, 6, n_max) or None  With modal_index: per wheel (left, right), the
        body-frame displacement of the taping-circle centre on the axle (3) [m] and the rim's small
        rotation (3) [rad] per unit modal coordinate (``vehicle_models.wheelset.WheelsetHandle``).
    """

    index: np.ndarray
    kind: np.ndarray
    axle_local: np.ndarray
    wheel_radius: np.ndarray
    modal_index: np.ndarray | None = None
    rim_basis: np.ndarray | None = None

    def __post_init__(self) -> None:
        index = np.ascontiguousarray(self.index, dtype=np.int64)
        n = index.shape[0] if index.ndim == 2 else -1
        if index.ndim != 2 or index.shape[1] != 6 or n < 1:
            raise ValueError(f"index must have shape (n_wheelsets, 6), got {np.shape(self.index)}")
        kind = np.ascontiguousarray(self.kind, dtype=np.int64).reshape(-1)
        axle = np.ascontiguousarray(self.axle_local, dtype=float).reshape(-1, 3)
        radius = np.ascontiguousarray(self.wheel_radius, dtype=float).reshape(-1)
        if kind.size != n or axle.shape[0] != n or radius.size != n:
            raise ValueError("kind, axle_local and wheel_radius need one entry per wheelset")
        if np.any((kind != NODE_RXYZ) & (kind != NODE_ROTATION_VECTOR)):
            raise ValueError(f"kind must be NODE_RXYZ (0) or NODE_ROTATION_VECTOR (1), got {kind}")
        if np.any(np.abs(np.linalg.norm(axle, axis=1) - 1.0) > 1e-9):
            raise ValueError("axle_local must be unit vectors")
        array("wheel_radius", radius, "m", minimum=0.0, strict_minimum=True, allow_inf=True)
        if (self.modal_index is None) != (self.rim_basis is None):
            raise ValueError("modal_index and rim_basis come together (flexible wheelsets) or not at all")
        if self.modal_index is not None:
            modal = np.ascontiguousarray(self.modal_index, dtype=np.int64)
            basis = np.ascontiguousarray(self.rim_basis, dtype=float)
            if modal.ndim != 2 or modal.shape[0] != n or modal.shape[1] < 1:
                raise ValueError(f"modal_index must have shape (n_wheelsets, n_max), got {modal.shape}")
            if basis.shape != (n, 2, 6, modal.shape[1]) or not np.all(np.isfinite(basis)):
                raise ValueError(f"rim_basis must be finite with shape {(n, 2, 6, modal.shape[1])}, "
                                 f"got {basis.shape}")
            object.__setattr__(self, "modal_index", modal)
            object.__setattr__(self, "rim_basis", basis)
        object.__setattr__(self, "index", index)
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "axle_local", axle)
        object.__setattr__(self, "wheel_radius", radius)

    @property
    def n_wheelsets(self) -> int:
        return self.index.shape[0]

    @property
    def flexible(self) -> bool:
        """Whether any wheelset has modal coordinates."""
        return self.modal_index is not None and bool(np.any(self.modal_index >= 0))


class ContactModel:
    """All wheel-rail contacts of a vehicle: tables, options and the latest evaluation's results.

    Parameters
    ----------
    layout : WheelsetLayout  Coordinates of the wheelsets in the ODE2 vector.
    tables : ContactTables  Per-side lookups with Hertz and Kalker constants.
    track : TrackTable  The alignment sampled for the kernel.
    friction : float  Coefficient of friction mu [-].
    shear_modulus : float  G of wheel and rail steel [Pa].
    options : CouplingOptions  Creep update scheme etc.
    fastsim_nx, fastsim_ny : int  FASTSIM grid [-]. flexibility : str  FASTSIM flexibility option.
    rail_vertical_profile : tuple or None  (s_grid [m], z_left [m], z_right [m]) rail vertical
        profile z_r(s), positive up (interface note), or a ``track_models.irregularity.
        RailVerticalProfile``; resampled to a uniform 1 mm grid, zero outside its range.
    rail : RailInterface  Rail motion at the contacts (RigidRail by default).  A ``StepCompliantRail``
        (``track_models.flexible_rail.FlexibleRail``) is solved together with the contact in every evaluation
        (``flexible_contact_kernel``); then call ``new_step()`` at the start of every time step (it
        predicts the rail's step) and ``commit_step()`` once the step has converged (it advances the
        rail with the converged forces).  ``rail_force`` (n_ws, 2, 2) holds the latest forces on the
        rail, ``rail_statistics`` the solve's iteration counts.
    normal_damping : float or None  Hunt-Crossley damping chi of the normal contact [s/m]
        (default ``DEFAULT_NORMAL_DAMPING``).  Why it is there: without it the wheel-on-contact mode
        (~160 Hz, rigid rail, no other damping) has no damping at all, and at a flange-root contact
        (contact angle 0.4-0.9 rad, R = 300 m at 60 km/h) the saturated creep forces, whose direction
        turns with the contact normal, feed it: the wheel load was measured to grow from 12-150 kN to
        wheel lift within 0.3 s (friction-induced mode coupling; with chi = 1.5 s/m it decays).
    transient_creep : str  "relaxation" (default): creep forces lag the creepage over a relaxation
        length (``contact.transient``); "steady": FASTSIM's steady forces (the model before issue 11).
    relaxation_factor : float or None  Relaxation length / contact semi-axis a [-] (default
        ``contact.transient.DEFAULT_RELAXATION_FACTOR`` = 3 pi / 16, the simplified theory's mean delay).
    friction_law : str  "constant" (default, mu = friction) or "polach" (``contact.friction``: mu falls
        with the creep velocity from mu0 = friction).  polach_a [-], polach_b [s/m]: its parameters
        (default Polach 2005, dry rail).
    rail_head_profile : contact.profiles.Profile or None  The rail profile as laid (inclined), needed
        when the rail takes the forces at its head (a rail with ``head_loaded``, ``track_models.
        head_window``): the contact points' levers about the shear centre (``contact.head_kernels``);
        rail_cant [-] the inclination it is laid with.  Then ``rail_force`` is (n_ws, 2, 3) (F_y, F_z,
        T [N m]).

    After ``evaluate(q, qd, qref)``: ``generalized[i]`` = (force, torque) on wheelset i (global),
    ``contacts[i, side, point, :]`` (CONTACT_FIELDS), ``wheelsets[i, :]`` (WHEELSET_FIELDS).
    """

    def __init__(self, layout: WheelsetLayout, tables: ContactTables, track: TrackTable, friction: float,
                 shear_modulus: float = 8.0e10, options: CouplingOptions | None = None,
                 fastsim_nx: int = 10, fastsim_ny: int = 10, flexibility: str = "weighted",
                 rail_vertical_profile=None, rail: RailInterface | None = None,
                 normal_damping: float | None = None, transient_creep: str = _transient.DEFAULT_TRANSIENT,
                 relaxation_factor: float | None = None, friction_law: str = "constant",
                 polach_a: float = _friction.POLACH_DRY_A, polach_b: float = _friction.POLACH_DRY_B,
                 rail_head_profile=None, rail_cant: float = 0.0):
        if normal_damping is None:
            normal_damping = DEFAULT_NORMAL_DAMPING
        nonnegative("normal_damping", normal_damping, "s/m")
        self.normal_damping = float(normal_damping)
        number("friction", friction, minimum=0.0, strict_minimum=True, maximum=1.0)
        positive("shear_modulus", shear_modulus, "Pa")
        integer("fastsim_nx", fastsim_nx, minimum=2)
        integer("fastsim_ny", fastsim_ny, minimum=2)
        choice("flexibility", flexibility, sorted(_fastsim.FLEXIBILITY_CODES))
        choice("transient_creep", transient_creep, _transient.TRANSIENT_MODELS)
        if relaxation_factor is None:
            relaxation_factor = _transient.DEFAULT_RELAXATION_FACTOR
        positive("relaxation_factor", relaxation_factor)
        choice("friction_law", friction_law, _friction.FRICTION_LAWS)
        number("polach_a", polach_a, minimum=0.0, maximum=1.0)
        nonnegative("polach_b", polach_b, "s/m")
        self.transient_creep = transient_creep
        self.relaxation_factor = float(relaxation_factor)
        self.friction_law = friction_law
        self.polach_a = float(polach_a)
        self.polach_b = float(polach_b)
        self.layout = layout
        self.tables = tables
        self.track = track
        self.friction = float(friction)
        self.shear_modulus = float(shear_modulus)
        self.options = options or CouplingOptions()
        self.nx = int(fastsim_nx)
        self.ny = int(fastsim_ny)
        self.flexibility_code = _fastsim.FLEXIBILITY_CODES[flexibility]
        self.bound_code = _fastsim.BOUND_CODES["parabolic"]
        self.rail = rail if rail is not None else RigidRail()
        if not isinstance(self.rail, RailInterface):
            raise ValueError(f"rail must implement RailInterface, got {type(self.rail).__name__}")
        self.rail_s0, self.rail_ds, self.rail_z = rail_profile_table(rail_vertical_profile)
        n = layout.n_wheelsets
        self.generalized = np.zeros((n, 6))
        self.contacts = np.zeros((n, 2, 2, N_CONTACT_FIELDS))
        self.wheelsets = np.zeros((n, N_WHEELSET_FIELDS))
        self.rail_motion = np.zeros((n, 2, 2, 6))
        self.creep_hold = np.zeros((n, 2, 2, _fastsim.N_OUT))
        self.creep_lag = np.zeros((4 * n, _transient.N_LAG))  # start-of-step lagged forces (no history)
        self.creep_lag[:, _transient.LAG_WEIGHT] = 1.0
        self.s_guess = np.zeros((n, 3))
        self.creep_mode = 0 if self.options.creep_update == "residual" else 1
        self.update_creep = True
        self.evaluations = 0
        self.active = 0
        n_c = 4 * n
        self._work = np.zeros((13, n_c))
        self._fout = np.zeros((n_c, _fastsim.N_OUT))
        self._axes = np.zeros((n_c, 3, 3))
        self._arm = np.zeros((n_c, 3))
        self._scratch = np.zeros(64)
        self.fpar = np.zeros(N_FPAR)
        self.fpar[F_TAPING] = tables.taping_half
        self.fpar[F_RAIL_OFFSET] = tables.rail_offset
        self.fpar[F_DY0] = tables.dy0
        self.fpar[F_DDY] = tables.ddy
        self.fpar[F_TRACK_S0] = track.s0
        self.fpar[F_TRACK_DS] = track.ds
        self.fpar[F_RAIL_S0] = self.rail_s0
        self.fpar[F_RAIL_DS] = self.rail_ds
        self.fpar[F_MU] = self.friction
        self.fpar[F_G] = self.shear_modulus
        self.fpar[F_CHI] = self.normal_damping
        self.fpar[F_DT] = self.options.time_step
        self.fpar[F_RELAX] = self.relaxation_factor if transient_creep == "relaxation" else 0.0
        self.fpar[F_POLACH_A] = self.polach_a
        self.fpar[F_POLACH_B] = self.polach_b
        self.ipar = np.array([self.nx, self.ny, self.flexibility_code, self.bound_code, self.creep_mode, 1,
                              _friction.FRICTION_LAWS.index(friction_law)], dtype=np.int64)
        self._q_cache: np.ndarray | None = None
        self._qd_cache: np.ndarray | None = None
        # step-compliant (flexible) rail: implicit contact-rail solve in every evaluation
        self.compliant = bool(getattr(self.rail, "step_compliant", False))
        #: the rail takes the forces at its head: generalised forces (F_y, F_z, T) per wheel
        self.head_loaded = self.compliant and bool(getattr(self.rail, "head_loaded", False))
        n_force = 3 if self.head_loaded else 2
        self.rail_force = np.zeros((n, 2, n_force))
        if self.head_loaded:
            if rail_head_profile is None:
                raise ValueError("a rail loaded at the head needs rail_head_profile (the rail profile as "
                                 "laid) for the contact points' levers")
            self.head_height = float(self.rail.head_height)
            self.levers = lever_tables(self.tables.data, float(self.tables.ddy), rail_head_profile,
                                       self.head_height, float(rail_cant))
            self._head_work = np.zeros((6, 3, 3))
            self._head_relax = np.zeros((n, 2, 5))
        # flexible wheelsets: the wheels' elastic motion before each evaluation, their forces after it
        self.flexible_wheels = self.layout.flexible
        self.elastic = np.zeros((n if self.flexible_wheels else 0, 2, 12))
        self.rim_forces = np.zeros((n, 2, 9))
        self._rail_positions = np.zeros((n, 2))       # workspace of _predict_rail
        self._rail_commit_forces = np.zeros((n, 2, n_force))  # workspace of commit_step
        self._spar = np.array([self.options.rail_tolerance, float(self.options.rail_max_iterations)])
        self._sout = np.zeros(N_SOUT)
        self._rail_predicted = False   # the rail's step prediction matches the current step
        self._rail_step_open = False   # a step begun by new_step() awaits commit_step()
        #: the rail has a fused commit + next prediction (``RailWindow.commit_and_begin``)
        self._rail_fused = self.compliant and hasattr(self.rail, "commit_and_begin")
        self.rail_statistics = {"solves": 0, "iterations": 0, "max_iterations": 0, "not_converged": 0,
                                "max_residual": 0.0, "steps": 0}
        if self.compliant:
            if not isinstance(self.rail, StepCompliantRail):
                raise ValueError(f"rail {type(self.rail).__name__} says step_compliant but lacks "
                                 f"begin_step/commit/free/compliance/time_step")
            if not math.isclose(float(self.rail.time_step), self.options.time_step, rel_tol=1e-12):
                raise ValueError(f"the rail's time_step {self.rail.time_step!r} s differs from the "
                                 f"coupling's {self.options.time_step!r} s")
            m = 2 * n if self.head_loaded else n  # the head's layout: u_z, phi (track_models.head_kernels)
            if self.rail.free.shape != (2, 4, m) or self.rail.compliance.shape != (2, 4, m, m):
                raise ValueError(f"the rail's free/compliance arrays must be (2, 4, {m}) and "
                                 f"(2, 4, {m}, {m}), got {self.rail.free.shape} and "
                                 f"{self.rail.compliance.shape}")

    def initialise_arc_lengths(self, s) -> None:
        """Newton start values of the wheelsets' arc lengths [m] (e.g. their placed stations)."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.size != self.layout.n_wheelsets:
            raise ValueError(f"need {self.layout.n_wheelsets} arc lengths, got {s.size}")
        self.s_guess[:] = s[:, None]

    def evaluate(self, q: np.ndarray, qd: np.ndarray, qref: np.ndarray) -> int:
        """Evaluate all contacts at the state (q, qd); returns the number of points in contact."""
        self.ipar[I_UPDATE_CREEP] = 1 if self.update_creep else 0
        if self.flexible_wheels:
            rim_elastic_motion(q, qd, self.layout.modal_index, self.layout.rim_basis, self.elastic)
        if self.compliant:
            if not self._rail_predicted:
                self._predict_rail()
            rail = self.rail
            if self.head_loaded:
                self.active = head_contact_kernel(
                    q, qd, qref, self.layout.index, self.layout.kind, self.layout.axle_local,
                    self.layout.wheel_radius,
                    self.tables.data, self.track.data, self.rail_z, self.rail_motion, self.s_guess,
                    self.creep_hold, self.creep_lag, self.fpar, self.ipar, self._work, self._fout, self._axes,
                    self._arm, self._scratch, self.generalized, self.contacts, self.wheelsets,
                    rail.free, rail.compliance, self.rail_force, self._spar, self._sout, self.elastic,
                    self.rim_forces, self.levers, self.head_height, self._head_work, self._head_relax)
            else:
                self.active = flexible_contact_kernel(
                    q, qd, qref, self.layout.index, self.layout.kind, self.layout.axle_local,
                    self.layout.wheel_radius,
                    self.tables.data, self.track.data, self.rail_z, self.rail_motion, self.s_guess,
                    self.creep_hold, self.creep_lag, self.fpar, self.ipar, self._work, self._fout, self._axes,
                    self._arm, self._scratch, self.generalized, self.contacts, self.wheelsets,
                    rail.free, rail.compliance, self.rail_force, self._spar, self._sout, self.elastic,
                    self.rim_forces)
            stats = self.rail_statistics
            iterations = int(self._sout[O_ITERATIONS])
            stats["solves"] += 1
            stats["iterations"] += iterations
            stats["max_iterations"] = max(stats["max_iterations"], iterations)
            stats["max_residual"] = max(stats["max_residual"], float(self._sout[O_RESIDUAL]))
            if self._sout[O_CONVERGED] == 0.0:
                stats["not_converged"] += 1
        else:
            if not self.rail.is_rigid:
                self._update_rail_motion()
            self.active = contact_kernel(
                q, qd, qref, self.layout.index, self.layout.kind, self.layout.axle_local,
                self.layout.wheel_radius,
                self.tables.data, self.track.data, self.rail_z, self.rail_motion, self.s_guess,
                self.creep_hold, self.creep_lag, self.fpar, self.ipar, self._work, self._fout, self._axes,
                self._arm, self._scratch, self.generalized, self.contacts, self.wheelsets, self.elastic,
                self.rim_forces)
        self.update_creep = False
        self.evaluations += 1
        return self.active

    def vertical_contact_tangent(self) -> tuple[np.ndarray, np.ndarray]:
        """(k [N/m], c [N s/m]) per wheelset: the vertical stiffness and damping of its normal contacts
        at the latest evaluation, for the Newton Jacobian (``CouplingOptions.newton_contact_tangent``).

        Per contact point with N > 0: Hertz's tangent 1.5 N / delta and Hunt-Crossley's chi N (at the
        evaluated approach rate the damping is chi k delta^1.5 = chi N / (1 + chi d delta/dt); the rate is
        ~0 at the static state where this is taken), projected on the vertical (cos^2 of the contact
        angle); on a step-compliant rail in series with the rail's one-step vertical compliance at the
        wheel (g_u, g_v: the response of a wheel displacement dz with velocity s dz, s = gamma / (beta
        dt), is dF = (k + c s) dz / (1 + k g_u + c g_v), both terms scaled by the same factor, as in
        ``_rail_force_update``'s Jacobian).  An estimate: the Jacobian is only the direction of Newton's
        correction; the residual stays exact."""
        n = self.layout.n_wheelsets
        k_total = np.zeros(n)
        c_total = np.zeros(n)
        chi = float(self.fpar[F_CHI])
        contacts = self.contacts
        for i in range(n):
            for side in range(2):
                k_side = 0.0
                c_side = 0.0
                for p in range(2):
                    row = contacts[i, side, p]
                    normal, delta = float(row[C_N]), float(row[C_PEN])
                    if normal <= 0.0 or delta <= 0.0:
                        continue
                    vertical = math.cos(float(row[C_ANGLE])) ** 2
                    k_side += 1.5 * normal / delta * vertical
                    c_side += chi * normal * vertical
                if self.compliant and (k_side > 0.0 or c_side > 0.0):
                    g_u = float(self.rail.compliance[side, 1, i, i])
                    g_v = float(self.rail.compliance[side, 3, i, i])
                    series = 1.0 + k_side * g_u + c_side * g_v
                    k_side /= series
                    c_side /= series
                k_total[i] += k_side
                c_total[i] += c_side
        return k_total, c_total

    @property
    def rail_solve_converged(self) -> bool:
        """Whether the latest evaluation's contact-rail solve converged (True on a rigid rail)."""
        return not self.compliant or self._sout[O_CONVERGED] != 0.0

    @property
    def rail_solve_residual(self) -> float:
        """Largest force imbalance |F_rail + F_wheel| of the latest contact-rail solve [N]."""
        return float(self._sout[O_RESIDUAL])

    def _predict_rail(self) -> None:
        """The rail's step prediction at the wheels' end-of-step positions: the latest contact arc
        lengths advanced by the wheelset speed over one step (the contact point of either wheel moves
        along the centre-line coordinate at the wheelset centre's forward speed)."""
        positions = self._rail_positions  # no per-step allocation (the rail copies what it keeps)
        np.multiply(self.wheelsets[:, W_SPEED, None], self.options.time_step, out=positions)
        np.add(self.s_guess[:, 0:2], positions, out=positions)
        self.rail.begin_step(positions)
        self._rail_predicted = True

    def set_rail_forces(self, forces) -> None:
        """Start values of the forces ON THE RAIL (n_ws, 2, 2) [N] (e.g. the static wheel loads); on a
        rail loaded at the head (n_ws, 2, 3) with the torques [N m], or (n_ws, 2, 2) for zero torques."""
        f = np.asarray(forces, dtype=float)
        if self.head_loaded and f.ndim == 3 and f.shape[2] == 2:
            f = np.concatenate([f, np.zeros(f.shape[:2] + (1,))], axis=2)
        if f.shape != self.rail_force.shape or not np.all(np.isfinite(f)):
            raise ValueError(f"rail forces must be finite with shape {self.rail_force.shape}, got {f.shape}")
        self.rail_force[:] = f

    def rail_contact_forces(self) -> np.ndarray:
        """Forces ON THE RAIL (F_y, F_z) per wheel of the latest evaluation, (n_ws, 2, 2) [N]
        (minus the track-frame contact forces on the wheel, both points summed)."""
        return -self.contacts[:, :, :, C_TY:C_TZ + 1].sum(axis=2)

    def commit_step(self) -> bool:
        """Advance a step-compliant rail over the step begun by ``new_step`` with the forces of the
        latest (converged) evaluation; returns whether a step was committed (False on a rigid rail or
        when no step is open, e.g. at the solver's initial post-step call)."""
        if not (self.compliant and self._rail_step_open):
            return False
        forces = self._rail_commit_forces  # rail_contact_forces() without the per-step allocation
        positions = self._rail_positions   # the next step's prediction positions (_predict_rail's)
        rail_step_boundary(self.contacts, self.s_guess, self.wheelsets, self.options.time_step, forces,
                           positions)
        if self.head_loaded:
            head_rail_forces(self.contacts, self.levers, self.fpar, forces)
        if self._rail_fused:  # commit and the next step's prediction in one call
            self.rail.commit_and_begin(forces, positions)
            self._rail_predicted = True
        else:
            self.rail.commit(forces)
            self._rail_predicted = False  # the next evaluation belongs to the next step
        self._rail_step_open = False
        self.rail_statistics["steps"] += 1
        return True

    def evaluate_if_changed(self, q: np.ndarray, qd: np.ndarray, qref: np.ndarray) -> bool:
        """``evaluate`` only if (q, qd) differ from the last evaluated state (one residual = one
        evaluation however many loads ask); returns True if it evaluated."""
        if self._q_cache is None or self._q_cache.shape != q.shape:
            self._q_cache = np.full(q.shape, np.nan)
            self._qd_cache = np.full(q.shape, np.nan)
        if state_changed(q, qd, self._q_cache, self._qd_cache):
            self.evaluate(q, qd, qref)
            return True
        return False

    def new_step(self) -> None:
        """Mark the start of a time step (per-step creep update recomputes FASTSIM once; a step-compliant
        rail predicts the step).  With non-steady creep the lag state advances to the forces of the
        latest evaluation: the converged end of the previous step (the time loop's post-step evaluates
        it), so a step that is retried must not call new_step again."""
        if self.fpar[F_RELAX] > 0.0 and self.evaluations > 0:
            _transient.commit_lag(self.contacts.reshape(-1, N_CONTACT_FIELDS), self.creep_lag, C_N, C_FX,
                                  C_FY, C_MZ, C_RAIL_Y)
        self.update_creep = True
        if self._q_cache is not None:
            self._q_cache[:] = np.nan  # the step's first residual must be evaluated afresh
        if self.compliant:
            if self._rail_step_open:
                raise RuntimeError("ContactModel.new_step: the previous step was not committed "
                                   "(call commit_step() after every converged step)")
            if not self._rail_predicted:  # else commit_step predicted it (the same positions)
                self._predict_rail()
            self._rail_step_open = True

    def _update_rail_motion(self) -> None:
        positions = np.empty((self.layout.n_wheelsets * 4, 2))
        positions[:, 0] = self.contacts[:, :, :, C_S].reshape(-1)
        positions[:, 1] = np.tile(np.repeat([0.0, 1.0], 2), self.layout.n_wheelsets)
        u, v = self.rail.displacement_velocity(positions)
        self.rail_motion[..., :3] = np.asarray(u).reshape(self.rail_motion[..., :3].shape)
        self.rail_motion[..., 3:] = np.asarray(v).reshape(self.rail_motion[..., 3:].shape)

    def field(self, name: str) -> np.ndarray:
        """A CONTACT_FIELDS column of the latest evaluation, shape (n_ws, 2 sides, 2 points)."""
        try:
            j = CONTACT_FIELDS.index(name)
        except ValueError:
            raise ValueError(f"unknown contact field {name!r}; known: {', '.join(CONTACT_FIELDS)}") from None
        return self.contacts[..., j]
