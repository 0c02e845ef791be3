"""Scenario files: what is simulated (vehicle, track, operation) and how (contact, solver), in SI units.

A scenario is a TOML file with a top-level ``name`` (and optional ``description``) and the sections
``[vehicle]``, ``[track]``, ``[operation]``, ``[contact]`` and ``[solver]``; every key is optional and
falls back to the documented default (``Scenario.describe()`` / ``cosim schema --scenario`` prints the
table). Inside the code every quantity is SI; the two keys that are more natural in other units carry
the unit in their name and are converted once, on load:

    [operation] speed_kmh = 50   ->  scenario.operation.speed = 13.89 [m/s]
    [track]     cant_mm = 100    ->  scenario.track.cant = 0.100 [m]

(the SI keys ``speed`` and ``cant`` are accepted as well; ``to_toml()`` writes them, so a resolved
scenario round-trips exactly). Unknown sections or keys, wrong types, NaN, out-of-range values and
unknown names raise `ScenarioError` naming the file, key and value, with a did-you-mean suggestion for
misspelled keys: a misspelled key is never silently replaced by its default.

A sweep file holds only a ``[sweep]`` table naming a base scenario and a grid of dotted keys; the
cartesian product of the grid gives one scenario per point (`load_sweep`):

    [sweep]
    base = "default.toml"             # relative to the sweep file
    [sweep.set]                       # optional overrides applied to every point
    "track.flexible" = true
    [sweep.grid]
    "track.radius" = [200.0, 300.0, 400.0, 1000.0]
"""
from __future__ import annotations

import dataclasses
import difflib
import json
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import quantities as q
from cosim.errors import ScenarioError
from track_models import roughness as roughness_models
from track_models.params import DEFAULT_TRACK, TrackParams, pad_damping, rail_on_pad_mode

# Names the scenario may refer to. They mirror the modules that implement them (track_models.sections,
# contact.profiles, vehicle_models.parameter_sets); a name outside these lists is an error here, before
# a run starts, instead of deep inside the model set-up.
RAIL_SECTIONS = ("CHN60", "UIC60")
RAIL_PROFILES = ("chn60", "uic60")
WHEEL_PROFILES = ("s1002",)
PARAMETER_SETS = ("btype_guangzhou", "manchester_vehicle1")
LOAD_CASES_BY_SET = {"btype_guangzhou": ("empty", "AW2", "AW3"), "manchester_vehicle1": ("nominal",)}
LOAD_CASES = tuple(dict.fromkeys(c for cases in LOAD_CASES_BY_SET.values() for c in cases))
DIRECTIONS = ("left", "right")
IRREGULARITIES = ("none", "random")
ROUGHNESS = ("none", *roughness_models.NAMED_SPECTRA)  # track_models.roughness (named spectra)
ROUGHNESS_FILTERS = ("hertz_1d", "remington_2d", "none")  # contact.patch_filter.FILTERS (kept light)
NORMAL_MODELS = ("hertz",)
FLEXIBILITIES = ("weighted", "original", "blended")  # contact.fastsim options
STARTS = ("steady", "rest")
CREEP_UPDATES = ("per_step", "residual")  # contact.model.CREEP_UPDATES (kept light: no numba import here)
TRANSIENT_CREEP = ("relaxation", "steady")  # contact.transient.TRANSIENT_MODELS
FRICTION_LAWS = ("constant", "polach")      # contact.friction.FRICTION_LAWS

MAX_TIME_STEP = 1e-3  # [s]; coarser steps cannot resolve the 100-1000 Hz corrugation band at all
KMH = 1.0 / 3.6  # [m/s per km/h]
MM = 1e-3  # [m per mm]

_NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


# --------------------------------------------------------------------------------------------------
# field declarations: one place for default, unit, type and documentation of every key


def _key(default: Any, unit: str, doc: str, kind: str, choices: tuple[str, ...] = (),
         alias: tuple[str, float, str] | None = None):
    """A section field with its documentation.

    kind : float | int | bool | str | radius (float, inf or "straight") | choice | choice_or_path |
           optional_float (float or absent).
    alias : (input key, factor to SI, unit) of a non-SI input key, e.g. ("cant_mm", 1e-3, "mm").
    """
    meta = {"unit": unit, "doc": doc, "kind": kind, "choices": choices, "alias": alias}
    return field(default=default, metadata=meta)


def _suggest(word: str, candidates, template: str = "'{}'") -> str:
    """`; did you mean 'x'?` for the closest candidate (case-insensitive), or ''."""
    candidates = list(candidates)
    lowered = {c.lower(): c for c in candidates}
    match = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=0.6)
    return f"; did you mean {template.format(lowered[match[0]])}?" if match else ""


def _is_pathlike(text: str) -> bool:
    return "/" in text or "\\" in text or Path(text).suffix != ""


class _Section:
    """Shared validation of the section dataclasses (type checks from the field metadata)."""

    section: ClassVar[str] = ""

    def _fail(self, key: str, message: str) -> None:
        raise ScenarioError(f"[{self.section}] {key} {message}")

    def _set(self, key: str, value: Any) -> None:
        object.__setattr__(self, key, value)

    def _check_types(self) -> None:
        for f in dataclasses.fields(self):
            kind, unit = f.metadata["kind"], f.metadata["unit"]
            value = getattr(self, f.name)
            if kind == "optional_float" and value is None:
                continue
            if kind == "radius" and isinstance(value, str):
                if value.strip().lower() == "straight":
                    self._set(f.name, math.inf)
                    continue
                self._fail(f.name, f"must be a number [m], inf or \"straight\", got {value!r}")
            if kind in ("float", "radius", "optional_float"):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    self._fail(f.name, f"must be a number [{unit}], got {value!r} ({type(value).__name__})")
                value = float(value)
                if math.isnan(value):
                    self._fail(f.name, f"must be a number [{unit}], got NaN")
                self._set(f.name, value)
            elif kind == "int":
                if isinstance(value, float) and value.is_integer():
                    value = int(value)  # 10.0 from a --set or a dict means 10
                if isinstance(value, bool) or not isinstance(value, int):
                    self._fail(f.name, f"must be an integer, got {value!r} ({type(value).__name__})")
                self._set(f.name, value)
            elif kind == "bool":
                if not isinstance(value, bool):
                    self._fail(f.name, f"must be true or false, got {value!r} ({type(value).__name__})")
            elif kind in ("str", "choice", "choice_or_path"):
                if not isinstance(value, str):
                    self._fail(f.name, f"must be a string, got {value!r} ({type(value).__name__})")
                choices = f.metadata["choices"]
                if kind == "choice" and value not in choices:
                    self._fail(f.name, f"must be one of {', '.join(choices)}; got {value!r}"
                                       f"{_suggest(value, choices)}")
                if kind == "choice_or_path" and value not in choices and not Path(value).is_file():
                    if _is_pathlike(value):
                        self._fail(f.name, f"file not found: {value!r} (known names: {', '.join(choices)})")
                    self._fail(f.name, f"must be one of {', '.join(choices)} or an existing file path; "
                                       f"got {value!r}{_suggest(value, choices)}")

    def _check(self, check, key: str, note: str = "", **bounds) -> None:
        """Check field `key` with a `quantities` function (its unit from the field declaration); a
        ParameterError becomes a one-line ScenarioError naming the section and key, `note` appended."""
        value = getattr(self, key)
        unit = self.__dataclass_fields__[key].metadata["unit"]
        try:
            if check is q.integer:
                check(key, value, **bounds)
            else:
                check(key, value, "" if unit == "-" else unit, **bounds)
        except q.ParameterError as e:
            raise ScenarioError(f"[{self.section}] {e}{note}") from None


@dataclass(frozen=True)
class VehicleSpec(_Section):
    """[vehicle]: which car model and parameter set."""

    section: ClassVar[str] = "vehicle"
    parameter_set: str = _key("btype_guangzhou", "-", "vehicle parameter set "
                              "(vehicle_models.parameter_sets)", "choice", PARAMETER_SETS)
    load_case: str = _key("AW2", "-", "load case: empty, AW2 (rated), AW3 (crush) for btype_guangzhou; "
                          "nominal for manchester_vehicle1", "choice", LOAD_CASES)
    # the choices are vehicle_models.car.WHEELSET_MODELS (kept light: no Exudyn import here)
    wheelset_model: str = _key("rigid", "-", "wheelsets: rigid bodies, or flexible (the FE wheelset as an "
                               "Exudyn ObjectFFRFreducedOrder of its free-free modes, vehicle_models."
                               "wheelset_ffrf)", "choice", ("rigid", "flexible"))
    wheelset_max_frequency: float = _key(1000.0, "Hz", "flexible wheelsets: free-free elastic modes kept, "
                                         "below this frequency", "float")
    wheelset_motor_inertia: bool = _key(False, "-", "flexible wheelsets: every axle driven (a motor car), "
                                        "the motor rotor's reflected inertia J i^2 = 21.6 kg m^2 [ESTIMATE] "
                                        "at the gear (vehicle_models.wheelset_fe; first torsion 75.0 -> "
                                        "72.4 Hz); not in the rigid wheelsets", "bool")

    def __post_init__(self):
        self._check_types()
        self._check(q.positive, "wheelset_max_frequency")
        cases = LOAD_CASES_BY_SET[self.parameter_set]
        if self.load_case not in cases:
            self._fail("load_case", f"{self.load_case!r} is not a load case of {self.parameter_set} "
                                    f"(known: {', '.join(cases)})")


@dataclass(frozen=True)
class TrackSpec(_Section):
    """[track]: alignment (tangent, clothoid transition, circular curve), rail and its support."""

    section: ClassVar[str] = "track"
    radius: float = _key(300.0, "m", "circular-curve radius; inf or \"straight\" for tangent track",
                         "radius")
    direction: str = _key("left", "-", "curve direction (left: curvature > 0, the left rail is the "
                          "inner, low rail)", "choice", DIRECTIONS)
    cant: float = _key(0.100, "m", "cant (superelevation) of the circular curve, reached linearly "
                       "over the transition", "float", alias=("cant_mm", MM, "mm"))
    cant_ramp_vertical_radius: float = _key(
        5000.0, "m", "radius R_v of the vertical curves rounding each end of the linear cant ramp "
        "(rounding length R_v h / (2 L_t), centred on the kink, at most L_t; track_models.alignment); "
        "0: bare linear ramp with kinks. 5000 m: the usual metro main-line vertical-curve radius (GB 50157, "
        "from memory, unconfirmed)", "float")
    tangent_length: float = _key(20.0, "m", "length of the tangent track before the transition", "float")
    transition_length: float = _key(40.0, "m", "length of the clothoid transition curve", "float")
    curve_length: float = _key(100.0, "m", "length of the circular curve", "float")
    gauge: float = _key(1.435, "m", "track gauge", "float")
    rail_section: str = _key("CHN60", "-", "rail cross-section (track_models.sections)", "choice",
                             RAIL_SECTIONS)
    rail_profile: str = _key("chn60", "-", "rail head profile name (contact.profiles) or profile file",
                             "choice_or_path", RAIL_PROFILES)
    rail_inclination: float = _key(0.025, "rad", "rail cant towards the track centre (1:40 = 0.025)",
                                   "float")
    # the support: defaults from track_models.params.DEFAULT_TRACK (the one declaration of them)
    sleeper_spacing: float = _key(DEFAULT_TRACK.sleeper_spacing, "m", "fastener (sleeper) spacing d_f",
                                  "float")
    fastener_kz: float = _key(DEFAULT_TRACK.kz, "N/m", "vertical fastener stiffness k_z per rail support",
                              "float")
    fastener_cz: float | None = _key(None, "N s/m", "vertical fastener damping c_z per rail support; "
                                     "absent: from pad_loss_factor if given, else "
                                     "track_models.params.DEFAULT_TRACK.cz (50 kN s/m, an estimate)",
                                     "optional_float")
    fastener_ky: float = _key(DEFAULT_TRACK.ky, "N/m", "lateral fastener stiffness k_y per rail support",
                              "float")
    fastener_cy: float | None = _key(None, "N s/m", "lateral fastener damping c_y per rail support; absent: "
                                     "as fastener_cz", "optional_float")
    pad_loss_factor: float | None = _key(None, "-", "rail-pad loss factor eta_p: fastener_cz / fastener_cy "
                                         "absent are then its viscous equivalent at the rail-on-pad "
                                         "resonance, c = eta sqrt(k m' d_f) "
                                         "(track_models.params.pad_damping; Thompson 2009: typical pads "
                                         "0.2-0.3, PAD_LOSS_FACTOR = 0.25)",
                                         "optional_float")
    flexible: bool = _key(False, "-", "flexible, discretely supported rail (true) or rigid rail (false)",
                          "bool")
    irregularity: str = _key("none", "-", "rail irregularity: none, random, or a profile file",
                             "choice_or_path", IRREGULARITIES)
    irregularity_seed: int = _key(1, "-", "seed of the random irregularity (logged as random_seed)", "int")
    roughness: str = _key("none", "-", "short-wave roughness of the left rail (track_models.roughness): "
                          "none, iso3095 (EN ISO 3095:2013 limit), cnossos_average (CNOSSOS-EU average "
                          "network), german_low / german_high (German vertical irregularity PSD), or a "
                          "measured profile file (s [m], z [m]; used as given); added to the irregularity",
                          "choice_or_path", ROUGHNESS)
    roughness_right: str = _key("same", "-", "roughness of the right rail: same (the left rail's spectrum "
                                "or file; an independent sample of a spectrum), or any value of roughness",
                                "choice_or_path", ("same", *ROUGHNESS))
    roughness_seed: int = _key(1, "-", "seed of the left rail's roughness sample", "int")
    roughness_seed_right: int = _key(-1, "-", "seed of the right rail's roughness sample; -1: roughness_seed "
                                     "(the rails' samples are still independent: each rail spawns its own "
                                     "stream, track_models.roughness)", "int")
    roughness_wavelength_min: float | None = _key(
        None, "m", "shortest roughness wavelength (band containing it); default 0.01 m for iso3095 / "
        "cnossos_average (shorter waves are removed by the contact filter), 1 m for the German spectra; "
        ">= 0.005 m (the 1 mm profile table)", "optional_float")
    roughness_wavelength_max: float | None = _key(
        None, "m", "longest roughness wavelength (band containing it); default 1 m for iso3095 / "
        "cnossos_average (the German irregularity takes over above), 80 m for the German spectra",
        "optional_float")
    rail_modes_max_frequency: float = _key(2500.0, "Hz", "flexible track: highest natural frequency of "
                                           "the rail modes kept in each rail's modal model", "float")
    rail_length_margin: float = _key(10.0, "m", "flexible track: rail beyond the wheels' path at each "
                                     "end (hinged ends well outside it)", "float")
    rail_model: str = _key("window", "-", "flexible track: \"window\", rails that are rings of whole "
                           "sleeper bays under the car, rail_length_margin beyond its outermost wheels "
                           "each way (track_models.rail_window; cost and memory independent of the "
                           "alignment length), or \"full\", rails covering the wheels' whole path "
                           "(track_models.flexible_rail)", "choice", ("window", "full"))
    rail_contact_point: str = _key("axis", "-", "flexible track: where the wheel-rail forces act on the "
                                   "rail: \"axis\" (the beam axis, the rail's torsion not loaded) or "
                                   "\"head\" (the contact point on the head, its torsion loaded: "
                                   "track_models.head_window; window rail only)", "choice", ("axis", "head"))
    rail_head_height: float = _key(0.1193, "m", "flexible track, rail_contact_point = \"head\": height of "
                                   "the rail crown above the section's shear centre (CHN60 idealised "
                                   "section, an ESTIMATE +-15 mm: track_models.rail_head)", "float")
    head_web_stiffness: float = _key(math.inf, "N/m", "flexible track, rail_contact_point = \"head\": "
                                     "series spring of the head-web (cross-section) flexibility at the "
                                     "contact, inf for none (track_models.rail_head.head_web_stiffness "
                                     "gives an estimate)", "float")

    def __post_init__(self):
        self._check_types()
        self._check(q.positive, "radius", allow_inf=True,
                    note=" (inf or \"straight\" for tangent track; direction = \"right\" for a right-hand "
                         "curve)")
        for key in ("tangent_length", "transition_length", "curve_length"):
            self._check(q.nonnegative, key)
        if self.total_length <= 0:
            self._fail("tangent_length", "+ transition_length + curve_length must be > 0 m, got 0")
        # 150 mm is the usual metro maximum; 200 mm bounds any real track.
        self._check(q.number, "cant", minimum=0.0, maximum=0.2)
        self._check(q.number, "gauge", minimum=1.0, maximum=1.7, note=" (standard gauge 1.435 m)")
        self._check(q.number, "rail_inclination", minimum=0.0, maximum=0.1, note=" (1:40 = 0.025)")
        for key in ("sleeper_spacing", "fastener_kz", "fastener_ky", "rail_length_margin"):
            self._check(q.positive, key)
        # an Euler-Bernoulli rail means nothing far above a few kHz (shear, cross-section modes), and
        # below ~50 Hz no rail mode is left (the rail-on-pad cut-ons are at 100-160 Hz, the static
        # correction carries the rest); the bounds also keep the mesh estimate finite (2.7e152 and
        # 1e-300 Hz gave a ZeroDivisionError, found by tests/fault/test_fault_property.py 2026-12-18)
        self._check(q.number, "rail_modes_max_frequency", minimum=50.0, maximum=2.0e4)
        self._check(q.nonnegative, "cant_ramp_vertical_radius")
        self._check(q.number, "rail_head_height", minimum=0.02, maximum=0.2, note=" (CHN60: 0.1193 m)")
        if self.head_web_stiffness != math.inf:
            self._check(q.positive, "head_web_stiffness", note=" (inf for no head-web spring)")
        if self.rail_contact_point == "head" and self.rail_model != "window":
            self._fail("rail_contact_point", f"\"head\" needs rail_model = \"window\", got rail_model = "
                                             f"{self.rail_model!r}")
        for key in ("fastener_cz", "fastener_cy", "pad_loss_factor"):
            if getattr(self, key) is not None:
                self._check(q.nonnegative, key)
        # the log stores the seed as a 64-bit signed integer (random_seed attribute)
        self._check(q.integer, "irregularity_seed", minimum=0, maximum=2**63 - 1)
        self._check_roughness()

    def _check_roughness(self) -> None:
        self._check(q.integer, "roughness_seed", minimum=0, maximum=2**63 - 1)
        self._check(q.integer, "roughness_seed_right", minimum=-1, maximum=2**63 - 1,
                    note=" (-1: roughness_seed)")
        names = [n for n in (self.roughness, self.roughness_right) if n in roughness_models.NAMED_SPECTRA]
        for key in ("roughness_wavelength_min", "roughness_wavelength_max"):
            if getattr(self, key) is not None:
                self._check(q.positive, key)
        for name in names:
            lo, hi = self.roughness_band(name)
            if lo < roughness_models.SHORTEST_WAVELENGTH:
                self._fail("roughness_wavelength_min", f"must be >= {roughness_models.SHORTEST_WAVELENGTH} m "
                                                      f"(the 1 mm profile table resolves no shorter band), "
                                                      f"got {lo!r}")
            if hi <= lo:
                self._fail("roughness_wavelength_max", f"must be > roughness_wavelength_min = {lo!r} m, "
                                                      f"got {hi!r}")
            tabulated = name in roughness_models.ROUGHNESS_SPECTRA
            limit = 2.0 if tabulated else 100.0
            why = "the tabulated bands end there" if tabulated else "the record would exceed 1 km"
            if hi > limit:
                self._fail("roughness_wavelength_max", f"must be <= {limit:g} m for {name} ({why}), "
                                                      f"got {hi!r}")

    def roughness_band(self, name: str) -> tuple[float, float]:
        """(shortest, longest) roughness wavelength [m] for spectrum ``name``: the keys, else its defaults."""
        lo, hi = roughness_models.DEFAULT_BANDS[name]
        return (lo if self.roughness_wavelength_min is None else self.roughness_wavelength_min,
                hi if self.roughness_wavelength_max is None else self.roughness_wavelength_max)

    @property
    def has_roughness(self) -> bool:
        """True if either rail has a roughness (track.roughness or roughness_right not none)."""
        right = self.roughness if self.roughness_right == "same" else self.roughness_right
        return self.roughness != "none" or right != "none"

    @property
    def support(self) -> TrackParams:
        """The rail support of this track as a ``track_models.params.TrackParams`` (radius: the
        circular curve's); an absent fastener_cz / fastener_cy from pad_loss_factor if given
        (`pad_damping` with the rail section's mass per length), else DEFAULT_TRACK's."""
        from track_models.sections import by_name

        cz, cy = self.fastener_cz, self.fastener_cy
        eta = self.pad_loss_factor
        mass = by_name(self.rail_section).mass_per_length
        d_f = self.sleeper_spacing
        if cz is None:
            cz = DEFAULT_TRACK.cz if eta is None else pad_damping(self.fastener_kz, d_f, mass, eta)
        if cy is None:
            cy = DEFAULT_TRACK.cy if eta is None else pad_damping(self.fastener_ky, d_f, mass, eta)
        return TrackParams(sleeper_spacing=self.sleeper_spacing, kz=self.fastener_kz, cz=cz,
                           ky=self.fastener_ky, cy=cy, radius=self.radius)

    def rail_on_pad_modes(self) -> dict[str, tuple[float, float]]:
        """{"vertical", "lateral"}: (f_0 [Hz], damping ratio [-]) of the rail-on-pad resonance of this
        support (``track_models.params.rail_on_pad_mode``, the rail section's mass per length)."""
        from track_models.sections import by_name

        mass = by_name(self.rail_section).mass_per_length
        support = self.support
        return {"vertical": rail_on_pad_mode(support.kz, support.cz, support.sleeper_spacing, mass),
                "lateral": rail_on_pad_mode(support.ky, support.cy, support.sleeper_spacing, mass)}

    @property
    def cant_mm(self) -> float:
        """Cant [mm]."""
        return self.cant / MM

    @property
    def cant_ramp_rounding(self) -> float:
        """Length of the parabolic rounding at each end of the cant ramp [m]: R_v h / (2 L_t), at most
        the transition length L_t (a short, steep ramp is rounded over its whole length, i.e. with a
        smaller R_v; `cosim.run` logs it); 0 without cant, without a transition (a cant step is not
        rounded) or with R_v = 0."""
        if self.cant == 0.0 or self.transition_length == 0.0 or self.cant_ramp_vertical_radius == 0.0:
            return 0.0
        wanted = self.cant_ramp_vertical_radius * self.cant / (2.0 * self.transition_length)
        return min(wanted, self.transition_length)

    @property
    def is_straight(self) -> bool:
        """True for tangent track (radius = inf)."""
        return math.isinf(self.radius)

    @property
    def curvature(self) -> float:
        """Signed curvature of the circular curve [1/m]: > 0 left-hand, < 0 right-hand, 0 straight."""
        if self.is_straight:
            return 0.0
        return (1.0 if self.direction == "left" else -1.0) / self.radius

    @property
    def total_length(self) -> float:
        """Length of the whole alignment, tangent + transition + curve [m]."""
        return self.tangent_length + self.transition_length + self.curve_length


@dataclass(frozen=True)
class OperationSpec(_Section):
    """[operation]: running speed and friction."""

    section: ClassVar[str] = "operation"
    speed: float = _key(50.0 * KMH, "m/s", "forward speed of the car", "float",
                        alias=("speed_kmh", KMH, "km/h"))
    friction: float = _key(0.35, "-", "wheel-rail friction coefficient mu", "float")

    def __post_init__(self):
        self._check_types()
        self._check(q.positive, "speed")
        self._check(q.number, "friction", minimum=0.0, strict_minimum=True, maximum=1.0)

    @property
    def speed_kmh(self) -> float:
        """Forward speed [km/h]."""
        return self.speed / KMH


@dataclass(frozen=True)
class ContactSpec(_Section):
    """[contact]: wheel profile, normal and tangential contact models, elastic constants."""

    section: ClassVar[str] = "contact"
    wheel_profile: str = _key("s1002", "-", "wheel profile name (contact.profiles) or profile file",
                              "choice_or_path", WHEEL_PROFILES)
    normal_model: str = _key("hertz", "-", "normal contact model", "choice", NORMAL_MODELS)
    fastsim_nx: int = _key(10, "-", "FASTSIM grid cells along the rolling direction", "int")
    fastsim_ny: int = _key(10, "-", "FASTSIM grid strips across the rolling direction", "int")
    # Default 'blended' (Vollebregt & Voltr 2023, as in CONTACT's simpflex): Kalker's single weighted L
    # underestimates combined longitudinal+lateral creep forces by 20-40 %
    # (tests/unit/test_contact_fastsim.py),
    # and curving produces exactly such combined creepage.
    flexibility: str = _key("blended", "-", "FASTSIM flexibility (contact.fastsim): blended (Vollebregt & "
                            "Voltr 2023), original (L1, L2, L3) or weighted (one L)", "choice", FLEXIBILITIES)
    young_modulus: float = _key(2.06e11, "Pa", "Young's modulus E of wheel and rail steel", "float")
    poisson_ratio: float = _key(0.28, "-", "Poisson's ratio nu of wheel and rail steel", "float")
    shear_modulus: float = _key(8.0e10, "Pa", "shear modulus G of wheel and rail steel", "float")
    normal_damping: float = _key(1.5, "s/m", "Hunt-Crossley damping chi of the normal contact, "
                                 "N = k delta^1.5 (1 + chi d(delta)/dt) (contact.kernels)", "float")
    transient_creep: str = _key("relaxation", "-", "non-steady creep (contact.transient): relaxation (creep "
                                "forces lag the creepage, dF/ds = (F_ss - F)/L) or steady (FASTSIM as is)",
                                "choice", TRANSIENT_CREEP)
    relaxation_factor: float = _key(3.0 * math.pi / 16.0, "-", "relaxation length L / contact semi-axis a "
                                    "(3 pi/16: mean delay of Kalker's non-steady simplified theory, "
                                    "contact.transient)", "float")
    friction_law: str = _key("constant", "-", "friction law (contact.friction): constant mu = "
                             "operation.friction (the paper) or polach (mu falls with the creep velocity, "
                             "Polach 2005 Wear 258:992, mu0 = operation.friction)", "choice", FRICTION_LAWS)
    polach_A: float = _key(0.40, "-", "Polach's A = mu_inf / mu0 (Polach 2005 Table 2, dry rail)", "float")
    polach_B: float = _key(0.60, "s/m", "Polach's exponential decrease B (Polach 2005 Table 2, dry rail; "
                           "wet 0.20 s/m)", "float")
    roughness_filter: str = _key("hertz_1d", "-", "contact filter on the rail profile the wheel sees when "
                                 "there is roughness or a worn profile (contact.patch_filter): hertz_1d "
                                 "(elliptic weight over the static patch length 2a, H = 2 J1(ka)/(ka)), "
                                 "remington_2d (average over the static ellipse, laterally incoherent "
                                 "roughness) or none", "choice", ROUGHNESS_FILTERS)

    def __post_init__(self):
        self._check_types()
        for key in ("fastsim_nx", "fastsim_ny"):
            self._check(q.integer, key, minimum=2, maximum=200)
        for key in ("young_modulus", "shear_modulus"):
            self._check(q.positive, key)
        self._check(q.number, "poisson_ratio", minimum=0.0, maximum=0.5, strict_minimum=True,
                    strict_maximum=True)
        self._check(q.nonnegative, "normal_damping")
        self._check(q.number, "relaxation_factor", minimum=0.0, maximum=10.0, strict_minimum=True)
        self._check(q.number, "polach_A", minimum=0.0, maximum=1.0)
        self._check(q.nonnegative, "polach_B")


@dataclass(frozen=True)
class SolverSpec(_Section):
    """[solver]: time step, how far to run, start state and logging interval."""

    section: ClassVar[str] = "solver"
    time_step: float = _key(7e-5, "s", "integration time step (7e-5 s = 1 mm of travel at 50 km/h, "
                            "paper Sec. 3.2)", "float")
    distance: float | None = _key(None, "m", "distance travelled by the car; default: the whole "
                                  "alignment (track.total_length); exclusive with duration", "optional_float")
    duration: float | None = _key(None, "s", "simulated time instead of distance (distance = "
                                  "duration * speed); exclusive with distance", "optional_float")
    start: str = _key("steady", "-", "initial state: steady (static equilibrium, rolling at speed) or "
                      "rest", "choice", STARTS)
    log_every: int = _key(1, "-", "log every n-th time step", "int")
    creep_update: str = _key("per_step", "-", "creep forces (FASTSIM) once per time step (per_step) or in "
                             "every residual evaluation (residual); the normal contact is always in every "
                             "residual", "choice", CREEP_UPDATES)
    max_airborne_time: float = _key(0.01, "s", "longest time a wheel may run without contact force (a "
                                    "hop over a kink or a deep corrugation) before the run stops with "
                                    "ContactLossError; 0: stop at the first unloaded step", "float")
    max_wheel_lift: float = _key(5e-3, "m", "largest gap at an unloaded wheel before ContactLossError "
                                 "(5 mm: the wheel-lift limit of EN 14363's twist test)", "float",
                                 alias=("max_wheel_lift_mm", MM, "mm"))

    def __post_init__(self):
        self._check_types()
        self._check(q.nonnegative, "max_airborne_time")
        self._check(q.positive, "max_wheel_lift")
        self._check(q.number, "time_step", minimum=0.0, strict_minimum=True, maximum=MAX_TIME_STEP)
        if self.distance is not None and self.duration is not None:
            self._fail("distance", f"and duration are exclusive; got distance = {self.distance!r} m "
                                   f"and duration = {self.duration!r} s")
        for key in ("distance", "duration"):
            if getattr(self, key) is not None:
                self._check(q.positive, key)
        self._check(q.integer, "log_every", minimum=1)


SECTION_TYPES: dict[str, type[_Section]] = {
    "vehicle": VehicleSpec,
    "track": TrackSpec,
    "operation": OperationSpec,
    "contact": ContactSpec,
    "solver": SolverSpec,
}
TOP_KEYS = ("name", "description")


def _aliases(cls: type[_Section]) -> dict[str, tuple[str, float, str]]:
    """input alias key -> (SI field name, factor to SI, alias unit)."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.metadata["alias"]:
            alias, factor, unit = f.metadata["alias"]
            out[alias] = (f.name, factor, unit)
    return out


def _section_from_dict(cls: type[_Section], data: Any, base_dir: Path | None) -> _Section:
    if not isinstance(data, Mapping):
        raise ScenarioError(f"[{cls.section}] must be a table, got {data!r}")
    names = [f.name for f in dataclasses.fields(cls)]
    kinds = {f.name: f.metadata["kind"] for f in dataclasses.fields(cls)}
    aliases = _aliases(cls)
    kwargs: dict[str, Any] = {}
    given_as: dict[str, str] = {}  # SI field -> alias key it was given as
    for key, value in data.items():
        if key in aliases:
            target, factor, unit = aliases[key]
            if target in data:
                raise ScenarioError(f"[{cls.section}] give either {key} [{unit}] or {target} "
                                    f"[SI], not both")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
                raise ScenarioError(f"[{cls.section}] {key} must be a number [{unit}], got {value!r}")
            kwargs[target] = value * factor
            given_as[target] = f"{key} = {value!r} {unit}"
        elif key in names:
            if kinds[key] == "choice_or_path" and isinstance(value, str) and base_dir is not None:
                # Files are named relative to the scenario file; store them absolute so the resolved
                # scenario (and the log's copy of it) means the same file from anywhere.
                candidate = base_dir / value
                if value not in cls.__dataclass_fields__[key].metadata["choices"] and candidate.is_file():
                    value = str(candidate.resolve())
            kwargs[key] = value
        else:
            raise ScenarioError(f"unknown key '{key}' in [{cls.section}]"
                                f"{_suggest(key, names + list(aliases))}")
    try:
        return cls(**kwargs)
    except ScenarioError as e:
        note = next((f" (given as {text})" for target, text in given_as.items()
                     if str(e).startswith(f"[{cls.section}] {target} ")), "")
        raise ScenarioError(f"{e}{note}") from None


# --------------------------------------------------------------------------------------------------
# TOML output (tomllib reads only; the resolved scenario is simple enough to write by hand)


def _float_text(value: float) -> str:
    """Text that reads back as exactly `value`: repr, or the shortest scientific form for large values
    (4e+07 rather than 40000000.0)."""
    text = repr(value)
    if abs(value) < 1e6:
        return text
    for digits in range(17):
        sci = f"{value:.{digits}e}"
        if float(sci) == value:
            return sci if len(sci) < len(text) else text  # TOML accepts both forms
    return text


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return _float_text(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # JSON string escapes are valid TOML basic strings
    raise TypeError(f"cannot write {value!r} as a TOML value")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: name, description and the five sections, SI units inside.

    Build with `Scenario.from_toml(path)`, `Scenario.from_dict(d)` or `Scenario()` (all defaults);
    derive variants with `with_overrides({"track.radius": 400.0})`.
    """

    name: str = "scenario"
    description: str = ""
    vehicle: VehicleSpec = field(default_factory=VehicleSpec)
    track: TrackSpec = field(default_factory=TrackSpec)
    operation: OperationSpec = field(default_factory=OperationSpec)
    contact: ContactSpec = field(default_factory=ContactSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    source: str = field(default="<dict>", compare=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME_PATTERN.match(self.name):
            raise ScenarioError(f"name must be a non-empty string of letters, digits and _ . + - "
                                f"(it names the output folder), got {self.name!r}")
        if not isinstance(self.description, str):
            raise ScenarioError(f"description must be a string, got {self.description!r}")
        for section, cls in SECTION_TYPES.items():
            if not isinstance(getattr(self, section), cls):
                raise ScenarioError(f"{section} must be a {cls.__name__}, got {getattr(self, section)!r}")

    # -- derived quantities ----------------------------------------------------------------------

    @property
    def run_distance(self) -> float:
        """Distance the car travels [m]: solver.distance, else duration * speed, else the alignment length."""
        if self.solver.distance is not None:
            return self.solver.distance
        if self.solver.duration is not None:
            return self.solver.duration * self.operation.speed
        return self.track.total_length

    @property
    def run_duration(self) -> float:
        """Simulated time [s] at constant speed."""
        if self.solver.duration is not None:
            return self.solver.duration
        return self.run_distance / self.operation.speed

    @property
    def n_steps(self) -> int:
        """Number of integration time steps."""
        return int(math.ceil(self.run_duration / self.solver.time_step - 1e-9))

    @property
    def n_logged_steps(self) -> int:
        """Number of logged steps (every solver.log_every-th step, the first included)."""
        return (self.n_steps + self.solver.log_every - 1) // self.solver.log_every

    # -- construction ----------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<dict>",
                  base_dir: str | Path | None = None) -> Scenario:
        """Validate a nested dict (the parsed TOML) into a Scenario.

        Parameters
        ----------
        data : mapping  ``{"name": ..., "track": {"radius": ...}, ...}``; missing keys take defaults.
        source : str  Where the dict came from, used in error messages (a file path, "<dict>").
        base_dir : path  Folder that relative profile/irregularity file names are relative to.
        """
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{source}: a scenario must be a table, got {type(data).__name__}")
        base = Path(base_dir) if base_dir is not None else None
        kwargs: dict[str, Any] = {}
        try:
            for key, value in data.items():
                if key in SECTION_TYPES:
                    kwargs[key] = _section_from_dict(SECTION_TYPES[key], value, base)
                elif key in TOP_KEYS:
                    kwargs[key] = value
                elif key == "sweep":
                    raise ScenarioError("this is a sweep file ([sweep] table); run it with `cosim sweep` "
                                        "or cosim.sweep_file.load_sweep")
                elif isinstance(value, Mapping):
                    raise ScenarioError(f"unknown section [{key}]{_suggest(key, SECTION_TYPES, '[{}]')} "
                                        f"(sections: {', '.join(SECTION_TYPES)})")
                else:
                    hint = _suggest(key, list(TOP_KEYS) + list(SECTION_TYPES))
                    raise ScenarioError(f"unknown key '{key}'{hint} (top-level keys: {', '.join(TOP_KEYS)})")
            return cls(**kwargs, source=source)
        except ScenarioError as e:
            raise ScenarioError(f"{source}: {e}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read and validate a scenario file; ``name`` defaults to the file stem."""
        path = Path(path)
        data = _read_toml(path)
        if "name" not in data and "sweep" not in data:
            data = {"name": path.stem, **data}
        return cls.from_dict(data, source=str(path), base_dir=path.parent)

    def with_overrides(self, overrides: Mapping[str, Any]) -> Scenario:
        """A copy with dotted keys replaced, e.g. ``{"track.radius": 400.0, "operation.speed_kmh": 60}``.

        Non-SI keys replace their SI counterpart, and distance/duration replace each other. The result is
        validated like a file (unknown keys and bad values raise ScenarioError).
        """
        data = self.to_dict()
        for key, value in overrides.items():
            parts = str(key).split(".")
            if len(parts) == 1 and parts[0] in TOP_KEYS:
                data[parts[0]] = value
                continue
            if len(parts) != 2:
                raise ScenarioError(f"{self.source}: override key {key!r} must be 'section.key' "
                                    f"(sections: {', '.join(SECTION_TYPES)}) or one of {', '.join(TOP_KEYS)}")
            section, name = parts
            if section not in SECTION_TYPES:
                raise ScenarioError(f"{self.source}: unknown section [{section}] in override {key!r}"
                                    f"{_suggest(section, SECTION_TYPES, '[{}]')}")
            table = dict(data.get(section, {}))
            aliases = _aliases(SECTION_TYPES[section])
            if name in aliases:
                table.pop(aliases[name][0], None)
            for alias, (target, _, _) in aliases.items():
                if name == target:
                    table.pop(alias, None)
            if section == "solver" and name in ("distance", "duration"):
                table.pop("duration" if name == "distance" else "distance", None)
            table[name] = value
            data[section] = table
        keys = ", ".join(f"{k}={v!r}" for k, v in overrides.items())
        return Scenario.from_dict(data, source=f"{self.source} with {keys}")

    # -- output ----------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Nested dict of every key with SI names (absent optional keys omitted)."""
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        for section in SECTION_TYPES:
            spec = getattr(self, section)
            out[section] = {f.name: getattr(spec, f.name) for f in dataclasses.fields(spec)
                            if getattr(spec, f.name) is not None}
        return out

    def to_toml(self) -> str:
        """The resolved scenario as TOML: every key, SI names, a unit comment on each line.

        ``Scenario.from_toml`` of this text gives back an equal Scenario.
        """
        lines = [f"# resolved scenario (SI units); from {self.source}",
                 f"name = {_toml_value(self.name)}",
                 f"description = {_toml_value(self.description)}"]
        for section in SECTION_TYPES:
            spec = getattr(self, section)
            lines += ["", f"[{section}]"]
            for f in dataclasses.fields(spec):
                value = getattr(spec, f.name)
                unit = f.metadata["unit"]
                comment = f"[{unit}] {f.metadata['doc']}" if unit != "-" else f.metadata["doc"]
                if f.metadata["alias"] and value is not None:
                    alias, factor, alias_unit = f.metadata["alias"]
                    comment += f" (= {value / factor:.6g} {alias_unit})"
                if value is None:
                    derived = {"distance": f"{self.run_distance!r}", "duration": f"{self.run_duration!r}"}
                    lines.append(f"# {f.name} = {derived.get(f.name, '')}  # not set: {comment}")
                else:
                    lines.append(f"{f.name} = {_toml_value(value)}  # {comment}")
        return "\n".join(lines) + "\n"

    @staticmethod
    def describe() -> str:
        """The table of every scenario key: section, key, type, unit, default, meaning."""
        rows = [("", "name", "str", "-", "(file stem)", "scenario name; names the output folder"),
                ("", "description", "str", "-", '""', "free text")]
        for section, cls in SECTION_TYPES.items():
            for f in dataclasses.fields(cls):
                meta = f.metadata
                kind = {"choice": "str", "choice_or_path": "str|path", "radius": "float|str",
                        "optional_float": "float"}.get(meta["kind"], meta["kind"])
                default = "(unset)" if f.default is None else _toml_value(f.default)
                doc = meta["doc"]
                if meta["choices"]:
                    doc += f" {{{', '.join(meta['choices'])}}}"
                if meta["alias"]:
                    alias, factor, alias_unit = meta["alias"]
                    rows.append((section, alias, kind, alias_unit, f"{f.default / factor:g}",
                                 f"input form of {f.name}, converted on load"))
                rows.append((section, f.name, kind, meta["unit"], default, doc))
        widths = [max(len(r[i]) for r in rows) for i in range(5)]
        header = ("section", "key", "type", "unit", "default", "description")
        widths = [max(w, len(h)) for w, h in zip(widths, header, strict=False)]

        def fmt(r):
            return "  ".join(c.ljust(w) for c, w in zip(r[:5], widths, strict=True)) + "  " + r[5]

        lines = ["scenario keys (TOML; every key optional; SI units inside, non-SI input keys carry the "
                 "unit in their name)", "", fmt(header), fmt(tuple("-" * w for w in widths) + ("-" * 11,))]
        lines += [fmt(r) for r in rows]
        lines += ["", "sweep files: [sweep] base = \"<scenario.toml>\", optional name, [sweep.set] "
                  "{\"section.key\" = value}, [sweep.grid] {\"section.key\" = [values]} (cartesian product), "
                  "optional cases = [{...}, ...] (keys varied together, times the grid)"]
        return "\n".join(lines)


def _read_toml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: malformed TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: not a UTF-8 text file: {e}") from None


# --------------------------------------------------------------------------------------------------
# command-line overrides and sweeps


def parse_set(text: str) -> tuple[str, Any]:
    """Parse one ``--set key=value``: dotted key, value as a TOML literal (bare words are strings).

    ``track.radius=300`` -> ("track.radius", 300); ``track.radius=inf`` -> inf;
    ``track.flexible=true`` -> True; ``track.direction=right`` or ``="right"`` -> "right".
    """
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw:
        raise ScenarioError(f"--set expects key=value (e.g. track.radius=300), got {text!r}")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)?", key):
        raise ScenarioError(f"--set key must be 'section.key' (e.g. track.radius), got {key!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z0-9_./\\:+-]+", raw):
            value = raw  # a bare word such as right or a file path
        else:
            raise ScenarioError(f"--set {key}: cannot parse value {raw!r} as a TOML literal") from None
    return key, value


def parse_sets(items) -> dict[str, Any]:
    """Several ``--set`` items into an overrides dict (later items win)."""
    return dict(parse_set(item) for item in items or ())
