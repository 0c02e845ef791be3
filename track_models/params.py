"""The rail-support parameter set: the one declaration of the fastener values and their defaults.

Every track model (`DiscreteTrack`, `periodic`, `studies`, the flexible rail in the loop), the G_c
post-processing and the scenario's ``[track]`` section take their support values from `TrackParams`;
no other module declares a default for them.

Sources of the defaults:
- sleeper_spacing 0.6 m and kz 40 MN/m: the paper's base case (Sec. 4.1 sweeps k_z around 40 MN/m and
  d_f around 0.6 m; Table 2's middle row).
- ky 15 MN/m: a typical lateral stiffness of a metro slab-track fastener (about 0.4 k_z); the paper
  publishes no k_y value. Estimate, marked as such.
- cz = cy = 50 kN s/m per fastener: the value this project has used since the start; the paper
  publishes no damping value and no published pad value backs it (it gives the rail-on-pad mode a
  damping ratio of about 0.65). Estimate, marked as such (see issue "Grow the corrugation").
- loss_factor 0: rail material damping eta of Eqs. (22)-(23), off by default as in the paper's text.
- radius inf: tangent track; curved studies set it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import quantities as q

#: Units of the fields, for messages, schemas and tables.
UNITS = {
    "sleeper_spacing": "m",
    "kz": "N/m",
    "cz": "N s/m",
    "ky": "N/m",
    "cy": "N s/m",
    "radius": "m",
    "loss_factor": "-",
}


@dataclass(frozen=True)
class TrackParams:
    """Discrete rail support, per rail and per fastener (the paper's k_z, c_z, k_y, c_y, d_f, R, eta).

    sleeper_spacing : float  Fastener spacing d_f [m], > 0.
    kz, cz : float  Vertical fastener stiffness [N/m] (> 0) and damping [N s/m] (>= 0).
    ky, cy : float  Lateral fastener stiffness [N/m] (> 0) and damping [N s/m] (>= 0).
    radius : float  Curve radius R of the rail [m], > 0; math.inf for tangent track.
    loss_factor : float  Rail material loss factor eta [-], >= 0 (E* = E (1 + i eta), Eq. 22).

    Raises ParameterError (a ValueError) naming the offending value and its unit.
    """

    sleeper_spacing: float = 0.6
    kz: float = 40e6
    cz: float = 50e3
    ky: float = 15e6
    cy: float = 50e3
    radius: float = math.inf
    loss_factor: float = 0.0

    def __post_init__(self) -> None:
        q.positive("sleeper_spacing", self.sleeper_spacing, "m")
        q.positive("kz", self.kz, "N/m")
        q.nonnegative("cz", self.cz, "N s/m")
        q.positive("ky", self.ky, "N/m")
        q.nonnegative("cy", self.cy, "N s/m")
        q.positive("radius", self.radius, "m", allow_inf=True)
        q.nonnegative("loss_factor", self.loss_factor)

    @property
    def sleeper_passing_frequency_per_speed(self) -> float:
        """1 / d_f [1/m]: the sleeper-passing frequency is this times the speed."""
        return 1.0 / self.sleeper_spacing


#: The default support (the paper's base case); import this rather than repeating the numbers.
DEFAULT_TRACK = TrackParams()
