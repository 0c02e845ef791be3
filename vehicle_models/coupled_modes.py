"""Undamped eigen analysis of one wheelset standing on two flexible curved rails (issue 12).

Why: corrugation frequencies (paper Sec. 6: 80 and 160 Hz at the Shiqiao-Panyu site) are read against
the modes of the *wheel-rail system*, not of the rail alone (paper Sec. 4.2, Fig. 7) nor of the free
wheelset (`vehicle_models.wheelset_fe`). This module puts them together and lists every coupled mode
below f_max with its type and energy shares, for a rigid and for a flexible wheelset.

Model
-----
- Rails: two `track_models.discrete.DiscreteTrack` (curved Euler-Bernoulli FE, lateral, vertical and
  torsion dofs, discrete fasteners incl. their roll stiffness, hinged ends), one per side, `n_bays`
  bays long (default 36 = 22.5 m at d_f = 0.625 m). Each rail has its own radius: R - h for the inner,
  R + h for the outer rail, h = 0.75 m (half the rail spacing, `track_models.flexible_rail`); tangent
  track has both at infinity. The wheel stands over mid-span of the middle bay or over its fastener.
  Length criterion (tested, `test_rail_length_criterion_wheelset_modes_converge`, slow): the
  frequencies of the wheelset-dominated modes (wheelset kinetic-energy share >= 50 %) change by
  < 0.5 % when the rails are made 1.5 times longer (36 -> 54 bays; measured 2026-12-18 at the field
  site: at most 8e-9 relative for the rigid wheelset, 0.16 % for the flexible one). Rail-dominated
  modes of a finite rail do not converge with length (their spacing shrinks as 1/L): they stand for
  the rail's continuous spectrum, read them as bands, not as single lines.
- Wheelset: "flexible" is `WheelsetFE(calibrated(...), include_motor=True)` (Timoshenko axle, web
  super-elements, gear and motor rotor); "rigid" is the 6-dof rigid body M_r = T^T M T with T the
  FE's rigid-body vectors (`WheelsetFE.rigid_body_vectors`) of the calibrated wheelset without the
  rotor, so its mass and inertia equal the parameter set's rigid wheelset ([H20] Table 6). The rigid
  wheelset's tread and journal points are the same FE points moved rigidly (G_r = G T), so both
  models see identical couplings.
- Contact: at each wheel, a linearised Hertz spring k_H = 1.5 N / delta (`contact.hertz`,
  `HertzContact.normal_stiffness`) between the wheel's tread point at the bottom of the wheel
  (`WheelsetFE.tread_displacement`, angle 0) and the rail's contact point (next item) at the wheel
  position, for the static wheel load N = (car mass / 8) g of the load case
  (`VehicleParams.static_wheel_load`; 61.8 kN at AW2) and the centred S1002 / CHN60 (1:40) contact of
  `contact.geometry.contact_table` (A = 1.19, B = 0.535 1/m: k_H = 1.46e9 N/m at 61.8 kN). The
  contact acts along the vertical.
- Contact point (`contact_point`, default "head"): the rail's contact point is the head point, h =
  `HeadGeometry.contact_height` above the shear centre (`CHN60_HEAD`: 119.3 mm, an estimate, see
  `track_models.rail_head`) and e = `HeadGeometry.lateral_offset` from the section's symmetry plane
  (default 0, the centred contact; e > 0 read towards the gauge side on both rails, so the two sides
  stay mirror images). In the head model's convention (`track_models.rail_head`: phi_h > 0 moves the
  head to +y) the head moves (u_y + h phi_h, u_z - e_y phi_h), e_y the offset along +y (vehicle y left).
  `DiscreteTrack`'s own twist phi_DT is fixed by its curved-beam strains kappa_v = u_z'' - phi/R,
  tau = phi' + u_z'/R: a rigid rotation theta of the curved rail about a horizontal axis through the
  centre of curvature moves the axis u_z = theta R sin(x/R) and twists the sections by the angle that
  makes both strains vanish, phi_DT = R u_z'' = -theta sin(x/R); the same rotation moves the head
  point (h above the axis) radially outwards by -theta h sin(x/R) = h phi_DT (u_z upwards, as the
  wheel's vertical it is coupled to). So phi_DT > 0 moves the head AWAY from the centre of curvature,
  on both rails (they curve about the same centre): phi_h = s phi_DT with s = -1 in a left curve
  (centre at +y) and s = +1 in a right curve; on tangent track phi_DT has no 1/R coupling and its sign
  is a symmetry of the rail (s = -1 taken, as the time loop's `track_models.head_window.twist_sign`,
  which derives the same signs). `twist_sign`, `contact_levers`; checked by the zero-strain
  rigid rotation of the FE rail (tests/unit/test_coupled_modes_head.py). With the lateral contact
  "free" the head offset acts only through e (with e = 0 "head" and "axis" give the same modes);
  with "stuck" the lateral contact spring sees u_y + h phi_h and the rail's rocking (torsion) modes
  couple to the wheelset. "axis" puts the contact on the beam axis (h = e = 0, the
  model before 2026-12-18). `foot_coupling=True` also moves the lateral fastener to the rail foot
  (`track_models.rail_head`'s [[k_y, -k_y d], [-k_y d, k_y d^2]] term on (u_y, phi_h), i.e. lever
  s d on phi_DT; default off, as in `DiscreteTrack` and the time loop).
- Lateral direction, the reading chosen: `lateral_contact = "free"` (default) leaves the wheel and the
  rail laterally uncoupled. Rolling contact transmits lateral force through creep, F = C22 G a b
  v_rel / V (Kalker), a *damper* at frequencies where the patch is crossed in much less than a period
  (omega a / V << 1), so the undamped problem has no lateral contact stiffness. `"stuck"` couples them
  instead by Mindlin's no-slip tangential stiffness of a circular contact of the same area (two
  identical steel bodies: k_t = 8 G* sqrt(a b), G* = G / (2 (2 - nu)), i.e. k_t = 4 G c / (2 - nu)),
  the high-frequency limit omega a / V >> 1 of rolling contact (Knothe & Gross-Thebing, Veh. Syst.
  Dyn. 15 (1986), from memory, not checked): at 60 km/h and a = 4.8 mm, omega a / V = 1 at 550 Hz.
  The seed paper's FE (Sec. 3.3, Fig. 4(b), used for Fig. 7 and Table 2) is one solid "wheel-rail
  system" whose wheelset is "constrained at the centre of both ends of the axle" with the load
  through the journals: wheel and rail stuck together and the axle held, i.e. the track's modes under
  a heavy, held wheelset. We do not adopt that constraint: it removes the wheelset's rigid-body
  resonances on the track (bounce and roll at 52-56 Hz at the field site) and turns its free-free
  bending and torsion into held-end modes, all in the corrugation band. The journals are held by the
  primary suspension springs instead (next item); `"stuck"` with a large
  `primary_scale` approaches the paper's reading.
- Primary suspension: per journal (journal centres at +-`lateral_semi_spacing` of the parameter set,
  1.0 m, on the FE axle) springs kx, ky, kz of `PrimarySuspensionParams` to ground: the bogie frame
  (3.4 t on 4 x 1.7 MN/m: bounce ~7 Hz) is taken as fixed at these frequencies.
- Solver: the symmetric generalised eigenproblem K phi = w^2 M phi, dense `scipy.linalg.eigh` with
  `subset_by_value` (2596 / 3288 dofs for the rigid / flexible wheelset on two 36-bay rails at 1 kHz:
  8 / 15 s on the shared, loaded machine); the rigid wheelset's free spin (no longitudinal contact)
  and any other zero mode below `MIN_FREQUENCY` are dropped from the table.

Classification (`CoupledModeRow`): kinetic-energy shares of the wheelset and of each rail's lateral,
vertical and torsional fields; strain-energy shares of the wheelset's structure, the contact springs,
the primary springs and the rails. The group with the largest kinetic share names the mode: a
wheelset mode is "wheelset <motion> on contact / primary / track" (rigid-body motion, named by the rigid
motion with the largest projected kinetic energy and the part holding most strain energy: the
contact springs, the primary springs or the "track", i.e. the rails and fasteners: the P2-like
wheelset-on-track resonance) or
"wheelset torsion / bending / axial" (the wheelset's structure holds more strain energy than the
springs; the class by `WheelsetFE.energy_split` as in `WheelsetFE.mode_table`); a rail mode is
"<side> rail (<inner|outer>) <vertical|lateral|rocking>" (>= 90 % of that rail's kinetic energy in one
field, the rule of `track_models.rail_modes`; "rocking" is the torsion field, the rail rolling about its
shear centre), "<field>-<field>" (e.g. "lateral-rocking") when two fields hold >= 90 % together, else
"coupled"; "both rails ..." when each rail holds >= 25 %, with "+ wheelset" appended when the wheelset
holds >= 10 %.

Approximations (stated, not hidden): undamped (no pad, creep or material damping: the frequencies are
the undamped ones, a damped resonance peak can sit lower); contact linearised about the static load;
one wheelset (the neighbouring wheelsets of the bogie, 2.2-2.5 m away, load the same rails); no vehicle
above the primary suspension; no rolling (no moving load, gyroscopic terms or time-varying support);
the head geometry is an estimate (h +-15 mm, `track_models.rail_head`), the section is rigid (no
head-web spring) and the fastener acts on the axis unless foot_coupling; the tread point is on the rim
plane (no rim offset); the rail profile is CHN60 for k_H whatever the scenario's rail_profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import scipy.linalg

import quantities as q
from track_models.discrete import DiscreteTrack
from track_models.params import TrackParams
from track_models.rail_head import CHN60_HEAD, HeadGeometry
from vehicle_models.wheelset_fe import U, V, W, WheelsetFE, calibrated

__all__ = [
    "CoupledModeRow",
    "CoupledSystem",
    "wheelset_track_modes",
    "build_system",
    "solve_modes",
    "rows_of",
    "hertz_stiffness",
    "mindlin_tangential_stiffness",
    "contact_levers",
    "twist_sign",
    "RAIL_HALF_SPACING",
    "MIN_FREQUENCY",
]

RAIL_HALF_SPACING = 0.75  # [m] rail radius offset of inner/outer rail (track_models.flexible_rail)
MIN_FREQUENCY = 0.5  # [Hz] modes below are zero modes (free spin) and not listed
WHEELSETS = ("rigid", "flexible")
POSITIONS = ("midspan", "sleeper")
LATERAL = ("free", "stuck")
CONTACT_POINTS = ("head", "axis")
DIRECTIONS = ("left", "right")
SIDES = ("left", "right")
RAIL_FIELDS = ("lateral", "vertical", "torsional")
RAIL_KIND = {"lateral": "lateral", "vertical": "vertical", "torsional": "rocking"}  # label of a field
# rigid-body motions in the order of WheelsetFE.rigid_body_vectors: translations along the local axes
# (x_l = axle = lateral, y_l = vertical, z_l = longitudinal), then rotations about them
RIGID_MOTIONS = ("lateral", "vertical", "longitudinal", "spin", "yaw", "roll")
_STEEL_G, _STEEL_NU = 2.1e11 / (2 * 1.28), 0.28  # contact.hertz's steel (E 210 GPa, nu 0.28)


# ----------------------------------------------------------------------------------------------------
# Contact stiffness
# ----------------------------------------------------------------------------------------------------
@lru_cache(maxsize=8)
def _centred_curvatures(wheel_radius: float, rail_cant: float) -> tuple[float, float]:
    """(A, B) [1/m] of the centred S1002 / CHN60 tread contact (left wheel) of `contact.geometry`."""
    from contact.geometry import contact_table, hertz_curvatures
    from contact.profiles import chn60, s1002

    table = contact_table(s1002(), chn60(), rail_cant=rail_cant, wheel_radius=wheel_radius,
                          y_range=(-5e-5, 5e-5, 5e-5))
    i = int(np.argmin(np.abs(table.y)))
    c = table.left
    a, b = hertz_curvatures(c.rolling_radius[i], c.contact_angle[i], c.wheel_curvature[i],
                            c.rail_curvature[i])
    return float(a), float(b)


def hertz_stiffness(wheel_load: float, wheel_radius: float = 0.42, rail_cant: float = 1.0 / 40.0):
    """Linearised Hertz normal stiffness k_H = 1.5 N / delta [N/m] and the contact (`HertzContact`).

    wheel_load : float  Static normal load N [N], > 0 (the vertical wheel load; the contact angle of
        the centred tread contact is 0.02 rad, cos = 0.9998, neglected).
    wheel_radius : float  Nominal rolling radius [m]. rail_cant : float  Rail inclination [-].
    The curvatures are those of the centred S1002 wheel on the inclined CHN60 rail (R300 crown).
    """
    from contact.hertz import ellipse

    q.positive("wheel_load", wheel_load, "N")
    q.positive("wheel_radius", wheel_radius, "m")
    a, b = _centred_curvatures(float(wheel_radius), float(rail_cant))
    patch = ellipse(a, b, float(wheel_load))
    return float(patch.normal_stiffness), patch


def mindlin_tangential_stiffness(semi_axis_a: float, semi_axis_b: float) -> float:
    """No-slip tangential stiffness of a contact between two identical steel bodies [N/m].

    Mindlin (1949) / Johnson (1985) Sec. 7.2 for a circular patch of radius c: each body's compliance
    is (2 - nu) / (8 G c); two bodies in series give k_t = 4 G c / (2 - nu). The elliptic patch is
    replaced by the circle of equal area, c = sqrt(a b) (the same equivalent radius as Kalker's c).
    """
    q.positive("semi_axis_a", semi_axis_a, "m")
    q.positive("semi_axis_b", semi_axis_b, "m")
    return 4.0 * _STEEL_G * math.sqrt(semi_axis_a * semi_axis_b) / (2.0 - _STEEL_NU)


# ----------------------------------------------------------------------------------------------------
# The assembled system
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CoupledSystem:
    """Stiffness and mass of wheelset + two rails and the bookkeeping to classify its modes.

    stiffness, mass : ndarray (n, n)  Global K [N/m ...] and M [kg ...] (dense, symmetric).
    wheelset_dofs : slice  The wheelset's coordinates (FE dofs, or the 6 rigid coordinates).
    rail_dofs : dict side -> ndarray  Global indices of each rail's free dofs.
    tracks : dict side -> DiscreteTrack  The two rails. rail_free : dict side -> ndarray  Their free dofs.
    fe : WheelsetFE  The FE wheelset (the flexible model, or the one the rigid body is taken from).
    rigid_vectors : ndarray (n_fe, 6) or None  T of the rigid wheelset (None for the flexible one).
    springs : dict name -> list of (row vector over global dofs, stiffness)  Contact ("contact") and
        primary ("primary") springs, K_spring = sum k g g^T.
    wheelset : str  "rigid" or "flexible". x_wheel : float  Wheel position along the rails [m].
    inner : str  The side of the inner rail ("left"/"right"; "" on tangent track).
    contact_stiffness, lateral_stiffness : float  k_H and the lateral contact spring (0 if free) [N/m].
    contact_point : str  "head" or "axis". head : HeadGeometry or None  The head geometry used (None on
        the axis). levers : dict side -> {"lateral": L_y, "vertical": L_z}  The contact point's motion
        per unit phi_DT [m/rad] (`contact_levers`).
    """

    stiffness: np.ndarray
    mass: np.ndarray
    wheelset_dofs: slice
    rail_dofs: dict
    tracks: dict
    rail_free: dict
    fe: WheelsetFE
    rigid_vectors: np.ndarray | None
    springs: dict
    wheelset: str
    x_wheel: float
    inner: str
    contact_stiffness: float
    lateral_stiffness: float
    contact_point: str = "axis"
    head: HeadGeometry | None = None
    levers: dict | None = None


@lru_cache(maxsize=4)
def _wheelset_fe(parameter_set: str, include_motor: bool, element_length: float) -> WheelsetFE:
    from vehicle_models.parameter_sets import by_name

    body = by_name(parameter_set).wheelset
    params, _ = calibrated(body.mass, body.inertia)
    return WheelsetFE(replace(params, element_length=element_length), include_motor=include_motor)


def _rail_radii(radius: float, direction: str) -> tuple[dict, str]:
    if math.isinf(radius):
        return {"left": math.inf, "right": math.inf}, ""
    inner = "left" if direction == "left" else "right"  # the curve's centre is on the inner side
    outer = "right" if inner == "left" else "left"
    if radius <= RAIL_HALF_SPACING:
        raise ValueError(f"radius must be > {RAIL_HALF_SPACING} m (half the rail spacing), got {radius!r}")
    return {inner: radius - RAIL_HALF_SPACING, outer: radius + RAIL_HALF_SPACING}, inner


def twist_sign(direction: str, curved: bool) -> float:
    """s with phi_h = s phi_DT: the head-model twist (phi_h > 0 moves the head to +y, vehicle y left)
    from `DiscreteTrack`'s phi_DT, which moves the head away from the centre of curvature (module
    docstring, "Contact point"). Left curve (centre at +y): -1; right curve: +1; tangent track: -1
    (the sign is then a symmetry of the rail; -1 as the time loop's `track_models.head_window`)."""
    q.choice("direction", direction, DIRECTIONS)
    return 1.0 if (curved and direction == "right") else -1.0


def contact_levers(head: HeadGeometry | None, direction: str, curved: bool) -> dict:
    """Motion of each rail's contact point per unit phi_DT [m/rad]: {side: {"lateral": s h,
    "vertical": -s e_y}}, e_y = -e on the left rail, +e on the right (e > 0 towards the gauge side);
    all zero for head=None (the contact on the axis)."""
    if head is None:
        return {side: {"lateral": 0.0, "vertical": 0.0} for side in SIDES}
    s = twist_sign(direction, curved)
    e_y = {"left": -head.lateral_offset, "right": head.lateral_offset}
    return {side: {"lateral": s * head.contact_height, "vertical": -s * e_y[side]} for side in SIDES}


def _row(n: int, index, weights) -> np.ndarray:
    g = np.zeros(n)
    np.add.at(g, np.asarray(index), np.asarray(weights, dtype=float))
    return g


def build_system(
    track: TrackParams,
    *,
    wheelset: str = "rigid",
    parameter_set: str = "btype_guangzhou",
    load_case: str = "AW2",
    f_max: float = 1000.0,
    n_bays: int = 36,
    wheel_position: str = "midspan",
    direction: str = "left",
    lateral_contact: str = "free",
    contact_scale: float = 1.0,
    primary_scale: float = 1.0,
    element_length: float = 0.02,
    contact_point: str = "head",
    head: HeadGeometry = CHN60_HEAD,
    foot_coupling: bool = False,
) -> CoupledSystem:
    """Assemble wheelset + two rails (module docstring for the model); the options are those of
    `wheelset_track_modes`. contact_scale, primary_scale [-] >= 0 multiply the contact and the primary
    springs (0 decouples: the check against the separate models)."""
    from vehicle_models.parameter_sets import by_name

    if not isinstance(track, TrackParams):
        raise ValueError(f"track must be a track_models.params.TrackParams, got {track!r}")
    q.choice("wheelset", wheelset, WHEELSETS)
    q.choice("wheel_position", wheel_position, POSITIONS)
    q.choice("direction", direction, DIRECTIONS)
    q.choice("lateral_contact", lateral_contact, LATERAL)
    q.positive("f_max", f_max, "Hz")
    q.integer("n_bays", n_bays, minimum=4)
    q.nonnegative("contact_scale", contact_scale)
    q.nonnegative("primary_scale", primary_scale)
    q.positive("element_length", element_length, "m")
    q.choice("contact_point", contact_point, CONTACT_POINTS)
    if not isinstance(head, HeadGeometry):
        raise ValueError(f"head must be a track_models.rail_head.HeadGeometry, got {head!r}")
    vehicle = by_name(parameter_set, load_case)

    radii, inner = _rail_radii(float(track.radius), direction)
    tracks = {side: DiscreteTrack.from_track(replace(track, radius=radii[side]), n_bays=int(n_bays),
                                             max_frequency=float(f_max)) for side in SIDES}
    first = tracks["left"]
    x_wheel = first.midspan_position() if wheel_position == "midspan" else first.sleeper_position()

    fe = _wheelset_fe(parameter_set, wheelset == "flexible", float(element_length))
    n_fe = fe.mass.shape[0]
    rigid = fe.rigid_body_vectors() if wheelset == "rigid" else None
    n_ws = 6 if rigid is not None else n_fe
    free = {side: tracks[side].mesh.free_dofs for side in SIDES}
    offsets, start = {}, n_ws
    for side in SIDES:
        offsets[side] = start
        start += free[side].size
    n = start
    k_glob, m_glob = np.zeros((n, n)), np.zeros((n, n))
    to_ws = (lambda g: g @ rigid) if rigid is not None else (lambda g: g)  # FE row -> wheelset coords
    if rigid is None:
        k_glob[:n_ws, :n_ws] = fe.stiffness
        m_glob[:n_ws, :n_ws] = fe.mass
    else:
        m_glob[:n_ws, :n_ws] = rigid.T @ fe.mass @ rigid  # M_r = T^T M T; K_r = T^T K T = 0
    rail_dofs = {}
    for side in SIDES:
        mats = tracks[side].matrices
        f = free[side]
        idx = np.arange(offsets[side], offsets[side] + f.size)
        rail_dofs[side] = idx
        k_glob[np.ix_(idx, idx)] = (mats["K_rail"] + mats["K_support"])[f][:, f].toarray()
        m_glob[np.ix_(idx, idx)] = mats["M"][f][:, f].toarray()

    if foot_coupling and head.foot_depth != 0.0:  # a rail property: also with the contact on the axis
        from track_models.rail_head import foot_offset_matrices  # the one place of the foot offset

        # rail_head's foot moves u_y - d phi_h; here phi_h = s phi_DT, so its lever on phi_DT is s d
        s_twist = twist_sign(direction, curved=not math.isinf(float(track.radius)))
        for side in SIDES:
            k_off, _ = foot_offset_matrices(tracks[side], s_twist * head.foot_depth)
            idx, f = rail_dofs[side], free[side]
            k_glob[np.ix_(idx, idx)] += k_off[f][:, f].toarray()

    # contact springs: tread point (bottom of the wheel) against the rail's contact point at x_wheel,
    # the head point (u_y + h phi_h, u_z - e_y phi_h), phi_h = s phi_DT, or the axis (contact_levers)
    levers = contact_levers(head if contact_point == "head" else None, direction,
                            curved=not math.isinf(float(track.radius)))
    k_h, patch = hertz_stiffness(vehicle.static_wheel_load(), vehicle.wheel_radius)
    k_lat = 0.0
    if lateral_contact == "stuck":
        k_lat = mindlin_tangential_stiffness(float(patch.a), float(patch.b))
    eye = np.eye(n_fe)
    springs = {"contact": [], "primary": []}
    for side in SIDES:
        tread = fe.tread_displacement(eye, side, 0.0)  # (vertical, lateral, longitudinal) x n_fe
        mesh = tracks[side].mesh
        position = {}
        for field in ("vertical", "lateral"):
            dofs, weights = mesh.interpolation([x_wheel], field)
            lever = levers[side][field]
            if lever != 0.0:
                dofs_t, weights_t = mesh.interpolation([x_wheel], "torsional")
                dofs = np.concatenate([dofs, dofs_t], axis=1)
                weights = np.concatenate([weights, lever * weights_t], axis=1)
            local = np.searchsorted(free[side], dofs[0])
            if not np.array_equal(free[side][local], dofs[0]):
                raise RuntimeError("contact point on a constrained rail dof")  # the wheel is inside the rail
            position[field] = (local + offsets[side], weights[0])
        for field, row, stiff in (("vertical", 0, k_h), ("lateral", 1, k_lat)):
            if stiff * contact_scale == 0.0:
                continue
            g = np.zeros(n)
            g[:n_ws] = to_ws(tread[row])
            g -= _row(n, *position[field])
            springs["contact"].append((g, stiff * contact_scale))
    primary = vehicle.primary
    for y in (primary.lateral_semi_spacing, -primary.lateral_semi_spacing):
        node = int(np.argmin(np.abs(fe.nodes - y)))
        if abs(fe.nodes[node] - y) > 1e-9:
            raise ValueError(f"no wheelset FE node at the journal y = {y} m")
        kx, ky, kz = primary.stiffness
        for dof, stiff in ((W, kx), (U, ky), (V, kz)):
            if stiff * primary_scale == 0.0:
                continue
            g = np.zeros(n)
            g[:n_ws] = to_ws(eye[6 * node + dof])
            springs["primary"].append((g, stiff * primary_scale))
    for group in springs.values():
        for g, stiff in group:
            k_glob += stiff * np.outer(g, g)
    return CoupledSystem(
        stiffness=k_glob, mass=m_glob, wheelset_dofs=slice(0, n_ws), rail_dofs=rail_dofs, tracks=tracks,
        rail_free=free, fe=fe, rigid_vectors=rigid, springs=springs, wheelset=wheelset,
        x_wheel=float(x_wheel), inner=inner, contact_stiffness=k_h * contact_scale,
        lateral_stiffness=k_lat * contact_scale, contact_point=contact_point,
        head=head if contact_point == "head" else None, levers=levers,
    )


# ----------------------------------------------------------------------------------------------------
# Modes and their classification
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CoupledModeRow:
    """One coupled mode.

    frequency : float  Undamped natural frequency [Hz].
    type : str  Class (module docstring), e.g. "wheelset vertical on track", "left rail (inner) vertical".
    kinetic : dict  Kinetic-energy shares [-] (sum 1): "wheelset", "<side> <field>" for side in
        left/right, field in lateral/vertical/torsional.
    strain : dict  Strain-energy shares [-] (sum 1): "wheelset" (its structure), "contact", "primary",
        "left rail", "right rail".
    wheelset_split : dict  The flexible wheelset's `WheelsetFE.energy_split` of its part of the shape
        (empty for the rigid wheelset or without strain).
    """

    frequency: float
    type: str
    kinetic: dict
    strain: dict
    wheelset_split: dict


def _classify(system: CoupledSystem, phi: np.ndarray) -> CoupledModeRow:
    ws = system.wheelset_dofs
    m, fe = system.mass, system.fe
    kinetic = {"wheelset": float(phi[ws] @ m[ws, ws] @ phi[ws])}
    for side in SIDES:
        mesh, free, idx = system.tracks[side].mesh, system.rail_free[side], system.rail_dofs[side]
        for field in RAIL_FIELDS:
            sel = idx[np.isin(free, mesh.field_dofs(field))]
            kinetic[f"{side} {field}"] = float(phi[sel] @ m[np.ix_(sel, sel)] @ phi[sel])
    total = sum(kinetic.values())
    kinetic = {key: value / total for key, value in kinetic.items()}

    strain = {"wheelset": 0.0}
    if system.rigid_vectors is None:
        strain["wheelset"] = 0.5 * float(phi[ws] @ fe.stiffness @ phi[ws])
    for name, group in system.springs.items():
        strain[name] = sum(0.5 * stiff * float(g @ phi) ** 2 for g, stiff in group)
    for side in SIDES:
        idx = system.rail_dofs[side]
        strain[f"{side} rail"] = 0.5 * float(phi[idx] @ system.stiffness[np.ix_(idx, idx)] @ phi[idx])
    for name in ("contact", "primary"):
        strain.setdefault(name, 0.0)
    total = sum(strain.values())
    strain = {key: (value / total if total > 0 else 0.0) for key, value in strain.items()}

    split = {}
    if system.rigid_vectors is None and strain["wheelset"] > 0.0:
        split = fe.energy_split(phi[ws])
    return CoupledModeRow(0.0, _label(system, phi, kinetic, strain, split), kinetic, strain, split)


def _rigid_motion(system: CoupledSystem, phi_ws: np.ndarray) -> str:
    """Name of the rigid motion with the largest kinetic energy of the wheelset part of a shape."""
    if system.rigid_vectors is None:
        t = system.fe.rigid_body_vectors()
        m = system.fe.mass
        mr = t.T @ m @ t
        amplitude = np.linalg.solve(mr, t.T @ (m @ phi_ws))  # mass-orthogonal projection
    else:
        mr = system.mass[system.wheelset_dofs, system.wheelset_dofs]
        amplitude = phi_ws
    energy = amplitude * (mr @ amplitude)
    return RIGID_MOTIONS[int(np.argmax(energy))]


def _label(system: CoupledSystem, phi, kinetic, strain, split) -> str:
    rails = {side: sum(kinetic[f"{side} {f}"] for f in RAIL_FIELDS) for side in SIDES}
    if kinetic["wheelset"] >= max(rails.values()):
        if strain["wheelset"] > strain["contact"] + strain["primary"]:
            groups = {
                "torsion": split["torsion"] + split["web_torsion"],
                "bending": split["bending"] + split["tilt"],
                "axial": split["axial"] + split["umbrella"],
            }
            return "wheelset " + max(groups, key=groups.get)
        holders = {"contact": strain["contact"], "primary": strain["primary"],
                   "track": strain["left rail"] + strain["right rail"]}
        holder = max(holders, key=holders.get)
        return f"wheelset {_rigid_motion(system, phi[system.wheelset_dofs])} on {holder}"

    def rail_kind(sides) -> str:
        share = {f: sum(kinetic[f"{s} {f}"] for s in sides) for f in RAIL_FIELDS}
        first, second = sorted(share, key=share.get, reverse=True)[:2]
        total = sum(share.values())
        if share[first] >= 0.9 * total:
            return RAIL_KIND[first]
        if share[first] + share[second] >= 0.9 * total:  # e.g. "lateral-rocking": two fields coupled
            pair = sorted((first, second), key=RAIL_FIELDS.index)
            return "-".join(RAIL_KIND[f] for f in pair)
        return "coupled"

    if min(rails.values()) >= 0.25:
        label = f"both rails {rail_kind(SIDES)}"
    else:
        side = max(rails, key=rails.get)
        where = "" if not system.inner else (" (inner)" if side == system.inner else " (outer)")
        label = f"{side} rail{where} {rail_kind((side,))}"
    return label + (" + wheelset" if kinetic["wheelset"] >= 0.1 else "")


def solve_modes(system: CoupledSystem, f_max: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    """All eigenpairs with frequency <= f_max [Hz]: frequencies [Hz] and mass-normalised shapes (n, m)."""
    q.positive("f_max", f_max, "Hz")
    lam_max = (2.0 * math.pi * float(f_max)) ** 2
    lam, vec = scipy.linalg.eigh(system.stiffness, system.mass, subset_by_value=(-np.inf, lam_max),
                                 check_finite=False)
    return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * math.pi), vec


def wheelset_track_modes(
    track: TrackParams,
    *,
    wheelset: str = "rigid",
    f_max: float = 1000.0,
    parameter_set: str = "btype_guangzhou",
    load_case: str = "AW2",
    n_bays: int = 36,
    wheel_position: str = "midspan",
    direction: str = "left",
    lateral_contact: str = "free",
    contact_scale: float = 1.0,
    primary_scale: float = 1.0,
    element_length: float = 0.02,
    contact_point: str = "head",
    head: HeadGeometry = CHN60_HEAD,
    foot_coupling: bool = False,
) -> tuple[CoupledModeRow, ...]:
    """The classified undamped modes of one wheelset on two rails below f_max (module docstring).

    Parameters
    ----------
    track : TrackParams  The rail support (d_f, fasteners, curve radius R of the track centre line; the
        rails get R -/+ 0.75 m); damping and loss factor are not used (undamped).
    wheelset : str  "rigid" or "flexible".
    f_max : float  Highest frequency [Hz]; the rail mesh is built to resolve it.
    parameter_set, load_case : str  Vehicle parameter set and load case (wheel load, wheelset, primary).
    n_bays : int  Bays per rail (>= 4); the rail is n_bays d_f long.
    wheel_position : str  "midspan" (over the middle of the middle bay) or "sleeper" (over a fastener).
    direction : str  Curve direction, "left" (left rail inner) or "right"; ignored on tangent track.
    lateral_contact : str  "free" (no lateral contact spring) or "stuck" (Mindlin no-slip stiffness).
    contact_scale, primary_scale : float  Factors [-] >= 0 on the contact and the primary springs.
    element_length : float  Target element length of the FE axle [m].
    contact_point : str  "head" (default: the contact springs act at the rail head point, h above the
        shear centre and e from the symmetry plane, module docstring) or "axis" (on the beam axis).
    head : HeadGeometry  h = head.contact_height, e = head.lateral_offset (positive towards the gauge
        side of each rail), d = head.foot_depth (default `CHN60_HEAD`, an estimate).
    foot_coupling : bool  Also move each lateral fastener to the rail foot, d = head.foot_depth below
        the shear centre (`track_models.rail_head`; with either contact point); default False, the
        rail of `DiscreteTrack` and the time loop.

    Returns
    -------
    tuple of CoupledModeRow  Ascending in frequency, zero modes (< MIN_FREQUENCY) left out.
    """
    system = build_system(
        track, wheelset=wheelset, parameter_set=parameter_set, load_case=load_case, f_max=f_max,
        n_bays=n_bays, wheel_position=wheel_position, direction=direction,
        lateral_contact=lateral_contact, contact_scale=contact_scale, primary_scale=primary_scale,
        element_length=element_length, contact_point=contact_point, head=head,
        foot_coupling=foot_coupling,
    )
    return rows_of(system, f_max)


def rows_of(system: CoupledSystem, f_max: float) -> tuple[CoupledModeRow, ...]:
    """The classified rows of the modes of `system` below f_max [Hz] (zero modes left out)."""
    freqs, shapes = solve_modes(system, f_max)
    rows = []
    for f, phi in zip(freqs, shapes.T, strict=True):
        if f < MIN_FREQUENCY:
            continue
        rows.append(replace(_classify(system, phi), frequency=float(f)))
    return tuple(rows)


# ----------------------------------------------------------------------------------------------------
# Table, CSV and figure (the CLI `cosim modes` and docs/draw_coupled_modes.py)
# ----------------------------------------------------------------------------------------------------
CSV_COLUMNS = ("wheelset_model", "frequency_hz", "type", "kinetic_wheelset", "kinetic_left_rail",
               "kinetic_right_rail", "strain_wheelset", "strain_contact", "strain_primary",
               "strain_rails", "kinetic_rail_rocking")
TYPE_COLOURS = {"wheelset": "tab:red", "rail vertical": "tab:blue", "rail lateral": "tab:green",
                "rail rocking": "tab:purple", "rail lateral-rocking": "tab:brown",
                "rail coupled": "tab:orange"}


def _shares(row: CoupledModeRow) -> tuple[float, ...]:
    k, s = row.kinetic, row.strain
    left = sum(k[f"left {f}"] for f in RAIL_FIELDS)
    right = sum(k[f"right {f}"] for f in RAIL_FIELDS)
    return (k["wheelset"], left, right, s["wheelset"], s["contact"], s["primary"],
            s["left rail"] + s["right rail"], k["left torsional"] + k["right torsional"])


def csv_text(models: dict) -> str:
    """CSV of {wheelset model name: rows}: one line per mode, `CSV_COLUMNS` (frequency [Hz], shares [-])."""
    lines = [",".join(CSV_COLUMNS)]
    for name, rows in models.items():
        for row in rows:
            shares = ",".join(f"{v:.4f}" for v in _shares(row))
            lines.append(f"{name},{row.frequency:.3f},{row.type},{shares}")
    return "\n".join(lines) + "\n"


def table_text(models: dict, min_wheelset_share: float = 0.0) -> str:
    """Plain-text table of {model name: rows}; rows with a wheelset kinetic share below
    `min_wheelset_share` [-] are counted, not listed (the dense rail spectrum)."""
    out = []
    for name, rows in models.items():
        shown = [r for r in rows if r.kinetic["wheelset"] >= min_wheelset_share]
        out.append(f"{name} wheelset: {len(rows)} modes, {len(shown)} listed "
                   f"(wheelset kinetic share >= {min_wheelset_share:g})")
        out.append(f"{'f [Hz]':>9}  {'type':<42} {'T_ws':>5} {'T_L':>5} {'T_R':>5} "
                   f"{'U_ws':>5} {'U_c':>5} {'U_p':>5} {'U_rail':>6} {'T_rock':>6}")
        for r in shown:
            v = _shares(r)
            out.append(f"{r.frequency:9.2f}  {r.type:<42} " + " ".join(f"{x:5.2f}" for x in v[:6])
                       + f" {v[6]:6.2f} {v[7]:6.2f}")
        out.append("")
    return "\n".join(out)


def type_group(row: CoupledModeRow) -> str:
    """Colour group of a row: "wheelset" (wheelset kinetic share >= 0.5), "rail lateral / vertical /
    rocking / lateral-rocking" or "rail coupled" (any other mix of fields)."""
    if row.kinetic["wheelset"] >= 0.5:
        return "wheelset"
    group = "rail " + row.type.split(" + ")[0].split()[-1]
    return group if group in TYPE_COLOURS else "rail coupled"


def plot_modes(models: dict, path, *, f_max: float = 1000.0, passing_frequency: float | None = None,
               measured=(), title: str = "") -> None:
    """Figure: each model's modes as vertical lines on 0..f_max [Hz] (one row per model, colour by
    `type_group`, line height by the wheelset's kinetic share; a one-word name gets " wheelset"
    appended as row label), the sleeper-passing harmonics
    n v / d_f [Hz] as faint ticks and the `measured` frequencies [Hz] marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(11, 2.0 + 1.3 * len(models)))  # height: see the legend below
    names = list(models)
    for i, name in enumerate(names):
        y0 = len(names) - 1 - i
        for row in models[name]:
            group = type_group(row)
            h = 0.25 + 0.6 * row.kinetic["wheelset"]
            ax.plot([row.frequency] * 2, [y0 - h / 2, y0 + h / 2], color=TYPE_COLOURS[group],
                    lw=2.2 if group == "wheelset" else 0.7, alpha=1.0 if group == "wheelset" else 0.6)
    if passing_frequency:
        n = np.arange(1, int(f_max / passing_frequency) + 1)
        for f in n * passing_frequency:
            ax.axvline(f, color="0.6", lw=0.5, ls=":", zorder=0)
    for f in measured:
        ax.axvline(f, color="k", lw=1.2, ls="--", zorder=0)
        ax.text(f, len(names) - 0.5, f" {f:g} Hz", fontsize=8, va="bottom")
    ax.set_yticks(range(len(names)), [n if " " in n else f"{n} wheelset" for n in reversed(names)],
                  fontsize=8)
    ax.set_xlim(0.0, f_max)
    ax.set_ylim(-0.6, len(names) - 0.2)
    ax.set_xlabel("frequency [Hz]")
    handles = [Line2D([], [], color=c, lw=2, label=g) for g, c in TYPE_COLOURS.items()]
    if passing_frequency:
        handles.append(Line2D([], [], color="0.6", lw=0.8, ls=":",
                              label=f"n v/d_f ({passing_frequency:.1f} Hz)"))
    if measured:
        handles.append(Line2D([], [], color="k", lw=1.2, ls="--", label="measured"))
    height = 2.0 + 1.3 * len(models)  # [in], as the figure; the legend 0.75 in below the axes
    ax.legend(handles=handles, fontsize=7, ncol=4, loc="upper center",
              bbox_to_anchor=(0.5, -0.75 / (height - 1.2)), frameon=False)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
