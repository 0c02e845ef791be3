"""Rail cross-section properties (CHN60, UIC60) for the rail beam models, each value with its source.

All values are SI inside: E and G [Pa], density [kg/m^3], area [m^2], second moments [m^4],
mass per length [kg/m], height and foot width [m]. "Vertical bending" means bending about the
horizontal (lateral) axis of the section, i.e. the stiffness against vertical deflection u_z; in the
paper's notation this is I_y (Eq. 17) and the lateral one is I_z (Eq. 16).

The numbers and their citations come from `shared/data/rail_section_properties.txt` (header of that
file); each field's source text is carried in `RailSection.source` so that a result can say where
its rail came from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import quantities as q

__all__ = ["RailSection", "CHN60", "UIC60", "by_name", "shear_modulus_from_poisson"]

#: Poisson ratio of rail steel used when a source gives E but no G.
DEFAULT_POISSON_RATIO = 0.3

# Relative mismatch allowed between density * area and the catalogue mass per length. The catalogue
# mass includes rounding of the profile drawing and the density is a nominal steel value (7800 vs
# 7850 kg/m^3 in different sources, 0.6 %), so a few percent flags a unit slip (cm^2 vs m^2) but not
# the ordinary scatter between sources.
_MASS_CONSISTENCY_TOLERANCE = 0.03

#: The fields that must be finite and > 0, with their units.
_POSITIVE_FIELDS = {
    "E": "Pa", "G": "Pa", "density": "kg/m^3", "area": "m^2", "I_vertical": "m^4", "I_lateral": "m^4",
    "torsion_constant": "m^4", "polar_moment": "m^4", "mass_per_length": "kg/m", "height": "m",
    "foot_width": "m",
}


def shear_modulus_from_poisson(young_modulus: float, poisson_ratio: float = DEFAULT_POISSON_RATIO) -> float:
    """Shear modulus of an isotropic material, G = E / (2 (1 + nu)).

    Parameters
    ----------
    young_modulus : float  Young's modulus E [Pa].
    poisson_ratio : float  Poisson ratio nu [-], -1 < nu < 0.5.

    Returns
    -------
    float  Shear modulus G [Pa].
    """
    q.positive("young_modulus", young_modulus, "Pa")
    q.number("poisson_ratio", poisson_ratio, minimum=-1.0, maximum=0.5, strict_minimum=True,
             strict_maximum=True)
    return young_modulus / (2.0 * (1.0 + poisson_ratio))


@dataclass(frozen=True)
class RailSection:
    """Cross-section and material of a rail, as used by the Euler-Bernoulli rail beam.

    Parameters
    ----------
    name : str  Section name, e.g. "CHN60".
    E : float  Young's modulus [Pa].
    G : float  Shear modulus (the paper's M_s) [Pa].
    density : float  Steel density rho [kg/m^3]; torsional inertia per length is rho * polar_moment.
    area : float  Cross-section area A [m^2].
    I_vertical : float  Second moment for vertical bending, about the horizontal axis [m^4]
        (the paper's I_y in Eq. 17).
    I_lateral : float  Second moment for lateral bending, about the vertical axis [m^4]
        (the paper's I_z in Eq. 16).
    torsion_constant : float  St-Venant torsion constant J (the paper's I_d) [m^4].
    polar_moment : float  Polar second moment I0 = I_vertical + I_lateral [m^4] (the paper's I_0).
    mass_per_length : float  Catalogue mass per unit length m [kg/m]; used as the translational
        inertia of the beam (the paper's m).
    height : float  Rail height [m].
    foot_width : float  Width of the rail foot [m]; sets the default roll stiffness of a fastener.
    source : Mapping[str, str]  Source text per field name.

    Raises
    ------
    ValueError  A non-finite or non-positive value, a polar moment smaller than either bending moment,
        or density * area inconsistent with mass_per_length by more than 3 % (a unit slip).
    """

    name: str
    E: float
    G: float
    density: float
    area: float
    I_vertical: float
    I_lateral: float
    torsion_constant: float
    polar_moment: float
    mass_per_length: float
    height: float
    foot_width: float
    source: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        for field_name, unit in _POSITIVE_FIELDS.items():
            q.positive(f"{field_name} of rail section {self.name}", getattr(self, field_name), unit)
        if self.polar_moment < max(self.I_vertical, self.I_lateral):
            raise ValueError(
                f"polar_moment of rail section {self.name} ({self.polar_moment!r} m^4) must be "
                f">= each bending moment (I_vertical={self.I_vertical!r}, "
                f"I_lateral={self.I_lateral!r} m^4)"
            )
        if self.G >= self.E:
            raise ValueError(
                f"G of rail section {self.name} ({self.G!r} Pa) must be < E ({self.E!r} Pa) "
                f"for an isotropic steel"
            )
        mass_from_density = self.density * self.area
        mismatch = abs(mass_from_density - self.mass_per_length) / self.mass_per_length
        if mismatch > _MASS_CONSISTENCY_TOLERANCE:
            raise ValueError(
                f"rail section {self.name}: density * area = {mass_from_density:.3f} kg/m differs "
                f"from mass_per_length = {self.mass_per_length!r} kg/m by {100 * mismatch:.1f} % "
                f"(> {100 * _MASS_CONSISTENCY_TOLERANCE:.0f} %); check the units"
            )
        # A plain dict copy (not a MappingProxyType) so that sections pickle for parallel sweeps.
        object.__setattr__(self, "source", dict(self.source))

    @property
    def bending_stiffness_vertical(self) -> float:
        """EI for vertical bending [N m^2]."""
        return self.E * self.I_vertical

    @property
    def bending_stiffness_lateral(self) -> float:
        """EI for lateral bending [N m^2]."""
        return self.E * self.I_lateral

    @property
    def torsional_stiffness(self) -> float:
        """St-Venant torsional stiffness G J [N m^2]."""
        return self.G * self.torsion_constant

    @property
    def torsional_inertia(self) -> float:
        """Rotary inertia about the beam axis per unit length, rho I0 [kg m]."""
        return self.density * self.polar_moment


_CM2 = 1e-4
_CM4 = 1e-8
_DATA_FILE = "shared/data/rail_section_properties.txt"

_CHN60_E = 2.059e11
CHN60 = RailSection(
    name="CHN60", E=_CHN60_E, G=shear_modulus_from_poisson(_CHN60_E), density=7800.0, area=77.45 * _CM2,
    I_vertical=3217.0 * _CM4, I_lateral=524.0 * _CM4, torsion_constant=210.4 * _CM4,
    polar_moment=3741.0 * _CM4, mass_per_length=60.64, height=0.176, foot_width=0.150,
    source={
        "standard": "Chinese 60 kg/m rail, GB 2585 / TB/T 2344; values as collected in " + _DATA_FILE,
        "E": "Zhai, Wang & Lin (2004) J. Sound Vib. 270:673-683; Hindawi Adv. Civ. Eng. 2021, "
        "art. 8847633, Table 2",
        "G": "G = E / (2 (1 + nu)) with nu = 0.3 (no source gives G for CHN60)",
        "density": "paper Sec. 3.2: 7800 kg/m^3 for the 60 kg/m rail used in China",
        "area": "public OpenSees Tcl track model (Ar = 7.745e-3 m^2)",
        "I_vertical": "Zhai et al. (2004) as coded in GitHub DanielCanteroNTNU/TTB-2D; "
        "Hindawi ACE 2021/8847633 Table 2 (3.217e-5 m^4)",
        "I_lateral": "Hindawi ACE 2021/8847633 Table 2 (5.24e-6 m^4); OpenSees Tcl (Irz = 5.24e-6)",
        "torsion_constant": "OpenSees Tcl (Jr = 2.104e-6 m^4); Hindawi SV 2019/2015465 implies ~2.4-2.5e-6",
        "polar_moment": "Hindawi ACE 2021/8847633 Table 2 (3.741e-5 m^4) = I_vertical + I_lateral",
        "mass_per_length": "Zhai et al. (2004); Hindawi ACE 2021/8847633 Table 2 (60.64 kg/m)",
        "height": "railroad-fastener.com '60kg/m rail parameters' (176 mm)",
        "foot_width": "railroad-fastener.com '60kg/m rail parameters' (bottom 150 mm)",
    },
)

_UIC60_E = 2.1e11
UIC60 = RailSection(
    name="UIC60", E=_UIC60_E, G=shear_modulus_from_poisson(_UIC60_E), density=7850.0, area=76.86 * _CM2,
    I_vertical=3055.0 * _CM4, I_lateral=512.9 * _CM4, torsion_constant=186.7 * _CM4,
    polar_moment=(3055.0 + 512.9) * _CM4, mass_per_length=60.34, height=0.172, foot_width=0.150,
    source={
        "standard": "UIC 60 (EN 13674-1 / UIC 860); values as collected in " + _DATA_FILE + " from GitHub "
        "xcfem/xc bs_en_13674-1_rail_sections.json",
        "E": "nominal rail steel 2.1e11 Pa (EN 13674-1 gives no E)",
        "G": "G = E / (2 (1 + nu)) with nu = 0.3",
        "density": "nominal steel 7850 kg/m^3 (60.34 kg/m / 76.86 cm^2 = 7851 kg/m^3)",
        "area": "EN 13674-1 via xcfem/xc (76.86 cm^2)",
        "I_vertical": "EN 13674-1 via xcfem/xc 'Ix' (3055 cm^4)",
        "I_lateral": "EN 13674-1 via xcfem/xc (512.9 cm^4)",
        "torsion_constant": "ESTIMATE: thin-walled value 186.7 cm^4 computed by xcfem/xc, "
        "not a catalogue value",
        "polar_moment": "I_vertical + I_lateral (as for CHN60)",
        "mass_per_length": "EN 13674-1 via xcfem/xc (60.34 kg/m)",
        "height": "EN 13674-1 via xcfem/xc (172 mm)",
        "foot_width": "EN 13674-1 via xcfem/xc (150 mm)",
    },
)

_BY_NAME = {"CHN60": CHN60, "UIC60": UIC60}


def by_name(name: str) -> RailSection:
    """The named rail section ("CHN60" or "UIC60", case-insensitive).

    Raises
    ------
    ValueError  Unknown name; the message lists the known names.
    """
    key = str(name).upper()
    if key not in _BY_NAME:
        raise ValueError(f"unknown rail section {name!r}; known sections: {', '.join(sorted(_BY_NAME))}")
    return _BY_NAME[key]
