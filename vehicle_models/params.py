"""Vehicle parameter classes: frozen, validated dataclasses for a two-bogie, four-axle rail car.

Every field carries its unit in the field metadata (``dataclasses.fields(cls)[i].metadata["unit"]``)
and in the docstring; a parameter set (``vehicle_models.parameter_sets.*``) states the source of
each value in ``VehicleParams.sources`` (field path -> citation or "estimate: reasoning").

Conventions: SI units; body frames x forward, y to the left, z up (DESIGN Sec. 4). Stiffness and
damping values are per element as noted (per axlebox, per air spring / side, per damper, per bogie).
Heights are measured from the top of rail (the track plane) in the loaded, static state.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass, field

from quantities import nonnegative, positive
from track_models.alignment import GRAVITY as STANDARD_GRAVITY  # [m/s^2]: the one declaration of g


def _unit(unit: str, description: str) -> dict:
    return {"unit": unit, "description": description}


def _triple(name: str, values: Iterable[float]) -> tuple[float, float, float]:
    try:
        out = tuple(float(v) for v in values)
    except TypeError as error:
        raise ValueError(f"{name} must be a sequence of 3 numbers, got {values!r}") from error
    if len(out) != 3:
        raise ValueError(f"{name} must have 3 entries (x, y, z), got {len(out)}: {values!r}")
    return out  # type: ignore[return-value]


@dataclass(frozen=True)
class BodyParams:
    """Rigid-body mass properties of one car body, bogie frame or wheelset.

    mass : float  Mass [kg].
    inertia : tuple  Principal moments of inertia about the centre of gravity (Ixx roll, Iyy pitch,
        Izz yaw) in the body frame x forward, y left, z up [kg m^2]. For a wheelset Iyy is the spin
        (polar) inertia about the axle.
    cog_height : float  Height of the centre of gravity above the top of rail [m].
    """

    mass: float = field(metadata=_unit("kg", "mass"))
    inertia: tuple[float, float, float] = field(metadata=_unit("kg m^2", "(Ixx roll, Iyy pitch, Izz yaw)"))
    cog_height: float = field(metadata=_unit("m", "centre-of-gravity height above top of rail"))

    def __post_init__(self) -> None:
        positive("mass", self.mass, "kg")
        inertia = _triple("inertia", self.inertia)
        for axis, value in zip(("Ixx", "Iyy", "Izz"), inertia, strict=True):
            positive(f"inertia {axis}", value, "kg m^2")
        object.__setattr__(self, "inertia", inertia)
        positive("cog_height", self.cog_height, "m")


@dataclass(frozen=True)
class PrimarySuspensionParams:
    """Primary (axlebox) suspension, per axlebox; two axleboxes per wheelset.

    stiffness : tuple  Spring stiffness (kx longitudinal, ky lateral, kz vertical) per axlebox [N/m].
    damping : tuple  Viscous damping (cx, cy, cz) per axlebox [N s/m]; cz is the primary vertical
        damper, cx and cy stand for rubber hysteresis (0 if neglected).
    lateral_semi_spacing : float  Half the lateral distance between the two axlebox springs (b1) [m].
    """

    stiffness: tuple[float, float, float] = field(metadata=_unit("N/m", "(kx, ky, kz) per axlebox"))
    damping: tuple[float, float, float] = field(metadata=_unit("N s/m", "(cx, cy, cz) per axlebox"))
    lateral_semi_spacing: float = field(metadata=_unit("m", "half lateral spacing of axlebox springs b1"))

    def __post_init__(self) -> None:
        stiffness = _triple("primary stiffness", self.stiffness)
        damping = _triple("primary damping", self.damping)
        for axis, k, c in zip("xyz", stiffness, damping, strict=True):
            positive(f"primary stiffness k{axis}", k, "N/m")
            nonnegative(f"primary damping c{axis}", c, "N s/m")
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "damping", damping)
        positive("primary lateral_semi_spacing", self.lateral_semi_spacing, "m")


@dataclass(frozen=True)
class SecondarySuspensionParams:
    """Secondary suspension between a bogie frame and the car body, per bogie unless stated.

    stiffness : tuple  Air-spring stiffness (kx, ky, kz) per air spring (one per side) [N/m].
    lateral_damping : float  Lateral damper coefficient per side (a single central damper of c is
        entered as c/2 per side) [N s/m].
    vertical_damping : float  Vertical damper coefficient per side [N s/m].
    lateral_semi_spacing : float  Half the lateral distance between the air springs (b2) [m].
    height : float  Height of the air-spring / damper force line above top of rail [m].
    yaw_damping : float  Yaw (longitudinal) damper coefficient per damper, one per side [N s/m]
        (0: no yaw dampers).
    yaw_damper_semi_spacing : float  Half the lateral distance between the yaw dampers [m].
    yaw_stiffness : float  Body-bogie rotational (bending) stiffness about z per bogie [N m/rad].
    anti_roll_stiffness : float  Anti-roll bar torsional stiffness on body-bogie roll per bogie
        [N m/rad] (0: no anti-roll bar).
    bump_stop_clearance : float  Free lateral body-bogie travel before the lateral bump stop acts [m].
    bump_stop_stiffness : float  Lateral bump-stop stiffness beyond the clearance [N/m]
        (0: no bump stops).
    """

    stiffness: tuple[float, float, float] = field(metadata=_unit("N/m", "(kx, ky, kz) per air spring"))
    lateral_damping: float = field(metadata=_unit("N s/m", "lateral damping per side"))
    vertical_damping: float = field(metadata=_unit("N s/m", "vertical damping per side"))
    lateral_semi_spacing: float = field(metadata=_unit("m", "half lateral air-spring spacing b2"))
    height: float = field(metadata=_unit("m", "air-spring force-line height above top of rail"))
    yaw_damping: float = field(metadata=_unit("N s/m", "yaw damper coefficient per damper"))
    yaw_damper_semi_spacing: float = field(metadata=_unit("m", "half lateral yaw-damper spacing"))
    yaw_stiffness: float = field(metadata=_unit("N m/rad", "body-bogie yaw stiffness per bogie"))
    anti_roll_stiffness: float = field(metadata=_unit("N m/rad", "anti-roll bar stiffness per bogie"))
    bump_stop_clearance: float = field(metadata=_unit("m", "lateral bump-stop free travel"))
    bump_stop_stiffness: float = field(metadata=_unit("N/m", "lateral bump-stop stiffness"))

    def __post_init__(self) -> None:
        stiffness = _triple("secondary stiffness", self.stiffness)
        for axis, k in zip("xyz", stiffness, strict=True):
            positive(f"secondary stiffness k{axis}", k, "N/m")
        object.__setattr__(self, "stiffness", stiffness)
        for name, unit in (
            ("lateral_damping", "N s/m"),
            ("vertical_damping", "N s/m"),
            ("yaw_damping", "N s/m"),
            ("yaw_stiffness", "N m/rad"),
            ("anti_roll_stiffness", "N m/rad"),
            ("bump_stop_clearance", "m"),
            ("bump_stop_stiffness", "N/m"),
        ):
            nonnegative(f"secondary {name}", getattr(self, name), unit)
        positive("secondary lateral_semi_spacing", self.lateral_semi_spacing, "m")
        positive("secondary height", self.height, "m")
        positive("secondary yaw_damper_semi_spacing", self.yaw_damper_semi_spacing, "m")


@dataclass(frozen=True)
class LoadCaseParams:
    """One passenger load case: the loaded car-body mass properties.

    name : str  Load-case name, e.g. "empty" (AW0), "AW2" (rated), "AW3" (crush).
    body : BodyParams  Car body (including passengers) mass [kg], inertia [kg m^2], CoG height [m].
    description : str  What the load case is and where its numbers come from.
    """

    name: str
    body: BodyParams
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"load case name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.body, BodyParams):
            raise ValueError(f"load case {self.name!r}: body must be BodyParams, got {type(self.body)}")


@dataclass(frozen=True)
class VehicleParams:
    """Complete parameter set of a four-axle bogie car (1 body, 2 bogie frames, 4 wheelsets).

    name : str  Parameter-set name (module name in ``vehicle_models.parameter_sets``).
    load_case : str  Active load case; ``car_body`` holds its body mass properties.
    car_body : BodyParams  Car body with passengers of the active load case.
    bogie_frame : BodyParams  One bogie frame (without wheelsets).
    wheelset : BodyParams  One wheelset; inertia (roll, spin, yaw) [kg m^2].
    primary : PrimarySuspensionParams  Axlebox suspension.
    secondary : SecondarySuspensionParams  Body-bogie suspension.
    wheelbase : float  Axle distance within a bogie [m].
    bogie_centre_distance : float  Distance between the two bogie pivots [m].
    wheel_radius : float  Nominal rolling radius r0 of a new wheel [m].
    contact_semi_spacing : float  Half the lateral distance between the nominal contact points b0 [m].
    body_length : float  Car body length over the body ends [m] (geometry/visualisation only).
    load_cases : tuple  Available ``LoadCaseParams``.
    sources : tuple  (field path, source) pairs; see ``source(path)``.
    """

    name: str
    load_case: str
    car_body: BodyParams
    bogie_frame: BodyParams
    wheelset: BodyParams
    primary: PrimarySuspensionParams
    secondary: SecondarySuspensionParams
    wheelbase: float = field(metadata=_unit("m", "axle distance in a bogie"))
    bogie_centre_distance: float = field(metadata=_unit("m", "bogie pivot distance"))
    wheel_radius: float = field(metadata=_unit("m", "nominal rolling radius r0"))
    contact_semi_spacing: float = field(metadata=_unit("m", "half distance of nominal contact points b0"))
    body_length: float = field(metadata=_unit("m", "car body length"))
    load_cases: tuple[LoadCaseParams, ...] = ()
    sources: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        for name in ("wheelbase", "bogie_centre_distance", "wheel_radius", "contact_semi_spacing",
                     "body_length"):
            positive(name, getattr(self, name), "m")
        if self.bogie_centre_distance <= self.wheelbase:
            raise ValueError(
                f"bogie_centre_distance must exceed the wheelbase ({self.wheelbase} m), "
                f"got {self.bogie_centre_distance} m"
            )
        for name, body in (("bogie_frame", self.bogie_frame), ("wheelset", self.wheelset),
                           ("car_body", self.car_body)):
            if not isinstance(body, BodyParams):
                raise ValueError(f"{name} must be BodyParams, got {type(body).__name__}")
        if abs(self.wheelset.cog_height - self.wheel_radius) > 1e-9:
            raise ValueError(
                f"wheelset cog_height must equal wheel_radius {self.wheel_radius} m (axle centre), "
                f"got {self.wheelset.cog_height} m"
            )
        heights = (self.wheelset.cog_height, self.bogie_frame.cog_height, self.car_body.cog_height)
        if not heights[0] < heights[1] < heights[2]:
            raise ValueError(f"CoG heights must rise wheelset < bogie frame < car body, got {heights} m")
        names = [case.name for case in self.load_cases]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate load case names: {names}")
        if names and self.load_case not in names:
            raise ValueError(f"unknown load_case {self.load_case!r}; known: {', '.join(names)}")
        object.__setattr__(self, "load_cases", tuple(self.load_cases))
        object.__setattr__(self, "sources", tuple((str(k), str(v)) for k, v in self.sources))

    # --- derived quantities -------------------------------------------------------------------
    @property
    def bogie_mass(self) -> float:
        """Mass of a complete bogie: frame + 2 wheelsets [kg]."""
        return self.bogie_frame.mass + 2.0 * self.wheelset.mass

    @property
    def total_mass(self) -> float:
        """Mass of the whole car: body + 2 bogie frames + 4 wheelsets [kg]."""
        return self.car_body.mass + 2.0 * self.bogie_mass

    @property
    def axle_load(self) -> float:
        """Static axle load as a mass, total mass / 4 (symmetric car) [kg] (e.g. 14 t = 14000 kg)."""
        return self.total_mass / 4.0

    def static_wheel_load(self, gravity: float = STANDARD_GRAVITY) -> float:
        """Static vertical wheel load Q0 = axle_load * g / 2 on level track [N]."""
        positive("gravity", gravity, "m/s^2")
        return self.axle_load * gravity / 2.0

    @property
    def load_case_names(self) -> tuple[str, ...]:
        """Names of the available load cases."""
        return tuple(case.name for case in self.load_cases)

    def with_load_case(self, name: str) -> VehicleParams:
        """The same car with the body mass properties of load case ``name`` ("empty", "AW2", "AW3").

        Raises ValueError for an unknown name (listing the known ones).
        """
        for case in self.load_cases:
            if case.name == name:
                return dataclasses.replace(self, load_case=name, car_body=case.body)
        known = ", ".join(self.load_case_names) or "(none)"
        raise ValueError(f"unknown load case {name!r} for parameter set {self.name!r}; known: {known}")

    def source(self, path: str) -> str:
        """The documented source of field ``path`` (e.g. "primary.stiffness"); ValueError if none."""
        for key, text in self.sources:
            if key == path:
                return text
        raise ValueError(f"no source recorded for {path!r} in parameter set {self.name!r}")
