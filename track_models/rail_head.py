"""The rail's receptance at the contact point on the head (not on the beam axis), its closed-form check
and the head-web flexibility option (issue 12, "loading the rail torsion").

Physics reason
--------------
`DiscreteTrack.receptance` applies a force on the beam axis (the shear centre) and reads the axis
displacement. A lateral wheel-rail force acts on the rail head, a height h above the shear centre: it
loads the lateral bending with F_y and the torsion with the moment h F_y, and the head moves
u_y + h phi. A vertical force at a lateral offset e from the section's symmetry plane loads the torsion
with -e F_z and the head moves vertically u_z - e phi. Sign convention (the one of the issue): phi > 0
moves the head towards +y, so a point at height z above the shear centre and lateral offset y moves
(dy, dz) = phi (z, -y).

Model
-----
`head_receptance` assembles the whole rail (u_y, u_z, phi on all free dofs of the `DiscreteTrack`
mesh) with one addition the track does not have: the lateral fastener acts at the rail foot, a depth
d = shear_centre_height - fastener_height below the shear centre, so its spring and damper see the
foot displacement u_y - d phi:

    K_fastener(u_y, phi) = [[k_y, -k_y d], [-k_y d, k_y d^2 + k_roll]]     (same form for c_y)

(`DiscreteTrack` keeps the in-plane and the out-of-plane blocks uncoupled, its docstring says so: it
has the [[k_y, 0], [0, k_roll]] part only). With a second layer the same offset is applied to the
rail-sleeper link (the sleeper moves laterally only). The full system is solved by a sparse LU per
frequency (scipy.sparse.linalg.splu); the load and the readout are the element shape functions of
u_y (or u_z) and, times h (or -e), of phi. With ``foot_coupling=False`` (or d = 0) the blocks are
uncoupled and the result is exactly H_yy + h^2 H_phiphi from `DiscreteTrack.receptance` (lateral) or
H_zz - 2 e H_zphi + e^2 H_phiphi (vertical; H_zphi != 0 only on curved track).

Closed form (the independent check), `continuous_head_receptance`: an infinite rail on a continuous
(smeared) support, s_y = k_y / d_f, c_y / d_f for lateral bending (`track_models.analytic`,
Grassie et al. 1982; Thompson 2009 Ch. 3) plus an infinite St-Venant torsion rod on a continuous
torsional foundation k_t = k_roll / d_f, c_t = c_roll / d_f (Graff, Wave Motion in Elastic Solids,
1975, Ch. 2, the rod on an elastic foundation; the same equation as the torsional wave in Thompson
2009 Sec. 3.4): G J phi'' - (k_t + i w c_t - rho I0 w^2) phi = -T delta(x) gives

    phi(x) = T exp(-gamma |x|) / (2 G J gamma),  gamma = sqrt((k_t + i w c_t - rho I0 w^2) / G J),

with Re gamma >= 0 (decaying; above the torsional cut-off the outgoing wave for exp(+i w t)). Then
H_head = H_yy + h^2 H_phiphi. It has no foot offset (d = 0), so it checks the ``foot_coupling=False``
model. With the foot offset the continuous rail is a 2 x 2 system in the wavenumber domain;
`continuous_coupled_head_receptance` integrates its inverse over the wavenumber (semi-analytic: the
slowly decaying torsion part exactly, the rest by quadrature) and checks the ``foot_coupling=True``
model; the tests also check the foot coupling statically against a hand calculation (two bays).
Measured 2026-12-18 (CHN60, default fasteners, `docs/draw_rail_head_receptance.py`): the FE head
receptance agrees with the continuous one within -5..+6 % (d = 0) and -1.5..+3 % (with d) at
50-400 Hz, mid-span above and over-fastener below it; it departs near the lateral (582 Hz) and
torsional (c_t / 2 d_f = 630 Hz) pinned-pinned frequencies, at the torsional mid-span anti-resonance
c_t / d_f = 1260 Hz, and (with d) above 1.4 kHz (+74 % at 1.5 kHz; converged in mesh and length).

Head-web flexibility (the correction option). The beam keeps the section rigid; the real web bends
(cross-section distortion) and adds a compliance in series at the contact point. The issue quotes a
section-FE result for the CHN60 head, lateral compliance at the contact point 2.7-4.9 x the beam-axis
value; the issue gives NO source for it and none was found (2026-12-18), so it is a target band, not a
reading. Two ways to set the spring k_hw (H_corrected = H_head + 1/k_hw, `with_head_web_spring`):
`head_web_stiffness` -- the web as a cantilever plate strip clamped at the foot, loaded at its free
edge by the force and by the moment of the force about the web top (plate in cylindrical bending:
a beam of flexural rigidity D = E t^3 / (12 (1 - nu^2)) per unit length, Timoshenko &
Woinowsky-Krieger, Theory of Plates and Shells, 1959, Sec. 1-2; tip formulas of a cantilever, Roark's
Formulas for Stress and Strain, Table 8.1 case 1a/3a):

    1 / k_hw = (h_w^3 / 3 + a h_w^2 + a^2 h_w) / (D L_eff),

h_w the web height, a the height of the contact point above the web top, L_eff the length of rail
over which the web bends [ESTIMATE: 2 h_w, a 45-degree spread of the point load down to the foot];
and `head_web_stiffness_for_ratio`, the k_hw that makes |H_head + 1/k_hw| / |H_axis| equal a target
ratio at one frequency.

Geometry (`HeadGeometry`, `CHN60_HEAD`). No published shear-centre height of the CHN60 (or UIC60) rail
was found in the search corpora (2026-12-18). `idealised_section` computes it [ESTIMATE] for a
three-rectangle (head, web, foot) section whose head and foot depths are fitted to the catalogue area
and lateral second moment: thin-walled I-section with unequal flanges, shear centre at
D I_head / (I_head + I_foot) above the foot flange's mid-line (D the distance between the flange
mid-lines; Timoshenko & Gere, Theory of Elastic Stability, 1961, Sec. 5.3). Head width 73 mm and foot
width 150 mm are readings (railroad-fastener.com, via shared/data/rail_section_properties.txt); the
web thickness 16.5 mm is unconfirmed ("from memory" in that file). For CHN60 this gives a head depth
57.7 mm, foot depth 11.8 mm, web height 106.5 mm and the shear centre 56.7 mm above the rail base, so
h = 119.3 mm for a contact at the crown and d = 56.7 mm for a lateral fastener force at the base. The
idealised section puts its centroid at 96 mm above the base against about 81 mm for the real rail
(UIC60: 3055 cm^4 / 377.4 cm^3), i.e. too much steel in the head: treat h and d as +-15 mm estimates.

Not modelled: warping torsion, the torsional inertia about the shear centre rather than the centroid
(the track's rho I0), the vertical offset of the vertical fastener (zero: it acts under the web).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import quantities as q
from track_models.analytic import continuous_receptance
from track_models.discrete import DiscreteTrack
from track_models.sections import CHN60, DEFAULT_POISSON_RATIO, RailSection

__all__ = [
    "HeadGeometry",
    "IdealisedSection",
    "idealised_section",
    "CHN60_HEAD",
    "head_receptance",
    "foot_offset_matrices",
    "torsion_receptance",
    "continuous_head_receptance",
    "continuous_head_receptance_of",
    "continuous_coupled_head_receptance",
    "head_web_stiffness",
    "head_web_stiffness_for_ratio",
    "with_head_web_spring",
    "WEB_EFFECTIVE_LENGTH_FACTOR",
]

#: L_eff / h_w of the head-web spring [ESTIMATE: a 45-degree spread of the point load to the foot].
WEB_EFFECTIVE_LENGTH_FACTOR = 2.0


# ----------------------------------------------------------------------------------------------------
# Geometry
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class IdealisedSection:
    """Three-rectangle rail section fitted to a catalogue area and lateral second moment.

    head_depth, foot_depth, web_height : float  Depths of the head and foot rectangles and the web
        height between them [m]. shear_centre_height : float  Shear centre above the rail base [m].
    centroid_height : float  Centroid above the rail base [m] (compare with the catalogue's).
    """

    head_depth: float
    foot_depth: float
    web_height: float
    shear_centre_height: float
    centroid_height: float


def idealised_section(section: RailSection, head_width: float, web_thickness: float) -> IdealisedSection:
    """Head and foot depths that reproduce the section's area and I_lateral, and the shear centre.

    Three rectangles: head (head_width x t_h), web (web_thickness x (H - t_h - t_f)), foot
    (foot_width x t_f). Area and I_lateral = sum t b^3 / 12 are two linear equations in t_h, t_f.
    Shear centre (thin-walled, unequal flanges): D I_head / (I_head + I_foot) above the foot mid-line.

    Parameters
    ----------
    section : RailSection  Height, foot width, area, I_lateral are used.
    head_width : float  Width of the head [m], < foot width.
    web_thickness : float  Web thickness [m], < head width.

    Raises
    ------
    ValueError  Widths out of order or no positive fit (the message names the depths found).
    """
    b_h = q.positive("head_width", head_width, "m")
    t_w = q.positive("web_thickness", web_thickness, "m")
    b_f, height = section.foot_width, section.height
    if not t_w < b_h < b_f:
        raise ValueError(
            f"need web_thickness < head_width < foot_width, got {t_w!r} m, {b_h!r} m, {b_f!r} m"
        )
    # area:  b_h t_h + b_f t_f + t_w (H - t_h - t_f) = A
    # I_l :  (b_h^3 t_h + b_f^3 t_f + t_w^3 (H - t_h - t_f)) / 12 = I_l
    a = np.array([[b_h - t_w, b_f - t_w], [(b_h**3 - t_w**3) / 12.0, (b_f**3 - t_w**3) / 12.0]])
    rhs = np.array([section.area - t_w * height, section.I_lateral - t_w**3 * height / 12.0])
    t_h, t_f = np.linalg.solve(a, rhs)
    web = height - t_h - t_f
    if min(t_h, t_f, web) <= 0.0:
        raise ValueError(
            f"no idealised three-rectangle section for {section.name} with head_width={b_h!r} m, "
            f"web_thickness={t_w!r} m: head depth {t_h:.4f} m, foot depth {t_f:.4f} m, web {web:.4f} m"
        )
    i_head, i_foot = t_h * b_h**3 / 12.0, t_f * b_f**3 / 12.0
    flange_distance = height - t_h / 2.0 - t_f / 2.0
    shear_centre = t_f / 2.0 + flange_distance * i_head / (i_head + i_foot)
    areas = np.array([b_h * t_h, t_w * web, b_f * t_f])
    heights = np.array([height - t_h / 2.0, t_f + web / 2.0, t_f / 2.0])
    centroid = float(areas @ heights / areas.sum())
    return IdealisedSection(float(t_h), float(t_f), float(web), float(shear_centre), centroid)


@dataclass(frozen=True)
class HeadGeometry:
    """Heights of the contact point and of the fastener relative to the rail's shear centre.

    Parameters
    ----------
    shear_centre_height : float  Shear centre above the rail base [m], > 0.
    head_top_height : float  Head top (crown) above the rail base [m] (the rail height), > shear centre.
    contact_depth : float  Contact point below the head top [m], >= 0 (0: at the crown, the default;
        flange contact is some 10-15 mm lower).
    fastener_height : float  Height above the rail base at which the lateral fastener force acts [m],
        0 <= fastener_height <= shear_centre_height (0: at the base).
    lateral_offset : float  Lateral offset e of the vertical contact force from the section's symmetry
        plane [m] (sign as y; used by direction="vertical").
    web_thickness : float  Web thickness t_w [m], > 0 (head-web spring).
    web_height : float  Web height h_w between head and foot [m], > 0 (head-web spring).
    head_depth : float  Head depth [m], > 0; the contact is a = head_depth - contact_depth above the
        web top.

    Raises ParameterError (ValueError) naming the value; ValueError if the heights are out of order.
    """

    shear_centre_height: float
    head_top_height: float
    contact_depth: float = 0.0
    fastener_height: float = 0.0
    lateral_offset: float = 0.0
    web_thickness: float = 0.0165
    web_height: float = 0.1
    head_depth: float = 0.05

    def __post_init__(self) -> None:
        q.positive("shear_centre_height", self.shear_centre_height, "m")
        q.positive("head_top_height", self.head_top_height, "m")
        q.nonnegative("contact_depth", self.contact_depth, "m")
        q.nonnegative("fastener_height", self.fastener_height, "m")
        q.finite("lateral_offset", self.lateral_offset, "m")
        q.positive("web_thickness", self.web_thickness, "m")
        q.positive("web_height", self.web_height, "m")
        q.positive("head_depth", self.head_depth, "m")
        if self.head_top_height <= self.shear_centre_height:
            raise ValueError(
                f"head_top_height={self.head_top_height!r} m must be above "
                f"shear_centre_height={self.shear_centre_height!r} m"
            )
        if self.contact_height < 0.0:
            raise ValueError(
                f"contact_depth={self.contact_depth!r} m puts the contact below the shear centre "
                f"(head top {self.head_top_height!r} m, shear centre {self.shear_centre_height!r} m)"
            )
        if self.fastener_height > self.shear_centre_height:
            raise ValueError(
                f"fastener_height={self.fastener_height!r} m must not be above "
                f"shear_centre_height={self.shear_centre_height!r} m"
            )
        if self.contact_depth > self.head_depth:
            raise ValueError(
                f"contact_depth={self.contact_depth!r} m is below the head (head_depth={self.head_depth!r} m)"
            )

    @property
    def contact_height(self) -> float:
        """h: height of the contact point above the shear centre [m]."""
        return self.head_top_height - self.contact_depth - self.shear_centre_height

    @property
    def foot_depth(self) -> float:
        """d: depth of the lateral fastener force below the shear centre [m]."""
        return self.shear_centre_height - self.fastener_height

    @property
    def contact_above_web(self) -> float:
        """a: height of the contact point above the web top [m]."""
        return self.head_depth - self.contact_depth

    @classmethod
    def idealised(cls, section: RailSection, head_width: float, web_thickness: float,
                  **options) -> HeadGeometry:
        """Geometry from `idealised_section` [ESTIMATE]; options: contact_depth, fastener_height,
        lateral_offset."""
        ideal = idealised_section(section, head_width, web_thickness)
        return cls(shear_centre_height=ideal.shear_centre_height, head_top_height=section.height,
                   web_thickness=web_thickness, web_height=ideal.web_height, head_depth=ideal.head_depth,
                   **options)


#: CHN60 head [ESTIMATE from `idealised_section`: head width 73 mm (reading), web 16.5 mm (unconfirmed)]:
#: shear centre 56.7 mm above the base, h = 119.3 mm (crown contact), d = 56.7 mm.
CHN60_HEAD = HeadGeometry.idealised(CHN60, head_width=0.073, web_thickness=0.0165)


# ----------------------------------------------------------------------------------------------------
# FE receptance at the head
# ----------------------------------------------------------------------------------------------------
def _check_geometry(geometry) -> HeadGeometry:
    if not isinstance(geometry, HeadGeometry):
        raise ValueError(f"geometry must be a HeadGeometry, got {geometry!r}")
    return geometry


def _check_track(track) -> DiscreteTrack:
    if not isinstance(track, DiscreteTrack):
        raise ValueError(f"track must be a DiscreteTrack, got {track!r}")
    return track


def _frequencies(track: DiscreteTrack, freqs) -> np.ndarray:
    """The frequencies [Hz] checked as `DiscreteTrack.receptance` checks them (one rule, same package)."""
    return track._check_frequencies(freqs)


def foot_offset_matrices(track: DiscreteTrack, foot_depth: float) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness and damping to add to the track's so that the lateral fastener acts at u_y - d phi."""
    mesh = track.mesh
    n = mesh.n_dofs
    fast = mesh.node_dofs[mesh.fastener_nodes]
    uy, phi = fast[:, 0], fast[:, 4]
    d = float(foot_depth)
    rows, cols, k_vals, c_vals = [], [], [], []

    def add(r, c, factor):
        rows.append(r)
        cols.append(c)
        k_vals.append(np.full(len(r), factor * track.ky))
        c_vals.append(np.full(len(r), factor * track.cy))

    # spring k between the foot (u_y - d phi) and ground/sleeper s: energy k/2 (u_y - d phi - s)^2;
    # the track already holds the u_y, s terms.
    add(uy, phi, -d)
    add(phi, uy, -d)
    add(phi, phi, d * d)
    if track.second_layer is not None:
        sy = mesh.sleeper_dofs[:, 0]
        add(phi, sy, d)
        add(sy, phi, d)
    r, c = np.concatenate(rows), np.concatenate(cols)
    k_off = sp.coo_matrix((np.concatenate(k_vals), (r, c)), shape=(n, n)).tocsr()
    c_off = sp.coo_matrix((np.concatenate(c_vals), (r, c)), shape=(n, n)).tocsr()
    return k_off, c_off


def _head_vector(track: DiscreteTrack, x: float, direction: str, lever: float) -> np.ndarray:
    """Weights (all dofs) of the head displacement u + lever * phi at x: load and readout alike."""
    mesh = track.mesh
    vec = np.zeros(mesh.n_dofs)
    dofs, weights = mesh.interpolation([x], direction)
    np.add.at(vec, dofs[0], weights[0])
    if lever != 0.0:
        dofs_t, weights_t = mesh.interpolation([x], "torsional")
        np.add.at(vec, dofs_t[0], lever * weights_t[0])
    return vec


def head_receptance(track: DiscreteTrack, freqs, x: float, geometry: HeadGeometry = CHN60_HEAD,
                    direction: str = "lateral", foot_coupling: bool = True) -> np.ndarray:
    """Point receptance of the rail at the contact point on the head [m/N] (FE, module docstring).

    Lateral: force F_y at height h above the shear centre, readout u_y + h phi. Vertical: force F_z at
    lateral offset e, readout u_z - e phi. The beam-axis value for comparison is
    ``track.receptance(freqs, x, direction)``.

    Parameters
    ----------
    track : DiscreteTrack  The rail (any radius, loss factor, second layer).
    freqs : array_like  Frequencies [Hz], 0 <= f <= track.resolved_frequency.
    x : float  Position along the rail [m], 0 < x < L.
    geometry : HeadGeometry  Heights of contact and fastener (default `CHN60_HEAD`, an estimate).
    direction : str  "lateral" or "vertical".
    foot_coupling : bool  Apply the lateral fastener at the foot (d = geometry.foot_depth); False: at
        the shear centre, as `DiscreteTrack` does (then the result is the blocks' H_yy + h^2 H_phiphi).

    Returns
    -------
    ndarray complex (n_freqs,)  Receptance [m/N], exp(+i w t).
    """
    track = _check_track(track)
    geometry = _check_geometry(geometry)
    q.choice("direction", direction, ("lateral", "vertical"))
    f = _frequencies(track, freqs)
    if np.ndim(x) != 0:
        raise ValueError(f"x must be a single position [m], got an array of shape {np.shape(x)}")
    x = float(track.mesh.check_positions(x, "x")[0])
    if not 0.0 < x < track.length:
        raise ValueError(f"x must lie inside the rail, 0 < x < {track.length:g} m, got {x!r}")
    lever = geometry.contact_height if direction == "lateral" else -geometry.lateral_offset
    head = _head_vector(track, x, direction, lever)
    mats = track.matrices
    k_rail, k_sup, damp, mass = mats["K_rail"], mats["K_support"], mats["C"], mats["M"]
    if foot_coupling and geometry.foot_depth != 0.0:
        k_off, c_off = foot_offset_matrices(track, geometry.foot_depth)
        k_sup = k_sup + k_off
        damp = damp + c_off
    free = track.mesh.free_dofs
    sub = [m[free][:, free].tocsc() for m in (k_rail, k_sup, damp, mass)]
    k_r, k_s, c_m, m_m = sub
    stiffness = k_r * (1.0 + 1j * float(track.loss_factor)) + k_s
    load = head[free].astype(complex)
    out = np.empty(len(f), dtype=complex)
    for i, fi in enumerate(f):
        w = 2.0 * math.pi * fi
        a = (stiffness + (1j * w) * c_m - (w * w) * m_m).tocsc()
        u = spla.splu(a).solve(load)
        out[i] = load @ u  # symmetric (not Hermitian) system: readout = load weights
    return out


# ----------------------------------------------------------------------------------------------------
# Closed form: infinite, continuously supported rail
# ----------------------------------------------------------------------------------------------------
def torsion_receptance(freqs, torsional_stiffness, torsional_inertia, foundation_stiffness,
                       foundation_damping=0.0) -> np.ndarray:
    """Point twist/torque receptance of an infinite torsion rod on a torsional foundation [rad/(N m)].

    phi(0)/T = 1 / (2 G J gamma), gamma = sqrt((k_t + i w c_t - rho I0 w^2) / G J), Re gamma >= 0
    (module docstring; Graff 1975 Ch. 2).

    Parameters
    ----------
    freqs : array_like  Frequencies [Hz], >= 0.
    torsional_stiffness : float  G J [N m^2], > 0.
    torsional_inertia : float  rho I0 [kg m], > 0.
    foundation_stiffness : float  k_t per unit length [N m/rad/m], > 0.
    foundation_damping : float  c_t per unit length [N m s/rad/m], >= 0.
    """
    f = q.array("freqs", freqs, "Hz", minimum=0.0)
    gj = q.positive("torsional_stiffness", torsional_stiffness, "N m^2")
    ri = q.positive("torsional_inertia", torsional_inertia, "kg m")
    kt = q.positive("foundation_stiffness", foundation_stiffness, "N m/rad/m")
    ct = q.nonnegative("foundation_damping", foundation_damping, "N m s/rad/m")
    w = 2.0 * math.pi * f
    gamma = np.sqrt((kt + 1j * w * ct - ri * w**2 + 0j) / gj)  # principal root: Re >= 0
    # undamped, above cut-off: the principal root of a negative real is +i|gamma|, the outgoing wave
    gamma = np.where(gamma.real == 0.0, 1j * np.abs(gamma.imag), gamma)
    return 1.0 / (2.0 * gj * gamma)


def continuous_head_receptance(freqs, section: RailSection, sleeper_spacing: float, ky: float, cy: float,
                               k_roll: float, c_roll: float, contact_height: float) -> np.ndarray:
    """Closed-form lateral receptance at the head of an infinite, continuously supported rail [m/N].

    H = H_yy + h^2 H_phiphi: Euler-Bernoulli lateral bending on s = k_y/d_f, c_y/d_f
    (`analytic.continuous_receptance`) and the torsion rod on k_roll/d_f, c_roll/d_f
    (`torsion_receptance`). No foot offset, no curvature, no rail loss factor.

    Parameters
    ----------
    freqs : array_like  [Hz].  section : RailSection.  sleeper_spacing : float  d_f [m].
    ky, cy : float  Lateral fastener stiffness [N/m] and damping [N s/m].
    k_roll, c_roll : float  Fastener roll stiffness [N m/rad] and damping [N m s/rad].
    contact_height : float  h [m], >= 0.
    """
    d = q.positive("sleeper_spacing", sleeper_spacing, "m")
    h = q.nonnegative("contact_height", contact_height, "m")
    h_yy = continuous_receptance(freqs, section.bending_stiffness_lateral, section.mass_per_length,
                                 q.positive("ky", ky, "N/m") / d, c=q.nonnegative("cy", cy, "N s/m") / d)
    h_tt = torsion_receptance(freqs, section.torsional_stiffness, section.torsional_inertia,
                              q.positive("k_roll", k_roll, "N m/rad") / d,
                              q.nonnegative("c_roll", c_roll, "N m s/rad") / d)
    return h_yy + h * h * h_tt


def continuous_coupled_head_receptance(freqs, section: RailSection, sleeper_spacing: float, ky: float,
                                       cy: float, k_roll: float, c_roll: float, contact_height: float,
                                       foot_depth: float) -> np.ndarray:
    """Lateral head receptance of the infinite, continuously supported rail WITH the foot offset [m/N].

    Wavenumber domain (u_y, phi ~ exp(i xi x)): K(xi) = [[a, b], [b, c]] with
    a = EI_l xi^4 + s_y - m w^2, b = -s_y d, c = G J xi^2 + k_t + s_y d^2 - rho I0 w^2
    (s_y = (k_y + i w c_y)/d_f, k_t = (k_roll + i w c_roll)/d_f), and
    H = (1/pi) int_0^inf [1, h] K^-1 [1, h]^T d xi = (1/pi) int (c - 2 h b + h^2 a) / (a c - b^2) d xi.
    The slowly decaying part h^2 / (G J xi^2 + k_t) is integrated exactly (pi h^2 / (2 sqrt(G J k_t)));
    the remainder (~ xi^-4) numerically (scipy.integrate.quad, breakpoints at the free wavenumbers).
    Needs damping (c_y > 0 or c_roll > 0) above the cut-offs. Reduces to `continuous_head_receptance`
    at d = 0 (test). Parameters as `continuous_head_receptance`, plus foot_depth d [m], >= 0.
    """
    import scipy.integrate  # local: only this check needs it

    f = np.atleast_1d(q.array("freqs", freqs, "Hz", minimum=0.0))
    df = q.positive("sleeper_spacing", sleeper_spacing, "m")
    h = q.nonnegative("contact_height", contact_height, "m")
    d = q.nonnegative("foot_depth", foot_depth, "m")
    ky = q.positive("ky", ky, "N/m")
    cy = q.nonnegative("cy", cy, "N s/m")
    kr = q.positive("k_roll", k_roll, "N m/rad")
    cr = q.nonnegative("c_roll", c_roll, "N m s/rad")
    ei, m = section.bending_stiffness_lateral, section.mass_per_length
    gj, ri = section.torsional_stiffness, section.torsional_inertia
    out = np.empty(len(f), dtype=complex)
    for i, fi in enumerate(f):
        w = 2.0 * math.pi * fi
        s_y = (ky + 1j * w * cy) / df
        k_t = (kr + 1j * w * cr) / df

        def remainder(xi, s_y=s_y, k_t=k_t, w=w):
            a = ei * xi**4 + s_y - m * w * w
            b = -s_y * d
            c = gj * xi**2 + k_t + s_y * d * d - ri * w * w
            return (c - 2.0 * h * b + h * h * a) / (a * c - b * b) - h * h / (gj * xi**2 + k_t)

        scale = max((m * w * w / ei) ** 0.25, (s_y.real / ei) ** 0.25)
        xi_t = w * math.sqrt(ri / gj)
        top = 40.0 * max(scale, xi_t, 1.0)
        points = sorted({scale, xi_t} - {0.0})
        parts = [scipy.integrate.quad(lambda xi, part=part: part(remainder(xi)), 0.0, top, points=points,
                                      limit=500, epsabs=0.0, epsrel=1e-10)[0]
                 for part in (np.real, np.imag)]
        tail = math.pi * h * h / (2.0 * np.sqrt(gj * k_t))  # exact int_0^inf h^2/(GJ xi^2 + k_t)
        out[i] = (parts[0] + 1j * parts[1] + tail) / math.pi
    return out


def continuous_head_receptance_of(track: DiscreteTrack, freqs,
                                  geometry: HeadGeometry = CHN60_HEAD) -> np.ndarray:
    """`continuous_head_receptance` with the support of `track` (single layer, straight, eta = 0 only)."""
    track = _check_track(track)
    geometry = _check_geometry(geometry)
    if track.second_layer is not None:
        raise ValueError("continuous_head_receptance_of: the closed form has no second layer")
    if track.loss_factor != 0.0:
        raise ValueError(f"continuous_head_receptance_of: the closed form has no rail loss factor, "
                         f"got loss_factor={track.loss_factor!r}")
    if not math.isinf(track.radius):
        raise ValueError(f"continuous_head_receptance_of: the closed form is for straight track, "
                         f"got radius={track.radius!r} m")
    return continuous_head_receptance(freqs, track.section, track.sleeper_spacing, track.ky, track.cy,
                                      track.roll_stiffness, track.roll_damping, geometry.contact_height)


# ----------------------------------------------------------------------------------------------------
# Head-web flexibility option
# ----------------------------------------------------------------------------------------------------
def head_web_stiffness(geometry: HeadGeometry = CHN60_HEAD, section: RailSection = CHN60,
                       effective_length: float | None = None,
                       poisson_ratio: float = DEFAULT_POISSON_RATIO) -> float:
    """Lateral stiffness of the web's bending between foot and head at the contact point [N/m].

    1/k = (h_w^3/3 + a h_w^2 + a^2 h_w) / (D L_eff), D = E t_w^3 / (12 (1 - nu^2)) (module docstring:
    cantilever plate strip, tip force F and tip moment F a).

    Parameters
    ----------
    geometry : HeadGeometry  web_thickness, web_height and contact_above_web are used.
    section : RailSection  E is used.
    effective_length : float or None  L_eff [m], > 0; None -> WEB_EFFECTIVE_LENGTH_FACTOR * h_w [EST].
    poisson_ratio : float  nu [-].
    """
    geometry = _check_geometry(geometry)
    h_w, a = geometry.web_height, geometry.contact_above_web
    length = (WEB_EFFECTIVE_LENGTH_FACTOR * h_w if effective_length is None
              else q.positive("effective_length", effective_length, "m"))
    nu = q.number("poisson_ratio", poisson_ratio, minimum=-1.0, maximum=0.5, strict_minimum=True,
                  strict_maximum=True)
    rigidity = section.E * geometry.web_thickness**3 / (12.0 * (1.0 - nu * nu))
    compliance = (h_w**3 / 3.0 + a * h_w**2 + a * a * h_w) / (rigidity * length)
    return 1.0 / compliance


def with_head_web_spring(receptance, web_stiffness: float) -> np.ndarray:
    """H_head + 1/k_hw: the web spring in series at the contact point [m/N]; k_hw = inf adds nothing."""
    k = q.positive("web_stiffness", web_stiffness, "N/m", allow_inf=True)
    return np.asarray(receptance, dtype=complex) + (0.0 if math.isinf(k) else 1.0 / k)


def head_web_stiffness_for_ratio(track: DiscreteTrack, ratio: float, geometry: HeadGeometry = CHN60_HEAD,
                                 frequency: float = 0.0, x: float | None = None,
                                 foot_coupling: bool = True) -> float:
    """k_hw [N/m] with |H_head(f) + 1/k_hw| = ratio |H_axis(f)| (lateral, one frequency).

    c = 1/k solves c^2 + 2 Re(H) c + |H|^2 - ratio^2 |A|^2 = 0 (H the head, A the axis receptance);
    the positive root.

    Parameters
    ----------
    track : DiscreteTrack.  ratio : float  Target |H_head + 1/k| / |H_axis| [-], > the model's own.
    geometry : HeadGeometry.  frequency : float  [Hz], >= 0 (default 0: the static ratio).
    x : float or None  Position [m]; None -> mid-span of the middle bay.
    foot_coupling : bool  As in `head_receptance`.

    Raises
    ------
    ValueError  ratio not above the beam model's own ratio (no positive compliance reaches it).
    """
    r = q.positive("ratio", ratio)
    f = q.nonnegative("frequency", frequency, "Hz")
    track = _check_track(track)
    x = track.midspan_position() if x is None else x
    h = head_receptance(track, [f], x, geometry, "lateral", foot_coupling)[0]
    a = track.receptance([f], x, "lateral")[0]
    own = abs(h) / abs(a)
    if r <= own:
        raise ValueError(f"ratio={r!r} is not above the beam model's own |H_head|/|H_axis| = {own:.3f} "
                         f"at {f:g} Hz; a head-web spring can only add compliance")
    c = -h.real + math.sqrt(h.real**2 - abs(h) ** 2 + (r * abs(a)) ** 2)
    return 1.0 / c
