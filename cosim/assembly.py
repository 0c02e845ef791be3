"""Model assembly of a run: ``build_simulation`` turns a ``cosim.Scenario`` into a ``Simulation``, the
assembled Exudyn system with its contact, safety limits and speed controller, ready to integrate.

* vehicle: ``vehicle_models.car.build_car`` with the scenario's parameter set and load case;
* track: ``track_models.alignment.Alignment`` (tangent -> clothoid -> circular curve, cant); rigid
  rails, or with ``track.flexible = true`` two flexible, discretely supported rails
  (``track_models.flexible_rail.FlexibleRail``: one ``track_models.DiscreteTrack`` per rail reduced to
  its modes below ``track.rail_modes_max_frequency``, covering the wheels' path plus
  ``track.rail_length_margin`` at each end), solved together with the contact in every residual and
  advanced once per converged step (post-step function), so the rail stays inside the implicit
  integration (DESIGN Sec. 7);
  optional rail vertical profile z_r(s) (scenario irregularity plus each rail's roughness,
  ``scenario_rail_profile``, or the ``rail_vertical_profile`` argument, which then replaces both: in
  the multi-pass wear loop it already contains them, paper Eq. (35)); with roughness or a given
  (worn) profile it is averaged over the nominal static contact patch of each rail
  (``contact.roughness_filter``, ``contact.patch_filter``) before the contact reads it;
* contact: ``contact.geometry.wheel_rail_lookup`` + Hertz + FASTSIM in ``contact.model.ContactModel``,
  attached to the wheelsets by ``vehicle_models.contact_adapter`` so that it is evaluated in every
  residual of Exudyn's implicit generalized-alpha (or trapezoidal) integrator with modified Newton
  (``simulation_settings``).

Start states (``scenario.solver.start``):

* "steady": the car is lowered onto the rails by the static Hertz approach of its static wheel load
  (and, on flexible track, by the mean static rail deflection under it, the rails being put into
  static equilibrium under the static wheel loads; suspension preloaded by ``build_car``), placed
  ``SETTLE_TIME * speed`` BEFORE the scenario's start and run over the (extended) first tangent until
  the logged run begins at the leading wheelset's s = 0: the remaining vertical and lateral
  transients of the placement have decayed by then;
* "rest": released from the nominal, unsettled geometry (wheels just touching, no settling run) at
  s = 0, rolling at speed; the car drops onto its contact in the first tenths of a second, which
  the log then contains (the contact-loss check is armed once every wheel has landed).  (Starting
  from standstill is not offered: Kalker's creepages are
  normalised by the rolling speed and the scenario asks for a constant speed.)

Speed control: the car is driven like a trailer car pulled by its neighbour: a longitudinal force on
the car body along the track tangent at the body, F = K_p (v_ref - v) + K_i int (v_ref - v) dt
(``SpeedControllerParams``), updated once per step by the time loop (the controller is slow against the
step).  The wheelsets roll freely, so the longitudinal creep forces are those of curving alone.  The
gains keep the speed within 0.5 % of the target on the project's curves (checked in
``tests/regression/test_vehicle_curving.py``).

Start-up checks: a track radius below the vehicle's minimum curve radius or a speed <= 0 ->
``ScenarioError`` naming the position and value.
"""
from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field

import numpy as np

import quantities
from contact.model import ContactModel, CouplingOptions
from contact.tables import ContactTables, build_contact_tables, track_table
from cosim.errors import CosimError, ScenarioError
from cosim.safety import SafetyLimits
from vehicle_models.params import STANDARD_GRAVITY

logger = logging.getLogger(__name__)

__all__ = [
    "Simulation",
    "build_simulation",
    "scenario_rail_profile",
    "RailProfileSource",
    "PROFILE_LEAD",
    "SpeedControllerParams",
    "simulation_settings",
    "SETTLE_TIME",
    "DEFAULT_MINIMUM_CURVE_RADIUS",
    "WHEELSET_AXLE_LOCAL",
    "GRAVITY",
]

#: Settling run before the logged run for start = "steady" [s] (primary suspension transients decay
#: within ~0.3 s: primary vertical damping ratio ~0.2 at ~7 Hz bounce).
SETTLE_TIME = 0.5
#: Minimum curve radius of a vehicle whose parameter set does not state one [m].  The brief names
#: 50 m for the B-type car (depot curves; estimate, not a published value of this car).
DEFAULT_MINIMUM_CURVE_RADIUS = 50.0
#: Body-frame axle of ``vehicle_models.car`` wheelsets (frames x forward, y left = axle, z up).
WHEELSET_AXLE_LOCAL = (0.0, 1.0, 0.0)
#: Gravitational acceleration of every run [m/s^2] (the project's one value).
GRAVITY = STANDARD_GRAVITY


# ------------------------------------------------------------------------------------------------
# speed controller
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpeedControllerParams:
    """PI speed controller on a longitudinal force at the car body.

    time_constant : float  Closed-loop time constant tau of the proportional part [s]; K_p = m / tau
        with m the car's total mass.
    integral_time : float  Integral time T_i [s]; K_i = K_p / T_i.
    force_limit : float  Largest traction/braking force magnitude [N] (0.25 g on the car's weight
        by default at build time when None).
    """

    time_constant: float = 0.5
    integral_time: float = 2.0
    force_limit: float | None = None

    def __post_init__(self) -> None:
        quantities.positive("time_constant", self.time_constant, "s")
        quantities.positive("integral_time", self.integral_time, "s")
        if self.force_limit is not None:
            quantities.positive("force_limit", self.force_limit, "N")


class _SpeedController:
    def __init__(self, params: SpeedControllerParams, mass: float, target: float, gravity: float):
        self.kp = mass / params.time_constant
        self.ki = self.kp / params.integral_time
        self.limit = params.force_limit if params.force_limit is not None else 0.25 * mass * gravity
        self.target = target
        self.integral = 0.0
        self.force = 0.0

    def update(self, speed: float, dt: float) -> float:
        error = self.target - speed
        self.integral += error * dt
        force = self.kp * error + self.ki * self.integral
        if abs(force) > self.limit:  # anti-windup: hold the integral while saturated
            self.integral -= error * dt
            force = math.copysign(self.limit, force)
        self.force = force
        return force


# ------------------------------------------------------------------------------------------------
# model construction
# ------------------------------------------------------------------------------------------------
@dataclass
class Simulation:
    """A built, assembled model ready to integrate (what ``cosim.simulation.run`` integrates; also for
    tests/benchmarks).

    mbs : exudyn MainSystem ; system_container : its SystemContainer (kept alive).
    car : vehicle_models.car.CarModel ; adapter : vehicle_models.contact_adapter.ContactAdapter ;
    model : ContactModel ; alignment : Alignment ; tables : ContactTables ; limits : SafetyLimits ;
    options : CouplingOptions ; params : VehicleParams ; speed : float [m/s] ;
    settle_time : float  Unlogged settling time before the logged run [s].
    controller : the PI speed controller ; traction : (3,) global force on the car body [N], read at
        every contact evaluation (``ContactAdapter.applied_forces``).
    rail : track_models.flexible_rail.FlexibleRail or None  The flexible rails (None: rigid track).
    rail_profile : RailProfileSource or None  The rail vertical profile the contact reads and where it
        came from (roughness samples, filter, semi-axes; logged by ``cosim.simulation``).
    """

    mbs: object
    system_container: object
    car: object
    adapter: object
    model: ContactModel
    alignment: object
    tables: ContactTables
    limits: SafetyLimits
    options: CouplingOptions
    params: object
    speed: float
    settle_time: float
    controller: _SpeedController
    traction: np.ndarray
    body_index: np.ndarray = field(default_factory=lambda: np.zeros(6, dtype=np.int64))
    start: str = "steady"
    rail: object = None
    rail_profile: object = None


def _minimum_radius(params) -> float:
    value = getattr(params, "minimum_curve_radius", None)
    return float(value) if value is not None else DEFAULT_MINIMUM_CURVE_RADIUS


def _check_scenario(scenario, params) -> None:
    """Start-up checks (ScenarioError with the run's time and position, so not `quantities`)."""
    speed = scenario.operation.speed
    if not (math.isfinite(speed) and speed > 0.0):
        raise ScenarioError(f"speed must be > 0 m/s, got {speed!r} at t=0.000 s (s=0.0 m)")
    track = scenario.track
    limit = _minimum_radius(params)
    if not track.is_straight and track.radius < limit:
        s_curve = track.tangent_length + track.transition_length
        raise ScenarioError(f"track radius {track.radius:g} m from s={s_curve:.1f} m (t=0.000 s) is below "
                            f"the minimum curve radius {limit:g} m of vehicle {params.name!r}")


#: Lead of a sampled roughness before the logged start s = 0 [m]: covers the settling run
#: (SETTLE_TIME x speed, 14 m at 100 km/h) and the car behind its leading wheelset (~16 m).
PROFILE_LEAD = 50.0
#: Extent of the rail profile beyond the run distance [m] (the length the irregularity always had).
PROFILE_TAIL = 15.0


@dataclass(frozen=True)
class RailProfileSource:
    """The rail vertical profile of a run and its sources (what ``cosim.simulation`` logs).

    profile : (s, z_left, z_right) [m]  What the contact kernels read (filtered if ``filter`` != none).
    roughness : dict or None  side -> (s [m], r [m]) roughness sample/file per rail, unfiltered; None
        when the run was given its profile (multi-pass: the roughness is inside it) or has none.
    sources : dict  side -> roughness spectrum name or file ("none" without roughness).
    seeds : dict  side -> seed of the sample (-1 for a file or none).
    band : (min, max) [m] per side dict  Band of each rail's spectrum (nan for a file / none).
    filter : str  contact.patch_filter kind applied ("none" if not applied).
    semi_axes : ((a, b) left, (a, b) right) [m] or None  The static patch the filter used.
    """

    profile: tuple
    roughness: dict | None
    sources: dict
    seeds: dict
    band: dict
    filter: str = "none"
    semi_axes: tuple | None = None


def _roughness_specs(track) -> dict:
    """side -> track_models.roughness.RoughnessSpec of the scenario's [track] roughness keys (or None)."""
    from track_models.roughness import RoughnessSpec

    right = track.roughness if track.roughness_right == "same" else track.roughness_right
    seed_right = track.roughness_seed if track.roughness_seed_right < 0 else track.roughness_seed_right
    out = {}
    for side, source, seed in (("left", track.roughness, track.roughness_seed), ("right", right, seed_right)):
        if source == "none":
            out[side] = None
            continue
        lo, hi = track.roughness_band(source) if source in track_roughness_names() else (None, None)
        out[side] = RoughnessSpec(source, lo, hi, int(seed))
    return out


def track_roughness_names() -> tuple[str, ...]:
    """The named roughness spectra (``track_models.roughness.NAMED_SPECTRA``)."""
    from track_models.roughness import NAMED_SPECTRA

    return NAMED_SPECTRA


def scenario_rail_profile(scenario) -> tuple[tuple | None, dict]:
    """(profile, roughness) of the scenario's rails, unfiltered: the irregularity (track.irregularity)
    plus each rail's roughness (track.roughness*), z_r(s) positive up [m].

    profile : (s, z_left, z_right) or None (smooth rails); with roughness on the 1 mm grid over
        [-PROFILE_LEAD, run_distance + PROFILE_TAIL], the irregularity interpolated onto it (0 outside its
        own grid); without roughness exactly the irregularity's own profile, as before.
    roughness : side -> (s, r) of each rail with roughness.  The same scenario gives the same profile
        (seeded), so ``cosim multipass`` starts from the profile a single run sees.
    """
    from track_models import irregularity
    from track_models.roughness import SPACING, rail_roughness

    track = scenario.track
    length = scenario.run_distance + PROFILE_TAIL
    base = None
    if track.irregularity == "random":
        sample = irregularity.random_irregularity(length, seed=track.irregularity_seed)
        base = sample.rail_profile().as_tuple()
    elif track.irregularity != "none":
        base = irregularity.RailVerticalProfile.from_file(track.irregularity).as_tuple()
    specs = _roughness_specs(track)
    roughness = {side: rail_roughness(spec, rail, -PROFILE_LEAD, length)
                 for rail, (side, spec) in enumerate(specs.items()) if spec is not None}
    if not roughness:
        return base, {}
    n = int(math.floor((length + PROFILE_LEAD) / SPACING + 1e-9)) + 1
    s = -PROFILE_LEAD + SPACING * np.arange(n)
    z = {}
    for k, side in enumerate(("left", "right")):
        z[side] = np.zeros(n) if base is None else np.interp(s, base[0], base[1 + k], left=0.0, right=0.0)
        if side in roughness:
            z[side] += np.interp(s, *roughness[side], left=0.0, right=0.0)
    return (s, z["left"], z["right"]), roughness


def _rail_profile_for(scenario, rail_vertical_profile, tables, wheel_load: float) -> RailProfileSource | None:
    """The profile the contact reads: the given one (multi-pass: worn, contains the roughness) or the
    scenario's (``scenario_rail_profile``), averaged over the static contact patch
    (contact.roughness_filter, ``contact.patch_filter``) when it has roughness or was given."""
    from contact import patch_filter

    track = scenario.track
    specs = _roughness_specs(track)
    sources = {side: "none" if spec is None else spec.source for side, spec in specs.items()}
    seeds = {side: -1 if spec is None or not spec.is_named else spec.seed for side, spec in specs.items()}
    band = {side: (math.nan, math.nan) if spec is None else spec.band for side, spec in specs.items()}
    if rail_vertical_profile is not None:
        if hasattr(rail_vertical_profile, "as_tuple"):
            rail_vertical_profile = rail_vertical_profile.as_tuple()
        profile, roughness = tuple(np.asarray(v, dtype=float) for v in rail_vertical_profile), None
    else:
        profile, roughness = scenario_rail_profile(scenario)
        if profile is None:
            return None
    kind = scenario.contact.roughness_filter
    if kind == "none" or (rail_vertical_profile is None and not roughness):
        return RailProfileSource(profile, roughness or None, sources, seeds, band)
    axes = patch_filter.static_semi_axes(tables, wheel_load)
    s_f, z_left = patch_filter.filter_profile(profile[0], profile[1], kind, *axes[0])
    _, z_right = patch_filter.filter_profile(profile[0], profile[2], kind, *axes[1])
    return RailProfileSource((s_f, z_left, z_right), roughness or None, sources, seeds, band, kind, axes)


def _start_deformed(mbs, car) -> None:
    """Flexible wheelsets (``vehicle.wheelset_model = "flexible"``): start each axle in its static bending
    (``vehicle_models.car.static_modal_coordinates``: the primary preload at the journals, the static wheel
    loads at the wheels), with its frame raised along its body z by the mean static sag of the two
    taping-circle centres (``rim_basis`` @ q, 26-44 um), so that the wheels sit where the rigid car's do
    and the contact starts at its static approach; the settling run of start = "steady" takes the rest
    (the two wheels' different sag, the car body's 0.36 mm lower journals)."""
    from vehicle_models.car import static_modal_coordinates

    modal = static_modal_coordinates(car)
    for i, ws in enumerate(car.wheelsets):
        q = modal[i]
        mbs.SetNodeParameter(ws.modal_node, "initialCoordinates", [float(x) for x in q])
        sag = np.einsum("sdj,j->sd", ws.rim_basis[:, 0:3, :], q).mean(axis=0)  # body frame [m]
        lift = -float(sag[2]) * ws.reference_rotation[:, 2]
        initial = np.array(mbs.GetNodeParameter(ws.node, "initialCoordinates"), dtype=float)
        initial[0:3] += lift
        mbs.SetNodeParameter(ws.node, "initialCoordinates", [float(x) for x in initial])


def build_simulation(scenario, rail_vertical_profile=None, options: CouplingOptions | None = None,
                     controller: SpeedControllerParams | None = None,
                     settle_time: float | None = None) -> Simulation:
    """Build and assemble the model of ``scenario`` (module doc); returns a ``Simulation``.

    scenario : cosim.Scenario  What to simulate.
    rail_vertical_profile : tuple or RailVerticalProfile or None  z_r(s) per rail [m] (module doc).
    options : CouplingOptions or None  Coupling settings.  The time step is always the scenario's
        (solver.time_step); the creep update scheme is the scenario's solver.creep_update when options
        is None and ``options.creep_update`` when options are given (the run log records the one used).
    controller : SpeedControllerParams or None  Speed controller gains.
    settle_time : float or None  Settling run for start = "steady" [s] (default SETTLE_TIME; 0 for
        "rest").
    """
    import exudyn as exu

    from contact import profiles
    from track_models.alignment import Alignment
    from vehicle_models.car import build_car
    from vehicle_models.contact_adapter import ContactAdapter
    from vehicle_models.parameter_sets import by_name

    params = by_name(scenario.vehicle.parameter_set, scenario.vehicle.load_case)
    _check_scenario(scenario, params)
    track = scenario.track
    speed = float(scenario.operation.speed)
    if options is None:
        options = CouplingOptions(creep_update=scenario.solver.creep_update)
    elif options.creep_update != scenario.solver.creep_update:
        logger.info("creep_update %r of the given CouplingOptions overrides the scenario's %r",
                    options.creep_update, scenario.solver.creep_update)
    options = dataclasses.replace(options, time_step=scenario.solver.time_step)
    alignment = Alignment(tangent_length=track.tangent_length, transition_length=track.transition_length,
                          curve_length=track.curve_length, radius=track.radius, cant=track.cant,
                          direction=track.direction, gauge=track.gauge, exit=False,
                          cant_ramp_rounding=track.cant_ramp_rounding)
    if track.cant_ramp_rounding and track.cant_ramp_rounding >= track.transition_length:
        logger.warning("cant ramp rounded over the whole %g m transition: vertical-curve radius %.0f m "
                       "instead of track.cant_ramp_vertical_radius = %g m", track.transition_length,
                       2 * track.cant_ramp_rounding * track.transition_length / track.cant,
                       track.cant_ramp_vertical_radius)
    steady = scenario.solver.start == "steady"
    if settle_time is None:
        settle_time = SETTLE_TIME if steady else 0.0
    quantities.nonnegative("settle_time", settle_time, "s")
    s_start = -speed * settle_time  # leading wheelset at placement
    car_length = params.bogie_centre_distance + params.wheelbase
    s_end = scenario.run_distance + 5.0
    table = track_table(alignment, s_start - car_length - 5.0, s_end)

    wheel = profiles.named_or_file(scenario.contact.wheel_profile, kind="wheel")
    rail = profiles.named_or_file(track.rail_profile, kind="rail")
    tables = build_contact_tables(wheel, rail, rail_inclination=track.rail_inclination,
                                  gauge=track.gauge, wheel_radius=params.wheel_radius,
                                  young_modulus=scenario.contact.young_modulus,
                                  poisson_ratio=scenario.contact.poisson_ratio)
    height_centred = tables.height_centred()
    gravity = GRAVITY
    if steady:
        # wheel reference height h with delta_v = height_offset - h at the static load (contact.model)
        lowering = tables.static_penetration(params.static_wheel_load(gravity)) - height_centred
    else:
        lowering = -height_centred  # wheels just touching
    lowering = max(lowering, 0.0)

    rail_model = None
    static_rail_force = None
    if track.flexible:
        # stations of the placed car (the rail must reach the rear wheelset) without building it twice
        stations = s_start - np.array([0.0, params.wheelbase, params.bogie_centre_distance,
                                       params.bogie_centre_distance + params.wheelbase])
        rail_model = _flexible_rail(scenario, options, s_from=float(stations.min()),
                                    s_to=scenario.run_distance)
        if steady:
            wheel_load = params.static_wheel_load(gravity)
            static_rail_force = np.zeros((4, 2, 2))
            static_rail_force[:, :, 1] = -wheel_load  # on the rail, z up (track_models.flexible_rail)
            static = rail_model.set_static(np.column_stack([stations, stations]), static_rail_force)
            # the car sits lower by the mean static deflection under its wheels (u_z < 0 down)
            lowering += max(0.0, -float(np.mean(static[:, :, 1])))

    system_container = exu.SystemContainer()
    mbs = system_container.AddSystem()
    car = build_car(mbs, params, alignment, s_start, speed, gravity=gravity, static_penetration=lowering,
                    wheelset_model=scenario.vehicle.wheelset_model,
                    wheelset_max_frequency=scenario.vehicle.wheelset_max_frequency,
                    wheelset_motor_inertia=scenario.vehicle.wheelset_motor_inertia)
    if rail_model is not None and not np.allclose(car.wheelset_arc_lengths, stations, atol=0.05):
        raise CosimError(f"wheelset stations {car.wheelset_arc_lengths} m differ from the flexible rail's "
                         f"static set-up {stations} m")
    if car.wheelset_model == "flexible":
        _start_deformed(mbs, car)
    handles = car.wheelset_handles(WHEELSET_AXLE_LOCAL)  # flexible ones with modal_node, rim_basis
    rail_profile = _rail_profile_for(scenario, rail_vertical_profile, tables,
                                     params.static_wheel_load(gravity))
    profile = None if rail_profile is None else rail_profile.profile

    # the rail as laid: the contact points' levers about the shear centre of a rail loaded at its head
    head_profile = (profiles.incline(rail, track.rail_inclination)
                    if track.flexible and track.rail_contact_point == "head" else None)

    def factory(layout):
        model = ContactModel(layout, tables, table, friction=scenario.operation.friction,
                             shear_modulus=scenario.contact.shear_modulus, options=options,
                             fastsim_nx=scenario.contact.fastsim_nx, fastsim_ny=scenario.contact.fastsim_ny,
                             flexibility=scenario.contact.flexibility, rail_vertical_profile=profile,
                             rail=rail_model, normal_damping=scenario.contact.normal_damping,
                             transient_creep=scenario.contact.transient_creep,
                             relaxation_factor=scenario.contact.relaxation_factor,
                             friction_law=scenario.contact.friction_law, polach_a=scenario.contact.polach_A,
                             polach_b=scenario.contact.polach_B,
                             rail_head_profile=head_profile, rail_cant=track.rail_inclination)
        model.initialise_arc_lengths(car.wheelset_arc_lengths)
        if static_rail_force is not None:
            model.set_rail_forces(static_rail_force)
        return model

    # the traction force on the car body rides on the contact's force object (no Python load function)
    adapter = ContactAdapter(mbs, [h.marker for h in handles], factory, handles,
                             applied_force_nodes=(car.car_body.node,))
    traction = adapter.applied_forces[0]
    mbs.Assemble()
    model = adapter.bind()
    limits = SafetyLimits.from_tables(tables, scenario.operation.friction, speed * options.time_step,
                                      time_step=options.time_step,
                                      airborne_time=scenario.solver.max_airborne_time,
                                      max_lift=scenario.solver.max_wheel_lift)
    ctrl = _SpeedController(controller or SpeedControllerParams(), params.total_mass, speed, gravity)
    body_index = np.asarray(mbs.systemData.GetNodeLTGODE2(car.car_body.node), dtype=np.int64)
    return Simulation(mbs=mbs, system_container=system_container, car=car, adapter=adapter, model=model,
                      alignment=alignment, tables=tables, limits=limits, options=options, params=params,
                      speed=speed, settle_time=float(settle_time), controller=ctrl, traction=traction,
                      body_index=body_index, start=scenario.solver.start, rail=rail_model,
                      rail_profile=rail_profile)


def _flexible_rail(scenario, options: CouplingOptions, s_from: float, s_to: float):
    """The two flexible rails of ``scenario`` covering wheel contacts from s_from to s_to [m] (the
    leading wheelset may overrun s_to by the speed controller's 0.5 % and its contact lies up to a
    few mm ahead of its centre: 1 % + 1 m of slack), plus ``track.rail_length_margin`` at each end;
    with ``track.rail_model = "window"`` (default) rings of whole bays under the car, the margin
    beyond its outermost wheels each way (``track_models.rail_window``), s_from .. s_to only anchoring
    their sleeper grid."""
    from track_models import sections
    from track_models.flexible_rail import FlexibleRail, FlexibleRailParams
    from track_models.rail_window import RailWindow
    from vehicle_models.parameter_sets import by_name

    track = scenario.track
    rail_params = FlexibleRailParams(
        section=sections.by_name(track.rail_section), sleeper_spacing=track.sleeper_spacing,
        kz=track.fastener_kz, cz=track.support.cz, ky=track.fastener_ky, cy=track.support.cy,
        radius=track.radius, direction=track.direction, s_start=s_from - 1.0,
        s_end=s_to + 0.01 * abs(s_to) + 1.0, margin=track.rail_length_margin,
        max_frequency=track.rail_modes_max_frequency, time_step=options.time_step)
    if track.rail_model == "full":
        return FlexibleRail(rail_params)
    car = by_name(scenario.vehicle.parameter_set, scenario.vehicle.load_case)
    # first to last wheelset, plus 0.1 m for the contacts' longitudinal offsets and wheelset motion
    span = car.bogie_centre_distance + car.wheelbase + 0.1
    if track.rail_contact_point == "head":
        from track_models.head_window import HeadRailWindow

        return HeadRailWindow(rail_params, wheel_span=span, head_height=track.rail_head_height,
                              head_web_stiffness=track.head_web_stiffness)
    return RailWindow(rail_params, wheel_span=span)


def simulation_settings(options: CouplingOptions, end_time: float, n_steps: int):
    """Exudyn SimulationSettings of a run of ``n_steps`` fixed steps to ``end_time`` [s] with the
    implicit integrator and Newton settings of ``options`` (contact not in the Jacobian)."""
    import exudyn as exu

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = int(n_steps)
    ti.endTime = float(end_time)
    ti.verboseMode = 0
    ti.newton.useModifiedNewton = options.modified_newton
    ti.newton.relativeTolerance = options.newton_relative_tolerance
    ti.newton.absoluteTolerance = options.newton_absolute_tolerance
    ti.newton.maxIterations = options.newton_max_iterations
    ti.computeLoadsJacobian = 0  # contact not in the Jacobian (contact_adapter docstring)
    ti.adaptiveStep = False      # a failed step is an error, not a silently smaller step
    if options.integrator == "trapezoidal":
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.newmarkBeta = 0.25
        ti.generalizedAlpha.newmarkGamma = 0.5
    else:
        ti.generalizedAlpha.spectralRadius = options.spectral_radius
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e30
    return ss
