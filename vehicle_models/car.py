"""Exudyn model of a four-axle bogie car (1 car body, 2 bogie frames, 4 wheelsets; 6 DOF each).

``build_car(mbs, params, alignment, s0, speed)`` places the car on a ``track_models.alignment``
track with its suspension statically preloaded, and returns a ``CarModel`` holding every Exudyn
index. Wheel-rail contact is NOT part of this module: the coupling adds contact forces to the
wheelset markers (``CarModel.wheelsets[i].marker``). ``add_linear_support`` holds the wheelsets on
the rails with linear springs for eigenvalue and static checks.

Modelling choices (measured in Exudyn 1.13.6, see the report of issue #4):

* Nodes: rotation-vector nodes (``exu.NodeType.RotationRotationVector``, Lie-group integration
  in the generalized-alpha solver), for all 7 bodies. Measured for one free wheelset spinning at
  33 rad/s and yawing at 3 rad/s (0.3 s, dt = 7e-5 s): rotation vector 2.8 us/step, Rxyz with the
  axle as third axis 6.7 us, Euler parameters 7.3 us, all three agreeing to 1e-6; plain Rxyz
  (spin as second angle) 8.3 us and wrong (axle drifted 1e-5 out of the horizontal plane, a spurious
  yaw rate) as DESIGN Sec. 7 warns. Rxyz with the axle third is singular when the axle points along
  the global x axis (heading +-90 deg); rotation vectors have no such limit. For the whole car on
  the linear support the three node types cost the same, ~25 us/step.
* Suspension elements are ``ObjectConnectorRigidBodySpringDamper`` with marker 0 on the bogie
  frame (primary: frame -> wheelset, secondary: frame -> body): forces act in the frame of
  marker 0, so the spin of a wheelset (marker 1, a point on the axle axis) does not enter.
* Preload: every spring's ``offset`` is set so that the car is in vertical equilibrium on level
  track in the placed configuration (static deflection d = F / k, listed in
  ``CarModel.static_deflections``); the free lengths are intrinsic (level-track, upright), so on
  canted or curved track the suspension deflects further as physics demands.

* Flexible wheelsets (``wheelset_model="flexible"``, issue 12; measured numbers in docs/wheelset_fe.md):
  the calibrated FE wheelset as an ObjectFFRFreducedOrder (``wheelset_ffrf``) on a NodeRigidBodyRotVecLG
  frame node placed as the rigid wheelset (``state`` etc. read the same 6 coordinates); ``BodyHandle.
  modal_node`` / ``rim_basis`` give the contact each wheel's elastic motion. Primary springs on the journal
  sections (MarkerSuperElementRigid; rotational stiffness 0, so its spinning orientation never enters);
  axleboxes in the spinning body as point masses on the axle line (exact: no spin inertia, no centrifugal
  load); the gearbox-housing share a non-rotating body on a revolute joint at the gear section, pitch held
  by a torque-reaction spring to the bogie. Exudyn 1.13.6: connector Jacobians on MarkerSuperElementRigid
  lack the frame-rotation terms (``SolveStatic`` needs ``staticSolver.stabilizerODE2term``); free rolling
  costs ~2.5 ms/step (rigid car 0.04 ms). Axles start undeformed: ``static_modal_coordinates``.

Frames (DESIGN Sec. 4): global x along the first tangent, y left, z up; each body frame x forward,
y left, z up; wheelset body frame y along the axle. Heights are above the top of rail (track plane).

ODE2 coordinate layout (per node, 6 coordinates, in node creation order car body, bogie 1,
bogie 2, wheelsets 1..4; use ``CarModel.coordinate_indices()`` for the global indices after
``mbs.Assemble()`` because other items may own coordinates too):
    q[0:3]   displacement of the body's centre from its reference position (global) [m]
    q[3:6]   rotation vector increment; total rotation = Rodrigues(reference + q) [rad]
    qt[0:3]  velocity of the centre (global) [m/s]
    qt[3:6]  angular velocity in the BODY frame (Lie-group node) [rad/s]
"""
from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass, field, replace

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from exudyn.utilities import RigidBodyInertia
from numba import njit
from scipy.optimize import brentq

import quantities
from contact.kernels import rotation_vector_matrix
from track_models.alignment import Alignment
from vehicle_models.params import STANDARD_GRAVITY, VehicleParams
from vehicle_models.wheelset import WheelsetHandle

logger = logging.getLogger(__name__)

NODE_TYPE = exu.NodeType.RotationRotationVector

#: Linear-support defaults per wheel (add_linear_support): vertical ~ linearised Hertz stiffness of
#: a 60-70 kN wheel load (k = 1.5 N / delta with delta ~ 0.1 mm: ~1e9 N/m, Johnson 1985 Sec. 4.2);
#: lateral and longitudinal 1e8 N/m, an order stiffer than the primary suspension (7.8-10.6 MN/m),
#: standing for the creep forces that hold a rolling wheelset (a stiff-track modal reference).
SUPPORT_VERTICAL_STIFFNESS = 1.0e9  # [N/m]
SUPPORT_HORIZONTAL_STIFFNESS = 1.0e8  # [N/m]
#: ``build_car`` lateral bump-stop options.
BUMP_STOPS = ("symbolic", "python", "off")
#: ``build_car`` wheelset models: rigid bodies, or the FE wheelset as an ObjectFFRFreducedOrder.
WHEELSET_MODELS = ("rigid", "flexible")
#: Flexible wheelset: pitch stiffness of the axle-hung gearbox housing's torque reaction to the bogie
#: frame about the axle [N m/rad] and its damping ratio [-]. [EST] a reaction link of ~10 MN/m at a
#: ~0.7 m arm (k L^2 ~ 5 MN m/rad): with the housing share's pitch inertia about the axle (46.3 kg at
#: 0.538 m, 13.4 kg m^2) its own pitch mode is at sqrt(k / J) / 2 pi = 97 Hz; 5 % damping.
HOUSING_PITCH_STIFFNESS = 5.0e6
HOUSING_PITCH_DAMPING_RATIO = 0.05
#: Radius of gyration of the housing share about its own centre [m] [EST]: a point mass but for a
#: non-singular rigid body (adds m rg^2 = 0.12 kg m^2, 0.015 % of the wheelset's roll inertia).
HOUSING_RADIUS_OF_GYRATION = 0.05


@dataclass(frozen=True)
class BodyHandle:
    """Exudyn indices of one rigid body of the car.

    name : str  "car_body", "bogie1", "bogie2", "wheelset1" .. "wheelset4".
    node : int  Node number (rotation-vector rigid node).
    body : int  Object number (ObjectRigidBody).
    marker : int  MarkerBodyRigid at the centre of gravity (wheelset: axle centre); apply contact
        forces/torques here or add own markers on ``body``.
    reference_position : ndarray  Placed (reference) position of the centre, global [m].
    reference_rotation : ndarray  Placed orientation, 3x3, columns = body axes in global.
    arc_length : float  Arc length of the body's station at placement [m].
    modal_node, rim_basis : flexible wheelsets only (None otherwise): the NodeGenericODE2 of the modal
        coordinates and the (2, 6, n_modes) body-frame wheel motion per unit modal coordinate, as
        ``vehicle_models.wheelset.WheelsetHandle`` documents them. ``node`` is then the floating
        frame (NodeRigidBodyRotVecLG, the same 6 coordinates as a rigid wheelset's node), ``body`` the
        ObjectFFRFreducedOrder, ``marker`` a MarkerNodeRigid at the frame origin (axle centre).
    """

    name: str
    node: int
    body: int
    marker: int
    reference_position: np.ndarray
    reference_rotation: np.ndarray
    arc_length: float
    modal_node: int | None = None
    rim_basis: np.ndarray | None = None


@dataclass(frozen=True)
class WheelsetState:
    """State of the four wheelsets (index 0 = wheelset 1, the leading one), global frame.

    position : ndarray (4, 3)  Axle-centre positions [m].
    velocity : ndarray (4, 3)  Axle-centre velocities [m/s].
    rotation : ndarray (4, 3, 3)  Rotation matrices (columns: wheelset x, y = axle, z in global).
    angular_velocity : ndarray (4, 3)  Angular velocities in global coordinates [rad/s].
    yaw, roll, spin : ndarray (4,)  Angles of R = Rz(yaw) Rx(roll) Ry(spin) [rad] (spin wrapped).
    spin_rate : ndarray (4,)  Angular velocity component about the axle [rad/s].
    """

    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    angular_velocity: np.ndarray
    yaw: np.ndarray
    roll: np.ndarray
    spin: np.ndarray
    spin_rate: np.ndarray


@dataclass(frozen=True)
class TrackRelativeState:
    """Wheelset state in the track frame at each wheelset's arc length.

    arc_length : ndarray (4,)  s of the axle centre's projection [m].
    lateral, vertical : ndarray (4,)  Axle-centre offset from the nominal position (track centre
        line, r0 above the track plane) along track y (left) and z (normal) [m].
    yaw, roll : ndarray (4,)  Wheelset yaw and roll relative to the track frame [rad].
    lateral_velocity, vertical_velocity : ndarray (4,)  Velocity components along track y, z [m/s].
    forward_velocity : ndarray (4,)  Velocity along track x [m/s].
    yaw_rate, roll_rate : ndarray (4,)  Angular velocity about track z and x [rad/s] (absolute).
    spin_rate : ndarray (4,)  Angular velocity about the axle [rad/s].
    """

    arc_length: np.ndarray
    lateral: np.ndarray
    vertical: np.ndarray
    yaw: np.ndarray
    roll: np.ndarray
    lateral_velocity: np.ndarray
    vertical_velocity: np.ndarray
    forward_velocity: np.ndarray
    yaw_rate: np.ndarray
    roll_rate: np.ndarray
    spin_rate: np.ndarray


@njit(cache=True)
def _wheelset_state_kernel(q, qt, reference, index, position, velocity, rotation, omega, angles):
    """Compiled state read-out (Rodrigues + angles) for n wheelsets; fills the output arrays.

    angles[:, 0..3] = yaw, roll, spin, spin rate (definitions in ``WheelsetState``).
    """
    for n in range(index.shape[0]):
        v = np.empty(3)
        for k in range(3):
            position[n, k] = reference[n, k] + q[index[n, k]]
            velocity[n, k] = qt[index[n, k]]
            v[k] = reference[n, 3 + k] + q[index[n, 3 + k]]
        rotation_vector_matrix(v[0], v[1], v[2], rotation[n])  # Rodrigues, the kernels' one copy
        w_local = np.empty(3)
        for k in range(3):
            w_local[k] = qt[index[n, 3 + k]]
        for i in range(3):
            omega[n, i] = rotation[n, i, 0] * w_local[0] + rotation[n, i, 1] * w_local[1] \
                + rotation[n, i, 2] * w_local[2]
        yaw = math.atan2(-rotation[n, 0, 1], rotation[n, 1, 1])
        roll = math.asin(min(1.0, max(-1.0, rotation[n, 2, 1])))
        cy, sy = math.cos(yaw), math.sin(yaw)
        cos_spin = cy * rotation[n, 0, 0] + sy * rotation[n, 1, 0]
        sin_spin = cy * rotation[n, 0, 2] + sy * rotation[n, 1, 2]
        angles[n, 0] = yaw
        angles[n, 1] = roll
        angles[n, 2] = math.atan2(sin_spin, cos_spin)
        angles[n, 3] = w_local[1]


def _yaw_roll_spin(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angles of R = Rz(yaw) Rx(roll) Ry(spin); singular only for an axle pointing vertically."""
    axle = rotation[..., :, 1]
    yaw = np.arctan2(-axle[..., 0], axle[..., 1])
    roll = np.arcsin(np.clip(axle[..., 2], -1.0, 1.0))
    # Ry(spin) = (Rz Rx)^T R: its (0,0) = cos(spin), (0,2) = sin(spin); row 0 of (Rz Rx)^T is the
    # yawed x axis (cos yaw, sin yaw, 0).
    ex = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=-1)
    cos_spin = np.einsum("...i,...i->...", ex, rotation[..., :, 0])
    sin_spin = np.einsum("...i,...i->...", ex, rotation[..., :, 2])
    return yaw, roll, np.arctan2(sin_spin, cos_spin)


@dataclass
class CarModel:
    """Indices and geometry of a car built by ``build_car`` (see the module docstring for frames).

    mbs : exudyn MainSystem the car lives in.
    params : VehicleParams  The parameters it was built from.
    alignment : Alignment  The track it was placed on.
    speed : float  Forward speed at placement [m/s].
    gravity : float  Gravitational acceleration [m/s^2].
    car_body : BodyHandle ; bogies : (BodyHandle, BodyHandle) front, rear ;
    wheelsets : tuple of 4 BodyHandle, front to rear.
    connectors : dict  Connector object numbers by group ("primary", "secondary", "yaw_damper",
        "anti_roll", "bump_stop", "support"; flexible wheelsets also "housing_joint", "housing_pitch").
    static_deflections : dict  Static spring deflections used for the preload [m].
    wheelset_model : str  "rigid" or "flexible" (``build_car``).
    flexible_wheelsets : tuple  Flexible: the four ``wheelset_ffrf.FlexibleWheelsetHandle`` (front to
        rear); rigid: empty.
    housings : tuple  Flexible: the four gearbox-housing shares as BodyHandle (empty if none).
    """

    mbs: object
    params: VehicleParams
    alignment: Alignment
    speed: float
    gravity: float
    car_body: BodyHandle
    bogies: tuple[BodyHandle, BodyHandle]
    wheelsets: tuple[BodyHandle, BodyHandle, BodyHandle, BodyHandle]
    connectors: dict = field(default_factory=dict)
    static_deflections: dict = field(default_factory=dict)
    user_functions: list = field(default_factory=list, repr=False)
    wheelset_model: str = "rigid"
    flexible_wheelsets: tuple = ()
    housings: tuple = ()
    _indices: dict | None = field(default=None, repr=False)
    _reference_cache: np.ndarray | None = field(default=None, repr=False)

    @property
    def bodies(self) -> tuple[BodyHandle, ...]:
        """All 7 bodies: car body, bogie 1, bogie 2, wheelsets 1..4."""
        return (self.car_body, *self.bogies, *self.wheelsets)

    def wheelset_handles(self, axle_local=(0.0, 1.0, 0.0)) -> list[WheelsetHandle]:
        """The contact adapter's ``WheelsetHandle`` of each wheelset (front first).

        Flexible wheelsets carry ``modal_node`` and ``rim_basis`` (``WheelsetHandle``); rigid ones not.
        axle_local : the body-frame axle (y for every wheelset built here).
        """
        return [WheelsetHandle(node=w.node, marker=w.marker, axle_local=tuple(axle_local),
                               wheel_radius=self.params.wheel_radius, name=w.name, modal_node=w.modal_node,
                               rim_basis=w.rim_basis) for w in self.wheelsets]

    @property
    def wheelset_arc_lengths(self) -> np.ndarray:
        """Arc lengths of the four wheelsets at placement [m] (front first)."""
        return np.array([w.arc_length for w in self.wheelsets])

    def coordinate_indices(self) -> dict:
        """Global ODE2 indices of every body after ``mbs.Assemble()``.

        Returns {"car_body": (6,) int array, "bogie1": ..., "wheelsets": (4, 6) int array, ...}.
        """
        if self._indices is None:
            if not self.mbs.systemIsConsistent:
                raise RuntimeError("CarModel.coordinate_indices: call mbs.Assemble() first")
            indices = {b.name: np.asarray(self.mbs.systemData.GetNodeLTGODE2(b.node), dtype=np.intp)
                       for b in self.bodies}
            indices["wheelsets"] = np.stack([indices[w.name] for w in self.wheelsets])
            self._indices = indices
        return self._indices

    def _reference_arrays(self) -> np.ndarray:
        if self._reference_cache is None:
            self._reference_cache = np.stack([
                np.asarray(self.mbs.GetNodeParameter(w.node, "referenceCoordinates"), dtype=float)
                for w in self.wheelsets])
        return self._reference_cache

    def state(self, mbs=None, q=None, qt=None) -> WheelsetState:
        """Wheelset state from the ODE2 vectors (compiled read-out, ~10 us for four wheelsets).

        mbs : exudyn MainSystem or None  Defaults to ``self.mbs``; its current coordinates are read
            as numpy views (``GetODE2Coordinates(copy=False)``).
        q, qt : ndarray or None  ODE2 coordinates and velocities to use instead (same layout), e.g.
            inside a user function.
        """
        mbs = self.mbs if mbs is None else mbs
        index = self.coordinate_indices()["wheelsets"]
        q = mbs.systemData.GetODE2Coordinates(copy=False) if q is None else np.asarray(q, dtype=float)
        qt = mbs.systemData.GetODE2Coordinates_t(copy=False) if qt is None else np.asarray(qt, dtype=float)
        n = index.shape[0]
        position, velocity, omega = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        rotation, angles = np.empty((n, 3, 3)), np.empty((n, 4))
        _wheelset_state_kernel(q, qt, self._reference_arrays(), index, position, velocity, rotation, omega,
                               angles)
        return WheelsetState(position=position, velocity=velocity, rotation=rotation, angular_velocity=omega,
                             yaw=angles[:, 0], roll=angles[:, 1], spin=angles[:, 2], spin_rate=angles[:, 3])

    def track_relative(self, state: WheelsetState | None = None, arc_length=None) -> TrackRelativeState:
        """The wheelset state in the track frame (projection onto the alignment unless given s).

        Numpy code for checks and logging (~0.2 ms with s given, ~0.6 ms with the projection);
        the time loop has its own compiled kinematics (contact.kernels).

        state : WheelsetState or None  Defaults to ``self.state()``.
        arc_length : array (4,) or None  Arc lengths to use [m] (skips the projection).
        """
        state = self.state() if state is None else state
        if arc_length is None:
            arc_length, _ = self.alignment.project(state.position[:, 0], state.position[:, 1])
        arc_length = np.asarray(arc_length, dtype=float)
        origin, frame = self.alignment.frame(arc_length)
        nominal = origin + self.params.wheel_radius * frame[:, :, 2]
        offset = np.einsum("nji,nj->ni", frame, state.position - nominal)
        velocity = np.einsum("nji,nj->ni", frame, state.velocity)
        omega = np.einsum("nji,nj->ni", frame, state.angular_velocity)
        relative = np.einsum("nji,njk->nik", frame, state.rotation)
        yaw, roll, _ = _yaw_roll_spin(relative)
        return TrackRelativeState(arc_length=arc_length, lateral=offset[:, 1], vertical=offset[:, 2],
                                  yaw=yaw, roll=roll, lateral_velocity=velocity[:, 1],
                                  vertical_velocity=velocity[:, 2], forward_velocity=velocity[:, 0],
                                  yaw_rate=omega[:, 2], roll_rate=omega[:, 0], spin_rate=state.spin_rate)

    def wheel_centres(self, state: WheelsetState | None = None) -> np.ndarray:
        """Points on the axle axis at +-b0 (nominal wheel planes), shape (4, 2, 3) [m], side 0 left.

        The wheel's nominal rolling circle (radius r0) lies in the plane through each point normal
        to the axle; the contact adapter starts its profile geometry there.
        """
        state = self.state() if state is None else state
        axle = state.rotation[:, :, 1]
        b0 = self.params.contact_semi_spacing
        return np.stack([state.position + b0 * axle, state.position - b0 * axle], axis=1)

    def body_positions(self, mbs=None) -> np.ndarray:
        """Centre positions of all 7 bodies (car body, bogies, wheelsets), shape (7, 3) [m]."""
        mbs = self.mbs if mbs is None else mbs
        q = mbs.systemData.GetODE2Coordinates(copy=False)
        indices = self.coordinate_indices()
        return np.stack([b.reference_position + q[indices[b.name][:3]] for b in self.bodies])


# --------------------------------------------------------------------------------------------
# placement geometry
# --------------------------------------------------------------------------------------------
def _frame_from(x_axis: np.ndarray, z_hint: np.ndarray) -> np.ndarray:
    """Right-handed rotation with x along x_axis and z as close as possible to z_hint."""
    x = x_axis / np.linalg.norm(x_axis)
    z = z_hint - np.dot(z_hint, x) * x
    z /= np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def _car_stations(params: VehicleParams, alignment: Alignment, s0: float, sink: float):
    """Arc lengths and nominal axle-centre positions of the four wheelsets, and bogie chords.

    Wheelset 1 sits at s0; wheelset 2 at the arc length where the chord to wheelset 1 equals the
    wheelbase; the rear bogie's wheelsets are placed so that the chord between the two bogie
    centres equals the bogie centre distance. So the bogie frames and the body are straight,
    undeflected rigid chords, and the primary and secondary springs start undeformed (apart from
    the relative yaw and roll that a curve or a cant ramp imposes between the bodies).
    """
    r0 = params.wheel_radius
    h_frame = params.bogie_frame.cog_height

    def axle_centre(s: float) -> tuple[np.ndarray, np.ndarray]:
        origin, rotation = alignment.frame(np.array(s))
        return origin + (r0 - sink) * rotation[:, 2], rotation

    def trailing(s_front: float, distance: float, point=None) -> float:
        """Arc length behind s_front whose axle centre is ``distance`` from the front one."""
        p_front = axle_centre(s_front)[0] if point is None else point
        return brentq(lambda s: np.linalg.norm(axle_centre(s)[0] - p_front) - distance,
                      s_front - 1.5 * distance, s_front - 0.5 * distance, xtol=1e-13)

    w = params.wheelbase

    def bogie(s_lead: float):
        s_trail = trailing(s_lead, w)
        (pa, ra), (pb, rb) = axle_centre(s_lead), axle_centre(s_trail)
        frame = _frame_from(pa - pb, ra[:, 2] + rb[:, 2])
        centre = 0.5 * (pa + pb) + (h_frame - r0) * frame[:, 2]
        return (s_lead, s_trail), (pa, pb), (ra, rb), centre, frame

    front = bogie(s0)
    distance = params.bogie_centre_distance
    s_mid = 0.5 * sum(front[0])

    def chord_error(s_lead: float) -> float:
        return np.linalg.norm(bogie(s_lead)[3] - front[3]) - distance

    s_rear_lead = brentq(chord_error, s_mid - 1.5 * distance + 0.5 * w, s_mid - 0.5 * distance + 0.5 * w,
                         xtol=1e-12)
    rear = bogie(s_rear_lead)
    return front, rear


def _rigid_body(mbs, name, mass, inertia, position, rotation, velocity, angular_velocity, gravity):
    inertia_object = RigidBodyInertia(mass=mass, inertiaTensor=np.diag(inertia))
    created = mbs.CreateRigidBody(
        name=name,
        referencePosition=list(map(float, position)),
        referenceRotationMatrix=np.asarray(rotation, dtype=float),
        initialVelocity=list(map(float, velocity)),
        initialAngularVelocity=list(map(float, angular_velocity)),
        inertia=inertia_object,
        gravity=[0.0, 0.0, -gravity],
        nodeType=NODE_TYPE,
        returnDict=True,
    )
    return created["nodeNumber"], created["bodyNumber"]


def _marker(mbs, body, position=(0.0, 0.0, 0.0), rotation=None) -> int:
    position = [float(v) for v in position]
    if rotation is None:
        return mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=position))
    frame = exu.HT(rotation=np.asarray(rotation), translation=position)
    return mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localHT=frame))


def _spring(mbs, markers, stiffness6, damping6, offset6=(0.0,) * 6, user_function=0, name="") -> int:
    return mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
        name=name,
        markerNumbers=list(markers),
        stiffness=np.diag(np.asarray(stiffness6, dtype=float)).tolist(),
        damping=np.diag(np.asarray(damping6, dtype=float)).tolist(),
        offset=[float(v) for v in offset6],
        springForceTorqueUserFunction=user_function,
        visualization=eii.VObjectConnectorRigidBodySpringDamper(show=False),
    ))


# --------------------------------------------------------------------------------------------
# flexible wheelsets (issue 12)
# --------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=4)
def _flexible_wheelset_model(mass: float, inertia: tuple, wheel_radius: float, max_frequency: float,
                             include_motor: bool = False):
    """(WheelsetFE, NonRotatingMass, point cloud) of the car's flexible wheelset, cached per parameter set.

    The FE wheelset (``wheelset_fe``, tread radius = r0) calibrated to the parameter set's rigid
    wheelset (mass, roll, spin, yaw); the axleboxes stay in the spinning body (point masses on the
    axle line: no spin inertia, no centrifugal load), the gearbox-housing share is split off
    (``wheelset_ffrf.split_rotating``). The modes are computed once for the four wheelsets.
    """
    from vehicle_models.wheelset_fe import WheelGeometry, WheelsetFE, WheelsetFEParams, calibrated
    from vehicle_models.wheelset_ffrf import split_rotating, symmetric_point_cloud

    base = WheelsetFEParams(wheel=replace(WheelGeometry(), tread_radius=wheel_radius))
    params, achieved = calibrated(mass, inertia, base)
    got = np.array([achieved["mass"], achieved["roll"], achieved["spin"], achieved["yaw"]])
    want = np.array([mass, *inertia])
    if np.max(np.abs(got / want - 1.0)) > 1e-6:
        raise ValueError(f"the FE wheelset cannot be calibrated to mass {mass} kg and (roll, spin, yaw) "
                         f"{inertia} kg m^2: reached {got.tolist()}")
    rotating, rest = split_rotating(params, keep_axleboxes=True)
    fe = WheelsetFE(rotating, include_motor=include_motor)  # the rotor's reflected inertia at the gear
    return fe, rest, symmetric_point_cloud(fe, max_frequency)


def _flexible_wheelset(mbs, name, model, max_frequency, position, rotation, velocity, omega, spin, gravity,
                       taping_half, arc_length):
    """The FFRF wheelset placed as the rigid one, and its housing share; returns (BodyHandle, flex, housing).

    Frame node NodeRigidBodyRotVecLG at the axle centre, body axes ``rotation``, velocity ``velocity``,
    angular velocity ``omega + spin`` (global). The housing share (non-rotating, off the axle line)
    is a rigid body on a revolute joint (spin free) at the axle section of the gear (material points);
    its pitch about the axle is held by ``_housing_pitch_spring``. housing = None or
    (BodyHandle, joint object number).
    """
    from vehicle_models.wheelset_ffrf import add_flexible_wheelset, add_point_set_marker

    fe, rest, cloud = model
    flex = add_flexible_wheelset(mbs, fe, position=position, rotation_matrix=rotation, velocity=velocity,
                                 angular_velocity=omega + spin, max_frequency=max_frequency, gravity=gravity,
                                 name=name, keep_axleboxes=True, cloud=cloud)
    handle = BodyHandle(name, flex.frame_node, flex.body, flex.marker, np.asarray(position, dtype=float),
                        np.asarray(rotation, dtype=float), arc_length, modal_node=flex.modal_node,
                        rim_basis=flex.rim_basis(taping_half))
    if rest.housing_mass <= 0.0:
        return handle, flex, None
    offset = np.asarray(rest.housing_position, dtype=float)  # body frame (forward, gear y, 0)
    centre = position + rotation @ offset
    j = rest.housing_mass * HOUSING_RADIUS_OF_GYRATION ** 2
    node, body = _rigid_body(mbs, f"{name}_housing", rest.housing_mass, (j, j, j), centre, rotation,
                             velocity + np.cross(omega, rotation @ offset), omega, gravity)
    gear = add_point_set_marker(mbs, flex, "gear")
    on_axle = _marker(mbs, body, (-offset[0], 0.0, -offset[2]))  # the gear point on the axle line
    joint = mbs.AddObject(eii.ObjectJointGeneric(
        name=f"{name}_housing_bearing", markerNumbers=[on_axle, gear], constrainedAxes=[1, 1, 1, 1, 0, 1],
        visualization=eii.VObjectJointGeneric(show=False)))
    housing = BodyHandle(f"{name}_housing", node, body, _marker(mbs, body), centre, np.asarray(rotation),
                         arc_length)
    return handle, flex, (housing, joint)


def _journal_marker(mbs, flex, side: float, b1: float) -> int:
    """MarkerSuperElementRigid on the journal section of ``side`` (+1 left); checks it sits at y = +-b1.

    The primary springs are translational (rotational stiffness 0) and act in the bogie marker's frame,
    so the marker's orientation (which spins with the axle) never enters their force; the force acts
    on the five material points of the journal section, i.e. it bends the axle as the axleboxes do.
    """
    from vehicle_models.wheelset_ffrf import add_point_set_marker

    point_set = "journal_left" if side > 0 else "journal_right"
    y = float(np.mean(flex.reference_positions[flex.point_sets[point_set], 1]))
    if abs(y - side * b1) > 1e-6:
        raise ValueError(f"the FE axle's {point_set} is at y = {y} m, the primary springs at {side * b1} m: "
                         "the axle profile must put the journal centres at the axlebox spacing")
    return add_point_set_marker(mbs, flex, point_set)


def _housing_pitch_spring(mbs, bogie: BodyHandle, housing: BodyHandle, wheelset: BodyHandle,
                          gravity: float) -> int:
    """Torque reaction of the housing share to the bogie frame: a pitch spring about the axle.

    Rotational stiffness about the housing's y (the axle) only, HOUSING_PITCH_STIFFNESS, damping
    ratio HOUSING_PITCH_DAMPING_RATIO on the pitch inertia about the axle; preloaded with the
    housing's gravity moment about the axle in the placed state, so the housing starts in equilibrium.
    The reaction torque acts on the bogie frame (as the real reaction link); no force.
    """
    mass = housing.reference_position - wheelset.reference_position  # lever from the axle centre
    axle = wheelset.reference_rotation[:, 1]
    lever = mass - np.dot(mass, axle) * axle
    m = mbs.GetObjectParameter(housing.body, "mass")
    moment = float(np.dot(np.cross(lever, np.array([0.0, 0.0, -m * gravity])), axle))
    pitch_inertia = m * (float(lever @ lever) + HOUSING_RADIUS_OF_GYRATION ** 2)
    k = HOUSING_PITCH_STIFFNESS
    c = 2.0 * HOUSING_PITCH_DAMPING_RATIO * math.sqrt(k * pitch_inertia)
    local = bogie.reference_rotation.T @ (housing.reference_position - bogie.reference_position)
    m_frame = _marker(mbs, bogie.body, local,
                      rotation=bogie.reference_rotation.T @ housing.reference_rotation)
    m_housing = _marker(mbs, housing.body)
    # f = K (delta - offset) acts as -f on the housing: offset = -moment / k balances its weight
    return _spring(mbs, (m_frame, m_housing), (0, 0, 0, 0, k, 0), (0, 0, 0, 0, c, 0),
                   (0, 0, 0, 0, -moment / k, 0), name=f"housing_pitch_{wheelset.name}")


def bump_stop_force(lateral_displacement: float, clearance: float, stiffness: float) -> float:
    """Lateral bump-stop force law: 0 within +-clearance, linear stiffness beyond it [N].

    lateral_displacement : float  Body-bogie lateral displacement [m] (joint frame y).
    clearance : float  Free travel [m]. stiffness : float  Stiffness beyond the clearance [N/m].
    Returned in the connector's spring-force convention f = k (y - ...), i.e. the force on the
    body is -f.
    """
    excess = abs(lateral_displacement) - clearance
    return math.copysign(stiffness * excess, lateral_displacement) if excess > 0.0 else 0.0


def _bump_stop_user_function(mbs, clearance: float, stiffness: float, symbolic: bool):
    """Spring-force-torque user function of the lateral bump stop (law: ``bump_stop_force``).

    symbolic=True returns an Exudyn symbolic user function (C++ expression tree, measured 2x
    cheaper a step than the Python function); keep the returned object alive with the model.
    """
    if not symbolic:
        def user_function(mbs, t, item_number, displacement, rotation, velocity, angular_velocity,
                          stiffness_matrix, damping_matrix, rotation_j0, rotation_j1, offset):
            return [0.0, bump_stop_force(displacement[1], clearance, stiffness), 0.0, 0.0, 0.0, 0.0]

        return user_function
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exu.symbolic

    def symbolic_law(mbs, t, item_number, displacement, rotation, velocity, angular_velocity,
                     stiffness_matrix, damping_matrix, rotation_j0, rotation_j1, offset):
        y = displacement[1]
        force = stiffness * esym.sign(y) * esym.max(esym.abs(y) - clearance, 0.0)
        return [0.0, force, 0.0, 0.0, 0.0, 0.0]

    return CreateSymbolicUserFunction(mbs, symbolic_law, "springForceTorqueUserFunction",
                                      itemTypeName="ObjectConnectorRigidBodySpringDamper")


# --------------------------------------------------------------------------------------------
# builder
# --------------------------------------------------------------------------------------------
def build_car(mbs, params: VehicleParams, alignment: Alignment, s0: float, speed: float,
              gravity: float = STANDARD_GRAVITY, static_penetration: float = 0.0,
              bump_stops: str = "symbolic", wheelset_model: str = "rigid",
              wheelset_max_frequency: float = 1000.0, wheelset_motor_inertia: bool = False) -> CarModel:
    """Build the car in ``mbs`` on ``alignment`` with its LEADING WHEELSET at arc length s0.

    mbs : exudyn MainSystem  System to add the items to (not assembled here).
    params : VehicleParams  Vehicle parameter set (with its load case).
    alignment : Alignment  Track alignment (positions, heading, cant).
    s0 : float  Arc length of wheelset 1 (the front of the running gear) [m]; the other wheelsets
        follow at smaller s (``CarModel.wheelset_arc_lengths``).
    speed : float  Forward speed [m/s], >= 0; initial velocities: axle centres v along the track
        tangent, bogie frames and car body v along their own x axis (their centres lie on chords),
        yaw rates v*kappa, cant roll rates v*dphi/ds, wheel spin omega = v / r0 about the axle.
    gravity : float  Gravitational acceleration [m/s^2], > 0.
    static_penetration : float  Lowers the whole car along the track normal [m] (e.g. the Hertz
        approach at the static wheel load) so an elastic contact starts loaded; 0: the axle
        centres are exactly r0 above the track plane.
    bump_stops : str  Lateral bump stops (inactive within the clearance): "symbolic" (Exudyn
        symbolic user function, default), "python" (Python user function, ~2x the cost) or "off".
    wheelset_model : str  "rigid" (default: rigid bodies, unchanged) or "flexible": each wheelset is
        the FE wheelset (``wheelset_fe``, calibrated to the parameter set's mass and inertia) as an
        ObjectFFRFreducedOrder (``wheelset_ffrf``), placed as the rigid one (same frame node type,
        frame, velocity and spin), see ``_flexible_wheelset``.
    wheelset_max_frequency : float  Flexible: free-free elastic modes kept, below this [Hz], > 0.
    wheelset_motor_inertia : bool  Flexible: each axle driven, the motor rotor's reflected inertia at its
        gear (``WheelsetFEParams.motor_reflected_inertia``, an ESTIMATE; not in the rigid wheelset).
    Returns a CarModel. Raises ValueError for bad input.
    """
    if not isinstance(params, VehicleParams):
        raise ValueError(f"params must be VehicleParams, got {type(params).__name__}")
    if not isinstance(alignment, Alignment):
        raise ValueError(f"alignment must be a track_models Alignment, got {type(alignment).__name__}")
    quantities.finite("s0", s0, "m")
    quantities.nonnegative("speed", speed, "m/s")
    quantities.positive("gravity", gravity, "m/s^2")
    quantities.number("static_penetration", static_penetration, "m", minimum=0.0, maximum=0.01,
                      strict_maximum=True)
    quantities.choice("bump_stops", bump_stops, BUMP_STOPS)
    quantities.choice("wheelset_model", wheelset_model, WHEELSET_MODELS)
    quantities.positive("wheelset_max_frequency", wheelset_max_frequency, "Hz")
    flexible_model = None
    if wheelset_model == "flexible":
        ws_params = params.wheelset
        flexible_model = _flexible_wheelset_model(float(ws_params.mass), tuple(map(float, ws_params.inertia)),
                                                  float(params.wheel_radius), float(wheelset_max_frequency),
                                                  bool(wheelset_motor_inertia))

    p = params
    r0 = p.wheel_radius
    h_frame, h_body, h_sec = p.bogie_frame.cog_height, p.car_body.cog_height, p.secondary.height
    if not h_frame < h_body:
        raise ValueError("car body CoG must be above the bogie frame CoG")
    front, rear = _car_stations(p, alignment, float(s0), float(static_penetration))
    body_frame = _frame_from(front[3] - rear[3], front[4][:, 2] + rear[4][:, 2])
    body_centre = 0.5 * (front[3] + rear[3]) + (h_body - h_frame) * body_frame[:, 2]
    s_body = 0.5 * (front[0][1] + rear[0][0])

    def angular_velocity(s: float) -> np.ndarray:
        # heading rate v*kappa about global z, cant rate about the track x axis (roll by -phi)
        kappa = float(alignment.curvature(s))
        ds = 1e-3
        dphi = float(alignment.cant_angle(s + ds) - alignment.cant_angle(s - ds)) / (2 * ds)
        _, rotation = alignment.frame(np.array(s))
        return speed * (kappa * np.array([0.0, 0.0, 1.0]) - dphi * rotation[:, 0])

    g = gravity
    node, body = _rigid_body(mbs, "car_body", p.car_body.mass, p.car_body.inertia, body_centre, body_frame,
                             speed * body_frame[:, 0], angular_velocity(s_body), g)
    car_body = BodyHandle("car_body", node, body, _marker(mbs, body), body_centre, body_frame, s_body)

    bogies, wheelsets, flexible, housings = [], [], [], []
    for j, (stations, axle_centres, track_frames, centre, frame) in enumerate((front, rear)):
        s_bogie = 0.5 * (stations[0] + stations[1])
        node, body = _rigid_body(mbs, f"bogie{j + 1}", p.bogie_frame.mass, p.bogie_frame.inertia, centre,
                                 frame, speed * frame[:, 0], angular_velocity(s_bogie), g)
        bogies.append(BodyHandle(f"bogie{j + 1}", node, body, _marker(mbs, body), centre, frame, s_bogie))
        for k in range(2):
            number = 2 * j + k + 1
            track = track_frames[k]
            # wheelset parallel to its bogie in yaw (stiff primary), rolled with the track
            ws_frame = _frame_from(frame[:, 0] - np.dot(frame[:, 0], track[:, 2]) * track[:, 2], track[:, 2])
            spin = speed / r0 * ws_frame[:, 1]
            # steady curving: the axle centre moves along the track tangent, while the wheelset
            # keeps the bogie's yaw (angle of attack), so its velocity is v * track x, not v * x_w
            if flexible_model is None:
                node, body = _rigid_body(mbs, f"wheelset{number}", p.wheelset.mass, p.wheelset.inertia,
                                         axle_centres[k], ws_frame, speed * track[:, 0],
                                         angular_velocity(stations[k]) + spin, g)
                wheelsets.append(BodyHandle(f"wheelset{number}", node, body, _marker(mbs, body),
                                            axle_centres[k], ws_frame, float(stations[k])))
                continue
            handle, flex, housing = _flexible_wheelset(
                mbs, f"wheelset{number}", flexible_model, float(wheelset_max_frequency), axle_centres[k],
                ws_frame, speed * track[:, 0], angular_velocity(stations[k]), spin, g,
                p.contact_semi_spacing, float(stations[k]))
            wheelsets.append(handle)
            flexible.append(flex)
            housings.append(housing)

    connectors = {key: [] for key in ("primary", "secondary", "yaw_damper", "anti_roll", "bump_stop")}
    if flexible:
        connectors.update(housing_joint=[h[1] for h in housings if h is not None], housing_pitch=[])
    keep_alive: list = []
    # Static loads on level track (intrinsic free lengths; module docstring).
    load_primary = (p.car_body.mass / 8.0 + p.bogie_frame.mass / 4.0) * g  # per axlebox [N]
    load_secondary = p.car_body.mass * g / 4.0  # per air spring [N]
    k1, c1 = p.primary.stiffness, p.primary.damping
    k2 = p.secondary.stiffness
    b1, b2 = p.primary.lateral_semi_spacing, p.secondary.lateral_semi_spacing
    by = p.secondary.yaw_damper_semi_spacing
    half_w, half_a = p.wheelbase / 2.0, p.bogie_centre_distance / 2.0

    for j, bogie in enumerate(bogies):
        for k in range(2):
            ws = wheelsets[2 * j + k]
            x_local = half_w if k == 0 else -half_w
            for side in (1.0, -1.0):
                # Connector force f = K (delta - offset) acts as -f on marker 1 (the wheelset):
                # offset_z = -F/k pushes the wheelset down and the frame up by F.
                m_frame = _marker(mbs, bogie.body, (x_local, side * b1, r0 - h_frame))
                if flexible:  # at the journal: material points of the axle, not the floating frame
                    m_ws = _journal_marker(mbs, flexible[2 * j + k], side, b1)
                else:
                    m_ws = _marker(mbs, ws.body, (0.0, side * b1, 0.0))
                connectors["primary"].append(_spring(
                    mbs, (m_frame, m_ws), (*k1, 0, 0, 0), (*c1, 0, 0, 0),
                    (0.0, 0.0, -load_primary / k1[2], 0, 0, 0), name=f"primary_{ws.name}_{'LR'[side < 0]}"))
            if flexible and housings[2 * j + k] is not None:
                connectors["housing_pitch"].append(_housing_pitch_spring(mbs, bogie, housings[2 * j + k][0],
                                                                         ws, g))
        x_body = half_a if j == 0 else -half_a
        for side in (1.0, -1.0):
            m_frame = _marker(mbs, bogie.body, (0.0, side * b2, h_sec - h_frame))
            m_body = _marker(mbs, car_body.body, (x_body, side * b2, h_sec - h_body))
            connectors["secondary"].append(_spring(
                mbs, (m_frame, m_body), (*k2, 0, 0, 0),
                (0.0, p.secondary.lateral_damping, p.secondary.vertical_damping, 0, 0, 0),
                (0.0, 0.0, load_secondary / k2[2], 0, 0, 0),
                name=f"air_spring_{bogie.name}_{'LR'[side < 0]}"))
            if p.secondary.yaw_damping > 0.0:
                m_frame = _marker(mbs, bogie.body, (0.0, side * by, h_sec - h_frame))
                m_body = _marker(mbs, car_body.body, (x_body, side * by, h_sec - h_body))
                connectors["yaw_damper"].append(_spring(
                    mbs, (m_frame, m_body), (0,) * 6, (p.secondary.yaw_damping, 0, 0, 0, 0, 0),
                    name=f"yaw_damper_{bogie.name}_{'LR'[side < 0]}"))
        m_frame = _marker(mbs, bogie.body, (0.0, 0.0, h_sec - h_frame))
        m_body = _marker(mbs, car_body.body, (x_body, 0.0, h_sec - h_body))
        if p.secondary.anti_roll_stiffness > 0.0 or p.secondary.yaw_stiffness > 0.0:
            # anti-roll bar: torsional spring on body-bogie roll; plus the secondary yaw stiffness
            rotational = (0, 0, 0, p.secondary.anti_roll_stiffness, 0, p.secondary.yaw_stiffness)
            connectors["anti_roll"].append(_spring(mbs, (m_frame, m_body), rotational, (0,) * 6,
                                                   name=f"anti_roll_{bogie.name}"))
        if bump_stops != "off" and p.secondary.bump_stop_stiffness > 0.0:
            law = _bump_stop_user_function(mbs, p.secondary.bump_stop_clearance,
                                           p.secondary.bump_stop_stiffness, symbolic=bump_stops == "symbolic")
            keep_alive.append(law)  # a symbolic function's expression tree must outlive the solve
            connectors["bump_stop"].append(_spring(mbs, (m_frame, m_body), (0,) * 6, (0,) * 6,
                                                   user_function=law, name=f"bump_stop_{bogie.name}"))

    deflections = {"primary_vertical": load_primary / k1[2], "secondary_vertical": load_secondary / k2[2]}
    logger.debug("car built at s0=%.3f m: static deflections %s", s0, deflections)
    return CarModel(mbs=mbs, params=p, alignment=alignment, speed=float(speed), gravity=float(gravity),
                    car_body=car_body, bogies=tuple(bogies), wheelsets=tuple(wheelsets),
                    connectors=connectors, static_deflections=deflections, user_functions=keep_alive,
                    wheelset_model=wheelset_model, flexible_wheelsets=tuple(flexible),
                    housings=tuple(h[0] for h in housings if h is not None))


def static_modal_coordinates(car: CarModel, wheel_loads=None, wheel_point: str = "taping_circle"
                             ) -> np.ndarray:
    """Flexible wheelsets: modal coordinates (4, n_modes) of the static axle bending under the placed loads.

    Quasi-static with inertia relief, q = Lambda^-1 Psi^T f (mass-normalised free-free modes, Lambda =
    omega^2; the body's own weight has no modal load: the modes are mass-orthogonal to a translation).
    Loads along the wheelset's body z (the track normal at placement): the primary preload
    (m_body / 8 + m_bogie / 4) g down at each journal centre, the wheel loads up at each wheel, each
    housing share's weight (global -z) at the gear section. A car is built with q = 0 (undeformed axles);
    set the modal nodes' ``initialCoordinates`` to this before ``mbs.Assemble()`` to start deformed (the
    taping-circle centres then sit ``rim_basis @ q`` from the rigid car's wheel points).
    wheel_loads : array (4, 2) [N] or None  Per wheelset (front first) and side (left, right); None: the
        parameter set's static wheel load everywhere.
    wheel_point : "taping_circle" (the axle point at y = +-b0 on the rigid rim, ``rim_basis``) or
        "rim_centre" (the rim's centre in its plane: the linear support's point, ``add_linear_support``).
    """
    if not car.flexible_wheelsets:
        raise ValueError("static_modal_coordinates: the car has rigid wheelsets (wheelset_model='rigid')")
    quantities.choice("wheel_point", wheel_point, ("taping_circle", "rim_centre"))
    p, g = car.params, car.gravity
    if wheel_loads is None:
        wheel_loads = np.full((4, 2), p.static_wheel_load(g))
    loads = np.asarray(wheel_loads, dtype=float)
    if loads.shape != (4, 2) or not np.all(np.isfinite(loads)):
        raise ValueError(f"wheel_loads must be a finite (4, 2) array [N], got shape {loads.shape}")
    primary = (p.car_body.mass / 8.0 + p.bogie_frame.mass / 4.0) * g
    out = []
    for i, (ws, flex) in enumerate(zip(car.wheelsets, car.flexible_wheelsets, strict=True)):

        def centre(point_set, flex=flex):  # (3, n_modes) displacement of a point set's centre point
            k = flex.point_sets[point_set][0]
            return flex.mode_basis[3 * k:3 * k + 3]

        force = np.zeros(flex.n_modes)
        for k, side in enumerate(("left", "right")):
            wheel = ws.rim_basis[k, :3] if wheel_point == "taping_circle" else centre(f"rim_{side}")
            force += loads[i, k] * wheel[2] - primary * centre(f"journal_{side}")[2]
        if car.housings:
            weight = car.mbs.GetObjectParameter(car.housings[i].body, "mass") * g
            force += centre("gear").T @ (ws.reference_rotation.T @ np.array([0.0, 0.0, -weight]))
        out.append(force / (2.0 * math.pi * flex.frequencies) ** 2)
    return np.array(out)


def add_linear_support(mbs, car: CarModel, vertical_stiffness: float = SUPPORT_VERTICAL_STIFFNESS,
                       lateral_stiffness: float = SUPPORT_HORIZONTAL_STIFFNESS,
                       longitudinal_stiffness: float = SUPPORT_HORIZONTAL_STIFFNESS,
                       preload: bool = True, spin_stiffness: float = 0.0) -> list[int]:
    """TEMPORARY wheel-rail stand-in: per wheel a linear spring in the track frame (spin free).

    Each wheel's spring acts between a ground point and the axle-axis point (0, +-b0, 0) of the
    wheelset, in the track frame at the wheelset's placed arc length (so only valid for small
    motions about the placed state: eigenvalues, statics).
    vertical_stiffness, lateral_stiffness, longitudinal_stiffness : float  Per wheel [N/m], > 0.
    preload : bool  True: the springs carry the static wheel load at the placed position (the car
        starts in equilibrium); False: they start unloaded and the static solve must deflect them.
    Flexible wheelsets: the springs act on the rim (MarkerSuperElementRigid on its points, centre
    moved to y = +-b0). Exudyn adds that offset in the floating frame, not turned with the rim's
    elastic tilt, so the spring follows the rim centre's elastic motion (measured: rims tilt ~1.07 mrad
    under the static load, 39 um at the 36.5 mm offset; the contact's ``rim_basis`` includes it). A
    static solve needs ``staticSolver.stabilizerODE2term`` (module docstring).
    spin_stiffness : float  Rotational stiffness about the axle per wheel [N m/rad], >= 0. The
        Exudyn static solver stops on the singular Jacobian of a free spin (neither
        ``stabilizerODE2term`` nor ``linearSolver.ignoreSingularJacobian`` helped in 1.13.6), so a
        static solve needs a small value (1e3 N m/rad changes nothing else); keep 0 otherwise.
    Returns the connector object numbers (8, wheelset 1 left, right, wheelset 2 ...).
    """
    quantities.positive("vertical_stiffness", vertical_stiffness, "N/m")
    quantities.positive("lateral_stiffness", lateral_stiffness, "N/m")
    quantities.positive("longitudinal_stiffness", longitudinal_stiffness, "N/m")
    quantities.nonnegative("spin_stiffness", spin_stiffness, "N m/rad")
    ground = mbs.AddObject(eii.ObjectGround())
    b0 = car.params.contact_semi_spacing
    wheel_load = car.params.static_wheel_load(car.gravity)
    numbers = []
    for i, ws in enumerate(car.wheelsets):
        _, track = car.alignment.frame(np.array(ws.arc_length))
        for side in (1.0, -1.0):
            point = ws.reference_position + side * b0 * ws.reference_rotation[:, 1]
            m_ground = _marker(mbs, ground, point, rotation=track)
            if car.flexible_wheelsets:  # on the (rigid) rim, at the taping-circle centre
                m_ws = _rim_marker(mbs, car.flexible_wheelsets[i], side, b0)
            else:
                m_ws = _marker(mbs, ws.body, (0.0, side * b0, 0.0))
            offset_z = wheel_load / vertical_stiffness if preload else 0.0  # force +F on the wheelset
            stiffness = (longitudinal_stiffness, lateral_stiffness, vertical_stiffness, 0, spin_stiffness, 0)
            numbers.append(_spring(mbs, (m_ground, m_ws), stiffness, (0,) * 6, (0.0, 0.0, offset_z, 0, 0, 0),
                                   name=f"support_{ws.name}_{'LR'[side < 0]}"))
    car.connectors["support"] = numbers
    return numbers


def _rim_marker(mbs, flex, side: float, b0: float) -> int:
    """MarkerSuperElementRigid on the rim of ``side`` (+1 left), centre moved to the axle point y = +-b0."""
    point_set = "rim_left" if side > 0 else "rim_right"
    points = flex.point_sets[point_set]
    centre = np.mean(flex.reference_positions[points], axis=0)
    return mbs.AddMarker(eii.MarkerSuperElementRigid(
        bodyNumber=flex.body, meshNodeNumbers=list(points),
        weightingFactors=[1.0 / len(points)] * len(points), offset=[0.0, side * b0 - float(centre[1]), 0.0],
        visualization=eii.VMarkerSuperElementRigid(show=False)))


def support_forces(mbs, car: CarModel) -> np.ndarray:
    """Forces of the linear support on the 8 wheels in their track frames, shape (8, 3) [N].

    Order: wheelset 1 left, wheelset 1 right, wheelset 2 left, ... ; components (x, y, z), the
    force ON the wheel (z > 0 carries the car).
    """
    numbers = car.connectors.get("support")
    if not numbers:
        raise ValueError("support_forces: the car has no linear support (call add_linear_support)")
    # ForceLocal is the connector force f in the joint-0 (track) frame; the wheel receives -f.
    return -np.array([mbs.GetObjectOutput(n, exu.OutputVariableType.ForceLocal) for n in numbers])
